//! The seam between a model and the integrators, linearization and analyses: the spin state
//! at one instant ([`SpinState`]) and the second-order system [`MechanicalSystem`].

/// The spin state at one instant: ω (rad/s), ω̇ (rad/s²) and the spin angle θ (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinState {
    /// Spin speed ω, rad/s.
    pub omega: f64,
    /// Spin acceleration ω̇, rad/s².
    pub omega_dot: f64,
    /// Spin angle θ, rad: the angle from the stationary frame's x axis to the spinning frame's
    /// (θ = 0 at t = 0, θ̇ = ω). Only anisotropic supports read it
    /// ([`LinearRotor::is_anisotropic`](crate::model::LinearRotor::is_anisotropic)): their
    /// spinning-frame stiffness and damping turn with 2θ.
    pub theta: f64,
}

impl SpinState {
    /// Constant spin ω (ω̇ = 0) at the spin angle θ = 0.
    pub fn constant(omega: f64) -> Self {
        SpinState {
            omega,
            omega_dot: 0.0,
            theta: 0.0,
        }
    }

    /// Constant spin ω at time `t` from θ = 0: θ = ω t.
    pub fn constant_at(omega: f64, t: f64) -> Self {
        SpinState {
            omega,
            omega_dot: 0.0,
            theta: omega * t,
        }
    }

    /// The spin state (ω, ω̇, θ).
    pub fn new(omega: f64, omega_dot: f64, theta: f64) -> Self {
        SpinState {
            omega,
            omega_dot,
            theta,
        }
    }
}

/// A second-order mechanical system `M(t, q) q̈ + N(t, q, q̇) = 0`: the seam between a model and
/// the integrators and linearization. Time enters only through the spin schedule.
///
/// All matrices are row-major `ndof × ndof` slices; nothing allocates.
pub trait MechanicalSystem {
    /// Number of generalized coordinates.
    fn ndof(&self) -> usize;
    /// Fill the mass matrix `mass` and the force vector `force` at (t, q, q̇).
    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]);
    /// Fill the tangents of the residual `M(q) q̈ + N(q, q̇)`: `dq` = ∂/∂q (at the given q̈)
    /// and `dqd` = ∂/∂q̇.
    fn tangents(&self, t: f64, q: &[f64], qd: &[f64], qdd: &[f64], dq: &mut [f64], dqd: &mut [f64]);
    /// Times (s, increasing) where the time dependence is not smooth, e.g. the kinks of a spin
    /// schedule: the integrators end a step exactly on each and restart there. None by default.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }
    /// The integrator is about to take steps from `t` up to at most the next breakpoint:
    /// a piecewise time dependence selects the piece that starts at `t` (so the end of a step
    /// that lands on a breakpoint still sees the piece of the step). Nothing by default.
    fn begin_step(&self, _t: f64) {}
    /// Number of event functions (stick and slip of the balls with friction); none by
    /// default. The integrators locate where one of them falls from ≥ 0 to < 0 (or from > 0 to
    /// 0), end the step there and call [`MechanicalSystem::on_events`].
    fn n_events(&self) -> usize {
        0
    }
    /// The event functions at (t, y = (q, q̇)) into `g` (`n_events` values).
    fn events(&self, _t: f64, _y: &[f64], _g: &mut [f64]) {}
    /// Events `fired` happened at t with state `y`: switch the system's mode and project the
    /// state onto it (the integrator restarts from `y` as at a breakpoint).
    ///
    /// # Errors
    /// [`crate::AbbError::Convergence`] if the new mode cannot be determined.
    fn on_events(&self, _t: f64, _y: &mut [f64], _fired: &[bool]) -> crate::Result<()> {
        Ok(())
    }
    /// Number of ball angles at the end of q (for the output helpers); by default the paper's
    /// layout, ndof − 4.
    fn n_balls(&self) -> usize {
        self.ndof().saturating_sub(4)
    }
}

//! Time integration of `M(t, q) q̈ + N(t, q, q̇) = 0`: one entry point, two methods.
//!
//! * [`Method::GeneralizedAlpha`] (default): the implicit generalized-α method of Chung &
//!   Hulbert (1993) in the form of Arnold & Brüls (2007), second order, with numerical
//!   dissipation set by ρ∞ ∈ [0, 1], Newton on the residual with the analytic tangent, and
//!   step-size control from a local error estimate (see [`galpha`]).
//! * [`Method::Dop853`]: the explicit Dormand–Prince 8(5,3) pair of Hairer's DOP853 with its
//!   7th-order dense output (see [`dop853`]). The ABB is not stiff (largest |λ| ≈ 1.4e3 s⁻¹
//!   at ω/ω0 = 3) and its transients are sensitive, so this is the method for precise
//!   transients.
//!
//! # State and units
//! The state is `y = (q, q̇)` stacked, `2 (n + 4)` values, with `q = (x, y, α, β, φ_1 … φ_n)` in
//! m, m, rad, rad, rad and `q̇` in m/s and rad/s (regular rotor-fixed coordinates, ERRATA 6).
//! Time is in seconds and always starts at t = 0. Angles are never wrapped.
//!
//! # Tolerances
//! As in scipy's `solve_ivp`: a step is accepted when the RMS over all `2 (n + 4)` components of
//! `err_i / (atol + rtol · max(|y_i|, |ŷ_i|))` is at most 1, where `err` is the method's local
//! error estimate. The same `atol` applies to every component (m, rad, m/s, rad/s).
//!
//! # The seam
//! [`simulate_system`] integrates any [`MechanicalSystem`], so a time-varying spin speed is
//! another implementation of that trait; [`simulate`] integrates a [`Model`] at its constant ω
//! and [`simulate_spin`] under any [`Spin`].
//!
//! ```
//! use abbsim_core::integrate::{simulate, Method, SimOptions};
//! use abbsim_core::{Model, Param, Params};
//! let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
//! let mut o = SimOptions::new(0.05);
//! o.method = Method::Dop853;
//! o.t_eval = Some(vec![0.0, 0.025, 0.05]);
//! let sol = simulate(&Model::new(&p), &o).unwrap();
//! assert!(sol.success);
//! assert_eq!(sol.t.len(), 3);
//! assert!((sol.r()[0] - 1e-3).abs() < 1e-15); // the paper's r(0) = 1 mm
//! ```

pub mod dop853;
mod driver;
pub mod galpha;
mod output;

use std::fmt;
use std::str::FromStr;

pub use galpha::{GalphaCoefficients, galpha_coefficients};
pub use output::{Solution, Stats};

use crate::error::{AbbError, Result};
use crate::friction::{FrictionHost, Frictional};
use crate::model::{BallMode, FrictionLaw, MechanicalSystem, Model, SpinState};
use crate::spin::{Driven, Scheduled, Spin};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Implicit generalized-α (Chung & Hulbert 1993; Arnold & Brüls 2007 form), second order.
    /// Name `"generalized-alpha"`.
    #[default]
    GeneralizedAlpha,
    /// Explicit Dormand–Prince 8(5,3) (Hairer's DOP853) with dense output. Name `"dop853"`.
    Dop853,
}

impl Method {
    /// The method's name as accepted by [`FromStr`]: `"generalized-alpha"` or `"dop853"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::GeneralizedAlpha => "generalized-alpha",
            Method::Dop853 => "dop853",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = AbbError;
    /// `"generalized-alpha"` (also `"generalized_alpha"`, `"galpha"`) or `"dop853"`,
    /// case-insensitive.
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "generalized-alpha" | "generalized_alpha" | "galpha" => Ok(Method::GeneralizedAlpha),
            "dop853" => Ok(Method::Dop853),
            _ => Err(AbbError::option(
                "method",
                format!("{s:?}"),
                "must be \"generalized-alpha\" or \"dop853\"",
            )),
        }
    }
}

/// Options of [`simulate`]. Build with [`SimOptions::new`] and change fields.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// End time, s (> 0, finite). Integration runs over [0, t_end].
    pub t_end: f64,
    /// Initial state `(q, q̇)` stacked, `2 (n + 4)` values in SI units and radians; `None`
    /// takes [`paper_initial_state`].
    pub y0: Option<Vec<f64>>,
    /// Output times, s: strictly increasing, within [0, t_end], non-empty, at most
    /// [`MAX_OUTPUT_POINTS`]. Filled by each method's dense output; the run stops at the last
    /// one. `None`: the initial state and every accepted step (memory then grows with the
    /// number of steps; the run ends with `success = false` at [`MAX_OUTPUT_POINTS`] points).
    pub t_eval: Option<Vec<f64>>,
    /// Integration method (default [`Method::GeneralizedAlpha`]).
    pub method: Method,
    /// Relative tolerance (default 1e-8; at least 1e-14, below 1).
    pub rtol: f64,
    /// Absolute tolerance, in the units of each component (default 1e-10; at least
    /// [`ATOL_MIN`] = 1e-30).
    pub atol: f64,
    /// Fixed step size, s (`None`: adaptive, the default). With a fixed step the error
    /// estimate is not used; generalized-α still halves a step whose Newton iteration fails.
    /// For DOP853 it gives the classical fixed-step method (for order studies).
    pub dt: Option<f64>,
    /// First step size, s, for adaptive stepping (`None`: chosen automatically as in scipy,
    /// raised to the step floor of [`STEP_FLOOR_ULPS`] = 16 ulp of t_end if it falls below);
    /// at least that floor and at most t_end.
    pub first_step: Option<f64>,
    /// Largest step size, s, for adaptive stepping (default +∞).
    pub max_step: f64,
    /// Smallest step size, s: below it a failing step is an error (`None`: 1e-12·t_end
    /// adaptive, dt/1024 with a fixed dt).
    pub min_step: Option<f64>,
    /// Spectral radius at infinite frequency of generalized-α, in [0, 1] (default 0.8).
    pub rho_inf: f64,
    /// Cap on the number of steps (accepted + rejected); reaching it ends the run with
    /// `success = false` and the solution so far (default 50 000 000).
    pub max_steps: usize,
    /// Newton iteration cap per generalized-α step (default 8).
    pub newton_max_iter: usize,
    /// Newton tolerance: the iteration has converged when the increment of (q, q̇), in the
    /// tolerance norm above, is at most `newton_tol` (default 1e-3, i.e. the algebraic error
    /// is a thousandth of the local error allowed).
    pub newton_tol: f64,
    /// The friction law of balls with friction (default the true stick law; ignored for a
    /// model without friction).
    pub friction_law: FrictionLaw,
}

impl SimOptions {
    /// Defaults: paper initial state, no `t_eval`, generalized-α, `rtol = 1e-8`,
    /// `atol = 1e-10`, adaptive steps (`dt = None`), `rho_inf = 0.8`, `max_step = ∞`,
    /// `max_steps = 50 000 000`, `newton_max_iter = 8`, `newton_tol = 1e-3`.
    pub fn new(t_end: f64) -> Self {
        SimOptions {
            t_end,
            y0: None,
            t_eval: None,
            method: Method::GeneralizedAlpha,
            rtol: 1e-8,
            atol: 1e-10,
            dt: None,
            first_step: None,
            max_step: f64::INFINITY,
            min_step: None,
            rho_inf: 0.8,
            max_steps: 50_000_000,
            newton_max_iter: 8,
            newton_tol: 1e-3,
            friction_law: FrictionLaw::Stick,
        }
    }
}

/// Largest number of output points accepted (each holds 2(n+4)+1 doubles).
pub const MAX_OUTPUT_POINTS: usize = 20_000_000;

/// The paper's initial state (section 5, ERRATA 10) in regular coordinates:
/// r = 1 mm, ψ = 0, α = β = 18°, φ_i = i · 45° (φ1 = 45°, φ2 = 90° for the paper's two balls;
/// for n ≠ 2 the same rule is continued), all rates zero. Returns `(q, q̇)` stacked,
/// `2 (n + 4)` values: `x = 1e-3 m`, `y = 0`, α = β = 0.314159… rad.
///
/// For any model the same rule on the node of its first race (the paper's disk; else the
/// rotor's first node): its translation (u, v) = (1 mm, 0), its tilt, where it tilts, 18° each,
/// every other rotor coordinate 0; the Jeffcott rotor (no tilt) has `2 (n + 2)` values.
pub fn paper_initial_state(model: &Model) -> Vec<f64> {
    let n = model.n_balls();
    let off = model.rotor_ndof();
    let d = n + off;
    let mut y = vec![0.0; 2 * d];
    let deg = std::f64::consts::PI / 180.0;
    let rotor = model.rotor();
    let node = model
        .races()
        .first()
        .map(|r| r.node)
        .and_then(|k| rotor.nodes.get(k))
        .or(rotor.nodes.first());
    if let Some(node) = node {
        y[node.translation[0]] = 1e-3; // x = r cos ψ with ψ = 0, y = −r sin ψ = 0
        if let Some([a, b]) = node.tilt {
            y[a] = 18.0 * deg;
            y[b] = 18.0 * deg;
        }
    }
    for i in 0..n {
        y[off + i] = 45.0 * deg * (i + 1) as f64;
    }
    y
}

/// Integrate `model` at its constant spin ω with options `o`.
///
/// # Errors
/// [`AbbError::InvalidOption`] for an invalid option (named, with its value);
/// [`AbbError::Convergence`] when a step fails below the smallest step size (Newton failure,
/// non-finite state, or a singular mass matrix), or at once when the step size falls below
/// [`STEP_FLOOR_ULPS`] ulp of max(|t|, t_end) or is NaN.
pub fn simulate(model: &Model, o: &SimOptions) -> Result<Solution> {
    simulate_with_cancel(model, o, &mut || false)
}

/// [`simulate`] with a cancellation hook, called every few hundred steps; when it returns
/// `true` the run stops with [`AbbError::Cancelled`].
///
/// # Errors
/// As [`simulate`], plus [`AbbError::Cancelled`].
pub fn simulate_with_cancel(
    model: &Model,
    o: &SimOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Solution> {
    let abb = model;
    let y0 = match &o.y0 {
        Some(y) => y.clone(),
        None => paper_initial_state(model),
    };
    let mut sol = simulate_host(abb, &y0, o, cancel)?;
    sol.n_balls = model.n_balls();
    let spin = Spin::Constant {
        omega: model.omega(),
    };
    let sys = Scheduled::for_model(abb, &spin)?;
    fill_spin_outputs(&sys, &mut sol, o.friction_law);
    Ok(sol)
}

/// Integrate `model` under the spin `spin` (which replaces `model.omega()`): a prescribed
/// ω(t) ([`Spin::Constant`], [`Spin::Ramp`], [`Spin::Table`]) or a motor ([`Spin::Motor`]).
/// `o.y0` (or the paper's initial state) is the state of the rotor, 2 (n + 4) values; a motor
/// starts at θ = 0 with its `omega_start`. The solution holds `omega` and `torque` at every
/// output time; steps end exactly on the kinks of a prescribed schedule.
///
/// A constant spin, or a ramp or table whose ω̇ is zero, performs the same floating-point
/// operations as [`simulate`] at that ω (the results are identical bit for bit).
///
/// ```
/// use abbsim_core::integrate::{simulate_spin, SimOptions};
/// use abbsim_core::{Model, Params, Spin};
/// let p = Params::paper();
/// let w0 = p.omega0();
/// let spin = Spin::ramp(0.2 * w0, 0.5 * w0, 0.05, 0.0).unwrap();
/// let mut o = SimOptions::new(0.05);
/// o.t_eval = Some(vec![0.0, 0.025, 0.05]);
/// let sol = simulate_spin(&Model::new(&p), &spin, &o, &mut || false).unwrap();
/// assert!((sol.omega[1] - 0.35 * w0).abs() < 1e-9 * w0);
/// assert_eq!(sol.torque.len(), 3);
/// ```
///
/// # Errors
/// As [`simulate_with_cancel`].
pub fn simulate_spin(
    model: &Model,
    spin: &Spin,
    o: &SimOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Solution> {
    let abb = model;
    let y0 = match &o.y0 {
        Some(y) => y.clone(),
        None => paper_initial_state(model),
    };
    let d = abb.ndof();
    let mut sol = match spin {
        Spin::Motor(motor) => {
            if y0.len() != 2 * d {
                validate(o, &y0, d)?;
            }
            let sys = Driven::new(abb, motor)?;
            let mut ye = Vec::with_capacity(2 * d + 2);
            ye.extend_from_slice(&y0[..d]);
            ye.push(0.0);
            ye.extend_from_slice(&y0[d..]);
            ye.push(motor.omega_start);
            let mut sol = simulate_host(&sys, &ye, o, cancel)?;
            sol.omega = sol.qdot.iter().map(|v| v[d]).collect();
            sol.torque = sol.omega.iter().map(|&w| motor.torque(w)).collect();
            for (q, v) in sol.q.iter_mut().zip(sol.qdot.iter_mut()) {
                q.truncate(d);
                v.truncate(d);
            }
            sol
        }
        _ => {
            let sys = Scheduled::for_model(abb, spin)?;
            let mut sol = simulate_host(&sys, &y0, o, cancel)?;
            fill_spin_outputs(&sys, &mut sol, o.friction_law);
            sol
        }
    };
    sol.n_balls = model.n_balls();
    Ok(sol)
}

/// [`simulate_system`] on a model's system, with the friction of its balls where it has any
/// ([`Frictional`]: the stick and slip events land in [`Solution::ball_events`]).
fn simulate_host<S: FrictionHost>(
    sys: &S,
    y0: &[f64],
    o: &SimOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Solution> {
    if !sys.model().has_friction() {
        return simulate_system(sys, y0, o, cancel);
    }
    validate(o, y0, sys.ndof())?;
    let fr = Frictional::new(sys, o.friction_law)?;
    let mut y = y0.to_vec();
    fr.start(0.0, &mut y)?;
    let mut sol = simulate_system(&fr, &y, o, cancel)?;
    sol.ball_events = fr.take_log();
    Ok(sol)
}

/// The modes of the balls with friction at output time `t` from the event log (the mode after
/// the last event at or before t).
fn modes_at(
    events: &[crate::friction::BallEvent],
    balls: &[crate::model::FrictionBall],
    t: f64,
) -> Vec<BallMode> {
    let mut modes = vec![BallMode::Forward; balls.len()];
    for e in events.iter().take_while(|e| e.t <= t) {
        if let Some(k) = balls.iter().position(|b| b.ball == e.ball) {
            modes[k] = e.mode;
        }
    }
    modes
}

/// ω and the drive torque at each output of a prescribed-spin run (q̈ from the equations of
/// motion at the output state, with the balls' friction in their mode there).
fn fill_spin_outputs(sys: &Scheduled<'_>, sol: &mut Solution, law: FrictionLaw) {
    let balls = sys.abb().friction_balls();
    let d = sys.ndof();
    let mut mass = vec![0.0; d * d];
    let mut force = vec![0.0; d];
    let mut piv = vec![0usize; d];
    sol.omega = Vec::with_capacity(sol.t.len());
    sol.torque = Vec::with_capacity(sol.t.len());
    // a model without spin terms (e.g. a rotor from matrices without its polar inertia) has no
    // drive torque: NaN at every output time
    let terms = sys.terms().ok();
    for k in 0..sol.t.len() {
        let (w, wd) = sys.spin_output(sol.t[k]);
        let (q, qd) = (&sol.q[k], &sol.qdot[k]);
        let spin = SpinState::new(w, wd, sys.angle_at(sol.t[k]));
        sys.abb()
            .mass_force_spin(spin, q, qd, &mut mass, &mut force);
        if !balls.is_empty() {
            let modes = modes_at(&sol.ball_events, &balls, sol.t[k]);
            sys.abb().add_friction(
                &balls, &modes, law, spin, None, q, qd, d, &mut mass, &mut force,
            );
        }
        for f in force.iter_mut() {
            *f = -*f;
        }
        let tau = match terms {
            Some(t) if crate::linalg::lu_factor(&mut mass, d, &mut piv) => {
                crate::linalg::lu_solve(&mass, d, &piv, &mut force);
                t.drive_torque(spin, q, qd, &force)
            }
            _ => f64::NAN,
        };
        sol.omega.push(w);
        sol.torque.push(tau);
    }
}

/// Integrate any [`MechanicalSystem`] from `y0 = (q, q̇)` (2·ndof values); `o.y0` is ignored.
/// This is the seam for other rotor models and spin schedules.
///
/// # Errors
/// As [`simulate_with_cancel`].
pub fn simulate_system<S: MechanicalSystem>(
    sys: &S,
    y0: &[f64],
    o: &SimOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Solution> {
    let d = sys.ndof();
    validate(o, y0, d)?;
    let mut rec = output::Recorder::new(d, o.t_eval.as_deref());
    let stats_msg = match o.method {
        Method::GeneralizedAlpha => {
            let mut m = galpha::Galpha::new(d, o.rho_inf);
            driver::run(&mut m, sys, y0, o, &mut rec, cancel)?
        }
        Method::Dop853 => driver::run(&mut dop853::Work::new(d), sys, y0, o, &mut rec, cancel)?,
    };
    Ok(rec.finish(stats_msg, sys.n_balls()))
}

/// Outcome of a method's run: statistics, success flag and message.
pub(crate) struct RunEnd {
    pub stats: Stats,
    pub success: bool,
    pub message: String,
}

fn finite_pos(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(AbbError::option(name, v, "must be finite and > 0"));
    }
    Ok(())
}

fn validate(o: &SimOptions, y0: &[f64], d: usize) -> Result<()> {
    finite_pos("t_end", o.t_end)?;
    if y0.len() != 2 * d {
        return Err(AbbError::option(
            "y0",
            format!("length {}", y0.len()),
            format!(
                "must have 2 (n_balls + 4) = {} entries (q then qdot)",
                2 * d
            ),
        ));
    }
    if let Some((i, v)) = y0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AbbError::option(format!("y0[{i}]"), v, "must be finite"));
    }
    validate_options(o)
}

impl SimOptions {
    /// Check every option: the one rule of [`simulate`], which the ensembles, basins and Monte
    /// Carlo studies of `abbsim-sweep` also apply up front, before any member runs (`t_end`, the
    /// tolerances, `rho_inf`, the step sizes and caps, `dt`, `t_eval`; the start `y0` is checked
    /// with the model, whose size it must have).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the first option out of its domain, with its value.
    pub fn validate(&self) -> Result<()> {
        validate_options(self)
    }
}

fn validate_options(o: &SimOptions) -> Result<()> {
    finite_pos("t_end", o.t_end)?;
    if let FrictionLaw::Smooth { velocity } = o.friction_law {
        finite_pos("friction_velocity", velocity)?;
    }
    if !(o.rtol.is_finite() && (1e-14..1.0).contains(&o.rtol)) {
        return Err(AbbError::option("rtol", o.rtol, "must be in [1e-14, 1)"));
    }
    if !(o.atol.is_finite() && o.atol >= ATOL_MIN) {
        return Err(AbbError::option(
            "atol",
            format!("{:e}", o.atol),
            format!(
                "must be finite and >= {ATOL_MIN:e} (a smaller atol is not meaningful for any \
                 component in m, rad, m/s, rad/s and makes the error norm of a component near 0 \
                 overflow or the step underflow)"
            ),
        ));
    }
    if !(0.0..=1.0).contains(&o.rho_inf) {
        return Err(AbbError::option("rho_inf", o.rho_inf, "must be in [0, 1]"));
    }
    if o.max_step.is_nan() || o.max_step <= 0.0 {
        return Err(AbbError::option("max_step", o.max_step, "must be > 0"));
    }
    if o.max_steps == 0 {
        return Err(AbbError::option("max_steps", 0, "must be >= 1"));
    }
    if o.newton_max_iter == 0 || o.newton_max_iter > 100 {
        return Err(AbbError::option(
            "newton_max_iter",
            o.newton_max_iter,
            "must be from 1 to 100",
        ));
    }
    finite_pos("newton_tol", o.newton_tol)?;
    if let Some(h) = o.first_step {
        let floor = step_floor(0.0, o.t_end);
        if !(h.is_finite() && h >= floor && h <= o.t_end) {
            return Err(AbbError::option(
                "first_step",
                format!("{h:e}"),
                format!(
                    "must be finite, at least {STEP_FLOOR_ULPS} ulp of t_end ({floor:e} s) and at \
                     most t_end = {:e} s",
                    o.t_end
                ),
            ));
        }
    }
    if let Some(h) = o.min_step {
        finite_pos("min_step", h)?;
    }
    if let Some(dt) = o.dt {
        finite_pos("dt", dt)?;
        if dt > o.t_end {
            return Err(AbbError::option(
                "dt",
                dt,
                format!("must not exceed t_end = {}", o.t_end),
            ));
        }
        let steps = (o.t_end / dt).ceil();
        if steps > o.max_steps as f64 {
            return Err(AbbError::option(
                "dt",
                dt,
                format!(
                    "t_end/dt = {steps:e} steps exceeds max_steps = {}",
                    o.max_steps
                ),
            ));
        }
        if o.t_eval.is_none() && steps > MAX_OUTPUT_POINTS as f64 {
            return Err(AbbError::option(
                "dt",
                dt,
                format!(
                    "output at every step would hold {steps:e} points (> {MAX_OUTPUT_POINTS}); \
                     give t_eval"
                ),
            ));
        }
    }
    if let Some(te) = &o.t_eval {
        if te.is_empty() {
            return Err(AbbError::option("t_eval", "[]", "must not be empty"));
        }
        if te.len() > MAX_OUTPUT_POINTS {
            return Err(AbbError::option(
                "t_eval",
                format!("length {}", te.len()),
                format!("at most {MAX_OUTPUT_POINTS} output times"),
            ));
        }
        for (i, &t) in te.iter().enumerate() {
            if !(t.is_finite() && (0.0..=o.t_end).contains(&t)) {
                return Err(AbbError::option(
                    format!("t_eval[{i}]"),
                    t,
                    format!("must be finite and within [0, t_end = {}]", o.t_end),
                ));
            }
            if i > 0 && t <= te[i - 1] {
                return Err(AbbError::option(
                    format!("t_eval[{i}]"),
                    t,
                    format!("must be strictly increasing (previous {})", te[i - 1]),
                ));
            }
        }
    }
    Ok(())
}

/// Smallest absolute tolerance accepted by [`simulate`] (in the units of each component: m,
/// rad, m/s, rad/s).
pub const ATOL_MIN: f64 = 1e-30;

/// Smallest step size, in units in the last place of max(|t|, t_end), that the integrators
/// take: a step below it (or a NaN step) ends the run with [`AbbError::Convergence`] at once,
/// since `t + h` would no longer advance time reliably.
pub const STEP_FLOOR_ULPS: f64 = 16.0;

/// The step floor at time `t` of a run over [0, t_end]: [`STEP_FLOOR_ULPS`] ulp of
/// max(|t|, t_end), s.
pub(crate) fn step_floor(t: f64, t_end: f64) -> f64 {
    STEP_FLOOR_ULPS * f64::EPSILON * t.abs().max(t_end)
}

/// The scipy error norm: RMS of `e_i / (atol + rtol max(|y_i|, |z_i|))`.
#[inline]
pub(crate) fn err_norm(e: &[f64], y: &[f64], z: &[f64], rtol: f64, atol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..e.len() {
        let sc = atol + rtol * y[i].abs().max(z[i].abs());
        let v = e[i] / sc;
        s += v * v;
    }
    (s / e.len() as f64).sqrt()
}

/// Scipy's `select_initial_step` (Hairer, Nørsett & Wanner, II.4): `y0`, its derivative `f0`,
/// and a function evaluating the derivative at a trial state; `order` is the error
/// estimator's order.
pub(crate) fn initial_step(
    y0: &[f64],
    f0: &[f64],
    rtol: f64,
    atol: f64,
    order: f64,
    t_end: f64,
    f: &mut dyn FnMut(&[f64], &mut [f64]) -> bool,
) -> f64 {
    let n = y0.len();
    let d0 = err_norm(y0, y0, y0, rtol, atol);
    let d1 = err_norm(f0, y0, y0, rtol, atol);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(t_end);
    let y1: Vec<f64> = (0..n).map(|i| y0[i] + h0 * f0[i]).collect();
    let mut f1 = vec![0.0; n];
    if !f(&y1, &mut f1) {
        return h0;
    }
    let df: Vec<f64> = (0..n).map(|i| (f1[i] - f0[i]) / h0).collect();
    let d2 = err_norm(&df, y0, y0, rtol, atol);
    let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (order + 1.0))
    };
    (100.0 * h0).min(h1).min(t_end)
}

/// First-order right-hand side `ẏ = (q̇, −M⁻¹N)` of `y = (q, q̇)`, by the small LU in `work`
/// (ndof² entries) and `piv`. Returns `false` if the mass matrix is singular or a value is
/// not finite.
#[inline]
pub(crate) fn rhs<S: MechanicalSystem>(
    sys: &S,
    t: f64,
    y: &[f64],
    out: &mut [f64],
    work: &mut [f64],
    piv: &mut [usize],
) -> bool {
    let d = sys.ndof();
    let (q, v) = y.split_at(d);
    let (oq, ov) = out.split_at_mut(d);
    oq.copy_from_slice(v);
    sys.mass_force(t, q, v, work, ov);
    for x in ov.iter_mut() {
        *x = -*x;
    }
    if !crate::linalg::lu_factor(work, d, piv) {
        return false;
    }
    crate::linalg::lu_solve(work, d, piv, ov);
    ov.iter().all(|x| x.is_finite())
}

/// Step end times without accumulated rounding: along a run of equal nominal steps h the
/// times are `t0 + k h`, so that a fixed `dt` lands on t_end without a sliver step.
pub(crate) struct Clock {
    t0: f64,
    k: u64,
    h: f64,
}

impl Clock {
    pub fn new() -> Self {
        Clock {
            t0: 0.0,
            k: 0,
            h: f64::NAN,
        }
    }
    /// End time of a step of nominal size h from t.
    pub fn next(&self, t: f64, h: f64) -> f64 {
        if h == self.h {
            self.t0 + (self.k + 1) as f64 * h
        } else {
            t + h
        }
    }
    /// Record an accepted step of nominal size h from t.
    pub fn advance(&mut self, t: f64, h: f64) {
        if h == self.h {
            self.k += 1;
        } else {
            self.t0 = t;
            self.k = 1;
            self.h = h;
        }
    }
}

//! Rolling resistance of the balls in the equations of motion (issue 24): the term it adds to
//! each ball's row for the state of the ball (rolling one way or the other, or stuck), and its
//! tangents. The stick/slip switching that chooses those states is [`crate::friction::dynamics`].
//!
//! # The term
//!
//! Ball i of a race with centre (X, Y) (spinning frame, [`super::races::CentreMap`]) has the
//! normal load on the race (the radial part of its centripetal force, N)
//!
//! ```text
//! N_i = m [ (ω + φ̇_i)² R − cos φ_i (Ẍ + a0x) − sin φ_i (Ÿ + a0y) ],
//! a0x = −2ω Ẏ − ω² X − ω̇ Y,   a0y = 2ω Ẋ − ω² Y + ω̇ X
//! ```
//!
//! (the centre's absolute acceleration in spinning-frame components is (Ẍ + a0x, Ÿ + a0y)): spin,
//! ball rate, the race's acceleration and its offset from the node through the centre map are
//! all in it. The tilt of the race plane changes N only at second order in the tilt and is left
//! out. A rolling ball's row gains the torque `μ_k N_i R sgn(φ̇_i)` (the row is a torque
//! balance `… + D φ̇_i = 0`, so this term opposes the ball's motion relative to the race); its
//! q̈-dependent part goes into the mass matrix, which is then not symmetric. A stuck ball's row
//! becomes `φ̈_i = 0` (mass row e_i, force 0); the torque that holds it is the row's
//! frictionless residual, which [`crate::friction::dynamics`] checks against `μ_s N_i R`.
//!
//! The smooth law replaces `sgn(φ̇_i)` by `tanh(φ̇_i / v)`: approximate, it cannot hold a ball
//! still (every ball creeps towards the frictionless state).

use serde::{Deserialize, Serialize};

use super::core::Model;
use super::system::SpinState;

/// What a ball is doing, for the friction law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BallMode {
    /// At rest relative to the race (φ̇ = 0, φ̈ = 0), held by static friction.
    Stuck,
    /// Rolling with φ̇ > 0 (the resistance acts towards −φ).
    Forward,
    /// Rolling with φ̇ < 0.
    Backward,
}

impl BallMode {
    /// +1 forward, −1 backward, 0 stuck.
    pub fn sign(self) -> f64 {
        match self {
            BallMode::Stuck => 0.0,
            BallMode::Forward => 1.0,
            BallMode::Backward => -1.0,
        }
    }

    /// The rolling mode of a rate or torque of sign `x` (`Forward` for x ≥ 0).
    pub fn rolling(x: f64) -> BallMode {
        if x >= 0.0 {
            BallMode::Forward
        } else {
            BallMode::Backward
        }
    }

    /// The mode's name: `"stuck"`, `"forward"`, `"backward"`.
    pub fn name(self) -> &'static str {
        match self {
            BallMode::Stuck => "stuck",
            BallMode::Forward => "forward",
            BallMode::Backward => "backward",
        }
    }
}

/// The friction law of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum FrictionLaw {
    /// True stick (the default): a ball at rest stays at rest while the torque that holds it is
    /// at most μ_s N R, and rolls against μ_k N R otherwise; the integrators locate every stick
    /// and slip event.
    #[default]
    Stick,
    /// The smooth approximation `μ_k N R tanh(φ̇ / velocity)` (velocity in rad/s, > 0), no
    /// events. Approximate: it cannot hold a ball, so the balls creep towards the frictionless
    /// balanced state over long times, an artefact of the law.
    Smooth {
        /// Regularization rate v, rad/s.
        velocity: f64,
    },
}

/// One ball with friction: its row in q, its race, μ_s, μ_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionBall {
    /// The ball's index among the model's balls (0-based, races in order).
    pub ball: usize,
    /// Its row (coordinate index) in q.
    pub row: usize,
    /// Its race.
    pub race: usize,
    /// Static coefficient.
    pub mu_static: f64,
    /// Kinetic coefficient.
    pub mu_kinetic: f64,
}

/// The accelerations entering a ball's normal load: the centre's (Ẍ, Ÿ) and ω̇.
#[derive(Debug, Clone, Copy)]
struct Loads {
    c: f64,
    s: f64,
    /// Ẍ + a0x and Ÿ + a0y.
    ax: f64,
    ay: f64,
    /// N R (N·m per unit μ).
    nr: f64,
}

/// What the analyses that linearize about the balanced state say with friction on (the one
/// statement; [`Model::refuse_friction`]).
pub const FRICTION_STABILITY: &str = "is not defined with friction: with the true stick law \
the balanced state is one point of a set of equilibria (the dead band: every configuration whose \
balls friction can hold), so it is never asymptotically stable; that set is stable and attracts \
the rotor while the rotor with its balls held is stable. Use stick_set / dead_band for the set, \
simulate for where the balls come to rest, and the frictionless model \
(mu_static = mu_kinetic = 0) for whether rolling balls are drawn towards the balanced state";

impl Model {
    /// An error for an analysis `what` that linearizes about the balanced state of a model with
    /// friction ([`FRICTION_STABILITY`]); Ok without friction.
    ///
    /// # Errors
    /// [`crate::AbbError::InvalidOption`] naming `mu_static` and its value.
    pub fn refuse_friction(&self, what: &str) -> crate::Result<()> {
        match self.races().iter().find(|r| r.has_friction()) {
            None => Ok(()),
            Some(r) => Err(crate::AbbError::option(
                "mu_static",
                r.mu_static,
                format!("{what} {FRICTION_STABILITY}"),
            )),
        }
    }

    /// Whether any race has balls with friction.
    pub fn has_friction(&self) -> bool {
        self.races().iter().any(|r| r.has_friction())
    }

    /// The balls with friction, in order.
    pub fn friction_balls(&self) -> Vec<FrictionBall> {
        let mut out = Vec::new();
        let mut ball = 0;
        for (k, (r, e)) in self.races().iter().zip(&self.ev).enumerate() {
            for i in 0..e.n {
                if r.has_friction() {
                    out.push(FrictionBall {
                        ball: ball + i,
                        row: e.first + i,
                        race: k,
                        mu_static: r.mu_static,
                        mu_kinetic: r.mu_kinetic,
                    });
                }
            }
            ball += e.n;
        }
        out
    }

    /// `N R` of ball `b` (N·m: the normal load times the pitch radius) at (q, q̇, q̈) under the
    /// spin state `spin` (spinning frame; the module's formula).
    pub fn normal_load_torque(
        &self,
        b: &FrictionBall,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> f64 {
        self.loads(b, spin, q, qd, qdd).nr
    }

    fn loads(
        &self,
        b: &FrictionBall,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Loads {
        let (xdd, ydd) = self.ev[b.race].map.centre(|i| qdd[i]);
        self.loads_at(b, spin, q, qd, (xdd, ydd))
    }

    /// The loads with the race centre's acceleration (Ẍ, Ẏ) given (0, 0: the q̈-free part).
    fn loads_at(
        &self,
        b: &FrictionBall,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        (xdd, ydd): (f64, f64),
    ) -> Loads {
        let e = &self.ev[b.race];
        let (w, wd) = (spin.omega, spin.omega_dot);
        let (x, y) = e.map.centre(|i| q[i]);
        let (xd, yd) = e.map.centre(|i| qd[i]);
        let (s, c) = q[b.row].sin_cos();
        let ax = xdd - 2.0 * w * yd - w * w * x - wd * y;
        let ay = ydd + 2.0 * w * xd - w * w * y + wd * x;
        let wi = w + qd[b.row];
        Loads {
            c,
            s,
            ax,
            ay,
            nr: e.m_r2 * wi * wi - e.m_r * (c * ax + s * ay),
        }
    }

    /// The factor of `μ_k N R` in a ball's row: sgn for a rolling ball under the stick law,
    /// tanh(φ̇/v) and its φ̇-derivative under the smooth law.
    fn law_factor(law: FrictionLaw, mode: BallMode, rate: f64) -> (f64, f64) {
        match law {
            FrictionLaw::Stick => (mode.sign(), 0.0),
            FrictionLaw::Smooth { velocity } => {
                let t = (rate / velocity).tanh();
                (t, (1.0 - t * t) / velocity)
            }
        }
    }

    /// Add the friction of `balls` in the modes `modes` to a mass matrix and force vector
    /// filled by [`Model::mass_force_spin`] (or a system that embeds it, row stride `ld`).
    ///
    /// `omega_col`: the column of ω̇ where ω is a coordinate (a motor-driven spin); `spin` then
    /// carries ω̇ = 0 and the ω̇ terms of the normal load go into that column. Under the smooth
    /// law `modes` is not read.
    #[allow(clippy::too_many_arguments)]
    pub fn add_friction(
        &self,
        balls: &[FrictionBall],
        modes: &[BallMode],
        law: FrictionLaw,
        spin: SpinState,
        omega_col: Option<usize>,
        q: &[f64],
        qd: &[f64],
        ld: usize,
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        for (b, &mode) in balls.iter().zip(modes) {
            let row = b.row;
            if law == FrictionLaw::Stick && mode == BallMode::Stuck {
                // φ̈ = 0: a unit row, and a zero column (it multiplies φ̈ = 0), so that the
                // LU solve gives φ̈ = 0 exactly and a stuck ball does not creep by round-off
                mass[row * ld..(row + 1) * ld].fill(0.0);
                for j in 0..ld {
                    mass[j * ld + row] = 0.0;
                }
                mass[row * ld + row] = 1.0;
                force[row] = 0.0;
                continue;
            }
            let (f, _) = Self::law_factor(law, mode, qd[row]);
            if f == 0.0 {
                continue;
            }
            let e = &self.ev[b.race];
            let mu = b.mu_kinetic * f;
            // the q̈-free part of N R (Ẍ = Ÿ = 0), then the mass terms of Ẍ, Ÿ
            let l = self.loads_at(b, spin, q, qd, (0.0, 0.0));
            force[row] += mu * l.nr;
            let (cx, cy) = (-mu * e.m_r * l.c, -mu * e.m_r * l.s);
            let (tx, ty) = e.map.terms();
            for (j, a) in tx {
                mass[row * ld + j] += a * cx;
            }
            for (j, a) in ty {
                mass[row * ld + j] += a * cy;
            }
            if let Some(col) = omega_col {
                // ω̇ enters a0 as (−ω̇ Y, ω̇ X): −m R (−c Y + s X) per unit ω̇
                let (x, y) = e.map.centre(|i| q[i]);
                mass[row * ld + col] += -mu * e.m_r * (-l.c * y + l.s * x);
            }
        }
    }

    /// Add the tangents of the friction terms (∂/∂q at the given q̈, and ∂/∂q̇) to tangents
    /// filled by [`Model::tangents_spin`] (row stride `ld`); a stuck ball's row and column become
    /// zero (its coordinate is fixed while it is stuck).
    /// `omega_col` as in [`Model::add_friction`]: then ω = `qd[col]`, ω̇ = `qdd[col]` and the
    /// ∂/∂ω column is filled too.
    #[allow(clippy::too_many_arguments)]
    pub fn add_friction_tangents(
        &self,
        balls: &[FrictionBall],
        modes: &[BallMode],
        law: FrictionLaw,
        spin: SpinState,
        omega_col: Option<usize>,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ld: usize,
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let spin = match omega_col {
            Some(col) => SpinState {
                omega: qd[col],
                omega_dot: qdd[col],
                ..spin
            },
            None => spin,
        };
        let (w, wd) = (spin.omega, spin.omega_dot);
        for (b, &mode) in balls.iter().zip(modes) {
            let row = b.row;
            if law == FrictionLaw::Stick && mode == BallMode::Stuck {
                // the row φ̈ = 0 has no tangents; the column is zero too: the coordinate is
                // fixed while the ball is stuck, so Newton's increment of it is exactly 0
                dq[row * ld..(row + 1) * ld].fill(0.0);
                dqd[row * ld..(row + 1) * ld].fill(0.0);
                for j in 0..ld {
                    dq[j * ld + row] = 0.0;
                    dqd[j * ld + row] = 0.0;
                }
                continue;
            }
            let (f, fp) = Self::law_factor(law, mode, qd[row]);
            if f == 0.0 && fp == 0.0 {
                continue;
            }
            let e = &self.ev[b.race];
            let l = self.loads(b, spin, q, qd, qdd);
            let mu = b.mu_kinetic * f;
            let (mr, mr2) = (e.m_r, e.m_r2);
            let wi = w + qd[row];
            // ∂(N R)/∂φ, ∂/∂φ̇, ∂/∂(X, Y), ∂/∂(Ẋ, Ẏ)
            dq[row * ld + row] += mu * mr * (l.s * l.ax - l.c * l.ay);
            dqd[row * ld + row] += mu * 2.0 * mr2 * wi + b.mu_kinetic * fp * l.nr;
            let (px, py) = (mr * (w * w * l.c - wd * l.s), mr * (wd * l.c + w * w * l.s));
            let (pxd, pyd) = (-2.0 * w * mr * l.s, 2.0 * w * mr * l.c);
            let (tx, ty) = e.map.terms();
            for (j, a) in tx {
                dq[row * ld + j] += mu * a * px;
                dqd[row * ld + j] += mu * a * pxd;
            }
            for (j, a) in ty {
                dq[row * ld + j] += mu * a * py;
                dqd[row * ld + j] += mu * a * pyd;
            }
            if let Some(col) = omega_col {
                let (x, y) = e.map.centre(|i| q[i]);
                let (xd, yd) = e.map.centre(|i| qd[i]);
                let dw = 2.0 * mr2 * wi
                    - mr * (l.c * (-2.0 * yd - 2.0 * w * x) + l.s * (2.0 * xd - 2.0 * w * y));
                dqd[row * ld + col] += mu * dw;
            }
        }
    }
}

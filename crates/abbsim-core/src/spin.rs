//! Spin schedules: a prescribed spin speed ω(t) with its acceleration ω̇(t), or a spin driven by a
//! motor torque curve (the spin a degree of freedom, the non-ideal Sommerfeld drive).
//!
//! # The equations with a time-varying spin
//! With the rotor angle θ(t) in place of ωt in the Lagrangian (θ' = ω, θ'' = ω̇), each equation of
//! motion gains an Euler term `ω̇ g(q)`, linear in ω̇, and the angle θ has an equation of its own
//! whose left side is the drive torque τ needed to impose θ(t):
//!
//! ```text
//! M(q) q̈ + N(q, q̇; ω) + ω̇ g(q) = 0
//! τ = d/dt p_θ(q, q̇, ω) + c_t [x (ẏ + ωx) − y (ẋ − ωy)]          (N·m)
//! ```
//!
//! derived with sympy and checked to reduce symbolically to the constant-spin equations at ω̇ = 0
//! (`tests/python/test_sympy_spin.py`, written out in `docs/spin-euler-terms.md`). For the
//! Stodola–Green rotor, with s_i = sin φ_i, c_i = cos φ_i, M_t = M + n m:
//!
//! ```text
//! g_x = −(M_t y + mR Σ s_i)          g_y = M_t x + Mε + mR Σ c_i
//! g_α = (J_z/2 − J) β + mR² Σ [c_i (β c_i − α s_i) − β/2]
//! g_β = (J − J_z/2) α + mR² Σ [c_i (α c_i + β s_i) − α/2]
//! g_φi = mR² + mR (x c_i + y s_i)
//! ```
//!
//! and p_θ = ∂T/∂ω is the angular momentum about the spin axis of the kinetic energy truncated
//! after second order (the order of the vibration energy), see [`SpinTerms::drive_torque`]. A
//! motor-driven spin adds θ as a coordinate whose equation is `τ = τ_motor(ω)`; its mass-matrix
//! row holds ∂p_θ/∂q̇ and the polar inertia `I_θ(q) = ∂p_θ/∂ω` (disk, imbalance and balls).
//!
//! # Schedules
//! [`Spin::Constant`], [`Spin::Ramp`] and [`Spin::Table`] are piecewise linear in t (constant
//! before the first and after the last knot), so ω̇ is piecewise constant: the slope of the piece.
//! The knots where the slope changes are the schedule's kinks ([`Spin::kinks`]); the integrators
//! end a step exactly on each kink and restart there, so no step straddles a jump of ω̇. At a
//! kink time the reported ω̇ (and torque) is the left limit, except at t = 0 (the right limit).
//! [`Spin::Motor`] drives the spin by the torque curve τ(ω) = τ0 (1 − ω/ω_nl).

use std::cell::{Cell, RefCell};
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

use crate::error::{AbbError, Result};
use crate::model::{MechanicalSystem, Model, SpinState};

/// A motor torque curve and the motor's own inertia: the spin as a degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    /// Stall torque τ0 = τ(0), N·m (> 0).
    pub stall_torque: f64,
    /// No-load speed ω_nl where τ(ω_nl) = 0, rad/s (> 0).
    pub omega_no_load: f64,
    /// Spin speed at t = 0, rad/s (0 ≤ ω_start < ω_nl).
    pub omega_start: f64,
    /// Polar inertia of the motor's armature, added to the rotor's, kg·m² (≥ 0).
    pub inertia: f64,
}

impl Motor {
    /// The motor torque τ(ω) = τ0 (1 − ω/ω_nl), N·m (linear, negative above ω_nl).
    pub fn torque(&self, omega: f64) -> f64 {
        self.stall_torque * (1.0 - omega / self.omega_no_load)
    }

    /// dτ/dω = −τ0/ω_nl, N·m·s.
    pub fn torque_slope(&self) -> f64 {
        -self.stall_torque / self.omega_no_load
    }
}

/// The spin of the rotor: a prescribed ω(t) or a motor. Build with the constructors, which
/// validate their arguments.
#[derive(Debug, Clone, PartialEq)]
pub enum Spin {
    /// ω constant, rad/s.
    Constant {
        /// Spin speed, rad/s.
        omega: f64,
    },
    /// ω goes linearly from `omega_from` to `omega_to` (rad/s) over `duration` (s) starting at
    /// `start` (s); constant before and after. ω̇ = (to − from)/duration during the ramp.
    Ramp {
        /// Spin speed before the ramp, rad/s.
        omega_from: f64,
        /// Spin speed after the ramp, rad/s.
        omega_to: f64,
        /// Length of the ramp, s.
        duration: f64,
        /// Start of the ramp, s.
        start: f64,
    },
    /// ω interpolated piecewise linearly in the table (t_k, ω_k), constant before the first
    /// and after the last point; ω̇ is the slope of the current piece.
    Table {
        /// Knot times, s, strictly increasing.
        t: Vec<f64>,
        /// Spin speed at each knot, rad/s.
        omega: Vec<f64>,
    },
    /// The spin is a degree of freedom driven by a motor.
    Motor(Motor),
}

fn speed(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(AbbError::option(
            name,
            v,
            "must be a finite spin speed >= 0 rad/s",
        ));
    }
    Ok(())
}

impl Spin {
    /// A constant spin ω (rad/s, finite, ≥ 0).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `omega`.
    pub fn constant(omega: f64) -> Result<Spin> {
        speed("omega", omega)?;
        Ok(Spin::Constant { omega })
    }

    /// A linear ramp from `omega_from` to `omega_to` (rad/s, finite, ≥ 0) over `duration`
    /// (s, finite, > 0) starting at `start` (s, finite, ≥ 0), with a finite spin acceleration
    /// and `start + duration > start` in floating point (else the ramp would be lost).
    ///
    /// ```
    /// use abbsim_core::spin::Spin;
    /// let s = Spin::ramp(100.0, 300.0, 2.0, 1.0).unwrap();
    /// assert_eq!(s.omega(2.0), 200.0);
    /// assert_eq!(s.omega_dot(2.0), 100.0);
    /// assert_eq!(s.kinks(), vec![1.0, 3.0]);
    /// assert!(Spin::ramp(100.0, 300.0, -2.0, 0.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the argument.
    pub fn ramp(omega_from: f64, omega_to: f64, duration: f64, start: f64) -> Result<Spin> {
        speed("omega_from", omega_from)?;
        speed("omega_to", omega_to)?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(AbbError::option(
                "duration",
                duration,
                "must be finite and > 0 s",
            ));
        }
        if !(start.is_finite() && start >= 0.0) {
            return Err(AbbError::option(
                "start",
                start,
                "must be finite and >= 0 s",
            ));
        }
        if !(start + duration).is_finite() {
            return Err(AbbError::option(
                "duration",
                duration,
                format!("start + duration overflows (start = {start})"),
            ));
        }
        if start + duration <= start {
            return Err(AbbError::option(
                "start",
                start,
                format!(
                    "the ramp is lost to rounding: start + duration = start for duration = \
                     {duration} s (a start this late cannot resolve the ramp; shift the times)"
                ),
            ));
        }
        let slope = (omega_to - omega_from) / duration;
        if !slope.is_finite() {
            return Err(AbbError::option(
                "duration",
                duration,
                format!(
                    "too short for the speed change {omega_from} -> {omega_to} rad/s: the spin \
                     acceleration overflows"
                ),
            ));
        }
        Ok(Spin::Ramp {
            omega_from,
            omega_to,
            duration,
            start,
        })
    }

    /// A table of spin speeds `omega` (rad/s, finite, ≥ 0) at times `t` (s, finite, ≥ 0,
    /// strictly increasing), interpolated piecewise linearly; at least one point.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `t`, `omega` or the offending entry.
    pub fn table(t: Vec<f64>, omega: Vec<f64>) -> Result<Spin> {
        if t.is_empty() {
            return Err(AbbError::option("t", "[]", "must hold at least one time"));
        }
        if t.len() != omega.len() {
            return Err(AbbError::option(
                "omega",
                format!("length {}", omega.len()),
                format!("must have as many entries as t ({})", t.len()),
            ));
        }
        for (i, &ti) in t.iter().enumerate() {
            if !(ti.is_finite() && ti >= 0.0) {
                return Err(AbbError::option(
                    format!("t[{i}]"),
                    ti,
                    "must be finite and >= 0 s",
                ));
            }
            if i > 0 && ti <= t[i - 1] {
                return Err(AbbError::option(
                    format!("t[{i}]"),
                    ti,
                    format!("must be strictly increasing (previous {})", t[i - 1]),
                ));
            }
        }
        for (i, &w) in omega.iter().enumerate() {
            speed(&format!("omega[{i}]"), w)?;
        }
        for i in 1..t.len() {
            let slope = (omega[i] - omega[i - 1]) / (t[i] - t[i - 1]);
            if !slope.is_finite() {
                return Err(AbbError::option(
                    format!("t[{i}]"),
                    t[i],
                    "too close to the previous time: the spin acceleration overflows",
                ));
            }
        }
        Ok(Spin::Table { t, omega })
    }

    /// A motor with the linear torque curve τ(ω) = `stall_torque` (1 − ω/`omega_no_load`)
    /// (N·m; rad/s), starting at `omega_start` (rad/s) with its armature inertia `inertia`
    /// (kg·m², added to the rotor's polar inertia).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the argument: a stall torque ≤ 0 or a no-load speed
    /// ≤ 0 never drives the rotor up; a start at or above the no-load speed never reaches it
    /// from below (the motor would only brake).
    pub fn motor(
        stall_torque: f64,
        omega_no_load: f64,
        omega_start: f64,
        inertia: f64,
    ) -> Result<Spin> {
        if !(stall_torque.is_finite() && stall_torque > 0.0) {
            return Err(AbbError::option(
                "stall_torque",
                stall_torque,
                "must be finite and > 0 N*m (the motor must be able to start the rotor)",
            ));
        }
        if !(omega_no_load.is_finite() && omega_no_load > 0.0) {
            return Err(AbbError::option(
                "omega_no_load",
                omega_no_load,
                "must be finite and > 0 rad/s (the curve never reaches a positive speed)",
            ));
        }
        speed("omega_start", omega_start)?;
        if omega_start >= omega_no_load {
            return Err(AbbError::option(
                "omega_start",
                omega_start,
                format!(
                    "must be below the no-load speed omega_no_load = {omega_no_load} rad/s \
                     (the motor cannot drive the rotor there)"
                ),
            ));
        }
        if !(inertia.is_finite() && inertia >= 0.0) {
            return Err(AbbError::option(
                "inertia",
                inertia,
                "must be finite and >= 0 kg*m^2",
            ));
        }
        if !(stall_torque / omega_no_load).is_finite() {
            return Err(AbbError::option(
                "omega_no_load",
                omega_no_load,
                "the torque slope stall_torque/omega_no_load overflows",
            ));
        }
        Ok(Spin::Motor(Motor {
            stall_torque,
            omega_no_load,
            omega_start,
            inertia,
        }))
    }

    /// The motor, if the spin is motor-driven.
    pub fn as_motor(&self) -> Option<&Motor> {
        match self {
            Spin::Motor(m) => Some(m),
            _ => None,
        }
    }

    /// The knots (t_k, ω_k) of a prescribed spin (one knot at t = 0 for a constant), empty for
    /// a motor.
    fn knots(&self) -> Vec<(f64, f64)> {
        match self {
            Spin::Constant { omega } => vec![(0.0, *omega)],
            Spin::Ramp {
                omega_from,
                omega_to,
                duration,
                start,
            } => vec![(*start, *omega_from), (start + duration, *omega_to)],
            Spin::Table { t, omega } => t.iter().copied().zip(omega.iter().copied()).collect(),
            Spin::Motor(_) => Vec::new(),
        }
    }

    /// Times (s, > 0, increasing) where ω̇ of a prescribed spin jumps: the knots where the
    /// slope changes (a ramp from ω to the same ω has none). Empty for a motor.
    pub fn kinks(&self) -> Vec<f64> {
        Schedule::new(self).map_or_else(Vec::new, |s| s.kinks())
    }

    /// ω(t), rad/s, of a prescribed spin (continuous); for a motor, its start speed.
    pub fn omega(&self, t: f64) -> f64 {
        match Schedule::new(self) {
            Some(s) => s.omega(s.piece(t), t),
            None => self.as_motor().map_or(f64::NAN, |m| m.omega_start),
        }
    }

    /// ω̇(t), rad/s², of a prescribed spin: the slope of the piece containing t (right limit at
    /// a kink); NaN for a motor (it is a result of the dynamics).
    pub fn omega_dot(&self, t: f64) -> f64 {
        match Schedule::new(self) {
            Some(s) => s.omega_dot(s.piece(t)),
            None => f64::NAN,
        }
    }
}

impl fmt::Display for Spin {
    /// The Python constructor call, e.g. `Spin.ramp(100.0, 300.0, 2.0, start=0.0)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Spin::Constant { omega } => write!(f, "Spin.constant({omega:?})"),
            Spin::Ramp {
                omega_from,
                omega_to,
                duration,
                start,
            } => write!(
                f,
                "Spin.ramp({omega_from:?}, {omega_to:?}, {duration:?}, start={start:?})"
            ),
            Spin::Table { t, omega } => write!(f, "Spin.table({t:?}, {omega:?})"),
            Spin::Motor(m) => write!(
                f,
                "Spin.motor({:?}, {:?}, omega_start={:?}, inertia={:?})",
                m.stall_torque, m.omega_no_load, m.omega_start, m.inertia
            ),
        }
    }
}

/// A prescribed spin as knots with slopes: piece k lies between knot k − 1 and knot k (piece 0
/// before the first knot, piece `len` after the last, both with slope 0).
#[derive(Debug, Clone)]
pub(crate) struct Schedule {
    t: Vec<f64>,
    w: Vec<f64>,
    slope: Vec<f64>,
}

impl Schedule {
    pub(crate) fn new(spin: &Spin) -> Option<Schedule> {
        let k = spin.knots();
        if k.is_empty() {
            return None;
        }
        let t: Vec<f64> = k.iter().map(|p| p.0).collect();
        let w: Vec<f64> = k.iter().map(|p| p.1).collect();
        let mut slope = vec![0.0; t.len() + 1];
        for i in 1..t.len() {
            slope[i] = (w[i] - w[i - 1]) / (t[i] - t[i - 1]);
        }
        Some(Schedule { t, w, slope })
    }

    /// The piece containing t, right-continuous (a knot time belongs to the piece after it).
    pub(crate) fn piece(&self, t: f64) -> usize {
        self.t.partition_point(|&tk| tk <= t)
    }

    /// ω on piece k at time t (the piece's linear formula; continuous across knots).
    pub(crate) fn omega(&self, k: usize, t: f64) -> f64 {
        if k == 0 {
            self.w[0]
        } else if k >= self.t.len() {
            self.w[self.t.len() - 1]
        } else {
            self.w[k - 1] + self.slope[k] * (t - self.t[k - 1])
        }
    }

    pub(crate) fn omega_dot(&self, k: usize) -> f64 {
        self.slope.get(k).copied().unwrap_or(0.0)
    }

    pub(crate) fn kinks(&self) -> Vec<f64> {
        (0..self.t.len())
            .filter(|&i| self.slope[i] != self.slope[i + 1] && self.t[i] > 0.0)
            .map(|i| self.t[i])
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// the rotor's spin terms (Stodola–Green; Jeffcott is the same with α = β ≡ 0)

/// A number with a first derivative (forward mode): `d/dt p_θ` is the derivative part of p_θ
/// evaluated at (q + ε q̇, q̇ + ε q̈, ω + ε ω̇), exactly.
#[derive(Debug, Clone, Copy)]
struct Dual {
    v: f64,
    d: f64,
}

impl Dual {
    fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }
    fn c(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = self.v.sin_cos();
        (Dual::new(s, c * self.d), Dual::new(c, -s * self.d))
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.v * o.d + self.d * o.v)
    }
}

impl Mul<Dual> for f64 {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self * o.v, self * o.d)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

/// One race as the drive torque sees it.
#[derive(Debug, Clone)]
struct RaceTerms {
    first: usize,
    n: usize,
    u: usize,
    v: usize,
    /// (a, b) of the node, if it tilts
    tilt: Option<[usize; 2]>,
    tilt_terms: bool,
    z: f64,
    m: f64,
    r: f64,
}

/// The spin terms of one model: the angular momentum p_θ = ∂T/∂ω conjugate to the rotor angle,
/// the drive torque τ = dp_θ/dt + ∂F/∂ω and the θ row of a motor-driven spin, all read from the
/// model description (rotor matrices, races, imbalance), so they hold for every rotor with the
/// structure below, including a rotor given as matrices.
///
/// # The kinetic energy and dissipation behind p_θ
/// For a rotor whose rows are the Lagrange equations of
///
/// ```text
/// T = ½ wᵀ M w + ω q̇ᵀ E q − ½ ω² qᵀ K2 q + ½ (J_p + I_imb) ω² − ω f1·q̇ + ω² f2·q + T_races
/// F = ½ (q̇ + ωSq)ᵀ C_stat (q̇ + ωSq) + ½ q̇ᵀ C_rot q̇ + ½ Σ D φ̇_i²
/// ```
///
/// (w = q̇ + ω S_f q on the frame pairs, S the rotation generator of every pair that turns
/// with the spin: frame pairs and the nodes' translation and tilt pairs, `(Sq)_u = −q_v`,
/// `(Sq)_v = q_u`; M, E, K2, f1, f2 the model's; J_p the rotor's
/// [`LinearRotor::polar_inertia`](crate::model::LinearRotor::polar_inertia), I_imb the
/// imbalance's), the q rows have gyroscopic matrix E − Eᵀ (plus the frame pairs' 2ωM S_f), the
/// Euler matrix E and centrifugal −K2, and
///
/// ```text
/// p_θ = (S_f q)ᵀ M w + q̇ᵀ E q − ω qᵀ K2 q + (J_p + I_imb) ω − f1·q̇ + 2ω f2·q + Σ_races p_race
/// ∂F/∂ω = (q̇ + ωSq)ᵀ K1' q,     K1' = K1 + C_s S_f  (= C_stat S)
/// ```
///
/// Per race on centre (X, Y) = (u + z b, v − z a), each ball at (X + R c_i, Y + R s_i):
/// `p_ball = m[(X+Rc)(Ẏ + ω(X+Rc) + Rφ̇c) − (Y+Rs)(Ẋ − ω(Y+Rs) − Rφ̇s)]` and, with
/// `tilt_terms`, the tilted-plane m R² terms of docs/spin-euler-terms.md (α, β = the node's
/// a, b). For the built-in rotors this is exactly the p_θ derived with sympy (Stodola–Green,
/// Jeffcott) and the two-plane rotor's (docs/spin-euler-terms.md, "Rigid two-plane").
///
/// [`SpinTerms::from_model`] checks the structure this needs and names what is missing: the
/// polar inertia, a gyroscopic matrix equal to E − Eᵀ (a Lagrangian rotor under a prescribed
/// spin angle), a symmetric K2, a mass that commutes with the frame rotation, circulatory
/// terms of the stationary-damping form C_stat S.
#[derive(Debug, Clone)]
pub struct SpinTerms {
    model: Model,
    /// rotor coordinate → (partner, is_u) in a frame pair
    frame_of: Vec<Option<(usize, bool)>>,
    /// rotor coordinate → (partner, is_u) in a pair that turns with the spin
    spin_of: Vec<Option<(usize, bool)>>,
    /// (i, j, M_ij), i and j frame coordinates
    frame_mass: Vec<(usize, usize, f64)>,
    euler: Vec<(usize, usize, f64)>,
    k2: Vec<(usize, usize, f64)>,
    /// K1' = K1 + C_s S_f
    k1: Vec<(usize, usize, f64)>,
    f1: Vec<(usize, f64)>,
    f2: Vec<(usize, f64)>,
    inertia: f64,
    races: Vec<RaceTerms>,
}

fn nonzero(m: &[f64], nr: usize) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for i in 0..nr {
        for j in 0..nr {
            if m[i * nr + j] != 0.0 {
                out.push((i, j, m[i * nr + j]));
            }
        }
    }
    out
}

fn max_abs(m: &[f64]) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// The ω̇ coefficient ∂R/∂ω̇ of the model's residual at (ω, q, q̇) into `out` (`mass`, `f0`:
/// scratch of ndof², ndof). The residual is linear in ω̇, so this is
/// `(R(ω̇ = s) − R(ω̇ = 0)) / s` with s = 2³⁰: exact but for the rounding of R, which the large
/// s divides away (relative 1e-16 · |R| / (s |∂R/∂ω̇|)); no truncation error.
pub fn omega_dot_coefficient(
    model: &Model,
    omega: f64,
    q: &[f64],
    qd: &[f64],
    mass: &mut [f64],
    f0: &mut [f64],
    out: &mut [f64],
) {
    const S: f64 = (1u64 << 30) as f64;
    let big = SpinState {
        omega,
        omega_dot: S,
    };
    model.mass_force_spin(big, q, qd, mass, out);
    model.mass_force_spin(SpinState::constant(omega), q, qd, mass, f0);
    for (o, f) in out.iter_mut().zip(f0.iter()) {
        *o = (*o - f) / S;
    }
}

/// Relative tolerance of the structural checks (the matrices are built by arithmetic).
const STRUCT_TOL: f64 = 1e-12;

impl SpinTerms {
    /// The terms of any model (see the type docs for the structure they need).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming what is missing or does not have the structure:
    /// `rotor.polar_inertia` (not given), `rotor.euler` (E − Eᵀ differs from the gyroscopic
    /// matrix: not the Lagrange equations of a rotor under a prescribed spin angle, e.g. the
    /// published two-plane form driven about the rotor's own axis), `rotor.stiffness_omega2`
    /// (not symmetric), `rotor.mass` (not symmetric, or coupling a frame pair to other
    /// coordinates, or not commuting with the frame rotation), `rotor.stiffness_omega`
    /// (circulatory terms not of the form C_stat S with a symmetric C_stat), `rotor.nodes`
    /// (a coordinate in two different pairs).
    pub fn from_model(model: &Model) -> Result<Self> {
        let r = model.rotor();
        let nr = r.ndof();
        let inertia = r.polar_inertia.ok_or_else(|| {
            AbbError::option(
                "rotor.polar_inertia",
                "None",
                "the drive torque and a motor-driven spin need the rotor's polar moment of \
                 inertia about the spin axis (LinearRotor::with_polar_inertia)",
            )
        })? + model.imbalance().polar_inertia;
        let at = |i: usize, j: usize| i * nr + j;
        // pairs
        let mut frame_of = vec![None; nr];
        for p in &r.frame_pairs {
            frame_of[p[0]] = Some((p[1], true));
            frame_of[p[1]] = Some((p[0], false));
        }
        let mut spin_of = frame_of.clone();
        for n in &r.nodes {
            for pair in std::iter::once(n.translation).chain(n.tilt) {
                for (k, is_u) in [(0, true), (1, false)] {
                    let (c, partner) = (pair[k], pair[1 - k]);
                    match spin_of[c] {
                        None => spin_of[c] = Some((partner, is_u)),
                        Some(old) if old == (partner, is_u) => {}
                        Some(_) => {
                            return Err(AbbError::option(
                                "rotor.nodes",
                                &n.name,
                                format!(
                                    "coordinate {} is in two different pairs: the rotation \
                                     with the spin is ambiguous",
                                    r.coords[c]
                                ),
                            ));
                        }
                    }
                }
            }
        }
        let s_of = |of: &[Option<(usize, bool)>], i: usize, j: usize| -> f64 {
            // S[i][j]: (Sq)_u = −q_v, (Sq)_v = q_u
            match of[i] {
                Some((partner, is_u)) if partner == j => {
                    if is_u {
                        -1.0
                    } else {
                        1.0
                    }
                }
                _ => 0.0,
            }
        };
        // mass: symmetric, frame coordinates coupled only among themselves, M S_f = S_f M
        let mscale = max_abs(&r.mass).max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let mij = r.mass[at(i, j)];
                let bad_sym = (mij - r.mass[at(j, i)]).abs() > STRUCT_TOL * mscale;
                let bad_cpl = mij != 0.0 && frame_of[i].is_some() != frame_of[j].is_some();
                let mut comm = 0.0;
                for k in 0..nr {
                    comm += r.mass[at(i, k)] * s_of(&frame_of, k, j)
                        - s_of(&frame_of, i, k) * r.mass[at(k, j)];
                }
                if bad_sym || bad_cpl || comm.abs() > STRUCT_TOL * mscale {
                    return Err(AbbError::option(
                        format!("rotor.mass[{i}][{j}]"),
                        mij,
                        "the drive torque needs a symmetric mass matrix that couples the \
                         coordinates of frame pairs only among themselves and commutes with \
                         the frame rotation",
                    ));
                }
            }
        }
        // gyroscopic = E − Eᵀ
        let gscale = max_abs(&r.gyroscopic)
            .max(max_abs(&r.euler))
            .max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let skew = r.euler[at(i, j)] - r.euler[at(j, i)];
                if (skew - r.gyroscopic[at(i, j)]).abs() > STRUCT_TOL * gscale {
                    return Err(AbbError::option(
                        format!("rotor.euler[{i}][{j}]"),
                        r.euler[at(i, j)],
                        format!(
                            "E - E^T = {skew} differs from the gyroscopic matrix C1[{i}][{j}] = \
                             {}: the rotor rows are not the Lagrange equations of a rotor under a \
                             prescribed spin angle, so its drive torque is undefined",
                            r.gyroscopic[at(i, j)]
                        ),
                    ));
                }
            }
        }
        // K2 symmetric
        let kscale = max_abs(&r.stiffness_omega2).max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let (a, b) = (r.stiffness_omega2[at(i, j)], r.stiffness_omega2[at(j, i)]);
                if (a - b).abs() > STRUCT_TOL * kscale {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega2[{i}][{j}]"),
                        a,
                        "must be symmetric (a centrifugal term of the kinetic energy)",
                    ));
                }
            }
        }
        // K1' = K1 + C_s S_f, and C_stat = −K1' S symmetric with K1' zero outside the pairs
        let mut k1 = r.stiffness_omega.clone();
        for i in 0..nr {
            for j in 0..nr {
                let mut acc = 0.0;
                for k in 0..nr {
                    acc += r.damping_stationary[at(i, k)] * s_of(&frame_of, k, j);
                }
                k1[at(i, j)] += acc;
            }
        }
        let cscale = max_abs(&k1).max(f64::MIN_POSITIVE);
        let mut cstat = vec![0.0; nr * nr];
        for i in 0..nr {
            for j in 0..nr {
                if k1[at(i, j)] != 0.0 && spin_of[j].is_none() {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega[{i}][{j}]"),
                        k1[at(i, j)],
                        format!(
                            "a circulatory term on coordinate {}, which is in no pair that turns \
                             with the spin (frame pair or node): its dissipation is undefined",
                            r.coords[j]
                        ),
                    ));
                }
                let mut acc = 0.0;
                for k in 0..nr {
                    acc -= k1[at(i, k)] * s_of(&spin_of, k, j);
                }
                cstat[at(i, j)] = acc;
            }
        }
        for i in 0..nr {
            for j in 0..nr {
                if (cstat[at(i, j)] - cstat[at(j, i)]).abs() > STRUCT_TOL * cscale {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega[{i}][{j}]"),
                        r.stiffness_omega[at(i, j)],
                        "circulatory terms must be those of stationary damping, C_stat S with a \
                         symmetric C_stat (S: the rotation of the pairs)",
                    ));
                }
            }
        }
        let frame_mass = nonzero(&r.mass, nr)
            .into_iter()
            .filter(|&(i, _, _)| frame_of[i].is_some())
            .collect();
        let imb = model.imbalance();
        let vec_nz = |v: &[f64]| -> Vec<(usize, f64)> {
            v.iter()
                .enumerate()
                .filter(|(_, x)| **x != 0.0)
                .map(|(i, x)| (i, *x))
                .collect()
        };
        let races = model
            .races()
            .iter()
            .enumerate()
            .map(|(k, race)| {
                let node = &r.nodes[race.node];
                RaceTerms {
                    first: model.first_ball(k).unwrap_or(nr),
                    n: race.n_balls,
                    u: node.translation[0],
                    v: node.translation[1],
                    tilt: node.tilt,
                    tilt_terms: race.tilt_terms,
                    z: race.axial,
                    m: race.ball_mass,
                    r: race.radius,
                }
            })
            .collect();
        Ok(SpinTerms {
            model: model.clone(),
            frame_of,
            spin_of,
            frame_mass,
            euler: nonzero(&r.euler, nr),
            k2: nonzero(&r.stiffness_omega2, nr),
            k1: nonzero(&k1, nr),
            f1: vec_nz(&imb.omega_dot),
            f2: vec_nz(&imb.omega2),
            inertia,
            races,
        })
    }

    /// Number of generalized coordinates.
    pub fn ndof(&self) -> usize {
        self.model.ndof()
    }

    /// The Euler coupling g(q) (the ω̇ coefficient of each equation of motion, read from the
    /// model's residual: [`omega_dot_coefficient`]) into `g` (allocates its scratch).
    pub fn coupling(&self, q: &[f64], g: &mut [f64]) {
        let d = self.ndof();
        let zero = vec![0.0; d];
        let (mut m, mut f0) = (vec![0.0; d * d], vec![0.0; d]);
        omega_dot_coefficient(&self.model, 0.0, q, &zero, &mut m, &mut f0, g);
    }

    /// p_θ = ∂T/∂ω (kg·m²/s) at (q, q̇, ω) as a dual number (value and time derivative).
    fn p_theta(&self, q: impl Fn(usize) -> Dual, qd: impl Fn(usize) -> Dual, w: Dual) -> Dual {
        let zero = Dual::c(0.0);
        let rot = |of: &[Option<(usize, bool)>], i: usize| match of[i] {
            Some((partner, true)) => -q(partner),
            Some((partner, false)) => q(partner),
            None => zero,
        };
        let mut p = zero;
        for &(i, j, m) in &self.frame_mass {
            p = p + m * (rot(&self.frame_of, i) * (qd(j) + w * rot(&self.frame_of, j)));
        }
        for &(i, j, e) in &self.euler {
            p = p + e * (qd(i) * q(j));
        }
        for &(i, j, k) in &self.k2 {
            p = p - k * (w * (q(i) * q(j)));
        }
        p = p + self.inertia * w;
        for &(i, f) in &self.f1 {
            p = p - f * qd(i);
        }
        for &(i, f) in &self.f2 {
            p = p + (2.0 * f) * (w * q(i));
        }
        for rc in &self.races {
            let (m, r) = (rc.m, rc.r);
            let (mut x, mut y, mut xd, mut yd) = (q(rc.u), q(rc.v), qd(rc.u), qd(rc.v));
            if let (true, Some([a, b])) = (rc.z != 0.0, rc.tilt) {
                x = x + rc.z * q(b);
                y = y - rc.z * q(a);
                xd = xd + rc.z * qd(b);
                yd = yd - rc.z * qd(a);
            }
            let mr2 = m * r * r;
            let tilt = rc.tilt.filter(|_| rc.tilt_terms).map(|[a, b]| {
                let (al, be, ald, bed) = (q(a), q(b), qd(a), qd(b));
                // body-frame tilt rates to first order; the rotation-invariant polar product
                let polar = 0.5 * (ald * be - bed * al);
                (al, be, polar, ald - w * be, bed + w * al, al * al + be * be)
            });
            for i in 0..rc.n {
                let (s, c) = q(rc.first + i).sin_cos();
                let pd = qd(rc.first + i);
                let bx = x + r * c;
                let by = y + r * s;
                p = p + m * (bx * (yd + w * bx + r * (pd * c)) - by * (xd - w * by - r * (pd * s)));
                if let Some((al, be, polar, ox, oy, tilt2)) = tilt {
                    p = p - mr2 * ((be * s + al * c) * (ox * s - oy * c));
                    // ∂/∂ω of mR²[½ω(α̇β − β̇α) + φ̇α̇β − (ω + φ̇)ω(α² + β²)/2]: the ball's
                    // mR²(ω + φ̇)(Ω_z − ω) with its spin part in the rotation-invariant form (B)
                    p = p + mr2 * (polar - 0.5 * (w * tilt2)) - 0.5 * mr2 * ((w + pd) * tilt2);
                }
            }
        }
        p
    }

    /// The drive torque τ = dp_θ/dt + ∂F/∂ω (N·m) needed to impose the spin, at (q, q̇, q̈) and
    /// (ω, ω̇) (no allocation).
    pub fn drive_torque(&self, w: f64, wd: f64, q: &[f64], qd: &[f64], qdd: &[f64]) -> f64 {
        self.torque_with(w, wd, q, qd, |i| qdd[i])
    }

    /// ∂F/∂ω = (q̇ + ωSq)ᵀ K1' q, N·m (the dissipation the spin sees).
    fn dissipation_omega(&self, w: f64, q: &[f64], qd: &[f64]) -> f64 {
        let mut out = 0.0;
        for &(i, j, k) in &self.k1 {
            let sq = match self.spin_of[i] {
                Some((partner, true)) => -q[partner],
                Some((partner, false)) => q[partner],
                None => 0.0,
            };
            out += (qd[i] + w * sq) * (k * q[j]);
        }
        out
    }

    fn torque_with(
        &self,
        w: f64,
        wd: f64,
        q: &[f64],
        qd: &[f64],
        qdd: impl Fn(usize) -> f64,
    ) -> f64 {
        let p = self.p_theta(
            |i| Dual::new(q[i], qd[i]),
            |i| Dual::new(qd[i], qdd(i)),
            Dual::new(w, wd),
        );
        p.d + self.dissipation_omega(w, q, qd)
    }

    /// The θ row of a motor-driven spin: fills `row` with ∂τ/∂q̈ = ∂p_θ/∂q̇ (ndof entries)
    /// and returns (I_θ, rest) with τ = row · q̈ + I_θ ω̇ + rest.
    pub fn torque_row(&self, w: f64, q: &[f64], qd: &[f64], row: &mut [f64]) -> (f64, f64) {
        let rest = self.torque_with(w, 0.0, q, qd, |_| 0.0);
        let i_theta = self.torque_with(w, 1.0, q, qd, |_| 0.0) - rest;
        for (k, v) in row.iter_mut().enumerate() {
            *v = self.torque_with(w, 0.0, q, qd, |i| if i == k { 1.0 } else { 0.0 }) - rest;
        }
        (i_theta, rest)
    }
}

// ---------------------------------------------------------------------------------------------
// the systems the integrators see

/// A built-in rotor model under a prescribed spin ω(t): `M q̈ + N(q, q̇; ω(t)) + ω̇(t) g(q)`.
/// The integrators step onto the kinks of ω̇ ([`MechanicalSystem::breakpoints`]) and select the
/// piece of the schedule for each step ([`MechanicalSystem::begin_step`]).
#[derive(Debug)]
pub struct Scheduled<'a> {
    abb: &'a Model,
    terms: SpinTerms,
    schedule: Schedule,
    kinks: Vec<f64>,
    piece: Cell<Option<usize>>,
}

impl<'a> Scheduled<'a> {
    /// The model `abb` under the prescribed spin `spin` (its spin terms from the model).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `spin` is a motor, or as [`SpinTerms::from_model`].
    pub fn for_model(abb: &'a Model, spin: &Spin) -> Result<Self> {
        let schedule = Schedule::new(spin).ok_or_else(|| {
            AbbError::option("spin", spin, "a motor-driven spin is not a schedule")
        })?;
        let kinks = schedule.kinks();
        Ok(Scheduled {
            abb,
            terms: SpinTerms::from_model(abb)?,
            schedule,
            kinks,
            piece: Cell::new(None),
        })
    }

    fn piece_at(&self, t: f64) -> usize {
        self.piece.get().unwrap_or_else(|| self.schedule.piece(t))
    }

    /// (ω, ω̇) at time t, on the piece selected by the last `begin_step` (or the piece of t).
    pub fn spin_at(&self, t: f64) -> (f64, f64) {
        let k = self.piece_at(t);
        (self.schedule.omega(k, t), self.schedule.omega_dot(k))
    }

    /// (ω, ω̇) reported at an output time: left limit at a kink, right limit at t = 0.
    pub fn spin_output(&self, t: f64) -> (f64, f64) {
        let mut k = self.schedule.piece(t);
        if t > 0.0 && k > 0 && self.schedule.t[k - 1] == t {
            k -= 1;
        }
        (self.schedule.omega(k, t), self.schedule.omega_dot(k))
    }

    /// The rotor's spin terms.
    pub fn terms(&self) -> &SpinTerms {
        &self.terms
    }

    /// The model.
    pub fn abb(&self) -> &Model {
        self.abb
    }
}

impl MechanicalSystem for Scheduled<'_> {
    fn ndof(&self) -> usize {
        self.abb.ndof()
    }

    fn n_balls(&self) -> usize {
        self.abb.n_balls()
    }

    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        let (omega, omega_dot) = self.spin_at(t);
        self.abb
            .mass_force_spin(SpinState { omega, omega_dot }, q, qd, mass, force);
    }

    fn tangents(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let (omega, omega_dot) = self.spin_at(t);
        self.abb
            .tangents_spin(SpinState { omega, omega_dot }, q, qd, qdd, dq, dqd);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.kinks
    }

    fn begin_step(&self, t: f64) {
        self.piece.set(Some(self.schedule.piece(t)));
    }
}

/// The ABB with its spin driven by a motor: coordinates (q, θ), rates (q̇, ω). The rows of q
/// are `M q̈ + N(q, q̇; ω) + g(q) ω̇`, the θ row is `τ(q, q̇, q̈, ω, ω̇) + I_m ω̇ − τ_motor(ω)`
/// (I_m the armature's inertia). Tangents: analytic for the rows of q, their column of ω exact
/// ([`Model::residual_spin_derivatives`]); the θ row by central differences of τ (cheap: τ is
/// an explicit function).
#[derive(Debug)]
pub struct Driven<'a> {
    abb: &'a Model,
    terms: SpinTerms,
    motor: Motor,
    scratch: RefCell<Scratch>,
}

/// Work arrays of [`Driven`] (sizes d² and d for the inner system of d coordinates).
#[derive(Debug)]
struct Scratch {
    m1: Vec<f64>,
    m2: Vec<f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
}

impl<'a> Driven<'a> {
    /// The model `abb` driven by `motor` (the spin terms come from the model).
    ///
    /// # Errors
    /// As [`SpinTerms::from_model`].
    pub fn new(abb: &'a Model, motor: &Motor) -> Result<Self> {
        let terms = SpinTerms::from_model(abb)?;
        let d = terms.ndof();
        let z = |n: usize| vec![0.0; n];
        Ok(Driven {
            abb,
            terms,
            motor: motor.clone(),
            scratch: RefCell::new(Scratch {
                m1: z(d * d),
                m2: z(d * d),
                f1: z(d),
                f2: z(d),
                e1: z(d + 1),
                e2: z(d + 1),
            }),
        })
    }

    /// The rotor's spin terms.
    pub fn terms(&self) -> &SpinTerms {
        &self.terms
    }

    /// The motor.
    pub fn motor(&self) -> &Motor {
        &self.motor
    }

    /// The θ-row residual at (q, q̇, q̈) with ω, ω̇ the last entries of q̇, q̈.
    fn theta_residual(&self, qe: &[f64], qde: &[f64], qdde: &[f64]) -> f64 {
        let d = self.terms.ndof();
        let (w, wd) = (qde[d], qdde[d]);
        self.terms
            .drive_torque(w, wd, &qe[..d], &qde[..d], &qdde[..d])
            + self.motor.inertia * wd
            - self.motor.torque(w)
    }
}

impl MechanicalSystem for Driven<'_> {
    fn ndof(&self) -> usize {
        self.terms.ndof() + 1
    }

    /// The balls are followed by θ: the output helpers see them only after θ is removed.
    fn n_balls(&self) -> usize {
        self.abb.n_balls()
    }

    fn mass_force(&self, _t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        let d = self.terms.ndof();
        let de = d + 1;
        let w = qd[d];
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        // the q block, then spread into the (d+1)² layout
        self.abb
            .mass_force_at(w, &q[..d], &qd[..d], &mut sc.m1, &mut force[..d]);
        mass.fill(0.0);
        for i in 0..d {
            mass[i * de..i * de + d].copy_from_slice(&sc.m1[i * d..(i + 1) * d]);
        }
        // the θ column: the model's ω̇ coefficient (its residual is linear in ω̇)
        omega_dot_coefficient(
            self.abb,
            w,
            &q[..d],
            &qd[..d],
            &mut sc.m2,
            &mut sc.f1,
            &mut sc.f2,
        );
        for i in 0..d {
            mass[i * de + d] = sc.f2[i];
        }
        let f1 = &mut sc.f1;
        let (i_theta, rest) = self.terms.torque_row(w, &q[..d], &qd[..d], f1);
        mass[d * de..d * de + d].copy_from_slice(f1);
        mass[d * de + d] = i_theta + self.motor.inertia;
        force[d] = rest - self.motor.torque(w);
    }

    fn tangents(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let d = self.terms.ndof();
        let de = d + 1;
        let (w, wd) = (qd[d], qdd[d]);
        let mut sc = self.scratch.borrow_mut();
        let Scratch {
            m1,
            m2,
            f1,
            f2,
            e1,
            e2,
        } = &mut *sc;
        let spin = SpinState {
            omega: w,
            omega_dot: wd,
        };
        self.abb
            .tangents_spin(spin, &q[..d], &qd[..d], &qdd[..d], m1, m2);
        dq.fill(0.0);
        dqd.fill(0.0);
        for i in 0..d {
            dq[i * de..i * de + d].copy_from_slice(&m1[i * d..(i + 1) * d]);
            dqd[i * de..i * de + d].copy_from_slice(&m2[i * d..(i + 1) * d]);
        }
        // column ω of the q rows: ∂(M q̈ + N)/∂ω, exact (Model::residual_spin_derivatives)
        self.abb.residual_spin_derivatives(
            spin,
            &q[..d],
            &qd[..d],
            &qdd[..d],
            m1,
            f1,
            f2,
            &mut e1[..d],
        );
        for i in 0..d {
            dqd[i * de + d] = f2[i];
        }
        // row θ by central differences of the explicit torque
        e1.copy_from_slice(q);
        e2.copy_from_slice(qd);
        for j in 0..de {
            let hq = 1e-7 * q[j].abs().max(1e-3);
            e1[j] = q[j] + hq;
            let rp = self.theta_residual(e1, qd, qdd);
            e1[j] = q[j] - hq;
            let rm = self.theta_residual(e1, qd, qdd);
            e1[j] = q[j];
            dq[d * de + j] = (rp - rm) / (2.0 * hq);
            let hv = 1e-7 * qd[j].abs().max(1e-3);
            e2[j] = qd[j] + hv;
            let rp = self.theta_residual(q, e2, qdd);
            e2[j] = qd[j] - hv;
            let rm = self.theta_residual(q, e2, qdd);
            e2[j] = qd[j];
            dqd[d * de + j] = (rp - rm) / (2.0 * hv);
        }
        // the θ row's dependence on q̈ enters through the mass row: ∂(row · q̈)/∂q is included
        // above since theta_residual takes q̈
    }
}

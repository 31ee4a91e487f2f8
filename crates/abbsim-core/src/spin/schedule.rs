//! Spin schedules: a prescribed spin ω(t) (constant, ramp, table; piecewise linear, with its
//! kinks) or a motor torque curve ([`Spin`], [`Motor`]).

use std::fmt;

use crate::error::{AbbError, Result};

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
    pub(super) t: Vec<f64>,
    w: Vec<f64>,
    slope: Vec<f64>,
    /// the spin angle θ at each knot (θ = 0 at t = 0): what anisotropic supports read
    angle: Vec<f64>,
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
        let mut s = Schedule {
            angle: vec![0.0; t.len()],
            t,
            w,
            slope,
        };
        // θ at the knots, integrated piece by piece (ω is linear on each), then shifted so that
        // θ(0) = 0
        for i in 1..s.t.len() {
            s.angle[i] = s.angle[i - 1] + 0.5 * (s.w[i - 1] + s.w[i]) * (s.t[i] - s.t[i - 1]);
        }
        let zero = s.angle(s.piece(0.0), 0.0);
        for a in &mut s.angle {
            *a -= zero;
        }
        Some(s)
    }

    /// The spin angle θ at time t on piece k (θ = 0 at t = 0; θ̇ = ω).
    pub(crate) fn angle(&self, k: usize, t: f64) -> f64 {
        // from the knot that starts piece k (or from t = 0 on the piece of t = 0)
        if k == 0 || k >= self.t.len() {
            let i = if k == 0 { 0 } else { self.t.len() - 1 };
            return self.angle[i] + self.w[i] * (t - self.t[i]);
        }
        let i = k - 1;
        let dt = t - self.t[i];
        self.angle[i] + self.w[i] * dt + 0.5 * self.slope[k] * dt * dt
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

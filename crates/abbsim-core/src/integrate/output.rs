//! The result of a run ([`Solution`], [`Stats`]) and the recorder that fills it at the
//! requested output times.

use crate::eom::PolarState;

use super::RunEnd;

/// Work statistics of a run, with scipy's names where scipy has one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Evaluations of M(q) and N(q, q̇) (one per residual or right-hand side).
    pub nfev: usize,
    /// Evaluations of the tangents ∂R/∂q, ∂R/∂q̇ (generalized-α only).
    pub njev: usize,
    /// LU factorizations (of the iteration matrix for generalized-α; of the mass matrix, one
    /// per right-hand side, for DOP853).
    pub nlu: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error estimate too large, or Newton failure).
    pub rejected: usize,
    /// Newton iterations in all attempted generalized-α steps.
    pub newton_iterations: usize,
    /// Newton failures (each led to a halved step).
    pub newton_failures: usize,
}

/// The result of [`super::simulate`].
///
/// `t[k]` is the k-th output time (s); `q[k]` and `qdot[k]` are the state there, each with
/// `n + 4` entries `(x, y, α, β, φ_1 … φ_n)` in m and rad (rates in m/s and rad/s). The helper
/// methods return one time series each, with `t.len()` values.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Output times, s.
    pub t: Vec<f64>,
    /// Coordinates at each output time: `q[k]` has n + 4 entries.
    pub q: Vec<Vec<f64>>,
    /// Rates at each output time: `qdot[k]` has n + 4 entries.
    pub qdot: Vec<Vec<f64>>,
    /// `true` if the run reached t_end.
    pub success: bool,
    /// What happened, in words.
    pub message: String,
    /// Work statistics.
    pub stats: Stats,
    /// Number of balls n.
    pub n_balls: usize,
    /// Spin speed ω at each output time, rad/s (empty for [`super::simulate_system`]).
    pub omega: Vec<f64>,
    /// Drive torque about the spin axis at each output time, N·m: the torque that imposes a
    /// prescribed spin (the θ equation of `crate::spin`), or the motor's torque τ(ω) for a
    /// motor-driven spin (empty for [`super::simulate_system`]). At a kink of the schedule it
    /// is the left limit (right limit at t = 0). NaN for a prescribed spin of a model without
    /// spin terms (a rotor from matrices without its polar inertia,
    /// [`crate::spin::SpinTerms::from_model`] says what it lacks).
    pub torque: Vec<f64>,
    /// The balls' stick and slip events, in time order: first a
    /// [`crate::friction::EventKind::Start`] per ball with friction (its initial mode), then
    /// every change (empty for a model without friction).
    pub ball_events: Vec<crate::friction::BallEvent>,
}

impl Solution {
    /// Number of output times.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` if there is no output time.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The centroid coordinate x = r cos ψ, m.
    pub fn x(&self) -> Vec<f64> {
        self.q.iter().map(|q| q[0]).collect()
    }

    /// The centroid coordinate y = −r sin ψ, m.
    pub fn y(&self) -> Vec<f64> {
        self.q.iter().map(|q| q[1]).collect()
    }

    /// Radial displacement r = √(x² + y²), m.
    pub fn r(&self) -> Vec<f64> {
        self.q.iter().map(|q| q[0].hypot(q[1])).collect()
    }

    /// ψ = atan2(−y, x), rad, unwrapped along the output (consecutive values differ by less
    /// than π); 0 where r = 0.
    pub fn psi(&self) -> Vec<f64> {
        let raw: Vec<f64> = self
            .q
            .iter()
            .map(|q| {
                if q[0] == 0.0 && q[1] == 0.0 {
                    0.0
                } else {
                    (-q[1]).atan2(q[0])
                }
            })
            .collect();
        unwrap(&raw)
    }

    /// Number of rotor coordinates before the ball angles (4 for the paper's rotor, 2 for the
    /// Jeffcott rotor).
    pub fn rotor_ndof(&self) -> usize {
        self.q
            .first()
            .map_or(4, |q| q.len().saturating_sub(self.n_balls))
    }

    /// Rotation α, rad (zero for a rotor without tilt, such as the Jeffcott rotor).
    pub fn alpha(&self) -> Vec<f64> {
        let tilts = self.rotor_ndof() >= 4;
        self.q
            .iter()
            .map(|q| if tilts { q[2] } else { 0.0 })
            .collect()
    }

    /// Rotation β, rad (zero for a rotor without tilt).
    pub fn beta(&self) -> Vec<f64> {
        let tilts = self.rotor_ndof() >= 4;
        self.q
            .iter()
            .map(|q| if tilts { q[3] } else { 0.0 })
            .collect()
    }

    /// Angle of ball `i` (0-based: `phi(0)` is φ_1), rad, as integrated (never wrapped).
    /// Empty if `i` is not a ball.
    pub fn phi(&self, i: usize) -> Vec<f64> {
        self.q
            .iter()
            .filter_map(|q| q.get(self.rotor_ndof() + i).copied())
            .collect()
    }

    /// The polar state (r, ψ, α, β, φ and rates) at output `k`, or `None` past the end;
    /// ψ is not unwrapped here.
    pub fn polar(&self, k: usize) -> Option<PolarState> {
        Some(PolarState::from_regular(self.q.get(k)?, self.qdot.get(k)?))
    }
}

/// Unwrap a sequence of angles: add multiples of 2π so that steps are within (−π, π].
fn unwrap(a: &[f64]) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut out = Vec::with_capacity(a.len());
    let mut shift = 0.0;
    for (k, &v) in a.iter().enumerate() {
        if k > 0 {
            let d = v - a[k - 1];
            if d > std::f64::consts::PI {
                shift -= tau * ((d + std::f64::consts::PI) / tau).floor().max(1.0);
            } else if d < -std::f64::consts::PI {
                shift += tau * ((-d + std::f64::consts::PI) / tau).floor().max(1.0);
            }
        }
        out.push(v + shift);
    }
    out
}

/// Collects the output: every accepted step, or the requested times by dense output.
pub(crate) struct Recorder<'a> {
    d: usize,
    t_eval: Option<&'a [f64]>,
    next: usize,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    buf: Vec<f64>,
}

impl<'a> Recorder<'a> {
    pub fn new(d: usize, t_eval: Option<&'a [f64]>) -> Self {
        let cap = t_eval.map_or(1024, |t| t.len());
        Recorder {
            d,
            t_eval,
            next: 0,
            t: Vec::with_capacity(cap),
            q: Vec::with_capacity(cap),
            qd: Vec::with_capacity(cap),
            buf: vec![0.0; 2 * d],
        }
    }

    fn push(&mut self, t: f64, y: &[f64]) {
        self.t.push(t);
        self.q.push(y[..self.d].to_vec());
        self.qd.push(y[self.d..2 * self.d].to_vec());
    }

    /// Record the initial state at t0.
    pub fn start(&mut self, t0: f64, y0: &[f64]) {
        match self.t_eval {
            None => self.push(t0, y0),
            Some(te) => {
                while self.next < te.len() && te[self.next] <= t0 {
                    self.push(te[self.next], y0);
                    self.next += 1;
                }
            }
        }
    }

    /// `true` if an output time lies in (t0, t1) strictly inside the step, so that the dense
    /// output is needed.
    pub fn needs_dense(&self, t1: f64) -> bool {
        match self.t_eval {
            None => false,
            Some(te) => self.next < te.len() && te[self.next] < t1,
        }
    }

    /// `true` when the output holds [`super::MAX_OUTPUT_POINTS`] points.
    pub fn full(&self) -> bool {
        self.t.len() >= super::MAX_OUTPUT_POINTS
    }

    /// `true` once every requested output time has been recorded.
    pub fn done(&self) -> bool {
        self.t_eval.is_some_and(|te| self.next >= te.len())
    }

    /// Record the outputs of an accepted step ending at (t1, y1); `dense(t, out)` evaluates
    /// the step's interpolant.
    pub fn step(&mut self, t1: f64, y1: &[f64], dense: &mut dyn FnMut(f64, &mut [f64])) {
        match self.t_eval {
            None => self.push(t1, y1),
            Some(te) => {
                while self.next < te.len() && te[self.next] <= t1 {
                    let t = te[self.next];
                    if t == t1 {
                        self.push(t, y1);
                    } else {
                        let mut b = std::mem::take(&mut self.buf);
                        dense(t, &mut b);
                        self.push(t, &b);
                        self.buf = b;
                    }
                    self.next += 1;
                }
            }
        }
    }

    pub fn finish(self, end: RunEnd, n_balls: usize) -> Solution {
        Solution {
            t: self.t,
            q: self.q,
            qdot: self.qd,
            success: end.success,
            message: end.message,
            stats: end.stats,
            n_balls,
            omega: Vec::new(),
            torque: Vec::new(),
            ball_events: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::unwrap;

    #[test]
    fn unwrap_removes_jumps() {
        let pi = std::f64::consts::PI;
        let a = [3.0, -3.0, -2.0, 3.1, 0.0];
        let u = unwrap(&a);
        for k in 1..u.len() {
            assert!((u[k] - u[k - 1]).abs() <= pi, "{u:?}");
        }
        for k in 0..u.len() {
            let m = (u[k] - a[k]) / (2.0 * pi);
            assert!((m - m.round()).abs() < 1e-12);
        }
    }
}

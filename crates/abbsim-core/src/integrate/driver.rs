//! The step driver shared by the one-step methods: the loop over [0, t_end] with its stop
//! conditions (t_end, last output time, output limit, `max_steps`, cancellation), the step
//! end times of [`Clock`], acceptance and step-size control, dense output and recording.
//!
//! A method implements [`OneStep`]: attempt a step (returning its error estimate), prepare
//! and evaluate the dense output of the step just attempted, accept it. The controller is the
//! same for both methods: accept when `err ≤ 1` (with a fixed step: when the step could be
//! computed), next step `h · min(g, max(0.2, 0.9 · err^(−e)))` with the method's largest
//! growth `g` and exponent `e` (no growth right after a rejection), and after a rejection
//! `h · clamp(0.9 · err^(−e), 0.2, 0.9)`.

use crate::error::{AbbError, Result};
use crate::model::MechanicalSystem;

use super::output::{Recorder, Stats};
use super::{
    Clock, MAX_OUTPUT_POINTS, RunEnd, STEP_FLOOR_ULPS, SimOptions, initial_step, rhs, step_floor,
};

/// Outcome of one attempted step.
pub(crate) enum Attempt {
    /// The step was computed. Its error estimate in the tolerance norm (+∞ if a right-hand
    /// side failed; 0 when no estimate was requested).
    Computed(f64),
    /// The step could not be computed (a Newton failure); the driver halves it.
    Failed {
        iterations: usize,
        residual: f64,
        why: &'static str,
    },
}

/// A one-step method driven by [`run`].
pub(crate) trait OneStep {
    /// Method name, as in the error messages.
    const NAME: &'static str;
    /// Order of the error estimator, for the automatic first step.
    const ESTIMATOR_ORDER: f64;
    /// Exponent e of the controller `0.9 · err^(−e)`.
    const ERR_EXPONENT: f64;
    /// Largest step growth factor.
    const MAX_GROWTH: f64;

    /// Take the initial state `y0 = (q, q̇)` and its derivative `f0 = ẏ(0)`.
    fn start(&mut self, y0: &[f64], f0: &[f64]);

    /// Attempt a step of size `h` from `t` to `t1` (= t + h up to rounding) from the current
    /// state. `estimate`: whether the error estimate is needed (adaptive steps).
    fn attempt<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t: f64,
        t1: f64,
        h: f64,
        estimate: bool,
        o: &SimOptions,
        st: &mut Stats,
    ) -> Attempt;

    /// Prepare the dense output of the step just computed (t → t + h); nothing by default.
    ///
    /// # Errors
    /// [`AbbError::Convergence`] if it cannot be evaluated.
    fn prepare_dense<S: MechanicalSystem>(
        &mut self,
        _sys: &S,
        _t: f64,
        _h: f64,
        _st: &mut Stats,
    ) -> Result<()> {
        Ok(())
    }

    /// Make the end state of the step just computed available to [`OneStep::end_state`].
    fn fill_end_state(&mut self) {}

    /// The end state `(q, q̇)` of the step just computed (after [`OneStep::fill_end_state`]).
    fn end_state(&self) -> &[f64];

    /// The dense output at fraction `s ∈ [0, 1]` of the step of size `h` just computed.
    fn dense(&self, s: f64, h: f64, out: &mut [f64]);

    /// Make the step of size `h` just computed the current state.
    fn accept(&mut self, h: f64);

    /// Make `y = (q, q̇)` the current state (at an event; [`OneStep::restart`] follows).
    fn set_state(&mut self, y: &[f64]);

    /// Restart at a breakpoint `t` of the system (the current state is kept): recompute
    /// what the method carries over from the previous step (the derivative, the acceleration)
    /// with the system's new piece.
    ///
    /// # Errors
    /// [`AbbError::Convergence`] if the right-hand side cannot be evaluated.
    fn restart<S: MechanicalSystem>(&mut self, sys: &S, t: f64, st: &mut Stats) -> Result<()>;

    /// Factor of the step size after a rejection with error estimate `err`.
    #[inline]
    fn reject_factor(err: f64) -> f64 {
        (0.9 * err.powf(-Self::ERR_EXPONENT)).clamp(0.2, 0.9)
    }

    /// The reason reported when a rejection asks for a step below `h_min`.
    fn reject_reason(h_min: f64) -> String;
}

/// [`rhs`] at the initial state, counted in `st`.
///
/// # Errors
/// [`AbbError::Convergence`] if the mass matrix is singular or a value is not finite.
pub(crate) fn initial_rhs<S: MechanicalSystem>(
    sys: &S,
    y0: &[f64],
    f0: &mut [f64],
    lu: &mut [f64],
    piv: &mut [usize],
    st: &mut Stats,
) -> Result<()> {
    st.nfev += 1;
    st.nlu += 1;
    if rhs(sys, 0.0, y0, f0, lu, piv) {
        Ok(())
    } else {
        Err(AbbError::Convergence {
            t: 0.0,
            h: 0.0,
            iterations: 0,
            residual: f64::NAN,
            reason: "singular mass matrix or non-finite forces at the initial state".into(),
        })
    }
}

/// Run the method `m` over [0, t_end] from `y0` (options validated by the caller).
pub(crate) fn run<S: MechanicalSystem, M: OneStep>(
    m: &mut M,
    sys: &S,
    y0: &[f64],
    o: &SimOptions,
    rec: &mut Recorder<'_>,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<RunEnd> {
    let d = sys.ndof();
    let mut st = Stats::default();
    let mut f0 = vec![0.0; 2 * d];
    let mut lu = vec![0.0; d * d];
    let mut piv = vec![0usize; d];
    sys.begin_step(0.0);
    initial_rhs(sys, y0, &mut f0, &mut lu, &mut piv, &mut st)?;
    m.start(y0, &f0);
    rec.start(0.0, y0);

    let t_end = o.t_end;
    let fixed = o.dt;
    let mut h = match (fixed, o.first_step) {
        (Some(dt), _) => dt,
        (None, Some(h)) => h,
        (None, None) => {
            let mut f = |y: &[f64], out: &mut [f64]| {
                st.nfev += 1;
                st.nlu += 1;
                rhs(sys, 0.0, y, out, &mut lu, &mut piv)
            };
            // the heuristic's guess is raised to the step floor: a guess below it (a tiny
            // atol against a zero component) is not a reason to fail; the controller shrinks
            // the step if the error estimate asks for it
            initial_step(y0, &f0, o.rtol, o.atol, M::ESTIMATOR_ORDER, t_end, &mut f)
                .max(step_floor(0.0, t_end))
        }
    }
    .min(o.max_step);
    let h_min = o
        .min_step
        .unwrap_or(fixed.map_or(1e-12 * t_end, |dt| dt / 1024.0));
    let mut t = 0.0;
    let mut just_rejected = false;
    let mut attempts = 0usize;
    let mut clock = Clock::new();
    // breakpoints strictly inside (0, t_end): steps end exactly there
    let bps = sys.breakpoints();
    let mut ib = bps.partition_point(|&b| b <= 0.0);
    // event functions (stick and slip): located on the dense output of each accepted step
    let ne = sys.n_events();
    let mut ev = Events::new(ne, y0.len());
    if ne > 0 {
        sys.events(0.0, y0, &mut ev.g0);
    }
    let (success, message) = loop {
        if t >= t_end {
            break (true, "reached t_end".to_string());
        }
        if rec.done() {
            break (true, format!("reached the last output time (t = {t} s)"));
        }
        if rec.full() {
            break (
                false,
                format!(
                    "output limit of {MAX_OUTPUT_POINTS} points reached at t = {t} s; give t_eval"
                ),
            );
        }
        if attempts >= o.max_steps {
            break (
                false,
                format!(
                    "max_steps = {} reached at t = {t} s (h = {h:e} s)",
                    o.max_steps
                ),
            );
        }
        let floor = step_floor(t, t_end);
        if h.is_nan() || h < floor {
            return Err(AbbError::Convergence {
                t,
                h,
                iterations: 0,
                residual: f64::NAN,
                reason: format!(
                    "{}: the step size underflowed: h = {h:e} s is below {STEP_FLOOR_ULPS} ulp of \
                     max(|t|, t_end) = {floor:e} s (or is NaN); the tolerances or max_step are too \
                     small for this span",
                    M::NAME
                ),
            });
        }
        attempts += 1;
        if attempts.is_multiple_of(256) && cancel() {
            return Err(AbbError::Cancelled);
        }
        let mut t1 = clock.next(t, h);
        if t_end - t1 <= 1e-9 * h {
            t1 = t_end;
        }
        let kink = bps
            .get(ib)
            .copied()
            .filter(|&b| b < t_end && b - t1 <= 1e-9 * h);
        if let Some(b) = kink {
            t1 = b;
        }
        let hs = t1 - t;
        match m.attempt(sys, t, t1, hs, fixed.is_none(), o, &mut st) {
            Attempt::Failed {
                iterations,
                residual,
                why,
            } => {
                st.rejected += 1;
                st.newton_failures += 1;
                just_rejected = true;
                h = 0.5 * hs;
                if h.is_nan() || h < h_min {
                    return Err(AbbError::Convergence {
                        t,
                        h: hs,
                        iterations,
                        residual,
                        reason: format!(
                            "{}: {why}; the step was halved down to min_step = {h_min:e} s",
                            M::NAME
                        ),
                    });
                }
            }
            Attempt::Computed(err) => {
                let ok = if fixed.is_some() {
                    err.is_finite()
                } else {
                    err <= 1.0
                };
                if ok {
                    if ne > 0 {
                        m.fill_end_state();
                        sys.events(t1, m.end_state(), &mut ev.g1);
                        if ev.crossed_at_end() {
                            m.prepare_dense(sys, t, hs, &mut st)?;
                            let (ts, fired) = ev.locate(&*m, sys, t, hs);
                            st.steps += 1;
                            let mm = &*m;
                            rec.step(ts, &ev.y, &mut |tt: f64, out: &mut [f64]| {
                                mm.dense((tt - t) / hs, hs, out)
                            });
                            ev.count(ts, t, M::NAME)?;
                            sys.on_events(ts, &mut ev.y, &fired)?;
                            m.set_state(&ev.y);
                            t = ts;
                            while bps.get(ib).is_some_and(|&b| b <= t) {
                                ib += 1;
                            }
                            clock = Clock::new();
                            sys.begin_step(t);
                            m.restart(sys, t, &mut st)?;
                            sys.events(t, &ev.y, &mut ev.g0);
                            h = match fixed {
                                Some(dt) => dt,
                                None => hs.min(o.max_step),
                            };
                            just_rejected = false;
                            continue;
                        }
                    }
                    if rec.needs_dense(t1) {
                        m.prepare_dense(sys, t, hs, &mut st)?;
                    }
                    st.steps += 1;
                    if ne == 0 {
                        // with events it was filled above, for the event functions
                        m.fill_end_state();
                    }
                    let mm = &*m;
                    rec.step(t1, mm.end_state(), &mut |tt: f64, out: &mut [f64]| {
                        mm.dense((tt - t) / hs, hs, out)
                    });
                    m.accept(hs);
                    clock.advance(t, h);
                    t = t1;
                    let h_nominal = h;
                    h = match fixed {
                        Some(dt) => (2.0 * hs).min(dt),
                        None => {
                            let mut fac = if err == 0.0 {
                                M::MAX_GROWTH
                            } else {
                                (0.9 * err.powf(-M::ERR_EXPONENT)).min(M::MAX_GROWTH)
                            };
                            if just_rejected {
                                fac = fac.min(1.0);
                            }
                            (hs * fac).min(o.max_step)
                        }
                    };
                    if t1 == t_end {
                        // keep the nominal step for the report
                        h = hs;
                    }
                    if kink.is_some() && t1 < t_end {
                        // a step shortened onto a breakpoint: restart on the new piece, with
                        // the step size the controller had before the shortening
                        ib += 1;
                        clock = Clock::new();
                        sys.begin_step(t);
                        m.restart(sys, t, &mut st)?;
                        h = match fixed {
                            Some(dt) => dt,
                            None => h.max(h_nominal.min(h * M::MAX_GROWTH)).min(o.max_step),
                        };
                    }
                    if ne > 0 {
                        std::mem::swap(&mut ev.g0, &mut ev.g1);
                    }
                    just_rejected = false;
                } else {
                    st.rejected += 1;
                    just_rejected = true;
                    h = hs * M::reject_factor(err);
                    if h.is_nan() || h < h_min {
                        return Err(AbbError::Convergence {
                            t,
                            h,
                            iterations: 0,
                            residual: err,
                            reason: M::reject_reason(h_min),
                        });
                    }
                }
            }
        }
    };
    Ok(RunEnd {
        stats: st,
        success,
        message,
    })
}

/// Most events located at one instant before the run is called chattering.
pub(crate) const MAX_EVENTS_AT_ONCE: usize = 64;

/// The event functions at the start and end of a step, and the located event.
struct Events {
    g0: Vec<f64>,
    g1: Vec<f64>,
    g: Vec<f64>,
    /// The state at the located event.
    y: Vec<f64>,
    /// Events in a row at (nearly) the same instant, and that instant.
    at_once: usize,
    t_last: f64,
}

/// Whether event function `k` has fallen from `a` (start) to `b`: from ≥ 0 to < 0 or from
/// > 0 to 0.
#[inline]
fn falls(a: f64, b: f64) -> bool {
    (a >= 0.0 && b < 0.0) || (a > 0.0 && b == 0.0)
}

impl Events {
    fn new(n: usize, ny: usize) -> Self {
        Events {
            g0: vec![0.0; n],
            g1: vec![0.0; n],
            g: vec![0.0; n],
            y: vec![0.0; ny],
            at_once: 0,
            t_last: f64::NEG_INFINITY,
        }
    }

    fn crossed_at_end(&self) -> bool {
        self.g0.iter().zip(&self.g1).any(|(&a, &b)| falls(a, b))
    }

    /// The earliest event of the step t → t + h by bisection on the dense output (to the
    /// resolution of t): its time, with `self.y` the state there (on the side after the
    /// event) and the events that have fallen by then.
    fn locate<S: MechanicalSystem, M: OneStep>(
        &mut self,
        m: &M,
        sys: &S,
        t: f64,
        h: f64,
    ) -> (f64, Vec<bool>) {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        self.g.copy_from_slice(&self.g1);
        let mut g_hi = self.g1.clone();
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let (tl, tm) = (t + lo * h, t + mid * h);
            if mid <= lo || mid >= hi || tm <= tl || tm >= t + hi * h {
                break;
            }
            m.dense(mid, h, &mut self.y);
            sys.events(tm, &self.y, &mut self.g);
            if self.g0.iter().zip(&self.g).any(|(&a, &b)| falls(a, b)) {
                hi = mid;
                g_hi.copy_from_slice(&self.g);
            } else {
                lo = mid;
            }
        }
        if hi >= 1.0 {
            self.y.copy_from_slice(m.end_state());
        } else {
            m.dense(hi, h, &mut self.y);
        }
        let fired = self
            .g0
            .iter()
            .zip(&g_hi)
            .map(|(&a, &b)| falls(a, b))
            .collect();
        let ts = if hi >= 1.0 { t + h } else { t + hi * h };
        (ts, fired)
    }

    /// Count an event at `ts` (the step started at `t`): an error when too many happen at
    /// one instant (stick–slip chatter).
    fn count(&mut self, ts: f64, t: f64, name: &str) -> Result<()> {
        let tol = 64.0 * f64::EPSILON * ts.abs().max(1e-300);
        if ts - self.t_last <= tol || ts - t <= tol {
            self.at_once += 1;
        } else {
            self.at_once = 0;
        }
        self.t_last = ts;
        if self.at_once >= MAX_EVENTS_AT_ONCE {
            return Err(AbbError::Convergence {
                t: ts,
                h: ts - t,
                iterations: self.at_once,
                residual: f64::NAN,
                reason: format!(
                    "{name}: stick–slip chatter: {MAX_EVENTS_AT_ONCE} events at one instant; the \
                     stick and slip conditions of a ball contradict each other there"
                ),
            });
        }
        Ok(())
    }
}

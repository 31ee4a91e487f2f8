//! The generalized-α method (Chung & Hulbert 1993) for `M(t, q) q̈ + N(t, q, q̇) = 0`.
//!
//! # Form and convention
//! We use the form of Arnold & Brüls (2007, Multibody Syst. Dyn. 18:185–202): the equations of
//! motion hold exactly at `t_{n+1}`, and an acceleration-like variable `a` carries the
//! α-weighting:
//!
//! ```text
//! M(q_{n+1}) q̈_{n+1} + N(q_{n+1}, q̇_{n+1}) = 0
//! (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) q̈_{n+1} + α_f q̈_n
//! q_{n+1} = q_n + h q̇_n + h² (½ − β) a_n + h² β a_{n+1}
//! q̇_{n+1} = q̇_n + h (1 − γ) a_n + h γ a_{n+1}
//! ```
//!
//! with `a_0 = q̈_0` from `M(q_0) q̈_0 = −N(q_0, q̇_0)` (a consistent initial acceleration).
//! In this convention α_m and α_f weight the *old* values, as in Chung & Hulbert, whose
//! residual is evaluated at `t_{n+1−α_f}` with accelerations at `n+1−α_m`; for linear systems
//! the two forms are the same algorithm. (Several codes use the complementary weights 1 − α.)
//! The coefficients are in [`galpha_coefficients`]. Why this form: the residual, the tangent
//! and the spin schedule are evaluated at one time `t_{n+1}` and at the state being solved
//! for, so a time-varying spin ω(t) or a configuration-dependent M(q) need no interpolation
//! of forces between steps, and the result at `t_{n+1}` satisfies the equations of motion.
//!
//! # Newton iteration
//! The unknown is `q̈_{n+1}`; `q_{n+1}`, `q̇_{n+1}`, `a_{n+1}` follow linearly, with
//! `∂q/∂q̈ = β' = h² β (1−α_f)/(1−α_m)` and `∂q̇/∂q̈ = γ' = h γ (1−α_f)/(1−α_m)`. The iteration
//! matrix `S = M + γ' ∂R/∂q̇ + β' ∂R/∂q` (analytic tangents) is formed and factored once per
//! step at the predictor `q̈_{n+1} = q̈_n` (a simplified Newton iteration: within a step
//! only the residual is re-evaluated). The iteration has converged when the correction
//! `S⁻¹R`, mapped to (q, q̇) by β', γ', is at most `newton_tol` in the tolerance norm of the
//! module, i.e. the residual is measured in the units of the state it perturbs. It fails if
//! the residual is not finite, if the correction grows (contraction ratio ≥ 1), or after
//! `newton_max_iter` iterations; the step is then halved and retried, down to `min_step`,
//! then [`AbbError::Convergence`] reports t, h, the iterations and the residual norm.
//!
//! # Local error estimate (step-size control)
//! After convergence the step is compared with companions built from the same data:
//!
//! ```text
//! e_q = q_{n+1} − (q_n + h q̇_n + h² (q̈_n / 3 + q̈_{n+1} / 6))
//! e_v = q̇_{n+1} − (q̇_n + h (q̈_n + q̈_{n+1}) / 2) + (h³/12) q⁗
//! q⁗ ≈ 2 [(q̈_{n+1} − q̈_n)/h − (q̈_n − q̈_{n−1})/h_{n−1}] / (h + h_{n−1})
//! ```
//!
//! The companion for q is exact for cubic motions (error O(h⁴)), and the trapezoidal rule
//! with its leading error term `−h³ q⁗/12` is the companion for q̇, so `(e_q, e_v)` is the
//! method's local error to leading order, O(h³) (for ρ∞ = 1 it is exactly the local error of
//! the trapezoidal rule; for ρ∞ < 1 the α-lag of `a` behind `q̈` enters at O(h³) and is
//! included since the companions do not use `a`). The q⁗ term is omitted on the first step.
//! The step is accepted when the RMS norm of `(e_q, e_v)` scaled by
//! `atol + rtol · max(|y_n|, |y_{n+1}|)` is at most 1, and the next step is
//! `h · min(5, max(0.2, 0.9 · err^(−1/3)))` (no growth right after a rejection).
//!
//! # Variable steps
//! `a` lags `q̈` by about `(α_m − α_f) h q⃛`; when the step size changes from h to h', the lag
//! is rescaled, `a ← q̈ + (h'/h)(a − q̈)`, which keeps the method second order on variable
//! steps (without it, a third of the steps were rejected on the ABB).
//!
//! # Dense output
//! Cubic Hermite interpolation between steps: q from (q, q̇) at both ends, q̇ from (q̇, q̈).

use crate::eom::MechanicalSystem;
use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};

use super::output::{Recorder, Stats};
use super::{RunEnd, SimOptions, initial_step, rhs};

/// The four generalized-α coefficients for one ρ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GalphaCoefficients {
    /// α_m = (2ρ∞ − 1)/(ρ∞ + 1): weight of the old algorithmic acceleration.
    pub alpha_m: f64,
    /// α_f = ρ∞/(ρ∞ + 1): weight of the old physical acceleration (force level).
    pub alpha_f: f64,
    /// γ = ½ − α_m + α_f.
    pub gamma: f64,
    /// β = (1 − α_m + α_f)²/4.
    pub beta: f64,
}

/// Chung & Hulbert (1993), eqs. (25) and (17), (20): for the spectral radius ρ∞ ∈ [0, 1] at
/// infinite frequency,
/// `α_m = (2ρ∞ − 1)/(ρ∞ + 1)`, `α_f = ρ∞/(ρ∞ + 1)`, `γ = ½ − α_m + α_f`,
/// `β = ¼ (1 − α_m + α_f)²`, in the convention where α_m, α_f weight the old step (see the
/// module docs). ρ∞ = 1 gives α_m = α_f = ½, γ = ½, β = ¼ (no dissipation, the trapezoidal
/// rule on linear problems); ρ∞ = 0 gives asymptotic annihilation of the highest modes in one
/// step. Second order for every ρ∞ (γ = ½ − α_m + α_f).
pub fn galpha_coefficients(rho_inf: f64) -> GalphaCoefficients {
    let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
    let alpha_f = rho_inf / (rho_inf + 1.0);
    let gamma = 0.5 - alpha_m + alpha_f;
    let beta = 0.25 * (1.0 - alpha_m + alpha_f) * (1.0 - alpha_m + alpha_f);
    GalphaCoefficients {
        alpha_m,
        alpha_f,
        gamma,
        beta,
    }
}

/// Rounding level used in the Newton test: 64 ε times the magnitude of the summed terms.
const ROUNDING: f64 = 64.0 * f64::EPSILON;

enum Outcome {
    Converged,
    Failed {
        iterations: usize,
        residual: f64,
        why: &'static str,
    },
}

/// Allocation-free workspace of one generalized-α integration.
struct Work {
    d: usize,
    q: Vec<f64>,
    v: Vec<f64>,
    qdd: Vec<f64>,
    a: Vec<f64>,
    q1: Vec<f64>,
    v1: Vec<f64>,
    qdd1: Vec<f64>,
    a1: Vec<f64>,
    mass: Vec<f64>,
    force: Vec<f64>,
    kq: Vec<f64>,
    kv: Vec<f64>,
    s: Vec<f64>,
    piv: Vec<usize>,
    res: Vec<f64>,
    /// q̈ at the start of the previous accepted step, and that step's size (0: none yet).
    qdd_prev: Vec<f64>,
    h_prev: f64,
}

impl Work {
    fn new(d: usize) -> Self {
        let z = || vec![0.0; d];
        Work {
            d,
            q: z(),
            v: z(),
            qdd: z(),
            a: z(),
            q1: z(),
            v1: z(),
            qdd1: z(),
            a1: z(),
            mass: vec![0.0; d * d],
            force: z(),
            kq: vec![0.0; d * d],
            kv: vec![0.0; d * d],
            s: vec![0.0; d * d],
            piv: vec![0; d],
            res: z(),
            qdd_prev: z(),
            h_prev: 0.0,
        }
    }

    /// q1, v1, a1 from the current iterate qdd1.
    #[inline]
    fn update(&mut self, h: f64, c: &GalphaCoefficients) {
        let (am, af) = (c.alpha_m, c.alpha_f);
        let inv = 1.0 / (1.0 - am);
        let (hb, hg) = (h * h * c.beta, h * c.gamma);
        let (h2b0, hg0) = (h * h * (0.5 - c.beta), h * (1.0 - c.gamma));
        for i in 0..self.d {
            let a1 = (af * self.qdd[i] + (1.0 - af) * self.qdd1[i] - am * self.a[i]) * inv;
            self.a1[i] = a1;
            self.q1[i] = self.q[i] + h * self.v[i] + h2b0 * self.a[i] + hb * a1;
            self.v1[i] = self.v[i] + hg0 * self.a[i] + hg * a1;
        }
    }

    /// res = M qdd1 + force (mass and force already evaluated at the iterate).
    #[inline]
    fn residual(&mut self) {
        let d = self.d;
        for i in 0..d {
            let mut s = self.force[i];
            let row = &self.mass[i * d..(i + 1) * d];
            for j in 0..d {
                s += row[j] * self.qdd1[j];
            }
            self.res[i] = s;
        }
    }

    fn res_norm(&self) -> f64 {
        self.res.iter().fold(0.0f64, |m, x| m.max(x.abs()))
    }

    /// One Newton-solved step of size h from (t, q, v, qdd, a) into (q1, v1, qdd1, a1).
    fn try_step<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t1: f64,
        h: f64,
        c: &GalphaCoefficients,
        o: &SimOptions,
        st: &mut Stats,
    ) -> Outcome {
        let d = self.d;
        let w = (1.0 - c.alpha_f) / (1.0 - c.alpha_m);
        let bp = h * h * c.beta * w;
        let gp = h * c.gamma * w;
        self.qdd1.copy_from_slice(&self.qdd);
        self.update(h, c);
        sys.mass_force(t1, &self.q1, &self.v1, &mut self.mass, &mut self.force);
        sys.tangents(
            t1,
            &self.q1,
            &self.v1,
            &self.qdd1,
            &mut self.kq,
            &mut self.kv,
        );
        st.nfev += 1;
        st.njev += 1;
        for k in 0..d * d {
            self.s[k] = self.mass[k] + gp * self.kv[k] + bp * self.kq[k];
        }
        st.nlu += 1;
        if !lu_factor(&mut self.s, d, &mut self.piv) {
            self.residual();
            return Outcome::Failed {
                iterations: 0,
                residual: self.res_norm(),
                why: "singular iteration matrix",
            };
        }
        self.residual();
        let mut prev = f64::INFINITY;
        for it in 1..=o.newton_max_iter {
            if !self.res.iter().all(|x| x.is_finite()) {
                return Outcome::Failed {
                    iterations: it - 1,
                    residual: self.res_norm(),
                    why: "non-finite residual",
                };
            }
            // correction Δ = −S⁻¹ R, stored in res
            lu_solve(&self.s, d, &self.piv, &mut self.res);
            let mut sum = 0.0;
            let (h2b0, hg0) = (h * h * (0.5 - c.beta), h * (1.0 - c.gamma));
            let (hb, hg) = (h * h * c.beta, h * c.gamma);
            let inv_tol = 1.0 / o.newton_tol;
            for i in 0..d {
                let dl = -self.res[i];
                // the tolerance scale plus the rounding level of the update formulas, so that
                // an iteration that has reached rounding noise counts as converged
                let na = (c.alpha_f * self.qdd[i]).abs()
                    + ((1.0 - c.alpha_f) * self.qdd1[i]).abs()
                    + (c.alpha_m * self.a[i]).abs();
                let na = na / (1.0 - c.alpha_m) + self.a1[i].abs();
                let nq = ROUNDING
                    * (self.q[i].abs()
                        + (h * self.v[i]).abs()
                        + (h2b0 * self.a[i]).abs()
                        + hb * na);
                let nv = ROUNDING * (self.v[i].abs() + (hg0 * self.a[i]).abs() + hg.abs() * na);
                let sq = o.atol + o.rtol * self.q[i].abs().max(self.q1[i].abs()) + nq * inv_tol;
                let sv = o.atol + o.rtol * self.v[i].abs().max(self.v1[i].abs()) + nv * inv_tol;
                let (eq, ev) = (bp * dl / sq, gp * dl / sv);
                sum += eq * eq + ev * ev;
                self.qdd1[i] += dl;
            }
            let inc = (sum / (2 * d) as f64).sqrt();
            st.newton_iterations += 1;
            self.update(h, c);
            if inc <= o.newton_tol {
                return Outcome::Converged;
            }
            if inc >= prev || inc.is_nan() || it == o.newton_max_iter {
                // residual at the last iterate, for the report
                sys.mass_force(t1, &self.q1, &self.v1, &mut self.mass, &mut self.force);
                st.nfev += 1;
                self.residual();
                return Outcome::Failed {
                    iterations: it,
                    residual: self.res_norm(),
                    why: if it == o.newton_max_iter {
                        "Newton iteration cap reached"
                    } else {
                        "Newton iteration diverges"
                    },
                };
            }
            prev = inc;
            sys.mass_force(t1, &self.q1, &self.v1, &mut self.mass, &mut self.force);
            st.nfev += 1;
            self.residual();
        }
        Outcome::Failed {
            iterations: o.newton_max_iter,
            residual: self.res_norm(),
            why: "Newton iteration cap reached",
        }
    }

    /// The local error estimate of the module docs, in the tolerance norm.
    fn error(&self, h: f64, o: &SimOptions) -> f64 {
        let d = self.d;
        let mut sum = 0.0;
        let h2 = h * h;
        let hp = self.h_prev;
        // h³/12 times the divided-difference estimate of the fourth derivative of q
        let c4 = if hp > 0.0 {
            h * h * h / 12.0 * 2.0 / (h + hp)
        } else {
            0.0
        };
        for i in 0..d {
            let eq = self.q1[i]
                - (self.q[i] + h * self.v[i] + h2 * (self.qdd[i] / 3.0 + self.qdd1[i] / 6.0));
            let q4 = if hp > 0.0 {
                (self.qdd1[i] - self.qdd[i]) / h - (self.qdd[i] - self.qdd_prev[i]) / hp
            } else {
                0.0
            };
            let ev = self.v1[i] - (self.v[i] + 0.5 * h * (self.qdd[i] + self.qdd1[i])) + c4 * q4;
            let sq = o.atol + o.rtol * self.q[i].abs().max(self.q1[i].abs());
            let sv = o.atol + o.rtol * self.v[i].abs().max(self.v1[i].abs());
            sum += (eq / sq) * (eq / sq) + (ev / sv) * (ev / sv);
        }
        (sum / (2 * d) as f64).sqrt()
    }

    /// Cubic Hermite interpolant at fraction s of the step h into out = (q, q̇).
    fn dense(&self, s: f64, h: f64, out: &mut [f64]) {
        let d = self.d;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        for i in 0..d {
            out[i] =
                h00 * self.q[i] + h10 * h * self.v[i] + h01 * self.q1[i] + h11 * h * self.v1[i];
            out[d + i] =
                h00 * self.v[i] + h10 * h * self.qdd[i] + h01 * self.v1[i] + h11 * h * self.qdd1[i];
        }
    }

    /// Rescale the algorithmic acceleration for a change of step size from `h_old` to
    /// `h_new`: `a` lags `q̈` by `(α_m − α_f) h q⃛` to leading order, so keeping `a` fixed
    /// while h changes would leave an O(h²) error in the next step. We keep the lag
    /// proportional to h: `a ← q̈ + (h_new/h_old)(a − q̈)`.
    fn rescale(&mut self, h_old: f64, h_new: f64) {
        if h_old > 0.0 && h_new != h_old {
            let r = h_new / h_old;
            for i in 0..self.d {
                self.a[i] = self.qdd[i] + r * (self.a[i] - self.qdd[i]);
            }
        }
    }

    fn accept(&mut self, h: f64) {
        self.qdd_prev.copy_from_slice(&self.qdd);
        self.h_prev = h;
        std::mem::swap(&mut self.q, &mut self.q1);
        std::mem::swap(&mut self.v, &mut self.v1);
        std::mem::swap(&mut self.qdd, &mut self.qdd1);
        std::mem::swap(&mut self.a, &mut self.a1);
    }
}

/// Run generalized-α over [0, t_end] (options validated by the caller).
pub(crate) fn integrate<S: MechanicalSystem>(
    sys: &S,
    y0: &[f64],
    o: &SimOptions,
    rec: &mut Recorder<'_>,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<RunEnd> {
    let d = sys.ndof();
    let c = galpha_coefficients(o.rho_inf);
    let mut st = Stats::default();
    let mut w = Work::new(d);
    w.q.copy_from_slice(&y0[..d]);
    w.v.copy_from_slice(&y0[d..]);
    // consistent initial acceleration M(q0) q̈0 = −N(q0, q̇0)
    let mut f0 = vec![0.0; 2 * d];
    let mut lu = vec![0.0; d * d];
    let mut piv = vec![0usize; d];
    st.nfev += 1;
    st.nlu += 1;
    if !rhs(sys, 0.0, y0, &mut f0, &mut lu, &mut piv) {
        return Err(AbbError::Convergence {
            t: 0.0,
            h: 0.0,
            iterations: 0,
            residual: f64::NAN,
            reason: "singular mass matrix or non-finite forces at the initial state".into(),
        });
    }
    w.qdd.copy_from_slice(&f0[d..]);
    w.a.copy_from_slice(&f0[d..]);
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
            initial_step(y0, &f0, o.rtol, o.atol, 2.0, t_end, &mut f)
        }
    }
    .min(o.max_step);
    let h_min = o
        .min_step
        .unwrap_or(fixed.map_or(1e-12 * t_end, |dt| dt / 1024.0));
    let mut t = 0.0;
    let mut just_rejected = false;
    let mut attempts = 0usize;
    let mut clock = super::Clock::new();
    let mut y1 = vec![0.0; 2 * d];
    // step size that produced the current `a` (the initial a = q̈ has no lag)
    let mut h_acc = 0.0;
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
                    "output limit of {} points reached at t = {t} s; give t_eval",
                    super::MAX_OUTPUT_POINTS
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
        attempts += 1;
        if attempts.is_multiple_of(256) && cancel() {
            return Err(AbbError::Cancelled);
        }
        let mut t1 = clock.next(t, h);
        if t_end - t1 <= 1e-9 * h {
            t1 = t_end;
        }
        let hs = t1 - t;
        w.rescale(h_acc, hs);
        if h_acc > 0.0 {
            h_acc = hs;
        }
        match w.try_step(sys, t1, hs, &c, o, &mut st) {
            Outcome::Failed {
                iterations,
                residual,
                why,
            } => {
                st.rejected += 1;
                st.newton_failures += 1;
                just_rejected = true;
                h = 0.5 * hs;
                if h < h_min {
                    return Err(AbbError::Convergence {
                        t,
                        h: hs,
                        iterations,
                        residual,
                        reason: format!(
                            "generalized-alpha: {why}; the step was halved down to min_step = {h_min:e} s"
                        ),
                    });
                }
            }
            Outcome::Converged => {
                let err = if fixed.is_some() { 0.0 } else { w.error(hs, o) };
                if err <= 1.0 {
                    st.steps += 1;
                    if rec.needs_dense(t1) {
                        let mut dense = |tt: f64, out: &mut [f64]| w.dense((tt - t) / hs, hs, out);
                        let (yq, yv) = y1.split_at_mut(d);
                        yq.copy_from_slice(&w.q1);
                        yv.copy_from_slice(&w.v1);
                        rec.step(t1, &y1, &mut dense);
                    } else {
                        let (yq, yv) = y1.split_at_mut(d);
                        yq.copy_from_slice(&w.q1);
                        yv.copy_from_slice(&w.v1);
                        rec.step(t1, &y1, &mut |_, _| {});
                    }
                    w.accept(hs);
                    h_acc = hs;
                    clock.advance(t, h);
                    t = t1;
                    h = match fixed {
                        Some(dt) => (2.0 * hs).min(dt),
                        None => {
                            let mut fac = if err == 0.0 {
                                5.0
                            } else {
                                (0.9 * err.powf(-1.0 / 3.0)).min(5.0)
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
                    just_rejected = false;
                } else {
                    st.rejected += 1;
                    just_rejected = true;
                    h = hs * (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 0.9);
                    if h < h_min {
                        return Err(AbbError::Convergence {
                            t,
                            h,
                            iterations: 0,
                            residual: err,
                            reason: format!(
                                "generalized-alpha: the error estimate requires a step below min_step = {h_min:e} s"
                            ),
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

/// A generalized-α integrator advanced one fixed step at a time (no error control): for
/// benchmarks, order studies and the amplification matrix. [`super::simulate`] is the
/// user-facing entry point.
///
/// ```
/// use abbsim_core::eom::Abb;
/// use abbsim_core::integrate::{galpha::Stepper, paper_initial_state, SimOptions};
/// use abbsim_core::Params;
/// let p = Params::paper();
/// let mut s = Stepper::new(Abb::new(&p), &paper_initial_state(&p), &SimOptions::new(1.0)).unwrap();
/// s.step(1e-5).unwrap();
/// assert!((s.t() - 1e-5).abs() < 1e-18);
/// ```
pub struct Stepper<S: MechanicalSystem> {
    sys: S,
    w: Work,
    c: GalphaCoefficients,
    o: SimOptions,
    t: f64,
    h_acc: f64,
    stats: Stats,
}

impl<S: MechanicalSystem> Stepper<S> {
    /// Start at t = 0 from `y0 = (q, q̇)` (2·ndof values) with the consistent initial
    /// acceleration; `o` supplies ρ∞, rtol/atol (for the Newton test) and the Newton cap.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `y0` has the wrong length or is not finite, or ρ∞ is
    /// outside [0, 1]; [`AbbError::Convergence`] if the mass matrix is singular at y0.
    pub fn new(sys: S, y0: &[f64], o: &SimOptions) -> Result<Self> {
        let d = sys.ndof();
        super::validate(
            &SimOptions {
                t_eval: None,
                dt: None,
                ..o.clone()
            },
            y0,
            d,
        )?;
        let mut w = Work::new(d);
        let mut st = Stats::default();
        w.q.copy_from_slice(&y0[..d]);
        w.v.copy_from_slice(&y0[d..]);
        let mut f0 = vec![0.0; 2 * d];
        let mut lu = vec![0.0; d * d];
        let mut piv = vec![0usize; d];
        st.nfev += 1;
        st.nlu += 1;
        if !rhs(&sys, 0.0, y0, &mut f0, &mut lu, &mut piv) {
            return Err(AbbError::Convergence {
                t: 0.0,
                h: 0.0,
                iterations: 0,
                residual: f64::NAN,
                reason: "singular mass matrix or non-finite forces at the initial state".into(),
            });
        }
        w.qdd.copy_from_slice(&f0[d..]);
        w.a.copy_from_slice(&f0[d..]);
        Ok(Stepper {
            sys,
            w,
            c: galpha_coefficients(o.rho_inf),
            o: o.clone(),
            t: 0.0,
            h_acc: 0.0,
            stats: st,
        })
    }

    /// Advance by one step of size `h` (s).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a non-positive or non-finite h;
    /// [`AbbError::Convergence`] if the Newton iteration fails (the state is unchanged).
    pub fn step(&mut self, h: f64) -> Result<()> {
        if !(h.is_finite() && h > 0.0) {
            return Err(AbbError::option("h", h, "must be finite and > 0"));
        }
        let a_saved = if self.h_acc > 0.0 && self.h_acc != h {
            Some(self.w.a.clone())
        } else {
            None
        };
        self.w.rescale(self.h_acc, h);
        let t1 = self.t + h;
        match self
            .w
            .try_step(&self.sys, t1, h, &self.c, &self.o, &mut self.stats)
        {
            Outcome::Converged => {
                self.w.accept(h);
                self.t = t1;
                self.h_acc = h;
                self.stats.steps += 1;
                Ok(())
            }
            Outcome::Failed {
                iterations,
                residual,
                why,
            } => {
                if let Some(a) = a_saved {
                    self.w.a = a;
                }
                self.stats.rejected += 1;
                self.stats.newton_failures += 1;
                Err(AbbError::Convergence {
                    t: self.t,
                    h,
                    iterations,
                    residual,
                    reason: format!("generalized-alpha: {why}"),
                })
            }
        }
    }

    /// Time reached, s.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Coordinates q at [`Stepper::t`].
    pub fn q(&self) -> &[f64] {
        &self.w.q
    }
    /// Rates q̇.
    pub fn qdot(&self) -> &[f64] {
        &self.w.v
    }
    /// Physical accelerations q̈ (satisfying the equations of motion).
    pub fn qddot(&self) -> &[f64] {
        &self.w.qdd
    }
    /// The algorithmic acceleration a of the method.
    pub fn accel_alg(&self) -> &[f64] {
        &self.w.a
    }
    /// Work statistics so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Overwrite the method's state (q, q̇, q̈, a), each ndof values, e.g. to measure the
    /// amplification matrix column by column. `h_prev` is the step size that produced `a`
    /// (0 if `a` has no lag, as after the start).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if a slice has the wrong length.
    pub fn set_state(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        qddot: &[f64],
        a: &[f64],
        h_prev: f64,
    ) -> Result<()> {
        let d = self.w.d;
        for (name, v) in [("q", q), ("qdot", qdot), ("qddot", qddot), ("a", a)] {
            if v.len() != d {
                return Err(AbbError::option(
                    name,
                    format!("length {}", v.len()),
                    format!("must have ndof = {d} entries"),
                ));
            }
        }
        self.w.q.copy_from_slice(q);
        self.w.v.copy_from_slice(qdot);
        self.w.qdd.copy_from_slice(qddot);
        self.w.a.copy_from_slice(a);
        self.h_acc = h_prev;
        Ok(())
    }
}

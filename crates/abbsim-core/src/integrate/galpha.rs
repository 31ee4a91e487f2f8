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

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::MechanicalSystem;

use super::SimOptions;
use super::driver::{Attempt, OneStep, initial_rhs};
use super::output::Stats;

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

    /// One Newton-solved step of size h from (t, q, v, qdd, a) into (q1, v1, qdd1, a1);
    /// `Computed(0.0)` when it converged (no error estimate yet).
    fn try_step<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t1: f64,
        h: f64,
        c: &GalphaCoefficients,
        o: &SimOptions,
        st: &mut Stats,
    ) -> Attempt {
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
            return Attempt::Failed {
                iterations: 0,
                residual: self.res_norm(),
                why: "singular iteration matrix",
            };
        }
        self.residual();
        let mut prev = f64::INFINITY;
        for it in 1..=o.newton_max_iter {
            if !self.res.iter().all(|x| x.is_finite()) {
                return Attempt::Failed {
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
                return Attempt::Computed(0.0);
            }
            if inc >= prev || inc.is_nan() || it == o.newton_max_iter {
                // residual at the last iterate, for the report
                sys.mass_force(t1, &self.q1, &self.v1, &mut self.mass, &mut self.force);
                st.nfev += 1;
                self.residual();
                return Attempt::Failed {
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
        Attempt::Failed {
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

/// Generalized-α as a one-step method: the workspace, the coefficients, the size of the step
/// that produced the current `a` (0: the initial a = q̈ has no lag) and the end state
/// `(q1, q̇1)` stacked for the recorder.
pub(crate) struct Galpha {
    w: Work,
    c: GalphaCoefficients,
    h_acc: f64,
    y1: Vec<f64>,
}

impl Galpha {
    pub(crate) fn new(d: usize, rho_inf: f64) -> Self {
        Galpha {
            w: Work::new(d),
            c: galpha_coefficients(rho_inf),
            h_acc: 0.0,
            y1: vec![0.0; 2 * d],
        }
    }
}

impl OneStep for Galpha {
    const NAME: &'static str = "generalized-alpha";
    const ESTIMATOR_ORDER: f64 = 2.0;
    const ERR_EXPONENT: f64 = 1.0 / 3.0;
    const MAX_GROWTH: f64 = 5.0;

    /// q, q̇ from y0 and the consistent initial acceleration q̈0 = a0 from f0.
    fn start(&mut self, y0: &[f64], f0: &[f64]) {
        let d = self.w.d;
        self.w.q.copy_from_slice(&y0[..d]);
        self.w.v.copy_from_slice(&y0[d..]);
        self.w.qdd.copy_from_slice(&f0[d..]);
        self.w.a.copy_from_slice(&f0[d..]);
        self.h_acc = 0.0;
    }

    /// Rescales `a` for the step size h (see [`Work::rescale`]), then solves the step.
    #[inline]
    fn attempt<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        _t: f64,
        t1: f64,
        h: f64,
        estimate: bool,
        o: &SimOptions,
        st: &mut Stats,
    ) -> Attempt {
        self.w.rescale(self.h_acc, h);
        if self.h_acc > 0.0 {
            self.h_acc = h;
        }
        match self.w.try_step(sys, t1, h, &self.c, o, st) {
            Attempt::Computed(_) if estimate => Attempt::Computed(self.w.error(h, o)),
            outcome => outcome,
        }
    }

    fn fill_end_state(&mut self) {
        let (yq, yv) = self.y1.split_at_mut(self.w.d);
        yq.copy_from_slice(&self.w.q1);
        yv.copy_from_slice(&self.w.v1);
    }

    fn end_state(&self) -> &[f64] {
        &self.y1
    }

    /// Cubic Hermite interpolant at fraction s of the step h into out = (q, q̇).
    fn dense(&self, s: f64, h: f64, out: &mut [f64]) {
        let (w, d) = (&self.w, self.w.d);
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        for i in 0..d {
            // a coordinate held fixed over the step (a stuck ball) stays exactly fixed: the
            // basis sum h00 + h01 = 1 is not exact in floating point
            if w.q1[i] == w.q[i] && w.v[i] == 0.0 && w.v1[i] == 0.0 {
                out[i] = w.q[i];
                out[d + i] = h10 * h * w.qdd[i] + h11 * h * w.qdd1[i];
                continue;
            }
            out[i] = h00 * w.q[i] + h10 * h * w.v[i] + h01 * w.q1[i] + h11 * h * w.v1[i];
            out[d + i] = h00 * w.v[i] + h10 * h * w.qdd[i] + h01 * w.v1[i] + h11 * h * w.qdd1[i];
        }
    }

    fn accept(&mut self, h: f64) {
        self.w.accept(h);
        self.h_acc = h;
    }

    fn set_state(&mut self, y: &[f64]) {
        let d = self.w.d;
        self.w.q.copy_from_slice(&y[..d]);
        self.w.v.copy_from_slice(&y[d..]);
    }

    /// A consistent acceleration q̈ = a on the system's new piece, as at t = 0, and no
    /// history for the error estimate.
    fn restart<S: MechanicalSystem>(&mut self, sys: &S, t: f64, st: &mut Stats) -> Result<()> {
        let d = self.w.d;
        self.y1[..d].copy_from_slice(&self.w.q);
        self.y1[d..].copy_from_slice(&self.w.v);
        let mut f = vec![0.0; 2 * d];
        st.nfev += 1;
        st.nlu += 1;
        if !super::rhs(sys, t, &self.y1, &mut f, &mut self.w.mass, &mut self.w.piv) {
            return Err(AbbError::Convergence {
                t,
                h: 0.0,
                iterations: 0,
                residual: f64::NAN,
                reason: "generalized-alpha: singular mass matrix or non-finite forces at a \
                         breakpoint"
                    .into(),
            });
        }
        self.w.qdd.copy_from_slice(&f[d..]);
        self.w.a.copy_from_slice(&f[d..]);
        self.w.h_prev = 0.0;
        self.h_acc = 0.0;
        Ok(())
    }

    fn reject_reason(h_min: f64) -> String {
        format!(
            "generalized-alpha: the error estimate requires a step below min_step = {h_min:e} s"
        )
    }
}

/// A generalized-α integrator advanced one fixed step at a time (no error control): for
/// benchmarks, order studies and the amplification matrix. [`super::simulate`] is the
/// user-facing entry point.
///
/// ```
/// use abbsim_core::integrate::{galpha::Stepper, paper_initial_state, SimOptions};
/// use abbsim_core::{Model, Params};
/// let m = Model::new(&Params::paper());
/// let y0 = paper_initial_state(&m);
/// let mut s = Stepper::new(m, &y0, &SimOptions::new(1.0)).unwrap();
/// s.step(1e-5).unwrap();
/// assert!((s.t() - 1e-5).abs() < 1e-18);
/// ```
pub struct Stepper<S: MechanicalSystem> {
    sys: S,
    m: Galpha,
    o: SimOptions,
    t: f64,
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
        let mut st = Stats::default();
        let mut f0 = vec![0.0; 2 * d];
        let mut lu = vec![0.0; d * d];
        let mut piv = vec![0usize; d];
        initial_rhs(&sys, y0, &mut f0, &mut lu, &mut piv, &mut st)?;
        let mut m = Galpha::new(d, o.rho_inf);
        m.start(y0, &f0);
        Ok(Stepper {
            sys,
            m,
            o: o.clone(),
            t: 0.0,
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
        let h_acc = self.m.h_acc;
        let a_saved = if h_acc > 0.0 && h_acc != h {
            Some(self.m.w.a.clone())
        } else {
            None
        };
        let t1 = self.t + h;
        match self
            .m
            .attempt(&self.sys, self.t, t1, h, false, &self.o, &mut self.stats)
        {
            Attempt::Computed(_) => {
                self.m.accept(h);
                self.t = t1;
                self.stats.steps += 1;
                Ok(())
            }
            Attempt::Failed {
                iterations,
                residual,
                why,
            } => {
                if let Some(a) = a_saved {
                    self.m.w.a = a;
                }
                self.m.h_acc = h_acc;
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
        &self.m.w.q
    }
    /// Rates q̇.
    pub fn qdot(&self) -> &[f64] {
        &self.m.w.v
    }
    /// Physical accelerations q̈ (satisfying the equations of motion).
    pub fn qddot(&self) -> &[f64] {
        &self.m.w.qdd
    }
    /// The algorithmic acceleration a of the method.
    pub fn accel_alg(&self) -> &[f64] {
        &self.m.w.a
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
        let d = self.m.w.d;
        for (name, v) in [("q", q), ("qdot", qdot), ("qddot", qddot), ("a", a)] {
            if v.len() != d {
                return Err(AbbError::option(
                    name,
                    format!("length {}", v.len()),
                    format!("must have ndof = {d} entries"),
                ));
            }
        }
        self.m.w.q.copy_from_slice(q);
        self.m.w.v.copy_from_slice(qdot);
        self.m.w.qdd.copy_from_slice(qddot);
        self.m.w.a.copy_from_slice(a);
        self.m.h_acc = h_prev;
        Ok(())
    }
}

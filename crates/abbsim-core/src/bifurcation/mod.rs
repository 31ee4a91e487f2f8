//! # Equilibrium branches of the balancer (issue 13, item 2)
//!
//! The model layer's equations `M(q) q̈ + N(q, q̇) = 0` seen by the generic continuation engine
//! ([`crate::continuation`]) as a first-order system in a scaled state
//!
//! ```text
//! y = (q_s, v_s),   F(y, s) = (v_s, a_s(q, q̇; λ)),   q̈ = −M⁻¹N (the model's accelerations),
//! ```
//!
//! so that its equilibria F = 0 are exactly the balancer's equilibria (q̇ = q̈ = 0, N(q, 0) = 0)
//! and **F_y is the full first-order state matrix** `[[0, I], [−M⁻¹K, −M⁻¹C]]` of
//! [`crate::linearize`] at every solution. The engine's stability count and Hopf test therefore
//! see the 2·ndof spectrum (Hopf points live there, not in ∂N/∂q alone).
//!
//! * **Families** ([`ModelFamily`]): the model at λ is that of the description given — a
//!   parameter set ([`Params`], a [`Param`]: `equilibrium_branch(&p, Param::OmegaRatio, …)`) or a
//!   system of one's own ([`crate::system::System`], a named [`crate::system::Quantity`]:
//!   `equilibrium_branch(&sys, Quantity::Omega, …)`, continuous quantities only) — with the
//!   parameter set to λ; results carry the parameter's key.
//! * **Scaling** (a constant linear change of variables, fixed at the description given):
//!   lengths in units of the race radius R (the rotor coordinates that are a node's
//!   translation), angles unchanged, time in units of 1/ω0 (a parameter set: its R and ω0; a
//!   system: [`crate::model::Scales::of`], the pitch radius of its first race with balls and its
//!   rotor's lowest natural frequency); the parameter in units of its value in that description
//!   (ratios and matrix scale factors unscaled). Eigenvalues of F_y are λ/ω0; frequencies are
//!   returned in rad/s.
//! * **Jacobians** (exact at every point, not only at solutions): with q̈ = −M⁻¹N,
//!   ∂q̈/∂q = −M⁻¹ ∂R/∂q, ∂q̈/∂q̇ = −M⁻¹ ∂R/∂q̇ (the model's analytic `tangents` at (q, q̇, q̈))
//!   and ∂q̈/∂λ = −M⁻¹ ∂R/∂λ ([`ModelFamily::residual_derivative`]: exact in ω, central
//!   differences otherwise, documented with each family), R = M q̈ + N.
//! * **Structural zeros** (ERRATA 9): along the balanced state every race with n_k ≥ 3 balls
//!   contributes the n_k − 2 simple zero eigenvalues of its one-parameter families (the rule of
//!   [`crate::stability`] at ω ≠ 0, D > 0, balls not collinear). They are declared to the engine
//!   ([`Options::structural_zeros`]), which follows a bordered regular system and keeps them
//!   out of the fold, branch-point and Hopf tests. A start given as a state counts its zero
//!   singular values of F_y (below 1e-9 of the largest). A start at D = 0 with families
//!   (double zeros) is refused with a typed error; a range that ends at a degenerate value
//!   (ω = 0: every ball angle an equilibrium; ε = 0: a circle of equilibria; D = 0 with
//!   families) is followed up to [`DEGENERATE_MARGIN`] of the range before that end, with the
//!   stop reason [`BranchStop::DegenerateEnd`].
//! * **Step size**: the engine detects a Hopf point where the number of unstable complex
//!   eigenvalues changes between neighbouring points; a step in which two pairs cross (or a
//!   pair and a real eigenvalue) is halved until each crossing has its own interval, so both
//!   are located. Two pairs crossing in *opposite* directions within one step leave the count
//!   unchanged and are not seen. [`DEFAULT_MAX_STEP`] = 0.01 (the scaled arclength) is what
//!   the Python binding and the tests use; pass a smaller one for rotors with crowded spectra.
//! * **First Lyapunov coefficient** of a Hopf point: that of the scaled system (the engine's
//!   normalisation, [`crate::continuation`]); its sign (< 0 supercritical) does not depend on
//!   the scaling.
//!
//! ```
//! use abbsim_core::bifurcation::{equilibrium_branch, Start};
//! use abbsim_core::continuation::{Options, SpecialKind};
//! use abbsim_core::params::Param;
//! use abbsim_core::Params;
//!
//! let p = Params::paper();
//! let opts = Options { max_step: abbsim_core::bifurcation::DEFAULT_MAX_STEP, ..Options::default() };
//! let br = equilibrium_branch(&p, Param::OmegaRatio, (0.5, 1.5), Start::Balanced, &opts,
//!                             &mut || false)?;
//! let hopf: Vec<_> = br.special_points.iter().filter(|s| s.kind == SpecialKind::Hopf).collect();
//! assert_eq!(hopf.len(), 1);
//! assert!((hopf[0].parameter - 1.0831542930).abs() < 1e-8);
//! # Ok::<(), abbsim_core::AbbError>(())
//! ```

use std::cell::{Cell, RefCell};

use nalgebra::{Complex, DMatrix, DVector};

use crate::continuation::{
    self, CurveBounds, CurveKind, CurveStop, Options, SpecialKind, StopReason, System,
    TwoParameterSystem,
};

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::{Model, ModelFamily};
use crate::params::{Domain, Param, Params};

mod plane;
pub use plane::*;
mod orbits;
pub use orbits::*;
#[cfg(test)]
mod curve_tests;
#[cfg(test)]
mod split_tests;

/// The largest step (scaled arclength) used by the bindings and tests (module docs).
pub const DEFAULT_MAX_STEP: f64 = 0.01;

/// The balancer's equations as a first-order [`System`] in the scaled state (module docs),
/// the parameter `param` scaled by `param_scale`, over a family of models `F`: a parameter set
/// ([`Params`], keyed by [`Param`]; [`BalancerSystem::new`]) or a system of one's own
/// ([`crate::system::System`], keyed by a [`crate::system::Quantity`];
/// [`BalancerSystem::of_system`]).
pub struct BalancerSystem<F: ModelFamily = Params> {
    base: F,
    param: F::Key,
    /// λ = s · param_scale.
    param_scale: f64,
    /// Per coordinate: its unit (R for translations, 1 for angles).
    unit: Vec<f64>,
    /// ω0 of `base`, rad/s (the time unit is 1/ω0).
    omega0: f64,
    ndof: usize,
    /// Anisotropic supports, for cycles ([`BalancerSystem::periodic`]): the supports' phase
    /// φ = 2θ is the last coordinate, φ' = 2ω/ω0.
    phase: bool,
    /// A second parameter (two-parameter curves, [`BalancerPlane`]): it and its scale; its
    /// current scaled value is `s2`.
    second: Option<(F::Key, f64)>,
    s2: Cell<f64>,
    cache: RefCell<Option<(f64, f64, F, Model)>>,
}

impl BalancerSystem<Params> {
    /// The system for `p` with parameter `param` free.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for `n_balls` (not continuous).
    pub fn new(p: &Params, param: Param) -> Result<Self> {
        Self::of_family(p, param)
    }
}

impl BalancerSystem<crate::system::System> {
    /// The system for a system of one's own with the quantity `q` free (module docs; the units
    /// are those of [`crate::model::Scales::of`]: the pitch radius of its first race with balls
    /// and its rotor's lowest natural frequency).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a ball count (not continuous) or a quantity the system
    /// does not have (an index beyond its balancers or imbalances); the model's errors.
    pub fn of_system(sys: &crate::system::System, q: crate::system::Quantity) -> Result<Self> {
        Self::of_family(sys, q)
    }
}

impl<F: ModelFamily> BalancerSystem<F> {
    /// The system for the description `p` of a family with parameter `param` free.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a parameter the family refuses
    /// ([`ModelFamily::check_key`]: not continuous, not one of the description's); the model's
    /// errors.
    pub fn of_family(p: &F, param: F::Key) -> Result<Self> {
        Self::build(p, param, false)
    }

    /// The system of the periodic orbits of `p` in `param`: [`BalancerSystem::of_family`], but
    /// with anisotropic supports the spinning-frame equations are periodic in the spin angle θ
    /// (period π) and are made autonomous by the supports' phase φ = 2θ as a last coordinate
    /// (dimension 2·ndof + 1, φ' = 2ω/ω0 in the scaled time), which advances by 2π per period
    /// π/ω of the supports: the orbits of period kπ/ω are the cycles with rotation k in φ
    /// (with the section φ(0) = 0, [`crate::continuation::CycleBranchOptions::section`]).
    /// Isotropic supports: exactly [`BalancerSystem::of_family`].
    ///
    /// # Errors
    /// As [`BalancerSystem::of_family`].
    pub fn periodic(p: &F, param: F::Key) -> Result<Self> {
        Self::build(p, param, true)
    }

    /// Whether the last coordinate is the supports' phase φ = 2θ ([`BalancerSystem::periodic`]
    /// of anisotropic supports).
    pub fn has_phase(&self) -> bool {
        self.phase
    }

    fn build(p: &F, param: F::Key, periodic: bool) -> Result<Self> {
        p.check_key(param)?;
        let model = p.to_model()?;
        model.refuse_friction("continuation of the balanced state")?;
        let phase = periodic && model.rotor().is_anisotropic();
        if !periodic {
            model.refuse_anisotropic(
                "continuation of equilibria (with anisotropic supports the balanced state's \
                 continuation in a parameter, with its Floquet special points, is \
                 floquet_points; its periodic motions are periodic_orbits)",
            )?;
        }
        let ndof = model.ndof();
        let (length, omega0) = p.units(&model);
        let mut unit = vec![1.0; ndof];
        for node in &model.rotor().nodes {
            for &i in &node.translation {
                unit[i] = length;
            }
        }
        let v = p.value(param).abs();
        let param_scale = if p.is_ratio(param) || v == 0.0 {
            1.0
        } else {
            v
        };
        Ok(Self {
            base: p.clone(),
            param,
            param_scale,
            unit,
            omega0,
            ndof,
            phase,
            second: None,
            s2: Cell::new(f64::NAN),
            cache: RefCell::new(None),
        })
    }

    /// Number of mechanical degrees of freedom (the system's dimension is twice that).
    pub fn ndof(&self) -> usize {
        self.ndof
    }

    /// The parameter's value λ for the scaled parameter s.
    pub fn lambda(&self, s: f64) -> f64 {
        s * self.param_scale
    }

    /// The scaled parameter s for the value λ.
    pub fn scaled_parameter(&self, lambda: f64) -> f64 {
        lambda / self.param_scale
    }

    /// ω0 of the description given, rad/s (the time unit of the scaled system is 1/ω0).
    pub fn omega0(&self) -> f64 {
        self.omega0
    }

    /// The scaled state y = (q_s, 0) of the configuration q (SI units); with the supports'
    /// phase ([`BalancerSystem::periodic`]) φ = 0 last.
    pub fn state_of(&self, q: &[f64]) -> DVector<f64> {
        let mut y = DVector::zeros(self.dim());
        for (i, (&qi, &u)) in q.iter().zip(&self.unit).enumerate() {
            y[i] = qi / u;
        }
        y
    }

    /// The configuration q (SI units) of a scaled state y.
    pub fn q_of(&self, y: &DVector<f64>) -> Vec<f64> {
        (0..self.ndof).map(|i| y[i] * self.unit[i]).collect()
    }

    /// The parameter that is free.
    pub fn param(&self) -> F::Key {
        self.param
    }

    /// The description the system was made from.
    pub fn base(&self) -> &F {
        &self.base
    }

    /// Runs `f` on the description and model at scaled parameter s (`None` if s is not a valid
    /// parameter value).
    fn with_model<T>(&self, s: f64, f: impl FnOnce(&F, &Model) -> T) -> Option<T> {
        let mut cache = self.cache.borrow_mut();
        let s2 = self.s2.get();
        let hit = matches!(&*cache, Some((c, c2, _, _)) if *c == s && c2.to_bits() == s2.to_bits());
        if !hit {
            let mut p = if s == self.scaled_parameter(self.base.value(self.param)) {
                self.base.clone()
            } else {
                self.base.with_value(self.param, self.lambda(s)).ok()?
            };
            if let Some((p2, scale2)) = self.second
                && s2 * scale2 != p.value(p2)
            {
                p = p.with_value(p2, s2 * scale2).ok()?;
            }
            let m = p.to_model().ok()?;
            *cache = Some((s, s2, p, m));
        }
        cache.as_ref().map(|(_, _, p, m)| f(p, m))
    }

    /// (q, q̇) in model units from the scaled state.
    fn unscale(&self, y: &DVector<f64>) -> (Vec<f64>, Vec<f64>) {
        let d = self.ndof;
        let q = (0..d).map(|i| y[i] * self.unit[i]).collect();
        let qd = (0..d)
            .map(|i| y[d + i] * self.unit[i] * self.omega0)
            .collect();
        (q, qd)
    }

    /// The spin angle θ = φ/2 of a scaled state (0 without the supports' phase).
    fn theta(&self, y: &DVector<f64>) -> f64 {
        if self.phase {
            0.5 * y[2 * self.ndof]
        } else {
            0.0
        }
    }

    /// The spin state of the model at the angle θ (constant spin).
    fn spin(m: &Model, theta: f64) -> crate::model::SpinState {
        crate::model::SpinState::new(m.omega(), 0.0, theta)
    }

    /// q̈ (model units), the LU factors of M and the pivots, or `None` if M is singular; at the
    /// spin angle θ (read by anisotropic supports only; at θ = 0 this is the model's constant
    /// spin, [`Model::mass_force`]).
    fn accel(
        m: &Model,
        q: &[f64],
        qd: &[f64],
        theta: f64,
    ) -> Option<(Vec<f64>, Vec<f64>, Vec<usize>)> {
        let d = m.ndof();
        let (mut lu, mut acc, mut piv) = (vec![0.0; d * d], vec![0.0; d], vec![0; d]);
        m.mass_force_spin(Self::spin(m, theta), q, qd, &mut lu, &mut acc);
        for v in acc.iter_mut() {
            *v = -*v;
        }
        if !lu_factor(&mut lu, d, &mut piv) {
            return None;
        }
        lu_solve(&lu, d, &piv, &mut acc);
        Some((acc, lu, piv))
    }
}

impl<F: ModelFamily> System for BalancerSystem<F> {
    fn dim(&self) -> usize {
        2 * self.ndof + usize::from(self.phase)
    }

    fn residual(&self, y: &DVector<f64>, s: f64, out: &mut DVector<f64>) {
        let d = self.ndof;
        let (q, qd) = self.unscale(y);
        let theta = self.theta(y);
        let acc = self
            .with_model(s, |_, m| {
                Self::accel(m, &q, &qd, theta).map(|a| (a.0, m.omega()))
            })
            .flatten();
        let Some((acc, w)) = acc else {
            out.fill(f64::NAN);
            return;
        };
        let w2 = self.omega0 * self.omega0;
        for i in 0..d {
            out[i] = y[d + i];
            out[d + i] = acc[i] / (self.unit[i] * w2);
        }
        if self.phase {
            out[2 * d] = 2.0 * w / self.omega0;
        }
    }

    fn jacobian(&self, y: &DVector<f64>, s: f64, out: &mut DMatrix<f64>) {
        let d = self.ndof;
        let (q, qd) = self.unscale(y);
        let theta = self.theta(y);
        let ok = self.with_model(s, |_, m| {
            let (acc, lu, piv) = Self::accel(m, &q, &qd, theta)?;
            let (mut dq, mut dqd) = (vec![0.0; d * d], vec![0.0; d * d]);
            m.tangents_spin(Self::spin(m, theta), &q, &qd, &acc, &mut dq, &mut dqd);
            out.fill(0.0);
            if self.phase {
                // ∂(a_s)/∂φ = −M⁻¹ (∂R/∂θ) / 2, scaled
                let mut col = vec![0.0; d];
                m.aniso_theta_derivative(Self::spin(m, theta), &q, &qd, &mut col);
                for v in col.iter_mut() {
                    *v *= -0.5;
                }
                lu_solve(&lu, d, &piv, &mut col);
                for i in 0..d {
                    out[(d + i, 2 * d)] = col[i] / (self.unit[i] * self.omega0 * self.omega0);
                }
            }
            for i in 0..d {
                out[(i, d + i)] = 1.0;
            }
            let w0 = self.omega0;
            let mut col = vec![0.0; d];
            for j in 0..d {
                // column j of ∂(a_s)/∂(q_s) and ∂(a_s)/∂(v_s)
                for (src, off, colscale) in
                    [(&dq, 0usize, self.unit[j]), (&dqd, d, self.unit[j] * w0)]
                {
                    for i in 0..d {
                        col[i] = -src[i * d + j];
                    }
                    lu_solve(&lu, d, &piv, &mut col);
                    for i in 0..d {
                        out[(d + i, off + j)] = col[i] * colscale / (self.unit[i] * w0 * w0);
                    }
                }
            }
            Some(())
        });
        if ok.flatten().is_none() {
            out.fill(f64::NAN);
        }
    }

    fn parameter_derivative(&self, y: &DVector<f64>, s: f64, out: &mut DVector<f64>) {
        if self.phase {
            // the model's parameter derivatives are those at θ = 0: central differences of F
            let h = f64::EPSILON.cbrt() * (1.0 + s.abs());
            let mut minus = DVector::zeros(self.dim());
            self.residual(y, s + h, out);
            self.residual(y, s - h, &mut minus);
            *out -= minus;
            *out /= 2.0 * h;
            return;
        }
        self.derivative_in(y, s, self.param, self.param_scale, out);
    }
}

impl<F: ModelFamily> BalancerSystem<F> {
    /// ∂F/∂(scaled `param`) (`scale` its scale): the model's parameter derivative.
    fn derivative_in(
        &self,
        y: &DVector<f64>,
        s: f64,
        param: F::Key,
        scale: f64,
        out: &mut DVector<f64>,
    ) {
        let d = self.ndof;
        let (q, qd) = self.unscale(y);
        let ok = self.with_model(s, |p, m| {
            let (acc, lu, piv) = Self::accel(m, &q, &qd, 0.0)?;
            let mut dr = p.residual_derivative(m, param, scale, &q, &qd, &acc).ok()?;
            for v in dr.iter_mut() {
                *v = -*v;
            }
            lu_solve(&lu, d, &piv, &mut dr);
            let w2 = self.omega0 * self.omega0;
            for i in 0..d {
                out[i] = 0.0;
                out[d + i] = dr[i] * scale / (self.unit[i] * w2);
            }
            Some(())
        });
        if ok.flatten().is_none() {
            out.fill(f64::NAN);
        }
    }
}

/// Largest scaled residual ‖q̈‖∞/(R ω0²) (angles: ‖φ̈‖∞/ω0²) accepted at a start given as a
/// state: a start must be an equilibrium to about single precision, as every equilibrium
/// solver of abbsim returns them to ≈ 1e-12.
pub const START_TOLERANCE: f64 = 1e-6;

/// Where a branch starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start<'a> {
    /// The balanced state ([`Model::balanced_state`]), a point of its family for n ≥ 3.
    Balanced,
    /// An equilibrium q (SI units, e.g. an
    /// [`crate::equilibrium::UnbalancedEquilibrium`]'s `q`) of the description given; Newton
    /// corrects it, and a start that is not near an equilibrium is a typed error.
    State(&'a [f64]),
}

/// A located special point of an equilibrium branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationPoint {
    /// Fold, Hopf point or branch point.
    pub kind: SpecialKind,
    /// The parameter's value there (units of the parameter).
    pub parameter: f64,
    /// The equilibrium there (SI units).
    pub q: Vec<f64>,
    /// Hopf: the imaginary part of the critical pair, rad/s, rotor (spinning) frame.
    pub frequency: Option<f64>,
    /// Hopf: first Lyapunov coefficient of the scaled system (module docs); < 0 supercritical.
    pub lyapunov: Option<f64>,
    /// Whether the location converged (|Δs| ≤ 1e-10 (1 + |s|) in the scaled parameter).
    pub located: bool,
}

/// An equilibrium branch of the balancer along one parameter (`K`: the parameter's key,
/// [`Param`] or [`crate::system::Quantity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumBranch<K = Param> {
    /// The continued parameter.
    pub param: K,
    /// Its value along the branch (units of the parameter), k points in branch order.
    pub parameter: Vec<f64>,
    /// The equilibria, k × ndof (SI units).
    pub q: Vec<Vec<f64>>,
    /// Asymptotic stability (structural zeros left out), k values.
    pub stable: Vec<bool>,
    /// All 2·ndof eigenvalues of the state matrix at every point, rad/s, by decreasing real part
    /// (structural zeros included).
    pub eigenvalues: Vec<Vec<Complex<f64>>>,
    /// Located special points, in branch order.
    pub special_points: Vec<BifurcationPoint>,
    /// Structural zero eigenvalues declared to the engine.
    pub structural_zeros: usize,
    /// Why each traced direction ended (backward first), in the parameter's units.
    pub stops: Vec<BranchStop>,
}

/// Why a direction of an [`EquilibriumBranch`] ended (values in the parameter's units).
#[derive(Debug, Clone, PartialEq)]
pub enum BranchStop {
    /// The parameter reached this end of the range (the last point lies on it).
    ParameterBound(f64),
    /// The range ends at a degenerate value of the parameter (`end`: ω = 0, ε = 0, or D = 0
    /// with a family of balanced states), where the equilibrium is not isolated (ERRATA 9) and
    /// no branch can be followed; the branch stops at `last`, [`DEGENERATE_MARGIN`] of the range
    /// before it. `why` says what happens there.
    DegenerateEnd {
        /// The degenerate value (the end of the range).
        end: f64,
        /// The parameter at the last point.
        last: f64,
        /// What makes the end degenerate.
        why: &'static str,
    },
    /// The branch returned to its start.
    Closed,
    /// The engine's `max_points` per direction was reached.
    MaxPoints,
    /// The direction failed part way; the branch keeps the points before the failure. The
    /// engine's error, parameter values in the parameter's units.
    Failed(continuation::ContinuationError),
}

impl BranchStop {
    /// `"parameter_bound"`, `"degenerate_end"`, `"closed"`, `"max_points"`, or for a failure
    /// the kind of failure ([`StopReason::name`]: `"no_convergence"`, `"non_finite"`,
    /// `"singular"`, `"eigenvalues"`, `"failed"`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::ParameterBound(_) => "parameter_bound",
            Self::DegenerateEnd { .. } => "degenerate_end",
            Self::Closed => "closed",
            Self::MaxPoints => "max_points",
            Self::Failed(e) => StopReason::Failed(e.clone()).name(),
        }
    }
}

/// How far before a degenerate end of its range an equilibrium branch stops, as a fraction of
/// the range: the eigenvalues that vanish there (∝ ω² at ω = 0, for instance) are still 1e-12 of
/// the spectrum's scale at that distance, far above rounding, so stability is still decided.
pub const DEGENERATE_MARGIN: f64 = 1e-6;

/// Structural zeros of the balanced state at `p` (module docs), or a typed error where the rule
/// does not give simple zeros.
fn balanced_structural_zeros(model: &Model) -> Result<usize> {
    let k: usize = model
        .races()
        .iter()
        .map(|r| r.n_balls.saturating_sub(2))
        .sum();
    if k > 0 && model.omega() == 0.0 {
        return Err(AbbError::option(
            "start",
            "omega = 0",
            "at zero spin every ball angle is an equilibrium; start at omega > 0",
        ));
    }
    if k > 0
        && model
            .races()
            .iter()
            .any(|r| r.n_balls >= 3 && r.drag == 0.0)
    {
        return Err(AbbError::option(
            "drag",
            0.0,
            "the balanced family with n >= 3 has double zero eigenvalues at D = 0; continuation needs D > 0",
        ));
    }
    Ok(k)
}

/// Zero singular values of F_y at a point (below 1e-9 of the largest).
fn numerical_zeros<F: ModelFamily>(sys: &BalancerSystem<F>, y: &DVector<f64>, s: f64) -> usize {
    let n = sys.dim();
    let mut j = DMatrix::zeros(n, n);
    sys.jacobian(y, s, &mut j);
    if j.iter().any(|v| !v.is_finite()) {
        return 0;
    }
    let sv = j.singular_values();
    let max = sv.max();
    sv.iter().filter(|&&v| v <= 1e-9 * max).count()
}

/// Follows an equilibrium branch of `p` (a parameter set with a [`Param`], or a system of
/// one's own with a continuous [`crate::system::Quantity`]: [`ModelFamily`]) in the parameter
/// `param` over `range` = (lo, hi) (units of the parameter), both ways from the start at the parameter's value in `p` (the balanced
/// state: that value clamped into the range), with `opts` (its `structural_zeros` is set here,
/// module docs). The cancel hook is called before every step.
///
/// The range may start at 0 for a non-negative parameter. Where that end is degenerate (ω = 0,
/// ε = 0, and D = 0 for a balanced state with a family: the equilibria are not isolated there,
/// ERRATA 9) the branch stops [`DEGENERATE_MARGIN`] of the range before it, with
/// [`BranchStop::DegenerateEnd`] saying why; a balanced start is clamped to that margin too.
/// A direction that fails part way keeps its points and ends with [`BranchStop::Failed`] (the
/// error in the parameter's units).
///
/// # Errors
/// [`AbbError::InvalidOption`] for an empty, reversed or non-finite range or one outside the
/// parameter's domain (`range`), an end of the range the description refuses (the
/// description's own error, e.g. an offset on a node that does not tilt), a quantity the system
/// does not have or a ball count (`quantity`), a state start outside it, of the wrong length or at a
/// degenerate value, `n_balls`, ω = 0 at a balanced start with families, D = 0 with families
/// (not the continued parameter); [`AbbError::NoEquilibrium`] if there is no balanced state at
/// the start; the engine's errors at the start converted
/// ([`crate::continuation::ContinuationError`], parameter values in the parameter's units: a
/// start that is not an equilibrium, cancellation).
pub fn equilibrium_branch<F: ModelFamily>(
    p: &F,
    param: F::Key,
    range: (f64, f64),
    start: Start<'_>,
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<EquilibriumBranch<F::Key>> {
    let (lo, hi) = range;
    check_range("range", p, param, range)?;
    let sys = BalancerSystem::of_family(p, param)?;
    let v = p.value(param);
    let families = match start {
        Start::Balanced => p.to_model()?.races().iter().any(|r| r.n_balls >= 3),
        Start::State(_) => false,
    };
    // a degenerate lower end (ω = 0, ε = 0, D = 0 with families): the engine's range stops
    // DEGENERATE_MARGIN of the range before it
    let degenerate = p.degenerate(param, lo, families);
    let lo_run = if degenerate.is_some() {
        lo + DEGENERATE_MARGIN * (hi - lo)
    } else {
        lo
    };
    // both ends of the range must be descriptions the family accepts (a quantity whose domain
    // depends on the rest of the description, e.g. an offset on a node that does not tilt)
    for end in [lo_run, hi] {
        if end != v {
            p.with_value(param, end)?;
        }
    }
    let (p0, q0, k) = match start {
        Start::Balanced => {
            let l0 = v.clamp(lo_run, hi);
            let p0 = if l0 == v {
                p.clone()
            } else {
                p.with_value(param, l0)?
            };
            let m0 = p0.to_model()?;
            let q0 = m0.balanced_state()?;
            let k = balanced_structural_zeros(&m0)?;
            (p0, q0, k)
        }
        Start::State(q) => {
            if q.len() != sys.ndof() {
                return Err(AbbError::option(
                    "start",
                    format!("length {}", q.len()),
                    format!("must have {} entries (ndof)", sys.ndof()),
                ));
            }
            if let Some((i, x)) = q.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(AbbError::option(format!("start[{i}]"), x, "must be finite"));
            }
            if !(lo <= v && v <= hi) {
                return Err(AbbError::option(
                    p.key_name(param),
                    v,
                    format!("the start's parameter must lie in the range ({lo}, {hi})"),
                ));
            }
            if let Some(why) = p.degenerate(param, v, false) {
                return Err(AbbError::option(
                    p.key_name(param),
                    v,
                    format!("a start at a degenerate value cannot define a branch: {why}"),
                ));
            }
            let y = sys.state_of(q);
            let sv = sys.scaled_parameter(v);
            let mut r = DVector::zeros(sys.dim());
            sys.residual(&y, sv, &mut r);
            let res = r.amax();
            if res.is_nan() || res > START_TOLERANCE {
                return Err(AbbError::option(
                    "start",
                    format!("scaled residual {res:e}"),
                    format!(
                        "is not an equilibrium of these parameters (must be <= {START_TOLERANCE:e})"
                    ),
                ));
            }
            let k = numerical_zeros(&sys, &y, sv);
            (p.clone(), q.to_vec(), k)
        }
    };
    let s0 = sys.scaled_parameter(p0.value(param));
    let y0 = sys.state_of(&q0);
    let mut o = opts.clone();
    o.structural_zeros = k;
    let srange = (sys.scaled_parameter(lo_run), sys.scaled_parameter(hi));
    let unscale = |x: f64| sys.lambda(x);
    let br = continuation::continuation(&sys, &y0, s0, srange, &o, cancel)
        .map_err(|e| AbbError::from(e.map_parameter(unscale)))?;
    let w0 = sys.omega0();
    let special_points = br
        .special_points
        .iter()
        .map(|sp| BifurcationPoint {
            kind: sp.kind,
            parameter: sys.lambda(sp.lambda),
            q: sys.q_of(&sp.y),
            frequency: sp.frequency.map(|f| f * w0),
            lyapunov: sp.lyapunov,
            located: sp.located,
        })
        .collect();
    let parameter: Vec<f64> = br.points.iter().map(|pt| sys.lambda(pt.lambda)).collect();
    // the parameter at the last point of each direction (backward first)
    let ends = [
        parameter.first().copied().unwrap_or(f64::NAN),
        parameter.last().copied().unwrap_or(f64::NAN),
    ];
    let stops = br
        .stops
        .into_iter()
        .zip(ends)
        .map(|(stop, last)| match stop {
            StopReason::ParameterBound(b) => match degenerate {
                Some(why) if b == srange.0 => BranchStop::DegenerateEnd { end: lo, last, why },
                // the bounds exactly as given
                _ if b == srange.0 => BranchStop::ParameterBound(lo),
                _ if b == srange.1 => BranchStop::ParameterBound(hi),
                _ => BranchStop::ParameterBound(sys.lambda(b)),
            },
            StopReason::Closed => BranchStop::Closed,
            StopReason::MaxPoints => BranchStop::MaxPoints,
            StopReason::Failed(e) => BranchStop::Failed(e.map_parameter(unscale)),
        })
        .collect();
    Ok(EquilibriumBranch {
        param,
        parameter,
        q: br.points.iter().map(|pt| sys.q_of(&pt.y)).collect(),
        stable: br.points.iter().map(|pt| pt.stable).collect(),
        eigenvalues: br
            .points
            .iter()
            .map(|pt| pt.eigenvalues.iter().map(|e| e * w0).collect())
            .collect(),
        special_points,
        structural_zeros: k,
        stops,
    })
}

/// Checks a range (`name`) of `param` of `p`'s family: finite, lo < hi, and inside the
/// parameter's domain (a non-negative parameter's range may start at 0, a positive one's must
/// start above it).
fn check_range<F: ModelFamily>(name: &str, p: &F, param: F::Key, range: (f64, f64)) -> Result<()> {
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(AbbError::option(
            name,
            format!("({lo}, {hi})"),
            "must be finite, non-empty and increasing (lo < hi)",
        ));
    }
    let domain = p.domain(param);
    let outside = match domain {
        Domain::Positive => lo <= 0.0,
        Domain::NonNegative => lo < 0.0,
        _ => false,
    };
    if outside {
        return Err(AbbError::option(
            name,
            format!("({lo}, {hi})"),
            format!(
                "must lie in the domain of {} ({})",
                p.key_name(param),
                domain.rule()
            ),
        ));
    }
    Ok(())
}

//! Two-parameter continuation of Hopf and fold curves.
//!
//! A system with two parameters F(y, λ1, λ2) ([`TwoParameterSystem`]) has, generically, curves
//! of Hopf points and of folds in the (λ1, λ2) plane. Each is followed as the solution curve of
//! a **standard (fully extended) defining system**, the one-parameter Hopf / fold Newton system
//! of the engine with λ1 among the unknowns and λ2 as the continuation parameter, by
//! pseudo-arclength in all its unknowns:
//!
//! ```text
//! Hopf, unknowns (y, μ, λ1, a, b, ω; λ2) ∈ R^(3n+k+3):
//!   F(y, λ1, λ2) + W μ = 0,  Vᵀ(y − y_ref) = 0,   F_y a + ω b = 0,  F_y b − ω a = 0,
//!   cᵀa = 1,  cᵀb = 0;
//! fold, unknowns (y, μ, λ1, v; λ2) ∈ R^(2(n+k)+2):
//!   F(y, λ1, λ2) + W μ = 0,  Vᵀ(y − y_ref) = 0,   G_z v = 0,  cᵀv = 1,
//!   G_z = [[F_y, W], [Vᵀ, 0]]   (the bordered Jacobian in (y, μ), singular at a fold).
//! ```
//!
//! W, V, y_ref are the bordering of the structural zero eigenvalues (ERRATA 9, `extended.rs`),
//! fixed at the start: with k declared structural zeros the family direction is removed by the
//! phase conditions, G_z is regular on the equilibrium branch away from genuine folds, so the
//! fold system never follows the structural null space (no spurious fold curve), and the Hopf
//! system's pair ±iω, ω ≠ 0, is never one of the zeros. The normalisation vector c is
//! **updated after every accepted point** (MATCONT updates its borders in the same spirit): for
//! the Hopf system the eigenvector is first turned by its phase so that a ⟂ b, then c = a/|a|²
//! (so cᵀa = 1, cᵀb = 0 hold there); for the fold system c = v/|v|². The normalisation thus
//! never degenerates however far the eigenvector turns along the curve. The predictor tangent
//! is carried through the same change of phase.
//!
//! **Derivatives.** The defining system's Jacobian is assembled from the system's F_y, F_λ1,
//! F_λ2 (analytic where the system gives them: for the balancer, the model layer's tangents;
//! its parameter derivatives by the central differences documented in
//! [`crate::model::residual_param_derivative`]), and from D_y(F_y u) and (∂F_y/∂λi) u, which by
//! default are central differences of Jacobians ([`TwoParameterSystem::jacobian_derivative`],
//! [`TwoParameterSystem::parameter_jacobian_derivative`]; about 1e-10 relative): the corrector
//! then converges linearly with a tiny contraction.
//!
//! **Tracing.** Both directions from the start until λ2 leaves its range (the last point is put
//! on the bound), λ1 leaves its bounds, the curve closes (returns within a step of the start in
//! (y, λ1, λ2)), or `max_points`; step control, failure caps and the cancel hook as in the
//! one-parameter engine ([`super::Options`]; `structural_zeros` declares k).
//!
//! **Codimension-2 points on Hopf curves (bracketed, not located):** the first Lyapunov
//! coefficient ℓ1 and its error estimate e ([`super::lyapunov_with_error`]) are computed at
//! every point; a **generalized Hopf (Bautin)** point is reported where the sign of ℓ1 changes
//! between two points at which it is *resolved* (|ℓ1| > [`RESOLVED`]·e), the points between
//! them unresolved, at the linear interpolate of ℓ1 = 0 between those two points. Where ℓ1 is
//! round-off (a stretch of |ℓ1| ≤ 3e) no sign is claimed. A Bogdanov–Takens point (ω → 0) ends a Hopf curve
//! with a corrector failure (the system is singular there).
//!
//! **Zero-Hopf points end a Hopf curve.** Where a real eigenvalue of F_y (structural zeros
//! removed) crosses zero between two points, or touches zero at a turn of the curve in λ1 or
//! λ2 (|μ| ≤ 1e-6 of the spectral radius at the located turn), the equilibrium meets a fold of
//! equilibria: past it the defining system continues smoothly, but on the *other* equilibrium of
//! the fold (for the balanced balancer of two balls, the existence boundary n m R = M ε, where
//! the balanced state meets its mirror image and the curve would come back on it, every point
//! twice). The point is located by the Illinois method on the arclength of the step (on μ, or on
//! the turning tangent component), the curve ends there ([`CurveStop::EquilibriumFold`]) and it
//! is reported as a `"zero_hopf"` codimension-2 point.

use nalgebra::{Complex, DMatrix, DVector};

use super::error::ContinuationError;
use super::extended::{Extended, all_finite_m, all_finite_v, solve};
use super::hopf::{lyapunov_with_error, polish};
use super::spectrum::spectrum;
use super::system::System;
use super::{Options, validate_point};

mod defining;
use defining::*;
mod trace;
pub use trace::*;
#[cfg(test)]
mod tests;

const EPS: f64 = f64::EPSILON;

/// A smooth system F(y, λ1, λ2) = 0 with two parameters. Index `which` = 0 for λ1, 1 for λ2.
pub trait TwoParameterSystem {
    /// n.
    fn dim(&self) -> usize;
    /// F(y, λ), n values.
    fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>);
    /// F_y, n × n.
    fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>);
    /// ∂F/∂λ_which, n values.
    fn parameter_derivative(
        &self,
        y: &DVector<f64>,
        l: [f64; 2],
        which: usize,
        out: &mut DVector<f64>,
    );
    /// D_y(F_y u), n × n; default: central differences of two Jacobians along u.
    fn jacobian_derivative(
        &self,
        y: &DVector<f64>,
        l: [f64; 2],
        u: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        let n = self.dim();
        let nu = u.amax();
        if nu == 0.0 {
            out.fill(0.0);
            return;
        }
        let h = EPS.cbrt() * (1.0 + y.amax()) / nu;
        let mut jm = DMatrix::zeros(n, n);
        self.jacobian(&(y + u * h), l, out);
        self.jacobian(&(y - u * h), l, &mut jm);
        *out -= jm;
        *out /= 2.0 * h;
    }
    /// (∂F_y/∂λ_which) u, n values; default: central differences of two Jacobians.
    fn parameter_jacobian_derivative(
        &self,
        y: &DVector<f64>,
        l: [f64; 2],
        which: usize,
        u: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        let n = self.dim();
        let h = EPS.cbrt() * (1.0 + l[which].abs());
        let (mut lp, mut lm) = (l, l);
        lp[which] += h;
        lm[which] -= h;
        let mut jp = DMatrix::zeros(n, n);
        let mut jm = DMatrix::zeros(n, n);
        self.jacobian(y, lp, &mut jp);
        self.jacobian(y, lm, &mut jm);
        out.copy_from(&((jp - jm) * u / (2.0 * h)));
    }
}

/// The one-parameter [`System`] F(·, λ, fixed) (λ1 free, λ2 = `fixed`) of a two-parameter
/// system; derivatives are passed through.
pub struct Slice<'a, S: TwoParameterSystem + ?Sized> {
    /// The two-parameter system.
    pub sys: &'a S,
    /// The value of λ2.
    pub fixed: f64,
}

impl<S: TwoParameterSystem + ?Sized> System for Slice<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        self.sys.residual(y, [l, self.fixed], out);
    }
    fn jacobian(&self, y: &DVector<f64>, l: f64, out: &mut DMatrix<f64>) {
        self.sys.jacobian(y, [l, self.fixed], out);
    }
    fn parameter_derivative(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        self.sys.parameter_derivative(y, [l, self.fixed], 0, out);
    }
    fn jacobian_derivative(
        &self,
        y: &DVector<f64>,
        l: f64,
        u: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        self.sys.jacobian_derivative(y, [l, self.fixed], u, out);
    }
    fn parameter_jacobian_derivative(
        &self,
        y: &DVector<f64>,
        l: f64,
        u: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        self.sys
            .parameter_jacobian_derivative(y, [l, self.fixed], 0, u, out);
    }
}

/// Which curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveKind {
    /// Hopf points.
    Hopf,
    /// Folds (limit points).
    Fold,
}

impl CurveKind {
    /// `"hopf"`, `"fold"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hopf => "hopf",
            Self::Fold => "fold",
        }
    }
}

/// Why a direction of a curve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurveStop {
    /// λ2 reached this end of its range (the last point lies on it).
    Bound(f64),
    /// λ1 left its bounds (the last point is the last one inside).
    FirstParameterBound(f64),
    /// The curve returned to its start.
    Closed,
    /// `max_points` reached.
    MaxPoints,
    /// Hopf curves: the equilibrium meets a fold of equilibria here (a real eigenvalue of F_y,
    /// structural zeros removed, crosses or touches zero: a zero-Hopf point; for the balanced
    /// balancer the edge of existence n m R = M ε, ERRATA 9, where it meets its mirror image).
    /// Beyond it the curve would belong to the other equilibrium of the fold, so it ends: the
    /// last point is the located fold (module docs).
    EquilibriumFold,
}

/// A codimension-2 point bracketed on a Hopf curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Codim2 {
    /// `"generalized_hopf"` (ℓ1 = 0) or `"zero_hopf"` (a real eigenvalue at zero).
    pub kind: &'static str,
    /// λ1, λ2 at the linear interpolate between the two bracketing points.
    pub lambda: [f64; 2],
    /// Lies between `points[after]` and `points[after + 1]`.
    pub after: usize,
}

/// One point of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// (λ1, λ2).
    pub lambda: [f64; 2],
    /// The equilibrium y.
    pub y: DVector<f64>,
    /// Hopf curves: ω > 0 of the critical pair ±iω.
    pub frequency: Option<f64>,
    /// Hopf curves: first Lyapunov coefficient (`None` where it could not be computed).
    pub lyapunov: Option<f64>,
    /// Hopf curves: the error estimate of `lyapunov` ([`super::lyapunov_with_error`]).
    pub lyapunov_error: Option<f64>,
}

/// A curve of Hopf points or folds, in curve order.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Hopf or fold.
    pub kind: CurveKind,
    /// The points (backward end → start → forward end).
    pub points: Vec<CurvePoint>,
    /// Index of the start in `points`.
    pub start: usize,
    /// Why each direction ended (backward first; one entry if the curve closed going backward).
    pub stops: Vec<CurveStop>,
    /// Bracketed codimension-2 points (Hopf curves), in curve order.
    pub codim2: Vec<Codim2>,
    /// Rejected steps (all directions).
    pub rejected_steps: usize,
}

impl Curve {
    /// `true` if the curve closed.
    pub fn closed(&self) -> bool {
        self.stops.contains(&CurveStop::Closed)
    }
}

fn k_ok(z: &DVector<f64>, n: usize, k: usize, scale: f64) -> bool {
    k == 0 || z.rows(n, k).amax() <= 1e-6 * scale
}

/// Bounds of a curve: λ2 in `range` (its continuation range), λ1 in `first_bounds`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveBounds {
    /// (lo, hi) of λ2, lo < hi.
    pub range: (f64, f64),
    /// (lo, hi) of λ1 (may be infinite).
    pub first_bounds: (f64, f64),
}

/// Follows the curve of `kind` through the special point near (y, λ1) at λ2 = `lambda2`, both
/// ways (module docs).
///
/// The start is first located on the one-parameter slice λ2 = `lambda2`: a Hopf point by
/// Newton on the Hopf system from the complex pair nearest the imaginary axis
/// ([`super::locate_hopf`]); a fold by Newton on the fold system from the singular vector of
/// the smallest singular value of G_z. `opts.structural_zeros` declares k.
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for bad options, bounds (empty, reversed or non-finite
/// range, λ2 outside it, λ1 outside its bounds) or input; [`ContinuationError::NoComplexPair`],
/// [`ContinuationError::LocationFailed`], [`ContinuationError::NotHopf`] if there is no Hopf
/// point (fold) near the start; the step failures of the engine and
/// [`ContinuationError::Cancelled`].
pub fn bifurcation_curve<S: TwoParameterSystem + ?Sized>(
    sys: &S,
    kind: CurveKind,
    y: &DVector<f64>,
    lambda1: f64,
    lambda2: f64,
    bounds: CurveBounds,
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Curve, ContinuationError> {
    opts.validate()?;
    let (lo, hi) = bounds.range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(ContinuationError::option(
            "range",
            format!("({lo}, {hi})"),
            "must be finite, non-empty and increasing (lo < hi)",
        ));
    }
    if !(lo <= lambda2 && lambda2 <= hi) {
        return Err(ContinuationError::option(
            "lambda2",
            lambda2,
            "the start must lie in the range",
        ));
    }
    let (fl, fh) = bounds.first_bounds;
    if fl.is_nan() || fh.is_nan() || fl >= fh || !(fl <= lambda1 && lambda1 <= fh) {
        return Err(ContinuationError::option(
            "first_bounds",
            format!("({fl}, {fh}) with lambda1 = {lambda1}"),
            "must be increasing and contain the start",
        ));
    }
    let slice = Slice {
        sys,
        fixed: lambda2,
    };
    validate_point(&slice, y, lambda1, opts)?;
    let k = opts.structural_zeros;
    let n = sys.dim();
    let mut def = Defining {
        sys,
        kind,
        n,
        k,
        w: DMatrix::zeros(n, k),
        v: DMatrix::zeros(n, k),
        y_ref: y.clone(),
        c: DVector::zeros(0),
    };
    let mut z0 = match kind {
        CurveKind::Hopf => {
            let ext0 = Extended::new(&slice, y, lambda1, k)?;
            let hp = polish(&ext0, y, lambda1, opts)?;
            let mut ext = Extended::new(&slice, &hp.y, hp.lambda, k)?;
            ext.rebase(&hp.y, hp.lambda, true)?;
            def.w = ext.w.clone();
            def.v = ext.v.clone();
            def.y_ref = hp.y.clone();
            let mut z = DVector::zeros(def.size());
            z.rows_mut(0, n).copy_from(&hp.y);
            z[def.il1()] = hp.lambda;
            let ia = def.ia();
            z.rows_mut(ia, n)
                .copy_from(&hp.eigenvector.map(|c: Complex<f64>| c.re));
            z.rows_mut(ia + n, n)
                .copy_from(&hp.eigenvector.map(|c: Complex<f64>| c.im));
            z[ia + 2 * n] = hp.frequency;
            z[def.il2()] = lambda2;
            z
        }
        CurveKind::Fold => {
            let mut ext = Extended::new(&slice, y, lambda1, k)?;
            if k > 0 {
                ext.rebase(y, lambda1, true)?;
            }
            def.w = ext.w.clone();
            def.v = ext.v.clone();
            def.y_ref = y.clone();
            let zz = ext.pack(y, lambda1);
            let dg = ext.jacobian(&zz)?;
            let gz = dg.columns(0, n + k).into_owned();
            let (_, _, vt) = super::extended::svd(&gz).ok_or(ContinuationError::Singular {
                what: "SVD of the bordered Jacobian",
                lambda: lambda1,
            })?;
            let v0 = vt.row(n + k - 1).transpose();
            let mut z = DVector::zeros(def.size());
            z.rows_mut(0, n).copy_from(y);
            z[def.il1()] = lambda1;
            z.rows_mut(def.ia(), n + k).copy_from(&v0);
            z[def.il2()] = lambda2;
            z
        }
    };
    let mut t_dummy = DVector::zeros(def.size());
    def.rebase(&mut z0, &mut t_dummy);
    // locate on the slice: Newton with λ2 fixed
    let il2 = def.il2();
    let mut e2 = DVector::zeros(def.size());
    e2[il2] = 1.0;
    let cap = opts.max_newton.max(8).saturating_mul(4);
    let what = kind.name();
    let z0 = def
        .correct(&z0, &e2, lambda2, opts.tol, cap)
        .map(|(z, _)| z)
        .ok_or(ContinuationError::LocationFailed {
            what,
            lambda: lambda1,
            iterations: cap,
            correction: f64::NAN,
        })?;
    if kind == CurveKind::Hopf {
        let om = z0[def.ia() + 2 * n];
        let j = def.fy(&def.y(&z0), def.lam(&z0))?;
        if om.abs() <= 1e-8 * (1.0 + j.amax()) {
            return Err(ContinuationError::NotHopf {
                lambda: z0[def.il1()],
                frequency: om.abs(),
            });
        }
    }
    // the tangent with λ2 increasing
    let t0 = def
        .tangent(&z0, &e2)
        .or_else(|| {
            (0..def.size()).find_map(|i| {
                let mut b = DVector::zeros(def.size());
                b[i] = 1.0;
                def.tangent(&z0, &b)
            })
        })
        .ok_or(ContinuationError::Singular {
            what: "augmented Jacobian of the curve's defining system at the start",
            lambda: lambda1,
        })?;
    let t0 = if t0[il2] < 0.0 { -t0 } else { t0 };

    let mut rejected = 0usize;
    let ctx = Ctx {
        bounds,
        opts,
        start: z0.clone(),
    };
    let back = trace(&mut def, &ctx, z0.clone(), -&t0, cancel, &mut rejected)?;
    let mut zs: Vec<DVector<f64>> = back.0.into_iter().rev().collect();
    let start = zs.len() - 1;
    let mut stops = vec![back.1];
    if back.1 != CurveStop::Closed {
        // restore the normalisation of the start
        def.rebase(&mut z0.clone(), &mut t_dummy);
        let fwd = trace(&mut def, &ctx, z0.clone(), t0, cancel, &mut rejected)?;
        zs.extend(fwd.0.into_iter().skip(1));
        stops.push(fwd.1);
    }
    // the points, with ℓ1 (and its error) and the spectrum on Hopf curves
    let mut points = Vec::with_capacity(zs.len());
    let mut real_eigs: Vec<Vec<f64>> = Vec::new();
    let mut radii: Vec<f64> = Vec::new();
    for z in &zs {
        if cancel() {
            return Err(ContinuationError::Cancelled);
        }
        let (yv, l) = (def.y(z), def.lam(z));
        let (frequency, lyapunov, lyapunov_error) = if kind == CurveKind::Hopf {
            let om = z[def.ia() + 2 * n].abs();
            let s = Slice { sys, fixed: l[1] };
            let l1 = lyapunov_with_error(&s, &yv, l[0], om, k).ok();
            // real eigenvalues of F_y after removing the structural zeros
            let ext = Extended::new(&s, &yv, l[0], 0)?;
            let mut ext_k = ext;
            ext_k.k = k;
            let (all, deflated) = spectrum(&ext_k, &ext_k.pack(&yv, l[0]))?;
            radii.push(all.iter().map(|e| e.norm()).fold(0.0, f64::max));
            real_eigs.push(
                deflated
                    .iter()
                    .filter(|e| e.im == 0.0)
                    .map(|e| e.re)
                    .collect(),
            );
            (Some(om), l1.map(|v| v.0), l1.map(|v| v.1))
        } else {
            (None, None, None)
        };
        points.push(CurvePoint {
            lambda: l,
            y: yv,
            frequency,
            lyapunov,
            lyapunov_error,
        });
    }
    let mut codim2 = Vec::new();
    if kind == CurveKind::Hopf {
        let interp = |i: usize, j: usize, fa: f64, fb: f64| {
            let (pa, pb) = (&points[i], &points[j]);
            let s = fa / (fa - fb);
            [
                pa.lambda[0] + s * (pb.lambda[0] - pa.lambda[0]),
                pa.lambda[1] + s * (pb.lambda[1] - pa.lambda[1]),
            ]
        };
        // generalized Hopf: a change of the resolved sign of ℓ1 (|ℓ1| > RESOLVED · its error)
        let resolved = |p: &CurvePoint| match (p.lyapunov, p.lyapunov_error) {
            (Some(l), Some(e)) if l.abs() > RESOLVED * e => Some(l),
            _ => None,
        };
        let mut last: Option<(usize, f64)> = None;
        for (j, p) in points.iter().enumerate() {
            let Some(lj) = resolved(p) else { continue };
            if let Some((i, li)) = last
                && li * lj < 0.0
            {
                codim2.push(Codim2 {
                    kind: "generalized_hopf",
                    lambda: interp(i, j, li, lj),
                    after: i,
                });
            }
            last = Some((j, lj));
        }
        // zero-Hopf: a resolved sign change of a real eigenvalue between neighbours (a curve
        // ends at the first one, module docs), and the located end of a curve at a fold
        for i in 0..points.len().saturating_sub(1) {
            let (ea, eb) = (&real_eigs[i], &real_eigs[i + 1]);
            let noise = 1e-9 * radii[i].max(radii[i + 1]);
            let pos = |e: &Vec<f64>| e.iter().filter(|&&x| x > noise).count();
            let neg = |e: &Vec<f64>| e.iter().filter(|&&x| x < -noise).count();
            if ea.len() == eb.len()
                && pos(ea) + neg(ea) == ea.len()
                && pos(eb) + neg(eb) == eb.len()
                && pos(ea) != pos(eb)
            {
                let near = |e: &Vec<f64>| {
                    e.iter()
                        .copied()
                        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                        .unwrap_or(0.0)
                };
                let (fa, fb) = (near(ea), near(eb));
                if fa * fb < 0.0 {
                    codim2.push(Codim2 {
                        kind: "zero_hopf",
                        lambda: interp(i, i + 1, fa, fb),
                        after: i,
                    });
                }
            }
        }
        let last = points.len() - 1;
        for (dir, stop) in stops.iter().enumerate() {
            if *stop == CurveStop::EquilibriumFold {
                // the backward direction ends at the first point, the forward at the last
                let (i, after) = if dir == 0 {
                    (0, 0)
                } else {
                    (last, last.saturating_sub(1))
                };
                codim2.push(Codim2 {
                    kind: "zero_hopf",
                    lambda: points[i].lambda,
                    after,
                });
            }
        }
        codim2.sort_by_key(|c| c.after);
    }
    Ok(Curve {
        kind,
        points,
        start,
        stops,
        codim2,
        rejected_steps: rejected,
    })
}

/// The real eigenvalue of F_y nearest zero at z (structural zeros removed) and the spectral
/// radius; `None` if there is no real one or the spectrum fails.
fn real_nearest_zero<S: TwoParameterSystem + ?Sized>(
    def: &Defining<S>,
    z: &DVector<f64>,
) -> Option<(f64, f64)> {
    let (yv, l) = (def.y(z), def.lam(z));
    let s = Slice {
        sys: def.sys,
        fixed: l[1],
    };
    let mut ext = Extended::new(&s, &yv, l[0], 0).ok()?;
    ext.k = def.k;
    let (all, deflated) = spectrum(&ext, &ext.pack(&yv, l[0])).ok()?;
    let radius = all.iter().map(|e| e.norm()).fold(0.0, f64::max);
    deflated
        .iter()
        .filter(|e| e.im == 0.0)
        .map(|e| e.re)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .map(|m| (m, radius))
}

/// The corrected curve point at arclength σ along t from `cur` and its tangent (oriented by t).
fn curve_at<S: TwoParameterSystem + ?Sized>(
    def: &Defining<S>,
    cur: &DVector<f64>,
    t: &DVector<f64>,
    sigma: f64,
    opts: &Options,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let pred = cur + t * sigma;
    let (z, _) = def.correct(
        &pred,
        t,
        t.dot(&pred),
        opts.tol * 0.1,
        opts.max_newton.saturating_mul(2),
    )?;
    let tz = def.tangent(&z, t)?;
    Some((z, tz))
}

/// Zero of `g` on the step from `cur` (σ = 0, value g0) to σ = sb (value g1) by the Illinois
/// method, each trial point corrected onto the curve; the best point.
fn locate_on_step<S: TwoParameterSystem + ?Sized>(
    def: &Defining<S>,
    cur: &DVector<f64>,
    t: &DVector<f64>,
    ends: ((f64, f64), (f64, f64)),
    g: &dyn Fn(&DVector<f64>, &DVector<f64>) -> Option<f64>,
    opts: &Options,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let ((mut s0, mut g0), (mut s1, mut g1)) = ends;
    let tol = 1e-12 * (1.0 + cur.amax());
    let mut best = None;
    for _ in 0..opts.max_location_iterations {
        if (s1 - s0).abs() <= tol {
            break;
        }
        let mut s = s1 - g1 * (s1 - s0) / (g1 - g0);
        if !(s.is_finite() && (s - s0) * (s - s1) < 0.0) {
            s = 0.5 * (s0 + s1);
        }
        // a trial point the corrector cannot reach (at the singular point itself): the best
        // point so far
        let Some((z, tz)) = curve_at(def, cur, t, s, opts) else {
            break;
        };
        let Some(gs) = g(&z, &tz) else {
            break;
        };
        best = Some((z, tz));
        if gs == 0.0 {
            break;
        }
        if gs * g1 < 0.0 {
            s0 = s1;
            g0 = g1;
        } else {
            g0 *= 0.5;
        }
        s1 = s;
        g1 = gs;
    }
    best
}

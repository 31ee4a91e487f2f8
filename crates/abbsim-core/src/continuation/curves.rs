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
use super::system::System;
use super::test_functions::spectrum;
use super::{Options, validate_point};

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

/// The defining system of a curve: H(z) = 0, z = (X, λ2), m equations in m + 1 unknowns.
struct Defining<'a, S: TwoParameterSystem + ?Sized> {
    sys: &'a S,
    kind: CurveKind,
    n: usize,
    k: usize,
    w: DMatrix<f64>,
    v: DMatrix<f64>,
    y_ref: DVector<f64>,
    c: DVector<f64>,
}

impl<S: TwoParameterSystem + ?Sized> Defining<'_, S> {
    /// Number of unknowns m + 1.
    fn size(&self) -> usize {
        let (n, k) = (self.n, self.k);
        match self.kind {
            CurveKind::Hopf => 3 * n + k + 3,
            CurveKind::Fold => 2 * (n + k) + 2,
        }
    }
    fn il1(&self) -> usize {
        self.n + self.k
    }
    fn il2(&self) -> usize {
        self.size() - 1
    }
    fn lam(&self, z: &DVector<f64>) -> [f64; 2] {
        [z[self.il1()], z[self.il2()]]
    }
    fn y(&self, z: &DVector<f64>) -> DVector<f64> {
        z.rows(0, self.n).into_owned()
    }
    /// Start of the eigenvector block (a for Hopf, v for folds).
    fn ia(&self) -> usize {
        self.n + self.k + 1
    }

    fn err_nf(&self, what: &'static str, l: [f64; 2]) -> ContinuationError {
        ContinuationError::NonFinite { what, lambda: l[0] }
    }

    fn fy(&self, y: &DVector<f64>, l: [f64; 2]) -> Result<DMatrix<f64>, ContinuationError> {
        let mut j = DMatrix::zeros(self.n, self.n);
        self.sys.jacobian(y, l, &mut j);
        if all_finite_m(&j) {
            Ok(j)
        } else {
            Err(self.err_nf("jacobian", l))
        }
    }

    fn residual(&self, z: &DVector<f64>) -> Result<DVector<f64>, ContinuationError> {
        let (n, k) = (self.n, self.k);
        let m = self.size() - 1;
        let (y, l) = (self.y(z), self.lam(z));
        let mut f = DVector::zeros(n);
        self.sys.residual(&y, l, &mut f);
        if !all_finite_v(&f) {
            return Err(self.err_nf("residual", l));
        }
        let mu = z.rows(n, k).into_owned();
        let mut r = DVector::zeros(m);
        r.rows_mut(0, n).copy_from(&(f + &self.w * &mu));
        r.rows_mut(n, k)
            .copy_from(&(self.v.transpose() * (&y - &self.y_ref)));
        let j = self.fy(&y, l)?;
        let ia = self.ia();
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let om = z[ia + 2 * n];
                r.rows_mut(n + k, n).copy_from(&(&j * &a + &b * om));
                r.rows_mut(2 * n + k, n).copy_from(&(&j * &b - &a * om));
                r[3 * n + k] = self.c.dot(&a) - 1.0;
                r[3 * n + k + 1] = self.c.dot(&b);
            }
            CurveKind::Fold => {
                let vy = z.rows(ia, n).into_owned();
                let vm = z.rows(ia + n, k).into_owned();
                r.rows_mut(n + k, n).copy_from(&(&j * &vy + &self.w * &vm));
                r.rows_mut(2 * n + k, k)
                    .copy_from(&(self.v.transpose() * &vy));
                r[2 * (n + k)] = self.c.dot(&z.rows(ia, n + k).into_owned()) - 1.0;
            }
        }
        Ok(r)
    }

    fn jacobian(&self, z: &DVector<f64>) -> Result<DMatrix<f64>, ContinuationError> {
        let (n, k) = (self.n, self.k);
        let size = self.size();
        let (il1, il2, ia) = (self.il1(), self.il2(), self.ia());
        let (y, l) = (self.y(z), self.lam(z));
        let j = self.fy(&y, l)?;
        let mut d = DMatrix::zeros(size - 1, size);
        let mut f1 = DVector::zeros(n);
        let mut f2 = DVector::zeros(n);
        self.sys.parameter_derivative(&y, l, 0, &mut f1);
        self.sys.parameter_derivative(&y, l, 1, &mut f2);
        if !(all_finite_v(&f1) && all_finite_v(&f2)) {
            return Err(self.err_nf("parameter derivative", l));
        }
        d.view_mut((0, 0), (n, n)).copy_from(&j);
        d.view_mut((0, n), (n, k)).copy_from(&self.w);
        d.view_mut((0, il1), (n, 1)).copy_from(&f1);
        d.view_mut((0, il2), (n, 1)).copy_from(&f2);
        d.view_mut((n, 0), (k, n)).copy_from(&self.v.transpose());
        // rows of F_y u for the eigenvector blocks
        let block =
            |u: &DVector<f64>, d: &mut DMatrix<f64>, row: usize| -> Result<(), ContinuationError> {
                let mut dj = DMatrix::zeros(n, n);
                self.sys.jacobian_derivative(&y, l, u, &mut dj);
                let mut p1 = DVector::zeros(n);
                let mut p2 = DVector::zeros(n);
                self.sys.parameter_jacobian_derivative(&y, l, 0, u, &mut p1);
                self.sys.parameter_jacobian_derivative(&y, l, 1, u, &mut p2);
                if !(all_finite_m(&dj) && all_finite_v(&p1) && all_finite_v(&p2)) {
                    return Err(self.err_nf("second derivative", l));
                }
                d.view_mut((row, 0), (n, n)).copy_from(&dj);
                d.view_mut((row, il1), (n, 1)).copy_from(&p1);
                d.view_mut((row, il2), (n, 1)).copy_from(&p2);
                Ok(())
            };
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let om = z[ia + 2 * n];
                let iw = ia + 2 * n;
                let id = DMatrix::<f64>::identity(n, n);
                let (r1, r2) = (n + k, 2 * n + k);
                block(&a, &mut d, r1)?;
                block(&b, &mut d, r2)?;
                d.view_mut((r1, ia), (n, n)).copy_from(&j);
                d.view_mut((r1, ia + n), (n, n)).copy_from(&(&id * om));
                d.view_mut((r1, iw), (n, 1)).copy_from(&b);
                d.view_mut((r2, ia), (n, n)).copy_from(&(&id * -om));
                d.view_mut((r2, ia + n), (n, n)).copy_from(&j);
                d.view_mut((r2, iw), (n, 1)).copy_from(&(-&a));
                d.view_mut((3 * n + k, ia), (1, n))
                    .copy_from(&self.c.transpose());
                d.view_mut((3 * n + k + 1, ia + n), (1, n))
                    .copy_from(&self.c.transpose());
            }
            CurveKind::Fold => {
                let vy = z.rows(ia, n).into_owned();
                let r1 = n + k;
                block(&vy, &mut d, r1)?;
                d.view_mut((r1, ia), (n, n)).copy_from(&j);
                d.view_mut((r1, ia + n), (n, k)).copy_from(&self.w);
                d.view_mut((r1 + n, ia), (k, n))
                    .copy_from(&self.v.transpose());
                d.view_mut((2 * (n + k), ia), (1, n + k))
                    .copy_from(&self.c.transpose());
            }
        }
        Ok(d)
    }

    /// Moves the normalisation to the point z (and carries the tangent t through the change of
    /// the eigenvector's phase): see the module docs.
    fn rebase(&mut self, z: &mut DVector<f64>, t: &mut DVector<f64>) {
        let (n, k, ia) = (self.n, self.k, self.ia());
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let theta = 0.5 * (-2.0 * a.dot(&b)).atan2(a.dot(&a) - b.dot(&b));
                let (ct, st) = (theta.cos(), theta.sin());
                for v in [&mut *z, &mut *t] {
                    let a = v.rows(ia, n).into_owned();
                    let b = v.rows(ia + n, n).into_owned();
                    v.rows_mut(ia, n).copy_from(&(&a * ct - &b * st));
                    v.rows_mut(ia + n, n).copy_from(&(&a * st + &b * ct));
                }
                let a = z.rows(ia, n).into_owned();
                self.c = &a / a.dot(&a);
            }
            CurveKind::Fold => {
                let v = z.rows(ia, n + k).into_owned();
                self.c = &v / v.dot(&v);
            }
        }
    }

    /// Newton on (H(z) = 0, rᵀ z = rᵀ z_target) (the last row replaced by `row`).
    fn correct(
        &self,
        z0: &DVector<f64>,
        row: &DVector<f64>,
        target: f64,
        tol: f64,
        max_iter: usize,
    ) -> Option<(DVector<f64>, usize)> {
        let size = self.size();
        let mut z = z0.clone();
        for it in 1..=max_iter {
            let h = self.residual(&z).ok()?;
            let d = self.jacobian(&z).ok()?;
            let mut a = DMatrix::zeros(size, size);
            a.view_mut((0, 0), (size - 1, size)).copy_from(&d);
            a.row_mut(size - 1).copy_from(&row.transpose());
            let mut rhs = DVector::zeros(size);
            rhs.rows_mut(0, size - 1).copy_from(&(-h));
            rhs[size - 1] = target - row.dot(&z);
            let dx = solve(a, &rhs)?;
            z += &dx;
            if dx.amax() <= tol * (1.0 + z.amax()) {
                let scale = 1.0 + d.amax() * (1.0 + z.amax());
                let mu_ok = k_ok(&z, self.n, self.k, scale);
                return mu_ok.then_some((z, it));
            }
        }
        None
    }

    /// Unit tangent at z oriented by `border` (tᵀ border > 0).
    fn tangent(&self, z: &DVector<f64>, border: &DVector<f64>) -> Option<DVector<f64>> {
        let size = self.size();
        let d = self.jacobian(z).ok()?;
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, 0), (size - 1, size)).copy_from(&d);
        a.row_mut(size - 1).copy_from(&border.transpose());
        let mut e = DVector::zeros(size);
        e[size - 1] = 1.0;
        let t = solve(a, &e)?;
        let nt = t.norm();
        (nt > 0.0 && nt.is_finite()).then(|| t / nt)
    }

    /// The distance in (y, λ1, λ2) between two points.
    fn distance(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        let n = self.n;
        let dy = (a.rows(0, n) - b.rows(0, n)).norm_squared();
        let d1 = a[self.il1()] - b[self.il1()];
        let d2 = a[self.il2()] - b[self.il2()];
        (dy + d1 * d1 + d2 * d2).sqrt()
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

/// A sign of ℓ1 is resolved where |ℓ1| > RESOLVED · e, e its error estimate
/// ([`super::lyapunov_with_error`]): e is one sample of the size of the error, not a bound, so
/// a margin of three is asked (measured on the Hopf curve of the paper's rotor over
/// ζ_t ∈ (0, 0.05), where ℓ1 is round-off, |ℓ1| ≈ 1e-9, over 1,950 points: 271 of them pass
/// |ℓ1| > e with 105 sign changes among them, 64 pass |ℓ1| > 3e with one sign change, the genuine
/// one, and 46 still pass |ℓ1| > 10e).
pub const RESOLVED: f64 = 3.0;

/// Largest |μ| / spectral radius of the real eigenvalue nearest zero at which a turn of a Hopf
/// curve counts as touching a fold of equilibria (module docs).
const TOUCH: f64 = 1e-6;

/// A fold of equilibria on the accepted step cur → z of a Hopf curve (module docs): the located
/// point, or `None`.
fn equilibrium_fold<S: TwoParameterSystem + ?Sized>(
    def: &Defining<S>,
    cur: &DVector<f64>,
    t: &DVector<f64>,
    z: &DVector<f64>,
    tz: &DVector<f64>,
    opts: &Options,
) -> Option<DVector<f64>> {
    let sb = t.dot(&(z - cur));
    // a real eigenvalue through zero
    if let (Some((m0, r0)), Some((m1, r1))) =
        (real_nearest_zero(def, cur), real_nearest_zero(def, z))
    {
        let noise = 1e-9 * r0.max(r1);
        if m0.abs() > noise && m1.abs() > noise && m0 * m1 < 0.0 {
            let g = |zz: &DVector<f64>, _: &DVector<f64>| real_nearest_zero(def, zz).map(|m| m.0);
            // the located point, or (if the corrector cannot get near it) the step's end
            return Some(
                locate_on_step(def, cur, t, ((0.0, m0), (sb, m1)), &g, opts)
                    .map_or_else(|| z.clone(), |p| p.0),
            );
        }
    }
    // a turn in λ1 or λ2 where a real eigenvalue touches zero
    for il in [def.il2(), def.il1()] {
        if t[il] * tz[il] < 0.0 {
            let g = move |_: &DVector<f64>, tt: &DVector<f64>| Some(tt[il]);
            let Some((zt, _)) = locate_on_step(def, cur, t, ((0.0, t[il]), (sb, tz[il])), &g, opts)
            else {
                continue;
            };
            if let Some((mt, rt)) = real_nearest_zero(def, &zt)
                && mt.abs() <= TOUCH * rt
            {
                return Some(zt);
            }
        }
    }
    None
}

struct Ctx<'o> {
    bounds: CurveBounds,
    opts: &'o Options,
    start: DVector<f64>,
}

/// One direction of a curve from z0 along t0.
fn trace<S: TwoParameterSystem + ?Sized>(
    def: &mut Defining<S>,
    ctx: &Ctx,
    z0: DVector<f64>,
    t0: DVector<f64>,
    cancel: &mut dyn FnMut() -> bool,
    rejected: &mut usize,
) -> Result<(Vec<DVector<f64>>, CurveStop), ContinuationError> {
    let opts = ctx.opts;
    let (lo, hi) = ctx.bounds.range;
    let (fl, fh) = ctx.bounds.first_bounds;
    let (il1, il2) = (def.il1(), def.il2());
    let cos_max = opts.max_turn.cos();
    let mut h = opts.step;
    let mut failures = 0usize;
    let mut arclength = 0.0;
    let mut zs = vec![z0];
    let mut t = t0;
    for _ in 0..opts
        .max_points
        .saturating_add(opts.max_failures)
        .saturating_add(1)
    {
        if zs.len() >= opts.max_points {
            return Ok((zs, CurveStop::MaxPoints));
        }
        if cancel() {
            return Err(ContinuationError::Cancelled);
        }
        let cur = zs[zs.len() - 1].clone();
        let pred = &cur + &t * h;
        let target = t.dot(&pred);
        let accepted = def
            .correct(&pred, &t, target, opts.tol, opts.max_newton)
            .and_then(|(z, it)| {
                let tn = def.tangent(&z, &t)?;
                (tn.dot(&t) >= cos_max).then_some((z, tn, it))
            });
        let Some((mut z, tn, it)) = accepted else {
            failures += 1;
            *rejected += 1;
            if failures > opts.max_failures {
                return Err(ContinuationError::TooManyFailures {
                    lambda: cur[il1],
                    failures,
                });
            }
            h *= 0.5;
            if h < opts.min_step {
                return Err(ContinuationError::StepTooSmall {
                    lambda: cur[il1],
                    step: h,
                    min_step: opts.min_step,
                    failures,
                });
            }
            continue;
        };
        let mut tn = tn;
        let l2 = z[il2];
        if l2 < lo || l2 > hi {
            let bound = if l2 < lo { lo } else { hi };
            if cur[il2] == bound {
                return Ok((zs, CurveStop::Bound(bound)));
            }
            let frac = (bound - cur[il2]) / (l2 - cur[il2]);
            let mut zg = &cur + (&z - &cur) * frac;
            zg[il2] = bound;
            let mut e2 = DVector::zeros(def.size());
            e2[il2] = 1.0;
            if let Some((zb, _)) =
                def.correct(&zg, &e2, bound, opts.tol, opts.max_newton.saturating_mul(2))
                && (fl..=fh).contains(&zb[il1])
            {
                zs.push(zb);
            }
            return Ok((zs, CurveStop::Bound(bound)));
        }
        if z[il1] < fl || z[il1] > fh {
            let b = if z[il1] < fl { fl } else { fh };
            return Ok((zs, CurveStop::FirstParameterBound(b)));
        }
        if def.kind == CurveKind::Hopf
            && let Some(zf) = equilibrium_fold(def, &cur, &t, &z, &tn, opts)
        {
            zs.push(zf);
            return Ok((zs, CurveStop::EquilibriumFold));
        }
        arclength += def.distance(&z, &cur);
        let closed = zs.len() >= 3
            && arclength > 3.0 * h
            && def.distance(&z, &ctx.start) < h.min(0.5 * arclength);
        def.rebase(&mut z, &mut tn);
        // the new normalisation has its own tangent: recompute it, oriented by the carried one
        let Some(tn) = def.tangent(&z, &tn) else {
            return Err(ContinuationError::Singular {
                what: "augmented Jacobian of the curve's defining system",
                lambda: z[il1],
            });
        };
        zs.push(z);
        t = tn;
        if closed {
            return Ok((zs, CurveStop::Closed));
        }
        if it <= 3 {
            h = (h * opts.grow).min(opts.max_step);
        }
    }
    Ok((zs, CurveStop::MaxPoints))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brusselator x' = A − (B + 1)x + x²y, y' = Bx − x²y; λ = (B, A). Equilibrium (A, B/A),
    /// Hopf at B = 1 + A², ω = A.
    struct Brusselator;

    impl TwoParameterSystem for Brusselator {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>) {
            let (b, a) = (l[0], l[1]);
            let (x, v) = (y[0], y[1]);
            out[0] = a - (b + 1.0) * x + x * x * v;
            out[1] = b * x - x * x * v;
        }
        fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>) {
            let b = l[0];
            let (x, v) = (y[0], y[1]);
            out[(0, 0)] = -(b + 1.0) + 2.0 * x * v;
            out[(0, 1)] = x * x;
            out[(1, 0)] = b - 2.0 * x * v;
            out[(1, 1)] = -x * x;
        }
        fn parameter_derivative(
            &self,
            y: &DVector<f64>,
            _l: [f64; 2],
            which: usize,
            out: &mut DVector<f64>,
        ) {
            if which == 0 {
                out[0] = -y[0];
                out[1] = y[0];
            } else {
                out[0] = 1.0;
                out[1] = 0.0;
            }
        }
    }

    /// Cusp x' = λ1 + λ2 x − x³: folds where 3x² = λ2, λ1 = −λ2 x + x³ = −2x³, i.e.
    /// 27 λ1² = 4 λ2³ (two branches λ1 = ±2 (λ2/3)^(3/2) meeting at the cusp (0, 0)).
    struct Cusp;

    impl TwoParameterSystem for Cusp {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>) {
            out[0] = l[0] + l[1] * y[0] - y[0].powi(3);
        }
        fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>) {
            out[(0, 0)] = l[1] - 3.0 * y[0] * y[0];
        }
        fn parameter_derivative(
            &self,
            y: &DVector<f64>,
            _l: [f64; 2],
            which: usize,
            out: &mut DVector<f64>,
        ) {
            out[0] = if which == 0 { 1.0 } else { y[0] };
        }
    }

    fn opts() -> Options {
        Options {
            max_step: 0.05,
            ..Options::default()
        }
    }

    /// analytic: the Brusselator's Hopf curve B = 1 + A², ω = A, traced over A ∈ [0.5, 3]
    /// from an approximate start, to 1e-9 at every point, and both range ends reached.
    #[test]
    fn analytic_brusselator_hopf_curve() {
        let a = 1.5;
        let y = DVector::from_column_slice(&[a, 3.2 / a]);
        let bounds = CurveBounds {
            range: (0.5, 3.0),
            first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
        };
        let cv = bifurcation_curve(
            &Brusselator,
            CurveKind::Hopf,
            &y,
            3.2,
            a,
            bounds,
            &opts(),
            &mut || false,
        )
        .unwrap();
        assert_eq!(cv.stops, vec![CurveStop::Bound(0.5), CurveStop::Bound(3.0)]);
        assert!(cv.points.len() > 20);
        for p in &cv.points {
            let (b, a) = (p.lambda[0], p.lambda[1]);
            assert!((b - (1.0 + a * a)).abs() <= 1e-9 * b, "B {b} A {a}");
            assert!((p.frequency.unwrap() - a).abs() <= 1e-9 * a);
            assert!((p.y[0] - a).abs() <= 1e-9 && (p.y[1] - b / a).abs() <= 1e-9);
        }
        // λ2 increases monotonically along this curve
        assert!(
            cv.points
                .windows(2)
                .all(|w| w[1].lambda[1] > w[0].lambda[1])
        );
        assert_eq!(cv.points.first().unwrap().lambda[1], 0.5);
        assert_eq!(cv.points.last().unwrap().lambda[1], 3.0);
        // the Brusselator's Hopf is supercritical along the whole curve: no Bautin point
        assert!(cv.codim2.is_empty());
        assert!(cv.points.iter().all(|p| p.lyapunov.unwrap() < 0.0));
    }

    /// analytic: the cusp's fold curve 27 λ1² = 4 λ2³ through the cusp, from the fold at
    /// λ2 = 3 (x = 1, λ1 = −2), over λ2 ∈ [−1, 3]... a fold curve turns at the cusp in λ2 and
    /// returns: both halves are traced, each point on the closed form to 1e-10.
    #[test]
    fn analytic_cusp_fold_curve() {
        let y = DVector::from_element(1, 1.02);
        let bounds = CurveBounds {
            range: (-1.0, 3.0),
            first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
        };
        let cv = bifurcation_curve(
            &Cusp,
            CurveKind::Fold,
            &y,
            -2.0,
            3.0,
            bounds,
            &opts(),
            &mut || false,
        )
        .unwrap();
        assert_eq!(cv.stops, vec![CurveStop::Bound(3.0), CurveStop::Bound(3.0)]);
        for p in &cv.points {
            let (l1, l2, x) = (p.lambda[0], p.lambda[1], p.y[0]);
            assert!((3.0 * x * x - l2).abs() <= 1e-10, "{x} {l2}");
            assert!((l1 + 2.0 * x.powi(3)).abs() <= 1e-10);
            assert!((27.0 * l1 * l1 - 4.0 * l2.powi(3)).abs() <= 1e-9 * (1.0 + l2.powi(3)));
        }
        // it passes through the cusp (x from 1 down to −1)
        let xs: Vec<f64> = cv.points.iter().map(|p| p.y[0]).collect();
        assert!(xs.iter().any(|&x| x > 0.99) && xs.iter().any(|&x| x < -0.99));
        assert!(cv.points.iter().all(|p| p.lambda[1] >= -1e-12));
    }

    /// hostile input: a fold asked where there is none, a Hopf where there is no complex pair,
    /// reversed and empty ranges, a start outside the range: typed errors.
    #[test]
    fn hostile_input_typed_errors() {
        let b = CurveBounds {
            range: (0.5, 3.0),
            first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
        };
        let o = opts();
        let y = DVector::from_column_slice(&[1.5, 3.2 / 1.5]);
        for range in [(3.0, 0.5), (1.0, 1.0), (f64::NAN, 1.0)] {
            let r = bifurcation_curve(
                &Brusselator,
                CurveKind::Hopf,
                &y,
                3.2,
                1.5,
                CurveBounds { range, ..b },
                &o,
                &mut || false,
            );
            assert!(
                matches!(r, Err(ContinuationError::InvalidOption { .. })),
                "{r:?}"
            );
        }
        let r = bifurcation_curve(
            &Brusselator,
            CurveKind::Hopf,
            &y,
            3.2,
            5.0,
            b,
            &o,
            &mut || false,
        );
        assert!(matches!(r, Err(ContinuationError::InvalidOption { .. })));
        // x' = λ1 + λ2 x − x³ at λ2 = −1 has no fold and, being one-dimensional, no Hopf point
        let y1 = DVector::from_element(1, 0.3);
        let bc = CurveBounds {
            range: (-2.0, 0.0),
            ..b
        };
        let r = bifurcation_curve(&Cusp, CurveKind::Fold, &y1, 0.0, -1.0, bc, &o, &mut || {
            false
        });
        assert!(
            matches!(r, Err(ContinuationError::LocationFailed { .. })),
            "{r:?}"
        );
        let r = bifurcation_curve(&Cusp, CurveKind::Hopf, &y1, 0.0, -1.0, bc, &o, &mut || {
            false
        });
        assert!(
            matches!(r, Err(ContinuationError::NoComplexPair { .. })),
            "{r:?}"
        );
        // cancellation
        let mut calls = 0;
        let r = bifurcation_curve(
            &Brusselator,
            CurveKind::Hopf,
            &y,
            3.2,
            1.5,
            b,
            &o,
            &mut || {
                calls += 1;
                calls > 3
            },
        );
        assert!(matches!(r, Err(ContinuationError::Cancelled)));
    }
}

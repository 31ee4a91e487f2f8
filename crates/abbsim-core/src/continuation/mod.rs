//! # Continuation of equilibria and their bifurcations
//!
//! A generic engine for a smooth system F(y, λ) = 0, y ∈ Rⁿ (n up to a few dozen), with analytic
//! Jacobians ([`System`]): branches of solutions by pseudo-arclength continuation, their
//! stability (eigenvalues of F_y at every point), and the located special points on them —
//! **folds**, **Hopf points** (with the frequency and the first Lyapunov coefficient) and
//! **branch points** (with branch switching). It knows nothing of rotors; the model layer
//! implements [`System`] for the balancer.
//!
//! ```
//! use abbsim_core::continuation::{continuation, Options, SpecialKind, System};
//! use nalgebra::{DMatrix, DVector};
//!
//! /// x' = λ − x²: two branches x = ±√λ meeting at the fold λ = 0.
//! struct Fold;
//! impl System for Fold {
//!     fn dim(&self) -> usize { 1 }
//!     fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) { out[0] = l - y[0] * y[0]; }
//!     fn jacobian(&self, y: &DVector<f64>, _l: f64, out: &mut DMatrix<f64>) { out[(0, 0)] = -2.0 * y[0]; }
//!     fn parameter_derivative(&self, _y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) { out[0] = 1.0; }
//! }
//!
//! let br = continuation(&Fold, &DVector::from_element(1, 1.0), 1.0, (-1.0, 2.0),
//!                       &Options::default(), &mut || false)?;
//! let fold = &br.special_points[0];
//! assert_eq!(fold.kind, SpecialKind::Fold);
//! assert!(fold.lambda.abs() < 1e-10);
//! // the stable upper half and the unstable lower half, each ending at λ = 2
//! assert!(br.points.first().unwrap().stable != br.points.last().unwrap().stable);
//! # Ok::<(), abbsim_core::continuation::ContinuationError>(())
//! ```
//!
//! ## Method
//!
//! * **Branches** ([`continuation`], [`continue_one_way`]): z = (y, λ); predictor z + h t along
//!   the unit tangent t (solution of the bordered system [F_y F_λ; t_prevᵀ] t = e_{n+1}, which
//!   keeps the orientation through folds); Newton corrector on (F(z) = 0, tᵀ(z − z_pred) = 0)
//!   with at most `max_newton` iterations. A step is accepted when the corrector converges and
//!   the new tangent turns by less than `max_turn`; the step then grows by `grow` if the
//!   corrector needed ≤ 3 iterations (up to `max_step`); a rejected step is halved, at most
//!   `max_failures` times per direction and never below `min_step` (typed errors, not panics).
//!   A branch stops when λ leaves the range (the last point is put on the bound exactly, by
//!   Newton at fixed λ from the chord of the step — from the predictor when the corrector cannot
//!   converge beyond the bound, e.g. where the system is not defined there), when it returns to
//!   its start (closed), or after `max_points`; the cancel hook is called before every step. A
//!   direction that fails part way (the step falls below `min_step`, too many rejected steps, a
//!   non-finite system, a failed eigenvalue solve) keeps the points computed so far and ends with
//!   [`StopReason::Failed`] holding the error (as AUTO keeps a branch up to its last converged
//!   point); only a failure at the start itself, invalid input and cancellation are errors.
//! * **Stability** ([`Point::eigenvalues`]): eigenvalues of F_y by the crate's Francis QR
//!   ([`crate::stability::eigenvalues_of`]), sorted by decreasing real part. The
//!   `structural_zeros` eigenvalues of smallest modulus are removed before counting unstable
//!   ones ([`Point::unstable`]).
//! * **Test functions** (between consecutive points): fold — the λ-component of the tangent
//!   changes sign; branch point — det [DG; tᵀ] changes sign (the tangent keeps its orientation,
//!   so this determinant keeps its sign on a regular branch and through folds); Hopf — the
//!   number of complex eigenvalues with Re > 0 changes by 2 while the number of real ones with
//!   Re > 0 does not (no bialternate product; a complex pair that turns real in the right
//!   half-plane, or a neutral saddle λ₁ = −λ₂, does not fire).
//! * **Location** to |Δλ| ≤ 1e-10 (1 + |λ|) and better: the Illinois variant of regula falsi on
//!   the arclength s of the step, each trial point corrected onto the branch by the same
//!   pseudo-arclength Newton, on the fold and branch-point test functions and on Re μ(s) of the
//!   crossing eigenvalue pair; a Hopf point is then polished by Newton on the Hopf system
//!   (F = 0, F_y a + ω b = 0, F_y b − ω a = 0, cᵀa = 1, cᵀb = 0) ([`locate_hopf`], which also
//!   starts from any single point near a Hopf point). [`locate_between`] does the same from any
//!   bracketing pair of solutions.
//! * **First Lyapunov coefficient** ([`lyapunov_coefficient`]): Kuznetsov's invariant formula
//!   for n-dimensional systems (*Elements of Applied Bifurcation Theory*, 3rd ed., ch. 3 and 5),
//!
//!   ```text
//!   ℓ1 = 1/(2ω) Re[ ⟨p, C(q,q,q̄)⟩ − 2⟨p, B(q, A⁻¹B(q,q̄))⟩ + ⟨p, B(q̄, (2iω − A)⁻¹B(q,q))⟩ ],
//!   A q = iω q,  Aᵀ p = −iω p,  ⟨q, q⟩ = 1,  ⟨p, q⟩ = 1,  ⟨u, v⟩ = Σ ū_i v_i,
//!   ```
//!
//!   (the normalisation of Kuznetsov's book, which MATCONT also uses as far as we know; not
//!   checked against MATCONT output). ℓ1 < 0: supercritical (a stable cycle is born on the side
//!   where the equilibrium is unstable); ℓ1 > 0: subcritical. For the normal form
//!   x' = βx − ωy + σx(x² + y²), y' = ωx + βy + σy(x² + y²) this gives **ℓ1 = 2σ/ω**; the cycle
//!   amplitude is r ≈ √(−β/σ) with σ = ℓ1·ω/2 and β the real part of the critical pair.
//! * **Branch switching** ([`switch_branch`]): at a located branch point the null space of DG
//!   is two-dimensional, {t1, φ}; the tangents of the crossing branches are the roots of the
//!   algebraic bifurcation equation ψᵀD²F[τ, τ] = 0 on that plane (ψ the left null vector; the
//!   second derivatives by differences of the Jacobian), and the engine follows the root that
//!   is not t1 both ways. If the equation is degenerate it takes φ ⟂ t1 (AUTO's choice).
//!
//! ## Structural zero eigenvalues (ERRATA 9)
//!
//! Some systems have eigenvalues that are zero on the whole branch because the solutions form
//! a k-dimensional family at each λ (the balanced balancer with n ≥ 3 balls: n − 2 exact zeros).
//! Declare them with [`Options::structural_zeros`]: the engine then follows the bordered system
//! G = (F + Wμ, Vᵀ(y − y_ref)) (W, V the singular vectors of the k smallest singular values of
//! F_y at the start; μ unfolding parameters, zero at every solution; see the source of
//! `extended.rs`), which is regular on the branch, checks that F_y really has k zero singular
//! values (typed error otherwise), and removes the k eigenvalues of smallest modulus from the
//! stability count and the Hopf test. The fold and branch-point test functions are those of the
//! bordered system, so the structural zeros never fire them. In the Lyapunov coefficient A⁻¹ is
//! the bordered inverse (the component of B(q, q̄) along the family is dropped).
//!
//! ## Periodic orbits
//!
//! [`find_cycle`] finds one periodic orbit at fixed λ by multiple shooting with fixed-step RK4 and
//! its variational equations, with its period and Floquet multipliers (see `periodic.rs`).
//! [`cycles_from_hopf`] and [`cycles_from_orbit`] follow **branches of periodic orbits** by
//! pseudo-arclength in (orbit, period, λ) with a Poincaré phase condition — from a Hopf point
//! (branch switching with the normal-form amplitude |z|² = −β/(ℓ1 ω)) or through an orbit near a
//! given state — with rotations (angles advancing by 2πk per period), Floquet multipliers at
//! every orbit (trivial and structural multipliers 1 left out of the stability count) and the
//! located **period-doubling**, **torus** and **fold** points ([`CycleSpecialKind`]); see
//! `cycles.rs` for the method and why fixed-step RK4 shooting was chosen.
//! [`cycles_from_doubling`] switches onto the branch of twice the period at a period doubling.
//! A time-periodic system (forcing of period T0) is followed as an autonomous one with the
//! forcing's phase as a coordinate that advances by 2πk per period k·T0 (a rotation), with the
//! phase condition a Poincaré section of that coordinate ([`CycleBranchOptions::section`]):
//! the orbits are then those of period k·T0 and their multipliers the Floquet multipliers of
//! the forced system plus the trivial 1 of the phase.
//!
//! Not yet here (issue 13): collocation with an adaptive mesh, branch points of cycles
//! (symmetry-breaking pitchforks of cycles are not detected); codimension-2 points on
//! two-parameter curves are bracketed, not located.
//!
//! ## Two-parameter curves
//!
//! [`bifurcation_curve`] follows curves of Hopf points and folds of a [`TwoParameterSystem`]
//! (the defining systems and their normalisation: see the source of `curves.rs`).

mod arclength;
mod curves;
mod cycles;
mod error;
mod extended;
mod hopf;
mod periodic;
mod spectrum;
mod switching;
mod system;
mod test_functions;

pub use arclength::{continuation, continue_one_way};
pub use curves::{
    Codim2, Curve, CurveBounds, CurveKind, CurvePoint, CurveStop, RESOLVED, Slice,
    TwoParameterSystem, bifurcation_curve,
};
pub use cycles::{
    CycleBranch, CycleBranchOptions, CyclePoint, CycleSpecialKind, CycleSpecialPoint, CycleStop,
    MAX_CYCLE_BYTES, MAX_STEPS_PER_PERIOD, cycle_bytes, cycles_from_doubling, cycles_from_hopf,
    cycles_from_orbit, orbit_max, sample_orbit,
};
pub use error::ContinuationError;
pub use hopf::{Hopf, locate_family_hopf, locate_hopf, lyapunov_coefficient, lyapunov_with_error};
pub use periodic::{Cycle, CycleOptions, find_cycle};
pub use switching::switch_branch;
pub use system::{System, fd_second_derivative, fd_third_derivative};
pub use test_functions::locate_between;

use nalgebra::{Complex, DVector};

/// Options of the continuation engine. Units of steps are those of the arclength in (y, λ).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// First step (arclength). Default 0.01.
    pub step: f64,
    /// Smallest step before giving up ([`ContinuationError::StepTooSmall`]). Default 1e-8.
    pub min_step: f64,
    /// Largest step. Default 0.1.
    pub max_step: f64,
    /// Step growth factor after a corrector that converged in ≤ 3 iterations. Default 1.5.
    pub grow: f64,
    /// Largest number of points per direction (the start included). Default 2,000.
    pub max_points: usize,
    /// Corrector iterations per step. Default 8.
    pub max_newton: usize,
    /// Newton tolerance: stop when ‖Δz‖∞ ≤ tol (1 + ‖z‖∞). Default 1e-11.
    pub tol: f64,
    /// Rejected steps allowed per direction ([`ContinuationError::TooManyFailures`]). Default 60.
    pub max_failures: usize,
    /// Largest angle between consecutive tangents, rad; a step that turns more is rejected and
    /// halved. Default 0.5.
    pub max_turn: f64,
    /// Number k of structurally zero eigenvalues of F_y on the branch (see the module docs).
    /// Default 0.
    pub structural_zeros: usize,
    /// Locate folds. Default true.
    pub detect_folds: bool,
    /// Locate Hopf points (with frequency and ℓ1). Default true.
    pub detect_hopf: bool,
    /// Locate branch points. Default true.
    pub detect_branch_points: bool,
    /// Iteration cap of every location (regula falsi, Newton on the Hopf system). Default 60.
    pub max_location_iterations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            step: 0.01,
            min_step: 1e-8,
            max_step: 0.1,
            grow: 1.5,
            max_points: 2000,
            max_newton: 8,
            tol: 1e-11,
            max_failures: 60,
            max_turn: 0.5,
            structural_zeros: 0,
            detect_folds: true,
            detect_hopf: true,
            detect_branch_points: true,
            max_location_iterations: 60,
        }
    }
}

impl Options {
    /// Checks every option; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ContinuationError> {
        let pos = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ContinuationError::option(
                    name,
                    v,
                    "must be finite and positive",
                ))
            }
        };
        pos("step", self.step)?;
        pos("min_step", self.min_step)?;
        pos("max_step", self.max_step)?;
        pos("tol", self.tol)?;
        pos("max_turn", self.max_turn)?;
        if !(self.min_step <= self.step && self.step <= self.max_step) {
            return Err(ContinuationError::option(
                "step",
                format!(
                    "{} (min_step {}, max_step {})",
                    self.step, self.min_step, self.max_step
                ),
                "must satisfy min_step <= step <= max_step",
            ));
        }
        if !(self.grow.is_finite() && self.grow >= 1.0) {
            return Err(ContinuationError::option(
                "grow",
                self.grow,
                "must be finite and >= 1",
            ));
        }
        if self.max_points < 2 {
            return Err(ContinuationError::option(
                "max_points",
                self.max_points,
                "must be at least 2",
            ));
        }
        if self.max_newton == 0 || self.max_location_iterations == 0 {
            return Err(ContinuationError::option(
                "max_newton",
                self.max_newton.min(self.max_location_iterations),
                "iteration caps must be positive",
            ));
        }
        Ok(())
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The parameter λ.
    pub lambda: f64,
    /// The solution y (n values).
    pub y: DVector<f64>,
    /// All n eigenvalues of F_y (structural zeros included), by decreasing real part.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Eigenvalues with Re > 0 after removing the `structural_zeros` of smallest modulus.
    pub unstable: usize,
    /// `unstable == 0`.
    pub stable: bool,
}

/// Kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecialKind {
    /// Limit point: the branch turns back in λ (a real eigenvalue crosses zero).
    Fold,
    /// A complex pair ±iω crosses the imaginary axis.
    Hopf,
    /// Two branches cross (det of the augmented Jacobian changes sign).
    BranchPoint,
}

impl SpecialKind {
    /// `"fold"`, `"hopf"`, `"branch_point"` (the names of the Python contract).
    pub fn name(self) -> &'static str {
        match self {
            Self::Fold => "fold",
            Self::Hopf => "hopf",
            Self::BranchPoint => "branch_point",
        }
    }
}

/// A located special point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// What it is.
    pub kind: SpecialKind,
    /// The parameter λ, located (see `located`).
    pub lambda: f64,
    /// The solution y there.
    pub y: DVector<f64>,
    /// Unit tangent of the branch there, (y, λ) (n + 1 values).
    pub tangent: DVector<f64>,
    /// Hopf: ω, the imaginary part of the critical pair (rad per unit of the system's time).
    pub frequency: Option<f64>,
    /// Hopf: the first Lyapunov coefficient ℓ1 (module docs for the normalisation); < 0
    /// supercritical, > 0 subcritical.
    pub lyapunov: Option<f64>,
    /// The point lies between `points[after]` and `points[after + 1]` of its branch.
    pub after: usize,
    /// `true` if the location converged (to |Δλ| ≤ 1e-10 (1 + |λ|)); `false` leaves the best
    /// bracketed estimate.
    pub located: bool,
}

/// Why a direction of a branch ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// λ reached this end of the range (the last point lies on it).
    ParameterBound(f64),
    /// The branch returned to its start.
    Closed,
    /// `max_points` reached.
    MaxPoints,
    /// The direction failed part way (the corrector kept failing, the system returned a
    /// non-finite value, a linear system or the eigenvalue solver failed): the branch holds the
    /// points computed before the failure, and this is the error, with its numbers. Cancellation
    /// and invalid input are never a stop: they end the call with an error.
    Failed(ContinuationError),
}

impl StopReason {
    /// `"parameter_bound"`, `"closed"`, `"max_points"`, or for [`StopReason::Failed`] the kind of
    /// failure: `"no_convergence"` (step too small or too many rejected steps), `"non_finite"`,
    /// `"singular"`, `"eigenvalues"`, `"failed"` (any other).
    pub fn name(&self) -> &'static str {
        match self {
            Self::ParameterBound(_) => "parameter_bound",
            Self::Closed => "closed",
            Self::MaxPoints => "max_points",
            Self::Failed(e) => match e {
                ContinuationError::StepTooSmall { .. }
                | ContinuationError::TooManyFailures { .. } => "no_convergence",
                ContinuationError::NonFinite { .. } => "non_finite",
                ContinuationError::Singular { .. } => "singular",
                ContinuationError::Eigen(_) => "eigenvalues",
                _ => "failed",
            },
        }
    }

    /// `true` for [`StopReason::Failed`].
    pub fn is_failure(&self) -> bool {
        matches!(self, Self::Failed(_))
    }
}

/// Whether an error met while tracing one direction ends only that direction (a stop, the
/// points so far kept) rather than the whole call: every numerical failure does; cancellation
/// and invalid input do not.
pub(crate) fn is_stop(e: &ContinuationError) -> bool {
    !matches!(
        e,
        ContinuationError::Cancelled | ContinuationError::InvalidOption { .. }
    )
}

/// A branch of solutions, ordered along its arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The points, in order (for a two-way branch: from the end of the backward direction
    /// through the start to the end of the forward direction).
    pub points: Vec<Point>,
    /// Located special points, in branch order.
    pub special_points: Vec<SpecialPoint>,
    /// Why each traced direction ended (backward first for a two-way branch); a direction that
    /// failed part way ends with [`StopReason::Failed`] and its points are kept.
    pub stops: Vec<StopReason>,
    /// Index of the start in `points`.
    pub start: usize,
    /// Rejected steps (all directions).
    pub rejected_steps: usize,
    /// Corrector Newton iterations (all directions).
    pub newton_iterations: usize,
}

impl Branch {
    /// The parameter along the branch.
    pub fn parameter(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.lambda).collect()
    }

    /// `true` if a direction ended because the branch closed.
    pub fn closed(&self) -> bool {
        self.stops.contains(&StopReason::Closed)
    }

    /// The first failure among the stops, if a direction failed part way.
    pub fn failure(&self) -> Option<&ContinuationError> {
        self.stops.iter().find_map(|s| match s {
            StopReason::Failed(e) => Some(e),
            _ => None,
        })
    }
}

/// Validates `(y0, λ0, range)` against the system.
pub(crate) fn validate_start<S: System + ?Sized>(
    sys: &S,
    y0: &DVector<f64>,
    lambda0: f64,
    range: (f64, f64),
    opts: &Options,
) -> Result<(), ContinuationError> {
    validate_point(sys, y0, lambda0, opts)?;
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(ContinuationError::option(
            "range",
            format!("({lo}, {hi})"),
            "must be finite",
        ));
    }
    if lo >= hi {
        return Err(ContinuationError::option(
            "range",
            format!("({lo}, {hi})"),
            "must be non-empty and increasing (lo < hi)",
        ));
    }
    if !(lo <= lambda0 && lambda0 <= hi) {
        return Err(ContinuationError::option(
            "lambda0",
            lambda0,
            "must lie in the range",
        ));
    }
    Ok(())
}

/// Validates options and a point `(y0, λ0)` against the system.
pub(crate) fn validate_point<S: System + ?Sized>(
    sys: &S,
    y0: &DVector<f64>,
    lambda0: f64,
    opts: &Options,
) -> Result<(), ContinuationError> {
    opts.validate()?;
    let n = sys.dim();
    if n == 0 {
        return Err(ContinuationError::option(
            "dim",
            0,
            "the system must have at least one unknown",
        ));
    }
    if y0.len() != n {
        return Err(ContinuationError::option(
            "y0",
            format!("length {}", y0.len()),
            "must have the system's dimension",
        ));
    }
    if !extended::all_finite_v(y0) {
        return Err(ContinuationError::option(
            "y0",
            format!("{:?}", y0.as_slice()),
            "must be finite",
        ));
    }
    if !lambda0.is_finite() {
        return Err(ContinuationError::option(
            "lambda0",
            lambda0,
            "must be finite",
        ));
    }
    if opts.structural_zeros >= n {
        return Err(ContinuationError::option(
            "structural_zeros",
            opts.structural_zeros,
            "must be less than the system's dimension",
        ));
    }
    Ok(())
}

//! Linear stability of the balanced state: eigenvalues, the characteristic polynomial, the
//! Routh–Hurwitz test and a [`Verdict`] with the spectral abscissa.
//!
//! # Method
//!
//! Everything is solved on the scaled model ([`Model::scaled`]: for a built-in rotor its
//! non-dimensional parameter set, mass M, length R, time 1/ω0), whose entries are of order one;
//! eigenvalues come out as λ/ω0 and are reported in rad/s (× ω0). The SI state matrix mixes
//! entries from 1e-3 to 1e5.
//!
//! * **The door**: every function here takes a [`Model`] (a parameter set is turned into one by
//!   [`Model::new`] at the entry point). The one engine is [`Problem`]: the model's balanced
//!   state ([`Model::balance`], any number of races) prepared once, evaluated at any spin speed
//!   (a map row reuses it along ω).
//! * **Eigenvalues** ([`analyze`]): the state matrix of [`crate::linearize`] about the balanced
//!   state of the scaled model (for a race of n ≥ 3 balls the exactly equivalent pencil with
//!   its balls reduced to the two combinations along sin φ and cos φ, plus the analytic roots
//!   0 and −D/(mR²) of its other n − 2 ball motions: 12 × 12 for the paper's rotor), balanced and
//!   reduced to Hessenberg form, Francis double-shift QR with exceptional shifts and a cap of 60
//!   sweeps per eigenvalue ([`eigenvalues_of`]; nalgebra's `Schur::try_new` has no exceptional
//!   shifts and did not converge on the n ≥ 5 state matrices).
//! * **Sizes of finite-element rotors** (state dimension above 12, e.g. 20–400 rotor
//!   coordinates): the general path. Once per [`Problem`], the tangents at the balanced state
//!   are split into their exact polynomial in ω (K0 + ωK1 + ω²K2, C0 + ωC1, checked at a fourth
//!   speed) and `−M⁻¹` of each is solved through a Cholesky factorization of the (reduced) mass
//!   matrix (LU where it is not symmetric), never an explicit inverse; per speed the state
//!   matrix is assembled in O(N²), balanced (exactly, powers of 2) and its eigenvalues computed
//!   by faer 0.24 (Hessenberg reduction, multishift QR with aggressive early deflation,
//!   sequential) from dimension [`FAER_MIN_DIM`] = 128 on, by the EISPACK QR below it (faster
//!   there, measured): O(N³) time and O(N²) memory per solve. A problem whose general path would
//!   need more than [`MAX_PROBLEM_BYTES`] = 1 GiB ([`general_path_bytes`], about 200 bytes ×
//!   ndof², so above ≈ 2,300 coordinates) is refused up front ([`check_problem_size`]: an
//!   [`crate::AbbError::InvalidOption`] named `model size`). One eigen-solve is not interruptible
//!   (0.7 s at 400 rotor coordinates, state matrix 804 × 804, measured in a release build on a
//!   loaded shared machine); the scans that make many
//!   ([`onset_speeds_with_cancel`], the maps) poll their cancellation hook between solves. Above
//!   [`POLY_MAX_DIM`] = 24 the characteristic polynomial is not formed (its coefficients leave
//!   the floating-point range for an FE spectrum, and its Routh–Hurwitz test was a tie in every
//!   case measured): [`StabilityReport::char_poly`] is empty, `routh_hurwitz` is `None`, and the
//!   verdict is the eigenvalue verdict by the rules below.
//! * **Characteristic polynomial** ([`StabilityReport::char_poly`]): where the model has the
//!   disk-on-shaft structure ([`crate::model::DiskOnShaft`], detected from its matrices: the
//!   paper's rotor) and one race of n ≥ 2 balls, the exact structured expansion
//!   `det P = d^(n−2) det Q` of the `detq` submodule (degree 12 part `det Q`), with a bound on the
//!   error of every coefficient; otherwise Hessenberg + La Budde on the (reduced) state matrix
//!   ([`crate::linalg::charpoly`]).
//! * **Routh–Hurwitz** on the degree-12 part (after removing the structural zero roots) with
//!   the error bounds propagated through the array (`routh` submodule): it decides only when
//!   every first-column entry is certified by more than 8 × its error bound, otherwise it is a
//!   tie and [`verdict_fast`] falls back to eigenvalues. Measured (tests/stability.rs,
//!   `report_fallbacks_on_figure_grids`): no fallback on the five figure-3/4 grids at
//!   501 × 201 (433,365 cells with an equilibrium), 266 of 200,000 random parameter points
//!   (0.13 %), and no disagreement with the eigenvalue verdict in either.
//!
//! # Other rotors
//!
//! Nothing here asks which rotor a model is. The reduction of many-ball races is exact for any
//! rotor, because the ball columns of M, C, K at a balanced state are non-zero only in the rotor
//! rows of the race's centre, with entries ∝ sin φ_j, cos φ_j, and each race's ball block is
//! d_k(λ)·I. A model without the disk-on-shaft structure (the Jeffcott rotor, the rigid
//! two-plane rotor, rotors given as matrices) takes the general polynomial (about 3 µs more per
//! map cell than the structured expansion, and never wrong). The structural zeros are counted
//! per race by the rule below; the conservative case needs no ball drag, no damping and no
//! circulatory terms in the model's matrices ([`Model::is_conservative`]).
//!
//! # Structural zero roots (ERRATA 9)
//!
//! At the balanced state `K` has non-zero ball columns only in the rotor rows of each race's
//! centre (the x, y rows of the paper's rotor), where ball i contributes
//! `mRω²(sin φ_i, −cos φ_i)`. Its kernel is the set of ball motions with
//! `Σ sin φ_i δφ_i = Σ cos φ_i δφ_i = 0` (moving along the family of eq. 24), of dimension
//! `n − r` per race with `r` = 0 at ω = 0, 1 when the ball directions are collinear (one ball;
//! two opposite balls at ε = 0; all balls at π when n·m·R = M·ε), 2 otherwise. Left and right kernels
//! coincide and `C` restricted to them is `D·I`, so for D > 0 the zero root has multiplicity
//! exactly `n − r` (semisimple); for D = 0 it is `2(n − r)` (Jordan blocks: drift). These counts
//! are decided from the parameters, never from the size of computed roots: the polynomial's
//! lowest coefficients are set to zero (λ^z factored out) and the z computed eigenvalues closest
//! to 0 are replaced by exact zeros.
//!
//! # Verdict
//!
//! The verdict of [`analyze`] (and of [`verdict_fast`]) is the Routh–Hurwitz verdict where the
//! test certifies one, and the eigenvalue verdict below where it is a tie; at 12,000 random
//! parameter points the two never disagree (tests/stability.rs), but where a real part is
//! smaller than the eigenvalue error (D ≈ 1e-19 at ω = 0, say) the certified sign is the one
//! to trust. [`analyze`] and [`abscissa_and_verdict`] (the full map) skip the test where the
//! eigenvalues are decisive: the abscissa farther from 0 than [`DECISIVE_REL`] = 1e-6 of the
//! spectral radius (outside the conservative case), a million times the eigenvalue error, where
//! a certified Routh–Hurwitz verdict cannot differ (the `routh_hurwitz` field of the report is
//! still computed, and the tests check that it agrees).
//!
//! Let the *remaining spectrum* be the eigenvalues other than the structural zeros.
//! `Unstable` if one has Re λ > 0; otherwise `Marginal` if one has Re λ = 0, or if there are
//! structural zeros other than the n − 2 simple ones of the n ≥ 3 family (that is: at ω = 0,
//! at the collinear configurations, or with D = 0), since the perturbation then does not die
//! out; otherwise `Stable`. For n ≥ 3 with D > 0 the n − 2 family zeros are left out, as the
//! balancer then settles to a nearby member of the family (issue 5).
//! `NoEquilibrium` when n·m·R < M·ε. The spectral abscissa is the largest Re λ of the
//! remaining spectrum, rad/s.
//!
//! **Conservative case.** With no dissipation at all (D = c_t = c_r = 0) the linearization at
//! the balanced state is conservative (M and K symmetric, C skew: gyroscopic), so its spectrum is
//! symmetric about the imaginary axis and it is never asymptotically stable; there, and only
//! there, roots with |Re λ| ≤ [`CONSERVATIVE_REL`] · max|λ| count as on the axis: the verdict is
//! `Marginal` if all are, `Unstable` otherwise (the Routh array of the even polynomial is a tie).
//!
//! ```
//! use abbsim_core::{stability::{analyze, verdict_fast, Verdict}, Model, Param, Params};
//! let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
//! let model = Model::new(&p);
//! let rep = analyze(&model).unwrap();
//! assert_eq!(rep.verdict, Verdict::Stable);
//! assert!(rep.abscissa < 0.0);
//! assert_eq!(verdict_fast(&model).unwrap().verdict, Verdict::Stable);
//! ```

mod detq;
mod engine;
pub mod floquet;
mod general;
mod onset;
mod routh;
mod structural;

pub use crate::linalg::eigen::eigenvalues_of;
pub use engine::{POLY_MAX_DIM, Problem};
pub use general::{FAER_MIN_DIM, MAX_PROBLEM_BYTES, check_problem_size, general_path_bytes};
pub use onset::{
    FLOQUET_REAL_ANGLE, FLOQUET_SCAN_POINTS, FloquetKind, FloquetPoint, ONSET_CANCEL_POLL,
    ONSET_SCAN_REL, ONSET_SCAN_STEP, floquet_points_in, floquet_points_with_cancel, onset_speeds,
    onset_speeds_with_cancel,
};

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::model::Model;

/// Stability verdict of the balanced state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Verdict {
    /// Every non-structural root has Re λ < 0 (and the structural zeros, if any, are the
    /// simple ones of the n ≥ 3 family).
    Stable,
    /// A root has Re λ > 0.
    Unstable,
    /// No root has Re λ > 0, but a root lies on the imaginary axis or a degenerate structural
    /// zero is present (ω = 0, collinear balls, or D = 0 with structural zeros).
    Marginal,
    /// No balanced state exists: n·m·R < M·ε.
    NoEquilibrium,
}

impl Verdict {
    /// `"stable"`, `"unstable"`, `"marginal"` or `"no_equilibrium"`.
    pub fn name(&self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Unstable => "unstable",
            Verdict::Marginal => "marginal",
            Verdict::NoEquilibrium => "no_equilibrium",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Full stability analysis of the balanced state.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityReport {
    /// The verdict: the eigenvalue verdict where the abscissa is decisive (|abscissa| >
    /// [`DECISIVE_REL`] × spectral radius), else the Routh–Hurwitz verdict where it is certified,
    /// else the eigenvalue verdict (they agree except where |Re λ| is below the eigenvalue error,
    /// ≈ 1e-16 ω0).
    pub verdict: Verdict,
    /// The verdict from the eigenvalues alone (same rules), for cross-checks.
    pub eigen_verdict: Verdict,
    /// Spectral abscissa of the remaining (non-structural) spectrum, rad/s; NaN only for
    /// `NoEquilibrium`.
    pub abscissa: f64,
    /// All 2·ndof eigenvalues of the state matrix (2n + 8 for the paper's rotor), rad/s, the structural zeros set to exactly
    /// 0, sorted by decreasing real part then decreasing imaginary part. Empty for
    /// `NoEquilibrium`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The Routh–Hurwitz verdict on the characteristic polynomial (same rule for Marginal),
    /// or None where it is a tie within the coefficient error bounds or no polynomial is formed
    /// (state matrix above [`POLY_MAX_DIM`] without a structured polynomial).
    pub routh_hurwitz: Option<Verdict>,
    /// det(λI − A) of the scaled problem (λ in units of the model's ω0, [`Model::scaled`]),
    /// ascending, monic, 2·ndof + 1 coefficients; `char_poly[0] = det(K)/det(M)`; the structural-zero coefficients
    /// are exactly 0. Empty for `NoEquilibrium`, and where the state matrix is larger than
    /// [`POLY_MAX_DIM`] without a structured polynomial (finite-element sizes: not formed).
    pub char_poly: Vec<f64>,
    /// The balanced state q* = (0 … 0, φ*) (rotor coordinates, then the ball angles), SI;
    /// empty for `NoEquilibrium`.
    pub equilibrium: Vec<f64>,
    /// Number of structural zero roots removed (ERRATA 9).
    pub structural_zeros: usize,
    /// Anisotropic supports only (the spinning-frame equations are periodic, module
    /// [`floquet`]): the Floquet multipliers ρ, the eigenvalues of the monodromy matrix over one
    /// period, the structural ones set to exactly 1, sorted by decreasing |ρ|. Then
    /// `eigenvalues` holds the Floquet exponents `ln ρ / T` (rad/s, principal branch: Im in
    /// (−Ω, Ω]; spinning frame), `abscissa` the largest `ln|ρ| / T` (the growth rate) and there
    /// is no characteristic polynomial. Empty for isotropic supports and at Ω = 0 (where the
    /// equations are autonomous).
    pub multipliers: Vec<Complex<f64>>,
    /// The period T = π/Ω of the Floquet analysis, s (`None`: autonomous equations).
    pub period: Option<f64>,
}

impl StabilityReport {
    /// The report of parameters without a balanced state: verdict `NoEquilibrium`,
    /// abscissa NaN, empty vectors.
    pub fn no_equilibrium() -> Self {
        StabilityReport {
            verdict: Verdict::NoEquilibrium,
            eigen_verdict: Verdict::NoEquilibrium,
            abscissa: f64::NAN,
            eigenvalues: Vec::new(),
            routh_hurwitz: Some(Verdict::NoEquilibrium),
            char_poly: Vec::new(),
            equilibrium: Vec::new(),
            structural_zeros: 0,
            multipliers: Vec::new(),
            period: None,
        }
    }
}

/// Verdict of the fast path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastVerdict {
    /// The verdict, equal to [`analyze`]'s.
    pub verdict: Verdict,
    /// Spectral abscissa in rad/s, only when the eigenvalue fallback ran.
    pub abscissa: Option<f64>,
    /// Whether the Routh–Hurwitz test was a tie (or had no polynomial: above [`POLY_MAX_DIM`]) and
    /// eigenvalues decided.
    pub fell_back: bool,
}

/// A change of verdict along ω/ω0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Onset {
    /// ω/ω0 of the transition (bisected to 1e-9 relative), ω0 the model's frequency unit
    /// ([`Problem::omega0`]; for a built-in rotor the paper's ω0 = √(12EI/(ML³))).
    pub omega_ratio: f64,
    /// The same speed in rad/s (`omega_ratio` × ω0).
    pub omega: f64,
    /// Verdict just below.
    pub from: Verdict,
    /// Verdict just above.
    pub to: Verdict,
}

/// Relative size, against the spectral radius, below which |Re λ| counts as zero in the
/// conservative case only (see [`Verdict`]).
pub const CONSERVATIVE_REL: f64 = 1e-8;

/// Relative size of the abscissa, against the spectral radius, beyond which the eigenvalue
/// verdict of [`analyze`] is final without consulting the Routh–Hurwitz test (see [`Verdict`]).
/// The eigenvalue error is about 1e-16 of the radius for the well-conditioned spectra here, and
/// ≈ 1e-8 (√ε) at a double root.
pub const DECISIVE_REL: f64 = 1e-6;

/// The verdict and spectral abscissa of [`abscissa_and_verdict`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerdictAbscissa {
    /// The verdict, equal to [`analyze`]'s `verdict`.
    pub verdict: Verdict,
    /// Spectral abscissa of the remaining (non-structural) spectrum, rad/s, bit for bit
    /// [`analyze`]'s `abscissa`; NaN for `NoEquilibrium`.
    pub abscissa: f64,
}

/// Full analysis of the balanced state of `model` at its spin speed: eigenvalues, abscissa,
/// characteristic polynomial and Routh–Hurwitz (see the module docs for the method and the
/// verdict rule). `Problem::new(model).analyze(model.omega())`.
///
/// # Errors
/// [`crate::AbbError::Eigen`] if the eigenvalue iteration does not converge. A missing balanced
/// state is not an error: the report has `verdict = NoEquilibrium`, `abscissa = NaN` and empty
/// vectors.
pub fn analyze(model: &Model) -> Result<StabilityReport> {
    Problem::new(model).analyze(model.omega())
}

/// Fast verdict of the balanced state of `model` at its spin speed: Routh–Hurwitz on the
/// characteristic polynomial with certified signs, falling back to eigenvalues (the same
/// computation as [`analyze`]) when the test is a tie ([`Problem::verdict_fast`]).
///
/// # Errors
/// [`crate::AbbError::Eigen`] if the fallback's eigenvalue iteration does not converge.
pub fn verdict_fast(model: &Model) -> Result<FastVerdict> {
    Problem::new(model).verdict_fast(model.omega())
}

/// The verdict and spectral abscissa (rad/s) of the balanced state of `model`: bit for bit
/// [`analyze`]'s `verdict` and `abscissa`, without the eigenvalue list, the characteristic
/// polynomial or the equilibrium ([`Problem::abscissa_and_verdict`]: the per-cell computation of
/// the full stability map).
///
/// ```
/// use abbsim_core::{stability::{abscissa_and_verdict, analyze}, Model, Param, Params};
/// let m = Model::new(&Params::paper().with(Param::OmegaRatio, 3.0).unwrap());
/// let (lean, full) = (abscissa_and_verdict(&m).unwrap(), analyze(&m).unwrap());
/// assert_eq!(lean.verdict, full.verdict);
/// assert_eq!(lean.abscissa.to_bits(), full.abscissa.to_bits());
/// ```
///
/// # Errors
/// [`crate::AbbError::Eigen`] if the eigenvalue iteration does not converge.
pub fn abscissa_and_verdict(model: &Model) -> Result<VerdictAbscissa> {
    Problem::new(model).abscissa_and_verdict(model.omega())
}

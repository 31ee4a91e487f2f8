//! Linear stability of the balanced state: eigenvalues, the characteristic polynomial, the
//! Routh–Hurwitz test and a [`Verdict`] with the spectral abscissa.
//!
//! # Method
//!
//! Everything is solved on the non-dimensional system ([`Params::nondimensional`]: mass M,
//! length R, time 1/ω0), whose entries are of order one; eigenvalues come out as λ/ω0 and are
//! reported in rad/s (× ω0). The SI state matrix mixes entries from 1e-3 to 1e5.
//!
//! * **Eigenvalues** ([`analyze`]): the state matrix of [`crate::linearize`] about
//!   [`crate::equilibrium::balanced_state`] (for n ≥ 3 the exactly equivalent 12 × 12 pencil on
//!   (x, y, α, β) and the two ball combinations along sin φ and cos φ, plus the analytic roots
//!   0 and −D/(mR²) of the other n − 2 ball motions), balanced and reduced to Hessenberg form, Francis
//!   double-shift QR with exceptional shifts and a cap of 60 sweeps per eigenvalue
//!   ([`eigenvalues_of`]; nalgebra's `Schur::try_new` has no exceptional shifts and did not
//!   converge on the n ≥ 5 state matrices).
//! * **Characteristic polynomial** ([`StabilityReport::char_poly`]): for n ≥ 2 the exact
//!   structured expansion `det P = d^(n−2) det Q` of the `charpoly` submodule (degree 12 part
//!   `det Q`), with a bound on the error of every coefficient; for n = 1 Hessenberg + La Budde.
//! * **Routh–Hurwitz** on the degree-12 part (after removing the structural zero roots) with
//!   the error bounds propagated through the array (`routh` submodule): it decides only when
//!   every first-column entry is certified by more than 8 × its error bound, otherwise it is a
//!   tie and [`verdict_fast`] falls back to eigenvalues. Measured (tests/stability.rs,
//!   `report_fallbacks_on_figure_grids`): no fallback on the five figure-3/4 grids at
//!   501 × 201 (433,365 cells with an equilibrium), 266 of 200,000 random parameter points
//!   (0.13 %), and no disagreement with the eigenvalue verdict in either.
//!
//! # Other rotors (issue 12)
//!
//! The analyses take the model of [`Params::rotor`]. The paper's rotor keeps every fast path
//! bit for bit (the reduced 12 × 12 pencil, the exact structured `det Q`, Routh–Hurwitz). For
//! other rotors (`jeffcott`) the same reduction to the rotor coordinates plus the two ball
//! combinations is exact, because the ball columns of M, C, K at the balanced state are again
//! non-zero only in the translation rows of the race's node (the tilted-plane terms vanish at
//! α = β = 0, and the Jeffcott race has none), with entries ∝ sin φ_j, cos φ_j, and the ball
//! block is d(λ)·I: the pencil is 2(nr + 2) (8 × 8 for Jeffcott). Its characteristic polynomial
//! comes from the general route (Hessenberg + La Budde with error bounds, the `charpoly` module's
//! `generic`), not from the paper's formulas: about 3 µs more per cell than the structured
//! expansion, and never wrong. The structural zeros are counted per race by the rule below —
//! it depends only on the race's ball directions, ω and D, so it holds for any rotor whose race
//! sits on a translation pair; the conservative case needs D = c_t = 0 and, for a rotor that
//! tilts, c_r = 0.
//!
//! # Structural zero roots (ERRATA 9)
//!
//! At the balanced state `K` has non-zero ball columns only in the x, y rows, where ball i
//! contributes `mRω²(sin φ_i, −cos φ_i)`. Its kernel is the set of ball motions with
//! `Σ sin φ_i δφ_i = Σ cos φ_i δφ_i = 0` (moving along the family of eq. 24), of dimension
//! `n − r` with `r` = 0 at ω = 0, 1 when the ball directions are collinear (one ball; two
//! opposite balls at ε = 0; all balls at π when n·m·R = M·ε), 2 otherwise. Left and right kernels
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
//! use abbsim_core::{stability::{analyze, verdict_fast, Verdict}, Param, Params};
//! let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
//! let rep = analyze(&p).unwrap();
//! assert_eq!(rep.verdict, Verdict::Stable);
//! assert!(rep.abscissa < 0.0);
//! assert_eq!(verdict_fast(&p).unwrap().verdict, Verdict::Stable);
//! ```

mod charpoly;
mod eigen;
mod model;
mod routh;
mod two_plane;

pub use model::{analyze_model, balanced_state_of_model};

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use crate::equilibrium::{BalancedShape, balanced_each};
use crate::error::{AbbError, Result};
use crate::model::{Model, RotorKind};
use crate::params::{Param, Params};

use routh::Routh;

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
    /// All 2n + 8 eigenvalues of the state matrix, rad/s, the structural zeros set to exactly
    /// 0, sorted by decreasing real part then decreasing imaginary part. Empty for
    /// `NoEquilibrium`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The Routh–Hurwitz verdict on the characteristic polynomial (same rule for Marginal),
    /// or None where it is a tie within the coefficient error bounds.
    pub routh_hurwitz: Option<Verdict>,
    /// det(λI − A) of the non-dimensional problem (λ in units of ω0), ascending, monic,
    /// 2n + 9 coefficients; `char_poly[0] = det(K)/det(M)`; the structural-zero coefficients
    /// are exactly 0. Empty for `NoEquilibrium`.
    pub char_poly: Vec<f64>,
    /// The balanced state q* = (0, 0, 0, 0, φ*), SI; empty for `NoEquilibrium`.
    pub equilibrium: Vec<f64>,
    /// Number of structural zero roots removed (ERRATA 9).
    pub structural_zeros: usize,
}

impl StabilityReport {
    /// The report of parameters without a balanced state: verdict `NoEquilibrium`,
    /// abscissa NaN, empty vectors.
    pub(crate) fn no_equilibrium() -> Self {
        StabilityReport {
            verdict: Verdict::NoEquilibrium,
            eigen_verdict: Verdict::NoEquilibrium,
            abscissa: f64::NAN,
            eigenvalues: Vec::new(),
            routh_hurwitz: Some(Verdict::NoEquilibrium),
            char_poly: Vec::new(),
            equilibrium: Vec::new(),
            structural_zeros: 0,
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
    /// Whether the Routh–Hurwitz test was a tie and eigenvalues decided.
    pub fell_back: bool,
}

/// A change of verdict along ω/ω0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Onset {
    /// ω/ω0 of the transition (bisected to 1e-9 relative).
    pub omega_ratio: f64,
    /// Verdict just below.
    pub from: Verdict,
    /// Verdict just above.
    pub to: Verdict,
}

/// Counts of structural zero roots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Structural {
    /// Total number of structural zero roots of the full spectrum.
    total: usize,
    /// Of which in the degree-12 factor det Q (n ≥ 2).
    in_q: usize,
    /// Whether they make the verdict Marginal (anything but the simple n ≥ 3 family zeros).
    degenerate: bool,
    /// No dissipation at all (D = c_t = c_r = 0): the linearization is conservative.
    conservative: bool,
}

/// The structural zero roots of one race of `n` balls (the rule of the module docs, ERRATA 9):
/// `(total, in_q, degenerate)` — the count in the full spectrum, the count inside the degree-12
/// factor det Q (n ≥ 2), and whether they make the verdict Marginal. `spinning` is ω ≠ 0,
/// `collinear` whether the balls' directions are collinear, `drag` whether D > 0. The one rule
/// behind [`structural`] (the built-in rotors) and the per-race count of [`analyze_model`].
pub(crate) fn race_structural_zeros(
    n: usize,
    spinning: bool,
    collinear: bool,
    drag: bool,
) -> (usize, usize, bool) {
    let rank = if !spinning {
        0
    } else if collinear {
        1
    } else {
        2
    }
    .min(n);
    let mult = if drag { 1 } else { 2 };
    let total = (n - rank) * mult;
    let in_q = if n >= 2 { (2 - rank) * mult } else { 0 };
    let degenerate = in_q > 0 || (total > 0 && mult == 2) || (n == 1 && total > 0);
    (total, in_q, degenerate)
}

fn structural(nd: &Params, shape: &BalancedShape) -> Structural {
    let (total, in_q, degenerate) =
        race_structural_zeros(shape.n, nd.omega() != 0.0, shape.collinear, nd.drag() > 0.0);
    Structural {
        total,
        in_q,
        degenerate,
        // c_r damps only a rotor that tilts (the Jeffcott rotor has no c_r)
        conservative: nd.drag() == 0.0
            && nd.c_t() == 0.0
            && (nd.c_r() == 0.0 || !nd.rotor().tilts()),
    }
}

/// Eigenvalues of a real square matrix (balancing, Hessenberg reduction, Francis double-shift
/// QR with exceptional shifts; at most 60 sweeps per eigenvalue), in no particular order.
///
/// # Errors
/// [`AbbError::Eigen`] if an eigenvalue needs more than 60 sweeps (`max_iterations` = 60·N), or
/// if the matrix has a non-finite entry.
pub fn eigenvalues_of(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let dim = a.nrows();
    if a.ncols() != dim {
        return Err(AbbError::option(
            "matrix",
            format!("shape {}x{}", dim, a.ncols()),
            "must be square",
        ));
    }
    let mut work: Vec<f64> = Vec::with_capacity(dim * dim);
    for i in 0..dim {
        for j in 0..dim {
            work.push(a[(i, j)]);
        }
    }
    eigenvalues_flat(work, dim)
}

/// Polynomial product (ascending).
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}

/// The remaining spectrum's verdict from its abscissa and the structural counts.
/// Relative size, against the spectral radius, below which |Re λ| counts as zero in the
/// conservative case only (see [`Verdict`]).
pub const CONSERVATIVE_REL: f64 = 1e-8;

fn verdict_from(abscissa: f64, radius: f64, s: &Structural) -> Verdict {
    if s.conservative {
        // spectrum symmetric about the imaginary axis: never asymptotically stable
        return if abscissa > CONSERVATIVE_REL * radius {
            Verdict::Unstable
        } else {
            Verdict::Marginal
        };
    }
    if abscissa > 0.0 {
        Verdict::Unstable
    } else if abscissa == 0.0 || s.degenerate {
        Verdict::Marginal
    } else {
        Verdict::Stable
    }
}

/// Relative size of the abscissa, against the spectral radius, beyond which the eigenvalue
/// verdict of [`analyze`] is final without consulting the Routh–Hurwitz test (see [`Verdict`]).
/// The eigenvalue error is about 1e-16 of the radius for the well-conditioned spectra here, and
/// ≈ 1e-8 (√ε) at a double root.
pub const DECISIVE_REL: f64 = 1e-6;

/// Whether the eigenvalues decide alone: not the conservative case, and the abscissa finite
/// and farther from 0 than [`DECISIVE_REL`] × the spectral radius.
fn eigen_decisive(sp: &Spectrum, s: &Structural) -> bool {
    !s.conservative && sp.abscissa.is_finite() && sp.abscissa.abs() > DECISIVE_REL * sp.radius
}

/// The Routh–Hurwitz verdict of the ascending coefficients `c` (error bounds `e`) with their
/// `zeros` lowest coefficients — the structural zero roots, λ^zeros factored out — left out:
/// `s.in_q` of them for det Q, `s.total` for the whole characteristic polynomial. None where
/// the test is a tie, or certifies stability in the conservative case (where it cannot be
/// asymptotic).
fn routh_verdict(c: &[f64], e: &[f64], zeros: usize, s: &Structural) -> Option<Verdict> {
    match routh::routh(&c[zeros..], &e[zeros..]) {
        Routh::Unstable => Some(Verdict::Unstable),
        Routh::Stable if s.conservative => None,
        Routh::Stable if s.degenerate => Some(Verdict::Marginal),
        Routh::Stable => Some(Verdict::Stable),
        Routh::Tie => None,
    }
}

/// Eigenvalues (λ/ω0, structural ones zeroed, sorted) and the abscissa (λ/ω0) of the
/// remaining spectrum at the balanced state `q` of the non-dimensional system.
/// The 12 × 12 state matrix of the balanced state of the non-dimensional system with n ≥ 3
/// balls, reduced to (x, y, α, β, ξ_s, ξ_c): the ball motions are projected on the orthonormal
/// pair û_c = cos φ/|cos φ|, û_s = Gram–Schmidt of sin φ against û_c (any unit vector ⟂ û_c if
/// that vanishes). The ball columns of M, C, K are non-zero only in the x, y rows, with entries
/// proportional to sin φ_j and cos φ_j, and the ball block is d(λ)·I, so the n − 2 motions
/// orthogonal to both decouple exactly (roots 0 and −D/(mR²)) and the reduced pencil carries
/// the 12 roots of det Q. O(n²) work, and no eigen-solve of a matrix with (n − 2)-fold roots.
fn reduced_state_matrix(nd: &Params, q: &[f64]) -> Result<DMatrix<f64>> {
    let n = nd.n_balls();
    let nr = nd.rotor().rotor_ndof();
    let d = n + nr;
    let zero = vec![0.0; d];
    let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    let (mut k, mut c) = (vec![0.0; d * d], vec![0.0; d * d]);
    with_cell_model(nd, |abb, w| {
        abb.mass_force_at(w, q, &zero, &mut m, &mut f);
        abb.tangents_at(w, q, &zero, &zero, &mut k, &mut c);
    });
    let sv: Vec<f64> = q[nr..].iter().map(|a| a.sin()).collect();
    let cv: Vec<f64> = q[nr..].iter().map(|a| a.cos()).collect();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let unit = |v: &[f64]| -> Option<Vec<f64>> {
        let l = norm(v);
        (l > 1e-8 * (n as f64).sqrt()).then(|| v.iter().map(|x| x / l).collect())
    };
    let orth = |v: &[f64], u: &[f64]| -> Vec<f64> {
        let dot: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
        v.iter().zip(u).map(|(a, b)| a - dot * b).collect()
    };
    let fallback = |u: &[f64]| -> Vec<f64> {
        // the first unit vector e_i with a usable component orthogonal to u
        (0..n)
            .find_map(|i| {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                unit(&orth(&e, u))
            })
            .unwrap_or_else(|| vec![0.0; n])
    };
    let uc = unit(&cv).unwrap_or_else(|| {
        let mut e = vec![0.0; n];
        e[0] = 1.0;
        e
    });
    let us = unit(&orth(&sv, &uc)).unwrap_or_else(|| fallback(&uc));
    // T: (n+nr) × (nr+2), identity on the rotor coordinates and [û_s, û_c] on the balls
    let nt = nr + 2;
    let mut t = DMatrix::<f64>::zeros(d, nt);
    for i in 0..nr {
        t[(i, i)] = 1.0;
    }
    for i in 0..n {
        t[(nr + i, nr)] = us[i];
        t[(nr + i, nr + 1)] = uc[i];
    }
    let tt = t.transpose();
    let mr = &tt * DMatrix::from_row_slice(d, d, &m) * &t;
    let kr = &tt * DMatrix::from_row_slice(d, d, &k) * &t;
    let cr = &tt * DMatrix::from_row_slice(d, d, &c) * &t;
    let lu = mr.lu();
    let (Some(mk), Some(mc)) = (lu.solve(&kr), lu.solve(&cr)) else {
        return Err(AbbError::option(
            "q_eq",
            "(balanced state)",
            "reduced mass matrix is singular to working precision",
        ));
    };
    let mut a = DMatrix::<f64>::zeros(2 * nt, 2 * nt);
    for i in 0..nt {
        a[(i, nt + i)] = 1.0;
        for j in 0..nt {
            a[(nt + i, j)] = -mk[(i, j)];
            a[(nt + i, nt + j)] = -mc[(i, j)];
        }
    }
    Ok(a)
}

thread_local! {
    /// The model of the last cell evaluated on this thread, with the non-dimensional
    /// parameters it was built from (the key): along a map row of ω/ω0 (the x axis of every
    /// paper figure) the model is built once per row and thread instead of once per cell
    /// (building it allocated and took about 20 % of a full map cell's instructions, measured
    /// with callgrind). A model depends on every field but ω, the rotor and its rotor-specific
    /// slots ([`Model::new`] only stores ω; the matrices, the race evaluation and the fused
    /// coefficients do not depend on it, and [`Model::mass_force_at`] / [`Model::tangents_at`]
    /// take it explicitly), so the key is compared by [`Params::same_but_omega`], the rule of
    /// `verdict_fast`'s row cache too. The results do not depend on the cache: the model of a
    /// key evaluated at ω is the model of those parameters at ω, bit for bit.
    static CELL_MODEL: std::cell::RefCell<Option<(Params, Model)>> =
        const { std::cell::RefCell::new(None) };
}

/// `f(model, ω)` with the model of `nd` ([`Model::new`], cached per thread, see
/// [`CELL_MODEL`]) and ω = `nd.omega()`; `f` must evaluate at that ω explicitly
/// (`mass_force_at`, `tangents_at`).
fn with_cell_model<R>(nd: &Params, f: impl FnOnce(&Model, f64) -> R) -> R {
    CELL_MODEL.with(|cell| {
        let mut slot = cell.borrow_mut();
        let model = match &mut *slot {
            Some((k, m)) if k.same_but_omega(nd) => m,
            other => &mut other.insert((*nd, Model::new(nd))).1,
        };
        f(model, nd.omega())
    })
}

/// Largest matrix handed to the QR solve by the stability analysis: 2n + 8 ≤ 12 for n ≤ 2,
/// and the 12 × 12 reduced matrix for n ≥ 3.
const EIG_MAX: usize = eigen::SMALL;

/// The state matrix of [`crate::linearize::linearize`] for n ≤ 2 balls (dimension 2n + 8 ≤ 12)
/// into the row-major buffer `a` (length ≥ dim²), without allocating. Returns the dimension.
fn state_matrix_small(nd: &Params, q: &[f64], a: &mut [f64]) -> Result<usize> {
    const DMAX: usize = EIG_MAX / 2;
    let d = nd.ndof();
    debug_assert!(d <= DMAX);
    let zero = [0.0; DMAX];
    let (mut m, mut f) = ([0.0; DMAX * DMAX], [0.0; DMAX]);
    let (mut k, mut c) = ([0.0; DMAX * DMAX], [0.0; DMAX * DMAX]);
    let (m, k, c) = (&mut m[..d * d], &mut k[..d * d], &mut c[..d * d]);
    with_cell_model(nd, |abb, w| {
        abb.mass_force_at(w, &q[..d], &zero[..d], m, &mut f[..d]);
        abb.tangents_at(w, &q[..d], &zero[..d], &zero[..d], k, c);
    });
    let mut piv = [0; DMAX];
    if !crate::linalg::lu_factor(m, d, &mut piv[..d]) {
        return Err(AbbError::option(
            "q_eq",
            "(balanced state)",
            "mass matrix is singular to working precision",
        ));
    }
    // [−M⁻¹K, −M⁻¹C] as one d × 2d right-hand side through the LU factors (pivots, unit lower,
    // upper): whole rows at a time
    let n2 = 2 * d;
    let mut b = [0.0; DMAX * 2 * DMAX];
    let b = &mut b[..d * n2];
    for (i, row) in b.chunks_exact_mut(n2).enumerate() {
        for j in 0..d {
            row[j] = -k[i * d + j];
            row[d + j] = -c[i * d + j];
        }
    }
    for (kk, &p) in piv[..d].iter().enumerate() {
        if p != kk {
            for j in 0..n2 {
                b.swap(kk * n2 + j, p * n2 + j);
            }
        }
    }
    for i in 1..d {
        let (done, rest) = b.split_at_mut(i * n2);
        let bi = &mut rest[..n2];
        for (j, bj) in done.chunks_exact(n2).enumerate() {
            let l = m[i * d + j];
            if l != 0.0 {
                for (t, v) in bi.iter_mut().zip(bj) {
                    *t -= l * v;
                }
            }
        }
    }
    for i in (0..d).rev() {
        let (head, tail) = b.split_at_mut((i + 1) * n2);
        let bi = &mut head[i * n2..];
        for (j, bj) in tail.chunks_exact(n2).enumerate() {
            let u = m[i * d + i + 1 + j];
            if u != 0.0 {
                for (t, v) in bi.iter_mut().zip(bj) {
                    *t -= u * v;
                }
            }
        }
        let inv = 1.0 / m[i * d + i];
        for t in bi.iter_mut() {
            *t *= inv;
        }
    }
    let a = &mut a[..n2 * n2];
    a.fill(0.0);
    for i in 0..d {
        a[i * n2 + d + i] = 1.0;
        a[(d + i) * n2..(d + i + 1) * n2].copy_from_slice(&b[i * n2..(i + 1) * n2]);
    }
    Ok(n2)
}

/// [`eigenvalues_of`] on a row-major buffer (consumed).
fn eigenvalues_flat(mut a: Vec<f64>, dim: usize) -> Result<Vec<Complex<f64>>> {
    let (mut wr, mut wi) = (vec![0.0; dim], vec![0.0; dim]);
    eigen_checked(&mut a, dim, &mut wr, &mut wi)?;
    Ok(wr
        .iter()
        .zip(&wi)
        .map(|(&r, &i)| Complex::new(r, i))
        .collect())
}

/// [`eigen::eigenvalues_into`] with the finiteness checks and the typed error.
fn eigen_checked(a: &mut [f64], dim: usize, wr: &mut [f64], wi: &mut [f64]) -> Result<()> {
    let max_iterations = eigen::SWEEPS_PER_EIGENVALUE * dim.max(1);
    if a[..dim * dim].iter().any(|v| !v.is_finite()) {
        return Err(AbbError::Eigen {
            dim,
            max_iterations: 0,
        });
    }
    eigen::eigenvalues_into(a, dim, wr, wi).ok_or(AbbError::Eigen {
        dim,
        max_iterations,
    })?;
    if wr[..dim].iter().chain(&wi[..dim]).any(|v| !v.is_finite()) {
        return Err(AbbError::Eigen {
            dim,
            max_iterations,
        });
    }
    Ok(())
}

/// The computed eigenvalues at a balanced state (λ/ω0, at most [`EIG_MAX`], in solver order,
/// the structural zeros among them set to exactly 0 and marked), the abscissa of the remaining
/// spectrum and the spectral radius, both including the analytic family roots for n ≥ 3.
/// The one computation behind [`analyze`], [`abscissa_and_verdict`] and the fallback of
/// [`verdict_fast`], so that their abscissas agree bit for bit.
struct Spectrum {
    dim: usize,
    re: [f64; EIG_MAX],
    im: [f64; EIG_MAX],
    keep: [bool; EIG_MAX],
    abscissa: f64,
    radius: f64,
}

/// [`Spectrum`] at the balanced state `q` of the non-dimensional system. For n ≥ 3 the 12
/// eigenvalues of [`reduced_state_matrix`] (the family roots 0 and −D/(mR²), n − 2 each, are
/// analytic); allocation-free for n ≤ 2.
fn spectrum(nd: &Params, q: &[f64], s: &Structural) -> Result<Spectrum> {
    let n = nd.n_balls();
    let mut a = [0.0; EIG_MAX * EIG_MAX];
    let (dim, zeros_to_find) = if n >= 3 {
        let r = reduced_state_matrix(nd, q)?;
        let dim = r.nrows();
        for i in 0..dim {
            for j in 0..dim {
                a[i * dim + j] = r[(i, j)];
            }
        }
        (dim, s.in_q)
    } else {
        (state_matrix_small(nd, q, &mut a)?, s.total)
    };
    let mut sp = Spectrum {
        dim,
        re: [0.0; EIG_MAX],
        im: [0.0; EIG_MAX],
        keep: [true; EIG_MAX],
        abscissa: f64::NEG_INFINITY,
        radius: 0.0,
    };
    eigen_checked(&mut a, dim, &mut sp.re, &mut sp.im)?;
    // the structural zeros among the computed eigenvalues are the ones closest to 0 (ties to
    // the lower index)
    let mut norm = [0.0; EIG_MAX];
    for i in 0..dim {
        norm[i] = sp.re[i].hypot(sp.im[i]);
    }
    for _ in 0..zeros_to_find.min(dim) {
        let mut best: Option<usize> = None;
        for i in 0..dim {
            if sp.keep[i] && best.is_none_or(|b| norm[i].total_cmp(&norm[b]).is_lt()) {
                best = Some(i);
            }
        }
        if let Some(i) = best {
            sp.re[i] = 0.0;
            sp.im[i] = 0.0;
            norm[i] = 0.0;
            sp.keep[i] = false;
        }
    }
    for i in 0..dim {
        if sp.keep[i] {
            sp.abscissa = sp.abscissa.max(sp.re[i]);
        }
        sp.radius = sp.radius.max(norm[i]);
    }
    if n >= 3 {
        let drag_root = family_drag_root(nd);
        if drag_root != 0.0 {
            sp.abscissa = sp.abscissa.max(drag_root);
        }
        sp.radius = sp.radius.max(drag_root.abs());
    }
    Ok(sp)
}

/// The root −D/(mR²) of each of the n − 2 decoupled family motions (n ≥ 3), λ/ω0.
fn family_drag_root(nd: &Params) -> f64 {
    -nd.drag() / (nd.mass_ball() * nd.radius() * nd.radius())
}

/// All 2n + 8 eigenvalues (λ/ω0) of a [`Spectrum`], family roots appended for n ≥ 3, sorted by
/// decreasing real part then decreasing imaginary part.
fn all_eigenvalues(nd: &Params, sp: &Spectrum) -> Vec<Complex<f64>> {
    let n = nd.n_balls();
    let mut ev: Vec<Complex<f64>> = Vec::with_capacity(2 * n + 8);
    ev.extend((0..sp.dim).map(|i| Complex::new(sp.re[i], sp.im[i])));
    if n >= 3 {
        let drag_root = family_drag_root(nd);
        for _ in 2..n {
            ev.push(Complex::new(0.0, 0.0));
            ev.push(Complex::new(drag_root, 0.0));
        }
    }
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    ev
}

/// The characteristic polynomial of the degree-2(nr+2) part `det Q` (n ≥ 2) and its error
/// bounds: for the paper's rotor the exact structured expansion of `charpoly`; for other rotors
/// Hessenberg + La Budde ([`charpoly::generic`]) on the state matrix (n = 2) or on the reduced
/// pencil (n ≥ 3) — the general route, O(dim³), never the paper's formulas.
fn det_q(nd: &Params, shape: &BalancedShape, q: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    if nd.rotor() == RotorKind::StodolaGreen {
        let (c, e) = charpoly::balanced_det_q(nd, shape);
        return Ok((c.to_vec(), e.to_vec()));
    }
    let a = if shape.n >= 3 {
        reduced_state_matrix(nd, q)?
    } else {
        crate::linearize::linearize(nd, q)?.a
    };
    Ok(charpoly::generic(&a))
}

/// The Routh–Hurwitz verdict at a balanced state with n ≥ 2 balls, on the degree-2(nr+2) factor
/// det Q ([`det_q`]; for the paper's rotor the structured polynomial on the stack, no
/// allocation per cell); None where the test does not decide.
fn routh_structured(
    nd: &Params,
    shape: &BalancedShape,
    s: &Structural,
    q: &[f64],
) -> Result<Option<Verdict>> {
    Ok(if nd.rotor() == RotorKind::StodolaGreen {
        let (c, e) = charpoly::balanced_det_q(nd, shape);
        routh_verdict(&c, &e, s.in_q, s)
    } else {
        let (c, e) = det_q(nd, shape, q)?;
        routh_verdict(&c, &e, s.in_q, s)
    })
}

/// The generic characteristic polynomial (Hessenberg + La Budde) and its Routh–Hurwitz verdict
/// for one ball.
fn routh_one_ball(nd: &Params, q: &[f64], s: &Structural) -> Result<(Vec<f64>, Option<Verdict>)> {
    let lin = crate::linearize::linearize(nd, q)?;
    let (c, e) = charpoly::generic(&lin.a);
    let rv = routh_verdict(&c, &e, s.total, s);
    Ok((c, rv))
}

/// Full analysis of the balanced state of `p`: eigenvalues, abscissa, characteristic
/// polynomial and Routh–Hurwitz (see the module docs for the method and the verdict rule).
///
/// # Errors
/// [`AbbError::Eigen`] if the eigenvalue iteration does not converge. A missing balanced state is
/// not an error: the report has `verdict = NoEquilibrium`, `abscissa = NaN` and empty vectors.
pub fn analyze(p: &Params) -> Result<StabilityReport> {
    if p.rotor() == RotorKind::RigidTwoPlane {
        return two_plane::analyze(p);
    }
    let nd = p.nondimensional();
    let n = nd.n_balls();
    let mut q = vec![0.0; nd.ndof()];
    let off = nd.rotor().rotor_ndof();
    let shape = match balanced_each(&nd, |i, a| q[off + i] = a) {
        Ok(s) => s,
        Err(AbbError::NoEquilibrium { .. }) => {
            return Ok(StabilityReport::no_equilibrium());
        }
        Err(e) => return Err(e),
    };
    let s = structural(&nd, &shape);
    let sp = spectrum(&nd, &q, &s)?;
    let (abscissa, radius) = (sp.abscissa, sp.radius);
    let ev = all_eigenvalues(&nd, &sp);
    let eigen_verdict = verdict_from(abscissa, radius, &s);
    // characteristic polynomial and Routh–Hurwitz
    let (mut char_poly, routh_hurwitz) = if n >= 2 {
        let (c, e) = det_q(&nd, &shape, &q)?;
        // monic factors: det Q / lead and d(λ)/(mR²) = λ² + (D/mR²) λ (d^(n−2) itself would
        // underflow for large n)
        let lead = c[c.len() - 1];
        let mut full: Vec<f64> = c.iter().map(|v| v / lead).collect();
        for v in full.iter_mut().take(s.in_q) {
            *v = 0.0;
        }
        let d = [
            0.0,
            nd.drag() / (nd.mass_ball() * nd.radius() * nd.radius()),
            1.0,
        ];
        for _ in 2..n {
            full = poly_mul(&full, &d);
        }
        let rv = routh_verdict(&c, &e, s.in_q, &s);
        (full, rv)
    } else {
        let (c, rv) = routh_one_ball(&nd, &q, &s)?;
        (c, rv)
    };
    let lead = char_poly.last().copied().unwrap_or(1.0);
    for v in &mut char_poly {
        *v /= lead;
    }
    for v in char_poly.iter_mut().take(s.total) {
        *v = 0.0;
    }
    let verdict = if eigen_decisive(&sp, &s) {
        eigen_verdict
    } else {
        routh_hurwitz.unwrap_or(eigen_verdict)
    };
    let w0 = p.omega0();
    let mut equilibrium = q;
    equilibrium[0] *= p.radius();
    equilibrium[1] *= p.radius();
    Ok(StabilityReport {
        verdict,
        eigen_verdict,
        abscissa: abscissa * w0,
        eigenvalues: ev.into_iter().map(|z| z * w0).collect(),
        routh_hurwitz,
        char_poly,
        equilibrium,
        structural_zeros: s.total,
    })
}

/// What [`verdict_fast`] needs of the parameters besides ω, for the cells of one map row (ω
/// varies along the rows of every figure): the non-dimensional system, the balanced shape and
/// the ω-independent part of det Q ([`charpoly::DetQRow`]).
struct FastRow {
    /// The SI parameters the row was built from (at some ω): the key, compared bit for bit in
    /// every field but ω ([`Params::same_but_omega`]).
    key: Params,
    /// ω0 of the key, rad/s (it does not involve ω).
    omega0: f64,
    /// `key.nondimensional()`; a cell's is this with its own ω/ω0
    /// ([`Params::with_nondimensional_omega`]).
    nd: Params,
    /// The balanced shape of `nd` (ω-independent), or its error (NoEquilibrium).
    shape: Result<BalancedShape>,
    /// For the paper's rotor with n ≥ 2: the row part of det Q.
    det_q: Option<charpoly::DetQRow>,
}

impl FastRow {
    fn new(p: &Params) -> Self {
        let nd = p.nondimensional();
        let shape = balanced_each(&nd, |_, _| {});
        let det_q = match &shape {
            Ok(sh) if sh.n >= 2 && nd.rotor() == RotorKind::StodolaGreen => {
                Some(charpoly::DetQRow::new(&nd, sh))
            }
            _ => None,
        };
        FastRow {
            key: *p,
            omega0: p.omega0(),
            nd,
            shape,
            det_q,
        }
    }
}

thread_local! {
    /// The [`FastRow`] of the last cell [`verdict_fast`] evaluated on this thread: along a map
    /// row it is built once per row and thread (a change of any other field, of the rotor or
    /// of a rotor-specific slot, compared bit for bit, rebuilds it). The results do not depend
    /// on it: every cached quantity is a function of the fields compared, computed by the same
    /// operations as without the cache, and the cell's non-dimensional ω is its own ω divided
    /// by the ω0 that `nondimensional()` divides by.
    static FAST_ROW: std::cell::RefCell<Option<Box<FastRow>>> =
        const { std::cell::RefCell::new(None) };
}

/// `f(row, nd)` with the [`FastRow`] of `p` (cached per thread) and `nd` =
/// `p.nondimensional()`, bit for bit.
fn with_fast_row<R>(p: &Params, f: impl FnOnce(&FastRow, &Params) -> R) -> R {
    FAST_ROW.with(|cell| {
        let mut slot = cell.borrow_mut();
        let row: &FastRow = match &mut *slot {
            Some(r) if r.key.same_but_omega(p) => r,
            other => other.insert(Box::new(FastRow::new(p))),
        };
        let nd = row.nd.with_nondimensional_omega(p.omega() / row.omega0);
        f(row, &nd)
    })
}

/// Fast verdict: Routh–Hurwitz on the structured degree-12 characteristic polynomial with
/// certified signs, falling back to eigenvalues (the same computation as [`analyze`]) when the
/// test is a tie within its error bounds, or for one ball (eigenvalues, then the generic
/// polynomial's test where they are not decisive, as in [`analyze`]). Allocation-free for
/// n = 2 and for n ≥ 3 unless it falls back.
///
/// What does not depend on ω (the non-dimensional parameters but ω, the balanced shape, the
/// ω-independent part of det Q, see `charpoly::DetQRow`) is computed once per map row and
/// thread and kept while the other parameters stay the same, bit for bit; the results are
/// those of computing everything per call, bit for bit.
///
/// # Errors
/// [`AbbError::Eigen`] if the fallback's eigenvalue iteration does not converge.
pub fn verdict_fast(p: &Params) -> Result<FastVerdict> {
    if p.rotor() == RotorKind::RigidTwoPlane {
        return two_plane::verdict_fast(p);
    }
    with_fast_row(p, |row, nd| verdict_fast_in(p, row, nd))
}

/// [`verdict_fast`] of `p` with its row and non-dimensional parameters.
fn verdict_fast_in(p: &Params, row: &FastRow, nd: &Params) -> Result<FastVerdict> {
    let shape = match &row.shape {
        Ok(s) => *s,
        Err(AbbError::NoEquilibrium { .. }) => {
            return Ok(FastVerdict {
                verdict: Verdict::NoEquilibrium,
                abscissa: None,
                fell_back: false,
            });
        }
        Err(e) => return Err(e.clone()),
    };
    let s = structural(nd, &shape);
    let mut q_stack = [0.0; EIG_MAX / 2];
    let mut q_heap = Vec::new();
    if shape.n >= 2 {
        // the paper's rotor: the exact structured polynomial needs no state vector
        let structured = if let Some(dq) = &row.det_q {
            let (c, e) = dq.at(nd.omega());
            routh_verdict(&c, &e, s.in_q, &s)
        } else {
            let (q, _) = balanced_q(nd, &mut q_stack, &mut q_heap)?;
            routh_structured(nd, &shape, &s, q)?
        };
        if let Some(v) = structured {
            return Ok(FastVerdict {
                verdict: v,
                abscissa: None,
                fell_back: false,
            });
        }
    }
    let (q, _) = balanced_q(nd, &mut q_stack, &mut q_heap)?;
    let sp = spectrum(nd, q, &s)?;
    let eigen_verdict = verdict_from(sp.abscissa, sp.radius, &s);
    // one ball: the generic polynomial's test where the eigenvalues are not decisive, as in
    // `analyze` (it can certify instability in the conservative case)
    let verdict = if shape.n == 1 && !eigen_decisive(&sp, &s) {
        routh_one_ball(nd, q, &s)?.1.unwrap_or(eigen_verdict)
    } else {
        eigen_verdict
    };
    Ok(FastVerdict {
        verdict,
        abscissa: Some(sp.abscissa * p.omega0()),
        fell_back: true,
    })
}

/// The balanced state q* of the non-dimensional system `nd` in `stack` (n ≤ 2) or `heap`, and
/// its shape.
fn balanced_q<'a>(
    nd: &Params,
    stack: &'a mut [f64; EIG_MAX / 2],
    heap: &'a mut Vec<f64>,
) -> Result<(&'a mut [f64], BalancedShape)> {
    let d = nd.ndof();
    let q: &mut [f64] = if d <= stack.len() {
        &mut stack[..d]
    } else {
        heap.resize(d, 0.0);
        heap
    };
    let off = nd.rotor().rotor_ndof();
    let shape = balanced_each(nd, |i, a| q[off + i] = a)?;
    Ok((q, shape))
}

/// The verdict and spectral abscissa of [`abscissa_and_verdict`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerdictAbscissa {
    /// The verdict, equal to [`analyze`]'s `verdict`.
    pub verdict: Verdict,
    /// Spectral abscissa of the remaining (non-structural) spectrum, rad/s, bit for bit
    /// [`analyze`]'s `abscissa`; NaN for `NoEquilibrium`.
    pub abscissa: f64,
}

/// The verdict and spectral abscissa (rad/s) of the balanced state of `p`: the same
/// computation as [`analyze`] (same eigen-solve, same structural zeros, same Routh–Hurwitz
/// test; the results are bit for bit its `verdict` and `abscissa`) without building the
/// eigenvalue list, the characteristic polynomial or the equilibrium. Allocation-free for
/// n ≤ 2 balls. The per-cell computation of the full stability map.
///
/// ```
/// use abbsim_core::{stability::{abscissa_and_verdict, analyze}, Param, Params};
/// let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
/// let (lean, full) = (abscissa_and_verdict(&p).unwrap(), analyze(&p).unwrap());
/// assert_eq!(lean.verdict, full.verdict);
/// assert_eq!(lean.abscissa.to_bits(), full.abscissa.to_bits());
/// ```
///
/// # Errors
/// [`AbbError::Eigen`] if the eigenvalue iteration does not converge.
pub fn abscissa_and_verdict(p: &Params) -> Result<VerdictAbscissa> {
    if p.rotor() == RotorKind::RigidTwoPlane {
        return two_plane::abscissa_and_verdict(p);
    }
    let nd = p.nondimensional();
    let mut q_stack = [0.0; EIG_MAX / 2];
    let mut q_heap = Vec::new();
    let (q, shape) = match balanced_q(&nd, &mut q_stack, &mut q_heap) {
        Ok(qs) => qs,
        Err(AbbError::NoEquilibrium { .. }) => {
            return Ok(VerdictAbscissa {
                verdict: Verdict::NoEquilibrium,
                abscissa: f64::NAN,
            });
        }
        Err(e) => return Err(e),
    };
    let s = structural(&nd, &shape);
    let sp = spectrum(&nd, q, &s)?;
    let eigen_verdict = verdict_from(sp.abscissa, sp.radius, &s);
    let verdict = if eigen_decisive(&sp, &s) {
        eigen_verdict
    } else if shape.n >= 2 {
        routh_structured(&nd, &shape, &s, q)?.unwrap_or(eigen_verdict)
    } else {
        routh_one_ball(&nd, q, &s)?.1.unwrap_or(eigen_verdict)
    };
    Ok(VerdictAbscissa {
        verdict,
        abscissa: sp.abscissa * p.omega0(),
    })
}

/// Natural frequencies ω1 ≤ ω2 (rad/s) of the non-rotating rotor without balls, from eq. (37)
/// with the stiffness corrected by ERRATA 3:
/// `[[M, 0], [0, J]] (r̈, α̈) + [[12EI/L³, −6EI/L²], [−6EI/L², 4EI/L]] (r, α) = 0`, i.e. the roots
/// of `MJ ω⁴ − (M·4EI/L + J·12EI/L³) ω² + 12(EI)²/L⁴ = 0` (smaller root computed without
/// cancellation).
///
/// ```
/// use abbsim_core::{stability::natural_frequencies, Params};
/// let p = Params::paper();
/// let (w1, w2) = natural_frequencies(&p);
/// assert!(w1 < p.omega0() && p.omega0() < w2);
/// ```
///
/// For the Jeffcott rotor (one translational mode, no tilt, no gyroscopic split) both values
/// are `√(k/M)` = ω0, k = 12EI/L³.
pub fn natural_frequencies(p: &Params) -> (f64, f64) {
    if p.rotor() == RotorKind::RigidTwoPlane {
        // the non-rotating rigid rotor on its bearings, without balls: [[M, k12..]] pencil
        let r = crate::model::rigid_two_plane::TwoPlaneRotor::of(p);
        let [k11, k12, k22] = r.stiffness();
        let (a, d) = (r.mass, r.jt);
        let (qa, qb, qc) = (a * d, -(a * k22 + d * k11), k11 * k22 - k12 * k12);
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let t = -0.5 * (qb - disc);
        let (s1, s2) = (qc / t, t / qa);
        return (s1.min(s2).sqrt(), s1.max(s2).sqrt());
    }
    if p.rotor() == RotorKind::Jeffcott {
        let l = p.length();
        let w = (12.0 * p.ei() / (l * l * l) / p.mass_rotor()).sqrt();
        return (w, w);
    }
    let (m, j, l, ei) = (p.mass_rotor(), p.j(), p.length(), p.ei());
    let (k, kc, kr) = (12.0 * ei / (l * l * l), 6.0 * ei / (l * l), 4.0 * ei / l);
    let a = m * j;
    let b = m * kr + j * k;
    let c = k * kr - kc * kc; // = 12 (EI)²/L⁴ > 0
    let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
    let big = (b + disc) / (2.0 * a);
    let small = c / (a * big);
    (small.sqrt(), big.sqrt())
}

/// Scan step of [`onset_speeds`] in ω/ω0, up to ω/ω0 = [`ONSET_SCAN_STEP`] /
/// [`ONSET_SCAN_REL`] = 5.
pub const ONSET_SCAN_STEP: f64 = 0.005;

/// Relative scan step of [`onset_speeds`] above ω/ω0 = 5: neighbouring points there are in the
/// ratio 1 + `ONSET_SCAN_REL`, so the step is 0.1 % of ω (and 0.005 at ω/ω0 = 5, where the two
/// rules meet).
pub const ONSET_SCAN_REL: f64 = 1e-3;

/// Wall-clock interval between two calls of the cancellation hook of
/// [`onset_speeds_with_cancel`], s (checked before every verdict evaluation).
pub const ONSET_CANCEL_POLL: f64 = 0.01;

/// Every change of verdict along ω/ω0 ∈ [lo, hi] at the other parameters of `p`, in increasing
/// order.
///
/// # Scan
///
/// The range is scanned with [`verdict_fast`]; the point ω = 0 itself is skipped (the balls are
/// free there: every speed-zero state is Marginal). Up to ω/ω0 = 5 the points are equally
/// spaced no further apart than [`ONSET_SCAN_STEP`] = 0.005 (at least 100 intervals); above 5
/// they are in geometric progression with ratio at most 1 + [`ONSET_SCAN_REL`] (at least 100
/// intervals when the whole range lies above 5). The cost is therefore about 1,000 evaluations
/// on (0, 5) plus ln(hi/5)/ln(1.001) above, ≈ 8,600 on (0, 1e4), instead of growing with
/// hi − lo, plus about 30 per transition found.
///
/// Which transitions can be missed: two changes of verdict between the same pair of
/// neighbouring points cancel and are not seen. For a range with hi ≤ 5 the points are exactly
/// those of the uniform 0.005 scan (bit for bit), so nothing is missed that it would find. Above
/// ω/ω0 = 5 the uniform step would be finer in relative terms than at the top of the paper's
/// range; the relative step keeps the resolution of that point instead: the verdict depends on
/// ω only through the coefficients ω and ω² of the non-dimensional equations (gyroscopic,
/// centrifugal and rotating-damping terms, `Params::nondimensional`), and between neighbouring
/// points each of them changes by at most 0.2 % (≈ 2 · `ONSET_SCAN_REL`), the same relative change
/// as one 0.005 step at ω/ω0 = 5. A pair of transitions closer together than 0.1 % of ω above
/// ω/ω0 = 5 (or than 0.005 below) can be missed.
///
/// Each change between neighbouring points is bisected until the bracket is below 1e-9
/// relative (at most 200 halvings) and reported at the bracket's midpoint with the verdicts on
/// either side.
///
/// # Errors
/// [`AbbError::InvalidOption`] unless 0 ≤ lo < hi ≤ 1e4 (finite); errors of [`verdict_fast`].
pub fn onset_speeds(p: &Params, lo: f64, hi: f64) -> Result<Vec<Onset>> {
    onset_speeds_with_cancel(p, lo, hi, &mut || false)
}

/// [`onset_speeds`] with a cancellation hook, called before a verdict evaluation whenever
/// [`ONSET_CANCEL_POLL`] = 0.01 s have passed since the last call (so at least every 0.01 s plus
/// one evaluation); when it returns `true` the scan stops with [`AbbError::Cancelled`].
///
/// # Errors
/// As [`onset_speeds`], plus [`AbbError::Cancelled`].
pub fn onset_speeds_with_cancel(
    p: &Params,
    lo: f64,
    hi: f64,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Vec<Onset>> {
    if !(lo.is_finite() && lo >= 0.0) {
        return Err(AbbError::option(
            "omega_ratio range start",
            lo,
            "must be finite and >= 0",
        ));
    }
    if !(hi.is_finite() && hi > lo && hi <= 1e4) {
        return Err(AbbError::option(
            "omega_ratio range end",
            hi,
            format!("must be finite, greater than the start {lo} and at most 1e4"),
        ));
    }
    let poll = std::time::Duration::from_secs_f64(ONSET_CANCEL_POLL);
    let mut last_poll = std::time::Instant::now();
    let mut verdict_at = |w: f64| -> Result<Verdict> {
        if last_poll.elapsed() >= poll {
            if cancel() {
                return Err(AbbError::Cancelled);
            }
            last_poll = std::time::Instant::now();
        }
        let q = p.with(Param::OmegaRatio, w)?;
        Ok(verdict_fast(&q)?.verdict)
    };
    // uniform points on [lo, c], geometric ones on [c, hi]
    let c = (ONSET_SCAN_STEP / ONSET_SCAN_REL).clamp(lo, hi);
    let uniform = if c > lo {
        (((c - lo) / ONSET_SCAN_STEP).ceil() as usize).clamp(100, 1_000_000)
    } else {
        0
    };
    let geometric = if hi > c {
        let k = ((hi / c).ln() / ONSET_SCAN_REL.ln_1p()).ceil() as usize;
        k.clamp(if uniform == 0 { 100 } else { 1 }, 1_000_000)
    } else {
        0
    };
    let point = |i: usize| -> f64 {
        if i < uniform {
            lo + (c - lo) * (i as f64 / uniform as f64)
        } else if i == uniform {
            c
        } else if i == uniform + geometric {
            hi
        } else {
            c * (hi / c).powf((i - uniform) as f64 / geometric as f64)
        }
    };
    let mut out = Vec::new();
    let mut prev: Option<(f64, Verdict)> = None;
    for i in 0..=uniform + geometric {
        let w = point(i);
        if w == 0.0 {
            continue;
        }
        let v = verdict_at(w)?;
        if let Some((wa, va)) = prev
            && va != v
        {
            let (mut a, mut b, mut vb) = (wa, w, v);
            for _ in 0..200 {
                if b - a <= 1e-9 * b {
                    break;
                }
                let mid = 0.5 * (a + b);
                let vm = verdict_at(mid)?;
                if vm == va {
                    a = mid;
                } else {
                    b = mid;
                    vb = vm;
                }
            }
            out.push(Onset {
                omega_ratio: 0.5 * (a + b),
                from: va,
                to: vb,
            });
        }
        prev = Some((w, v));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_on_the_baseline_are_few() {
        let p = Params::paper()
            .with(Param::OmegaRatio, 3.0)
            .expect("valid")
            .nondimensional();
        let q = crate::equilibrium::balanced_state(&p).expect("exists");
        let a = crate::linearize::linearize(&p, &q).expect("ok").a;
        let flat: Vec<f64> = (0..12)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)])
            .collect();
        let s = eigen::sweeps(&flat, 12).expect("converges");
        assert!(s <= 36, "{s} sweeps (3 per eigenvalue pair is typical)");
    }

    /// Cross-method: the lean path of the full map equals `analyze` bit for bit, for one to six
    /// balls, at ω = 0, at the edge of existence, with D = 0 and without dissipation (the
    /// structural and conservative branches), and where verdict_fast falls back its abscissa
    /// is the same number.
    #[test]
    fn abscissa_and_verdict_is_analyze_bit_for_bit() {
        let mut cases = 0;
        for n in 1..=6 {
            for (w, m, d, ct) in [
                (3.0, 0.01, 0.01, 0.01),
                (0.5, 0.01, 0.01, 0.01),
                (0.0, 0.01, 0.01, 0.01),
                (1.3, 0.02, 0.0, 0.01),
                (2.0, 0.01, 0.0, 0.0),
                (4.0, 0.01 / n as f64, 0.01, 0.01),
                (1.0, 0.001, 0.01, 0.01),
            ] {
                let p = Params::paper()
                    .with(Param::NBalls, n as f64)
                    .and_then(|p| p.with(Param::OmegaRatio, w))
                    .and_then(|p| p.with(Param::MassRatio, m))
                    .and_then(|p| p.with(Param::DragRatio, d))
                    .and_then(|p| p.with(Param::ZetaT, ct))
                    .and_then(|p| p.with(Param::ZetaR, ct))
                    .expect("valid");
                let full = analyze(&p).expect("analyze");
                let lean = abscissa_and_verdict(&p).expect("lean");
                assert_eq!(lean.verdict, full.verdict, "n={n} w={w} m={m} d={d}");
                assert_eq!(
                    lean.abscissa.to_bits(),
                    full.abscissa.to_bits(),
                    "n={n} w={w}"
                );
                let fast = verdict_fast(&p).expect("fast");
                assert_eq!(fast.verdict, full.verdict, "n={n} w={w} m={m} d={d}");
                if let Some(a) = fast.abscissa {
                    assert_eq!(a.to_bits(), full.abscissa.to_bits(), "n={n} w={w}");
                }
                cases += usize::from(full.verdict != Verdict::NoEquilibrium);
            }
        }
        assert!(cases >= 30, "{cases} cases with an equilibrium");
    }

    /// The per-thread model cache changes no bit: the state matrix of a cell computed with the
    /// model cached from another cell of the same row (another ω) equals the one computed from a
    /// freshly built model, for one to four balls (one ball at the edge of existence), along ω and across rows of m/M, drag and ε
    /// (each new row rebuilds the model).
    #[test]
    fn cached_cell_model_is_bit_identical_to_a_fresh_one() {
        let fresh = |nd: &Params, q: &[f64]| -> Vec<u64> {
            CELL_MODEL.with(|c| *c.borrow_mut() = None);
            let mut a = [0.0; EIG_MAX * EIG_MAX];
            let dim = if nd.n_balls() >= 3 {
                let r = reduced_state_matrix(nd, q).expect("reduced");
                return r.iter().map(|v| v.to_bits()).collect();
            } else {
                state_matrix_small(nd, q, &mut a).expect("small")
            };
            a[..dim * dim].iter().map(|v| v.to_bits()).collect()
        };
        let mut checked = 0;
        // one ball has an equilibrium only at the edge n m R = M ε (m/M = ε/R = 0.01 below)
        for n in 1..=4 {
            for (m, dr, e) in [(0.01, 0.01, 0.01), (0.02, 0.0, 0.01), (0.013, 0.2, 0.0)] {
                if n == 1 && m != 0.01 {
                    continue;
                }
                let row = Params::paper()
                    .with(Param::NBalls, n as f64)
                    .and_then(|p| p.with(Param::MassRatio, m))
                    .and_then(|p| p.with(Param::DragRatio, dr))
                    .and_then(|p| p.with(Param::EccentricityRatio, e))
                    .expect("valid");
                let cells: Vec<Params> = [0.3, 1.1, 2.7, 4.9]
                    .iter()
                    .map(|&w| {
                        row.with(Param::OmegaRatio, w)
                            .expect("valid")
                            .nondimensional()
                    })
                    .collect();
                let mut q_stack = [0.0; EIG_MAX / 2];
                let mut q_heap = Vec::new();
                let mut want = Vec::new();
                for nd in &cells {
                    let (q, _) = balanced_q(nd, &mut q_stack, &mut q_heap).expect("balanced");
                    want.push(fresh(nd, q));
                }
                // warm: the model of the first cell serves the others
                CELL_MODEL.with(|c| *c.borrow_mut() = None);
                for (nd, want) in cells.iter().zip(&want) {
                    let (q, _) = balanced_q(nd, &mut q_stack, &mut q_heap).expect("balanced");
                    let got: Vec<u64> = if n >= 3 {
                        let r = reduced_state_matrix(nd, q).expect("reduced");
                        r.iter().map(|v| v.to_bits()).collect()
                    } else {
                        let mut a = [0.0; EIG_MAX * EIG_MAX];
                        let dim = state_matrix_small(nd, q, &mut a).expect("small");
                        a[..dim * dim].iter().map(|v| v.to_bits()).collect()
                    };
                    assert_eq!(&got, want, "n={n} m={m} dr={dr} e={e}");
                    checked += 1;
                }
                // one model per row: the last cell's key is cached
                CELL_MODEL.with(|c| {
                    let c = c.borrow();
                    let (k, _) = c.as_ref().expect("cached");
                    assert!(k.same_but_omega(&cells[0]));
                });
            }
        }
        assert_eq!(checked, 40);
    }

    /// Every bit of a non-dimensional parameter set (fields, rotor, slots).
    fn nd_bits(p: &Params) -> Vec<u64> {
        let d = p.dimensional();
        let mut v: Vec<u64> = [
            d.mass_rotor,
            d.mass_ball,
            d.radius,
            d.length,
            d.ei,
            d.j,
            d.jz,
            d.eccentricity,
            d.drag,
            d.c_t,
            d.c_r,
            d.omega,
        ]
        .iter()
        .map(|x| x.to_bits())
        .collect();
        v.push(d.n_balls as u64);
        v.push(p.rotor() as u64);
        v.extend(p.extension_slots().map(f64::to_bits));
        v
    }

    /// What `verdict_fast` computes for `p` through the per-thread row cache: the verdict, the
    /// non-dimensional parameters and det Q (paper's rotor, n ≥ 2).
    fn through_cache(p: &Params) -> (FastVerdict, Vec<u64>, Option<Vec<u64>>) {
        let v = verdict_fast(p).expect("fast");
        let (nd, dq) = with_fast_row(p, |row, nd| {
            let dq = row.det_q.map(|d| {
                let (c, e) = d.at(nd.omega());
                c.iter()
                    .chain(&e)
                    .map(|x| x.to_bits())
                    .collect::<Vec<u64>>()
            });
            (nd_bits(nd), dq)
        });
        (v, nd, dq)
    }

    /// The same without a cache: the row rebuilt from `p` alone, det Q by `balanced_det_q`.
    fn cold(p: &Params) -> (FastVerdict, Vec<u64>, Option<Vec<u64>>) {
        FAST_ROW.with(|c| *c.borrow_mut() = None);
        let v = verdict_fast(p).expect("fast");
        let nd = p.nondimensional();
        let dq = match balanced_each(&nd, |_, _| {}) {
            Ok(sh) if sh.n >= 2 && nd.rotor() == RotorKind::StodolaGreen => {
                let (c, e) = charpoly::balanced_det_q(&nd, &sh);
                Some(c.iter().chain(&e).map(|x| x.to_bits()).collect())
            }
            _ => None,
        };
        FAST_ROW.with(|c| *c.borrow_mut() = None);
        (v, nd_bits(&nd), dq)
    }

    fn same(
        a: &(FastVerdict, Vec<u64>, Option<Vec<u64>>),
        b: &(FastVerdict, Vec<u64>, Option<Vec<u64>>),
    ) -> bool {
        a.0.verdict == b.0.verdict
            && a.0.fell_back == b.0.fell_back
            && a.0.abscissa.map(f64::to_bits) == b.0.abscissa.map(f64::to_bits)
            && a.1 == b.1
            && a.2 == b.2
    }

    /// The per-thread row cache of `verdict_fast` is never stale: rows that differ from a base
    /// row in exactly one field each (every dimensional field but ω, the ball count, the rotor,
    /// a rotor-specific slot, the sign of a zero), evaluated interleaved with the base row at
    /// equal ω — so that every call follows a call at the same ω for parameters that differ in
    /// that one field — on this thread and on two others in other orders, give what a cold evaluation gives (verdict, abscissa, the
    /// non-dimensional parameters and det Q bit for bit). The rows do differ: det Q of each
    /// paper-rotor row differs from the base's at every ω > 0 (J_z enters only with ω), and the
    /// verdicts differ between rows at some ω, so a stale row would show.
    #[test]
    fn fast_row_cache_is_never_stale() {
        let base = Params::paper()
            .with(Param::MassRatio, 0.02)
            .and_then(|p| p.with(Param::EccentricityRatio, 0.0))
            .expect("valid");
        let mut rows = vec![base];
        let d0 = base.dimensional();
        type Field = fn(&mut crate::params::Dimensional) -> &mut f64;
        let fields: [Field; 11] = [
            |d| &mut d.mass_rotor,
            |d| &mut d.mass_ball,
            |d| &mut d.radius,
            |d| &mut d.length,
            |d| &mut d.ei,
            |d| &mut d.j,
            |d| &mut d.jz,
            |d| &mut d.eccentricity,
            |d| &mut d.drag,
            |d| &mut d.c_t,
            |d| &mut d.c_r,
        ];
        for f in fields {
            let mut d = d0;
            let v = f(&mut d);
            *v = if *v == 0.0 { 5e-5 } else { *v * 1.75 };
            rows.push(base.with_dimensional(d).expect("valid"));
        }
        let physical = rows.len();
        let mut d = d0;
        d.n_balls = 3;
        rows.push(base.with_dimensional(d).expect("valid"));
        rows.push(base.with_rotor(RotorKind::Jeffcott));
        rows.push(base.with_extension_slots(&[0.5]).expect("valid"));
        let mut d = d0;
        d.eccentricity = -0.0;
        rows.push(base.with_dimensional(d).expect("valid"));
        let ws = [0.0, 0.3, 0.9, 1.1, 1.7, 3.0, 4.6];
        let cells: Vec<Vec<Params>> = rows
            .iter()
            .map(|r| {
                ws.iter()
                    .map(|&w| r.with(Param::OmegaRatio, w).expect("valid"))
                    .collect()
            })
            .collect();
        let want: Vec<Vec<_>> = cells.iter().map(|c| c.iter().map(cold).collect()).collect();
        // the rows differ where a stale row would show
        for (iw, &w) in ws.iter().enumerate().skip(1) {
            for r in 1..physical {
                assert_ne!(want[r][iw].2, want[0][iw].2, "row {r} at {w}: same det Q");
            }
        }
        let verdict_sets: std::collections::HashSet<Vec<Verdict>> = (0..ws.len())
            .map(|iw| want.iter().map(|r| r[iw].0.verdict).collect())
            .collect();
        assert!(verdict_sets.len() > 1);
        // interleaved: each cell after a cell at the same ω of a row that differs from its
        // own in one field only (the base row and each other row in turn, both ways round)
        let run = |order: Vec<(usize, usize)>| {
            for (iw, r) in order {
                let got = through_cache(&cells[r][iw]);
                assert!(same(&got, &want[r][iw]), "row {r}, ω/ω0 = {}", ws[iw]);
            }
        };
        let mut order: Vec<(usize, usize)> = Vec::new();
        for iw in 0..ws.len() {
            for r in 1..rows.len() {
                order.push((iw, 0));
                order.push((iw, r));
            }
        }
        run(order.clone());
        let backwards: Vec<(usize, usize)> = order.iter().rev().copied().collect();
        let strided: Vec<(usize, usize)> = (0..order.len())
            .map(|i| order[(i * 7) % order.len()])
            .collect();
        std::thread::scope(|sc| {
            sc.spawn(|| run(backwards));
            sc.spawn(|| run(strided));
        });
        // row by row as in a map: the cache hits, same results
        for (r, row) in cells.iter().enumerate() {
            for (iw, c) in row.iter().enumerate() {
                assert!(same(&through_cache(c), &want[r][iw]), "row {r} {iw}");
            }
        }
    }

    #[test]
    fn verdict_names() {
        assert_eq!(Verdict::NoEquilibrium.name(), "no_equilibrium");
        assert_eq!(Verdict::Marginal.to_string(), "marginal");
    }
}

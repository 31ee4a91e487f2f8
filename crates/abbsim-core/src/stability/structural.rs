//! The structural zero roots of a balanced state (ERRATA 9), decided from the model's
//! parameters and the balanced shape of every race, never from the size of computed roots; and
//! the verdict rules that use them.
//!
//! At a balanced state `K` has non-zero ball columns only in the rotor rows of each race's
//! centre, where ball i of race k contributes `m_k R_k ω²(sin φ_i, −cos φ_i)`. Its kernel is the
//! set of ball motions with `Σ_i sin φ_i δφ_i = Σ_i cos φ_i δφ_i = 0` in every race (moving along
//! the families of eq. 24), of dimension `Σ_k (n_k − r_k)` with `r_k` = 0 at ω = 0, 1 when the
//! race's ball directions are collinear (one ball; two opposite balls at zero load; all balls
//! together at the edge of existence), 2 otherwise (the races' centre maps must be independent,
//! which the balanced-state solver checks). Left and right kernels coincide and `C` restricted
//! to them is `D_k·I`, so for D_k > 0 race k's zero root has multiplicity exactly `n_k − r_k`
//! (semisimple); for D_k = 0 it is `2(n_k − r_k)` (Jordan blocks: drift).

use super::routh::{self, Routh};
use super::{CONSERVATIVE_REL, Verdict};

/// Counts of structural zero roots at one spin speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Structural {
    /// Total number of structural zero roots of the full spectrum.
    pub total: usize,
    /// Of which in the matrix whose eigenvalues (and polynomial) are computed: every race's
    /// zeros, but for a race of n ≥ 3 balls, whose balls are reduced to two combinations, only
    /// the ones in those (its n − 2 family zeros are analytic).
    pub in_matrix: usize,
    /// Whether they make the verdict Marginal (anything but the simple zeros of n ≥ 3 families).
    pub degenerate: bool,
    /// No dissipation at all: the linearization is conservative.
    pub conservative: bool,
}

/// The structural zero roots of one race of `n` balls (the rule of the module docs):
/// `(total, in_two, degenerate)` — the count in the full spectrum, the count in the race's two
/// ball combinations (n ≥ 2; for n ≤ 2 the balls themselves), and whether they make the verdict
/// Marginal. `spinning` is ω ≠ 0, `collinear` whether the balls' directions are collinear,
/// `drag` whether D > 0.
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

/// The remaining spectrum's verdict from its abscissa and the structural counts. Relative size,
/// against the spectral radius, below which |Re λ| counts as zero applies in the conservative
/// case only (see [`Verdict`]).
pub(crate) fn verdict_from(abscissa: f64, radius: f64, s: &Structural) -> Verdict {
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

/// The Routh–Hurwitz verdict of the ascending coefficients `c` (error bounds `e`) with their
/// `zeros` lowest coefficients — the structural zero roots, λ^zeros factored out — left out.
/// None where the test is a tie, or certifies stability in the conservative case (where it
/// cannot be asymptotic).
pub(crate) fn routh_verdict(c: &[f64], e: &[f64], zeros: usize, s: &Structural) -> Option<Verdict> {
    if zeros >= c.len() {
        return None;
    }
    match routh::routh(&c[zeros..], &e[zeros..]) {
        Routh::Unstable => Some(Verdict::Unstable),
        Routh::Stable if s.conservative => None,
        Routh::Stable if s.degenerate => Some(Verdict::Marginal),
        Routh::Stable => Some(Verdict::Stable),
        Routh::Tie => None,
    }
}

//! The Routh–Hurwitz test with a running error bound.
//!
//! The Routh array of `b_0 λ^N + b_1 λ^(N−1) + … + b_N` (b_0 > 0) has rows
//! `r_0 = (b_0, b_2, …)`, `r_1 = (b_1, b_3, …)` and
//! `r_i[j] = r_{i−2}[j+1] − q_i r_{i−1}[j+1]`, `q_i = r_{i−2}[0] / r_{i−1}[0]`. All roots lie in
//! the open left half plane iff the N + 1 first-column entries are positive; a negative entry
//! after positive ones means a Hurwitz determinant is negative, hence a root with Re λ > 0
//! (weakly stable polynomials have non-negative Hurwitz determinants).
//!
//! Every entry carries a first-order bound `e` on its error, propagated from the coefficient
//! bounds through each operation (plus one rounding per operation):
//! `e(r_i[j]) = e(r_{i−2}[j+1]) + |q| e(r_{i−1}[j+1]) + e(q) |r_{i−1}[j+1]| + 2u(|r_{i−2}[j+1]| + |q r_{i−1}[j+1]|)`,
//! `e(q) = |q| (e(r_{i−2}[0])/|r_{i−2}[0]| + e(r_{i−1}[0])/|r_{i−1}[0]| + u)`.
//! A first-column entry decides only when `|r| > MARGIN · e`; otherwise the test reports a tie
//! and the caller falls back to eigenvalues. MARGIN = 8 keeps the first-order bound valid
//! (relative perturbations of every pivot stay below 1/8).

const U: f64 = f64::EPSILON / 2.0;
/// Certification margin on |entry| / error bound.
pub(crate) const MARGIN: f64 = 8.0;
/// Largest degree handled on the stack.
const WMAX: usize = 16;

/// Outcome of the Routh–Hurwitz test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Routh {
    /// All roots certified in the open left half plane.
    Stable,
    /// At least one root certified in the open right half plane.
    Unstable,
    /// An entry is within its error bound of zero: undecided.
    Tie,
}

/// Whether `v` is finite and farther from zero than MARGIN times its error bound.
fn certified(v: f64, e: f64) -> bool {
    v.is_finite() && v.abs() > MARGIN * e
}

/// Routh–Hurwitz on ascending coefficients `c` (degree `c.len() − 1` ≤ 2·16 − 1) with error
/// bounds `e`. Allocation-free.
pub(crate) fn routh(c: &[f64], e: &[f64]) -> Routh {
    let nd = c.len() - 1;
    if nd == 0 {
        return if c[0].abs() > MARGIN * e[0] {
            Routh::Stable
        } else {
            Routh::Tie
        };
    }
    let w = nd / 2 + 1;
    if w > WMAX {
        return Routh::Tie;
    }
    let lead = c[nd];
    if !certified(lead, e[nd]) {
        return Routh::Tie;
    }
    let sg = lead.signum();
    // necessary condition: every coefficient positive (after normalising the sign)
    for k in 0..=nd {
        if sg * c[k] < -MARGIN * e[k] {
            return Routh::Unstable;
        }
    }
    let (mut r0, mut e0) = ([0.0f64; WMAX + 1], [0.0f64; WMAX + 1]);
    let (mut r1, mut e1) = ([0.0f64; WMAX + 1], [0.0f64; WMAX + 1]);
    for j in 0..w {
        // descending b_i = c[nd − i]
        if 2 * j <= nd {
            r0[j] = sg * c[nd - 2 * j];
            e0[j] = e[nd - 2 * j];
        }
        if 2 * j < nd {
            r1[j] = sg * c[nd - 2 * j - 1];
            e1[j] = e[nd - 2 * j - 1];
        }
    }
    // row 0 first entry is the leading coefficient, certified above
    for _row in 1..=nd {
        let p = r1[0];
        if !certified(p, e1[0]) {
            return Routh::Tie;
        }
        if p < 0.0 {
            return Routh::Unstable;
        }
        let q = r0[0] / p;
        let eq = q.abs() * (e0[0] / r0[0].abs() + e1[0] / p.abs() + U);
        let (mut r2, mut e2) = ([0.0f64; WMAX + 1], [0.0f64; WMAX + 1]);
        for j in 0..w {
            let (a, b) = (r0[j + 1], r1[j + 1]);
            let qb = q * b;
            r2[j] = a - qb;
            e2[j] = e0[j + 1] + q.abs() * e1[j + 1] + eq * b.abs() + 2.0 * U * (a.abs() + qb.abs());
        }
        r0 = r1;
        e0 = e1;
        r1 = r2;
        e1 = e2;
    }
    Routh::Stable
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(roots: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in roots {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &v) in c.iter().enumerate() {
                n[i + 1] += v;
                n[i] -= r * v;
            }
            c = n;
        }
        c
    }

    #[test]
    fn analytic_real_roots() {
        let e = |c: &[f64]| c.iter().map(|v| 4.0 * U * v.abs()).collect::<Vec<_>>();
        let c = from_roots(&[-1.0, -2.0, -3.0, -0.5]);
        assert_eq!(routh(&c, &e(&c)), Routh::Stable);
        let c = from_roots(&[-1.0, -2.0, 3.0, -0.5]);
        assert_eq!(routh(&c, &e(&c)), Routh::Unstable);
        // (λ² + 1)(λ + 1): roots on the axis, exact tie
        let c = [1.0, 1.0, 1.0, 1.0];
        assert_eq!(routh(&c, &e(&c)), Routh::Tie);
        // (λ² − 0.01 λ + 1)(λ + 1) = λ³ + 0.99 λ² + 0.99 λ + 1: unstable pair
        let c = [1.0, 0.99, 0.99, 1.0];
        assert_eq!(routh(&c, &e(&c)), Routh::Unstable);
        let c = [1.0, 1.01, 1.01, 1.0];
        assert_eq!(routh(&c, &e(&c)), Routh::Stable);
    }
}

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
///
/// The array is kept as two rows on the stack, each new row overwriting the one two above in
/// place (no copies), and row `i` computes only its `⌊(N − i)/2⌋ + 1` entries: the entries
/// beyond are exact zeros with zero error bound (both of their operands are, and q and e(q)
/// are finite; if q overflows, the next pivot is ±inf or NaN in both forms, a tie), so they are
/// left at 0 instead of being recomputed; the last row, whose first
/// entry is never examined, is not formed, and each pivot's relative error e/|r| is computed
/// once and reused as the next row's. The arithmetic of every examined entry is the same, in
/// the same order, as the textbook loop over full-width rows (kept as the test reference
/// `routh_reference`; the tests compare the two verdicts on random and adversarial
/// polynomials).
///
/// Never inlined: inlined into its caller it ran 2 % slower (the fast 128 × 128 map of
/// examples/map_profile.rs: 21.15M against 20.78M instructions in `routh`), and whether the
/// compiler inlined it changed with unrelated edits elsewhere.
#[inline(never)]
pub(crate) fn routh(c: &[f64], e: &[f64]) -> Routh {
    // degree 12 (det Q of the paper's rotor away from the structural zeros) is the map's case:
    // a copy of the same code with the degree a constant, its loops unrolled
    if c.len() == 13 {
        routh_of_degree(c, e, 12)
    } else {
        routh_of_degree(c, e, c.len() - 1)
    }
}

/// [`routh`] for `nd = c.len() − 1`.
#[inline(always)]
fn routh_of_degree(c: &[f64], e: &[f64], nd: usize) -> Routh {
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
    for (&ck, &ek) in c.iter().zip(e) {
        if sg * ck < -MARGIN * ek {
            return Routh::Unstable;
        }
    }
    let (mut ra, mut ea) = ([0.0f64; WMAX + 1], [0.0f64; WMAX + 1]);
    let (mut rb, mut eb) = ([0.0f64; WMAX + 1], [0.0f64; WMAX + 1]);
    for j in 0..w {
        // descending b_i = c[nd − i]
        if 2 * j <= nd {
            ra[j] = sg * c[nd - 2 * j];
            ea[j] = e[nd - 2 * j];
        }
        if 2 * j < nd {
            rb[j] = sg * c[nd - 2 * j - 1];
            eb[j] = e[nd - 2 * j - 1];
        }
    }
    // (r0, e0) = row i − 2, (r1, e1) = row i − 1; row 0's first entry is the leading
    // coefficient, certified above
    let (mut r0, mut e0, mut r1, mut e1) = (&mut ra, &mut ea, &mut rb, &mut eb);
    let mut rel0 = e0[0] / r0[0].abs();
    for row in 1..nd + 1 {
        let p = r1[0];
        if !certified(p, e1[0]) {
            return Routh::Tie;
        }
        if p < 0.0 {
            return Routh::Unstable;
        }
        if row == nd {
            break;
        }
        let q = r0[0] / p;
        let rel1 = e1[0] / p.abs();
        let eq = q.abs() * (rel0 + rel1 + U);
        // row `row + 1` has `len` entries; row `row − 1` (overwritten) had `len + 1`
        let len = (nd - row - 1) / 2 + 1;
        // rows i − 2 (entries 0 ..= len) and i − 1 (entries 1 ..= len)
        let (x0, f0) = (&mut r0[..=len], &mut e0[..=len]);
        let (x1, f1) = (&r1[1..=len], &e1[1..=len]);
        for j in 0..len {
            let (a, b) = (x0[j + 1], x1[j]);
            let qb = q * b;
            x0[j] = a - qb;
            f0[j] = f0[j + 1] + q.abs() * f1[j] + eq * b.abs() + 2.0 * U * (a.abs() + qb.abs());
        }
        r0[len] = 0.0;
        e0[len] = 0.0;
        std::mem::swap(&mut r0, &mut r1);
        std::mem::swap(&mut e0, &mut e1);
        rel0 = rel1;
    }
    Routh::Stable
}

/// The textbook form of [`routh`]: every row at full width, copied down each step. The
/// reference its verdicts are tested against.
#[cfg(test)]
fn routh_reference(c: &[f64], e: &[f64]) -> Routh {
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

    /// The trimmed array (in place, shrinking rows, no last row) gives the reference's verdict
    /// on every polynomial: products of random real roots and pairs on both sides of the axis
    /// and on it, random coefficients of random signs and magnitudes (1e-300 … 1e300, so that
    /// pivots over- and underflow), exact zeros, non-finite entries, and error bounds from 0 to
    /// beyond the coefficients (ties), for every degree 0 … 31 and one beyond the stack width.
    #[test]
    fn trimmed_array_gives_the_reference_verdict() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let mut seen = [0usize; 3];
        for case in 0..60_000 {
            let nd = case % 34;
            let kind = (case / 34) % 5;
            let mut c: Vec<f64> = match kind {
                // real roots and complex pairs near the axis, either side
                0 | 1 => {
                    let mut c = vec![1.0];
                    let mut k = 0;
                    while k < nd {
                        let re = if kind == 0 {
                            -10f64.powf(rng.random_range(-3.0..2.0))
                        } else {
                            rng.random_range(-0.05..0.02)
                        };
                        if k + 1 < nd && rng.random_range(0.0..1.0) < 0.6 {
                            let im = 10f64.powf(rng.random_range(-2.0..1.0));
                            c = poly(&c, &[re * re + im * im, -2.0 * re, 1.0]);
                            k += 2;
                        } else {
                            c = poly(&c, &[-re, 1.0]);
                            k += 1;
                        }
                    }
                    c
                }
                // on the axis: (λ² + a)… times stable factors, exact ties of the true array
                2 => {
                    let mut c = vec![1.0];
                    for k in 0..nd {
                        c = if k % 2 == 0 && k + 1 < nd {
                            poly(&c, &[rng.random_range(0.1..4.0), 0.0, 1.0])
                        } else {
                            poly(&c, &[rng.random_range(0.1..4.0), 1.0])
                        };
                    }
                    c.truncate(nd + 1);
                    c.resize(nd + 1, 1.0);
                    c
                }
                // random signs and magnitudes, exact zeros
                3 => (0..=nd)
                    .map(|_| match rng.random_range(0..10) {
                        0 => 0.0,
                        1 => -10f64.powf(rng.random_range(-300.0..300.0)),
                        _ => 10f64.powf(rng.random_range(-300.0..300.0)),
                    })
                    .collect(),
                // positive with wild magnitudes, some non-finite
                _ => (0..=nd)
                    .map(|_| match rng.random_range(0..40) {
                        0 => f64::NAN,
                        1 => f64::INFINITY,
                        2 => f64::NEG_INFINITY,
                        _ => 10f64.powf(rng.random_range(-200.0..200.0)),
                    })
                    .collect(),
            };
            if rng.random_range(0..4) == 0 {
                for v in &mut c {
                    *v = -*v;
                }
            }
            let rel = match rng.random_range(0..4) {
                0 => 0.0,
                1 => 4.0 * U,
                2 => 10f64.powf(rng.random_range(-14.0..-1.0)),
                _ => 10f64.powf(rng.random_range(-3.0..1.0)),
            };
            let e: Vec<f64> = c
                .iter()
                .map(|v| {
                    if rng.random_range(0..50) == 0 {
                        f64::INFINITY
                    } else {
                        rel * v.abs() * rng.random_range(0.5..2.0)
                    }
                })
                .collect();
            let (got, want) = (routh(&c, &e), routh_reference(&c, &e));
            assert_eq!(got, want, "case {case}: c = {c:?}, e = {e:?}");
            seen[got as usize] += 1;
        }
        // every outcome occurs often
        assert!(seen.iter().all(|&k| k > 3_000), "{seen:?}");
    }

    fn poly(a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                r[i + j] += x * y;
            }
        }
        r
    }
}

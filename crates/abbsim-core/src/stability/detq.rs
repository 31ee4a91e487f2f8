//! The structured characteristic polynomial of a balanced state of the disk-on-shaft structure
//! ([`DiskOnShaft`]), with coefficient error bounds.
//!
//! # The structured polynomial at the balanced state
//!
//! At x = y = α = β = 0, q̇ = 0 the polynomial matrix `P(λ) = λ²M + λC + K` has the block form
//! `[[A(λ), B(λ)], [G(λ), d(λ) I_n]]` with `d(λ) = mR²λ² + Dλ`, where `B` (ball columns) is
//! non-zero only in the x, y rows and `G` (ball rows) only in the x, y columns (the α, β rows of
//! the ball columns carry mR²β, α̇, β̇, α, β, all zero there). The Schur complement on the ball
//! block gives, for n ≥ 1,
//!
//! ```text
//! det P(λ) = d(λ)^(n−2) · det Q(λ),   Q = [[d A_xy,xy − E, d A_xy,αβ], [A_αβ,xy, A_αβ,αβ]],
//! E = Σ_i B_:,i G_i,:  (2 × 2, degree 4),
//! ```
//!
//! so the spectrum is {0, −D/(mR²)} (each n − 2 times: the equilibrium family of eq. 24 and
//! the free ball drag mode) plus the 12 roots of the degree-12 `det Q`, for any n ≥ 2. With
//! `P = λ² − ω²`, `μ = mR`, `S = Σ sin²φ_i`, `C = Σ cos²φ_i`, `X = Σ sin φ_i cos φ_i`:
//!
//! ```text
//! E_xx = μ²(S P² − 4ω² C λ²)          E_xy = −μ²(X P² + 2nωλP + 4ω² X λ²)
//! E_yx = −μ²(X P² − 2nωλP + 4ω² X λ²) E_yy = μ²(C P² − 4ω² S λ²)
//! ```
//!
//! `det Q` is expanded exactly by the generalized Laplace expansion along rows (x, y), in
//! polynomial arithmetic (about 700 multiplications). Every operation is repeated on absolute
//! values (a running error analysis): the computed coefficient `c_k` then satisfies
//! `|c_k − ĉ_k| ≤ γ · |c|_k` with `|c|_k` the same expansion on magnitudes and γ = 64u (u the
//! unit round-off), which covers the ≤ 3 roundings of each input entry, the 4-factor products
//! and the sums of ≤ 24 terms with a factor ≥ 2 to spare. Inputs formed by a cancellation
//! (k − M_tω²) enter the magnitude run as the sum of the magnitudes.
//!
use crate::linalg::charpoly::U;
use crate::model::{DiskOnShaft, RaceBalance};

/// A polynomial value and its magnitude run (ascending coefficients).
#[derive(Debug, Clone, Copy)]
struct Pa<const L: usize> {
    v: [f64; L],
    a: [f64; L],
}

impl<const L: usize> Pa<L> {
    fn zero() -> Self {
        Pa {
            v: [0.0; L],
            a: [0.0; L],
        }
    }
    /// From (value, magnitude) pairs per coefficient.
    fn from(c: &[(f64, f64)]) -> Self {
        let mut p = Self::zero();
        for (k, &(v, a)) in c.iter().enumerate() {
            p.v[k] = v;
            p.a[k] = a.abs();
        }
        p
    }
    fn scale(&self, s: f64) -> Self {
        let mut p = *self;
        for k in 0..L {
            p.v[k] *= s;
            p.a[k] *= s.abs();
        }
        p
    }
}

/// p − q (the magnitudes add).
fn sub<const L: usize>(p: &Pa<L>, q: &Pa<L>) -> Pa<L> {
    let mut r = *p;
    for k in 0..L {
        r.v[k] -= q.v[k];
        r.a[k] += q.a[k];
    }
    r
}

/// Product of p (first `dp + 1` coefficients) and q (first `dq + 1`), into an array of length O.
fn mul<const A: usize, const B: usize, const O: usize>(
    p: &Pa<A>,
    dp: usize,
    q: &Pa<B>,
    dq: usize,
) -> Pa<O> {
    let mut r = Pa::<O>::zero();
    for i in 0..=dp {
        let (pv, pa) = (p.v[i], p.a[i]);
        if pa == 0.0 {
            continue;
        }
        for j in 0..=dq {
            r.v[i + j] += pv * q.v[j];
            r.a[i + j] += pa * q.a[j];
        }
    }
    r
}

/// `det Q(λ)` at the spin speed `w` for the balanced state of the structure `disk` (any units;
/// the stability analysis passes the scaled model's) with the ball sums of `shape`: 13
/// ascending coefficients and their error bounds. The same as [`DetQRow::new`]`(disk, shape).at(w)`.
#[cfg(test)]
pub(crate) fn balanced_det_q(
    disk: &DiskOnShaft,
    shape: &RaceBalance,
    w: f64,
) -> ([f64; 13], [f64; 13]) {
    DetQRow::new(disk, shape).at(w)
}

/// Largest input magnitude of the fast path of [`DetQRow::at`]: the sum of the magnitudes of
/// all coefficients of the entries of A, d, E and kc (which bounds the largest) at most this,
/// so that no intermediate of the expansion overflows (see [`DetQRow`]).
const FAST_INPUT_MAX: f64 = 1e40;

/// `det Q(λ)` along a row of a stability map: the parts of [`balanced_det_q`] that do not
/// depend on the spin speed ω, computed once ([`DetQRow::new`]), and the rest per ω
/// ([`DetQRow::at`]). In every figure of the paper only ω varies along a row.
///
/// # Bit for bit the full expansion
///
/// [`DetQRow::at`] returns exactly (every bit of every coefficient and bound) what the full
/// Laplace expansion of the module docs returns (`det_q_reference`, which it falls back to
/// outside its fast case), so the error bounds of the module docs hold unchanged: they are a
/// property of that computation, and this is that computation with the vanishing terms left
/// out. Why leaving them out changes no bit:
///
/// * The ω-independent parts (d, kc, d·kc, and the whole Laplace term of the α, β column pair
///   (0, 1), whose minors −(d·(−kc))(d·kc) and −kc·(−kc) contain no ω) are computed by the same
///   operations on the same numbers; memoizing them changes nothing.
/// * Every ω-dependent input is formed by the same expression with the same association
///   (`2·M_t` is a row constant because `2.0 * mt * w` is `(2.0 * mt) * w`).
/// * The products that are skipped are those with a structurally zero factor: the zero entries
///   of Q (q02, q13, q20, q31), the zero coefficients of d (λ⁰) and kc (λ¹, λ²), the λ⁰ and λ²
///   coefficients of A_αβ, A_βα and the even coefficients of E_xy, E_yx (all ∝ Σ sin φ cos φ,
///   which [`crate::equilibrium`] sets to exactly 0 for every balanced state; the fast path
///   requires `shape.cs == 0`), and the coefficients beyond each factor's degree. With every
///   factor finite such a product is ±0. Every coefficient is an accumulator that starts at +0
///   and adds (or subtracts) products in a fixed order; in round-to-nearest such a sum is never
///   −0 (x + y = −0 only for x = y = −0), so adding ±0 to it changes no bit, and the remaining
///   products are added in the original order (ascending index of the left factor). A
///   difference `0 − p` with an omitted zero polynomial is kept as `0.0 - p` (not `-p`), and
///   magnitudes are non-negative (+0 + a = a).
/// * Finiteness: the fast path runs only when the sum of the magnitudes of all input
///   coefficients is at most [`FAST_INPUT_MAX`] = 1e40. With M = max(1, that sum), the entries
///   of the rows x, y of Q are at most 4M², their 2 × 2 minors 160M⁴, those of the rows α, β
///   6M², each Laplace term 4800M⁶ and det Q 3·10⁴M⁶ < 10²⁴⁵ (values are bounded by the
///   magnitudes, the same operations on absolute values): nothing overflows, so every skipped
///   product is indeed ±0 (never inf · 0 = NaN). Larger inputs (ω/ω0 ≳ 1e9) and `cs ≠ 0` take
///   the full expansion.
///
/// The tests compare the two bit for bit on random parameters (n = 2 … 6, ω = 0, D = 0, ε = 0,
/// the edge of existence, huge ω), with the row built at one ω and evaluated at others.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DetQRow {
    /// The structure and shape, for the full expansion outside the fast case.
    disk: DiskOnShaft,
    shape: RaceBalance,
    /// Whether the fast path applies to this row (Σ sin φ cos φ = 0, row constants bounded).
    fast: bool,
    /// Sum of the magnitudes of the ω-independent input coefficients.
    row_mag: f64,
    k: f64,
    ct: f64,
    neg_ct: f64,
    cr: f64,
    mt: f64,
    two_mt: f64,
    neg_two_mt: f64,
    kr: f64,
    jz_j: f64,
    jz_j_abs: f64,
    jz_2j: f64,
    mr2: f64,
    mu2: f64,
    s: f64,
    c: f64,
    /// λ² coefficients of A_αα, A_ββ: J + mR² S, J + mR² C.
    j_s: f64,
    j_c: f64,
    two_nf: f64,
    neg_two_nf: f64,
    kcp: Pi<5>,
    kcm: Pi<5>,
    d: Pi<5>,
    /// d·kc and d·(−kc): q12 and q03.
    dkcp: Pi<5>,
    dkcm: Pi<5>,
    /// The Laplace term of the α, β column pair (0, 1) (ω-independent).
    t6: Pi<13>,
}

/// A polynomial value and its magnitude run interleaved, `[value, magnitude]` per coefficient
/// (ascending): the layout of [`DetQRow::at`]'s fast path, where each value operation and its
/// magnitude twin are one two-lane operation (the same IEEE operations as on [`Pa`]).
type Pi<const L: usize> = [[f64; 2]; L];

/// A [`Pa`] interleaved.
fn interleaved<const L: usize>(p: &Pa<L>) -> Pi<L> {
    let mut r = [[0.0; 2]; L];
    for k in 0..L {
        r[k] = [p.v[k], p.a[k]];
    }
    r
}

/// `r[i + j] += p[i] q[j]` (and the magnitudes) for i in `pi`, j in `qj` (inclusive), i outer
/// ascending: the products of [`mul`] with both factors in the given index ranges.
#[inline(always)]
fn pmul<const A: usize, const B: usize, const O: usize>(
    p: &Pi<A>,
    pi: (usize, usize),
    q: &Pi<B>,
    qj: (usize, usize),
) -> Pi<O> {
    let mut r = [[0.0; 2]; O];
    for i in pi.0..=pi.1 {
        let x = p[i];
        for j in qj.0..=qj.1 {
            let y = q[j];
            r[i + j][0] += x[0] * y[0];
            r[i + j][1] += x[1] * y[1];
        }
    }
    r
}

/// p − q as [`sub`] forms it (the magnitudes add).
#[inline(always)]
fn psub<const L: usize>(p: &Pi<L>, q: &Pi<L>) -> Pi<L> {
    let mut r = *p;
    for k in 0..L {
        r[k][0] -= q[k][0];
        r[k][1] += q[k][1];
    }
    r
}

/// `0 − p` as [`sub`] forms it (values `0.0 - v`, magnitudes unchanged).
#[inline(always)]
fn pneg<const L: usize>(p: &Pi<L>) -> Pi<L> {
    let mut r = *p;
    for k in 0..L {
        r[k][0] = 0.0 - p[k][0];
    }
    r
}

/// det ± t, magnitudes added.
#[inline(always)]
fn pacc(det: &mut Pi<13>, t: &Pi<13>, plus: bool) {
    for kk in 0..13 {
        if plus {
            det[kk][0] += t[kk][0];
        } else {
            det[kk][0] -= t[kk][0];
        }
        det[kk][1] += t[kk][1];
    }
}

impl DetQRow {
    /// The ω-independent parts for the system `p` (its ω is not read) and the ball sums of
    /// `shape`.
    pub(crate) fn new(disk: &DiskOnShaft, shape: &RaceBalance) -> Self {
        let nf = shape.n as f64;
        let (mt, k, kc, kr) = (disk.mt, disk.k, disk.kc, disk.kr);
        let (j, dr, ct, cr) = (disk.j, disk.drag, disk.ct, disk.cr);
        let (mu, mr2) = (disk.m_r, disk.m_r2);
        let (s, c) = (shape.s2, shape.c2);
        type P5 = Pa<5>;
        let kcp = P5::from(&[(kc, kc)]);
        let kcm = P5::from(&[(-kc, kc)]);
        let z = P5::zero();
        let d = P5::from(&[(0.0, 0.0), (dr, dr), (mr2, mr2)]);
        let dkcp = mul::<5, 5, 5>(&d, 2, &kcp, 0);
        let dkcm = mul::<5, 5, 5>(&d, 2, &kcm, 0);
        // the pair (2, 3 | 0, 1) of the expansion, exactly as `det_q_reference` forms it
        let top = sub(
            &mul::<5, 5, 9>(&z, 4, &z, 4),
            &mul::<5, 5, 9>(&dkcm, 4, &dkcp, 4),
        );
        let bot = sub(
            &mul::<5, 5, 5>(&z, 2, &z, 2),
            &mul::<5, 5, 5>(&kcp, 2, &kcm, 2),
        );
        let t6 = mul::<9, 5, 13>(&top, 8, &bot, 4);
        let mu2 = mu * mu;
        let (j_s, j_c) = (j + mr2 * s, j + mr2 * c);
        // magnitudes of the input coefficients that do not depend on ω (A: c_t, M_t, c_r, the
        // λ² terms of A_αα, A_ββ; d; kc; the λ⁴ terms of E_xx, E_yy)
        let row_mag = ct.abs()
            + mt.abs()
            + cr.abs()
            + j_s.abs()
            + j_c.abs()
            + d.a[1]
            + d.a[2]
            + kcp.a[0]
            + s.abs() * mu2.abs()
            + c.abs() * mu2.abs();
        DetQRow {
            disk: *disk,
            shape: *shape,
            fast: shape.cs == 0.0 && row_mag <= FAST_INPUT_MAX,
            row_mag,
            k,
            ct,
            neg_ct: -ct,
            cr,
            mt,
            two_mt: 2.0 * mt,
            neg_two_mt: -2.0 * mt,
            kr,
            jz_j: disk.jz_j,
            jz_j_abs: disk.jz_j.abs(),
            jz_2j: disk.jz_2j,
            mr2,
            mu2,
            s,
            c,
            j_s,
            j_c,
            two_nf: 2.0 * nf,
            neg_two_nf: -2.0 * nf,
            kcp: interleaved(&kcp),
            kcm: interleaved(&kcm),
            d: interleaved(&d),
            dkcp: interleaved(&dkcp),
            dkcm: interleaved(&dkcm),
            t6: interleaved(&t6),
        }
    }

    /// `det Q(λ)` at the spin speed `w` (in the units of the `p` given to [`DetQRow::new`]):
    /// 13 ascending coefficients and their error bounds, bit for bit [`balanced_det_q`] of
    /// those parameters at `w` (see the type's docs).
    pub(crate) fn at(&self, w: f64) -> ([f64; 13], [f64; 13]) {
        self.at_fast(w)
            .unwrap_or_else(|| det_q_reference(&self.disk, &self.shape, w))
    }

    /// [`DetQRow::at`] on its fast path, None outside its fast case.
    #[inline]
    fn at_fast(&self, w: f64) -> Option<([f64; 13], [f64; 13])> {
        if !self.fast {
            return None;
        }
        let (k, mt, mr2, mu2, s, c) = (self.k, self.mt, self.mr2, self.mu2, self.s, self.c);
        let w2 = w * w;
        let (w3, w4) = (w2 * w, w2 * w2);
        let g = self.jz_2j * w;
        let ka = self.kr + self.jz_j * w2;
        let ka_abs = self.kr + self.jz_j_abs * w2;
        // the inputs as `Pa::from` forms them: (value, |magnitude|) per coefficient
        let pair = |v: f64, a: f64| [v, a.abs()];
        let z = [0.0, 0.0];
        let (ct, cr) = (self.ct, self.cr);
        let a00: Pi<5> = [
            pair(k - mt * w2, k + mt * w2),
            pair(ct, ct),
            pair(mt, mt),
            z,
            z,
        ];
        let a01: Pi<5> = [
            pair(self.neg_ct * w, ct * w),
            pair(self.neg_two_mt * w, self.two_mt * w),
            z,
            z,
            z,
        ];
        let a10: Pi<5> = [
            pair(ct * w, ct * w),
            pair(self.two_mt * w, self.two_mt * w),
            z,
            z,
            z,
        ];
        let a22: Pi<5> = [
            pair(ka + mr2 * w2 * s, ka_abs + mr2 * w2 * s),
            pair(cr, cr),
            pair(self.j_s, self.j_s),
            z,
            z,
        ];
        let a33: Pi<5> = [
            pair(ka + mr2 * w2 * c, ka_abs + mr2 * w2 * c),
            pair(cr, cr),
            pair(self.j_c, self.j_c),
            z,
            z,
        ];
        // A_αβ = g λ, A_βα = −g λ (their λ⁰, λ² terms are ∝ Σ sin φ cos φ = 0)
        let (g_v, g_a) = (g, g.abs());
        // E_xx, E_yy (then `scale(mR·mR)`), E_xy, E_yx (odd coefficients only: the even ones
        // are ∝ Σ sin φ cos φ = 0; then `scale(−mR·mR)`)
        let mu2a = mu2.abs();
        let neg_mu2 = -mu2;
        let exx: Pi<5> = [
            [s * w4 * mu2, (s * w4).abs() * mu2a],
            z,
            [
                (-2.0 * w2 * s - 4.0 * w2 * c) * mu2,
                (2.0 * w2 * s + 4.0 * w2 * c).abs() * mu2a,
            ],
            z,
            [s * mu2, s.abs() * mu2a],
        ];
        let eyy: Pi<5> = [
            [c * w4 * mu2, (c * w4).abs() * mu2a],
            z,
            [
                (-2.0 * w2 * c - 4.0 * w2 * s) * mu2,
                (2.0 * w2 * c + 4.0 * w2 * s).abs() * mu2a,
            ],
            z,
            [c * mu2, c.abs() * mu2a],
        ];
        let exy: Pi<5> = [
            z,
            [
                self.neg_two_nf * w3 * neg_mu2,
                (self.two_nf * w3).abs() * mu2a,
            ],
            z,
            [self.two_nf * w * neg_mu2, (self.two_nf * w).abs() * mu2a],
            z,
        ];
        let eyx: Pi<5> = [
            z,
            [self.two_nf * w3 * neg_mu2, (self.two_nf * w3).abs() * mu2a],
            z,
            [
                self.neg_two_nf * w * neg_mu2,
                (self.two_nf * w).abs() * mu2a,
            ],
            z,
        ];
        // every input coefficient bounded (see the type's docs), else the full expansion
        let mag = self.row_mag
            + a00[0][1]
            + a01[0][1]
            + a01[1][1]
            + a10[0][1]
            + a10[1][1]
            + a22[0][1]
            + a33[0][1]
            + 2.0 * g_a
            + exx[0][1]
            + exx[2][1]
            + eyy[0][1]
            + eyy[2][1]
            + exy[1][1]
            + exy[3][1]
            + eyx[1][1]
            + eyx[3][1];
        if mag.is_nan() || mag > FAST_INPUT_MAX {
            return None;
        }
        let d = &self.d;
        // Q rows x, y (degree 4); d has the coefficients λ¹, λ² only, d·a01 and d·a10 λ¹ … λ³
        let da00 = pmul::<5, 5, 5>(d, (1, 2), &a00, (0, 2));
        let q00 = psub(&da00, &exx);
        let q11 = psub(&da00, &eyy);
        let q01 = psub(&pmul::<5, 5, 5>(d, (1, 2), &a01, (0, 1)), &exy);
        let q10 = psub(&pmul::<5, 5, 5>(d, (1, 2), &a10, (0, 1)), &eyx);
        // q01, q10 have the coefficients λ¹ … λ³; d·kc λ¹, λ²; kc λ⁰
        let (dkcp, dkcm, kcp, kcm) = (&self.dkcp, &self.dkcm, &self.kcp, &self.kcm);
        let mut det: Pi<13> = [z; 13];
        // (0, 1 | 2, 3), +: top q00 q11 − q01 q10, bot A_αα A_ββ − A_αβ A_βα
        let top = psub(
            &pmul::<5, 5, 9>(&q00, (0, 4), &q11, (0, 4)),
            &pmul::<5, 5, 9>(&q01, (1, 3), &q10, (1, 3)),
        );
        let mut gg: Pi<5> = [z; 5];
        gg[2][0] += g_v * (0.0 - g_v);
        gg[2][1] += g_a * g_a;
        let bot = psub(&pmul::<5, 5, 5>(&a22, (0, 2), &a33, (0, 2)), &gg);
        pacc(
            &mut det,
            &pmul::<9, 5, 13>(&top, (0, 8), &bot, (0, 4)),
            true,
        );
        // (0, 2 | 1, 3), −: top q00·(d kc), bot kc·A_ββ
        let top = pmul::<5, 5, 9>(&q00, (0, 4), dkcp, (1, 2));
        let bot = pmul::<5, 5, 5>(kcp, (0, 0), &a33, (0, 2));
        pacc(
            &mut det,
            &pmul::<9, 5, 13>(&top, (1, 6), &bot, (0, 2)),
            false,
        );
        // (0, 3 | 1, 2), +: top 0 − (d·(−kc))·q10, bot kc·A_βα
        let top = pneg(&pmul::<5, 5, 9>(dkcm, (1, 2), &q10, (1, 3)));
        let mut bot: Pi<5> = [z; 5];
        bot[1][0] += kcp[0][0] * (0.0 - g_v);
        bot[1][1] += kcp[0][1] * g_a;
        pacc(
            &mut det,
            &pmul::<9, 5, 13>(&top, (2, 5), &bot, (1, 1)),
            true,
        );
        // (1, 2 | 0, 3), +: top q01·(d kc), bot 0 − A_αβ·(−kc)
        let top = pmul::<5, 5, 9>(&q01, (1, 3), dkcp, (1, 2));
        let mut ak: Pi<5> = [z; 5];
        ak[1][0] += g_v * kcm[0][0];
        ak[1][1] += g_a * kcm[0][1];
        let bot = pneg(&ak);
        pacc(
            &mut det,
            &pmul::<9, 5, 13>(&top, (2, 5), &bot, (1, 1)),
            true,
        );
        // (1, 3 | 0, 2), −: top 0 − (d·(−kc))·q11, bot 0 − A_αα·(−kc)
        let top = pneg(&pmul::<5, 5, 9>(dkcm, (1, 2), &q11, (0, 4)));
        let bot = pneg(&pmul::<5, 5, 5>(&a22, (0, 2), kcm, (0, 0)));
        pacc(
            &mut det,
            &pmul::<9, 5, 13>(&top, (1, 6), &bot, (0, 2)),
            false,
        );
        // (2, 3 | 0, 1), +: ω-independent
        pacc(&mut det, &self.t6, true);
        let (mut v, mut err) = ([0.0; 13], [0.0; 13]);
        for kk in 0..13 {
            v[kk] = det[kk][0];
            err[kk] = det[kk][1] * (64.0 * U);
        }
        Some((v, err))
    }
}

/// `det Q(λ)` of the structure `disk` at the spin speed `w` with the ball sums of `shape`, by the full Laplace expansion: every product of every
/// term, zero or not. [`DetQRow::at`] is bit for bit equal to it (and falls back to it
/// outside its fast case).
fn det_q_reference(disk: &DiskOnShaft, shape: &RaceBalance, w: f64) -> ([f64; 13], [f64; 13]) {
    let nf = shape.n as f64;
    let (mt, k, kc, kr) = (disk.mt, disk.k, disk.kc, disk.kr);
    let (j, dr, ct, cr) = (disk.j, disk.drag, disk.ct, disk.cr);
    let (mu, mr2) = (disk.m_r, disk.m_r2);
    let w2 = w * w;
    let (s, c, x) = (shape.s2, shape.c2, shape.cs);
    let g = disk.jz_2j * w;
    let ka = kr + disk.jz_j * w2;
    let ka_abs = kr + disk.jz_j.abs() * w2;
    // A (4 × 4, degree 2), rows/cols x, y, α, β
    type P5 = Pa<5>;
    let a00 = P5::from(&[(k - mt * w2, k + mt * w2), (ct, ct), (mt, mt)]);
    let a01 = P5::from(&[(-ct * w, ct * w), (-2.0 * mt * w, 2.0 * mt * w)]);
    let a10 = P5::from(&[(ct * w, ct * w), (2.0 * mt * w, 2.0 * mt * w)]);
    let kcp = P5::from(&[(kc, kc)]);
    let kcm = P5::from(&[(-kc, kc)]);
    let z = P5::zero();
    let a22 = P5::from(&[
        (ka + mr2 * w2 * s, ka_abs + mr2 * w2 * s),
        (cr, cr),
        (j + mr2 * s, j + mr2 * s),
    ]);
    let a33 = P5::from(&[
        (ka + mr2 * w2 * c, ka_abs + mr2 * w2 * c),
        (cr, cr),
        (j + mr2 * c, j + mr2 * c),
    ]);
    let a23 = P5::from(&[(-mr2 * w2 * x, mr2 * w2 * x), (g, g), (-mr2 * x, mr2 * x)]);
    let a32 = P5::from(&[(-mr2 * w2 * x, mr2 * w2 * x), (-g, g), (-mr2 * x, mr2 * x)]);
    // d(λ) = D λ + mR² λ²
    let d = P5::from(&[(0.0, 0.0), (dr, dr), (mr2, mr2)]);
    // E, degree 4
    let mu2 = mu * mu;
    let (w3, w4) = (w2 * w, w2 * w2);
    let exx = P5::from(&[
        (s * w4, s * w4),
        (0.0, 0.0),
        (-2.0 * w2 * s - 4.0 * w2 * c, 2.0 * w2 * s + 4.0 * w2 * c),
        (0.0, 0.0),
        (s, s),
    ])
    .scale(mu2);
    let eyy = P5::from(&[
        (c * w4, c * w4),
        (0.0, 0.0),
        (-2.0 * w2 * c - 4.0 * w2 * s, 2.0 * w2 * c + 4.0 * w2 * s),
        (0.0, 0.0),
        (c, c),
    ])
    .scale(mu2);
    let exy = P5::from(&[
        (x * w4, x * w4),
        (-2.0 * nf * w3, 2.0 * nf * w3),
        (2.0 * w2 * x, 6.0 * w2 * x),
        (2.0 * nf * w, 2.0 * nf * w),
        (x, x),
    ])
    .scale(-mu2);
    let eyx = P5::from(&[
        (x * w4, x * w4),
        (2.0 * nf * w3, 2.0 * nf * w3),
        (2.0 * w2 * x, 6.0 * w2 * x),
        (-2.0 * nf * w, 2.0 * nf * w),
        (x, x),
    ])
    .scale(-mu2);
    // Q rows x, y: degree 4; rows α, β: degree 2
    let q0: [P5; 4] = [
        sub(&mul::<5, 5, 5>(&d, 2, &a00, 2), &exx),
        sub(&mul::<5, 5, 5>(&d, 2, &a01, 2), &exy),
        z,
        mul::<5, 5, 5>(&d, 2, &kcm, 0),
    ];
    let q1: [P5; 4] = [
        sub(&mul::<5, 5, 5>(&d, 2, &a10, 2), &eyx),
        sub(&mul::<5, 5, 5>(&d, 2, &a00, 2), &eyy),
        mul::<5, 5, 5>(&d, 2, &kcp, 0),
        z,
    ];
    let q2: [P5; 4] = [z, kcp, a22, a23];
    let q3: [P5; 4] = [kcm, z, a32, a33];
    // generalized Laplace expansion along rows 0, 1
    const PAIRS: [(usize, usize, usize, usize, bool); 6] = [
        (0, 1, 2, 3, true),
        (0, 2, 1, 3, false),
        (0, 3, 1, 2, true),
        (1, 2, 0, 3, true),
        (1, 3, 0, 2, false),
        (2, 3, 0, 1, true),
    ];
    let mut det = Pa::<13>::zero();
    for &(a, b, ca, cb, plus) in &PAIRS {
        let top = sub(
            &mul::<5, 5, 9>(&q0[a], 4, &q1[b], 4),
            &mul::<5, 5, 9>(&q0[b], 4, &q1[a], 4),
        );
        let bot = sub(
            &mul::<5, 5, 5>(&q2[ca], 2, &q3[cb], 2),
            &mul::<5, 5, 5>(&q2[cb], 2, &q3[ca], 2),
        );
        let t = mul::<9, 5, 13>(&top, 8, &bot, 4);
        for kk in 0..13 {
            if plus {
                det.v[kk] += t.v[kk];
            } else {
                det.v[kk] -= t.v[kk];
            }
            det.a[kk] += t.a[kk];
        }
    }
    let mut err = det.a;
    for e in &mut err {
        *e *= 64.0 * U;
    }
    (det.v, err)
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::model::Model;
    use crate::params::{Param, Params, Ratios};

    fn bits(r: &([f64; 13], [f64; 13])) -> Vec<u64> {
        r.0.iter().chain(&r.1).map(|v| v.to_bits()).collect()
    }

    /// Random non-dimensional systems with a balanced state (n = 2 … 6), with some zero
    /// damping, zero eccentricity and edge cases mixed in.
    fn systems(count: usize, seed: u64) -> Vec<(Params, DiskOnShaft, RaceBalance)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        while out.len() < count {
            let mut lg = |lo: f64, hi: f64| 10f64.powf(rng.random_range(lo..hi));
            let mut r = Ratios {
                omega_ratio: lg(-2.0, 1.0),
                mass_ratio: lg(-4.0, -0.5),
                eccentricity_ratio: lg(-5.0, -1.0),
                drag_ratio: lg(-4.0, 1.0),
                zeta_t: lg(-4.0, 0.0),
                zeta_r: lg(-4.0, 0.0),
                length_ratio: lg(-1.0, 1.0),
                inertia_ratio: lg(-2.0, 0.0),
                polar_inertia_ratio: lg(-2.0, 0.3),
                mass_rotor: lg(-2.0, 3.0),
                radius: lg(-3.0, 0.0),
                ei: lg(-1.0, 4.0),
                n_balls: 2,
            };
            let pick = out.len() % 7;
            r.n_balls = 2 + out.len() % 5;
            match pick {
                1 => r.drag_ratio = 0.0,
                2 => r.eccentricity_ratio = 0.0,
                3 => {
                    r.zeta_t = 0.0;
                    r.zeta_r = 0.0;
                    r.drag_ratio = 0.0;
                }
                4 => r.eccentricity_ratio = r.n_balls as f64 * r.mass_ratio,
                _ => {}
            }
            let Ok(p) = Params::from_ratios(r) else {
                continue;
            };
            let nd = p.nondimensional();
            let model = Model::new(&nd);
            let disk = model
                .disk_on_shaft()
                .expect("the paper's rotor has the structure");
            if let Ok(b) = model.balance() {
                out.push((nd, disk, b.races[0]));
            }
        }
        out
    }

    /// The row evaluation is the full expansion bit for bit, at the row's own ω, at other ω
    /// (0, the paper's range, far beyond it) and where it falls back (huge ω, cs ≠ 0).
    #[test]
    fn row_evaluation_is_the_full_expansion_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut fast, mut total) = (0, 0);
        for (nd, disk, shape) in systems(3000, 5) {
            let row = DetQRow::new(&disk, &shape);
            assert!(row.fast, "{nd:?}");
            let own = nd.omega();
            for w in [
                own,
                0.0,
                rng.random_range(0.0..6.0),
                10f64.powf(rng.random_range(-6.0..3.0)),
                1e8,
                1e12,
                1e80,
                1e200,
            ] {
                let want = det_q_reference(&disk, &shape, w);
                assert_eq!(bits(&row.at(w)), bits(&want), "w = {w}, {nd:?}, {shape:?}");
                total += 1;
                fast += usize::from(row.at_fast(w).is_some());
            }
            // the public entry point
            let want = det_q_reference(&disk, &shape, own);
            assert_eq!(bits(&balanced_det_q(&disk, &shape, own)), bits(&want));
            // a shape off the symmetric family takes the full expansion
            let skew = RaceBalance { cs: 0.25, ..shape };
            let row = DetQRow::new(&disk, &skew);
            assert!(!row.fast);
            assert_eq!(
                bits(&row.at(own)),
                bits(&det_q_reference(&disk, &skew, own))
            );
        }
        // the fast path ran for every ω up to 1e8 (and some beyond), the full expansion at 1e80
        // and 1e200
        assert!(
            (15_000..=18_000).contains(&fast) && total == 24_000,
            "{fast} of {total}"
        );
    }

    /// A row built at one ω and evaluated at another equals the full expansion of the system
    /// at that ω (as `Params::with(OmegaRatio, …)` forms it), so nothing ω-dependent is cached.
    #[test]
    fn row_built_at_one_omega_serves_every_omega() {
        for (nd, disk, shape) in systems(400, 9) {
            let row = DetQRow::new(&disk, &shape);
            for wr in [0.0, 0.05, 0.7, 1.0, 2.3, 4.99, 30.0] {
                let other = nd.with(Param::OmegaRatio, wr).expect("valid");
                // the structure of the set at that ω is the same (it does not involve ω)
                let m = Model::new(&other);
                assert_eq!(m.disk_on_shaft(), Some(disk));
                let want = det_q_reference(&disk, &shape, other.omega());
                assert_eq!(bits(&row.at(other.omega())), bits(&want), "{wr}");
                assert_eq!(
                    bits(&balanced_det_q(&disk, &shape, other.omega())),
                    bits(&want),
                    "{wr}"
                );
            }
        }
    }
}

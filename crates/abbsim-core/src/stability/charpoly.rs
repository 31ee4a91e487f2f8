//! Characteristic polynomials with coefficient error bounds.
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
//! # The generic polynomial
//!
//! For any square matrix (the n = 1 case and cross-checks): Householder reduction to upper
//! Hessenberg form and the La Budde / Hyman recurrence
//! `p_k(λ) = (λ − h_kk) p_{k−1}(λ) − Σ_{i<k} h_ik (Π_{j=i+1..k} h_j,j−1) p_{i−1}(λ)`,
//! with the same magnitude run for the error bound (γ = 64u·N, N the size).

use nalgebra::DMatrix;

use crate::equilibrium::BalancedShape;
use crate::params::Params;

/// Unit round-off of f64.
const U: f64 = f64::EPSILON / 2.0;

/// A polynomial value and its magnitude run (ascending coefficients).
#[derive(Clone, Copy)]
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

/// `det Q(λ)` for the balanced state of the system `p` (any units; the stability analysis
/// passes the non-dimensional system) with the ball sums of `shape`: 13 ascending coefficients
/// and their error bounds.
pub(crate) fn balanced_det_q(p: &Params, shape: &BalancedShape) -> ([f64; 13], [f64; 13]) {
    let nf = shape.n as f64;
    let (mm, m, r, l, ei) = (
        p.mass_rotor(),
        p.mass_ball(),
        p.radius(),
        p.length(),
        p.ei(),
    );
    let (j, jz, dr, ct, cr, w) = (p.j(), p.jz(), p.drag(), p.c_t(), p.c_r(), p.omega());
    let mt = mm + nf * m;
    let (k, kc, kr) = (12.0 * ei / (l * l * l), 6.0 * ei / (l * l), 4.0 * ei / l);
    let (mu, mr2) = (m * r, m * r * r);
    let w2 = w * w;
    let (s, c, x) = (shape.s2, shape.c2, shape.cs);
    let g = (jz - 2.0 * j) * w;
    let ka = kr + (jz - j) * w2;
    let ka_abs = kr + (jz - j).abs() * w2;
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

/// Characteristic polynomial det(λI − A) (ascending, monic, length N + 1) of a square matrix,
/// with error bounds, by Hessenberg reduction and the La Budde recurrence.
pub(crate) fn generic(a: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let nn = a.nrows();
    let h = a.clone().hessenberg().h();
    // p[k] = char poly of the leading k × k block (ascending coefficients), pa = magnitudes
    let mut p: Vec<Vec<f64>> = vec![vec![1.0]];
    let mut pa: Vec<Vec<f64>> = vec![vec![1.0]];
    for k in 1..=nn {
        let kk = k - 1; // 0-based index of the new row/col
        let mut v = vec![0.0; k + 1];
        let mut m = vec![0.0; k + 1];
        // (λ − h_kk) p_{k−1}
        for (i, (&c, &ca)) in p[k - 1].iter().zip(&pa[k - 1]).enumerate() {
            v[i + 1] += c;
            m[i + 1] += ca;
            v[i] -= h[(kk, kk)] * c;
            m[i] += h[(kk, kk)].abs() * ca;
        }
        // − Σ_{i<k} h_{i,k} Π_{j=i+1..k} h_{j,j−1} p_{i−1}
        let mut prod = 1.0;
        for i in (0..kk).rev() {
            prod *= h[(i + 1, i)];
            let coef = h[(i, kk)] * prod;
            if coef == 0.0 {
                continue;
            }
            for (t, (&c, &ca)) in p[i].iter().zip(&pa[i]).enumerate() {
                v[t] -= coef * c;
                m[t] += coef.abs() * ca;
            }
        }
        p.push(v);
        pa.push(m);
    }
    let v = p.pop().unwrap_or_default();
    let m = pa.pop().unwrap_or_default();
    let gamma = 64.0 * U * nn as f64;
    // the Hessenberg reduction itself is backward stable with error ~ N u ‖A‖: add it through
    // the magnitude run of the reduced matrix (already included in m to first order)
    let e = m.iter().map(|x| gamma * x).collect();
    (v, e)
}

//! From the spinning frame to the stationary frame: the circular (complex) coordinates of an
//! axisymmetric rotor.
//!
//! # The transformation
//!
//! The model layer gives the rotor's linear equations in the frame spinning at ω (about +z,
//! from x towards y): `M q̈ + C q̇ + K q = 0` (real, `nr × nr`, from
//! [`crate::linearize::linearize_model`], Coriolis/centripetal terms of the frame pairs and the
//! absolute-velocity damping included). The rotor coordinates come in planar pairs `(u, v)`
//! (translation pairs, and tilt pairs `(a, b)`, whose rotation vector transforms like a
//! translation). With stationary components `U` and the rotation `R(θ)`,
//!
//! ```text
//! u = R(−ωt) U,   i.e. with z = u + i v, Z = U + i V:   z = Z e^{−iωt}.
//! ```
//!
//! Combining the rows of each pair as `row_u + i row_v` and writing `u = (z + w)/2`,
//! `v = (z − w)/(2i)` (`w = u − i v`), a real 2 × 2 block `[[a_uu, a_uv], [a_vu, a_vv]]`
//! between pair k (rows) and pair j (columns) becomes
//!
//! ```text
//! z-coefficient  ((a_uu + a_vv) + i (a_vu − a_uv)) / 2,
//! w-coefficient  ((a_uu − a_vv) + i (a_vu + a_uv)) / 2.
//! ```
//!
//! The rotor is *axisymmetric* (isotropic) when every w-coefficient vanishes: then the z
//! equations `M_z z̈ + C_z ż + K_z z = 0` (complex `p × p`, p = nr/2) are decoupled from their
//! conjugates, and substituting `z = Z e^{−iωt}` (`ż = (Ż − iωZ) e^{−iωt}`,
//! `z̈ = (Z̈ − 2iωŻ − ω²Z) e^{−iωt}`) gives the stationary-frame equations
//!
//! ```text
//! M_z Z̈ + (C_z − 2iω M_z) Ż + (K_z − iω C_z − ω² M_z) Z = 0.
//! ```
//!
//! Their 2p eigenvalues `s` are the stationary-frame eigenvalues of the rotor: every
//! rotating-frame eigenvalue of the real system is `s − iω` or its conjugate (λ_stat =
//! λ_rot + iω for the z component, λ_rot − iω for the w = z̄ component; the cross-method test
//! checks exactly this). A real motion `Z ∝ e^{st}` with `Im s > 0` turns counter-clockwise
//! (with the spin): forward whirl at frequency `Im s`; `Im s < 0` is backward whirl at
//! frequency `|Im s|`.

use nalgebra::{Complex, DMatrix};

use crate::error::{AbbError, Result};
use crate::model::LinearRotor;

/// Relative size of the w-coefficients (Frobenius norm against the matrix's) above which a
/// rotor counts as not axisymmetric.
pub const ISOTROPY_TOL: f64 = 1e-12;

/// The planar pairs of a rotor: its frame pairs and every node's translation and tilt pair,
/// each once. Every rotor coordinate must be in exactly one pair.
///
/// # Errors
/// [`AbbError::InvalidOption`] (`rotor`) if a coordinate is in no pair or in two.
pub fn planar_pairs(rotor: &LinearRotor) -> Result<Vec<[usize; 2]>> {
    let mut pairs: Vec<[usize; 2]> = Vec::new();
    let mut add = |p: [usize; 2]| {
        if !pairs.contains(&p) {
            pairs.push(p);
        }
    };
    for p in &rotor.frame_pairs {
        add(*p);
    }
    for n in &rotor.nodes {
        add(n.translation);
        if let Some(t) = n.tilt {
            add(t);
        }
    }
    let nr = rotor.ndof();
    let mut seen = vec![0usize; nr];
    for p in &pairs {
        seen[p[0]] += 1;
        seen[p[1]] += 1;
    }
    if let Some(i) = seen.iter().position(|&c| c != 1) {
        return Err(AbbError::option(
            "rotor",
            &rotor.name,
            format!(
                "the Campbell analysis needs every rotor coordinate in exactly one translation or \
                 tilt pair; coordinate {i} ({}) is in {}",
                rotor.coords[i], seen[i]
            ),
        ));
    }
    Ok(pairs)
}

/// The z- and w-coefficient matrices (`p × p`) of a real `nr × nr` matrix on the `pairs`.
pub fn circular(
    x: &DMatrix<f64>,
    pairs: &[[usize; 2]],
) -> (DMatrix<Complex<f64>>, DMatrix<Complex<f64>>) {
    let p = pairs.len();
    let mut z = DMatrix::zeros(p, p);
    let mut w = DMatrix::zeros(p, p);
    for (k, &[ru, rv]) in pairs.iter().enumerate() {
        for (j, &[cu, cv]) in pairs.iter().enumerate() {
            let (uu, uv, vu, vv) = (x[(ru, cu)], x[(ru, cv)], x[(rv, cu)], x[(rv, cv)]);
            z[(k, j)] = Complex::new(uu + vv, vu - uv) * 0.5;
            w[(k, j)] = Complex::new(uu - vv, vu + uv) * 0.5;
        }
    }
    (z, w)
}

/// Stationary-frame complex matrices `(M_s, C_s, K_s)` of the rotor's spinning-frame
/// `(m, c, k)` at spin `omega` (see the module docs).
///
/// # Errors
/// [`AbbError::InvalidOption`] (`rotor`) if a w-coefficient is larger than [`ISOTROPY_TOL`]
/// relative: the rotor is not axisymmetric and has no time-invariant stationary-frame form.
pub fn stationary(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    pairs: &[[usize; 2]],
    omega: f64,
) -> Result<[DMatrix<Complex<f64>>; 3]> {
    let mut out = Vec::with_capacity(3);
    for (name, x) in [("mass", m), ("damping", c), ("stiffness", k)] {
        let (z, w) = circular(x, pairs);
        let scale = x.norm();
        if w.norm() > ISOTROPY_TOL * scale.max(f64::MIN_POSITIVE) {
            return Err(AbbError::option(
                "rotor",
                format!("{name} anisotropy {:.3e}", w.norm() / scale),
                "the stationary-frame Campbell analysis needs an axisymmetric rotor (2x2 pair \
                 blocks of the form [[a, -b], [b, a]])",
            ));
        }
        out.push(z);
    }
    let iw = Complex::new(0.0, omega);
    let (mz, cz, kz) = (&out[0], &out[1], &out[2]);
    let cs = cz - mz * (iw * 2.0);
    let ks = kz - cz * iw - mz * Complex::new(omega * omega, 0.0);
    Ok([mz.clone(), cs, ks])
}

/// First-order (state) matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` of a complex second-order system,
/// state `(Z, Ż)`.
///
/// # Errors
/// [`AbbError::InvalidOption`] if `m` is singular.
pub fn state_matrix(
    m: &DMatrix<Complex<f64>>,
    c: &DMatrix<Complex<f64>>,
    k: &DMatrix<Complex<f64>>,
) -> Result<DMatrix<Complex<f64>>> {
    let p = m.nrows();
    let lu = m.clone().lu();
    let singular = || AbbError::option("rotor.mass", "(matrix)", "is singular");
    let mk = lu.solve(k).ok_or_else(singular)?;
    let mc = lu.solve(c).ok_or_else(singular)?;
    let mut a = DMatrix::zeros(2 * p, 2 * p);
    for i in 0..p {
        a[(i, p + i)] = Complex::new(1.0, 0.0);
        for j in 0..p {
            a[(p + i, j)] = -mk[(i, j)];
            a[(p + i, p + j)] = -mc[(i, j)];
        }
    }
    Ok(a)
}

/// `|re| + |im|`: LAPACK's `cabs1`, the modulus used for pivoting (no `hypot`).
fn cabs1(z: Complex<f64>) -> f64 {
    z.re.abs() + z.im.abs()
}

/// A unit-norm null vector of the quadratic pencil `P(s) = s² M + s C + K` (complex `p × p`)
/// at one of its eigenvalues `s`: the displacement part `Z` of the first-order eigenvector of
/// [`state_matrix`] for `s`, up to a complex factor. Two steps of inverse iteration on `P(s)`
/// (LU with partial pivoting by `|re| + |im|`; a pivot below `ε (|s|²‖M‖ + |s|‖C‖ + ‖K‖)_∞` is
/// replaced by that size, as in Wilkinson's inverse iteration, since `P(s)` is singular to
/// working precision): O(p³/3) complex operations, against O(p³) per vector for the Schur vectors of the 2p × 2p
/// first-order matrix. The start vector is `U x = (1, …, 1)` (Wilkinson's choice). `work` is
/// scratch (resized to p², its contents overwritten).
pub fn null_vector(
    m: &DMatrix<Complex<f64>>,
    c: &DMatrix<Complex<f64>>,
    k: &DMatrix<Complex<f64>>,
    s: Complex<f64>,
    work: &mut Vec<Complex<f64>>,
) -> Vec<Complex<f64>> {
    let p = m.nrows();
    let s2 = s * s;
    // row-major P(s)
    work.clear();
    work.resize(p * p, Complex::new(0.0, 0.0));
    let a = work;
    for j in 0..p {
        for i in 0..p {
            a[i * p + j] = m[(i, j)] * s2 + c[(i, j)] * s + k[(i, j)];
        }
    }
    // the size of the pencil's terms at s (not of P(s) itself, which is singular: exactly 0
    // for p = 1)
    let (a2, a1) = (cabs1(s2), cabs1(s));
    let norm = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| a2 * cabs1(m[(i, j)]) + a1 * cabs1(c[(i, j)]) + cabs1(k[(i, j)]))
                .sum::<f64>()
        })
        .fold(0.0f64, f64::max);
    let tiny = (f64::EPSILON * norm).max(f64::MIN_POSITIVE);
    let mut piv: Vec<usize> = (0..p).collect();
    for col in 0..p {
        let (mut best, mut at) = (-1.0, col);
        for r in col..p {
            let v = cabs1(a[r * p + col]);
            if v > best {
                best = v;
                at = r;
            }
        }
        if at != col {
            for j in 0..p {
                a.swap(col * p + j, at * p + j);
            }
            piv.swap(col, at);
        }
        if cabs1(a[col * p + col]) < tiny {
            a[col * p + col] = Complex::new(tiny, 0.0);
        }
        let inv = Complex::new(1.0, 0.0) / a[col * p + col];
        let (top, rest) = a.split_at_mut((col + 1) * p);
        let urow = &top[col * p + col + 1..col * p + p];
        for r in 0..p - col - 1 {
            let row = &mut rest[r * p..(r + 1) * p];
            let f = row[col] * inv;
            row[col] = f;
            if f != Complex::new(0.0, 0.0) {
                for (x, u) in row[col + 1..].iter_mut().zip(urow) {
                    *x -= f * u;
                }
            }
        }
    }
    let a = &*a;
    let back = |x: &mut [Complex<f64>]| {
        for i in (0..p).rev() {
            let mut v = x[i];
            for j in i + 1..p {
                v -= a[i * p + j] * x[j];
            }
            x[i] = v / a[i * p + i];
        }
    };
    let unit = |x: &mut [Complex<f64>]| {
        let n = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if n > 0.0 && n.is_finite() {
            x.iter_mut().for_each(|z| *z /= n);
        }
    };
    let mut x = vec![Complex::new(1.0, 0.0); p];
    back(&mut x);
    unit(&mut x);
    // second step: P x' = x (permute, forward with L, back with U)
    let mut y: Vec<Complex<f64>> = piv.iter().map(|&r| x[r]).collect();
    for i in 0..p {
        let mut v = y[i];
        for j in 0..i {
            v -= a[i * p + j] * y[j];
        }
        y[i] = v;
    }
    back(&mut y);
    unit(&mut y);
    y
}

//! The general path of the stability engine, for models above the small fixed-size paths
//! (finite-element rotors, 20–400 coordinates): the state matrix as a polynomial in ω assembled
//! per speed, the size from which faer computes its eigenvalues, and the memory budget refused
//! up front.

use nalgebra::DMatrix;

use crate::error::{AbbError, Result};
use crate::model::Model;

/// Smallest state matrix whose eigenvalues are computed by faer ([`crate::linalg::eigen`]'s
/// `eigen_faer`: exact balancing, then faer's blocked Hessenberg reduction and multishift QR);
/// below it the EISPACK QR of the small paths runs on the heap. Measured (release, one core,
/// `cargo bench -p abbsim-core --bench fe_stability -- --crossover`, the FE rotors' state
/// matrices): EISPACK 22 µs vs faer 59 µs at 20, 0.35 vs 0.50 ms at 60, 0.88 vs 1.2 ms at 84,
/// 21 vs 15 ms at 204, 119 vs 55 ms at 404.
pub const FAER_MIN_DIM: usize = 128;

/// Memory budget of one stability problem, bytes: a model whose general path would need more
/// ([`general_path_bytes`]) is refused up front with [`AbbError::InvalidOption`] naming its size.
pub const MAX_PROBLEM_BYTES: usize = 1 << 30;

/// The memory (bytes) the general path of a model with `ndof` coordinates needs: the five
/// ω-coefficient matrices (ndof² each), the state matrix, faer's copy of it and its Hessenberg
/// work ((2·ndof)² each), and the scaled copy of the model's matrices (about 8 ndof²).
pub fn general_path_bytes(ndof: usize) -> usize {
    let d = ndof.saturating_mul(ndof);
    d.saturating_mul(5 + 3 * 4 + 8).saturating_mul(8)
}

/// Refuse, up front, a stability problem of `ndof` coordinates (rotor coordinates and ball
/// angles) whose general path would need more than [`MAX_PROBLEM_BYTES`]
/// ([`general_path_bytes`]).
///
/// # Errors
/// [`AbbError::InvalidOption`] named `model size`, with the number of coordinates, the state
/// matrix's size and the memory it would need.
pub fn check_problem_size(ndof: usize) -> Result<()> {
    let need = general_path_bytes(ndof);
    if need <= MAX_PROBLEM_BYTES {
        return Ok(());
    }
    let gib = |b: usize| b as f64 / (1u64 << 30) as f64;
    Err(AbbError::option(
        "model size",
        format!("{ndof} coordinates"),
        format!(
            "the stability analysis would need about {:.1} GiB (state matrix {} x {}), more \
             than its budget of {:.1} GiB",
            gib(need),
            2 * ndof,
            2 * ndof,
            gib(MAX_PROBLEM_BYTES)
        ),
    ))
}

/// The state matrix of the general path as a polynomial in the scaled spin speed w: at the
/// balanced state (q̇ = 0) the tangents are exactly `K(w) = K0 + w K1 + w² K2` and
/// `C(w) = C0 + w C1` (ω enters the equations through ω and ω² only), so
/// `A(w) = [[0, I], [−M⁻¹K(w), −M⁻¹C(w)]]` is assembled in O(nt²) per speed from the five
/// matrices `−M⁻¹K0, −M⁻¹K1, −M⁻¹K2, −M⁻¹C0, −M⁻¹C1`, solved once through a Cholesky
/// factorization of M (an LU where M is not symmetric), never an explicit inverse. They are
/// found from the tangents at w = 0, 1, −1 and checked at w = 2 (1e-12 of the matrices' size);
/// a model that failed the check would be evaluated directly at each speed, as is every model
/// above |w| = [`POLY_MAX_SPEED`] (the tangents at the speed, solved with the same mass matrix).
#[derive(Debug, Clone)]
pub(super) struct General {
    /// Coordinates of the (reduced) pencil.
    pub(super) nt: usize,
    /// `−M⁻¹K0, −M⁻¹K1, −M⁻¹K2, −M⁻¹C0, −M⁻¹C1`, row-major nt × nt each.
    pub(super) coef: [Vec<f64>; 5],
    /// The (reduced) mass matrix, for the speeds above [`POLY_MAX_SPEED`].
    pub(super) mass: faer::Mat<f64>,
    /// Whether it is symmetric (Cholesky) or not (LU).
    pub(super) symmetric: bool,
}

/// Largest |w| = |ω|/ω0 at which [`General`] assembles the state matrix from its ω-polynomial.
/// The coefficients K1, K2 are differences of tangents, each entry rounded to ε of its K0 part,
/// so the polynomial's entries carry an error of about ε(1 + w²)|K0|: ≤ 65ε here. Above it the
/// tangents are evaluated at the speed and solved with the mass matrix (O(nt³), still small
/// next to the eigen-solve).
const POLY_MAX_SPEED: f64 = 8.0;

/// `−M⁻¹ rhs` through the Cholesky factorization of M (LU where M is not symmetric or the
/// Cholesky fails).
fn solve_mass(
    mr: &faer::Mat<f64>,
    symmetric: bool,
    rhs: &faer::Mat<f64>,
) -> Result<faer::Mat<f64>> {
    use faer::linalg::solvers::Solve;
    let sol = match symmetric.then(|| mr.llt(faer::Side::Lower)) {
        Some(Ok(llt)) => llt.solve(rhs),
        _ => mr.partial_piv_lu().solve(rhs),
    };
    if (0..sol.ncols()).any(|j| (0..sol.nrows()).any(|i| !sol[(i, j)].is_finite())) {
        return Err(AbbError::option(
            "q_eq",
            "(balanced state)",
            "mass matrix is singular to working precision",
        ));
    }
    Ok(-sol)
}

/// `a` as a faer matrix, projected by `t` (`tᵀ a t`) if given.
fn project(a: &[f64], d: usize, t: Option<&DMatrix<f64>>) -> faer::Mat<f64> {
    let m = faer::Mat::<f64>::from_fn(d, d, |i, j| a[i * d + j]);
    match t {
        None => m,
        Some(t) => {
            let tf = faer::Mat::<f64>::from_fn(t.nrows(), t.ncols(), |i, j| t[(i, j)]);
            tf.transpose() * &m * &tf
        }
    }
}

impl General {
    /// The ω-independent preparation, or `None` where the tangents are not polynomial in ω as
    /// stated (then the state matrix is built at each speed).
    pub(super) fn new(
        model: &Model,
        q: &[f64],
        t: Option<&DMatrix<f64>>,
    ) -> Result<Option<General>> {
        let d = model.ndof();
        let zero = vec![0.0; d];
        let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
        model.mass_force_at(0.0, q, &zero, &mut m, &mut f);
        let tangents = |w: f64| {
            let (mut k, mut c) = (vec![0.0; d * d], vec![0.0; d * d]);
            model.tangents_at(w, q, &zero, &zero, &mut k, &mut c);
            (k, c)
        };
        let ((k0, c0), (kp, cp), (km, cm), (k2w, c2w)) =
            (tangents(0.0), tangents(1.0), tangents(-1.0), tangents(2.0));
        let n = d * d;
        let k1: Vec<f64> = (0..n).map(|i| 0.5 * (kp[i] - km[i])).collect();
        let k2: Vec<f64> = (0..n).map(|i| 0.5 * (kp[i] + km[i]) - k0[i]).collect();
        let c1: Vec<f64> = (0..n).map(|i| 0.5 * (cp[i] - cm[i])).collect();
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let tol_k = 1e-12 * max_abs(&k2w).max(max_abs(&k0)).max(f64::MIN_POSITIVE);
        let tol_c = 1e-12 * max_abs(&c2w).max(max_abs(&c0)).max(f64::MIN_POSITIVE);
        let poly = (0..n).all(|i| {
            (k0[i] + 2.0 * k1[i] + 4.0 * k2[i] - k2w[i]).abs() <= tol_k
                && (c0[i] + 2.0 * c1[i] - c2w[i]).abs() <= tol_c
                && (0.5 * (cp[i] + cm[i]) - c0[i]).abs() <= tol_c
        });
        if !poly {
            return Ok(None);
        }
        let mr = project(&m, d, t);
        let nt = mr.nrows();
        // the right-hand sides [K0 K1 K2 C0 C1], nt × 5nt
        let parts = [&k0, &k1, &k2, &c0, &c1].map(|v| project(v, d, t));
        let mut rhs = faer::Mat::<f64>::zeros(nt, 5 * nt);
        for (b, part) in parts.iter().enumerate() {
            rhs.as_mut()
                .submatrix_mut(0, b * nt, nt, nt)
                .copy_from(part.as_ref());
        }
        let symmetric = {
            let scale = (0..nt).fold(0.0f64, |a, i| a.max(mr[(i, i)].abs()));
            (0..nt).all(|i| (0..i).all(|j| (mr[(i, j)] - mr[(j, i)]).abs() <= 1e-14 * scale))
        };
        let sol = solve_mass(&mr, symmetric, &rhs)?;
        let coef = std::array::from_fn(|b| {
            let mut v = vec![0.0; nt * nt];
            for i in 0..nt {
                for j in 0..nt {
                    v[i * nt + j] = sol[(i, b * nt + j)];
                }
            }
            v
        });
        Ok(Some(General {
            nt,
            coef,
            mass: mr,
            symmetric,
        }))
    }

    /// The state matrix at the scaled speed `w` into the row-major buffer `a` (length ≥
    /// (2·nt)²): from the ω-polynomial up to [`POLY_MAX_SPEED`], else from the tangents at `w`
    /// (`model`, `q`, `t` those of the preparation); returns its dimension.
    pub(super) fn fill(
        &self,
        model: &Model,
        q: &[f64],
        t: Option<&DMatrix<f64>>,
        w: f64,
        a: &mut [f64],
    ) -> Result<usize> {
        if w.abs() <= POLY_MAX_SPEED {
            return Ok(self.fill_poly(w, a));
        }
        let d = model.ndof();
        let nt = self.nt;
        let zero = vec![0.0; d];
        let (mut k, mut c) = (vec![0.0; d * d], vec![0.0; d * d]);
        model.tangents_at(w, q, &zero, &zero, &mut k, &mut c);
        let mut rhs = faer::Mat::<f64>::zeros(nt, 2 * nt);
        rhs.as_mut()
            .submatrix_mut(0, 0, nt, nt)
            .copy_from(project(&k, d, t).as_ref());
        rhs.as_mut()
            .submatrix_mut(0, nt, nt, nt)
            .copy_from(project(&c, d, t).as_ref());
        let sol = solve_mass(&self.mass, self.symmetric, &rhs)?;
        let n2 = 2 * nt;
        let a = &mut a[..n2 * n2];
        a.fill(0.0);
        for i in 0..nt {
            a[i * n2 + nt + i] = 1.0;
            for j in 0..n2 {
                a[(nt + i) * n2 + j] = sol[(i, j)];
            }
        }
        Ok(n2)
    }

    /// [`General::fill`] from the ω-polynomial.
    pub(super) fn fill_poly(&self, w: f64, a: &mut [f64]) -> usize {
        let nt = self.nt;
        let n2 = 2 * nt;
        let a = &mut a[..n2 * n2];
        a[..nt * n2].fill(0.0);
        for i in 0..nt {
            a[i * n2 + nt + i] = 1.0;
        }
        let [k0, k1, k2, c0, c1] = &self.coef;
        let w2 = w * w;
        for i in 0..nt {
            let row = &mut a[(nt + i) * n2..(nt + i + 1) * n2];
            let r = i * nt..(i + 1) * nt;
            let (rk, rc) = row.split_at_mut(nt);
            for (((x, a0), a1), a2) in rk
                .iter_mut()
                .zip(&k0[r.clone()])
                .zip(&k1[r.clone()])
                .zip(&k2[r.clone()])
            {
                *x = a0 + w * a1 + w2 * a2;
            }
            for ((x, a0), a1) in rc.iter_mut().zip(&c0[r.clone()]).zip(&c1[r]) {
                *x = a0 + w * a1;
            }
        }
        n2
    }
}

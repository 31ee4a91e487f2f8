//! Eigenpairs (eigenvalues with right eigenvectors) of small dense matrices, backed by faer 0.24
//! (`Mat::eigen`, sequential: the workspace enables faer without its `rayon` feature, so it
//! never starts threads inside a rayon sweep).
//!
//! This is the eigenvector path of the modal analysis with the balancer ([`eigenpairs_real`]);
//! the rotor alone takes [`eigenvalues_complex`] (its shapes come from the pencil's null
//! vectors). The stability maps keep their own eigenvalue-only QR ([`crate::linalg::eigen::eigenvalues_of`]), which is faster on the 12 × 12
//! state matrices (see `benches/modal.rs` for both on the same matrices).

use faer::Mat;
use nalgebra::{Complex, DMatrix};

use crate::error::{AbbError, Result};

/// Eigenvalues and unit-norm right eigenvectors (columns) of a square matrix.
#[derive(Debug, Clone)]
pub struct Eigenpairs {
    /// Eigenvalues, in faer's order.
    pub values: Vec<Complex<f64>>,
    /// Eigenvectors: `vectors[j]` belongs to `values[j]`, 2-norm 1.
    pub vectors: Vec<Vec<Complex<f64>>>,
}

fn check_square<T: nalgebra::Scalar>(a: &DMatrix<T>, finite: impl Fn(&T) -> bool) -> Result<()> {
    if a.nrows() != a.ncols() || a.nrows() == 0 {
        return Err(AbbError::option(
            "matrix",
            format!("shape {}x{}", a.nrows(), a.ncols()),
            "must be square and non-empty",
        ));
    }
    if a.iter().any(|v| !finite(v)) {
        return Err(AbbError::option(
            "matrix",
            "(non-finite entry)",
            "must have finite entries",
        ));
    }
    Ok(())
}

/// The diagonal scaling `d` (powers of 2) that balances a matrix whose entries have the moduli
/// `abs` (row-major n × n): `D⁻¹ A D` has rows and columns of comparable norms (Parlett and
/// Reinsch, as LAPACK's xGEBAL without permutations). Exact in floating point (powers of 2), it
/// leaves the eigenvalues unchanged and makes them as accurate as the matrix's norm allows: a
/// state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` of a finite-element rotor has entries from 1 to
/// 1e12, and without it the small damping of its lower modes (log decrements ~1e-6) is lost.
fn balancing(abs: &[f64], n: usize) -> Vec<f64> {
    const RADIX: f64 = 2.0;
    let mut a = abs.to_vec();
    let mut d = vec![1.0; n];
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j * n + i];
                    r += a[i * n + j];
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            let mut guard = 0;
            while c < g && guard < 2000 {
                f *= RADIX;
                c *= RADIX * RADIX;
                guard += 1;
            }
            g = r * RADIX;
            while c > g && guard < 4000 {
                f /= RADIX;
                c /= RADIX * RADIX;
                guard += 1;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    a[i * n + j] /= f;
                    a[j * n + i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    d
}

/// `D⁻¹ A D` for the diagonal `d`.
fn scaled<T>(a: &DMatrix<T>, d: &[f64], mul: impl Fn(&T, f64) -> T) -> DMatrix<T>
where
    T: nalgebra::Scalar,
{
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| mul(&a[(i, j)], d[j] / d[i]))
}

fn collect(e: &faer::linalg::solvers::Eigen<f64>, n: usize, d: &[f64]) -> Eigenpairs {
    let s = e.S().column_vector();
    let u = e.U();
    let values = (0..n).map(|j| s[j]).collect();
    let vectors = (0..n)
        .map(|j| {
            // the eigenvector of A is D times that of D⁻¹ A D
            let v: Vec<Complex<f64>> = (0..n).map(|i| u[(i, j)] * d[i]).collect();
            let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                v.into_iter().map(|z| z / norm).collect()
            } else {
                v
            }
        })
        .collect();
    Eigenpairs { values, vectors }
}

/// Eigenpairs of a real square matrix (complex conjugate eigenvalues come with conjugate
/// eigenvectors).
///
/// # Errors
/// [`AbbError::InvalidOption`] for a non-square, empty or non-finite matrix;
/// [`AbbError::Eigen`] if faer's QR iteration does not converge.
pub fn eigenpairs_real(a: &DMatrix<f64>) -> Result<Eigenpairs> {
    check_square(a, |v| v.is_finite())?;
    let n = a.nrows();
    let d = balancing(
        &a.transpose().iter().map(|v| v.abs()).collect::<Vec<_>>(),
        n,
    );
    let b = scaled(a, &d, |v, f| v * f);
    let m = Mat::<f64>::from_fn(n, n, |i, j| b[(i, j)]);
    let e = m.eigen().map_err(|_| AbbError::Eigen {
        dim: n,
        max_iterations: 0,
    })?;
    Ok(collect(&e, n, &d))
}

/// Eigenpairs of a complex square matrix.
///
/// # Errors
/// As [`eigenpairs_real`].
pub fn eigenpairs_complex(a: &DMatrix<Complex<f64>>) -> Result<Eigenpairs> {
    check_square(a, |v| v.re.is_finite() && v.im.is_finite())?;
    let n = a.nrows();
    let d = balancing(
        &a.transpose().iter().map(|v| v.norm()).collect::<Vec<_>>(),
        n,
    );
    let b = scaled(a, &d, |v, f| v * f);
    let m = Mat::<Complex<f64>>::from_fn(n, n, |i, j| b[(i, j)]);
    let e = m.eigen().map_err(|_| AbbError::Eigen {
        dim: n,
        max_iterations: 0,
    })?;
    Ok(collect(&e, n, &d))
}

/// Eigenvalues only of a complex square matrix, balanced as [`eigenpairs_complex`] (the same
/// exact diagonal scaling), by faer's Hessenberg reduction and QR without accumulating the
/// Schur vectors: about a third of the flops of [`eigenpairs_complex`] (no eigenvectors).
///
/// # Errors
/// As [`eigenpairs_real`].
pub fn eigenvalues_complex(a: &DMatrix<Complex<f64>>) -> Result<Vec<Complex<f64>>> {
    check_square(a, |v| v.re.is_finite() && v.im.is_finite())?;
    let n = a.nrows();
    let d = balancing(
        &a.transpose().iter().map(|v| v.norm()).collect::<Vec<_>>(),
        n,
    );
    let m = Mat::<Complex<f64>>::from_fn(n, n, |i, j| a[(i, j)] * (d[j] / d[i]));
    m.eigenvalues().map_err(|_| AbbError::Eigen {
        dim: n,
        max_iterations: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic: A v = λ v to rounding for a rotation-plus-scaling matrix (eigenvalues 1 ± 2i).
    #[test]
    fn analytic_eigenpairs_satisfy_definition() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, -2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, -3.0]);
        let e = eigenpairs_real(&a).unwrap();
        let ac = a.map(|v| Complex::new(v, 0.0));
        for (l, v) in e.values.iter().zip(&e.vectors) {
            let v = nalgebra::DVector::from_vec(v.clone());
            let r = &ac * &v - v.map(|z| z * l);
            assert!(r.norm() < 1e-14, "residual {}", r.norm());
        }
        let mut im: Vec<f64> = e.values.iter().map(|z| z.im).collect();
        im.sort_by(f64::total_cmp);
        assert!((im[0] + 2.0).abs() < 1e-14 && im[1].abs() < 1e-14 && (im[2] - 2.0).abs() < 1e-14);
    }
}

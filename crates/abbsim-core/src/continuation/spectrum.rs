//! The spectrum of F_y along a branch: the eigenvalues every test function and special point
//! reads, with the declared structural zeros deflated.

use nalgebra::{Complex, DVector};

use super::error::ContinuationError;
use super::extended::Extended;
use super::system::System;
use crate::stability::eigenvalues_of;

/// Eigenvalues of F_y at z (sorted by decreasing real part) and the deflated list (the `k` of
/// smallest modulus removed).
pub(crate) fn spectrum<S: System + ?Sized>(
    ext: &Extended<S>,
    z: &DVector<f64>,
) -> Result<(Vec<Complex<f64>>, Vec<Complex<f64>>), ContinuationError> {
    let j = ext.fy(&ext.y(z), ext.lambda(z))?;
    // the crate's eigenvalue-only QR is the fast path; on large spectra it can fail to converge
    // (100 balls, n = 208): then faer's eigen solver, whose failure is reported
    let mut eig = match eigenvalues_of(&j) {
        Ok(e) => e,
        Err(_) => {
            crate::linalg::eigenpairs::eigenpairs_real(&j)
                .map_err(ContinuationError::Eigen)?
                .values
        }
    };
    eig.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
    let mut by_modulus: Vec<usize> = (0..eig.len()).collect();
    by_modulus.sort_by(|&a, &b| eig[a].norm().total_cmp(&eig[b].norm()));
    let removed = &by_modulus[..ext.k.min(eig.len())];
    let deflated = eig
        .iter()
        .enumerate()
        .filter(|(i, _)| !removed.contains(i))
        .map(|(_, e)| *e)
        .collect();
    Ok((eig, deflated))
}

/// (real, complex) eigenvalues with Re > 0.
pub(crate) fn unstable_counts(deflated: &[Complex<f64>]) -> (usize, usize) {
    let real = deflated
        .iter()
        .filter(|e| e.re > 0.0 && e.im == 0.0)
        .count();
    let complex = deflated
        .iter()
        .filter(|e| e.re > 0.0 && e.im != 0.0)
        .count();
    (real, complex)
}

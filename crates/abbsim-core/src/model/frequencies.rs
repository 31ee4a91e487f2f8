//! Natural frequencies of a rotor from its matrices: the undamped rotor without balls, not
//! spinning (ω = 0: the stationary and spinning frames coincide), `K φ = ω² M φ` with the rotor's
//! own mass matrix `M` (without the balls' mass) and stiffness `K0`.
//!
//! Solved as the symmetric eigenproblem of `L⁻¹ K_s L⁻ᵀ` (`M = L Lᵀ` by Cholesky, `K_s` the
//! symmetric part of K0), so every value is real. For an axisymmetric rotor each frequency is a
//! pair (the two directions of a whirl pair). With anisotropic supports the stiffness at rest is
//! the stationary one, `K0 + K_a` (the frames coincide at θ = 0), and the pairs split.

use nalgebra::DMatrix;

use super::Model;
use crate::error::{AbbError, Result};

impl Model {
    /// All `nr` undamped natural frequencies of the rotor without balls at rest, rad/s,
    /// ascending, with multiplicity (module docs). A mode without stiffness (a rigid-body
    /// motion) has frequency 0.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `rotor.mass` if the rotor's mass matrix is not
    /// symmetric positive definite; [`AbbError::Eigen`] if the eigen-solve does not converge.
    pub fn natural_frequencies(&self) -> Result<Vec<f64>> {
        let r = self.rotor();
        let nr = r.ndof();
        let m = DMatrix::from_row_slice(nr, nr, &r.mass);
        let mut k = DMatrix::from_row_slice(nr, nr, &r.stiffness);
        if !r.stiffness_aniso.is_empty() {
            k += DMatrix::from_row_slice(nr, nr, &r.stiffness_aniso);
        }
        let ks = (&k + k.transpose()) * 0.5;
        let ms = (&m + m.transpose()) * 0.5;
        let chol = ms.cholesky().ok_or_else(|| {
            AbbError::option(
                "rotor.mass",
                "(matrix)",
                "must be symmetric positive definite for natural frequencies",
            )
        })?;
        let l = chol.l();
        let linv = l
            .clone()
            .try_inverse()
            .ok_or_else(|| AbbError::option("rotor.mass", "(matrix)", "is singular"))?;
        let a = &linv * ks * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let eig = nalgebra::SymmetricEigen::try_new(a, f64::EPSILON, 100 * nr.max(1)).ok_or(
            AbbError::Eigen {
                dim: nr,
                max_iterations: 100 * nr.max(1),
            },
        )?;
        let mut w: Vec<f64> = eig.eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect();
        w.sort_by(f64::total_cmp);
        Ok(w)
    }

    /// The undamped natural frequencies of [`Model::natural_frequencies`] with each whirl pair
    /// once: every other value of the ascending list, for a rotor whose coordinates come in
    /// planar pairs (an axisymmetric rotor has each frequency twice); the whole list otherwise,
    /// and for anisotropic supports (whose pairs split).
    ///
    /// # Errors
    /// As [`Model::natural_frequencies`].
    pub fn natural_frequencies_per_pair(&self) -> Result<Vec<f64>> {
        let w = self.natural_frequencies()?;
        let paired = self.rotor().ndof().is_multiple_of(2)
            && !self.rotor().nodes.is_empty()
            && !self.rotor().is_anisotropic();
        Ok(if paired {
            w.iter().step_by(2).copied().collect()
        } else {
            w
        })
    }
}

//! Linearization of `M(q) q̈ + N(q, q̇) = 0` about an equilibrium (q*, q̇* = 0, q̈* = 0).
//!
//! For a perturbation `δq`, `M(q*) δq̈ + C δq̇ + K δq = 0` with `K = ∂N/∂q (q*, 0)` and
//! `C = ∂N/∂q̇ (q*, 0)`; the term `(∂M/∂q · q̈*)` vanishes because q̈* = 0. Both come from the
//! analytic tangents [`Model::tangents`] with q̈ = 0. The first-order state matrix for
//! the state `(δq, δq̇)` (size 2(n + 4) = 2n + 8) is
//!
//! ```text
//! A = [[0, I], [−M⁻¹K, −M⁻¹C]].
//! ```
//!
//! The matrices are in the units of the model given: pass the scaled model
//! ([`Model::scaled`]) and a scaled q* (translations in its length unit) to get the problem on
//! which the stability analysis works (eigenvalues of A are then λ/ω0).
//!
//! ```
//! use abbsim_core::{linearize::linearize, Model, Params};
//! let m = Model::new(&Params::paper()).scaled().model;
//! let lin = linearize(&m, &m.balanced_state().unwrap()).unwrap();
//! assert_eq!(lin.a.nrows(), 12);
//! ```

use nalgebra::DMatrix;

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::{Model, SpinState};

/// The linearized equations `M δq̈ + C δq̇ + K δq = 0` and their state matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// Mass matrix M(q*), (n+4) × (n+4), not symmetric (ERRATA 5).
    pub m: DMatrix<f64>,
    /// Damping and gyroscopic matrix C = ∂N/∂q̇ at (q*, 0), (n+4) × (n+4).
    pub c: DMatrix<f64>,
    /// Stiffness matrix K = ∂N/∂q at (q*, 0), (n+4) × (n+4).
    pub k: DMatrix<f64>,
    /// State matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] of size 2n + 8, state (δq, δq̇).
    pub a: DMatrix<f64>,
}

/// Linearize `model` about the equilibrium `q_eq` (the rotor coordinates, then the ball angles;
/// units of the model) with q̇ = 0, at its constant spin `model.omega()`.
///
/// `q_eq` is not checked to be an equilibrium (any q gives the tangent linearization of the
/// equations at (q, 0) with q̈ = 0).
///
/// # Errors
/// [`AbbError::InvalidOption`] if `q_eq` has the wrong length or a non-finite entry, or if the
/// mass matrix is singular to working precision.
pub fn linearize(model: &Model, q_eq: &[f64]) -> Result<Linearization> {
    linearize_at(model, q_eq, model.omega())
}

/// [`linearize`] (the previous name, kept for compatibility).
///
/// # Errors
/// As [`linearize`].
pub fn linearize_model(model: &Model, q_eq: &[f64]) -> Result<Linearization> {
    linearize(model, q_eq)
}

/// [`linearize`] at the constant spin speed `w` instead of the model's own.
///
/// # Errors
/// As [`linearize`].
pub fn linearize_at(model: &Model, q_eq: &[f64], w: f64) -> Result<Linearization> {
    linearize_spin(model, q_eq, SpinState::constant(w))
}

/// [`linearize`] at the spin state `spin` (ω, ω̇ and the spin angle θ, which only anisotropic
/// supports read: their linearization turns with 2θ).
///
/// # Errors
/// As [`linearize`].
pub fn linearize_spin(model: &Model, q_eq: &[f64], spin: SpinState) -> Result<Linearization> {
    let abb = model;
    let d = model.ndof();
    if q_eq.len() != d {
        return Err(AbbError::option(
            "q_eq",
            format!("length {}", q_eq.len()),
            format!(
                "must have {d} entries (the {} rotor coordinates, then phi_1..phi_n)",
                model.rotor_ndof()
            ),
        ));
    }
    if let Some((i, v)) = q_eq.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AbbError::option(format!("q_eq[{i}]"), v, "must be finite"));
    }
    let zero = vec![0.0; d];
    let (mut mass, mut force) = (vec![0.0; d * d], vec![0.0; d]);
    abb.mass_force_spin(spin, q_eq, &zero, &mut mass, &mut force);
    let (mut kk, mut cc) = (vec![0.0; d * d], vec![0.0; d * d]);
    abb.tangents_spin(spin, q_eq, &zero, &zero, &mut kk, &mut cc);
    let mut lu = mass.clone();
    let mut piv = vec![0; d];
    if !lu_factor(&mut lu, d, &mut piv) {
        return Err(AbbError::option(
            "q_eq",
            "(state)",
            "mass matrix is singular to working precision at this state",
        ));
    }
    let n2 = 2 * d;
    let mut a = DMatrix::<f64>::zeros(n2, n2);
    for i in 0..d {
        a[(i, d + i)] = 1.0;
    }
    let mut col = vec![0.0; d];
    for j in 0..d {
        // column j of −M⁻¹K and of −M⁻¹C
        for (src, off) in [(&kk, 0usize), (&cc, d)] {
            for i in 0..d {
                col[i] = -src[i * d + j];
            }
            lu_solve(&lu, d, &piv, &mut col);
            for i in 0..d {
                a[(d + i, off + j)] = col[i];
            }
        }
    }
    Ok(Linearization {
        m: DMatrix::from_row_slice(d, d, &mass),
        c: DMatrix::from_row_slice(d, d, &cc),
        k: DMatrix::from_row_slice(d, d, &kk),
        a,
    })
}

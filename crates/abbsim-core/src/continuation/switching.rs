//! Branch switching at a simple branch point.
//!
//! At a branch point z* the Jacobian DG of the followed system has a two-dimensional null
//! space, spanned by the known tangent t1 and φ ⟂ t1, and a left null vector ψ. A tangent
//! τ = α t1 + β φ of a branch through z* satisfies the algebraic bifurcation equation
//!
//! ```text
//! a α² + 2b αβ + c β² = 0,   a = ψᵀD²F[t1, t1],  b = ψᵀD²F[t1, φ],  c = ψᵀD²F[φ, φ],
//! ```
//!
//! (D²F the second derivative in (y, λ), here by central differences of [F_y F_λ] along the
//! direction, about 1e-10 relative). One root is t1; the engine follows the other one, or φ if
//! the equation is degenerate (all three coefficients at noise level), both ways.

use nalgebra::{DMatrix, DVector};

use super::arclength::two_way;
use super::error::ContinuationError;
use super::extended::{Extended, svd};
use super::spectrum::spectrum;
use super::spectrum::unstable_counts;
use super::system::System;
use super::test_functions::Node;
use super::{Branch, Options, SpecialKind, SpecialPoint, validate_start};

/// Follows the other branch through a located branch point `bp` (of kind
/// [`SpecialKind::BranchPoint`], from [`super::Branch::special_points`]) both ways, like
/// [`super::continuation`].
///
/// # Errors
/// [`ContinuationError::NotBranchPoint`] if `bp` is not a branch point or its Jacobian does not
/// have a two-dimensional null space; otherwise as [`super::continuation`].
pub fn switch_branch<S: System + ?Sized>(
    sys: &S,
    bp: &SpecialPoint,
    range: (f64, f64),
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Branch, ContinuationError> {
    validate_start(sys, &bp.y, bp.lambda, range, opts)?;
    if bp.kind != SpecialKind::BranchPoint {
        return Err(ContinuationError::NotBranchPoint {
            lambda: bp.lambda,
            reason: "the special point is not of kind branch_point",
        });
    }
    let n = sys.dim();
    if bp.tangent.len() != n + 1 || !bp.tangent.iter().all(|x| x.is_finite()) {
        return Err(ContinuationError::option(
            "bp.tangent",
            format!("length {}", bp.tangent.len()),
            "must be a finite (y, parameter) vector of length n + 1",
        ));
    }
    // the bordering from a point slightly off the branch point, so that the extra zero
    // singular value of the branch point is not taken for a structural one
    let off = 1e-4;
    let y_off = &bp.y + bp.tangent.rows(0, n) * off;
    let mut ext = Extended::new(
        sys,
        &y_off,
        bp.lambda + off * bp.tangent[n],
        opts.structural_zeros,
    )?;
    ext.y_ref = bp.y.clone();
    let z = ext.pack(&bp.y, bp.lambda);
    let nn = ext.size();

    // null spaces of DG from the SVD of the square [DG; 0]
    let dg = ext.jacobian(&z)?;
    let mut padded = DMatrix::zeros(nn, nn);
    padded.view_mut((0, 0), (nn - 1, nn)).copy_from(&dg);
    let (s, u, vt) = svd(&padded).ok_or(ContinuationError::Singular {
        what: "SVD of DG at the branch point",
        lambda: bp.lambda,
    })?;
    let scale = s[0].max(f64::MIN_POSITIVE);
    if s[nn - 2] > 1e-6 * scale {
        return Err(ContinuationError::NotBranchPoint {
            lambda: bp.lambda,
            reason: "the null space of the Jacobian is one-dimensional there",
        });
    }
    let pa = vt.row(nn - 1).transpose();
    let pb = vt.row(nn - 2).transpose();
    let (ua, ub) = (u.column(nn - 1).into_owned(), u.column(nn - 2).into_owned());
    let psi_full = &ua * ub[nn - 1] - &ub * ua[nn - 1];
    let psi = psi_full.rows(0, n).into_owned();
    let psi_norm = psi.norm();
    // t1 (extended by μ = 0) projected on the null space, and φ ⟂ t1 in it
    let mut t1 = DVector::zeros(nn);
    t1.rows_mut(0, n).copy_from(&bp.tangent.rows(0, n));
    t1[nn - 1] = bp.tangent[n];
    let (al, be) = (pa.dot(&t1), pb.dot(&t1));
    let r = (al * al + be * be).sqrt();
    if r.is_nan() || r <= 0.5 {
        return Err(ContinuationError::NotBranchPoint {
            lambda: bp.lambda,
            reason: "the branch tangent is not in the null space of the Jacobian",
        });
    }
    let t1p = (&pa * al + &pb * be) / r;
    let phi = (&pa * (-be) + &pb * al) / r;

    let mut tau = phi.clone();
    if psi_norm > 0.5 {
        let psi = psi / psi_norm;
        let h = f64::EPSILON.cbrt() * (1.0 + z.amax());
        let d2 = |u: &DVector<f64>, v: &DVector<f64>| -> Result<f64, ContinuationError> {
            let jp = ext.jacobian(&(&z + v * h))?;
            let jm = ext.jacobian(&(&z - v * h))?;
            let w = (jp - jm) * u / (2.0 * h);
            Ok(psi.dot(&w.rows(0, n)))
        };
        let a = d2(&t1p, &t1p)?;
        let b = 0.5 * (d2(&t1p, &phi)? + d2(&phi, &t1p)?);
        let c = d2(&phi, &phi)?;
        let disc = b * b - a * c;
        let noise = 1e-7 * (1.0 + dg.amax());
        if disc >= 0.0 && a.abs().max(b.abs()).max(c.abs()) > noise {
            let sq = disc.sqrt();
            let mut best: Option<(f64, DVector<f64>)> = None;
            for (x, y) in [(c, -b + sq), (c, -b - sq), (-b + sq, a), (-b - sq, a)] {
                let v = &t1p * x + &phi * y;
                let nv = v.norm();
                if nv <= noise {
                    continue;
                }
                let v = v / nv;
                let cosine = v.dot(&t1p).abs();
                if best.as_ref().is_none_or(|(bc, _)| cosine < *bc) {
                    best = Some((cosine, v));
                }
            }
            if let Some((cosine, v)) = best
                && cosine < 0.99
            {
                tau = v;
            }
        }
    }
    let (eig, deflated) = spectrum(&ext, &z)?;
    let (unstable_real, unstable_complex) = unstable_counts(&deflated);
    // orient the new branch towards increasing λ (or along its first non-zero component)
    let li = nn - 1;
    if tau[li] < 0.0
        || (tau[li] == 0.0 && tau.iter().find(|x| **x != 0.0).is_some_and(|x| *x < 0.0))
    {
        tau = -tau;
    }
    let first = Node {
        z,
        t: tau,
        det: 0.0,
        eig,
        unstable_real,
        unstable_complex,
        tests_valid: false,
    };
    two_way(&ext, first, range, opts, cancel)
}

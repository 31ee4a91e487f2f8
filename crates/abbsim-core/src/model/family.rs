//! Derivatives of a built-in model with respect to a parameter of its parameter set (the
//! continuation engine's ∂R/∂λ).

use super::core::Model;
use super::system::SpinState;
use crate::error::{AbbError, Result};
use crate::params::{Param, Params};

/// Derivative of the residual `R = M(q) q̈ + N(q, q̇)` of `p`'s model with respect to the table
/// parameter `param` (holding the other parameters as [`Params::with`] does: dimensional fields
/// keep the other dimensional fields, ratios keep the other ratios), at (q, q̇, q̈), in residual
/// units per unit of the parameter.
///
/// For `omega` and `omega_ratio` the derivative is exact ([`Model::residual_spin_derivatives`];
/// ∂ω/∂omega_ratio = ω0). Other parameters, method: central difference `(R(v + h) − R(v − h)) / 2h` with `h = 1e-6 · max(|v|, 1e-3·s)`,
/// `s` the parameter's scale (1 for ratios, its value at `Params::paper()` otherwise); a
/// one-sided difference where `v − h` leaves the domain. Truncation error O(h²) ≈ 1e-12 relative
/// for these smooth (polynomial and trigonometric) dependencies, rounding ≈ 1e-10 relative;
/// checked in the tests against the exact derivative for parameters that enter linearly.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `n_balls` (not continuous) or vectors of the wrong length;
/// [`AbbError::Parameter`] if neither `v ± h` is a valid parameter set.
pub fn residual_param_derivative(
    p: &Params,
    param: Param,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>> {
    if param == Param::NBalls {
        return Err(AbbError::option(
            "param",
            param.name(),
            "n_balls is not a continuous parameter",
        ));
    }
    let d = p.ndof();
    for (name, v) in [("q", q), ("qdot", qd), ("qddot", qdd)] {
        if v.len() != d {
            return Err(AbbError::option(
                name,
                format!("length {}", v.len()),
                format!("must have {d} entries"),
            ));
        }
    }
    if matches!(param, Param::Omega | Param::OmegaRatio) {
        // exact: the residual is a quadratic polynomial in ω (Model::residual_spin_derivatives)
        let m = Model::new(p);
        let (mut work, mut tmp) = (vec![0.0; d * d], vec![0.0; d]);
        let (mut dw, mut dwd) = (vec![0.0; d], vec![0.0; d]);
        m.residual_spin_derivatives(
            SpinState::constant(p.omega()),
            q,
            qd,
            qdd,
            &mut work,
            &mut tmp,
            &mut dw,
            &mut dwd,
        );
        let f = if param == Param::OmegaRatio {
            p.omega0()
        } else {
            1.0
        };
        return Ok(dw.iter().map(|x| x * f).collect());
    }
    let v = p.get(param);
    let scale = if param.is_ratio() {
        1.0
    } else {
        Params::paper().get(param).abs()
    };
    let h = 1e-6 * v.abs().max(1e-3 * scale).max(f64::MIN_POSITIVE);
    let eval = |pv: &Params| {
        let m = Model::new(pv);
        let mut work = vec![0.0; d * d];
        let mut out = vec![0.0; d];
        m.residual(q, qd, qdd, &mut work, &mut out);
        out
    };
    let plus = p.with(param, v + h);
    let minus = p.with(param, v - h);
    let (a, b, span) = match (plus, minus) {
        (Ok(pp), Ok(pm)) => (eval(&pp), eval(&pm), 2.0 * h),
        (Ok(pp), Err(_)) => (eval(&pp), eval(p), h),
        (Err(_), Ok(pm)) => (eval(p), eval(&pm), h),
        (Err(e), Err(_)) => return Err(e),
    };
    Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / span).collect())
}

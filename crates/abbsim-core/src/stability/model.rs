//! Stability of the balanced state of any [`Model`], e.g. a rotor given as matrices
//! ([`Model::from_parts`]): the general eigen path, no rotor-specific structure.
//!
//! * Balanced state ([`balanced_state_of_model`]): the rotor at rest in the spinning frame
//!   (q_r = 0, q̇ = 0) with every race supplying a resultant P_k = m R Σ_i (cos φ_i, sin φ_i) such
//!   that the races cancel the imbalance in every rotor row, Σ_k J_kᵀ P_k = −f2 (J_k maps the
//!   race centre (X, Y) to the rows (u, v, b, a) with (1, 1, z, −z)); solved for the P_k by least
//!   squares (exact when the races span the imbalance), each race's balls then in the symmetric
//!   fan about arg P_k (`sin(nδ/2)/sin(δ/2) = |P_k|/(mR)`), as the built-in rotors. At that state
//!   the residual vanishes (the ball rows and the linear rotor terms are zero at q_r = 0).
//! * Stability ([`analyze_model`]): eigenvalues of the 2·ndof state matrix of
//!   [`crate::linearize::linearize_model`], the structural zero roots counted per race from its
//!   ball count, drag and shape (n_k − rank_k zeros, doubled without drag; rank 2, 1 for a
//!   collinear race, 0 at ω = 0), the verdict by the same rules as [`super::analyze`] (eigenvalues
//!   where decisive, else Routh–Hurwitz on the generic characteristic polynomial of the state
//!   matrix, Hessenberg + La Budde).
//!
//! Cost: one linearization (2 ndof residual evaluations' worth of tangents), an eigenvalue
//! solve and a characteristic polynomial of the 2·ndof state matrix, O(ndof³) — for the
//! paper's rotor about 3× the structured 12 × 12 path of [`super::analyze`] at n = 2 and more
//! for many balls (not the fast path for maps: use [`super::verdict_fast`] for built-in rotors).

use nalgebra::Complex;

use super::{DECISIVE_REL, StabilityReport, Structural, charpoly};
use crate::equilibrium::fan_angle;
use crate::error::{AbbError, Result};
use crate::model::Model;

/// Relative width within which a race's load counts as its capacity (all balls together).
const EDGE_REL: f64 = 16.0 * f64::EPSILON;

/// Per race: ball count, |P_k|/(mR), direction of P_k.
fn race_loads(model: &Model) -> Result<Vec<(usize, f64, f64)>> {
    let r = model.rotor();
    let nr = r.ndof();
    let races = model.races();
    let k = races.len();
    let f2 = &model.imbalance().omega2;
    // columns: race k's X and Y directions in the rotor rows
    let mut a = nalgebra::DMatrix::<f64>::zeros(nr, 2 * k);
    for (j, race) in races.iter().enumerate() {
        let node = &r.nodes[race.node];
        let [u, v] = node.translation;
        a[(u, 2 * j)] += 1.0;
        a[(v, 2 * j + 1)] += 1.0;
        if let (true, Some([ta, tb])) = (race.axial != 0.0, node.tilt) {
            a[(tb, 2 * j)] += race.axial;
            a[(ta, 2 * j + 1)] -= race.axial;
        }
    }
    let rhs = nalgebra::DVector::from_iterator(nr, f2.iter().map(|v| -v));
    let fscale = f2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sol = if k == 0 {
        nalgebra::DVector::zeros(0)
    } else {
        let svd = a.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let rank = svd
            .singular_values
            .iter()
            .filter(|s| **s > 1e-12 * smax)
            .count();
        if rank < 2 * k {
            return Err(AbbError::option(
                "races",
                k,
                "the races' resultants are not determined by the imbalance (two races act \
                 alike): the balanced state is not unique",
            ));
        }
        svd.solve(&rhs, 1e-14 * smax)
            .map_err(|e| AbbError::option("races", k, e.to_string()))?
    };
    let res = &a * &sol - &rhs;
    if res.amax() > 1e-10 * fscale.max(f64::MIN_POSITIVE) && fscale > 0.0 {
        let n: usize = races.iter().map(|r| r.n_balls).sum();
        return Err(AbbError::NoEquilibrium {
            n_balls: n,
            capacity: races
                .iter()
                .map(|r| r.n_balls as f64 * r.ball_mass * r.radius)
                .sum(),
            imbalance: fscale,
        });
    }
    Ok(races
        .iter()
        .enumerate()
        .map(|(j, race)| {
            let (px, py) = (sol[2 * j], sol[2 * j + 1]);
            let mr = race.ball_mass * race.radius;
            let dir = if px == 0.0 && py == 0.0 {
                0.0
            } else {
                py.atan2(px)
            };
            (race.n_balls, px.hypot(py) / mr, dir)
        })
        .collect())
}

/// The balanced state q* (rotor coordinates 0, then the ball angles of race 0, 1, …, rad) of
/// any model (see the module docs), with q̇* = 0.
///
/// # Errors
/// [`AbbError::NoEquilibrium`] if the model has no balls, the races cannot cancel the imbalance
/// in every rotor row, or a race's balls cannot supply its resultant; [`AbbError::InvalidOption`]
/// naming `races` if the resultants are not unique.
pub fn balanced_state_of_model(model: &Model) -> Result<Vec<f64>> {
    let loads = race_loads(model)?;
    let mut q = vec![0.0; model.rotor_ndof()];
    let total: usize = loads.iter().map(|l| l.0).sum();
    for (race, &(n, load, dir)) in model.races().iter().zip(&loads) {
        let nf = n as f64;
        let mr = race.ball_mass * race.radius;
        let none = AbbError::NoEquilibrium {
            n_balls: n,
            capacity: nf * mr,
            imbalance: load * mr,
        };
        let edge = (load - nf).abs() <= EDGE_REL * nf.max(1.0);
        if total == 0 || (load > nf && !edge) {
            return Err(none);
        }
        match n {
            0 => {
                if load != 0.0 {
                    return Err(none);
                }
            }
            1 => {
                if !edge {
                    return Err(none);
                }
                q.push(dir);
            }
            _ => {
                let delta = if edge { 0.0 } else { fan_angle(n, load) };
                let c = (nf - 1.0) / 2.0;
                for k in 0..n {
                    q.push(dir + (k as f64 - c) * delta);
                }
            }
        }
    }
    Ok(q)
}

/// Stability of the balanced state of `model` by the general eigen path (module docs: method,
/// structural zeros, cost). The report's eigenvalues and abscissa are in rad/s, `char_poly` is
/// det(λI − A) of the dimensional state matrix (λ in rad/s, ascending, monic), `equilibrium`
/// the balanced state of [`balanced_state_of_model`] (SI).
///
/// # Errors
/// [`AbbError::Eigen`] if the eigenvalue iteration does not converge; errors of
/// [`balanced_state_of_model`] other than [`AbbError::NoEquilibrium`] (a missing balanced state
/// is the verdict `NoEquilibrium`, as in [`super::analyze`]).
pub fn analyze_model(model: &Model) -> Result<StabilityReport> {
    let q = match balanced_state_of_model(model) {
        Ok(q) => q,
        Err(AbbError::NoEquilibrium { .. }) => {
            return Ok(StabilityReport::no_equilibrium());
        }
        Err(e) => return Err(e),
    };
    let loads = race_loads(model)?;
    let s = structural_of_model(model, &loads);
    let lin = crate::linearize::linearize_model(model, &q)?;
    let mut ev = super::eigenvalues_of(&lin.a)?;
    // the structural zeros: the `total` roots of smallest modulus, set to exactly 0
    ev.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    for z in ev.iter_mut().take(s.total) {
        *z = Complex::new(0.0, 0.0);
    }
    let radius = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
    let abscissa = ev[s.total..]
        .iter()
        .fold(f64::NEG_INFINITY, |m, z| m.max(z.re));
    let eigen_verdict = super::verdict_from(abscissa, radius, &s);
    let (mut c, e) = charpoly::generic(&lin.a);
    let routh_hurwitz = super::routh_verdict(&c, &e, s.total, &s);
    for v in c.iter_mut().take(s.total) {
        *v = 0.0;
    }
    let decisive =
        !s.conservative && abscissa.is_finite() && abscissa.abs() > DECISIVE_REL * radius;
    let verdict = if decisive {
        eigen_verdict
    } else {
        routh_hurwitz.unwrap_or(eigen_verdict)
    };
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(StabilityReport {
        verdict,
        eigen_verdict,
        abscissa,
        eigenvalues: ev,
        routh_hurwitz,
        char_poly: c,
        equilibrium: q,
        structural_zeros: s.total,
    })
}

/// The structural zeros of the model's balanced state, per race (rules of `super::structural`).
fn structural_of_model(model: &Model, loads: &[(usize, f64, f64)]) -> Structural {
    let r = model.rotor();
    let mut total = 0;
    let mut degenerate = false;
    let mut all_drag_zero = true;
    for (race, &(n, load, _)) in model.races().iter().zip(loads) {
        if n == 0 {
            continue;
        }
        let nf = n as f64;
        // collinear ball directions: two opposite balls (no load), or all balls at the edge of
        // existence (n m R = M ε: every ball at π)
        let at_edge = (load - nf).abs() <= EDGE_REL * nf;
        let collinear = (n == 2 && load == 0.0) || (n >= 2 && at_edge);
        all_drag_zero &= race.drag == 0.0;
        let (zeros, _, deg) =
            super::race_structural_zeros(n, model.omega() != 0.0, collinear, race.drag > 0.0);
        total += zeros;
        degenerate |= deg;
    }
    let undamped = |m: &[f64]| m.iter().all(|v| *v == 0.0);
    Structural {
        total,
        in_q: 0,
        degenerate,
        conservative: all_drag_zero
            && undamped(&r.damping_stationary)
            && undamped(&r.damping)
            && undamped(&r.stiffness_omega),
    }
}

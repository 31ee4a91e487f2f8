//! Equilibria of the ABB at constant spin, constant in the rotor-fixed frame, for any model:
//! the balanced states (the rotor at rest, [`Model::balance`]) and the unbalanced ones.
//!
//! # Balanced states (eq. 24)
//!
//! The one solver is the model's ([`crate::model::balance`]): the races' resultants from the
//! imbalance, each race's balls in the symmetric fan (n = 2: `φ = ±arccos(−Mε/(2mR))` about the
//! imbalance direction, ERRATA 2; n ≥ 3: the symmetric member of eq. (24)'s family; one ball only
//! at `mR = Mε`), with the edge of existence recognised to 16 ulp. [`balanced`] and
//! [`balanced_state`] are its ball angles and state.
//!
//! # Unbalanced states
//!
//! [`unbalanced`] solves `N(q, 0) = 0` with the rotor off the axis by damped Newton (analytic
//! tangent of [`Model::tangents`], on the scaled model) from a fixed set of starts, documented
//! on the function, and returns the distinct solutions, each with its own linear stability. It
//! takes any model: the paper's rotor, the Jeffcott rotor, the rigid two-plane rotor, a rotor
//! given as matrices.

mod newton;

use std::f64::consts::PI;

use crate::error::{AbbError, Result};
use crate::model::Model;
use crate::model::races::CentreMap;
use newton::{ForceScale, newton, same_state, wrap};

pub use crate::model::EDGE_ULPS;

/// Balanced ball angles φ*_i (rad, every race's balls in the order of q) of `model`; see the
/// module docs.
///
/// ```
/// use abbsim_core::{equilibrium::balanced, Model, Params};
/// let phi = balanced(&Model::new(&Params::paper())).unwrap();
/// assert!((phi[0].to_degrees() - 120.0).abs() < 1e-12 && (phi[1] + phi[0]).abs() == 0.0);
/// ```
///
/// # Errors
/// [`AbbError::NoEquilibrium`] when the balls cannot cancel the imbalance (n·m·R < M·ε, or for
/// one ball m·R ≠ M·ε); the other errors of [`Model::balance`].
pub fn balanced(model: &Model) -> Result<Vec<f64>> {
    Ok(model.balance()?.phi)
}

/// The full balanced state q* = (0 … 0, φ*) (the rotor coordinates 0, then the ball angles),
/// with q̇* = 0.
///
/// # Errors
/// As [`balanced`].
pub fn balanced_state(model: &Model) -> Result<Vec<f64>> {
    model.balanced_state()
}

/// One unbalanced equilibrium (r* ≠ 0), constant in the rotor-fixed frame, with q̇* = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct UnbalancedEquilibrium {
    /// The state q* (the rotor coordinates, then the ball angles), SI: for the paper's rotor
    /// (x, y, α, β, φ_1 … φ_n) (m, m, rad, rad, rad…).
    pub q: Vec<f64>,
    /// Radial displacement r* = |(u, v)| of the translation of the first race's node (the
    /// paper's centroid), m.
    pub r: f64,
    /// ψ* = atan2(−y, x) ∈ (−π, π], rad.
    pub psi: f64,
    /// α*: the first tilt of the first race's node, rad (0 where it does not tilt).
    pub alpha: f64,
    /// β*: its second tilt, rad (0 where it does not tilt).
    pub beta: f64,
    /// Ball angles φ*_i, rad, wrapped to (−π, π] and sorted in decreasing order within each race
    /// (any relabelling of the balls of one race is the same physical equilibrium).
    pub phi: Vec<f64>,
    /// Whether the linearization about it is asymptotically stable (abscissa < 0).
    pub stable: bool,
    /// Spectral abscissa max Re λ of its linearization, rad/s.
    pub abscissa: f64,
}

/// Largest number of balls for [`unbalanced`] (its cost grows as n³ per Newton step).
pub const MAX_BALLS_UNBALANCED: usize = 50;

/// Newton iteration cap per start (and of the polishing phase).
const NEWTON_MAX: usize = 60;

/// Convergence threshold of the unbalanced-equilibrium Newton iteration on the scaled residual
/// `max_i |N_i| / s_i`, `s_i` the force scale of equation i (the sum of the magnitudes of its
/// terms; see [`unbalanced`]).
pub const NEWTON_REL_TOL: f64 = 1e-12;

/// The unbalanced equilibria at the spin speed of `model`, each with its stability.
///
/// Solved on the scaled model ([`Model::scaled`]: for a built-in rotor mass M, length R, time
/// 1/ω0) by damped Newton with the analytic tangent (at most 60 iterations per start,
/// backtracking line search on ‖N‖ in scaled units down to ‖N‖ ≤ 1e-13), then polished (at most
/// 60 more iterations) with each equation divided by its force scale — the sum of the
/// magnitudes of its terms at the iterate, from the model's tangent, imbalance and races (e.g.
/// `mRω²(|sin φ_i x| + |cos φ_i y|)` for ball i) — until every scaled residual `|N_i| / s_i` is
/// at most [`NEWTON_REL_TOL`] = 1e-12; a start that does not converge in that sense is dropped.
///
/// Starts, on the translation (u, v) of the first race's node (the paper's centroid x, y):
/// angle ψ0 ∈ {0, π/2, π, 3π/2} (8 more at odd multiples of π/4 are added when no solution is
/// found), the radius of the whirl of that node with the whole imbalance
/// `r0 = (|f2| + Σ n m R) ω² / |k − M_t ω²|` and with the difference `||f2| − Σ n m R|` (k, M_t
/// the stiffness and the mass with balls of that coordinate; clamped to [1e-4, 0.5] scaled
/// units), every other rotor coordinate 0, with the balls either all together at φ = 0 or at
/// φ = π, or in the balanced configuration turned by ±π/2 (spread evenly if there is none).
/// Solutions whose race centres are all within 1e-9 (scaled) of the axis — the balanced state;
/// for the paper's rotor r* < 1e-9 R — are discarded; the converged others are deduplicated on
/// (rotor coordinates, wrapped φ sorted per race): the translation to 1e-7 of the larger
/// radius, the other rotor coordinates to 1e-7 of the larger of them, the angles to 1e-7 rad;
/// they are returned ordered by r*.
///
/// At most [`MAX_BALLS_UNBALANCED`] = 50 balls.
/// The stability of each is that of [`crate::linearize::linearize_model`] about it (no
/// structural zero roots are removed), with the abscissa in rad/s.
///
/// # Errors
/// [`AbbError::InvalidOption`] for a model without balls or races; [`AbbError::Parameter`] for
/// more than [`MAX_BALLS_UNBALANCED`] balls; [`AbbError::Eigen`] if the eigenvalues of a
/// linearization do not converge.
pub fn unbalanced(model: &Model) -> Result<Vec<UnbalancedEquilibrium>> {
    model.refuse_anisotropic("the unbalanced equilibria (constant in the spinning frame)")?;
    if model.n_balls() == 0 {
        return Err(AbbError::option(
            "n_balls",
            0,
            "unbalanced equilibria of a ball balancer need at least one ball",
        ));
    }
    if model.n_balls() > MAX_BALLS_UNBALANCED {
        return Err(AbbError::parameter(
            "n_balls",
            model.n_balls() as f64,
            format!(
                "the unbalanced-equilibrium search supports at most {MAX_BALLS_UNBALANCED} balls \
                 (dense Newton from 32 starts and a full eigen-solve per solution)"
            ),
        ));
    }
    let scaled = model.scaled();
    let abb = &scaled.model;
    let sc = ForceScale::new(abb);
    let n = abb.n_balls();
    let d = abb.ndof();
    let off = abb.rotor_ndof();
    let w = abb.omega();
    let nf = n as f64;
    let race0 = abb
        .races()
        .iter()
        .find(|r| r.n_balls > 0)
        .ok_or_else(|| AbbError::option("races", 0, "no race has balls"))?;
    let node = &abb.rotor().nodes[race0.node];
    let [u, v] = node.translation;
    let f2 = &abb.imbalance().omega2;
    let imb = f2[u].hypot(f2[v]);
    let cap = abb.ball_capacity();
    let k = abb.rotor().stiffness[u * off + u];
    let mt = abb.mass_with_balls()[u * off + u];
    let denom = (k - mt * w * w).abs().max(1e-3);
    let r_full = ((imb + cap) * w * w / denom).clamp(1e-4, 0.5);
    let r_diff = ((imb - cap).abs() * w * w / denom).clamp(1e-4, 0.5);
    let bal: Option<Vec<f64>> = abb.balance().ok().map(|b| b.phi);
    let mut configs: Vec<Vec<f64>> = vec![vec![0.0; n], vec![PI; n]];
    if let Some(b) = &bal {
        configs.push(b.iter().map(|a| a + PI / 2.0).collect());
        configs.push(b.iter().map(|a| a - PI / 2.0).collect());
    } else if n >= 2 {
        // spread the balls a little so that they are not all together
        configs.push((0..n).map(|i| 2.0 * PI * i as f64 / nf).collect());
    }
    let centres: Vec<CentreMap> = abb
        .races()
        .iter()
        .filter(|r| r.n_balls > 0)
        .map(|r| CentreMap::of(&abb.rotor().nodes[r.node], r.axial))
        .collect();
    let mut found: Vec<Vec<f64>> = Vec::new();
    let try_start = |psi0: f64, r0: f64, phis: &[f64], found: &mut Vec<Vec<f64>>| {
        let mut q = vec![0.0; d];
        q[u] = r0 * psi0.cos();
        q[v] = -r0 * psi0.sin();
        q[off..].copy_from_slice(phis);
        if newton(abb, &sc, &mut q).is_none() {
            return;
        }
        // the balanced state (every race centre on the axis) is not an unbalanced equilibrium
        let size = centres
            .iter()
            .map(|c| {
                let (x, y) = c.centre(|i| q[i]);
                x.hypot(y)
            })
            .fold(0.0f64, f64::max);
        if size.is_nan() || size < 1e-9 || q.iter().any(|v| !v.is_finite()) {
            return;
        }
        for v in &mut q[off..] {
            *v = wrap(*v);
        }
        // the balls of one race are interchangeable (not those of different races)
        let mut first = off;
        for race in abb.races() {
            q[first..first + race.n_balls].sort_by(|a, b| b.total_cmp(a));
            first += race.n_balls;
        }
        if !found.iter().any(|o| same_state(o, &q, off)) {
            found.push(q);
        }
    };
    let psis: Vec<f64> = (0..4).map(|i| i as f64 * PI / 2.0).collect();
    for phis in &configs {
        for &psi0 in &psis {
            for r0 in [r_full, r_diff] {
                try_start(psi0, r0, phis, &mut found);
            }
        }
    }
    if found.is_empty() {
        for phis in &configs {
            for i in 0..4 {
                let psi0 = PI / 4.0 + i as f64 * PI / 2.0;
                for r0 in [r_full, r_diff, 0.01] {
                    try_start(psi0, r0, phis, &mut found);
                }
            }
        }
    }
    found.sort_by(|a, b| a[u].hypot(a[v]).total_cmp(&b[u].hypot(b[v])));
    let w0 = scaled.scales.omega0;
    let mut out = Vec::with_capacity(found.len());
    for qn in found {
        let lin = crate::linearize::linearize_model(abb, &qn)?;
        let ev = crate::linalg::eigen::eigenvalues_of(&lin.a)?;
        let abscissa = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max) * w0;
        let q: Vec<f64> = qn
            .iter()
            .enumerate()
            .map(|(i, x)| scaled.to_si(i, *x))
            .collect();
        // r and ψ as PolarState::from_regular gives them (r > 0 here)
        let r = q[u].hypot(q[v]);
        let psi = if r > 0.0 { (-q[v]).atan2(q[u]) } else { 0.0 };
        let (alpha, beta) = node.tilt.map_or((0.0, 0.0), |[a, b]| (q[a], q[b]));
        out.push(UnbalancedEquilibrium {
            r,
            psi,
            alpha,
            beta,
            phi: q[off..].to_vec(),
            q,
            stable: abscissa < 0.0,
            abscissa,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::fan_angle;
    use crate::params::{Param, Params};

    #[test]
    fn fan_solves_its_equation() {
        for n in 3..9 {
            for &b in &[0.0, 0.1, 1.0, 2.5, n as f64 - 1e-9, n as f64] {
                let d = fan_angle(n, b);
                let c = (n as f64 - 1.0) / 2.0;
                let s: f64 = (0..n).map(|k| ((k as f64 - c) * d).cos()).sum();
                assert!((s - b).abs() < 1e-12, "n={n} b={b} got {s}");
            }
        }
    }

    #[test]
    fn n2_closed_form_and_existence() {
        let p = Params::paper();
        let phi = balanced(&Model::new(&p)).expect("exists");
        assert!((phi[0] - 2.0 * PI / 3.0).abs() < 1e-15);
        assert_eq!(phi[1], -phi[0]);
        let q = p.with(Param::EccentricityRatio, 0.03).expect("valid");
        assert!(matches!(
            balanced(&Model::new(&q)),
            Err(AbbError::NoEquilibrium { .. })
        ));
        // one ball balances only when m R = M ε (the baseline has m/M = ε/R exactly)
        let one = p.with(Param::NBalls, 1.0).expect("valid");
        assert_eq!(balanced(&Model::new(&one)).expect("edge"), vec![PI]);
        let off = one.with(Param::EccentricityRatio, 0.005).expect("valid");
        assert!(matches!(
            balanced(&Model::new(&off)),
            Err(AbbError::NoEquilibrium { .. })
        ));
    }
}

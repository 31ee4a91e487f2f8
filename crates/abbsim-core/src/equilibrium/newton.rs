//! Newton's method for the unbalanced equilibria of any model: the damped iteration, its
//! polishing phase relative to each equation's force scale, and the test that two solutions are
//! the same equilibrium.

use std::f64::consts::PI;

use crate::linalg::{lu_factor, lu_solve};
use crate::model::Model;
use crate::model::races::CentreMap;

/// `a` reduced into (−π, π].
pub(super) fn wrap(a: f64) -> f64 {
    let mut w = a % (2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    } else if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// The force scale of each equation of `N(q, 0)` at `q` (scaled model): the sum of the
/// magnitudes of its terms at q̇ = 0, from the model alone. At q̇ = 0 and constant spin the
/// equations are linear in the rotor coordinates q_r with coefficients that depend on the ball
/// angles, `N(q) = K(φ) q_r + N_0(φ)`, and `N_0` is the imbalance and the balls' centrifugal
/// forces; so
///
/// ```text
/// s_i = Σ_{j rotor} |∂N_i/∂q_j| |q_j| + ω² |f2_i| + Σ_races m R ω² Σ_balls (|cos φ|, |sin φ|)·(1, 1, |z|, |z|)
/// ```
///
/// the last term in the rows (u, v, b, a) of each race's node (the x, y rows of the paper's
/// rotor: `mRω² Σ|c_i|`, `mRω² Σ|s_i|`), with ∂N/∂q the model's analytic tangent. For a ball row
/// this is `m R ω² (|s_i X| + |c_i Y|)`. At low speed the ball terms are of order mRω²·r, many
/// orders below the rotor's, so an absolute residual test would pass unconverged ball angles
/// (issue 11); hence the relative test. A scale that vanishes (a ball equation at r = 0) is
/// replaced by 1e-300.
pub(super) struct ForceScale {
    /// Scratch for the tangents (ndof²).
    dq: std::cell::RefCell<(Vec<f64>, Vec<f64>)>,
}

impl ForceScale {
    pub(super) fn new(model: &Model) -> ForceScale {
        let d = model.ndof();
        ForceScale {
            dq: std::cell::RefCell::new((vec![0.0; d * d], vec![0.0; d * d])),
        }
    }

    /// The scales at `q` into `out` (ndof).
    pub(super) fn scales(&self, model: &Model, q: &[f64], out: &mut [f64]) {
        let d = model.ndof();
        let nr = model.rotor_ndof();
        let zero = vec![0.0; d];
        let mut g = self.dq.borrow_mut();
        let (jac, dqd) = &mut *g;
        model.tangents(q, &zero, &zero, jac, dqd);
        for i in 0..d {
            out[i] = (0..nr).map(|j| (jac[i * d + j] * q[j]).abs()).sum();
        }
        let w2 = model.omega() * model.omega();
        for (i, f) in model.imbalance().omega2.iter().enumerate() {
            out[i] += w2 * f.abs();
        }
        let rotor = model.rotor();
        let mut first = nr;
        for race in model.races() {
            let node = &rotor.nodes[race.node];
            let (mut sa, mut ca) = (0.0, 0.0);
            for phi in &q[first..first + race.n_balls] {
                let (s, c) = phi.sin_cos();
                sa += s.abs();
                ca += c.abs();
            }
            first += race.n_balls;
            let f = race.ball_mass * race.radius * w2;
            let (tx, ty) = CentreMap::of(node, race.axial).terms();
            for (row, c) in tx {
                out[row] += c.abs() * f * ca;
            }
            for (row, c) in ty {
                out[row] += c.abs() * f * sa;
            }
        }
        for v in out.iter_mut() {
            *v = v.max(1e-300);
        }
    }
}

/// Damped Newton on N(q, 0) = 0 (scaled model `abb`), from `q`, in two phases. The
/// first is the unscaled iteration (residual norm in units M R ω0², which decides which solution
/// a start is drawn to) until ‖N‖ ≤ 1e-13 with a step below 1e-10, or until no decrease is
/// possible with ‖N‖ ≤ 1e-12; at low speed that level does not mean convergence (the ball
/// equations' terms are of order mRω²·r, far below it), so the second phase, [`polish`],
/// converges every equation relative to its own force scale. Returns the converged state or
/// None.
pub(super) fn newton(abb: &Model, sc: &ForceScale, q: &mut [f64]) -> Option<()> {
    let d = abb.ndof();
    let zero = vec![0.0; d];
    let (mut mass, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    let (mut jac, mut dqd) = (vec![0.0; d * d], vec![0.0; d * d]);
    let mut piv = vec![0; d];
    let mut trial = vec![0.0; d];
    let mut ft = vec![0.0; d];
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    abb.mass_force(q, &zero, &mut mass, &mut f);
    let mut fn0 = norm(&f);
    for _ in 0..super::NEWTON_MAX {
        if !fn0.is_finite() {
            return None;
        }
        abb.tangents(q, &zero, &zero, &mut jac, &mut dqd);
        if !lu_factor(&mut jac, d, &mut piv) {
            return None;
        }
        let mut step: Vec<f64> = f.iter().map(|v| -v).collect();
        lu_solve(&jac, d, &piv, &mut step);
        // keep the small quantities small: limit the step in x, y, α, β to 0.5 (units R, rad)
        // and in the ball angles to 1 rad
        let nr = abb.rotor_ndof();
        let big = step[..nr]
            .iter()
            .map(|v| v.abs() / 0.5)
            .chain(step[nr..].iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        let mut t = if big > 1.0 { 1.0 / big } else { 1.0 };
        let mut accepted = false;
        for _ in 0..30 {
            for i in 0..d {
                trial[i] = q[i] + t * step[i];
            }
            abb.mass_force(&trial, &zero, &mut mass, &mut ft);
            let fnt = norm(&ft);
            if fnt.is_finite() && fnt < (1.0 - 1e-4 * t) * fn0 || fnt <= 1e-15 {
                accepted = true;
                q.copy_from_slice(&trial);
                f.copy_from_slice(&ft);
                fn0 = fnt;
                break;
            }
            t *= 0.5;
        }
        let snorm = t * norm(&step);
        if fn0 <= 1e-13 && snorm <= 1e-10 {
            return polish(abb, sc, q);
        }
        if !accepted {
            // no decrease possible: converged to rounding, or stuck
            return if fn0 <= 1e-12 {
                polish(abb, sc, q)
            } else {
                None
            };
        }
    }
    if fn0 <= 1e-12 {
        polish(abb, sc, q)
    } else {
        None
    }
}

/// The second phase of [`newton`]: damped Newton on N(q, 0) = 0 from a state where the absolute
/// residual is already at rounding level, with every equation divided by its force scale at the
/// current iterate ([`ForceScale`]): the step solves the row-scaled system (the same Newton
/// step, better conditioned), the line search decreases the scaled residual norm, and
/// convergence is `max_i |N_i| / s_i ≤` [`super::NEWTON_REL_TOL`] (or, where no decrease is possible
/// any more, ≤ 10 × that). Returns the converged state or None.
fn polish(abb: &Model, sc: &ForceScale, q: &mut [f64]) -> Option<()> {
    let d = abb.ndof();
    let zero = vec![0.0; d];
    let (mut mass, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    let (mut jac, mut dqd) = (vec![0.0; d * d], vec![0.0; d * d]);
    let mut piv = vec![0; d];
    let mut trial = vec![0.0; d];
    let mut ft = vec![0.0; d];
    let mut scale = vec![0.0; d];
    let scaled_norm = |v: &[f64], s: &[f64]| -> f64 {
        v.iter()
            .zip(s)
            .map(|(a, b)| (a / b) * (a / b))
            .sum::<f64>()
            .sqrt()
    };
    let scaled_max = |v: &[f64], s: &[f64]| -> f64 {
        v.iter()
            .zip(s)
            .map(|(a, b)| (a / b).abs())
            .fold(0.0, f64::max)
    };
    abb.mass_force(q, &zero, &mut mass, &mut f);
    for _ in 0..super::NEWTON_MAX {
        sc.scales(abb, q, &mut scale);
        let fn0 = scaled_norm(&f, &scale);
        if !fn0.is_finite() {
            return None;
        }
        if scaled_max(&f, &scale) <= super::NEWTON_REL_TOL {
            return Some(());
        }
        abb.tangents(q, &zero, &zero, &mut jac, &mut dqd);
        for i in 0..d {
            for j in 0..d {
                jac[i * d + j] /= scale[i];
            }
        }
        if !lu_factor(&mut jac, d, &mut piv) {
            return None;
        }
        let mut step: Vec<f64> = f.iter().zip(&scale).map(|(v, s)| -v / s).collect();
        lu_solve(&jac, d, &piv, &mut step);
        // keep the small quantities small: limit the step in x, y, α, β to 0.5 (units R, rad)
        // and in the ball angles to 1 rad
        let nr = abb.rotor_ndof();
        let big = step[..nr]
            .iter()
            .map(|v| v.abs() / 0.5)
            .chain(step[nr..].iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        let mut t = if big > 1.0 { 1.0 / big } else { 1.0 };
        let mut accepted = false;
        for _ in 0..30 {
            for i in 0..d {
                trial[i] = q[i] + t * step[i];
            }
            abb.mass_force(&trial, &zero, &mut mass, &mut ft);
            let fnt = scaled_norm(&ft, &scale);
            if fnt.is_finite() && fnt < (1.0 - 1e-4 * t) * fn0 {
                accepted = true;
                q.copy_from_slice(&trial);
                f.copy_from_slice(&ft);
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            // no decrease possible: converged to rounding, or stuck
            sc.scales(abb, q, &mut scale);
            return (scaled_max(&f, &scale) <= 10.0 * super::NEWTON_REL_TOL).then_some(());
        }
    }
    sc.scales(abb, q, &mut scale);
    (scaled_max(&f, &scale) <= super::NEWTON_REL_TOL).then_some(())
}

/// Whether two converged, wrapped and sorted unbalanced states are the same equilibrium:
/// x, y within 1e-7 of the larger radius, α, β within 1e-7 of the larger of |α|, |β| of
/// either, and each ball angle within 1e-7 rad (modulo 2π).
/// `off` is the number of rotor coordinates (4 with the tilts α, β; 2 without).
pub(super) fn same_state(a: &[f64], b: &[f64], off: usize) -> bool {
    const TOL: f64 = 1e-7;
    let r = a[0].hypot(a[1]).max(b[0].hypot(b[1]));
    let rot = (2..off).fold(0.0f64, |m, i| m.max(a[i].abs()).max(b[i].abs()));
    (0..2).all(|i| (a[i] - b[i]).abs() <= TOL * r)
        && (2..off).all(|i| (a[i] - b[i]).abs() <= TOL * rot)
        && (off..a.len()).all(|i| wrap(a[i] - b[i]).abs() <= TOL)
}

//! The balanced state of any model: the rotor at rest in the spinning frame (q_r = 0, q̇ = 0)
//! with the balls of every race at rest relative to the rotor, placed so that the races cancel
//! the imbalance in every rotor row. The one balanced-state solver of abbsim.
//!
//! # The resultants
//!
//! At q_r = 0, q̇ = 0 and constant spin every linear rotor term vanishes and race k (on node
//! (u, v[, a, b]) at axial offset z) contributes `−ω² P_k` through its centre rows, where
//! `P_k = m R Σ_i (cos φ_i, sin φ_i)` is the resultant its balls supply (kg·m); the imbalance
//! contributes `−ω² f2`. The rotor rows vanish exactly when `Σ_k J_kᵀ P_k = −f2`, with `J_k`
//! mapping the race centre (X, Y) to the rows (u, v, b, a) by (1, 1, z, −z); the ball rows
//! vanish identically there. Solved for the `P_k`: directly when every race sits alone on its
//! node's translation at z = 0 (then `P_k = −(f2_u, f2_v)` and every other row of f2 must be 0),
//! else by least squares (SVD), which must reproduce f2 to 1e-10 of its size (otherwise the races
//! cannot cancel the imbalance: [`AbbError::NoEquilibrium`]) and must determine the `P_k`
//! uniquely ([`AbbError::InvalidOption`] naming `races` otherwise).
//!
//! # The balls of one race
//!
//! Write `b = |P_k| / (m R)` (the load in units of one ball) and θ for the direction of the
//! imbalance the race cancels, `θ = arg(−P_k)` (0 for the built-in rotors' static imbalance at
//! phase 0). A race of n balls can supply `|P_k|` iff `b ≤ n`, and one ball iff `b = 1`; the edge
//! `b = n` (all balls together opposite the imbalance, a structural case of ERRATA 9) is
//! recognised when `|n m R − |P_k|| ≤` [`EDGE_ULPS`]` · ε · |P_k|` (ε the machine epsilon), the
//! round-off of the ratio ↔ SI conversion. The balls are placed symmetrically about θ + π:
//!
//! * n = 1: `φ = θ + π`;
//! * n = 2: `φ = θ ± arccos(−b/2)` (ERRATA 2; never eq. 31), ±120° at the paper's baseline;
//! * n ≥ 3: the **symmetric fan** of eq. (24)'s (n − 2)-parameter family, the balls evenly spaced
//!   by δ ∈ [0, 2π/n] with `sin(nδ/2)/sin(δ/2) = b`, `φ_k = θ + π + (k − (n−1)/2)·δ`.
//!
//! # Residual whirl
//!
//! When the races cannot cancel the imbalance in every rotor row — a balancer off the plane of
//! the imbalance, or a flexible rotor with imbalance at several nodes — a state with no
//! vibration anywhere does not exist: the balls can only bring their own race centres to the
//! axis. The balanced state is then the spinning-frame equilibrium with the balls at rest
//! relative to the rotor and every race centre on the axis, the rest of the rotor whirling
//! ([`Balance::rotor`]): a linear saddle-point solve for the whirl and the loads, iterated on
//! the ball angles where the tilted-plane terms depend on them (`residual_whirl`).
//!
//! Angles are in [−π, π] (reduced by 2π only when outside). The ball sums
//! `Σ sin² φ, Σ cos² φ, Σ sin φ cos φ` ([`RaceBalance`]) are set analytically in the frame of θ
//! (symmetric members: `Σ sin φ cos φ = 0` exactly there) and turned by θ, so that the structural
//! zero roots and the structured characteristic polynomial are decided from exact values.

use std::f64::consts::PI;

use super::core::Model;
use super::races::CentreMap;
use crate::error::{AbbError, Result};

/// Relative width, in units of `f64::EPSILON`, within which `n m R = |P|` counts as the edge of
/// existence (all balls of a race together).
pub const EDGE_ULPS: f64 = 16.0;

/// How the balls of one race sit in the balanced state (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaceBalance {
    /// Number of balls of the race.
    pub n: usize,
    /// `b = |P| / (m R)`: the resultant the race supplies, in units of one ball's m R.
    pub load: f64,
    /// θ = arg(−P), rad: the direction of the imbalance the race cancels (0 if P = 0).
    pub direction: f64,
    /// The race is at the edge of existence (`b = n`: all balls together).
    pub edge: bool,
    /// Σ sin² φ_i of the race's balanced angles.
    pub s2: f64,
    /// Σ cos² φ_i.
    pub c2: f64,
    /// Σ sin φ_i cos φ_i.
    pub cs: f64,
    /// The ball directions all lie on one line (one ball; two opposite balls at P = 0; the edge).
    pub collinear: bool,
}

/// The balanced state of a model: every race's [`RaceBalance`] and all ball angles (race by race,
/// in the order of q).
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// Per race (with or without balls), in the model's race order.
    pub races: Vec<RaceBalance>,
    /// The ball angles φ*, rad, in the order of q (rotor coordinates excluded).
    pub phi: Vec<f64>,
    /// The rotor coordinates of the balanced state: 0 where the balls cancel the imbalance in
    /// every rotor row; else the residual whirl (spinning frame) with every race centre on the
    /// axis (module docs, "Residual whirl").
    pub rotor: Vec<f64>,
    /// The load L_k = −P_k each race cancels (kg·m in SI), per race.
    pub loads: Vec<[f64; 2]>,
}

/// The fan angle δ ∈ [0, 2π/n] with sin(nδ/2)/sin(δ/2) = b, for n ≥ 3 and 0 ≤ b ≤ n.
/// Safeguarded Newton inside a shrinking bracket, at most 200 iterations.
pub fn fan_angle(n: usize, b: f64) -> f64 {
    let nf = n as f64;
    if b >= nf {
        return 0.0;
    }
    if b <= 0.0 {
        return 2.0 * PI / nf;
    }
    // f(δ) = Σ_k cos((k − (n−1)/2) δ) − b, decreasing on [0, 2π/n]
    let f = |d: f64| -> (f64, f64) {
        let c = (nf - 1.0) / 2.0;
        let (mut v, mut dv) = (0.0, 0.0);
        for k in 0..n {
            let t = k as f64 - c;
            let (s, co) = (t * d).sin_cos();
            v += co;
            dv -= t * s;
        }
        (v - b, dv)
    };
    let (mut lo, mut hi) = (0.0, 2.0 * PI / nf);
    let mut d = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (v, dv) = f(d);
        if v == 0.0 {
            return d;
        }
        if v > 0.0 {
            lo = d;
        } else {
            hi = d;
        }
        let newton = d - v / dv;
        let next = if dv < 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - d).abs() <= 1e-16 * d.abs().max(1e-300) || hi - lo <= 4.0 * f64::EPSILON * hi {
            return next;
        }
        d = next;
    }
    d
}

/// `a` reduced into (−π, π] only when it lies outside [−π, π].
fn reduce(a: f64) -> f64 {
    if (-PI..=PI).contains(&a) {
        return a;
    }
    let mut w = a % (2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    } else if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// The resultant load L_k = −P_k (kg·m, the imbalance each race cancels) of every race where
/// the races can cancel the imbalance in every rotor row (module docs), `None` where they
/// cannot (then the balanced state has a residual whirl, [`residual_whirl`]).
fn race_loads(model: &Model) -> Result<Option<Vec<[f64; 2]>>> {
    let rotor = model.rotor();
    let nr = rotor.ndof();
    let races = model.races();
    let f2 = &model.imbalance().omega2;
    // each race alone on its node's translation at z = 0: the resultants are read off f2
    let direct = races.iter().enumerate().all(|(k, r)| {
        let t = rotor.nodes[r.node].translation;
        CentreMap::of(&rotor.nodes[r.node], r.axial)
            .offset
            .is_none()
            && races[..k]
                .iter()
                .all(|o| rotor.nodes[o.node].translation != t)
    });
    if direct {
        let mut used = vec![false; nr];
        let mut out = Vec::with_capacity(races.len());
        for r in races {
            let [u, v] = rotor.nodes[r.node].translation;
            used[u] = true;
            used[v] = true;
            out.push([f2[u], f2[v]]);
        }
        if f2.iter().zip(&used).any(|(f, u)| !u && *f != 0.0) {
            return Ok(None);
        }
        return Ok(Some(out));
    }
    let k = races.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(nr, 2 * k);
    for (j, race) in races.iter().enumerate() {
        let (tx, ty) = CentreMap::of(&rotor.nodes[race.node], race.axial).terms();
        for (row, c) in tx {
            a[(row, 2 * j)] += c;
        }
        for (row, c) in ty {
            a[(row, 2 * j + 1)] += c;
        }
    }
    let rhs = nalgebra::DVector::from_iterator(nr, f2.iter().copied());
    let fscale = f2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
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
            "the races' resultants are not determined by the imbalance (two races act alike): \
             the balanced state is not unique",
        ));
    }
    let sol = svd
        .solve(&rhs, 1e-14 * smax)
        .map_err(|e| AbbError::option("races", k, e.to_string()))?;
    let res = &a * &sol - &rhs;
    if fscale > 0.0 && res.amax() > 1e-10 * fscale {
        return Ok(None);
    }
    Ok(Some((0..k).map(|j| [sol[2 * j], sol[2 * j + 1]]).collect()))
}

impl Model {
    /// The balanced state's ball placement (module docs), for any number of races.
    ///
    /// # Errors
    /// [`AbbError::NoEquilibrium`] if the model has no balls, the races cannot cancel the
    /// imbalance in every rotor row, or a race's balls cannot supply its resultant (`n_balls`,
    /// `capacity` and `imbalance` of that race; for one ball also when m R ≠ |P|);
    /// [`AbbError::InvalidOption`] naming `races` if the resultants are not unique.
    pub fn balance(&self) -> Result<Balance> {
        if self.n_balls() == 0 {
            return Err(AbbError::NoEquilibrium {
                n_balls: 0,
                capacity: 0.0,
                imbalance: self
                    .imbalance()
                    .omega2
                    .iter()
                    .fold(0.0f64, |m, v| m.max(v.abs())),
            });
        }
        match race_loads(self)? {
            Some(loads) => {
                let mut out = self.place(&loads)?;
                out.rotor = vec![0.0; self.rotor_ndof()];
                Ok(out)
            }
            None => residual_whirl(self),
        }
    }

    /// Every race's balls placed for the loads `loads` (the fans of the module docs), the rotor
    /// part left empty.
    fn place(&self, loads: &[[f64; 2]]) -> Result<Balance> {
        let mut out = Balance {
            races: Vec::with_capacity(loads.len()),
            phi: Vec::with_capacity(self.n_balls()),
            rotor: Vec::new(),
            loads: loads.to_vec(),
        };
        for (race, l) in self.races().iter().zip(loads) {
            let n = race.n_balls;
            let nf = n as f64;
            let mr = race.ball_mass * race.radius;
            let p = l[0].hypot(l[1]);
            let none = AbbError::NoEquilibrium {
                n_balls: n,
                capacity: nf * mr,
                imbalance: p,
            };
            let edge = (nf * mr - p).abs() <= EDGE_ULPS * f64::EPSILON * p;
            if nf * mr < p && !edge {
                return Err(none);
            }
            let b = if edge { nf } else { p / mr };
            let theta = if l[0] == 0.0 && l[1] == 0.0 {
                0.0
            } else {
                l[1].atan2(l[0])
            };
            // angles ψ about θ (symmetric about θ + π) and their sums in the frame of θ
            let (s2, c2, collinear) = match n {
                0 => {
                    if p != 0.0 {
                        return Err(none);
                    }
                    (0.0, 0.0, false)
                }
                1 => {
                    if !edge {
                        return Err(none);
                    }
                    out.phi.push(reduce(theta + PI));
                    (0.0, 1.0, true)
                }
                2 => {
                    let a = if edge {
                        PI
                    } else {
                        (-b / 2.0).clamp(-1.0, 1.0).acos()
                    };
                    out.phi.push(reduce(theta + a));
                    out.phi.push(reduce(theta - a));
                    let ch = (b / 2.0).min(1.0);
                    (2.0 * (1.0 - ch * ch), 2.0 * ch * ch, edge || p == 0.0)
                }
                _ => {
                    let delta = if edge { 0.0 } else { fan_angle(n, b) };
                    let c = (nf - 1.0) / 2.0;
                    let mut s2 = 0.0;
                    for k in 0..n {
                        // t < 0: ψ = π − |t|; t > 0: ψ = −(π − |t|), so that mirrored balls
                        // have exactly opposite angles about θ
                        let t = (k as f64 - c) * delta;
                        let psi = if t == 0.0 {
                            PI
                        } else if t < 0.0 {
                            PI + t
                        } else {
                            -(PI - t)
                        };
                        if t != 0.0 {
                            s2 += t.sin().powi(2);
                        }
                        out.phi.push(reduce(theta + psi));
                    }
                    (s2, nf - s2, edge)
                }
            };
            let (s2, c2, cs) = if theta == 0.0 {
                (s2, c2, 0.0)
            } else {
                let (s, c) = theta.sin_cos();
                (
                    s2 * c * c + c2 * s * s,
                    c2 * c * c + s2 * s * s,
                    (c2 - s2) * s * c,
                )
            };
            out.races.push(RaceBalance {
                n,
                load: b,
                direction: theta,
                edge,
                s2,
                c2,
                cs,
                collinear,
            });
        }
        Ok(out)
    }

    /// The balanced state q* = (q_r*, φ*) (the rotor coordinates — 0 unless the balanced state
    /// has a residual whirl — then every ball angle in the order of q), with q̇* = 0; see
    /// [`Model::balance`].
    ///
    /// # Errors
    /// As [`Model::balance`].
    pub fn balanced_state(&self) -> Result<Vec<f64>> {
        let b = self.balance()?;
        let mut q = b.rotor;
        q.extend_from_slice(&b.phi);
        Ok(q)
    }

    /// How far the balls of `q` are from cancelling the imbalance: Σ over the races of
    /// |P_k(φ) − P_k*| (kg·m in SI), with P_k(φ) = m R Σ_i (cos φ_i, sin φ_i) the resultant the
    /// balls of race k supply at the angles of `q` and P_k* the one the balanced state needs
    /// (module docs); 0 at every balanced state, whatever member of a family the balls are in.
    /// Compare it with the capacity Σ n_k m_k R_k.
    ///
    /// # Errors
    /// As the resultant solve of [`Model::balance`] (not the per-race existence test: the
    /// misfit is defined whether or not the balls can reach P_k*); [`AbbError::InvalidOption`]
    /// naming `q` if it has the wrong length.
    pub fn ball_misfit(&self, q: &[f64]) -> Result<f64> {
        if q.len() != self.ndof() {
            return Err(AbbError::option(
                "q",
                format!("length {}", q.len()),
                format!("must have {} entries", self.ndof()),
            ));
        }
        let loads = match race_loads(self)? {
            Some(l) => l,
            None => self.balance()?.loads,
        };
        let mut sum = 0.0;
        let mut i = self.rotor_ndof();
        for (race, l) in self.races().iter().zip(&loads) {
            let mr = race.ball_mass * race.radius;
            let (mut sx, mut sy) = (0.0, 0.0);
            for phi in &q[i..i + race.n_balls] {
                let (s, c) = phi.sin_cos();
                sx += c;
                sy += s;
            }
            i += race.n_balls;
            // P* = −L: the misfit is |P(φ) + L|
            sum += (mr * sx + l[0]).hypot(mr * sy + l[1]);
        }
        Ok(sum)
    }

    /// The balls' capacity Σ_k n_k m_k R_k (kg·m in SI): the largest resultant they can supply.
    pub fn ball_capacity(&self) -> f64 {
        self.races()
            .iter()
            .map(|r| r.n_balls as f64 * r.ball_mass * r.radius)
            .sum()
    }
}

/// Picard iterations of [`residual_whirl`] at most, and their tolerance on the ball angles, rad.
const WHIRL_ITERATIONS: usize = 100;
const WHIRL_TOL: f64 = 1e-13;

/// The balanced state where the balls cannot cancel the imbalance in every rotor row (a balancer
/// off the plane of the imbalance, imbalance at several nodes of a flexible rotor): the
/// spinning-frame equilibrium with the balls at rest relative to the rotor and every race centre
/// on the axis, the rest of the rotor whirling (module docs, "Residual whirl").
///
/// At q̇ = 0 and constant spin the rotor rows are linear in the rotor coordinates at given ball
/// angles, `R_r = K_eff(φ) q_r − ω²(f2 − Σ_k J_k L_k)` (K_eff the rotor block of the model's
/// tangent: stiffness, frame kinematics, the balls' mass and tilted-plane terms), and the ball
/// rows vanish exactly when the race centres are on the axis, `J_kᵀ q_r = 0`. With `q_r = ω² y`
/// the saddle-point system
///
/// ```text
/// [ K_eff  J ] [y]   [f2]
/// [ Jᵀ     0 ] [L] = [0 ]
/// ```
///
/// gives the rotor's whirl and the loads L_k the races must cancel (it holds at ω = 0 too, the
/// static limit). K_eff depends on the ball angles only through the tilted-plane terms of races
/// on tilting nodes, so the balls are placed for the loads (the fans of the module docs) and the
/// system solved again until the angles change by less than 1e-13 rad (Picard; at most 100
/// iterations).
///
/// # Errors
/// [`AbbError::NoEquilibrium`] if a race's balls cannot supply its load; [`AbbError::InvalidOption`]
/// naming `races` if the system is singular (the rotor with its race centres held on the axis
/// resonates at this speed, or two races act alike); [`AbbError::Convergence`] if the iteration
/// does not settle.
fn residual_whirl(model: &Model) -> Result<Balance> {
    let nr = model.rotor_ndof();
    let d = model.ndof();
    let races = model.races();
    let k = races.len();
    let w = model.omega();
    let f2 = &model.imbalance().omega2;
    let mut jm = nalgebra::DMatrix::<f64>::zeros(nr, 2 * k);
    for (j, race) in races.iter().enumerate() {
        let (tx, ty) = CentreMap::of(&model.rotor().nodes[race.node], race.axial).terms();
        for (row, c) in tx {
            jm[(row, 2 * j)] += c;
        }
        for (row, c) in ty {
            jm[(row, 2 * j + 1)] += c;
        }
    }
    let n = nr + 2 * k;
    let mut rhs = nalgebra::DVector::<f64>::zeros(n);
    for i in 0..nr {
        rhs[i] = f2[i];
    }
    let zero = vec![0.0; d];
    let (mut dq, mut dqd) = (vec![0.0; d * d], vec![0.0; d * d]);
    // the first K_eff: every ball at angle 0 (the tilted-plane terms then use Σ over n balls at
    // one angle; the iteration moves them)
    let mut q = vec![0.0; d];
    let mut last: Option<Balance> = None;
    for _ in 0..WHIRL_ITERATIONS {
        model.tangents_at(w, &q, &zero, &zero, &mut dq, &mut dqd);
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        for i in 0..nr {
            for j in 0..nr {
                a[(i, j)] = dq[i * d + j];
            }
            for j in 0..2 * k {
                a[(i, nr + j)] = jm[(i, j)];
                a[(nr + j, i)] = jm[(i, j)];
            }
        }
        let scale = a.amax();
        let lu = a.lu();
        let sol = lu
            .solve(&rhs)
            .filter(|s| s.iter().all(|v| v.is_finite()) && lu.determinant().abs() > 0.0)
            .ok_or_else(|| {
                AbbError::option(
                    "races",
                    k,
                    format!(
                        "no balanced state at omega = {w:e}: the rotor with its race centres held on \
                         the axis is singular here (a resonance of the constrained rotor, or two races \
                         acting alike; matrix scale {scale:e})"
                    ),
                )
            })?;
        let loads: Vec<[f64; 2]> = (0..k)
            .map(|j| [sol[nr + 2 * j], sol[nr + 2 * j + 1]])
            .collect();
        let mut b = model.place(&loads)?;
        b.rotor = (0..nr).map(|i| w * w * sol[i]).collect();
        let converged = last.as_ref().is_some_and(|l| {
            l.phi
                .iter()
                .zip(&b.phi)
                .all(|(x, y)| (x - y).abs() <= WHIRL_TOL)
        });
        q[..nr].copy_from_slice(&b.rotor);
        q[nr..].copy_from_slice(&b.phi);
        if converged {
            return Ok(b);
        }
        last = Some(b);
    }
    Err(AbbError::Convergence {
        t: f64::NAN,
        h: f64::NAN,
        iterations: WHIRL_ITERATIONS,
        residual: f64::NAN,
        reason: "the balanced state with a residual whirl: the ball angles did not settle".into(),
    })
}

//! Ball friction (issue 24), the static part: the steady whirl with every ball held at rest
//! relative to the rotor, the torque that must hold each ball there against the normal load
//! that rolling resistance can use, and the stick set of a two-ball race over its ball-angle
//! plane with the exact corners of its dead band ([`stick`]), and the freeze speed below which
//! every configuration sticks ([`freeze`]).
//!
//! # The model solved
//!
//! Constant spin ω > 0; every ball at rest relative to the rotor at a given angle φ_i; the rotor
//! at rest in the spinning frame (a synchronous whirl in the stationary frame): q̇ = q̈ = 0 in the
//! model's own equations. The rotor rows `R_r(q_r; φ) = 0` are solved for the rotor coordinates
//! by Newton's method with the model's tangent (at fixed φ they are linear in q_r, apart from
//! nothing for a race without tilted-plane terms, so one step is exact up to round-off; a
//! race with them adds terms in the ball angles only). Ball i's row of the residual is then the
//! torque τ_i about the shaft (N·m) that must act on the ball to keep it at rest; for a race
//! whose centre sits at (X, Y) in the spinning frame
//!
//! ```text
//! τ_i = m R ω² (X sin φ_i − Y cos φ_i)        (+ the tilted-plane terms where the race has them)
//! N_i = m ω² (R + X cos φ_i + Y sin φ_i)      (the radial part of the ball's centripetal force)
//! ```
//!
//! Rolling resistance with static coefficient μ_s (dimensionless: the resisting tangential force
//! is μ_s N_i, the torque about the shaft μ_s N_i R) holds ball i while `|τ_i| ≤ μ_s N_i R`.
//! [`Held::ratio`] = `|τ_i| / (N_i R)` is the smallest μ_s that holds it. This is exact for the
//! model's equations (no small-whirl approximation) at constant spin; the models of abbsim have
//! no gravity, so at ω = 0 nothing loads the balls and the question is refused.
//!
//! For the Jeffcott rotor (mass M, stiffness k, non-rotating damping c, n balls of mass m)
//! the whirl is in closed form, `z = X + iY = ω² U / (k − (M + n m) ω² + i c ω)` with
//! `U = f2 + m R Σ e^{iφ_i}` the residual imbalance (kg·m), which the tests check.

pub mod dynamics;
pub mod freeze;
pub mod stick;

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::races::CentreMap;
use crate::model::{FrictionBall, Model, SpinState};

pub use dynamics::{BallEvent, EventKind, FrictionHost, Frictional, Hold};
pub use freeze::{FREEZE_SCAN, freeze_speed, max_ratio};
pub use stick::{
    Corner, StickGrid, Window, dead_band_corners, label_components, stick_grid,
    stick_grid_with_cancel,
};

/// Newton iterations at most for the held state (one is exact where the rotor rows are linear
/// in the rotor coordinates; a simplified Newton with a tangent from another configuration,
/// as the stick grid uses, converges linearly).
pub const HELD_MAX_ITER: usize = 40;

/// Convergence threshold of the held state: every rotor row's residual within this fraction of
/// the forcing's size `ω² (Σ|f2| + Σ_k n_k m_k (R_k + |centre_k|))`.
pub const HELD_REL_TOL: f64 = 1e-12;

/// The steady state with every ball held at rest relative to the rotor (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// The state q (rotor coordinates solved, m and rad in SI; then the ball angles as given),
    /// spinning frame, with q̇ = 0.
    pub q: Vec<f64>,
    /// Per ball (in the order of q): the torque about the shaft that must act on the ball to
    /// hold it at rest relative to the race, N·m (its row of the residual).
    pub torque: Vec<f64>,
    /// Per ball: its normal load on the race, N (`m ω² (R + X cos φ + Y sin φ)`).
    pub normal: Vec<f64>,
    /// Per ball: `|torque| / (normal · R)`, the smallest static friction coefficient that holds
    /// it (`+inf` where the normal load is not positive: a whirl larger than the race).
    pub ratio: Vec<f64>,
    /// Per race: the distance of its centre from the axis, m (the residual whirl there).
    pub whirl: Vec<f64>,
}

/// Scratch space and the rotor block's LU for repeated held-state solves on one model.
pub(crate) struct HeldSolver<'a> {
    model: &'a Model,
    omega: f64,
    nr: usize,
    q: Vec<f64>,
    zero: Vec<f64>,
    work: Vec<f64>,
    res: Vec<f64>,
    dq: Vec<f64>,
    dqd: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    have_lu: bool,
    /// The Newton step (nr values).
    step: Vec<f64>,
    /// Per race with balls: its centre map, first ball row, ball count, ball mass, radius and
    /// its index among the model's races.
    centres: Vec<(CentreMap, usize, usize, f64, f64, usize)>,
    force_base: f64,
}

impl<'a> HeldSolver<'a> {
    pub(crate) fn new(model: &'a Model) -> Result<HeldSolver<'a>> {
        model.refuse_anisotropic("the held state of balls held by friction")?;
        let omega = model.omega();
        if !(omega.is_finite() && omega > 0.0) {
            return Err(AbbError::option(
                "omega",
                omega,
                "must be finite and > 0 rad/s: at rest nothing loads the balls (the models have \
                 no gravity), so every configuration is trivially at rest",
            ));
        }
        if model.n_balls() == 0 {
            return Err(AbbError::option(
                "n_balls",
                0,
                "friction acts on balls: the model has none",
            ));
        }
        let (d, nr) = (model.ndof(), model.rotor_ndof());
        let rotor = model.rotor();
        let mut centres = Vec::new();
        let mut force_base: f64 = model.imbalance().omega2.iter().map(|v| v.abs()).sum();
        for (k, race) in model.races().iter().enumerate() {
            if race.n_balls == 0 {
                continue;
            }
            let first = model.first_ball(k).unwrap_or(nr);
            let map = CentreMap::of(&rotor.nodes[race.node], race.axial);
            centres.push((map, first, race.n_balls, race.ball_mass, race.radius, k));
            force_base += race.n_balls as f64 * race.ball_mass * race.radius;
        }
        Ok(HeldSolver {
            model,
            omega,
            nr,
            q: vec![0.0; d],
            zero: vec![0.0; d],
            work: vec![0.0; d * d],
            res: vec![0.0; d],
            dq: vec![0.0; d * d],
            dqd: vec![0.0; d * d],
            lu: vec![0.0; nr * nr],
            piv: vec![0; nr],
            have_lu: false,
            step: vec![0.0; nr],
            centres,
            force_base,
        })
    }

    /// The rotor block of the tangent at the current q into the LU.
    fn factor(&mut self) -> Result<()> {
        let (d, nr) = (self.model.ndof(), self.nr);
        self.model
            .tangents(&self.q, &self.zero, &self.zero, &mut self.dq, &mut self.dqd);
        for i in 0..nr {
            self.lu[i * nr..(i + 1) * nr].copy_from_slice(&self.dq[i * d..i * d + nr]);
        }
        if !lu_factor(&mut self.lu, nr, &mut self.piv) {
            return Err(AbbError::option(
                "omega",
                self.omega,
                "the steady whirl with the balls held is singular at this speed (a critical speed \
                 of the rotor with its balls and no damping)",
            ));
        }
        self.have_lu = true;
        Ok(())
    }

    fn centre_size(&self) -> f64 {
        self.centres
            .iter()
            .map(|(map, _, n, m, ..)| {
                let (x, y) = map.centre(|i| self.q[i]);
                *n as f64 * m * x.hypot(y)
            })
            .sum()
    }

    /// Solve the rotor rows at the ball angles `phi`, starting from the rotor coordinates left
    /// by the previous solve (simplified Newton with the kept LU; the exact tangent where that
    /// does not converge).
    pub(crate) fn solve(&mut self, phi: &[f64]) -> Result<()> {
        let nr = self.nr;
        self.q[nr..].copy_from_slice(phi);
        if !self.have_lu {
            self.factor()?;
        }
        let w2 = self.omega * self.omega;
        let mut refreshed = false;
        let mut last = f64::INFINITY;
        for it in 0..HELD_MAX_ITER {
            self.model.residual(
                &self.q,
                &self.zero,
                &self.zero,
                &mut self.work,
                &mut self.res,
            );
            let err = self.res[..nr].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let scale = w2 * (self.force_base + self.centre_size());
            if !err.is_finite() {
                break;
            }
            if err <= HELD_REL_TOL * scale {
                return Ok(());
            }
            // linear convergence too slow (the kept tangent is from far away): refresh it once
            if it >= 3 && err > 0.25 * last && !refreshed {
                self.factor()?;
                refreshed = true;
            }
            last = err;
            for (s, v) in self.step.iter_mut().zip(&self.res[..nr]) {
                *s = -v;
            }
            lu_solve(&self.lu, nr, &self.piv, &mut self.step);
            for (qi, s) in self.q[..nr].iter_mut().zip(&self.step) {
                *qi += s;
            }
        }
        Err(AbbError::Convergence {
            t: f64::NAN,
            h: f64::NAN,
            iterations: HELD_MAX_ITER,
            residual: last,
            reason: format!(
                "the steady whirl with the balls held did not converge at omega = {} rad/s",
                self.omega
            ),
        })
    }

    /// The worst ratio over every ball, the whirl of race `race_slot` (index among the races
    /// with balls) and the residual imbalance there, of the last solve.
    pub(crate) fn summary(&self, race_slot: usize) -> (f64, f64, f64) {
        let mut worst: f64 = 0.0;
        self.for_balls(|_, _, _, ratio| worst = worst.max(ratio));
        let (map, first, n, m, r, _) = self.centres[race_slot];
        let (x, y) = map.centre(|i| self.q[i]);
        let f2 = &self.model.imbalance().omega2;
        let (mut ux, mut uy) = (f2[map.u], f2[map.v]);
        for i in 0..n {
            let (s, c) = self.q[first + i].sin_cos();
            ux += m * r * c;
            uy += m * r * s;
        }
        (worst, x.hypot(y), ux.hypot(uy))
    }

    /// Ball `i` (index in q) of race slot `slot` after the last solve: torque / (normal · R),
    /// signed (the signed friction coefficient holding it needs).
    pub(crate) fn signed_ratio(&self, slot: usize, i: usize) -> f64 {
        self.res[i] / self.normal_torque(slot, i)
    }

    /// N R of ball `i` (index in q) of race slot `slot` in the held state: the model's one
    /// statement of the normal load ([`Model::normal_load_torque`]) at q̇ = q̈ = 0, which is
    /// `m ω² R (R + X cos φ + Y sin φ)`.
    fn normal_torque(&self, slot: usize, i: usize) -> f64 {
        let race = self.centres[slot].5;
        let b = FrictionBall {
            ball: 0,
            row: i,
            race,
            mu_static: 0.0,
            mu_kinetic: 0.0,
        };
        self.model.normal_load_torque(
            &b,
            SpinState::constant(self.omega),
            &self.q,
            &self.zero,
            &self.zero,
        )
    }

    /// Visit every ball: (index in q, torque, normal load, ratio).
    pub(crate) fn for_balls(&self, mut f: impl FnMut(usize, f64, f64, f64)) {
        for (slot, &(_, first, n, _, r, _)) in self.centres.iter().enumerate() {
            for i in first..first + n {
                let tau = self.res[i];
                let normal = self.normal_torque(slot, i) / r;
                let ratio = if normal > 0.0 {
                    tau.abs() / (normal * r)
                } else {
                    f64::INFINITY
                };
                f(i, tau, normal, ratio);
            }
        }
    }

    fn held(&self) -> Held {
        let mut out = Held {
            q: self.q.clone(),
            torque: Vec::new(),
            normal: Vec::new(),
            ratio: Vec::new(),
            whirl: Vec::new(),
        };
        self.for_balls(|_, t, n, r| {
            out.torque.push(t);
            out.normal.push(n);
            out.ratio.push(r);
        });
        out.whirl = self
            .centres
            .iter()
            .map(|(map, ..)| {
                let (x, y) = map.centre(|i| self.q[i]);
                x.hypot(y)
            })
            .collect();
        out
    }
}

/// The steady state of `model` at its spin speed with every ball held at rest relative to the
/// rotor at the angles `phi` (rad, spinning frame, every ball in the order of q): the rotor's
/// whirl, and per ball the torque that holds it, its normal load and the friction coefficient
/// that holding it needs (module docs).
///
/// # Errors
/// [`AbbError::InvalidOption`] for ω ≤ 0 or not finite, a model without balls, `phi` of the
/// wrong length or not finite, or a speed where the held whirl is singular (a critical speed
/// without damping); [`AbbError::Convergence`] if the rotor rows do not converge.
pub fn held(model: &Model, phi: &[f64]) -> Result<Held> {
    let mut s = HeldSolver::new(model)?;
    if phi.len() != model.n_balls() {
        return Err(AbbError::option(
            "phi",
            format!("length {}", phi.len()),
            format!("must give one angle per ball ({})", model.n_balls()),
        ));
    }
    if let Some((i, v)) = phi.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AbbError::option(
            format!("phi[{i}]"),
            v,
            "must be finite (rad)",
        ));
    }
    s.solve(phi)?;
    Ok(s.held())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Param, Params, RotorKind};

    /// The Jeffcott closed form of the module docs, at a configuration away from balance.
    #[test]
    fn analytic_jeffcott_held_whirl_torque_and_load() {
        let p = Params::paper()
            .with_rotor(RotorKind::Jeffcott)
            .with(Param::OmegaRatio, 2.5)
            .unwrap();
        let model = Model::new(&p);
        let phi = [2.0, -1.7];
        let h = held(&model, &phi).unwrap();
        let (mm, m, r, w) = (p.mass_rotor(), p.mass_ball(), p.radius(), p.omega());
        let k = 12.0 * p.ei() / p.length().powi(3);
        let f2 = &model.imbalance().omega2;
        let (ux, uy) = (
            f2[0] + m * r * (phi[0].cos() + phi[1].cos()),
            f2[1] + m * r * (phi[0].sin() + phi[1].sin()),
        );
        // z = w² U / (k − (M + 2m) w² + i c w)
        let (a, b) = (k - (mm + 2.0 * m) * w * w, p.c_t() * w);
        let den = a * a + b * b;
        let (x, y) = (
            w * w * (ux * a + uy * b) / den,
            w * w * (uy * a - ux * b) / den,
        );
        let size = x.hypot(y);
        assert!((h.q[0] - x).abs() <= 1e-12 * size, "{} vs {x}", h.q[0]);
        assert!((h.q[1] - y).abs() <= 1e-12 * size, "{} vs {y}", h.q[1]);
        for (i, &f) in phi.iter().enumerate() {
            let tau = m * r * w * w * (x * f.sin() - y * f.cos());
            let n = m * w * w * (r + x * f.cos() + y * f.sin());
            assert!((h.torque[i].abs() - tau.abs()).abs() <= 1e-10 * (m * r * w * w * size));
            assert!((h.normal[i] - n).abs() <= 1e-12 * n);
            assert!((h.ratio[i] - tau.abs() / (n * r)).abs() <= 1e-10 * h.ratio[i].max(1e-300));
        }
        assert!((h.whirl[0] - size).abs() <= 1e-12 * size);
    }

    /// At the balanced state nothing needs holding: every torque vanishes (to round-off), on
    /// the paper's rotor with its tilted-plane terms too.
    #[test]
    fn analytic_balanced_state_needs_no_friction() {
        for kind in [RotorKind::StodolaGreen, RotorKind::Jeffcott] {
            let p = Params::paper()
                .with_rotor(kind)
                .with(Param::OmegaRatio, 3.0)
                .unwrap();
            let model = Model::new(&p);
            let phi = model.balance().unwrap().phi;
            let h = held(&model, &phi).unwrap();
            assert!(
                h.ratio.iter().all(|r| *r < 1e-12),
                "{kind:?}: {:?}",
                h.ratio
            );
            assert!(h.whirl[0] < 1e-12 * p.radius());
        }
    }

    #[test]
    fn hostile_input_is_refused_by_name() {
        let p = Params::paper();
        let model = Model::new(&p);
        let e = held(&model, &[0.0]).unwrap_err().to_string();
        assert!(e.contains("`phi`") && e.contains("2"), "{e}");
        let e = held(&model, &[0.0, f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("`phi[1]`"), "{e}");
        let e = held(&model.with_omega(0.0), &[0.0, 1.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`omega`"), "{e}");
        let none = Model::new(&p.with(Param::NBalls, 0.0).unwrap());
        assert!(
            held(&none, &[])
                .unwrap_err()
                .to_string()
                .contains("n_balls")
        );
    }
}

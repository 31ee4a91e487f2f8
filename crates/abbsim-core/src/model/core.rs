//! [`Model`]: a rotor with its races, imbalance and nominal spin, checked and compiled for
//! evaluation (see the module docs of `crate::model` for the equations).

use super::fused;
use super::races::{Imbalance, Race};
use super::rotor::LinearRotor;
use super::structure::DiskOnShaft;
use super::tape::{Coef, Op, Parts, RaceEval, RowPlan, compile};
use crate::error::{AbbError, Result};
use crate::params::{MAX_BALLS, Params, RotorKind};

/// Largest number of races in one model (the assembly keeps per-race sums on the stack).
pub const MAX_RACES: usize = 8;

/// A rotor with its races, imbalance and nominal spin, ready to evaluate (see the module docs).
#[derive(Debug, Clone)]
pub struct Model {
    pub(super) rotor: LinearRotor,
    pub(super) races: Vec<Race>,
    pub(super) imbalance: Imbalance,
    pub(super) omega: f64,
    /// The parameter set of a built-in rotor this model was made from ([`Model::new`]): what
    /// [`Model::scaled`] rebuilds exactly in scaled units. Read by nothing else.
    pub(super) preset: Option<Params>,
    pub(super) nr: usize,
    pub(super) d: usize,
    pub(super) n_balls: usize,
    /// The rotor's mass matrix with the balls' translational mass (nr × nr).
    pub(super) mass_r: Vec<f64>,
    pub(super) ops: Vec<Op>,
    pub(super) fused: Option<fused::Fused>,
    pub(super) disk: Option<DiskOnShaft>,
    pub(super) ev: Vec<RaceEval>,
}

impl Model {
    /// A model from its parts: any [`LinearRotor`] (built-in or given as matrices), races on its
    /// nodes, an imbalance and the nominal spin speed `omega` (rad/s).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] / [`AbbError::Parameter`] naming the part that is invalid.
    pub fn from_parts(
        rotor: LinearRotor,
        races: Vec<Race>,
        imbalance: Imbalance,
        omega: f64,
    ) -> Result<Self> {
        Self::build(rotor, races, imbalance, omega, None)
    }

    /// [`Model::from_parts`], recording the parameter set of a built-in rotor (`preset`).
    pub(crate) fn build(
        rotor: LinearRotor,
        races: Vec<Race>,
        imbalance: Imbalance,
        omega: f64,
        preset: Option<Params>,
    ) -> Result<Self> {
        rotor.validate()?;
        let nr = rotor.ndof();
        if races.len() > MAX_RACES {
            return Err(AbbError::option(
                "races",
                races.len(),
                format!("at most {MAX_RACES} races"),
            ));
        }
        for (k, r) in races.iter().enumerate() {
            r.validate(&rotor, k)?;
        }
        let n_balls: usize = races.iter().map(|r| r.n_balls).sum();
        if n_balls > MAX_BALLS {
            return Err(AbbError::parameter(
                "n_balls",
                n_balls as f64,
                format!("at most {MAX_BALLS} balls in all"),
            ));
        }
        if imbalance.omega2.len() != nr || imbalance.omega_dot.len() != nr {
            return Err(AbbError::option(
                "imbalance",
                "(vectors)",
                format!("must have {nr} entries"),
            ));
        }
        if !omega.is_finite() {
            return Err(AbbError::parameter("omega", omega, "must be finite"));
        }
        let d = nr + n_balls;
        // mass matrix with the balls' translational mass: n m Jᵀ J
        let mut mass_r = rotor.mass.clone();
        let mut ev = Vec::with_capacity(races.len());
        let mut first = nr;
        for r in &races {
            let node = &rotor.nodes[r.node];
            let [u, v] = node.translation;
            let nm = r.n_balls as f64 * r.ball_mass;
            let z = r.axial;
            if r.n_balls > 0 {
                mass_r[u * nr + u] += nm;
                mass_r[v * nr + v] += nm;
                if let (true, Some([a, b])) = (z != 0.0, node.tilt) {
                    mass_r[u * nr + b] += z * nm;
                    mass_r[b * nr + u] += z * nm;
                    mass_r[b * nr + b] += z * z * nm;
                    mass_r[v * nr + a] -= z * nm;
                    mass_r[a * nr + v] -= z * nm;
                    mass_r[a * nr + a] += z * z * nm;
                }
            }
            let lumped = rotor.is_frame_pair(node.translation);
            let m = r.ball_mass;
            let rr = r.radius;
            ev.push(RaceEval {
                first,
                n: r.n_balls,
                u,
                v,
                tilt: node.tilt,
                tilt_terms: r.tilt_terms,
                z,
                kin: if !lumped {
                    2
                } else if z != 0.0 {
                    1
                } else {
                    0
                },
                m_r: m * rr,
                m_r2: m * rr * rr,
                nm,
                drag: r.drag,
            });
            first += r.n_balls;
        }
        let frame_of = |j: usize| -> Option<(usize, bool)> {
            rotor.frame_pairs.iter().find_map(|p| {
                if p[0] == j {
                    Some((p[1], true))
                } else if p[1] == j {
                    Some((p[0], false))
                } else {
                    None
                }
            })
        };
        let mut rows = Vec::with_capacity(nr);
        for i in 0..nr {
            let mut plan = RowPlan::default();
            for j in 0..nr {
                let mij = mass_r[i * nr + j];
                if let (Some((partner, is_u)), true) = (frame_of(j), mij != 0.0) {
                    plan.mk.push((j, mij, partner, is_u));
                }
                let c = rotor.damping_stationary[i * nr + j];
                if c != 0.0 {
                    let (partner, is_u, in_pair) = match frame_of(j) {
                        Some((p, u)) => (p, u, true),
                        None => (j, true, false),
                    };
                    plan.cs.push((j, c, partner, is_u, in_pair));
                }
            }
            for j in 0..nr {
                let (c0, c1) = (rotor.damping[i * nr + j], rotor.gyroscopic[i * nr + j]);
                let (k0, k1, k2) = (
                    rotor.stiffness[i * nr + j],
                    rotor.stiffness_omega[i * nr + j],
                    rotor.stiffness_omega2[i * nr + j],
                );
                let mut rr_ = Vec::new();
                for (k, e) in ev.iter().enumerate() {
                    if let (true, Some([a, b])) = (e.tilt_terms && e.n > 0, e.tilt) {
                        let slot = match (i == a, i == b, j == a, j == b) {
                            (true, _, true, _) => Some(0u8),
                            (true, _, _, true) => Some(1),
                            (_, true, true, _) => Some(2),
                            (_, true, _, true) => Some(3),
                            _ => None,
                        };
                        if let Some(s) = slot {
                            rr_.push((k, s));
                        }
                    }
                }
                let rotor_c = c0 != 0.0 || c1 != 0.0;
                if rotor_c || !rr_.is_empty() {
                    plan.rates.push(Coef {
                        col: j,
                        rotor: rotor_c,
                        c0,
                        c1,
                        c2: 0.0,
                        races: rr_.clone(),
                    });
                }
                let rotor_k = k0 != 0.0 || k1 != 0.0 || k2 != 0.0;
                if rotor_k || !rr_.is_empty() {
                    plan.disp.push(Coef {
                        col: j,
                        rotor: rotor_k,
                        c0: k0,
                        c1: k1,
                        c2: k2,
                        races: rr_,
                    });
                }
                let e = rotor.euler[i * nr + j];
                if e != 0.0 {
                    plan.euler.push((j, e));
                }
            }
            for (k, e) in ev.iter().enumerate() {
                if e.n == 0 {
                    continue;
                }
                if let (true, Some([a, b])) = (e.tilt_terms, e.tilt) {
                    if i == a {
                        plan.race_euler.push((k, 0));
                    } else if i == b {
                        plan.race_euler.push((k, 1));
                    }
                }
                if i == e.u {
                    plan.race_force.push((k, 0));
                }
                if i == e.v {
                    plan.race_force.push((k, 1));
                }
                if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                    if i == b {
                        plan.race_force.push((k, 2));
                    }
                    if i == a {
                        plan.race_force.push((k, 3));
                    }
                }
            }
            plan.f2 = imbalance.omega2[i];
            plan.f1 = imbalance.omega_dot[i];
            rows.push(plan);
        }
        Ok(Model {
            rotor,
            races,
            imbalance,
            omega,
            preset,
            nr,
            d,
            n_balls,
            mass_r,
            ops: compile(&rows),
            ev,
            fused: None,
            disk: None,
        })
        .map(|mut m| {
            let parts = Parts {
                rotor: &m.rotor,
                races: &m.races,
                imbalance: &m.imbalance,
                mass_r: &m.mass_r,
                ev: &m.ev,
            };
            (m.fused, m.disk) = (fused::Fused::detect(&parts), DiskOnShaft::detect(&parts));
            m
        })
    }

    /// Number of generalized coordinates (rotor coordinates + all balls).
    pub fn ndof(&self) -> usize {
        self.d
    }

    /// Number of rotor coordinates.
    pub fn rotor_ndof(&self) -> usize {
        self.nr
    }

    /// Number of balls in all races.
    pub fn n_balls(&self) -> usize {
        self.n_balls
    }

    /// Nominal (constant) spin speed ω, rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The rotor description.
    pub fn rotor(&self) -> &LinearRotor {
        &self.rotor
    }

    /// The built-in rotor this model was made from, if any (for names and messages; analyses
    /// never ask it).
    pub fn kind(&self) -> Option<RotorKind> {
        self.preset.map(|p| p.rotor())
    }

    /// The rotor's mass matrix with the balls' translational mass `n m JᵀJ` of every race
    /// (row-major `nr × nr`): the rotor block of the mass matrix at q = 0.
    pub fn mass_with_balls(&self) -> &[f64] {
        &self.mass_r
    }

    /// The races.
    pub fn races(&self) -> &[Race] {
        &self.races
    }

    /// The imbalance.
    pub fn imbalance(&self) -> &Imbalance {
        &self.imbalance
    }

    /// Index of the first ball angle of race `k` in q.
    pub fn first_ball(&self, k: usize) -> Option<usize> {
        self.ev.get(k).map(|e| e.first)
    }

    /// Whether evaluations take the fused path for the paper's structure (see `model/fused.rs`;
    /// bit-identical to the generic tape).
    pub fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// The same model evaluated by the generic tape only (for verification and benchmarks).
    pub fn generic(&self) -> Model {
        Model {
            fused: None,
            ..self.clone()
        }
    }

    /// A copy at another nominal spin speed.
    pub fn with_omega(&self, omega: f64) -> Model {
        Model {
            omega,
            ..self.clone()
        }
    }

    /// The disk-on-shaft structure of the module docs, if the model has it.
    pub fn disk_on_shaft(&self) -> Option<DiskOnShaft> {
        self.disk
    }

    /// Whether the model has no dissipation at all: no ball drag, no stationary or rotating
    /// damping and no circulatory (ω-proportional stiffness) terms. Its linearization about a
    /// balanced state is then conservative (gyroscopic), never asymptotically stable.
    pub fn is_conservative(&self) -> bool {
        let r = self.rotor();
        let zero = |m: &[f64]| m.iter().all(|v| *v == 0.0);
        self.races().iter().all(|race| race.drag == 0.0)
            && zero(&r.damping_stationary)
            && zero(&r.damping)
            && zero(&r.stiffness_omega)
    }
}

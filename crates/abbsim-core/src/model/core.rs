//! [`Model`]: a rotor with its races, imbalance and nominal spin, checked and compiled for
//! evaluation (see the module docs of `crate::model` for the equations).

pub mod aniso;

use super::fused;
use super::races::{CentreMap, Imbalance, Race};
use super::rotor::LinearRotor;
use super::structure::DiskOnShaft;
use std::sync::OnceLock;

use super::tape::{Op, Parts, RaceEval, compile, plan};
use crate::error::{AbbError, Result};
use crate::params::{MAX_BALLS, Params, RotorKind};

/// The compiled evaluation of a model: its tape and, where it has the pattern, the fused path.
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    pub(crate) ops: Vec<Op>,
    pub(crate) fused: Option<fused::Fused>,
}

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
    /// The tape and the fused path, compiled on the first evaluation ([`Model::compiled`]).
    pub(super) compiled: OnceLock<Compiled>,
    pub(super) disk: Option<DiskOnShaft>,
    pub(super) ev: Vec<RaceEval>,
    /// The anisotropic supports' terms, if the rotor has them (`model/aniso.rs`).
    pub(super) aniso: Option<std::sync::Arc<aniso::Aniso>>,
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
                map: CentreMap::of(node, z),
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
        let aniso = aniso::Aniso::of(&rotor).map(std::sync::Arc::new);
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
            ev,
            compiled: OnceLock::new(),
            disk: None,
            aniso,
        })
        .map(|mut m| {
            m.disk = DiskOnShaft::detect(&m.parts());
            m
        })
    }

    /// The parts the structure detectors and the tape compiler read.
    fn parts(&self) -> Parts<'_> {
        Parts {
            rotor: &self.rotor,
            races: &self.races,
            imbalance: &self.imbalance,
            mass_r: &self.mass_r,
            ev: &self.ev,
        }
    }

    /// The compiled evaluation: the rotor rows' tape and the fused path where the model has its
    /// pattern, built on the first evaluation (a model that is only described — e.g. the
    /// balanced state and structure of a map row's stability problem — never pays for it).
    #[inline]
    pub(super) fn compiled(&self) -> &Compiled {
        self.compiled.get_or_init(|| {
            let parts = self.parts();
            Compiled {
                ops: compile(&plan(&parts, self.nr)),
                // the fused path has no anisotropic supports
                fused: if self.aniso.is_some() {
                    None
                } else {
                    fused::Fused::detect(&parts)
                },
            }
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
        self.compiled().fused.is_some()
    }

    /// The same model evaluated by the generic tape only (for verification and benchmarks).
    pub fn generic(&self) -> Model {
        let ops = self.compiled().ops.clone();
        Model {
            compiled: OnceLock::from(Compiled { ops, fused: None }),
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

    /// A copy whose every race has the rolling-resistance coefficients `mu_static` ≥
    /// `mu_kinetic` ≥ 0 (dimensionless, [`Race::mu_static`]); (0, 0) removes friction. The
    /// equations of a model without friction are unchanged bit for bit.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming `races[k].mu_static` / `mu_kinetic` out of their domain.
    pub fn with_friction(&self, mu_static: f64, mu_kinetic: f64) -> Result<Model> {
        let mut m = self.clone();
        for (k, r) in m.races.iter_mut().enumerate() {
            r.mu_static = mu_static;
            r.mu_kinetic = mu_kinetic;
            r.validate(&m.rotor, k)?;
        }
        if let Some(p) = m.preset.as_mut() {
            p.set_friction(mu_static, mu_kinetic);
        }
        Ok(m)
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

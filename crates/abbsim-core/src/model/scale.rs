//! The model in scaled units: mass, length and time units in which its entries are of order one,
//! the problem the stability analyses and the equilibrium solvers work on (the SI entries of a
//! rotor span 1e-3 … 1e5).
//!
//! With units `m0` (kg), `l0` (m) and `t0 = 1/ω0` (s), a translation coordinate is measured in
//! `l0`, an angle in rad; writing `c_i` = `l0` for a translation and 1 for an angle, every row of
//! the residual is divided by `m0 l0² ω0² / c_i` (the energy unit over the coordinate's unit), so a
//! matrix entry coupling coordinates i and j is multiplied by `c_i c_j / (m0 l0² ω0^p)` with p = 2
//! for the stiffness, 1 for damping and ω-proportional stiffness, 0 for the mass, the gyroscopic
//! and ω²-stiffness and the Euler matrices (ω → ω/ω0, ω̇ → ω̇/ω0²); the imbalance vectors by
//! `c_i / (m0 l0²)`; a race's radius and axial offset by `1/l0`, its ball mass by `1/m0` and its
//! drag by `1/(m0 l0² ω0)`; polar inertias by `1/(m0 l0²)`. Eigenvalues of the scaled problem
//! are λ/ω0.
//!
//! A model built from a parameter set ([`Model::new`]) is rescaled exactly as its parameters
//! are: it is rebuilt from [`Params::nondimensional`] (units M, R, 1/ω0 of the paper), so that
//! every analysis of a built-in rotor performs the same floating-point operations as on the
//! scaled parameters (the paper's numbers are bit for bit those of the non-dimensional set). Any
//! other model is transformed entry by entry with the units of [`Scales::of`].

use super::Model;
use super::races::{Imbalance, Race};
use super::rotor::LinearRotor;
use crate::error::Result;
use crate::params::Params;

/// The units of a scaled model: mass `mass` (kg), length `length` (m) and time 1/`omega0` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Mass unit, kg.
    pub mass: f64,
    /// Length unit, m.
    pub length: f64,
    /// Frequency unit ω0, rad/s (the time unit is 1/ω0).
    pub omega0: f64,
}

impl Scales {
    /// No scaling (SI).
    pub const SI: Scales = Scales {
        mass: 1.0,
        length: 1.0,
        omega0: 1.0,
    };

    /// The units a model without a parameter set is scaled by: the length is the pitch radius
    /// of its first race with balls (of its first race, else 1 m); the mass is the rotor's
    /// translational mass (mass matrix diagonal) at that race's node (else the largest diagonal
    /// entry of the mass matrix over the nodes' translations, else 1 kg); ω0 is its lowest
    /// undamped natural frequency without balls at rest ([`Model::natural_frequencies`]), or
    /// 1 rad/s where that is not a positive finite number.
    pub fn of(model: &Model) -> Scales {
        let r = model.rotor();
        let nr = r.ndof();
        let race = model
            .races()
            .iter()
            .find(|k| k.n_balls > 0)
            .or(model.races().first());
        let length = race.map_or(1.0, |k| k.radius);
        let diag = |i: usize| r.mass[i * nr + i];
        let mass = race
            .map(|k| diag(r.nodes[k.node].translation[0]))
            .or_else(|| {
                r.nodes
                    .iter()
                    .map(|n| diag(n.translation[0]))
                    .reduce(f64::max)
            })
            .filter(|m| m.is_finite() && *m > 0.0)
            .unwrap_or(1.0);
        let omega0 = model
            .natural_frequencies()
            .ok()
            .and_then(|w| w.into_iter().find(|w| *w > 0.0))
            .filter(|w| w.is_finite())
            .unwrap_or(1.0);
        Scales {
            mass,
            length,
            omega0,
        }
    }

    /// The scales of a parameter set: M, R and ω0 (those of [`Params::nondimensional`]).
    pub fn of_params(p: &Params) -> Scales {
        Scales {
            mass: p.mass_rotor(),
            length: p.radius(),
            omega0: p.omega0(),
        }
    }
}

/// A model in scaled units with the units it is scaled by (module docs).
#[derive(Debug, Clone)]
pub struct Scaled {
    /// The model in scaled units (its ω is the SI model's ω/ω0).
    pub model: Model,
    /// The units.
    pub scales: Scales,
    /// Per coordinate of q, its unit: the length unit for a translation of the rotor, 1 for an
    /// angle (tilts, ball angles) or a coordinate of no node.
    pub coord_units: Vec<f64>,
}

impl Scaled {
    /// A quantity of coordinate `i` in SI from its scaled value.
    pub fn to_si(&self, i: usize, v: f64) -> f64 {
        v * self.coord_units[i]
    }
}

/// Per rotor coordinate, `l0` for a translation ([`LinearRotor::translation_coords`]), else 1.
/// The unit of each rotor coordinate, in a vector with room for `len` entries (the model's
/// coordinates: the caller appends the balls' units).
fn coord_units(rotor: &LinearRotor, l0: f64, len: usize) -> Vec<f64> {
    let mut units = Vec::with_capacity(len);
    units.extend(
        rotor
            .translation_coords()
            .into_iter()
            .map(|t| if t { l0 } else { 1.0 }),
    );
    units
}

impl Model {
    /// The units [`Model::scaled`] uses, without building the scaled model: for a model of a
    /// parameter set M, R, ω0 ([`Scales::of_params`]), else [`Scales::of`].
    pub fn scales(&self) -> Scales {
        match &self.preset {
            Some(p) => Scales::of_params(p),
            None => Scales::of(self),
        }
    }

    /// This model in scaled units (module docs): for a model of a parameter set the model of
    /// [`Params::nondimensional`], else every entry transformed with [`Scales::of`].
    pub fn scaled(&self) -> Scaled {
        if let Some(p) = &self.preset {
            return Model::scaled_preset(p);
        }
        let s = Scales::of(self);
        let mut units = coord_units(self.rotor(), s.length, self.ndof());
        units.resize(self.ndof(), 1.0);
        let model = match self.transformed(&s, &units) {
            Ok(m) => m,
            // a positive rescaling of a valid model is valid; checked by the unit tests
            Err(e) => unreachable!("rescaled model of a valid model: {e}"),
        };
        Scaled {
            model,
            scales: s,
            coord_units: units,
        }
    }

    /// The scaled model of the parameter set `p` without building its SI model:
    /// `Model::new(&p.nondimensional())` with the units M, R, 1/ω0.
    pub fn scaled_preset(p: &Params) -> Scaled {
        let model = Model::new(&p.nondimensional());
        let s = Scales::of_params(p);
        let mut units = coord_units(model.rotor(), s.length, model.ndof());
        units.resize(model.ndof(), 1.0);
        Scaled {
            model,
            scales: s,
            coord_units: units,
        }
    }

    fn transformed(&self, s: &Scales, c: &[f64]) -> Result<Model> {
        let r = self.rotor();
        let nr = r.ndof();
        let (m0, l0, w0) = (s.mass, s.length, s.omega0);
        let e0 = m0 * l0 * l0;
        let scale = |v: &[f64], p: i32| -> Vec<f64> {
            let f = e0 * w0.powi(p);
            (0..nr * nr)
                .map(|k| v[k] * c[k / nr] * c[k % nr] / f)
                .collect()
        };
        let rotor = LinearRotor {
            name: r.name.clone(),
            coords: r.coords.clone(),
            mass: scale(&r.mass, 0),
            frame_pairs: r.frame_pairs.clone(),
            damping_stationary: scale(&r.damping_stationary, 1),
            damping: scale(&r.damping, 1),
            gyroscopic: scale(&r.gyroscopic, 0),
            stiffness: scale(&r.stiffness, 2),
            stiffness_omega: scale(&r.stiffness_omega, 1),
            stiffness_omega2: scale(&r.stiffness_omega2, 0),
            euler: scale(&r.euler, 0),
            nodes: r.nodes.clone(),
            polar_inertia: r.polar_inertia.map(|j| j / e0),
            stiffness_aniso: if r.stiffness_aniso.is_empty() {
                vec![]
            } else {
                scale(&r.stiffness_aniso, 2)
            },
            damping_aniso: if r.damping_aniso.is_empty() {
                vec![]
            } else {
                scale(&r.damping_aniso, 1)
            },
        };
        let races: Vec<Race> = self
            .races()
            .iter()
            .map(|k| Race {
                axial: k.axial / l0,
                radius: k.radius / l0,
                ball_mass: k.ball_mass / m0,
                drag: k.drag / (e0 * w0),
                ..k.clone()
            })
            .collect();
        let imb = self.imbalance();
        let vec = |v: &[f64]| -> Vec<f64> { v.iter().zip(c).map(|(x, ci)| x * ci / e0).collect() };
        let imbalance = Imbalance {
            omega2: vec(&imb.omega2),
            omega_dot: vec(&imb.omega_dot),
            polar_inertia: imb.polar_inertia / e0,
        };
        Model::from_parts(rotor, races, imbalance, self.omega() / w0)
    }
}

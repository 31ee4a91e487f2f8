//! Ball races and the imbalance: what a model attaches to the rotor's nodes.

use serde::{Deserialize, Serialize};

use std::ops::{Add, Mul, Sub};

use super::rotor::{LinearRotor, Node};
use crate::error::{AbbError, Result};

/// A ball race on a node of the rotor: `n_balls` balls of mass `ball_mass` rolling at radius
/// `radius` in the plane at axial distance `axial` from the node, each with viscous drag
/// `drag` on its motion relative to the race (torque `drag · φ̇_i`).
///
/// The ball angles φ_i are measured in the spinning frame from the frame's x axis (for the
/// paper's rotor: from the direction of the mass centre). The equations are those of the
/// paper's eqs. (18)–(22) for every race: the in-plane terms always; the first-order terms of
/// balls in a tilted plane (`m R²` terms of eqs. 20–21) only if `tilt_terms` (which needs a node
/// that tilts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Race {
    /// Index of the node (in [`LinearRotor::nodes`]) that carries the race.
    pub node: usize,
    /// Axial distance of the race plane from the node, m (0 for the paper's disk). A non-zero
    /// offset needs a tilting node: the race centre moves by `(u + z·b, v − z·a)`.
    pub axial: f64,
    /// Pitch radius R, m.
    pub radius: f64,
    /// Mass of one ball m, kg.
    pub ball_mass: f64,
    /// Number of balls (0 is allowed: an empty race).
    pub n_balls: usize,
    /// Viscous drag of one ball D, N·m·s.
    pub drag: f64,
    /// Whether the first-order terms of balls in the tilted race plane are included.
    pub tilt_terms: bool,
    /// Static rolling-resistance coefficient μ_s of one ball (dimensionless: the rolling
    /// resistance's lever arm over the ball radius): a ball at rest relative to the race stays
    /// there while the torque that holds it is at most μ_s N R, N its normal load on the race
    /// (see [`crate::model::friction`]). 0 (the default): no friction.
    #[serde(default)]
    pub mu_static: f64,
    /// Kinetic rolling-resistance coefficient μ_k ≤ μ_s: a rolling ball feels the torque
    /// μ_k N R against its motion relative to the race. 0 (the default): no friction.
    #[serde(default)]
    pub mu_kinetic: f64,
}

pub use crate::params::MU_MAX;

impl Race {
    /// Whether the race's balls have friction (μ_s > 0 or μ_k > 0) and balls to feel it.
    pub fn has_friction(&self) -> bool {
        self.n_balls > 0 && (self.mu_static > 0.0 || self.mu_kinetic > 0.0)
    }

    /// Check the race against the rotor that carries it.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] / [`AbbError::InvalidOption`] naming the field.
    pub fn validate(&self, rotor: &LinearRotor, k: usize) -> Result<()> {
        let name = |f: &str| format!("races[{k}].{f}");
        let node = rotor.nodes.get(self.node).ok_or_else(|| {
            AbbError::option(
                name("node"),
                self.node,
                format!("rotor has {} nodes", rotor.nodes.len()),
            )
        })?;
        for (f, v, positive) in [
            ("radius", self.radius, true),
            ("ball_mass", self.ball_mass, true),
            ("drag", self.drag, false),
        ] {
            if !v.is_finite() || (positive && v <= 0.0) || (!positive && v < 0.0) {
                return Err(AbbError::parameter(
                    name(f),
                    v,
                    if positive {
                        "must be finite and > 0"
                    } else {
                        "must be finite and >= 0"
                    },
                ));
            }
        }
        crate::params::check_friction(&name(""), self.mu_static, self.mu_kinetic)?;
        if !self.axial.is_finite() {
            return Err(AbbError::parameter(
                name("axial"),
                self.axial,
                "must be finite",
            ));
        }
        if node.tilt.is_none() && (self.axial != 0.0 || self.tilt_terms) {
            return Err(AbbError::option(
                name("node"),
                &node.name,
                "does not tilt: a race there needs axial = 0 and tilt_terms = false",
            ));
        }
        let t = node.translation;
        let (a, b) = (
            rotor.frame_pairs.iter().any(|p| p.contains(&t[0])),
            rotor.frame_pairs.iter().any(|p| p.contains(&t[1])),
        );
        if (a || b) && !rotor.is_frame_pair(t) {
            return Err(AbbError::option(
                name("node"),
                &node.name,
                "translation must be a frame pair (u, v) or consist of coordinates in no frame pair",
            ));
        }
        Ok(())
    }
}

/// Where a race's centre is in the rotor coordinates: `X = u + z·b`, `Y = v − z·a` for a race at
/// axial offset z from its node (translation (u, v), small tilts a about x and b about y); the
/// terms in z only where the race is off the node's plane and the node tilts. The one statement
/// of the race kinematics: the assembly, its tangents, the balanced state's resultants, the
/// force scales of the equilibrium solver and the drive torque all read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreMap {
    /// The node's translation coordinates (u, v).
    pub u: usize,
    /// See `u`.
    pub v: usize,
    /// The node's tilt coordinates (a, b) and the offset z, where z ≠ 0 and the node tilts.
    pub offset: Option<([usize; 2], f64)>,
}

impl CentreMap {
    /// The map of a race at axial offset `z` on `node`.
    pub fn of(node: &Node, z: f64) -> CentreMap {
        let [u, v] = node.translation;
        CentreMap {
            u,
            v,
            offset: node.tilt.filter(|_| z != 0.0).map(|t| (t, z)),
        }
    }

    /// The centre (X, Y) of the coordinates `q` (any number type: values, rates, duals).
    #[inline]
    pub fn centre<T>(&self, q: impl Fn(usize) -> T) -> (T, T)
    where
        T: Copy + Add<Output = T> + Sub<Output = T>,
        f64: Mul<T, Output = T>,
    {
        let (mut x, mut y) = (q(self.u), q(self.v));
        if let Some(([a, b], z)) = self.offset {
            x = x + z * q(b);
            y = y - z * q(a);
        }
        (x, y)
    }

    /// X and Y as `[(coordinate, coefficient); 2]` each (the second term has coefficient 0 on
    /// the race plane): the rows of Jᵀ through which the centre's forces reach the rotor rows
    /// (u, v, b, a) ← (X, Y, z X, −z Y).
    pub fn terms(&self) -> ([(usize, f64); 2], [(usize, f64); 2]) {
        match self.offset {
            Some(([a, b], z)) => ([(self.u, 1.0), (b, z)], [(self.v, 1.0), (a, -z)]),
            None => (
                [(self.u, 1.0), (self.u, 0.0)],
                [(self.v, 1.0), (self.v, 0.0)],
            ),
        }
    }
}

/// The imbalance as forcing on the rotor rows: the residual gets `−(ω² f2 + ω̇ f1)`.
///
/// Built from physical imbalances with [`Imbalance::add_static`] (mass × eccentricity at a
/// phase, at a node's translation) and [`Imbalance::add_couple`] (a moment amplitude at a
/// phase, at a node's tilt pair).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Imbalance {
    /// Coefficient of ω² (length nr), N·s² (translation rows) or N·m·s² (tilt rows).
    pub omega2: Vec<f64>,
    /// Coefficient of ω̇ (length nr).
    pub omega_dot: Vec<f64>,
    /// The polar moment of inertia the imbalance adds about the spin axis, kg·m² (M ε² for a
    /// static imbalance ε of the mass M, (J_t − J_p) χ² for a principal axis tilted by χ): it
    /// enters only the drive torque (a constant inertia), not the equations of motion. Set by
    /// the built-in constructors; 0 from [`Imbalance::none`].
    #[serde(default)]
    pub polar_inertia: f64,
}

impl Imbalance {
    /// No imbalance on a rotor of `nr` coordinates.
    pub fn none(nr: usize) -> Self {
        Imbalance {
            omega2: vec![0.0; nr],
            omega_dot: vec![0.0; nr],
            polar_inertia: 0.0,
        }
    }

    /// Add a static imbalance `m_eps` = M·ε (kg·m) at `phase` (rad, from the spinning x axis
    /// towards y) on the translation of `node`: the mass centre sits at ε(cos β, sin β) in the
    /// spinning frame, so the residual gains `−ω² Mε (cos β, sin β) + ω̇ Mε (−sin β, cos β)`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if the node does not exist or a value is not finite.
    pub fn add_static(
        &mut self,
        rotor: &LinearRotor,
        node: usize,
        m_eps: f64,
        phase: f64,
    ) -> Result<()> {
        let t = node_of(rotor, node)?.translation;
        finite("imbalance.m_eps", m_eps)?;
        finite("imbalance.phase", phase)?;
        let (s, c) = if phase == 0.0 {
            (0.0, 1.0)
        } else {
            phase.sin_cos()
        };
        self.omega2[t[0]] += m_eps * c;
        self.omega2[t[1]] += m_eps * s;
        self.omega_dot[t[0]] += m_eps * s;
        self.omega_dot[t[1]] -= m_eps * c;
        Ok(())
    }

    /// Add a couple imbalance of moment amplitude `moment` (N·m·s², e.g. (J_p − J_t)·χ for a
    /// principal axis tilted by χ) at `phase` on the tilt pair (a, b) of `node`: the residual
    /// gains `−ω² moment (cos γ, sin γ) − ω̇ moment (sin γ, −cos γ)` in rows (a, b). The sign
    /// convention of `moment` is the rotor constructor's (documented there).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if the node does not tilt or a value is not finite.
    pub fn add_couple(
        &mut self,
        rotor: &LinearRotor,
        node: usize,
        moment: f64,
        phase: f64,
    ) -> Result<()> {
        let n = node_of(rotor, node)?;
        let t = n
            .tilt
            .ok_or_else(|| AbbError::option("imbalance.node", &n.name, "does not tilt"))?;
        finite("imbalance.moment", moment)?;
        finite("imbalance.phase", phase)?;
        let (s, c) = if phase == 0.0 {
            (0.0, 1.0)
        } else {
            phase.sin_cos()
        };
        self.omega2[t[0]] += moment * c;
        self.omega2[t[1]] += moment * s;
        self.omega_dot[t[0]] += moment * s;
        self.omega_dot[t[1]] -= moment * c;
        Ok(())
    }
}

fn node_of(rotor: &LinearRotor, node: usize) -> Result<&super::rotor::Node> {
    rotor.nodes.get(node).ok_or_else(|| {
        AbbError::option(
            "imbalance.node",
            node,
            format!("rotor has {} nodes", rotor.nodes.len()),
        )
    })
}

fn finite(name: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(AbbError::option(name, v, "must be finite"))
    }
}

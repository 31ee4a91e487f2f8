//! A machine of one's own: a rotor given by its stationary-frame matrices, ball balancers on any
//! of its nodes and imbalances at any nodes, at a spin speed — the user-facing description that
//! [`System::model`] turns into the [`Model`] every analysis takes (the door, as [`Model::new`]
//! is for a parameter set). The built-in rotors are presets of the same description
//! ([`System::from_params`]).
//!
//! Units SI: kg, m, s, rad; imbalances in kg·m (static, `me` = mass × eccentricity) and kg·m²
//! (couple, the product of inertia (J_t − J_p)·χ of a principal axis tilted by χ).
//!
//! # Named quantities
//!
//! [`System::get`] and [`System::with`] read and change one number by name — the axes of maps,
//! the parameters of continuation:
//!
//! | name | unit | what |
//! |---|---|---|
//! | `omega` | rad/s | the spin speed (≥ 0) |
//! | `balancers[k].ball_mass` | kg | mass of one ball (> 0) |
//! | `balancers[k].radius` | m | pitch radius of the race (> 0) |
//! | `balancers[k].drag` | N·m·s | viscous drag of one ball (≥ 0) |
//! | `balancers[k].n_balls` | – | number of balls (whole, 0 … 200) |
//! | `balancers[k].offset` | m | axial offset of the race plane from its node (finite; a node that tilts) |
//! | `imbalances[k].me` | kg·m | static imbalance (≥ 0) |
//! | `imbalances[k].phase` | rad | its phase from the spinning x axis (finite) |
//! | `imbalances[k].couple` | kg·m² | couple imbalance (≥ 0; a node that tilts) |
//! | `imbalances[k].couple_phase` | rad | the direction the principal axis tilts toward (finite) |
//! | `rotor.M`, `rotor.K`, `rotor.C`, `rotor.C_rot`, `rotor.G` | – | a scale factor on that matrix (> 0, or ≥ 0 for C, C_rot, G; 1 as given) |

use std::f64::consts::FRAC_PI_2;

#[cfg(feature = "io")]
pub mod io;

use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};
use crate::model::rotors::stationary::StationaryRotor;
use crate::model::rotors::{jeffcott, rigid_two_plane, stodola_green};
use crate::model::{
    DEGENERATE_DRAG, DEGENERATE_IMBALANCE, DEGENERATE_OMEGA, Imbalance as Forcing, Model,
    ModelFamily, Race, Scales, residual_omega_derivative,
};
use crate::params::{Domain, MAX_BALLS, Params, RotorKind};

mod rig;

/// A ball balancer: `n_balls` balls of mass `ball_mass` in a race of pitch radius `radius` on
/// node `node` of the rotor, in the plane at axial distance `offset` from the node (using the
/// node's tilt), each ball with viscous drag `drag` on its motion relative to the race.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Balancer {
    /// Index of the node in the rotor's node list.
    pub node: usize,
    /// Number of balls (0 … 200).
    pub n_balls: usize,
    /// Mass of one ball, kg.
    pub ball_mass: f64,
    /// Pitch radius, m.
    pub radius: f64,
    /// Viscous drag of one ball, N·m·s.
    pub drag: f64,
    /// Axial offset of the race plane from the node, m (0 unless the node tilts).
    pub offset: f64,
    /// Whether the first-order terms of balls in the tilted race plane are kept (`None`: where
    /// the node tilts; the rigid two-plane preset leaves them out, as the papers do).
    #[serde(default)]
    pub tilt_terms: Option<bool>,
    /// Static rolling-resistance coefficient μ_s of each ball (dimensionless, 0 … 1; 0: none;
    /// [`crate::model::friction`]).
    #[serde(default)]
    pub mu_static: f64,
    /// Kinetic rolling-resistance coefficient μ_k ≤ μ_s of each ball (dimensionless).
    #[serde(default)]
    pub mu_kinetic: f64,
}

/// An imbalance at node `node`: static `me` (kg·m) at `phase` (rad, from the spinning x axis
/// towards y) and, where the node tilts, couple `couple` (kg·m², (J_t − J_p)·χ for a principal
/// axis tilted by χ; signed: a negative couple tilts it toward `couple_phase` + π) with the axis
/// tilted toward `couple_phase`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Imbalance {
    /// Index of the node.
    pub node: usize,
    /// Static imbalance m·e, kg·m.
    pub me: f64,
    /// Its phase, rad.
    pub phase: f64,
    /// Couple imbalance, kg·m².
    #[serde(default)]
    pub couple: f64,
    /// The direction the principal axis tilts toward, rad.
    #[serde(default)]
    pub couple_phase: f64,
    /// The polar moment of inertia the imbalance adds about the spin axis, kg·m² (m e² for a
    /// mass m at radius e, (J_t − J_p) sin²χ for a tilted axis; ≥ 0): it enters only the drive
    /// torque (a constant inertia), not the equations of motion. 0 unless given.
    #[serde(default)]
    pub polar_inertia: f64,
}

/// A rotor with its balancers and imbalances at a spin speed (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct System {
    /// The rotor (stationary-frame matrices, checked).
    pub rotor: StationaryRotor,
    /// The balancers.
    pub balancers: Vec<Balancer>,
    /// The imbalances.
    pub imbalances: Vec<Imbalance>,
    /// Spin speed ω, rad/s.
    pub omega: f64,
    /// The scale factors of the named matrices (`rotor.M`, … of the module docs), 1 unless set.
    #[serde(default)]
    pub scales: MatrixScales,
}

/// Scale factors on the rotor's matrices (1 as given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MatrixScales {
    /// On M.
    pub mass: f64,
    /// On K.
    pub stiffness: f64,
    /// On C.
    pub damping: f64,
    /// On C_rot.
    pub damping_rotating: f64,
    /// On G.
    pub gyroscopic: f64,
}

impl Default for MatrixScales {
    fn default() -> Self {
        MatrixScales {
            mass: 1.0,
            stiffness: 1.0,
            damping: 1.0,
            damping_rotating: 1.0,
            gyroscopic: 1.0,
        }
    }
}

fn check(name: &str, v: f64, positive: bool) -> Result<()> {
    let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(AbbError::parameter(
            name,
            v,
            if positive {
                "must be finite and > 0"
            } else {
                "must be finite and >= 0"
            },
        ))
    }
}

fn finite(name: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(AbbError::parameter(name, v, "must be finite"))
    }
}

impl System {
    /// A checked system.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the field (`balancers[k].radius`, `imbalances[k].me`,
    /// `omega`, …) out of its domain; [`AbbError::InvalidOption`] for a node that does not exist
    /// or cannot carry what is asked of it (an offset or a couple on a node that does not tilt).
    pub fn new(
        rotor: StationaryRotor,
        balancers: Vec<Balancer>,
        imbalances: Vec<Imbalance>,
        omega: f64,
    ) -> Result<System> {
        let s = System {
            rotor,
            balancers,
            imbalances,
            omega,
            scales: MatrixScales::default(),
        };
        s.check()?;
        Ok(s)
    }

    fn check(&self) -> Result<()> {
        check("omega", self.omega, false)?;
        let nodes = &self.rotor.nodes;
        let node = |what: String, k: usize| -> Result<&crate::model::Node> {
            nodes.get(k).ok_or_else(|| {
                AbbError::option(
                    what,
                    k,
                    format!(
                        "the rotor has {} nodes (0 … {})",
                        nodes.len(),
                        nodes.len().saturating_sub(1)
                    ),
                )
            })
        };
        for (k, b) in self.balancers.iter().enumerate() {
            let nd = node(format!("balancers[{k}].node"), b.node)?;
            let f = |s: &str| format!("balancers[{k}].{s}");
            check(&f("ball_mass"), b.ball_mass, true)?;
            check(&f("radius"), b.radius, true)?;
            check(&f("drag"), b.drag, false)?;
            finite(&f("offset"), b.offset)?;
            crate::params::check_friction(&f(""), b.mu_static, b.mu_kinetic)?;
            if b.n_balls > MAX_BALLS {
                return Err(AbbError::parameter(
                    f("n_balls"),
                    b.n_balls as f64,
                    format!("must be an integer from 0 to {MAX_BALLS}"),
                ));
            }
            if nd.tilt.is_none() && (b.offset != 0.0 || b.tilt_terms == Some(true)) {
                return Err(AbbError::option(
                    f("offset"),
                    b.offset,
                    format!(
                        "node {} ({}) does not tilt: a race there must sit in its plane",
                        b.node, nd.name
                    ),
                ));
            }
        }
        let total: usize = self.balancers.iter().map(|b| b.n_balls).sum();
        if total > MAX_BALLS {
            return Err(AbbError::parameter(
                "n_balls",
                total as f64,
                format!("at most {MAX_BALLS} balls in all balancers"),
            ));
        }
        for (k, m) in self.imbalances.iter().enumerate() {
            let nd = node(format!("imbalances[{k}].node"), m.node)?;
            let f = |s: &str| format!("imbalances[{k}].{s}");
            check(&f("me"), m.me, false)?;
            finite(&f("phase"), m.phase)?;
            finite(&f("couple"), m.couple)?;
            finite(&f("couple_phase"), m.couple_phase)?;
            check(&f("polar_inertia"), m.polar_inertia, false)?;
            if nd.tilt.is_none() && m.couple != 0.0 {
                return Err(AbbError::option(
                    f("couple"),
                    m.couple,
                    format!(
                        "node {} ({}) does not tilt: it has no couple imbalance",
                        m.node, nd.name
                    ),
                ));
            }
        }
        let s = &self.scales;
        check("rotor.M", s.mass, true)?;
        check("rotor.K", s.stiffness, true)?;
        check("rotor.C", s.damping, false)?;
        check("rotor.C_rot", s.damping_rotating, false)?;
        check("rotor.G", s.gyroscopic, false)?;
        // the spinning-frame terms grow as omega and omega^2: refuse a speed at which they
        // overflow (else a solve far below reports a "singular" matrix full of infinities)
        let top = |v: &[f64], scale: f64| v.iter().fold(0.0f64, |a, x| a.max(x.abs())) * scale;
        let w = self.omega;
        let ball = self
            .balancers
            .iter()
            .map(|b| b.ball_mass * b.radius.max(b.radius * b.radius))
            .fold(0.0, f64::max);
        let unbalance = self
            .imbalances
            .iter()
            .map(|m| m.me.max(m.couple.abs()))
            .fold(0.0, f64::max);
        for (what, v) in [
            (
                "omega^2 times the largest entry of M",
                w * w * top(&self.rotor.mass, s.mass),
            ),
            (
                "omega times the largest entry of G",
                w * top(&self.rotor.gyroscopic, s.gyroscopic),
            ),
            ("omega^2 m R of a balancer", w * w * ball),
            ("omega^2 me of an imbalance", w * w * unbalance),
        ] {
            if !v.is_finite() {
                return Err(AbbError::parameter(
                    "omega",
                    w,
                    format!("is too large: {what} overflows"),
                ));
            }
        }
        Ok(())
    }

    /// The built-in rotor of `p` as a system: its stationary-frame matrices, its balancer(s)
    /// and imbalance, at its spin speed (the paper's rotor: one balancer on the disk; the rigid
    /// two-plane rotor: two at ±z without the tilted-plane terms, as the papers).
    ///
    /// # Errors
    /// Never for valid `p` (checked anyway).
    pub fn from_params(p: &Params) -> Result<System> {
        let me = p.mass_rotor() * p.eccentricity();
        let ball = |node: usize, n: usize, offset: f64, tilt_terms: Option<bool>| Balancer {
            node,
            n_balls: n,
            ball_mass: p.mass_ball(),
            radius: p.radius(),
            drag: p.drag(),
            offset,
            tilt_terms,
            mu_static: p.mu_static(),
            mu_kinetic: p.mu_kinetic(),
        };
        let (rotor, balancers, imbalances) = match p.rotor() {
            RotorKind::StodolaGreen => (
                stodola_green::stationary(p),
                vec![ball(0, p.n_balls(), 0.0, None)],
                vec![Imbalance {
                    node: 0,
                    me,
                    phase: 0.0,
                    couple: 0.0,
                    couple_phase: 0.0,
                    polar_inertia: me * p.eccentricity(),
                }],
            ),
            RotorKind::Jeffcott => (
                jeffcott::stationary(p),
                vec![ball(0, p.n_balls(), 0.0, None)],
                vec![Imbalance {
                    node: 0,
                    me,
                    phase: 0.0,
                    couple: 0.0,
                    couple_phase: 0.0,
                    polar_inertia: me * p.eccentricity(),
                }],
            ),
            RotorKind::RigidTwoPlane => {
                let z = p.race_ratio() * p.radius();
                let [n1, n2] = rigid_two_plane::balls_per_race(p);
                (
                    rigid_two_plane::stationary_of(p),
                    vec![ball(0, n1, z, Some(false)), ball(0, n2, -z, Some(false))],
                    vec![Imbalance {
                        node: 0,
                        me,
                        phase: p.imbalance_phase(),
                        couple: p.couple() * (p.j() - p.jz()),
                        couple_phase: 0.0,
                        polar_inertia: rigid_two_plane::imbalance(p, &rigid_two_plane::rotor(p))?
                            .polar_inertia,
                    }],
                )
            }
        };
        System::new(rotor, balancers, imbalances, p.omega())
    }

    /// The model of this system (the door to every analysis): the rotor in the spinning frame
    /// (with its matrix scales), a race per balancer, the imbalance forcing.
    ///
    /// # Errors
    /// Never for a checked system (the parts are validated anyway).
    pub fn model(&self) -> Result<Model> {
        let mut rotor = self.rotor.clone();
        let sc = &self.scales;
        for (v, f) in [
            (&mut rotor.mass, sc.mass),
            (&mut rotor.stiffness, sc.stiffness),
            (&mut rotor.damping, sc.damping),
            (&mut rotor.damping_rotating, sc.damping_rotating),
            (&mut rotor.gyroscopic, sc.gyroscopic),
        ] {
            if f != 1.0 {
                v.iter_mut().for_each(|x| *x *= f);
            }
        }
        let lr = rotor.to_spinning()?;
        let mut forcing = Forcing::none(lr.ndof());
        for m in &self.imbalances {
            if m.me != 0.0 {
                forcing.add_static(&lr, m.node, m.me, m.phase)?;
            }
            if m.couple != 0.0 {
                // the principal axis tilted toward γ: a rotation about the axis γ + π/2
                add_couple_toward(&mut forcing, &lr, m.node, m.couple, m.couple_phase)?;
            }
            forcing.polar_inertia += m.polar_inertia;
        }
        let races = self
            .balancers
            .iter()
            .map(|b| Race {
                node: b.node,
                axial: b.offset,
                radius: b.radius,
                ball_mass: b.ball_mass,
                n_balls: b.n_balls,
                drag: b.drag,
                tilt_terms: b.tilt_terms.unwrap_or(lr.nodes[b.node].tilt.is_some()),
                mu_static: b.mu_static,
                mu_kinetic: b.mu_kinetic,
            })
            .collect();
        Model::from_parts(lr, races, forcing, self.omega)
    }
}

/// A couple imbalance `u` (kg·m²) whose principal axis tilts toward `gamma` (rad): the residual
/// gains −ω² u (−sin γ, cos γ) in the node's tilt rows (a, b) (a tilt toward x is a rotation
/// about y, row b) and the matching ω̇ terms — [`Forcing::add_couple`] at the phase γ + π/2,
/// with the phase 0 exact.
fn add_couple_toward(
    f: &mut Forcing,
    lr: &crate::model::LinearRotor,
    node: usize,
    u: f64,
    gamma: f64,
) -> Result<()> {
    if gamma == 0.0 {
        let [a, b] = lr.nodes[node]
            .tilt
            .ok_or_else(|| AbbError::option("imbalance.node", node, "does not tilt"))?;
        f.omega2[b] += u;
        f.omega_dot[a] += u;
        return Ok(());
    }
    f.add_couple(lr, node, u, gamma + FRAC_PI_2)
}

/// A named quantity of a system (module docs), parsed from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `omega`.
    Omega,
    /// `balancers[k].<field>`.
    Balancer(usize, BalancerField),
    /// `imbalances[k].<field>`.
    Imbalance(usize, ImbalanceField),
    /// `rotor.<matrix>`: its scale factor.
    Matrix(MatrixName),
}

/// A field of a balancer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum BalancerField {
    BallMass,
    Radius,
    Drag,
    NBalls,
    Offset,
    MuStatic,
    MuKinetic,
}

/// A field of an imbalance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum ImbalanceField {
    Me,
    Phase,
    Couple,
    CouplePhase,
}

/// A matrix of the rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum MatrixName {
    M,
    K,
    C,
    CRot,
    G,
}

impl Quantity {
    /// Every name the table of the module docs accepts, for a system with `nb` balancers and
    /// `ni` imbalances.
    pub fn names(nb: usize, ni: usize) -> Vec<String> {
        let mut v = vec!["omega".to_string()];
        for k in 0..nb {
            for f in [
                "ball_mass",
                "radius",
                "drag",
                "n_balls",
                "offset",
                "mu_static",
                "mu_kinetic",
            ] {
                v.push(format!("balancers[{k}].{f}"));
            }
        }
        for k in 0..ni {
            for f in ["me", "phase", "couple", "couple_phase"] {
                v.push(format!("imbalances[{k}].{f}"));
            }
        }
        for m in ["M", "K", "C", "C_rot", "G"] {
            v.push(format!("rotor.{m}"));
        }
        v
    }

    /// The unit of the quantity, SI (`"1"` for a scale factor or a count).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Omega => "rad/s",
            Quantity::Balancer(_, f) => match f {
                BalancerField::BallMass => "kg",
                BalancerField::Radius | BalancerField::Offset => "m",
                BalancerField::Drag => "N m s",
                BalancerField::NBalls | BalancerField::MuStatic | BalancerField::MuKinetic => "1",
            },
            Quantity::Imbalance(_, f) => match f {
                ImbalanceField::Me => "kg m",
                ImbalanceField::Couple => "kg m^2",
                ImbalanceField::Phase | ImbalanceField::CouplePhase => "rad",
            },
            Quantity::Matrix(_) => "1",
        }
    }
}

fn unknown(name: &str, sys: &System) -> AbbError {
    AbbError::option(
        "quantity",
        name,
        format!(
            "unknown quantity of this system; known: {}",
            Quantity::names(sys.balancers.len(), sys.imbalances.len()).join(", ")
        ),
    )
}

impl System {
    /// The quantity named `name` (module docs).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `quantity` for an unknown name or an index beyond the
    /// system's balancers or imbalances (the message lists the known names).
    pub fn quantity(&self, name: &str) -> Result<Quantity> {
        let indexed = |prefix: &str| -> Option<(usize, &str)> {
            let rest = name.strip_prefix(prefix)?.strip_prefix('[')?;
            let (k, field) = rest.split_once("].")?;
            Some((k.parse().ok()?, field))
        };
        let q = if name == "omega" {
            Some(Quantity::Omega)
        } else if let Some((k, f)) = indexed("balancers") {
            let field = match f {
                "ball_mass" => Some(BalancerField::BallMass),
                "radius" => Some(BalancerField::Radius),
                "drag" => Some(BalancerField::Drag),
                "n_balls" => Some(BalancerField::NBalls),
                "offset" => Some(BalancerField::Offset),
                "mu_static" => Some(BalancerField::MuStatic),
                "mu_kinetic" => Some(BalancerField::MuKinetic),
                _ => None,
            };
            field
                .filter(|_| k < self.balancers.len())
                .map(|f| Quantity::Balancer(k, f))
        } else if let Some((k, f)) = indexed("imbalances") {
            let field = match f {
                "me" => Some(ImbalanceField::Me),
                "phase" => Some(ImbalanceField::Phase),
                "couple" => Some(ImbalanceField::Couple),
                "couple_phase" => Some(ImbalanceField::CouplePhase),
                _ => None,
            };
            field
                .filter(|_| k < self.imbalances.len())
                .map(|f| Quantity::Imbalance(k, f))
        } else {
            match name {
                "rotor.M" => Some(Quantity::Matrix(MatrixName::M)),
                "rotor.K" => Some(Quantity::Matrix(MatrixName::K)),
                "rotor.C" => Some(Quantity::Matrix(MatrixName::C)),
                "rotor.C_rot" => Some(Quantity::Matrix(MatrixName::CRot)),
                "rotor.G" => Some(Quantity::Matrix(MatrixName::G)),
                _ => None,
            }
        };
        q.ok_or_else(|| unknown(name, self))
    }

    /// The value of the quantity `q`.
    pub fn get(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Omega => self.omega,
            Quantity::Balancer(k, f) => {
                let b = &self.balancers[k];
                match f {
                    BalancerField::BallMass => b.ball_mass,
                    BalancerField::Radius => b.radius,
                    BalancerField::Drag => b.drag,
                    BalancerField::NBalls => b.n_balls as f64,
                    BalancerField::Offset => b.offset,
                    BalancerField::MuStatic => b.mu_static,
                    BalancerField::MuKinetic => b.mu_kinetic,
                }
            }
            Quantity::Imbalance(k, f) => {
                let m = &self.imbalances[k];
                match f {
                    ImbalanceField::Me => m.me,
                    ImbalanceField::Phase => m.phase,
                    ImbalanceField::Couple => m.couple,
                    ImbalanceField::CouplePhase => m.couple_phase,
                }
            }
            Quantity::Matrix(m) => {
                let s = &self.scales;
                match m {
                    MatrixName::M => s.mass,
                    MatrixName::K => s.stiffness,
                    MatrixName::C => s.damping,
                    MatrixName::CRot => s.damping_rotating,
                    MatrixName::G => s.gyroscopic,
                }
            }
        }
    }

    /// A copy with the quantity `q` set to `value`, checked.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the quantity if `value` is out of its domain (a ball count
    /// must be a whole number).
    pub fn with(&self, q: Quantity, value: f64) -> Result<System> {
        self.with_all(&[(q, value)])
    }

    /// A copy with every quantity of `changes` set (in order), checked once at the end: a
    /// combination that is valid only as a whole (e.g. lowering `mu_static` and `mu_kinetic`
    /// together) is accepted.
    ///
    /// # Errors
    /// As [`System::with`], for the combination.
    pub fn with_all(&self, changes: &[(Quantity, f64)]) -> Result<System> {
        let mut s = self.clone();
        for &(q, value) in changes {
            s.set_unchecked(q, value)?;
        }
        s.check()?;
        Ok(s)
    }

    /// Set one quantity without the whole-system check (a ball count is checked here, before
    /// its conversion).
    fn set_unchecked(&mut self, q: Quantity, value: f64) -> Result<()> {
        let s = self;
        match q {
            Quantity::Omega => s.omega = value,
            Quantity::Balancer(k, f) => {
                let b = &mut s.balancers[k];
                match f {
                    BalancerField::BallMass => b.ball_mass = value,
                    BalancerField::Radius => b.radius = value,
                    BalancerField::Drag => b.drag = value,
                    BalancerField::NBalls => {
                        // checked before the conversion, so the error names the value given
                        // (1e20 balls, not the 1.8e19 of a saturated cast)
                        if !(value.is_finite()
                            && value >= 0.0
                            && value.fract() == 0.0
                            && value <= MAX_BALLS as f64)
                        {
                            return Err(AbbError::parameter(
                                format!("balancers[{k}].n_balls"),
                                value,
                                format!("must be an integer from 0 to {MAX_BALLS}"),
                            ));
                        }
                        b.n_balls = value as usize;
                    }
                    BalancerField::Offset => b.offset = value,
                    BalancerField::MuStatic => b.mu_static = value,
                    BalancerField::MuKinetic => b.mu_kinetic = value,
                }
            }
            Quantity::Imbalance(k, f) => {
                let m = &mut s.imbalances[k];
                match f {
                    ImbalanceField::Me => m.me = value,
                    ImbalanceField::Phase => m.phase = value,
                    ImbalanceField::Couple => m.couple = value,
                    ImbalanceField::CouplePhase => m.couple_phase = value,
                }
            }
            Quantity::Matrix(m) => {
                let sc = &mut s.scales;
                match m {
                    MatrixName::M => sc.mass = value,
                    MatrixName::K => sc.stiffness = value,
                    MatrixName::C => sc.damping = value,
                    MatrixName::CRot => sc.damping_rotating = value,
                    MatrixName::G => sc.gyroscopic = value,
                }
            }
        }
        Ok(())
    }
}

impl Quantity {
    /// The quantity's name, as [`System::quantity`] reads it (`"balancers[0].drag"`, …).
    pub fn name(self) -> String {
        match self {
            Quantity::Omega => "omega".into(),
            Quantity::Balancer(k, f) => format!(
                "balancers[{k}].{}",
                match f {
                    BalancerField::BallMass => "ball_mass",
                    BalancerField::Radius => "radius",
                    BalancerField::Drag => "drag",
                    BalancerField::NBalls => "n_balls",
                    BalancerField::Offset => "offset",
                    BalancerField::MuStatic => "mu_static",
                    BalancerField::MuKinetic => "mu_kinetic",
                }
            ),
            Quantity::Imbalance(k, f) => format!(
                "imbalances[{k}].{}",
                match f {
                    ImbalanceField::Me => "me",
                    ImbalanceField::Phase => "phase",
                    ImbalanceField::Couple => "couple",
                    ImbalanceField::CouplePhase => "couple_phase",
                }
            ),
            Quantity::Matrix(m) => format!(
                "rotor.{}",
                match m {
                    MatrixName::M => "M",
                    MatrixName::K => "K",
                    MatrixName::C => "C",
                    MatrixName::CRot => "C_rot",
                    MatrixName::G => "G",
                }
            ),
        }
    }

    /// The quantity's domain (the table of the module docs).
    pub fn domain(self) -> Domain {
        match self {
            Quantity::Omega => Domain::NonNegative,
            Quantity::Balancer(_, f) => match f {
                BalancerField::BallMass | BalancerField::Radius => Domain::Positive,
                BalancerField::Drag | BalancerField::MuStatic | BalancerField::MuKinetic => {
                    Domain::NonNegative
                }
                BalancerField::NBalls => Domain::Count,
                BalancerField::Offset => Domain::Finite,
            },
            Quantity::Imbalance(_, f) => match f {
                ImbalanceField::Me => Domain::NonNegative,
                ImbalanceField::Phase | ImbalanceField::Couple | ImbalanceField::CouplePhase => {
                    Domain::Finite
                }
            },
            Quantity::Matrix(m) => match m {
                MatrixName::M | MatrixName::K => Domain::Positive,
                MatrixName::C | MatrixName::CRot | MatrixName::G => Domain::NonNegative,
            },
        }
    }
}

/// A system of one's own along one of its named continuous quantities (continuation, periodic
/// orbits and two-parameter curves, `crate::bifurcation`): the model at λ is
/// `self.with(q, λ)?.model()`; the scaled system's units are those of [`Scales::of`] (the
/// pitch radius of the first race with balls and the rotor's lowest natural frequency); ∂R/∂λ
/// is exact for `omega` ([`residual_omega_derivative`]) and a central difference
/// `(R(v + h) − R(v − h)) / 2h` otherwise, `h = 1e-6 · max(|v|, 1e-3 · scale)` (`scale` the
/// family's scale: the quantity's value in the system the family was made from, 1 where that is
/// 0 or for a matrix scale), one-sided where `v − h` (or `v + h`) leaves the domain.
impl ModelFamily for System {
    type Key = Quantity;

    fn value(&self, key: Quantity) -> f64 {
        self.get(key)
    }

    fn with_value(&self, key: Quantity, value: f64) -> Result<Self> {
        self.with(key, value)
    }

    fn to_model(&self) -> Result<Model> {
        self.model()
    }

    fn key_name(&self, key: Quantity) -> String {
        key.name()
    }

    fn domain(&self, key: Quantity) -> Domain {
        key.domain()
    }

    fn is_ratio(&self, key: Quantity) -> bool {
        matches!(key, Quantity::Matrix(_))
    }

    fn check_key(&self, key: Quantity) -> Result<()> {
        let name = key.name();
        let valid = match key {
            Quantity::Balancer(k, _) => k < self.balancers.len(),
            Quantity::Imbalance(k, _) => k < self.imbalances.len(),
            Quantity::Omega | Quantity::Matrix(_) => true,
        };
        if !valid {
            return Err(unknown(&name, self));
        }
        if let Quantity::Balancer(_, BalancerField::MuStatic | BalancerField::MuKinetic) = key {
            return Err(AbbError::option(
                "quantity",
                name,
                "friction is not a continuation parameter: with friction the balanced state is a set (the dead band), not a point to follow",
            ));
        }
        if let Quantity::Balancer(_, BalancerField::NBalls) = key {
            return Err(AbbError::option(
                "quantity",
                name,
                "a ball count is not a continuous quantity: continuation needs a continuous one",
            ));
        }
        Ok(())
    }

    fn units(&self, model: &Model) -> (f64, f64) {
        let s = Scales::of(model);
        (s.length, s.omega0)
    }

    fn residual_derivative(
        &self,
        model: &Model,
        key: Quantity,
        scale: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<Vec<f64>> {
        self.check_key(key)?;
        let d = model.ndof();
        for (name, v) in [("q", q), ("qdot", qd), ("qddot", qdd)] {
            if v.len() != d {
                return Err(AbbError::option(
                    name,
                    format!("length {}", v.len()),
                    format!("must have {d} entries"),
                ));
            }
        }
        if key == Quantity::Omega {
            return Ok(residual_omega_derivative(model, q, qd, qdd));
        }
        let v = self.get(key);
        let h = 1e-6 * v.abs().max(1e-3 * scale.abs()).max(f64::MIN_POSITIVE);
        let eval = |m: &Model| {
            let mut work = vec![0.0; d * d];
            let mut out = vec![0.0; d];
            m.residual(q, qd, qdd, &mut work, &mut out);
            out
        };
        let at = |x: f64| self.with(key, x).and_then(|s| s.model());
        let (a, b, span) = match (at(v + h), at(v - h)) {
            (Ok(mp), Ok(mm)) => (eval(&mp), eval(&mm), 2.0 * h),
            (Ok(mp), Err(_)) => (eval(&mp), eval(model), h),
            (Err(_), Ok(mm)) => (eval(model), eval(&mm), h),
            (Err(e), Err(_)) => return Err(e),
        };
        Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / span).collect())
    }

    fn degenerate(
        &self,
        key: Quantity,
        value: f64,
        balanced_families: bool,
    ) -> Option<&'static str> {
        if value != 0.0 {
            return None;
        }
        match key {
            Quantity::Omega => Some(DEGENERATE_OMEGA),
            // the last imbalance going to zero leaves an axisymmetric machine
            Quantity::Imbalance(k, ImbalanceField::Me) => {
                let others = self
                    .imbalances
                    .iter()
                    .enumerate()
                    .any(|(j, m)| m.couple != 0.0 || (j != k && m.me != 0.0));
                (!others).then_some(DEGENERATE_IMBALANCE)
            }
            Quantity::Balancer(_, BalancerField::Drag) if balanced_families => {
                Some(DEGENERATE_DRAG)
            }
            _ => None,
        }
    }
}

/// The FE beam rotor with a balancer (here: the model layer does not know systems).
impl crate::model::rotors::fe_beam::FeBeam {
    /// The rotor with one balancer of `n_balls` balls on the disk node (in its plane) and a
    /// static imbalance `me` (kg·m) on the disk, at the spin speed `omega` (rad/s): ball mass
    /// 50 g on a pitch radius of 150 mm, drag 3·10⁻³ N·m·s per ball.
    ///
    /// # Errors
    /// Those of [`FeBeam::rotor`](crate::model::rotors::fe_beam::FeBeam::rotor) and [`System::new`].
    pub fn system(&self, n_balls: usize, me: f64, omega: f64) -> Result<System> {
        let balancer = Balancer {
            node: self.disk_node,
            n_balls,
            ball_mass: 0.05,
            radius: 0.15,
            drag: 3e-3,
            offset: 0.0,
            tilt_terms: None,
            mu_static: 0.0,
            mu_kinetic: 0.0,
        };
        let imbalance = Imbalance {
            node: self.disk_node,
            me,
            phase: 0.0,
            couple: 0.0,
            couple_phase: 0.0,
            polar_inertia: 0.0,
        };
        System::new(self.rotor()?, vec![balancer], vec![imbalance], omega)
    }
}

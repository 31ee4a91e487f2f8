//! `"jeffcott"`: the paper's shaft and disk with the disk kept parallel (α = β ≡ 0): a point
//! mass M on a spring k = 12EI/L³ with translational damping c_t, one ball race on it. Rotor
//! coordinates (x, y) in the spinning frame; ω0 = √(12EI/(ML³)) as for the paper's rotor.
//!
//! As rotor matrices: `M = diag(M, M)`, frame pair (x, y), `C_s = diag(c_t, c_t)`,
//! `K0 = diag(k, k)`, nothing else (J, J_z, c_r play no part). The race has no tilted-plane
//! terms. These are exactly the paper's x, y, φ rows at α = β = 0 (and untruncated: the
//! Lagrangian restricted to α = β = 0 is quadratic, docs/spin-euler-terms.md).

use super::stationary::StationaryRotor;
use crate::error::Result;
use crate::model::core::Model;
use crate::model::races::{Imbalance, Race};
use crate::model::rotor::{LinearRotor, Node};
use crate::params::Params;
use crate::params::RotorKind;

/// The Jeffcott rotor as stationary-frame matrices: `M = diag(M, M)`, `K = k I`, `C = c_t I`
/// (absolute velocities), one node without tilt; its polar inertia J_z (the disk spins).
pub fn stationary(p: &Params) -> StationaryRotor {
    let l = p.length();
    let k = 12.0 * p.ei() / (l * l * l);
    let mm = p.mass_rotor();
    let mut r = StationaryRotor {
        coords: ["x", "y"].into_iter().map(String::from).collect(),
        mass: vec![mm, 0.0, 0.0, mm],
        stiffness: vec![k, 0.0, 0.0, k],
        damping: vec![p.c_t(), 0.0, 0.0, p.c_t()],
        damping_rotating: vec![0.0; 4],
        gyroscopic: vec![0.0; 4],
        nodes: vec![Node {
            name: "disk".into(),
            translation: [0, 1],
            tilt: None,
        }],
        polar_inertia: Some(p.jz()),
    };
    super::stationary::apply_anisotropy(&mut r, p.anisotropy());
    r
}

/// The Jeffcott rotor of `p`: [`stationary`] in the spinning frame.
pub fn rotor(p: &Params) -> LinearRotor {
    super::stodola_green::spinning(stationary(p), RotorKind::Jeffcott)
}

/// The race of `p` on the Jeffcott disk (no tilted-plane terms).
pub fn race(p: &Params) -> Race {
    Race {
        node: 0,
        axial: 0.0,
        radius: p.radius(),
        ball_mass: p.mass_ball(),
        n_balls: p.n_balls(),
        drag: p.drag(),
        tilt_terms: false,
        mu_static: p.mu_static(),
        mu_kinetic: p.mu_kinetic(),
    }
}

/// The Jeffcott model of `p`.
///
/// # Errors
/// Never for valid `p`.
pub fn model(p: &Params) -> Result<Model> {
    let r = rotor(p);
    let mut imb = Imbalance::none(2);
    imb.add_static(&r, 0, p.mass_rotor() * p.eccentricity(), 0.0)?;
    imb.polar_inertia = p.mass_rotor() * p.eccentricity() * p.eccentricity();
    Model::build(r, vec![race(p)], imb, p.omega(), Some(*p))
}

/// The Jeffcott rotor of `p` (hand-written spinning-frame matrices; kept to check
/// [`stationary`]'s conversion bit for bit).
#[cfg(test)]
pub(crate) fn rotor_reference(p: &Params) -> LinearRotor {
    let l = p.length();
    let k = 12.0 * p.ei() / (l * l * l);
    let mm = p.mass_rotor();
    let z = vec![0.0; 4];
    LinearRotor {
        name: RotorKind::Jeffcott.name().into(),
        coords: ["x", "y"].into_iter().map(String::from).collect(),
        mass: vec![mm, 0.0, 0.0, mm],
        frame_pairs: vec![[0, 1]],
        damping_stationary: vec![p.c_t(), 0.0, 0.0, p.c_t()],
        damping: z.clone(),
        gyroscopic: z.clone(),
        stiffness: vec![k, 0.0, 0.0, k],
        stiffness_omega: z.clone(),
        stiffness_omega2: z.clone(),
        euler: z,
        nodes: vec![Node {
            name: "disk".into(),
            translation: [0, 1],
            tilt: None,
        }],
        polar_inertia: Some(p.jz()),
        stiffness_aniso: vec![],
        damping_aniso: vec![],
    }
}

//! `"stodola-green"`: the paper's rotor (Chung & Jang), a massless flexible shaft of length L
//! and bending stiffness EI with a rigid disk (mass M, inertias J, J_z) that translates (x, y)
//! and tilts (α, β), one ball race on the disk. Rotor coordinates (x, y, α, β).
//!
//! As rotor matrices (spinning frame, see [`crate::model::rotor`]): `M = diag(M, M, J, J)`, frame pair
//! (x, y), `C_s = diag(c_t, c_t, 0, 0)`, `C0 = diag(0, 0, c_r, c_r)`,
//! `C1 = (J_z − 2J)·[[0, 1], [−1, 0]]` on (α, β), `K0 = [[k, 0, 0, −k_c], [0, k, k_c, 0],
//! [0, k_c, k_r, 0], [−k_c, 0, 0, k_r]]` with k = 12EI/L³, k_c = 6EI/L², k_r = 4EI/L,
//! `K2 = diag(0, 0, J_z − J, J_z − J)`, `E = C1/2`: J_z/2 − J at (α, β) and J − J_z/2 at (β, α)
//! (the disk's Euler terms of the spin derivation with the spin angle prescribed in its
//! rotation-invariant form (B), docs/spin-euler-terms.md: T ⊃ ½J_z ω(α̇β − β̇α); the literal
//! Euler-angle form (A), T ⊃ J_z ω α̇β, would add (J_z/2)[[0, 1], [1, 0]] and depend on where
//! the spinning x axis points). The race: radius R, n balls of mass m, drag D, on the disk
//! (axial offset 0) with the tilted-plane terms. Static imbalance M·ε at phase 0.

use super::stationary::StationaryRotor;
use crate::error::Result;
use crate::model::core::Model;
use crate::model::races::{Imbalance, Race};
use crate::model::rotor::{LinearRotor, Node};
use crate::params::Params;
use crate::params::RotorKind;

/// The paper's rotor as stationary-frame matrices (the form a finite-element code gives): the
/// disk's `M = diag(M, M, J, J)`, the shaft's `K = [[k, 0, 0, −k_c], [0, k, k_c, 0],
/// [0, k_c, k_r, 0], [−k_c, 0, 0, k_r]]`, the translational damping `C = diag(c_t, c_t, 0, 0)` on
/// absolute velocities, the rotational damping `C_rot = diag(0, 0, c_r, c_r)` rotating with the
/// shaft, the disk's gyroscopic `G = J_z [[0, 1], [−1, 0]]` on (α, β), one node (the disk).
pub fn stationary(p: &Params) -> StationaryRotor {
    let (l, ei) = (p.length(), p.ei());
    let k = 12.0 * ei / (l * l * l);
    let kc = 6.0 * ei / (l * l);
    let kr = 4.0 * ei / l;
    let (j, jz, mm) = (p.j(), p.jz(), p.mass_rotor());
    let z = vec![0.0; 16];
    let mut mass = z.clone();
    mass[0] = mm;
    mass[5] = mm;
    mass[10] = j;
    mass[15] = j;
    let mut c = z.clone();
    c[0] = p.c_t();
    c[5] = p.c_t();
    let mut c_rot = z.clone();
    c_rot[10] = p.c_r();
    c_rot[15] = p.c_r();
    let mut g = z;
    g[11] = jz;
    g[14] = -jz;
    let k0 = vec![
        k, 0.0, 0.0, -kc, 0.0, k, kc, 0.0, 0.0, kc, kr, 0.0, -kc, 0.0, 0.0, kr,
    ];
    let mut r = StationaryRotor {
        coords: ["x", "y", "alpha", "beta"]
            .into_iter()
            .map(String::from)
            .collect(),
        mass,
        stiffness: k0,
        damping: c,
        damping_rotating: c_rot,
        gyroscopic: g,
        nodes: vec![Node {
            name: "disk".into(),
            translation: [0, 1],
            tilt: Some([2, 3]),
        }],
        polar_inertia: Some(jz),
    };
    super::stationary::apply_anisotropy(&mut r, p.anisotropy());
    r
}

/// The paper's model of `p`.
///
/// # Errors
/// Never for valid `p` (the parts are checked anyway).
pub fn model(p: &Params) -> Result<Model> {
    let r = rotor(p);
    let race = Race {
        node: 0,
        axial: 0.0,
        radius: p.radius(),
        ball_mass: p.mass_ball(),
        n_balls: p.n_balls(),
        drag: p.drag(),
        tilt_terms: true,
        mu_static: p.mu_static(),
        mu_kinetic: p.mu_kinetic(),
    };
    let mut imb = Imbalance::none(4);
    imb.add_static(&r, 0, p.mass_rotor() * p.eccentricity(), 0.0)?;
    imb.polar_inertia = p.mass_rotor() * p.eccentricity() * p.eccentricity();
    Model::build(r, vec![race], imb, p.omega(), Some(*p))
}

/// The rotor part of the paper's model: [`stationary`] in the spinning frame.
pub fn rotor(p: &Params) -> LinearRotor {
    spinning(stationary(p), RotorKind::StodolaGreen)
}

/// `r` in the spinning frame with the built-in rotor's name.
/// (The built-in rotors are valid by construction, checked by the unit tests; the model's
/// constructor validates the result.)
pub(super) fn spinning(r: StationaryRotor, kind: RotorKind) -> LinearRotor {
    r.into_spinning_named(kind.name())
}

/// The rotor part of the paper's model (hand-written spinning-frame matrices; kept to check
/// [`stationary`]'s conversion bit for bit).
#[cfg(test)]
pub(crate) fn rotor_reference(p: &Params) -> LinearRotor {
    let (l, ei) = (p.length(), p.ei());
    let k = 12.0 * ei / (l * l * l);
    let kc = 6.0 * ei / (l * l);
    let kr = 4.0 * ei / l;
    let (j, jz, mm) = (p.j(), p.jz(), p.mass_rotor());
    let z = vec![0.0; 16];
    let mut mass = z.clone();
    mass[0] = mm;
    mass[5] = mm;
    mass[10] = j;
    mass[15] = j;
    let mut cs = z.clone();
    cs[0] = p.c_t();
    cs[5] = p.c_t();
    let mut c0 = z.clone();
    c0[10] = p.c_r();
    c0[15] = p.c_r();
    let mut c1 = z.clone();
    c1[11] = jz - 2.0 * j;
    c1[14] = -(jz - 2.0 * j);
    let k0 = vec![
        k, 0.0, 0.0, -kc, 0.0, k, kc, 0.0, 0.0, kc, kr, 0.0, -kc, 0.0, 0.0, kr,
    ];
    let mut k2 = z.clone();
    k2[10] = jz - j;
    k2[15] = jz - j;
    // Euler terms of the prescribed spin angle in its rotation-invariant form (B): E = C1/2
    let mut e = z.clone();
    e[11] = 0.5 * jz - j;
    e[14] = j - 0.5 * jz;
    LinearRotor {
        name: RotorKind::StodolaGreen.name().into(),
        coords: ["x", "y", "alpha", "beta"]
            .into_iter()
            .map(String::from)
            .collect(),
        mass,
        frame_pairs: vec![[0, 1]],
        damping_stationary: cs,
        damping: c0,
        gyroscopic: c1,
        stiffness: k0,
        stiffness_omega: z.clone(),
        stiffness_omega2: k2,
        euler: e,
        nodes: vec![Node {
            name: "disk".into(),
            translation: [0, 1],
            tilt: Some([2, 3]),
        }],
        polar_inertia: Some(jz),
        stiffness_aniso: vec![],
        damping_aniso: vec![],
    }
}

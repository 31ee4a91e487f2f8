//! Rotors given directly by their spinning-frame matrices (e.g. reduced from a finite-element
//! model): [`LinearRotor::from_matrices`]. This module shows the construction on the Jeffcott
//! rotor, whose spinning-frame matrices are written out here with every Coriolis, centripetal,
//! circulatory and Euler term explicit (no frame pairs), so the model evaluates them by the
//! generic matrix path instead of the built-in frame kinematics.

use super::jeffcott;
use crate::error::Result;
use crate::model::core::Model;
use crate::model::races::Imbalance;
use crate::model::rotor::{LinearRotor, Node};
use crate::params::Params;

/// The Jeffcott rotor of `p` as spinning-frame matrices:
/// `M = diag(M, M)`, `C0 = c_t I`, `C1 = [[0, −2M], [2M, 0]]`, `K0 = k I`,
/// `K1 = [[0, −c_t], [c_t, 0]]`, `K2 = −M I`, `E = [[0, −M], [M, 0]]` (rotor alone; the balls'
/// mass and kinematics are added by the race), and the disk's polar inertia J_z (for the drive
/// torque).
///
/// # Errors
/// Never for valid `p`.
pub fn jeffcott_rotor(p: &Params) -> Result<LinearRotor> {
    let l = p.length();
    let k = 12.0 * p.ei() / (l * l * l);
    let (mm, ct) = (p.mass_rotor(), p.c_t());
    LinearRotor::from_matrices(
        vec!["x".into(), "y".into()],
        vec![mm, 0.0, 0.0, mm],
        vec![ct, 0.0, 0.0, ct],
        vec![0.0, -2.0 * mm, 2.0 * mm, 0.0],
        vec![k, 0.0, 0.0, k],
        vec![0.0, -ct, ct, 0.0],
        vec![-mm, 0.0, 0.0, -mm],
        vec![0.0, -mm, mm, 0.0],
        vec![Node {
            name: "disk".into(),
            translation: [0, 1],
            tilt: None,
        }],
    )?
    .with_polar_inertia(p.jz())
}

/// The Jeffcott model of `p` built from [`jeffcott_rotor`].
///
/// # Errors
/// Never for valid `p`.
pub fn jeffcott_model(p: &Params) -> Result<Model> {
    let r = jeffcott_rotor(p)?;
    let mut imb = Imbalance::none(2);
    imb.add_static(&r, 0, p.mass_rotor() * p.eccentricity(), 0.0)?;
    imb.polar_inertia = p.mass_rotor() * p.eccentricity() * p.eccentricity();
    Model::from_parts(r, vec![jeffcott::race(p)], imb, p.omega())
}

//! The built-in rotors as models: each a constructor from a parameter set ([`Params`]) of its
//! rotor matrices, races and imbalance — not a parallel code path. [`Model::new`] is the door from
//! a parameter set to the model every analysis takes.

pub mod fe_beam;
pub mod jeffcott;
pub mod matrices;
pub mod rigid_two_plane;
pub mod stationary;
pub mod stodola_green;

use crate::model::core::Model;
use crate::params::{Params, RotorKind};

impl Model {
    /// The model of `p`: its built-in rotor ([`Params::rotor`]) with the races, imbalance and
    /// spin of `p`. The parameter set is kept for [`Model::scaled`] (an exact rebuild in scaled
    /// units); nothing else reads it.
    pub fn new(p: &Params) -> Self {
        let built = match p.rotor() {
            RotorKind::StodolaGreen => stodola_green::model(p),
            RotorKind::Jeffcott => jeffcott::model(p),
            RotorKind::RigidTwoPlane => rigid_two_plane::model(p),
        };
        match built {
            Ok(m) => m,
            // The built-in constructors only combine valid Params; checked by the unit tests.
            Err(e) => unreachable!("built-in rotor of valid parameters: {e}"),
        }
    }
}

//! Which built-in rotor a parameter set describes ([`RotorKind`]): data only. The rotors
//! themselves (their matrices, races and imbalance) are built by `crate::model::presets`.

use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};

/// The built-in rotors, by their contract names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum RotorKind {
    /// `"stodola-green"`: the paper's flexible shaft with a disk that translates and tilts;
    /// q = (x, y, α, β, φ…).
    #[default]
    StodolaGreen,
    /// `"jeffcott"`: the same shaft and disk with the disk kept parallel (α = β ≡ 0),
    /// stiffness 12EI/L³, damping c_t; q = (x, y, φ…).
    Jeffcott,
    /// `"rigid-two-plane"`: a rigid rotor on two isotropic elastic bearings, translation and
    /// tilt, two ball races at ±z, static and couple imbalance (Rodrigues et al. 2008, 2011);
    /// q = (x, y, φ_x, φ_y, φ…), see `crate::model::rigid_two_plane`.
    RigidTwoPlane,
}

impl RotorKind {
    /// Every built-in rotor.
    pub const ALL: [RotorKind; 3] = [
        RotorKind::StodolaGreen,
        RotorKind::Jeffcott,
        RotorKind::RigidTwoPlane,
    ];

    /// The contract name.
    pub fn name(self) -> &'static str {
        match self {
            RotorKind::StodolaGreen => "stodola-green",
            RotorKind::Jeffcott => "jeffcott",
            RotorKind::RigidTwoPlane => "rigid-two-plane",
        }
    }

    /// Number of rotor coordinates (before the ball angles).
    pub fn rotor_ndof(self) -> usize {
        match self {
            RotorKind::StodolaGreen => 4,
            RotorKind::Jeffcott => 2,
            RotorKind::RigidTwoPlane => 4,
        }
    }

    /// Whether the rotor has tilt coordinates.
    pub fn tilts(self) -> bool {
        matches!(self, RotorKind::StodolaGreen | RotorKind::RigidTwoPlane)
    }
}

impl std::fmt::Display for RotorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for RotorKind {
    type Err = AbbError;
    fn from_str(s: &str) -> Result<Self> {
        RotorKind::ALL
            .iter()
            .copied()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = RotorKind::ALL.iter().map(|r| r.name()).collect();
                AbbError::option(
                    "rotor",
                    s,
                    format!("unknown rotor; known rotors: {}", names.join(", ")),
                )
            })
    }
}

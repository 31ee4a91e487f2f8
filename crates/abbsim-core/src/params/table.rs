//! The one parameter table: every parameter that can be set by name, with its name, unit,
//! label, domain rule, accessors and the rotors that have it. `Param`'s name/unit/label,
//! `Dimensional::set`, `Ratios::set` and `Params::get` all read this table, so a new
//! parameter is one variant of [`Param`] plus one row here — and at once a map axis
//! (abbsim-sweep grids), a Python `replace` keyword, a CLI `--set` name and a continuation
//! parameter ([`crate::model::residual_param_derivative`]).
//!
//! A parameter of only some rotors that has no field in [`Dimensional`] is stored in the
//! rotor-specific slots of [`Params`] ([`Access::Extension`], [`EXTENSION_SLOTS`] of them);
//! the row says which rotors have it.

use super::RotorKind;
use super::{Dimensional, Param, Ratios, n_balls_from};
use crate::error::Result;

/// Number of rotor-specific parameter slots in [`super::Params`] (for parameters of rotors
/// other than the paper's that have no field in [`Dimensional`]).
pub const EXTENSION_SLOTS: usize = 16;

/// The values of the rotor-specific slots in a new [`super::Params`]: every slot 0 except
/// `race_ratio` (slot 2), whose default is the papers' z = 2R.
pub const EXTENSION_DEFAULTS: [f64; EXTENSION_SLOTS] = {
    let mut e = [0.0; EXTENSION_SLOTS];
    e[2] = 2.0;
    e
};

/// The domain rule of a parameter, checked at construction of [`super::Params`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// A whole number from 0 to [`super::MAX_BALLS`].
    Count,
    /// Finite (any sign), e.g. a phase or an axial position.
    Finite,
}

impl Domain {
    /// The rule in words, as error messages give it.
    pub fn rule(self) -> &'static str {
        match self {
            Domain::Positive => "must be > 0",
            Domain::NonNegative => "must be >= 0",
            Domain::Count => "must be an integer from 0 to MAX_BALLS",
            Domain::Finite => "must be finite",
        }
    }
}

/// Where a parameter's value lives.
#[derive(Clone, Copy)]
pub enum Access {
    /// A field of [`Dimensional`] (SI).
    Dimensional {
        /// Read the field.
        get: fn(&Dimensional) -> f64,
        /// Write the field (`n_balls` checks that the value is a count).
        set: fn(&mut Dimensional, f64) -> Result<()>,
        /// Write it in [`Ratios`] too, where it is one of the scales M, R, EI, n_balls.
        scale: Option<fn(&mut Ratios, f64) -> Result<()>>,
    },
    /// A ratio of [`Ratios`] (non-dimensional).
    Ratio {
        /// Read the ratio.
        get: fn(&Ratios) -> f64,
        /// Write the ratio.
        set: fn(&mut Ratios, f64),
        /// Copy, from the dimensional set rebuilt with the new ratio, the fields this ratio
        /// determines (the others stay bit for bit; issue 11).
        copy: fn(&mut Dimensional, &Dimensional),
    },
    /// A rotor-specific slot of [`super::Params`] (index below [`EXTENSION_SLOTS`]).
    Extension(usize),
}

impl std::fmt::Debug for Access {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Access::Dimensional { .. } => f.write_str("Dimensional"),
            Access::Ratio { .. } => f.write_str("Ratio"),
            Access::Extension(i) => write!(f, "Extension({i})"),
        }
    }
}

/// One row of the parameter table.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// The parameter.
    pub param: Param,
    /// Name in errors, the CLI and Python.
    pub name: &'static str,
    /// SI unit, `"1"` for ratios.
    pub unit: &'static str,
    /// Label for plots, with the unit.
    pub label: &'static str,
    /// Domain rule.
    pub domain: Domain,
    /// Where the value lives.
    pub access: Access,
    /// The built-in rotors whose equations use it.
    pub rotors: &'static [RotorKind],
}

impl ParamSpec {
    /// Whether this is a non-dimensional ratio.
    pub fn is_ratio(&self) -> bool {
        matches!(self.access, Access::Ratio { .. })
    }
}

const ALL_ROTORS: &[RotorKind] = &[
    RotorKind::StodolaGreen,
    RotorKind::Jeffcott,
    RotorKind::RigidTwoPlane,
];
const TILTING: &[RotorKind] = &[RotorKind::StodolaGreen, RotorKind::RigidTwoPlane];
/// Parameters the rigid two-plane rotor does not use (c_r: its tilt damping is the bearings').
const PAPER_TILTING: &[RotorKind] = &[RotorKind::StodolaGreen];
const TWO_PLANE: &[RotorKind] = &[RotorKind::RigidTwoPlane];

macro_rules! dim {
    ($p:ident, $name:literal, $unit:literal, $label:literal, $dom:ident, $field:ident, $rotors:expr) => {
        ParamSpec {
            param: Param::$p,
            name: $name,
            unit: $unit,
            label: $label,
            domain: Domain::$dom,
            access: Access::Dimensional {
                get: |d| d.$field,
                set: |d, v| {
                    d.$field = v;
                    Ok(())
                },
                scale: None,
            },
            rotors: $rotors,
        }
    };
    ($p:ident, $name:literal, $unit:literal, $label:literal, $dom:ident, $field:ident, $rotors:expr, scale) => {
        ParamSpec {
            param: Param::$p,
            name: $name,
            unit: $unit,
            label: $label,
            domain: Domain::$dom,
            access: Access::Dimensional {
                get: |d| d.$field,
                set: |d, v| {
                    d.$field = v;
                    Ok(())
                },
                scale: Some(|r, v| {
                    r.$field = v;
                    Ok(())
                }),
            },
            rotors: $rotors,
        }
    };
}

macro_rules! ratio {
    ($p:ident, $name:literal, $label:literal, $dom:ident, $field:ident, $rotors:expr, [$($dim:ident),+]) => {
        ParamSpec {
            param: Param::$p,
            name: $name,
            unit: "1",
            label: $label,
            domain: Domain::$dom,
            access: Access::Ratio {
                get: |r| r.$field,
                set: |r, v| r.$field = v,
                copy: |d, n| {
                    $(d.$dim = n.$dim;)+
                },
            },
            rotors: $rotors,
        }
    };
}

/// The table, in the order of [`Param::ALL`] (dimensional fields first, in the order in which
/// [`super::Params::new`] checks them).
pub static TABLE: [ParamSpec; 28] = [
    dim!(
        MassRotor, "M", "kg", "M [kg]", Positive, mass_rotor, ALL_ROTORS, scale
    ),
    dim!(
        MassBall, "m", "kg", "m [kg]", Positive, mass_ball, ALL_ROTORS
    ),
    dim!(
        Radius, "R", "m", "R [m]", Positive, radius, ALL_ROTORS, scale
    ),
    dim!(Length, "L", "m", "L [m]", Positive, length, ALL_ROTORS),
    dim!(
        Ei,
        "EI",
        "N m^2",
        "EI [N m^2]",
        Positive,
        ei,
        ALL_ROTORS,
        scale
    ),
    dim!(J, "J", "kg m^2", "J [kg m^2]", Positive, j, TILTING),
    // every rotor spins its disk: J_z is the Jeffcott rotor's polar inertia too (drive torque)
    dim!(Jz, "Jz", "kg m^2", "Jz [kg m^2]", Positive, jz, ALL_ROTORS),
    dim!(
        Eccentricity,
        "eps",
        "m",
        "eps [m]",
        NonNegative,
        eccentricity,
        ALL_ROTORS
    ),
    dim!(
        Drag,
        "D",
        "N m s",
        "D [N m s]",
        NonNegative,
        drag,
        ALL_ROTORS
    ),
    dim!(
        CT,
        "c_t",
        "N s/m",
        "c_t [N s/m]",
        NonNegative,
        c_t,
        ALL_ROTORS
    ),
    dim!(
        CR,
        "c_r",
        "N m s",
        "c_r [N m s]",
        NonNegative,
        c_r,
        PAPER_TILTING
    ),
    dim!(
        Omega,
        "omega",
        "rad/s",
        "omega [rad/s]",
        NonNegative,
        omega,
        ALL_ROTORS
    ),
    ParamSpec {
        param: Param::NBalls,
        name: "n_balls",
        unit: "1",
        label: "n_balls",
        domain: Domain::Count,
        access: Access::Dimensional {
            get: |d| d.n_balls as f64,
            set: |d, v| {
                d.n_balls = n_balls_from(v)?;
                Ok(())
            },
            scale: Some(|r, v| {
                r.n_balls = n_balls_from(v)?;
                Ok(())
            }),
        },
        rotors: ALL_ROTORS,
    },
    // a ratio changes only the dimensional fields in [...] (issue 11: the others bit for bit)
    ratio!(
        OmegaRatio,
        "omega_ratio",
        "omega/omega0",
        NonNegative,
        omega_ratio,
        ALL_ROTORS,
        [omega]
    ),
    ratio!(
        MassRatio,
        "mass_ratio",
        "m/M",
        Positive,
        mass_ratio,
        ALL_ROTORS,
        [mass_ball, drag]
    ),
    ratio!(
        EccentricityRatio,
        "eccentricity_ratio",
        "eps/R",
        NonNegative,
        eccentricity_ratio,
        ALL_ROTORS,
        [eccentricity]
    ),
    ratio!(
        DragRatio,
        "drag_ratio",
        "D/(m R^2 omega0)",
        NonNegative,
        drag_ratio,
        ALL_ROTORS,
        [drag]
    ),
    ratio!(
        ZetaT,
        "zeta_t",
        "zeta_t",
        NonNegative,
        zeta_t,
        ALL_ROTORS,
        [c_t]
    ),
    ratio!(
        ZetaR,
        "zeta_r",
        "zeta_r",
        NonNegative,
        zeta_r,
        PAPER_TILTING,
        [c_r]
    ),
    ratio!(
        LengthRatio,
        "length_ratio",
        "L/R",
        Positive,
        length_ratio,
        ALL_ROTORS,
        [length, omega, drag, c_t, c_r]
    ),
    ratio!(
        InertiaRatio,
        "inertia_ratio",
        "J/(M R^2)",
        Positive,
        inertia_ratio,
        TILTING,
        [j, c_r]
    ),
    ratio!(
        PolarInertiaRatio,
        "polar_inertia_ratio",
        "Jz/(M R^2)",
        Positive,
        polar_inertia_ratio,
        ALL_ROTORS,
        [jz]
    ),
    ParamSpec {
        param: Param::Couple,
        name: "couple",
        unit: "rad",
        label: "chi [rad]",
        domain: Domain::Finite,
        access: Access::Extension(0),
        rotors: TWO_PLANE,
    },
    ParamSpec {
        param: Param::ImbalancePhase,
        name: "imbalance_phase",
        unit: "rad",
        label: "beta [rad]",
        domain: Domain::Finite,
        access: Access::Extension(1),
        rotors: TWO_PLANE,
    },
    ParamSpec {
        param: Param::RaceRatio,
        name: "race_ratio",
        unit: "1",
        label: "z/R",
        domain: Domain::Positive,
        access: Access::Extension(2),
        rotors: TWO_PLANE,
    },
    ParamSpec {
        param: Param::MuStatic,
        name: "mu_static",
        unit: "1",
        label: "mu_s",
        domain: Domain::NonNegative,
        access: Access::Extension(3),
        rotors: ALL_ROTORS,
    },
    ParamSpec {
        param: Param::MuKinetic,
        name: "mu_kinetic",
        unit: "1",
        label: "mu_k",
        domain: Domain::NonNegative,
        access: Access::Extension(4),
        rotors: ALL_ROTORS,
    },
    ParamSpec {
        param: Param::Anisotropy,
        name: "anisotropy",
        unit: "1",
        label: "delta",
        domain: Domain::Finite,
        access: Access::Extension(5),
        rotors: ALL_ROTORS,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_in_the_order_of_param_all_and_names_are_unique() {
        for (i, p) in Param::ALL.iter().enumerate() {
            assert_eq!(TABLE[i].param, *p);
            assert_eq!(p.spec().param, *p);
        }
        for a in &TABLE {
            assert_eq!(
                TABLE.iter().filter(|b| b.name == a.name).count(),
                1,
                "{}",
                a.name
            );
            assert!(!a.rotors.is_empty());
            if let Access::Extension(i) = a.access {
                assert!(i < EXTENSION_SLOTS);
            }
        }
    }
}

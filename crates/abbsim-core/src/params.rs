//! Physical parameters of the rotor and the balancer, in SI units, and their ratio view.
//!
//! [`Params`] stores the dimensional parameters of the paper (table of symbols below) and is
//! valid by construction: every constructor checks the domain of every field and of the derived
//! quantities, and returns [`AbbError::Parameter`] naming the offending parameter otherwise.
//!
//! | field | symbol | unit | rule |
//! |---|---|---|---|
//! | `mass_rotor` | M | kg | > 0 |
//! | `mass_ball` | m | kg | > 0 (mass of one ball) |
//! | `radius` | R | m | > 0 (pitch radius of the ball race) |
//! | `length` | L | m | > 0 (shaft length) |
//! | `ei` | EI | N·m² | > 0 (shaft bending stiffness) |
//! | `j` | J | kg·m² | > 0 (rotor moment of inertia about a diameter) |
//! | `jz` | J_z | kg·m² | > 0 (rotor polar moment of inertia) |
//! | `eccentricity` | ε | m | ≥ 0 |
//! | `drag` | D | N·m·s | ≥ 0 (viscous drag of one ball in the race) |
//! | `c_t` | c_t | N·s/m | ≥ 0 (translational damping) |
//! | `c_r` | c_r | N·m·s | ≥ 0 (rotational damping) |
//! | `omega` | ω | rad/s | ≥ 0 (spin speed) |
//! | `n_balls` | n | – | 0 ≤ n ≤ [`MAX_BALLS`] (0: the rotor without a balancer) |
//!
//! The ratio view ([`Ratios`]) uses the paper's non-dimensional groups, with the names of the
//! public contract: `omega_ratio` = ω/ω0, `mass_ratio` = m/M, `eccentricity_ratio` = ε/R,
//! `drag_ratio` = D/(mR²ω0), `zeta_t` = (c_t/4)√(L³/(3M·EI)), `zeta_r` = (c_r/4)√(L/(J·EI)),
//! `length_ratio` = L/R, plus `inertia_ratio` = J/(MR²) and `polar_inertia_ratio` = J_z/(MR²)
//! (eq. 30 gives 1/4 and 1/2), where ω0 = √(12EI/(ML³)) (eq. 35).
//!
//! ```
//! use abbsim_core::{Param, Params};
//! let p = Params::paper();                       // section 5, m = 0.01 kg (ERRATA 1), ω = ω0
//! assert_eq!(p.ratios().mass_ratio, 0.01);
//! let fast = p.with(Param::OmegaRatio, 3.0).unwrap();
//! assert!((fast.omega() / fast.omega0() - 3.0).abs() < 1e-15);
//! assert!(p.with(Param::MassRotor, -1.0).is_err());
//! ```

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{AbbError, Result};
use crate::model::RotorKind;

mod table;
pub use table::{Access, Domain, EXTENSION_SLOTS, ParamSpec, TABLE};

/// Largest number of balls accepted. The state matrix has size 2n + 8, so this bounds the
/// memory (≈ 1.3 MB) and time (well under a second) of one stability analysis.
pub const MAX_BALLS: usize = 200;

/// The dimensional parameters, as plain data (SI units; see the module table).
///
/// This is the unchecked form: turn it into [`Params`] with [`Params::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dimensional {
    /// Rotor mass M, kg.
    pub mass_rotor: f64,
    /// Mass of one ball m, kg.
    pub mass_ball: f64,
    /// Pitch radius of the ball race R, m.
    pub radius: f64,
    /// Shaft length L, m.
    pub length: f64,
    /// Shaft bending stiffness EI, N·m².
    pub ei: f64,
    /// Rotor moment of inertia about a diameter J, kg·m².
    pub j: f64,
    /// Rotor polar moment of inertia J_z, kg·m².
    pub jz: f64,
    /// Eccentricity of the rotor's mass centre ε, m.
    pub eccentricity: f64,
    /// Viscous drag coefficient of one ball D, N·m·s.
    pub drag: f64,
    /// Translational damping c_t, N·s/m.
    pub c_t: f64,
    /// Rotational damping c_r, N·m·s.
    pub c_r: f64,
    /// Spin speed ω, rad/s.
    pub omega: f64,
    /// Number of balls n.
    pub n_balls: usize,
}

impl Dimensional {
    /// Set one dimensional field by name (SI units). The whole set is validated later, by
    /// [`Params::new`].
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `p` is a ratio (set those through [`Params::with`] or
    /// [`Ratios`]); [`AbbError::Parameter`] if `n_balls` is not a whole number in
    /// 0..=[`MAX_BALLS`].
    pub fn set(&mut self, p: Param, value: f64) -> Result<()> {
        match p.spec().access {
            Access::Dimensional { set, .. } => set(self, value),
            Access::Ratio { .. } => Err(AbbError::option(
                p.name(),
                value,
                "is a ratio, not a dimensional field",
            )),
            Access::Extension(_) => Err(AbbError::option(
                p.name(),
                value,
                "is a rotor-specific parameter, not a field of Dimensional (use Params::with)",
            )),
        }
    }
}

/// The non-dimensional view of the parameters, plus the three scales (M, R, EI) that make them
/// dimensional again. Build [`Params`] from it with [`Params::from_ratios`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ratios {
    /// ω/ω0.
    pub omega_ratio: f64,
    /// m/M.
    pub mass_ratio: f64,
    /// ε/R.
    pub eccentricity_ratio: f64,
    /// D/(m R² ω0).
    pub drag_ratio: f64,
    /// ζ_t = (c_t/4)·√(L³/(3 M EI)), eq. 35.
    pub zeta_t: f64,
    /// ζ_r = (c_r/4)·√(L/(J EI)), eq. 35.
    pub zeta_r: f64,
    /// L/R.
    pub length_ratio: f64,
    /// J/(M R²); eq. 30 gives 1/4.
    pub inertia_ratio: f64,
    /// J_z/(M R²); eq. 30 gives 1/2.
    pub polar_inertia_ratio: f64,
    /// Scale: rotor mass M, kg.
    pub mass_rotor: f64,
    /// Scale: pitch radius R, m.
    pub radius: f64,
    /// Scale: bending stiffness EI, N·m².
    pub ei: f64,
    /// Number of balls n.
    pub n_balls: usize,
}

impl Ratios {
    /// The paper's ratios (section 4/5): L/R = 1, m/M = ε/R = D/(mR²ω0) = ζ_t = ζ_r = 0.01,
    /// J = MR²/4, J_z = MR²/2, ω/ω0 = 1, on the scales M = 1 kg, R = 0.1 m, EI = 10 N·m², n = 2.
    pub fn paper() -> Self {
        Ratios {
            omega_ratio: 1.0,
            mass_ratio: 0.01,
            eccentricity_ratio: 0.01,
            drag_ratio: 0.01,
            zeta_t: 0.01,
            zeta_r: 0.01,
            length_ratio: 1.0,
            inertia_ratio: 0.25,
            polar_inertia_ratio: 0.5,
            mass_rotor: 1.0,
            radius: 0.1,
            ei: 10.0,
            n_balls: 2,
        }
    }
}

impl Ratios {
    /// Set one ratio, or one of the scales `M`, `R`, `EI` or `n_balls`, by name. The whole set
    /// is validated later, by [`Params::from_ratios`].
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a dimensional field that is not a scale;
    /// [`AbbError::Parameter`] if `n_balls` is not a whole number in 0..=[`MAX_BALLS`].
    pub fn set(&mut self, p: Param, value: f64) -> Result<()> {
        match p.spec().access {
            Access::Ratio { set, .. } => {
                set(self, value);
                Ok(())
            }
            Access::Dimensional {
                scale: Some(set), ..
            } => set(self, value),
            _ => Err(AbbError::option(
                p.name(),
                value,
                "is neither a ratio nor one of the scales M, R, EI, n_balls",
            )),
        }
    }
}

/// A ball count given as a real number: a whole number in 0..=[`MAX_BALLS`].
fn n_balls_from(value: f64) -> Result<usize> {
    if value.is_finite() && value.fract() == 0.0 && value >= 0.0 && value <= MAX_BALLS as f64 {
        Ok(value as usize)
    } else {
        Err(AbbError::parameter(
            "n_balls",
            value,
            format!("must be an integer from 0 to {MAX_BALLS}"),
        ))
    }
}

/// Every parameter that can be set by name: the dimensional fields and the ratios.
///
/// Names (for [`FromStr`], the CLI and Python) are the symbols `M m R L EI J Jz eps D c_t c_r
/// omega n_balls` and the ratio names `omega_ratio mass_ratio eccentricity_ratio drag_ratio
/// zeta_t zeta_r length_ratio inertia_ratio polar_inertia_ratio`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum Param {
    MassRotor,
    MassBall,
    Radius,
    Length,
    Ei,
    J,
    Jz,
    Eccentricity,
    Drag,
    CT,
    CR,
    Omega,
    NBalls,
    OmegaRatio,
    MassRatio,
    EccentricityRatio,
    DragRatio,
    ZetaT,
    ZetaR,
    LengthRatio,
    InertiaRatio,
    PolarInertiaRatio,
    /// χ, rad: couple imbalance of the rigid two-plane rotor.
    Couple,
    /// β, rad: phase of the static imbalance of the rigid two-plane rotor.
    ImbalancePhase,
    /// z/R: axial position of the rigid two-plane rotor's races (at ±z).
    RaceRatio,
}

impl Param {
    /// All parameters, dimensional first.
    pub const ALL: [Param; 25] = [
        Param::MassRotor,
        Param::MassBall,
        Param::Radius,
        Param::Length,
        Param::Ei,
        Param::J,
        Param::Jz,
        Param::Eccentricity,
        Param::Drag,
        Param::CT,
        Param::CR,
        Param::Omega,
        Param::NBalls,
        Param::OmegaRatio,
        Param::MassRatio,
        Param::EccentricityRatio,
        Param::DragRatio,
        Param::ZetaT,
        Param::ZetaR,
        Param::LengthRatio,
        Param::InertiaRatio,
        Param::PolarInertiaRatio,
        Param::Couple,
        Param::ImbalancePhase,
        Param::RaceRatio,
    ];

    /// Its row of the parameter table ([`TABLE`]).
    pub fn spec(self) -> &'static ParamSpec {
        &TABLE[self as usize]
    }

    /// The name used in errors, the CLI and Python.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Unit of the parameter in SI, `"1"` for ratios.
    pub fn unit(self) -> &'static str {
        self.spec().unit
    }

    /// Whether this is one of the non-dimensional ratios.
    pub fn is_ratio(self) -> bool {
        self.spec().is_ratio()
    }

    /// A label for plots, with the unit.
    pub fn label(self) -> &'static str {
        self.spec().label
    }

    /// The built-in rotors whose equations use this parameter.
    pub fn rotors(self) -> &'static [RotorKind] {
        self.spec().rotors
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Param {
    type Err = AbbError;
    fn from_str(s: &str) -> Result<Self> {
        Param::ALL
            .iter()
            .copied()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Param::ALL.iter().map(|p| p.name()).collect();
                AbbError::option(
                    "parameter",
                    s,
                    format!("unknown parameter name; known names: {}", names.join(", ")),
                )
            })
    }
}

/// Validated physical parameters (SI units). See the module docs for the fields and rules.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Params {
    d: Dimensional,
    rotor: RotorKind,
    /// Rotor-specific parameters without a field in [`Dimensional`] ([`Access::Extension`]).
    ext: [f64; EXTENSION_SLOTS],
}

/// Whether `value` is finite and > 0 (`positive`) or ≥ 0: the rule [`check`] enforces.
#[inline]
fn passes(value: f64, positive: bool) -> bool {
    value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 }
}

// The checks run on every `Params::with` (a map cell), so the success path is inlined and
// builds nothing; the error (its strings) is built out of line.
#[inline]
fn check(name: &str, value: f64, positive: bool) -> Result<()> {
    if passes(value, positive) {
        Ok(())
    } else {
        Err(check_error(name, value, positive))
    }
}

#[cold]
#[inline(never)]
fn check_error(name: &str, value: f64, positive: bool) -> AbbError {
    let rule = if !value.is_finite() {
        "must be finite"
    } else if positive {
        "must be > 0"
    } else {
        "must be >= 0"
    };
    AbbError::parameter(name, value, rule)
}

#[inline]
fn check_domain(name: &str, value: f64, domain: Domain) -> Result<()> {
    match domain {
        Domain::Positive => check(name, value, true),
        Domain::NonNegative => check(name, value, false),
        Domain::Count => n_balls_from(value).map(|_| ()),
        Domain::Finite if value.is_finite() => Ok(()),
        Domain::Finite => Err(check_error(name, value, false)),
    }
}

/// Whether every `(name, value, positive)` passes [`check`] (finite, and > 0 where `positive`,
/// else ≥ 0), without building an error: the branch-free fast path of the validation, whose
/// named checks run only when this is false. `value * 0.0` is ±0 for a finite value and NaN for
/// an infinite or NaN one, so the sum is 0 exactly when every value is finite; the minima then
/// decide the signs (a NaN, skipped by `<`, has already made the sum NaN).
#[inline(always)]
fn all_pass<const N: usize>(checks: &[(&'static str, f64, bool); N]) -> bool {
    let (mut zero, mut min_positive, mut min_nonneg) = (0.0, f64::INFINITY, f64::INFINITY);
    for &(_, v, positive) in checks {
        zero += v * 0.0;
        if positive {
            min_positive = if v < min_positive { v } else { min_positive };
        } else {
            min_nonneg = if v < min_nonneg { v } else { min_nonneg };
        }
    }
    zero == 0.0 && min_positive > 0.0 && min_nonneg >= 0.0
}

/// [`check`] on each `(name, value, positive)` in order: the first failing one is the error.
#[inline(always)]
fn check_all<const N: usize>(checks: &[(&'static str, f64, bool); N]) -> Result<()> {
    if !all_pass(checks) {
        for &(name, v, positive) in checks {
            check(name, v, positive)?;
        }
    }
    Ok(())
}

/// Whether every field of `d` is in its domain (the rows of [`TABLE`]: M, m, R, L, EI, J and
/// Jz are > 0; ε, D, c_t, c_r, ω ≥ 0; n ≤ [`MAX_BALLS`]), without building an error: the fast path of
/// [`Params::new`], whose table-driven checks run only when this is false (tests/hostile_params.rs
/// checks that it agrees with the one-check-after-another reference).
#[inline]
fn fields_pass(d: &Dimensional) -> bool {
    all_pass(&[
        ("M", d.mass_rotor, true),
        ("m", d.mass_ball, true),
        ("R", d.radius, true),
        ("L", d.length, true),
        ("EI", d.ei, true),
        ("J", d.j, true),
        ("Jz", d.jz, true),
        ("eps", d.eccentricity, false),
        ("D", d.drag, false),
        ("c_t", d.c_t, false),
        ("c_r", d.c_r, false),
        ("omega", d.omega, false),
    ]) && d.n_balls <= MAX_BALLS
}

/// Whether the scales M, R, EI (> 0), every ratio (the rows of [`TABLE`]: m/M, L/R, J/(MR²),
/// J_z/(MR²) > 0; the others ≥ 0) and n (≤ [`MAX_BALLS`]) are in their domains, without
/// building an error: the fast path of [`Params::from_ratios`] (tests/hostile_params.rs checks
/// that it agrees with the one-check-after-another reference).
#[inline]
fn ratios_pass(r: &Ratios) -> bool {
    all_pass(&[
        ("M", r.mass_rotor, true),
        ("R", r.radius, true),
        ("EI", r.ei, true),
        ("omega_ratio", r.omega_ratio, false),
        ("mass_ratio", r.mass_ratio, true),
        ("eccentricity_ratio", r.eccentricity_ratio, false),
        ("drag_ratio", r.drag_ratio, false),
        ("zeta_t", r.zeta_t, false),
        ("zeta_r", r.zeta_r, false),
        ("length_ratio", r.length_ratio, true),
        ("inertia_ratio", r.inertia_ratio, true),
        ("polar_inertia_ratio", r.polar_inertia_ratio, true),
    ]) && r.n_balls <= MAX_BALLS
}

/// The error of [`Params::from_ratios`] for a ratio `ratio` = `given` that gives a value `what`
/// = `v` out of its domain.
#[cold]
#[inline(never)]
fn derived_error(ratio: &str, given: f64, what: &str, v: f64, positive: bool) -> AbbError {
    AbbError::parameter(
        ratio,
        given,
        format!(
            "gives {what} = {v:e}, which must be finite and {}",
            if positive { "> 0" } else { ">= 0" }
        ),
    )
}

fn check_balls(n: usize) -> Result<()> {
    if n > MAX_BALLS {
        return Err(AbbError::parameter(
            "n_balls",
            n as f64,
            format!("must be an integer from 0 to {MAX_BALLS}"),
        ));
    }
    Ok(())
}

impl Params {
    /// Validate dimensional parameters.
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the first field (in the order of the module table) that is
    /// non-finite, negative, or zero where it must be positive, or `n_balls` outside
    /// 0..=[`MAX_BALLS`]; also when a derived quantity (ω0, the stiffnesses, the ratios)
    /// overflows or underflows to a non-finite or zero value.
    pub fn new(d: Dimensional) -> Result<Self> {
        if !fields_pass(&d) {
            // every dimensional field by its row of the table, in the table's order (this names
            // the first failing one; `fields_pass` is the same rule without the error)
            for spec in &TABLE {
                if let (Access::Dimensional { get, .. }, false) =
                    (spec.access, spec.domain == Domain::Count)
                {
                    check_domain(spec.name, get(&d), spec.domain)?;
                }
            }
            check_balls(d.n_balls)?;
        }
        let p = Params {
            d,
            rotor: RotorKind::StodolaGreen,
            ext: table::EXTENSION_DEFAULTS,
        };
        // Derived quantities must be representable: an absurd but finite input (1e300 kg)
        // must not turn into inf or NaN deep inside a solver.
        let r = p.ratios();
        let l = d.length;
        check_all(&[
            ("omega0 (derived from EI, M, L)", p.omega0(), true),
            ("omega_ratio (derived)", r.omega_ratio, false),
            ("mass_ratio (derived)", r.mass_ratio, true),
            ("eccentricity_ratio (derived)", r.eccentricity_ratio, false),
            ("drag_ratio (derived)", r.drag_ratio, false),
            ("zeta_t (derived)", r.zeta_t, false),
            ("zeta_r (derived)", r.zeta_r, false),
            ("length_ratio (derived)", r.length_ratio, true),
            ("inertia_ratio (derived)", r.inertia_ratio, true),
            ("polar_inertia_ratio (derived)", r.polar_inertia_ratio, true),
            ("12 EI/L^3 (derived)", 12.0 * d.ei / (l * l * l), true),
            (
                "M eps omega^2 (derived)",
                d.mass_rotor * d.eccentricity * d.omega * d.omega,
                false,
            ),
            (
                "m R^2 omega^2 (derived)",
                d.mass_ball * d.radius * d.radius * d.omega * d.omega,
                false,
            ),
            (
                "(M + n m) omega^2 (derived)",
                (d.mass_rotor + d.n_balls as f64 * d.mass_ball) * d.omega * d.omega,
                false,
            ),
            (
                "(Jz + J) omega^2 (derived)",
                (d.jz + d.j) * d.omega * d.omega,
                false,
            ),
            ("4 EI/L (derived)", 4.0 * d.ei / l, true),
            // every coefficient of the equations times omega must stay representable
            ("c_t omega (derived)", d.c_t * d.omega, false),
            (
                "m R omega^2 (derived)",
                d.mass_ball * d.radius * d.omega * d.omega,
                false,
            ),
            ("c_r omega (derived)", d.c_r * d.omega, false),
            ("D omega (derived)", d.drag * d.omega, false),
        ])?;
        Ok(p)
    }

    /// Build from ratios and scales (see [`Ratios`]): m = (m/M)·M, L = (L/R)·R, ε = (ε/R)·R,
    /// J = (J/MR²)·MR², ω = (ω/ω0)·ω0, D = (D/mR²ω0)·mR²ω0, c_t = 4ζ_t√(3M·EI/L³),
    /// c_r = 4ζ_r√(J·EI/L).
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the ratio (or scale) that is out of its domain.
    pub fn from_ratios(r: Ratios) -> Result<Self> {
        if !ratios_pass(&r) {
            // the scales, then every ratio by its row of the table, in the table's order (this
            // names the first failing one; `ratios_pass` is the same rule without the error)
            check("M", r.mass_rotor, true)?;
            check("R", r.radius, true)?;
            check("EI", r.ei, true)?;
            for spec in &TABLE {
                if let Access::Ratio { get, .. } = spec.access {
                    check_domain(spec.name, get(&r), spec.domain)?;
                }
            }
            check_balls(r.n_balls)?;
        }
        let (mass_rotor, radius, ei) = (r.mass_rotor, r.radius, r.ei);
        // Each dimensional value is checked against the ratio that produced it, in dependency
        // order, so that an overflow is reported against its cause. The values are computed
        // first (a later one computed from a bad earlier one is never used) and checked
        // together; only when one fails are they checked one by one, in that order, for the
        // error.
        let mass_ball = r.mass_ratio * mass_rotor;
        let length = r.length_ratio * radius;
        let omega0 = omega0_of(ei, mass_rotor, length);
        let mr2 = mass_rotor * radius * radius;
        let j = r.inertia_ratio * mr2;
        let jz = r.polar_inertia_ratio * mr2;
        let unit_d = mass_ball * radius * radius * omega0;
        let unit_ct = (3.0 * mass_rotor * ei / (length * length * length)).sqrt();
        let unit_cr = (j * ei / length).sqrt();
        let eccentricity = r.eccentricity_ratio * radius;
        let drag = r.drag_ratio * unit_d;
        let c_t = 4.0 * r.zeta_t * unit_ct;
        let c_r = 4.0 * r.zeta_r * unit_cr;
        let omega = r.omega_ratio * omega0;
        // (ratio, its value, what it gives, the value given, whether that must be > 0)
        let derived = [
            ("mass_ratio", r.mass_ratio, "m", mass_ball, true),
            ("length_ratio", r.length_ratio, "L", length, true),
            ("length_ratio", r.length_ratio, "omega0", omega0, true),
            ("inertia_ratio", r.inertia_ratio, "J", j, true),
            ("polar_inertia_ratio", r.polar_inertia_ratio, "Jz", jz, true),
            ("mass_ratio", r.mass_ratio, "m R^2 omega0", unit_d, true),
            (
                "length_ratio",
                r.length_ratio,
                "sqrt(3 M EI / L^3)",
                unit_ct,
                true,
            ),
            (
                "inertia_ratio",
                r.inertia_ratio,
                "sqrt(J EI / L)",
                unit_cr,
                true,
            ),
            (
                "eccentricity_ratio",
                r.eccentricity_ratio,
                "eps",
                eccentricity,
                false,
            ),
            ("drag_ratio", r.drag_ratio, "D", drag, false),
            ("zeta_t", r.zeta_t, "c_t", c_t, false),
            ("zeta_r", r.zeta_r, "c_r", c_r, false),
            ("omega_ratio", r.omega_ratio, "omega", omega, false),
        ];
        if !all_pass(&derived.map(|(ratio, _, _, v, positive)| (ratio, v, positive))) {
            for (ratio, given, what, v, positive) in derived {
                if !passes(v, positive) {
                    return Err(derived_error(ratio, given, what, v, positive));
                }
            }
        }
        Params::new(Dimensional {
            mass_rotor,
            mass_ball,
            radius,
            length,
            ei,
            j,
            jz,
            eccentricity,
            drag,
            c_t,
            c_r,
            omega,
            n_balls: r.n_balls,
        })
    }

    /// Section 5 of the paper with m = 0.01 kg (ERRATA 1), at ω/ω0 = 1:
    /// R = 0.1 m, M = 1 kg, EI = 10 N·m², L = 0.1 m, ε = 1 mm, J = MR²/4, J_z = MR²/2,
    /// D/(mR²ω0) = ζ_t = ζ_r = 0.01, two balls.
    pub fn paper() -> Self {
        match Params::from_ratios(Ratios::paper()) {
            Ok(p) => p,
            // The paper's values are constants checked by the unit tests.
            Err(e) => unreachable!("the paper's parameters are valid: {e}"),
        }
    }

    /// The dimensional parameters as plain data.
    pub fn dimensional(&self) -> Dimensional {
        self.d
    }

    /// The ratio view (and the scales M, R, EI).
    pub fn ratios(&self) -> Ratios {
        let d = &self.d;
        let omega0 = self.omega0();
        let l3 = d.length * d.length * d.length;
        Ratios {
            omega_ratio: d.omega / omega0,
            mass_ratio: d.mass_ball / d.mass_rotor,
            eccentricity_ratio: d.eccentricity / d.radius,
            drag_ratio: d.drag / (d.mass_ball * d.radius * d.radius * omega0),
            zeta_t: d.c_t / 4.0 * (l3 / (3.0 * d.mass_rotor * d.ei)).sqrt(),
            zeta_r: d.c_r / 4.0 * (d.length / (d.j * d.ei)).sqrt(),
            length_ratio: d.length / d.radius,
            inertia_ratio: d.j / (d.mass_rotor * d.radius * d.radius),
            polar_inertia_ratio: d.jz / (d.mass_rotor * d.radius * d.radius),
            mass_rotor: d.mass_rotor,
            radius: d.radius,
            ei: d.ei,
            n_balls: d.n_balls,
        }
    }

    /// Value of one parameter by name (dimensional in SI, or a ratio).
    pub fn get(&self, p: Param) -> f64 {
        match p.spec().access {
            Access::Dimensional { get, .. } => get(&self.d),
            Access::Ratio { get, .. } => get(&self.ratios()),
            Access::Extension(i) => self.ext[i],
        }
    }

    /// A copy with one parameter changed.
    ///
    /// Setting a dimensional field keeps every other dimensional field (so the ratios that
    /// involve it change); setting a ratio keeps every other ratio and the scales M, R, EI (so,
    /// as in the paper's maps, changing `mass_ratio` keeps `drag_ratio` and rescales D).
    ///
    /// A ratio changes only the dimensional fields it determines, and leaves the others bit
    /// for bit: `omega_ratio` → ω; `mass_ratio` → m and D; `eccentricity_ratio` → ε;
    /// `drag_ratio` → D; `zeta_t` → c_t; `zeta_r` → c_r; `length_ratio` → L and, through ω0,
    /// ω, D, c_t, c_r; `inertia_ratio` → J and c_r; `polar_inertia_ratio` → J_z. A ratio set to
    /// its current value (`==`) returns the parameters unchanged, so the round trip
    /// `p.with(r, p.get(r)) == p` is exact. The other ratios are kept to rounding (they are
    /// recomputed from the dimensional fields).
    ///
    /// # Errors
    /// [`AbbError::Parameter`] if the new value (or a value derived from it) is out of domain;
    /// for `n_balls` the value must also be a whole number.
    pub fn with(&self, p: Param, value: f64) -> Result<Params> {
        if let Access::Ratio { get, set, copy } = p.spec().access {
            // the ratio view is computed once (it is what `self.get(p)` reads)
            let mut r = self.ratios();
            if get(&r) == value {
                return Ok(*self);
            }
            set(&mut r, value);
            // only the dimensional fields this ratio determines change (its row's `copy`), so
            // that a ratio replaced by a value keeps every other field bit for bit
            let new = Params::from_ratios(r)?.d;
            let mut d = self.d;
            copy(&mut d, &new);
            return Ok(Params::new(d)?.with_parts_of(self));
        }
        if let Access::Extension(i) = p.spec().access {
            check_domain(p.name(), value, p.spec().domain)?;
            let mut q = *self;
            q.ext[i] = value;
            return Ok(q);
        }
        let mut d = self.d;
        d.set(p, value)?;
        Ok(Params::new(d)?.with_parts_of(self))
    }

    /// The built-in rotor these parameters describe ([`RotorKind::StodolaGreen`], the paper's,
    /// unless changed with [`Params::with_rotor`]).
    pub fn rotor(&self) -> RotorKind {
        self.rotor
    }

    /// `self` with the rotor and the rotor-specific slots of `other`.
    fn with_parts_of(self, other: &Params) -> Params {
        Params {
            rotor: other.rotor,
            ext: other.ext,
            ..self
        }
    }

    /// The rotor-specific parameter slots ([`Access::Extension`]; zero where unused).
    pub fn extension_slots(&self) -> [f64; EXTENSION_SLOTS] {
        self.ext
    }

    /// A copy with the rotor-specific slots set (e.g. when unpickling); each must be finite.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for more than [`EXTENSION_SLOTS`] values or a non-finite one.
    pub fn with_extension_slots(&self, slots: &[f64]) -> Result<Params> {
        if slots.len() > EXTENSION_SLOTS {
            return Err(AbbError::option(
                "slots",
                format!("length {}", slots.len()),
                format!("at most {EXTENSION_SLOTS} rotor-specific slots"),
            ));
        }
        if let Some((i, v)) = slots.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AbbError::option(format!("slots[{i}]"), v, "must be finite"));
        }
        let mut q = *self;
        q.ext = [0.0; EXTENSION_SLOTS];
        q.ext[..slots.len()].copy_from_slice(slots);
        Ok(q)
    }

    /// A copy describing another built-in rotor with the same parameters (a rotor ignores the
    /// parameters it does not have: the Jeffcott rotor has no J, J_z, c_r).
    pub fn with_rotor(&self, rotor: RotorKind) -> Params {
        Params { rotor, ..*self }
    }

    /// Other dimensional fields, keeping the rotor and its rotor-specific parameters.
    ///
    /// # Errors
    /// As [`Params::new`].
    pub fn with_dimensional(&self, d: Dimensional) -> Result<Params> {
        Ok(Params::new(d)?.with_parts_of(self))
    }

    /// The papers' symmetric isotropic two-plane set (Rodrigues et al. 2011, eq. (10)) in their
    /// units, rotor `"rigid-two-plane"`: M = 1 kg, R = 1 m, bearings at ±3 m with k = 0.5 N/m
    /// and c = 0.01 N·s/m each (stored as L = 6 m, EI = 18 N·m², c_t = 0.02 N·s/m: k = 6EI/L³
    /// per bearing at ±L/2, c = c_t/2), J_t = J = 3.25 kg·m², J_p = J_z = 0.5 kg·m², races at
    /// z = ±2 m (`race_ratio` = 2) with two balls each, ω0 = √(2k/M) = 1 rad/s.
    /// `mass_ratio` = m/M (one ball), `eccentricity_ratio` = ε/R, `couple` = χ (rad),
    /// `imbalance_phase` = β (rad), `drag_ratio` = D/(mR²ω0) (the papers' c̄_b),
    /// `omega_ratio` = ω/ω0.
    ///
    /// ```
    /// use abbsim_core::{Param, Params, RotorKind};
    /// let p = Params::rodrigues_2011(0.01, 0.005, 0.005, 1.0, 0.01, 3.0).unwrap();
    /// assert_eq!(p.rotor(), RotorKind::RigidTwoPlane);
    /// assert_eq!((p.omega0(), p.get(Param::Couple), p.get(Param::RaceRatio)), (1.0, 0.005, 2.0));
    /// assert!(Params::rodrigues_2011(0.01, 0.005, f64::NAN, 1.0, 0.01, 3.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the argument out of its domain (`mass_ratio` > 0; the
    /// others finite, `eccentricity_ratio`, `drag_ratio`, `omega_ratio` ≥ 0).
    pub fn rodrigues_2011(
        mass_ratio: f64,
        eccentricity_ratio: f64,
        couple: f64,
        imbalance_phase: f64,
        drag_ratio: f64,
        omega_ratio: f64,
    ) -> Result<Params> {
        check("mass_ratio", mass_ratio, true)?;
        check("eccentricity_ratio", eccentricity_ratio, false)?;
        check("drag_ratio", drag_ratio, false)?;
        check("omega_ratio", omega_ratio, false)?;
        let d = Dimensional {
            mass_rotor: 1.0,
            mass_ball: mass_ratio,
            radius: 1.0,
            length: 6.0,
            ei: 18.0,
            j: 3.25,
            jz: 0.5,
            eccentricity: eccentricity_ratio,
            drag: drag_ratio * mass_ratio,
            c_t: 0.02,
            c_r: 0.18,
            omega: omega_ratio,
            n_balls: 4,
        };
        Params::new(d)?
            .with_rotor(RotorKind::RigidTwoPlane)
            .with(Param::RaceRatio, 2.0)?
            .with(Param::Couple, couple)?
            .with(Param::ImbalancePhase, imbalance_phase)
    }

    /// Couple imbalance χ of the rigid two-plane rotor, rad (0 unless set).
    pub fn couple(&self) -> f64 {
        self.get(Param::Couple)
    }

    /// Phase β of the rigid two-plane rotor's static imbalance, rad (0 unless set).
    pub fn imbalance_phase(&self) -> f64 {
        self.get(Param::ImbalancePhase)
    }

    /// Axial position of the rigid two-plane rotor's races in units of R (races at ±z; the
    /// papers' 2 unless set).
    pub fn race_ratio(&self) -> f64 {
        self.get(Param::RaceRatio)
    }

    /// Reference frequency ω0 = √(12EI/(ML³)), rad/s (eq. 35).
    pub fn omega0(&self) -> f64 {
        omega0_of(self.d.ei, self.d.mass_rotor, self.d.length)
    }
    /// Rotor mass M, kg.
    pub fn mass_rotor(&self) -> f64 {
        self.d.mass_rotor
    }
    /// Ball mass m, kg.
    pub fn mass_ball(&self) -> f64 {
        self.d.mass_ball
    }
    /// Pitch radius R, m.
    pub fn radius(&self) -> f64 {
        self.d.radius
    }
    /// Shaft length L, m.
    pub fn length(&self) -> f64 {
        self.d.length
    }
    /// Bending stiffness EI, N·m².
    pub fn ei(&self) -> f64 {
        self.d.ei
    }
    /// Transverse moment of inertia J, kg·m².
    pub fn j(&self) -> f64 {
        self.d.j
    }
    /// Polar moment of inertia J_z, kg·m².
    pub fn jz(&self) -> f64 {
        self.d.jz
    }
    /// Eccentricity ε, m.
    pub fn eccentricity(&self) -> f64 {
        self.d.eccentricity
    }
    /// Ball drag D, N·m·s.
    pub fn drag(&self) -> f64 {
        self.d.drag
    }
    /// Translational damping c_t, N·s/m.
    pub fn c_t(&self) -> f64 {
        self.d.c_t
    }
    /// Rotational damping c_r, N·m·s.
    pub fn c_r(&self) -> f64 {
        self.d.c_r
    }
    /// Spin speed ω, rad/s.
    pub fn omega(&self) -> f64 {
        self.d.omega
    }
    /// Number of balls n.
    pub fn n_balls(&self) -> usize {
        self.d.n_balls
    }
    /// Number of degrees of freedom: the rotor's coordinates and the n ball angles (n + 4 for
    /// the paper's rotor: x, y, α, β, φ_1…φ_n; n + 2 for the Jeffcott rotor; n + 4 for the
    /// rigid two-plane rotor, the balls of the race at +z first).
    pub fn ndof(&self) -> usize {
        self.d.n_balls + self.rotor.rotor_ndof()
    }

    /// The same system in the units mass = M, length = R, time = 1/ω0. Its ω0 is 1, its
    /// eigenvalues are λ/ω0 and its lengths are lengths/R; angles are unchanged. Stability
    /// analyses work on this scaled problem (entries of order one instead of 1e-3 … 1e5).
    pub fn nondimensional(&self) -> Params {
        let d = &self.d;
        let w0 = self.omega0();
        let (mm, rr) = (d.mass_rotor, d.radius);
        let l = d.length / rr;
        Params {
            d: Dimensional {
                mass_rotor: 1.0,
                mass_ball: d.mass_ball / mm,
                radius: 1.0,
                length: l,
                // EI/(M R^3 ω0^2) = L^3/(12 R^3), exactly what makes ω0 = 1.
                ei: l * l * l / 12.0,
                j: d.j / (mm * rr * rr),
                jz: d.jz / (mm * rr * rr),
                eccentricity: d.eccentricity / rr,
                drag: d.drag / (mm * rr * rr * w0),
                c_t: d.c_t / (mm * w0),
                c_r: d.c_r / (mm * rr * rr * w0),
                omega: d.omega / w0,
                n_balls: d.n_balls,
            },
            rotor: self.rotor,
            ext: self.ext,
        }
    }

    /// [`Params::with`] of `p` for many values (a map row): see [`ParamSweep`].
    ///
    /// ```
    /// use abbsim_core::{Param, Params};
    /// let row = Params::paper().with(Param::MassRatio, 0.02).unwrap();
    /// let sweep = row.sweep(Param::OmegaRatio);
    /// for w in [0.0, 0.3, 1.0, 4.9] {
    ///     assert_eq!(sweep.at(w).unwrap(), row.with(Param::OmegaRatio, w).unwrap());
    /// }
    /// assert_eq!(
    ///     sweep.at(-1.0).unwrap_err().to_string(),
    ///     row.with(Param::OmegaRatio, -1.0).unwrap_err().to_string()
    /// );
    /// ```
    pub fn sweep(&self, p: Param) -> ParamSweep {
        let omega = (p == Param::OmegaRatio)
            .then(|| self.omega_sweep())
            .flatten();
        ParamSweep {
            base: *self,
            param: p,
            omega,
        }
    }

    /// The value-independent parts of `with(OmegaRatio, ·)`, or None when its
    /// value-independent checks fail (then every value takes [`Params::with`]). They are the
    /// checks of `with` at ω/ω0 = 0, where every product with ω is 0 (or NaN if its factor is
    /// not finite, which fails at every value).
    fn omega_sweep(&self) -> Option<OmegaSweep> {
        let mut r = self.ratios();
        let current = r.omega_ratio;
        r.omega_ratio = 0.0;
        let rebuilt = Params::from_ratios(r).ok()?.d;
        let mut d = self.d;
        d.omega = rebuilt.omega;
        Params::new(d).ok()?;
        Some(OmegaSweep {
            current,
            omega0_rebuilt: omega0_of(rebuilt.ei, rebuilt.mass_rotor, rebuilt.length),
            omega0: self.omega0(),
            rebuilt: OmegaProducts::of(&rebuilt),
            own: OmegaProducts::of(&self.d),
        })
    }

    /// The non-dimensional parameters ([`Params::nondimensional`]) of a set that differs from
    /// the one `self` was made from only in ω: `self` with ω replaced by `omega` (= ω/ω0 of
    /// that set), unchecked. Bit for bit that set's `nondimensional()` when `self` is the
    /// `nondimensional()` of a set equal to it but for ω ([`Params::same_but_omega`]), since no
    /// other field of the non-dimensional set depends on ω.
    pub(crate) fn with_nondimensional_omega(&self, omega: f64) -> Params {
        let mut p = *self;
        p.d.omega = omega;
        p
    }

    /// Whether `self` and `other` are equal, bit for bit, in every field but ω (the rotor and
    /// its rotor-specific slots included): then every quantity that does not involve ω is the
    /// same for both.
    pub(crate) fn same_but_omega(&self, other: &Params) -> bool {
        let (a, b) = (&self.d, &other.d);
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
        same(a.mass_rotor, b.mass_rotor)
            && same(a.mass_ball, b.mass_ball)
            && same(a.radius, b.radius)
            && same(a.length, b.length)
            && same(a.ei, b.ei)
            && same(a.j, b.j)
            && same(a.jz, b.jz)
            && same(a.eccentricity, b.eccentricity)
            && same(a.drag, b.drag)
            && same(a.c_t, b.c_t)
            && same(a.c_r, b.c_r)
            && a.n_balls == b.n_balls
            && self.rotor == other.rotor
            && self.ext.iter().zip(&other.ext).all(|(x, y)| same(*x, *y))
    }
}

/// `base.with(param, v)` for many values `v` of one parameter, as along a row of a stability
/// map ([`Params::sweep`]): the same results and the same errors, bit for bit, with the work
/// that does not depend on `v` done once.
///
/// For `omega_ratio` (the x axis of every figure of the paper) [`Params::with`] rebuilds the
/// whole dimensional set from the ratios ([`Params::from_ratios`], three square roots) and
/// validates it twice ([`Params::new`], the ratio view again each time), only to copy ω into
/// `base`. Of all that only ω = v·ω0′ depends on v (ω0′ the ω0 of the rebuilt set, whose L is
/// (L/R)·R) and the checks that involve ω: v, ω and the two ω/ω0 finite and ≥ 0, and the
/// products with ω of each set (Mεω², mR²ω², (M + nm)ω², (J_z + J)ω², c_tω, mRω², c_rω, Dω),
/// formed with the same association as [`Params::new`] forms them. [`ParamSweep::at`] computes
/// those, and returns `base` with that ω when they all pass and the value-independent checks
/// passed once (they are the checks of `with` at ω/ω0 = 0); otherwise (an error, or a row whose
/// value-independent checks fail) it calls [`Params::with`] itself, so every error is
/// `with`'s. A value equal to `base`'s `omega_ratio` returns `base` unchanged, as `with` does.
/// Other parameters call [`Params::with`].
#[derive(Debug, Clone, Copy)]
pub struct ParamSweep {
    base: Params,
    param: Param,
    omega: Option<OmegaSweep>,
}

/// The value-independent parts of `with(OmegaRatio, ·)` (see [`ParamSweep`]).
#[derive(Debug, Clone, Copy)]
struct OmegaSweep {
    /// `base.ratios().omega_ratio`.
    current: f64,
    /// ω0 of the set that [`Params::from_ratios`] rebuilds, and of `base`.
    omega0_rebuilt: f64,
    omega0: f64,
    /// The coefficients of ω in the checks of the rebuilt set and of `base` (see
    /// [`OmegaProducts`]).
    rebuilt: OmegaProducts,
    own: OmegaProducts,
}

/// The factors of ω and ω² in the derived checks of [`Params::new`], associated as there:
/// `M·ε`, `m·R·R`, `M + n·m`, `J_z + J`, `c_t`, `m·R`, `c_r`, `D`.
#[derive(Debug, Clone, Copy)]
struct OmegaProducts {
    m_eps: f64,
    m_r2: f64,
    m_total: f64,
    j_sum: f64,
    c_t: f64,
    m_r: f64,
    c_r: f64,
    drag: f64,
}

impl OmegaProducts {
    fn of(d: &Dimensional) -> Self {
        OmegaProducts {
            m_eps: d.mass_rotor * d.eccentricity,
            m_r2: d.mass_ball * d.radius * d.radius,
            m_total: d.mass_rotor + d.n_balls as f64 * d.mass_ball,
            j_sum: d.jz + d.j,
            c_t: d.c_t,
            m_r: d.mass_ball * d.radius,
            c_r: d.c_r,
            drag: d.drag,
        }
    }

    /// Whether every ω-dependent derived check of [`Params::new`] passes at ω = `w` for the
    /// set with ω0 = `omega0` (each finite and ≥ 0).
    #[inline]
    fn pass(&self, w: f64, omega0: f64) -> bool {
        all_nonneg(&[
            w / omega0,
            self.m_eps * w * w,
            self.m_r2 * w * w,
            self.m_total * w * w,
            self.j_sum * w * w,
            self.c_t * w,
            self.m_r * w * w,
            self.c_r * w,
            self.drag * w,
        ])
    }
}

/// Whether every value is finite and ≥ 0: [`all_pass`] with `positive = false` throughout.
#[inline(always)]
fn all_nonneg<const N: usize>(vals: &[f64; N]) -> bool {
    all_pass(&vals.map(|v| ("", v, false)))
}

impl ParamSweep {
    /// `base.with(param, value)` (see the type's docs).
    ///
    /// # Errors
    /// Exactly those of [`Params::with`].
    #[inline]
    pub fn at(&self, value: f64) -> Result<Params> {
        if let Some(o) = &self.omega {
            if value == o.current {
                return Ok(self.base);
            }
            let w = value * o.omega0_rebuilt;
            if all_nonneg(&[value, w])
                && o.rebuilt.pass(w, o.omega0_rebuilt)
                && o.own.pass(w, o.omega0)
            {
                let mut p = self.base;
                p.d.omega = w;
                return Ok(p);
            }
        }
        self.base.with(self.param, value)
    }

    /// The parameters the values are set on.
    pub fn base(&self) -> &Params {
        &self.base
    }

    /// The parameter swept.
    pub fn param(&self) -> Param {
        self.param
    }
}

fn omega0_of(ei: f64, mass_rotor: f64, length: f64) -> f64 {
    (12.0 * ei / (mass_rotor * length * length * length)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn paper_values() {
        let p = Params::paper();
        assert!((p.omega0() - 120_000f64.sqrt()).abs() < 1e-12);
        assert_eq!(p.mass_ball(), 0.01);
        assert!((p.length() - 0.1).abs() < 1e-17);
        assert!((p.j() - 0.0025).abs() < 1e-18);
        assert!((p.jz() - 0.005).abs() < 1e-18);
        assert!((p.eccentricity() - 0.001).abs() < 1e-18);
        assert_eq!(p.n_balls(), 2);
        // c_t = 4 ζ_t sqrt(3 M EI / L^3) = 0.04 sqrt(30000)
        assert!((p.c_t() - 0.04 * 30_000f64.sqrt()).abs() < 1e-12);
        // c_r = 4 ζ_r sqrt(J EI / L) = 0.04 * 0.5
        assert!((p.c_r() - 0.02).abs() < 1e-15);
        // D = 0.01 m R^2 ω0
        assert!((p.drag() - 0.01 * 0.01 * 0.01 * p.omega0()).abs() < 1e-18);
        assert!((p.omega() - p.omega0()).abs() < 1e-12);
    }

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    fn random_ratios(rng: &mut ChaCha8Rng) -> Ratios {
        let mut lg = |lo: f64, hi: f64| 10f64.powf(rng.random_range(lo..hi));
        Ratios {
            omega_ratio: lg(-3.0, 1.0),
            mass_ratio: lg(-4.0, 0.0),
            eccentricity_ratio: lg(-5.0, -1.0),
            drag_ratio: lg(-4.0, 1.0),
            zeta_t: lg(-4.0, 0.0),
            zeta_r: lg(-4.0, 0.0),
            length_ratio: lg(-1.0, 1.0),
            inertia_ratio: lg(-2.0, 0.0),
            polar_inertia_ratio: lg(-2.0, 0.3),
            mass_rotor: lg(-2.0, 3.0),
            radius: lg(-3.0, 0.0),
            ei: lg(-1.0, 4.0),
            n_balls: 1 + (lg(0.0, 1.0) as usize % 6),
        }
    }

    /// ratios -> dimensional -> ratios. Exact equality is not attainable in IEEE arithmetic
    /// ((a*b)/b need not equal a); the contract is agreement to a few units in the last place,
    /// and the test records the worst case it met.
    #[test]
    fn ratio_round_trip_to_rounding() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0u64;
        for _ in 0..20_000 {
            let r = random_ratios(&mut rng);
            let back = Params::from_ratios(r).expect("valid ratios").ratios();
            let pairs = [
                (r.omega_ratio, back.omega_ratio),
                (r.mass_ratio, back.mass_ratio),
                (r.eccentricity_ratio, back.eccentricity_ratio),
                (r.drag_ratio, back.drag_ratio),
                (r.zeta_t, back.zeta_t),
                (r.zeta_r, back.zeta_r),
                (r.length_ratio, back.length_ratio),
                (r.inertia_ratio, back.inertia_ratio),
                (r.polar_inertia_ratio, back.polar_inertia_ratio),
            ];
            for (a, b) in pairs {
                worst = worst.max(ulps(a, b));
            }
            assert_eq!(r.mass_rotor, back.mass_rotor);
            assert_eq!(r.radius, back.radius);
            assert_eq!(r.ei, back.ei);
            assert_eq!(r.n_balls, back.n_balls);
            // and dimensional -> params -> dimensional is exact (no arithmetic involved)
            let p = Params::from_ratios(r).expect("valid");
            assert_eq!(
                Params::new(p.dimensional()).expect("valid").dimensional(),
                p.dimensional()
            );
        }
        assert!(worst <= 8, "worst round-trip error {worst} ulp");
    }

    #[test]
    fn nondimensional_has_unit_omega0_and_same_ratios() {
        let p = Params::paper().with(Param::OmegaRatio, 3.0).expect("valid");
        let q = p.nondimensional();
        assert!((q.omega0() - 1.0).abs() < 1e-15);
        let (a, b) = (p.ratios(), q.ratios());
        for (x, y) in [
            (a.omega_ratio, b.omega_ratio),
            (a.mass_ratio, b.mass_ratio),
            (a.eccentricity_ratio, b.eccentricity_ratio),
            (a.drag_ratio, b.drag_ratio),
            (a.zeta_t, b.zeta_t),
            (a.zeta_r, b.zeta_r),
            (a.length_ratio, b.length_ratio),
            (a.inertia_ratio, b.inertia_ratio),
        ] {
            assert!((x - y).abs() <= 1e-14 * x.abs().max(1e-300), "{x} vs {y}");
        }
    }

    fn base() -> Dimensional {
        Params::paper().dimensional()
    }

    /// Each rule fires on a bad value and lets a valid neighbour pass.
    #[test]
    fn every_dimensional_rule_fires_and_neighbour_passes() {
        type Setter = fn(&mut Dimensional, f64);
        let positive: [(&str, Setter); 7] = [
            ("M", |d, v| d.mass_rotor = v),
            ("m", |d, v| d.mass_ball = v),
            ("R", |d, v| d.radius = v),
            ("L", |d, v| d.length = v),
            ("EI", |d, v| d.ei = v),
            ("J", |d, v| d.j = v),
            ("Jz", |d, v| d.jz = v),
        ];
        let nonneg: [(&str, Setter); 5] = [
            ("eps", |d, v| d.eccentricity = v),
            ("D", |d, v| d.drag = v),
            ("c_t", |d, v| d.c_t = v),
            ("c_r", |d, v| d.c_r = v),
            ("omega", |d, v| d.omega = v),
        ];
        let fires = |set: Setter, v: f64, name: &str| {
            let mut d = base();
            set(&mut d, v);
            match Params::new(d) {
                Err(AbbError::Parameter { name: n, value, .. }) => {
                    assert_eq!(n, name);
                    assert!(value.to_bits() == v.to_bits() || (value.is_nan() && v.is_nan()));
                }
                other => panic!("{name} = {v} should be rejected, got {other:?}"),
            }
        };
        let passes = |set: Setter, v: f64, name: &str| {
            let mut d = base();
            set(&mut d, v);
            assert!(Params::new(d).is_ok(), "{name} = {v} should pass");
        };
        for (name, set) in positive {
            for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                fires(set, bad, name);
            }
            let good = match name {
                "M" => 1.0,
                "m" => 1e-3,
                "R" | "L" => 0.05,
                "EI" => 1.0,
                _ => 1e-3,
            };
            passes(set, good, name);
            passes(set, f64::MIN_POSITIVE.sqrt().sqrt().max(good * 1e-3), name);
        }
        for (name, set) in nonneg {
            for bad in [-1e-12, -1.0, f64::NAN, f64::INFINITY] {
                fires(set, bad, name);
            }
            passes(set, 0.0, name);
            passes(set, 1e-6, name);
        }
        let mut d = base();
        d.n_balls = 0; // the rotor without a balancer: valid since issue 12
        assert!(Params::new(d).is_ok());
        d.n_balls = MAX_BALLS + 1;
        assert!(
            matches!(Params::new(d), Err(AbbError::Parameter { ref name, .. }) if name == "n_balls")
        );
        d.n_balls = 1;
        assert!(Params::new(d).is_ok());
        d.n_balls = MAX_BALLS;
        assert!(Params::new(d).is_ok());
    }

    #[test]
    fn derived_overflow_is_rejected() {
        let mut d = base();
        d.mass_rotor = 1e-320; // ω0 = sqrt(12 EI/(M L^3)) overflows
        assert!(
            matches!(Params::new(d), Err(AbbError::Parameter { ref name, .. }) if name.starts_with("omega0"))
        );
        let mut d = base();
        d.omega = 1e200; // ω² overflows
        assert!(Params::new(d).is_err());
        let mut d = base();
        d.omega = 1e3;
        assert!(Params::new(d).is_ok());
    }

    #[test]
    fn every_ratio_rule_fires_and_neighbour_passes() {
        type Setter = fn(&mut Ratios, f64);
        let rules: [(&str, Setter, bool); 9] = [
            ("omega_ratio", |r, v| r.omega_ratio = v, false),
            ("mass_ratio", |r, v| r.mass_ratio = v, true),
            ("eccentricity_ratio", |r, v| r.eccentricity_ratio = v, false),
            ("drag_ratio", |r, v| r.drag_ratio = v, false),
            ("zeta_t", |r, v| r.zeta_t = v, false),
            ("zeta_r", |r, v| r.zeta_r = v, false),
            ("length_ratio", |r, v| r.length_ratio = v, true),
            ("inertia_ratio", |r, v| r.inertia_ratio = v, true),
            (
                "polar_inertia_ratio",
                |r, v| r.polar_inertia_ratio = v,
                true,
            ),
        ];
        for (name, set, positive) in rules {
            let mut bads = vec![-0.5, f64::NAN, f64::INFINITY];
            if positive {
                bads.push(0.0);
            }
            for bad in bads {
                let mut r = Ratios::paper();
                set(&mut r, bad);
                match Params::from_ratios(r) {
                    Err(AbbError::Parameter { name: n, .. }) => assert_eq!(n, name),
                    other => panic!("{name} = {bad} should be rejected, got {other:?}"),
                }
            }
            let mut r = Ratios::paper();
            set(&mut r, if positive { 0.3 } else { 0.0 });
            assert!(
                Params::from_ratios(r).is_ok(),
                "{name} neighbour should pass"
            );
            // and through `with`
            let p: Param = name.parse().expect("known name");
            assert!(Params::paper().with(p, -0.5).is_err());
            assert!(Params::paper().with(p, 0.3).is_ok());
        }
    }

    /// `with` on a ratio changes exactly the dimensional fields that ratio determines; the same
    /// value gives back equal parameters (issue 11: `with(OmegaRatio, 1.0)` moved c_t, c_r).
    #[test]
    fn with_ratio_changes_only_what_it_determines() {
        let names = |d: &Dimensional| {
            [
                ("M", d.mass_rotor),
                ("m", d.mass_ball),
                ("R", d.radius),
                ("L", d.length),
                ("EI", d.ei),
                ("J", d.j),
                ("Jz", d.jz),
                ("eps", d.eccentricity),
                ("D", d.drag),
                ("c_t", d.c_t),
                ("c_r", d.c_r),
                ("omega", d.omega),
            ]
        };
        let determines: [(Param, &[&str]); 9] = [
            (Param::OmegaRatio, &["omega"]),
            (Param::MassRatio, &["m", "D"]),
            (Param::EccentricityRatio, &["eps"]),
            (Param::DragRatio, &["D"]),
            (Param::ZetaT, &["c_t"]),
            (Param::ZetaR, &["c_r"]),
            (Param::LengthRatio, &["L", "omega", "D", "c_t", "c_r"]),
            (Param::InertiaRatio, &["J", "c_r"]),
            (Param::PolarInertiaRatio, &["Jz"]),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2_000 {
            let p = Params::from_ratios(random_ratios(&mut rng)).expect("valid ratios");
            for &(param, fields) in &determines {
                let v = p.get(param);
                assert_eq!(p.with(param, v).expect("same value"), p, "{param}");
                let q = p.with(param, v * 1.3).expect("valid");
                for ((name, a), (_, b)) in names(&p.d).into_iter().zip(names(&q.d)) {
                    assert_eq!(a != b, fields.contains(&name), "{param}: {name}");
                }
                assert!(ulps(q.get(param), v * 1.3) <= 8, "{param}");
            }
        }
        let p = Params::paper();
        assert_eq!(p.with(Param::OmegaRatio, 1.0).expect("valid"), p);
    }

    #[test]
    fn with_keeps_the_right_things() {
        let p = Params::paper();
        let q = p.with(Param::MassRatio, 0.02).expect("valid");
        assert!((q.ratios().drag_ratio - 0.01).abs() < 1e-15);
        assert!((q.drag() - 2.0 * p.drag()).abs() < 1e-15);
        let q = p.with(Param::MassBall, 0.02).expect("valid");
        assert_eq!(q.drag(), p.drag());
        assert!((q.ratios().drag_ratio - 0.005).abs() < 1e-15);
        assert!(p.with(Param::NBalls, 2.5).is_err());
        assert_eq!(p.with(Param::NBalls, 3.0).expect("valid").n_balls(), 3);
        for param in Param::ALL {
            let v = p.get(param);
            let back = p.with(param, v).expect("same value is valid");
            assert!((back.get(param) - v).abs() <= 1e-14 * v.abs(), "{param}");
            assert_eq!(param.name().parse::<Param>().expect("round trip"), param);
        }
        assert!("nonsense".parse::<Param>().is_err());
    }
}

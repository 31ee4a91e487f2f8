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

mod kind;
mod presets;
mod sweep;
mod table;
#[cfg(test)]
mod tests;
mod validate;

pub use kind::RotorKind;
pub use sweep::ParamSweep;
pub use table::{Access, Domain, EXTENSION_SLOTS, ParamSpec, TABLE};
use validate::{check_domain, n_balls_from};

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
    /// μ_s: static rolling-resistance coefficient of every ball (dimensionless; 0: none).
    MuStatic,
    /// μ_k ≤ μ_s: kinetic rolling-resistance coefficient of every ball (dimensionless).
    MuKinetic,
    /// δ, |δ| < 1: anisotropy of the supports' stiffness, stationary frame: the x–z plane's
    /// stiffness × (1 + δ), the y–z plane's × (1 − δ) (dimensionless; 0: isotropic).
    Anisotropy,
}

impl Param {
    /// All parameters, dimensional first.
    pub const ALL: [Param; 28] = [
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
        Param::MuStatic,
        Param::MuKinetic,
        Param::Anisotropy,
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

/// The error of [`Params::with`] for a parameter that the rotor `rotor` does not have (its
/// equations do not use it: a map over it would be flat, a change silently ignored).
#[cold]
#[inline(never)]
fn not_of_rotor(spec: &ParamSpec, rotor: RotorKind, value: f64) -> AbbError {
    let names: Vec<&str> = spec.rotors.iter().map(|r| r.name()).collect();
    AbbError::parameter(
        spec.name,
        value,
        format!(
            "is not a parameter of the {} rotor (its equations do not use it); rotors that have it: {}",
            rotor.name(),
            names.join(", ")
        ),
    )
}

/// Validated physical parameters (SI units). See the module docs for the fields and rules.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Params {
    d: Dimensional,
    rotor: RotorKind,
    /// Rotor-specific parameters without a field in [`Dimensional`] ([`Access::Extension`]).
    ext: [f64; EXTENSION_SLOTS],
}

/// Largest rolling-resistance coefficient accepted (μ_s, μ_k ≤ 1: a lever arm of at most the
/// ball's radius).
pub const MU_MAX: f64 = 1.0;

/// The rule of the supports' anisotropy δ ([`Param::Anisotropy`]): finite and |δ| < 1.
///
/// # Errors
/// [`AbbError::Parameter`] naming `anisotropy` and the value.
pub fn check_anisotropy(delta: f64) -> Result<()> {
    if delta.is_finite() && delta.abs() < 1.0 {
        return Ok(());
    }
    Err(AbbError::parameter(
        "anisotropy",
        delta,
        "must be finite with |anisotropy| < 1 (the supports' stiffness is (1 + anisotropy) in x \
         and (1 - anisotropy) in y, both > 0)",
    ))
}

/// The one rule of a pair of rolling-resistance coefficients, wherever they are given (the
/// parameters, a race, a balancer): each finite and in [0, [`MU_MAX`]], and `mu_kinetic` ≤
/// `mu_static`. `prefix` goes before the names in the error (`"balancers[1]."`).
///
/// # Errors
/// [`AbbError::Parameter`] naming `{prefix}mu_static` or `{prefix}mu_kinetic` and the value.
pub fn check_friction(prefix: &str, mu_static: f64, mu_kinetic: f64) -> Result<()> {
    for (name, v) in [("mu_static", mu_static), ("mu_kinetic", mu_kinetic)] {
        if !(v.is_finite() && (0.0..=MU_MAX).contains(&v)) {
            return Err(AbbError::parameter(
                format!("{prefix}{name}"),
                v,
                format!("must be finite and in [0, {MU_MAX}]"),
            ));
        }
    }
    if mu_kinetic > mu_static {
        return Err(AbbError::parameter(
            format!("{prefix}mu_kinetic"),
            mu_kinetic,
            format!(
                "must not exceed {prefix}mu_static = {mu_static} (kinetic friction is at most \
                 static; set both together)"
            ),
        ));
    }
    Ok(())
}

impl Params {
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
    /// for `n_balls` the value must also be a whole number; and naming the parameter if the
    /// rotor of `self` does not have it ([`ParamSpec::rotors`]: e.g. `couple` on
    /// `stodola-green`, `zeta_r` on `jeffcott`), whatever the value.
    pub fn with(&self, p: Param, value: f64) -> Result<Params> {
        let spec = p.spec();
        if !spec.rotors.contains(&self.rotor) {
            return Err(not_of_rotor(spec, self.rotor, value));
        }
        if let Access::Ratio { get, set, copy } = spec.access {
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
            return match p {
                Param::MuStatic => self.with_friction(value, self.mu_kinetic()),
                Param::MuKinetic => self.with_friction(self.mu_static(), value),
                Param::Anisotropy => {
                    check_anisotropy(value)?;
                    let mut q = *self;
                    q.ext[i] = value;
                    Ok(q)
                }
                _ => {
                    let mut q = *self;
                    q.ext[i] = value;
                    Ok(q)
                }
            };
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
        check_anisotropy(q.anisotropy())?;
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

    /// The supports' anisotropy δ ([`Param::Anisotropy`]; 0: isotropic).
    pub fn anisotropy(&self) -> f64 {
        self.get(Param::Anisotropy)
    }

    /// Static rolling-resistance coefficient μ_s of every ball (0 unless set; see
    /// [`crate::model::friction`]).
    pub fn mu_static(&self) -> f64 {
        self.get(Param::MuStatic)
    }

    /// Kinetic rolling-resistance coefficient μ_k of every ball (0 unless set).
    pub fn mu_kinetic(&self) -> f64 {
        self.get(Param::MuKinetic)
    }

    /// `self` with both friction coefficients: `mu_static` ≥ `mu_kinetic` ≥ 0, each at most
    /// [`MU_MAX`] = 1 (dimensionless).
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming `mu_static` or `mu_kinetic` out of its domain, or
    /// `mu_kinetic` above `mu_static`.
    pub fn with_friction(&self, mu_static: f64, mu_kinetic: f64) -> Result<Params> {
        check_friction("", mu_static, mu_kinetic)?;
        let mut q = *self;
        q.set_friction(mu_static, mu_kinetic);
        Ok(q)
    }

    /// Set the friction slots without checks (for [`crate::Model::with_friction`], which
    /// checked them).
    pub(crate) fn set_friction(&mut self, mu_static: f64, mu_kinetic: f64) {
        for (p, v) in [(Param::MuStatic, mu_static), (Param::MuKinetic, mu_kinetic)] {
            if let Access::Extension(i) = p.spec().access {
                self.ext[i] = v;
            }
        }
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
}

pub(crate) fn omega0_of(ei: f64, mass_rotor: f64, length: f64) -> f64 {
    (12.0 * ei / (mass_rotor * length * length * length)).sqrt()
}

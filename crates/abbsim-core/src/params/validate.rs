//! Validation of parameter sets: the domain rule of every field and ratio, the derived
//! quantities that must stay representable, and the two validating constructors
//! [`Params::new`] (dimensional) and [`Params::from_ratios`].

use super::table::{Access, Domain, TABLE};
use super::{Dimensional, MAX_BALLS, Params, Ratios, RotorKind, omega0_of};
use crate::error::{AbbError, Result};

/// A ball count given as a real number: a whole number in 0..=[`MAX_BALLS`].
pub(super) fn n_balls_from(value: f64) -> Result<usize> {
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

#[inline]
pub(super) fn passes(value: f64, positive: bool) -> bool {
    value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 }
}

// The checks run on every `Params::with` (a map cell), so the success path is inlined and
// builds nothing; the error (its strings) is built out of line.
#[inline]
pub(super) fn check(name: &str, value: f64, positive: bool) -> Result<()> {
    if passes(value, positive) {
        Ok(())
    } else {
        Err(check_error(name, value, positive))
    }
}

#[cold]
#[inline(never)]
pub(super) fn check_error(name: &str, value: f64, positive: bool) -> AbbError {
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
pub(super) fn check_domain(name: &str, value: f64, domain: Domain) -> Result<()> {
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
pub(super) fn all_pass<const N: usize>(checks: &[(&'static str, f64, bool); N]) -> bool {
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
pub(super) fn check_all<const N: usize>(checks: &[(&'static str, f64, bool); N]) -> Result<()> {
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
pub(super) fn fields_pass(d: &Dimensional) -> bool {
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
pub(super) fn ratios_pass(r: &Ratios) -> bool {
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
pub(super) fn derived_error(
    ratio: &str,
    given: f64,
    what: &str,
    v: f64,
    positive: bool,
) -> AbbError {
    AbbError::parameter(
        ratio,
        given,
        format!(
            "gives {what} = {v:e}, which must be finite and {}",
            if positive { "> 0" } else { ">= 0" }
        ),
    )
}

pub(super) fn check_balls(n: usize) -> Result<()> {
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
            ext: super::table::EXTENSION_DEFAULTS,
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
}

//! `abbsim params`: the baseline parameters, optionally changed by name.

use abbsim_core::{AbbError, Param, Params, RotorKind};

/// Options of `abbsim params`.
#[derive(clap::Args)]
pub struct Args {
    /// Changes as NAME=VALUE (dimensional names or ratios), applied in order; `rotor=NAME`
    /// picks the rotor model: `stodola-green` (the default, the paper's), `jeffcott` or
    /// `rigid-two-plane` (the rotor of Rodrigues et al. 2011, with `couple`,
    /// `imbalance_phase` and `race_ratio`).
    #[arg(value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Spin speed ω/ω0 (applied after the changes).
    #[arg(long, allow_negative_numbers = true)]
    omega_ratio: Option<f64>,
}

/// Parse `NAME=VALUE` pairs and apply them to the paper's baseline (`rotor=NAME` selects the
/// rotor model).
pub fn params_from_assignments(set: &[String]) -> Result<Params, AbbError> {
    let mut p = Params::paper();
    for s in set {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| AbbError::option("assignment", s, "must be NAME=VALUE"))?;
        if name.trim() == "rotor" {
            p = p.with_rotor(value.trim().parse::<RotorKind>()?);
            continue;
        }
        let param: Param = name.trim().parse()?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| AbbError::option(name.trim(), value, "must be a number"))?;
        p = p.with(param, v)?;
    }
    Ok(p)
}

/// Run `abbsim params`.
pub fn run(a: Args) -> Result<i32, AbbError> {
    let mut p = params_from_assignments(&a.set)?;
    if let Some(w) = a.omega_ratio {
        p = p.with(Param::OmegaRatio, w)?;
    }
    for param in Param::ALL {
        say!(
            "{:>20} = {:<24} {}",
            param.name(),
            p.get(param),
            param.unit()
        );
    }
    say!("{:>20} = {:<24} rad/s", "omega0", p.omega0());
    say!("{:>20} = {}", "rotor", p.rotor());
    Ok(0)
}

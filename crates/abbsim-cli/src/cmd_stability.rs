//! `abbsim stability`: the stability of the balanced state at one parameter set.
//!
//! ```text
//! abbsim stability --omega-ratio 3 [--set NAME=VALUE ...]
//! abbsim stability --system rotor.toml [--omega-ratio 3] [--set QUANTITY=VALUE ...]
//! ```
//! prints the verdict, the spectral abscissa (rad/s and in units of ω0), the Routh–Hurwitz
//! verdict and the eigenvalues (rad/s and λ/ω0), sorted by decreasing real part.

use std::path::PathBuf;

use abbsim_core::Param;
use abbsim_core::system::Quantity;
use abbsim_core::{Model, stability};

use crate::{CliError, cmd_params, system_arg};

/// Options of `abbsim stability`.
#[derive(clap::Args)]
pub struct Args {
    /// Spin speed ω/ω0 (applied after --set).
    #[arg(long, allow_negative_numbers = true)]
    omega_ratio: Option<f64>,
    /// Changes to the baseline, NAME=VALUE (with --system: the system's quantities).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors; ratios of omega0 then use the system's omega0.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
}

/// Run `abbsim stability`.
pub fn run(a: Args) -> Result<i32, CliError> {
    let (w0, rep, ratio) = match &a.system {
        Some(path) => {
            let mut s = system_arg::load(path, &a.set)?;
            let (w0, mut model) = system_arg::omega0(&s)?;
            if let Some(w) = a.omega_ratio {
                s = s.with(Quantity::Omega, w * w0)?;
                model = s.model()?;
            }
            say!("{}", system_arg::omega0_line(path, w0));
            say!("omega        = {:e} rad/s", s.omega);
            (w0, stability::analyze(&model)?, s.omega / w0)
        }
        None => {
            let mut p = cmd_params::params_from_assignments(&a.set)?;
            if let Some(w) = a.omega_ratio {
                p = p.with(Param::OmegaRatio, w)?;
            }
            let rep = stability::analyze(&Model::new(&p))?;
            (p.omega0(), rep, p.ratios().omega_ratio)
        }
    };
    say!("omega/omega0 = {}", ratio);
    say!("verdict      = {}", rep.verdict.name());
    if let Some(t) = rep.period {
        // anisotropic supports: a Floquet analysis over one period (guide: anisotropic)
        say!(
            "period       = {:e} s (Floquet analysis: anisotropic supports)",
            t
        );
        say!(
            "abscissa     = {:e} 1/s, the largest Floquet exponent ln|rho|/T ({:e} omega0)",
            rep.abscissa,
            rep.abscissa / w0
        );
        say!("multipliers ({}), |rho| and rho:", rep.multipliers.len());
        for z in &rep.multipliers {
            say!(
                "  {:>14.10}    {:>+24.16e} {:>+24.16e}i",
                z.norm(),
                z.re,
                z.im
            );
        }
        say!(
            "Floquet exponents ln(rho)/T ({}), 1/s and /omega0 (principal branch, spinning frame):",
            rep.eigenvalues.len()
        );
        for l in &rep.eigenvalues {
            say!(
                "  {:>+24.16e} {:>+24.16e}i    {:>+14.6e} {:>+14.6e}i",
                l.re,
                l.im,
                l.re / w0,
                l.im / w0
            );
        }
        return Ok(0);
    }
    say!(
        "abscissa     = {:e} rad/s ({:e} omega0)",
        rep.abscissa,
        rep.abscissa / w0
    );
    if let Some(rh) = rep.routh_hurwitz {
        say!("routh_hurwitz = {}", rh.name());
    }
    let mut ev = rep.eigenvalues.clone();
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    say!("eigenvalues ({}), rad/s and lambda/omega0:", ev.len());
    for l in ev {
        say!(
            "  {:>+24.16e} {:>+24.16e}i    {:>+14.6e} {:>+14.6e}i",
            l.re,
            l.im,
            l.re / w0,
            l.im / w0
        );
    }
    Ok(0)
}

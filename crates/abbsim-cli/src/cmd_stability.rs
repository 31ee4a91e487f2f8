//! `abbsim stability`: the stability of the balanced state at one parameter set.
//!
//! ```text
//! abbsim stability --omega-ratio 3 [--set NAME=VALUE ...]
//! ```
//! prints the verdict, the spectral abscissa (rad/s and in units of ω0), the Routh–Hurwitz
//! verdict and the eigenvalues (rad/s and λ/ω0), sorted by decreasing real part.

use abbsim_core::Param;
use abbsim_core::{Model, stability};

use crate::{CliError, cmd_params};

/// Options of `abbsim stability`.
#[derive(clap::Args)]
pub struct Args {
    /// Spin speed ω/ω0 (applied after --set).
    #[arg(long, allow_negative_numbers = true)]
    omega_ratio: Option<f64>,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

/// Run `abbsim stability`.
pub fn run(a: Args) -> Result<i32, CliError> {
    let mut p = cmd_params::params_from_assignments(&a.set)?;
    if let Some(w) = a.omega_ratio {
        p = p.with(Param::OmegaRatio, w)?;
    }
    let w0 = p.omega0();
    let rep = stability::analyze(&Model::new(&p))?;
    say!("omega/omega0 = {}", p.ratios().omega_ratio);
    say!("verdict      = {}", rep.verdict.name());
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

//! `abbsim onset`: every unstable/stable transition of the balanced state along ω/ω0.
//!
//! ```text
//! abbsim onset [--from 0] [--to 5] [--set NAME=VALUE ...]
//! abbsim onset --system rotor.toml [--from 0] [--to 5] [--set QUANTITY=VALUE ...]
//! ```
//! prints one line per transition: ω/ω0, ω in rad/s, and the verdicts below and above it.

use std::path::PathBuf;

use abbsim_core::{Model, stability};

use crate::{CliError, Host, cmd_params, interrupted, system_arg};

/// Options of `abbsim onset`.
#[derive(clap::Args)]
pub struct Args {
    /// Lower end of the ω/ω0 range (exclusive when 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    from: f64,
    /// Upper end of the ω/ω0 range.
    #[arg(long, allow_negative_numbers = true, default_value_t = 5.0)]
    to: f64,
    /// Changes to the baseline, NAME=VALUE (with --system: the system's quantities).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors; --from and --to are then ratios of the system's omega0.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
}

/// Run `abbsim onset`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    let (model, w0) = match &a.system {
        Some(path) => {
            let s = system_arg::load(path, &a.set)?;
            let (w0, model) = system_arg::omega0(&s)?;
            say!("{}", system_arg::omega0_line(path, w0));
            (model, w0)
        }
        None => {
            let p = cmd_params::params_from_assignments(&a.set)?;
            (Model::new(&p), p.omega0())
        }
    };
    // the transitions first: a bad range is an error before anything is printed
    let onsets =
        stability::onset_speeds_with_cancel(&model, a.from, a.to, &mut || host.cancelled())
            .map_err(interrupted)?;
    let w = model.natural_frequencies_per_pair()?;
    let (w1, w2) = (w[0], w.get(1).copied().unwrap_or(w[0]));
    say!(
        "natural frequencies without balls: omega1/omega0 = {:.9}, omega2/omega0 = {:.9}",
        w1 / w0,
        w2 / w0
    );
    say!(
        "{} transitions on {} < omega/omega0 <= {}:",
        onsets.len(),
        a.from,
        a.to
    );
    for o in onsets {
        say!(
            "  omega/omega0 = {:.10}  (omega = {:.6} rad/s): {} -> {}",
            o.omega_ratio,
            o.omega_ratio * w0,
            o.from.name(),
            o.to.name()
        );
    }
    Ok(0)
}

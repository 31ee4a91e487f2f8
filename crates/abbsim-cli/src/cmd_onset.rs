//! `abbsim onset`: every unstable/stable transition of the balanced state along ω/ω0.
//!
//! ```text
//! abbsim onset [--from 0] [--to 5] [--set NAME=VALUE ...]
//! ```
//! prints one line per transition: ω/ω0, ω in rad/s, and the verdicts below and above it.

use abbsim_core::{Model, stability};

use crate::{CliError, Host, cmd_params, interrupted};

/// Options of `abbsim onset`.
#[derive(clap::Args)]
pub struct Args {
    /// Lower end of the ω/ω0 range (exclusive when 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    from: f64,
    /// Upper end of the ω/ω0 range.
    #[arg(long, allow_negative_numbers = true, default_value_t = 5.0)]
    to: f64,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

/// Run `abbsim onset`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    let p = cmd_params::params_from_assignments(&a.set)?;
    let model = Model::new(&p);
    // the transitions first: a bad range is an error before anything is printed
    let onsets =
        stability::onset_speeds_with_cancel(&model, a.from, a.to, &mut || host.cancelled())
            .map_err(interrupted)?;
    let w = model.natural_frequencies_per_pair()?;
    let (w1, w2) = (w[0], w.get(1).copied().unwrap_or(w[0]));
    let w0 = p.omega0();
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

//! `abbsim runup`: a run-up through the critical speeds, a linear spin ramp then a hold, as
//! `abbsim simulate --spin ramp:FROM:TO:DURATION --t-end DURATION+HOLD` writes it.
//!
//! ```text
//! abbsim runup [--from 0.2] [--to 2.5] [--duration 10] [--hold 4] [--set NAME=VALUE ...]
//!              [--method generalized-alpha|dop853] [--points 2001] --out runup.csv [--png runup.png]
//!              [--system rotor.toml]
//! ```
//! Speeds are ratios of ω0, times in s. The CSV is `simulate`'s with the `omega` (rad/s) and
//! `torque` (N m, the drive torque the prescribed ramp needs) columns; `--set n_balls=0` gives
//! the rotor without its balancer, for comparison.

use std::path::PathBuf;

use abbsim_core::AbbError;

use crate::{CliError, Host, cmd_simulate};

/// Options of `abbsim runup`.
#[derive(clap::Args)]
pub struct Args {
    /// Spin speed at the start, ω/ω0.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    from: f64,
    /// Spin speed at the end of the ramp, ω/ω0.
    #[arg(long, default_value_t = 2.5, allow_negative_numbers = true)]
    to: f64,
    /// Duration of the linear ramp, s.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    duration: f64,
    /// Time at the final speed after the ramp, s.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    hold: f64,
    /// `generalized-alpha` (default) or `dop853`.
    #[arg(long, default_value = "generalized-alpha")]
    method: String,
    /// Number of evenly spaced output times (0: every accepted step).
    #[arg(long, default_value_t = 2001)]
    points: usize,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// CSV output file.
    #[arg(long)]
    out: PathBuf,
    /// PNG output file.
    #[arg(long)]
    png: Option<PathBuf>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors: --from and --to are ratios of the system's omega0, --set names its quantities.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
}

/// Run `abbsim runup`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    if !(a.hold.is_finite() && a.hold >= 0.0) {
        return Err(AbbError::option("hold", a.hold, "must be a finite time >= 0 s").into());
    }
    if !(a.duration.is_finite() && a.duration > 0.0) {
        return Err(AbbError::option("duration", a.duration, "must be a finite time > 0 s").into());
    }
    let spin = format!("ramp:{:?}:{:?}:{:?}", a.from, a.to, a.duration);
    let sim = cmd_simulate::Args::run_up(
        spin,
        a.duration + a.hold,
        a.method,
        a.points,
        a.set,
        a.out,
        a.png,
        a.system,
    );
    cmd_simulate::run(sim, host)
}

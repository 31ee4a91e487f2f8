//! `--system FILE`: a machine of one's own from its file (`abbsim-system/1`, JSON or TOML naming
//! an `.npz`; [`abbsim_core::system::io`]) instead of the built-in rotors' parameters. With it,
//! `--set NAME=VALUE` sets the system's named quantities (`omega`, `balancers[0].ball_mass`,
//! `rotor.K`, …; [`abbsim_core::system`]) and ratios of ω0 use the system's ω0: the lowest
//! undamped natural frequency of the rotor without balls (the frequency unit of its scaled
//! model).

use std::path::Path;

use abbsim_core::system::{System, io};
use abbsim_core::{AbbError, Model};

use crate::CliError;

/// The system of `path` with the assignments `set` (quantity names) applied in order.
pub(crate) fn load(path: &Path, set: &[String]) -> Result<System, CliError> {
    let mut s = io::load(path)?;
    for a in set {
        let (name, value) = a
            .split_once('=')
            .ok_or_else(|| AbbError::option("assignment", a, "must be NAME=VALUE"))?;
        let q = s.quantity(name.trim())?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| AbbError::option(name.trim(), value, "must be a number"))?;
        s = s.with(q, v)?;
    }
    Ok(s)
}

/// The system's ω0, rad/s, and its model.
pub(crate) fn omega0(s: &System) -> Result<(f64, Model), CliError> {
    let m = s.model()?;
    Ok((m.scales().omega0, m))
}

/// The header line that says which ω0 the ratios use.
pub(crate) fn omega0_line(path: &Path, w0: f64) -> String {
    format!(
        "system {}: omega0 = {w0:.10} rad/s (lowest natural frequency without balls)",
        path.display()
    )
}

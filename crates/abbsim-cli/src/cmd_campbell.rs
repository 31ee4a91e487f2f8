//! `abbsim campbell`: the Campbell diagram of the rotor (alone or with its balancer) as CSV and
//! PNG, and its forward synchronous critical speeds.
//!
//! ```text
//! abbsim campbell [--from 0] [--to 3] [--points 61] [--balancer] [--set NAME=VALUE ...]
//!                 [--out campbell.csv] [--png campbell.png]
//! ```
//! The CSV has one row per (speed, mode): `omega_ratio,omega,mode,line,frequency,re,im,whirl,
//! log_dec,damping_ratio,rotor_share,ball_share,stable` (rad/s; `re, im` the stationary-frame
//! eigenvalue, `line` the tracked line). The PNG shows each tracked line's frequency with the 1×
//! line (upper panel) and its damping ratio (lower panel).

use std::fmt::Write as _;
use std::path::PathBuf;

use abbsim_core::modal;
use abbsim_core::{AbbError, Model};
use abbsim_sweep::plot::{self, Panel};
use abbsim_sweep::write::WriteError;

use crate::{CliError, Host, cmd_params, interrupted, system_arg};

/// Options of `abbsim campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// Lowest spin speed, ω/ω0.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    from: f64,
    /// Highest spin speed, ω/ω0.
    #[arg(long, allow_negative_numbers = true, default_value_t = 3.0)]
    to: f64,
    /// Number of equally spaced speeds (≥ 2).
    #[arg(long, default_value_t = 61)]
    points: usize,
    /// The modes of the rotor with its balancer about the balanced state.
    #[arg(long)]
    balancer: bool,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors; --from and --to are then ratios of the system's omega0 and --set names its
    /// quantities.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
    /// CSV output file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// PNG output file.
    #[arg(long)]
    png: Option<PathBuf>,
}

/// Run `abbsim campbell`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    if let Some(out) = &a.out {
        crate::check_output_file("out", out)?;
    }
    if let Some(png) = &a.png {
        crate::check_output_file("png", png)?;
    }
    let (model, w0, what) = match &a.system {
        Some(path) => {
            let s = system_arg::load(path, &a.set)?;
            let (w0, model) = system_arg::omega0(&s)?;
            (model, w0, format!("system {}", path.display()))
        }
        None => {
            let p = cmd_params::params_from_assignments(&a.set)?;
            (
                Model::new(&p),
                p.omega0(),
                format!("{} rotor", p.rotor().name()),
            )
        }
    };
    if !(2..=100_000).contains(&a.points) {
        return Err(AbbError::option("points", a.points, "must be 2 to 100000").into());
    }
    if !(a.from.is_finite() && a.from >= 0.0) {
        return Err(AbbError::option("from", a.from, "must be finite and >= 0").into());
    }
    if !(a.to.is_finite() && a.to > a.from) {
        return Err(AbbError::option(
            "to",
            a.to,
            format!("must be finite and greater than from = {}", a.from),
        )
        .into());
    }
    let n = a.points;
    let omega: Vec<f64> = (0..n)
        .map(|i| w0 * (a.from + (a.to - a.from) * i as f64 / (n - 1) as f64))
        .collect();
    let c = modal::campbell_with_cancel(&model, &omega, a.balancer, &mut || host.cancelled())
        .map_err(interrupted)?;
    let crit = modal::critical_speeds(&model, omega[0], omega[n - 1])?;
    let m = c.n_modes;
    say!(
        "Campbell diagram of the {}{}: {} speeds, {} modes; omega0 = {:.6} rad/s",
        what,
        if a.balancer { " with its balancer" } else { "" },
        n,
        m,
        w0
    );
    say!("forward synchronous critical speeds (rotor alone):");
    for w in &crit {
        say!("  omega = {:.10} rad/s (omega/omega0 = {:.10})", w, w / w0);
    }
    if let Some(out) = &a.out {
        let mut text = String::from(
            "omega_ratio,omega,mode,line,frequency,re,im,whirl,log_dec,damping_ratio,rotor_share,ball_share,stable\n",
        );
        for (i, &w) in omega.iter().enumerate() {
            for j in 0..m {
                let at = i * m + j;
                let Some(wh) = c.whirl[at] else { continue };
                let _ = writeln!(
                    text,
                    "{:e},{:e},{},{},{:e},{:e},{:e},{},{:e},{:e},{:e},{:e},{}",
                    w / w0,
                    w,
                    j,
                    c.line[at],
                    c.frequency[at],
                    c.eigenvalue[at].re,
                    c.eigenvalue[at].im,
                    wh.name(),
                    c.log_dec[at],
                    c.damping_ratio[at],
                    c.rotor_share[at],
                    c.ball_share[at],
                    c.stable[at]
                );
            }
        }
        std::fs::write(out, text).map_err(|e| WriteError::Io {
            path: out.clone(),
            message: e.to_string(),
        })?;
        say!("wrote {}", out.display());
    }
    if let Some(png) = &a.png {
        let lines = c
            .line
            .iter()
            .filter(|&&l| l != usize::MAX)
            .max()
            .map_or(0, |l| l + 1);
        let mut freq = vec![vec![f64::NAN; n]; lines];
        let mut zeta = vec![vec![f64::NAN; n]; lines];
        let mut names: Vec<String> = vec![String::new(); lines];
        for i in 0..n {
            for j in 0..m {
                let at = i * m + j;
                let l = c.line[at];
                if l == usize::MAX {
                    continue;
                }
                freq[l][i] = c.frequency[at];
                zeta[l][i] = c.damping_ratio[at];
                if names[l].is_empty() {
                    names[l] = format!("{} ({})", l, c.whirl[at].map_or("", |w| w.name()));
                }
            }
        }
        let mut fs: Vec<(&str, &[f64])> = names
            .iter()
            .map(String::as_str)
            .zip(freq.iter().map(Vec::as_slice))
            .collect();
        fs.push(("1x", omega.as_slice()));
        let zs: Vec<(&str, &[f64])> = names
            .iter()
            .map(String::as_str)
            .zip(zeta.iter().map(Vec::as_slice))
            .collect();
        let panels = [
            Panel {
                label: "whirl frequency [rad/s]",
                series: fs,
            },
            Panel {
                label: "damping ratio",
                series: zs,
            },
        ];
        plot::lines_png(
            "Campbell diagram",
            "omega [rad/s]",
            &omega,
            &panels,
            png,
            900,
        )?;
        say!("wrote {}", png.display());
    }
    Ok(0)
}

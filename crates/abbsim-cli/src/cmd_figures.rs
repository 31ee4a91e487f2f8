//! `abbsim figures`: the five stability maps of the paper's figures 3 and 4 at its baseline
//! (L/R = 1, every other ratio 0.01, n = 2): ω/ω0 from 0 to 5 on x against
//! 3a m/M (0.0005 to 0.05, since m = 0 is not a valid parameter), 3b ε/R, 4a D/(mR²ω0),
//! 4b ζ_t, 4c ζ_r (0 to 0.05) on y, `nx × ny` points; the grids, labels and colours are those
//! of [`crate::figures`], which `abbsim reproduce` draws too.
//!
//! ```text
//! abbsim figures --out DIR [--nx 501] [--ny 201] [--method fast|full] [--threads N]
//! ```
//! writes `fig3a.*`, `fig3b.*`, `fig4a.*`, `fig4b.*`, `fig4c.*` (CSV, NPY, JSON, PNG) into DIR.

use std::path::PathBuf;

use abbsim_sweep::method::Method;

use crate::cmd_map::{self, parse_size};
use crate::figures::{MAPS, X_LABEL};
use crate::{CliError, Host};

/// Options of `abbsim figures`.
#[derive(clap::Args)]
pub struct Args {
    /// Points on the ω/ω0 axis (0 to 5).
    #[arg(long, default_value_t = 501)]
    nx: usize,
    /// Points on the y axis (0 to 0.05).
    #[arg(long, default_value_t = 201)]
    ny: usize,
    /// Per-cell method: `fast` or `full`.
    #[arg(long, default_value = "fast")]
    method: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Relative tolerance of the boundary bisection.
    #[arg(long, default_value_t = 1e-6)]
    rel_tol: f64,
    /// PNG size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "900x650")]
    size: String,
    /// Report progress on stderr even when it is not a terminal (plain lines every 10 %).
    #[arg(long)]
    progress: bool,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Run `abbsim figures`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    crate::check_output_dir("out", &a.out)?;
    let method: Method = a.method.parse()?;
    let size = parse_size(&a.size)?;
    let grids = MAPS
        .iter()
        .map(|f| f.grid(a.nx, a.ny))
        .collect::<Result<Vec<_>, _>>()?;
    for (f, grid) in MAPS.iter().zip(&grids) {
        let p = cmd_map::produce(
            grid,
            method,
            a.threads,
            Some(a.rel_tol),
            &a.out,
            f.stem,
            f.title,
            (X_LABEL, f.y_label),
            size,
            a.progress,
            host,
        )?;
        say!("{}: {}", f.stem, cmd_map::summary(&p));
    }
    say!(
        "wrote fig3a, fig3b, fig4a, fig4b, fig4c (.csv .npy .json .png) into {}",
        a.out.display()
    );
    Ok(0)
}

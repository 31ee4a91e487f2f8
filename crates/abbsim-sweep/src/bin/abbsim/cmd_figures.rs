//! `abbsim figures`: the five stability maps of the paper's figures 3 and 4 at its baseline
//! (L/R = 1, every other ratio 0.01, n = 2): ω/ω0 from 0 to 5 on x against
//! 3a m/M, 3b ε/R, 4a D/(mR²ω0), 4b ζ_t, 4c ζ_r on y, each from 0 to 0.05 in `ny` points (m/M
//! leaves out the point 0, since m = 0 is not a valid parameter: `ny − 1` rows).
//!
//! ```text
//! abbsim figures --out DIR [--nx 501] [--ny 201] [--method fast|full] [--threads N]
//! ```
//! writes `fig3a.*`, `fig3b.*`, `fig4a.*`, `fig4b.*`, `fig4c.*` (CSV, NPY, JSON, PNG) into DIR.

use std::path::PathBuf;

use abbsim_core::{Param, Params};
use abbsim_sweep::grid::{Axis, Grid};
use abbsim_sweep::method::Method;

use crate::CliError;
use crate::cmd_map::{self, parse_size};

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

/// The figures: (file stem, y parameter, caption).
pub const FIGURES: [(&str, Param, &str); 5] = [
    ("fig3a", Param::MassRatio, "Fig. 3(a): omega/omega0 vs m/M"),
    (
        "fig3b",
        Param::EccentricityRatio,
        "Fig. 3(b): omega/omega0 vs eps/R",
    ),
    (
        "fig4a",
        Param::DragRatio,
        "Fig. 4(a): omega/omega0 vs D/(m R^2 omega0)",
    ),
    ("fig4b", Param::ZetaT, "Fig. 4(b): omega/omega0 vs zeta_t"),
    ("fig4c", Param::ZetaR, "Fig. 4(c): omega/omega0 vs zeta_r"),
];

/// The grid of one figure at `nx × ny` points.
pub fn figure_grid(y: Param, nx: usize, ny: usize) -> Result<Grid, CliError> {
    let x = Axis::linear(Param::OmegaRatio, 0.0, 5.0, nx)?;
    let y = if ny == 1 {
        Axis::from_values(y, vec![if y == Param::MassRatio { 0.05 } else { 0.0 }])?
    } else if y == Param::MassRatio {
        // m/M = 0 is not a valid parameter: the same spacing, without the point 0
        let step = 0.05 / (ny - 1) as f64;
        Axis::linear(y, step, 0.05, ny - 1)?
    } else {
        Axis::linear(y, 0.0, 0.05, ny)?
    };
    Ok(Grid::new(Params::paper(), x, y)?)
}

/// Run `abbsim figures`.
pub fn run(a: Args) -> Result<(), CliError> {
    let method: Method = a.method.parse()?;
    let size = parse_size(&a.size)?;
    for (stem, y, caption) in FIGURES {
        let grid = figure_grid(y, a.nx, a.ny)?;
        let p = cmd_map::produce(
            &grid,
            method,
            a.threads,
            Some(a.rel_tol),
            &a.out,
            stem,
            caption,
            size,
            a.progress,
        )?;
        say!("{stem}: {}", cmd_map::summary(&p));
    }
    say!(
        "wrote fig3a, fig3b, fig4a, fig4b, fig4c (.csv .npy .json .png) into {}",
        a.out.display()
    );
    Ok(())
}

//! `abbsim map`: a stability map over two named parameters around the paper's baseline.
//!
//! ```text
//! abbsim map --x omega_ratio=0:5:501 --y mass_ratio=0.00025:0.05:200 [--method fast|full]
//!            [--threads N] [--set NAME=VALUE ...] [--rel-tol 1e-6] [--progress] --out DIR
//! ```
//! writes `DIR/map.csv`, `map_verdict.npy`, `map_abscissa.npy`, `map_x.npy`, `map_y.npy`,
//! `map.json` and `map.png` (stem changed by `--name`).
//!
//! With `--system FILE` the map is drawn around that system and the axes (and `--set`) name its
//! quantities: `--x omega=50:2000:200 --y balancers[0].ball_mass=0.002:0.05:50`, `rotor.K=...`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use abbsim_core::Params;
use abbsim_sweep::fill::{CellVerdict, FillOptions, StabilityMap};
use abbsim_sweep::grid::{Axis, Grid};
use abbsim_sweep::method::{self, Method};
use abbsim_sweep::{AxisKey, MapBase, plot, write};

use crate::{CliError, Host, cmd_params, interrupted, progress, system_arg};

/// Options of `abbsim map`.
#[derive(clap::Args)]
pub struct Args {
    /// x axis: NAME=LO:HI:N, NAME=LO:HI:N:log, NAME=V1,V2,... (any parameter or ratio name).
    #[arg(long, value_name = "AXIS")]
    x: String,
    /// y axis, same forms as --x.
    #[arg(long, value_name = "AXIS")]
    y: String,
    /// Per-cell method: `fast` (Routh-Hurwitz, eigenvalue fallback) or `full` (eigenvalues).
    #[arg(long, default_value = "fast")]
    method: String,
    /// Worker threads (default: all cores); the map does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Changes to the baseline, NAME=VALUE, applied in order before the axes.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) to map around instead of
    /// the built-in rotors; the axes and --set then name its quantities (omega,
    /// balancers[0].ball_mass, rotor.K, ...).
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
    /// Relative tolerance of the boundary bisection (bracket width / axis span).
    #[arg(long, default_value_t = 1e-6)]
    rel_tol: f64,
    /// Skip the boundary tracing.
    #[arg(long)]
    no_boundary: bool,
    /// PNG size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "900x650")]
    size: String,
    /// Report progress on stderr even when it is not a terminal (plain lines every 10 %).
    #[arg(long)]
    progress: bool,
    /// File stem of the outputs.
    #[arg(long, default_value = "map")]
    name: String,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// What one map run produced.
pub struct Produced<B: MapBase = Params> {
    /// The map.
    pub map: StabilityMap<B>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Wall time of the fill, s.
    pub fill_seconds: f64,
}

/// Parse `WIDTHxHEIGHT`, a size the PNG can be drawn at (checked here, before any work, so that
/// a bad `--size` writes nothing).
pub fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let bad = || abbsim_core::AbbError::option("size", s, "must be WIDTHxHEIGHT, e.g. 900x650");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let size = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !plot::png_size_ok(size) {
        let (lo, hi) = (plot::MIN_PNG_SIZE, plot::MAX_PNG_SIZE);
        return Err(abbsim_core::AbbError::option(
            "size",
            s,
            format!(
                "must be within {}x{} .. {}x{} pixels",
                lo.0, lo.1, hi.0, hi.1
            ),
        )
        .into());
    }
    Ok(size)
}

/// Fill, trace, write and draw one map.
#[allow(clippy::too_many_arguments)]
pub fn produce<B: MapBase>(
    grid: &Grid<B>,
    method: Method,
    threads: Option<usize>,
    rel_tol: Option<f64>,
    out: &Path,
    stem: &str,
    title: &str,
    labels: (&str, &str),
    size: (u32, u32),
    show_progress: bool,
    host: &Host<'_>,
) -> Result<Produced<B>, CliError> {
    let opts = FillOptions::default().threads(threads);
    opts.resolved_threads()?;
    let mut pb = progress::Progress::new(grid.cells(), show_progress, stem);
    let t0 = Instant::now();
    let map = method::fill(grid, method, &opts, &mut |done, _| {
        pb.update(done, grid.cells());
        host.cancelled()
    })
    .map_err(interrupted)?;
    let fill_seconds = t0.elapsed().as_secs_f64();
    pb.finish();
    let boundary = method::trace_both(&map, method, rel_tol, &opts)?;
    let mut files = write::write_map(&map, boundary.as_ref(), out, stem)?;
    let png = out.join(format!("{stem}.png"));
    plot::map_png_labelled(&map, boundary.as_ref(), title, labels, &png, size)?;
    files.push(png);
    Ok(Produced {
        map,
        files,
        fill_seconds,
    })
}

/// One line summarising a map.
pub fn summary<B: MapBase>(p: &Produced<B>) -> String {
    let c = p.map.counts();
    let (ny, nx) = p.map.shape();
    let parts: Vec<String> = CellVerdict::ALL
        .iter()
        .filter(|v| c[v.code() as usize] > 0)
        .map(|v| format!("{} {}", v.name(), c[v.code() as usize]))
        .collect();
    let mut s = format!(
        "{ny} x {nx} cells ({}) in {:.3} s ({:.0} cells/s): {}",
        p.map.method,
        p.fill_seconds,
        (ny * nx) as f64 / p.fill_seconds.max(1e-9),
        parts.join(", ")
    );
    if let Some(f) = &p.map.first_failure {
        s.push_str(&format!(
            "\n  {} failed cells; first at (iy {}, ix {}): {}",
            p.map.failures, f.iy, f.ix, f.message
        ));
    }
    s
}

/// Run `abbsim map`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    crate::check_output_dir("out", &a.out)?;
    match &a.system {
        Some(path) => {
            let base = system_arg::load(path, &a.set)?;
            let x = Axis::parse_for(&base, &a.x)?;
            let y = Axis::parse_for(&base, &a.y)?;
            draw(Grid::new(base, x, y), &a, host)
        }
        None => {
            let base = cmd_params::params_from_assignments(&a.set)?;
            let x = Axis::parse(&a.x)?;
            let y = Axis::parse(&a.y)?;
            draw(Grid::new(base, x, y), &a, host)
        }
    }
}

fn draw<B: MapBase>(
    grid: abbsim_core::Result<Grid<B>>,
    a: &Args,
    host: &Host<'_>,
) -> Result<i32, CliError> {
    let method: Method = a.method.parse()?;
    let size = parse_size(&a.size)?;
    let grid = grid?;
    let title = format!(
        "{} vs {} ({})",
        grid.y.param().key_label(),
        grid.x.param().key_label(),
        method.name()
    );
    let rel_tol = if a.no_boundary { None } else { Some(a.rel_tol) };
    let labels = (plot::axis_label(&grid.x), plot::axis_label(&grid.y));
    let p = produce(
        &grid,
        method,
        a.threads,
        rel_tol,
        &a.out,
        &a.name,
        &title,
        (&labels.0, &labels.1),
        size,
        a.progress,
        host,
    )?;
    say!("{}", summary(&p));
    for f in &p.files {
        say!("wrote {}", f.display());
    }
    Ok(0)
}

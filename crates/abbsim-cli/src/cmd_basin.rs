//! `abbsim basin`: a basin of attraction over two initial coordinates (the ensemble kernel of
//! `abbsim_sweep::ensemble::basin`, the one behind `abbsim.basin_map`).
//!
//! ```text
//! abbsim basin --x phi_1=0:6.2832:24 --y phi_2=0:6.2832:24 --t-end 6 [--omega-ratio 3]
//!              [--set NAME=VALUE ...] [--method dop853|generalized-alpha] [--rtol 1e-8]
//!              [--atol 1e-10] [--samples 1001] [--threads N] [--progress] [--name basin]
//!              --out DIR
//! ```
//! Axes are `NAME=LO:HI:N` (N equally spaced values, ends included) or `NAME=V1,V2,...` with a
//! coordinate name of `abbsim.basin_map` (`x`, `y`, `alpha`, `beta`, `phi_1` ... `phi_n`, m or
//! rad; `_dot` for a rate; polar `r0`, `psi0`, `r_dot`, `psi_dot`). Every run starts from the
//! paper's initial state (r = 1 mm, α = β = 18°, φ_i = i·45°, zero rates) with the two
//! coordinates set (y first, then x), and is classified with the default criteria of
//! `abbsim.ensemble`. Writes into DIR: `basin.csv` (one row per start, row-major:
//! `iy,ix,x,y,outcome,peak_r,settle_time`), `basin_outcome.npy` (u8 codes 0 balanced,
//! 1 unbalanced, 2 circulating, 3 other, 4 failed; shape (ny, nx)), `basin_x.npy`,
//! `basin_y.npy`, `basin.json` (axes, counts, options, parameters) and `basin.png`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use abbsim_core::integrate::{SimOptions, paper_initial_state};
use abbsim_core::{AbbError, Model, Param};
use abbsim_sweep::ensemble::{self, BasinSpec, EnsembleOptions, Outcome, StartCoord};
use abbsim_sweep::fill::FillOptions;
use abbsim_sweep::plot::{self, RGBColor};
use abbsim_sweep::write::{self, WriteError};

use crate::cmd_map::parse_size;
use crate::{CliError, Host, cmd_params, interrupted, progress, system_arg};

/// Options of `abbsim basin`.
#[derive(clap::Args)]
pub struct Args {
    /// x axis (columns): NAME=LO:HI:N or NAME=V1,V2,... (a start coordinate).
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    x: String,
    /// y axis (rows), same forms as --x.
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    y: String,
    /// End time of every run, s.
    #[arg(long, allow_negative_numbers = true)]
    t_end: f64,
    /// Spin speed ω/ω0 (applied after --set).
    #[arg(long, allow_negative_numbers = true)]
    omega_ratio: Option<f64>,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// `dop853` (default, as abbsim.basin_map) or `generalized-alpha`.
    #[arg(long, default_value = "dop853")]
    method: String,
    /// Relative tolerance.
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    rtol: f64,
    /// Absolute tolerance.
    #[arg(long, default_value_t = 1e-10, allow_negative_numbers = true)]
    atol: f64,
    /// Equally spaced summary samples per run (peaks, settling), >= 2.
    #[arg(long, default_value_t = 1001)]
    samples: usize,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// PNG size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "900x650")]
    size: String,
    /// Report progress on stderr even when it is not a terminal (plain lines every 10 %).
    #[arg(long)]
    progress: bool,
    /// File stem of the outputs.
    #[arg(long, default_value = "basin")]
    name: String,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors: the axes name its coordinates (`coords` of the file, `phi_1` ..., each with
    /// `_dot`), --set its quantities, --omega-ratio is a ratio of its omega0.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
}

/// Largest basin grid, starts.
pub const MAX_STARTS: usize = 1_000_000;

/// Parse `NAME=LO:HI:N` or `NAME=V1,V2,...` into the name and its values.
fn parse_axis(which: &str, s: &str) -> Result<(String, Vec<f64>), AbbError> {
    let bad = |why: &str| AbbError::option(which, s, why.to_string());
    let (name, spec) = s
        .split_once('=')
        .ok_or_else(|| bad("must be NAME=LO:HI:N or NAME=V1,V2,..."))?;
    let num = |t: &str| -> Result<f64, AbbError> {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad("values must be finite numbers"))
    };
    let values = if spec.contains(':') {
        let parts: Vec<&str> = spec.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("must be NAME=LO:HI:N or NAME=V1,V2,..."));
        }
        let (lo, hi) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad("N must be a positive integer"))?;
        match n {
            0 => return Err(bad("N must be a positive integer")),
            1 if lo != hi => return Err(bad("a one-point axis needs LO == HI")),
            1 => vec![lo],
            _ => {
                let step = (hi - lo) / (n - 1) as f64;
                (0..n)
                    .map(|i| if i == n - 1 { hi } else { lo + step * i as f64 })
                    .collect()
            }
        }
    } else {
        spec.split(',').map(num).collect::<Result<Vec<_>, _>>()?
    };
    Ok((name.trim().to_string(), values))
}

/// Colours of the outcomes on the PNG.
fn outcome_colour(o: Outcome) -> RGBColor {
    match o {
        Outcome::Balanced => RGBColor(120, 190, 120),
        Outcome::Unbalanced => RGBColor(150, 150, 175),
        Outcome::Circulating => RGBColor(240, 200, 80),
        Outcome::Other => RGBColor(235, 235, 235),
        Outcome::Failed => RGBColor(220, 60, 60),
    }
}

/// Run `abbsim basin`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    crate::check_output_dir("out", &a.out)?;
    if let Some(path) = &a.system {
        return run_system(&a, path, host);
    }
    let mut p = cmd_params::params_from_assignments(&a.set)?;
    if let Some(w) = a.omega_ratio {
        p = p.with(Param::OmegaRatio, w)?;
    }
    let (xn, xs) = parse_axis("x", &a.x)?;
    let (yn, ys) = parse_axis("y", &a.y)?;
    let size = parse_size(&a.size)?;
    let k = xs.len().saturating_mul(ys.len());
    if k > MAX_STARTS {
        return Err(AbbError::option(
            "x",
            format!("{} x {} starts", xs.len(), ys.len()),
            format!("a basin may have at most {MAX_STARTS} starts"),
        )
        .into());
    }
    let spec = BasinSpec {
        params: p,
        base: paper_initial_state(&Model::new(&p)),
        x: (StartCoord::parse(&xn, &p)?, xs.clone()),
        y: (StartCoord::parse(&yn, &p)?, ys.clone()),
    };
    let mut sim = SimOptions::new(a.t_end);
    sim.method = a.method.parse()?;
    sim.rtol = a.rtol;
    sim.atol = a.atol;
    let mut o = EnsembleOptions::new(sim);
    o.samples = a.samples;
    o.fill = FillOptions::default().threads(a.threads);
    o.fill.resolved_threads()?;
    let mut pb = progress::Progress::new(k, a.progress, &a.name);
    let t0 = Instant::now();
    let e = ensemble::basin(&spec, 0..k, &o, &mut |done, total| {
        pb.update(done, total);
        host.cancelled()
    })
    .map_err(interrupted)?;
    let seconds = t0.elapsed().as_secs_f64();
    pb.finish();

    let extra = serde_json::json!({
        "params": Param::ALL.iter().map(|q| (q.name().to_string(), serde_json::json!(p.get(*q)))).collect::<serde_json::Map<_, _>>(),
        "rotor": p.rotor().to_string(),
    });
    write_outputs(
        &a,
        (&xn, &xs),
        (&yn, &ys),
        &e,
        &spec.base,
        extra,
        &format!(
            "Basin of attraction, omega/omega0 = {}",
            p.ratios().omega_ratio
        ),
        size,
        seconds,
    )
}

/// Write the CSV, NPY, JSON (with `extra`'s keys) and PNG of a basin and print its summary.
#[allow(clippy::too_many_arguments)]
fn write_outputs(
    a: &Args,
    (xn, xs): (&str, &[f64]),
    (yn, ys): (&str, &[f64]),
    e: &ensemble::Ensemble,
    y0: &[f64],
    extra: serde_json::Value,
    title: &str,
    size: (u32, u32),
    seconds: f64,
) -> Result<i32, CliError> {
    let k = xs.len() * ys.len();
    std::fs::create_dir_all(&a.out).map_err(|e| WriteError::Io {
        path: a.out.clone(),
        message: e.to_string(),
    })?;
    let put = |file: &str, bytes: &[u8]| -> Result<PathBuf, WriteError> {
        let path = a.out.join(file);
        std::fs::write(&path, bytes).map_err(|e| WriteError::Io {
            path: path.clone(),
            message: e.to_string(),
        })?;
        Ok(path)
    };
    let stem = &a.name;
    let nx = xs.len();
    let mut csv = String::from("iy,ix,x,y,outcome,peak_r,settle_time\n");
    for i in 0..k {
        let _ = writeln!(
            csv,
            "{},{},{:?},{:?},{},{:?},{:?}",
            i / nx,
            i % nx,
            xs[i % nx],
            ys[i / nx],
            e.outcome[i].name(),
            e.peak_r[i],
            e.settle_time[i]
        );
    }
    let codes: Vec<u8> = e.outcome.iter().map(|o| o.code()).collect();
    let counts = e.counts();
    let meta = serde_json::json!({
        "kind": "basin",
        "x": {"name": xn, "values": xs},
        "y": {"name": yn, "values": ys},
        "shape": [ys.len(), nx],
        "outcomes": Outcome::ALL.iter().map(|o| o.name()).collect::<Vec<_>>(),
        "counts": Outcome::ALL.iter().map(|o| (o.name().to_string(), serde_json::json!(counts[o.code() as usize]))).collect::<serde_json::Map<_, _>>(),
        "t_end": a.t_end,
        "method": a.method,
        "rtol": a.rtol,
        "atol": a.atol,
        "samples": a.samples,
        "y0": y0,
        "failures": e.errors.iter().take(10).map(|(i, m)| serde_json::json!({"index": i, "error": m})).collect::<Vec<_>>(),
    });
    let mut meta = meta;
    if let (Some(m), serde_json::Value::Object(x)) = (meta.as_object_mut(), extra) {
        m.extend(x);
    }
    let json = serde_json::to_string_pretty(&meta).map_err(|err| WriteError::Io {
        path: a.out.join(format!("{stem}.json")),
        message: err.to_string(),
    })?;
    let mut files = vec![
        put(&format!("{stem}.csv"), csv.as_bytes())?,
        put(
            &format!("{stem}_outcome.npy"),
            &write::npy_u8(&[ys.len(), nx], &codes),
        )?,
        put(&format!("{stem}_x.npy"), &write::npy_f64(&[nx], xs))?,
        put(&format!("{stem}_y.npy"), &write::npy_f64(&[ys.len()], ys))?,
        put(&format!("{stem}.json"), format!("{json}\n").as_bytes())?,
    ];
    let png = a.out.join(format!("{stem}.png"));
    let styles: Vec<(&str, RGBColor)> = Outcome::ALL
        .iter()
        .map(|&o| (o.name(), outcome_colour(o)))
        .collect();
    plot::category_png(title, (xn, xs), (yn, ys), &codes, &styles, &png, size)?;
    files.push(png);
    let parts: Vec<String> = Outcome::ALL
        .iter()
        .filter(|o| counts[o.code() as usize] > 0)
        .map(|o| format!("{} {}", o.name(), counts[o.code() as usize]))
        .collect();
    say!(
        "{} x {} starts in {:.3} s: {}",
        ys.len(),
        nx,
        seconds,
        parts.join(", ")
    );
    for f in &files {
        say!("wrote {}", f.display());
    }
    Ok(0)
}

/// The index in the state `(q, q̇)` of a system's coordinate `name` (`coords` names and
/// `phi_1` ..., each with `_dot` for its rate).
fn system_coord(which: &str, names: &[String], name: &str) -> Result<usize, AbbError> {
    let d = names.len();
    let (base, rate) = match name.strip_suffix("_dot") {
        Some(b) => (b, true),
        None => (name, false),
    };
    names
        .iter()
        .position(|n| n == base)
        .map(|i| if rate { d + i } else { i })
        .ok_or_else(|| {
            AbbError::option(
                which,
                format!("{name:?}"),
                format!(
                    "a coordinate of the system: {} (each also with _dot)",
                    names.join(", ")
                ),
            )
        })
}

/// `abbsim basin --system FILE`: the basin of a system's model, its starts the model's
/// default start with two coordinates set by name (y first, then x).
fn run_system(a: &Args, path: &std::path::Path, host: &Host<'_>) -> Result<i32, CliError> {
    let mut sys = system_arg::load(path, &a.set)?;
    let (w0, mut model) = system_arg::omega0(&sys)?;
    if let Some(w) = a.omega_ratio {
        sys = sys.with(abbsim_core::system::Quantity::Omega, w * w0)?;
        model = sys.model()?;
    }
    let (xn, xs) = parse_axis("x", &a.x)?;
    let (yn, ys) = parse_axis("y", &a.y)?;
    let size = parse_size(&a.size)?;
    let k = xs.len().saturating_mul(ys.len());
    if k > MAX_STARTS {
        return Err(AbbError::option(
            "x",
            format!("{} x {} starts", xs.len(), ys.len()),
            format!("a basin may have at most {MAX_STARTS} starts"),
        )
        .into());
    }
    let names: Vec<String> = sys
        .rotor
        .coords
        .iter()
        .cloned()
        .chain((1..=model.n_balls()).map(|i| format!("phi_{i}")))
        .collect();
    let (ix, iy) = (
        system_coord("x", &names, &xn)?,
        system_coord("y", &names, &yn)?,
    );
    if ix == iy {
        return Err(AbbError::option(
            "y",
            format!("{yn:?} with x = {xn:?}"),
            "the two coordinates must differ (both axes set the same one)",
        )
        .into());
    }
    for (which, name, vals) in [("x", &xn, &xs), ("y", &yn, &ys)] {
        let up = vals.windows(2).all(|w| w[1] > w[0]);
        let down = vals.windows(2).all(|w| w[1] < w[0]);
        if !(up || down) {
            return Err(AbbError::option(
                which,
                format!("{name:?}"),
                "the values must be strictly monotonic (all increasing or all decreasing)",
            )
            .into());
        }
    }
    let base = paper_initial_state(&model);
    let nx = xs.len();
    let start = |i: usize| -> Vec<f64> {
        let mut y = base.clone();
        y[iy] = ys[i / nx];
        y[ix] = xs[i % nx];
        y
    };
    let mut sim = SimOptions::new(a.t_end);
    sim.method = a.method.parse()?;
    sim.rtol = a.rtol;
    sim.atol = a.atol;
    let mut o = EnsembleOptions::new(sim);
    o.samples = a.samples;
    o.fill = FillOptions::default().threads(a.threads);
    o.fill.resolved_threads()?;
    let mut pb = progress::Progress::new(k, a.progress, &a.name);
    let t0 = Instant::now();
    let e = ensemble::run_model(&model, k, start, &o, &mut |done, total| {
        pb.update(done, total);
        host.cancelled()
    })
    .map_err(interrupted)?;
    let seconds = t0.elapsed().as_secs_f64();
    pb.finish();
    say!("{}", system_arg::omega0_line(path, w0));
    let meta_extra = serde_json::json!({
        "system": path.display().to_string(),
        "omega_rad_s": sys.omega,
        "omega0_rad_s": w0,
        "coordinates": names,
    });
    write_outputs(
        a,
        (&xn, &xs),
        (&yn, &ys),
        &e,
        &base,
        meta_extra,
        &format!("Basin of attraction, omega = {:.6} rad/s", sys.omega),
        size,
        seconds,
    )
}

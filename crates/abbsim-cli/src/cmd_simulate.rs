//! `abbsim simulate`: a time response from the paper's initial state (r = 1 mm, ψ = 0,
//! α = β = 18°, φ_i = i·45°, zero rates) or a given one, as CSV (and a PNG).
//!
//! ```text
//! abbsim simulate --omega-ratio 3 --t-end 20 --out resp.csv [--png resp.png]
//!                 [--method generalized-alpha|dop853] [--rtol 1e-8] [--atol 1e-10] [--dt H]
//!                 [--rho-inf 0.8] [--points 2001] [--y0 v1,v2,...] [--set NAME=VALUE ...]
//!                 [--spin SPEC]
//! ```
//! CSV columns: `t` (s), `x`, `y`, `r` (m), `psi`, `alpha`, `beta`, `phi_1..phi_n` (rad, as
//! integrated, never wrapped), then the rates `x_dot, y_dot, alpha_dot, beta_dot,
//! phi_1_dot .. phi_n_dot` (SI; the names of `Solution.to_dataframe` and of the basin
//! coordinates; before abbsim 0.2 they were `xdot ... phidot_n`); with `--spin`, two more:
//! `omega` (rad/s) and `torque` (N m, the drive torque; for a motor its torque τ(ω)).
//!
//! `--spin SPEC` replaces the constant spin (see [`parse_spin`]):
//! `constant:W`, `ramp:FROM:TO:DURATION[:START]`, `table:T1:W1:T2:W2:...` or
//! `motor:STALL_TORQUE:NO_LOAD[:START[:INERTIA]]`. Spin speeds are **ratios of ω0** unless
//! suffixed `rad/s` (e.g. `ramp:0.2:2.5:10` or `ramp:69.3rad/s:866rad/s:10`); times in s,
//! torque in N m, inertia in kg m².

use std::fmt::Write as _;
use std::path::PathBuf;

use abbsim_core::integrate::{self, SimOptions};
use abbsim_core::system::Quantity;
use abbsim_core::{AbbError, Model, Param, Params, Spin};
use abbsim_sweep::plot::{self, Panel};
use abbsim_sweep::write::WriteError;

use crate::{CliError, Host, cmd_params, interrupted, system_arg};

/// Options of `abbsim simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Spin speed ω/ω0 (applied after --set).
    #[arg(long, allow_negative_numbers = true)]
    omega_ratio: Option<f64>,
    /// End time, s.
    #[arg(long, allow_negative_numbers = true)]
    t_end: f64,
    /// `generalized-alpha` (default) or `dop853`.
    #[arg(long, default_value = "generalized-alpha")]
    method: String,
    /// Relative tolerance.
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance.
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Fixed step size, s (default adaptive).
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Spectral radius at infinity of generalized-α, in [0, 1].
    #[arg(long, allow_negative_numbers = true)]
    rho_inf: Option<f64>,
    /// Number of evenly spaced output times from 0 to t_end (0: every accepted step).
    #[arg(long, default_value_t = 2001)]
    points: usize,
    /// Initial state (q, qdot) stacked, 2(n+4) comma-separated values (SI, rad).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    y0: Option<Vec<f64>>,
    /// Changes to the baseline, NAME=VALUE.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// CSV output file.
    #[arg(long)]
    out: PathBuf,
    /// PNG of r/R, alpha, beta and the ball angles against time (and omega/omega0 with --spin).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Spin schedule: constant:W, ramp:FROM:TO:DURATION[:START], table:T1:W1:T2:W2:...,
    /// motor:STALL_TORQUE:NO_LOAD[:START[:INERTIA]]; speeds are ratios of omega0 unless
    /// suffixed rad/s; times s, torque N m, inertia kg m^2.
    #[arg(long, allow_hyphen_values = true)]
    spin: Option<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors: --set names its quantities, ratios of omega0 use the system's omega0, and the CSV
    /// has the rotor's coordinates by name (`t,<coords>,phi_1..,<coords>_dot,phi_1_dot..`).
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
}

impl Args {
    /// The options of a run-up: `--spin ramp:FROM:TO:DURATION` (ratios of ω0) for
    /// `t_end` s, the other options at their defaults.
    pub(crate) fn run_up(
        spin: String,
        t_end: f64,
        method: String,
        points: usize,
        set: Vec<String>,
        out: PathBuf,
        png: Option<PathBuf>,
        system: Option<PathBuf>,
    ) -> Self {
        Args {
            omega_ratio: None,
            t_end,
            method,
            rtol: None,
            atol: None,
            dt: None,
            rho_inf: None,
            points,
            y0: None,
            set,
            out,
            png,
            spin: Some(spin),
            system,
        }
    }
}

/// A spin speed of a `--spin` spec: a ratio of ω0, or rad/s with the suffix `rad/s`.
fn spin_speed(field: &str, omega0: f64, spec: &str) -> Result<f64, AbbError> {
    let (num, scale) = match field.strip_suffix("rad/s") {
        Some(v) => (v, 1.0),
        None => (field, omega0),
    };
    let v: f64 = num.trim().parse().map_err(|_| {
        AbbError::option(
            "spin",
            format!("{spec:?}"),
            format!("{field:?} is not a number"),
        )
    })?;
    Ok(v * scale)
}

fn spin_number(field: &str, spec: &str) -> Result<f64, AbbError> {
    field.trim().parse().map_err(|_| {
        AbbError::option(
            "spin",
            format!("{spec:?}"),
            format!("{field:?} is not a number"),
        )
    })
}

/// Parse a `--spin` spec for the parameters `p` (ω0 = `p.omega0()`): `constant:W`,
/// `ramp:FROM:TO:DURATION[:START]`, `table:T1:W1:T2:W2:...`,
/// `motor:STALL_TORQUE:NO_LOAD[:START[:INERTIA]]`. Speeds are ratios of ω0 unless suffixed
/// `rad/s`. The constructors' errors name the argument (e.g. `duration`).
pub fn parse_spin(spec: &str, p: &Params) -> Result<Spin, AbbError> {
    parse_spin_at(spec, p.omega0())
}

/// [`parse_spin`] with the frequency unit `w0` (rad/s) of the ratios.
pub fn parse_spin_at(spec: &str, w0: f64) -> Result<Spin, AbbError> {
    let mut parts = spec.split(':');
    let kind = parts.next().unwrap_or_default().trim().to_ascii_lowercase();
    let f: Vec<&str> = parts.collect();
    let arity = |lo: usize, hi: usize, form: &str| -> Result<(), AbbError> {
        if f.len() < lo || f.len() > hi {
            Err(AbbError::option(
                "spin",
                format!("{spec:?}"),
                format!("expected {form}"),
            ))
        } else {
            Ok(())
        }
    };
    match kind.as_str() {
        "constant" => {
            arity(1, 1, "constant:W")?;
            Spin::constant(spin_speed(f[0], w0, spec)?)
        }
        "ramp" => {
            arity(3, 4, "ramp:FROM:TO:DURATION[:START]")?;
            let start = if f.len() == 4 {
                spin_number(f[3], spec)?
            } else {
                0.0
            };
            Spin::ramp(
                spin_speed(f[0], w0, spec)?,
                spin_speed(f[1], w0, spec)?,
                spin_number(f[2], spec)?,
                start,
            )
        }
        "table" => {
            if f.is_empty() || !f.len().is_multiple_of(2) {
                return Err(AbbError::option(
                    "spin",
                    format!("{spec:?}"),
                    "expected table:T1:W1:T2:W2:... (pairs of time and speed)",
                ));
            }
            let mut t = Vec::new();
            let mut w = Vec::new();
            for pair in f.chunks(2) {
                t.push(spin_number(pair[0], spec)?);
                w.push(spin_speed(pair[1], w0, spec)?);
            }
            Spin::table(t, w)
        }
        "motor" => {
            arity(2, 4, "motor:STALL_TORQUE:NO_LOAD[:START[:INERTIA]]")?;
            let start = if f.len() >= 3 {
                spin_speed(f[2], w0, spec)?
            } else {
                0.0
            };
            let inertia = if f.len() == 4 {
                spin_number(f[3], spec)?
            } else {
                0.0
            };
            Spin::motor(
                spin_number(f[0], spec)?,
                spin_speed(f[1], w0, spec)?,
                start,
                inertia,
            )
        }
        _ => Err(AbbError::option(
            "spin",
            format!("{spec:?}"),
            "must start with constant:, ramp:, table: or motor:",
        )),
    }
}

/// Run `abbsim simulate`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    crate::check_output_file("out", &a.out)?;
    if let Some(png) = &a.png {
        crate::check_output_file("png", png)?;
    }
    let o = options(&a)?;
    if let Some(path) = &a.system {
        return run_system(&a, path, &o, host);
    }
    let mut p = cmd_params::params_from_assignments(&a.set)?;
    if let Some(w) = a.omega_ratio {
        p = p.with(Param::OmegaRatio, w)?;
    }
    let spin = a.spin.as_deref().map(|s| parse_spin(s, &p)).transpose()?;
    let sol = match &spin {
        None => integrate::simulate_with_cancel(&Model::new(&p), &o, &mut || host.cancelled()),
        Some(s) => integrate::simulate_spin(&Model::new(&p), s, &o, &mut || host.cancelled()),
    }
    .map_err(interrupted)?;
    write_params(&a, &p, &o, spin.as_ref(), &sol)
}

/// The integration options of `a` (output times included), checked.
fn options(a: &Args) -> Result<SimOptions, CliError> {
    let mut o = SimOptions::new(a.t_end);
    o.method = a.method.parse()?;
    if let Some(v) = a.rtol {
        o.rtol = v;
    }
    if let Some(v) = a.atol {
        o.atol = v;
    }
    if let Some(v) = a.rho_inf {
        o.rho_inf = v;
    }
    o.dt = a.dt;
    o.y0 = a.y0.clone();
    if a.points > integrate::MAX_OUTPUT_POINTS {
        return Err(AbbError::option(
            "points",
            a.points,
            format!("must be at most {}", integrate::MAX_OUTPUT_POINTS),
        )
        .into());
    }
    if a.points == 1 {
        return Err(AbbError::option("points", 1, "must be 0 (every step) or >= 2").into());
    }
    if a.points >= 2 && a.t_end.is_finite() && a.t_end > 0.0 {
        let n = a.points;
        o.t_eval = Some(
            (0..n)
                .map(|k| {
                    if k == n - 1 {
                        a.t_end
                    } else {
                        a.t_end * k as f64 / (n - 1) as f64
                    }
                })
                .collect(),
        );
    }
    Ok(o)
}

/// Write the CSV text of a response to `out` and print the integrator's summary line (the same
/// for a parameter set and a system).
fn write_csv(
    out: &std::path::Path,
    text: String,
    o: &SimOptions,
    sol: &abbsim_core::Solution,
) -> Result<(), CliError> {
    std::fs::write(out, text).map_err(|e| WriteError::Io {
        path: out.to_path_buf(),
        message: e.to_string(),
    })?;
    say!(
        "{}: {} output points, {} steps ({} rejected), nfev {}, {}",
        o.method.name(),
        sol.len(),
        sol.stats.steps,
        sol.stats.rejected,
        sol.stats.nfev,
        sol.message
    );
    Ok(())
}

/// Write the CSV (and PNG) of a parameter set's response and print its summary.
fn write_params(
    a: &Args,
    p: &Params,
    o: &SimOptions,
    spin: Option<&Spin>,
    sol: &abbsim_core::Solution,
) -> Result<i32, CliError> {
    let n = sol.n_balls;
    let mut head = String::from("t,x,y,r,psi,alpha,beta");
    for i in 1..=n {
        let _ = write!(head, ",phi_{i}");
    }
    head.push_str(",x_dot,y_dot,alpha_dot,beta_dot");
    for i in 1..=n {
        let _ = write!(head, ",phi_{i}_dot");
    }
    if spin.is_some() {
        head.push_str(",omega,torque");
    }
    let (r, psi) = (sol.r(), sol.psi());
    // rotors without tilt (jeffcott) write alpha = beta = 0: the same columns for every rotor
    let off = sol.rotor_ndof();
    let tilt = |v: &[f64], i: usize| if off >= 4 { v[i] } else { 0.0 };
    let mut text = head;
    text.push('\n');
    for k in 0..sol.len() {
        let q = &sol.q[k];
        let qd = &sol.qdot[k];
        let _ = write!(
            text,
            "{:e},{:e},{:e},{:e},{:e}",
            sol.t[k], q[0], q[1], r[k], psi[k]
        );
        let rows = [tilt(q, 2), tilt(q, 3)];
        let rates = [qd[0], qd[1], tilt(qd, 2), tilt(qd, 3)];
        for v in rows.iter().chain(&q[off..]).chain(&rates).chain(&qd[off..]) {
            let _ = write!(text, ",{v:e}");
        }
        if spin.is_some() {
            let _ = write!(text, ",{:e},{:e}", sol.omega[k], sol.torque[k]);
        }
        text.push('\n');
    }
    write_csv(&a.out, text, o, sol)?;
    if let Some(k) = sol.len().checked_sub(1) {
        let deg = 180.0 / std::f64::consts::PI;
        let mut line = format!(
            "at t = {} s: r/R = {:e}, alpha = {:e} rad, beta = {:e} rad",
            sol.t[k],
            r[k] / p.radius(),
            tilt(&sol.q[k], 2),
            tilt(&sol.q[k], 3)
        );
        for i in 0..n {
            let phi = sol.q[k][off + i] * deg;
            let wrapped = (phi + 180.0).rem_euclid(360.0) - 180.0;
            let _ = write!(line, ", phi_{} = {wrapped:.4} deg (mod 360)", i + 1);
        }
        if let Some(s) = &spin {
            let _ = write!(
                line,
                ", omega/omega0 = {:.6}, torque = {:e} N m ({s})",
                sol.omega[k] / p.omega0(),
                sol.torque[k]
            );
        }
        say!("{line}");
    }
    say!("wrote {}", a.out.display());
    if let Some(png) = &a.png {
        let rr: Vec<f64> = r.iter().map(|v| v / p.radius()).collect();
        let (al, be) = (sol.alpha(), sol.beta());
        let deg = 180.0 / std::f64::consts::PI;
        let phis: Vec<Vec<f64>> = (0..n)
            .map(|i| sol.phi(i).iter().map(|v| v * deg).collect())
            .collect();
        let names: Vec<String> = (1..=n).map(|i| format!("phi_{i}")).collect();
        let spin_ratio: Vec<f64> = sol.omega.iter().map(|w| w / p.omega0()).collect();
        let mut panels = vec![
            Panel {
                label: "r/R",
                series: vec![("r/R", &rr[..])],
            },
            Panel {
                label: "alpha [rad]",
                series: vec![("alpha", &al[..])],
            },
            Panel {
                label: "beta [rad]",
                series: vec![("beta", &be[..])],
            },
            Panel {
                label: "phi [deg]",
                series: names
                    .iter()
                    .zip(&phis)
                    .map(|(nm, v)| (nm.as_str(), &v[..]))
                    .collect(),
            },
        ];
        let title = match &spin {
            None => format!(
                "time response, omega/omega0 = {:.4} ({})",
                p.ratios().omega_ratio,
                o.method.name()
            ),
            Some(s) => {
                panels.push(Panel {
                    label: "omega/omega0",
                    series: vec![("omega/omega0", &spin_ratio[..])],
                });
                format!("time response, {s} ({})", o.method.name())
            }
        };
        plot::lines_png(&title, "t [s]", &sol.t, &panels, png, 900)?;
        say!("wrote {}", png.display());
    }
    Ok(0)
}

/// `abbsim simulate --system FILE`: the response of a system, its CSV by coordinate names.
fn run_system(
    a: &Args,
    path: &std::path::Path,
    o: &SimOptions,
    host: &Host<'_>,
) -> Result<i32, CliError> {
    let mut sys = system_arg::load(path, &a.set)?;
    let (w0, mut model) = system_arg::omega0(&sys)?;
    if let Some(w) = a.omega_ratio {
        sys = sys.with(Quantity::Omega, w * w0)?;
        model = sys.model()?;
    }
    say!("{}", system_arg::omega0_line(path, w0));
    let spin = a
        .spin
        .as_deref()
        .map(|s| parse_spin_at(s, w0))
        .transpose()?;
    let sol = match &spin {
        None => integrate::simulate_with_cancel(&model, o, &mut || host.cancelled()),
        Some(s) => integrate::simulate_spin(&model, s, o, &mut || host.cancelled()),
    }
    .map_err(interrupted)?;
    let nr = sol.rotor_ndof();
    let n = sol.n_balls;
    let names: Vec<String> = sys
        .rotor
        .coords
        .iter()
        .cloned()
        .chain((1..=n).map(|i| format!("phi_{i}")))
        .collect();
    let mut text = String::from("t");
    for nm in &names {
        let _ = write!(text, ",{nm}");
    }
    for nm in &names {
        let _ = write!(text, ",{nm}_dot");
    }
    if spin.is_some() {
        text.push_str(",omega,torque");
    }
    text.push('\n');
    for k in 0..sol.len() {
        let _ = write!(text, "{:e}", sol.t[k]);
        for v in sol.q[k].iter().chain(&sol.qdot[k]) {
            let _ = write!(text, ",{v:e}");
        }
        if spin.is_some() {
            let _ = write!(text, ",{:e},{:e}", sol.omega[k], sol.torque[k]);
        }
        text.push('\n');
    }
    write_csv(&a.out, text, o, &sol)?;
    if let Some(k) = sol.len().checked_sub(1) {
        let deg = 180.0 / std::f64::consts::PI;
        let mut line = format!("at t = {} s:", sol.t[k]);
        for (nm, v) in names.iter().zip(&sol.q[k]).take(nr) {
            let _ = write!(line, " {nm} = {v:e},");
        }
        for i in 0..n {
            let phi = sol.q[k][nr + i] * deg;
            let wrapped = (phi + 180.0).rem_euclid(360.0) - 180.0;
            let _ = write!(line, " phi_{} = {wrapped:.4} deg (mod 360),", i + 1);
        }
        if let Some(s) = &spin {
            let _ = write!(
                line,
                " omega/omega0 = {:.6}, torque = {:e} N m ({s})",
                sol.omega[k] / w0,
                sol.torque[k]
            );
        }
        say!("{}", line.trim_end_matches(','));
    }
    say!("wrote {}", a.out.display());
    if let Some(png) = &a.png {
        let deg = 180.0 / std::f64::consts::PI;
        let cols: Vec<Vec<f64>> = (0..nr + n)
            .map(|j| {
                sol.q
                    .iter()
                    .map(|q| if j < nr { q[j] } else { q[j] * deg })
                    .collect()
            })
            .collect();
        let spin_ratio: Vec<f64> = sol.omega.iter().map(|w| w / w0).collect();
        let mut panels = vec![
            Panel {
                label: "rotor coordinates [m, rad]",
                series: names[..nr]
                    .iter()
                    .zip(&cols[..nr])
                    .map(|(nm, v)| (nm.as_str(), &v[..]))
                    .collect(),
            },
            Panel {
                label: "phi [deg]",
                series: names[nr..]
                    .iter()
                    .zip(&cols[nr..])
                    .map(|(nm, v)| (nm.as_str(), &v[..]))
                    .collect(),
            },
        ];
        if spin.is_some() {
            panels.push(Panel {
                label: "omega/omega0",
                series: vec![("omega/omega0", &spin_ratio[..])],
            });
        }
        let title = format!("time response of {} ({})", path.display(), o.method.name());
        plot::lines_png(&title, "t [s]", &sol.t, &panels, png, 900)?;
        say!("wrote {}", png.display());
    }
    Ok(0)
}

//! `abbsim continue`: an equilibrium branch in one table parameter, by pseudo-arclength
//! continuation (`abbsim_core::bifurcation::equilibrium_branch`, the kernel of
//! `abbsim.continuation`), with its stability and located special points.
//!
//! ```text
//! abbsim continue --param omega_ratio --from 0.9 --to 1.3 [--set NAME=VALUE ...]
//!                 [--start q1,q2,...] [--name branch] --out DIR
//! ```
//! From the balanced state at the baseline's value of the parameter (clamped into the range),
//! or from the equilibrium `--start` (q, SI units), followed both ways until it leaves the
//! range or closes. Writes into DIR: `branch.csv` (one row per point in branch order:
//! the parameter, `stable` (1/0), `r` = |(x, y)| (m), then q by coordinate name: `x`, `y`
//! (m), `alpha`, `beta`, `phi_1` ... (rad)), `branch.json` (the special points: kind `hopf` |
//! `fold` | `branch_point`, parameter, q, frequency (rad/s, rotor frame), first Lyapunov
//! coefficient, located; the stop reasons, the structural zeros and the parameters) and
//! `branch.png` (r and φ_1 along the branch, stable and unstable parts).
//!
//! ```text
//! abbsim continue --system rotor.toml --param omega --from 300 --to 450
//!                 [--set QUANTITY=VALUE ...] [--start q1,q2,...] [--name branch] --out DIR
//! ```
//! With `--system FILE` (abbsim-system/1, JSON or TOML naming an `.npz`) the branch is that
//! system's, `--param` and `--set` name its quantities (`omega` in rad/s,
//! `balancers[0].drag` in N m s, `imbalances[0].me` in kg m, `rotor.K` a scale factor, ...;
//! not a ball count), `--from`/`--to` are in the quantity's SI unit, the CSV's coordinates are
//! the rotor's own (its coordinate names) then `phi_1` ... (every ball, balancer by balancer),
//! `r` is |(q0, q1)| (the first node's translation, m), and the JSON names the system file and
//! every quantity's value instead of the parameter table.

use std::fmt::Write as _;
use std::path::PathBuf;

use abbsim_core::bifurcation::{self, BranchStop, DEFAULT_MAX_STEP, EquilibriumBranch, Start};
use abbsim_core::continuation::Options;
use abbsim_core::system::{Quantity, System};
use abbsim_core::{AbbError, Param, Params};
use abbsim_sweep::AxisKey;
use abbsim_sweep::plot::{self, Panel};
use abbsim_sweep::write::WriteError;

use crate::{CliError, Host, cmd_params, interrupted, system_arg};

/// Options of `abbsim continue`.
#[derive(clap::Args)]
pub struct Args {
    /// The continued parameter, by its table name (`omega_ratio`, `mass_ratio`, ...); with
    /// --system one of the system's quantities (`omega`, `balancers[0].drag`, `rotor.K`, ...).
    #[arg(long)]
    param: String,
    /// Lower end of the range (units of the parameter).
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Upper end of the range.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Changes to the baseline, NAME=VALUE (with --system: the system's quantities).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A system file (abbsim-system/1, JSON or TOML naming an .npz) instead of the built-in
    /// rotors; --param and --set then name its quantities, --from and --to are in the
    /// quantity's SI unit (omega: rad/s).
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
    /// Start from this equilibrium q (ndof comma-separated values, SI) instead of the
    /// balanced state.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    start: Option<Vec<f64>>,
    /// File stem of the outputs.
    #[arg(long, default_value = "branch")]
    name: String,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Names of the coordinates q of `p` (as `abbsim`'s Python results name them).
pub fn dof_names(p: &Params) -> Vec<String> {
    let n = p.n_balls();
    let rotor = p.ndof() - n;
    let mut names: Vec<String> = if rotor == 4 {
        ["x", "y", "alpha", "beta"].map(String::from).to_vec()
    } else {
        let mut v = vec!["x".to_string(), "y".to_string()];
        v.extend((2..rotor).map(|i| format!("q{i}")));
        v.truncate(rotor);
        v
    };
    names.extend((1..=n).map(|i| format!("phi_{i}")));
    names
}

/// A stop as text: its name, then the bound, the degenerate end and why, or the error.
fn stop_name(s: &BranchStop) -> String {
    match s {
        BranchStop::ParameterBound(v) => format!("parameter_bound {v:?}"),
        BranchStop::DegenerateEnd { end, last, why } => {
            format!("degenerate_end {end:?} (last point {last:?}): {why}")
        }
        BranchStop::Failed(e) => format!("{}: {e}", s.name()),
        BranchStop::Closed | BranchStop::MaxPoints => s.name().into(),
    }
}

fn opt(v: Option<f64>) -> serde_json::Value {
    v.map_or(serde_json::Value::Null, |x| serde_json::json!(x))
}

/// Names of the coordinates q of a system: the rotor's own, then `phi_1` ... for every ball
/// (balancer by balancer).
pub fn system_dof_names(s: &System) -> Vec<String> {
    let n: usize = s.balancers.iter().map(|b| b.n_balls).sum();
    let mut names = s.rotor.coords.clone();
    names.extend((1..=n).map(|i| format!("phi_{i}")));
    names
}

/// The quantity of `s` named `name` (for `--param`); a parameter-table name that is not one of
/// its quantities (`omega_ratio`, ...) is refused with the hint that a system is continued in
/// its own quantities.
fn quantity(s: &System, name: &str) -> Result<Quantity, CliError> {
    s.quantity(name).map_err(|e| {
        if name.parse::<Param>().is_ok() {
            AbbError::option(
                "param",
                name,
                format!(
                    "is a parameter-table name; with --system the parameter is one of the \
                     system's quantities (SI units: omega in rad/s, not omega_ratio): {}",
                    Quantity::names(s.balancers.len(), s.imbalances.len()).join(", ")
                ),
            )
            .into()
        } else {
            e.into()
        }
    })
}

/// Run `abbsim continue`.
pub fn run(a: Args, host: &Host<'_>) -> Result<i32, CliError> {
    let start = match &a.start {
        None => Start::Balanced,
        Some(q) => Start::State(q),
    };
    let opts = Options {
        max_step: DEFAULT_MAX_STEP,
        ..Options::default()
    };
    let cancel = &mut || host.cancelled();
    match &a.system {
        Some(path) => {
            let sys = system_arg::load(path, &a.set)?;
            let q = quantity(&sys, a.param.trim())?;
            let br = bifurcation::equilibrium_branch(&sys, q, (a.from, a.to), start, &opts, cancel)
                .map_err(interrupted)?;
            let quantities = Quantity::names(sys.balancers.len(), sys.imbalances.len())
                .into_iter()
                .filter_map(|n| {
                    let v = sys.get(sys.quantity(&n).ok()?);
                    Some((n, serde_json::json!(v)))
                })
                .collect::<serde_json::Map<_, _>>();
            let about = serde_json::json!({
                "system": path.display().to_string(),
                "quantities": quantities,
            });
            write(&a, &br, &q, &system_dof_names(&sys), about)
        }
        None => {
            let p = cmd_params::params_from_assignments(&a.set)?;
            let param: Param = a.param.trim().parse()?;
            let br =
                bifurcation::equilibrium_branch(&p, param, (a.from, a.to), start, &opts, cancel)
                    .map_err(interrupted)?;
            let about = serde_json::json!({
                "params": Param::ALL.iter().map(|q| (q.name().to_string(), serde_json::json!(p.get(*q)))).collect::<serde_json::Map<_, _>>(),
                "rotor": p.rotor().to_string(),
            });
            write(&a, &br, &param, &dof_names(&p), about)
        }
    }
}

/// Write the branch `br` in `param` (coordinates `names`) and report it; `about` (an object)
/// describes the input in the JSON.
fn write<K: AxisKey>(
    a: &Args,
    br: &EquilibriumBranch<K>,
    param: &K,
    names: &[String],
    about: serde_json::Value,
) -> Result<i32, CliError> {
    if br.parameter.is_empty() {
        return Err(AbbError::option("param", &a.param, "the branch has no point").into());
    }
    let stem = &a.name;
    let pname = param.key_name();
    let label = param.key_label();
    let mut csv = format!("{pname},stable,r,{}\n", names.join(","));
    let r: Vec<f64> = br.q.iter().map(|q| q[0].hypot(q[1])).collect();
    for (k, q) in br.q.iter().enumerate() {
        let _ = write!(
            csv,
            "{:?},{},{:?}",
            br.parameter[k],
            u8::from(br.stable[k]),
            r[k]
        );
        for v in q {
            let _ = write!(csv, ",{v:?}");
        }
        csv.push('\n');
    }
    let sp: Vec<serde_json::Value> = br
        .special_points
        .iter()
        .map(|s| {
            serde_json::json!({
                "kind": s.kind.name(),
                "parameter": s.parameter,
                "q": s.q,
                "frequency": opt(s.frequency),
                "lyapunov": opt(s.lyapunov),
                "located": s.located,
            })
        })
        .collect();
    let mut meta = serde_json::json!({
        "kind": "equilibrium_branch",
        "param": pname,
        "unit": param.key_unit(),
        "range": [a.from, a.to],
        "points": br.parameter.len(),
        "coordinates": names,
        "special_points": sp,
        "stops": br.stops.iter().map(stop_name).collect::<Vec<_>>(),
        "structural_zeros": br.structural_zeros,
    });
    if let (Some(m), serde_json::Value::Object(extra)) = (meta.as_object_mut(), about) {
        m.extend(extra);
    }
    std::fs::create_dir_all(&a.out).map_err(|e| WriteError::Io {
        path: a.out.clone(),
        message: e.to_string(),
    })?;
    let put = |file: String, bytes: &[u8]| -> Result<PathBuf, WriteError> {
        let path = a.out.join(file);
        std::fs::write(&path, bytes).map_err(|e| WriteError::Io {
            path: path.clone(),
            message: e.to_string(),
        })?;
        Ok(path)
    };
    let json = serde_json::to_string_pretty(&meta).map_err(|e| WriteError::Io {
        path: a.out.join(format!("{stem}.json")),
        message: e.to_string(),
    })?;
    let mut files = vec![
        put(format!("{stem}.csv"), csv.as_bytes())?,
        put(format!("{stem}.json"), format!("{json}\n").as_bytes())?,
    ];
    if br.parameter.len() >= 2 {
        let split = |v: &[f64], keep: bool| -> Vec<f64> {
            v.iter()
                .zip(&br.stable)
                .map(|(&x, &s)| if s == keep { x } else { f64::NAN })
                .collect()
        };
        let phi: Vec<f64> = match names.iter().position(|n| n == "phi_1") {
            Some(i) => br.q.iter().map(|q| q[i].to_degrees()).collect(),
            None => vec![f64::NAN; r.len()],
        };
        let (rs, ru) = (split(&r, true), split(&r, false));
        let (ps, pu) = (split(&phi, true), split(&phi, false));
        let panels = [
            Panel {
                label: "r [m]",
                series: vec![("stable", &rs), ("unstable", &ru)],
            },
            Panel {
                label: "phi_1 [deg]",
                series: vec![("stable", &ps), ("unstable", &pu)],
            },
        ];
        let png = a.out.join(format!("{stem}.png"));
        let title = format!("Equilibrium branch in {label}");
        plot::lines_png(&title, &label, &br.parameter, &panels, &png, 900)?;
        files.push(png);
    }
    say!(
        "{} points on {} in [{}, {}]; {} special points",
        br.parameter.len(),
        pname,
        a.from,
        a.to,
        br.special_points.len()
    );
    for s in &br.stops {
        say!("  ended: {}", stop_name(s));
    }
    for s in &br.special_points {
        say!(
            "  {} at {} = {:.10}{}",
            s.kind.name(),
            pname,
            s.parameter,
            s.frequency
                .map(|f| format!(" (frequency {f:.6} rad/s)"))
                .unwrap_or_default()
        );
    }
    for f in &files {
        say!("wrote {}", f.display());
    }
    Ok(0)
}

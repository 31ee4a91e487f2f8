//! `--system FILE` (issue 22 item 5): every subcommand that takes it gives, for the paper's rotor
//! written as a system file (examples/system/paper.toml + paper.npz, and the same system saved
//! as JSON), the results of the built-in parameter path — at the same spin speeds in rad/s (the
//! system's ω0 is its lowest natural frequency without balls, not the paper's ω0, so ratios are
//! converted); hostile files and quantities are clear errors naming the file and the field.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use abbsim_core::Params;
use abbsim_core::system::{System, io};

fn abbsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_abbsim"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let o = abbsim(args);
    let (so, se) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(o.status.success(), "{args:?}: {so}{se}");
    so
}

fn fails(args: &[&str]) -> String {
    let o = abbsim(args);
    assert_eq!(o.status.code(), Some(2), "{args:?} should fail");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("abbsim-cli-sys-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

/// The committed example file of the paper's rotor.
fn paper_toml() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/system/paper.toml")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// ω0 of the paper's parameters and of its system (rad/s).
fn omegas() -> (f64, f64) {
    let p = Params::paper();
    let sys = System::from_params(&p).expect("system");
    (p.omega0(), sys.model().expect("model").scales().omega0)
}

fn num_after(line: &str, key: &str) -> f64 {
    let rest = line.split(key).nth(1).expect("key present");
    rest.trim_start_matches([' ', '='])
        .split_whitespace()
        .next()
        .expect("a number")
        .trim_end_matches([',', ')', ':'])
        .parse()
        .unwrap_or_else(|_| panic!("a number after {key} in {line}"))
}

/// The example file is the paper's preset: it loads to `System::from_params(paper)` exactly
/// (the script `cargo run --example system` wrote it; a stale file would fail here).
#[test]
fn example_file_is_the_paper_preset() {
    let sys = io::load(&paper_toml()).expect("load");
    assert_eq!(sys, System::from_params(&Params::paper()).expect("system"));
}

fn stability_numbers(out: &str) -> (String, f64, Vec<(f64, f64)>) {
    let verdict = out
        .lines()
        .find(|l| l.starts_with("verdict"))
        .expect("verdict")
        .split('=')
        .nth(1)
        .expect("value")
        .trim()
        .to_string();
    let abscissa = num_after(
        out.lines()
            .find(|l| l.starts_with("abscissa"))
            .expect("abscissa"),
        "abscissa",
    );
    let mut ev: Vec<(f64, f64)> = out
        .lines()
        .skip_while(|l| !l.starts_with("eigenvalues"))
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].parse().expect("re"),
                f[1].trim_end_matches('i').parse().expect("im"),
            )
        })
        .collect();
    ev.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    (verdict, abscissa, ev)
}

/// `stability --system` at the paper's speeds equals `stability` (verdict; abscissa and every
/// eigenvalue to 1e-10 of the spectral radius), for the TOML and a JSON copy; `--omega-ratio`
/// uses the system's ω0.
#[test]
fn stability_with_a_system_equals_the_params_path() {
    let (w0p, w0s) = omegas();
    let dir = tmp("stab");
    let json = dir.join("paper.json");
    io::save(
        &io::load(&paper_toml()).expect("load"),
        &json,
        "paper-matrices.npz",
    )
    .expect("save");
    for ratio in [0.5, 1.5, 3.0] {
        let a = stability_numbers(&ok(&["stability", "--omega-ratio", &ratio.to_string()]));
        let omega = format!("omega={:?}", ratio * w0p);
        for file in [paper_toml(), json.clone()] {
            let out = ok(&["stability", "--system", s(&file), "--set", &omega]);
            assert!(out.contains("omega0 = "), "{out}");
            let b = stability_numbers(&out);
            assert_eq!(a.0, b.0, "ω/ω0 = {ratio}");
            let radius = a.2.iter().fold(0.0f64, |m, z| m.max(z.0.hypot(z.1)));
            assert!((a.1 - b.1).abs() <= 1e-10 * radius, "{} vs {}", a.1, b.1);
            assert_eq!(a.2.len(), b.2.len());
            for (x, y) in a.2.iter().zip(&b.2) {
                assert!(
                    (x.0 - y.0).hypot(x.1 - y.1) <= 1e-10 * radius,
                    "ω/ω0 = {ratio}: {x:?} vs {y:?}"
                );
            }
        }
    }
    // --omega-ratio with a system is a ratio of its own ω0
    let b = ok(&[
        "stability",
        "--system",
        s(&paper_toml()),
        "--omega-ratio",
        "2",
    ]);
    let w = num_after(
        b.lines().find(|l| l.starts_with("omega ")).expect("omega"),
        "omega",
    );
    assert!((w - 2.0 * w0s).abs() <= 1e-12 * w, "{w} vs {}", 2.0 * w0s);
}

fn onsets(out: &str) -> Vec<(f64, String)> {
    out.lines()
        .filter(|l| l.contains("(omega = "))
        .map(|l| {
            (
                num_after(l, "(omega"),
                l.rsplit("):").next().expect("verdicts").trim().to_string(),
            )
        })
        .collect()
}

/// `onset --system` finds the paper's transitions at the same speeds (rad/s, to the printed
/// 1e-6 rad/s plus 2e-9 relative) over the same range.
#[test]
fn onset_with_a_system_equals_the_params_path() {
    let (w0p, w0s) = omegas();
    let to = format!("{:?}", 5.0 * w0p / w0s);
    let file = paper_toml();
    let mut total = 0;
    for (set_p, set_s) in [
        ("n_balls=2", "balancers[0].n_balls=2"),
        ("n_balls=3", "balancers[0].n_balls=3"),
    ] {
        let a = onsets(&ok(&["onset", "--from", "0", "--to", "5", "--set", set_p]));
        let b = onsets(&ok(&[
            "onset",
            "--system",
            s(&file),
            "--from",
            "0",
            "--to",
            &to,
            "--set",
            set_s,
        ]));
        assert_eq!(a.len(), b.len(), "{set_p}: {a:?} vs {b:?}");
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.1, y.1);
            assert!((x.0 - y.0).abs() <= 2e-6 + 2e-9 * x.0, "{x:?} vs {y:?}");
        }
        total += a.len();
    }
    assert!(total >= 2, "{total} transitions in all");
}

/// `map --system` over `omega` × `balancers[0].ball_mass` writes the verdicts of `map` over
/// `omega` × `m` (the same values), byte for byte; a `rotor.K` axis works; quantity names are
/// checked.
#[test]
fn map_with_a_system_equals_the_params_path() {
    let (w0p, _) = omegas();
    let (a, b) = (tmp("map-a"), tmp("map-b"));
    let x = format!("omega={:?}:{:?}:30", 0.2 * w0p, 4.5 * w0p);
    let common = ["--method", "full", "--no-boundary", "--threads", "2"];
    let mut pa = vec!["map", "--x", &x, "--y", "m=0.002:0.04:8", "--out", s(&a)];
    pa.extend(common);
    ok(&pa);
    let pt = paper_toml();
    let mut pb = vec![
        "map",
        "--system",
        s(&pt),
        "--x",
        &x,
        "--y",
        "balancers[0].ball_mass=0.002:0.04:8",
        "--out",
        s(&b),
    ];
    pb.extend(common);
    let out = ok(&pb);
    assert!(out.contains("8 x 30 cells (full)"), "{out}");
    let va = std::fs::read(a.join("map_verdict.npy")).expect("a");
    let vb = std::fs::read(b.join("map_verdict.npy")).expect("b");
    assert_eq!(va, vb);
    let meta = std::fs::read_to_string(b.join("map.json")).expect("json");
    assert!(meta.contains("balancers[0].ball_mass"), "{meta}");
    // a matrix scale as an axis
    let c = tmp("map-c");
    let out = ok(&[
        "map",
        "--system",
        s(&paper_toml()),
        "--x",
        "omega=50:1500:12",
        "--y",
        "rotor.K=0.5:2:4:log",
        "--no-boundary",
        "--out",
        s(&c),
    ]);
    assert!(out.contains("4 x 12 cells"), "{out}");
    // names of the built-in parameters are not the system's
    let e = fails(&[
        "map",
        "--system",
        s(&paper_toml()),
        "--x",
        "omega_ratio=0:5:3",
        "--y",
        "m=0.01:0.02:3",
        "--out",
        s(&c),
    ]);
    assert!(
        e.contains("quantity") && e.contains("omega_ratio") && e.contains("balancers[0].ball_mass"),
        "{e}"
    );
    let e = fails(&[
        "map",
        "--system",
        s(&paper_toml()),
        "--x",
        "omega=100:900:3",
        "--y",
        "balancers[0].n_balls=1.5,2",
        "--out",
        s(&c),
    ]);
    assert!(
        e.contains("balancers[0].n_balls") && e.contains("1.5"),
        "{e}"
    );
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (head, rows)
}

fn column(c: &(Vec<String>, Vec<Vec<f64>>), name: &str) -> Vec<f64> {
    let i =
        c.0.iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name} not in {:?}", c.0));
    c.1.iter().map(|r| r[i]).collect()
}

fn close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= rel * scale,
            "{what}: {x} vs {y} (scale {scale})"
        );
    }
}

/// `campbell --system` over the same speeds gives the same forward critical speed and the same
/// frequencies, whirl directions and damping of every mode (1e-9 of the largest).
#[test]
fn campbell_with_a_system_equals_the_params_path() {
    let (w0p, w0s) = omegas();
    let d = tmp("campbell");
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    let oa = ok(&["campbell", "--to", "3", "--points", "13", "--out", s(&a)]);
    let to = format!("{:?}", 3.0 * w0p / w0s);
    let ob = ok(&[
        "campbell",
        "--system",
        s(&paper_toml()),
        "--to",
        &to,
        "--points",
        "13",
        "--out",
        s(&b),
    ]);
    let crit = |o: &str| -> Vec<f64> {
        o.lines()
            .filter(|l| l.trim_start().starts_with("omega = "))
            .map(|l| num_after(l, "omega"))
            .collect()
    };
    let (ca, cb) = (crit(&oa), crit(&ob));
    assert!(!ca.is_empty(), "{oa}");
    close(&ca, &cb, 1e-9, "critical speeds");
    let (ta, tb) = (csv(&a), csv(&b));
    for col in ["omega", "mode", "frequency", "re", "im", "damping_ratio"] {
        close(&column(&ta, col), &column(&tb, col), 1e-9, col);
    }
    let whirl = |path: &Path| -> Vec<String> {
        let i = ta.0.iter().position(|h| h == "whirl").expect("whirl");
        std::fs::read_to_string(path)
            .expect("csv")
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(i).expect("field").to_string())
            .collect()
    };
    assert_eq!(whirl(&a), whirl(&b));
}

/// `simulate --system` at the paper's speed from the paper's start equals `simulate` (every
/// rotor coordinate and ball angle, 1e-8 of its largest value, Dormand–Prince at 1e-11).
#[test]
fn simulate_with_a_system_equals_the_params_path() {
    let (w0p, _) = omegas();
    let d = tmp("sim");
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    let common = [
        "--t-end", "0.05", "--method", "dop853", "--rtol", "1e-11", "--atol", "1e-14", "--points",
        "21",
    ];
    let mut pa = vec!["simulate", "--omega-ratio", "3", "--out", s(&a)];
    pa.extend(common);
    ok(&pa);
    let omega = format!("omega={:?}", 3.0 * w0p);
    let file = paper_toml();
    let mut pb = vec![
        "simulate",
        "--system",
        s(&file),
        "--set",
        &omega,
        "--out",
        s(&b),
    ];
    pb.extend(common);
    ok(&pb);
    let (ta, tb) = (csv(&a), csv(&b));
    assert_eq!(
        tb.0[..7],
        ["t", "x", "y", "alpha", "beta", "phi_1", "phi_2"]
    );
    for col in [
        "t",
        "x",
        "y",
        "alpha",
        "beta",
        "phi_1",
        "phi_2",
        "x_dot",
        "phi_2_dot",
    ] {
        close(&column(&ta, col), &column(&tb, col), 1e-8, col);
    }
}

/// `runup --system` through the same speeds (ratios converted to the system's ω0) gives the
/// same spin, drive torque and response (1e-6 of the largest value; the default tolerances).
#[test]
fn runup_with_a_system_equals_the_params_path() {
    let (w0p, w0s) = omegas();
    let d = tmp("runup");
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    let common = [
        "--duration",
        "0.1",
        "--hold",
        "0.02",
        "--method",
        "dop853",
        "--points",
        "25",
    ];
    let mut pa = vec!["runup", "--from", "0.2", "--to", "2.5", "--out", s(&a)];
    pa.extend(common);
    ok(&pa);
    let (from, to) = (
        format!("{:?}", 0.2 * w0p / w0s),
        format!("{:?}", 2.5 * w0p / w0s),
    );
    let file = paper_toml();
    let mut pb = vec![
        "runup",
        "--system",
        s(&file),
        "--from",
        &from,
        "--to",
        &to,
        "--out",
        s(&b),
    ];
    pb.extend(common);
    ok(&pb);
    let (ta, tb) = (csv(&a), csv(&b));
    for col in [
        "omega", "torque", "x", "y", "alpha", "beta", "phi_1", "phi_2",
    ] {
        close(&column(&ta, col), &column(&tb, col), 1e-6, col);
    }
}

/// Hostile files: each error names the file and the field, exit code 2, before any work.
#[test]
fn hostile_system_files_name_the_file_and_the_field() {
    let d = tmp("hostile");
    let good = std::fs::read_to_string(paper_toml()).expect("toml");
    std::fs::copy(
        paper_toml().with_file_name("paper.npz"),
        d.join("paper.npz"),
    )
    .expect("npz");
    let cases: [(&str, String, &[&str]); 7] = [
        (
            "mass",
            good.replace("ball_mass = 0.01", "ball_mass = -0.01"),
            &["balancers[0].ball_mass", "-0.01"],
        ),
        (
            "key",
            good.replace("\ndrag = ", "\ndragg = "),
            &["balancers[0].dragg", "unknown field"],
        ),
        (
            "omega",
            good.replace("omega = 346", "# omega = 346"),
            &["missing field `omega`"],
        ),
        (
            "npz",
            good.replace("paper.npz", "nope.npz"),
            &["nope.npz", "matrices"],
        ),
        (
            "node",
            good.replace("translation = [0, 1]", "translation = [0, 7]"),
            &["nodes[0]", "coordinate 7"],
        ),
        (
            "format",
            good.replace("abbsim-system/1", "abbsim-system/2"),
            &["format", "abbsim-system/1"],
        ),
        (
            "balancer-node",
            good.replace("[[balancers]]\nnode = 0", "[[balancers]]\nnode = 3"),
            &["balancers[0].node", "3"],
        ),
    ];
    for (tag, text, want) in cases {
        let f = d.join(format!("{tag}.toml"));
        std::fs::write(&f, text).expect("write");
        let e = fails(&["stability", "--system", s(&f)]);
        assert!(e.contains(s(&f)) || tag == "npz", "{tag}: {e}");
        for w in want {
            assert!(e.contains(w), "{tag}: {e} lacks {w}");
        }
    }
    let e = fails(&["onset", "--system", s(&d.join("absent.toml"))]);
    assert!(e.contains("absent.toml"), "{e}");
    let e = fails(&[
        "stability",
        "--system",
        s(&paper_toml()),
        "--set",
        "mass_ratio=0.1",
    ]);
    assert!(e.contains("quantity") && e.contains("mass_ratio"), "{e}");
}

/// `basin --system` over the ball angles at the paper's speed gives the outcomes of `basin`
/// (byte for byte) and their peak radii (1e-6 of the largest); coordinates are the system's.
#[test]
fn basin_with_a_system_equals_the_params_path() {
    let (w0p, _) = omegas();
    let (a, b) = (tmp("basin-a"), tmp("basin-b"));
    let common = [
        "--x",
        "phi_1=0:6:3",
        "--y",
        "phi_2=0.5:5.5:3",
        "--t-end",
        "0.3",
        "--samples",
        "101",
        "--threads",
        "2",
    ];
    let mut pa = vec!["basin", "--omega-ratio", "3", "--out", s(&a)];
    pa.extend(common);
    ok(&pa);
    let omega = format!("omega={:?}", 3.0 * w0p);
    let file = paper_toml();
    let mut pb = vec![
        "basin",
        "--system",
        s(&file),
        "--set",
        &omega,
        "--out",
        s(&b),
    ];
    pb.extend(common);
    ok(&pb);
    let oa = std::fs::read(a.join("basin_outcome.npy")).expect("a");
    let ob = std::fs::read(b.join("basin_outcome.npy")).expect("b");
    assert_eq!(oa, ob);
    let (ta, tb) = (csv(&a.join("basin.csv")), csv(&b.join("basin.csv")));
    close(
        &column(&ta, "peak_r"),
        &column(&tb, "peak_r"),
        1e-6,
        "peak_r",
    );
    let e = fails(&[
        "basin",
        "--system",
        s(&file),
        "--x",
        "theta=0:1:2",
        "--y",
        "phi_2=0:1:2",
        "--t-end",
        "0.1",
        "--out",
        s(&b),
    ]);
    assert!(e.contains("theta") && e.contains("alpha"), "{e}");
}

/// A file written by Python (the JSON form; the `.npz` by numpy's `np.savez_compressed`, with
/// `M` and `G` in Fortran order) from the example: it loads to the same system, and
/// `stability --system` on it prints what the TOML example prints.
#[test]
fn a_numpy_written_file_loads_to_the_same_system() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/paper_numpy.json");
    assert_eq!(
        io::load(&fixture).expect("load"),
        io::load(&paper_toml()).expect("load")
    );
    let a = ok(&[
        "stability",
        "--system",
        s(&paper_toml()),
        "--omega-ratio",
        "2",
    ]);
    let b = ok(&["stability", "--system", s(&fixture), "--omega-ratio", "2"]);
    let tail = |o: &str| o.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(tail(&a), tail(&b));
}

/// The special points of a `continue` JSON: (kind, parameter, frequency).
fn special_points(dir: &Path) -> (Vec<(String, f64, f64)>, serde_json::Value) {
    let text = std::fs::read_to_string(dir.join("branch.json")).expect("branch.json");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let sp = v["special_points"]
        .as_array()
        .expect("special points")
        .iter()
        .map(|s| {
            (
                s["kind"].as_str().expect("kind").to_string(),
                s["parameter"].as_f64().expect("parameter"),
                s["frequency"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    (sp, v)
}

/// `continue --system` in `omega` (rad/s) over the paper range times ω0 finds the Hopf points of
/// `continue --param omega_ratio` times ω0 (1e-9 relative), with the same frequencies (1e-8),
/// for two and three balls; its CSV names the rotor's coordinates; a parameter-table name, a
/// ball count and an absent balancer are refused naming them.
#[test]
fn continue_with_a_system_equals_the_params_path() {
    let (w0p, _) = omegas();
    let file = paper_toml();
    let dir = tmp("continue");
    for (set_p, set_s) in [
        ("n_balls=2", "balancers[0].n_balls=2"),
        ("n_balls=3", "balancers[0].n_balls=3"),
    ] {
        let (a, b) = (
            dir.join(format!("p-{set_p}")),
            dir.join(format!("s-{set_p}")),
        );
        ok(&[
            "continue",
            "--param",
            "omega_ratio",
            "--from",
            "0.5",
            "--to",
            "1.5",
            "--set",
            set_p,
            "--out",
            s(&a),
        ]);
        let out = ok(&[
            "continue",
            "--system",
            s(&file),
            "--param",
            "omega",
            "--from",
            &format!("{:?}", 0.5 * w0p),
            "--to",
            &format!("{:?}", 1.5 * w0p),
            "--set",
            set_s,
            "--out",
            s(&b),
        ]);
        assert!(out.contains("hopf at omega = "), "{out}");
        let ((pa, _), (pb, meta)) = (special_points(&a), special_points(&b));
        assert!(!pa.is_empty());
        assert_eq!(pa.len(), pb.len(), "{pa:?} vs {pb:?}");
        for (x, y) in pa.iter().zip(&pb) {
            assert_eq!(x.0, y.0);
            assert!((y.1 - x.1 * w0p).abs() <= 1e-9 * y.1, "{x:?} vs {y:?}");
            if x.0 == "hopf" {
                assert!((y.2 - x.2).abs() <= 1e-8 * x.2, "{x:?} vs {y:?}");
            }
        }
        assert_eq!(meta["param"], "omega");
        assert_eq!(meta["unit"], "rad/s");
        let header = std::fs::read_to_string(b.join("branch.csv")).expect("csv");
        let header = header.lines().next().expect("header");
        assert!(
            header.starts_with("omega,stable,r,x,y,alpha,beta,phi_1,phi_2"),
            "{header}"
        );
    }
    for (param, what) in [
        ("omega_ratio", "parameter-table name"),
        ("balancers[0].n_balls", "not a continuous quantity"),
        ("balancers[1].drag", "unknown quantity"),
    ] {
        let e = fails(&[
            "continue",
            "--system",
            s(&file),
            "--param",
            param,
            "--from",
            "1",
            "--to",
            "2",
            "--out",
            s(&dir.join("bad")),
        ]);
        assert!(e.contains(param) && e.contains(what), "{param}: {e}");
    }
}

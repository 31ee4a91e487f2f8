//! Per-speed stability and the onset scan of a finite-element beam rotor with one balancer
//! (issue 22, "Sizes that FE rotors have"): timings of abbsim's stability engine, and the
//! assembled first-order state matrix written out so that `benches/python/fe_stability.py`
//! can time `scipy.linalg.eigvals` on the very same matrix in the same run.
//!
//! `cargo bench -p abbsim-core --bench fe_stability -- [--dof N] [--out FILE] [--onset]`
//! prints one JSON object; with `--out FILE` the state matrix at the benchmark speed is written
//! as raw little-endian f64, row-major (its dimension in the JSON).
#![allow(
    missing_docs,
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::unwrap_used
)]

use std::io::Write;
use std::time::Instant;

use abbsim_core::model::rotors::fe_beam::FeBeam;
use abbsim_core::stability::{Problem, onset_speeds};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Where faer overtakes the EISPACK QR of the small paths (`eigenvalues_of`, heap above 12):
/// per size, the median time of each on the state matrices of the rigid two-plane rotor (16) and
/// of FE rotors (20 … 204).
fn crossover() {
    use abbsim_core::linalg::eigen::eigenvalues_of;
    let time = |f: &dyn Fn()| {
        f();
        let mut ts = Vec::new();
        for _ in 0..21 {
            let t = Instant::now();
            f();
            ts.push(t.elapsed().as_secs_f64());
        }
        median(ts)
    };
    let rigid = abbsim_core::Model::new(
        &abbsim_core::Params::rodrigues_2011(0.01, 0.005, 0.004, 0.7, 0.05, 2.0).expect("valid"),
    );
    let mut models = vec![rigid];
    for dof in [8usize, 12, 16, 20, 28, 40, 100, 200] {
        let beam = FeBeam::steel_with_dof(dof);
        models.push(
            beam.system(2, 5e-3, 400.0)
                .expect("sys")
                .model()
                .expect("model"),
        );
    }
    for model in models {
        let problem = Problem::new(&model);
        let a = problem.state_matrix_at(model.omega()).expect("a");
        let n = a.nrows();
        let own = time(&|| {
            eigenvalues_of(&a).expect("own");
        });
        let fa = time(&|| {
            let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
            m.eigenvalues().expect("faer");
        });
        let tuned = |bt: usize| {
            use faer::Auto;
            use faer::dyn_stack::{MemBuffer, MemStack};
            use faer::linalg::evd::{ComputeEigenvectors, EvdParams, evd_real, evd_scratch};
            let mut params = <EvdParams as Auto<f64>>::auto();
            params.schur.blocking_threshold = bt;
            let params = faer::Spec::new(params);
            let par = faer::Par::Seq;
            let no = ComputeEigenvectors::No;
            time(&|| {
                let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
                let mut mem = MemBuffer::new(evd_scratch::<f64>(n, no, no, par, params));
                let mut re = faer::diag::Diag::<f64>::zeros(n);
                let mut im = faer::diag::Diag::<f64>::zeros(n);
                evd_real(
                    m.as_ref(),
                    re.as_mut(),
                    im.as_mut(),
                    None,
                    None,
                    par,
                    MemStack::new(&mut mem),
                    params,
                )
                .expect("faer");
            })
        };
        println!(
            "{{\"state_dim\": {n}, \"faer_unblocked_us\": {:.2}, \"faer_bt150_us\": {:.2}}}",
            tuned(100_000) * 1e6,
            tuned(150) * 1e6
        );
        println!(
            "{{\"state_dim\": {n}, \"eispack_us\": {:.2}, \"faer_us\": {:.2}}}",
            own * 1e6,
            fa * 1e6
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let dof: usize = arg("--dof").map_or(100, |s| s.parse().expect("--dof N"));
    let out = arg("--out");
    let onset = args.iter().any(|a| a == "--onset");
    if args.iter().any(|a| a == "--crossover") {
        crossover();
        return;
    }
    let beam = FeBeam::steel_with_dof(dof);
    let sys = beam.system(2, 5e-3, 400.0).expect("system");
    let model = sys.model().expect("model");
    let t = Instant::now();
    let problem = Problem::new(&model);
    let prepare = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let again = Problem::new(&model);
    let prepare_warm = t.elapsed().as_secs_f64();
    drop(again);
    let w0 = problem.omega0();
    // speeds spread over the first two criticals, as a map row or a scan visits them
    let speeds: Vec<f64> = (1..=40).map(|i| w0 * 0.1 * i as f64).collect();
    let time_each = |f: &dyn Fn(f64)| -> f64 {
        for &w in &speeds[..3] {
            f(w);
        }
        let mut ts = Vec::new();
        for _ in 0..3 {
            for &w in &speeds {
                let t = Instant::now();
                f(w);
                ts.push(t.elapsed().as_secs_f64());
            }
        }
        median(ts)
    };
    let lean = time_each(&|w| {
        problem.abscissa_and_verdict(w).expect("verdict");
    });
    let fast = time_each(&|w| {
        problem.verdict_fast(w).expect("verdict");
    });
    let full = time_each(&|w| {
        problem.analyze(w).expect("analyze");
    });
    let a = problem
        .state_matrix_at(model.omega())
        .expect("state matrix");
    let dim = a.nrows();
    let here = problem
        .abscissa_and_verdict(model.omega())
        .expect("verdict");
    if let Some(path) = &out {
        let mut f = std::fs::File::create(path).expect("create --out file");
        let mut buf = Vec::with_capacity(dim * dim * 8);
        for i in 0..dim {
            for j in 0..dim {
                buf.extend_from_slice(&a[(i, j)].to_le_bytes());
            }
        }
        f.write_all(&buf).expect("write");
    }
    let (mut scan_s, mut scan_n, mut onsets) = (f64::NAN, 0usize, String::from("[]"));
    if onset {
        // the whole onset scan over (0, 3 ω0) in the model's unit
        let t = Instant::now();
        let found = onset_speeds(&model, 0.0, 3.0).expect("onset");
        scan_s = t.elapsed().as_secs_f64();
        // ~600 scan points + ~30 bisection steps per onset (ONSET_SCAN_STEP = 0.005)
        scan_n = 600 + 30 * found.len();
        onsets = format!(
            "[{}]",
            found
                .iter()
                .map(|o| format!(
                    "{{\"omega\": {}, \"from\": \"{}\", \"to\": \"{}\"}}",
                    o.omega, o.from, o.to
                ))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    println!(
        "{{\"rotor_dof\": {}, \"ndof\": {}, \"state_dim\": {dim}, \"omega0\": {w0}, \
         \"prepare_s\": {prepare}, \"prepare_warm_s\": {prepare_warm}, \"abscissa_and_verdict_s\": {lean}, \"verdict_fast_s\": {fast}, \
         \"analyze_s\": {full}, \"onset_scan_s\": {scan_s}, \"onset_evaluations\": {scan_n}, \
         \"onsets\": {onsets}, \"abscissa\": {}, \"verdict\": \"{}\"}}",
        model.rotor_ndof(),
        model.ndof(),
        here.abscissa,
        here.verdict
    );
}

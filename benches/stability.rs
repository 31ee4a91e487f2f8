//! Benchmarks of one stability cell (criterion): `analyze` (eigenvalues + structured
//! characteristic polynomial + Routh–Hurwitz), `abscissa_and_verdict` (the full map's cell) and `verdict_fast` (certified Routh–Hurwitz, with
//! the eigenvalue fallback where it ties), at the paper's baseline with ω/ω0 = 3 (stable) and
//! 0.5 (unstable), for n = 2 and n = 4 balls; plus `unbalanced` at ω/ω0 = 0.5 and
//! `onset_speeds` on [0, 5]. Run with `cargo bench --bench stability`. Every cell bench reports
//! its throughput in cells (matrices) per second on one core (`Throughput::Elements(1)`).
//! `eigenvalues_12x12` (abbsim's balancing + Hessenberg + Francis QR, eigenvalues only) sits
//! beside faer 0.24's `Mat::eigenvalues` on the same matrix (`faer_eigenvalues_12x12`); LAPACK's
//! dgeev / dhseqr on the same matrices is timed in `benches/python/map_baseline.py`.
#![allow(missing_docs)]

use std::hint::black_box;

use abbsim::Model;
use abbsim::core::equilibrium::{balanced_state, unbalanced};
use abbsim::core::linearize::linearize;
use abbsim::core::stability::{
    abscissa_and_verdict, analyze, eigenvalues_of, onset_speeds, verdict_fast,
};
use abbsim::{Param, Params};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn cell(c: &mut Criterion) {
    let mut g = c.benchmark_group("stability_cell");
    g.throughput(Throughput::Elements(1));
    for n in [2.0, 4.0] {
        for w in [3.0, 0.5] {
            let p = Params::paper()
                .with(Param::OmegaRatio, w)
                .and_then(|p| p.with(Param::NBalls, n))
                .expect("valid");
            g.bench_function(format!("analyze_n{n}_w{w}"), |b| {
                b.iter(|| analyze(black_box(&Model::new(&p))))
            });
            g.bench_function(format!("abscissa_and_verdict_n{n}_w{w}"), |b| {
                b.iter(|| abscissa_and_verdict(black_box(&Model::new(&p))))
            });
            g.bench_function(format!("verdict_fast_n{n}_w{w}"), |b| {
                b.iter(|| verdict_fast(black_box(&Model::new(&p))))
            });
        }
    }
    // the two parts of `analyze`
    let p = Params::paper()
        .with(Param::OmegaRatio, 3.0)
        .expect("valid")
        .nondimensional();
    let q = balanced_state(&Model::new(&p)).expect("exists");
    g.bench_function("linearize_n2", |b| {
        b.iter(|| linearize(black_box(&Model::new(&p)), &q))
    });
    let a = linearize(&Model::new(&p), &q).expect("ok").a;
    g.bench_function("eigenvalues_12x12", |b| {
        b.iter(|| eigenvalues_of(black_box(&a)))
    });
    let fa = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    g.bench_function("faer_eigenvalues_12x12", |b| {
        b.iter(|| black_box(&fa).eigenvalues())
    });
    g.finish();
}

fn searches(c: &mut Criterion) {
    let mut g = c.benchmark_group("stability_search");
    g.sample_size(10);
    let half = Params::paper().with(Param::OmegaRatio, 0.5).expect("valid");
    g.bench_function("unbalanced_w0.5", |b| {
        b.iter(|| unbalanced(black_box(&Model::new(&half))))
    });
    let p = Params::paper();
    g.bench_function("onset_speeds_0_5", |b| {
        b.iter(|| onset_speeds(black_box(&Model::new(&p)), 0.0, 5.0))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // no plots: the plotters backend needs system fonts that CI machines may lack
    config = Criterion::default().without_plots();
    targets = cell, searches
}
criterion_main!(benches);

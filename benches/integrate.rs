//! Criterion benches of the integrators (release build: `cargo bench --bench integrate`):
//! one generalized-α step and one DOP853 step on the ABB (n = 2, ω/ω0 = 3), and whole
//! ω/ω0 = 3 runs over 2 s with each method's default settings.
//!
//! Steps per second of generalized-α = 1 / (time of one step); the target is ≥ 1e6 on one
//! core for n = 2.
//!
//! Run-up (issue 12): one step of each method on the ABB under a ramp ω(t) (Euler terms
//! active) against the constant-spin step, and whole runs from 2.5 to 3 ω0 over 2 s against the
//! constant 3 ω0 run; target: the run-up within 10 % of the constant spin.

use abbsim::Model;
use abbsim::eom::Abb;
use abbsim::integrate::{
    Method, SimOptions, dop853, galpha, paper_initial_state, simulate, simulate_spin,
};
use abbsim::spin::Scheduled;
use abbsim::{Param, Params, Spin};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn params(n: usize) -> Params {
    Params::paper()
        .with(Param::OmegaRatio, 3.0)
        .and_then(|p| p.with(Param::NBalls, n as f64))
        .expect("valid")
}

fn bench_steps(c: &mut Criterion) {
    for n in [2usize, 5] {
        let p = params(n);
        let y0 = paper_initial_state(&Model::new(&p));
        let o = SimOptions::new(1.0);
        // 1e-5 s is a typical accepted step at the default rtol 1e-8 (about 0.5 M steps per
        // simulated second in the transient)
        let mut g = galpha::Stepper::new(Abb::new(&p), &y0, &o).expect("stepper");
        c.bench_function(&format!("generalized-alpha step n={n} h=1e-5"), |b| {
            b.iter(|| g.step(black_box(1e-5)).expect("step"))
        });
        let mut e = dop853::Stepper::new(Abb::new(&p), &y0).expect("stepper");
        c.bench_function(&format!("dop853 step n={n} h=1e-4"), |b| {
            b.iter(|| e.step(black_box(1e-4)).expect("step"))
        });
    }
}

fn bench_runs(c: &mut Criterion) {
    let p = params(2);
    let mut group = c.benchmark_group("run omega_ratio=3 t_end=2 s defaults");
    group.sample_size(10);
    for m in [Method::Dop853, Method::GeneralizedAlpha] {
        let mut o = SimOptions::new(2.0);
        o.method = m;
        o.t_eval = Some(vec![2.0]);
        group.bench_function(m.name(), |b| {
            b.iter(|| simulate(black_box(&Model::new(&p)), &o).expect("runs"))
        });
    }
    let mut o = SimOptions::new(2.0);
    o.method = Method::Dop853;
    o.rtol = 1e-9;
    o.atol = 1e-12;
    o.t_eval = Some(vec![2.0]);
    group.bench_function("dop853 rtol=1e-9 atol=1e-12", |b| {
        b.iter(|| simulate(black_box(&Model::new(&p)), &o).expect("runs"))
    });
    group.finish();
}

fn bench_run_up(c: &mut Criterion) {
    let p = params(2);
    let w0 = p.omega0();
    let y0 = paper_initial_state(&Model::new(&p));
    let o = SimOptions::new(1.0);
    let abb = Abb::new(&p);
    // a ramp that is active during the benchmarked steps (ω̇ ≠ 0: the Euler terms are computed)
    let ramp = Spin::ramp(2.5 * w0, 3.0 * w0, 1e6, 0.0).expect("valid");
    let mut g = galpha::Stepper::new(
        Scheduled::for_model(&abb, &ramp).expect("schedule"),
        &y0,
        &o,
    )
    .expect("stepper");
    c.bench_function("generalized-alpha step n=2 h=1e-5 run-up", |b| {
        b.iter(|| g.step(black_box(1e-5)).expect("step"))
    });
    let mut e = dop853::Stepper::new(Scheduled::for_model(&abb, &ramp).expect("schedule"), &y0)
        .expect("stepper");
    c.bench_function("dop853 step n=2 h=1e-4 run-up", |b| {
        b.iter(|| e.step(black_box(1e-4)).expect("step"))
    });
    let mut group = c.benchmark_group("run 2 s: run-up 2.5 -> 3 omega0 vs constant 3 omega0");
    group.sample_size(10);
    let spin = Spin::ramp(2.5 * w0, 3.0 * w0, 2.0, 0.0).expect("valid");
    for m in [Method::Dop853, Method::GeneralizedAlpha] {
        let mut o = SimOptions::new(2.0);
        o.method = m;
        o.t_eval = Some(vec![2.0]);
        group.bench_function(format!("{} run-up", m.name()), |b| {
            b.iter(|| {
                simulate_spin(black_box(&Model::new(&p)), &spin, &o, &mut || false).expect("runs")
            })
        });
        group.bench_function(format!("{} constant", m.name()), |b| {
            b.iter(|| simulate(black_box(&Model::new(&p)), &o).expect("runs"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_steps, bench_runs, bench_run_up);
criterion_main!(benches);

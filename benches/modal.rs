//! Benchmarks of the modal analysis (criterion): the project's eigenvalue-only QR
//! (`stability::eigenvalues_of`, the maps' path) against faer's eigenpairs
//! (`linalg::eigenpairs::eigenpairs_real`) on the same 12 × 12 state matrix of the paper's
//! balancer (n = 2, ω/ω0 = 3); one `modal::modes` call (rotor alone and with the balancer); and
//! a Campbell diagram of the paper's rotor at 100 speeds (ω/ω0 ∈ [0, 3]) with and without the
//! balancer. Run with `cargo bench --bench modal`.
#![allow(missing_docs)]

use std::hint::black_box;

use abbsim::Model;
use abbsim::core::equilibrium::balanced_state;
use abbsim::core::linalg::eigenpairs::eigenpairs_real;
use abbsim::core::linearize::linearize;
use abbsim::core::modal::{campbell, modes};
use abbsim::core::stability::eigenvalues_of;
use abbsim::{Param, Params};
use criterion::{Criterion, criterion_group, criterion_main};

fn eigen(c: &mut Criterion) {
    let p = Params::paper().with(Param::OmegaRatio, 3.0).expect("valid");
    let q = balanced_state(&Model::new(&p)).expect("balanced");
    let a = linearize(&Model::new(&p), &q).expect("linearize").a;
    let mut g = c.benchmark_group("modal_eigen_12x12");
    g.bench_function("own_qr_eigenvalues_only", |b| {
        b.iter(|| eigenvalues_of(black_box(&a)))
    });
    g.bench_function("faer_eigenpairs", |b| {
        b.iter(|| eigenpairs_real(black_box(&a)))
    });
    g.finish();
    let mut g = c.benchmark_group("modal_modes");
    g.bench_function("rotor_alone", |b| {
        b.iter(|| modes(black_box(&Model::new(&p)), p.omega(), false))
    });
    g.bench_function("with_balancer", |b| {
        b.iter(|| modes(black_box(&Model::new(&p)), p.omega(), true))
    });
    g.finish();
}

fn diagram(c: &mut Criterion) {
    let p = Params::paper();
    let w0 = p.omega0();
    let speeds: Vec<f64> = (0..100).map(|i| 3.0 * w0 * i as f64 / 99.0).collect();
    let mut g = c.benchmark_group("campbell_100_speeds");
    g.sample_size(20);
    g.bench_function("rotor_alone", |b| {
        b.iter(|| campbell(black_box(&Model::new(&p)), &speeds, false))
    });
    g.bench_function("with_balancer", |b| {
        b.iter(|| campbell(black_box(&Model::new(&p)), &speeds, true))
    });
    g.finish();
}

criterion_group!(benches, eigen, diagram);
criterion_main!(benches);

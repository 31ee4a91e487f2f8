//! Benchmarks of the stability-map fill (criterion). Run with `cargo bench --bench sweep`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};

fn bench_placeholder(c: &mut Criterion) {
    let p = abbsim::Params::paper();
    c.bench_function("params_with", |b| {
        b.iter(|| p.with(abbsim::Param::OmegaRatio, std::hint::black_box(3.0)))
    });
}

criterion_group!(benches, bench_placeholder);
criterion_main!(benches);

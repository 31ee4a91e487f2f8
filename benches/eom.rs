//! Criterion benches of the equations of motion: one evaluation of M(q), N(q, q̇) and of the
//! tangents, for n = 2, 3 and 5 balls (release build: `cargo bench --bench eom`).

use abbsim::eom::Abb;
use abbsim::{Param, Params};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_eom(c: &mut Criterion) {
    for n in [2usize, 3, 5] {
        let p = Params::paper()
            .with(Param::OmegaRatio, 3.0)
            .and_then(|p| p.with(Param::NBalls, n as f64))
            .expect("valid");
        let abb = Abb::new(&p);
        let d = abb.ndof();
        let q: Vec<f64> = (0..d).map(|i| 1e-4 * (i as f64 + 1.0)).collect();
        let qd: Vec<f64> = (0..d).map(|i| 0.3 * (i as f64 - 2.0)).collect();
        let qdd = qd.clone();
        let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
        let (mut a, mut b) = (vec![0.0; d * d], vec![0.0; d * d]);
        let mut piv = vec![0usize; d];
        c.bench_function(&format!("mass_force n={n}"), |bch| {
            bch.iter(|| abb.mass_force(black_box(&q), black_box(&qd), &mut m, &mut f))
        });
        c.bench_function(&format!("tangents n={n}"), |bch| {
            bch.iter(|| {
                abb.tangents(
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &mut a,
                    &mut b,
                )
            })
        });
        c.bench_function(&format!("accelerations (M, N, LU, solve) n={n}"), |bch| {
            bch.iter(|| abb.accelerations(black_box(&q), black_box(&qd), &mut m, &mut piv, &mut f))
        });
    }
}

criterion_group!(benches, bench_eom);
criterion_main!(benches);

//! Thread scaling of an ensemble of the paper's rotor (issue 25): the same members run on 1 and
//! on 2 threads, alternately, by the ensemble (`run_streamed`: no barrier between chunks) and by
//! the chunked map fill it used before (`run_chunked`, adaptive chunks), side by side in one
//! run, so the ratios do not depend on the load of the machine as single times do.
//!
//! `cargo run --release --example ensemble_threads -- [K] [REPEATS] [T_END]` (default 32
//! members, 5 repeats, 2 s): members at ω/ω0 = 3 from the paper's start with the ball angles
//! turned by 2πi/K (uneven costs, as in a basin), DOP853 rtol 1e-8, atol 1e-10, 1001 samples.
//! Prints the best wall time of each (path, threads) and the speed-up 1 → 2 threads of each.
#![allow(clippy::print_stdout)]

use abbsim::integrate::paper_initial_state;
use abbsim::sweep::ensemble::{self, EnsembleOptions};
use abbsim::sweep::fill::{FillOptions, run_chunked};
use abbsim::{Method, Model, Param, Params, SimOptions, simulate};
use std::time::Instant;

fn main() -> Result<(), abbsim::AbbError> {
    let mut args = std::env::args().skip(1);
    let k: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(32);
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let t_end: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let p = Params::paper().with(Param::OmegaRatio, 3.0)?;
    let model = Model::new(&p);
    let base = paper_initial_state(&model);
    let n = p.ndof();
    let starts: Vec<f64> = (0..k)
        .flat_map(|i| {
            let mut y = base.clone();
            for b in 4..n {
                y[b] += 2.0 * std::f64::consts::PI * i as f64 / k as f64;
            }
            y
        })
        .collect();
    let mut sim = SimOptions::new(t_end);
    sim.method = Method::Dop853;
    sim.rtol = 1e-8;
    sim.atol = 1e-10;
    sim.t_eval = Some((0..1001).map(|j| t_end * j as f64 / 1000.0).collect());
    let mut best = [[f64::INFINITY; 2]; 2]; // [streamed, chunked][threads - 1]
    let mut check = [0.0; 2];
    for _ in 0..repeats {
        for threads in [1, 2] {
            let mut o = EnsembleOptions::new(SimOptions {
                t_eval: None,
                ..sim.clone()
            });
            o.fill = FillOptions::default().threads(Some(threads));
            let t0 = Instant::now();
            let e = ensemble::run_list(&[p], Some(&starts), k, &o, &mut |_, _| false)?;
            best[0][threads - 1] = best[0][threads - 1].min(t0.elapsed().as_secs_f64());
            check[0] = e.final_q.iter().sum();
            // the same members through the chunked fill (a simulation each)
            let fill = FillOptions::default().threads(Some(threads));
            let s = sim.clone();
            let t0 = Instant::now();
            let mut sum = 0.0;
            run_chunked(
                k,
                &fill,
                |_, _| (),
                |_, i| {
                    let mut si = s.clone();
                    si.y0 = Some(starts[i * 2 * n..(i + 1) * 2 * n].to_vec());
                    simulate(&model, &si).map(|sol| sol.q[sol.q.len() - 1].iter().sum::<f64>())
                },
                &mut |_, buf: &mut Vec<abbsim::Result<f64>>| {
                    for r in buf.drain(..) {
                        sum += r.unwrap_or(f64::NAN);
                    }
                },
                &mut |_, _| false,
            )?;
            best[1][threads - 1] = best[1][threads - 1].min(t0.elapsed().as_secs_f64());
            check[1] = sum;
        }
    }
    for (name, b) in ["ensemble (streamed)", "chunked fill"].iter().zip(best) {
        println!(
            "{name}: {k} members, best of {repeats}: 1 thread {:.3} s, 2 threads {:.3} s, speed-up {:.2}x",
            b[0],
            b[1],
            b[0] / b[1]
        );
    }
    println!("checksums {:e} {:e}", check[0], check[1]);
    Ok(())
}

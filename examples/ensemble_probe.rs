//! Where the ensemble's thread scaling goes (issue 25): the members of `ensemble_threads` run by
//! `run_streamed` on 1 and on 2 threads, each member timed on its own thread, so the speed-up
//! splits into what the members cost (the sum of member times: more on 2 threads means the
//! threads slow each other down — caches, memory, allocator) and what the threads wait (the
//! tail: a thread with no member left while the other finishes its last).
//!
//! `cargo run --release --example ensemble_probe -- [K] [REPEATS] [T_END] [SHARED]` (default 32
//! members, 3 repeats, 2 s; SHARED = 1: all members share one model, as `run_model` does; 0:
//! each thread its own copy, as `run`/`run_list` do). Prints per thread count the best wall
//! time, the sum of member times, the busy time of each thread and the tail.
#![allow(clippy::print_stdout)]

use abbsim::integrate::paper_initial_state;
use abbsim::sweep::fill::{FillOptions, run_streamed};
use abbsim::{Method, Model, Param, Params, SimOptions, simulate};
use std::cell::RefCell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

static NEXT_ID: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static OWN: RefCell<Option<Model>> = const { RefCell::new(None) };
    /// 0, 1, ... in the order the threads first run a member
    static ID: usize = NEXT_ID.fetch_add(1, Ordering::Relaxed);
}

fn main() -> Result<(), abbsim::AbbError> {
    let mut args = std::env::args().skip(1);
    let k: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(32);
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let t_end: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let shared: bool = args.next().is_none_or(|s| s != "0");
    let p = Params::paper().with(Param::OmegaRatio, 3.0)?;
    let model = Model::new(&p);
    let base = paper_initial_state(&model);
    let n = p.ndof();
    let mut sim = SimOptions::new(t_end);
    sim.method = Method::Dop853;
    sim.rtol = 1e-8;
    sim.atol = 1e-10;
    for threads in [1usize, 2] {
        let mut best: Option<(f64, Vec<(usize, f64, f64)>)> = None;
        for _ in 0..repeats {
            let t0 = Instant::now();
            let mut spans = vec![(0, 0.0, 0.0); k];
            let eval = |i: usize| {
                let mut si = sim.clone();
                let mut y = base.clone();
                for b in 4..n {
                    y[b] += 2.0 * std::f64::consts::PI * i as f64 / k as f64;
                }
                si.y0 = Some(y);
                let start = t0.elapsed().as_secs_f64();
                let r = if shared {
                    simulate(&model, &si)
                } else {
                    OWN.with(|c| {
                        let mut c = c.borrow_mut();
                        let m = c.get_or_insert_with(|| Model::new(&p));
                        simulate(m, &si)
                    })
                };
                let end = t0.elapsed().as_secs_f64();
                let id = ID.with(|i| *i) % threads;
                (r.map(|s| s.t.len()).unwrap_or(0), id, start, end)
            };
            let fill = FillOptions::default().threads(Some(threads));
            run_streamed(
                k,
                &fill,
                eval,
                &mut |i, (_, id, a, b)| spans[i] = (id, a, b),
                &mut |_, _| false,
            )?;
            let wall = t0.elapsed().as_secs_f64();
            if best.as_ref().is_none_or(|(w, _)| wall < *w) {
                best = Some((wall, spans));
            }
        }
        let Some((wall, spans)) = best else { continue };
        let total: f64 = spans.iter().map(|(_, a, b)| b - a).sum();
        let mut busy = [0.0; 2];
        let mut last = [0.0f64; 2];
        for (id, a, b) in &spans {
            let t = (*id).min(1);
            busy[t] += b - a;
            last[t] = last[t].max(*b);
        }
        println!(
            "{threads} thread(s), {} model: wall {wall:.3} s, sum of member times {total:.3} s, \
             busy {:.3} / {:.3} s, last member ends {:.3} / {:.3} s",
            if shared { "shared" } else { "per-thread" },
            busy[0],
            busy[1],
            last[0],
            last[1]
        );
    }
    Ok(())
}

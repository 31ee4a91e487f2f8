//! One simulation of the paper's rotor, for profilers and for before/after instruction counts
//! (callgrind counts do not depend on the load of the machine).
//!
//! `cargo build --release --example sim_profile`, then e.g.
//! `valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/sim_profile dop853 2`.
//! Arguments: METHOD (`dop853` or `generalized-alpha`, default `dop853`), T_END in s (default
//! 2), OMEGA_RATIO (default 3). The paper's initial state, rtol 1e-9, atol 1e-12 (DOP853) or the
//! defaults (generalized-α). Prints nfev, the number of steps and the end state's r/R.
#![allow(clippy::print_stdout)]

use abbsim::{Method, Model, Param, Params, SimOptions, simulate};

fn main() -> Result<(), abbsim::AbbError> {
    let mut args = std::env::args().skip(1);
    let method: Method = args.next().unwrap_or_else(|| "dop853".into()).parse()?;
    let t_end: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let w: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let p = Params::paper().with(Param::OmegaRatio, w)?;
    let mut o = SimOptions::new(t_end);
    o.method = method;
    if method == Method::Dop853 {
        o.rtol = 1e-9;
        o.atol = 1e-12;
    }
    let sol = simulate(&Model::new(&p), &o)?;
    let last = &sol.q[sol.q.len() - 1];
    println!(
        "{} t_end={t_end} omega_ratio={w}: nfev={} steps={} r/R={:e}",
        method.name(),
        sol.stats.nfev,
        sol.stats.steps,
        last[0].hypot(last[1]) / p.radius()
    );
    Ok(())
}

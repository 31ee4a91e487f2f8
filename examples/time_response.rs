//! Time response at omega/omega0 = 3 from the paper's initial state (figure 7), with DOP853.
//!
//! `cargo run --release --example time_response`
#![allow(clippy::print_stdout)]

use abbsim::Model;
use abbsim::{Method, Param, Params, SimOptions, simulate};

fn main() -> Result<(), abbsim::AbbError> {
    let p = Params::paper().with(Param::OmegaRatio, 3.0)?;
    let mut o = SimOptions::new(10.0); // 10 s; default y0 is the paper's initial state
    o.method = Method::Dop853;
    o.rtol = 1e-9;
    o.t_eval = Some((0..=100).map(|k| 0.1 * k as f64).collect());
    let sol = simulate(&Model::new(&p), &o)?;
    let q = &sol.q[sol.q.len() - 1];
    let r = q[0].hypot(q[1]);
    println!(
        "success: {} ({}), {} steps",
        sol.success, sol.message, sol.stats.steps
    );
    println!(
        "end: r/R = {:.3e}, alpha = {:.3e} rad, beta = {:.3e} rad",
        r / p.radius(),
        q[2],
        q[3]
    );
    for (i, phi) in q[4..].iter().enumerate() {
        let deg = (phi.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        println!("ball {}: {deg:.4} deg", i + 1);
    }
    Ok(())
}

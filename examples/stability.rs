//! Stability of the balanced state at a few speeds, and the onset speed.
//!
//! `cargo run --release --example stability`
#![allow(clippy::print_stdout)]

use abbsim::stability::{analyze, onset_speeds};
use abbsim::{Model, Param, Params};

fn main() -> Result<(), abbsim::AbbError> {
    let base = Params::paper();
    // the undamped natural frequencies of the rotor without balls, one per whirl pair
    let w = Model::new(&base).natural_frequencies_per_pair()?;
    let (w1, w2) = (w[0], w[1]);
    println!(
        "omega1/omega0 = {:.5}, omega2/omega0 = {:.5}",
        w1 / base.omega0(),
        w2 / base.omega0()
    );
    for w in [0.5, 1.0, 3.0] {
        let r = analyze(&Model::new(&base.with(Param::OmegaRatio, w)?))?;
        println!(
            "omega/omega0 = {w:3.1}: {:<9} abscissa {:+.4e} rad/s",
            r.verdict.name(),
            r.abscissa
        );
    }
    for o in onset_speeds(&Model::new(&base), 0.0, 5.0)? {
        println!(
            "onset at omega/omega0 = {:.9} ({} -> {})",
            o.omega_ratio,
            o.from.name(),
            o.to.name()
        );
    }
    Ok(())
}

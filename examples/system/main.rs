//! Writes `examples/system/paper.toml` and `paper.npz`: the paper's rotor (Stodola–Green, one
//! balancer of two balls on the disk, the imbalance there) as a system file of its own —
//! stationary-frame matrices in the `.npz`, the layout, balancer and imbalance in the TOML
//! (format `abbsim-system/1`, see `abbsim_core::system::io`).
//!
//! ```text
//! cargo run --example system            # writes the two files next to this script
//! abbsim stability --system examples/system/paper.toml --omega-ratio 3
//! abbsim map --system examples/system/paper.toml --x omega=50:2000:100 \
//!            --y balancers[0].ball_mass=0.002:0.04:40 --out map-paper
//! ```

use std::path::Path;

use abbsim::Params;
use abbsim::system::System;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = System::from_params(&Params::paper())?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/system");
    let toml = dir.join("paper.toml");
    abbsim_core::system::io::save(&sys, &toml, "paper.npz")?;
    let back = abbsim_core::system::io::load(&toml)?;
    if back != sys {
        return Err("the file read back is not the system written".into());
    }
    let _ = std::io::Write::write_all(
        &mut std::io::stdout(),
        format!("wrote {} and paper.npz\n", toml.display()).as_bytes(),
    );
    Ok(())
}

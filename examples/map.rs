//! A stability map over omega/omega0 and m/M (figure 3a), written as CSV, NPY, JSON and PNG.
//!
//! `cargo run --release --example map -- [OUT_DIR]`
#![allow(clippy::print_stdout)]

use abbsim::sweep::boundary::Direction;
use abbsim::sweep::fill::FillOptions;
use abbsim::sweep::grid::{Axis, Grid};
use abbsim::sweep::method::{self, Method};
use abbsim::{Param, Params};

fn main() -> Result<(), abbsim::AbbError> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "map-example".to_string());
    let x = Axis::linear(Param::OmegaRatio, 0.0, 5.0, 201)?;
    let y = Axis::linear(Param::MassRatio, 0.001, 0.05, 101)?;
    let grid = Grid::new(Params::paper(), x, y)?;
    let opts = FillOptions::default();
    let map = method::fill(&grid, Method::Fast, &opts, &mut |_done, _total| false)?;
    let counts = map.counts();
    println!(
        "cells: {} (unstable, stable, marginal, no equilibrium, failed) = {counts:?}",
        grid.cells()
    );
    let boundary = method::trace(&map, Method::Fast, &[Direction::AlongX], 1e-6, &opts)?;
    let dir = std::path::Path::new(&out);
    let written =
        abbsim::sweep::write::write_map(&map, Some(&boundary), dir, "fig3a").and_then(|_| {
            let title = "Figure 3a: stability of the balanced state";
            abbsim::sweep::plot::map_png(
                &map,
                Some(&boundary),
                title,
                &dir.join("fig3a.png"),
                (800, 600),
            )
        });
    match written {
        Ok(()) => println!("wrote {out}/fig3a.{{csv,json,npy,png}}"),
        Err(e) => println!("could not write the map: {e}"),
    }
    Ok(())
}

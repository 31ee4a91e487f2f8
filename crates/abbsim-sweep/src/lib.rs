//! # abbsim-sweep
//!
//! Stability maps over any two parameters, filled in parallel with rayon, their output writers,
//! and the `abbsim` command-line tool.
//!
//! * [`grid`]: axes over any named [`abbsim_core::Param`] (linear, log, explicit) and the grid
//!   around a base parameter set — or over any two named quantities of a machine of one's own,
//!   [`abbsim_core::system::System`] (`omega`, `balancers[0].ball_mass`, `rotor.K`, …; its
//!   axes by [`grid::Axis::parse_for`]); row-major layout of shape `(len(y), len(x))`.
//! * [`base`]: what a map is drawn around ([`MapBase`]: parameters or a system).
//! * [`fill`]: the parallel fill over a per-cell function, bit-identical for any thread count,
//!   cancellable between chunks; failed cells are data.
//! * [`method`]: the two per-cell methods (`fast`: Routh–Hurwitz with eigenvalue fallback;
//!   `full`: eigenvalues and abscissa) and their fill and trace.
//! * [`boundary`]: verdict changes located by bracketing and bisection, linked into curves.
//! * [`write`]: CSV, NPY and JSON metadata; [`plot`]: PNG maps and line plots.
//! * [`ensemble`]: ensembles and basins of attraction of parameter sets, or of one model from
//!   given starts ([`ensemble::run_model`], e.g. a system's).
//!
//! ```
//! use abbsim_core::{Param, Params};
//! use abbsim_sweep::{Axis, CellVerdict, Direction, FillOptions, Grid, Method, method};
//! // ω/ω0 on x, m/M on y, around the paper's baseline (figure 3a, coarse)
//! let x = Axis::parse("omega_ratio=0.5:4:8").unwrap();
//! let y = Axis::linear(Param::MassRatio, 0.004, 0.04, 4).unwrap();
//! let grid = Grid::new(Params::paper(), x, y).unwrap();
//! let opts = FillOptions::default().threads(Some(2));      // the map does not depend on it
//! let map = method::fill(&grid, Method::Fast, &opts, &mut |_done, _total| false).unwrap();
//! assert_eq!(map.shape(), (4, 8));                         // (len(y), len(x)), row-major
//! assert_eq!(map.verdict_at(0, 7), CellVerdict::NoEquilibrium); // 2 m/M < ε/R
//! assert_eq!(map.verdict_at(1, 7), CellVerdict::Stable);   // ω/ω0 = 4, m/M = 0.016
//! let b = method::trace(&map, Method::Fast, &[Direction::AlongX], 1e-6, &opts).unwrap();
//! assert!(b.crossings.iter().any(|c| c.to == CellVerdict::Stable));
//! let dir = std::env::temp_dir().join("abbsim-sweep-doc");
//! abbsim_sweep::write::write_map(&map, Some(&b), &dir, "fig3a").unwrap();
//! # std::fs::remove_dir_all(&dir).ok();
//! ```

pub mod base;
pub mod boundary;
pub mod ensemble;
pub mod fill;
pub mod grid;
pub mod method;
pub mod plot;
pub mod write;

pub use base::{AxisKey, MapBase};
pub use boundary::{Boundary, Crossing, Curve, Direction};
pub use fill::{CellResult, CellVerdict, FillOptions, StabilityMap, fill_with};
pub use grid::{Axis, Grid, Scale};
pub use method::Method;

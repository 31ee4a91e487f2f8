//! # abbsim-sweep
//!
//! Stability maps over any two parameters, filled in parallel with rayon, their output writers,
//! and the `abbsim` command-line tool.
//!
//! * [`grid`]: axes over any named [`abbsim_core::Param`] (linear, log, explicit) and the grid
//!   around a base parameter set; row-major layout of shape `(len(y), len(x))`.
//! * [`fill`]: the parallel fill over a per-cell function, bit-identical for any thread count,
//!   cancellable between chunks; failed cells are data.
//! * [`method`]: the two per-cell methods (`fast`: Routh–Hurwitz with eigenvalue fallback;
//!   `full`: eigenvalues and abscissa) and their fill and trace.
//! * [`boundary`]: verdict changes located by bracketing and bisection, linked into curves.
//! * [`write`]: CSV, NPY and JSON metadata; [`plot`]: PNG maps and line plots.

pub mod boundary;
pub mod fill;
pub mod grid;
pub mod method;
pub mod plot;
pub mod write;

pub use boundary::{Boundary, Crossing, Curve, Direction};
pub use fill::{CellResult, CellVerdict, FillOptions, StabilityMap, fill_with};
pub use grid::{Axis, Grid, Scale};
pub use method::Method;

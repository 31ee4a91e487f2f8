//! # abbsim-sweep
//!
//! Stability maps over any two parameters, filled in parallel with rayon, their output writers,
//! and the `abbsim` command-line tool.

//! # abbsim
//!
//! Dynamics and stability of an automatic ball balancer (ABB) on a flexible Stodola–Green rotor,
//! after Chung & Jang with the project's errata. This facade re-exports the physics core
//! ([`core`], also available flat at the crate root) and the parallel sweep ([`sweep`]).
//!
//! ```
//! use abbsim::Params;
//! let p = Params::paper();
//! assert!((p.omega0() - 346.410_161_513_775_4).abs() < 1e-9);
//! ```

pub use abbsim_core as core;
pub use abbsim_core::*;
pub use abbsim_sweep as sweep;

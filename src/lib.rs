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
//!
//! The README's Rust quickstart, compiled and run here so that it stays true:
//!
//! ```rust
//! use abbsim::model::Node;
//! use abbsim::model::rotors::stationary::StationaryRotor;
//! use abbsim::system::{Balancer, Imbalance, System};
//! use abbsim::{Model, Param, Params, SimOptions, simulate, stability};
//!
//! // the paper's rotor: Params is one way to build a Model, the input of every analysis
//! let p = Params::paper().with(Param::OmegaRatio, 3.0)?;
//! let model = Model::new(&p);
//! let report = stability::analyze(&model)?;      // verdict, abscissa (rad/s), eigenvalues
//! assert_eq!(report.verdict, stability::Verdict::Stable);
//! let sol = simulate(&model, &SimOptions::new(0.05))?;
//!
//! // your own rotor: stationary-frame matrices (SI, row-major), a balancer on node 0
//! let (m, k) = (1.0, 1.2e5);                     // kg, N/m: a Jeffcott disk on its shaft
//! let rotor = StationaryRotor::new(
//!     vec!["x".into(), "y".into()],
//!     vec![m, 0.0, 0.0, m],                      // M
//!     vec![k, 0.0, 0.0, k],                      // K
//!     vec![10.0, 0.0, 0.0, 10.0],                // C (absolute velocities), N s/m
//!     vec![],                                    // C_rot: none
//!     vec![],                                    // G: none
//!     vec![Node { name: "disk".into(), translation: [0, 1], tilt: None }],
//!     None,                                      // polar inertia: not needed at constant spin
//! )?;
//! let balancer = Balancer { node: 0, n_balls: 2, ball_mass: 0.01, radius: 0.1, drag: 3.5e-4,
//!                           offset: 0.0, tilt_terms: None, mu_static: 0.0, mu_kinetic: 0.0 };
//! let imbalance = Imbalance { node: 0, me: 1e-3, phase: 0.0, couple: 0.0, couple_phase: 0.0,
//!                             polar_inertia: 0.0 };
//! let system = System::new(rotor, vec![balancer], vec![imbalance], 1000.0)?;   // ω in rad/s
//! let own = stability::analyze(&system.model()?)?;
//! # let _ = (sol, own);
//! # Ok::<(), abbsim::AbbError>(())
//! ```

pub use abbsim_core as core;
pub use abbsim_core::*;
pub use abbsim_sweep as sweep;

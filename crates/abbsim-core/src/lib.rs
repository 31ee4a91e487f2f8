//! # abbsim-core
//!
//! Physics and numerics of an automatic ball balancer (ABB) with `n` balls on a flexible
//! Stodola–Green rotor (Chung & Jang; corrected by the project's ERRATA).
//!
//! The layers, bottom up (each uses only the ones above it in this list; checked by
//! `scripts/check_structure.py`):
//!
//! * [`error`]: the one error type. [`linalg`]: dense linear algebra (LU, the small QR
//!   eigen-solver, characteristic polynomials with error bounds, faer eigenpairs).
//! * [`params`]: validated SI parameters and the paper's ratios, one parameter table
//!   ([`params::TABLE`]), and the built-in rotor a parameter set names ([`RotorKind`]). Data only:
//!   it knows nothing of the model.
//! * [`model`]: one model description for every analysis — a rotor given by its spinning-frame
//!   matrices with the ω-dependence explicit ([`model::LinearRotor`]), ball races on its nodes,
//!   imbalance and the spin state (ω, ω̇) — and its equations M(q) q̈ + N(q, q̇; ω, ω̇) = 0 with
//!   analytic tangents, written once for any rotor, races and balls; and what analyses ask of a
//!   rotor, as its capabilities: the balanced state from the races' resultants
//!   ([`Model::balance`]), natural frequencies from its matrices, the structure a fast path can
//!   exploit ([`model::DiskOnShaft`]), its scaled form. [`Model::new`] is the door from a
//!   parameter set; the built-in rotors (`stodola-green`, `jeffcott`, `rigid-two-plane`) are
//!   constructors of that description, any other rotor is its matrices.
//! * The analyses, each taking a [`Model`] and never asking which rotor it is: [`equilibrium`]
//!   (balanced and unbalanced equilibria), [`linearize`], [`stability`] (one engine,
//!   [`stability::Problem`]: eigenvalues, Routh–Hurwitz, verdicts, onset speeds), [`modal`]
//!   (Campbell diagrams, critical speeds), [`spin`] and [`integrate`] (spin schedules, the motor,
//!   generalized-α and DOP853), [`continuation`] and [`bifurcation`] (pseudo-arclength
//!   continuation, special points, cycles, two-parameter curves). [`eom`] keeps the paper's
//!   regular coordinates and their polar form (output conversion).
//!
//! Units are SI everywhere (kg, m, s, rad, N·m²). The generalized coordinates of the paper's
//! rotor are `q = (x, y, α, β, φ_1 … φ_n)`, where `x = r cos ψ`, `y = −r sin ψ` locate the shaft
//! centroid in the frame spinning with the rotor (ERRATA 6); the Jeffcott rotor has
//! `q = (x, y, φ_1 … φ_n)`.

pub mod bifurcation;
pub mod continuation;
pub mod eom;
pub mod equilibrium;
pub mod error;
pub mod friction;
pub mod integrate;
pub mod linalg;
pub mod linearize;
pub mod modal;
pub mod model;
pub mod params;
pub mod spin;
pub mod stability;
pub mod system;

pub use error::{AbbError, Result};
pub use integrate::{Method, SimOptions, Solution, Stats, paper_initial_state, simulate};
pub use model::{Model, SpinState};
pub use params::{Dimensional, MAX_BALLS, Param, ParamSweep, Params, Ratios, RotorKind};
pub use spin::{Motor, Spin};
pub use stability::{FastVerdict, Onset, StabilityReport, Verdict};
pub use system::System;

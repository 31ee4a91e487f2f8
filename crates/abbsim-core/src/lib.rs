//! # abbsim-core
//!
//! Physics and numerics of an automatic ball balancer (ABB) with `n` balls on a flexible
//! Stodola–Green rotor (Chung & Jang; corrected by the project's ERRATA).
//!
//! * [`params`]: validated SI parameters and the paper's ratios, one parameter table
//!   ([`params::TABLE`]), and the built-in rotor a parameter set describes ([`RotorKind`]).
//! * [`model`]: one model description for every analysis — a rotor given by its spinning-frame
//!   matrices with the ω-dependence explicit ([`model::LinearRotor`]), ball races on its nodes,
//!   imbalance and the spin state (ω, ω̇) — and its equations M(q) q̈ + N(q, q̇; ω, ω̇) = 0 with
//!   analytic tangents, written once for any rotor, races and balls. Built in: `stodola-green`
//!   (the paper's, default) and `jeffcott`; any other rotor by its matrices.
//! * [`eom`]: the paper's regular coordinates, the polar form and the compatibility name
//!   `eom::Abb` (= [`Model`]).
//! * [`equilibrium`], [`linearize`], [`stability`]: balanced and unbalanced equilibria, the
//!   linearized equations and the stability verdict (eigenvalues and Routh–Hurwitz).
//! * [`continuation`], [`bifurcation`]: a generic pseudo-arclength continuation engine (folds,
//!   Hopf points with ℓ1, branch points) and the balancer's equilibrium branches in any table
//!   parameter, with stability from the full first-order state matrix.
//! * [`spin`]: spin schedules (constant, ramp, table) and the motor-driven spin, with the Euler
//!   terms and the drive torque.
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
pub mod integrate;
pub mod linalg;
pub mod linearize;
pub mod modal;
pub mod model;
pub mod params;
pub mod spin;
pub mod stability;

pub use error::{AbbError, Result};
pub use integrate::{Method, SimOptions, Solution, Stats, paper_initial_state, simulate};
pub use model::{Model, SpinState};
pub use params::{Dimensional, MAX_BALLS, Param, ParamSweep, Params, Ratios, RotorKind};
pub use spin::{Motor, Spin};
pub use stability::{FastVerdict, Onset, StabilityReport, Verdict};

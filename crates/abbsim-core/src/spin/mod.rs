//! Spin schedules: a prescribed spin speed ω(t) with its acceleration ω̇(t), or a spin driven by a
//! motor torque curve (the spin a degree of freedom, the non-ideal Sommerfeld drive).
//!
//! # The equations with a time-varying spin
//! With the rotor angle θ(t) in place of ωt in the Lagrangian (θ' = ω, θ'' = ω̇), each equation of
//! motion gains an Euler term `ω̇ g(q)`, linear in ω̇, and the angle θ has an equation of its own
//! whose left side is the drive torque τ needed to impose θ(t):
//!
//! ```text
//! M(q) q̈ + N(q, q̇; ω) + ω̇ g(q) = 0
//! τ = d/dt p_θ(q, q̇, ω) + c_t [x (ẏ + ωx) − y (ẋ − ωy)]          (N·m)
//! ```
//!
//! derived with sympy and checked to reduce symbolically to the constant-spin equations at ω̇ = 0
//! (`tests/python/test_sympy_spin.py`, written out in `docs/spin-euler-terms.md`). For the
//! Stodola–Green rotor, with s_i = sin φ_i, c_i = cos φ_i, M_t = M + n m:
//!
//! ```text
//! g_x = −(M_t y + mR Σ s_i)          g_y = M_t x + Mε + mR Σ c_i
//! g_α = (J_z/2 − J) β + mR² Σ [c_i (β c_i − α s_i) − β/2]
//! g_β = (J − J_z/2) α + mR² Σ [c_i (α c_i + β s_i) − α/2]
//! g_φi = mR² + mR (x c_i + y s_i)
//! ```
//!
//! and p_θ = ∂T/∂ω is the angular momentum about the spin axis of the kinetic energy truncated
//! after second order (the order of the vibration energy), see [`SpinTerms::drive_torque`]. A
//! motor-driven spin adds θ as a coordinate whose equation is `τ = τ_motor(ω)`; its mass-matrix
//! row holds ∂p_θ/∂q̇ and the polar inertia `I_θ(q) = ∂p_θ/∂ω` (disk, imbalance and balls).
//!
//! # Schedules
//! [`Spin::Constant`], [`Spin::Ramp`] and [`Spin::Table`] are piecewise linear in t (constant
//! before the first and after the last knot), so ω̇ is piecewise constant: the slope of the piece.
//! The knots where the slope changes are the schedule's kinks ([`Spin::kinks`]); the integrators
//! end a step exactly on each kink and restart there, so no step straddles a jump of ω̇. At a
//! kink time the reported ω̇ (and torque) is the left limit, except at t = 0 (the right limit).
//! [`Spin::Motor`] drives the spin by the torque curve τ(ω) = τ0 (1 − ω/ω_nl).

mod schedule;
mod systems;
mod terms;

pub use schedule::{Motor, Spin};

pub use systems::{Driven, Scheduled};
pub use terms::{SpinTerms, omega_dot_coefficient};

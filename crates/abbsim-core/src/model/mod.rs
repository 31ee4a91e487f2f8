//! One model description for every analysis: a rotor (its linear part in the spinning frame,
//! [`LinearRotor`]), ball races on its nodes ([`Race`]), an imbalance ([`Imbalance`]) and the
//! spin state ([`SpinState`]: ω and ω̇). [`Model`] evaluates the equations
//! `M(q) q̈ + N(q, q̇; ω, ω̇) = 0` and their analytic tangents for any rotor and any number of
//! races and balls; it is the [`MechanicalSystem`] the integrators, the linearization, the
//! equilibria and the stability analyses use.
//!
//! # Coordinates
//!
//! `q = (q_r, φ_1 … φ_n)`: the rotor coordinates (for `"stodola-green"` (x, y, α, β), for
//! `"jeffcott"` (x, y)) followed by the ball angles of race 0, then race 1, …
//!
//! # The equations, written once
//!
//! Rotor rows: `M (q̈ + a0) + C_s v + (C0 + ωC1) q̇ + (K0 + ωK1 + ω²K2 + ω̇E) q` (see
//! [`rotor`]) plus, per race on node (u, v[, a, b]) with race centre `X = u + z b`, `Y = v − z a`
//! and its acceleration without second derivatives `a0X = −2ωẎ − ω²X − ω̇Y`,
//! `a0Y = 2ωẊ − ω²Y + ω̇X`:
//!
//! ```text
//! X, Y rows:  n m (Ẍ + a0X, Ÿ + a0Y) + m R Σ[ −(φ̈_i+ω̇) s_i − (ω+φ̇_i)² c_i ,  (φ̈_i+ω̇) c_i − (ω+φ̇_i)² s_i ]
//! φ_i row:    m R² (φ̈_i + ω̇) + D φ̇_i + m R [ −s_i (Ẍ + a0X) + c_i (Ÿ + a0Y) ]
//! a, b rows (tilt_terms): the m R² terms of eqs. (20)–(21) and their ω̇ terms (docs/spin-euler-terms.md
//!             of the spin derivation): mass mR²[[Σs², −Σcs], [−Σcs, Σc²]] and mR² b under each φ̈_i
//!             in row a; rates 2mR²[Σφ̇cs, Σφ̇s²; −Σφ̇c², −Σφ̇cs]; displacements
//!             mR²[Σus², −Σucs; −Σucs, Σuc²] with u = 2ωφ̇ + ω²; ω̇ mR²(b Σ(c² − ½) − a Σcs,
//!             a Σ(c² − ½) + b Σcs) (the balls' spin term in the rotation-invariant form (B))
//! ```
//!
//! where the X, Y forces reach the rows through `(u, v, b, a) ← (X, Y, zX, −zY)`, and the imbalance
//! adds `−(ω² f2 + ω̇ f1)`. The balls' translational mass `n m` is added to the rotor's mass
//! matrix; when the node's translation is a frame pair it also rides on the frame kinematics
//! (for z = 0 this *is* the paper's `M_t = M + n m`), otherwise the race adds its kinematic terms.
//!
//! # Floating point
//!
//! The assembly sums, per row, the non-zero terms in a fixed order (frame kinematics, `C_s`,
//! rate coefficients with the race contributions merged into them, displacement coefficients
//! likewise, Euler terms, race forces, imbalance). For the paper's rotor this performs exactly
//! the floating-point operations of the hand-written equations of the previous `eom::Abb`, so
//! every number (including the never-settling ω = ω0 response, which amplifies one ulp to O(1)
//! in 20 s) is bit-identical; `tests/python/test_golden_paper.py` guards it.

mod assemble;
pub mod balance;
mod core;
mod family;
mod frequencies;
pub mod friction;
mod fused;
pub mod races;
pub mod rotor;
pub mod rotors;
pub mod scale;
pub mod structure;
mod system;
mod tape;

pub use self::core::aniso::{ANISOTROPIC_AUTONOMOUS, harmonics_of_samples};
pub use self::core::{MAX_RACES, Model};
pub use crate::params::RotorKind;
pub use balance::{Balance, EDGE_ULPS, RaceBalance, fan_angle};
pub use family::{
    DEGENERATE_DRAG, DEGENERATE_IMBALANCE, DEGENERATE_OMEGA, ModelFamily,
    residual_omega_derivative, residual_param_derivative,
};
pub use friction::{BallMode, FrictionBall, FrictionLaw};
pub use races::{Imbalance, MU_MAX, Race};
pub use rotor::{LinearRotor, Node};
pub use rotors::{jeffcott, matrices, rigid_two_plane, stodola_green};
pub use scale::{Scaled, Scales};
pub use structure::DiskOnShaft;
pub use system::{MechanicalSystem, SpinState};

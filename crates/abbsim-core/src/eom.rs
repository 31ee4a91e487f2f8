//! Equations of motion of the ABB in regular rotor-fixed coordinates.
//!
//! # Coordinates
//!
//! `q = (x, y, α, β, φ_1 … φ_n)` with `x = r cos ψ`, `y = −r sin ψ`: the shaft centroid C in
//! the frame `x y` that spins with the rotor at ω (ERRATA 6). α, β are the Euler angles of the
//! disk (eq. 1), φ_i the ball angles measured in the spinning frame from the direction of the
//! mass centre G. The paper's polar pair (r, ψ) is a derived output ([`PolarState`]).
//!
//! # Derivation of the regular form from eqs. (18)–(22)
//!
//! In the spinning frame the unit vectors along and across OC are
//! `e_r = (cos ψ, −sin ψ)` and `e_θ = (sin ψ, cos ψ)` (θ = ωt − ψ increases as ψ decreases).
//! Eq. (18) is the balance of forces along `e_r`, and eq. (19) is minus the balance along `e_θ`
//! (the ψ equation divided by r, ERRATA 5): its inertia term `r ψ̈ − 2 ṙ (ω − ψ̇)` is minus the
//! transverse acceleration `r θ̈ + 2 ṙ θ̇`. Writing `E18`, `E19` for the left-minus-right sides,
//! the x and y equations are the Cartesian components of the same force balance:
//!
//! ```text
//! E_x = E18 cos ψ − E19 sin ψ,        E_y = −E18 sin ψ − E19 cos ψ.
//! ```
//!
//! Every term then becomes polynomial in (x, y): the centroid's absolute acceleration expressed
//! in the spinning frame is `a = (ẍ − 2ωẏ − ω²x, ÿ + 2ωẋ − ω²y)`, its absolute velocity
//! `(ẋ − ωy, ẏ + ωx)`, the shaft coupling terms `−(6EI/L²)(α sin ψ + β cos ψ) e_r +
//! (6EI/L²)(α cos ψ − β sin ψ) e_θ` collapse to `(−(6EI/L²) β, (6EI/L²) α)`, the ball sums
//! `−mR Σ[φ̈_i sin(φ_i + ψ) + (φ̇_i + ω)² cos(φ_i + ψ)] e_r + …` to
//! `mR Σ[φ̈_i (−sin φ_i, cos φ_i) − (ω + φ̇_i)² (cos φ_i, sin φ_i)]`, and the imbalance
//! `Mεω²(cos ψ e_r + sin ψ e_θ)` to `(Mεω², 0)`. In eqs. (20)–(21), `−(6EI/L²) r sin ψ` is
//! `(6EI/L²) y` and `−(6EI/L²) r cos ψ` is `−(6EI/L²) x`. In eq. (22) the bracket
//! `−[r̈ − r(ω−ψ̇)²] sin(φ_i+ψ) + [−rψ̈ + 2ṙ(ω−ψ̇)] cos(φ_i+ψ)` is `a · (−sin φ_i, cos φ_i)`.
//! With `M_t = M + n m`, `k = 12EI/L³`, `k_c = 6EI/L²`, `k_r = 4EI/L`, `s_i = sin φ_i`,
//! `c_i = cos φ_i`:
//!
//! ```text
//! x:  M_t(ẍ − 2ωẏ − ω²x) + c_t(ẋ − ωy) + kx − k_c β − mR Σ[φ̈_i s_i + (ω+φ̇_i)² c_i] = Mεω²
//! y:  M_t(ÿ + 2ωẋ − ω²y) + c_t(ẏ + ωx) + ky + k_c α + mR Σ[φ̈_i c_i − (ω+φ̇_i)² s_i] = 0
//! α:  eq. (20) with −(6EI/L²) r sin ψ → k_c y
//! β:  eq. (21) with −(6EI/L²) r cos ψ → −k_c x
//! φ_i: mR² φ̈_i + D φ̇_i + mR[−s_i(ẍ − 2ωẏ − ω²x) + c_i(ÿ + 2ωẋ − ω²y)] = 0
//! ```
//!
//! The mass matrix is constant in (x, y) and well conditioned at r = 0, where the polar form is
//! singular. As the errata note, it is not symmetric (row α carries `mR² β` under every φ̈_i);
//! that is what the first-order truncation gives, and it is kept.
//!
//! The printed polar equations themselves are kept only as a test oracle
//! (`tests/common/paper_polar.rs`), never used to integrate.
//!
//! ```
//! use abbsim_core::{Model, Params};
//! let p = Params::paper();
//! let abb = Model::new(&p);
//! let n = abb.ndof();
//! let a = 2.0 * std::f64::consts::PI / 3.0; // the balanced ball angles ±120° (ERRATA 2)
//! let q = vec![0.0, 0.0, 0.0, 0.0, a, -a];
//! let (mut m, mut f) = (vec![0.0; n * n], vec![0.0; n]);
//! abb.mass_force(&q, &vec![0.0; n], &mut m, &mut f);
//! assert!(f.iter().all(|v| v.abs() < 1e-12)); // the balanced state is an equilibrium
//! ```

use nalgebra::{DMatrix, DVector};

use crate::error::{AbbError, Result};

/// The equations of a model: since issue 12 one generic assembly for every rotor and race
/// ([`crate::model::Model`]); `Abb` is its previous name, kept for compatibility.
pub use crate::model::Model as Abb;
use crate::model::Model;
pub use crate::model::{MechanicalSystem, SpinState};

fn check_state(model: &Model, name: &str, v: &[f64]) -> Result<()> {
    if v.len() != model.ndof() {
        return Err(AbbError::option(
            name,
            format!("length {}", v.len()),
            format!(
                "must have {} entries (the {} rotor coordinates, then phi_1..phi_n)",
                model.ndof(),
                model.rotor_ndof()
            ),
        ));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(AbbError::option(
            format!("{name}[{i}]"),
            x,
            "must be finite",
        ));
    }
    Ok(())
}

/// Mass matrix M(q) and force vector N(q, q̇) as nalgebra values, with the inputs checked.
///
/// # Errors
/// [`AbbError::InvalidOption`] if `q` or `qd` has the wrong length or a non-finite entry.
pub fn mass_and_force(
    model: &Model,
    q: &[f64],
    qd: &[f64],
) -> Result<(DMatrix<f64>, DVector<f64>)> {
    mass_and_force_at(model, q, qd, 0.0)
}

/// [`mass_and_force`] at the spin angle `theta` (rad): anisotropic supports' spinning-frame
/// terms turn with 2θ ([`crate::model::SpinState::theta`]); isotropic ones do not read it, and
/// θ = 0 is [`mass_and_force`] bit for bit.
///
/// # Errors
/// [`AbbError::InvalidOption`] if `q` or `qd` has the wrong length or a non-finite entry, or
/// `theta` is not finite.
pub fn mass_and_force_at(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    theta: f64,
) -> Result<(DMatrix<f64>, DVector<f64>)> {
    check_state(model, "q", q)?;
    check_state(model, "qdot", qd)?;
    if !theta.is_finite() {
        return Err(AbbError::option("theta", theta, "must be finite"));
    }
    let d = model.ndof();
    let mut m = vec![0.0; d * d];
    let mut f = vec![0.0; d];
    let spin = crate::model::SpinState::new(model.omega(), 0.0, theta);
    model.mass_force_spin(spin, q, qd, &mut m, &mut f);
    Ok((DMatrix::from_row_slice(d, d, &m), DVector::from_vec(f)))
}

/// Tangents ∂R/∂q and ∂R/∂q̇ of the residual R = M(q) q̈ + N(q, q̇), as nalgebra matrices.
///
/// # Errors
/// [`AbbError::InvalidOption`] if a vector has the wrong length or a non-finite entry.
pub fn residual_tangents(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_state(model, "q", q)?;
    check_state(model, "qdot", qd)?;
    check_state(model, "qddot", qdd)?;
    let d = model.ndof();
    let abb = model;
    let mut a = vec![0.0; d * d];
    let mut b = vec![0.0; d * d];
    abb.tangents(q, qd, qdd, &mut a, &mut b);
    Ok((
        DMatrix::from_row_slice(d, d, &a),
        DMatrix::from_row_slice(d, d, &b),
    ))
}

/// The state in the paper's coordinates (r, ψ, α, β, φ_i) with their rates (SI, radians).
#[derive(Debug, Clone, PartialEq)]
pub struct PolarState {
    /// Radial displacement of the centroid r, m.
    pub r: f64,
    /// ψ = ωt − θ, rad.
    pub psi: f64,
    /// Rotation α, rad.
    pub alpha: f64,
    /// Rotation β, rad.
    pub beta: f64,
    /// Ball angles φ_i, rad.
    pub phi: Vec<f64>,
    /// ṙ, m/s.
    pub r_dot: f64,
    /// ψ̇, rad/s.
    pub psi_dot: f64,
    /// α̇, rad/s.
    pub alpha_dot: f64,
    /// β̇, rad/s.
    pub beta_dot: f64,
    /// φ̇_i, rad/s.
    pub phi_dot: Vec<f64>,
}

impl PolarState {
    /// The regular state (q, q̇): x = r cos ψ, y = −r sin ψ,
    /// ẋ = ṙ cos ψ − r ψ̇ sin ψ, ẏ = −ṙ sin ψ − r ψ̇ cos ψ.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `phi` and `phi_dot` differ in length or a value is not finite.
    pub fn to_regular(&self) -> Result<(Vec<f64>, Vec<f64>)> {
        if self.phi.len() != self.phi_dot.len() || self.phi.is_empty() {
            return Err(AbbError::option(
                "phi_dot",
                format!("length {}", self.phi_dot.len()),
                format!(
                    "must match phi (length {}) and be non-empty",
                    self.phi.len()
                ),
            ));
        }
        let (s, c) = self.psi.sin_cos();
        let mut q = vec![self.r * c, -self.r * s, self.alpha, self.beta];
        q.extend_from_slice(&self.phi);
        let mut qd = vec![
            self.r_dot * c - self.r * self.psi_dot * s,
            -self.r_dot * s - self.r * self.psi_dot * c,
            self.alpha_dot,
            self.beta_dot,
        ];
        qd.extend_from_slice(&self.phi_dot);
        if let Some(v) = q.iter().chain(qd.iter()).find(|v| !v.is_finite()) {
            return Err(AbbError::option(
                "polar state",
                v,
                "all values must be finite",
            ));
        }
        Ok((q, qd))
    }

    /// The polar state of a regular one. At r = 0 the angle ψ is undefined; this returns
    /// ψ = 0 and ψ̇ = 0 there (and ṙ = |(ẋ, ẏ)|, the speed leaving the origin).
    pub fn from_regular(q: &[f64], qd: &[f64]) -> PolarState {
        let (x, y) = (q[0], q[1]);
        let (xd, yd) = (qd[0], qd[1]);
        let r = x.hypot(y);
        let (psi, r_dot, psi_dot) = if r > 0.0 {
            (
                (-y).atan2(x),
                (x * xd + y * yd) / r,
                (y * xd - x * yd) / (r * r),
            )
        } else {
            (0.0, xd.hypot(yd), 0.0)
        };
        PolarState {
            r,
            psi,
            alpha: q[2],
            beta: q[3],
            phi: q[4..].to_vec(),
            r_dot,
            psi_dot,
            alpha_dot: qd[2],
            beta_dot: qd[3],
            phi_dot: qd[4..].to_vec(),
        }
    }
}

/// Accelerations of the polar coordinates from regular ones (for tests and output):
/// returns (r̈, ψ̈) for r > 0.
pub fn polar_accelerations(q: &[f64], qd: &[f64], qdd: &[f64]) -> (f64, f64) {
    let s = PolarState::from_regular(q, qd);
    let (sp, cp) = s.psi.sin_cos();
    // ẍ = r̈ c − 2ṙψ̇ s − rψ̈ s − rψ̇² c ; ÿ = −r̈ s − 2ṙψ̇ c − rψ̈ c + rψ̇² s
    // project: ẍ c − ÿ s = r̈ − r ψ̇²,  ẍ s + ÿ c = −2ṙψ̇ − r ψ̈
    let radial = qdd[0] * cp - qdd[1] * sp;
    let trans = qdd[0] * sp + qdd[1] * cp;
    let rdd = radial + s.r * s.psi_dot * s.psi_dot;
    let psdd = -(trans + 2.0 * s.r_dot * s.psi_dot) / s.r;
    (rdd, psdd)
}

//! Floquet stability of the balanced state on anisotropic supports.
//!
//! With supports that do not rotate with the shaft the spinning-frame equations are periodic
//! in the spin angle with period π (the supports' terms turn with 2θ, [`crate::model`]'s
//! `aniso` terms), so at a constant spin Ω the linearization about the balanced state is
//! `ẋ = A(t) x` with period `T = π/Ω` and, exactly,
//!
//! ```text
//! A(t) = A0 + cos(2Ωt) Ac + sin(2Ωt) As
//! ```
//!
//! (the tangents are linear in cos 2θ and sin 2θ and the mass matrix does not depend on θ):
//! A(θ) at θ = 0, π/4, π/2 gives `A0 = (A(0) + A(π/2))/2`, `Ac = (A(0) − A(π/2))/2`,
//! `As = A(π/4) − A0`. The monodromy `Φ(T)` of `Φ' = A(t) Φ`, `Φ(0) = I`, is integrated over one
//! period with a fixed-step explicit Runge–Kutta method of order 8 (the coefficients of
//! DOP853's 8th-order solution), using the structure `A = [[0, I], [B(t)]]` (only the lower
//! half of each stage is a product). The step is `h ≤` [`FLOQUET_STEP`] / L with L the spectral
//! radius of A0 plus the Frobenius norms of Ac and As (at least [`FLOQUET_MIN_STEPS`] steps),
//! where the method's error per step is ≈ (hL)⁹/9! ≈ 5e-11. The Floquet multipliers ρ are the
//! eigenvalues of Φ(T); the exponents are `μ = ln ρ / T` (principal branch: Im μ in (−Ω, Ω]),
//! and the largest `Re μ = ln|ρ| / T` is the growth rate, comparable with the spectral abscissa
//! of the autonomous case (for isotropic supports ρ = exp(λT) exactly).

use crate::error::{AbbError, Result};
use crate::integrate::dop853::{A as RK_A, B as RK_B, C as RK_C};

/// Largest step × L of the monodromy integration (module docs).
pub const FLOQUET_STEP: f64 = 0.3;

/// Fewest steps per period of the monodromy integration.
pub const FLOQUET_MIN_STEPS: usize = 8;

/// Most steps per period: a spin speed so low that one period needs more (T = π/Ω grows
/// without bound as Ω → 0) is refused ([`AbbError::InvalidOption`] naming `omega`).
pub const FLOQUET_MAX_STEPS: usize = 200_000;

/// Most work of one monodromy, in multiply-adds (steps × 12 stages × d × (2d)² for the state
/// dimension 2d): about 2–5 s on one core. A monodromy is not interruptible, so a larger one (a
/// large finite-element rotor, or a low speed) is refused up front, naming `omega` and the
/// size, instead of running for minutes (reduce the model, e.g. to its lowest modes).
pub const FLOQUET_MAX_WORK: f64 = 1e10;

/// The lower half `B(θ) = B0 + cos 2θ Bc + sin 2θ Bs` (d × 2d, row-major) of the state matrix
/// `A(θ) = [[0, I], [B(θ)]]` of the linearization about the balanced state (module docs).
#[derive(Debug, Clone)]
pub(crate) struct Harmonic {
    pub(crate) d: usize,
    pub(crate) b0: Vec<f64>,
    pub(crate) bc: Vec<f64>,
    pub(crate) bs: Vec<f64>,
}

impl Harmonic {
    /// From the full state matrices (2d × 2d, row-major) at θ = 0, π/4, π/2.
    pub(crate) fn from_samples(a0: &[f64], a45: &[f64], a90: &[f64], d: usize) -> Harmonic {
        let n = 2 * d;
        let lower = |a: &[f64]| a[d * n..].to_vec();
        let [b0, bc, bs] = crate::model::harmonics_of_samples(&lower(a0), &lower(a45), &lower(a90));
        Harmonic { d, b0, bc, bs }
    }

    /// The step count for one period at the scaled spin `w` given the spectral radius `rho0` of
    /// A0 (module docs).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `omega` where more than [`FLOQUET_MAX_STEPS`] would
    /// be needed.
    pub(crate) fn steps(&self, rho0: f64, w: f64) -> Result<usize> {
        let fro = |m: &[f64]| m.iter().map(|v| v * v).sum::<f64>().sqrt();
        let l = rho0 + fro(&self.bc) + fro(&self.bs);
        let period = std::f64::consts::PI / w.abs();
        let n = (l * period / FLOQUET_STEP).ceil();
        if !(n.is_finite() && n <= FLOQUET_MAX_STEPS as f64) {
            return Err(AbbError::option(
                "omega",
                w,
                format!(
                    "(omega/omega0) is too low for the Floquet analysis of anisotropic supports: \
                     one period pi/omega would need {n:.3e} steps (more than {FLOQUET_MAX_STEPS})"
                ),
            ));
        }
        let steps = (n as usize).max(FLOQUET_MIN_STEPS);
        let d = self.d as f64;
        let work = steps as f64 * 12.0 * d * 4.0 * d * d;
        if work > FLOQUET_MAX_WORK {
            return Err(AbbError::option(
                "omega",
                w,
                format!(
                    "(omega/omega0): the Floquet analysis of anisotropic supports would take \
                     {work:.2e} multiply-adds here ({steps} steps of a state of dimension {}), \
                     more than the cap of {FLOQUET_MAX_WORK:.0e} (seconds of uninterruptible \
                     work); use a higher speed or a smaller model (e.g. reduced to its lowest \
                     modes)",
                    2 * self.d
                ),
            ));
        }
        Ok(steps)
    }

    /// `out = A(θ) z` for z (2d × m, row-major): the upper half is z's lower half, the lower
    /// half `B(θ) z`.
    fn apply(&self, theta: f64, z: &[f64], m: usize, out: &mut [f64], row: &mut [f64]) {
        let d = self.d;
        let n = 2 * d;
        let (s2, c2) = (2.0 * theta).sin_cos();
        out[..d * m].copy_from_slice(&z[d * m..n * m]);
        for i in 0..d {
            for k in 0..n {
                row[k] = self.b0[i * n + k] + c2 * self.bc[i * n + k] + s2 * self.bs[i * n + k];
            }
            let o = &mut out[(d + i) * m..(d + i + 1) * m];
            o.fill(0.0);
            for k in 0..n {
                let b = row[k];
                if b != 0.0 {
                    let zk = &z[k * m..(k + 1) * m];
                    for (oj, zj) in o.iter_mut().zip(zk) {
                        *oj += b * zj;
                    }
                }
            }
        }
    }

    /// The monodromy matrix Φ(T) over one period T = π/|w| (2d × 2d, row-major) in `steps`
    /// fixed steps of the 8th-order method (module docs). `cancel` is polled once per step; a
    /// cancelled integration returns [`AbbError::Cancelled`].
    ///
    /// # Errors
    /// [`AbbError::Cancelled`] if `cancel` returns true.
    pub(crate) fn monodromy(
        &self,
        w: f64,
        steps: usize,
        cancel: &mut dyn FnMut() -> bool,
    ) -> Result<Vec<f64>> {
        let n = 2 * self.d;
        let nn = n * n;
        let period = std::f64::consts::PI / w.abs();
        let h = period / steps as f64;
        let mut phi = vec![0.0; nn];
        for i in 0..n {
            phi[i * n + i] = 1.0;
        }
        let mut k = vec![0.0; 12 * nn];
        let mut z = vec![0.0; nn];
        let mut row = vec![0.0; n];
        for step in 0..steps {
            if cancel() {
                return Err(AbbError::Cancelled);
            }
            let t0 = step as f64 * h;
            for s in 0..12 {
                z.copy_from_slice(&phi);
                for j in 0..s {
                    let a = RK_A[s][j];
                    if a != 0.0 {
                        let kj = &k[j * nn..(j + 1) * nn];
                        for (zi, ki) in z.iter_mut().zip(kj) {
                            *zi += h * a * ki;
                        }
                    }
                }
                let theta = w * (t0 + RK_C[s] * h);
                let (head, tail) = k.split_at_mut(s * nn);
                let _ = head;
                self.apply(theta, &z, n, &mut tail[..nn], &mut row);
            }
            for s in 0..12 {
                let b = RK_B[s];
                if b != 0.0 {
                    let ks = &k[s * nn..(s + 1) * nn];
                    for (p, ki) in phi.iter_mut().zip(ks) {
                        *p += h * b * ki;
                    }
                }
            }
        }
        Ok(phi)
    }
}

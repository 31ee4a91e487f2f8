//! Anisotropic (and cross-coupled) supports in the spinning frame.
//!
//! A support matrix of the stationary frame `A` (stiffness `K` or damping `C` on absolute
//! velocities) splits into `A = A_c + A_a`: `A_c = (A − S A S)/2` commutes with the rotation
//! generator `S` of the nodes' pairs and is the same in the spinning frame (today's isotropic
//! path), `A_a = (A + S A S)/2` anticommutes with `S`, so `R(θ)ᵀ A_a R(θ) = A_a R(2θ)` with
//! `R(2θ) = cos 2θ I + sin 2θ S` ([`crate::model::rotors::stationary`]). The rotor rows gain
//!
//! ```text
//! K_a R(2θ) q + C_a R(2θ) (q̇ + ω S q)
//! ```
//!
//! which turn with twice the spin angle θ ([`SpinState::theta`]): at a constant spin the
//! spinning-frame equations are periodic with period π/Ω. The balanced state (q_r = 0) still
//! solves them; its stability is a Floquet problem. The drive torque gains the supports'
//! reaction `qᵀ (K_a R(2θ))ᵀ S q + (q̇ + ωSq)ᵀ (C_a R(2θ))ᵀ S q` (the virtual work of the support
//! forces when the spinning frame turns at fixed q; zero for isotropic supports).

use super::Model;

/// The three harmonics of a quantity linear in cos 2θ and sin 2θ (the supports' terms, and so
/// every tangent and state matrix of a model on anisotropic supports),
/// `A(θ) = A0 + cos 2θ Ac + sin 2θ As`, element-wise from its samples at θ = 0, π/4, π/2:
/// `A0 = (A(0) + A(π/2))/2`, `Ac = (A(0) − A(π/2))/2`, `As = A(π/4) − A0`.
pub fn harmonics_of_samples(a0: &[f64], a45: &[f64], a90: &[f64]) -> [Vec<f64>; 3] {
    let mean: Vec<f64> = a0.iter().zip(a90).map(|(a, b)| 0.5 * (a + b)).collect();
    let cos: Vec<f64> = a0.iter().zip(a90).map(|(a, b)| 0.5 * (a - b)).collect();
    let sin: Vec<f64> = a45.iter().zip(&mean).map(|(a, b)| a - b).collect();
    [mean, cos, sin]
}

/// What the analyses that need autonomous spinning-frame equations say on anisotropic supports
/// (the one statement; [`Model::refuse_anisotropic`]).
pub const ANISOTROPIC_AUTONOMOUS: &str = "needs autonomous spinning-frame equations, and with \
anisotropic (or cross-coupled) supports they are periodic in the spin angle (period pi/omega at a \
constant spin): the balanced state's stability is then a Floquet problem (stability, \
onset_speeds and stability_map give it), the rotor alone has its stationary-frame modes \
(campbell and critical_speeds with balancer = false), and every other motion is one for \
simulate";
use crate::model::{LinearRotor, SpinState};

/// The precomputed anisotropic terms of a model (nr × nr, row-major): `K_a`, `K_a S`, `C_a`,
/// `C_a S`, and the generator `S` as a signed permutation.
#[derive(Debug, Clone)]
pub(crate) struct Aniso {
    nr: usize,
    k: Vec<f64>,
    ks: Vec<f64>,
    c: Vec<f64>,
    cs: Vec<f64>,
    /// (S x)_i = s[i].1 · x[s[i].0]
    s: Vec<(usize, f64)>,
}

/// `A S` for the signed permutation S (row k of S: one entry (j, c)): column j of A S is c
/// times column k of A.
fn times_s(a: &[f64], s: &[(usize, f64)], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for (k, &(j, c)) in s.iter().enumerate() {
        for i in 0..n {
            out[i * n + j] += a[i * n + k] * c;
        }
    }
    out
}

impl Aniso {
    /// The terms of `rotor`, or `None` for a rotor on isotropic supports (nothing changes for
    /// it). `rotor` is validated: every coordinate is in one pair when it is anisotropic.
    pub(crate) fn of(rotor: &LinearRotor) -> Option<Aniso> {
        if !rotor.is_anisotropic() {
            return None;
        }
        let nr = rotor.ndof();
        let s: Vec<(usize, f64)> = rotor
            .rotation_generator()
            .into_iter()
            .map(|e| e.unwrap_or((0, 0.0)))
            .collect();
        let full = |m: &[f64]| {
            if m.is_empty() {
                vec![0.0; nr * nr]
            } else {
                m.to_vec()
            }
        };
        let k = full(&rotor.stiffness_aniso);
        let c = full(&rotor.damping_aniso);
        Some(Aniso {
            nr,
            ks: times_s(&k, &s, nr),
            cs: times_s(&c, &s, nr),
            k,
            c,
            s,
        })
    }

    fn sx(&self, x: &[f64], i: usize) -> f64 {
        let (j, c) = self.s[i];
        c * x[j]
    }

    /// The absolute velocity v = q̇ + ω S q of the rotor coordinates into `v`.
    fn velocity(&self, w: f64, q: &[f64], qd: &[f64], v: &mut [f64]) {
        for i in 0..self.nr {
            v[i] = qd[i] + w * self.sx(q, i);
        }
    }

    fn dot(row: &[f64], x: &[f64]) -> f64 {
        row.iter().zip(x).map(|(a, b)| a * b).sum()
    }

    /// Row i of the supports' force in its two harmonics: `(K_a q + C_a v)_i` (the cos 2θ
    /// part) and `(K_a S q + C_a S v)_i` (the sin 2θ part); the force is
    /// `cos 2θ · first + sin 2θ · second`.
    fn row(&self, i: usize, q: &[f64], v: &[f64]) -> (f64, f64) {
        let nr = self.nr;
        let r = i * nr..(i + 1) * nr;
        let kq = Aniso::dot(&self.k[r.clone()], &q[..nr]);
        let ksq = Aniso::dot(&self.ks[r.clone()], &q[..nr]);
        let cv = Aniso::dot(&self.c[r.clone()], v);
        let csv = Aniso::dot(&self.cs[r], v);
        (kq + cv, ksq + csv)
    }
}

/// Stack space for the rotor coordinates' absolute velocity (larger rotors allocate).
const STACK: usize = 64;

fn with_velocity<R>(a: &Aniso, w: f64, q: &[f64], qd: &[f64], f: impl FnOnce(&[f64]) -> R) -> R {
    let nr = a.nr;
    if nr <= STACK {
        let mut buf = [0.0; STACK];
        a.velocity(w, q, qd, &mut buf[..nr]);
        f(&buf[..nr])
    } else {
        let mut buf = vec![0.0; nr];
        a.velocity(w, q, qd, &mut buf);
        f(&buf)
    }
}

impl Model {
    /// An error for an analysis `what` that needs autonomous spinning-frame equations, on a
    /// model with anisotropic supports ([`ANISOTROPIC_AUTONOMOUS`]); Ok for isotropic ones.
    ///
    /// # Errors
    /// [`crate::AbbError::InvalidOption`] naming `supports`.
    pub fn refuse_anisotropic(&self, what: &str) -> crate::Result<()> {
        if self.aniso.is_none() {
            return Ok(());
        }
        Err(crate::AbbError::option(
            "supports",
            "anisotropic",
            format!("{what} {ANISOTROPIC_AUTONOMOUS}"),
        ))
    }

    /// Adds the anisotropic supports' forces `K_a R(2θ) q + C_a R(2θ)(q̇ + ωSq)` to the rotor
    /// rows of `force` (nothing for isotropic supports).
    pub(crate) fn add_aniso_force(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        force: &mut [f64],
    ) {
        let Some(a) = &self.aniso else { return };
        let nr = a.nr;
        let (s2, c2) = (2.0 * spin.theta).sin_cos();
        with_velocity(a, spin.omega, q, qd, |v| {
            for i in 0..nr {
                let (x, y) = a.row(i, q, v);
                force[i] += c2 * x + s2 * y;
            }
        });
    }

    /// Adds the anisotropic supports' tangents to the rotor rows of `dq` (∂/∂q:
    /// `K_a R(2θ) + ω C_a R(2θ) S`) and `dqd` (∂/∂q̇: `C_a R(2θ)`), row stride `ld`.
    pub(crate) fn add_aniso_tangents(
        &self,
        spin: SpinState,
        ld: usize,
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let Some(a) = &self.aniso else { return };
        let nr = a.nr;
        let (s2, c2) = (2.0 * spin.theta).sin_cos();
        let w = spin.omega;
        for i in 0..nr {
            for j in 0..nr {
                let ij = i * nr + j;
                // R(2θ) S = cos 2θ S − sin 2θ I
                dq[i * ld + j] += c2 * a.k[ij] + s2 * a.ks[ij] + w * (c2 * a.cs[ij] - s2 * a.c[ij]);
                dqd[i * ld + j] += c2 * a.c[ij] + s2 * a.cs[ij];
            }
        }
    }

    /// ∂R/∂θ of the residual's rotor rows at `spin` into `out` (ndof entries; zero outside the
    /// rotor rows, and everywhere for isotropic supports):
    /// `2 (K_a R(2θ) S q + C_a R(2θ) S (q̇ + ωSq))`. A motor-driven spin's θ column.
    pub fn aniso_theta_derivative(&self, spin: SpinState, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        let Some(a) = &self.aniso else { return };
        let nr = a.nr;
        let (s2, c2) = (2.0 * spin.theta).sin_cos();
        with_velocity(a, spin.omega, q, qd, |v| {
            for i in 0..nr {
                let (x, y) = a.row(i, q, v);
                // d/dθ [cos 2θ X + sin 2θ Y] = 2(cos 2θ Y − sin 2θ X)
                out[i] = 2.0 * (c2 * y - s2 * x);
            }
        });
    }

    /// The anisotropic supports' reaction on the drive torque, N·m:
    /// `qᵀ (K_a R(2θ))ᵀ S q + (q̇ + ωSq)ᵀ (C_a R(2θ))ᵀ S q` = `(S q) · (K_a R(2θ) q + C_a R(2θ) v)`,
    /// the support forces' virtual work per unit turn of the spinning frame at fixed q (module
    /// docs). Zero for isotropic supports.
    pub fn aniso_torque(&self, spin: SpinState, q: &[f64], qd: &[f64]) -> f64 {
        let Some(a) = &self.aniso else { return 0.0 };
        let nr = a.nr;
        let (s2, c2) = (2.0 * spin.theta).sin_cos();
        with_velocity(a, spin.omega, q, qd, |v| {
            let mut tau = 0.0;
            for i in 0..nr {
                let (x, y) = a.row(i, q, v);
                tau += a.sx(q, i) * (c2 * x + s2 * y);
            }
            tau
        })
    }
}

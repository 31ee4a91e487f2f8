//! Helpers shared by the integration tests: random valid parameters and states.
#![allow(dead_code, missing_docs)]

use abbsim::{Params, Ratios};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn lg(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    10f64.powf(rng.random_range(lo..hi))
}

/// Random valid parameters with n balls; J_z is drawn independently of J so that the
/// gyroscopic coefficient (J_z − 2J)ω is exercised (ERRATA 8).
pub fn random_params(rng: &mut ChaCha8Rng, n: usize) -> Params {
    let r = Ratios {
        omega_ratio: lg(rng, -1.0, 0.8),
        mass_ratio: lg(rng, -3.0, -0.5),
        eccentricity_ratio: lg(rng, -4.0, -1.5),
        drag_ratio: lg(rng, -3.0, 0.0),
        zeta_t: lg(rng, -3.0, -0.5),
        zeta_r: lg(rng, -3.0, -0.5),
        length_ratio: lg(rng, -0.5, 0.5),
        inertia_ratio: lg(rng, -1.2, -0.3),
        polar_inertia_ratio: lg(rng, -1.0, 0.0),
        mass_rotor: lg(rng, -1.0, 1.0),
        radius: lg(rng, -2.0, 0.0),
        ei: lg(rng, 0.0, 2.0),
        n_balls: n,
    };
    Params::from_ratios(r).expect("random ratios are valid")
}

/// A random state with r > 0 (scaled by R) and small angles; rates of order ω.
pub fn random_state(rng: &mut ChaCha8Rng, p: &Params) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let d = p.ndof();
    let rr = p.radius();
    let w = p.omega().max(p.omega0());
    let mut q = vec![0.0; d];
    let mut qd = vec![0.0; d];
    let mut qdd = vec![0.0; d];
    let r = rr * lg(rng, -4.0, -1.0);
    let psi: f64 = rng.random_range(-3.0..3.0);
    q[0] = r * psi.cos();
    q[1] = -r * psi.sin();
    q[2] = rng.random_range(-0.2..0.2);
    q[3] = rng.random_range(-0.2..0.2);
    for v in &mut q[4..] {
        *v = rng.random_range(-7.0..7.0);
    }
    for i in 0..2 {
        qd[i] = rr * 1e-2 * w * rng.random_range(-1.0..1.0);
        qdd[i] = rr * 1e-2 * w * w * rng.random_range(-1.0..1.0);
    }
    for i in 2..d {
        qd[i] = 0.3 * w * rng.random_range(-1.0..1.0);
        qdd[i] = 0.3 * w * w * rng.random_range(-1.0..1.0);
    }
    (q, qd, qdd)
}

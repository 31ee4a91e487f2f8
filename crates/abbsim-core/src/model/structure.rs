//! Structures of a model that analyses can exploit, detected from its matrices (never from
//! which built-in rotor it came from).
//!
//! [`DiskOnShaft`]: four rotor coordinates — a translation frame pair (x, y) and a tilt pair
//! (α, β) on one node — carrying one race at z = 0 with its tilted-plane terms, with the
//! non-zero pattern of the paper's rotor (Stodola–Green):
//!
//! ```text
//! M = diag(M, M, J, J),  C_s = c_t on (x, y),  C0 = c_r on (α, β),  C1 = g·[[0, 1], [−1, 0]] on (α, β),
//! K0 = [[k, 0, 0, −k_c], [0, k, k_c, 0], [0, k_c, k_r, 0], [−k_c, 0, 0, k_r]],  K1 = 0,
//! K2 = a on (α, β)
//! ```
//!
//! (any of the entries may be zero). For it the balanced state's characteristic polynomial
//! factors as `d(λ)^(n−2) det Q(λ)` with a degree-12 `det Q` that the stability analysis expands
//! exactly (`crate::stability`, the structured path). The coefficients are the model's own
//! matrix entries, so any rotor with this pattern — built in or given as matrices — gets it.

use super::tape::Parts;

/// The coefficients of the disk-on-shaft structure (module docs), read from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskOnShaft {
    /// M_t = M + n m: the translational mass with the balls (mass matrix (x, x)).
    pub mt: f64,
    /// k: translational stiffness (K0 (x, x)).
    pub k: f64,
    /// k_c: the translation–tilt coupling (K0 (y, α) = −K0 (x, β)).
    pub kc: f64,
    /// k_r: tilt stiffness (K0 (α, α)).
    pub kr: f64,
    /// c_t: stationary translational damping (C_s (x, x)).
    pub ct: f64,
    /// c_r: rotating tilt damping (C0 (α, α)).
    pub cr: f64,
    /// J: transverse moment of inertia (mass matrix (α, α)).
    pub j: f64,
    /// J_z − J: the centrifugal coefficient (K2 (α, α)).
    pub jz_j: f64,
    /// J_z − 2J: the gyroscopic coefficient (C1 (α, β)).
    pub jz_2j: f64,
    /// Number of balls of the race.
    pub n: usize,
    /// m R of one ball.
    pub m_r: f64,
    /// m R² of one ball.
    pub m_r2: f64,
    /// Viscous drag D of one ball.
    pub drag: f64,
}

impl DiskOnShaft {
    /// The structure's coefficients if `m` has it (module docs), else `None`.
    pub(crate) fn detect(m: &Parts<'_>) -> Option<DiskOnShaft> {
        let r = m.rotor;
        if r.ndof() != 4 || m.races.len() != 1 || r.frame_pairs != [[0, 1]] {
            return None;
        }
        let race = &m.races[0];
        let node = &r.nodes[race.node];
        if node.translation != [0, 1] || node.tilt != Some([2, 3]) {
            return None;
        }
        if race.axial != 0.0 || !race.tilt_terms {
            return None;
        }
        // `allowed`: a bit per entry of the row-major 4 x 4 matrix that may be nonzero
        let only = |v: &[f64], allowed: u16| {
            v.len() == 16
                && v.iter()
                    .enumerate()
                    .all(|(i, x)| allowed & (1 << i) != 0 || *x == 0.0)
        };
        let bits = |entries: &[usize]| entries.iter().fold(0u16, |m, &i| m | (1 << i));
        let mass = m.mass_r;
        let k = &r.stiffness;
        let ok = only(mass, bits(&[0, 5, 10, 15]))
            && mass[0] == mass[5]
            && mass[10] == mass[15]
            && only(&r.damping_stationary, bits(&[0, 5]))
            && r.damping_stationary[0] == r.damping_stationary[5]
            && only(&r.damping, bits(&[10, 15]))
            && r.damping[10] == r.damping[15]
            && only(&r.gyroscopic, bits(&[11, 14]))
            && r.gyroscopic[14] == -r.gyroscopic[11]
            && only(k, bits(&[0, 3, 5, 6, 9, 10, 12, 15]))
            && k[5] == k[0]
            && k[9] == k[6]
            && k[3] == -k[6]
            && k[12] == k[3]
            && k[15] == k[10]
            && only(&r.stiffness_omega, bits(&[]))
            && only(&r.stiffness_omega2, bits(&[10, 15]))
            && r.stiffness_omega2[10] == r.stiffness_omega2[15];
        ok.then(|| DiskOnShaft {
            mt: mass[0],
            k: k[0],
            kc: k[6],
            kr: k[10],
            ct: r.damping_stationary[0],
            cr: r.damping[10],
            j: mass[10],
            jz_j: r.stiffness_omega2[10],
            jz_2j: r.gyroscopic[11],
            n: race.n_balls,
            m_r: race.ball_mass * race.radius,
            m_r2: race.ball_mass * race.radius * race.radius,
            drag: race.drag,
        })
    }
}

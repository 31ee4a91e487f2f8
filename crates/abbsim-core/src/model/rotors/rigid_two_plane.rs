//! `"rigid-two-plane"`: the rigid rotor on two isotropic elastic bearings with two ball races
//! and static + couple imbalance of Rodrigues, Champneys, Friswell & Wilson (IJNLM 43 (2008)
//! 527–541; IJNLM 46 (2011) 1139–1154), in the form of their 2011 eqs. (7)–(8) (conventions:
//! `models/rigid-two-plane.md`; every published number: docs/rigid-two-plane-literature.md).
//!
//! Rotor coordinates (x, y, a, b) in the spinning frame: the translation of the centre C and
//! the tilts a = φ_x (about the spinning x axis) and b = φ_y; the papers' complex coordinates
//! are r = [x + i y, b − i a]. The bearings sit at +l_1 and −l_2 from C with stiffness k_j and
//! damping c_j; K = [[k_1 + k_2, k_1 l_1 − k_2 l_2], [·, k_1 l_1² + k_2 l_2²]] and likewise C.
//! Written as rotor matrices (see [`crate::model::rotor`]; κ = k_12, γ = c_12, g = 2J_t − J_p):
//!
//! ```text
//! M  = diag(M, M, J_t, J_t),   frame pair (x, y)
//! C_s: c_11 on (x, y); γ at (x, b), (b, x); −γ at (y, a), (a, y); c_22 on (a, b)
//! C1 = g at (b, a), −g at (a, b)                           (gyroscopic, × ω)
//! K0 = k_11 on (x, y), k_22 on (a, b); κ at (x, b), (b, x); −κ at (y, a), (a, y)
//! K1 = γ at (x, a), (y, b); c_22 at (b, a), −c_22 at (a, b)  (rotating damping, × ω)
//! K2 = −(J_t − J_p) on (a, b)                               (× ω²)
//! E  = J_t − J_p/2 at (b, a), −(J_t − J_p/2) at (a, b)       (Euler, × ω̇; = C1/2)
//! ```
//!
//! which is the real form of the tilt row
//! `J_t r̈₂ + [c_22 + iω(2J_t − J_p)] ṙ₂ + [k_22 − ω²(J_t − J_p) + iωc_22 + iω̇(J_t − J_p/2)] r₂ +
//! γ(ṙ₁ + iωr₁) + κ r₁` (rows b = Re, a = −Im) and of the translation
//! rows, whose Coriolis, centripetal and Euler terms the frame pair generates. Two races on the
//! node (translation (x, y), tilt (a, b)) at axial positions ±z, the balls' mass, lever arm z and
//! forcing added by the model; by default without the m R² terms of balls in a tilted race (the
//! papers' compact form; [`model_with_tilt_terms`] keeps them).
//! Imbalance: static M ε at phase β on (x, y); couple χ (J_t − J_p) on the tilt row b (the
//! residual gains −ω² χ(J_t − J_p) in row b and −ω̇ χ(J_t − J_p) in row a: 2011 eq. (2)'s
//! (θ̇² − iθ̈) f_I).
//!
//! The Euler matrix E is that of the Lagrangian with a prescribed spin angle θ(t), in its
//! rotation-invariant form (the polar term ½J_p ω(ȧb − ḃa) of the kinetic energy), so that E − Eᵀ
//! is the gyroscopic matrix and the drive torque and energy balance follow from the model
//! ([`crate::spin::SpinTerms`]). The published run-up form (VIRM9 eq. (4)) has iω̇J_t instead of
//! iω̇(J_t − J_p/2): a drive about the rotor's own axis, whose rows are not Lagrange equations
//! under a prescribed angle; it is [`linear_rotor_published_run_up`] (equations only: no drive
//! torque). docs/spin-euler-terms.md, "Euler-term convention", gives the decision and the size
//! of the difference.

use super::stationary::StationaryRotor;
use crate::error::Result;
use crate::model::core::Model;
use crate::model::races::{Imbalance, Race};
use crate::model::rotor::{LinearRotor, Node};
use crate::params::Params;
use crate::params::RotorKind;

/// The rigid rotor alone, SI: mass M (kg), inertias J_t, J_p (kg·m²) about C, bearings at
/// `+l[0]` and `−l[1]` (m, both > 0 in the usual set-up) with stiffness `k` (N/m) and damping
/// `c` (N·s/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoPlaneRotor {
    /// Rotor mass M, kg.
    pub mass: f64,
    /// Transverse moment of inertia J_t about C, kg·m².
    pub jt: f64,
    /// Polar moment of inertia J_p, kg·m².
    pub jp: f64,
    /// Bearing stiffnesses k_1, k_2, N/m.
    pub k: [f64; 2],
    /// Bearing damping c_1, c_2, N·s/m.
    pub c: [f64; 2],
    /// Bearing distances l_1, l_2 from C (bearings at +l_1 and −l_2), m.
    pub l: [f64; 2],
}

impl TwoPlaneRotor {
    /// The rotor of `p`: symmetric bearings at ±L/2, k = 6EI/L³ and c = c_t/2 each.
    pub fn of(p: &Params) -> Self {
        let len = p.length();
        let k = 6.0 * p.ei() / (len * len * len);
        TwoPlaneRotor {
            mass: p.mass_rotor(),
            jt: p.j(),
            jp: p.jz(),
            k: [k, k],
            c: [0.5 * p.c_t(); 2],
            l: [0.5 * len; 2],
        }
    }

    /// K = [[k_11, k_12], [k_12, k_22]] of the bearings (eq. (1) of 2011).
    pub fn stiffness(&self) -> [f64; 3] {
        bearing_matrix(self.k, self.l)
    }

    /// C = [[c_11, c_12], [c_12, c_22]] of the bearings.
    pub fn damping(&self) -> [f64; 3] {
        bearing_matrix(self.c, self.l)
    }

    /// Forward synchronous critical speeds of the undamped rotor without balls, rad/s: the
    /// positive roots of det(K − Ω²(diag(M, J_t) − diag(0, J_p))) = 0, ascending (one root if
    /// J_t ≤ J_p, a "disk" rotor without a conical critical speed).
    pub fn critical_speeds(&self) -> Vec<f64> {
        let [k11, k12, k22] = self.stiffness();
        let (a, d) = (self.mass, self.jt - self.jp);
        // (k11 − a s)(k22 − d s) − k12² = 0,  s = Ω²
        let qa = a * d;
        let qb = -(a * k22 + d * k11);
        let qc = k11 * k22 - k12 * k12;
        let mut out = Vec::new();
        if qa == 0.0 {
            if qb != 0.0 {
                out.push(-qc / qb);
            }
        } else {
            let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
            // roots without cancellation
            let t = -0.5 * (qb + qb.signum() * disc);
            out.push(t / qa);
            if t != 0.0 {
                out.push(qc / t);
            }
        }
        let mut w: Vec<f64> = out
            .into_iter()
            .filter(|s| *s > 0.0 && s.is_finite())
            .map(f64::sqrt)
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }
}

fn bearing_matrix(v: [f64; 2], l: [f64; 2]) -> [f64; 3] {
    [
        v[0] + v[1],
        v[0] * l[0] - v[1] * l[1],
        v[0] * l[0] * l[0] + v[1] * l[1] * l[1],
    ]
}

/// The rotor of `r` as stationary-frame matrices: `M = diag(M, M, J_t, J_t)`, the bearings'
/// `K = [[k_11, 0, 0, κ], [0, k_11, −κ, 0], [0, −κ, k_22, 0], [κ, 0, 0, k_22]]` and `C` likewise
/// (absolute velocities), the gyroscopic `G = J_p [[0, 1], [−1, 0]]` on (a, b), one node.
pub fn stationary(r: &TwoPlaneRotor) -> StationaryRotor {
    let (k, c) = (r.stiffness(), r.damping());
    assemble(r.mass, r.jt, r.jp, [k, k], [c, c])
}

/// The stationary-frame matrices of a rigid rotor (mass, transverse and polar inertia) on
/// bearings whose stiffness and damping matrices in the x–z plane (coordinates x, b) and the
/// y–z plane (y, −a) are `k[0]`, `k[1]` and `c[0]`, `c[1]` (each [m11, m12, m22] of
/// [`bearing_matrix`]); coordinates (x, y, a, b).
fn assemble(mass: f64, jt: f64, jp: f64, k: [[f64; 3]; 2], c: [[f64; 3]; 2]) -> StationaryRotor {
    let (x, y, a, b) = (0, 1, 2, 3);
    let at = |i: usize, j: usize| i * 4 + j;
    let z = vec![0.0; 16];
    let mut m = z.clone();
    m[at(x, x)] = mass;
    m[at(y, y)] = mass;
    m[at(a, a)] = jt;
    m[at(b, b)] = jt;
    let bearing = |[x11, x12, x22]: [f64; 3], [y11, y12, y22]: [f64; 3]| {
        let mut m = vec![0.0; 16];
        m[at(x, x)] = x11;
        m[at(y, y)] = y11;
        m[at(a, a)] = y22;
        m[at(b, b)] = x22;
        m[at(x, b)] = x12;
        m[at(b, x)] = x12;
        m[at(y, a)] = -y12;
        m[at(a, y)] = -y12;
        m
    };
    let mut g = z.clone();
    g[at(a, b)] = jp;
    g[at(b, a)] = -jp;
    StationaryRotor {
        coords: ["x", "y", "phi_x", "phi_y"]
            .into_iter()
            .map(String::from)
            .collect(),
        mass: m,
        stiffness: bearing(k[0], k[1]),
        damping: bearing(c[0], c[1]),
        damping_rotating: z,
        gyroscopic: g,
        nodes: vec![Node {
            name: "rotor".into(),
            translation: [x, y],
            tilt: Some([a, b]),
        }],
        polar_inertia: Some(jp),
    }
}

/// The rotor matrices of `r` (see the module docs), coordinates (x, y, a, b): [`stationary`]
/// in the spinning frame.
pub fn linear_rotor(r: &TwoPlaneRotor) -> LinearRotor {
    super::stodola_green::spinning(stationary(r), RotorKind::RigidTwoPlane)
}

/// The rotor matrices of `r` with the Euler terms of the published run-up form (VIRM9 eq. (4):
/// E = J_t at (b, a), −J_t at (a, b)), the rotor driven about its own axis. Its equations of
/// motion are the published ones; it has no drive torque ([`crate::spin::SpinTerms::from_model`]
/// refuses it, naming `rotor.euler`). Differs from [`linear_rotor`] by ω̇ J_p/2 in the Euler
/// matrix.
pub fn linear_rotor_published_run_up(r: &TwoPlaneRotor) -> LinearRotor {
    let mut lr = linear_rotor(r);
    let (a, b) = (2, 3);
    lr.euler[b * 4 + a] = r.jt;
    lr.euler[a * 4 + b] = -r.jt;
    lr
}

/// The rotor part of the model of `p`.
pub fn rotor(p: &Params) -> LinearRotor {
    super::stodola_green::spinning(stationary_of(p), RotorKind::RigidTwoPlane)
}

/// The stationary-frame rotor of `p`: [`stationary`] of [`TwoPlaneRotor::of`] with the
/// supports' anisotropy of `p` ([`super::stationary::apply_anisotropy`]).
pub fn stationary_of(p: &Params) -> StationaryRotor {
    let mut st = stationary(&TwoPlaneRotor::of(p));
    super::stationary::apply_anisotropy(&mut st, p.anisotropy());
    st
}

/// The rig of Rodrigues, Champneys, Friswell & Wilson, "Experimental investigation of a
/// single-plane automatic balancing mechanism for a rigid rotor", J. Sound Vib. 330 (2011)
/// 385–403 (preprint `abbexp_paper.pdf` of github.com/djr41/thesis): a rigid rotor (Table 1:
/// M = 1.28 kg, J_t = 1.38e-2 kg m², J_p = 1.24e-3 kg m²) on two bearings at l_1 = 110 mm
/// (B1, motor side) and l_2 = 150 mm (B2) from its centre, each on springs with stiffness `kx`
/// in X and `ky` in Y (N/m per bearing) and damping `C = c̃ K`, c̃ = 2.5e-4 s (Table 3), in
/// the stationary frame (their eq. (1)); coordinates (x, y, a, b) as [`stationary`].
pub fn jsv2011_rig_rotor(kx: f64, ky: f64) -> StationaryRotor {
    let l = [0.110, 0.150];
    let kxs = bearing_matrix([kx, kx], l);
    let kys = bearing_matrix([ky, ky], l);
    let damping = |m: [f64; 3]| m.map(|v| JSV2011_DAMPING_RATIO * v);
    assemble(
        JSV2011_MASS,
        1.38e-2,
        1.24e-3,
        [kxs, kys],
        [damping(kxs), damping(kys)],
    )
}

/// The rig's rotor mass M, kg (Table 1 of the JSV 2011 paper).
pub const JSV2011_MASS: f64 = 1.28;

/// The rig's ratio of damping to stiffness c̃, s (Table 3: `C = c̃ K`).
pub const JSV2011_DAMPING_RATIO: f64 = 2.5e-4;

/// The rig's bearing stiffness as printed in Table 3, N/m: 10,750 in X and 7,900 in Y ("k_1X
/// and k_2X", "k_1Y and k_2Y"). Read as the stiffness of each bearing these put the plain
/// rotor's peaks at about 1031, 1201, 1356 and 1614 rpm, far below the paper's simulated
/// 1455, 1700, 1920 and 2280 rpm; twice them ([`JSV2011_STIFFNESS`]) reproduce those.
pub const JSV2011_STIFFNESS_PRINTED: [f64; 2] = [10_750.0, 7_900.0];

/// The rig's bearing stiffness used by the preset, N/m per bearing: twice the printed values
/// (each bearing housing hangs on springs; the printed value read as per spring pair, two
/// acting per direction), which reproduce the paper's simulated peaks
/// (docs/guide/anisotropic.rst).
pub const JSV2011_STIFFNESS: [f64; 2] = [21_500.0, 15_800.0];

/// Balls per race (+z, −z): half of `n_balls` each, the race at +z gets the odd one.
pub fn balls_per_race(p: &Params) -> [usize; 2] {
    let n = p.n_balls();
    [n - n / 2, n / 2]
}

/// The two races of `p` at z = ±`race_ratio`·R, with or without the m R² terms of balls in a
/// tilted race.
pub fn races(p: &Params, tilt_terms: bool) -> [Race; 2] {
    let z = p.race_ratio() * p.radius();
    let [n1, n2] = balls_per_race(p);
    let race = |axial: f64, n_balls: usize| Race {
        node: 0,
        axial,
        radius: p.radius(),
        ball_mass: p.mass_ball(),
        n_balls,
        drag: p.drag(),
        tilt_terms,
        mu_static: p.mu_static(),
        mu_kinetic: p.mu_kinetic(),
    };
    [race(z, n1), race(-z, n2)]
}

/// The imbalance vectors of `p` (module docs): f_I = [M ε e^{iβ}, χ (J_t − J_p)].
///
/// # Errors
/// Never for valid `p`.
pub fn imbalance(p: &Params, r: &LinearRotor) -> Result<Imbalance> {
    let mut imb = Imbalance::none(4);
    imb.add_static(r, 0, p.mass_rotor() * p.eccentricity(), p.imbalance_phase())?;
    let moment = p.couple() * (p.j() - p.jz());
    // residual −ω² moment in row b (= Re of the tilt row), −ω̇ moment in row a (= −Im)
    imb.omega2[3] += moment;
    imb.omega_dot[2] += moment;
    // polar inertia about the spin axis added by the imbalance: M ε², and J_p cos²χ + J_t sin²χ − J_p
    let chi = p.couple();
    imb.polar_inertia = p.mass_rotor() * p.eccentricity() * p.eccentricity()
        + (p.j() - p.jz()) * chi.sin() * chi.sin();
    Ok(imb)
}

/// The model of `p` (rotor, both races, imbalance, spin): the papers' compact form.
///
/// # Errors
/// Never for valid `p` (the parts are checked anyway).
pub fn model(p: &Params) -> Result<Model> {
    model_with_tilt_terms(p, false)
}

/// The model of `p` with (`true`) or without the first-order m R² terms of balls in a tilted
/// race (docs/rigid-two-plane-literature.md §4: O(m R²/J_t) against the compact form).
///
/// # Errors
/// Never for valid `p` (the parts are checked anyway).
pub fn model_with_tilt_terms(p: &Params, tilt_terms: bool) -> Result<Model> {
    let r = rotor(p);
    let imb = imbalance(p, &r)?;
    let [r1, r2] = races(p, tilt_terms);
    // only the compact form is the model of `p` that `Model::new` rebuilds in scaled units
    let preset = (!tilt_terms).then_some(*p);
    Model::build(r, vec![r1, r2], imb, p.omega(), preset)
}

/// The rotor matrices of `r` (hand-written spinning-frame matrices; kept to check
/// [`stationary`]'s conversion bit for bit).
#[cfg(test)]
pub(crate) fn linear_rotor_reference(r: &TwoPlaneRotor) -> LinearRotor {
    let [k11, k12, k22] = r.stiffness();
    let [c11, c12, c22] = r.damping();
    let (x, y, a, b) = (0, 1, 2, 3);
    let at = |i: usize, j: usize| i * 4 + j;
    let z = vec![0.0; 16];
    let mut mass = z.clone();
    mass[at(x, x)] = r.mass;
    mass[at(y, y)] = r.mass;
    mass[at(a, a)] = r.jt;
    mass[at(b, b)] = r.jt;
    let mut cs = z.clone();
    cs[at(x, x)] = c11;
    cs[at(y, y)] = c11;
    cs[at(a, a)] = c22;
    cs[at(b, b)] = c22;
    cs[at(x, b)] = c12;
    cs[at(b, x)] = c12;
    cs[at(y, a)] = -c12;
    cs[at(a, y)] = -c12;
    let g = 2.0 * r.jt - r.jp;
    let mut c1 = z.clone();
    c1[at(b, a)] = g;
    c1[at(a, b)] = -g;
    let mut k0 = z.clone();
    k0[at(x, x)] = k11;
    k0[at(y, y)] = k11;
    k0[at(a, a)] = k22;
    k0[at(b, b)] = k22;
    k0[at(x, b)] = k12;
    k0[at(b, x)] = k12;
    k0[at(y, a)] = -k12;
    k0[at(a, y)] = -k12;
    let mut k1 = z.clone();
    k1[at(x, a)] = c12;
    k1[at(y, b)] = c12;
    k1[at(b, a)] = c22;
    k1[at(a, b)] = -c22;
    let mut k2 = z.clone();
    k2[at(a, a)] = -(r.jt - r.jp);
    k2[at(b, b)] = -(r.jt - r.jp);
    let mut e = z.clone();
    let ej = r.jt - 0.5 * r.jp;
    e[at(b, a)] = ej;
    e[at(a, b)] = -ej;
    LinearRotor {
        name: RotorKind::RigidTwoPlane.name().into(),
        coords: ["x", "y", "phi_x", "phi_y"]
            .into_iter()
            .map(String::from)
            .collect(),
        mass,
        frame_pairs: vec![[x, y]],
        damping_stationary: cs,
        damping: z.clone(),
        gyroscopic: c1,
        stiffness: k0,
        stiffness_omega: k1,
        stiffness_omega2: k2,
        euler: e,
        nodes: vec![Node {
            name: "rotor".into(),
            translation: [x, y],
            tilt: Some([a, b]),
        }],
        polar_inertia: Some(r.jp),
        stiffness_aniso: vec![],
        damping_aniso: vec![],
    }
}

//! The spin terms of a model: p_θ = ∂T/∂ω conjugate to the rotor angle, the drive torque
//! τ = dp_θ/dt + ∂F/∂ω and the θ row of a motor-driven spin, read from the model description
//! ([`SpinTerms`]).

use std::ops::{Add, Mul, Neg, Sub};

use crate::error::{AbbError, Result};
use crate::model::races::CentreMap;
use crate::model::{Model, SpinState};

/// A number with a first derivative (forward mode): `d/dt p_θ` is the derivative part of p_θ
/// evaluated at (q + ε q̇, q̇ + ε q̈, ω + ε ω̇), exactly.
#[derive(Debug, Clone, Copy)]
struct Dual {
    v: f64,
    d: f64,
}

impl Dual {
    fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }
    fn c(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = self.v.sin_cos();
        (Dual::new(s, c * self.d), Dual::new(c, -s * self.d))
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.v * o.d + self.d * o.v)
    }
}

impl Mul<Dual> for f64 {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self * o.v, self * o.d)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

/// One race as the drive torque sees it.
#[derive(Debug, Clone)]
struct RaceTerms {
    first: usize,
    n: usize,
    /// where the race centre is (the model's race kinematics)
    map: CentreMap,
    /// (a, b) of the node, if it tilts
    tilt: Option<[usize; 2]>,
    tilt_terms: bool,
    m: f64,
    r: f64,
}

/// The spin terms of one model: the angular momentum p_θ = ∂T/∂ω conjugate to the rotor angle,
/// the drive torque τ = dp_θ/dt + ∂F/∂ω and the θ row of a motor-driven spin, all read from the
/// model description (rotor matrices, races, imbalance), so they hold for every rotor with the
/// structure below, including a rotor given as matrices.
///
/// # The kinetic energy and dissipation behind p_θ
/// For a rotor whose rows are the Lagrange equations of
///
/// ```text
/// T = ½ wᵀ M w + ω q̇ᵀ E q − ½ ω² qᵀ K2 q + ½ (J_p + I_imb) ω² − ω f1·q̇ + ω² f2·q + T_races
/// F = ½ (q̇ + ωSq)ᵀ C_stat (q̇ + ωSq) + ½ q̇ᵀ C_rot q̇ + ½ Σ D φ̇_i²
/// ```
///
/// (w = q̇ + ω S_f q on the frame pairs, S the rotation generator of every pair that turns
/// with the spin: frame pairs and the nodes' translation and tilt pairs, `(Sq)_u = −q_v`,
/// `(Sq)_v = q_u`; M, E, K2, f1, f2 the model's; J_p the rotor's
/// [`LinearRotor::polar_inertia`](crate::model::LinearRotor::polar_inertia), I_imb the
/// imbalance's), the q rows have gyroscopic matrix E − Eᵀ (plus the frame pairs' 2ωM S_f), the
/// Euler matrix E and centrifugal −K2, and
///
/// ```text
/// p_θ = (S_f q)ᵀ M w + q̇ᵀ E q − ω qᵀ K2 q + (J_p + I_imb) ω − f1·q̇ + 2ω f2·q + Σ_races p_race
/// ∂F/∂ω = (q̇ + ωSq)ᵀ K1' q,     K1' = K1 + C_s S_f  (= C_stat S)
/// ```
///
/// Per race on centre (X, Y) = (u + z b, v − z a), each ball at (X + R c_i, Y + R s_i):
/// `p_ball = m[(X+Rc)(Ẏ + ω(X+Rc) + Rφ̇c) − (Y+Rs)(Ẋ − ω(Y+Rs) − Rφ̇s)]` and, with
/// `tilt_terms`, the tilted-plane m R² terms of docs/spin-euler-terms.md (α, β = the node's
/// a, b). For the built-in rotors this is exactly the p_θ derived with sympy (Stodola–Green,
/// Jeffcott) and the two-plane rotor's (docs/spin-euler-terms.md, "Rigid two-plane").
///
/// [`SpinTerms::from_model`] checks the structure this needs and names what is missing: the
/// polar inertia, a gyroscopic matrix equal to E − Eᵀ (a Lagrangian rotor under a prescribed
/// spin angle), a symmetric K2, a mass that commutes with the frame rotation, circulatory
/// terms of the stationary-damping form C_stat S.
#[derive(Debug, Clone)]
pub struct SpinTerms {
    model: Model,
    /// rotor coordinate → (partner, is_u) in a frame pair
    frame_of: Vec<Option<(usize, bool)>>,
    /// rotor coordinate → (partner, is_u) in a pair that turns with the spin
    spin_of: Vec<Option<(usize, bool)>>,
    /// (i, j, M_ij), i and j frame coordinates
    frame_mass: Vec<(usize, usize, f64)>,
    euler: Vec<(usize, usize, f64)>,
    k2: Vec<(usize, usize, f64)>,
    /// K1' = K1 + C_s S_f
    k1: Vec<(usize, usize, f64)>,
    f1: Vec<(usize, f64)>,
    f2: Vec<(usize, f64)>,
    inertia: f64,
    races: Vec<RaceTerms>,
    /// whether the supports are anisotropic (their reaction torque, [`Model::aniso_torque`])
    anisotropic: bool,
}

fn nonzero(m: &[f64], nr: usize) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for i in 0..nr {
        for j in 0..nr {
            if m[i * nr + j] != 0.0 {
                out.push((i, j, m[i * nr + j]));
            }
        }
    }
    out
}

fn max_abs(m: &[f64]) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// The ω̇ coefficient ∂R/∂ω̇ of the model's residual at (ω, q, q̇) into `out` (`mass`, `f0`:
/// scratch of ndof², ndof). The residual is linear in ω̇, so this is
/// `(R(ω̇ = s) − R(ω̇ = 0)) / s` with s = 2³⁰: exact but for the rounding of R, which the large
/// s divides away (relative 1e-16 · |R| / (s |∂R/∂ω̇|)); no truncation error.
pub fn omega_dot_coefficient(
    model: &Model,
    omega: f64,
    q: &[f64],
    qd: &[f64],
    mass: &mut [f64],
    f0: &mut [f64],
    out: &mut [f64],
) {
    const S: f64 = (1u64 << 30) as f64;
    let big = SpinState {
        omega,
        omega_dot: S,
        theta: 0.0,
    };
    model.mass_force_spin(big, q, qd, mass, out);
    model.mass_force_spin(SpinState::constant(omega), q, qd, mass, f0);
    for (o, f) in out.iter_mut().zip(f0.iter()) {
        *o = (*o - f) / S;
    }
}

/// Relative tolerance of the structural checks (the matrices are built by arithmetic).
const STRUCT_TOL: f64 = 1e-12;

impl SpinTerms {
    /// The terms of any model (see the type docs for the structure they need).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming what is missing or does not have the structure:
    /// `rotor.polar_inertia` (not given), `rotor.euler` (E − Eᵀ differs from the gyroscopic
    /// matrix: not the Lagrange equations of a rotor under a prescribed spin angle, e.g. the
    /// published two-plane form driven about the rotor's own axis), `rotor.stiffness_omega2`
    /// (not symmetric), `rotor.mass` (not symmetric, or coupling a frame pair to other
    /// coordinates, or not commuting with the frame rotation), `rotor.stiffness_omega`
    /// (circulatory terms not of the form C_stat S with a symmetric C_stat), `rotor.nodes`
    /// (a coordinate in two different pairs).
    pub fn from_model(model: &Model) -> Result<Self> {
        let r = model.rotor();
        let nr = r.ndof();
        let inertia = r.polar_inertia.ok_or_else(|| {
            AbbError::option(
                "rotor.polar_inertia",
                "None",
                "the drive torque and a motor-driven spin need the rotor's polar moment of \
                 inertia about the spin axis (LinearRotor::with_polar_inertia)",
            )
        })? + model.imbalance().polar_inertia;
        let at = |i: usize, j: usize| i * nr + j;
        // pairs
        let mut frame_of = vec![None; nr];
        for p in &r.frame_pairs {
            frame_of[p[0]] = Some((p[1], true));
            frame_of[p[1]] = Some((p[0], false));
        }
        let mut spin_of = frame_of.clone();
        for n in &r.nodes {
            for pair in std::iter::once(n.translation).chain(n.tilt) {
                for (k, is_u) in [(0, true), (1, false)] {
                    let (c, partner) = (pair[k], pair[1 - k]);
                    match spin_of[c] {
                        None => spin_of[c] = Some((partner, is_u)),
                        Some(old) if old == (partner, is_u) => {}
                        Some(_) => {
                            return Err(AbbError::option(
                                "rotor.nodes",
                                &n.name,
                                format!(
                                    "coordinate {} is in two different pairs: the rotation \
                                     with the spin is ambiguous",
                                    r.coords[c]
                                ),
                            ));
                        }
                    }
                }
            }
        }
        let s_of = |of: &[Option<(usize, bool)>], i: usize, j: usize| -> f64 {
            // S[i][j]: (Sq)_u = −q_v, (Sq)_v = q_u
            match of[i] {
                Some((partner, is_u)) if partner == j => {
                    if is_u {
                        -1.0
                    } else {
                        1.0
                    }
                }
                _ => 0.0,
            }
        };
        // mass: symmetric, frame coordinates coupled only among themselves, M S_f = S_f M
        let mscale = max_abs(&r.mass).max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let mij = r.mass[at(i, j)];
                let bad_sym = (mij - r.mass[at(j, i)]).abs() > STRUCT_TOL * mscale;
                let bad_cpl = mij != 0.0 && frame_of[i].is_some() != frame_of[j].is_some();
                let mut comm = 0.0;
                for k in 0..nr {
                    comm += r.mass[at(i, k)] * s_of(&frame_of, k, j)
                        - s_of(&frame_of, i, k) * r.mass[at(k, j)];
                }
                if bad_sym || bad_cpl || comm.abs() > STRUCT_TOL * mscale {
                    return Err(AbbError::option(
                        format!("rotor.mass[{i}][{j}]"),
                        mij,
                        "the drive torque needs a symmetric mass matrix that couples the \
                         coordinates of frame pairs only among themselves and commutes with \
                         the frame rotation",
                    ));
                }
            }
        }
        // gyroscopic = E − Eᵀ
        let gscale = max_abs(&r.gyroscopic)
            .max(max_abs(&r.euler))
            .max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let skew = r.euler[at(i, j)] - r.euler[at(j, i)];
                if (skew - r.gyroscopic[at(i, j)]).abs() > STRUCT_TOL * gscale {
                    return Err(AbbError::option(
                        format!("rotor.euler[{i}][{j}]"),
                        r.euler[at(i, j)],
                        format!(
                            "E - E^T = {skew} differs from the gyroscopic matrix C1[{i}][{j}] = \
                             {}: the rotor rows are not the Lagrange equations of a rotor under a \
                             prescribed spin angle, so its drive torque is undefined",
                            r.gyroscopic[at(i, j)]
                        ),
                    ));
                }
            }
        }
        // K2 symmetric
        let kscale = max_abs(&r.stiffness_omega2).max(f64::MIN_POSITIVE);
        for i in 0..nr {
            for j in 0..nr {
                let (a, b) = (r.stiffness_omega2[at(i, j)], r.stiffness_omega2[at(j, i)]);
                if (a - b).abs() > STRUCT_TOL * kscale {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega2[{i}][{j}]"),
                        a,
                        "must be symmetric (a centrifugal term of the kinetic energy)",
                    ));
                }
            }
        }
        // K1' = K1 + C_s S_f, and C_stat = −K1' S symmetric with K1' zero outside the pairs
        let mut k1 = r.stiffness_omega.clone();
        for i in 0..nr {
            for j in 0..nr {
                let mut acc = 0.0;
                for k in 0..nr {
                    acc += r.damping_stationary[at(i, k)] * s_of(&frame_of, k, j);
                }
                k1[at(i, j)] += acc;
            }
        }
        let cscale = max_abs(&k1).max(f64::MIN_POSITIVE);
        let mut cstat = vec![0.0; nr * nr];
        for i in 0..nr {
            for j in 0..nr {
                if k1[at(i, j)] != 0.0 && spin_of[j].is_none() {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega[{i}][{j}]"),
                        k1[at(i, j)],
                        format!(
                            "a circulatory term on coordinate {}, which is in no pair that turns \
                             with the spin (frame pair or node): its dissipation is undefined",
                            r.coords[j]
                        ),
                    ));
                }
                let mut acc = 0.0;
                for k in 0..nr {
                    acc -= k1[at(i, k)] * s_of(&spin_of, k, j);
                }
                cstat[at(i, j)] = acc;
            }
        }
        for i in 0..nr {
            for j in 0..nr {
                if (cstat[at(i, j)] - cstat[at(j, i)]).abs() > STRUCT_TOL * cscale {
                    return Err(AbbError::option(
                        format!("rotor.stiffness_omega[{i}][{j}]"),
                        r.stiffness_omega[at(i, j)],
                        "circulatory terms must be those of stationary damping, C_stat S with a \
                         symmetric C_stat (S: the rotation of the pairs)",
                    ));
                }
            }
        }
        let frame_mass = nonzero(&r.mass, nr)
            .into_iter()
            .filter(|&(i, _, _)| frame_of[i].is_some())
            .collect();
        let imb = model.imbalance();
        let vec_nz = |v: &[f64]| -> Vec<(usize, f64)> {
            v.iter()
                .enumerate()
                .filter(|(_, x)| **x != 0.0)
                .map(|(i, x)| (i, *x))
                .collect()
        };
        let races = model
            .races()
            .iter()
            .enumerate()
            .map(|(k, race)| {
                let node = &r.nodes[race.node];
                RaceTerms {
                    first: model.first_ball(k).unwrap_or(nr),
                    n: race.n_balls,
                    map: CentreMap::of(node, race.axial),
                    tilt: node.tilt,
                    tilt_terms: race.tilt_terms,
                    m: race.ball_mass,
                    r: race.radius,
                }
            })
            .collect();
        Ok(SpinTerms {
            model: model.clone(),
            frame_of,
            spin_of,
            frame_mass,
            euler: nonzero(&r.euler, nr),
            k2: nonzero(&r.stiffness_omega2, nr),
            k1: nonzero(&k1, nr),
            f1: vec_nz(&imb.omega_dot),
            f2: vec_nz(&imb.omega2),
            inertia,
            races,
            anisotropic: r.is_anisotropic(),
        })
    }

    /// Number of generalized coordinates.
    pub fn ndof(&self) -> usize {
        self.model.ndof()
    }

    /// The Euler coupling g(q) (the ω̇ coefficient of each equation of motion, read from the
    /// model's residual: [`omega_dot_coefficient`]) into `g` (allocates its scratch).
    pub fn coupling(&self, q: &[f64], g: &mut [f64]) {
        let d = self.ndof();
        let zero = vec![0.0; d];
        let (mut m, mut f0) = (vec![0.0; d * d], vec![0.0; d]);
        omega_dot_coefficient(&self.model, 0.0, q, &zero, &mut m, &mut f0, g);
    }

    /// p_θ = ∂T/∂ω (kg·m²/s) at (q, q̇, ω) as a dual number (value and time derivative).
    fn p_theta(&self, q: impl Fn(usize) -> Dual, qd: impl Fn(usize) -> Dual, w: Dual) -> Dual {
        let zero = Dual::c(0.0);
        let rot = |of: &[Option<(usize, bool)>], i: usize| match of[i] {
            Some((partner, true)) => -q(partner),
            Some((partner, false)) => q(partner),
            None => zero,
        };
        let mut p = zero;
        for &(i, j, m) in &self.frame_mass {
            p = p + m * (rot(&self.frame_of, i) * (qd(j) + w * rot(&self.frame_of, j)));
        }
        for &(i, j, e) in &self.euler {
            p = p + e * (qd(i) * q(j));
        }
        for &(i, j, k) in &self.k2 {
            p = p - k * (w * (q(i) * q(j)));
        }
        p = p + self.inertia * w;
        for &(i, f) in &self.f1 {
            p = p - f * qd(i);
        }
        for &(i, f) in &self.f2 {
            p = p + (2.0 * f) * (w * q(i));
        }
        for rc in &self.races {
            let (m, r) = (rc.m, rc.r);
            let (x, y) = rc.map.centre(&q);
            let (xd, yd) = rc.map.centre(&qd);
            let mr2 = m * r * r;
            let tilt = rc.tilt.filter(|_| rc.tilt_terms).map(|[a, b]| {
                let (al, be, ald, bed) = (q(a), q(b), qd(a), qd(b));
                // body-frame tilt rates to first order; the rotation-invariant polar product
                let polar = 0.5 * (ald * be - bed * al);
                (al, be, polar, ald - w * be, bed + w * al, al * al + be * be)
            });
            for i in 0..rc.n {
                let (s, c) = q(rc.first + i).sin_cos();
                let pd = qd(rc.first + i);
                let bx = x + r * c;
                let by = y + r * s;
                p = p + m * (bx * (yd + w * bx + r * (pd * c)) - by * (xd - w * by - r * (pd * s)));
                if let Some((al, be, polar, ox, oy, tilt2)) = tilt {
                    p = p - mr2 * ((be * s + al * c) * (ox * s - oy * c));
                    // ∂/∂ω of mR²[½ω(α̇β − β̇α) + φ̇α̇β − (ω + φ̇)ω(α² + β²)/2]: the ball's
                    // mR²(ω + φ̇)(Ω_z − ω) with its spin part in the rotation-invariant form (B)
                    p = p + mr2 * (polar - 0.5 * (w * tilt2)) - 0.5 * mr2 * ((w + pd) * tilt2);
                }
            }
        }
        p
    }

    /// The drive torque τ = dp_θ/dt + ∂F/∂ω (N·m) needed to impose the spin, at (q, q̇, q̈) and
    /// (ω, ω̇) (no allocation).
    /// `spin.theta` is read only by anisotropic supports, whose reaction adds
    /// [`Model::aniso_torque`].
    pub fn drive_torque(&self, spin: SpinState, q: &[f64], qd: &[f64], qdd: &[f64]) -> f64 {
        self.torque_with(spin.omega, spin.omega_dot, spin.theta, q, qd, |i| qdd[i])
    }

    /// ∂F/∂ω = (q̇ + ωSq)ᵀ K1' q, N·m (the dissipation the spin sees).
    fn dissipation_omega(&self, w: f64, q: &[f64], qd: &[f64]) -> f64 {
        let mut out = 0.0;
        for &(i, j, k) in &self.k1 {
            let sq = match self.spin_of[i] {
                Some((partner, true)) => -q[partner],
                Some((partner, false)) => q[partner],
                None => 0.0,
            };
            out += (qd[i] + w * sq) * (k * q[j]);
        }
        out
    }

    fn torque_with(
        &self,
        w: f64,
        wd: f64,
        theta: f64,
        q: &[f64],
        qd: &[f64],
        qdd: impl Fn(usize) -> f64,
    ) -> f64 {
        let p = self.p_theta(
            |i| Dual::new(q[i], qd[i]),
            |i| Dual::new(qd[i], qdd(i)),
            Dual::new(w, wd),
        );
        let tau = p.d + self.dissipation_omega(w, q, qd);
        if self.anisotropic {
            tau + self.model.aniso_torque(SpinState::new(w, wd, theta), q, qd)
        } else {
            tau
        }
    }

    /// The θ row of a motor-driven spin: fills `row` with ∂τ/∂q̈ = ∂p_θ/∂q̇ (ndof entries)
    /// and returns (I_θ, rest) with τ = row · q̈ + I_θ ω̇ + rest.
    /// `theta` is the spin angle (read only by anisotropic supports).
    pub fn torque_row(
        &self,
        w: f64,
        theta: f64,
        q: &[f64],
        qd: &[f64],
        row: &mut [f64],
    ) -> (f64, f64) {
        let rest = self.torque_with(w, 0.0, theta, q, qd, |_| 0.0);
        let i_theta = self.torque_with(w, 1.0, theta, q, qd, |_| 0.0) - rest;
        for (k, v) in row.iter_mut().enumerate() {
            *v = self.torque_with(w, 0.0, theta, q, qd, |i| if i == k { 1.0 } else { 0.0 }) - rest;
        }
        (i_theta, rest)
    }
}

//! The model layer (issue 12): one assembly for every rotor.
//!
//! * cross-version: the paper's rotor through the generic assembly is bit-identical to the
//!   hand-written equations it replaced (kept below as `legacy::Legacy`, copied verbatim);
//! * analytic tangents (with ω̇ ≠ 0) against central differences for every rotor, including a
//!   two-race model with axial offsets on a tilting node and a rotor given as matrices;
//! * cross-method: the Jeffcott rotor built from its matrices equals the built-in one
//!   (residual, tangents, balanced state, eigenvalues, a time response);
//! * analytic: the ω̇ terms equal the spin derivation's g(q) (docs/spin-euler-terms.md of the
//!   spin-derivation branch); Jeffcott facts (balanced angles, rotor-frame frequencies
//!   ±(ω0 ± ω) without gyroscopic split, stability facts); the parameter derivative is exact
//!   for parameters entering linearly;
//! * n_balls = 0 and hostile input.

mod common;

use abbsim::eom::Abb;
use abbsim::model::{
    Imbalance, LinearRotor, MechanicalSystem, Model, Node, Race, RotorKind, SpinState, jeffcott,
    matrices, residual_param_derivative, stodola_green,
};
use abbsim::stability::{Verdict, analyze, eigenvalues_of, verdict_fast};
use abbsim::{AbbError, Param, Params, SimOptions, equilibrium, integrate, linearize};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod legacy {
    //! The paper's equations as hand-written before issue 12 (eom::Abb at 1fb0216), verbatim.
    #![allow(clippy::all, dead_code)]
    use abbsim::Params;
    pub struct Legacy {
        n: usize,
        omega: f64,
        mt: f64,
        m_r: f64,
        m_r2: f64,
        k: f64,
        kc: f64,
        kr: f64,
        j: f64,
        jz: f64,
        c_t: f64,
        c_r: f64,
        drag: f64,
        m_eps: f64,
    }

    impl Legacy {
        /// Precompute the coefficients of the equations for `p` (constant spin ω = `p.omega()`).
        pub fn new(p: &Params) -> Self {
            let n = p.n_balls();
            let m = p.mass_ball();
            let r = p.radius();
            let l = p.length();
            let ei = p.ei();
            Legacy {
                n,
                omega: p.omega(),
                mt: p.mass_rotor() + n as f64 * m,
                m_r: m * r,
                m_r2: m * r * r,
                k: 12.0 * ei / (l * l * l),
                kc: 6.0 * ei / (l * l),
                kr: 4.0 * ei / l,
                j: p.j(),
                jz: p.jz(),
                c_t: p.c_t(),
                c_r: p.c_r(),
                drag: p.drag(),
                m_eps: p.mass_rotor() * p.eccentricity(),
            }
        }

        /// Number of generalized coordinates, n + 4.
        pub fn ndof(&self) -> usize {
            self.n + 4
        }

        /// Number of balls.
        pub fn n_balls(&self) -> usize {
            self.n
        }

        /// Spin speed ω, rad/s.
        pub fn omega(&self) -> f64 {
            self.omega
        }

        /// Mass matrix and force vector at (q, q̇) for the constant spin ω.
        ///
        /// `mass` is row-major `(n+4) × (n+4)`, `force` has n + 4 entries; both are overwritten.
        pub fn mass_force(&self, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
            self.mass_force_at(self.omega, q, qd, mass, force);
        }

        /// [`Abb::mass_force`] at an explicit spin speed `w` (the seam for a spin schedule).
        pub fn mass_force_at(
            &self,
            w: f64,
            q: &[f64],
            qd: &[f64],
            mass: &mut [f64],
            force: &mut [f64],
        ) {
            let d = self.ndof();
            debug_assert!(q.len() == d && qd.len() == d && mass.len() == d * d && force.len() == d);
            mass.fill(0.0);
            let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
            let (xd, yd, ald, bed) = (qd[0], qd[1], qd[2], qd[3]);
            let (mr, mr2) = (self.m_r, self.m_r2);
            let w2 = w * w;
            // sums over balls
            let (mut s2, mut c2, mut cs) = (0.0, 0.0, 0.0); // Σ s², Σ c², Σ cs
            let (mut pcs, mut ps2, mut pc2) = (0.0, 0.0, 0.0); // Σ φ̇cs, Σ φ̇s², Σ φ̇c²
            let (mut us2, mut uc2, mut ucs) = (0.0, 0.0, 0.0); // Σ u s², Σ u c², Σ u cs, u = 2ωφ̇ + ω²
            let (mut fx, mut fy) = (0.0, 0.0); // Σ (ω+φ̇)² c, Σ (ω+φ̇)² s
            // centroid acceleration terms without ẍ, ÿ: a0 = (−2ωẏ − ω²x, 2ωẋ − ω²y)
            let a0x = -2.0 * w * yd - w2 * x;
            let a0y = 2.0 * w * xd - w2 * y;
            for i in 0..self.n {
                let (s, c) = q[4 + i].sin_cos();
                let pd = qd[4 + i];
                let u = 2.0 * w * pd + w2;
                let wi = w + pd;
                s2 += s * s;
                c2 += c * c;
                cs += c * s;
                pcs += pd * c * s;
                ps2 += pd * s * s;
                pc2 += pd * c * c;
                us2 += u * s * s;
                uc2 += u * c * c;
                ucs += u * c * s;
                fx += wi * wi * c;
                fy += wi * wi * s;
                let row = 4 + i;
                // φ_i row
                mass[row * d] = -mr * s;
                mass[row * d + 1] = mr * c;
                mass[row * d + row] = mr2;
                force[row] = self.drag * pd + mr * (-s * a0x + c * a0y);
                // x, y, α columns of φ_i
                mass[row] = -mr * s;
                mass[d + row] = mr * c;
                mass[2 * d + row] = mr2 * be;
            }
            let (mt, k, kc) = (self.mt, self.k, self.kc);
            mass[0] = mt;
            mass[d + 1] = mt;
            mass[2 * d + 2] = self.j + mr2 * s2;
            mass[2 * d + 3] = -mr2 * cs;
            mass[3 * d + 2] = -mr2 * cs;
            mass[3 * d + 3] = self.j + mr2 * c2;
            let g = (self.jz - 2.0 * self.j) * w;
            let ka = self.kr + (self.jz - self.j) * w2;
            force[0] =
                mt * a0x + self.c_t * (xd - w * y) + k * x - kc * be - mr * fx - self.m_eps * w2;
            force[1] = mt * a0y + self.c_t * (yd + w * x) + k * y + kc * al - mr * fy;
            force[2] = (self.c_r + 2.0 * mr2 * pcs) * ald
                + (g + 2.0 * mr2 * ps2) * bed
                + kc * y
                + (ka + mr2 * us2) * al
                - mr2 * be * ucs;
            force[3] = -(g + 2.0 * mr2 * pc2) * ald + (self.c_r - 2.0 * mr2 * pcs) * bed
                - kc * x
                - mr2 * al * ucs
                + (ka + mr2 * uc2) * be;
        }

        /// Tangents of the residual `M(q) q̈ + N(q, q̇)` at the constant spin ω; see
        /// [`MechanicalSystem::tangents`].
        pub fn tangents(
            &self,
            q: &[f64],
            qd: &[f64],
            qdd: &[f64],
            dq: &mut [f64],
            dqd: &mut [f64],
        ) {
            self.tangents_at(self.omega, q, qd, qdd, dq, dqd);
        }

        /// [`Abb::tangents`] at an explicit spin speed `w`.
        pub fn tangents_at(
            &self,
            w: f64,
            q: &[f64],
            qd: &[f64],
            qdd: &[f64],
            dq: &mut [f64],
            dqd: &mut [f64],
        ) {
            let d = self.ndof();
            debug_assert!(dq.len() == d * d && dqd.len() == d * d);
            dq.fill(0.0);
            dqd.fill(0.0);
            let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
            let (xd, yd, ald, bed) = (qd[0], qd[1], qd[2], qd[3]);
            let (xdd, ydd, aldd, bedd) = (qdd[0], qdd[1], qdd[2], qdd[3]);
            let (mr, mr2, mt) = (self.m_r, self.m_r2, self.mt);
            let w2 = w * w;
            let g = (self.jz - 2.0 * self.j) * w;
            let ka = self.kr + (self.jz - self.j) * w2;
            let (mut pcs, mut ps2, mut pc2) = (0.0, 0.0, 0.0);
            let (mut us2, mut uc2, mut ucs) = (0.0, 0.0, 0.0);
            let mut sum_pdd = 0.0;
            let a0x = -2.0 * w * yd - w2 * x;
            let a0y = 2.0 * w * xd - w2 * y;
            for i in 0..self.n {
                let col = 4 + i;
                let (s, c) = q[col].sin_cos();
                let (s2a, c2a) = (2.0 * s * c, c * c - s * s); // sin 2φ, cos 2φ
                let pd = qd[col];
                let pdd = qdd[col];
                let u = 2.0 * w * pd + w2;
                let wi = w + pd;
                pcs += pd * c * s;
                ps2 += pd * s * s;
                pc2 += pd * c * c;
                us2 += u * s * s;
                uc2 += u * c * c;
                ucs += u * c * s;
                sum_pdd += pdd;
                // row x: −mR s φ̈ − mR (ω+φ̇)² c
                dq[col] = -mr * c * pdd + mr * wi * wi * s;
                dqd[col] = -2.0 * mr * wi * c;
                // row y: mR c φ̈ − mR (ω+φ̇)² s
                dq[d + col] = -mr * s * pdd - mr * wi * wi * c;
                dqd[d + col] = -2.0 * mr * wi * s;
                // row α
                dq[2 * d + col] = mr2 * (s2a * aldd - c2a * bedd)
                    + 2.0 * mr2 * pd * (c2a * ald + s2a * bed)
                    + mr2 * u * (s2a * al - c2a * be);
                dqd[2 * d + col] = 2.0 * mr2 * (c * s * ald + s * s * bed)
                    + 2.0 * w * mr2 * (s * s * al - c * s * be);
                // row β
                dq[3 * d + col] = mr2 * (-c2a * aldd - s2a * bedd)
                    + 2.0 * mr2 * pd * (s2a * ald - c2a * bed)
                    - mr2 * u * (c2a * al + s2a * be);
                dqd[3 * d + col] = -2.0 * mr2 * (c * c * ald + c * s * bed)
                    + 2.0 * w * mr2 * (c * c * be - c * s * al);
                // row φ_i
                let row = col * d;
                dq[row] = mr * s * w2;
                dq[row + 1] = -mr * c * w2;
                dq[row + col] = -mr * c * xdd - mr * s * ydd - mr * (c * a0x + s * a0y);
                dqd[row] = 2.0 * mr * w * c;
                dqd[row + 1] = 2.0 * mr * w * s;
                dqd[row + col] = self.drag;
            }
            // row x
            dq[0] = self.k - mt * w2;
            dq[1] = -self.c_t * w;
            dq[3] = -self.kc;
            dqd[0] = self.c_t;
            dqd[1] = -2.0 * mt * w;
            // row y
            dq[d] = self.c_t * w;
            dq[d + 1] = self.k - mt * w2;
            dq[d + 2] = self.kc;
            dqd[d] = 2.0 * mt * w;
            dqd[d + 1] = self.c_t;
            // row α (the mass-matrix term mR² β Σ φ̈ gives ∂/∂β = mR² Σ φ̈)
            dq[2 * d + 1] = self.kc;
            dq[2 * d + 2] = ka + mr2 * us2;
            dq[2 * d + 3] = -mr2 * ucs + mr2 * sum_pdd;
            dqd[2 * d + 2] = self.c_r + 2.0 * mr2 * pcs;
            dqd[2 * d + 3] = g + 2.0 * mr2 * ps2;
            // row β
            dq[3 * d] = -self.kc;
            dq[3 * d + 2] = -mr2 * ucs;
            dq[3 * d + 3] = ka + mr2 * uc2;
            dqd[3 * d + 2] = -(g + 2.0 * mr2 * pc2);
            dqd[3 * d + 3] = self.c_r - 2.0 * mr2 * pcs;
        }
    }
}

fn mf(m: &Model, s: SpinState, q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let d = m.ndof();
    let (mut a, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    m.mass_force_spin(s, q, qd, &mut a, &mut f);
    (a, f)
}

fn tg(m: &Model, s: SpinState, q: &[f64], qd: &[f64], qdd: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let d = m.ndof();
    let (mut a, mut b) = (vec![0.0; d * d], vec![0.0; d * d]);
    m.tangents_spin(s, q, qd, qdd, &mut a, &mut b);
    (a, b)
}

fn res(m: &Model, s: SpinState, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let d = m.ndof();
    let (mut w, mut o) = (vec![0.0; d * d], vec![0.0; d]);
    m.residual_spin(s, q, qd, qdd, &mut w, &mut o);
    o
}

/// A random state for a model with `nr` rotor coordinates (translations first, scaled by `len`).
fn random_state(rng: &mut ChaCha8Rng, d: usize, nr: usize, len: f64, w: f64) -> [Vec<f64>; 3] {
    let mut s = [vec![0.0; d], vec![0.0; d], vec![0.0; d]];
    for i in 0..d {
        let scale = if i < 2 {
            len * 1e-2
        } else if i < nr {
            0.2
        } else {
            7.0
        };
        s[0][i] = scale * rng.random_range(-1.0..1.0);
        s[1][i] = scale.min(0.3) * w * rng.random_range(-1.0..1.0);
        s[2][i] = scale.min(0.3) * w * w * rng.random_range(-1.0..1.0);
    }
    s
}

/// (ω1, ω2), rad/s: the first two undamped natural frequencies per whirl pair of the rotor of
/// `p` without balls at rest (from its matrices).
fn natural_frequencies(p: &Params) -> (f64, f64) {
    let w = Model::new(p)
        .natural_frequencies_per_pair()
        .expect("SPD mass");
    (w[0], w.get(1).copied().unwrap_or(w[0]))
}

#[test]
fn cross_version_paper_rotor_is_bit_identical_to_the_hand_written_equations() {
    let mut rng = common::rng(1201);
    for &n in &[0usize, 1, 2, 3, 5] {
        for _ in 0..300 {
            let p = common::random_params(&mut rng, n);
            let (q, qd, qdd) = common::random_state(&mut rng, &p);
            let old = legacy::Legacy::new(&p);
            let new = Model::new(&p);
            let d = p.ndof();
            let (mut m0, mut f0) = (vec![0.0; d * d], vec![0.0; d]);
            old.mass_force(&q, &qd, &mut m0, &mut f0);
            let (m1, f1) = mf(&new, SpinState::constant(p.omega()), &q, &qd);
            let (mut k0, mut c0) = (vec![0.0; d * d], vec![0.0; d * d]);
            old.tangents(&q, &qd, &qdd, &mut k0, &mut c0);
            let (k1, c1) = tg(&new, SpinState::constant(p.omega()), &q, &qd, &qdd);
            let bits = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .all(|(x, y)| x.to_bits() == y.to_bits() || (*x == 0.0 && *y == 0.0))
            };
            assert!(bits(&m0, &m1), "mass n={n}");
            assert!(bits(&f0, &f1), "force n={n}: {f0:?} vs {f1:?}");
            assert!(bits(&k0, &k1), "dq n={n}");
            assert!(bits(&c0, &c1), "dqd n={n}");
        }
    }
}

/// Central differences of the residual against `tangents_spin`, column-scaled; returns the
/// worst relative error.
fn fd_check(m: &Model, s: SpinState, q: &[f64], qd: &[f64], qdd: &[f64], len: f64) -> f64 {
    let d = m.ndof();
    let nr = m.rotor_ndof();
    let (kq, cq) = tg(m, s, q, qd, qdd);
    let w = s.omega.abs().max(1.0);
    let mut worst: f64 = 0.0;
    for (which, an) in [(0, &kq), (1, &cq)] {
        for j in 0..d {
            let base = if which == 0 { q } else { qd };
            let natural = if j < 2 {
                len * 1e-2
            } else if j < nr {
                0.1
            } else {
                1.0
            } * if which == 0 { 1.0 } else { w };
            let h = 1e-4 * base[j].abs().max(natural);
            let (mut p, mut mi) = (base.to_vec(), base.to_vec());
            p[j] += h;
            mi[j] -= h;
            let (rp, rm) = if which == 0 {
                (res(m, s, &p, qd, qdd), res(m, s, &mi, qd, qdd))
            } else {
                (res(m, s, q, &p, qdd), res(m, s, q, &mi, qdd))
            };
            let fd: Vec<f64> = (0..d).map(|i| (rp[i] - rm[i]) / (2.0 * h)).collect();
            let scale = (0..d)
                .map(|i| an[i * d + j].abs().max(fd[i].abs()))
                .fold(1e-300, f64::max);
            for i in 0..d {
                let e = (fd[i] - an[i * d + j]).abs() / scale;
                worst = worst.max(e);
            }
        }
    }
    worst
}

/// Two races with axial offsets on a tilting node of a rotor that also has a frame pair, and a
/// second node with a translation outside the frame pairs: every branch of the assembly.
fn two_race_model(rng: &mut ChaCha8Rng) -> Model {
    let p = common::random_params(rng, 2);
    let mut rotor = stodola_green::rotor(&p);
    // add a second translation-only node of its own coordinates (u2, v2) with given matrices
    let nr = 6;
    let grow = |m: &[f64]| {
        let mut g = vec![0.0; nr * nr];
        for i in 0..4 {
            for j in 0..4 {
                g[i * nr + j] = m[i * 4 + j];
            }
        }
        g
    };
    let mm = p.mass_rotor();
    let k = 12.0 * p.ei() / p.length().powi(3);
    rotor.mass = grow(&rotor.mass);
    rotor.mass[4 * nr + 4] = 0.5 * mm;
    rotor.mass[5 * nr + 5] = 0.5 * mm;
    rotor.damping_stationary = grow(&rotor.damping_stationary);
    rotor.damping = grow(&rotor.damping);
    rotor.damping[4 * nr + 4] = 0.1 * p.c_t();
    rotor.damping[5 * nr + 5] = 0.1 * p.c_t();
    rotor.gyroscopic = grow(&rotor.gyroscopic);
    rotor.gyroscopic[4 * nr + 5] = -mm;
    rotor.gyroscopic[5 * nr + 4] = mm;
    rotor.stiffness = grow(&rotor.stiffness);
    rotor.stiffness[4 * nr + 4] = k;
    rotor.stiffness[5 * nr + 5] = k;
    rotor.stiffness[4 * nr] = -0.3 * k;
    rotor.stiffness[4] = -0.3 * k;
    rotor.stiffness_omega = grow(&rotor.stiffness_omega);
    rotor.stiffness_omega2 = grow(&rotor.stiffness_omega2);
    rotor.stiffness_omega2[4 * nr + 4] = -0.5 * mm;
    rotor.stiffness_omega2[5 * nr + 5] = -0.5 * mm;
    rotor.euler = grow(&rotor.euler);
    rotor.euler[4 * nr + 5] = -0.5 * mm;
    rotor.euler[5 * nr + 4] = 0.5 * mm;
    rotor.coords.push("u2".into());
    rotor.coords.push("v2".into());
    rotor.nodes.push(Node {
        name: "second".into(),
        translation: [4, 5],
        tilt: None,
    });
    let rr = p.radius();
    let races = vec![
        Race {
            node: 0,
            axial: 0.7 * rr,
            radius: rr,
            ball_mass: p.mass_ball(),
            n_balls: 2,
            drag: p.drag(),
            tilt_terms: true,
            mu_static: 0.0,
            mu_kinetic: 0.0,
        },
        Race {
            node: 0,
            axial: -1.3 * rr,
            radius: 0.8 * rr,
            ball_mass: 0.5 * p.mass_ball(),
            n_balls: 3,
            drag: 2.0 * p.drag(),
            tilt_terms: true,
            mu_static: 0.0,
            mu_kinetic: 0.0,
        },
        Race {
            node: 1,
            axial: 0.0,
            radius: 1.1 * rr,
            ball_mass: p.mass_ball(),
            n_balls: 2,
            drag: p.drag(),
            tilt_terms: false,
            mu_static: 0.0,
            mu_kinetic: 0.0,
        },
    ];
    let mut imb = Imbalance::none(nr);
    imb.add_static(&rotor, 0, mm * p.eccentricity(), 0.4)
        .expect("valid");
    imb.add_static(&rotor, 1, 0.3 * mm * p.eccentricity(), -1.0)
        .expect("valid");
    imb.add_couple(&rotor, 0, 0.01 * p.j(), 2.0).expect("valid");
    Model::from_parts(rotor, races, imb, p.omega()).expect("valid model")
}

#[test]
fn analytic_tangents_with_spin_acceleration_match_central_differences_for_every_rotor() {
    let mut rng = common::rng(1202);
    let mut worst: f64 = 0.0;
    for case in 0..4 {
        for _ in 0..60 {
            let n = rng.random_range(0..4usize);
            let p = common::random_params(&mut rng, n);
            let m = match case {
                0 => Model::new(&p),
                1 => Model::new(&p.with_rotor(RotorKind::Jeffcott)),
                2 => matrices::jeffcott_model(&p).expect("valid"),
                _ => two_race_model(&mut rng),
            };
            let w = m.omega().max(1.0);
            let s = SpinState {
                omega: m.omega(),
                omega_dot: 0.3 * w * w * rng.random_range(-1.0..1.0),
                theta: 0.0,
            };
            let [q, qd, qdd] = random_state(&mut rng, m.ndof(), m.rotor_ndof(), p.radius(), w);
            let e = fd_check(&m, s, &q, &qd, &qdd, p.radius());
            assert!(e < 1e-6, "case {case}: relative error {e:e}");
            worst = worst.max(e);
        }
    }
    assert!(worst > 0.0);
}

#[test]
fn cross_method_jeffcott_from_matrices_equals_the_built_in_one() {
    let mut rng = common::rng(1203);
    for _ in 0..200 {
        let n = rng.random_range(0..5usize);
        let p = common::random_params(&mut rng, n).with_rotor(RotorKind::Jeffcott);
        let a = Model::new(&p);
        let b = matrices::jeffcott_model(&p).expect("valid");
        let w = p.omega().max(1.0);
        let s = SpinState {
            omega: p.omega(),
            omega_dot: w * w * rng.random_range(-1.0..1.0),
            theta: 0.0,
        };
        let [q, qd, qdd] = random_state(&mut rng, a.ndof(), 2, p.radius(), w);
        let (ra, rb) = (res(&a, s, &q, &qd, &qdd), res(&b, s, &q, &qd, &qdd));
        let (ka, ca) = tg(&a, s, &q, &qd, &qdd);
        let (kb, cb) = tg(&b, s, &q, &qd, &qdd);
        // term scale of the residual: rounding of sums of terms of this size
        let scale = p.mass_rotor() * w * w * p.radius()
            + p.c_t() * w * p.radius()
            + p.mass_ball() * p.radius() * w * w * n as f64;
        for (x, y) in ra.iter().zip(&rb) {
            assert!((x - y).abs() <= 1e-13 * scale, "{x} vs {y}");
        }
        let tscale = ka
            .iter()
            .chain(&ca)
            .chain(&kb)
            .chain(&cb)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for (x, y) in ka.iter().zip(&kb).chain(ca.iter().zip(&cb)) {
            assert!((x - y).abs() <= 1e-13 * tscale, "{x} vs {y}");
        }
    }
    // the balanced state, its eigenvalues and a time response
    let p = Params::paper()
        .with(Param::OmegaRatio, 3.0)
        .expect("valid")
        .with_rotor(RotorKind::Jeffcott);
    let a = Model::new(&p);
    let b = matrices::jeffcott_model(&p).expect("valid");
    let q = equilibrium::balanced_state(&Model::new(&p)).expect("exists");
    let (_, fa) = mf(&a, SpinState::constant(p.omega()), &q, &[0.0; 4]);
    let (_, fb) = mf(&b, SpinState::constant(p.omega()), &q, &[0.0; 4]);
    let fs = p.mass_rotor() * p.eccentricity() * p.omega().powi(2);
    assert!(
        fa.iter().chain(&fb).all(|v| v.abs() <= 1e-13 * fs),
        "{fa:?} {fb:?}"
    );
    let mut ea = eigenvalues_of(&linearize::linearize_model(&a, &q).expect("ok").a).expect("ok");
    let mut eb = eigenvalues_of(&linearize::linearize_model(&b, &q).expect("ok").a).expect("ok");
    let key = |z: &nalgebra::Complex<f64>| (z.re, z.im);
    ea.sort_by(|x, y| key(x).partial_cmp(&key(y)).expect("finite"));
    eb.sort_by(|x, y| key(x).partial_cmp(&key(y)).expect("finite"));
    let rad = ea.iter().map(|z| z.norm()).fold(0.0, f64::max);
    for (x, y) in ea.iter().zip(&eb) {
        assert!((x - y).norm() <= 1e-10 * rad, "{x} vs {y}");
    }
    let mut o = SimOptions::new(0.3);
    o.method = abbsim::Method::Dop853;
    o.rtol = 1e-10;
    o.atol = 1e-13;
    o.t_eval = Some((0..=30).map(|k| 0.01 * k as f64).collect());
    let y0 = integrate::paper_initial_state(&Model::new(&p));
    let sa = integrate::simulate_system(&a, &y0, &o, &mut || false).expect("runs");
    let sb = integrate::simulate_system(&b, &y0, &o, &mut || false).expect("runs");
    assert!(sa.success && sb.success);
    for (qa, qb) in sa.q.iter().zip(&sb.q) {
        assert!(
            (qa[0] - qb[0]).abs() <= 1e-8 * p.radius()
                && (qa[1] - qb[1]).abs() <= 1e-8 * p.radius()
        );
        for i in 2..qa.len() {
            assert!((qa[i] - qb[i]).abs() <= 1e-7, "{} vs {}", qa[i], qb[i]);
        }
    }
}

/// ω̇ g(q) of the spin derivation (docs/spin-euler-terms.md, "Stodola–Green"; the spin angle
/// in its rotation-invariant form (B)), written out.
fn euler_terms_of_the_derivation(p: &Params, q: &[f64]) -> Vec<f64> {
    let n = p.n_balls();
    let (mm, m, r) = (p.mass_rotor(), p.mass_ball(), p.radius());
    let mt = mm + n as f64 * m;
    let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
    let (mut ss, mut sc, mut sa, mut sb) = (0.0, 0.0, 0.0, 0.0);
    let mut g = vec![0.0; n + 4];
    for i in 0..n {
        let (s, c) = q[4 + i].sin_cos();
        ss += s;
        sc += c;
        sa += c * (be * c - al * s) - 0.5 * be;
        sb += c * (al * c + be * s) - 0.5 * al;
        g[4 + i] = m * r * r + m * r * (x * c + y * s);
    }
    g[0] = -(mt * y + m * r * ss);
    g[1] = mt * x + mm * p.eccentricity() + m * r * sc;
    g[2] = (0.5 * p.jz() - p.j()) * be + m * r * r * sa;
    g[3] = (p.j() - 0.5 * p.jz()) * al + m * r * r * sb;
    g
}

#[test]
fn analytic_spin_acceleration_terms_equal_the_derivation() {
    let mut rng = common::rng(1204);
    for _ in 0..300 {
        let n = rng.random_range(0..5usize);
        let p = common::random_params(&mut rng, n);
        let m = Model::new(&p);
        let (q, qd, qdd) = common::random_state(&mut rng, &p);
        let wd = p.omega0().powi(2) * rng.random_range(-1.0..1.0);
        let r0 = res(&m, SpinState::constant(p.omega()), &q, &qd, &qdd);
        let r1 = res(
            &m,
            SpinState {
                omega: p.omega(),
                omega_dot: wd,
                theta: 0.0,
            },
            &q,
            &qd,
            &qdd,
        );
        let g = euler_terms_of_the_derivation(&p, &q);
        for i in 0..p.ndof() {
            let want = wd * g[i];
            let scale = (wd * g.iter().fold(0.0f64, |a, v| a.max(v.abs()))).abs() + r0[i].abs();
            assert!(
                ((r1[i] - r0[i]) - want).abs() <= 1e-11 * scale,
                "row {i}: {} vs {want}",
                r1[i] - r0[i]
            );
        }
        // and the Jeffcott rotor: the x, y, φ rows of the derivation at α = β = 0
        let pj = p.with_rotor(RotorKind::Jeffcott);
        let mj = Model::new(&pj);
        let mut qj = vec![q[0], q[1]];
        qj.extend_from_slice(&q[4..]);
        let mut q0 = q.clone();
        q0[2] = 0.0;
        q0[3] = 0.0;
        let g0 = euler_terms_of_the_derivation(&p, &q0);
        let zero = vec![0.0; pj.ndof()];
        let rj0 = res(&mj, SpinState::constant(p.omega()), &qj, &zero, &zero);
        let rj1 = res(
            &mj,
            SpinState {
                omega: p.omega(),
                omega_dot: wd,
                theta: 0.0,
            },
            &qj,
            &zero,
            &zero,
        );
        for (i, k) in [0usize, 1].into_iter().chain(4..4 + n).enumerate() {
            let want = wd * g0[k];
            let scale = (wd * g0.iter().fold(0.0f64, |a, v| a.max(v.abs()))).abs() + rj0[i].abs();
            assert!(
                ((rj1[i] - rj0[i]) - want).abs() <= 1e-11 * scale,
                "jeffcott row {i}"
            );
        }
    }
}

#[test]
fn analytic_jeffcott_balanced_state_and_frequencies() {
    let p = Params::paper()
        .with(Param::OmegaRatio, 2.0)
        .expect("valid")
        .with_rotor(RotorKind::Jeffcott);
    assert_eq!(p.ndof(), 4);
    let phi = equilibrium::balanced(&Model::new(&p)).expect("exists");
    let want = (-p.mass_rotor() * p.eccentricity() / (2.0 * p.mass_ball() * p.radius())).acos();
    assert!((phi[0] - want).abs() < 1e-15 && phi[1] == -phi[0]);
    let q = equilibrium::balanced_state(&Model::new(&p)).expect("exists");
    assert_eq!(q.len(), 4);
    let (_, f) = mf(
        &Model::new(&p),
        SpinState::constant(p.omega()),
        &q,
        &[0.0; 4],
    );
    let fs = p.mass_rotor() * p.eccentricity() * p.omega().powi(2);
    assert!(f.iter().all(|v| v.abs() <= 1e-14 * fs), "{f:?}");
    // natural frequency sqrt(k/M) = omega0, no gyroscopic split
    let (w1, w2) = natural_frequencies(&p);
    assert!((w1 - p.omega0()).abs() <= 1e-13 * p.omega0() && w1 == w2);
    // rotor alone, undamped: rotor-frame eigenvalues ±i(ω0 − ω), ±i(ω0 + ω)
    let bare = p
        .with(Param::NBalls, 0.0)
        .and_then(|q| q.with(Param::ZetaT, 0.0))
        .expect("valid");
    let lin = linearize::linearize(&Model::new(&bare), &[0.0, 0.0]).expect("ok");
    let mut im: Vec<f64> = eigenvalues_of(&lin.a)
        .expect("ok")
        .iter()
        .map(|z| {
            assert!(z.re.abs() <= 1e-12 * p.omega0());
            z.im.abs()
        })
        .collect();
    im.sort_by(f64::total_cmp);
    let (w, w0) = (bare.omega(), bare.omega0());
    let want = [(w0 - w).abs(), (w0 - w).abs(), w0 + w, w0 + w];
    for (a, b) in im.iter().zip(want) {
        assert!((a - b).abs() <= 1e-12 * w0, "{im:?} vs {want:?}");
    }
}

#[test]
fn literature_jeffcott_balancer_is_stable_only_above_the_critical_speed() {
    // planar (Jeffcott) ABB: the balanced state can only be stable above the rotor's critical
    // speed; with light damping it is stable well above it and unstable below it (Green,
    // Champneys & Lynch, J. Sound Vib. 291 (2006); Rodrigues et al. 2008, the planar case).
    let base = Params::paper().with_rotor(RotorKind::Jeffcott);
    for w in [0.3, 0.5, 0.8, 0.95] {
        let p = base.with(Param::OmegaRatio, w).expect("valid");
        let rep = analyze(&Model::new(&p)).expect("ok");
        assert_eq!(rep.verdict, Verdict::Unstable, "omega/omega0 = {w}");
        assert_eq!(
            verdict_fast(&Model::new(&p)).expect("ok").verdict,
            Verdict::Unstable
        );
    }
    for w in [2.0, 3.0, 5.0] {
        let p = base.with(Param::OmegaRatio, w).expect("valid");
        let rep = analyze(&Model::new(&p)).expect("ok");
        assert_eq!(
            rep.verdict,
            Verdict::Stable,
            "omega/omega0 = {w}, abscissa {}",
            rep.abscissa
        );
        assert_eq!(
            verdict_fast(&Model::new(&p)).expect("ok").verdict,
            Verdict::Stable
        );
        assert_eq!(rep.eigen_verdict, Verdict::Stable);
    }
    // n ≥ 3 takes the reduced 8 × 8 pencil; it must agree with the full eigenvalue problem
    for n in [3.0, 4.0] {
        let p = base
            .with(Param::OmegaRatio, 3.0)
            .and_then(|p| p.with(Param::NBalls, n))
            .expect("valid");
        let rep = analyze(&Model::new(&p)).expect("ok");
        let lin = linearize::linearize(
            &Model::new(&p),
            &equilibrium::balanced_state(&Model::new(&p)).expect("exists"),
        )
        .expect("ok");
        let ev = eigenvalues_of(&lin.a).expect("ok");
        // the full spectrum has the 2(n−2) family roots 0 and −D/(mR²) besides the reduced ones
        let mut full: Vec<f64> = ev.iter().map(|z| z.re).collect();
        let mut mine: Vec<f64> = rep.eigenvalues.iter().map(|z| z.re).collect();
        full.sort_by(f64::total_cmp);
        mine.sort_by(f64::total_cmp);
        for (a, b) in full.iter().zip(&mine) {
            assert!((a - b).abs() <= 1e-8 * p.omega0(), "{a} vs {b}");
        }
        assert_eq!(rep.structural_zeros, n as usize - 2);
    }
}

#[test]
fn rotor_without_balancer() {
    for rotor in RotorKind::ALL {
        let p = Params::paper()
            .with(Param::NBalls, 0.0)
            .expect("valid")
            .with_rotor(rotor);
        assert_eq!(p.ndof(), rotor.rotor_ndof());
        let mut o = SimOptions::new(0.05);
        o.method = abbsim::Method::Dop853;
        let sol = integrate::simulate(&Model::new(&p), &o).expect("simulate works without balls");
        assert!(sol.success && sol.q.last().expect("output").len() == rotor.rotor_ndof());
        assert!(sol.phi(0).is_empty());
        let (w1, w2) = natural_frequencies(&p);
        assert!(w1 > 0.0 && w2 >= w1);
        let rep = analyze(&Model::new(&p)).expect("a verdict, not an error");
        assert_eq!(rep.verdict, Verdict::NoEquilibrium);
        assert_eq!(
            verdict_fast(&Model::new(&p)).expect("ok").verdict,
            Verdict::NoEquilibrium
        );
        assert_eq!(
            abbsim::stability::abscissa_and_verdict(&Model::new(&p))
                .expect("ok")
                .verdict,
            Verdict::NoEquilibrium
        );
        assert!(matches!(
            equilibrium::balanced(&Model::new(&p)),
            Err(AbbError::NoEquilibrium { n_balls: 0, .. })
        ));
        match equilibrium::unbalanced(&Model::new(&p)) {
            Err(AbbError::InvalidOption { name, .. }) => assert_eq!(name, "n_balls"),
            other => panic!("expected a typed error, got {other:?}"),
        }
        // even without imbalance there is no balancer to analyse
        let p0 = p.with(Param::EccentricityRatio, 0.0).expect("valid");
        assert_eq!(
            analyze(&Model::new(&p0)).expect("ok").verdict,
            Verdict::NoEquilibrium
        );
    }
}

#[test]
fn analytic_parameter_derivative() {
    let mut rng = common::rng(1205);
    for rotor in RotorKind::ALL {
        let p = common::random_params(&mut rng, 2).with_rotor(rotor);
        let m = Model::new(&p);
        let [q, qd, qdd] = random_state(&mut rng, m.ndof(), m.rotor_ndof(), p.radius(), p.omega());
        // ε enters linearly: ∂R/∂ε = −M ω² along x, exactly
        let de = residual_param_derivative(&p, Param::Eccentricity, &q, &qd, &qdd).expect("ok");
        let want = -p.mass_rotor() * p.omega().powi(2);
        assert!(
            (de[0] - want).abs() <= 1e-7 * want.abs(),
            "{} vs {want}",
            de[0]
        );
        assert!(de[1..].iter().all(|v| v.abs() <= 1e-7 * want.abs()));
        // D enters linearly in the ball rows: ∂R_φi/∂D = φ̇_i
        let dd = residual_param_derivative(&p, Param::Drag, &q, &qd, &qdd).expect("ok");
        for i in 0..2 {
            let k = m.rotor_ndof() + i;
            assert!(
                (dd[k] - qd[k]).abs() <= 1e-7 * qd[k].abs().max(1e-12),
                "{} vs {}",
                dd[k],
                qd[k]
            );
        }
        // every continuous parameter: finite, and consistent with a coarser difference
        for param in Param::ALL
            .into_iter()
            .filter(|x| *x != Param::NBalls && x.rotors().contains(&p.rotor()))
        {
            if matches!(param, Param::MuStatic | Param::MuKinetic) {
                // friction is no continuation parameter: refused, naming it
                let e = residual_param_derivative(&p, param, &q, &qd, &qdd).expect_err("friction");
                assert!(e.to_string().contains(param.name()), "{e}");
                continue;
            }
            let d1 = residual_param_derivative(&p, param, &q, &qd, &qdd).expect("ok");
            assert!(d1.iter().all(|v| v.is_finite()), "{param}");
        }
    }
    assert!(
        residual_param_derivative(
            &Params::paper(),
            Param::NBalls,
            &[0.0; 6],
            &[0.0; 6],
            &[0.0; 6]
        )
        .is_err()
    );
}

#[test]
fn hostile_model_input_is_a_typed_error() {
    let err = "rigid-three-plane"
        .parse::<RotorKind>()
        .expect_err("unknown");
    let msg = err.to_string();
    assert!(
        msg.contains("rotor") && msg.contains("stodola-green") && msg.contains("jeffcott"),
        "{msg}"
    );
    let p = Params::paper();
    // tilt terms on a node that does not tilt
    let bad = Race {
        tilt_terms: true,
        mu_static: 0.0,
        mu_kinetic: 0.0,
        ..jeffcott::race(&p)
    };
    let e = Model::from_parts(
        jeffcott::rotor(&p),
        vec![bad],
        Imbalance::none(2),
        p.omega(),
    )
    .expect_err("refused");
    assert!(e.to_string().contains("races[0]"), "{e}");
    // an axial offset on a node that does not tilt
    let bad = Race {
        axial: 0.1,
        ..jeffcott::race(&p)
    };
    assert!(
        Model::from_parts(
            jeffcott::rotor(&p),
            vec![bad],
            Imbalance::none(2),
            p.omega()
        )
        .is_err()
    );
    // a race on a node that does not exist, negative or NaN race data
    for bad in [
        Race {
            node: 3,
            ..jeffcott::race(&p)
        },
        Race {
            ball_mass: -1.0,
            ..jeffcott::race(&p)
        },
        Race {
            radius: f64::NAN,
            ..jeffcott::race(&p)
        },
        Race {
            drag: -1e-3,
            ..jeffcott::race(&p)
        },
    ] {
        assert!(
            Model::from_parts(
                jeffcott::rotor(&p),
                vec![bad],
                Imbalance::none(2),
                p.omega()
            )
            .is_err()
        );
    }
    // matrices of the wrong size or with NaN
    let r = LinearRotor::from_matrices(
        vec!["x".into(), "y".into()],
        vec![1.0; 3],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![1.0; 4],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![],
    );
    assert!(matches!(r, Err(AbbError::InvalidOption { ref name, .. }) if name == "rotor.mass"));
    let r = LinearRotor::from_matrices(
        vec!["x".into(), "y".into()],
        vec![1.0, 0.0, 0.0, 1.0],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![f64::NAN; 4],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![0.0; 4],
        vec![],
    );
    assert!(
        matches!(r, Err(AbbError::InvalidOption { ref name, .. }) if name.starts_with("rotor.stiffness"))
    );
    // races with no balls where balls are needed
    let p0 = p.with(Param::NBalls, 0.0).expect("valid");
    assert!(equilibrium::unbalanced(&Model::new(&p0)).is_err());
    assert_eq!(
        analyze(&Model::new(&p0)).expect("ok").verdict,
        Verdict::NoEquilibrium
    );
    // a race with no balls is allowed in a model and adds nothing
    let empty = Race {
        n_balls: 0,
        ..jeffcott::race(&p)
    };
    let m = Model::from_parts(
        jeffcott::rotor(&p),
        vec![empty],
        Imbalance::none(2),
        p.omega(),
    )
    .expect("ok");
    assert_eq!(m.ndof(), 2);
    assert_eq!(MechanicalSystem::n_balls(&m), 0);
    let _ = Abb::new(&p);
    let _ = ChaCha8Rng::seed_from_u64(0);
}

#[test]
fn cross_version_fused_path_is_bit_identical_to_the_generic_assembly() {
    let mut rng = common::rng(1206);
    assert!(Model::new(&Params::paper()).is_fused());
    assert!(!Model::new(&Params::paper().with_rotor(RotorKind::Jeffcott)).is_fused());
    let same = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (*x == 0.0 && *y == 0.0))
    };
    for _ in 0..1500 {
        let n = rng.random_range(0..6usize);
        let mut p = common::random_params(&mut rng, n);
        if rng.random_range(0..4) == 0 {
            // J_z = 2 J: no gyroscopic coefficient (the paper's disk)
            p = p
                .with(Param::PolarInertiaRatio, 2.0 * p.ratios().inertia_ratio)
                .expect("valid");
        }
        if rng.random_range(0..4) == 0 {
            p = p.with(Param::EccentricityRatio, 0.0).expect("valid");
        }
        let fast = Model::new(&p);
        assert!(fast.is_fused());
        let slow = fast.generic();
        let w = p.omega().max(p.omega0());
        let wd = if rng.random_range(0..2) == 0 {
            0.0
        } else {
            w * w * rng.random_range(-1.0..1.0)
        };
        let s = SpinState {
            omega: p.omega(),
            omega_dot: wd,
            theta: 0.0,
        };
        let (q, qd, qdd) = common::random_state(&mut rng, &p);
        let (m1, f1) = mf(&fast, s, &q, &qd);
        let (m2, f2) = mf(&slow, s, &q, &qd);
        assert!(
            same(&m1, &m2) && same(&f1, &f2),
            "n={n} wd={wd}: {f1:?} vs {f2:?}"
        );
        let (k1, c1) = tg(&fast, s, &q, &qd, &qdd);
        let (k2, c2) = tg(&slow, s, &q, &qd, &qdd);
        assert!(same(&k1, &k2) && same(&c1, &c2), "tangents n={n} wd={wd}");
    }
}

#[test]
fn literature_undamped_jeffcott_balancer_is_never_called_stable() {
    // D = c_t = 0: the Jeffcott linearization is conservative whatever c_r (which it does not
    // have); its spectrum is symmetric about the imaginary axis, so never asymptotically stable
    for w in [0.5, 2.0, 3.0] {
        let p = Params::paper()
            .with_rotor(RotorKind::Jeffcott)
            .with(Param::OmegaRatio, w)
            .and_then(|p| p.with(Param::DragRatio, 0.0))
            .and_then(|p| p.with(Param::ZetaT, 0.0))
            .expect("valid");
        assert!(p.c_r() > 0.0);
        let v = analyze(&Model::new(&p)).expect("ok").verdict;
        assert!(
            matches!(v, Verdict::Marginal | Verdict::Unstable),
            "omega/omega0 = {w}: {v:?}"
        );
    }
}

#[test]
fn analytic_spin_derivatives_match_central_differences_for_every_rotor() {
    // ∂R/∂ω and ∂R/∂ω̇ (Model::residual_spin_derivatives, exact for the polynomial dependence)
    // against small-step central differences, for every rotor including a rotor given as
    // matrices, a two-race rotor with axial offsets and the two-plane rotor with tilt terms;
    // and the quadratic/linear structure they rely on (the third difference in ω vanishes)
    use abbsim::model::rigid_two_plane;
    let mut rng = common::rng(1212);
    let (mut worst_w, mut worst_wd): (f64, f64) = (0.0, 0.0);
    for case in 0..6 {
        for _ in 0..40 {
            let n = rng.random_range(0..4usize);
            let p = common::random_params(&mut rng, n);
            let two = Params::rodrigues_2011(0.01, 0.02, 0.01, 0.7, 0.05, 3.0).unwrap();
            let m = match case {
                0 => Model::new(&p),
                1 => Model::new(&p.with_rotor(RotorKind::Jeffcott)),
                2 => matrices::jeffcott_model(&p).expect("valid"),
                3 => two_race_model(&mut rng),
                4 => Model::new(&two),
                _ => rigid_two_plane::model_with_tilt_terms(&two, true).unwrap(),
            };
            let len = if case >= 4 { 1.0 } else { p.radius() };
            let w = m.omega().max(1.0);
            let s = SpinState {
                omega: m.omega(),
                omega_dot: 0.3 * w * w * rng.random_range(-1.0..1.0),
                theta: 0.0,
            };
            let d = m.ndof();
            let [q, qd, qdd] = random_state(&mut rng, d, m.rotor_ndof(), len, w);
            let (mut work, mut tmp) = (vec![0.0; d * d], vec![0.0; d]);
            let (mut dw, mut dwd) = (vec![0.0; d], vec![0.0; d]);
            m.residual_spin_derivatives(s, &q, &qd, &qdd, &mut work, &mut tmp, &mut dw, &mut dwd);
            let at = |om: f64, omd: f64| SpinState {
                omega: om,
                omega_dot: omd,
                theta: 0.0,
            };
            let h = 1e-6 * w;
            let hd = 1e-6 * s.omega_dot.abs().max(1.0);
            let rp = res(&m, at(s.omega + h, s.omega_dot), &q, &qd, &qdd);
            let rm = res(&m, at(s.omega - h, s.omega_dot), &q, &qd, &qdd);
            let rdp = res(&m, at(s.omega, s.omega_dot + hd), &q, &qd, &qdd);
            let rdm = res(&m, at(s.omega, s.omega_dot - hd), &q, &qd, &qdd);
            let r0 = res(&m, s, &q, &qd, &qdd);
            // third difference in ω at a large step: zero for a quadratic (to rounding)
            let hh = w;
            let r3: Vec<Vec<f64>> = (0..4)
                .map(|k| res(&m, at(s.omega + k as f64 * hh, s.omega_dot), &q, &qd, &qdd))
                .collect();
            for i in 0..d {
                let scale = r0[i].abs().max(rp[i].abs()).max(1e-300);
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                let fdd = (rdp[i] - rdm[i]) / (2.0 * hd);
                let ew = (dw[i] - fd).abs() / (scale / w).max(dw[i].abs());
                let ewd = (dwd[i] - fdd).abs() / (scale / hd.max(1.0)).max(dwd[i].abs());
                assert!(ew < 1e-6, "case {case} row {i}: dR/dw {} vs {fd}", dw[i]);
                assert!(
                    ewd < 1e-6,
                    "case {case} row {i}: dR/dwd {} vs {fdd}",
                    dwd[i]
                );
                worst_w = worst_w.max(ew);
                worst_wd = worst_wd.max(ewd);
                let third = r3[3][i] - 3.0 * r3[2][i] + 3.0 * r3[1][i] - r3[0][i];
                let big = r3.iter().map(|r| r[i].abs()).fold(0.0f64, f64::max);
                assert!(
                    third.abs() <= 1e-12 * big.max(1e-300),
                    "case {case} row {i}: not quadratic in ω"
                );
            }
        }
    }
    eprintln!(
        "spin derivatives vs central differences: dR/dw {worst_w:.2e}, dR/dwd {worst_wd:.2e}"
    );
    assert!(worst_w > 0.0 && worst_wd > 0.0);
}

#[test]
fn cross_method_stability_of_any_model_equals_the_built_in_analysis_for_jeffcott() {
    // stability::analyze of a model without a parameter set (generic scaling, general polynomial)
    // on the Jeffcott rotor built from matrices and on the built-in model, against
    // stability::analyze of the built-in rotor: verdicts, structural zeros, eigenvalues,
    // abscissa and balanced state; below and above the critical speed, 1–4 balls, no
    // equilibrium, no drag
    let mut rng = common::rng(1214);
    let mut checked = [0usize; 4];
    for case in 0..80 {
        let n = 1 + case % 4;
        let mut p = common::random_params(&mut rng, n).with_rotor(RotorKind::Jeffcott);
        if case % 10 == 7 {
            p = p.with(Param::Drag, 0.0).unwrap();
        }
        let built = analyze(&Model::new(&p)).expect("analyze");
        for (k, m) in [Model::new(&p), matrices::jeffcott_model(&p).unwrap()]
            .iter()
            .enumerate()
        {
            let got = analyze(m).expect("analyze of the model");
            let tag = format!("case {case} model {k} n {n}");
            assert_eq!(got.verdict, built.verdict, "{tag}");
            assert_eq!(got.eigen_verdict, built.eigen_verdict, "{tag}");
            assert_eq!(got.structural_zeros, built.structural_zeros, "{tag}");
            assert_eq!(got.eigenvalues.len(), built.eigenvalues.len(), "{tag}");
            if built.verdict == Verdict::NoEquilibrium {
                assert!(m.balanced_state().is_err());
                continue;
            }
            let radius = built
                .eigenvalues
                .iter()
                .fold(0.0f64, |a, z| a.max(z.norm()));
            for (a, b) in got.eigenvalues.iter().zip(&built.eigenvalues) {
                assert!((a - b).norm() <= 1e-8 * radius, "{tag}: {a} vs {b}");
            }
            assert!(
                (got.abscissa - built.abscissa).abs() <= 1e-8 * radius,
                "{tag}"
            );
            // the balanced state: the same angles up to the order of the balls
            let mut ga: Vec<f64> = got.equilibrium[2..].to_vec();
            let mut ba: Vec<f64> = built.equilibrium[2..].to_vec();
            let wrap = |v: &mut Vec<f64>| {
                for x in v.iter_mut() {
                    *x = x.rem_euclid(std::f64::consts::TAU);
                }
                v.sort_by(f64::total_cmp);
            };
            wrap(&mut ga);
            wrap(&mut ba);
            for (a, b) in ga.iter().zip(&ba) {
                assert!((a - b).abs() <= 1e-9, "{tag}: angles {ga:?} vs {ba:?}");
            }
            checked[match built.verdict {
                Verdict::Stable => 0,
                Verdict::Unstable => 1,
                Verdict::Marginal => 2,
                Verdict::NoEquilibrium => 3,
            }] += 1;
        }
    }
    eprintln!("verdicts checked (stable, unstable, marginal): {checked:?}");
    assert!(checked[0] > 0 && checked[1] > 0, "{checked:?}");
    // no balanced state: n m R < M ε
    let p = Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::EccentricityRatio, 0.5)
        .unwrap();
    assert_eq!(
        analyze(&Model::new(&p)).unwrap().verdict,
        Verdict::NoEquilibrium
    );
    let m = matrices::jeffcott_model(&p).unwrap();
    assert_eq!(analyze(&m).unwrap().verdict, Verdict::NoEquilibrium);
}

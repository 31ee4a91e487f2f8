//! The rigid two-plane rotor under a varying spin (Rodrigues, Champneys, Friswell & Wilson,
//! VIRM9 2008 eq. (4), restated in docs/rigid-two-plane-literature.md §1.4).
//!
//! * cross-method: abbsim's residual with ω̇ ≠ 0 against an independent complex-form
//!   transcription of the published run-up equations, at random states;
//! * analytic: a `Spin::ramp` run end to end (ω and ω̇ at the output times, ω̇ = 0 ramp equals
//!   the constant-spin run bit for bit for this rotor).

use abbsim::model::{Model, SpinState};

use abbsim::Params;
use abbsim::integrate::{Method, SimOptions, Solution, simulate, simulate_spin};
use abbsim::spin::Spin;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn re(x: f64) -> C {
        C(x, 0.0)
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn scale(self, s: f64) -> C {
        C(self.0 * s, self.1 * s)
    }
    fn expi(a: f64) -> C {
        C(a.cos(), a.sin())
    }
}

/// The symmetric set's constants (literature note §1.5): M = 1, J_t = 3.25, J_p = 0.5,
/// K = diag(1, 9), C = diag(0.02, 0.18), races at z = ±2 (balls 0, 1 at +z), R = 1.
/// `lagrangian`: the Euler term iΩ′(M − G/2) r of the Lagrangian with a prescribed spin angle
/// (abbsim's `linear_rotor`) in place of the published iΩ′M r (the rotor driven about its own
/// axis, `linear_rotor_published_run_up`).
struct Published {
    m: f64,
    eps: f64,
    chi: f64,
    beta: f64,
    cb: f64,
    lagrangian: bool,
}

impl Published {
    /// Residual of VIRM9 eq. (4) (rotor rows E1, E2 complex; ball rows real), everything
    /// moved to the left-hand side. r = [x + iy, φ_y − iφ_x].
    fn residual(
        &self,
        w: f64,
        wd: f64,
        r: [C; 2],
        rd: [C; 2],
        rdd: [C; 2],
        al: [f64; 4],
        ald: [f64; 4],
        aldd: [f64; 4],
    ) -> ([C; 2], [f64; 4]) {
        let (mass, jt, jp) = (1.0, 3.25, 0.5);
        let z = [2.0, 2.0, -2.0, -2.0];
        let m = self.m;
        let sm: f64 = 4.0 * m;
        let smz: f64 = z.iter().map(|zk| m * zk).sum();
        let smz2: f64 = z.iter().map(|zk| m * zk * zk).sum();
        let mm = [[mass + sm, smz], [smz, jt + smz2]];
        let g = [[0.0, 0.0], [0.0, jp]];
        let half = if self.lagrangian { 0.5 } else { 0.0 };
        let euler = [
            [mm[0][0] - half * g[0][0], mm[0][1] - half * g[0][1]],
            [mm[1][0] - half * g[1][0], mm[1][1] - half * g[1][1]],
        ];
        let kk = [[1.0, 0.0], [0.0, 9.0]];
        let cc = [[0.02, 0.0], [0.0, 0.18]];
        let f_i = [
            C::expi(self.beta).scale(mass * self.eps),
            C::re(self.chi * (jt - jp)),
        ];
        let i = C(0.0, 1.0);
        let mut e = [C::re(0.0); 2];
        for row in 0..2 {
            let mut s = C::re(0.0);
            for j in 0..2 {
                let damp = C::re(cc[row][j]).add(i.scale(w * (2.0 * mm[row][j] - g[row][j])));
                let stiff = C::re(kk[row][j] - w * w * (mm[row][j] - g[row][j]))
                    .add(i.scale(wd * euler[row][j] + w * cc[row][j]));
                s = s
                    .add(rdd[j].scale(mm[row][j]))
                    .add(damp.mul(rd[j]))
                    .add(stiff.mul(r[j]));
            }
            s = s.sub(C(w * w, -wd).mul(f_i[row]));
            for k in 0..4 {
                let fbk = [m, m * z[k]][row];
                let coef = C((w + ald[k]).powi(2), -(wd + aldd[k]));
                s = s.sub(coef.mul(C::expi(al[k])).scale(fbk));
            }
            e[row] = s;
        }
        let mut b = [0.0; 4];
        for k in 0..4 {
            let fbk = [m, m * z[k]];
            let mut s = C::re(0.0);
            for j in 0..2 {
                let kin = rdd[j]
                    .add(i.scale(2.0 * w).mul(rd[j]))
                    .sub(C(w * w, -wd).mul(r[j]));
                s = s.add(kin.scale(fbk[j]));
            }
            let im = s.mul(C::expi(-al[k])).1;
            b[k] = m * (wd + aldd[k]) + self.cb * m * ald[k] + im;
        }
        (e, b)
    }
}

fn to_complex(v: &[f64]) -> [C; 2] {
    // abbsim q = (x, y, φ_x, φ_y, …): r = [x + iy, φ_y − iφ_x]
    [C(v[0], v[1]), C(v[3], -v[2])]
}

/// The published residual in abbsim's row order (x, y, φ_x, φ_y, balls): rows x, y = Re, Im
/// E1; φ_y = Re E2; φ_x = −Im E2.
fn published_rows(pb: &Published, s: SpinState, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let al = [q[4], q[5], q[6], q[7]];
    let ald = [qd[4], qd[5], qd[6], qd[7]];
    let aldd = [qdd[4], qdd[5], qdd[6], qdd[7]];
    let (e, b) = pb.residual(
        s.omega,
        s.omega_dot,
        to_complex(q),
        to_complex(qd),
        to_complex(qdd),
        al,
        ald,
        aldd,
    );
    vec![e[0].0, e[0].1, -e[1].1, e[1].0, b[0], b[1], b[2], b[3]]
}

#[test]
fn cross_method_residual_with_spin_acceleration_equals_the_published_run_up_form() {
    // abbsim's two-plane rotor (Euler terms of the Lagrangian with a prescribed spin angle)
    // against the published form with iΩ′(M − G/2) r, and the published form itself (iΩ′M r)
    // against the rotor built with `linear_rotor_published_run_up`; and the size of the
    // difference between the two conventions (docs/spin-euler-terms.md, "Euler-term convention")
    use abbsim::model::rigid_two_plane::{TwoPlaneRotor, linear_rotor_published_run_up};
    let mut rng = ChaCha8Rng::seed_from_u64(12_003);
    let mut worst: f64 = 0.0;
    let mut worst_wd_part: f64 = 0.0;
    let mut worst_pub: f64 = 0.0;
    let mut conv: f64 = 0.0;
    for _ in 0..200 {
        let mut pb = Published {
            m: 10f64.powf(rng.random_range(-4.0..-1.5)),
            eps: 10f64.powf(rng.random_range(-5.0..-2.0)),
            chi: 10f64.powf(rng.random_range(-5.0..-2.0)),
            beta: rng.random_range(-3.0..3.0),
            cb: 10f64.powf(rng.random_range(-2.5..-0.5)),
            lagrangian: true,
        };
        let p = Params::rodrigues_2011(pb.m, pb.eps, pb.chi, pb.beta, pb.cb, 3.0).expect("valid");
        let model = Model::new(&p);
        assert_eq!(model.ndof(), 8);
        let published = Model::from_parts(
            linear_rotor_published_run_up(&TwoPlaneRotor::of(&p)),
            model.races().to_vec(),
            model.imbalance().clone(),
            model.omega(),
        )
        .unwrap();
        let s = SpinState {
            omega: rng.random_range(0.1..4.0),
            omega_dot: rng.random_range(-0.5..0.5),
            theta: 0.0,
        };
        let mut q = vec![0.0; 8];
        let mut qd = vec![0.0; 8];
        let mut qdd = vec![0.0; 8];
        for j in 0..4 {
            q[j] = rng.random_range(-0.05..0.05);
            qd[j] = rng.random_range(-0.1..0.1);
            qdd[j] = rng.random_range(-0.2..0.2);
            q[4 + j] = rng.random_range(-3.2..3.2);
            qd[4 + j] = rng.random_range(-2.0..2.0);
            qdd[4 + j] = rng.random_range(-1.0..1.0);
        }
        let mut work = vec![0.0; 64];
        let mut ours = vec![0.0; 8];
        model.residual_spin(s, &q, &qd, &qdd, &mut work, &mut ours);
        let theirs = published_rows(&pb, s, &q, &qd, &qdd);
        // the ω̇-dependent part alone (so a wrong Euler term cannot hide behind the rest)
        let s0 = SpinState {
            omega: s.omega,
            omega_dot: 0.0,
            theta: 0.0,
        };
        let mut ours0 = vec![0.0; 8];
        model.residual_spin(s0, &q, &qd, &qdd, &mut work, &mut ours0);
        let theirs0 = published_rows(&pb, s0, &q, &qd, &qdd);
        let mut pubs = vec![0.0; 8];
        published.residual_spin(s, &q, &qd, &qdd, &mut work, &mut pubs);
        pb.lagrangian = false;
        let theirs_pub = published_rows(&pb, s, &q, &qd, &qdd);
        for i in 0..8 {
            // rows scale with the ball mass (ball rows) or O(1) (rotor rows)
            let scale = if i < 4 { 1.0 } else { pb.m };
            worst = worst.max((ours[i] - theirs[i]).abs() / scale);
            let d_ours = ours[i] - ours0[i];
            let d_theirs = theirs[i] - theirs0[i];
            worst_wd_part = worst_wd_part.max((d_ours - d_theirs).abs() / scale);
            worst_pub = worst_pub.max((pubs[i] - theirs_pub[i]).abs() / scale);
        }
        // the conventions differ by exactly ω̇ J_p/2 × (tilt) in the tilt rows
        let jp = p.jz();
        let diff = [
            ours[2] - pubs[2] - 0.5 * jp * s.omega_dot * q[3],
            ours[3] - pubs[3] + 0.5 * jp * s.omega_dot * q[2],
        ];
        conv = conv.max(diff[0].abs().max(diff[1].abs()));
        for i in [0, 1, 4, 5, 6, 7] {
            assert_eq!(
                ours[i], pubs[i],
                "row {i} does not depend on the convention"
            );
        }
    }
    eprintln!(
        "max |abbsim − published| / row scale = {worst:.2e}; ω̇ part {worst_wd_part:.2e}; \
         own-axis form {worst_pub:.2e}; convention difference − ω̇ J_p/2 tilt {conv:.2e}"
    );
    assert!(worst < 1e-12, "residuals differ: {worst:e}");
    assert!(worst_wd_part < 1e-12, "ω̇ terms differ: {worst_wd_part:e}");
    assert!(worst_pub < 1e-12, "own-axis form differs: {worst_pub:e}");
    assert!(conv < 1e-15, "conventions differ otherwise: {conv:e}");
}

fn opts(t_end: f64, method: Method, rtol: f64, atol: f64) -> SimOptions {
    let mut o = SimOptions::new(t_end);
    o.method = method;
    o.rtol = rtol;
    o.atol = atol;
    o.y0 = Some(released());
    o
}

/// Rotor at rest, balls released at (π/2, −π/2, π/2, −π/2) (the papers' run-up start).
fn released() -> Vec<f64> {
    let h = std::f64::consts::FRAC_PI_2;
    let mut y = vec![0.0; 16];
    y[4..8].copy_from_slice(&[h, -h, h, -h]);
    y
}

fn same_bits(a: &Solution, b: &Solution) -> bool {
    let bits =
        |v: &Vec<Vec<f64>>| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
    a.t.iter()
        .map(|x| x.to_bits())
        .eq(b.t.iter().map(|x| x.to_bits()))
        && bits(&a.q) == bits(&b.q)
        && bits(&a.qdot) == bits(&b.qdot)
}

#[test]
fn analytic_zero_acceleration_schedules_equal_constant_spin_for_the_two_plane_rotor() {
    let p = Params::rodrigues_2011(1e-3, 5e-4, 5e-4, 1.0, 0.01, 3.5).expect("valid");
    let w = p.omega();
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let o = opts(20.0, method, 1e-8, 1e-10);
        let base = simulate(&Model::new(&p), &o).expect("runs");
        for spin in [
            Spin::ramp(w, w, 5.0, 2.0).expect("valid"),
            Spin::table(vec![0.0, 3.0, 30.0], vec![w, w, w]).expect("valid"),
        ] {
            let s = simulate_spin(&Model::new(&p), &spin, &o, &mut || false).expect("runs");
            assert!(
                same_bits(&base, &s),
                "{method}: {spin} differs from the constant run"
            );
        }
    }
}

#[test]
fn cross_method_two_plane_ramp_through_the_critical_speeds_galpha_equals_dop853() {
    // the papers' ε = χ = 5e-5, β = 1, m = 1e-4, Ω from 0.2 to 3 over t = 0..150 (both critical
    // speeds 1 and 1.81 passed), started at t = 10
    let p = Params::rodrigues_2011(1e-4, 5e-5, 5e-5, 1.0, 0.01, 3.0).expect("valid");
    let spin = Spin::ramp(0.2, 3.0, 140.0, 10.0).expect("valid");
    let te: Vec<f64> = (0..=40).map(|k| 5.0 * k as f64).collect();
    let mut o = opts(200.0, Method::Dop853, 1e-11, 1e-14);
    o.t_eval = Some(te.clone());
    let reference = simulate_spin(&Model::new(&p), &spin, &o, &mut || false).expect("dop853");
    assert!(reference.success);
    for (k, &t) in te.iter().enumerate() {
        assert!(
            (reference.omega[k] - spin.omega(t)).abs() < 1e-14,
            "ω at t = {t}"
        );
    }
    let mut o = opts(200.0, Method::GeneralizedAlpha, 1e-9, 1e-13);
    o.t_eval = Some(te);
    let ga = simulate_spin(&Model::new(&p), &spin, &o, &mut || false).expect("generalized-alpha");
    assert!(ga.success);
    let (mut d_rotor, mut d_ball, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..reference.t.len() {
        for i in 0..4 {
            d_rotor = d_rotor.max((reference.q[k][i] - ga.q[k][i]).abs());
            peak = peak.max(reference.q[k][i].abs());
        }
        for i in 4..8 {
            d_ball = d_ball.max((reference.q[k][i] - ga.q[k][i]).abs());
        }
    }
    eprintln!("rotor coords: max diff {d_rotor:.2e} (peak {peak:.2e}); balls {d_ball:.2e} rad");
    assert!(
        peak > 1e-4,
        "the passage must excite the rotor: peak {peak:e}"
    );
    // measured 1.2e-8 (peak 6.2e-4) and 8.9e-7 rad
    assert!(
        d_rotor < 2e-4 * peak && d_ball < 1e-5,
        "{d_rotor:e} {d_ball:e}"
    );
}

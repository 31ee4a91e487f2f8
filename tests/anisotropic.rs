//! Anisotropic and cross-coupled supports (issue 23): the time-periodic spinning-frame terms.
//!
//! * analytic: the anisotropic terms' tangents (∂/∂q, ∂/∂q̇, and under a motor the θ column and
//!   row) equal central differences of the residual at several spin angles, on the paper's
//!   rotor (translation and tilt pairs) with every kind of support term; the supports' reaction
//!   torque is −∂V/∂θ of their potential; a support that is isotropic to the tolerance is not
//!   split (today's path, bit for bit);
//! * cross-method: the anisotropic Jeffcott rotor without balls, simulated in the spinning frame,
//!   settles on the closed-form elliptic whirl of the stationary frame
//!   `(K − Ω² M + iΩ C) X = m ε Ω² (1, −i)`, for both integrators; a run-up's spin angle
//!   integrates ω.

use abbsim::core::integrate::{Method, SimOptions, simulate, simulate_spin};
use abbsim::core::model::rotors::stationary::StationaryRotor;
use abbsim::core::model::{Imbalance, MechanicalSystem, SpinState};
use abbsim::core::model::{jeffcott, stodola_green};
use abbsim::core::spin::{Driven, Scheduled};
use abbsim::core::stability::{Problem, Verdict, analyze};
use abbsim::core::{Model, Param, Params, RotorKind, Spin};
use nalgebra::Complex;

type Complex64 = Complex<f64>;

/// The stationary rotor `r` with its translation pair (0, 1) given the support terms
/// (kxx, kxy, kyx, kyy) and (cxx, cxy, cyx, cyy) added to its own.
fn with_supports(mut r: StationaryRotor, k: [f64; 4], c: [f64; 4]) -> StationaryRotor {
    let n = r.coords.len();
    for (e, (kv, cv)) in [(0, 0), (0, 1), (1, 0), (1, 1)]
        .iter()
        .zip(k.iter().zip(&c))
    {
        r.stiffness[e.0 * n + e.1] += kv;
        r.damping[e.0 * n + e.1] += cv;
    }
    StationaryRotor::new(
        r.coords,
        r.mass,
        r.stiffness,
        r.damping,
        r.damping_rotating,
        r.gyroscopic,
        r.nodes,
        r.polar_inertia,
    )
    .expect("valid supports")
}

/// The stationary rotor `r` with its supports' stiffness and damping scaled by `fx` in the
/// x–z plane (x and the rotation about y, β) and by `fy` in the y–z plane (y, α): anisotropic
/// supports that stay positive definite (the paper's shaft couples translation and tilt
/// strongly, so changing a translation entry alone can make the stiffness indefinite).
fn scaled_planes(mut r: StationaryRotor, fx: f64, fy: f64) -> StationaryRotor {
    let n = r.coords.len();
    let mut plane = vec![0.0; n];
    for node in &r.nodes {
        plane[node.translation[0]] = fx;
        plane[node.translation[1]] = fy;
        if let Some([a, b]) = node.tilt {
            plane[a] = fy;
            plane[b] = fx;
        }
    }
    for i in 0..n {
        for j in 0..n {
            let f = if plane[i] == plane[j] {
                plane[i]
            } else {
                (plane[i] * plane[j]).sqrt()
            };
            r.stiffness[i * n + j] *= f;
            r.damping[i * n + j] *= f;
        }
    }
    r
}

/// The paper's rotor at `ratio` ω0 with anisotropic, cross-coupled supports on the disk's
/// translation (and its own races and imbalance).
fn paper_aniso(ratio: f64) -> Model {
    paper_aniso_with(ratio, true)
}

/// [`paper_aniso`] with (`cross`) or without cross-coupling (then kxy = kyx: symmetric supports).
fn paper_aniso_with(ratio: f64, cross: bool) -> Model {
    let p = Params::paper().with(Param::OmegaRatio, ratio).expect("ok");
    let st = stodola_green::stationary(&p);
    let k = st.stiffness[0];
    let c = st.damping[0].max(1e-3 * k / p.omega0());
    // x–z plane 30 % stiffer, y–z plane 20 % softer; cross-coupled translation terms
    let st = scaled_planes(st, 1.3, 0.8);
    let kyx = if cross { -0.02 * k } else { 0.05 * k };
    let r = with_supports(
        st,
        [0.0, 0.05 * k, kyx, 0.0],
        [0.1 * c, 0.1 * c, 0.1 * c, -0.1 * c],
    );
    let lr = r.to_spinning().expect("spinning");
    assert!(lr.is_anisotropic());
    let base = Model::new(&p);
    Model::from_parts(
        lr,
        base.races().to_vec(),
        base.imbalance().clone(),
        p.omega(),
    )
    .expect("model")
}

/// Central-difference check of a system's tangents at (t, q, q̇, q̈) (row-scaled tolerance).
///
/// Only the first `rows` rows are checked: a motor's θ row is itself central differences of the
/// drive torque (`Driven::tangents`), so comparing it with central differences tests nothing.
fn check_tangents<S: MechanicalSystem>(
    sys: &S,
    t: f64,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    rows: usize,
    what: &str,
) {
    let d = sys.ndof();
    let residual = |q: &[f64], qd: &[f64]| -> Vec<f64> {
        let mut m = vec![0.0; d * d];
        let mut f = vec![0.0; d];
        sys.mass_force(t, q, qd, &mut m, &mut f);
        (0..d)
            .map(|i| f[i] + (0..d).map(|j| m[i * d + j] * qdd[j]).sum::<f64>())
            .collect()
    };
    let (mut dq, mut dqd) = (vec![0.0; d * d], vec![0.0; d * d]);
    sys.tangents(t, q, qd, qdd, &mut dq, &mut dqd);
    let r0 = residual(q, qd);
    let scale: Vec<f64> = (0..d)
        .map(|i| {
            r0[i].abs()
                + (0..d)
                    .map(|j| (dq[i * d + j] * q[j]).abs() + (dqd[i * d + j] * qd[j]).abs())
                    .sum::<f64>()
                + 1e-30
        })
        .collect();
    for j in 0..d {
        for (which, x, tan) in [(0, q, &dq), (1, qd, &dqd)] {
            let h = 1e-6 * x[j].abs().max(1e-3);
            let mut xp = x.to_vec();
            let mut xm = x.to_vec();
            xp[j] += h;
            xm[j] -= h;
            let (rp, rm) = if which == 0 {
                (residual(&xp, qd), residual(&xm, qd))
            } else {
                (residual(q, &xp), residual(q, &xm))
            };
            for i in 0..rows {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                let an = tan[i * d + j];
                let tol = 1e-6 * (fd.abs() + an.abs()) + 1e-8 * scale[i] / x[j].abs().max(1e-3);
                assert!(
                    (fd - an).abs() <= tol,
                    "{what}: d{}[{i}][{j}] analytic {an:e} vs central difference {fd:e}",
                    if which == 0 { "q" } else { "qd" }
                );
            }
        }
    }
}

fn state(d: usize, seed: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let f = |i: usize, k: f64| ((i as f64 + 1.0) * (seed + k)).sin();
    let q: Vec<f64> = (0..d)
        .map(|i| {
            if i < 4 {
                1e-3 * f(i, 0.3)
            } else {
                3.0 * f(i, 0.7)
            }
        })
        .collect();
    let qd: Vec<f64> = (0..d)
        .map(|i| {
            if i < 4 {
                0.05 * f(i, 1.1)
            } else {
                20.0 * f(i, 1.9)
            }
        })
        .collect();
    let qdd: Vec<f64> = (0..d)
        .map(|i| {
            if i < 4 {
                5.0 * f(i, 2.3)
            } else {
                300.0 * f(i, 2.9)
            }
        })
        .collect();
    (q, qd, qdd)
}

#[test]
fn analytic_aniso_tangents_equal_central_differences_constant_ramp_and_motor() {
    let m = paper_aniso(3.0);
    let d = m.ndof();
    let w = m.omega();
    for (k, t) in [0.0, 0.37 / w, 1.9 / w, 123.4 / w].iter().enumerate() {
        let (q, qd, qdd) = state(d, 0.4 + k as f64);
        check_tangents(&m, *t, &q, &qd, &qdd, d, &format!("constant spin, t = {t}"));
    }
    let spin = Spin::ramp(w, 2.0 * w, 0.5, 0.1).expect("ramp");
    let sch = Scheduled::for_model(&m, &spin).expect("scheduled");
    for t in [0.05, 0.3, 0.55] {
        sch.begin_step(t);
        let (q, qd, qdd) = state(d, 2.0 + t);
        check_tangents(&sch, t, &q, &qd, &qdd, d, &format!("ramp, t = {t}"));
    }
    let motor = Spin::motor(0.5, 2.0 * w, 0.5 * w, 1e-4).expect("motor");
    let drv = Driven::new(&m, motor.as_motor().expect("motor")).expect("driven");
    for th in [0.0, 0.7, 2.2] {
        let (mut q, mut qd, mut qdd) = state(d, 5.0 + th);
        q.push(th);
        qd.push(1.3 * w);
        qdd.push(40.0);
        // the q rows with their θ and ω columns (the anisotropic θ column is analytic)
        check_tangents(&drv, 0.0, &q, &qd, &qdd, d, &format!("motor, theta = {th}"));
    }
}

/// The supports' reaction torque is ∂V/∂θ of their potential V = ½ qᵀ K_s(θ) q (symmetric
/// supports, at rest in the spinning frame), by central differences in θ.
#[test]
fn analytic_support_reaction_torque_is_the_theta_derivative_of_the_potential() {
    let p = Params::paper().with_rotor(RotorKind::Jeffcott);
    let st = jeffcott::stationary(&p);
    let k = st.stiffness[0];
    let r = with_supports(st, [0.4 * k, 0.1 * k, 0.1 * k, -0.25 * k], [0.0; 4]);
    let m = Model::from_parts(
        r.to_spinning().expect("ok"),
        vec![],
        Imbalance::none(2),
        300.0,
    )
    .expect("model");
    let q = [1.3e-3, -0.4e-3];
    let qd = [0.0, 0.0];
    let potential = |theta: f64| {
        let mut mass = vec![0.0; 4];
        let mut f = vec![0.0; 2];
        // at ω = 0 the force is K_s(θ) q (no frame terms)
        m.mass_force_spin(SpinState::new(0.0, 0.0, theta), &q, &qd, &mut mass, &mut f);
        0.5 * (q[0] * f[0] + q[1] * f[1])
    };
    for theta in [0.0, 0.4, 1.7, 3.0] {
        let h = 1e-5;
        let dv = (potential(theta + h) - potential(theta - h)) / (2.0 * h);
        let tau = m.aniso_torque(SpinState::new(0.0, 0.0, theta), &q, &qd);
        assert!(
            (tau - dv).abs() <= 1e-8 * dv.abs().max(1e-12),
            "theta {theta}: {tau} vs {dv}"
        );
        assert!(tau.abs() > 0.0);
    }
}

/// A support anisotropic below the structure tolerance is used as it is: no split, the
/// spinning-frame rotor is today's, entry for entry.
#[test]
fn analytic_support_isotropic_to_the_tolerance_is_not_split() {
    let p = Params::paper();
    let st = stodola_green::stationary(&p);
    let k = st.stiffness[0];
    let tiny = with_supports(st.clone(), [1e-12 * k, 0.0, 0.0, 0.0], [0.0; 4]);
    assert!(!tiny.is_anisotropic());
    let a = tiny.to_spinning().expect("ok");
    assert!(!a.is_anisotropic() && a.stiffness_aniso.is_empty());
    let mut want = st.to_spinning().expect("ok");
    want.stiffness[0] += 1e-12 * k;
    assert_eq!(a, want);
}

/// Anisotropic Jeffcott rotor without balls: the spinning-frame simulation settles on the
/// stationary frame's closed-form elliptic whirl.
#[test]
fn cross_method_aniso_jeffcott_settles_on_the_closed_form_elliptic_whirl() {
    let p = Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::ZetaT, 0.15)
        .expect("ok");
    let st = jeffcott::stationary(&p);
    let (mm, k, c) = (st.mass[0], st.stiffness[0], st.damping[0]);
    let dk = [0.35 * k, 0.08 * k, -0.05 * k, -0.3 * k];
    let dc = [0.4 * c, 0.1 * c, 0.1 * c, -0.2 * c];
    let r = with_supports(st, dk, dc);
    let (kk, cc) = (r.stiffness.clone(), r.damping.clone());
    let me = p.mass_rotor() * p.eccentricity();
    let lr = r.to_spinning().expect("ok");
    let w = 1.4 * p.omega0();
    let mut imb = Imbalance::none(2);
    imb.add_static(&lr, 0, me, 0.0).expect("imbalance");
    let model = Model::from_parts(lr, vec![], imb, w).expect("model");
    // closed form: (K − Ω²M + iΩC) X = mε Ω² (1, −i), complex 2 x 2
    type C = (f64, f64);
    let a = |i: usize, j: usize| -> C {
        (
            kk[i * 2 + j] - if i == j { w * w * mm } else { 0.0 },
            w * cc[i * 2 + j],
        )
    };
    let mul = |x: C, y: C| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let sub = |x: C, y: C| (x.0 - y.0, x.1 - y.1);
    let div = |x: C, y: C| {
        let n = y.0 * y.0 + y.1 * y.1;
        ((x.0 * y.0 + x.1 * y.1) / n, (x.1 * y.0 - x.0 * y.1) / n)
    };
    let f = [(me * w * w, 0.0), (0.0, -me * w * w)];
    let det = sub(mul(a(0, 0), a(1, 1)), mul(a(0, 1), a(1, 0)));
    let x0 = div(sub(mul(f[0], a(1, 1)), mul(a(0, 1), f[1])), det);
    let x1 = div(sub(mul(a(0, 0), f[1]), mul(a(1, 0), f[0])), det);
    let zeta = 0.15;
    let t_end = 30.0 / (zeta * p.omega0());
    let period = 2.0 * std::f64::consts::PI / w;
    let ts: Vec<f64> = (0..16)
        .map(|i| t_end - period * i as f64 / 16.0)
        .rev()
        .collect();
    for method in [Method::Dop853, Method::GeneralizedAlpha] {
        let mut o = SimOptions::new(t_end);
        o.y0 = Some(vec![0.0; 4]);
        o.t_eval = Some(ts.clone());
        o.method = method;
        o.rtol = 1e-10;
        o.atol = 1e-14;
        let sol = simulate(&model, &o).expect("run");
        assert!(sol.success, "{method:?}");
        let amp = (x0.0.hypot(x0.1)).max(x1.0.hypot(x1.1));
        for (t, q) in sol.t.iter().zip(&sol.q) {
            let th = w * t;
            let (s, co) = th.sin_cos();
            // stationary x = R(θ) q
            let (xs, ys) = (co * q[0] - s * q[1], s * q[0] + co * q[1]);
            let (e, ei) = (th.cos(), th.sin());
            let want = (x0.0 * e - x0.1 * ei, x1.0 * e - x1.1 * ei);
            let err = (xs - want.0).abs().max((ys - want.1).abs());
            assert!(
                err <= 1e-6 * amp,
                "{method:?} t = {t}: error {err:e} of {amp:e}"
            );
        }
        // the whirl is elliptic: the spinning-frame radius is not constant
        let r: Vec<f64> = sol.q.iter().map(|q| q[0].hypot(q[1])).collect();
        let (lo, hi) = r
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
        assert!(hi - lo > 0.05 * hi, "{lo} {hi}");
    }
}

/// Under a run-up the supports turn with the integrated spin angle: the anisotropic Jeffcott
/// rotor (no balls) run at a constant speed as a one-knot table equals the constant-spin run.
#[test]
fn cross_method_schedule_angle_equals_constant_spin_angle() {
    let p = Params::paper().with_rotor(RotorKind::Jeffcott);
    let st = jeffcott::stationary(&p);
    let k = st.stiffness[0];
    let r = with_supports(st, [0.3 * k, 0.0, 0.0, -0.3 * k], [0.0; 4]);
    let lr = r.to_spinning().expect("ok");
    let w = 2.0 * p.omega0();
    let mut imb = Imbalance::none(2);
    imb.add_static(&lr, 0, p.mass_rotor() * p.eccentricity(), 0.0)
        .expect("imb");
    let model = Model::from_parts(lr, vec![], imb, w).expect("model");
    let mut o = SimOptions::new(0.2);
    o.y0 = Some(vec![0.0; 4]);
    o.t_eval = Some((1..=20).map(|i| 0.01 * i as f64).collect());
    o.method = Method::Dop853;
    o.rtol = 1e-11;
    o.atol = 1e-15;
    let a = simulate(&model, &o).expect("constant");
    // the same speed as a ramp from w to w that starts at 0.05 s: θ must still be ω t
    let spin = Spin::table(vec![0.0, 0.05, 0.3], vec![w, w, w]).expect("table");
    let b = simulate_spin(&model, &spin, &o, &mut || false).expect("table");
    for (qa, qb) in a.q.iter().zip(&b.q) {
        for (x, y) in qa.iter().zip(qb) {
            assert!((x - y).abs() <= 1e-9 * 1e-3, "{x} vs {y}");
        }
    }
}

/// Greedy pairing of two lists of complex numbers: the largest distance of each `a` from its
/// nearest unused `b`, relative to max(1, |a|).
fn pair_distance(a: &[Complex64], b: &[Complex64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let (k, dist) = b
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, y)| (k, (x - y).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .expect("one left");
        used[k] = true;
        worst = worst.max(dist / x.norm().max(1.0));
    }
    worst
}

/// Isotropic supports: the Floquet machinery (monodromy by the 8th-order scheme over T = π/Ω)
/// gives multipliers exp(λT) of the autonomous eigenvalues (1e-8) and the same verdict and
/// abscissa, at a stable and an unstable speed; with more balls too.
#[test]
fn analytic_isotropic_floquet_multipliers_are_exp_lambda_t() {
    for (n, ratios) in [(2usize, [0.8, 3.0]), (3, [0.9, 4.0])] {
        let p = Params::paper().with(Param::NBalls, n as f64).expect("ok");
        let pr = Problem::new(&Model::new(&p));
        let w0 = pr.omega0();
        for r in ratios {
            let a = pr.analyze(r * w0).expect("autonomous");
            let f = pr.analyze_floquet(r * w0).expect("floquet");
            let t = f.period.expect("period");
            assert!((t - std::f64::consts::PI / (r * w0)).abs() <= 1e-15 * t);
            let want: Vec<Complex64> = a.eigenvalues.iter().map(|l| (l * t).exp()).collect();
            let dist = pair_distance(&want, &f.multipliers);
            assert!(
                dist <= 1e-8,
                "n = {n}, {r} w0: multipliers off exp(lambda T) by {dist:e}"
            );
            assert_eq!(f.verdict, a.verdict, "n = {n}, {r} w0");
            assert!(
                (f.abscissa - a.abscissa).abs() <= 1e-8 * a.abscissa.abs().max(1.0),
                "{} vs {}",
                f.abscissa,
                a.abscissa
            );
            assert_eq!(f.structural_zeros, a.structural_zeros);
        }
    }
}

/// Anisotropic supports: the monodromy of the variational equations equals central
/// differences of the non-linear flow over one period (the scaled model, DOP853 at 1e-12), and
/// so do its multipliers.
#[test]
fn cross_method_monodromy_equals_finite_differences_of_the_flow() {
    let m = paper_aniso(2.5);
    let pr = Problem::new(&m);
    let w = m.omega();
    let (phi, steps) = pr.monodromy_at(w, &mut || false).expect("monodromy");
    assert!(steps >= 8);
    let sm = &pr.scaled().model;
    let q_eq = sm.balanced_state().expect("balanced");
    let d = sm.ndof();
    let ws = sm.omega();
    let period = std::f64::consts::PI / ws;
    let flow = |y0: Vec<f64>| -> Vec<f64> {
        let mut o = SimOptions::new(period);
        o.y0 = Some(y0);
        o.t_eval = Some(vec![period]);
        o.method = Method::Dop853;
        o.rtol = 1e-12;
        o.atol = 1e-16;
        let sol = simulate(sm, &o).expect("flow");
        let mut y = sol.q[0].clone();
        y.extend_from_slice(&sol.qdot[0]);
        y
    };
    let h = 1e-6;
    let mut fd = nalgebra::DMatrix::<f64>::zeros(2 * d, 2 * d);
    for j in 0..2 * d {
        let mut yp: Vec<f64> = q_eq
            .iter()
            .copied()
            .chain(std::iter::repeat_n(0.0, d))
            .collect();
        let mut ym = yp.clone();
        yp[j] += h;
        ym[j] -= h;
        let (fp, fm) = (flow(yp), flow(ym));
        for i in 0..2 * d {
            fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let err = (&phi - &fd).abs().max();
    let size = phi.abs().max();
    assert!(
        err <= 1e-6 * size,
        "monodromy vs flow differences: {err:e} of {size:e}"
    );
    let ev = |a: &nalgebra::DMatrix<f64>| abbsim::core::stability::eigenvalues_of(a).expect("eig");
    let dist = pair_distance(&ev(&phi), &ev(&fd));
    assert!(dist <= 1e-5, "multipliers: {dist:e}");
}

/// The Floquet verdict agrees with long simulations from near the balanced state: over many
/// periods the non-linear flow (the scaled model, DOP853) follows the Floquet propagation
/// `δ_k = Φ^k δ_0` of the monodromy matrix, and the perturbation grows at an unstable speed
/// and decays at a stable one, by a factor near exp(abscissa · t).
#[test]
fn cross_method_floquet_verdict_agrees_with_long_simulations() {
    // (speed, cross-coupled, verdict, initial size, |ln| change), scaled units: the relative
    // error of the non-linear terms is about 1.6 × the largest perturbation (measured), and the
    // integration error of the O(1) ball angles about 4e-15 per period, absolute; both stay
    // below 1e-4 of the perturbation over the run
    for (ratio, cross, want, size, change) in [
        (1.0, true, Verdict::Unstable, 1e-10, 7.0),
        (3.0, false, Verdict::Stable, 1e-7, 6.0),
    ] {
        let m = paper_aniso_with(ratio, cross);
        let rep = analyze(&m).expect("floquet");
        assert_eq!(rep.verdict, want, "{ratio} w0");
        let pr = Problem::new(&m);
        let (phi, _) = pr
            .monodromy_at(m.omega(), &mut || false)
            .expect("monodromy");
        let sm = &pr.scaled().model;
        let q_eq = sm.balanced_state().expect("balanced");
        let d = sm.ndof();
        let t = std::f64::consts::PI / sm.omega();
        let mut y0: Vec<f64> = q_eq.clone();
        y0.extend(std::iter::repeat_n(0.0, d));
        let mut delta = nalgebra::DVector::<f64>::zeros(2 * d);
        for (i, v) in [(0, 1.0), (1, -0.5), (4, 0.7), (d + 2, 0.3)] {
            delta[i] = size * v;
            y0[i] += size * v;
        }
        let periods = (change / (rep.abscissa / pr.omega0() * t).abs()).ceil() as usize;
        let mut o = SimOptions::new(periods as f64 * t);
        o.y0 = Some(y0);
        o.t_eval = Some((1..=periods).map(|k| k as f64 * t).collect());
        o.method = Method::Dop853;
        o.rtol = 1e-12;
        o.atol = 1e-18;
        let sol = simulate(sm, &o).expect("run");
        let start = delta.norm();
        let mut worst = 0.0f64;
        for k in 0..periods {
            delta = &phi * &delta;
            let sim = nalgebra::DVector::from_iterator(
                2 * d,
                (0..d)
                    .map(|i| sol.q[k][i] - q_eq[i])
                    .chain((0..d).map(|i| sol.qdot[k][i])),
            );
            worst = worst.max((&sim - &delta).norm() / delta.norm());
        }
        assert!(
            worst <= 1e-4,
            "{ratio} w0: flow vs Floquet propagation {worst:e}"
        );
        let growth = (delta.norm() / start).ln();
        let predicted = rep.abscissa / pr.omega0() * periods as f64 * t;
        assert!(
            growth * predicted > 0.0 && growth.abs() >= 0.5 * change,
            "{ratio} w0: {growth} vs {predicted}"
        );
    }
}

/// The anisotropic Jeffcott rotor without balls: its two critical speeds are √(kxx/M) and
/// √(kyy/M) (undamped, principal axes x and y), its Campbell lines are flat at those
/// frequencies, and the per-direction approximation is exact for it (no gyroscopic coupling).
#[test]
fn analytic_aniso_jeffcott_split_criticals_are_sqrt_k_over_m() {
    use abbsim::core::modal::{campbell, critical_speeds, critical_speeds_per_direction};
    let p = Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::ZetaT, 0.0)
        .expect("ok");
    let st = jeffcott::stationary(&p);
    let (mm, k) = (st.mass[0], st.stiffness[0]);
    let r = with_supports(st, [0.3 * k, 0.0, 0.0, -0.25 * k], [0.0; 4]);
    let model = Model::from_parts(
        r.to_spinning().expect("ok"),
        vec![],
        Imbalance::none(2),
        0.0,
    )
    .expect("model");
    let (wx, wy) = ((1.3 * k / mm).sqrt(), (0.75 * k / mm).sqrt());
    let got = critical_speeds(&model, 0.0, 2.0 * wx).expect("criticals");
    assert_eq!(got.len(), 2, "{got:?}");
    assert!((got[0] - wy).abs() <= 1e-9 * wy, "{} vs {wy}", got[0]);
    assert!((got[1] - wx).abs() <= 1e-9 * wx, "{} vs {wx}", got[1]);
    let (px, py) = critical_speeds_per_direction(&model, 0.0, 2.0 * wx).expect("per direction");
    assert!(px.len() == 1 && (px[0] - wx).abs() <= 1e-9 * wx, "{px:?}");
    assert!(py.len() == 1 && (py[0] - wy).abs() <= 1e-9 * wy, "{py:?}");
    let speeds: Vec<f64> = (0..5).map(|i| 0.5 * wx * i as f64).collect();
    let c = campbell(&model, &speeds, false).expect("campbell");
    for i in 0..speeds.len() {
        let f = &c.frequency[i * c.n_modes..(i + 1) * c.n_modes];
        assert!(
            (f[0] - wy).abs() <= 1e-9 * wy && (f[1] - wx).abs() <= 1e-9 * wx,
            "{f:?}"
        );
    }
}

/// The anisotropic Jeffcott rotor's unbalance response equals the closed form of the stationary
/// frame: per direction `X = (K − Ω²M + iΩC)⁻¹ mε Ω² (1, −i)`, forward and backward circles
/// `A = (X_x + i X_y)/2`, `B = (X̄_x + i X̄_y)/2`; the whirl is backward between the criticals.
#[test]
fn analytic_aniso_unbalance_response_equals_the_closed_form() {
    use abbsim::core::modal::unbalance_response;
    let p = Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::ZetaT, 0.02)
        .expect("ok");
    let st = jeffcott::stationary(&p);
    let (mm, k, c) = (st.mass[0], st.stiffness[0], st.damping[0]);
    let r = with_supports(
        st,
        [0.3 * k, 0.04 * k, 0.04 * k, -0.25 * k],
        [0.2 * c, 0.0, 0.0, -0.1 * c],
    );
    let (kk, cc) = (r.stiffness.clone(), r.damping.clone());
    let me = p.mass_rotor() * p.eccentricity();
    let lr = r.to_spinning().expect("ok");
    let mut imb = Imbalance::none(2);
    imb.add_static(&lr, 0, me, 0.0).expect("imb");
    let model = Model::from_parts(lr, vec![], imb, 0.0).expect("model");
    let w0 = p.omega0();
    let ws: Vec<f64> = (0..=60).map(|i| 0.03 * w0 * i as f64).collect();
    let resp = unbalance_response(&model, &ws).expect("response");
    let mut backward_between = 0;
    for (n, &w) in ws.iter().enumerate() {
        let a = |i: usize, j: usize| {
            Complex64::new(
                kk[i * 2 + j] - if i == j { w * w * mm } else { 0.0 },
                w * cc[i * 2 + j],
            )
        };
        let f = [
            Complex64::new(me * w * w, 0.0),
            Complex64::new(0.0, -me * w * w),
        ];
        let det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
        let x = (f[0] * a(1, 1) - a(0, 1) * f[1]) / det;
        let y = (a(0, 0) * f[1] - a(1, 0) * f[0]) / det;
        let i1 = Complex64::new(0.0, 1.0);
        let (fa, fb) = (
            ((x + i1 * y) / 2.0).norm(),
            ((x.conj() + i1 * y.conj()) / 2.0).norm(),
        );
        let scale = x.norm().max(y.norm()).max(1e-300);
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() <= 1e-10 * scale,
                "{w}: {what} {got:e} vs {want:e}"
            );
        };
        close(resp.amplitude_x[0][n], x.norm(), "amplitude_x");
        close(resp.amplitude_y[0][n], y.norm(), "amplitude_y");
        close(resp.forward[0][n], fa, "forward");
        close(resp.backward[0][n], fb, "backward");
        close(resp.amplitude[0][n], fa + fb, "major semi-axis");
        if w > 0.0 {
            let d = (resp.phase_x[0][n] - x.arg()).rem_euclid(std::f64::consts::TAU);
            assert!(d.min(std::f64::consts::TAU - d) <= 1e-9, "{w}: phase_x");
            let d = (resp.phase_y[0][n] - y.arg()).rem_euclid(std::f64::consts::TAU);
            assert!(d.min(std::f64::consts::TAU - d) <= 1e-9, "{w}: phase_y");
        }
        if resp.backward[0][n] > resp.forward[0][n] {
            backward_between += 1;
            // backward whirl only between the split criticals (≈ 0.87 and 1.14 ω0)
            assert!(
                w > 0.8 * w0 && w < 1.2 * w0,
                "backward whirl at {} w0",
                w / w0
            );
        }
    }
    assert!(backward_between >= 3, "{backward_between}");
}

/// The anisotropic paper rotor (tilting disk, gyroscopic) without balls: `unbalance_response`
/// equals the steady state of a simulation, in the stationary frame, at a speed between its
/// split criticals.
#[test]
fn cross_method_aniso_unbalance_response_equals_simulation_steady_state() {
    use abbsim::core::modal::unbalance_response;
    let p = Params::paper()
        .with(Param::ZetaT, 0.1)
        .expect("ok")
        .with(Param::ZetaR, 0.1)
        .expect("ok");
    let st = scaled_planes(stodola_green::stationary(&p), 1.3, 0.7);
    let r = with_supports(st, [0.0; 4], [0.0; 4]);
    let lr = r.to_spinning().expect("ok");
    let base = Model::new(&p);
    let nr = lr.ndof();
    let imb = Imbalance {
        omega2: base.imbalance().omega2[..nr].to_vec(),
        omega_dot: base.imbalance().omega_dot[..nr].to_vec(),
        polar_inertia: base.imbalance().polar_inertia,
    };
    let w = 0.9 * p.omega0();
    let model = Model::from_parts(lr, vec![], imb, w).expect("model");
    let resp = unbalance_response(&model, &[w]).expect("response");
    let t_end = 40.0 / (0.1 * p.omega0());
    let period = 2.0 * std::f64::consts::PI / w;
    let ts: Vec<f64> = (0..64)
        .map(|i| t_end - period * i as f64 / 64.0)
        .rev()
        .collect();
    let mut o = SimOptions::new(t_end);
    o.y0 = Some(vec![0.0; 2 * nr]);
    o.t_eval = Some(ts);
    o.method = Method::Dop853;
    o.rtol = 1e-10;
    o.atol = 1e-15;
    let sol = simulate(&model, &o).expect("run");
    let (mut xmax, mut ymax, mut rmax) = (0.0f64, 0.0f64, 0.0f64);
    for (t, q) in sol.t.iter().zip(&sol.q) {
        let (s, co) = (w * t).sin_cos();
        let (x, y) = (co * q[0] - s * q[1], s * q[0] + co * q[1]);
        xmax = xmax.max(x.abs());
        ymax = ymax.max(y.abs());
        rmax = rmax.max(x.hypot(y));
    }
    // the maxima over 64 samples of a period: within 1 − cos(π/64) of the amplitudes
    let tol = 2e-3;
    for (got, want, what) in [
        (xmax, resp.amplitude_x[0][0], "x"),
        (ymax, resp.amplitude_y[0][0], "y"),
        (rmax, resp.amplitude[0][0], "major semi-axis"),
    ] {
        assert!(
            got <= want * (1.0 + 1e-6) && got >= want * (1.0 - tol),
            "{what}: simulated {got:e} vs response {want:e}"
        );
    }
    assert!(
        resp.amplitude_x[0][0] > 1.2 * resp.amplitude_y[0][0]
            || resp.amplitude_y[0][0] > 1.2 * resp.amplitude_x[0][0]
    );
}

/// Floquet special points along the speed: at every change of verdict one multiplier sits on
/// the unit circle (to the bisection's resolution), its kind follows from its angle, and the
/// frequency of the motion it starts is |arg ρ| / T; isotropic supports are refused (their
/// special points are Hopf points).
#[test]
fn analytic_floquet_points_sit_on_the_unit_circle() {
    use abbsim::core::stability::{FloquetKind, floquet_points_with_cancel};
    // (ω/ω0 of the model's own ω0, its lowest natural frequency: 116 rad/s here)
    let m = paper_aniso_with(3.0, false);
    let pts = floquet_points_with_cancel(&m, 2.5, 5.0, &mut || false).expect("points");
    assert!(pts.len() == 3, "{pts:?}");
    for f in &pts {
        assert!((f.multiplier.norm() - 1.0).abs() <= 1e-5, "{f:?}");
        let angle = f.multiplier.arg().abs();
        let want = if angle <= 1e-3 {
            FloquetKind::Fold
        } else if std::f64::consts::PI - angle <= 1e-3 {
            FloquetKind::PeriodDoubling
        } else {
            FloquetKind::NeimarkSacker
        };
        assert_eq!(f.kind, want);
        let omega = f.value * abbsim::core::stability::Problem::new(&m).omega0();
        let t = std::f64::consts::PI / omega;
        assert!((f.frequency - angle / t).abs() <= 1e-9 * omega);
        assert!(f.from != f.to);
    }
    let iso = Model::new(&Params::paper());
    assert!(floquet_points_with_cancel(&iso, 0.5, 3.0, &mut || false).is_err());
}

/// Cross-method: the balanced state on anisotropic supports followed as a periodic orbit of
/// the supports' period (the shooting of `cycle_branch`, RK4 on the non-linear equations with
/// the supports' phase as a coordinate) has the Floquet multipliers of `stability` (the
/// 8th-order monodromy of the harmonic state matrix), at a stable and an unstable speed
/// (measured 1.9e-12 and 7.3e-13 with 4 × 600 RK4 steps; asserted 1e-9), and the period π/Ω
/// exactly; a Hopf start is refused on such supports.
#[test]
fn cross_method_balanced_state_as_an_orbit_has_the_floquet_multipliers_of_stability() {
    use abbsim::core::bifurcation::{CycleStart, cycle_branch};
    use abbsim::core::continuation::CycleBranchOptions;
    let opts = CycleBranchOptions {
        steps_per_segment: 600,
        max_points: 2,
        ..CycleBranchOptions::default()
    };
    let mut verdicts = Vec::new();
    for r in [1.1, 1.25] {
        let p = Params::paper()
            .with(Param::Anisotropy, 0.2)
            .and_then(|p| p.with(Param::OmegaRatio, r))
            .expect("ok");
        let rep = analyze(&Model::new(&p)).expect("floquet");
        let br = cycle_branch(
            &p,
            Param::OmegaRatio,
            (r - 1e-3, r + 1e-3),
            CycleStart::Balanced,
            None,
            &opts,
            &mut || false,
        )
        .expect("orbit");
        let i = br.parameter.iter().position(|&v| v == r).expect("start");
        let t = rep.period.expect("period");
        assert!(
            (br.period[i] - t).abs() <= 1e-12 * t,
            "{} vs {t}",
            br.period[i]
        );
        let dist = pair_distance(&rep.multipliers, &br.floquet[i]);
        eprintln!(
            "{r} w0: {:?}, shooting vs monodromy {dist:.2e}",
            rep.verdict
        );
        assert!(
            dist <= 1e-6,
            "at {r} w0: shooting off the monodromy by {dist:e}"
        );
        assert_eq!(br.stable[i], rep.verdict == Verdict::Stable, "at {r} w0");
        verdicts.push(rep.verdict);
    }
    assert!(
        verdicts.contains(&Verdict::Stable) && verdicts.contains(&Verdict::Unstable),
        "{verdicts:?}"
    );
    let p = Params::paper().with(Param::Anisotropy, 0.2).expect("ok");
    let q = Model::new(&p).balanced_state().expect("balanced");
    let err = cycle_branch(
        &p,
        Param::OmegaRatio,
        (0.9, 1.3),
        CycleStart::Hopf {
            parameter: 1.08,
            q: &q,
        },
        None,
        &CycleBranchOptions::default(),
        &mut || false,
    )
    .unwrap_err();
    assert!(err.to_string().contains("Floquet points"), "{err}");
}

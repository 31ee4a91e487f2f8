//! Ball friction in time (issue 24): the rolling resistance in the equations of motion and the
//! true stick law in both integrators.
//!
//! * analytic: the friction terms' tangents equal central differences of the residual in every
//!   mode and law, on a rotor whose races sit off the node plane (the rigid two-plane rotor),
//!   under a prescribed spin with ω̇ ≠ 0 and under a motor (ω a coordinate); μ = 0 is today's
//!   model bit for bit;
//! * cross-method: the final state of a run lies in the stick set computed directly (the held
//!   state's required coefficient ≤ μ_s, its whirl the simulated one), and on the Jeffcott
//!   rotor the simulated residual whirl equals the receptance times the residual imbalance;
//!   the stick and slip events of DOP853 and generalized-α agree;
//! * no fake dead band: the smooth law creeps where the true stick law holds still.

use abbsim::core::friction::{EventKind, Frictional, held};
use abbsim::core::integrate::{Method, SimOptions, simulate, simulate_spin};
use abbsim::core::model::{BallMode, FrictionLaw, MechanicalSystem};
use abbsim::core::spin::{Driven, Scheduled};
use abbsim::core::{Model, Param, Params, RotorKind, Spin};

fn paper_friction(ratio: f64, mu_s: f64, mu_k: f64) -> Params {
    Params::paper()
        .with(Param::OmegaRatio, ratio)
        .expect("ok")
        .with_friction(mu_s, mu_k)
        .expect("ok")
}

/// Central-difference check of a system's tangents at (q, q̇, q̈).
/// Columns in `fixed` (stuck balls: their coordinate is fixed, their column zero) are skipped.
fn check_tangents<S: MechanicalSystem>(
    sys: &S,
    t: f64,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    fixed: &[usize],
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
    // each row's own size: its residual and every term of its linearization (rounding of the
    // differences is about ε · size / h)
    let scale: Vec<f64> = (0..d)
        .map(|i| {
            r0[i].abs()
                + (0..d)
                    .map(|j| (dq[i * d + j] * q[j]).abs() + (dqd[i * d + j] * qd[j]).abs())
                    .sum::<f64>()
                + 1e-30
        })
        .collect();
    for j in (0..d).filter(|j| !fixed.contains(j)) {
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
            for i in 0..d {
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

fn state(d: usize, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q: Vec<f64> = (0..d)
        .map(|i| {
            if i < d - n {
                1e-3 * (0.3 + 0.1 * i as f64)
            } else {
                0.7 + 1.3 * i as f64
            }
        })
        .collect();
    let qd: Vec<f64> = (0..d)
        .map(|i| {
            if i < d - n {
                2e-2 * (0.5 - 0.2 * i as f64)
            } else {
                3.0 - 1.7 * i as f64
            }
        })
        .collect();
    let qdd: Vec<f64> = (0..d).map(|i| 5.0 * (0.4 + 0.3 * i as f64).sin()).collect();
    (q, qd, qdd)
}

#[test]
fn friction_tangents_match_central_differences() {
    let two = Params::rodrigues_2011(0.01, 0.005, 0.005, 1.0, 0.01, 3.0)
        .expect("ok")
        .with_friction(0.02, 0.015)
        .expect("ok");
    for (p, name) in [
        (paper_friction(2.0, 0.03, 0.02), "paper"),
        (two, "rigid two-plane (races off the node plane)"),
    ] {
        let m = Model::new(&p);
        let d = m.ndof();
        let n = m.n_balls();
        let w0 = p.omega0();
        let spin = Spin::ramp(0.5 * w0, 2.0 * w0, 0.5, 0.0).expect("ok");
        let sched = Scheduled::for_model(&m, &spin).expect("ok");
        let (q, qd, qdd) = state(d, n);
        for law in [FrictionLaw::Stick, FrictionLaw::Smooth { velocity: 2.0 }] {
            let fr = Frictional::new(&sched, law).expect("ok");
            let modes: Vec<BallMode> = (0..fr.balls().len())
                .map(|k| [BallMode::Forward, BallMode::Backward, BallMode::Stuck][k % 3])
                .collect();
            fr.set_modes(&modes).expect("ok");
            let fixed: Vec<usize> = if law == FrictionLaw::Stick {
                fr.balls()
                    .iter()
                    .zip(&modes)
                    .filter(|(_, m)| **m == BallMode::Stuck)
                    .map(|(b, _)| b.row)
                    .collect()
            } else {
                Vec::new()
            };
            check_tangents(
                &fr,
                0.2,
                &q,
                &qd,
                &qdd,
                &fixed,
                &format!("{name}, ramp, {law:?}"),
            );
        }
        let spin = Spin::motor(0.01, 3.0 * w0, 0.5 * w0, 0.2).expect("ok");
        let drv = Driven::new(&m, spin.as_motor().expect("ok")).expect("ok");
        let fr = Frictional::new(&drv, FrictionLaw::Stick).expect("ok");
        let modes: Vec<BallMode> = (0..fr.balls().len())
            .map(|k| [BallMode::Backward, BallMode::Forward][k % 2])
            .collect();
        fr.set_modes(&modes).expect("ok");
        let (mut q, mut qd, mut qdd) = state(d, n);
        q.push(0.4);
        qd.push(1.5 * w0);
        qdd.push(30.0);
        check_tangents(&fr, 0.0, &q, &qd, &qdd, &[], &format!("{name}, motor"));
    }
}

fn run(m: &Model, method: Method, t_end: f64, rtol: f64, n_out: usize) -> abbsim::core::Solution {
    let mut o = SimOptions::new(t_end);
    o.method = method;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    o.t_eval = Some(
        (0..=n_out)
            .map(|k| t_end * k as f64 / n_out as f64)
            .collect(),
    );
    let sol = simulate(m, &o).expect("ok");
    assert!(sol.success, "{method}: {}", sol.message);
    sol
}

/// The mode of ball `b` at time t from the event log (the mode after the last event at or
/// before t).
fn mode_at(sol: &abbsim::core::Solution, ball: usize, t: f64) -> BallMode {
    sol.ball_events
        .iter()
        .rev()
        .find(|e| e.ball == ball && e.t <= t)
        .expect("a start event per ball")
        .mode
}

/// Every output strictly inside a stuck interval of a ball has that ball's rate exactly 0 and
/// its angle equal to the angle at the previous such output (no creep).
fn assert_stuck_balls_hold_still(sol: &abbsim::core::Solution, off: usize) {
    let n = sol.n_balls;
    for b in 0..n {
        let mut last: Option<(f64, f64)> = None;
        for k in 0..sol.len() {
            let t = sol.t[k];
            let stuck = mode_at(sol, b, t) == BallMode::Stuck
                && !sol.ball_events.iter().any(|e| e.ball == b && e.t == t);
            if stuck {
                assert_eq!(
                    sol.qdot[k][off + b],
                    0.0,
                    "ball {b} stuck at t = {t} but moves"
                );
                if let Some((t0, phi0)) = last
                    && mode_at(sol, b, t0) == BallMode::Stuck
                    && !sol
                        .ball_events
                        .iter()
                        .any(|e| e.ball == b && e.t > t0 && e.t <= t)
                {
                    assert_eq!(
                        sol.q[k][off + b],
                        phi0,
                        "ball {b} crept from t = {t0} to {t}"
                    );
                }
                last = Some((t, sol.q[k][off + b]));
            } else {
                last = None;
            }
        }
    }
}

#[test]
fn mu_zero_is_todays_model_bit_for_bit() {
    let p = Params::paper().with(Param::OmegaRatio, 3.0).expect("ok");
    let a = Model::new(&p);
    let b = Model::new(&p.with_friction(0.0, 0.0).expect("ok"));
    let c = a.with_friction(0.0, 0.0).expect("ok");
    assert!(!b.has_friction() && !c.has_friction());
    let o = {
        let mut o = SimOptions::new(0.05);
        o.t_eval = Some(vec![0.0, 0.01, 0.05]);
        o
    };
    let (sa, sb, sc) = (
        simulate(&a, &o).expect("ok"),
        simulate(&b, &o).expect("ok"),
        simulate(&c, &o).expect("ok"),
    );
    assert_eq!(sa, sb);
    assert_eq!(sa, sc);
    assert!(sa.ball_events.is_empty());
    // friction on: a different trajectory (the test above can fail)
    let f = simulate(&a.with_friction(0.01, 0.008).expect("ok"), &o).expect("ok");
    assert_ne!(f.q, sa.q);
}

#[test]
fn final_state_lies_in_the_stick_set_and_balls_do_not_creep() {
    let (mu_s, mu_k) = (0.01, 0.008);
    for method in [Method::Dop853, Method::GeneralizedAlpha] {
        let m = Model::new(&paper_friction(3.0, mu_s, mu_k));
        let sol = run(&m, method, 3.0, 1e-8, 300);
        let off = m.rotor_ndof();
        assert!(sol.ball_events.len() > 4, "{method}: too few events");
        assert_stuck_balls_hold_still(&sol, off);
        let k = sol.len() - 1;
        let phi = &sol.q[k][off..];
        for b in 0..m.n_balls() {
            assert_eq!(mode_at(&sol, b, 3.0), BallMode::Stuck, "{method}: ball {b}");
            assert_eq!(sol.qdot[k][off + b], 0.0);
        }
        let h = held(&m, phi).expect("ok");
        for (b, r) in h.ratio.iter().enumerate() {
            assert!(*r <= mu_s, "{method}: ball {b} needs mu_s = {r} > {mu_s}");
        }
        let r = sol.q[k][0].hypot(sol.q[k][1]);
        assert!(
            (r - h.whirl[0]).abs() <= 1e-3 * h.whirl[0],
            "{method}: simulated whirl {r} vs held {}",
            h.whirl[0]
        );
    }
}

#[test]
fn jeffcott_residual_whirl_is_receptance_times_residual_imbalance() {
    let p = Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::OmegaRatio, 2.0)
        .and_then(|p| p.with(Param::ZetaT, 0.05))
        .and_then(|p| p.with_friction(0.01, 0.008))
        .expect("ok");
    let m = Model::new(&p);
    let sol = run(&m, Method::Dop853, 4.0, 1e-10, 400);
    let off = m.rotor_ndof();
    assert_eq!(off, 2);
    let k = sol.len() - 1;
    for b in 0..2 {
        assert_eq!(mode_at(&sol, b, 4.0), BallMode::Stuck);
    }
    let (a, bb) = (sol.q[k][2], sol.q[k][3]);
    let (mm, mb, r, w) = (p.mass_rotor(), p.mass_ball(), p.radius(), p.omega());
    let kk = 12.0 * p.ei() / p.length().powi(3);
    let f2 = (m.imbalance().omega2[0], m.imbalance().omega2[1]);
    // U = f2 + m R Σ e^{iφ}; z = ω² U / (k − (M + 2m) ω² + i c ω)
    let (ux, uy) = (
        f2.0 + mb * r * (a.cos() + bb.cos()),
        f2.1 + mb * r * (a.sin() + bb.sin()),
    );
    let (re, im) = (kk - (mm + 2.0 * mb) * w * w, p.c_t() * w);
    let den = re * re + im * im;
    let (x, y) = (
        w * w * (ux * re + uy * im) / den,
        w * w * (uy * re - ux * im) / den,
    );
    let (xs, ys) = (sol.q[k][0], sol.q[k][1]);
    let err = (xs - x).hypot(ys - y);
    assert!(
        err <= 1e-6 * x.hypot(y),
        "simulated ({xs:e}, {ys:e}) vs closed form ({x:e}, {y:e}): {err:e}"
    );
    // and the balls did not balance: the residual imbalance is not small
    assert!(ux.hypot(uy) > 1e-3 * f2.0.hypot(f2.1));
}

#[test]
fn stick_and_slip_events_do_not_depend_on_the_integrator() {
    let m = Model::new(&paper_friction(3.0, 0.01, 0.008));
    let a = run(&m, Method::Dop853, 0.2, 1e-11, 20);
    let mut worst = Vec::new();
    for rtol in [1e-8, 1e-10] {
        let b = run(&m, Method::GeneralizedAlpha, 0.2, rtol, 20);
        assert_eq!(a.ball_events.len(), b.ball_events.len(), "rtol {rtol}");
        assert!(a.ball_events.len() > 50);
        let mut w = 0.0f64;
        for (x, y) in a.ball_events.iter().zip(&b.ball_events) {
            assert_eq!(
                (x.ball, x.kind, x.mode),
                (y.ball, y.kind, y.mode),
                "at t = {}",
                x.t
            );
            w = w.max((x.t - y.t).abs());
        }
        worst.push(w);
    }
    // 6.0e-7 s at rtol 1e-8 and 2.8e-8 s at 1e-10 when written: the agreement is the
    // generalized-α error, and it shrinks with its tolerance
    assert!(worst[0] < 2e-6, "{worst:?}");
    assert!(worst[1] < worst[0] / 5.0, "{worst:?}");
}

#[test]
fn smooth_law_creeps_where_true_stick_holds_still() {
    let m = Model::new(&paper_friction(3.0, 0.01, 0.008));
    let off = m.rotor_ndof();
    let mut out = Vec::new();
    for law in [FrictionLaw::Stick, FrictionLaw::Smooth { velocity: 0.05 }] {
        let mut o = SimOptions::new(4.0);
        o.method = Method::Dop853;
        o.friction_law = law;
        o.t_eval = Some(vec![0.0, 3.0, 4.0]);
        let sol = simulate(&m, &o).expect("ok");
        assert!(sol.success);
        let drift: f64 = (0..m.n_balls())
            .map(|b| (sol.q[2][off + b] - sol.q[1][off + b]).abs())
            .sum();
        let r = [1, 2].map(|k| sol.q[k][0].hypot(sol.q[k][1]));
        let changes = sol
            .ball_events
            .iter()
            .filter(|e| e.kind != EventKind::Start)
            .count();
        out.push((drift, r, changes));
    }
    let ((d_stick, r_stick, ev_stick), (d_smooth, r_smooth, ev_smooth)) = (out[0], out[1]);
    assert_eq!(d_stick, 0.0, "the true stick law holds the balls still");
    assert!(ev_stick > 0 && ev_smooth == 0);
    assert!(d_smooth > 1e-3, "the smooth law creeps: drift {d_smooth}");
    assert!(
        r_smooth[1] < r_smooth[0],
        "creeping towards balance: {r_smooth:?}"
    );
    let _ = r_stick;
}

#[test]
fn run_up_and_motor_with_friction() {
    let p = paper_friction(3.0, 0.01, 0.008);
    let m = Model::new(&p);
    let w0 = p.omega0();
    let off = m.rotor_ndof();
    let spin = Spin::ramp(0.5 * w0, 3.0 * w0, 1.0, 0.0).expect("ok");
    let mut o = SimOptions::new(3.0);
    o.method = Method::Dop853;
    o.t_eval = Some((0..=300).map(|k| k as f64 * 0.01).collect());
    let sol = simulate_spin(&m, &spin, &o, &mut || false).expect("ok");
    assert!(sol.success, "{}", sol.message);
    assert!(sol.ball_events.iter().any(|e| e.kind == EventKind::Stick));
    assert_stuck_balls_hold_still(&sol, off);
    let k = sol.len() - 1;
    for b in 0..2 {
        assert_eq!(mode_at(&sol, b, 3.0), BallMode::Stuck);
    }
    let h = held(&m, &sol.q[k][off..]).expect("ok");
    assert!(h.ratio.iter().all(|r| *r <= 0.01), "{:?}", h.ratio);
    assert!(sol.torque.iter().all(|t| t.is_finite()));

    let motor = Spin::motor(5.0, 3.5 * w0, 0.5 * w0, 0.0).expect("ok");
    let sol = simulate_spin(&m, &motor, &o, &mut || false).expect("ok");
    assert!(sol.success, "{}", sol.message);
    assert!(sol.ball_events.len() > 2);
    assert_stuck_balls_hold_still(&sol, off);
    assert!(sol.omega.last().expect("ok") > &(0.5 * w0));
}

#[test]
fn friction_inputs_are_checked() {
    let p = Params::paper();
    let e = p
        .with_friction(0.01, 0.02)
        .expect_err("must be refused")
        .to_string();
    assert!(e.contains("mu_kinetic") && e.contains("0.02"), "{e}");
    assert!(
        p.with_friction(-0.1, 0.0)
            .expect_err("must be refused")
            .to_string()
            .contains("mu_static")
    );
    assert!(p.with_friction(f64::NAN, 0.0).is_err());
    assert!(p.with_friction(2.0, 0.0).is_err());
    assert!(
        p.with(Param::MuKinetic, 0.01).is_err(),
        "above mu_static = 0"
    );
    let q = p
        .with(Param::MuStatic, 0.02)
        .and_then(|q| q.with(Param::MuKinetic, 0.01))
        .expect("ok");
    assert_eq!((q.mu_static(), q.mu_kinetic()), (0.02, 0.01));
    assert!(q.with(Param::MuStatic, 0.005).is_err(), "below mu_kinetic");
    let m = Model::new(&q);
    let mut o = SimOptions::new(0.01);
    for v in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        o.friction_law = FrictionLaw::Smooth { velocity: v };
        let e = simulate(&m, &o).expect_err("must be refused").to_string();
        assert!(e.contains("friction_velocity"), "{e}");
    }
}

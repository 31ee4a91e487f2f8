//! Time-varying spin (issue 12, item 5): analytic, cross-method and hostile-input tests.
//!
//! * analytic: a ramp or table with ω̇ = 0 is the constant-spin run bit for bit; the
//!   integrators end steps exactly on the kinks; the drive torque's inertial part at rest;
//!   the analytic Euler-term tangent against central differences;
//! * cross-method: generalized-α and DOP853 agree on a run-up; a motor with a very stiff
//!   torque curve tends to the prescribed spin;
//! * hostile input: typed errors naming the argument.
//!
//! The energy balance over a run-up (work of the drive torque = change of energy + dissipated
//! energy) is checked in `tests/python/test_spin.py` with the energies derived by sympy.

use abbsim::Model;
use abbsim::eom::{Abb, MechanicalSystem, SpinState};
use abbsim::integrate::{Method, SimOptions, Solution, simulate, simulate_spin};
use abbsim::model::RotorKind;
use abbsim::spin::{Scheduled, SpinTerms};
use abbsim::{AbbError, Param, Params, Spin};

fn paper_at(w: f64) -> Params {
    Params::paper().with(Param::OmegaRatio, w).expect("valid")
}

fn never() -> impl FnMut() -> bool {
    || false
}

fn opts(t_end: f64, method: Method, rtol: f64, atol: f64) -> SimOptions {
    let mut o = SimOptions::new(t_end);
    o.method = method;
    o.rtol = rtol;
    o.atol = atol;
    o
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
fn analytic_zero_acceleration_schedules_equal_constant_spin_bit_for_bit() {
    let p = paper_at(3.0);
    let w = p.omega();
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let o = opts(0.2, method, 1e-8, 1e-10);
        let base = simulate(&Model::new(&p), &o).expect("runs");
        for spin in [
            Spin::constant(w).unwrap(),
            Spin::ramp(w, w, 0.05, 0.02).unwrap(),
            Spin::table(vec![0.0, 0.03, 0.1, 0.5], vec![w, w, w, w]).unwrap(),
        ] {
            assert!(spin.kinks().is_empty(), "{spin}");
            let s = simulate_spin(&Model::new(&p), &spin, &o, &mut never()).expect("runs");
            assert!(
                same_bits(&base, &s),
                "{method}: {spin} differs from the constant run"
            );
            assert!(s.omega.iter().all(|&x| x == w));
            assert_eq!(s.torque, base.torque);
        }
    }
}

#[test]
fn analytic_steps_end_exactly_on_the_kinks() {
    let p = paper_at(1.0);
    let w0 = p.omega0();
    let spin = Spin::table(vec![0.01, 0.0301, 0.07], vec![0.5 * w0, 1.5 * w0, 1.2 * w0]).unwrap();
    assert_eq!(spin.kinks(), vec![0.01, 0.0301, 0.07]);
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let s = simulate_spin(
            &Model::new(&p),
            &spin,
            &opts(0.1, method, 1e-7, 1e-9),
            &mut never(),
        )
        .unwrap();
        assert!(s.success);
        for k in spin.kinks() {
            let i = s.t.iter().position(|&t| t == k);
            let i = i.unwrap_or_else(|| panic!("{method}: no step ends at the kink {k}"));
            // the reported spin acceleration is the left limit there
            let wd_left = (s.omega[i] - s.omega[i - 1]) / (s.t[i] - s.t[i - 1]);
            let expect = spin.omega_dot(0.5 * (s.t[i] + s.t[i - 1]));
            assert!(
                (wd_left - expect).abs() <= 1e-6 * expect.abs().max(1.0),
                "{wd_left} {expect}"
            );
        }
        // ω follows the table
        for (t, w) in s.t.iter().zip(&s.omega) {
            assert!((w - spin.omega(*t)).abs() <= 1e-12 * w0);
        }
    }
}

#[test]
fn analytic_torque_at_rest_is_polar_inertia_times_acceleration() {
    // at the centred state (x = y = α = β = 0) with the balls at rest relative to the rotor
    // and no imbalance, τ = (J_z + n m R²) ω̇ + m R² Σ φ̈_i
    let p = Params::paper().with(Param::EccentricityRatio, 0.0).unwrap();
    let t = SpinTerms::from_model(&Model::new(&p)).expect("spin terms");
    let d = t.ndof();
    let mut q = vec![0.0; d];
    q[4] = 0.7;
    q[5] = -2.0;
    let qd = vec![0.0; d];
    let mut qdd = vec![0.0; d];
    qdd[4] = 3.0;
    qdd[5] = -1.0;
    let (w, wd) = (300.0, 50.0);
    let mr2 = p.mass_ball() * p.radius() * p.radius();
    let expect = (p.jz() + 2.0 * mr2) * wd + mr2 * (3.0 - 1.0);
    let got = t.drive_torque(SpinState::new(w, wd, 0.0), &q, &qd, &qdd);
    assert!(
        (got - expect).abs() <= 1e-14 * expect.abs(),
        "{got} vs {expect}"
    );
}

#[test]
fn cross_method_model_euler_tangent_matches_differences_of_the_coupling() {
    // ∂(ω̇ g)/∂q in the model's tangents_spin against central differences of the derived g(q)
    let sg = Params::paper().with(Param::PolarInertiaRatio, 0.7).unwrap(); // J_z != 2J
    for p in [sg, sg.with_rotor(RotorKind::Jeffcott)] {
        let abb = Abb::new(&p);
        let terms = SpinTerms::from_model(&Model::new(&p)).expect("spin terms");
        let d = terms.ndof();
        let q: Vec<f64> = [1e-3, -2e-3, 0.05, -0.03, 0.4, 2.5][6 - d..].to_vec();
        let qd = vec![0.0; d];
        let qdd = vec![0.0; d];
        let wd = 123.0;
        let (mut a1, mut b1) = (vec![0.0; d * d], vec![0.0; d * d]);
        let (mut a0, mut b0) = (vec![0.0; d * d], vec![0.0; d * d]);
        let spin = SpinState {
            omega: 300.0,
            omega_dot: wd,
            theta: 0.0,
        };
        abb.tangents_spin(spin, &q, &qd, &qdd, &mut a1, &mut b1);
        abb.tangents_at(300.0, &q, &qd, &qdd, &mut a0, &mut b0);
        assert_eq!(b1, b0, "nothing in the q-dot tangent");
        let (mut gp, mut gm) = (vec![0.0; d], vec![0.0; d]);
        for j in 0..d {
            let h = 1e-6 * q[j].abs().max(1e-3);
            let mut qp = q.clone();
            qp[j] += h;
            terms.coupling(&qp, &mut gp);
            qp[j] -= 2.0 * h;
            terms.coupling(&qp, &mut gm);
            let scale = wd * gp.iter().fold(0.0f64, |m, x| m.max(x.abs())) / q[j].abs().max(1e-3);
            for i in 0..d {
                let fd = wd * (gp[i] - gm[i]) / (2.0 * h);
                let an = a1[i * d + j] - a0[i * d + j];
                assert!(
                    (an - fd).abs() <= 1e-6 * scale,
                    "{:?} row {i} col {j}: {an} vs {fd}",
                    p.rotor()
                );
            }
        }
    }
}

#[test]
fn cross_method_model_euler_terms_equal_the_derived_coupling() {
    // the model layer's ω̇ terms (generic assembly) against g(q) of docs/spin-euler-terms.md,
    // for both built-in rotors, with J_z != 2J and imbalance
    let sg = paper_at(1.0).with(Param::PolarInertiaRatio, 0.7).unwrap();
    for p in [sg, sg.with_rotor(RotorKind::Jeffcott)] {
        let abb = Abb::new(&p);
        let d = abb.ndof();
        assert_eq!(d, p.ndof());
        let q: Vec<f64> = [1e-3, 2e-3, 0.01, 0.02, 1.0, 2.0][6 - d..].to_vec();
        let qd: Vec<f64> = [0.1, -0.2, 1.0, 2.0, 3.0, -4.0][6 - d..].to_vec();
        let (mut m1, mut f1) = (vec![0.0; d * d], vec![0.0; d]);
        let (mut m2, mut f2) = (vec![0.0; d * d], vec![0.0; d]);
        let mut g = vec![0.0; d];
        SpinTerms::from_model(&Model::new(&p))
            .expect("spin terms")
            .coupling(&q, &mut g);
        let wd = 300.0;
        let spin = SpinState {
            omega: 250.0,
            omega_dot: wd,
            theta: 0.0,
        };
        abb.mass_force_spin(spin, &q, &qd, &mut m1, &mut f1);
        abb.mass_force_at(250.0, &q, &qd, &mut m2, &mut f2);
        assert_eq!(m1, m2);
        for i in 0..d {
            let scale = f2[i].abs() + (wd * g[i]).abs();
            assert!(
                (f1[i] - f2[i] - wd * g[i]).abs() <= 1e-12 * scale,
                "{:?} row {i}",
                p.rotor()
            );
        }
        // and the scheduled system uses them only during the ramp
        let ramp = Spin::ramp(100.0, 400.0, 1.0, 0.5).unwrap();
        let sys = Scheduled::for_model(&abb, &ramp).unwrap();
        sys.begin_step(1.0);
        sys.mass_force(1.0, &q, &qd, &mut m1, &mut f1);
        abb.mass_force_spin(spin, &q, &qd, &mut m2, &mut f2);
        assert_eq!(f1, f2);
        sys.begin_step(0.1);
        sys.mass_force(0.1, &q, &qd, &mut m1, &mut f1);
        abb.mass_force_at(100.0, &q, &qd, &mut m2, &mut f2);
        assert_eq!(f1, f2);
    }
}

#[test]
fn cross_method_galpha_and_dop853_agree_on_a_run_up() {
    // the paper's rotor from 0.2 to 2.5 ω0 through its critical speeds, with the balls
    let p = Params::paper();
    let w0 = p.omega0();
    let spin = Spin::ramp(0.2 * w0, 2.5 * w0, 0.3, 0.05).unwrap();
    let mut o = opts(0.4, Method::Dop853, 1e-12, 1e-14);
    let te: Vec<f64> = (0..=40).map(|k| 0.01 * k as f64).collect();
    o.t_eval = Some(te);
    let reference = simulate_spin(&Model::new(&p), &spin, &o, &mut never()).expect("dop853");
    assert!(reference.success);
    let diff = |s: &Solution| -> (f64, f64) {
        let (mut state, mut torque) = (0.0f64, 0.0f64);
        for k in 0..reference.t.len() {
            for i in 0..p.ndof() {
                // x, y relative to 1 % of R, angles in rad
                let scale = if i < 2 { p.radius() * 1e-2 } else { 1.0 };
                state = state.max((reference.q[k][i] - s.q[k][i]).abs() / scale);
            }
            let tr = reference.torque[k];
            torque = torque.max((tr - s.torque[k]).abs() / tr.abs().max(1e-3));
        }
        (state, torque)
    };
    let mut errs = Vec::new();
    for (method, rtol) in [
        (Method::Dop853, 1e-8),
        (Method::GeneralizedAlpha, 1e-8),
        (Method::GeneralizedAlpha, 1e-10),
    ] {
        o.method = method;
        o.rtol = rtol;
        o.atol = rtol * 1e-2;
        let s = simulate_spin(&Model::new(&p), &spin, &o, &mut never()).expect("runs");
        assert!(s.success);
        errs.push(diff(&s));
    }
    // both methods at rtol 1e-8 agree with the reference, and generalized-α converges to it
    assert!(errs[0].0 < 1e-4 && errs[1].0 < 1e-2, "{errs:?}");
    assert!(errs[2].0 < 0.1 * errs[1].0, "{errs:?}");
    assert!(errs[2].1 < 0.1 * errs[1].1 && errs[2].1 < 1e-3, "{errs:?}");
}

#[test]
fn cross_method_stiff_motor_tends_to_the_prescribed_spin() {
    let p = paper_at(3.0);
    let w = p.omega();
    let o = opts(0.05, Method::GeneralizedAlpha, 1e-8, 1e-10);
    let fixed = simulate_spin(
        &Model::new(&p),
        &Spin::constant(w).unwrap(),
        &o,
        &mut never(),
    )
    .unwrap();
    let mut errs = Vec::new();
    for stall in [1e2, 1e4, 1e6] {
        // ω_nl just above ω, so that the motor holds ω within load/stiffness
        let wnl = w * (1.0 + 1e-9);
        let motor = Spin::motor(stall, wnl, w, 0.0).unwrap();
        let s = simulate_spin(&Model::new(&p), &motor, &o, &mut never()).unwrap();
        assert!(s.success, "{}", s.message);
        let last = s.q.len() - 1;
        let lf = fixed.q.len() - 1;
        let e = (0..p.ndof())
            .map(|i| (s.q[last][i] - fixed.q[lf][i]).abs() / if i < 2 { p.radius() } else { 1.0 })
            .fold(0.0f64, f64::max);
        let dw = s.omega.iter().map(|x| (x - w).abs()).fold(0.0f64, f64::max) / w;
        errs.push((e, dw));
    }
    // the state error and the spin deviation fall with the motor's stiffness, in the end as
    // fast as 1/stall_torque or faster
    assert!(
        errs[1].0 < 0.1 * errs[0].0 && errs[2].0 < 0.05 * errs[1].0,
        "{errs:?}"
    );
    assert!(
        errs[1].1 < errs[0].1 && errs[2].1 < 0.05 * errs[1].1,
        "{errs:?}"
    );
}

#[test]
fn hostile_spins_are_typed_errors_naming_the_argument() {
    let name = |e: AbbError| match e {
        AbbError::InvalidOption { name, .. } => name,
        other => panic!("not an option error: {other}"),
    };
    assert_eq!(name(Spin::constant(f64::NAN).unwrap_err()), "omega");
    assert_eq!(name(Spin::constant(-1.0).unwrap_err()), "omega");
    assert_eq!(
        name(Spin::ramp(f64::NAN, 1.0, 1.0, 0.0).unwrap_err()),
        "omega_from"
    );
    assert_eq!(
        name(Spin::ramp(1.0, f64::INFINITY, 1.0, 0.0).unwrap_err()),
        "omega_to"
    );
    assert_eq!(
        name(Spin::ramp(1.0, 2.0, -1.0, 0.0).unwrap_err()),
        "duration"
    );
    assert_eq!(
        name(Spin::ramp(1.0, 2.0, 0.0, 0.0).unwrap_err()),
        "duration"
    );
    assert_eq!(name(Spin::ramp(1.0, 2.0, 1.0, -0.5).unwrap_err()), "start");
    assert_eq!(
        name(Spin::ramp(1.0, 2.0, 1e308, 1e308).unwrap_err()),
        "duration"
    );
    assert_eq!(name(Spin::table(vec![], vec![]).unwrap_err()), "t");
    assert_eq!(
        name(Spin::table(vec![0.0, 1.0], vec![1.0]).unwrap_err()),
        "omega"
    );
    assert_eq!(
        name(Spin::table(vec![0.0, 2.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err()),
        "t[2]"
    );
    assert_eq!(
        name(Spin::table(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err()),
        "t[2]"
    );
    assert_eq!(
        name(Spin::table(vec![0.0, f64::NAN], vec![1.0, 2.0]).unwrap_err()),
        "t[1]"
    );
    assert_eq!(
        name(Spin::table(vec![0.0, 1.0], vec![1.0, f64::NAN]).unwrap_err()),
        "omega[1]"
    );
    assert_eq!(
        name(Spin::table(vec![0.0, 5e-324], vec![0.0, 1e300]).unwrap_err()),
        "t[1]"
    );
    assert_eq!(
        name(Spin::motor(0.0, 100.0, 0.0, 0.0).unwrap_err()),
        "stall_torque"
    );
    assert_eq!(
        name(Spin::motor(f64::NAN, 100.0, 0.0, 0.0).unwrap_err()),
        "stall_torque"
    );
    assert_eq!(
        name(Spin::motor(1.0, -100.0, 0.0, 0.0).unwrap_err()),
        "omega_no_load"
    );
    assert_eq!(
        name(Spin::motor(1.0, 100.0, 100.0, 0.0).unwrap_err()),
        "omega_start"
    );
    assert_eq!(
        name(Spin::motor(1.0, 100.0, 0.0, -1.0).unwrap_err()),
        "inertia"
    );
    // a run with a valid spin but an invalid option still names the option
    let p = Params::paper();
    let e = simulate_spin(
        &Model::new(&p),
        &Spin::constant(1.0).unwrap(),
        &SimOptions::new(-1.0),
        &mut never(),
    );
    assert_eq!(name(e.unwrap_err()), "t_end");
    let mut o = SimOptions::new(1.0);
    o.y0 = Some(vec![0.0; 3]);
    let e = simulate_spin(
        &Model::new(&p),
        &Spin::motor(1.0, 100.0, 0.0, 0.0).unwrap(),
        &o,
        &mut never(),
    );
    assert_eq!(name(e.unwrap_err()), "y0");
}

/// Composite Simpson rule on a uniform grid of odd length.
fn simpson(h: f64, f: &[f64]) -> f64 {
    assert!(f.len() % 2 == 1 && f.len() >= 3);
    let n = f.len() - 1;
    let mut s = f[0] + f[n];
    for (i, v) in f.iter().enumerate().take(n).skip(1) {
        s += if i % 2 == 1 { 4.0 * v } else { 2.0 * v };
    }
    s * h / 3.0
}

/// Total energy T + V of the Jeffcott rotor with balls (exact, disk spin included) and the
/// dissipated power 2F (docs/spin-euler-terms.md).
fn jeffcott_energy_power(p: &Params, w: f64, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let (mm, m, r, eps) = (p.mass_rotor(), p.mass_ball(), p.radius(), p.eccentricity());
    let k = 12.0 * p.ei() / p.length().powi(3);
    let (x, y, xd, yd) = (q[0], q[1], qd[0], qd[1]);
    let (gx, gy) = (xd - w * y, yd + w * (x + eps));
    let mut e = 0.5 * mm * (gx * gx + gy * gy) + 0.5 * p.jz() * w * w + 0.5 * k * (x * x + y * y);
    let (vx, vy) = (xd - w * y, yd + w * x);
    let mut pw = p.c_t() * (vx * vx + vy * vy);
    for i in 2..q.len() {
        let (s, c) = q[i].sin_cos();
        let bx = xd - w * (y + r * s) - r * qd[i] * s;
        let by = yd + w * (x + r * c) + r * qd[i] * c;
        e += 0.5 * m * (bx * bx + by * by);
        pw += p.drag() * qd[i] * qd[i];
    }
    (e, pw)
}

#[test]
fn analytic_jeffcott_energy_balance_closes_over_a_run_up() {
    // work of the drive torque = change of kinetic + potential energy + dissipated energy,
    // through the critical speed, for the exact (untruncated) Jeffcott equations
    let p = Params::paper().with_rotor(RotorKind::Jeffcott);
    let w0 = p.omega0();
    let t_end = 0.2;
    let spin = Spin::ramp(0.2 * w0, 2.5 * w0, t_end, 0.0).unwrap();
    let n = 20_000;
    let h = t_end / n as f64;
    let mut o = opts(t_end, Method::Dop853, 1e-12, 1e-15);
    o.t_eval = Some((0..=n).map(|k| k as f64 * h).collect());
    o.y0 = Some(vec![1e-4, 0.0, 0.5, 2.0, 0.0, 0.0, 0.0, 0.0]);
    let s = simulate_spin(&Model::new(&p), &spin, &o, &mut never()).expect("runs");
    assert!(s.success && s.t.len() == n + 1);
    let mut power_in = Vec::with_capacity(n + 1);
    let mut power_out = Vec::with_capacity(n + 1);
    let mut energy = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let (e, pw) = jeffcott_energy_power(&p, s.omega[k], &s.q[k], &s.qdot[k]);
        energy.push(e);
        power_out.push(pw);
        power_in.push(s.torque[k] * s.omega[k]);
    }
    let work = simpson(h, &power_in);
    let dissipated = simpson(h, &power_out);
    let de = energy[n] - energy[0];
    let residual = work - de - dissipated;
    // the vibration energy (without the spin's) as the scale of what the balance tests
    let spin_energy =
        |k: usize| 0.5 * (p.jz() + 2.0 * p.mass_ball() * p.radius().powi(2)) * s.omega[k].powi(2);
    let vib = (0..=n)
        .map(|k| (energy[k] - spin_energy(k)).abs())
        .fold(0.0f64, f64::max);
    assert!(dissipated > 0.0 && vib > 0.0);
    // measured: work 1895.15 J, ΔE 1873.76 J, dissipated 21.39 J, vibration energy up to 63.8 J,
    // residual 3.6e-12 J (2e-15 of the work) at rtol 1e-12
    assert!(
        residual.abs() <= 1e-11 * work.abs(),
        "residual {residual:e} J of work {work:e} J"
    );
    let scale = vib + dissipated;
    assert!(
        residual.abs() <= 1e-10 * scale,
        "residual {residual:e} J, scale {scale:e} J"
    );
}

#[test]
fn literature_sommerfeld_capture_with_a_weak_motor_not_with_a_strong_one() {
    // The non-ideal drive (Sommerfeld effect; e.g. Kononenko 1969, Balthazar et al. 2003): a
    // motor too weak for the vibration it excites stays captured where its torque is used up
    // by the vibration, far below its no-load speed; a strong one passes. The paper's rotor,
    // small initial disturbance, motors with the no-load speed 3 ω0 from 0.2 ω0.
    let p = Params::paper();
    let w0 = p.omega0();
    let t_end = 10.0;
    let mut o = opts(t_end, Method::Dop853, 1e-7, 1e-10);
    o.t_eval = Some((0..=100).map(|k| 0.1 * k as f64).collect());
    let mut y0 = vec![0.0; 2 * p.ndof()];
    y0[0] = 1e-4;
    y0[4] = std::f64::consts::FRAC_PI_4;
    y0[5] = std::f64::consts::FRAC_PI_2;
    o.y0 = Some(y0);
    let run = |stall: f64| {
        let motor = Spin::motor(stall, 3.0 * w0, 0.2 * w0, 0.0).unwrap();
        let s = simulate_spin(&Model::new(&p), &motor, &o, &mut never()).expect("runs");
        assert!(s.success, "{}", s.message);
        s
    };
    // weak: 0.2 N m stall torque. Measured: captured at 0.559 ω0 with r/R = 0.11 from t ≈ 6 s
    let weak = run(0.2);
    let tail: Vec<f64> = weak.omega[50..].iter().map(|w| w / w0).collect();
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    assert!(
        hi - lo < 1e-2 && hi < 0.7,
        "weak motor not captured: omega/omega0 in [{lo}, {hi}]"
    );
    let r_end = weak.r()[100] / p.radius();
    assert!(
        r_end > 0.05,
        "captured with a large vibration, r/R = {r_end}"
    );
    // its torque there is far from spent on spinning up: τ(ω) is 80 % of the stall torque
    assert!(weak.torque[100] > 0.75 * 0.2);
    // strong: 5 N m passes both natural frequencies (0.39 and 1.48 ω0). Measured: 2.70 ω0
    let strong = run(5.0);
    let w_end = strong.omega[100] / w0;
    assert!(w_end > 2.5, "strong motor reached only {w_end} omega0");
}

/// Total energy T + V of the rigid two-plane rotor with its races (the compact form's
/// kinetic energy: rigid body with the polar term ½J_p ω(ȧb − ḃa) of the prescribed spin angle,
/// static imbalance at its phase, couple to first order, balls as points in their planes at
/// ±z) and the dissipated power 2F (bearing dampers on the absolute velocities of the
/// bearing points, ball drag), written out independently of the model.
fn two_plane_energy_power(p: &Params, w: f64, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let (mm, jt, jp) = (p.mass_rotor(), p.j(), p.jz());
    let (eps, beta, chi) = (p.eccentricity(), p.imbalance_phase(), p.couple());
    let (m, r) = (p.mass_ball(), p.radius());
    let len = p.length();
    let kb = 6.0 * p.ei() / len.powi(3);
    let cb = 0.5 * p.c_t();
    let l = 0.5 * len;
    let z = p.race_ratio() * r;
    let (x, y, a, b) = (q[0], q[1], q[2], q[3]);
    let (xd, yd, ad, bd) = (qd[0], qd[1], qd[2], qd[3]);
    // rigid body: mass centre at (x + ε cos β, y + ε sin β) in the spinning frame
    let (gx, gy) = (
        xd - w * (y + eps * beta.sin()),
        yd + w * (x + eps * beta.cos()),
    );
    let (ox, oy) = (ad - w * b, bd + w * a);
    let moment = chi * (jt - jp);
    let mut e = 0.5 * mm * (gx * gx + gy * gy)
        + 0.5 * jt * (ox * ox + oy * oy)
        + 0.5 * jp * (w * w * (1.0 - a * a - b * b) + w * (ad * b - bd * a))
        - moment * w * ox
        + 0.5 * (jt - jp) * chi.sin().powi(2) * w * w;
    let mut pw = 0.0;
    for s in [l, -l] {
        // the bearing point at axial s: (x + s b, y − s a)
        let (px, py) = (x + s * b, y - s * a);
        let (vx, vy) = (xd + s * bd - w * py, yd - s * ad + w * px);
        e += 0.5 * kb * (px * px + py * py);
        pw += cb * (vx * vx + vy * vy);
    }
    let n1 = p.n_balls() - p.n_balls() / 2;
    for i in 4..q.len() {
        let zk = if i - 4 < n1 { z } else { -z };
        let (cx, cy, cxd, cyd) = (x + zk * b, y - zk * a, xd + zk * bd, yd - zk * ad);
        let (s, c) = q[i].sin_cos();
        let bx = cxd - w * (cy + r * s) - r * qd[i] * s;
        let by = cyd + w * (cx + r * c) + r * qd[i] * c;
        e += 0.5 * m * (bx * bx + by * by);
        pw += p.drag() * qd[i] * qd[i];
    }
    (e, pw)
}

#[test]
fn analytic_two_plane_energy_balance_closes_over_a_run_up() {
    // work of the drive torque = change of kinetic + potential energy + dissipated energy,
    // through both critical speeds (1 and 1.81), static imbalance at a phase and a couple
    let p = Params::rodrigues_2011(0.01, 0.02, 0.01, 0.7, 0.05, 3.0).expect("valid");
    let t_end = 20.0;
    let spin = Spin::ramp(0.5, 3.0, t_end, 0.0).unwrap();
    let n = 20_000;
    let h = t_end / n as f64;
    let mut o = opts(t_end, Method::Dop853, 1e-12, 1e-15);
    o.t_eval = Some((0..=n).map(|k| k as f64 * h).collect());
    let mut y0 = vec![0.0; 16];
    y0[..8].copy_from_slice(&[0.01, -0.005, 0.004, 0.006, 0.3, 2.0, -1.0, 2.5]);
    y0[8..].copy_from_slice(&[0.0, 0.01, -0.02, 0.0, 0.5, 0.0, -0.3, 0.0]);
    o.y0 = Some(y0);
    let s = simulate_spin(&Model::new(&p), &spin, &o, &mut never()).expect("runs");
    assert!(s.success && s.t.len() == n + 1);
    let (mut power_in, mut power_out, mut energy) = (vec![], vec![], vec![]);
    for k in 0..=n {
        let (e, pw) = two_plane_energy_power(&p, s.omega[k], &s.q[k], &s.qdot[k]);
        energy.push(e);
        power_out.push(pw);
        power_in.push(s.torque[k] * s.omega[k]);
    }
    let work = simpson(h, &power_in);
    let dissipated = simpson(h, &power_out);
    let de = energy[n] - energy[0];
    let residual = work - de - dissipated;
    let spin_energy = |k: usize| {
        let mr2 = p.mass_ball() * p.radius().powi(2);
        0.5 * (p.jz() + p.n_balls() as f64 * mr2) * s.omega[k].powi(2)
    };
    let vib = (0..=n)
        .map(|k| (energy[k] - spin_energy(k)).abs())
        .fold(0.0f64, f64::max);
    eprintln!(
        "two-plane: work {work:.6e}, dE {de:.6e}, dissipated {dissipated:.6e}, vibration energy \
         up to {vib:.3e}, residual {residual:.3e}"
    );
    assert!(dissipated > 0.0 && vib > 0.0);
    let scale = vib + dissipated;
    assert!(
        residual.abs() <= 1e-9 * scale,
        "residual {residual:e}, scale {scale:e}"
    );
}

#[test]
fn analytic_motor_mass_matrix_is_symmetric_for_lagrangian_rotors() {
    // the θ column of the motor-driven system is the model's ω̇ coefficient ∂²T/∂q̇∂ω, its θ
    // row ∂p_θ/∂q̇ from the spin terms: equal for the exact (Jeffcott, compact two-plane)
    // equations; for Stodola–Green they differ only by the δ² part of the φ rows that the
    // truncated equations drop (docs/spin-euler-terms.md)
    use abbsim::spin::Driven;
    let motor = Spin::motor(1.0, 500.0, 100.0, 0.0).unwrap();
    let motor = motor.as_motor().unwrap();
    let two = Params::rodrigues_2011(0.01, 0.02, 0.01, 0.7, 0.05, 3.0).unwrap();
    let sg = Params::paper();
    for p in [sg.with_rotor(RotorKind::Jeffcott), two, sg] {
        let abb = Abb::new(&p);
        let sys = Driven::new(&abb, motor).unwrap();
        let d = abb.ndof();
        let de = d + 1;
        let q: Vec<f64> = (0..de).map(|i| 0.01 * (i as f64 + 1.0).sin()).collect();
        let mut qd: Vec<f64> = (0..de).map(|i| 0.1 * (i as f64 + 2.0).cos()).collect();
        qd[d] = 2.0;
        let (mut mass, mut force) = (vec![0.0; de * de], vec![0.0; de]);
        sys.mass_force(0.0, &q, &qd, &mut mass, &mut force);
        let tilt2 = if p.rotor() == RotorKind::StodolaGreen {
            q[2] * q[2] + q[3] * q[3]
        } else {
            0.0
        };
        let mr2 = p.mass_ball() * p.radius().powi(2);
        // relative to the column's largest entry: an entry is a sum of inertia × coordinate
        // terms that may cancel (the paper's β entry (J − J_z/2) α + mR² Σ[c(αc + βs) − α/2],
        // J_z = 2J, is 1e-7 of its terms)
        let scale = (0..d)
            .map(|k| mass[k * de + d].abs().max(mass[d * de + k].abs()))
            .fold(1e-300, f64::max);
        for k in 0..d {
            let (col, row) = (mass[k * de + d], mass[d * de + k]);
            let defect = if k >= abb.rotor_ndof() {
                0.5 * mr2 * tilt2
            } else {
                0.0
            };
            assert!(
                (col - row - defect).abs() <= 1e-13 * scale,
                "{}: k = {k}: column {col}, row {row}",
                p.rotor()
            );
        }
    }
}

#[test]
fn analytic_generic_drive_torque_equals_the_stodola_green_formula() {
    // the spin terms read from the model against the Stodola–Green p_θ written out by hand
    // (docs/spin-euler-terms.md; the formula the previous implementation used)
    let p = Params::paper()
        .with(Param::PolarInertiaRatio, 0.7)
        .unwrap()
        .with(Param::NBalls, 3.0)
        .unwrap();
    let t = SpinTerms::from_model(&Model::new(&p)).expect("spin terms");
    let (mm, m, r, eps, j, jz, ct) = (
        p.mass_rotor(),
        p.mass_ball(),
        p.radius(),
        p.eccentricity(),
        p.j(),
        p.jz(),
        p.c_t(),
    );
    // p_θ along a straight line in (q, q̇, ω): its time derivative by a central difference
    let q0 = [1e-3, -2e-3, 0.02, -0.01, 0.3, 2.0, -1.5];
    let v0 = [0.1, 0.2, -1.0, 2.0, 5.0, -3.0, 1.0];
    let a0 = [10.0, -20.0, 30.0, 40.0, 100.0, 50.0, -70.0];
    let (w0, wd) = (300.0, 40.0);
    let p_theta = |tt: f64| -> f64 {
        let q: Vec<f64> = (0..7)
            .map(|i| q0[i] + v0[i] * tt + 0.5 * a0[i] * tt * tt)
            .collect();
        let v: Vec<f64> = (0..7).map(|i| v0[i] + a0[i] * tt).collect();
        let w = w0 + wd * tt;
        let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
        let (xd, yd, ald, bed) = (v[0], v[1], v[2], v[3]);
        let xe = x + eps;
        let tilt2 = al * al + be * be;
        let (ox, oy) = (ald - w * be, bed + w * al);
        // form (B): the polar term ½J_z ω(α̇β − β̇α), and likewise the balls' m R² ω α̇β
        let polar = 0.5 * (ald * be - bed * al);
        let mut pt = mm * (xe * (yd + w * xe) - y * (xd - w * y))
            + j * (al * oy - be * ox)
            + jz * (w * (1.0 - tilt2) + polar);
        for i in 4..7 {
            let (s, c) = q[i].sin_cos();
            let pd = v[i];
            let (bx, by) = (x + r * c, y + r * s);
            pt += m * (bx * (yd + w * bx + r * pd * c) - by * (xd - w * by - r * pd * s));
            pt -= m * r * r * (be * s + al * c) * (ox * s - oy * c);
            pt += m * r * r * (polar - 0.5 * w * tilt2) - 0.5 * m * r * r * (w + pd) * tilt2;
        }
        pt
    };
    let hh = 1e-6;
    let dpdt = (p_theta(hh) - p_theta(-hh)) / (2.0 * hh);
    let (x, y, xd, yd) = (q0[0], q0[1], v0[0], v0[1]);
    let expect = dpdt + ct * (x * (yd + w0 * x) - y * (xd - w0 * y));
    let got = t.drive_torque(SpinState::new(w0, wd, 0.0), &q0, &v0, &a0);
    assert!(
        (got - expect).abs() <= 1e-8 * expect.abs(),
        "{got} vs {expect}"
    );
}

#[test]
fn hostile_matrix_rotor_without_spin_structure_has_no_drive_torque() {
    use abbsim::model::{Model, matrices, rigid_two_plane};
    let p = Params::paper().with_rotor(RotorKind::Jeffcott);
    let name = |e: AbbError| match e {
        AbbError::InvalidOption { name, .. } => name,
        other => panic!("not an option error: {other}"),
    };
    // the Jeffcott rotor as matrices has the structure, and the same torque
    let m = matrices::jeffcott_model(&p).unwrap();
    let a = SpinTerms::from_model(&m).unwrap();
    let b = SpinTerms::from_model(&Model::new(&p)).expect("spin terms");
    let q = [1e-3, -2e-3, 0.4, 2.5];
    let qd = [0.1, 0.3, -2.0, 1.0];
    let qdd = [5.0, -3.0, 40.0, 10.0];
    let (ta, tb) = (
        a.drive_torque(SpinState::new(300.0, 50.0, 0.0), &q, &qd, &qdd),
        b.drive_torque(SpinState::new(300.0, 50.0, 0.0), &q, &qd, &qdd),
    );
    assert!((ta - tb).abs() <= 1e-13 * tb.abs(), "{ta} vs {tb}");
    // without its polar inertia: a typed error naming it (the motion still integrates)
    let mut r = m.rotor().clone();
    r.polar_inertia = None;
    let m2 = Model::from_parts(
        r.clone(),
        m.races().to_vec(),
        m.imbalance().clone(),
        m.omega(),
    )
    .unwrap();
    assert_eq!(
        name(SpinTerms::from_model(&m2).unwrap_err()),
        "rotor.polar_inertia"
    );
    // a gyroscopic matrix that is not E − Eᵀ
    let mut r3 = r.clone().with_polar_inertia(1.0).unwrap();
    r3.gyroscopic[1] *= 1.5;
    let m3 = Model::from_parts(r3, m.races().to_vec(), m.imbalance().clone(), m.omega()).unwrap();
    assert!(name(SpinTerms::from_model(&m3).unwrap_err()).starts_with("rotor.euler"));
    // the published two-plane run-up form (driven about its own axis)
    let two = Params::rodrigues_2011(0.01, 0.02, 0.0, 0.0, 0.01, 3.0).unwrap();
    let built = Model::new(&two);
    let pubr =
        rigid_two_plane::linear_rotor_published_run_up(&rigid_two_plane::TwoPlaneRotor::of(&two));
    let m4 = Model::from_parts(
        pubr,
        built.races().to_vec(),
        built.imbalance().clone(),
        built.omega(),
    )
    .unwrap();
    assert!(name(SpinTerms::from_model(&m4).unwrap_err()).starts_with("rotor.euler"));
    assert!(SpinTerms::from_model(&built).is_ok());
}

#[test]
fn cross_method_euler_conventions_of_stodola_green_differ_by_the_symmetric_polar_term() {
    // Both built-in tilting rotors have E = C1/2 (the Lagrangian with the spin angle prescribed
    // in its rotation-invariant form (B), docs/spin-euler-terms.md): skew(E) = C1/2, no symmetric
    // part. The literal Euler-angle form (A) that Stodola–Green had before (E(α, β) = J_z − J,
    // E(β, α) = J) has the symmetric part (J_z/2)[[0, 1], [1, 0]] in addition. Size of the
    // difference on the paper's run-up: the rotor rebuilt with form (A)'s E, without balls
    // (the balls' own (A) term mR² ω α̇β would add (n mR²/2)[[0, 1], [1, 0]]; with them the
    // passage through the critical speed is sensitive to anything, so it would measure that).
    use abbsim::integrate::simulate_system;
    use abbsim::model::{Model, stodola_green};
    let p = Params::paper()
        .with(Param::PolarInertiaRatio, 0.7)
        .unwrap()
        .with(Param::NBalls, 0.0)
        .unwrap();
    let built = Abb::new(&p);
    let mut r = stodola_green::rotor(&p);
    let (a, b) = (2, 3);
    let (j, jz) = (p.j(), p.jz());
    assert_eq!(r.euler[a * 4 + b], 0.5 * jz - j);
    assert_eq!(r.euler[b * 4 + a], j - 0.5 * jz);
    let two = Params::rodrigues_2011(0.01, 0.02, 0.0, 0.0, 0.01, 3.0).unwrap();
    let r2 = Abb::new(&two).rotor().clone();
    let sym = |rr: &abbsim::model::LinearRotor| 0.5 * (rr.euler[a * 4 + b] + rr.euler[b * 4 + a]);
    for rr in [&r, &r2] {
        for (i, k) in [(a, b), (b, a)] {
            let skew = 0.5 * (rr.euler[i * 4 + k] - rr.euler[k * 4 + i]);
            assert!(
                (skew - 0.5 * rr.gyroscopic[i * 4 + k]).abs()
                    <= 1e-15 * rr.gyroscopic[i * 4 + k].abs()
            );
        }
        assert_eq!(sym(rr), 0.0);
    }
    // form (A)
    r.euler[a * 4 + b] = jz - j;
    r.euler[b * 4 + a] = j;
    assert!((sym(&r) - 0.5 * jz).abs() <= 1e-15 * jz);
    let euler_form = Model::from_parts(
        r,
        built.races().to_vec(),
        built.imbalance().clone(),
        built.omega(),
    )
    .unwrap();
    let w0 = p.omega0();
    let t_end = 2.0;
    let spin = Spin::ramp(0.2 * w0, 2.5 * w0, t_end, 0.0).unwrap();
    let mut o = opts(t_end, Method::Dop853, 1e-10, 1e-13);
    o.t_eval = Some((0..=1000).map(|k| k as f64 * t_end / 1000.0).collect());
    // near the centre, balls at rest in the rotor frame (as the reproduce run-up)
    let mut y0 = vec![0.0; 2 * p.ndof()];
    y0[0] = 1e-4;
    let run = |m: &Model| {
        let sys = Scheduled::for_model(m, &spin).unwrap();
        simulate_system(&sys, &y0, &o, &mut never()).unwrap()
    };
    let (sb, sa) = (run(&built), run(&euler_form));
    let r_of = |q: &[f64]| q[0].hypot(q[1]);
    let peak = sb.q.iter().map(|q| r_of(q)).fold(0.0f64, f64::max);
    let peak_a = sa.q.iter().map(|q| r_of(q)).fold(0.0f64, f64::max);
    let dr =
        sa.q.iter()
            .zip(&sb.q)
            .map(|(qa, qb)| (r_of(qa) - r_of(qb)).abs())
            .fold(0.0f64, f64::max);
    let tilt = sb.q.iter().map(|q| q[2].hypot(q[3])).fold(0.0f64, f64::max);
    let dtilt =
        sa.q.iter()
            .zip(&sb.q)
            .map(|(qa, qb)| (qa[2] - qb[2]).hypot(qa[3] - qb[3]))
            .fold(0.0f64, f64::max);
    eprintln!(
        "SG run-up 0.2 -> 2.5 w0 in 2 s: peak r (B) {peak:.4e} m, (A) {peak_a:.4e} m, max |dr| \
         {dr:.3e} m ({:.2e}); peak tilt {tilt:.3e}, max |dtilt| {dtilt:.3e} ({:.2e})",
        dr / peak,
        dtilt / tilt
    );
    // measured: peak r (B) 1.7823e-2 m, (A) 1.7686e-2 m; max |Δr| 1.69e-4 m (0.95 %); tilt
    // 0.1327 rad, Δ 1.25e-3 (0.94 %)
    assert!(dr > 5e-3 * peak && dr < 2e-2 * peak, "{dr} of {peak}");
    assert!(
        dtilt > 5e-3 * tilt && dtilt < 2e-2 * tilt,
        "{dtilt} of {tilt}"
    );
}

//! Time integration (issue 4): analytic, cross-method and literature tests.
//!
//! * analytic: generalized-α coefficients and their convention, second order for
//!   ρ∞ ∈ {0, 0.5, 0.8, 1}, spectral radius ρ∞ at Ωh → ∞, no energy drift for ρ∞ = 1;
//!   DOP853 eighth order and its dense output, on a linear oscillator implementing
//!   `MechanicalSystem`;
//! * cross-method: both methods against a DOP853 reference at rtol 1e-13 on the ABB at
//!   ω/ω0 = 0.5 and 3 over 0.5 s, with the achieved error falling as rtol is tightened;
//! * literature: the paper's figures 5–7 (section 5): balancing at ω/ω0 = 3, no settling at
//!   ω/ω0 = 1, an unbalanced steady state with φ1 = φ2 at ω/ω0 = 0.5;
//! * options and failures: typed errors naming the option, cancellation, max_steps, a
//!   forced Newton failure.

use abbsim::Model;
use abbsim::eom::{Abb, MechanicalSystem};
use abbsim::integrate::{
    Method, SimOptions, Solution, galpha, galpha_coefficients, paper_initial_state, simulate,
    simulate_system, simulate_with_cancel,
};
use abbsim::{AbbError, Param, Params};
use nalgebra::Matrix3;

fn paper_at(w: f64) -> Params {
    Params::paper().with(Param::OmegaRatio, w).expect("valid")
}

/// m q̈ + c q̇ + k q = 0, one degree of freedom.
#[derive(Clone, Copy)]
struct Oscillator {
    m: f64,
    c: f64,
    k: f64,
}

impl Oscillator {
    fn new(omega: f64, zeta: f64) -> Self {
        Oscillator {
            m: 1.0,
            c: 2.0 * zeta * omega,
            k: omega * omega,
        }
    }
    /// Exact (q, q̇) at t from q(0) = 1, q̇(0) = 0 (underdamped).
    fn exact(&self, t: f64) -> (f64, f64) {
        let wn = (self.k / self.m).sqrt();
        let z = self.c / (2.0 * self.m * wn);
        let wd = wn * (1.0 - z * z).sqrt();
        let e = (-z * wn * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let q = e * (c + z * wn / wd * s);
        let v = -e * wn * wn / wd * s;
        (q, v)
    }
}

impl MechanicalSystem for Oscillator {
    fn ndof(&self) -> usize {
        1
    }
    fn mass_force(&self, _t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        mass[0] = self.m;
        force[0] = self.c * qd[0] + self.k * q[0];
    }
    fn tangents(
        &self,
        _t: f64,
        _q: &[f64],
        _qd: &[f64],
        _qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        dq[0] = self.k;
        dqd[0] = self.c;
    }
}

fn never() -> impl FnMut() -> bool {
    || false
}

/// Least-squares slope of ln(err) against ln(h).
fn slope(h: &[f64], e: &[f64]) -> f64 {
    let n = h.len() as f64;
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = e.iter().map(|v| v.ln()).collect();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

fn end_error(osc: &Oscillator, method: Method, rho: f64, dt: f64, t_end: f64) -> f64 {
    let mut o = SimOptions::new(t_end);
    o.method = method;
    o.dt = Some(dt);
    o.rho_inf = rho;
    o.t_eval = Some(vec![t_end]);
    let s = simulate_system(osc, &[1.0, 0.0], &o, &mut never()).expect("runs");
    let (q, v) = osc.exact(t_end);
    let wn = (osc.k / osc.m).sqrt();
    ((s.q[0][0] - q).powi(2) + ((s.qdot[0][0] - v) / wn).powi(2)).sqrt()
}

// ---------------------------------------------------------------- analytic

#[test]
fn analytic_galpha_coefficients_and_convention() {
    // ρ∞ = 1: α_m = α_f = 1/2, γ = 1/2, β = 1/4 (trapezoidal rule)
    let c = galpha_coefficients(1.0);
    assert!((c.alpha_m - 0.5).abs() < 1e-15 && (c.alpha_f - 0.5).abs() < 1e-15);
    assert!((c.gamma - 0.5).abs() < 1e-15 && (c.beta - 0.25).abs() < 1e-15);
    // ρ∞ = 0.5: α_m = 0, α_f = 1/3, γ = 5/6, β = 4/9
    let c = galpha_coefficients(0.5);
    assert!(c.alpha_m.abs() < 1e-15 && (c.alpha_f - 1.0 / 3.0).abs() < 1e-15);
    assert!((c.gamma - 5.0 / 6.0).abs() < 1e-15 && (c.beta - 4.0 / 9.0).abs() < 1e-15);
    // ρ∞ = 0: α_m = −1, α_f = 0, γ = 3/2, β = 1
    let c = galpha_coefficients(0.0);
    assert!((c.alpha_m + 1.0).abs() < 1e-15 && c.alpha_f.abs() < 1e-15);
    assert!((c.gamma - 1.5).abs() < 1e-15 && (c.beta - 1.0).abs() < 1e-15);
}

#[test]
fn analytic_galpha_is_second_order() {
    let osc = Oscillator::new(2.0 * std::f64::consts::PI, 0.05);
    let hs = [1.0 / 40.0, 1.0 / 80.0, 1.0 / 160.0, 1.0 / 320.0];
    for rho in [0.0, 0.5, 0.8, 1.0] {
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| end_error(&osc, Method::GeneralizedAlpha, rho, h, 1.0))
            .collect();
        let p = slope(&hs, &errs);
        assert!(
            (p - 2.0).abs() <= 0.1,
            "rho_inf = {rho}: order {p}, errors {errs:?}"
        );
    }
}

/// The amplification matrix of one step on (q, h q̇, h² a), measured column by column with
/// the stepper (so the implementation, not a transcription of the formulas, is tested).
fn spectral_radius(rho: f64, omega_h: f64) -> f64 {
    let h = 1.0;
    let osc = Oscillator::new(omega_h / h, 0.0);
    let mut o = SimOptions::new(1.0);
    o.rho_inf = rho;
    let mut a = Matrix3::zeros();
    for j in 0..3 {
        let mut s = galpha::Stepper::new(osc, &[0.0, 0.0], &o).expect("stepper");
        let mut x = [0.0; 3];
        x[j] = 1.0;
        let (q, v, acc) = (x[0], x[1] / h, x[2] / (h * h));
        let qdd = -(osc.k * q + osc.c * v) / osc.m;
        s.set_state(&[q], &[v], &[qdd], &[acc], h).expect("state");
        s.step(h).expect("linear step converges");
        a[(0, j)] = s.q()[0];
        a[(1, j)] = s.qdot()[0] * h;
        a[(2, j)] = s.accel_alg()[0] * h * h;
    }
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

#[test]
fn analytic_galpha_spectral_radius_at_infinity_is_rho_inf() {
    for rho in [0.0, 0.5, 0.8, 1.0] {
        let r = spectral_radius(rho, 1e5);
        assert!(
            (r - rho).abs() < 1e-3,
            "rho_inf = {rho}: spectral radius {r}"
        );
        // and the method is dissipative, not amplifying, at moderate Ωh
        let r1 = spectral_radius(rho, 3.0);
        assert!(
            r1 <= 1.0 + 1e-12,
            "rho_inf = {rho}: radius {r1} at Omega h = 3"
        );
    }
}

#[test]
fn analytic_galpha_no_energy_drift_for_rho_one() {
    let osc = Oscillator::new(2.0 * std::f64::consts::PI, 0.0);
    let mut o = SimOptions::new(1000.0);
    o.dt = Some(0.01); // 1e5 steps, Ωh ≈ 0.063
    o.rho_inf = 1.0;
    let s = simulate_system(&osc, &[1.0, 0.0], &o, &mut never()).expect("runs");
    assert_eq!(s.stats.steps, 100_000);
    let e: Vec<f64> = (0..s.len())
        .map(|k| 0.5 * osc.m * s.qdot[k][0].powi(2) + 0.5 * osc.k * s.q[k][0].powi(2))
        .collect();
    let e0 = e[0];
    let worst = e.iter().map(|v| (v / e0 - 1.0).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "energy varies by {worst:e}");
    // with ρ∞ = 0.8 the same run loses energy visibly (the test can tell the difference)
    o.rho_inf = 0.8;
    o.t_end = 100.0;
    let s = simulate_system(&osc, &[1.0, 0.0], &o, &mut never()).expect("runs");
    let k = s.len() - 1;
    let e_end = 0.5 * s.qdot[k][0].powi(2) + 0.5 * osc.k * s.q[k][0].powi(2);
    assert!(
        e_end / e0 < 1.0 - 1e-6,
        "rho_inf = 0.8 keeps energy {}",
        e_end / e0
    );
}

#[test]
fn analytic_dop853_is_eighth_order() {
    let osc = Oscillator::new(2.0 * std::f64::consts::PI, 0.05);
    let hs = [1.0 / 8.0, 1.0 / 12.0, 1.0 / 16.0, 1.0 / 24.0];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| end_error(&osc, Method::Dop853, 0.8, h, 1.0))
        .collect();
    let p = slope(&hs, &errs);
    assert!((p - 8.0).abs() <= 0.3, "order {p}, errors {errs:?}");
}

#[test]
fn analytic_dense_output_matches_exact_solution() {
    let osc = Oscillator::new(2.0 * std::f64::consts::PI, 0.05);
    let ts: Vec<f64> = (0..=97).map(|k| k as f64 * 0.0301).collect();
    for (method, rtol, tol) in [
        (Method::Dop853, 1e-10, 1e-8),
        (Method::GeneralizedAlpha, 1e-8, 2e-5),
    ] {
        let mut o = SimOptions::new(3.0);
        o.method = method;
        o.rtol = rtol;
        o.t_eval = Some(ts.clone());
        let s = simulate_system(&osc, &[1.0, 0.0], &o, &mut never()).expect("runs");
        assert_eq!(s.t, ts);
        // fewer steps than outputs: the values between steps come from the interpolant
        let worst = ts
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let (q, v) = osc.exact(t);
                (s.q[k][0] - q).abs().max((s.qdot[k][0] - v).abs() / 6.3)
            })
            .fold(0.0, f64::max);
        assert!(worst < tol, "{method}: dense output error {worst:e}");
    }
}

// ---------------------------------------------------------------- cross-method

fn run(p: &Params, method: Method, t_end: f64, rtol: f64, atol: f64) -> Solution {
    let mut o = SimOptions::new(t_end);
    o.method = method;
    o.rtol = rtol;
    o.atol = atol;
    o.t_eval = Some(vec![t_end]);
    simulate(&Model::new(p), &o).expect("runs")
}

/// Largest error of the end state relative to a reference, per component scaled by
/// (1e-6 m, 1 rad) for coordinates and ×ω for rates.
fn state_error(p: &Params, a: &Solution, b: &Solution) -> f64 {
    let w = p.omega();
    let (qa, qb) = (a.q.last().expect("q"), b.q.last().expect("q"));
    let (va, vb) = (a.qdot.last().expect("v"), b.qdot.last().expect("v"));
    let sc = |i: usize| if i < 2 { 1e-3 } else { 1.0 };
    (0..qa.len())
        .map(|i| ((qa[i] - qb[i]).abs() / sc(i)).max((va[i] - vb[i]).abs() / (sc(i) * w)))
        .fold(0.0, f64::max)
}

/// The promise of a local error control: the global error is at most a modest multiple of
/// (number of steps) × rtol in the scaled norm of `state_error`. Measured multiples are 0.2–4
/// for both methods at ω/ω0 = 0.5 and 3 (see the report); 10 is the bound tested.
const PROMISE: f64 = 10.0;

#[test]
fn cross_method_both_methods_converge_to_a_tight_reference() {
    for w in [0.5, 3.0] {
        let p = paper_at(w);
        let reference = run(&p, Method::Dop853, 0.5, 1e-13, 1e-15);
        for (method, rtols, fall) in [
            (Method::Dop853, &[1e-6, 1e-8, 1e-10][..], 30.0),
            (Method::GeneralizedAlpha, &[1e-5, 1e-7][..], 10.0),
        ] {
            let mut last = f64::INFINITY;
            for &rtol in rtols {
                let s = run(&p, method, 0.5, rtol, rtol * 1e-2);
                let e = state_error(&p, &s, &reference);
                let promise = PROMISE * s.stats.steps as f64 * rtol;
                assert!(
                    e < promise,
                    "omega_ratio {w}, {method} rtol {rtol}: error {e:e} > {promise:e}"
                );
                assert!(
                    e * fall < last,
                    "omega_ratio {w}, {method}: error {e:e} at rtol {rtol} did not fall {fall}x from {last:e}"
                );
                last = e;
            }
        }
    }
}

// ---------------------------------------------------------------- literature

/// Balls on the far side of the imbalance at ±120° (ERRATA 2), within 0.01°, modulo 360°.
fn near_deg(angle_rad: f64, target_deg: f64, tol_deg: f64) -> bool {
    let d = (angle_rad.to_degrees() - target_deg).rem_euclid(360.0);
    d.min(360.0 - d) <= tol_deg
}

// The generalized-α runs with default settings (rtol 1e-8) take 0.3–1 million steps: about
// 0.5 s with optimization, 5–10 s each without. The workspace compiles abbsim-core with
// opt-level 2 in the dev profile (root Cargo.toml), so these `long_literature_*` tests run in
// every `cargo test`.

fn check_balanced(p: &Params, method: Method) {
    // Figure 7: r, α, β → 0, φ1 → +120°, φ2 → −120°. The run settles by t ≈ 6 s (see the
    // report), so 8 s is enough.
    let mut o = SimOptions::new(8.0);
    o.method = method;
    o.t_eval = Some(vec![8.0]);
    let s = simulate(&Model::new(p), &o).expect("runs");
    assert!(s.success, "{method}: {}", s.message);
    let q = &s.q[0];
    let r = q[0].hypot(q[1]) / p.radius();
    assert!(r < 1e-5, "{method}: r/R = {r:e}");
    assert!(
        q[2].abs() < 1e-4 && q[3].abs() < 1e-4,
        "{method}: alpha, beta = {}, {}",
        q[2],
        q[3]
    );
    assert!(
        near_deg(q[4], 120.0, 0.01),
        "{method}: phi1 = {} deg",
        q[4].to_degrees()
    );
    assert!(
        near_deg(q[5], -120.0, 0.01),
        "{method}: phi2 = {} deg",
        q[5].to_degrees()
    );
}

#[test]
fn literature_balances_at_omega_ratio_3_dop853_defaults() {
    check_balanced(&paper_at(3.0), Method::Dop853);
}

#[test]
fn long_literature_balances_at_omega_ratio_3_galpha_defaults() {
    check_balanced(&paper_at(3.0), Method::GeneralizedAlpha);
}

fn check_varying(p: &Params, method: Method) {
    // Figure 6: no converged values. Over the last 2 s of a 10 s run r/R still swings widely
    // and the balls keep moving relative to the rotor.
    let mut o = SimOptions::new(10.0);
    o.method = method;
    o.t_eval = Some((0..=200).map(|k| 8.0 + k as f64 * 0.01).collect());
    let s = simulate(&Model::new(p), &o).expect("runs");
    let r: Vec<f64> = s.r().iter().map(|v| v / p.radius()).collect();
    let (lo, hi) = r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        hi - lo > 0.01,
        "{method}: r/R only varies from {lo:e} to {hi:e}"
    );
    let ball_speed = s.qdot.iter().map(|v| v[4].abs()).fold(0.0, f64::max);
    assert!(
        ball_speed > 1.0,
        "{method}: balls at rest (|phi1 dot| <= {ball_speed} rad/s)"
    );
}

#[test]
fn literature_keeps_varying_at_omega_ratio_1_dop853() {
    check_varying(&paper_at(1.0), Method::Dop853);
}

#[test]
fn long_literature_keeps_varying_at_omega_ratio_1_galpha() {
    check_varying(&paper_at(1.0), Method::GeneralizedAlpha);
}

/// The ω/ω0 = 0.5 state at t = 12 s with a method's defaults, checked against figure 5:
/// a steady state with r, α, β ≠ 0 and φ1 = φ2.
fn check_settled_half(method: Method) -> Vec<f64> {
    let p = paper_at(0.5);
    let mut o = SimOptions::new(12.0);
    o.method = method;
    o.t_eval = Some(vec![12.0]);
    let s = simulate(&Model::new(&p), &o).expect("runs");
    let (q, v) = (&s.q[0], &s.qdot[0]);
    let r = q[0].hypot(q[1]) / p.radius();
    assert!(
        r > 1e-2,
        "{method}: r/R = {r:e} (the balancer should not balance)"
    );
    assert!(
        q[2].abs() > 1e-3 && q[3].abs() > 1e-3,
        "{method}: alpha, beta = {}, {}",
        q[2],
        q[3]
    );
    assert!(
        (q[4] - q[5]).abs() < 1e-6,
        "{method}: phi1 - phi2 = {}",
        q[4] - q[5]
    );
    let rate = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(rate < 1e-6, "{method}: not steady, max |qdot| = {rate:e}");
    q.clone()
}

#[test]
fn literature_settles_unbalanced_at_omega_ratio_0_5_dop853() {
    check_settled_half(Method::Dop853);
}

#[test]
fn long_literature_settles_unbalanced_at_omega_ratio_0_5_galpha_same_state() {
    let a = check_settled_half(Method::Dop853);
    let b = check_settled_half(Method::GeneralizedAlpha);
    for i in 0..a.len() {
        assert!(
            (a[i] - b[i]).abs() <= 1e-6 * a[i].abs().max(1e-3),
            "component {i}: {} vs {}",
            a[i],
            b[i]
        );
    }
}

// ---------------------------------------------------------------- options and failures

fn err_names(o: &SimOptions, p: &Params, name: &str) {
    match simulate(&Model::new(p), o) {
        Err(AbbError::InvalidOption { name: n, .. }) => {
            assert!(n.starts_with(name), "expected option {name}, got {n}")
        }
        other => panic!("expected InvalidOption({name}), got {other:?}"),
    }
}

#[test]
fn options_are_validated_and_named() {
    let p = Params::paper();
    let base = SimOptions::new(0.01);
    let mut o = base.clone();
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        o.t_end = t;
        err_names(&o, &p, "t_end");
    }
    for (dt, ok) in [
        (0.0, false),
        (-1e-3, false),
        (f64::NAN, false),
        (0.02, false),
        (0.01, true),
    ] {
        let mut o = base.clone();
        o.dt = Some(dt);
        if ok {
            assert!(simulate(&Model::new(&p), &o).is_ok());
        } else {
            err_names(&o, &p, "dt");
        }
    }
    let mut o = base.clone();
    o.dt = Some(1e-12);
    err_names(&o, &p, "dt"); // 1e10 steps: refused up front
    for rho in [-0.1, 1.1, f64::NAN] {
        let mut o = base.clone();
        o.rho_inf = rho;
        err_names(&o, &p, "rho_inf");
    }
    for rtol in [0.0, -1e-6, 1e-16, 1.0, f64::NAN] {
        let mut o = base.clone();
        o.rtol = rtol;
        err_names(&o, &p, "rtol");
    }
    for atol in [0.0, -1.0, f64::INFINITY] {
        let mut o = base.clone();
        o.atol = atol;
        err_names(&o, &p, "atol");
    }
    let mut o = base.clone();
    o.y0 = Some(vec![0.0; 11]);
    err_names(&o, &p, "y0");
    let mut y = paper_initial_state(&Model::new(&p));
    y[7] = f64::NAN;
    o.y0 = Some(y);
    err_names(&o, &p, "y0[7]");
    for te in [
        vec![],
        vec![0.005, 0.002],
        vec![0.0, 0.02],
        vec![-1.0],
        vec![f64::NAN],
        vec![0.001, 0.001],
    ] {
        let mut o = base.clone();
        o.t_eval = Some(te);
        err_names(&o, &p, "t_eval");
    }
    let mut o = base.clone();
    o.max_steps = 0;
    err_names(&o, &p, "max_steps");
    assert!(matches!(
        "rk45".parse::<Method>(),
        Err(AbbError::InvalidOption { ref name, .. }) if name == "method"
    ));
    for m in [Method::GeneralizedAlpha, Method::Dop853] {
        assert_eq!(m.name().parse::<Method>().expect("parses"), m);
    }
}

#[test]
fn cancellation_stops_the_run() {
    let p = paper_at(3.0);
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut calls = 0;
        let mut cancel = || {
            calls += 1;
            calls >= 3
        };
        let mut o = SimOptions::new(100.0);
        o.method = method;
        let r = simulate_with_cancel(&Model::new(&p), &o, &mut cancel);
        assert!(matches!(r, Err(AbbError::Cancelled)), "{method}: {r:?}");
    }
}

#[test]
fn max_steps_ends_with_success_false() {
    let p = paper_at(3.0);
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(1.0);
        o.method = method;
        o.max_steps = 20;
        let s = simulate(&Model::new(&p), &o).expect("a result, not an error");
        assert!(!s.success);
        assert!(s.message.contains("max_steps"), "{}", s.message);
        assert!(s.len() <= 21 && s.len() >= 2);
        assert!(s.t.last().copied().unwrap_or(1.0) < 1.0);
    }
}

/// The ABB whose forces become NaN after `t_bad`: every step past it must fail visibly.
struct PoisonedAfter {
    abb: Abb,
    t_bad: f64,
}

impl MechanicalSystem for PoisonedAfter {
    fn ndof(&self) -> usize {
        MechanicalSystem::ndof(&self.abb)
    }
    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        MechanicalSystem::mass_force(&self.abb, t, q, qd, mass, force);
        if t > self.t_bad {
            force[0] = f64::NAN;
        }
    }
    fn tangents(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        MechanicalSystem::tangents(&self.abb, t, q, qd, qdd, dq, dqd);
    }
}

#[test]
fn numerical_failure_is_a_convergence_error_with_t_and_h() {
    let p = paper_at(3.0);
    let sys = PoisonedAfter {
        abb: Abb::new(&p),
        t_bad: 0.01,
    };
    let y0 = paper_initial_state(&Model::new(&p));
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(0.1);
        o.method = method;
        match simulate_system(&sys, &y0, &o, &mut never()) {
            Err(AbbError::Convergence { t, h, reason, .. }) => {
                assert!((t - 0.01).abs() < 1e-9, "{method}: t = {t}");
                assert!(h > 0.0 && h < 1e-12, "{method}: h = {h:e}");
                assert!(reason.contains("min_step"), "{method}: {reason}");
            }
            other => panic!(
                "{method}: expected a Convergence error, got {:?}",
                other.map(|s| s.message)
            ),
        }
    }
    // a Newton iteration that cannot converge within its cap: one iteration allowed and the
    // predictor is never exact at ω/ω0 = 3, so the step is halved to the floor
    let mut o = SimOptions::new(0.1);
    o.newton_max_iter = 1;
    o.min_step = Some(1e-3);
    o.first_step = Some(1e-2);
    match simulate(&Model::new(&p), &o) {
        Err(AbbError::Convergence {
            t,
            iterations,
            residual,
            reason,
            ..
        }) => {
            assert_eq!(t, 0.0);
            assert_eq!(iterations, 1);
            assert!(residual.is_finite() && residual > 0.0);
            assert!(reason.contains("Newton"), "{reason}");
        }
        other => panic!(
            "expected a Convergence error, got {:?}",
            other.map(|s| s.message)
        ),
    }
}

#[test]
fn huge_fixed_steps_give_a_result_or_a_typed_error() {
    let p = paper_at(3.0);
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(1.0);
        o.method = method;
        o.dt = Some(0.5);
        match simulate(&Model::new(&p), &o) {
            Ok(s) => {
                if s.success {
                    assert!(
                        s.q.iter().flatten().all(|v| v.is_finite()),
                        "{method}: NaN in a success"
                    );
                }
            }
            Err(AbbError::Convergence { .. }) => {}
            Err(e) => panic!("{method}: unexpected error {e}"),
        }
    }
}

#[test]
fn solution_helpers_and_initial_state() {
    let p = paper_at(3.0);
    let y0 = paper_initial_state(&Model::new(&p));
    let deg = std::f64::consts::PI / 180.0;
    assert_eq!(y0.len(), 12);
    assert_eq!(
        &y0[..6],
        &[1e-3, 0.0, 18.0 * deg, 18.0 * deg, 45.0 * deg, 90.0 * deg]
    );
    assert!(y0[6..].iter().all(|&v| v == 0.0));
    let mut o = SimOptions::new(0.2);
    o.method = Method::Dop853;
    let s = simulate(&Model::new(&p), &o).expect("runs");
    assert_eq!(s.t[0], 0.0);
    assert_eq!(*s.t.last().expect("t"), 0.2);
    assert!(s.t.windows(2).all(|w| w[1] > w[0]));
    let (r, psi, x, y) = (s.r(), s.psi(), s.x(), s.y());
    for k in 0..s.len() {
        assert!((r[k] * psi[k].cos() - x[k]).abs() <= 1e-12 * r[k].max(1e-12));
        assert!((-r[k] * psi[k].sin() - y[k]).abs() <= 1e-12 * r[k].max(1e-12));
        if k > 0 {
            assert!((psi[k] - psi[k - 1]).abs() <= std::f64::consts::PI);
        }
    }
    assert_eq!(s.phi(1).len(), s.len());
    assert!(s.phi(2).is_empty());
    assert_eq!(s.n_balls, 2);
    assert!(s.polar(0).is_some_and(|ps| (ps.r - 1e-3).abs() < 1e-15));
    // other ball counts run and keep their shapes
    for n in [1usize, 3] {
        let pn = p.with(Param::NBalls, n as f64).expect("valid");
        let mut o = SimOptions::new(0.01);
        o.t_eval = Some(vec![0.0, 0.01]);
        let s = simulate(&Model::new(&pn), &o).expect("runs");
        assert_eq!(s.q[1].len(), n + 4);
        assert_eq!(s.n_balls, n);
    }
}

/// Report: achieved error against rtol for both methods (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn report_error_vs_rtol() {
    for w in [0.5, 3.0] {
        let p = paper_at(w);
        let reference = run(&p, Method::Dop853, 0.5, 1e-13, 1e-15);
        for rtol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
            let a = run(&p, Method::Dop853, 0.5, rtol, rtol * 1e-3);
            let b = run(&p, Method::GeneralizedAlpha, 0.5, rtol, rtol * 1e-2);
            let b2 = run(&p, Method::GeneralizedAlpha, 0.5, rtol, 1e-10);
            eprintln!(
                "w {w} rtol {rtol:e}: dop {:e} ({} steps) galpha {:e} ({} steps) galpha(atol def) {:e} ({} steps)",
                state_error(&p, &a, &reference),
                a.stats.steps,
                state_error(&p, &b, &reference),
                b.stats.steps,
                state_error(&p, &b2, &reference),
                b2.stats.steps
            );
        }
    }
}

/// Report (run with `--ignored --nocapture`, release): the settled state at ω/ω0 = 0.5, the
/// end state at ω/ω0 = 3 and the behaviour at ω/ω0 = 1, with both methods' default settings.
#[test]
#[ignore]
fn report_time_responses() {
    let ts: Vec<f64> = (0..=2000).map(|k| k as f64 * 0.01).collect();
    for w in [0.5, 1.0, 3.0] {
        let p = paper_at(w);
        for m in [Method::Dop853, Method::GeneralizedAlpha] {
            let mut o = SimOptions::new(20.0);
            o.method = m;
            o.t_eval = Some(ts.clone());
            let t0 = std::time::Instant::now();
            let s = simulate(&Model::new(&p), &o).expect("runs");
            let el = t0.elapsed();
            let rr = p.radius();
            let r = s.r();
            let last = s.q.last().expect("end");
            let (phi1, phi2) = (last[4].to_degrees(), last[5].to_degrees());
            eprintln!(
                "omega_ratio {w} {m}: {el:?} steps {} rejected {} nfev {}; end r/R = {:.5e}, alpha = {:.5e}, beta = {:.5e}, phi1 = {:.5} deg, phi2 = {:.5} deg",
                s.stats.steps,
                s.stats.rejected,
                s.stats.nfev,
                r[r.len() - 1] / rr,
                last[2],
                last[3],
                phi1,
                phi2
            );
            let n = s.len();
            // settling: last time outside 1 % of the end value (r/R, α, β) or 0.1° (φ)
            let out = |k: usize| {
                let q = &s.q[k];
                (r[k] - r[n - 1]).abs() > 0.01 * r[n - 1]
                    || (q[2] - last[2]).abs() > 0.01 * last[2].abs()
                    || (q[3] - last[3]).abs() > 0.01 * last[3].abs()
                    || (q[4] - last[4]).abs().to_degrees() > 0.1
                    || (q[5] - last[5]).abs().to_degrees() > 0.1
            };
            let ts_settle = (0..n).rev().find(|&k| out(k)).map(|k| s.t[k + 1]);
            let k1 = ts.iter().position(|&t| t >= 18.0).expect("grid");
            let (lo, hi) = r[k1..]
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            eprintln!(
                "    settling time (1 %, 0.1 deg) {:?} s; r/R over [18, 20] s from {:.4e} to {:.4e}",
                ts_settle,
                lo / rr,
                hi / rr
            );
        }
    }
}

/// Issue 5's check: the steady state of the ω/ω0 = 0.5 response (paper initial state, DOP853
/// defaults, t = 20 s) is one of `equilibrium::unbalanced`, marked stable, to 1e-6 relative.
#[test]
fn cross_method_half_speed_steady_state_is_a_stable_unbalanced_equilibrium() {
    let p = paper_at(0.5);
    let mut o = SimOptions::new(20.0);
    o.method = Method::Dop853;
    o.t_eval = Some(vec![20.0]);
    let s = simulate(&Model::new(&p), &o).expect("runs");
    let q = &s.q[0];
    let wrap = |a: f64| {
        let w = a.rem_euclid(std::f64::consts::TAU);
        if w > std::f64::consts::PI {
            w - std::f64::consts::TAU
        } else {
            w
        }
    };
    let mut phi: Vec<f64> = q[4..].iter().map(|&a| wrap(a)).collect();
    phi.sort_by(|a, b| b.total_cmp(a));
    let r = q[0].hypot(q[1]);
    let eqs = abbsim::equilibrium::unbalanced(&Model::new(&p)).expect("equilibria");
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let hit = eqs.iter().find(|e| {
        rel(r, e.r) < 1e-6
            && rel(q[2], e.alpha) < 1e-6
            && rel(q[3], e.beta) < 1e-6
            && phi.iter().zip(&e.phi).all(|(a, b)| rel(*a, *b) < 1e-6)
    });
    let e = hit.unwrap_or_else(|| {
        panic!(
            "steady state r = {r:e}, alpha = {}, beta = {}, phi = {phi:?} is none of {:?}",
            q[2],
            q[3],
            eqs.iter()
                .map(|e| (e.r, e.alpha, e.beta, e.phi.clone()))
                .collect::<Vec<_>>()
        )
    });
    assert!(
        e.stable,
        "the equilibrium reached is marked unstable (abscissa {})",
        e.abscissa
    );
}

/// analytic (issue 11 reproducers): tolerances and first steps too small to be meaningful are
/// refused before any work, naming the option and the rule; before the fix `atol = 1e-150`
/// stored a point at t = 0 per step until max_steps, `first_step = 5e-324` gave h = NaN, and
/// DOP853 with rtol 1e-6, atol 1e-200 blamed a finite right-hand side.
#[test]
fn analytic_meaningless_tolerances_are_refused() {
    let p = Params::paper();
    let refused = |o: &SimOptions, name: &str, rule: &str| match simulate(&Model::new(&p), o) {
        Err(AbbError::InvalidOption {
            name: n, rule: r, ..
        }) => {
            assert_eq!(n, name);
            assert!(r.contains(rule), "{r}");
        }
        other => panic!("expected InvalidOption({name}), got {other:?}"),
    };
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(0.01);
        o.method = method;
        o.max_steps = 1000;
        o.atol = 1e-150;
        refused(&o, "atol", ">= 1e-30");
        o.rtol = 1e-6;
        o.atol = 1e-200;
        refused(&o, "atol", ">= 1e-30");
        let mut o = SimOptions::new(0.01);
        o.method = method;
        for h in [5e-324, 1e-300, 1e-18, 0.02] {
            o.first_step = Some(h);
            refused(&o, "first_step", "16 ulp of t_end");
        }
        // the boundary values are accepted
        o.first_step = Some(0.01);
        o.atol = 1e-30;
        o.t_end = 0.01;
        assert!(simulate(&Model::new(&p), &o).expect("runs").success);
    }
}

/// analytic (issue 11): a step that underflows (here forced by max_step = 1e-300) ends the run
/// at once with a Convergence error that says so, in both methods; before the fix the run
/// stored a point at t = 0 per step until max_steps.
#[test]
fn analytic_step_underflow_is_a_convergence_error_at_once() {
    let p = Params::paper();
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(0.01);
        o.method = method;
        o.max_steps = 1000;
        o.max_step = 1e-300;
        match simulate(&Model::new(&p), &o) {
            Err(AbbError::Convergence { t, h, reason, .. }) => {
                assert_eq!((t, h), (0.0, 1e-300));
                assert!(
                    reason.contains("underflowed") && reason.contains(method.name()),
                    "{reason}"
                );
            }
            other => panic!("{method}: expected Convergence, got {other:?}"),
        }
    }
}

/// analytic (issue 11): the smallest accepted atol, 1e-30, runs to t_end in both methods with
/// the automatic first step (whose heuristic guess, ~1e-27 s here, is raised to the step floor
/// instead of failing).
#[test]
fn analytic_smallest_atol_runs_with_the_automatic_first_step() {
    let p = Params::paper();
    for method in [Method::GeneralizedAlpha, Method::Dop853] {
        let mut o = SimOptions::new(0.01);
        o.method = method;
        o.atol = 1e-30;
        o.t_eval = Some(vec![0.01]);
        let s = simulate(&Model::new(&p), &o).expect("runs");
        assert!(s.success, "{method}: {}", s.message);
    }
}

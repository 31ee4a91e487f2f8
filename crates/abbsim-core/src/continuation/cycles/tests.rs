use super::*;
use crate::continuation::locate_hopf;
use crate::integrate::{Method, SimOptions, simulate_system};
use crate::model::MechanicalSystem;
use std::f64::consts::PI;

/// van der Pol x'' − μ(1 − x²)x' + x = 0 as (x, v), λ = μ.
struct VdP;
impl System for VdP {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, y: &DVector<f64>, mu: f64, out: &mut DVector<f64>) {
        out[0] = y[1];
        out[1] = mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(&self, y: &DVector<f64>, mu: f64, out: &mut DMatrix<f64>) {
        out[(0, 0)] = 0.0;
        out[(0, 1)] = 1.0;
        out[(1, 0)] = -2.0 * mu * y[0] * y[1] - 1.0;
        out[(1, 1)] = mu * (1.0 - y[0] * y[0]);
    }
    fn parameter_derivative(&self, y: &DVector<f64>, _mu: f64, out: &mut DVector<f64>) {
        out[0] = 0.0;
        out[1] = (1.0 - y[0] * y[0]) * y[1];
    }
}

/// The same as a mechanical system for abbsim's DOP853 (M = 1, N = x − μ(1 − x²)ẋ).
struct VdPMech(f64);
impl MechanicalSystem for VdPMech {
    fn ndof(&self) -> usize {
        1
    }
    fn mass_force(&self, _t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        mass[0] = 1.0;
        force[0] = q[0] - self.0 * (1.0 - q[0] * q[0]) * qd[0];
    }
    fn tangents(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        _qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        dq[0] = 1.0 + 2.0 * self.0 * q[0] * qd[0];
        dqd[0] = -self.0 * (1.0 - q[0] * q[0]);
    }
    fn n_balls(&self) -> usize {
        0
    }
}

fn dop853(mu: f64, y0: &[f64], t_end: f64) -> Vec<f64> {
    let mut o = SimOptions::new(t_end);
    o.method = Method::Dop853;
    o.rtol = 1e-13;
    o.atol = 1e-15;
    let sol = simulate_system(&VdPMech(mu), y0, &o, &mut || false).unwrap();
    assert!(sol.success);
    vec![sol.q.last().unwrap()[0], sol.qdot.last().unwrap()[0]]
}

/// Radial normal form r' = r(β + σ r² + ρ r⁴), θ' = ω in Cartesian form, λ = β.
struct Radial {
    sigma: f64,
    rho: f64,
    omega: f64,
}
impl System for Radial {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, y: &DVector<f64>, b: f64, out: &mut DVector<f64>) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let g = b + self.sigma * r2 + self.rho * r2 * r2;
        out[0] = g * y[0] - self.omega * y[1];
        out[1] = g * y[1] + self.omega * y[0];
    }
    fn jacobian(&self, y: &DVector<f64>, b: f64, out: &mut DMatrix<f64>) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let g = b + self.sigma * r2 + self.rho * r2 * r2;
        let dg = self.sigma + 2.0 * self.rho * r2; // ∂g/∂(r²)
        out[(0, 0)] = g + 2.0 * dg * y[0] * y[0];
        out[(0, 1)] = 2.0 * dg * y[0] * y[1] - self.omega;
        out[(1, 0)] = 2.0 * dg * y[0] * y[1] + self.omega;
        out[(1, 1)] = g + 2.0 * dg * y[1] * y[1];
    }
    fn parameter_derivative(&self, y: &DVector<f64>, _b: f64, out: &mut DVector<f64>) {
        out[0] = y[0];
        out[1] = y[1];
    }
}

/// A cycle r = 1, z = u = v = 0, T = 2π for every λ whose transverse multipliers are known in
/// closed form: (ρ = r − 1, z)' = [c I + d S(θ)] (ρ, z), S(θ) the reflection
/// [[cos θ, sin θ], [sin θ, −cos θ]], c = (a + b)/2, d = (a − b)/2, a = λ, b = −2: a Möbius
/// twist, multipliers −exp(2π μ±), μ the eigenvalues of [[a, ½], [−½, b]]: a period doubling
/// at ab + ¼ = 0, λ = 1/8. (u, v)' = (λ u − ν v, ν u + λ v): the pair exp(2π(λ ± iν)), a
/// torus at λ = 0.
struct Twist;
const NU: f64 = 0.3;
impl Twist {
    fn f(y: &[f64], l: f64) -> [f64; 5] {
        let (x, yy, z, u, v) = (y[0], y[1], y[2], y[3], y[4]);
        let r = (x * x + yy * yy).sqrt();
        let (c, s) = (x / r, yy / r);
        let (a, b) = (l, -2.0);
        let (cc, dd) = (0.5 * (a + b), 0.5 * (a - b));
        let rho = r - 1.0;
        let rdot = (cc + dd * c) * rho + dd * s * z;
        let zdot = dd * s * rho + (cc - dd * c) * z;
        [
            rdot * c - yy,
            rdot * s + x,
            zdot,
            l * u - NU * v,
            NU * u + l * v,
        ]
    }
}
impl System for Twist {
    fn dim(&self) -> usize {
        5
    }
    fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        out.copy_from_slice(&Self::f(y.as_slice(), l));
    }
    fn jacobian(&self, y: &DVector<f64>, l: f64, out: &mut DMatrix<f64>) {
        // central differences (the test is about the multipliers, not the Jacobian code)
        let h = 1e-6;
        for j in 0..5 {
            let mut p = y.clone();
            let mut m = y.clone();
            p[j] += h;
            m[j] -= h;
            let (fp, fm) = (Self::f(p.as_slice(), l), Self::f(m.as_slice(), l));
            for i in 0..5 {
                out[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
    }
    fn parameter_derivative(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        let h = 1e-6;
        let (fp, fm) = (Self::f(y.as_slice(), l + h), Self::f(y.as_slice(), l - h));
        for i in 0..5 {
            out[i] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}

fn radius(p: &CyclePoint) -> f64 {
    p.states.iter().map(|s| s.norm()).fold(0.0, f64::max)
}

/// analytic: the van der Pol period at μ = 1 against the published high-precision value
/// T = 6.66328685932313019 (the high-precision value cited in the literature on the van der
/// Pol period, e.g. Buonomo 1998, SIAM J. Appl. Math. 59), on the branch through μ = 1, to
/// 1e-9 relative, with 4 × 500 RK4 steps (measured errors: 1.1e-6, 6.7e-8, 4.2e-9 with
/// 4 × 50, 100, 200 steps, fourth order; the default 4 × 150 gives about 1.3e-8).
#[test]
fn analytic_van_der_pol_period_on_a_branch() {
    let opts = CycleBranchOptions {
        steps_per_segment: 500,
        max_points: 12,
        ..CycleBranchOptions::default()
    };
    let y0 = DVector::from_column_slice(&[2.0, 0.0]);
    let br = cycles_from_orbit(&VdP, &y0, 6.6, 1.0, (0.5, 1.5), &opts, &mut || false).unwrap();
    let start = &br.points[br.start];
    assert_eq!(start.lambda, 1.0);
    let published = 6.663_286_859_323_13;
    assert!(
        (start.period - published).abs() <= 1e-9 * published,
        "T = {:.15}",
        start.period
    );
    // both ways along μ, stable (vdP's cycle is attracting), period increasing with μ
    assert!(br.points.len() >= 12);
    assert!(br.points.iter().all(|p| p.stable));
    let par = br.parameter();
    let per = br.period();
    for w in 0..par.len() - 1 {
        assert!(par[w + 1] > par[w]);
        assert!(per[w + 1] > per[w]);
    }
}

/// measurement of the discretisation (RK4 shooting): the van der Pol period error against the
/// published value as the steps grow, fourth order; printed with --nocapture.
#[test]
fn analytic_van_der_pol_rk4_order() {
    let published = 6.663_286_859_323_13;
    let y0 = DVector::from_column_slice(&[2.0, 0.0]);
    let mut errs = Vec::new();
    for steps in [50usize, 100, 200] {
        let opts = CycleBranchOptions {
            steps_per_segment: steps,
            max_points: 2,
            ..CycleBranchOptions::default()
        };
        let br = cycles_from_orbit(&VdP, &y0, 6.6, 1.0, (0.5, 1.5), &opts, &mut || false).unwrap();
        let e = (br.points[br.start].period - published).abs();
        println!("4 x {steps} RK4 steps: |T - T_pub| = {e:.3e}");
        errs.push(e);
    }
    // halving h divides the error by about 16
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 12.0 && ratio < 20.0, "ratio {ratio}");
    }
}

/// cross-method: the Floquet multipliers equal the eigenvalues of the monodromy matrix
/// obtained by central differences of the flow map over one period with abbsim's DOP853 at
/// rtol 1e-13 (an independent integrator), and the orbit re-simulated over 10 periods with
/// DOP853 closes to 1e-8.
#[test]
fn cross_method_van_der_pol_multipliers_and_closure() {
    let opts = CycleBranchOptions {
        steps_per_segment: 500,
        max_points: 2,
        ..CycleBranchOptions::default()
    };
    let y0 = DVector::from_column_slice(&[2.0, 0.0]);
    let br = cycles_from_orbit(&VdP, &y0, 6.6, 1.0, (0.5, 1.5), &opts, &mut || false).unwrap();
    let c = &br.points[br.start];
    let s = c.states[0].as_slice();
    let t = c.period;
    // closure over 10 periods
    let end = dop853(1.0, s, 10.0 * t);
    let gap = ((end[0] - s[0]).powi(2) + (end[1] - s[1]).powi(2)).sqrt();
    assert!(gap <= 1e-8, "10-period closure {gap:e}");
    // monodromy by central differences
    let h = 1e-5;
    let mut mono = DMatrix::zeros(2, 2);
    for j in 0..2 {
        let mut p = s.to_vec();
        let mut m = s.to_vec();
        p[j] += h;
        m[j] -= h;
        let (ep, em) = (dop853(1.0, &p, t), dop853(1.0, &m, t));
        for i in 0..2 {
            mono[(i, j)] = (ep[i] - em[i]) / (2.0 * h);
        }
    }
    let mut ev = eigenvalues_of(&mono).unwrap();
    ev.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    for (a, b) in ev.iter().zip(&c.floquet) {
        assert!((a - b).norm() <= 1e-7, "{a} vs {b}");
    }
    // the non-trivial multiplier is exp(∮ div F dt) = exp(∮ μ(1 − x²) dt) ≈ 1.3e-3 < 1
    assert!((c.floquet[0] - 1.0).norm() < 1e-8);
    assert!(c.floquet[1].norm() < 0.01);
}

/// analytic + literature (normal form): from the supercritical Hopf point (σ = −1) the cycles
/// lie on β > 0 (the side −ℓ1 β′ > 0 predicts), radius √β exactly (∝ √distance), period
/// 2π/ω, stable; subcritical (σ = +1): on β < 0, radius √(−β), unstable.
#[test]
fn analytic_normal_form_cycles_from_hopf() {
    for sigma in [-1.0, 1.0] {
        let sys = Radial {
            sigma,
            rho: 0.0,
            omega: 1.3,
        };
        let hopf = locate_hopf(
            &sys,
            &DVector::from_column_slice(&[0.0, 0.0]),
            0.02,
            &Options::default(),
        )
        .unwrap();
        assert!(hopf.lambda.abs() < 1e-12);
        assert!(hopf.lyapunov.unwrap() * sigma > 0.0);
        let opts = CycleBranchOptions {
            max_points: 30,
            max_step: 0.05,
            ..CycleBranchOptions::default()
        };
        let br = cycles_from_hopf(&sys, &hopf, (-0.3, 0.3), &opts, &mut || false).unwrap();
        assert!(br.points.len() >= 10);
        for p in &br.points {
            assert!(p.lambda * sigma < 0.0, "side: {}", p.lambda);
            let exact = (-p.lambda / sigma).sqrt();
            assert!(
                (radius(p) - exact).abs() <= 1e-9,
                "{} vs {exact}",
                radius(p)
            );
            assert!((p.period - 2.0 * PI / 1.3).abs() <= 1e-9);
            assert_eq!(p.stable, sigma < 0.0);
        }
        // the first orbit is small (hopf_parameter_step = 1e-3)
        assert!(br.points[0].lambda.abs() <= 1.01e-3);
    }
}

/// analytic: r' = r(β + r² − r⁴): subcritical Hopf at β = 0, the unstable small cycles
/// r² = (1 − √(1 + 4β))/2 turn at the fold of cycles β = −1/4 (r² = 1/2) into the stable
/// large ones; the fold is located to 1e-10 and the stability changes there.
#[test]
fn analytic_fold_of_cycles() {
    let sys = Radial {
        sigma: 1.0,
        rho: -1.0,
        omega: 1.0,
    };
    let hopf = locate_hopf(
        &sys,
        &DVector::from_column_slice(&[0.0, 0.0]),
        0.01,
        &Options::default(),
    )
    .unwrap();
    let opts = CycleBranchOptions {
        max_points: 200,
        steps_per_segment: 300,
        ..CycleBranchOptions::default()
    };
    let br = cycles_from_hopf(&sys, &hopf, (-0.5, 0.2), &opts, &mut || false).unwrap();
    let folds: Vec<_> = br
        .special_points
        .iter()
        .filter(|s| s.kind == CycleSpecialKind::Fold)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", br.special_points);
    let f = folds[0];
    assert!(f.located);
    assert!((f.orbit.lambda + 0.25).abs() <= 1e-10, "{}", f.orbit.lambda);
    // λ is quadratic in r at the fold: |Δr| ~ √|Δλ|
    let dr = (radius(&f.orbit) - 0.5f64.sqrt()).abs();
    assert!(dr <= 1e-4, "{dr:e}");
    assert!(!br.points[f.after].stable);
    assert!(br.points[f.after + 1].stable);
    assert_eq!(br.stops, vec![CycleStop::ParameterBound(0.2)]);
}

/// analytic: the Möbius-twist system (see [`Twist`]): a torus at λ = 0 and a period doubling
/// at λ = 1/8, located to 1e-8 (the RK4 error of the multipliers), multipliers against their
/// closed forms along the branch.
#[test]
fn analytic_period_doubling_and_torus() {
    let opts = CycleBranchOptions {
        steps_per_segment: 200,
        max_points: 100,
        max_step: 0.05,
        ..CycleBranchOptions::default()
    };
    let y0 = DVector::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 0.0]);
    let br = cycles_from_orbit(&Twist, &y0, 6.0, -0.2, (-0.3, 0.3), &opts, &mut || false).unwrap();
    for p in &br.points {
        assert!((p.period - 2.0 * PI).abs() <= 1e-9);
        let l = p.lambda;
        let tr = l - 2.0;
        let det = -2.0 * l + 0.25;
        let disc = (0.25 * tr * tr - det).sqrt();
        let pd = -((0.5 * tr + disc) * 2.0 * PI).exp();
        assert!(
            p.floquet
                .iter()
                .any(|m| (m - pd).norm() <= 1e-8 * (1.0 + pd.abs())),
            "{l}: {pd} not in {:?}",
            p.floquet
        );
    }
    let kinds: Vec<_> = br.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        vec![CycleSpecialKind::Torus, CycleSpecialKind::PeriodDoubling],
        "{:?}",
        br.special_points
    );
    let torus = &br.special_points[0];
    let pd = &br.special_points[1];
    assert!(torus.located && pd.located);
    assert!(torus.orbit.lambda.abs() <= 1e-8, "{}", torus.orbit.lambda);
    assert!(
        (pd.orbit.lambda - 0.125).abs() <= 1e-8,
        "{}",
        pd.orbit.lambda
    );
}

/// hostile input: bad ranges, non-finite starts, a start that is no cycle, options.
#[test]
fn hostile_input_typed_errors() {
    let opts = CycleBranchOptions::default();
    let y0 = DVector::from_column_slice(&[2.0, 0.0]);
    let never = &mut || false;
    for range in [(1.5, 0.5), (1.0, 1.0), (f64::NAN, 2.0)] {
        assert!(matches!(
            cycles_from_orbit(&VdP, &y0, 6.6, 1.0, range, &opts, never),
            Err(ContinuationError::InvalidOption { name: "range", .. })
        ));
    }
    let bad = DVector::from_column_slice(&[f64::NAN, 0.0]);
    assert!(matches!(
        cycles_from_orbit(&VdP, &bad, 6.6, 1.0, (0.5, 1.5), &opts, never),
        Err(ContinuationError::InvalidOption { .. })
    ));
    assert!(matches!(
        cycles_from_orbit(&VdP, &y0, f64::INFINITY, 1.0, (0.5, 1.5), &opts, never),
        Err(ContinuationError::InvalidOption {
            name: "period_guess",
            ..
        })
    ));
    assert!(matches!(
        cycles_from_orbit(&VdP, &y0, 6.6, 3.0, (0.5, 1.5), &opts, never),
        Err(ContinuationError::InvalidOption { name: "range", .. })
    ));
    let o = CycleBranchOptions {
        segments: 0,
        ..CycleBranchOptions::default()
    };
    assert!(matches!(
        cycles_from_orbit(&VdP, &y0, 6.6, 1.0, (0.5, 1.5), &o, never),
        Err(ContinuationError::InvalidOption {
            name: "segments",
            ..
        })
    ));
    // the equilibrium of the normal form at β < 0 has no cycle nearby
    let sys = Radial {
        sigma: -1.0,
        rho: 0.0,
        omega: 1.0,
    };
    let r = cycles_from_orbit(
        &sys,
        &DVector::from_column_slice(&[1e-3, 0.0]),
        6.0,
        -0.5,
        (-1.0, 0.0),
        &opts,
        never,
    );
    assert!(
        matches!(
            r,
            Err(ContinuationError::LocationFailed { .. } | ContinuationError::CycleCollapsed { .. })
        ),
        "{r:?}"
    );
    // a Hopf range that misses the Hopf point, and the wrong side
    let hopf = locate_hopf(
        &sys,
        &DVector::from_column_slice(&[0.0, 0.0]),
        0.01,
        &Options::default(),
    )
    .unwrap();
    assert!(matches!(
        cycles_from_hopf(&sys, &hopf, (0.5, 1.0), &opts, never),
        Err(ContinuationError::InvalidOption { name: "range", .. })
    ));
    assert!(matches!(
        cycles_from_hopf(&sys, &hopf, (-1.0, 0.0), &opts, never),
        Err(ContinuationError::InvalidOption { name: "range", .. })
    ));
    // cancellation
    let mut calls = 0;
    let r = cycles_from_orbit(&VdP, &y0, 6.6, 1.0, (0.5, 1.5), &opts, &mut || {
        calls += 1;
        calls > 3
    });
    assert!(matches!(r, Err(ContinuationError::Cancelled)));
}

/// a rotation: on the cylinder θ' = 1 + λ − cos θ... (λ > 0): the circulating orbit advances
/// θ by 2π per period T = 2π/√((1 + λ)² − 1) (exact), found with shift d = (2π).
#[test]
fn analytic_rotation_on_the_circle() {
    struct Circle;
    impl System for Circle {
        fn dim(&self) -> usize {
            2
        }
        // θ' = 1 + λ − cos θ, and a damped companion s' = −s + sin θ (to have n = 2)
        fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
            out[0] = 1.0 + l - y[0].cos();
            out[1] = -y[1] + y[0].sin();
        }
        fn jacobian(&self, y: &DVector<f64>, _l: f64, out: &mut DMatrix<f64>) {
            out[(0, 0)] = y[0].sin();
            out[(0, 1)] = 0.0;
            out[(1, 0)] = y[0].cos();
            out[(1, 1)] = -1.0;
        }
        fn parameter_derivative(&self, _y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
            out[0] = 1.0;
            out[1] = 0.0;
        }
    }
    let opts = CycleBranchOptions {
        shift: Some(DVector::from_column_slice(&[2.0 * PI, 0.0])),
        steps_per_segment: 400,
        max_points: 20,
        ..CycleBranchOptions::default()
    };
    let y0 = DVector::from_column_slice(&[0.0, 0.0]);
    let br = cycles_from_orbit(&Circle, &y0, 7.0, 0.5, (0.2, 1.0), &opts, &mut || false).unwrap();
    for p in &br.points {
        let exact = 2.0 * PI / ((1.0 + p.lambda).powi(2) - 1.0).sqrt();
        assert!(
            (p.period - exact).abs() <= 1e-8 * exact,
            "{} vs {exact}",
            p.period
        );
        assert!(p.stable);
    }
}

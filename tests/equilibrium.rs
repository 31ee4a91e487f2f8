//! Equilibria (issue 5): analytic, cross-method and literature tests of
//! `abbsim::core::equilibrium`.
mod common;

use abbsim::core::eom::mass_and_force;
use abbsim::core::equilibrium::{balanced, balanced_state, unbalanced};
use abbsim::{AbbError, Param, Params};

fn force_norm(p: &Params, q: &[f64]) -> f64 {
    let zero = vec![0.0; p.ndof()];
    let (_, f) = mass_and_force(p, q, &zero).expect("valid state");
    f.norm()
}

/// Force scale for relative residuals: M ε ω² + k R + m R ω².
fn force_scale(p: &Params) -> f64 {
    let k = 12.0 * p.ei() / p.length().powi(3);
    p.mass_rotor() * p.eccentricity() * p.omega().powi(2)
        + k * p.radius()
        + p.mass_ball() * p.radius() * p.omega().powi(2)
}

/// analytic: the balanced angles satisfy eq. (24) and make N(q*, 0) vanish in the non-linear
/// equations, for n = 2 … 8 at random parameters (J_z ≠ 2J), and are deterministic.
#[test]
fn analytic_balanced_satisfies_eq24_for_any_n() {
    let mut rng = common::rng(3);
    let mut checked = 0;
    for i in 0..400 {
        let n = 2 + i % 7;
        let p = common::random_params(&mut rng, n);
        let Ok(phi) = balanced(&p) else {
            assert!(n as f64 * p.mass_ball() * p.radius() < p.mass_rotor() * p.eccentricity());
            continue;
        };
        checked += 1;
        let b = p.mass_rotor() * p.eccentricity() / (p.mass_ball() * p.radius());
        let sc: f64 = phi.iter().map(|a| a.cos()).sum();
        let ss: f64 = phi.iter().map(|a| a.sin()).sum();
        assert!((sc + b).abs() < 1e-12 * n as f64, "n={n}: {sc} vs {}", -b);
        assert!(ss.abs() < 1e-12 * n as f64);
        let q = balanced_state(&p).expect("exists");
        assert_eq!(&q[4..], &phi[..]);
        assert!(force_norm(&p, &q) < 1e-12 * force_scale(&p));
        assert_eq!(balanced(&p).expect("exists"), phi);
        assert!(
            phi.iter()
                .all(|a| *a > -std::f64::consts::PI && *a <= std::f64::consts::PI)
        );
    }
    assert!(checked > 200);
}

/// analytic: the existence boundary n·m·R = M·ε. At equality all balls sit at π; just below
/// it there is no equilibrium, and the error carries both numbers. One ball needs m R = M ε.
#[test]
fn analytic_existence_boundary() {
    for n in [2usize, 3, 4] {
        let p = Params::paper()
            .with(Param::NBalls, n as f64)
            .and_then(|p| p.with(Param::EccentricityRatio, 0.01 * n as f64))
            .expect("valid");
        let phi = balanced(&p).expect("edge exists");
        for a in &phi {
            assert!((a.abs() - std::f64::consts::PI).abs() < 1e-15, "{phi:?}");
        }
        let q = p
            .with(Param::EccentricityRatio, 0.01 * n as f64 * (1.0 + 1e-12))
            .expect("valid");
        match balanced(&q) {
            Err(AbbError::NoEquilibrium {
                n_balls,
                capacity,
                imbalance,
            }) => {
                assert_eq!(n_balls, n);
                assert!(capacity < imbalance);
            }
            other => panic!("expected NoEquilibrium, got {other:?}"),
        }
    }
    // one ball: the baseline m/M = ε/R = 0.01 is exactly its only balanced case
    let one = Params::paper().with(Param::NBalls, 1.0).expect("valid");
    let off = one.with(Param::EccentricityRatio, 0.005).expect("valid");
    assert!(matches!(
        balanced(&off),
        Err(AbbError::NoEquilibrium { .. })
    ));
    let one_edge = one;
    assert_eq!(
        balanced(&one_edge).expect("exists"),
        vec![std::f64::consts::PI]
    );
    // n = 3 at ε = 0 is the evenly spaced triple
    let tri = Params::paper()
        .with(Param::NBalls, 3.0)
        .and_then(|p| p.with(Param::EccentricityRatio, 0.0))
        .expect("valid");
    let mut phi = balanced(&tri).expect("exists");
    phi.sort_by(f64::total_cmp);
    // π and π ± 2π/3, i.e. −π/3, π/3, π
    let third = std::f64::consts::PI / 3.0;
    assert!((phi[0] + third).abs() < 1e-12 && (phi[1] - third).abs() < 1e-12);
    assert!((phi[2] - std::f64::consts::PI).abs() < 1e-15);
}

/// cross-method: every unbalanced equilibrium returned is a root of the non-linear equations of
/// `eom` (not only of the Newton iteration that found it), has r > 0, consistent polar fields,
/// and the list has no duplicates; at random parameters with J_z ≠ 2J and n = 2, 3.
#[test]
fn cross_unbalanced_are_roots_of_the_nonlinear_equations() {
    let mut rng = common::rng(17);
    let mut cases = vec![
        Params::paper().with(Param::OmegaRatio, 0.5).expect("valid"),
        Params::paper().with(Param::OmegaRatio, 1.0).expect("valid"),
    ];
    for n in [2, 2, 3] {
        cases.push(common::random_params(&mut rng, n));
    }
    let mut total = 0;
    for p in &cases {
        let eqs = unbalanced(p).expect("solves");
        total += eqs.len();
        for (i, e) in eqs.iter().enumerate() {
            assert!(e.r > 0.0);
            assert!(force_norm(p, &e.q) < 1e-10 * force_scale(p), "{e:?}");
            assert!((e.q[0].hypot(e.q[1]) - e.r).abs() <= 1e-15 * e.r);
            assert!((e.r * e.psi.cos() - e.q[0]).abs() <= 1e-12 * e.r);
            assert!((-e.r * e.psi.sin() - e.q[1]).abs() <= 1e-12 * e.r);
            assert_eq!((e.alpha, e.beta), (e.q[2], e.q[3]));
            assert_eq!(&e.phi[..], &e.q[4..]);
            assert_eq!(e.stable, e.abscissa < 0.0);
            for o in &eqs[i + 1..] {
                let same = o.q.iter().zip(&e.q).all(|(a, b)| (a - b).abs() < 1e-9);
                assert!(!same, "duplicate {e:?}");
            }
        }
    }
    assert!(total >= cases.len());
}

/// literature (section 5, Fig. 5): at ω/ω0 = 0.5 the balanced state is unstable and the motion
/// settles to a non-zero r, α, β with the two balls together (φ1 = φ2): exactly one unbalanced
/// equilibrium is stable and it has the balls together.
#[test]
fn literature_stable_unbalanced_state_at_half_speed() {
    let p = Params::paper().with(Param::OmegaRatio, 0.5).expect("valid");
    let eqs = unbalanced(&p).expect("solves");
    let stable: Vec<_> = eqs.iter().filter(|e| e.stable).collect();
    assert_eq!(stable.len(), 1, "{eqs:?}");
    let s = stable[0];
    assert!((s.phi[0] - s.phi[1]).abs() < 1e-9, "{s:?}");
    assert!(s.r > 0.0 && s.alpha != 0.0 && s.beta != 0.0);
}

/// analytic (hostile input): a large ball count is refused with an error naming n_balls, not
/// left to run for seconds.
#[test]
fn analytic_unbalanced_refuses_too_many_balls() {
    let p = Params::paper().with(Param::NBalls, 200.0).expect("valid");
    match unbalanced(&p) {
        Err(AbbError::Parameter { name, value, .. }) => {
            assert_eq!(name, "n_balls");
            assert_eq!(value, 200.0);
        }
        other => panic!("expected a Parameter error, got {other:?}"),
    }
}

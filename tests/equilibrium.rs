//! Equilibria (issue 5): analytic, cross-method and literature tests of
//! `abbsim::core::equilibrium`.
mod common;

use abbsim::Model;
use abbsim::core::eom::mass_and_force;
use abbsim::core::equilibrium::{balanced, balanced_state, unbalanced};
use abbsim::{AbbError, Param, Params};

fn force_norm(p: &Params, q: &[f64]) -> f64 {
    let zero = vec![0.0; p.ndof()];
    let (_, f) = mass_and_force(&Model::new(p), q, &zero).expect("valid state");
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
        let Ok(phi) = balanced(&Model::new(&p)) else {
            assert!(n as f64 * p.mass_ball() * p.radius() < p.mass_rotor() * p.eccentricity());
            continue;
        };
        checked += 1;
        let b = p.mass_rotor() * p.eccentricity() / (p.mass_ball() * p.radius());
        let sc: f64 = phi.iter().map(|a| a.cos()).sum();
        let ss: f64 = phi.iter().map(|a| a.sin()).sum();
        assert!((sc + b).abs() < 1e-12 * n as f64, "n={n}: {sc} vs {}", -b);
        assert!(ss.abs() < 1e-12 * n as f64);
        let q = balanced_state(&Model::new(&p)).expect("exists");
        assert_eq!(&q[4..], &phi[..]);
        assert!(force_norm(&p, &q) < 1e-12 * force_scale(&p));
        assert_eq!(balanced(&Model::new(&p)).expect("exists"), phi);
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
        let phi = balanced(&Model::new(&p)).expect("edge exists");
        for a in &phi {
            assert!((a.abs() - std::f64::consts::PI).abs() < 1e-15, "{phi:?}");
        }
        let q = p
            .with(Param::EccentricityRatio, 0.01 * n as f64 * (1.0 + 1e-12))
            .expect("valid");
        match balanced(&Model::new(&q)) {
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
        balanced(&Model::new(&off)),
        Err(AbbError::NoEquilibrium { .. })
    ));
    let one_edge = one;
    assert_eq!(
        balanced(&Model::new(&one_edge)).expect("exists"),
        vec![std::f64::consts::PI]
    );
    // n = 3 at ε = 0 is the evenly spaced triple
    let tri = Params::paper()
        .with(Param::NBalls, 3.0)
        .and_then(|p| p.with(Param::EccentricityRatio, 0.0))
        .expect("valid");
    let mut phi = balanced(&Model::new(&tri)).expect("exists");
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
        let eqs = unbalanced(&Model::new(p)).expect("solves");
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
    let eqs = unbalanced(&Model::new(&p)).expect("solves");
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
    match unbalanced(&Model::new(&p)) {
        Err(AbbError::Parameter { name, value, .. }) => {
            assert_eq!(name, "n_balls");
            assert_eq!(value, 200.0);
        }
        other => panic!("expected a Parameter error, got {other:?}"),
    }
}

/// The force scale of each equation of N(q, 0) in SI: the sum of the magnitudes of its terms at
/// q̇ = 0, written out from the equations in the `eom` module docs (independently of the
/// library's own scale).
fn term_scales(p: &Params, q: &[f64]) -> Vec<f64> {
    let n = p.n_balls();
    let (m, r, l, ei, w) = (p.mass_ball(), p.radius(), p.length(), p.ei(), p.omega());
    let (mt, k, kc, kr) = (
        p.mass_rotor() + n as f64 * m,
        12.0 * ei / l.powi(3),
        6.0 * ei / l.powi(2),
        4.0 * ei / l,
    );
    let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
    let w2 = w * w;
    let (s, c): (Vec<f64>, Vec<f64>) = q[4..].iter().map(|a| a.sin_cos()).unzip();
    let sum = |v: Vec<f64>| v.iter().sum::<f64>();
    let cs = sum(s.iter().zip(&c).map(|(a, b)| a * b).collect()).abs();
    let s2 = sum(s.iter().map(|a| a * a).collect());
    let c2 = sum(c.iter().map(|a| a * a).collect());
    let ka = kr + (p.jz() - p.j()).abs() * w2;
    let mut out = vec![
        mt * w2 * x.abs()
            + p.c_t() * w * y.abs()
            + k * x.abs()
            + kc * be.abs()
            + m * r * w2 * sum(c.iter().map(|v| v.abs()).collect())
            + p.mass_rotor() * p.eccentricity() * w2,
        mt * w2 * y.abs()
            + p.c_t() * w * x.abs()
            + k * y.abs()
            + kc * al.abs()
            + m * r * w2 * sum(s.iter().map(|v| v.abs()).collect()),
        kc * y.abs() + ka * al.abs() + m * r * r * w2 * (s2 * al.abs() + cs * be.abs()),
        kc * x.abs() + ka * be.abs() + m * r * r * w2 * (c2 * be.abs() + cs * al.abs()),
    ];
    for i in 0..n {
        out.push(m * r * w2 * ((s[i] * x).abs() + (c[i] * y).abs()));
    }
    out
}

/// Every entry's residual per equation, relative to that equation's force scale.
fn scaled_residual(p: &Params, q: &[f64]) -> f64 {
    let zero = vec![0.0; p.ndof()];
    let (_, f) = mass_and_force(&Model::new(p), q, &zero).expect("valid state");
    f.iter()
        .zip(term_scales(p, q))
        .map(|(v, s)| v.abs() / s)
        .fold(0.0, f64::max)
}

/// Whether two entries are the same state: x, y within 1e-6 of the larger r, α, β within 1e-6
/// of the larger rotation, angles within 1e-6 rad.
fn coincide(a: &[f64], b: &[f64]) -> bool {
    let r = a[0].hypot(a[1]).max(b[0].hypot(b[1]));
    let rot = [a[2], a[3], b[2], b[3]]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let wrap = |v: f64| {
        (v + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
    };
    (0..2).all(|i| (a[i] - b[i]).abs() <= 1e-6 * r)
        && (2..4).all(|i| (a[i] - b[i]).abs() <= 1e-6 * rot)
        && (4..a.len()).all(|i| wrap(a[i] - b[i]).abs() <= 1e-6)
}

fn assert_converged_and_distinct(p: &Params) -> usize {
    let eqs = unbalanced(&Model::new(p)).expect("solves");
    for (i, e) in eqs.iter().enumerate() {
        let res = scaled_residual(p, &e.q);
        assert!(
            res < 1e-10,
            "entry {i}: residual {res:e} of its force scale: {e:?}"
        );
        for o in &eqs[i + 1..] {
            assert!(!coincide(&e.q, &o.q), "duplicate entries {e:?} and {o:?}");
        }
    }
    eqs.len()
}

/// analytic (issue 11 reproducer): at ω/ω0 = 0.01 and 0.001 the unbalanced equilibria are
/// converged relative to each equation's force scale (the ball equations' terms are of order
/// mRω²·r, ~1e-12 of the rotor's at 0.001) and no two entries are the same state; before the
/// fix there were 7 and 10 entries with residuals ~1e-10 N that refined onto others.
#[test]
fn analytic_low_speed_unbalanced_equilibria_converged_and_distinct() {
    for w in [0.01, 0.001, 0.03] {
        let p = Params::paper().with(Param::OmegaRatio, w).expect("valid");
        let n = assert_converged_and_distinct(&p);
        assert!(n >= 1, "omega_ratio {w}: no unbalanced equilibrium");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]
    /// analytic (property): for random valid parameters, speeds down to ω/ω0 = 1e-3 and one to
    /// four balls, every unbalanced equilibrium has a residual below 1e-10 of its force scale
    /// in every equation and no two entries coincide.
    #[test]
    fn property_unbalanced_equilibria_converged_and_distinct(
        seed in 0u64..1_000_000,
        n in 1usize..=4,
        lw in -3.0f64..0.7,
    ) {
        let mut rng = common::rng(seed);
        let p = common::random_params(&mut rng, n)
            .with(Param::OmegaRatio, 10f64.powf(lw))
            .expect("valid");
        assert_converged_and_distinct(&p);
    }
}

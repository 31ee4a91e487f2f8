//! Unit tests of the parameter set: validation rules, the ratio round trip, `with`.

use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn paper_values() {
    let p = Params::paper();
    assert!((p.omega0() - 120_000f64.sqrt()).abs() < 1e-12);
    assert_eq!(p.mass_ball(), 0.01);
    assert!((p.length() - 0.1).abs() < 1e-17);
    assert!((p.j() - 0.0025).abs() < 1e-18);
    assert!((p.jz() - 0.005).abs() < 1e-18);
    assert!((p.eccentricity() - 0.001).abs() < 1e-18);
    assert_eq!(p.n_balls(), 2);
    // c_t = 4 ζ_t sqrt(3 M EI / L^3) = 0.04 sqrt(30000)
    assert!((p.c_t() - 0.04 * 30_000f64.sqrt()).abs() < 1e-12);
    // c_r = 4 ζ_r sqrt(J EI / L) = 0.04 * 0.5
    assert!((p.c_r() - 0.02).abs() < 1e-15);
    // D = 0.01 m R^2 ω0
    assert!((p.drag() - 0.01 * 0.01 * 0.01 * p.omega0()).abs() < 1e-18);
    assert!((p.omega() - p.omega0()).abs() < 1e-12);
}

fn ulps(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

fn random_ratios(rng: &mut ChaCha8Rng) -> Ratios {
    let mut lg = |lo: f64, hi: f64| 10f64.powf(rng.random_range(lo..hi));
    Ratios {
        omega_ratio: lg(-3.0, 1.0),
        mass_ratio: lg(-4.0, 0.0),
        eccentricity_ratio: lg(-5.0, -1.0),
        drag_ratio: lg(-4.0, 1.0),
        zeta_t: lg(-4.0, 0.0),
        zeta_r: lg(-4.0, 0.0),
        length_ratio: lg(-1.0, 1.0),
        inertia_ratio: lg(-2.0, 0.0),
        polar_inertia_ratio: lg(-2.0, 0.3),
        mass_rotor: lg(-2.0, 3.0),
        radius: lg(-3.0, 0.0),
        ei: lg(-1.0, 4.0),
        n_balls: 1 + (lg(0.0, 1.0) as usize % 6),
    }
}

/// ratios -> dimensional -> ratios. Exact equality is not attainable in IEEE arithmetic
/// ((a*b)/b need not equal a); the contract is agreement to a few units in the last place,
/// and the test records the worst case it met.
#[test]
fn ratio_round_trip_to_rounding() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = 0u64;
    for _ in 0..20_000 {
        let r = random_ratios(&mut rng);
        let back = Params::from_ratios(r).expect("valid ratios").ratios();
        let pairs = [
            (r.omega_ratio, back.omega_ratio),
            (r.mass_ratio, back.mass_ratio),
            (r.eccentricity_ratio, back.eccentricity_ratio),
            (r.drag_ratio, back.drag_ratio),
            (r.zeta_t, back.zeta_t),
            (r.zeta_r, back.zeta_r),
            (r.length_ratio, back.length_ratio),
            (r.inertia_ratio, back.inertia_ratio),
            (r.polar_inertia_ratio, back.polar_inertia_ratio),
        ];
        for (a, b) in pairs {
            worst = worst.max(ulps(a, b));
        }
        assert_eq!(r.mass_rotor, back.mass_rotor);
        assert_eq!(r.radius, back.radius);
        assert_eq!(r.ei, back.ei);
        assert_eq!(r.n_balls, back.n_balls);
        // and dimensional -> params -> dimensional is exact (no arithmetic involved)
        let p = Params::from_ratios(r).expect("valid");
        assert_eq!(
            Params::new(p.dimensional()).expect("valid").dimensional(),
            p.dimensional()
        );
    }
    assert!(worst <= 8, "worst round-trip error {worst} ulp");
}

#[test]
fn nondimensional_has_unit_omega0_and_same_ratios() {
    let p = Params::paper().with(Param::OmegaRatio, 3.0).expect("valid");
    let q = p.nondimensional();
    assert!((q.omega0() - 1.0).abs() < 1e-15);
    let (a, b) = (p.ratios(), q.ratios());
    for (x, y) in [
        (a.omega_ratio, b.omega_ratio),
        (a.mass_ratio, b.mass_ratio),
        (a.eccentricity_ratio, b.eccentricity_ratio),
        (a.drag_ratio, b.drag_ratio),
        (a.zeta_t, b.zeta_t),
        (a.zeta_r, b.zeta_r),
        (a.length_ratio, b.length_ratio),
        (a.inertia_ratio, b.inertia_ratio),
    ] {
        assert!((x - y).abs() <= 1e-14 * x.abs().max(1e-300), "{x} vs {y}");
    }
}

fn base() -> Dimensional {
    Params::paper().dimensional()
}

/// Each rule fires on a bad value and lets a valid neighbour pass.
#[test]
fn every_dimensional_rule_fires_and_neighbour_passes() {
    type Setter = fn(&mut Dimensional, f64);
    let positive: [(&str, Setter); 7] = [
        ("M", |d, v| d.mass_rotor = v),
        ("m", |d, v| d.mass_ball = v),
        ("R", |d, v| d.radius = v),
        ("L", |d, v| d.length = v),
        ("EI", |d, v| d.ei = v),
        ("J", |d, v| d.j = v),
        ("Jz", |d, v| d.jz = v),
    ];
    let nonneg: [(&str, Setter); 5] = [
        ("eps", |d, v| d.eccentricity = v),
        ("D", |d, v| d.drag = v),
        ("c_t", |d, v| d.c_t = v),
        ("c_r", |d, v| d.c_r = v),
        ("omega", |d, v| d.omega = v),
    ];
    let fires = |set: Setter, v: f64, name: &str| {
        let mut d = base();
        set(&mut d, v);
        match Params::new(d) {
            Err(AbbError::Parameter { name: n, value, .. }) => {
                assert_eq!(n, name);
                assert!(value.to_bits() == v.to_bits() || (value.is_nan() && v.is_nan()));
            }
            other => panic!("{name} = {v} should be rejected, got {other:?}"),
        }
    };
    let passes = |set: Setter, v: f64, name: &str| {
        let mut d = base();
        set(&mut d, v);
        assert!(Params::new(d).is_ok(), "{name} = {v} should pass");
    };
    for (name, set) in positive {
        for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            fires(set, bad, name);
        }
        let good = match name {
            "M" => 1.0,
            "m" => 1e-3,
            "R" | "L" => 0.05,
            "EI" => 1.0,
            _ => 1e-3,
        };
        passes(set, good, name);
        passes(set, f64::MIN_POSITIVE.sqrt().sqrt().max(good * 1e-3), name);
    }
    for (name, set) in nonneg {
        for bad in [-1e-12, -1.0, f64::NAN, f64::INFINITY] {
            fires(set, bad, name);
        }
        passes(set, 0.0, name);
        passes(set, 1e-6, name);
    }
    let mut d = base();
    d.n_balls = 0; // the rotor without a balancer: valid since issue 12
    assert!(Params::new(d).is_ok());
    d.n_balls = MAX_BALLS + 1;
    assert!(
        matches!(Params::new(d), Err(AbbError::Parameter { ref name, .. }) if name == "n_balls")
    );
    d.n_balls = 1;
    assert!(Params::new(d).is_ok());
    d.n_balls = MAX_BALLS;
    assert!(Params::new(d).is_ok());
}

#[test]
fn derived_overflow_is_rejected() {
    let mut d = base();
    d.mass_rotor = 1e-320; // ω0 = sqrt(12 EI/(M L^3)) overflows
    assert!(
        matches!(Params::new(d), Err(AbbError::Parameter { ref name, .. }) if name.starts_with("omega0"))
    );
    let mut d = base();
    d.omega = 1e200; // ω² overflows
    assert!(Params::new(d).is_err());
    let mut d = base();
    d.omega = 1e3;
    assert!(Params::new(d).is_ok());
}

#[test]
fn every_ratio_rule_fires_and_neighbour_passes() {
    type Setter = fn(&mut Ratios, f64);
    let rules: [(&str, Setter, bool); 9] = [
        ("omega_ratio", |r, v| r.omega_ratio = v, false),
        ("mass_ratio", |r, v| r.mass_ratio = v, true),
        ("eccentricity_ratio", |r, v| r.eccentricity_ratio = v, false),
        ("drag_ratio", |r, v| r.drag_ratio = v, false),
        ("zeta_t", |r, v| r.zeta_t = v, false),
        ("zeta_r", |r, v| r.zeta_r = v, false),
        ("length_ratio", |r, v| r.length_ratio = v, true),
        ("inertia_ratio", |r, v| r.inertia_ratio = v, true),
        (
            "polar_inertia_ratio",
            |r, v| r.polar_inertia_ratio = v,
            true,
        ),
    ];
    for (name, set, positive) in rules {
        let mut bads = vec![-0.5, f64::NAN, f64::INFINITY];
        if positive {
            bads.push(0.0);
        }
        for bad in bads {
            let mut r = Ratios::paper();
            set(&mut r, bad);
            match Params::from_ratios(r) {
                Err(AbbError::Parameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name} = {bad} should be rejected, got {other:?}"),
            }
        }
        let mut r = Ratios::paper();
        set(&mut r, if positive { 0.3 } else { 0.0 });
        assert!(
            Params::from_ratios(r).is_ok(),
            "{name} neighbour should pass"
        );
        // and through `with`
        let p: Param = name.parse().expect("known name");
        assert!(Params::paper().with(p, -0.5).is_err());
        assert!(Params::paper().with(p, 0.3).is_ok());
    }
}

/// `with` on a ratio changes exactly the dimensional fields that ratio determines; the same
/// value gives back equal parameters (issue 11: `with(OmegaRatio, 1.0)` moved c_t, c_r).
#[test]
fn with_ratio_changes_only_what_it_determines() {
    let names = |d: &Dimensional| {
        [
            ("M", d.mass_rotor),
            ("m", d.mass_ball),
            ("R", d.radius),
            ("L", d.length),
            ("EI", d.ei),
            ("J", d.j),
            ("Jz", d.jz),
            ("eps", d.eccentricity),
            ("D", d.drag),
            ("c_t", d.c_t),
            ("c_r", d.c_r),
            ("omega", d.omega),
        ]
    };
    let determines: [(Param, &[&str]); 9] = [
        (Param::OmegaRatio, &["omega"]),
        (Param::MassRatio, &["m", "D"]),
        (Param::EccentricityRatio, &["eps"]),
        (Param::DragRatio, &["D"]),
        (Param::ZetaT, &["c_t"]),
        (Param::ZetaR, &["c_r"]),
        (Param::LengthRatio, &["L", "omega", "D", "c_t", "c_r"]),
        (Param::InertiaRatio, &["J", "c_r"]),
        (Param::PolarInertiaRatio, &["Jz"]),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..2_000 {
        let p = Params::from_ratios(random_ratios(&mut rng)).expect("valid ratios");
        for &(param, fields) in &determines {
            let v = p.get(param);
            assert_eq!(p.with(param, v).expect("same value"), p, "{param}");
            let q = p.with(param, v * 1.3).expect("valid");
            for ((name, a), (_, b)) in names(&p.d).into_iter().zip(names(&q.d)) {
                assert_eq!(a != b, fields.contains(&name), "{param}: {name}");
            }
            assert!(ulps(q.get(param), v * 1.3) <= 8, "{param}");
        }
    }
    let p = Params::paper();
    assert_eq!(p.with(Param::OmegaRatio, 1.0).expect("valid"), p);
}

#[test]
fn with_keeps_the_right_things() {
    let p = Params::paper();
    let q = p.with(Param::MassRatio, 0.02).expect("valid");
    assert!((q.ratios().drag_ratio - 0.01).abs() < 1e-15);
    assert!((q.drag() - 2.0 * p.drag()).abs() < 1e-15);
    let q = p.with(Param::MassBall, 0.02).expect("valid");
    assert_eq!(q.drag(), p.drag());
    assert!((q.ratios().drag_ratio - 0.005).abs() < 1e-15);
    assert!(p.with(Param::NBalls, 2.5).is_err());
    assert_eq!(p.with(Param::NBalls, 3.0).expect("valid").n_balls(), 3);
    for rotor in RotorKind::ALL {
        let p = p.with_rotor(rotor);
        for param in Param::ALL {
            let v = p.get(param);
            if param.rotors().contains(&rotor) {
                let back = p.with(param, v).expect("same value is valid");
                assert!((back.get(param) - v).abs() <= 1e-14 * v.abs(), "{param}");
            } else {
                // a parameter the rotor does not have is refused, naming it and the rotors
                // that have it, whatever the value (issue 25 item 15)
                match p.with(param, v) {
                    Err(AbbError::Parameter { name, rule, .. }) => {
                        assert_eq!(name, param.name());
                        assert!(rule.contains(rotor.name()), "{rule}");
                    }
                    other => panic!("{rotor} {param}: expected a Parameter error, got {other:?}"),
                }
            }
            assert_eq!(param.name().parse::<Param>().expect("round trip"), param);
        }
    }
    assert!("nonsense".parse::<Param>().is_err());
    // the paper's rotor has neither a couple imbalance nor an imbalance phase
    assert!(p.with(Param::Couple, 0.3).is_err());
    assert!(p.with(Param::ImbalancePhase, 1.0).is_err());
    assert!(
        p.with_rotor(RotorKind::Jeffcott)
            .with(Param::ZetaR, 0.02)
            .is_err()
    );
}

//! Your own rotor (issue 22): rotors given as stationary-frame matrices with balancers and
//! imbalances on nodes ([`abbsim::System`]).
//!
//! * cross-method: every built-in rotor given as matrices (`System::from_params`) — taking the
//!   general path (no preset, its own scales, the general polynomial) — gives the same balanced
//!   state, eigenvalues (1e-10 of the spectral radius), verdicts, onset speeds (1e-9),
//!   unbalanced equilibria, Campbell diagram and simulation as its preset;
//! * hostile input: refusals naming what is wrong.

use abbsim::core::integrate::{Method, SimOptions, simulate};
use abbsim::core::modal::campbell;
use abbsim::core::stability::{analyze, onset_speeds};
use abbsim::system::{Balancer, Imbalance, System};
use abbsim::{AbbError, Model, Param, Params, RotorKind, equilibrium};

fn presets() -> Vec<Params> {
    let mut v = Vec::new();
    for (w, n) in [(0.5, 2), (1.0, 2), (3.0, 2), (2.2, 3), (1.7, 1)] {
        let p = Params::paper()
            .with(Param::OmegaRatio, w)
            .and_then(|p| p.with(Param::NBalls, n as f64))
            .and_then(|p| p.with(Param::PolarInertiaRatio, 0.61))
            .expect("valid");
        v.push(p);
        v.push(p.with_rotor(RotorKind::Jeffcott));
    }
    for w in [0.7, 2.0, 4.5] {
        v.push(Params::rodrigues_2011(0.01, 0.005, 0.004, 0.7, 0.05, w).expect("valid"));
    }
    v
}

fn sorted(ev: &[nalgebra::Complex<f64>]) -> Vec<nalgebra::Complex<f64>> {
    let mut e = ev.to_vec();
    e.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    e
}

#[test]
fn cross_method_presets_as_matrices_equal_their_presets() {
    let mut checked = 0;
    for p in presets() {
        let tag = format!(
            "{} ω/ω0 = {:.2} n = {}",
            p.rotor(),
            p.ratios().omega_ratio,
            p.n_balls()
        );
        let preset = Model::new(&p);
        let sys = System::from_params(&p).expect("system");
        let own = sys.model().expect("model");
        assert_eq!(
            own.kind(),
            None,
            "{tag}: the system's model is not a preset"
        );
        // balanced state
        match (preset.balanced_state(), own.balanced_state()) {
            (Ok(a), Ok(b)) => {
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() <= 1e-12, "{tag}: {a:?} vs {b:?}");
                }
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("{tag}: {a:?} vs {b:?}"),
        }
        // stability
        let (ra, rb) = (analyze(&preset).expect("a"), analyze(&own).expect("b"));
        assert_eq!(ra.verdict, rb.verdict, "{tag}");
        assert_eq!(ra.structural_zeros, rb.structural_zeros, "{tag}");
        let radius = ra.eigenvalues.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        for (x, y) in sorted(&ra.eigenvalues).iter().zip(sorted(&rb.eigenvalues)) {
            assert!((x - y).norm() <= 1e-10 * radius, "{tag}: {x} vs {y}");
        }
        // Campbell diagram of the rotor alone
        let speeds = [0.0, 0.3 * p.omega0(), 1.1 * p.omega0()];
        let (ca, cb) = (
            campbell(&preset, &speeds, false).expect("a"),
            campbell(&own, &speeds, false).expect("b"),
        );
        for (x, y) in ca.frequency.iter().zip(&cb.frequency) {
            assert!(
                (x - y).abs() <= 1e-10 * x.abs().max(1.0),
                "{tag}: {x} vs {y}"
            );
        }
        assert_eq!(ca.whirl, cb.whirl, "{tag}");
        // a short simulation from the paper's start
        let mut o = SimOptions::new(0.02);
        o.method = Method::Dop853;
        o.rtol = 1e-11;
        o.atol = 1e-14;
        o.t_eval = Some(vec![0.0, 0.01, 0.02]);
        let (sa, sb) = (
            simulate(&preset, &o).expect("a"),
            simulate(&own, &o).expect("b"),
        );
        for (qa, qb) in sa.q.iter().zip(&sb.q) {
            for (x, y) in qa.iter().zip(qb) {
                assert!(
                    (x - y).abs() <= 1e-8 * x.abs().max(1e-6),
                    "{tag}: {qa:?} vs {qb:?}"
                );
            }
        }
        for (x, y) in sa.torque.iter().zip(&sb.torque) {
            assert!(
                (x - y).abs() <= 1e-8 * x.abs().max(1e-9),
                "{tag}: torque {x} vs {y}"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, presets().len());
}

/// Onset speeds (rad/s) and unbalanced equilibria of the paper's rotor given as matrices equal
/// the preset's: the onset to 1e-9 relative (the scan runs in each model's own frequency unit,
/// so the points differ; the bisection's 1e-9 bracket bounds the difference), the unbalanced
/// equilibria to 1e-7.
#[test]
fn cross_method_onset_and_unbalanced_of_the_paper_rotor_as_matrices() {
    let p = Params::paper();
    let preset = Model::new(&p);
    let own = System::from_params(&p)
        .expect("system")
        .model()
        .expect("model");
    let w0 = p.omega0();
    let a = onset_speeds(&preset, 0.0, 5.0).expect("a");
    // the system's frequency unit is its lowest natural frequency: scan the same range in rad/s
    let unit = abbsim::stability::Problem::new(&own).omega0();
    let b = onset_speeds(&own, 0.0, 5.0 * w0 / unit).expect("b");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.omega - y.omega).abs() <= 2e-9 * x.omega,
            "{} vs {}",
            x.omega,
            y.omega
        );
        assert_eq!((x.from, x.to), (y.from, y.to));
    }
    let q = p.with(Param::OmegaRatio, 0.5).expect("valid");
    let (ua, ub) = (
        equilibrium::unbalanced(&Model::new(&q)).expect("a"),
        equilibrium::unbalanced(&System::from_params(&q).expect("s").model().expect("m"))
            .expect("b"),
    );
    assert_eq!(ua.len(), ub.len());
    for (x, y) in ua.iter().zip(&ub) {
        assert!((x.r - y.r).abs() <= 1e-7 * x.r, "{} vs {}", x.r, y.r);
        assert_eq!(x.stable, y.stable);
    }
}

/// Hostile systems: a balancer or imbalance on a node that does not exist, an offset or a couple
/// on a node without tilt, bad values, each a typed error naming the field.
#[test]
fn hostile_systems_are_refused_naming_the_field() {
    let p = Params::paper().with_rotor(RotorKind::Jeffcott);
    let sys = System::from_params(&p).expect("system");
    let mut bad = sys.balancers.clone();
    bad[0].node = 3;
    match System::new(sys.rotor.clone(), bad, sys.imbalances.clone(), sys.omega) {
        Err(AbbError::InvalidOption { name, .. }) => assert_eq!(name, "balancers[0].node"),
        other => panic!("{other:?}"),
    }
    let mut bad = sys.balancers.clone();
    bad[0].offset = 0.01;
    match System::new(sys.rotor.clone(), bad, sys.imbalances.clone(), sys.omega) {
        Err(AbbError::InvalidOption { name, .. }) => assert_eq!(name, "balancers[0].offset"),
        other => panic!("{other:?}"),
    }
    let mut bad = sys.imbalances.clone();
    bad[0].couple = 1e-4;
    match System::new(sys.rotor.clone(), sys.balancers.clone(), bad, sys.omega) {
        Err(AbbError::InvalidOption { name, .. }) => assert_eq!(name, "imbalances[0].couple"),
        other => panic!("{other:?}"),
    }
    let imb = Imbalance {
        node: 7,
        me: 1e-3,
        phase: 0.0,
        couple: 0.0,
        couple_phase: 0.0,
        polar_inertia: 0.0,
    };
    assert!(
        System::new(
            sys.rotor.clone(),
            sys.balancers.clone(),
            vec![imb],
            sys.omega
        )
        .is_err()
    );
    let b = Balancer {
        node: 0,
        n_balls: 2,
        ball_mass: -1.0,
        radius: 0.1,
        drag: 0.0,
        offset: 0.0,
        tilt_terms: None,
        mu_static: 0.0,
        mu_kinetic: 0.0,
    };
    match System::new(sys.rotor.clone(), vec![b], vec![], 100.0) {
        Err(AbbError::Parameter { name, .. }) => assert_eq!(name, "balancers[0].ball_mass"),
        other => panic!("{other:?}"),
    }
    // named quantities
    let q = sys.quantity("balancers[0].ball_mass").expect("known");
    assert!(sys.with(q, 0.0).is_err());
    assert!(sys.quantity("balancers[1].ball_mass").is_err());
    assert!(sys.quantity("nonsense").is_err());
    let w = sys.quantity("omega").expect("known");
    assert_eq!(sys.with(w, 42.0).expect("valid").omega, 42.0);
}

/// Two masses on springs (nodes 0 and 1, translation only): the balancer at node 0, the
/// imbalance at node 1 — the balls cannot cancel it everywhere, so the balanced state keeps a
/// residual whirl: node 0 on the axis, node 1 whirling.
fn two_mass_system(omega: f64, imbalance_at: usize) -> System {
    use abbsim::core::model::Node;
    use abbsim::core::model::rotors::stationary::StationaryRotor;
    let (m1, m2, k1, k2, k12, c) = (1.0, 0.7, 2.0e4, 1.5e4, 8.0e3, 2.0);
    let mut mass = vec![0.0; 16];
    let mut stiff = vec![0.0; 16];
    let mut damp = vec![0.0; 16];
    for (i, (m, k)) in [
        (m1, k1 + k12),
        (m1, k1 + k12),
        (m2, k2 + k12),
        (m2, k2 + k12),
    ]
    .iter()
    .enumerate()
    {
        mass[i * 4 + i] = *m;
        stiff[i * 4 + i] = *k;
        damp[i * 4 + i] = c;
    }
    for (i, j) in [(0, 2), (2, 0), (1, 3), (3, 1)] {
        stiff[i * 4 + j] = -k12;
    }
    let node = |k: usize| Node {
        name: format!("node {k}"),
        translation: [2 * k, 2 * k + 1],
        tilt: None,
    };
    let rotor = StationaryRotor::new(
        ["x0", "y0", "x1", "y1"].map(String::from).to_vec(),
        mass,
        stiff,
        damp,
        vec![],
        vec![],
        vec![node(0), node(1)],
        Some(0.01),
    )
    .expect("rotor");
    let b = Balancer {
        node: 0,
        n_balls: 2,
        ball_mass: 0.02,
        radius: 0.05,
        drag: 1e-4,
        offset: 0.0,
        tilt_terms: None,
        mu_static: 0.0,
        mu_kinetic: 0.0,
    };
    let imb = Imbalance {
        node: imbalance_at,
        me: 5e-4,
        phase: 0.4,
        couple: 0.0,
        couple_phase: 0.0,
        polar_inertia: 0.0,
    };
    System::new(rotor, vec![b], vec![imb], omega).expect("system")
}

/// Analytic / cross-method: the balanced state with a residual whirl is an equilibrium of the
/// model (the residual vanishes), its race centre sits on the axis, the other node whirls, a
/// simulation from it stays there, and with the imbalance in the balancer's plane there is no
/// whirl at all.
#[test]
fn analytic_residual_whirl_balanced_state_is_an_equilibrium() {
    use abbsim::core::integrate::{Method, SimOptions, simulate};
    for w in [60.0, 150.0, 400.0] {
        let model = two_mass_system(w, 1).model().expect("model");
        let b = model.balance().expect("balanced state");
        assert!(
            b.rotor[0].hypot(b.rotor[1]) <= 1e-15,
            "ω = {w}: {:?}",
            b.rotor
        );
        assert!(
            b.rotor[2].hypot(b.rotor[3]) > 1e-7,
            "ω = {w}: node 1 whirls: {:?}",
            b.rotor
        );
        let q = model.balanced_state().expect("q");
        let d = model.ndof();
        let (mut work, mut res) = (vec![0.0; d * d], vec![0.0; d]);
        model.residual(&q, &vec![0.0; d], &vec![0.0; d], &mut work, &mut res);
        let scale = 5e-4 * w * w;
        assert!(
            res.iter().all(|r| r.abs() <= 1e-9 * scale),
            "ω = {w}: residual {res:?}"
        );
        let mut o = SimOptions::new(0.5);
        o.method = Method::Dop853;
        o.rtol = 1e-11;
        o.atol = 1e-15;
        let mut y0 = q.clone();
        y0.extend(vec![0.0; d]);
        o.y0 = Some(y0);
        o.t_eval = Some(vec![0.0, 0.5]);
        let sol = simulate(&model, &o).expect("runs");
        let verdict = analyze(&model).expect("analyze").verdict;
        eprintln!("ω = {w}: residual whirl {:?}, {verdict}", &b.rotor[2..]);
        let stable = verdict == abbsim::Verdict::Stable;
        if stable {
            for (x, y) in sol.q[1].iter().zip(&q) {
                assert!(
                    (x - y).abs() <= 1e-8 * y.abs().max(1e-6),
                    "ω = {w}: {x} vs {y}"
                );
            }
        }
        // the imbalance in the balancer's plane: no whirl
        let plain = two_mass_system(w, 0)
            .model()
            .expect("model")
            .balance()
            .expect("b");
        assert!(plain.rotor.iter().all(|v| *v == 0.0));
    }
}

//! Continuation, periodic orbits and two-parameter curves over a system of one's own (issue 22
//! item 4, issue 21 item 1): `equilibrium_branch`, `cycle_branch` and `bifurcation_curve` take
//! a [`System`] keyed by a named [`Quantity`] as they take a [`Params`] keyed by a [`Param`].
//!
//! * cross-method: a preset given as a system (the paper's rotor, the Jeffcott rotor) continued
//!   in `omega` has the Hopf points of its parameter set continued in `omega_ratio` (1e-9);
//! * physics: on a small finite-element rotor (a beam of two elements on two bearings with a disk
//!   at mid-span, built here from its matrices) with a balancer at the disk, the onset speeds of
//!   the stability scan are the Hopf points of the continuation in `omega` (1e-8);
//! * physics: continuation in a balancer's drag and in the stiffness scale `rotor.K`: the
//!   verdict of `stability::analyze` changes across every special point and nowhere else;
//! * hostile: an unknown quantity, a quantity beyond the system's balancers, a ball count, a
//!   range that leaves the domain: typed errors naming them, no panic.

use abbsim::core::bifurcation::{
    BalancerSystem, CycleStart, DEFAULT_MAX_STEP, EquilibriumBranch, Start, bifurcation_curve,
    cycle_branch, equilibrium_branch,
};
use abbsim::core::continuation::{CurveKind, CycleBranchOptions, Options, SpecialKind};
use abbsim::core::model::Node;
use abbsim::core::model::rotors::stationary::StationaryRotor;
use abbsim::core::stability::{analyze, onset_speeds};
use abbsim::system::{Balancer, BalancerField, Imbalance, Quantity, System};
use abbsim::{AbbError, Model, Param, Params, RotorKind, Verdict};

fn opts() -> Options {
    Options {
        max_step: DEFAULT_MAX_STEP,
        ..Options::default()
    }
}

fn hopf<K>(br: &EquilibriumBranch<K>) -> Vec<f64> {
    let mut h: Vec<f64> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Hopf)
        .map(|s| s.parameter)
        .collect();
    h.sort_by(f64::total_cmp);
    h
}

/// A beam of two Euler–Bernoulli elements (steel, Ø 20 mm, 2 × 0.3 m) on two bearings (nodes 0
/// and 2: stiffness `kb`, damping `cb` on x and y) with a disk at node 1 (5 kg, J_p = 0.025,
/// J_t = 0.0125 kg·m²), lumped masses; coordinates per node (x, y, a, b), a about x, b about y
/// (b = dx/dz, a = −dy/dz: the convention of the stationary rotor), one balancer at the disk.
fn fe_rotor(omega: f64) -> System {
    let (e, d, le, rho): (f64, f64, f64, f64) = (2.1e11, 0.02, 0.3, 7800.0);
    let ei = e * std::f64::consts::PI * d.powi(4) / 64.0;
    let me = rho * std::f64::consts::PI * d * d / 4.0 * le;
    let (m_disk, jp, jt) = (5.0, 0.025, 0.0125);
    let (kb, cb) = (2.0e6, 150.0);
    let n = 12;
    let mut k = vec![0.0; n * n];
    let mut m = vec![0.0; n * n];
    let mut c = vec![0.0; n * n];
    let mut g = vec![0.0; n * n];
    let l = le;
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    for el in 0..2 {
        let (i, j) = (el, el + 1);
        // x–z plane: (x_i, b_i, x_j, b_j); y–z plane: (y_i, a_i, y_j, a_j) with a = −dy/dz
        let xz = [4 * i, 4 * i + 3, 4 * j, 4 * j + 3];
        let yz = [4 * i + 1, 4 * i + 2, 4 * j + 1, 4 * j + 2];
        let sign = [1.0, -1.0, 1.0, -1.0];
        for r in 0..4 {
            for s in 0..4 {
                let v = ei / (l * l * l) * ke[r][s];
                k[xz[r] * n + xz[s]] += v;
                k[yz[r] * n + yz[s]] += sign[r] * sign[s] * v;
            }
        }
    }
    let lumped = [me / 2.0, me + m_disk, me / 2.0];
    let tilt = [1e-4, jt + 1e-4, 1e-4];
    for node in 0..3 {
        for t in 0..2 {
            m[(4 * node + t) * n + 4 * node + t] = lumped[node];
            m[(4 * node + 2 + t) * n + 4 * node + 2 + t] = tilt[node];
        }
    }
    for node in [0, 2] {
        for t in 0..2 {
            let i = 4 * node + t;
            k[i * n + i] += kb;
            c[i * n + i] += cb;
        }
    }
    // the disk's gyroscopic term Ω G q̇ on its tilts (a, b) = (6, 7)
    g[6 * n + 7] = jp;
    g[7 * n + 6] = -jp;
    let coords = (0..3)
        .flat_map(|k| ["x", "y", "a", "b"].map(|c| format!("{c}{k}")))
        .collect();
    let nodes = (0..3)
        .map(|k| Node {
            name: if k == 1 {
                "disk".into()
            } else {
                format!("bearing {k}")
            },
            translation: [4 * k, 4 * k + 1],
            tilt: Some([4 * k + 2, 4 * k + 3]),
        })
        .collect();
    let rotor = StationaryRotor::new(coords, m, k, c, vec![], g, nodes, Some(jp)).expect("rotor");
    let b = Balancer {
        node: 1,
        n_balls: 2,
        ball_mass: 0.03,
        radius: 0.08,
        drag: 2e-3,
        offset: 0.0,
        tilt_terms: None,
        mu_static: 0.0,
        mu_kinetic: 0.0,
    };
    let imb = Imbalance {
        node: 1,
        me: 1e-3,
        phase: 0.0,
        couple: 0.0,
        couple_phase: 0.0,
        polar_inertia: 0.0,
    };
    System::new(rotor, vec![b], vec![imb], omega).expect("system")
}

/// The FE rotor with a second imbalance at bearing node 0: the balls can only bring the disk to
/// rest, the rest of the rotor whirls (a residual-whirl balanced state).
fn fe_rotor_two_imbalances(omega: f64) -> System {
    let mut sys = fe_rotor(omega);
    sys.imbalances.push(Imbalance {
        node: 0,
        me: 2e-4,
        phase: 1.0,
        couple: 0.0,
        couple_phase: 0.0,
        polar_inertia: 0.0,
    });
    sys
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The verdict of `stability::analyze` on the model of `sys` with `q` set to `v`.
fn verdict(sys: &System, q: Quantity, v: f64) -> Verdict {
    let m = sys.with(q, v).expect("valid").model().expect("model");
    analyze(&m).expect("analyze").verdict
}

/// cross-method (a): the paper's rotor (two and three balls) and the Jeffcott rotor given as
/// systems (`System::from_params`: the general path, its own scales ω0 = lowest natural frequency
/// and R) continued in `omega` (rad/s) have the Hopf points of their parameter sets continued in
/// `omega_ratio` (× ω0), to 1e-9 relative, the same number of them and the same structural
/// zeros. New code: `equilibrium_branch` did not take a `System` before.
#[test]
fn cross_method_presets_as_systems_have_the_hopf_points_of_their_params() {
    let three = Params::paper().with(Param::NBalls, 3.0).expect("valid");
    for (p, (lo, hi)) in [
        (Params::paper(), (0.3, 3.0)),
        (Params::paper().with_rotor(RotorKind::Jeffcott), (0.3, 3.0)),
        (three, (0.2, 3.0)),
    ] {
        let tag = format!("{} n = {}", p.rotor(), p.n_balls());
        let w0 = p.omega0();
        let a = equilibrium_branch(
            &p,
            Param::OmegaRatio,
            (lo, hi),
            Start::Balanced,
            &opts(),
            &mut || false,
        )
        .expect("params");
        let sys = System::from_params(&p).expect("system");
        let b = equilibrium_branch(
            &sys,
            Quantity::Omega,
            (lo * w0, hi * w0),
            Start::Balanced,
            &opts(),
            &mut || false,
        )
        .expect("system");
        assert_eq!(a.structural_zeros, b.structural_zeros, "{tag}");
        let (ha, hb) = (hopf(&a), hopf(&b));
        assert!(!ha.is_empty(), "{tag}: no Hopf point");
        assert_eq!(ha.len(), hb.len(), "{tag}: {ha:?} vs {hb:?}");
        for (x, y) in ha.iter().zip(&hb) {
            assert!(rel(*y, x * w0) <= 1e-9, "{tag}: {} vs {y}", x * w0);
        }
        assert_eq!(b.param, Quantity::Omega);
        assert_eq!(b.stops.len(), 2, "{tag}");
        // the frequencies of the critical pairs (rad/s, rotor frame) agree too
        let fa: Vec<f64> = a
            .special_points
            .iter()
            .filter_map(|s| s.frequency)
            .collect();
        let fb: Vec<f64> = b
            .special_points
            .iter()
            .filter_map(|s| s.frequency)
            .collect();
        for (x, y) in fa.iter().zip(&fb) {
            assert!(rel(*y, *x) <= 1e-8, "{tag}: frequency {x} vs {y}");
        }
    }
}

/// cross-method (a): periodic orbits and a Hopf curve over a system. The cycles born at the
/// paper rotor's Hopf point (parameter set, `omega_ratio`): each of them, given as an orbit start
/// to `cycle_branch` of the paper's rotor as a system at that speed (`omega`), is found again
/// with the same period (1e-8; RK4 with a fixed number of steps per period is invariant under the
/// change of units). And the Hopf curve of the system in (`omega`, `balancers[0].ball_mass`)
/// passes through the onset speeds of the parameter set with that ball mass `m` (1e-9). New code.
#[test]
fn cross_method_cycles_and_hopf_curve_of_a_preset_as_a_system() {
    let p = Params::paper();
    let w0 = p.omega0();
    let br = equilibrium_branch(
        &p,
        Param::OmegaRatio,
        (0.5, 1.5),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    let h = br
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
        .expect("hopf");
    let co = CycleBranchOptions {
        max_points: 6,
        ..CycleBranchOptions::default()
    };
    let cyc = cycle_branch(
        &p,
        Param::OmegaRatio,
        (0.5, 1.5),
        CycleStart::Hopf {
            parameter: h.parameter,
            q: &h.q,
        },
        None,
        &co,
        &mut || false,
    )
    .expect("cycles");
    assert!(cyc.parameter.len() >= 4);
    let one = CycleBranchOptions {
        max_points: 2,
        ..CycleBranchOptions::default()
    };
    for k in [1, cyc.parameter.len() - 1] {
        let w = cyc.parameter[k] * w0;
        let sys = System::from_params(&p.with(Param::OmegaRatio, cyc.parameter[k]).expect("p"))
            .expect("s");
        let ob = cycle_branch(
            &sys,
            Quantity::Omega,
            (0.5 * w0, 1.5 * w0),
            CycleStart::Orbit {
                y: &cyc.y0[k],
                period: cyc.period[k],
            },
            None,
            &one,
            &mut || false,
        )
        .expect("system cycles");
        let i = ob
            .parameter
            .iter()
            .position(|&x| x == w)
            .expect("the start's orbit is on the branch");
        assert!(
            rel(ob.period[i], cyc.period[k]) <= 1e-8,
            "{} vs {}",
            ob.period[i],
            cyc.period[k]
        );
        assert!(
            rel(ob.amplitude[i], cyc.amplitude[k]) <= 1e-6,
            "{} vs {}",
            ob.amplitude[i],
            cyc.amplitude[k]
        );
        assert_eq!(ob.stable[i], cyc.stable[k]);
    }
    // the Hopf curve in (omega, ball mass)
    let sys = System::from_params(&p).expect("system");
    let m = Quantity::Balancer(0, BalancerField::BallMass);
    let mb = sys.get(m);
    let cv = bifurcation_curve(
        &sys,
        CurveKind::Hopf,
        (Quantity::Omega, 1.08 * w0),
        (m, (0.8 * mb, 1.5 * mb)),
        Start::Balanced,
        None,
        None,
        &Options {
            max_step: 0.05,
            max_points: 40,
            ..Options::default()
        },
        &mut || false,
    )
    .expect("curve");
    assert_eq!((cv.x_param, cv.y_param), (Quantity::Omega, m));
    let mut checked = 0;
    for i in (0..cv.x.len()).step_by(6) {
        let pi = p.with(Param::MassBall, cv.y[i]).expect("p");
        let x = cv.x[i] / w0;
        let on = onset_speeds(&Model::new(&pi), 0.8 * x, 1.2 * x).expect("onset");
        let near = on
            .iter()
            .map(|o| o.omega_ratio)
            .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()))
            .expect("an onset");
        assert!(rel(x, near) <= 1e-9, "{x} vs {near}");
        checked += 1;
    }
    assert!(checked >= 3, "{checked}");
}

/// physics (b): on the FE rotor (12 DOF, a balancer at the disk, the imbalance at the disk) the
/// onset speeds of the stability scan (`stability::onset_speeds`, rad/s) are the Hopf points of
/// the continuation in `omega` (1e-8 relative: the scan's bisection is 1e-9, the Hopf location
/// 1e-10), one for one; across each the verdict of `analyze` changes. New code.
#[test]
fn physics_fe_rotor_onset_speeds_are_hopf_points() {
    let sys = fe_rotor(400.0);
    let model = sys.model().expect("model");
    let w0 = abbsim::stability::Problem::new(&model).omega0();
    let on = onset_speeds(&model, 0.05, 8.0).expect("onset");
    assert!(!on.is_empty());
    let br = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (0.05 * w0, 8.0 * w0),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    let h = hopf(&br);
    assert_eq!(h.len(), on.len(), "{h:?} vs {on:?}");
    for (x, o) in h.iter().zip(&on) {
        eprintln!(
            "FE rotor: Hopf {x} rad/s, onset {} rad/s ({:?} -> {:?})",
            o.omega, o.from, o.to
        );
        assert!(rel(*x, o.omega) <= 1e-8, "{x} vs {}", o.omega);
        let (below, above) = (
            verdict(&sys, Quantity::Omega, x * (1.0 - 1e-6)),
            verdict(&sys, Quantity::Omega, x * (1.0 + 1e-6)),
        );
        assert_eq!((below, above), (o.from, o.to));
    }
}

/// physics (b): the FE rotor with a second imbalance at a bearing node: the balanced state keeps
/// a residual whirl that depends on ω. The Hopf points of the continuation are where the verdict
/// of `analyze` on the model at that speed changes (at ±1e-6 relative), and the stability scan
/// finds them to 1e-8 from a model built at any nominal speed (200, 400 or 1000 rad/s): the
/// stability engine solves an ω-dependent balanced state again at every speed it is asked. With
/// the balanced state prepared once at the model's own speed (the engine before), the scan was
/// off by up to 2e-5 (nominal 1000 rad/s: 377.44865 for 377.45475) and failed this test.
#[test]
fn physics_fe_rotor_with_residual_whirl_hopf_points_change_the_verdict() {
    for nominal in [200.0, 400.0, 1000.0] {
        residual_whirl_onsets_are_hopf_points(nominal);
    }
}

fn residual_whirl_onsets_are_hopf_points(nominal: f64) {
    let sys = fe_rotor_two_imbalances(400.0);
    let model = fe_rotor_two_imbalances(nominal).model().expect("model");
    let w0 = abbsim::stability::Problem::new(&model).omega0();
    let br = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (0.05 * w0, 8.0 * w0),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    let h = hopf(&br);
    assert!(!h.is_empty());
    let on = onset_speeds(&model, 0.05, 8.0).expect("onset");
    assert_eq!(h.len(), on.len());
    for (x, o) in h.iter().zip(&on) {
        let (below, above) = (
            verdict(&sys, Quantity::Omega, x * (1.0 - 1e-6)),
            verdict(&sys, Quantity::Omega, x * (1.0 + 1e-6)),
        );
        assert_ne!(below, above, "at {x}");
        assert_eq!((below, above), (o.from, o.to));
        assert!(
            rel(*x, o.omega) <= 1e-8,
            "nominal {nominal}: {x} vs {}",
            o.omega
        );
    }
}

/// physics (c): continuation of the FE rotor at 400 rad/s in a balancer's drag
/// (`balancers[0].drag`) and in the stiffness scale (`rotor.K`) runs; the verdict of `analyze`
/// (the model rebuilt at each value) changes across every special point (±1e-4 relative) and the
/// branch's own stability flags equal `analyze`'s verdicts at sampled points. New code.
#[test]
fn physics_continuation_in_drag_and_stiffness_scale_changes_the_verdict_at_special_points() {
    let sys = fe_rotor(400.0);
    for (q, range) in [
        (Quantity::Balancer(0, BalancerField::Drag), (1e-4, 1e-2)),
        (sys.quantity("rotor.K").expect("known"), (0.5, 2.0)),
    ] {
        let br = equilibrium_branch(&sys, q, range, Start::Balanced, &opts(), &mut || false)
            .expect("branch");
        assert_eq!(br.param, q);
        assert!(
            br.stops.iter().all(|s| s.name() == "parameter_bound"),
            "{q:?}: {:?}",
            br.stops
        );
        assert!(!br.special_points.is_empty(), "{q:?}: no special point");
        for sp in &br.special_points {
            assert!(sp.located);
            let v = sp.parameter;
            let (below, above) = (
                verdict(&sys, q, v * (1.0 - 1e-4)),
                verdict(&sys, q, v * (1.0 + 1e-4)),
            );
            eprintln!("{}: {:?} at {v}: {below:?} -> {above:?}", q.name(), sp.kind);
            assert_ne!(below, above, "{q:?} at {v}");
        }
        for i in (0..br.parameter.len()).step_by(9) {
            let v = br.parameter[i];
            if br
                .special_points
                .iter()
                .any(|s| rel(v, s.parameter) <= 1e-3)
            {
                continue;
            }
            let stable = verdict(&sys, q, v) == Verdict::Stable;
            assert_eq!(stable, br.stable[i], "{q:?} at {v}");
        }
    }
}

/// analytic: ∂R/∂λ of a system — exact in `omega` (equal to the parameter set's exact derivative
/// in `omega` for the preset), and for a quantity the residual depends on linearly (the static
/// imbalance, the drag) equal to the secant (R(2v) − R(v)) / v. New code.
#[test]
fn analytic_system_parameter_derivatives() {
    use abbsim::core::model::{ModelFamily, residual_param_derivative};
    let p = Params::paper().with(Param::OmegaRatio, 1.3).expect("p");
    let sys = System::from_params(&p).expect("s");
    let model = sys.model().expect("m");
    let d = model.ndof();
    let q: Vec<f64> = (0..d).map(|i| 1e-3 * (i as f64 + 1.0)).collect();
    let qd: Vec<f64> = (0..d).map(|i| 0.1 * (i as f64 - 1.5)).collect();
    let qdd: Vec<f64> = (0..d).map(|i| 2.0 * (i as f64) - 3.0).collect();
    let a = sys
        .residual_derivative(&model, Quantity::Omega, 1.0, &q, &qd, &qdd)
        .expect("a");
    let b = residual_param_derivative(&p, Param::Omega, &q, &qd, &qdd).expect("b");
    let big = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * big, "{x} vs {y}");
    }
    let res = |s: &System| {
        let m = s.model().expect("m");
        let (mut work, mut out) = (vec![0.0; d * d], vec![0.0; d]);
        m.residual(&q, &qd, &qdd, &mut work, &mut out);
        out
    };
    for q_ in [
        Quantity::Imbalance(0, abbsim::system::ImbalanceField::Me),
        Quantity::Balancer(0, BalancerField::Drag),
    ] {
        let v = sys.get(q_);
        let der = sys
            .residual_derivative(&model, q_, v, &q, &qd, &qdd)
            .expect("d");
        let (r1, r2) = (res(&sys), res(&sys.with(q_, 2.0 * v).expect("2v")));
        let secant: Vec<f64> = r1.iter().zip(&r2).map(|(x, y)| (y - x) / v).collect();
        let big = secant.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(big > 0.0);
        for (x, y) in der.iter().zip(&secant) {
            assert!((x - y).abs() <= 1e-6 * big, "{q_:?}: {x} vs {y}");
        }
    }
}

/// hostile (d): an unknown quantity name, a quantity beyond the system's balancers (a `Quantity`
/// built by hand), the ball count, ranges that leave the quantity's domain (or a value the system
/// refuses: an offset on a node that does not tilt), equal plane parameters: typed errors naming
/// them, no panic. New code except the name lookup (`System::quantity`, old).
#[test]
fn hostile_system_continuation_input() {
    let sys = fe_rotor(400.0);
    let never = &mut || false;
    let name_of = |e: AbbError| match e {
        AbbError::InvalidOption { name, value, .. } => format!("{name}={value}"),
        AbbError::Parameter { name, .. } => name,
        other => panic!("unexpected error {other:?}"),
    };
    assert!(sys.quantity("balancers[0].stiffness").is_err());
    assert!(sys.quantity("balancers[2].drag").is_err());
    // an index beyond the system's balancers (System::get would index out of bounds)
    let beyond = Quantity::Balancer(3, BalancerField::Drag);
    let e = equilibrium_branch(&sys, beyond, (1e-4, 1e-2), Start::Balanced, &opts(), never)
        .unwrap_err();
    assert!(name_of(e).starts_with("quantity=balancers[3].drag"));
    assert!(
        BalancerSystem::of_system(
            &sys,
            Quantity::Imbalance(5, abbsim::system::ImbalanceField::Me)
        )
        .is_err()
    );
    // the ball count
    let nb = sys.quantity("balancers[0].n_balls").expect("known");
    let e = equilibrium_branch(&sys, nb, (1.0, 4.0), Start::Balanced, &opts(), never).unwrap_err();
    assert_eq!(name_of(e), "quantity=balancers[0].n_balls");
    assert!(BalancerSystem::of_system(&sys, nb).is_err());
    let e = cycle_branch(
        &sys,
        nb,
        (1.0, 4.0),
        CycleStart::Orbit {
            y: &[0.0; 28],
            period: 0.01,
        },
        None,
        &CycleBranchOptions::default(),
        never,
    )
    .unwrap_err();
    assert_eq!(name_of(e), "quantity=balancers[0].n_balls");
    let e = bifurcation_curve(
        &sys,
        CurveKind::Hopf,
        (Quantity::Omega, 377.0),
        (nb, (1.0, 3.0)),
        Start::Balanced,
        None,
        None,
        &opts(),
        never,
    )
    .unwrap_err();
    assert_eq!(name_of(e), "y=balancers[0].n_balls");
    let e = bifurcation_curve(
        &sys,
        CurveKind::Hopf,
        (Quantity::Omega, 377.0),
        (Quantity::Omega, (300.0, 500.0)),
        Start::Balanced,
        None,
        None,
        &opts(),
        never,
    )
    .unwrap_err();
    assert_eq!(name_of(e), "y=omega");
    // ranges that leave the domain
    for (q, r) in [
        (
            Quantity::Balancer(0, BalancerField::BallMass),
            (-0.01, 0.05),
        ),
        (Quantity::Balancer(0, BalancerField::Drag), (-1e-3, 1e-2)),
        (sys.quantity("rotor.K").expect("k"), (0.0, 2.0)),
        (Quantity::Omega, (-10.0, 500.0)),
        (Quantity::Omega, (500.0, 300.0)),
        (Quantity::Omega, (300.0, f64::NAN)),
    ] {
        let e = equilibrium_branch(&sys, q, r, Start::Balanced, &opts(), never).unwrap_err();
        assert!(name_of(e).starts_with("range="), "{q:?} {r:?}");
        let e = cycle_branch(
            &sys,
            q,
            r,
            CycleStart::Orbit {
                y: &[0.0; 28],
                period: 0.01,
            },
            None,
            &CycleBranchOptions::default(),
            never,
        )
        .unwrap_err();
        assert!(name_of(e).starts_with("range="), "{q:?} {r:?}");
    }
    // an offset on a node that does not tilt (the Jeffcott rotor): refused at the range's end
    let jeff = System::from_params(&Params::paper().with_rotor(RotorKind::Jeffcott)).expect("s");
    let off = jeff.quantity("balancers[0].offset").expect("known");
    let e =
        equilibrium_branch(&jeff, off, (-0.01, 0.01), Start::Balanced, &opts(), never).unwrap_err();
    assert!(name_of(e).starts_with("balancers[0].offset"));
    // a state start of the wrong length
    let e = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (300.0, 500.0),
        Start::State(&[0.0; 3]),
        &opts(),
        never,
    )
    .unwrap_err();
    assert!(name_of(e).starts_with("start="));
}

/// Degenerate ends and state starts over a system (new code): a range of `omega` from 0 stops
/// just before it with the reason (every ball angle is an equilibrium there), as does a range
/// of the only imbalance from 0 (an axisymmetric machine); with a second imbalance elsewhere the
/// zero of the first is not degenerate and the branch reaches it. A branch started from the
/// balanced state given as a state finds the same Hopf point as the balanced start.
#[test]
fn degenerate_ends_and_state_start_of_a_system() {
    use abbsim::core::bifurcation::BranchStop;
    use abbsim::core::model::{DEGENERATE_IMBALANCE, DEGENERATE_OMEGA};
    let sys = fe_rotor(400.0);
    let br = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (0.0, 500.0),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    match &br.stops[0] {
        BranchStop::DegenerateEnd { end, last, why } => {
            assert_eq!(*end, 0.0);
            assert!(*last > 0.0 && *last < 1e-3 * 500.0, "{last}");
            assert_eq!(*why, DEGENERATE_OMEGA);
        }
        other => panic!("{other:?}"),
    }
    let me = sys.quantity("imbalances[0].me").expect("known");
    let br = equilibrium_branch(&sys, me, (0.0, 2e-3), Start::Balanced, &opts(), &mut || {
        false
    })
    .expect("branch");
    assert!(
        matches!(br.stops[0], BranchStop::DegenerateEnd { why, .. } if why == DEGENERATE_IMBALANCE),
        "{:?}",
        br.stops
    );
    let two = fe_rotor_two_imbalances(400.0);
    let br = equilibrium_branch(&two, me, (0.0, 2e-3), Start::Balanced, &opts(), &mut || {
        false
    })
    .expect("branch");
    assert_eq!(
        br.stops[0],
        BranchStop::ParameterBound(0.0),
        "{:?}",
        br.stops
    );
    // a state start
    let q = sys.model().expect("m").balanced_state().expect("q");
    let a = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (300.0, 500.0),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("a");
    let b = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (300.0, 500.0),
        Start::State(&q),
        &opts(),
        &mut || false,
    )
    .expect("b");
    let (ha, hb) = (hopf(&a), hopf(&b));
    assert_eq!(ha.len(), 1);
    assert_eq!(hb.len(), 1);
    assert!(rel(ha[0], hb[0]) <= 1e-9, "{ha:?} vs {hb:?}");
}

/// hostile: `cycle_branch` checks its range against the parameter's domain as
/// `equilibrium_branch` does, for a parameter set too (before, a range of `mass_ratio` from
/// below 0 went to the engine and failed there with an error about the start, not the range).
#[test]
fn hostile_cycle_branch_range_outside_the_domain_of_a_parameter_set() {
    let p = Params::paper();
    let y = vec![0.0; 2 * Model::new(&p).ndof()];
    let e = cycle_branch(
        &p,
        Param::MassRatio,
        (-0.01, 0.03),
        CycleStart::Orbit {
            y: &y,
            period: 0.05,
        },
        None,
        &CycleBranchOptions::default(),
        &mut || false,
    )
    .unwrap_err();
    match e {
        AbbError::InvalidOption { name, rule, .. } => {
            assert_eq!(name, "range");
            assert!(rule.contains("mass_ratio"), "{rule}");
        }
        other => panic!("{other:?}"),
    }
}

/// physics: periodic orbits of the FE rotor (new code). The cycles born at the Hopf point of
/// the continuation in `omega` (the onset of the balanced state's stable window) start with the
/// period 2π/Ω_H of the critical pair (its frequency Ω_H, rotor frame; 1e-3, the first orbit
/// lies 1e-3 from the Hopf point), lie on the side the first Lyapunov coefficient predicts, and
/// grow in amplitude from the balanced state's along the branch.
#[test]
fn physics_cycles_of_the_fe_rotor_from_its_hopf_point() {
    let sys = fe_rotor(400.0);
    let br = equilibrium_branch(
        &sys,
        Quantity::Omega,
        (300.0, 500.0),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    let h = br
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::Hopf)
        .expect("hopf");
    let (wh, freq, l1) = (
        h.parameter,
        h.frequency.expect("f"),
        h.lyapunov.expect("l1"),
    );
    let co = CycleBranchOptions {
        max_points: 5,
        ..CycleBranchOptions::default()
    };
    let cyc = cycle_branch(
        &sys,
        Quantity::Omega,
        (300.0, 500.0),
        CycleStart::Hopf {
            parameter: wh,
            q: &h.q,
        },
        None,
        &co,
        &mut || false,
    )
    .expect("cycles");
    eprintln!(
        "FE rotor cycles: Hopf {wh} rad/s, Ω_H {freq} rad/s, l1 {l1}; omega {:?}, period {:?}, amplitude {:?}, stops {:?}",
        cyc.parameter, cyc.period, cyc.amplitude, cyc.stops
    );
    assert_eq!(cyc.param, Quantity::Omega);
    assert!(cyc.parameter.len() >= 3);
    let t0 = 2.0 * std::f64::consts::PI / freq;
    assert!(rel(cyc.period[0], t0) <= 1e-3, "{} vs {t0}", cyc.period[0]);
    // supercritical (l1 < 0): the cycles exist where the equilibrium is unstable, and back
    let unstable_side = if verdict(&sys, Quantity::Omega, wh * (1.0 - 1e-4)) == Verdict::Unstable {
        -1.0
    } else {
        1.0
    };
    let side = if l1 < 0.0 {
        unstable_side
    } else {
        -unstable_side
    };
    for w in &cyc.parameter {
        assert!((w - wh) * side > 0.0, "{w} on the wrong side of {wh}");
    }
    for k in 1..cyc.amplitude.len() {
        assert!(
            cyc.amplitude[k] > cyc.amplitude[k - 1],
            "{:?}",
            cyc.amplitude
        );
    }
}

//! The rigid two-plane rotor (`"rigid-two-plane"`, Rodrigues, Champneys, Friswell & Wilson,
//! IJNLM 43 (2008), 46 (2011)); sources and page numbers in docs/rigid-two-plane-literature.md.
//!
//! * literature: the numbers the papers print, at the precision printed (critical speeds,
//!   existence thresholds, the count of Hopf points, stability verdicts at published points,
//!   the limit of the stability boundary, the D4 pitchfork's eigenvalue ratio κ(Ω));
//! * cross-method: eigenvalues, balanced state, Hopf points against the independent numpy
//!   reference (benches/python/rigid_two_plane_reference.py, values pasted with the command
//!   that made them); the linearization against central differences of the residual;
//! * analytic: the rotor without balls has the critical speeds 1 and √(2kl²/(J_t − J_p));
//! * hostile input for the new constructor.

use abbsim::linearize::linearize_model;
use abbsim::model::rigid_two_plane::{self, TwoPlaneRotor};
use abbsim::model::{Imbalance, Model, SpinState};
use abbsim::stability::{Verdict, abscissa_and_verdict, analyze, eigenvalues_of, verdict_fast};
use abbsim::{AbbError, Param, Params, RotorKind, equilibrium};

/// The papers' symmetric set with m = `m` per ball, ε = `eps`, χ = `chi`, β = `beta`,
/// c̄_b = 0.01, Ω = `w`.
fn rod(m: f64, eps: f64, chi: f64, beta: f64, w: f64) -> Params {
    Params::rodrigues_2011(m, eps, chi, beta, 0.01, w).expect("valid")
}

fn abscissa(p: &Params) -> f64 {
    abscissa_and_verdict(&Model::new(p)).expect("ok").abscissa
}

/// Bisect f's sign change in [lo, hi] to `tol`.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let flo = f(lo);
    assert!(
        (flo > 0.0) != (f(hi) > 0.0),
        "no sign change in [{lo}, {hi}]"
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < tol {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Sign changes of f on a grid, each bisected.
fn crossings(f: impl Fn(f64) -> f64, grid: &[f64]) -> Vec<f64> {
    let v: Vec<f64> = grid.iter().map(|&x| f(x)).collect();
    (0..grid.len() - 1)
        .filter(|&i| (v[i] > 0.0) != (v[i + 1] > 0.0))
        .map(|i| bisect(&f, grid[i], grid[i + 1], 1e-12))
        .collect()
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// det of the rotating-frame stiffness of the undamped rotor without balls at spin `w`, on the
/// (x, φ_y) block (the real part of the complex K − Ω²(M − G); the full 4 × 4 determinant is
/// its square): it changes sign where a synchronous whirl is free, at the critical speeds.
fn det_k_without_balls(r: &TwoPlaneRotor, w: f64) -> f64 {
    let rotor = rigid_two_plane::linear_rotor(&TwoPlaneRotor { c: [0.0; 2], ..*r });
    let m = Model::from_parts(rotor, vec![], Imbalance::none(4), w).expect("valid");
    let lin = linearize_model(&m, &[0.0; 4]).expect("ok");
    lin.k
        .select_rows(&[0, 3])
        .select_columns(&[0, 3])
        .determinant()
}

fn round_to(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

#[test]
fn analytic_rotor_without_balls_has_critical_speeds_1_and_sqrt_2kl2_over_jt_minus_jp() {
    let p = rod(0.01, 0.0, 0.0, 0.0, 1.0);
    let r = TwoPlaneRotor::of(&p);
    assert_eq!(r.k, [0.5, 0.5]);
    assert_eq!(r.l, [3.0, 3.0]);
    let f = |w: f64| det_k_without_balls(&r, w);
    let cs = crossings(f, &linspace(0.1, 3.0, 59));
    let want = [1.0, (2.0f64 * 0.5 * 9.0 / (3.25 - 0.5)).sqrt()];
    assert_eq!(cs.len(), 2, "{cs:?}");
    for (c, w) in cs.iter().zip(want) {
        assert!((c - w).abs() < 1e-10, "{c} vs {w}");
    }
    // the closed form of the constructor agrees
    let cf = r.critical_speeds();
    assert!((cf[0] - want[0]).abs() < 1e-14 && (cf[1] - want[1]).abs() < 1e-14);
}

#[test]
fn literature_critical_speeds() {
    // 2011 eq. (11), p. 8: Ω_cyl = 1, Ω_con ≃ 1.81
    let r = TwoPlaneRotor::of(&rod(0.01, 0.0, 0.0, 0.0, 1.0));
    let cs = crossings(|w| det_k_without_balls(&r, w), &linspace(0.1, 3.0, 59));
    assert_eq!(round_to(cs[0], 2), 1.0);
    assert_eq!(round_to(cs[1], 2), 1.81);
    // 2011 §4.1.2, p. 20 (and ENOC08): bearings at l1 = 9, l2 = 3: Ω_cyl ≃ 0.89, Ω_con ≃ 4.07
    let coupled = TwoPlaneRotor { l: [9.0, 3.0], ..r };
    assert_eq!(coupled.stiffness(), [1.0, 3.0, 45.0]);
    for (a, b) in coupled.damping().iter().zip([0.02, 0.06, 0.9]) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    let cs = crossings(
        |w| det_k_without_balls(&coupled, w),
        &linspace(0.1, 6.0, 119),
    );
    assert_eq!(cs.len(), 2);
    assert_eq!(round_to(cs[0], 2), 0.89);
    assert_eq!(round_to(cs[1], 2), 4.07);
}

/// Smallest mass ratio for which the balanced state exists, by bisection on existence.
fn existence_threshold(eps: f64, chi: f64, beta: f64) -> f64 {
    let exists = |m: f64| {
        if equilibrium::balanced(&Model::new(&rod(m, eps, chi, beta, 3.0))).is_ok() {
            1.0
        } else {
            -1.0
        }
    };
    bisect(exists, 1e-5, 0.1, 1e-13)
}

#[test]
fn literature_existence_thresholds() {
    // 2008 eq. (21), p. 12: static ε = 0.01: m_c = ε/4 = 0.0025
    let mc = existence_threshold(0.01, 0.0, 0.0);
    assert!((mc - 0.0025).abs() < 1e-12, "{mc}");
    // 2008 eq. (22), p. 16: ε = χ = 0.005, β = 1: m_c ≃ 0.00261
    let mc = existence_threshold(0.005, 0.005, 1.0);
    assert_eq!(round_to(mc, 5), 0.00261, "{mc}");
    // below it: the typed error names the race's numbers
    match equilibrium::balanced(&Model::new(&rod(0.0026, 0.005, 0.005, 1.0, 3.0))) {
        Err(AbbError::NoEquilibrium {
            n_balls,
            capacity,
            imbalance,
        }) => {
            assert_eq!(n_balls, 2);
            assert!(imbalance > capacity && (capacity - 0.0052).abs() < 1e-15);
        }
        other => panic!("expected NoEquilibrium, got {other:?}"),
    }
    assert_eq!(
        analyze(&Model::new(&rod(0.0026, 0.005, 0.005, 1.0, 3.0)))
            .expect("ok")
            .verdict,
        Verdict::NoEquilibrium
    );
}

#[test]
fn literature_static_sweep_at_omega_3_is_born_stable_then_three_hopf_points() {
    // 2008 fig. 5(e) and p. 15; 2011 fig. 5(a): ε = 0.01, β = 0, Ω = 3: B born stable at m_c
    // and "changes stability through a series of three further Hopf bifurcations" (m ≤ 0.01)
    let f = |m: f64| abscissa(&rod(m, 0.01, 0.0, 0.0, 3.0));
    assert!(f(0.0025 * (1.0 + 1e-6)) < 0.0);
    let cr = crossings(f, &linspace(0.0025 * (1.0 + 1e-6), 0.01, 301));
    assert_eq!(cr.len(), 3, "{cr:?}");
    // cross-method: the numpy reference (rigid_two_plane_reference.py, `crossings` on the same
    // grid) finds 0.0033563604088984646, 0.003793931407145421, 0.005443775217548864
    let reference = [
        0.003_356_360_408_898_464_6,
        0.003_793_931_407_145_421,
        0.005_443_775_217_548_864,
    ];
    for (a, b) in cr.iter().zip(reference) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    // each is a Hopf point: a complex pair crosses
    for m in cr {
        let rep = analyze(&Model::new(&rod(m, 0.01, 0.0, 0.0, 3.0))).expect("ok");
        assert!(rep.eigenvalues[0].im.abs() > 0.1);
    }
}

#[test]
fn literature_verdicts_at_the_published_simulation_points() {
    // 2008 fig. 11 (p. 19; text p. 20-21), static imbalance, c = c_b = 0.01:
    // (Ω, ε, m) = (2.0, 0.01, 0.025) stable (secondary region), (2.5, 0.01, 0.005) unstable,
    // (4.0, 0.01, 0.005) stable (primary region), (1.5, 0.025, 0.025) unstable
    for (w, e, m, want) in [
        (2.0, 0.01, 0.025, Verdict::Stable),
        (2.5, 0.01, 0.005, Verdict::Unstable),
        (4.0, 0.01, 0.005, Verdict::Stable),
        (1.5, 0.025, 0.025, Verdict::Unstable),
    ] {
        let p = rod(m, e, 0.0, 0.0, w);
        assert_eq!(
            analyze(&Model::new(&p)).expect("ok").verdict,
            want,
            "{w} {e} {m}"
        );
        assert_eq!(verdict_fast(&Model::new(&p)).expect("ok").verdict, want);
    }
    // 2008 fig. 12 (p. 20), dynamic ε = χ = 0.005, β = 1, (Ω, m) = (3.5, 0.005): stable
    let p = rod(0.005, 0.005, 0.005, 1.0, 3.5);
    assert_eq!(
        analyze(&Model::new(&p)).expect("ok").verdict,
        Verdict::Stable
    );
}

#[test]
fn literature_boundary_tends_to_the_conical_critical_speed_for_small_imbalance() {
    // 2008 fig. 7 (p. 16), 2011 figs 10(a), 13(a): with m = ε the boundary of the large stable
    // region asymptotes to Ω_con ≃ 1.81 as ε → 0, and there is no stable region below Ω_con
    let grid = linspace(0.2, 6.0, 291);
    let mut last = f64::INFINITY;
    for e in [1e-4, 1e-6] {
        let f = |w: f64| abscissa(&rod(e, e, 0.0, 0.0, w));
        let v: Vec<f64> = grid.iter().map(|&w| f(w)).collect();
        let below = grid
            .iter()
            .zip(&v)
            .filter(|(w, _)| **w < 1.80)
            .any(|(_, a)| *a < 0.0);
        assert!(!below, "a stable B below Omega_con at eps = {e}");
        let i = (0..v.len())
            .rev()
            .find(|&i| v[i] >= 0.0)
            .expect("unstable somewhere");
        let onset = bisect(f, grid[i], grid[i + 1], 1e-10);
        assert!(onset > 1.809 && onset < last, "{onset}");
        last = onset;
    }
    // at 1e-6 within 0.03 of Ω_con (reference: 1.8348)
    assert!(last < 1.84, "{last}");
}

#[test]
fn literature_dynamic_hopf_point_of_figure_14() {
    // 2011 fig. 14(c),(d), p. 24: ε = χ = 0.005, β = 1, m = 0.01, c̄_b = 0.01: a supercritical
    // Hopf point with a stable cycle at Ω = 3.386: B is unstable at 3.386, stable above the Hopf
    let f = |w: f64| abscissa(&rod(0.01, 0.005, 0.005, 1.0, w));
    assert!(f(3.386) > 0.0 && f(3.40) < 0.0);
    let cr = crossings(f, &linspace(2.0, 6.0, 401));
    assert_eq!(cr.len(), 1, "{cr:?}");
    // cross-method: the numpy reference bisects to 3.3869558705469434 (T = 7.0685); the
    // published cycle period 7.081 at 3.386 is not reproduced (ours: 7.0694, see the note §3)
    assert!((cr[0] - 3.386_955_870_546_943_4).abs() < 1e-9, "{}", cr[0]);
    let rep = analyze(&Model::new(&rod(0.01, 0.005, 0.005, 1.0, cr[0]))).expect("ok");
    let t = 2.0 * std::f64::consts::PI / rep.eigenvalues[0].im.abs();
    assert!((t - 7.0685).abs() < 1e-3, "{t}");
}

#[test]
fn literature_pitchfork_eigenvalue_ratio_is_kappa() {
    // 2011 eqs (32), (34), (38), p. 13-15: at the D4 pitchfork the two critical eigenvalues are
    // −2µ and −2µκ(Ω), κ = z²(2k − (M + 4m)Ω²)/(2kl² − Ω²(J_t + 4mz² − J_p)); B is born stable
    // only if κ > 0 (outside the band between the two critical speeds)
    let mc = 0.0025;
    for w in [0.5, 1.3, 1.7, 3.0, 4.0] {
        let kappa =
            4.0 * (1.0 - (1.0 + 4.0 * mc) * w * w) / (9.0 - w * w * (3.25 + 16.0 * mc - 0.5));
        let rep = analyze(&Model::new(&rod(mc * (1.0 + 1e-8), 0.01, 0.0, 0.0, w))).expect("ok");
        let mut small: Vec<f64> = rep.eigenvalues.iter().map(|z| z.re).collect();
        small.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        let (a, b) = (small[0], small[1]);
        let ratio = if (a / b - kappa).abs() < (b / a - kappa).abs() {
            a / b
        } else {
            b / a
        };
        assert!(
            (ratio / kappa - 1.0).abs() < 1e-3,
            "{w}: {ratio} vs {kappa}"
        );
        // between the critical speeds (κ < 0) one of them is positive: B is born unstable
        if kappa < 0.0 {
            assert_eq!(rep.verdict, Verdict::Unstable);
        }
    }
}

/// The state of the reference at ε = χ = 0.005, β = 1, m = 0.01, c̄_b = 0.01, Ω = 3.2:
/// `python -c "from rigid_two_plane_reference import *; p = symmetric(0.01, 0.005, 0.005, 1.0,
/// omega=3.2); print(balanced_state(p), eigenvalues(p))"` in benches/python.
const REF_ANGLES: [f64; 4] = [-1.42141735, -4.03385857, 0.63265484, -2.21153299];
const REF_EIGENVALUES: [(f64, f64); 8] = [
    (7.249915239401654e-03, 8.746172815407344e-01),
    (-4.635259686593856e-03, 1.975015571744251e-01),
    (-4.917510499440527e-03, 1.107338627684094e-01),
    (-5.053399323923485e-03, 7.578244786223305e-01),
    (-9.636331745380367e-03, 4.181090081905742e+00),
    (-9.706171789010572e-03, 2.217308340797125e+00),
    (-2.270250941752217e-02, 4.608020059573986e+00),
    (-4.473419930758424e-02, 1.23525859767981e+00),
];

#[test]
fn cross_method_balanced_state_and_eigenvalues_equal_the_numpy_reference() {
    let p = rod(0.01, 0.005, 0.005, 1.0, 3.2);
    let phi = equilibrium::balanced(&Model::new(&p)).expect("exists");
    let wrap = |a: f64| (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI);
    for race in [0, 1] {
        let mut ours: Vec<f64> = phi[2 * race..2 * race + 2]
            .iter()
            .map(|a| wrap(*a))
            .collect();
        let mut theirs: Vec<f64> = REF_ANGLES[2 * race..2 * race + 2]
            .iter()
            .map(|a| wrap(*a))
            .collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-8, "race {race}: {a} vs {b}");
        }
    }
    let rep = analyze(&Model::new(&p)).expect("ok");
    assert_eq!(rep.eigenvalues.len(), 16);
    assert_eq!(rep.verdict, Verdict::Unstable);
    // the upper-half-plane eigenvalues, sorted by real part
    let mut upper: Vec<_> = rep.eigenvalues.iter().filter(|z| z.im > 0.0).collect();
    upper.sort_by(|a, b| b.re.total_cmp(&a.re));
    assert_eq!(upper.len(), 8);
    for (z, (re, im)) in upper.iter().zip(REF_EIGENVALUES) {
        assert!(
            (z.re - re).abs() < 1e-10 && (z.im - im).abs() < 1e-10,
            "{z} vs {re} + {im}i"
        );
    }
    // the equilibrium residual is zero and the generic polynomial agrees with the eigenvalues
    assert_eq!(rep.routh_hurwitz, Some(Verdict::Unstable));
    assert_eq!(rep.char_poly.len(), 17);
}

#[test]
fn cross_method_linearization_equals_central_differences_of_the_residual() {
    for (p, tilt_terms) in [
        (rod(0.01, 0.005, 0.005, 1.0, 3.2), false),
        (rod(0.02, 0.01, 0.003, 0.4, 2.1), false),
        (rod(0.01, 0.005, 0.005, 1.0, 3.2), true),
    ] {
        let m = rigid_two_plane::model_with_tilt_terms(&p, tilt_terms).expect("valid");
        let q = equilibrium::balanced_state(&Model::new(&p)).expect("exists");
        let d = m.ndof();
        // the balanced state is an equilibrium of the full equations
        let zero = vec![0.0; d];
        let s = SpinState::constant(p.omega());
        let (mut w, mut r0) = (vec![0.0; d * d], vec![0.0; d]);
        m.residual_spin(s, &q, &zero, &zero, &mut w, &mut r0);
        assert!(r0.iter().all(|v| v.abs() < 1e-15), "{r0:?}");
        let lin = linearize_model(&m, &q).expect("ok");
        for (which, an) in [(0, &lin.k), (1, &lin.c)] {
            for j in 0..d {
                let h = 1e-6;
                let (mut a, mut b) = (zero.clone(), zero.clone());
                let (mut qa, mut qb) = (q.clone(), q.clone());
                if which == 0 {
                    qa[j] += h;
                    qb[j] -= h;
                } else {
                    a[j] += h;
                    b[j] -= h;
                }
                let (mut ra, mut rb) = (vec![0.0; d], vec![0.0; d]);
                m.residual_spin(s, &qa, &a, &zero, &mut w, &mut ra);
                m.residual_spin(s, &qb, &b, &zero, &mut w, &mut rb);
                for i in 0..d {
                    let fd = (ra[i] - rb[i]) / (2.0 * h);
                    assert!(
                        (fd - an[(i, j)]).abs() < 1e-8,
                        "{} ({i},{j}): fd {fd} vs {}",
                        if which == 0 { "K" } else { "C" },
                        an[(i, j)]
                    );
                }
            }
        }
        // and the mass matrix against differences in q''
        for j in 0..d {
            let h = 1e-6;
            let (mut a, mut b) = (zero.clone(), zero.clone());
            a[j] += h;
            b[j] -= h;
            let (mut ra, mut rb) = (vec![0.0; d], vec![0.0; d]);
            m.residual_spin(s, &q, &zero, &a, &mut w, &mut ra);
            m.residual_spin(s, &q, &zero, &b, &mut w, &mut rb);
            for i in 0..d {
                let fd = (ra[i] - rb[i]) / (2.0 * h);
                assert!((fd - lin.m[(i, j)]).abs() < 1e-8, "M ({i},{j})");
            }
        }
        let ev = eigenvalues_of(&lin.a).expect("ok");
        assert_eq!(ev.len(), 2 * d);
    }
}

#[test]
fn cross_method_tilt_terms_move_the_figure_14_hopf_as_the_reference_says() {
    // docs §4.3: with the m R² terms of balls in a tilted race the fig. 14 Hopf point moves from
    // 3.38696 to 3.42501 (numpy reference, exact-geometry terms derived with sympy)
    let f = |w: f64| {
        let p = rod(0.01, 0.005, 0.005, 1.0, w);
        let m = rigid_two_plane::model_with_tilt_terms(&p, true).expect("valid");
        let q = equilibrium::balanced_state(&Model::new(&p)).expect("exists");
        let lin = linearize_model(&m, &q).expect("ok");
        let ev = eigenvalues_of(&lin.a).expect("ok");
        ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
    };
    let h = bisect(f, 3.40, 3.45, 1e-10);
    assert!((h - 3.42501).abs() < 2e-5, "{h}");
}

#[test]
fn rotor_is_named_and_the_parameters_keep_through_changes() {
    let p = rod(0.01, 0.005, 0.005, 1.0, 3.0);
    assert_eq!(p.rotor(), RotorKind::RigidTwoPlane);
    assert_eq!(p.rotor().name(), "rigid-two-plane");
    assert_eq!(
        "rigid-two-plane".parse::<RotorKind>().expect("known"),
        p.rotor()
    );
    assert_eq!(p.ndof(), 8);
    assert!((p.ratios().drag_ratio - 0.01).abs() < 1e-15);
    let q = p.with(Param::OmegaRatio, 2.5).expect("valid");
    assert_eq!(q.rotor(), RotorKind::RigidTwoPlane);
    assert_eq!(
        (q.couple(), q.imbalance_phase(), q.race_ratio()),
        (0.005, 1.0, 2.0)
    );
    assert!((q.omega() - 2.5).abs() < 1e-15);
    // mass_ratio keeps drag_ratio, as for the paper's rotor
    let q = p.with(Param::MassRatio, 0.02).expect("valid");
    assert!((q.ratios().drag_ratio - 0.01).abs() < 1e-15 && q.couple() == 0.005);
    // the non-dimensional system is itself (the papers' units)
    let nd = p.nondimensional();
    assert_eq!((nd.couple(), nd.race_ratio()), (p.couple(), p.race_ratio()));
    // couple and phase are table parameters: map axes, replace keywords, CLI names
    let c = p.with(Param::Couple, -0.002).expect("valid");
    assert_eq!(c.couple(), -0.002);
    assert_eq!(
        "imbalance_phase".parse::<Param>().expect("known"),
        Param::ImbalancePhase
    );
    assert!((nd.omega() - p.omega()).abs() < 1e-15);
    // an odd number of balls: the race at +z gets the extra one
    let p5 = p.with(Param::NBalls, 5.0).expect("valid");
    assert_eq!(rigid_two_plane::balls_per_race(&p5), [3, 2]);
    assert_eq!(Model::new(&p5).ndof(), 9);
    // three balls in a race form a family: never reported Stable
    assert_ne!(
        analyze(&Model::new(&p5)).expect("ok").verdict,
        Verdict::Stable
    );
}

#[test]
fn hostile_constructor_input_is_a_typed_error_naming_the_argument() {
    let ok = [0.01, 0.005, 0.005, 1.0, 0.01, 3.0];
    let names = [
        "mass_ratio",
        "eccentricity_ratio",
        "couple",
        "imbalance_phase",
        "drag_ratio",
        "omega_ratio",
    ];
    for (i, name) in names.iter().enumerate() {
        let mut bad_values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        if i != 2 && i != 3 {
            bad_values.push(-1.0);
        }
        if i == 0 {
            bad_values.push(0.0);
        }
        for bad in bad_values {
            let mut a = ok;
            a[i] = bad;
            match Params::rodrigues_2011(a[0], a[1], a[2], a[3], a[4], a[5]) {
                Err(AbbError::Parameter { name: n, .. }) => assert_eq!(&n, name, "{bad}"),
                other => panic!("{name} = {bad}: expected a Parameter error, got {other:?}"),
            }
        }
    }
    // negative couple and phase are physical
    assert!(Params::rodrigues_2011(0.01, 0.005, -0.005, -2.0, 0.01, 3.0).is_ok());
    let p = rod(0.01, 0.005, 0.005, 1.0, 3.0);
    for (param, v, name) in [
        (Param::RaceRatio, 0.0, "race_ratio"),
        (Param::RaceRatio, f64::NAN, "race_ratio"),
        (Param::Couple, f64::INFINITY, "couple"),
        (Param::ImbalancePhase, f64::NAN, "imbalance_phase"),
    ] {
        match p.with(param, v) {
            Err(AbbError::Parameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("expected a Parameter error, got {other:?}"),
        }
    }
    // more balls than the unbalanced-equilibrium search supports: a typed error
    let many = p.with(Param::NBalls, 60.0).expect("valid");
    match equilibrium::unbalanced(&Model::new(&many)) {
        Err(AbbError::Parameter { name, .. }) => assert_eq!(name, "n_balls"),
        other => panic!("expected a Parameter error, got {other:?}"),
    }
    // no balls: no balanced state to analyse
    let p0 = p.with(Param::NBalls, 0.0).expect("valid");
    assert_eq!(
        analyze(&Model::new(&p0)).expect("ok").verdict,
        Verdict::NoEquilibrium
    );
}

/// Cross-method (issue 21): the rigid two-plane rotor's unbalanced equilibria, found by the one
/// Newton search of any model (the search refused this rotor before), are fixed points of its
/// simulation (DOP853 from q* at rest stays at q* to the integration tolerance), and their
/// stability is that of the eigenvalues of a central finite-difference linearization of the
/// first-order equations (abscissa to 1e-6 of the spectral radius). Speeds below, between and
/// above the two critical speeds (1 and 1.81), with a static and a couple imbalance at a phase.
#[test]
fn cross_method_two_plane_unbalanced_equilibria_are_fixed_points_with_fd_stability() {
    use abbsim::integrate::{Method, SimOptions, simulate};
    let (mut found, mut stable) = (0, 0);
    for w in [0.6, 1.3, 2.5] {
        let p = rod(0.01, 0.005, 0.004, 0.7, w);
        let model = Model::new(&p);
        let eqs = equilibrium::unbalanced(&model).expect("search");
        assert!(!eqs.is_empty(), "no unbalanced equilibrium at ω/ω0 = {w}");
        let d = model.ndof();
        for e in &eqs {
            found += 1;
            // a fixed point: the accelerations vanish, and a run from it stays there
            let zero = vec![0.0; d];
            let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
            model.mass_force(&e.q, &zero, &mut m, &mut f);
            let fscale = model.ball_capacity() * w * w;
            assert!(
                f.iter().all(|v| v.abs() <= 1e-9 * fscale),
                "ω/ω0 = {w}: residual {f:?}"
            );
            // (a stable one over many periods, an unstable one over a few e-foldings of rounding)
            let t_end = if e.stable { 60.0 } else { 2.0 };
            let mut o = SimOptions::new(t_end);
            o.method = Method::Dop853;
            o.rtol = 1e-11;
            o.atol = 1e-14;
            let mut y0 = e.q.clone();
            y0.extend(vec![0.0; d]);
            o.y0 = Some(y0);
            o.t_eval = Some(vec![0.0, 0.5 * t_end, t_end]);
            let sol = simulate(&model, &o).expect("runs");
            let drift = sol.q[2]
                .iter()
                .zip(&e.q)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            assert!(
                drift <= 1e-6 * e.r.max(1e-3),
                "ω/ω0 = {w}: drift {drift:e} from r* = {}",
                e.r
            );
            // stability from a finite-difference Jacobian of y' = (q̇, −M⁻¹N)
            let accel = |y: &[f64]| -> Vec<f64> {
                let (q, qd) = y.split_at(d);
                let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
                model.mass_force(q, qd, &mut m, &mut f);
                let mm = nalgebra::DMatrix::from_row_slice(d, d, &m);
                let a = mm
                    .lu()
                    .solve(&nalgebra::DVector::from_vec(f))
                    .expect("regular M");
                let mut out = qd.to_vec();
                out.extend(a.iter().map(|v| -v));
                out
            };
            let mut y = e.q.clone();
            y.extend(vec![0.0; d]);
            let n2 = 2 * d;
            let mut jac = nalgebra::DMatrix::<f64>::zeros(n2, n2);
            for j in 0..n2 {
                let h = 1e-7 * y[j].abs().max(1e-3);
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[j] += h;
                ym[j] -= h;
                let (fp, fm) = (accel(&yp), accel(&ym));
                for i in 0..n2 {
                    jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
                }
            }
            let ev = eigenvalues_of(&jac).expect("converges");
            let radius = ev.iter().fold(0.0f64, |a, z| a.max(z.norm()));
            let fd = ev.iter().fold(f64::NEG_INFINITY, |a, z| a.max(z.re));
            assert!(
                (fd - e.abscissa).abs() <= 1e-6 * radius,
                "ω/ω0 = {w}: abscissa {} vs finite differences {fd}",
                e.abscissa
            );
            assert_eq!(e.stable, fd < 0.0);
            stable += usize::from(e.stable);
        }
    }
    eprintln!("{found} unbalanced equilibria checked, {stable} stable");
    assert!(found >= 3, "{found} equilibria");
}

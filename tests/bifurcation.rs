//! Equilibrium branches of the balancer (issue 13 item 2): the model adapter of
//! `abbsim_core::bifurcation` against the stability analysis (cross-method) and hostile input.

use abbsim::Model;
use abbsim::core::bifurcation::{DEFAULT_MAX_STEP, Start, equilibrium_branch};
use abbsim::core::continuation::{Options, SpecialKind};
use abbsim::core::equilibrium::balanced_state;
use abbsim::core::linearize::linearize;
use abbsim::core::stability::{Verdict, analyze, eigenvalues_of, onset_speeds};
use abbsim::{Param, Params};

fn opts() -> Options {
    Options {
        max_step: DEFAULT_MAX_STEP,
        ..Options::default()
    }
}

/// Hopf points of the balanced state along ω/ω0 on (lo, hi) and the onset speeds of the
/// stability scan there: every onset is a Hopf point to 1e-9, every other Hopf point lies inside
/// an unstable interval, the frequency is the critical pair of `linearize`, and the stability
/// along the branch is the verdict of `analyze`.
fn hopf_vs_onset(p: &Params, lo: f64, hi: f64) -> Vec<(f64, f64, f64, f64)> {
    let onsets = onset_speeds(&Model::new(p), lo, hi).expect("scan");
    let br = equilibrium_branch(
        p,
        Param::OmegaRatio,
        (lo, hi),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .expect("branch");
    let hopf: Vec<_> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Hopf)
        .collect();
    assert!(
        !onsets.is_empty(),
        "the test needs a rotor with an onset on the range"
    );
    // stability along the branch is the verdict of the stability analysis (every 20th point)
    for i in (0..br.parameter.len()).step_by(20) {
        let v = analyze(&Model::new(
            &p.with(Param::OmegaRatio, br.parameter[i]).expect("valid"),
        ))
        .expect("analyze")
        .verdict;
        assert_eq!(br.stable[i], v == Verdict::Stable, "at {}", br.parameter[i]);
    }
    // every Hopf point that is not an onset is a pair crossing while another pair stays
    // unstable: the verdict is Unstable on both sides
    let mut onset_hopf = Vec::new();
    for h in &hopf {
        if onsets
            .iter()
            .any(|o| (h.parameter - o.omega_ratio).abs() <= 1e-6)
        {
            onset_hopf.push(*h);
        } else {
            for w in [h.parameter * (1.0 - 1e-6), h.parameter * (1.0 + 1e-6)] {
                let v = analyze(&Model::new(&p.with(Param::OmegaRatio, w).expect("valid")))
                    .expect("analyze")
                    .verdict;
                assert_eq!(v, Verdict::Unstable, "extra Hopf point at {}", h.parameter);
            }
        }
    }
    let hopf = onset_hopf;
    assert_eq!(
        hopf.len(),
        onsets.len(),
        "hopf {:?} vs onsets {onsets:?}",
        hopf.iter().map(|h| h.parameter).collect::<Vec<_>>()
    );
    // the balanced branch has no fold or branch point along ω (it does not move)
    assert!(
        br.special_points
            .iter()
            .all(|s| s.kind == SpecialKind::Hopf),
        "{:?}",
        br.special_points
    );
    let mut out = Vec::new();
    for (h, o) in hopf.iter().zip(&onsets) {
        assert!(h.located);
        assert!(
            (h.parameter - o.omega_ratio).abs() <= 1e-9,
            "hopf {} onset {}",
            h.parameter,
            o.omega_ratio
        );
        // the frequency is the imaginary part of the critical pair of the state matrix there
        let ph = p.with(Param::OmegaRatio, h.parameter).expect("valid");
        let ev = eigenvalues_of(
            &linearize(
                &Model::new(&ph),
                &balanced_state(&Model::new(&ph)).expect("balanced"),
            )
            .expect("lin")
            .a,
        )
        .expect("eig");
        let f = h.frequency.expect("hopf frequency");
        let closest = ev
            .iter()
            .filter(|e| e.im > 0.0)
            .min_by(|a, b| {
                (a.re.abs() + (a.im - f).abs()).total_cmp(&(b.re.abs() + (b.im - f).abs()))
            })
            .expect("a complex pair");
        assert!(
            closest.re.abs() <= 1e-6 * f && (closest.im - f).abs() <= 1e-6 * f,
            "critical pair {closest} vs frequency {f}"
        );
        out.push((h.parameter, o.omega_ratio, f, h.lyapunov.expect("l1")));
    }
    out
}

/// cross-method: the paper's rotor (n = 2): the Hopf point of the balanced state along ω/ω0
/// equals the onset speed 1.0831542930 of `onset_speeds` to 1e-9.
#[test]
fn cross_method_hopf_equals_onset_paper_rotor() {
    let r = hopf_vs_onset(&Params::paper(), 0.01, 5.0);
    assert!((r[0].0 - 1.083_154_293_0).abs() < 1e-9);
}

/// cross-method: Hopf points against onset speeds for two other ratio sets (a heavier
/// balancer with three balls, which has one structural zero, and a shorter shaft with more
/// drag).
#[test]
fn cross_method_hopf_equals_onset_other_ratio_sets() {
    let a = Params::paper()
        .with(Param::NBalls, 3.0)
        .and_then(|p| p.with(Param::MassRatio, 0.03))
        .expect("valid");
    let r = hopf_vs_onset(&a, 0.01, 5.0);
    assert_eq!(r.len(), 1);
    let b = Params::paper()
        .with(
            Param::DragRatio,
            2.0 * Params::paper().get(Param::DragRatio),
        )
        .and_then(|p| {
            p.with(
                Param::LengthRatio,
                0.8 * Params::paper().get(Param::LengthRatio),
            )
        })
        .expect("valid");
    assert_eq!(hopf_vs_onset(&b, 0.01, 5.0).len(), 1);
}

/// hostile: empty, reversed and non-finite ranges, ranges outside the parameter's domain, a
/// start of the wrong length, a start that is not an equilibrium, n_balls as the parameter.
#[test]
fn hostile_continuation_input() {
    let p = Params::paper();
    let run = |p: &Params, param, range, start| {
        equilibrium_branch(p, param, range, start, &Options::default(), &mut || false)
    };
    for range in [
        (1.0, 1.0),
        (2.0, 1.0),
        (0.0, f64::NAN),
        (f64::NEG_INFINITY, 1.0),
    ] {
        assert!(
            run(&p, Param::OmegaRatio, range, Start::Balanced).is_err(),
            "{range:?}"
        );
    }
    assert!(run(&p, Param::NBalls, (1.0, 3.0), Start::Balanced).is_err());
    assert!(run(&p, Param::OmegaRatio, (0.1, 2.0), Start::State(&[0.0; 3])).is_err());
    let mut q = balanced_state(&Model::new(&p)).expect("balanced");
    q[4] += 1.0; // a ball moved off its balanced place: not an equilibrium
    assert!(run(&p, Param::OmegaRatio, (0.1, 5.0), Start::State(&q)).is_err());
    // a range outside the parameter's domain (omega_ratio >= 0, mass_ratio > 0)
    for (param, range) in [
        (Param::OmegaRatio, (-1.0, 2.0)),
        (Param::MassRatio, (0.0, 0.02)),
    ] {
        let e = run(&p, param, range, Start::Balanced).unwrap_err();
        assert!(e.to_string().contains("domain"), "{e}");
    }
    // cancelled at once
    let e = equilibrium_branch(
        &p,
        Param::OmegaRatio,
        (0.1, 5.0),
        Start::Balanced,
        &Options::default(),
        &mut || true,
    );
    assert!(matches!(e, Err(abbsim::AbbError::Cancelled)), "{e:?}");
}

/// cross-method: the other built-in rotors of the model layer: the Jeffcott rotor (one onset)
/// and the rigid two-plane rotor of Rodrigues et al. (`Params::rodrigues_2011` with the values
/// of its doc example).
#[test]
fn cross_method_hopf_equals_onset_other_rotors() {
    let j = Params::paper().with_rotor(abbsim::core::model::RotorKind::Jeffcott);
    assert_eq!(hopf_vs_onset(&j, 0.05, 5.0).len(), 1);
    let r = Params::rodrigues_2011(0.01, 0.005, 0.005, 1.0, 0.01, 3.0).expect("valid");
    // every onset is a Hopf point (the helper asserts the counts and values)
    assert!(!hopf_vs_onset(&r, 0.05, 5.0).is_empty());
}

// ---------------------------------------------------------------------------------------------
// issue 25: ranges from 0, stops, part-way failures, curve options
// ---------------------------------------------------------------------------------------------

use abbsim::core::bifurcation::{BranchStop, DEGENERATE_MARGIN, bifurcation_curve};
use abbsim::core::continuation::{ContinuationError, CurveKind, CurveStop};

/// Issue 25 item 6: a range that starts at 0, a legal end of a non-negative parameter, gives the
/// branch. Where 0 is degenerate (ω = 0, ε = 0; also with a three-ball family) the branch stops
/// DEGENERATE_MARGIN of the range before it with that reason and its stability there is the
/// verdict of `analyze`; where it is not (ζ_t = 0, D = 0 with two balls) the last point lies on
/// 0 and is an equilibrium of the parameters at 0.
#[test]
fn ranges_from_zero_give_the_branch() {
    let p = Params::paper();
    let three = p.with(Param::NBalls, 3.0).expect("valid");
    for (pp, param, hi) in [
        (p, Param::OmegaRatio, 1.3),
        (three, Param::OmegaRatio, 1.3),
        (p, Param::EccentricityRatio, 0.015),
    ] {
        let br = equilibrium_branch(&pp, param, (0.0, hi), Start::Balanced, &opts(), &mut || {
            false
        })
        .unwrap_or_else(|e| panic!("{param:?}: {e}"));
        let first = br.parameter[0];
        assert!(
            (first - DEGENERATE_MARGIN * hi).abs() <= 1e-15,
            "{param:?} {first}"
        );
        assert!(matches!(
            br.stops[0],
            BranchStop::DegenerateEnd { end, last, .. } if end == 0.0 && last == first
        ));
        assert_eq!(br.stops[0].name(), "degenerate_end");
        let v = analyze(&Model::new(&pp.with(param, first).expect("valid")))
            .expect("verdict")
            .verdict;
        assert_eq!(br.stable[0], v == Verdict::Stable, "{param:?}: {v:?}");
    }
    for param in [Param::ZetaT, Param::DragRatio] {
        let hi = 2.0 * p.get(param);
        let br = equilibrium_branch(&p, param, (0.0, hi), Start::Balanced, &opts(), &mut || {
            false
        })
        .unwrap_or_else(|e| panic!("{param:?}: {e}"));
        assert_eq!(
            br.stops,
            vec![
                BranchStop::ParameterBound(0.0),
                BranchStop::ParameterBound(hi)
            ]
        );
        assert_eq!(br.parameter[0], 0.0);
        // an equilibrium at the parameter 0: the balanced state there
        let q0 =
            balanced_state(&Model::new(&p.with(param, 0.0).expect("valid"))).expect("balanced");
        let gap = br.q[0]
            .iter()
            .zip(&q0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap <= 1e-10, "{param:?}: {gap}");
    }
}

/// Issue 25 item 20: a branch cut at the point cap says so (omega_ratio over (0.9, 1e6) ends at
/// 20.99 after 2000 points forward), and a branch whose steps fail part way (here forced by a
/// tight turning angle and a large smallest step on a curved unbalanced branch) keeps the points
/// before the failure with the reason and the error in the parameter's units instead of being
/// dropped.
#[test]
fn branch_stops_and_part_way_failures() {
    let p = Params::paper();
    let br = equilibrium_branch(
        &p,
        Param::OmegaRatio,
        (0.9, 1e6),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .unwrap();
    assert_eq!(br.stops[0], BranchStop::ParameterBound(0.9));
    assert_eq!(br.stops[1], BranchStop::MaxPoints);
    assert!((br.parameter.last().unwrap() - 20.99).abs() < 1e-6);
    // a dimensional parameter (scaled by its value inside, 0.75 M): the bounds exactly as given
    // (unscaled, 0.93 M came back as 0.9299999999999999)
    let m = p.get(Param::MassRotor);
    let (lo, hi) = (0.6 * m, 0.93 * m);
    let br = equilibrium_branch(
        &p.with(Param::MassRotor, 0.75 * m).expect("valid"),
        Param::MassRotor,
        (lo, hi),
        Start::Balanced,
        &opts(),
        &mut || false,
    )
    .unwrap();
    assert_eq!(
        br.stops,
        vec![
            BranchStop::ParameterBound(lo),
            BranchStop::ParameterBound(hi)
        ]
    );
    // a part-way failure: the unbalanced branch through the stable unbalanced equilibrium at
    // omega/omega0 = 0.5 with tangents allowed to turn by 0.02 rad per step and steps not below
    // 1e-3: where the branch bends sharply the step cannot be made small enough
    let p5 = p.with(Param::OmegaRatio, 0.5).expect("valid");
    let eq = abbsim::core::equilibrium::unbalanced(&Model::new(&p5)).expect("equilibria");
    let eq = eq.iter().find(|e| e.r > 0.0).expect("unbalanced");
    let strict = Options {
        step: 0.01,
        max_step: 0.01,
        min_step: 1e-3,
        max_turn: 0.02,
        ..Options::default()
    };
    let br = equilibrium_branch(
        &p5,
        Param::OmegaRatio,
        (0.05, 3.0),
        Start::State(&eq.q),
        &strict,
        &mut || false,
    )
    .expect("the start converges; the steps fail");
    let failed: Vec<_> = br
        .stops
        .iter()
        .filter_map(|s| match s {
            BranchStop::Failed(e) => Some(e),
            _ => None,
        })
        .collect();
    assert!(!failed.is_empty(), "{:?}", br.stops);
    for e in failed {
        // the error's parameter is a value of omega_ratio on the branch
        let l = match e {
            ContinuationError::TooManyFailures { lambda, .. }
            | ContinuationError::StepTooSmall { lambda, .. } => *lambda,
            other => panic!("{other}"),
        };
        assert!(br.parameter.iter().any(|&w| (w - l).abs() <= 1e-12), "{l}");
    }
    assert!(br.parameter.contains(&0.5));
    assert!(br.parameter.len() >= 100, "{} points", br.parameter.len());
    assert_eq!(br.stops[0], BranchStop::ParameterBound(0.05));
    assert_eq!(br.stops[1].name(), "no_convergence");
}

/// Issue 25 items 2, 12: a reversed, empty or NaN `x_window` and reversed `x_bounds` are typed
/// errors naming them (a reversed window was a panic in `f64::clamp`), a window from 0 finds the
/// Hopf point, and the stops are in the user's units (y = m in kg: the bounds as given, not in
/// the scaled units of the engine).
#[test]
fn curve_windows_bounds_and_units() {
    let p = Params::paper();
    let curve = |x_window, x_bounds, y: (Param, (f64, f64))| {
        let o = Options {
            max_step: 5.0 * DEFAULT_MAX_STEP,
            ..Options::default()
        };
        bifurcation_curve(
            &p,
            CurveKind::Hopf,
            (Param::OmegaRatio, 1.08),
            y,
            Start::Balanced,
            x_window,
            x_bounds,
            &o,
            &mut || false,
        )
    };
    let y = (Param::MassRatio, (0.008, 0.012));
    for (w, b, name) in [
        (Some((1.2, 1.0)), None, "x_window"),
        (Some((1.0, 1.0)), None, "x_window"),
        (Some((f64::NAN, 1.2)), None, "x_window"),
        (Some((f64::NEG_INFINITY, 1.2)), None, "x_window"),
        (Some((-0.5, 1.2)), None, "x_window"),
        (None, Some((2.0, 1.0)), "x_bounds"),
        (None, Some((f64::NAN, 2.0)), "x_bounds"),
        (None, Some((1.2, 2.0)), "x_bounds"),
    ] {
        let e = curve(w, b, y).unwrap_err();
        assert!(
            matches!(&e, abbsim::AbbError::InvalidOption { name: n, .. } if n == name),
            "{w:?} {b:?}: {e}"
        );
    }
    let cv = curve(Some((0.0, 1.2)), None, y).expect("a window from 0");
    assert!((cv.x[cv.start] - 1.083_154_293).abs() < 1e-8);
    let m = p.get(Param::MassBall);
    let (lo, hi) = (0.8 * m, 1.2 * m);
    let cv = curve(None, None, (Param::MassBall, (lo, hi))).expect("curve in m");
    assert_eq!(cv.stops, vec![CurveStop::Bound(lo), CurveStop::Bound(hi)]);
    assert!(cv.y.iter().all(|&v| lo <= v && v <= hi));
}

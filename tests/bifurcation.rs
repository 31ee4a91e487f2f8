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

/// hostile: empty, reversed and non-finite ranges, a start of the wrong length, a start that is
/// not an equilibrium, n_balls as the parameter, a range through ω = 0 with a ball family.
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
    let three = p.with(Param::NBalls, 3.0).expect("valid");
    assert!(run(&three, Param::OmegaRatio, (0.0, 2.0), Start::Balanced).is_err());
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

use super::*;
use crate::stability::onset_speeds;

/// cross-method: a three-ball rotor with the engine's default max_step 0.1 and with
/// DEFAULT_MAX_STEP: every onset speed on (0.2, 3) is found as a located Hopf point (to
/// 1e-9). (This rotor and range do not show the two-pairs-in-one-step defect any more; the
/// step splitting that fixes it is tested on an analytic system in
/// continuation::test_functions.)
#[test]
fn cross_method_hopf_points_with_large_steps_equal_onset_speeds() {
    let p = Params::paper().with(Param::NBalls, 3.0).unwrap();
    let onsets: Vec<f64> = onset_speeds(&Model::new(&p), 0.2, 3.0)
        .unwrap()
        .iter()
        .map(|o| o.omega_ratio)
        .collect();
    for max_step in [0.1, DEFAULT_MAX_STEP] {
        let o = Options {
            max_step,
            ..Options::default()
        };
        let br = equilibrium_branch(
            &p,
            Param::OmegaRatio,
            (0.2, 3.0),
            Start::Balanced,
            &o,
            &mut || false,
        )
        .unwrap();
        let mut hopf: Vec<f64> = br
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Hopf)
            .map(|s| s.parameter)
            .collect();
        hopf.sort_by(f64::total_cmp);
        assert_eq!(
            hopf.len(),
            onsets.len(),
            "max_step {max_step}: {hopf:?} vs {onsets:?}"
        );
        for (h, w) in hopf.iter().zip(&onsets) {
            assert!((h - w).abs() <= 1e-9 * w, "max_step {max_step}: {h} vs {w}");
        }
    }
}

use super::*;
use crate::stability::onset_speeds;

fn opts() -> Options {
    Options {
        max_step: DEFAULT_MAX_STEP * 5.0,
        ..Options::default()
    }
}

/// cross-method: the Hopf curve of the paper's rotor in (omega_ratio, mass_ratio) passes
/// through the onset speeds found at fixed mass ratios (to 1e-9, the bisection tolerance of
/// onset_speeds being 1e-9 relative).
#[test]
fn cross_method_hopf_curve_through_onset_speeds() {
    let p = Params::paper();
    let cv = bifurcation_curve(
        &p,
        CurveKind::Hopf,
        (Param::OmegaRatio, 1.08),
        (Param::MassRatio, (0.005, 0.03)),
        Start::Balanced,
        None,
        None,
        &opts(),
        &mut || false,
    )
    .unwrap();
    // backward the curve reaches the edge of existence of the balanced state, m/M =
    // eps/(2R) = 0.005 (balls collinear), and ends there; forward the bound of mass_ratio
    assert_eq!(
        cv.stops,
        vec![CurveStop::EquilibriumFold, CurveStop::Bound(0.03)]
    );
    assert!((cv.y[0] - 0.005).abs() <= 1e-12, "{}", cv.y[0]);
    let mut checked = 0;
    for i in (0..cv.x.len()).step_by(7) {
        let pi = p.with(Param::MassRatio, cv.y[i]).unwrap();
        let on = onset_speeds(&Model::new(&pi), cv.x[i] * 0.8, cv.x[i] * 1.2).unwrap();
        let near = on
            .iter()
            .map(|o| o.omega_ratio)
            .min_by(|a, b| (a - cv.x[i]).abs().total_cmp(&(b - cv.x[i]).abs()))
            .unwrap();
        assert!(
            (near - cv.x[i]).abs() <= 1e-9 * cv.x[i],
            "{} vs {near}",
            cv.x[i]
        );
        checked += 1;
    }
    assert!(checked >= 3);
    assert!(cv.frequency.iter().all(|&f| f > 0.0));
}

use super::*;

/// Brusselator x' = A − (B + 1)x + x²y, y' = Bx − x²y; λ = (B, A). Equilibrium (A, B/A),
/// Hopf at B = 1 + A², ω = A.
struct Brusselator;

impl TwoParameterSystem for Brusselator {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>) {
        let (b, a) = (l[0], l[1]);
        let (x, v) = (y[0], y[1]);
        out[0] = a - (b + 1.0) * x + x * x * v;
        out[1] = b * x - x * x * v;
    }
    fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>) {
        let b = l[0];
        let (x, v) = (y[0], y[1]);
        out[(0, 0)] = -(b + 1.0) + 2.0 * x * v;
        out[(0, 1)] = x * x;
        out[(1, 0)] = b - 2.0 * x * v;
        out[(1, 1)] = -x * x;
    }
    fn parameter_derivative(
        &self,
        y: &DVector<f64>,
        _l: [f64; 2],
        which: usize,
        out: &mut DVector<f64>,
    ) {
        if which == 0 {
            out[0] = -y[0];
            out[1] = y[0];
        } else {
            out[0] = 1.0;
            out[1] = 0.0;
        }
    }
}

/// Cusp x' = λ1 + λ2 x − x³: folds where 3x² = λ2, λ1 = −λ2 x + x³ = −2x³, i.e.
/// 27 λ1² = 4 λ2³ (two branches λ1 = ±2 (λ2/3)^(3/2) meeting at the cusp (0, 0)).
struct Cusp;

impl TwoParameterSystem for Cusp {
    fn dim(&self) -> usize {
        1
    }
    fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>) {
        out[0] = l[0] + l[1] * y[0] - y[0].powi(3);
    }
    fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>) {
        out[(0, 0)] = l[1] - 3.0 * y[0] * y[0];
    }
    fn parameter_derivative(
        &self,
        y: &DVector<f64>,
        _l: [f64; 2],
        which: usize,
        out: &mut DVector<f64>,
    ) {
        out[0] = if which == 0 { 1.0 } else { y[0] };
    }
}

fn opts() -> Options {
    Options {
        max_step: 0.05,
        ..Options::default()
    }
}

/// analytic: the Brusselator's Hopf curve B = 1 + A², ω = A, traced over A ∈ [0.5, 3]
/// from an approximate start, to 1e-9 at every point, and both range ends reached.
#[test]
fn analytic_brusselator_hopf_curve() {
    let a = 1.5;
    let y = DVector::from_column_slice(&[a, 3.2 / a]);
    let bounds = CurveBounds {
        range: (0.5, 3.0),
        first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
    };
    let cv = bifurcation_curve(
        &Brusselator,
        CurveKind::Hopf,
        &y,
        3.2,
        a,
        bounds,
        &opts(),
        &mut || false,
    )
    .unwrap();
    assert_eq!(cv.stops, vec![CurveStop::Bound(0.5), CurveStop::Bound(3.0)]);
    assert!(cv.points.len() > 20);
    for p in &cv.points {
        let (b, a) = (p.lambda[0], p.lambda[1]);
        assert!((b - (1.0 + a * a)).abs() <= 1e-9 * b, "B {b} A {a}");
        assert!((p.frequency.unwrap() - a).abs() <= 1e-9 * a);
        assert!((p.y[0] - a).abs() <= 1e-9 && (p.y[1] - b / a).abs() <= 1e-9);
    }
    // λ2 increases monotonically along this curve
    assert!(
        cv.points
            .windows(2)
            .all(|w| w[1].lambda[1] > w[0].lambda[1])
    );
    assert_eq!(cv.points.first().unwrap().lambda[1], 0.5);
    assert_eq!(cv.points.last().unwrap().lambda[1], 3.0);
    // the Brusselator's Hopf is supercritical along the whole curve: no Bautin point
    assert!(cv.codim2.is_empty());
    assert!(cv.points.iter().all(|p| p.lyapunov.unwrap() < 0.0));
}

/// analytic: the cusp's fold curve 27 λ1² = 4 λ2³ through the cusp, from the fold at
/// λ2 = 3 (x = 1, λ1 = −2), over λ2 ∈ [−1, 3]... a fold curve turns at the cusp in λ2 and
/// returns: both halves are traced, each point on the closed form to 1e-10.
#[test]
fn analytic_cusp_fold_curve() {
    let y = DVector::from_element(1, 1.02);
    let bounds = CurveBounds {
        range: (-1.0, 3.0),
        first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
    };
    let cv = bifurcation_curve(
        &Cusp,
        CurveKind::Fold,
        &y,
        -2.0,
        3.0,
        bounds,
        &opts(),
        &mut || false,
    )
    .unwrap();
    assert_eq!(cv.stops, vec![CurveStop::Bound(3.0), CurveStop::Bound(3.0)]);
    for p in &cv.points {
        let (l1, l2, x) = (p.lambda[0], p.lambda[1], p.y[0]);
        assert!((3.0 * x * x - l2).abs() <= 1e-10, "{x} {l2}");
        assert!((l1 + 2.0 * x.powi(3)).abs() <= 1e-10);
        assert!((27.0 * l1 * l1 - 4.0 * l2.powi(3)).abs() <= 1e-9 * (1.0 + l2.powi(3)));
    }
    // it passes through the cusp (x from 1 down to −1)
    let xs: Vec<f64> = cv.points.iter().map(|p| p.y[0]).collect();
    assert!(xs.iter().any(|&x| x > 0.99) && xs.iter().any(|&x| x < -0.99));
    assert!(cv.points.iter().all(|p| p.lambda[1] >= -1e-12));
}

/// hostile input: a fold asked where there is none, a Hopf where there is no complex pair,
/// reversed and empty ranges, a start outside the range: typed errors.
#[test]
fn hostile_input_typed_errors() {
    let b = CurveBounds {
        range: (0.5, 3.0),
        first_bounds: (f64::NEG_INFINITY, f64::INFINITY),
    };
    let o = opts();
    let y = DVector::from_column_slice(&[1.5, 3.2 / 1.5]);
    for range in [(3.0, 0.5), (1.0, 1.0), (f64::NAN, 1.0)] {
        let r = bifurcation_curve(
            &Brusselator,
            CurveKind::Hopf,
            &y,
            3.2,
            1.5,
            CurveBounds { range, ..b },
            &o,
            &mut || false,
        );
        assert!(
            matches!(r, Err(ContinuationError::InvalidOption { .. })),
            "{r:?}"
        );
    }
    let r = bifurcation_curve(
        &Brusselator,
        CurveKind::Hopf,
        &y,
        3.2,
        5.0,
        b,
        &o,
        &mut || false,
    );
    assert!(matches!(r, Err(ContinuationError::InvalidOption { .. })));
    // x' = λ1 + λ2 x − x³ at λ2 = −1 has no fold and, being one-dimensional, no Hopf point
    let y1 = DVector::from_element(1, 0.3);
    let bc = CurveBounds {
        range: (-2.0, 0.0),
        ..b
    };
    let r = bifurcation_curve(&Cusp, CurveKind::Fold, &y1, 0.0, -1.0, bc, &o, &mut || {
        false
    });
    assert!(
        matches!(r, Err(ContinuationError::LocationFailed { .. })),
        "{r:?}"
    );
    let r = bifurcation_curve(&Cusp, CurveKind::Hopf, &y1, 0.0, -1.0, bc, &o, &mut || {
        false
    });
    assert!(
        matches!(r, Err(ContinuationError::NoComplexPair { .. })),
        "{r:?}"
    );
    // cancellation
    let mut calls = 0;
    let r = bifurcation_curve(
        &Brusselator,
        CurveKind::Hopf,
        &y,
        3.2,
        1.5,
        b,
        &o,
        &mut || {
            calls += 1;
            calls > 3
        },
    );
    assert!(matches!(r, Err(ContinuationError::Cancelled)));
}

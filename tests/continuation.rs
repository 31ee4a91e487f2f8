//! The continuation engine (issue 13, first part) on classic test problems with exact or
//! published values: analytic tests (exact answers), one literature test (AUTO-07p's `ab` demo)
//! and hostile input.
mod systems;

use abbsim::AbbError;
use abbsim::core::continuation::{
    Branch, ContinuationError, CycleOptions, Options, SpecialKind, SpecialPoint, StopReason,
    continuation, continue_one_way, find_cycle, locate_between, locate_hopf, lyapunov_coefficient,
    switch_branch,
};
use nalgebra::DVector;
use systems::*;

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

fn never() -> impl FnMut() -> bool {
    || false
}

fn kinds(br: &Branch) -> Vec<SpecialKind> {
    br.special_points.iter().map(|s| s.kind).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn only(br: &Branch, kind: SpecialKind) -> Vec<&SpecialPoint> {
    br.special_points
        .iter()
        .filter(|s| s.kind == kind)
        .collect()
}

// ---------------------------------------------------------------------------------------------
// analytic
// ---------------------------------------------------------------------------------------------

/// analytic: x' = λ − x² has its only fold at λ = 0, x = 0; x = +√λ is stable, −√λ unstable;
/// both ends of the branch lie on the bound λ = 2.
#[test]
fn analytic_fold_of_lambda_minus_x_squared() {
    let br = continuation(
        &Fold,
        &v(&[1.1]),
        1.0,
        (-1.0, 2.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap();
    assert_eq!(kinds(&br), vec![SpecialKind::Fold]);
    let f = &br.special_points[0];
    assert!(f.located);
    assert!(f.lambda.abs() <= 1e-10, "fold at {}", f.lambda);
    assert!(f.y[0].abs() <= 1e-5, "x at the fold {}", f.y[0]);
    // the tangent at the fold is vertical
    assert!(f.tangent[1].abs() < 1e-5);
    assert_eq!(
        br.stops,
        vec![
            StopReason::ParameterBound(2.0),
            StopReason::ParameterBound(2.0)
        ]
    );
    for p in &br.points {
        assert!((p.lambda - p.y[0] * p.y[0]).abs() < 1e-12);
        if p.y[0].abs() > 1e-6 {
            assert_eq!(p.stable, p.y[0] > 0.0, "stability at x = {}", p.y[0]);
        }
    }
    // the start was corrected from 1.1 to 1
    assert!((br.points[br.start].y[0] - 1.0).abs() < 1e-12);
    let (first, last) = (&br.points[0], br.points.last().unwrap());
    assert_eq!((first.lambda, last.lambda), (2.0, 2.0));
    assert!((first.y[0] + 2f64.sqrt()).abs() < 1e-12);
    assert!((last.y[0] - 2f64.sqrt()).abs() < 1e-12);
}

/// analytic: x² + λ² = 1 is a closed branch; the engine goes round once, finds both folds
/// (λ = ±1) and stops as closed.
#[test]
fn analytic_closed_branch_has_two_folds() {
    let br = continuation(
        &Circle,
        &v(&[1.0]),
        0.0,
        (-2.0, 2.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap();
    assert!(br.closed(), "stops {:?}", br.stops);
    let folds = only(&br, SpecialKind::Fold);
    assert_eq!(folds.len(), 2, "{:?}", kinds(&br));
    let mut l: Vec<f64> = folds.iter().map(|f| f.lambda).collect();
    l.sort_by(f64::total_cmp);
    assert!(rel(l[0], -1.0) <= 1e-10 && rel(l[1], 1.0) <= 1e-10, "{l:?}");
    assert!(only(&br, SpecialKind::BranchPoint).is_empty());
}

fn hopf_of(br: &Branch) -> &SpecialPoint {
    let h = only(br, SpecialKind::Hopf);
    assert_eq!(h.len(), 1, "special points {:?}", kinds(br));
    h[0]
}

/// analytic: the Hopf normal form with β = λ − 0.7: Hopf at λ = 0.7, frequency ω and, with the
/// module's normalisation (⟨q, q⟩ = ⟨p, q⟩ = 1), ℓ1 = 2σ/ω; both signs of σ.
#[test]
fn analytic_hopf_normal_form_lyapunov_both_signs() {
    for (sigma, omega) in [(-1.0, 2.0), (1.0, 2.0), (0.3, 0.5), (-2.5, 3.0)] {
        let sys = HopfNormalForm {
            sigma,
            omega,
            lambda_h: 0.7,
        };
        let br = continuation(
            &sys,
            &v(&[0.0, 0.0]),
            0.0,
            (-1.0, 2.0),
            &Options::default(),
            &mut never(),
        )
        .unwrap();
        let h = hopf_of(&br);
        assert!(h.located);
        assert!(rel(h.lambda, 0.7) <= 1e-10, "{}", h.lambda);
        assert!(rel(h.frequency.unwrap(), omega) <= 1e-10);
        let l1 = h.lyapunov.unwrap();
        assert!(
            rel(l1, 2.0 * sigma / omega) <= 1e-10,
            "σ {sigma} ω {omega}: ℓ1 {l1}"
        );
        // stable before, unstable after
        assert!(br.points.iter().all(|p| p.stable == (p.lambda < 0.7)));
    }
}

/// analytic: the same with the second and third derivatives by the engine's finite differences
/// of the Jacobian (the documented accuracy: about 1e-10 for B, 1e-8 for C).
#[test]
fn analytic_hopf_normal_form_with_finite_difference_derivatives() {
    for sigma in [-1.0, 1.0] {
        let sys = HopfNormalFormFd(HopfNormalForm {
            sigma,
            omega: 2.0,
            lambda_h: 0.7,
        });
        let h = locate_hopf(&sys, &v(&[0.0, 0.0]), 0.6, &Options::default()).unwrap();
        assert!(rel(h.lambda, 0.7) <= 1e-10);
        let l1 = h.lyapunov.unwrap();
        assert!(rel(l1, sigma) <= 1e-8, "ℓ1 {l1} vs {sigma}");
    }
}

/// analytic: the Brusselator's equilibrium (A, B/A) loses stability at B = 1 + A² with ω = A;
/// ℓ1 from the exact (sympy) evaluation of Kuznetsov's formula, cross-checked against the
/// Guckenheimer–Holmes planar formula (scripts/lyapunov_reference.py): −1/2 (A = 1),
/// −1/6 (A = 2): supercritical.
#[test]
fn analytic_brusselator_hopf() {
    for (a, l1_exact) in [(1.0, -0.5), (2.0, -1.0 / 6.0)] {
        let sys = Brusselator { a };
        let b0 = 0.5;
        let br = continuation(
            &sys,
            &v(&[a, b0 / a]),
            b0,
            (0.1, 10.0),
            &Options::default(),
            &mut never(),
        )
        .unwrap();
        let h = hopf_of(&br);
        assert!(rel(h.lambda, 1.0 + a * a) <= 1e-10, "{}", h.lambda);
        assert!(rel(h.frequency.unwrap(), a) <= 1e-10);
        assert!(
            rel(h.lyapunov.unwrap(), l1_exact) <= 1e-8,
            "{:?}",
            h.lyapunov
        );
        for p in &br.points {
            assert!(rel(p.y[0], a) < 1e-12 && rel(p.y[1], p.lambda / a) < 1e-11);
        }
    }
}

/// analytic: Lorenz (σ = 10, b = 8/3) on C+ = (√(b(ρ−1)), √(b(ρ−1)), ρ − 1): Hopf at
/// ρ = σ(σ + b + 3)/(σ − b − 1) = 470/19 with ω² = b(σ + ρ) = 1760/19, subcritical; ℓ1 from
/// the exact evaluation (scripts/lyapunov_reference.py) 2.6551897258367142884e-4.
#[test]
fn analytic_lorenz_hopf_subcritical() {
    let (sigma, b) = (10.0, 8.0 / 3.0);
    let sys = Lorenz { sigma, b };
    let r0: f64 = 2.0;
    let e = (b * (r0 - 1.0)).sqrt();
    let br = continuation(
        &sys,
        &v(&[e, e, r0 - 1.0]),
        r0,
        (1.5, 30.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap();
    let h = hopf_of(&br);
    assert!(rel(h.lambda, 470.0 / 19.0) <= 1e-10, "{}", h.lambda);
    assert!(rel(h.frequency.unwrap(), (1760.0f64 / 19.0).sqrt()) <= 1e-10);
    let l1 = h.lyapunov.unwrap();
    assert!(l1 > 0.0);
    assert!(rel(l1, 2.655_189_725_836_714_3e-4) <= 1e-8, "ℓ1 = {l1:e}");
    assert!(only(&br, SpecialKind::Fold).is_empty());
    assert!(only(&br, SpecialKind::BranchPoint).is_empty());
}

/// analytic: a Hopf point located by Newton on the Hopf system from a single nearby point.
#[test]
fn analytic_locate_hopf_from_a_single_point() {
    let sys = Brusselator { a: 1.0 };
    let h = locate_hopf(&sys, &v(&[1.05, 1.7]), 1.8, &Options::default()).unwrap();
    assert!(rel(h.lambda, 2.0) <= 1e-12);
    assert!(rel(h.frequency, 1.0) <= 1e-12);
    assert!((h.y[0] - 1.0).abs() <= 1e-12 && (h.y[1] - 2.0).abs() <= 1e-12);
    assert!(rel(h.lyapunov.unwrap(), -0.5) <= 1e-8);
    assert!(h.iterations <= 10);
    // the standalone Lyapunov coefficient at the exact point
    let l1 = lyapunov_coefficient(&sys, &v(&[1.0, 2.0]), 2.0, 1.0, 0).unwrap();
    assert!(rel(l1, -0.5) <= 1e-12);
}

/// The `ab` demo's exact special points with p3 = 3: on the equilibria u1 = (1 + p3) u2/p2,
/// p1 = u1 e^(−u2)/(1 − u1); Hopf where the trace vanishes with positive determinant,
/// p2 u1² − (p2 + 1 + p3) u1 + (2 + p3) = 0; folds where dp1/du2 = 0,
/// a u2² − u2 + 1 = 0 with a = (1 + p3)/p2.
fn ab_exact(p2: f64, p3: f64) -> (Vec<f64>, Vec<f64>) {
    let p1_of = |u1: f64, u2: f64| u1 * (-u2).exp() / (1.0 - u1);
    let mut hopf = Vec::new();
    let (qa, qb, qc) = (p2, -(p2 + 1.0 + p3), 2.0 + p3);
    let disc = qb * qb - 4.0 * qa * qc;
    if disc > 0.0 {
        for s in [-1.0, 1.0] {
            let u1 = (-qb + s * disc.sqrt()) / (2.0 * qa);
            let u2 = p2 * u1 / (1.0 + p3);
            let j11 = -1.0 - u1 / (1.0 - u1);
            let j12 = u1;
            let j21 = -p2 * u1 / (1.0 - u1);
            let j22 = -1.0 - p3 + p2 * u1;
            if j11 * j22 - j12 * j21 > 0.0 {
                hopf.push(p1_of(u1, u2));
            }
        }
    }
    let a = (1.0 + p3) / p2;
    let mut folds = Vec::new();
    if 1.0 - 4.0 * a > 0.0 {
        for s in [-1.0, 1.0] {
            let u2 = (1.0 + s * (1.0 - 4.0 * a).sqrt()) / (2.0 * a);
            folds.push(p1_of(a * u2, u2));
        }
    }
    (hopf, folds)
}

/// literature: AUTO-07p demo `ab` (doc/auto.tex, section "ab : A Programmed Demo"; the reference
/// run python/auto/test_data/tutorial.log of github.com/auto-07p/auto-07p, commit 44cc1c4), the
/// equilibrium families in p1 ∈ [0, 0.25] from u = 0 at p1 = 0 with p3 = 3 and p2 = 14 … 18.
/// AUTO locates special points to its tolerance EPSS = 1e-5 (c.ab.2) and prints 6 significant
/// digits, so its values are compared at 1e-5 relative (its second Hopf points for p2 = 17 and
/// 18 are 7e-6 and 9e-6 below the exact ones; ours agree with the exact values to 1e-15); the
/// exact values (see `ab_exact`) at 1e-10. The special points come in AUTO's order along the
/// branch.
#[test]
fn literature_auto_ab_demo() {
    use SpecialKind::{Fold, Hopf};
    // (p2, AUTO's special points along the branch: type and PAR(1))
    let auto: [(f64, &[(SpecialKind, f64)]); 5] = [
        (14.0, &[(Hopf, 1.65042e-1)]),
        (15.0, &[(Hopf, 1.46882e-1)]),
        (16.0, &[(Hopf, 1.32538e-1)]),
        (
            17.0,
            &[
                (Hopf, 1.20866e-1),
                (Fold, 1.21901e-1),
                (Fold, 1.17015e-1),
                (Hopf, 2.17079e-1),
            ],
        ),
        (
            18.0,
            &[
                (Hopf, 1.11153e-1),
                (Fold, 1.11565e-1),
                (Fold, 9.95741e-2),
                (Hopf, 1.83833e-1),
            ],
        ),
    ];
    let opts = Options {
        max_step: 0.05,
        ..Options::default()
    };
    for (p2, expected) in auto {
        let sys = Ab { p2, p3: 3.0 };
        let br =
            continuation(&sys, &v(&[0.0, 0.0]), 0.0, (0.0, 0.25), &opts, &mut never()).unwrap();
        let got: Vec<(SpecialKind, f64)> = br
            .special_points
            .iter()
            .map(|s| (s.kind, s.lambda))
            .collect();
        assert_eq!(
            got.iter().map(|g| g.0).collect::<Vec<_>>(),
            expected.iter().map(|e| e.0).collect::<Vec<_>>(),
            "p2 = {p2}: {got:?}"
        );
        let (hopf, folds) = ab_exact(p2, 3.0);
        for ((kind, l), (_, l_auto)) in got.iter().zip(expected) {
            assert!(
                rel(*l, *l_auto) <= 1e-5,
                "p2 = {p2}: {kind:?} {l} vs AUTO {l_auto}"
            );
            let exact = match kind {
                Hopf => &hopf,
                _ => &folds,
            };
            let best = exact
                .iter()
                .map(|e| rel(*l, *e))
                .fold(f64::INFINITY, f64::min);
            assert!(best <= 1e-10, "p2 = {p2}: {kind:?} {l}, exact {exact:?}");
        }
        for s in &br.special_points {
            assert!(s.located);
            if s.kind == Hopf {
                assert!(s.frequency.unwrap() > 0.0 && s.lyapunov.unwrap().is_finite());
            }
        }
    }
}

/// analytic: the `ab` demo's first Hopf point for p2 = 14 with the engine's finite-difference
/// second and third derivatives (only the Jacobian is analytic): ω and ℓ1 against the 30-digit
/// evaluation of scripts/lyapunov_reference.py (ω = 1.02475637540529624785,
/// ℓ1 = 1.55238016019734185121: subcritical).
#[test]
fn analytic_ab_lyapunov_with_finite_differences() {
    let sys = Ab { p2: 14.0, p3: 3.0 };
    let (hopf, _) = ab_exact(14.0, 3.0);
    let h = locate_between(
        &sys,
        SpecialKind::Hopf,
        (&v(&[0.39, 1.36]), 0.16),
        (&v(&[0.42, 1.47]), 0.17),
        &Options::default(),
    )
    .unwrap();
    assert!(
        rel(h.lambda, hopf[0]) <= 1e-12,
        "{} vs {}",
        h.lambda,
        hopf[0]
    );
    assert!(rel(h.frequency.unwrap(), 1.024_756_375_405_296_2) <= 1e-10);
    let l1 = h.lyapunov.unwrap();
    assert!(rel(l1, 1.552_380_160_197_342) <= 1e-7, "ℓ1 = {l1}");
}

/// analytic: the pitchfork x' = (λ − 1)x − x³, y' = −2y + x²: branch point at λ = 1 on the
/// trivial branch, which loses stability there; branch switching follows x² = λ − 1,
/// y = x²/2 both ways (x > 0 and x < 0), stable, each to the bound λ = 2.
#[test]
fn analytic_pitchfork_branch_switching() {
    let range = (0.0, 2.0);
    let opts = Options::default();
    let br = continuation(&Pitchfork, &v(&[0.0, 0.0]), 0.2, range, &opts, &mut never()).unwrap();
    assert_eq!(kinds(&br), vec![SpecialKind::BranchPoint]);
    let bp = &br.special_points[0];
    assert!(
        bp.located && (bp.lambda - 1.0).abs() <= 1e-10,
        "{}",
        bp.lambda
    );
    assert!(br.points.iter().all(|p| p.y.amax() < 1e-14));
    assert!(
        br.points
            .iter()
            .all(|p| p.stable == (p.lambda < 1.0) || (p.lambda - 1.0).abs() < 1e-9)
    );

    let other = switch_branch(&Pitchfork, bp, range, &opts, &mut never()).unwrap();
    assert_eq!(other.stops.len(), 2);
    assert!(other.points.len() > 20);
    let (mut pos, mut neg) = (0, 0);
    for p in &other.points {
        let x = p.y[0];
        assert!(
            (x * x - (p.lambda - 1.0)).abs() < 1e-10,
            "λ {} x {x}",
            p.lambda
        );
        assert!((p.y[1] - x * x / 2.0).abs() < 1e-10);
        if x.abs() > 1e-6 {
            assert!(p.stable);
            if x > 0.0 { pos += 1 } else { neg += 1 }
        }
    }
    assert!(pos > 5 && neg > 5, "both halves: {pos} {neg}");
    for s in &other.stops {
        assert_eq!(*s, StopReason::ParameterBound(2.0));
    }
    // no spurious special point on the new branch (its start, the branch point, is not re-detected)
    assert!(other.special_points.is_empty(), "{:?}", kinds(&other));
}

/// analytic: a system with a structurally zero eigenvalue (a circle of equilibria). Declared,
/// it fires nothing: the fold of z' = λ − z² at λ = 0 and the Hopf point at λ = 1 on both halves
/// (ℓ1 = 2σ/ω) are the only special points, and the neutral direction does not count as
/// unstable. Undeclared zeros that are not there are refused.
#[test]
fn analytic_structural_zero_does_not_fire() {
    let (sigma, omega) = (-1.0, 2.0);
    let sys = StructuralToy { sigma, omega };
    let s = 0.5f64.sqrt();
    let y0 = v(&[0.6, 0.8, 0.0, 0.0, s]);
    let opts = Options {
        structural_zeros: 1,
        ..Options::default()
    };
    let br = continuation(&sys, &y0, 0.5, (-1.0, 2.0), &opts, &mut never()).unwrap();
    assert_eq!(
        kinds(&br),
        vec![SpecialKind::Hopf, SpecialKind::Fold, SpecialKind::Hopf],
        "{:?}",
        br.special_points
    );
    for sp in &br.special_points {
        assert!(sp.located);
        match sp.kind {
            SpecialKind::Fold => assert!(sp.lambda.abs() <= 1e-10),
            _ => {
                assert!(rel(sp.lambda, 1.0) <= 1e-10);
                assert!(rel(sp.frequency.unwrap(), omega) <= 1e-10);
                assert!(rel(sp.lyapunov.unwrap(), 2.0 * sigma / omega) <= 1e-8);
            }
        }
        // the phase condition kept the member of the family
        assert!((sp.y[0] - 0.6).abs() < 1e-9 && (sp.y[1] - 0.8).abs() < 1e-9);
    }
    for p in &br.points {
        // exactly one eigenvalue is the structural zero
        let zeros = p.eigenvalues.iter().filter(|e| e.norm() < 1e-9).count();
        let z = p.y[4];
        if z.abs() > 1e-6 && (p.lambda - 1.0).abs() > 1e-6 {
            assert_eq!(zeros, 1, "λ {}: {:?}", p.lambda, p.eigenvalues);
            assert_eq!(p.stable, z > 0.0 && p.lambda < 1.0, "λ {} z {z}", p.lambda);
        }
        assert!((p.y[0] - 0.6).abs() < 1e-9 && (p.y[1] - 0.8).abs() < 1e-9);
    }
    // declaring a zero that the Jacobian does not have is a typed error
    let nf = HopfNormalForm {
        sigma: -1.0,
        omega: 1.0,
        lambda_h: 0.0,
    };
    let err =
        continuation(&nf, &v(&[0.0, 0.0]), -0.5, (-1.0, 1.0), &opts, &mut never()).unwrap_err();
    assert!(
        matches!(
            err,
            ContinuationError::StructuralZeros {
                declared: 1,
                found: 0,
                ..
            }
        ),
        "{err}"
    );
}

/// analytic: a 40-dimensional system (the Brusselator mixed with 38 slaved stable variables by
/// an orthogonal change of coordinates, finite-difference second and third derivatives): the
/// same Hopf point B = 2, ω = 1, ℓ1 = −1/2, and the equilibrium Q (1, B, 0, …) all along.
#[test]
fn analytic_hopf_in_forty_dimensions() {
    let sys = MixedBrusselator::new(40);
    let br = continuation(
        &sys,
        &sys.equilibrium(1.0),
        1.0,
        (0.5, 3.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap();
    let h = hopf_of(&br);
    assert!(rel(h.lambda, 2.0) <= 1e-10, "{}", h.lambda);
    assert!(rel(h.frequency.unwrap(), 1.0) <= 1e-10);
    assert!(rel(h.lyapunov.unwrap(), -0.5) <= 1e-7, "{:?}", h.lyapunov);
    assert!(br.special_points.len() == 1);
    for p in &br.points {
        assert!((&p.y - sys.equilibrium(p.lambda)).amax() < 1e-12);
        assert_eq!(p.eigenvalues.len(), 40);
        assert_eq!(p.stable, p.lambda < 2.0);
    }
}

/// analytic: a special point located from a bracketing pair of solutions; a pair that does not
/// bracket one is a typed error.
#[test]
fn analytic_locate_between_a_bracketing_pair() {
    let sys = Brusselator { a: 1.0 };
    let o = Options::default();
    let h = locate_between(
        &sys,
        SpecialKind::Hopf,
        (&v(&[1.0, 1.9]), 1.9),
        (&v(&[1.0, 2.1]), 2.1),
        &o,
    )
    .unwrap();
    assert!(h.located && rel(h.lambda, 2.0) <= 1e-12);
    assert!(rel(h.lyapunov.unwrap(), -0.5) <= 1e-8);
    let f = locate_between(
        &Fold,
        SpecialKind::Fold,
        (&v(&[0.3]), 0.09),
        (&v(&[-0.2]), 0.04),
        &o,
    )
    .unwrap();
    assert!(f.located && f.lambda.abs() <= 1e-10);
    let e = locate_between(
        &sys,
        SpecialKind::Hopf,
        (&v(&[1.0, 1.5]), 1.5),
        (&v(&[1.0, 1.8]), 1.8),
        &o,
    )
    .unwrap_err();
    assert!(
        matches!(e, ContinuationError::NotBracketed { kind: "hopf", .. }),
        "{e}"
    );
}

/// analytic: one direction only, the point count cap, the rejected-step and Newton counters.
#[test]
fn analytic_one_way_and_max_points() {
    let opts = Options {
        max_points: 7,
        ..Options::default()
    };
    let br = continue_one_way(
        &Fold,
        &v(&[1.0]),
        1.0,
        (-1.0, 2.0),
        -1.0,
        &opts,
        &mut never(),
    )
    .unwrap();
    assert_eq!(br.points.len(), 7);
    assert_eq!(br.stops, vec![StopReason::MaxPoints]);
    assert!(br.points.windows(2).all(|w| w[1].lambda < w[0].lambda));
    assert!(br.newton_iterations >= 6);
}

/// cross-method: the van der Pol limit cycle's period by multiple shooting (4 × 500 RK4 steps)
/// against scipy's DOP853 (rtol 1e-13, atol 1e-14, the time between successive downward
/// crossings of y = 0 after a transient of 200; spread between periods < 1e-13): μ = 0.5:
/// 6.38067580177363, μ = 1: 6.66328685932313, μ = 2: 7.62987447967478. The cycle is stable:
/// one Floquet multiplier 1, the other equal by Liouville's formula to exp(∫₀ᵀ tr F_y dt), which
/// scipy integrates along the same cycle (same settings): 0.03917692025927196,
/// 8.59695063603936e-4, 1.2738493044401943e-8 (compared at 1e-7 relative plus 1e-12 absolute:
/// the small multiplier of a monodromy matrix with entries of order one carries an absolute
/// rounding error of about 1e-15).
#[test]
fn cross_method_van_der_pol_period() {
    // period guesses 5–6 % off (the Newton basin of the relaxation cycle μ = 2 is about ±5 %)
    for (mu, t_guess, t_ref, mult) in [
        (0.5, 6.0, 6.380_675_801_773_63, 0.039_176_920_259_271_96),
        (1.0, 6.3, 6.663_286_859_323_13, 8.596_950_636_039_36e-4),
        (2.0, 7.25, 7.629_874_479_674_78, 1.273_849_304_440_194_3e-8),
    ] {
        let c = find_cycle(
            &VanDerPol { mu },
            &v(&[2.0, 0.0]),
            t_guess,
            0.0,
            &CycleOptions::default(),
        )
        .unwrap();
        assert!(
            rel(c.period, t_ref) <= 1e-8,
            "μ {mu}: T {} vs {t_ref}",
            c.period
        );
        assert!((c.floquet[0] - 1.0).norm() <= 1e-8, "{:?}", c.floquet);
        assert!(c.stable && c.floquet[1].im == 0.0);
        let m2 = c.floquet[1].re;
        assert!(
            (m2 - mult).abs() <= 1e-7 * mult + 1e-12,
            "μ {mu}: multiplier {m2:e} vs {mult:e}"
        );
    }
}

/// analytic: the supercritical Hopf normal form (σ = −1, ω = 2) at β = 0.04 has the circular
/// cycle r = √(−β/σ) = 0.2 with period 2π/ω; with σ = +1 the cycle exists for β < 0 and is
/// unstable.
#[test]
fn analytic_normal_form_cycle() {
    for (sigma, beta) in [(-1.0, 0.04), (1.0, -0.04)] {
        let sys = HopfNormalForm {
            sigma,
            omega: 2.0,
            lambda_h: 0.0,
        };
        let c = find_cycle(&sys, &v(&[0.19, 0.0]), 3.0, beta, &CycleOptions::default()).unwrap();
        assert!(rel(c.period, std::f64::consts::PI) <= 1e-10, "{}", c.period);
        for s in &c.states {
            assert!((s.norm() - 0.2).abs() <= 1e-10, "{}", s.norm());
        }
        assert_eq!(c.stable, sigma < 0.0);
        // non-trivial multiplier exp(−2βT) (σ < 0) or exp(+2|β|T): radial rate −2β
        let expected = (-2.0 * beta * std::f64::consts::PI).exp();
        assert!(
            rel(
                c.floquet
                    .iter()
                    .map(|m| m.norm())
                    .find(|m| (m - 1.0).abs() > 1e-6)
                    .unwrap_or(1.0),
                expected
            ) <= 1e-8
        );
    }
}

// ---------------------------------------------------------------------------------------------
// hostile input
// ---------------------------------------------------------------------------------------------

fn option_name(e: &ContinuationError) -> &'static str {
    match e {
        ContinuationError::InvalidOption { name, .. } => name,
        other => panic!("expected InvalidOption, got {other}"),
    }
}

/// hostile: empty, reversed and non-finite ranges; a start outside the range, non-finite or of
/// the wrong length; bad options — each an `InvalidOption` naming the argument.
#[test]
fn hostile_ranges_starts_and_options() {
    let o = Options::default();
    let run = |y: &[f64], l: f64, r: (f64, f64), o: &Options| {
        continuation(&Fold, &v(y), l, r, o, &mut never()).unwrap_err()
    };
    assert_eq!(option_name(&run(&[1.0], 1.0, (1.0, 1.0), &o)), "range");
    assert_eq!(option_name(&run(&[1.0], 1.0, (2.0, -1.0), &o)), "range");
    assert_eq!(option_name(&run(&[1.0], 1.0, (f64::NAN, 2.0), &o)), "range");
    assert_eq!(
        option_name(&run(&[1.0], 1.0, (0.0, f64::INFINITY), &o)),
        "range"
    );
    assert_eq!(option_name(&run(&[1.0], 3.0, (0.0, 2.0), &o)), "lambda0");
    assert_eq!(
        option_name(&run(&[1.0], f64::NAN, (0.0, 2.0), &o)),
        "lambda0"
    );
    assert_eq!(option_name(&run(&[f64::NAN], 1.0, (0.0, 2.0), &o)), "y0");
    assert_eq!(option_name(&run(&[1.0, 2.0], 1.0, (0.0, 2.0), &o)), "y0");
    for (bad, name) in [
        (
            Options {
                step: 0.0,
                ..o.clone()
            },
            "step",
        ),
        (
            Options {
                step: f64::NAN,
                ..o.clone()
            },
            "step",
        ),
        (
            Options {
                min_step: 0.5,
                ..o.clone()
            },
            "step",
        ),
        (
            Options {
                max_points: 1,
                ..o.clone()
            },
            "max_points",
        ),
        (
            Options {
                grow: 0.5,
                ..o.clone()
            },
            "grow",
        ),
        (
            Options {
                structural_zeros: 1,
                ..o.clone()
            },
            "structural_zeros",
        ),
    ] {
        assert_eq!(option_name(&run(&[1.0], 1.0, (0.0, 2.0), &bad)), name);
    }
    let e =
        continue_one_way(&Fold, &v(&[1.0]), 1.0, (0.0, 2.0), 0.0, &o, &mut never()).unwrap_err();
    assert_eq!(option_name(&e), "direction");
    // and the conversion into the crate's error
    let abb: AbbError = run(&[1.0], 1.0, (2.0, -1.0), &o).into();
    assert!(matches!(abb, AbbError::InvalidOption { ref name, .. } if name == "range"));
}

/// hostile: a start that is not a solution — there is none at λ = −1 for x' = λ − x².
#[test]
fn hostile_start_without_solution() {
    let e = continuation(
        &Fold,
        &v(&[0.5]),
        -1.0,
        (-2.0, 2.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ContinuationError::StartNotSolution { lambda, .. } if lambda == -1.0),
        "{e}"
    );
    let abb: AbbError = e.into();
    assert!(matches!(abb, AbbError::InvalidOption { .. }));
}

/// x' = −x − 2y, y' = 2x − y, independent of λ.
struct Damped;

impl abbsim::core::continuation::System for Damped {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
        out[0] = -y[0] - 2.0 * y[1];
        out[1] = 2.0 * y[0] - y[1];
    }
    fn jacobian(&self, _y: &DVector<f64>, _l: f64, out: &mut nalgebra::DMatrix<f64>) {
        out.copy_from_slice(&[-1.0, 2.0, -2.0, -1.0]);
    }
    fn parameter_derivative(&self, _y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
        out.fill(0.0);
    }
}

/// hostile: a Hopf location at a start with only real eigenvalues, and at a start whose complex
/// pair leads nowhere.
#[test]
fn hostile_hopf_at_non_hopf_start() {
    let o = Options::default();
    let e = locate_hopf(&Fold, &v(&[1.0]), 1.0, &o).unwrap_err();
    assert!(matches!(e, ContinuationError::NoComplexPair { .. }), "{e}");
    // ab at p1 = 0: eigenvalues −1 and −4
    let e = locate_hopf(&Ab { p2: 14.0, p3: 3.0 }, &v(&[0.0, 0.0]), 0.0, &o).unwrap_err();
    assert!(matches!(e, ContinuationError::NoComplexPair { .. }), "{e}");
    // a damped rotation that does not depend on λ: a complex pair that never crosses
    let e = locate_hopf(&Damped, &v(&[0.0, 0.0]), 0.0, &o).unwrap_err();
    assert!(
        matches!(
            e,
            ContinuationError::LocationFailed { what: "hopf", .. }
                | ContinuationError::NotHopf { .. }
        ),
        "{e}"
    );
    // ω must be positive for the standalone ℓ1
    let e =
        lyapunov_coefficient(&Brusselator { a: 1.0 }, &v(&[1.0, 2.0]), 2.0, -1.0, 0).unwrap_err();
    assert_eq!(option_name(&e), "omega");
}

/// hostile: a system returning NaN everywhere (typed error at the start) and beyond y > 2
/// (steps there are rejected and halved until the failure cap): the direction ends with a
/// `Failed` stop holding the error and its numbers, and the branch keeps the points computed
/// before it (issue 25 item 20: a branch that fails part way is not dropped).
#[test]
fn hostile_non_finite_system() {
    let o = Options::default();
    let e = continuation(
        &NanAbove { always: true },
        &v(&[1.0]),
        1.0,
        (0.0, 3.0),
        &o,
        &mut never(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ContinuationError::NonFinite {
                what: "residual",
                ..
            }
        ),
        "{e}"
    );
    let br = continue_one_way(
        &NanAbove { always: false },
        &v(&[1.0]),
        1.0,
        (0.0, 3.0),
        1.0,
        &o,
        &mut never(),
    )
    .expect("the part before the failure");
    assert_eq!(br.stops.len(), 1);
    assert!(
        matches!(
            &br.stops[0],
            StopReason::Failed(
                ContinuationError::StepTooSmall { lambda, .. }
                    | ContinuationError::TooManyFailures { lambda, .. }
            ) if (lambda - 2.0).abs() < 1e-3
        ),
        "{:?}",
        br.stops
    );
    assert_eq!(br.stops[0].name(), "no_convergence");
    assert!(br.failure().is_some());
    // the computed part: from the start up to the last good point below y = 2, all solutions
    let last = br.points.last().expect("points");
    assert!(br.points.len() > 10 && (last.lambda - 2.0).abs() < 1e-3 && last.lambda <= 2.0);
    assert!(br.points.iter().all(|p| (p.lambda - p.y[0]).abs() < 1e-10));
    // both ways: the backward direction reaches λ = 0 normally
    let br = continuation(
        &NanAbove { always: false },
        &v(&[1.0]),
        1.0,
        (0.0, 3.0),
        &o,
        &mut never(),
    )
    .expect("the part before the failure");
    assert_eq!(br.stops[0], StopReason::ParameterBound(0.0));
    assert_eq!(br.stops[1].name(), "no_convergence");
    assert_eq!(br.points[0].lambda, 0.0);
}

/// The engine lands on an end of the range where the system is not defined beyond it
/// (issue 25 item 6): x' = √λ − x is NaN for λ < 0, the branch x = √λ followed down to λ = 0
/// ends exactly there (the bound reached from the predictor when the corrector beyond it
/// fails), instead of halving its step towards 0 until the step is too small.
#[test]
fn analytic_bound_where_the_system_ends() {
    struct Root;
    impl abbsim::core::continuation::System for Root {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
            out[0] = l.sqrt() - y[0];
        }
        fn jacobian(&self, _y: &DVector<f64>, _l: f64, out: &mut nalgebra::DMatrix<f64>) {
            out[(0, 0)] = -1.0;
        }
        fn parameter_derivative(&self, _y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
            // one-sided at the end of the domain, as the balancer's derivative there
            out[0] = if l > 0.0 { 0.5 / l.sqrt() } else { 1e8 };
        }
    }
    let br = continuation(
        &Root,
        &v(&[1.0]),
        1.0,
        (0.0, 2.0),
        &Options::default(),
        &mut never(),
    )
    .unwrap();
    assert_eq!(
        br.stops,
        vec![
            StopReason::ParameterBound(0.0),
            StopReason::ParameterBound(2.0)
        ]
    );
    let first = &br.points[0];
    assert_eq!(first.lambda, 0.0);
    assert!(first.y[0].abs() < 1e-12, "{}", first.y[0]);
    for p in &br.points {
        assert!((p.y[0] - p.lambda.sqrt()).abs() <= 1e-10);
    }
}

/// hostile: the cancel hook ends the call with `Cancelled` (after the number of steps it allows).
#[test]
fn hostile_cancel() {
    let mut calls = 0;
    let mut cancel = || {
        calls += 1;
        calls > 5
    };
    let e = continuation(
        &Fold,
        &v(&[1.0]),
        1.0,
        (-1.0, 2.0),
        &Options::default(),
        &mut cancel,
    )
    .unwrap_err();
    assert_eq!(e, ContinuationError::Cancelled);
    assert_eq!(AbbError::from(e), AbbError::Cancelled);
    assert_eq!(calls, 6);
}

/// hostile: branch switching at a point that is not a branch point.
#[test]
fn hostile_switch_at_a_fold() {
    let o = Options::default();
    let br = continuation(&Fold, &v(&[1.0]), 1.0, (-1.0, 2.0), &o, &mut never()).unwrap();
    let fold = br.special_points[0].clone();
    let e = switch_branch(&Fold, &fold, (-1.0, 2.0), &o, &mut never()).unwrap_err();
    assert!(matches!(e, ContinuationError::NotBranchPoint { .. }), "{e}");
    let mut fake = fold;
    fake.kind = SpecialKind::BranchPoint;
    let e = switch_branch(&Fold, &fake, (-1.0, 2.0), &o, &mut never()).unwrap_err();
    assert!(matches!(e, ContinuationError::NotBranchPoint { .. }), "{e}");
}

/// hostile: a cycle asked with a non-positive period, bad options, or at an equilibrium.
#[test]
fn hostile_cycle_input() {
    let sys = VanDerPol { mu: 1.0 };
    let o = CycleOptions::default();
    let e = find_cycle(&sys, &v(&[2.0, 0.0]), -1.0, 0.0, &o).unwrap_err();
    assert_eq!(option_name(&e), "period_guess");
    let e = find_cycle(
        &sys,
        &v(&[2.0, 0.0]),
        6.0,
        0.0,
        &CycleOptions {
            segments: 0,
            ..o.clone()
        },
    )
    .unwrap_err();
    assert_eq!(option_name(&e), "cycle options");
    let e = find_cycle(&sys, &v(&[f64::NAN, 0.0]), 6.0, 0.0, &o).unwrap_err();
    assert_eq!(option_name(&e), "y0");
    // the equilibrium of the stable normal form: no cycle to find
    let nf = HopfNormalForm {
        sigma: -1.0,
        omega: 2.0,
        lambda_h: 0.0,
    };
    let e = find_cycle(&nf, &v(&[0.0, 0.0]), 3.0, -0.1, &o).unwrap_err();
    assert!(
        matches!(
            e,
            ContinuationError::LocationFailed { what: "cycle", .. }
                | ContinuationError::CycleCollapsed { .. }
        ),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// issue 25: the error of ℓ1, Hopf points of a family of equilibria, cycle-branch limits
// ---------------------------------------------------------------------------------------------

/// x' = βx − ωy + ρ x r⁴, y' = ωx + βy + ρ y r⁴ (β = λ): a Hopf point at λ = 0 whose cubic
/// coefficient is exactly zero (ℓ1 = 0), with finite-difference derivatives.
struct Quintic;

impl abbsim::core::continuation::System for Quintic {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        let r4 = (y[0] * y[0] + y[1] * y[1]).powi(2);
        out[0] = l * y[0] - 2.0 * y[1] + y[0] * r4;
        out[1] = 2.0 * y[0] + l * y[1] + y[1] * r4;
    }
    fn jacobian(&self, y: &DVector<f64>, l: f64, out: &mut nalgebra::DMatrix<f64>) {
        let (a, b) = (y[0], y[1]);
        let r2 = a * a + b * b;
        out[(0, 0)] = l + r2 * r2 + 4.0 * a * a * r2;
        out[(0, 1)] = -2.0 + 4.0 * a * b * r2;
        out[(1, 0)] = 2.0 + 4.0 * a * b * r2;
        out[(1, 1)] = l + r2 * r2 + 4.0 * b * b * r2;
    }
    fn parameter_derivative(&self, y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
        out.copy_from(y);
    }
}

/// analytic: the error estimate of ℓ1 (issue 25 item 13) covers the actual error of the
/// finite-difference ℓ1: for the normal form with σ = −1, ω = 2 (ℓ1 = 2σ/ω = −1 exactly) the
/// computed ℓ1 lies within its estimate of −1 and the estimate is small (≤ 1e-6); for a Hopf
/// point whose cubic coefficient vanishes (ℓ1 = 0 exactly) the computed value is not resolved
/// (|ℓ1| ≤ 3 e, the rule of the curves), so no sign is claimed for it.
#[test]
fn analytic_lyapunov_error_estimate_covers_the_error() {
    use abbsim::core::continuation::{RESOLVED, lyapunov_with_error};
    let nf = HopfNormalFormFd(HopfNormalForm {
        sigma: -1.0,
        omega: 2.0,
        lambda_h: 0.0,
    });
    let (l1, e) = lyapunov_with_error(&nf, &v(&[0.0, 0.0]), 0.0, 2.0, 0).unwrap();
    assert!((l1 + 1.0).abs() <= e, "l1 {l1} err {e}");
    assert!(e > 0.0 && e <= 1e-6, "{e}");
    // the same value as lyapunov_coefficient
    assert_eq!(
        l1,
        lyapunov_coefficient(&nf, &v(&[0.0, 0.0]), 0.0, 2.0, 0).unwrap()
    );
    // no cubic term: a round-off ℓ1, not resolved
    let (l1, e) = lyapunov_with_error(&Quintic, &v(&[0.0, 0.0]), 0.0, 2.0, 0).unwrap();
    assert!(
        l1.abs() <= RESOLVED * e,
        "l1 {l1:e} err {e:e}: a zero claimed as a sign"
    );
}

/// x' = (λ − s)x − ωy − x r², y' = ωx + (λ − s)y − y r², s' = γ r² (s − s*): the equilibria
/// (0, 0, s) form a family in s (one zero eigenvalue), member s has a supercritical Hopf point
/// at λ = s, and a small cycle near member s drifts along the family at the rate γ r² (s − s*)
/// unless s = s*. So the cycles are born only at λ = s*, s = s*: r² = λ − s*, period 2π/ω, and
/// their multiplier along the family is exp(γ r² T) — 1 + O(r²), unstable for γ > 0, stable for
/// γ < 0 — not a structural 1.
struct DriftFamily {
    gamma: f64,
}

const S_STAR: f64 = 0.4;
const OMEGA_F: f64 = 1.5;

impl abbsim::core::continuation::System for DriftFamily {
    fn dim(&self) -> usize {
        3
    }
    fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
        let (x, w, s) = (y[0], y[1], y[2]);
        let r2 = x * x + w * w;
        out[0] = (l - s) * x - OMEGA_F * w - x * r2;
        out[1] = OMEGA_F * x + (l - s) * w - w * r2;
        out[2] = self.gamma * r2 * (s - S_STAR);
    }
    fn jacobian(&self, y: &DVector<f64>, l: f64, out: &mut nalgebra::DMatrix<f64>) {
        let (x, w, s) = (y[0], y[1], y[2]);
        let r2 = x * x + w * w;
        out[(0, 0)] = l - s - r2 - 2.0 * x * x;
        out[(0, 1)] = -OMEGA_F - 2.0 * x * w;
        out[(0, 2)] = -x;
        out[(1, 0)] = OMEGA_F - 2.0 * x * w;
        out[(1, 1)] = l - s - r2 - 2.0 * w * w;
        out[(1, 2)] = -w;
        out[(2, 0)] = 2.0 * self.gamma * x * (s - S_STAR);
        out[(2, 1)] = 2.0 * self.gamma * w * (s - S_STAR);
        out[(2, 2)] = self.gamma * r2;
    }
    fn parameter_derivative(&self, y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
        out[0] = y[0];
        out[1] = y[1];
        out[2] = 0.0;
    }
}

/// analytic (issue 25 item 3): from the Hopf point of member s0 = s* + 0.3 (where a small cycle
/// drifts), `locate_family_hopf` finds the member s* (to 1e-8), and the cycles continued from
/// there with the family declared as the equilibria's zeros (`equilibrium_zeros = 1`, the
/// cycles' `structural_zeros = 0`) are r² = λ − s*, s = s*, T = 2π/ω, with the multiplier along
/// the family exp(γ r² T) (to 1e-6) deciding stability: unstable for γ = 1, stable for γ = −1.
#[test]
fn analytic_cycles_of_a_family_of_equilibria() {
    use abbsim::core::continuation::{CycleBranchOptions, cycles_from_hopf, locate_family_hopf};
    use std::f64::consts::PI;
    for gamma in [1.0, -1.0] {
        let sys = DriftFamily { gamma };
        let o = Options {
            structural_zeros: 1,
            ..Options::default()
        };
        let s0 = S_STAR + 0.3;
        let start = v(&[0.0, 0.0, s0]);
        // member s0's own Hopf point (a small cycle there drifts along the family)
        let h0 = locate_hopf(&sys, &start, s0 + 1e-3, &o).unwrap();
        assert!((h0.lambda - s0).abs() < 1e-9 && (h0.y[2] - s0).abs() < 1e-9);
        let co = CycleBranchOptions {
            max_points: 12,
            max_step: 0.05,
            equilibrium_zeros: 1,
            ..CycleBranchOptions::default()
        };
        // the member where cycles are born
        let h = locate_family_hopf(&sys, &start, s0 + 1e-3, &o, &mut never()).unwrap();
        assert!((h.lambda - S_STAR).abs() < 1e-8, "{}", h.lambda);
        assert!((h.y[2] - S_STAR).abs() < 1e-8, "{}", h.y[2]);
        assert!((h.frequency - OMEGA_F).abs() < 1e-8);
        let br = cycles_from_hopf(&sys, &h, (0.0, 1.5), &co, &mut never()).unwrap();
        assert!(br.points.len() >= 10);
        for p in &br.points {
            let r2 = p.lambda - S_STAR;
            assert!(r2 > 0.0, "cycles on the supercritical side");
            let t = 2.0 * PI / OMEGA_F;
            assert!((p.period - t).abs() <= 1e-8, "{}", p.period);
            for y in &p.states {
                assert!((y[0] * y[0] + y[1] * y[1] - r2).abs() <= 1e-8 * (1.0 + r2));
                assert!((y[2] - S_STAR).abs() <= 1e-8);
            }
            let along = (gamma * r2 * t).exp();
            assert!(
                p.floquet.iter().any(|m| (m - along).norm() <= 1e-6 * along),
                "{along} not in {:?}",
                p.floquet
            );
            assert_eq!(p.stable, gamma < 0.0, "lambda {}", p.lambda);
        }
    }
}

/// hostile (issue 25 items 1, 4): a cycle branch whose dense shooting system would not fit the
/// memory cap is refused before any work, naming the option with the size; more than
/// MAX_STEPS_PER_PERIOD RK4 steps per period are refused; and the cancel hook is polled inside
/// the integration (before every RK4 step), not only between continuation steps.
#[test]
fn hostile_cycle_branch_limits_and_cancel() {
    use abbsim::core::continuation::{
        CycleBranchOptions, MAX_STEPS_PER_PERIOD, cycle_bytes, cycles_from_orbit,
    };
    let sys = VanDerPol { mu: 1.0 };
    let y0 = v(&[2.0, 0.0]);
    let huge = CycleBranchOptions {
        segments: 1_000_000_000,
        steps_per_segment: 1,
        ..CycleBranchOptions::default()
    };
    let mut calls = 0usize;
    let e = cycles_from_orbit(&sys, &y0, 6.6, 1.0, (0.5, 1.5), &huge, &mut || {
        calls += 1;
        false
    })
    .unwrap_err();
    assert_eq!(calls, 0, "refused before any work");
    match &e {
        ContinuationError::InvalidOption { name, value, .. } => {
            assert_eq!(*name, "segments");
            assert!(value.contains("GB") && value.contains("cap"), "{value}");
        }
        other => panic!("{other}"),
    }
    let (working, stored) = cycle_bytes(2, &huge);
    assert!(working + stored > 1 << 30);
    let many = CycleBranchOptions {
        max_points: 1 << 40,
        ..CycleBranchOptions::default()
    };
    let e = cycles_from_orbit(&sys, &y0, 6.6, 1.0, (0.5, 1.5), &many, &mut never()).unwrap_err();
    assert_eq!(option_name(&e), "max_points");
    let slow = CycleBranchOptions {
        segments: 4,
        steps_per_segment: MAX_STEPS_PER_PERIOD,
        ..CycleBranchOptions::default()
    };
    let e = cycles_from_orbit(&sys, &y0, 6.6, 1.0, (0.5, 1.5), &slow, &mut never()).unwrap_err();
    assert_eq!(option_name(&e), "steps_per_segment");
    // the hook is polled within the first Newton iteration of the start: stopping after 100
    // polls (fewer than the 4 x 150 RK4 steps of one evaluation) cancels the call
    let mut polls = 0usize;
    let e = cycles_from_orbit(
        &sys,
        &y0,
        6.6,
        1.0,
        (0.5, 1.5),
        &CycleBranchOptions::default(),
        &mut || {
            polls += 1;
            polls > 100
        },
    )
    .unwrap_err();
    assert_eq!(e, ContinuationError::Cancelled);
    assert_eq!(polls, 101);
}

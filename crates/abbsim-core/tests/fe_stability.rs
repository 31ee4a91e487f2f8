//! Stability of finite-element rotors (issue 22, "Sizes that FE rotors have"): the general path
//! of the stability engine (state dimension above the small fixed-size paths) on rotors of 20
//! to 100 coordinates.
//!
//! * cross-method: its eigenvalues equal a reference dense solve of the first-order matrix
//!   assembled independently (`linearize_at`: LU solves per column; then the EISPACK QR of
//!   `eigenvalues_of`, and faer after nalgebra's balancing), to 1e-10 of the spectral radius, at 20 and
//!   100 rotor coordinates (state dimensions 44 and 204: both eigenvalue kernels of the
//!   engine); its state matrix equals that assembly;
//! * analytic + cross-method: the built-in rotors as matrices with extra decoupled isotropic
//!   oscillators (so the general path runs) give the verdicts of the small path on the rotor
//!   alone, and the spectrum is the small path's plus the oscillators' analytic roots s ± iω;
//! * the report never carries a non-finite characteristic polynomial;
//! * an oversize request is refused up front, naming its size.

use abbsim_core::linalg::eigen::eigenvalues_of;
use abbsim_core::linearize::linearize_at;
use abbsim_core::model::Node;
use abbsim_core::model::rotors::fe_beam::FeBeam;
use abbsim_core::model::rotors::stationary::StationaryRotor;
use abbsim_core::stability::{
    POLY_MAX_DIM, Problem, abscissa_and_verdict, analyze, check_problem_size, verdict_fast,
};
use abbsim_core::system::System;
use abbsim_core::{AbbError, Param, Params, RotorKind, Verdict};
use nalgebra::Complex;

/// Largest distance from each of `want` to its nearest unused one of `got` (greedy matching).
fn match_err(want: &[Complex<f64>], got: &[Complex<f64>]) -> f64 {
    assert_eq!(want.len(), got.len());
    let mut used = vec![false; got.len()];
    let mut worst = 0.0f64;
    for z in want {
        let (k, d) = got
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, g)| (k, (g - z).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("one left");
        used[k] = true;
        worst = worst.max(d);
    }
    worst
}

fn radius(ev: &[Complex<f64>]) -> f64 {
    ev.iter().fold(0.0f64, |m, z| m.max(z.norm()))
}

/// Cross-method at 20 and 100 rotor coordinates, below, between and above the first
/// criticals: the general path's eigenvalues (the state matrix assembled from its ω-polynomial,
/// M by Cholesky; balanced, then the EISPACK QR at 44 and faer at 204) equal those of the
/// independently assembled state matrix by the EISPACK QR and by faer (after nalgebra's balancing), to 1e-10 of
/// the spectral radius; the verdict is that of the
/// eigenvalues (no polynomial above POLY_MAX_DIM: the Routh–Hurwitz test would be a tie); the
/// assembled matrices agree to 1e-12.
#[test]
fn cross_method_general_path_equals_reference_dense_solve() {
    for dof in [20, 100] {
        let beam = FeBeam::steel_with_dof(dof);
        let model = beam
            .system(2, 5e-3, 100.0)
            .expect("sys")
            .model()
            .expect("model");
        let problem = Problem::new(&model);
        let w0 = problem.omega0();
        let b = problem.balance().expect("balanced");
        let mut q = b.rotor.clone();
        q.extend_from_slice(&b.phi);
        // 12: above the polynomial's speed range (tangents at the speed)
        for ratio in [0.3, 0.9, 1.7, 3.1, 12.0] {
            let omega = ratio * w0;
            let rep = problem.analyze(omega).expect("analyze");
            let lin = linearize_at(&problem.scaled().model, &q, ratio).expect("lin");
            let mine = problem.state_matrix_at(omega).expect("a");
            assert_eq!(mine.nrows(), lin.a.nrows());
            let scale = lin.a.amax();
            let diff = (&mine - &lin.a).amax();
            assert!(
                diff <= 1e-12 * scale,
                "dof {dof} w {ratio}: {diff:e} of {scale:e}"
            );
            let reference: Vec<Complex<f64>> = eigenvalues_of(&lin.a)
                .expect("reference")
                .into_iter()
                .map(|z| z * w0)
                .collect();
            // a second reference: faer after nalgebra's Parlett–Reinsch balancing (without
            // balancing faer's error is ε‖A‖, 6e-9 of the radius here); the engine uses the
            // EISPACK QR or faer, by size, after its own assembly and EISPACK balancing
            let n = lin.a.nrows();
            let mut bal = lin.a.clone();
            nalgebra::linalg::balancing::balance_parlett_reinsch(&mut bal);
            let scaled = |i: usize, j: usize| bal[(i, j)];
            let balanced: Vec<Complex<f64>> = faer::Mat::<f64>::from_fn(n, n, scaled)
                .eigenvalues()
                .expect("faer")
                .into_iter()
                .map(|z| Complex::new(z.re, z.im) * w0)
                .collect();
            let r = radius(&reference);
            for other in [&reference, &balanced] {
                let err = match_err(other, &rep.eigenvalues);
                assert!(
                    err <= 1e-10 * r,
                    "dof {dof} w {ratio}: {err:e} of radius {r:e}"
                );
            }
            let abscissa = reference.iter().fold(f64::NEG_INFINITY, |m, z| m.max(z.re));
            assert!((abscissa - rep.abscissa).abs() <= 1e-10 * r);
            let want = if abscissa > 0.0 {
                Verdict::Unstable
            } else {
                Verdict::Stable
            };
            // the sign is beyond the comparison's tolerance (far from decisive for the
            // eigenvalues alone at DECISIVE_REL: the radius is the FE mesh's highest mode)
            assert!(
                abscissa.abs() > 1e-9 * r,
                "dof {dof} w {ratio}: {abscissa:e} vs {r:e}"
            );
            assert_eq!(rep.verdict, want, "dof {dof} w {ratio}");
            assert_eq!(rep.eigen_verdict, want);
            assert!(rep.char_poly.is_empty() && rep.routh_hurwitz.is_none());
            assert_eq!(
                abscissa_and_verdict(&model.with_omega(omega))
                    .expect("lean")
                    .verdict,
                want
            );
            let fast = problem.verdict_fast(omega).expect("fast");
            assert_eq!(fast.verdict, want);
            assert_eq!(
                fast.abscissa.map(f64::to_bits),
                Some(rep.abscissa.to_bits())
            );
        }
    }
}

/// The report's characteristic polynomial is empty or finite: the old general path formed the
/// degree-2·ndof polynomial of a 100-coordinate FE rotor, whose coefficients overflowed to NaN.
#[test]
fn fe_report_has_no_nan_polynomial() {
    for dof in [20, 100] {
        let model = FeBeam::steel_with_dof(dof)
            .system(2, 5e-3, 400.0)
            .expect("sys")
            .model()
            .expect("model");
        let rep = analyze(&model).expect("analyze");
        assert!(
            rep.char_poly.iter().all(|c| c.is_finite()),
            "dof {dof}: {:?}",
            &rep.char_poly[..3.min(rep.char_poly.len())]
        );
        assert!(
            rep.eigenvalues
                .iter()
                .all(|z| z.re.is_finite() && z.im.is_finite())
        );
    }
}

/// `rotor` with `k` decoupled isotropic oscillators appended (lumped mass `m`, stiffness and
/// stationary damping on x, y), and their undamped frequencies `(2 + j) w`, damping ratio 0.05.
fn with_oscillators(rotor: &StationaryRotor, k: usize, m: f64, w: f64) -> StationaryRotor {
    let n = rotor.ndof();
    let nn = n + 2 * k;
    let grow = |v: &[f64], extra: &dyn Fn(usize) -> f64| {
        let mut out = vec![0.0; nn * nn];
        for i in 0..n {
            out[i * nn..i * nn + n].copy_from_slice(&v[i * n..(i + 1) * n]);
        }
        for j in 0..k {
            for t in [n + 2 * j, n + 2 * j + 1] {
                out[t * nn + t] = extra(j);
            }
        }
        out
    };
    let wj = |j: usize| (2.0 + j as f64) * w;
    let mut coords = rotor.coords.clone();
    let mut nodes = rotor.nodes.clone();
    for j in 0..k {
        coords.push(format!("ox{j}"));
        coords.push(format!("oy{j}"));
        nodes.push(Node {
            name: format!("oscillator {j}"),
            translation: [n + 2 * j, n + 2 * j + 1],
            tilt: None,
        });
    }
    StationaryRotor::new(
        coords,
        grow(&rotor.mass, &|_| m),
        grow(&rotor.stiffness, &|j| m * wj(j) * wj(j)),
        grow(&rotor.damping, &|j| 2.0 * 0.05 * m * wj(j)),
        grow(&rotor.damping_rotating, &|_| 0.0),
        grow(&rotor.gyroscopic, &|_| 0.0),
        nodes,
        rotor.polar_inertia,
    )
    .expect("valid")
}

/// Analytic + cross-method: each built-in rotor (paper's with 1–3 balls, Jeffcott, rigid
/// two-plane) given as matrices with 8 decoupled oscillators (16 more coordinates: state
/// dimension above POLY_MAX_DIM, the general path with faer) has the verdict of the rotor alone
/// on the small path, and its spectrum is the small path's eigenvalues (1e-10 of the radius)
/// plus, per oscillator, the analytic s ± iω, s̄ ± iω with s = (−c ± √(c² − 4mk))/(2m).
#[test]
fn cross_method_verdicts_equal_the_small_path() {
    let mut cases = Vec::new();
    for (w, n) in [
        (0.5, 2),
        (1.0, 2),
        (3.0, 2),
        (2.2, 3),
        (1.7, 1),
        (0.0, 2),
        (4.0, 2),
        // above the ω-polynomial's range of the general path (tangents at the speed)
        (12.0, 2),
        (12.0, 4),
    ] {
        let p = Params::paper()
            .with(Param::OmegaRatio, w)
            .and_then(|p| p.with(Param::NBalls, n as f64))
            .and_then(|p| p.with(Param::PolarInertiaRatio, 0.61))
            .expect("valid");
        cases.push(p);
        cases.push(p.with_rotor(RotorKind::Jeffcott));
    }
    for w in [0.7, 2.0, 4.5] {
        cases.push(Params::rodrigues_2011(0.01, 0.005, 0.004, 0.7, 0.05, w).expect("valid"));
    }
    let mut seen = std::collections::BTreeSet::new();
    for p in cases {
        let tag = format!(
            "{} w {:.2} n {}",
            p.rotor(),
            p.ratios().omega_ratio,
            p.n_balls()
        );
        let sys = System::from_params(&p).expect("system");
        let small_model = sys.model().expect("model");
        let small = analyze(&small_model).expect("small");
        let w0 = p.omega0();
        let m_osc = p.mass_rotor() * 0.3;
        let k = 8;
        let big_sys = System::new(
            with_oscillators(&sys.rotor, k, m_osc, w0),
            sys.balancers.clone(),
            sys.imbalances.clone(),
            sys.omega,
        )
        .expect("system");
        let big_model = big_sys.model().expect("model");
        let dim = 2 * big_model.ndof();
        assert!(dim > POLY_MAX_DIM, "{tag}: {dim}");
        let big = analyze(&big_model).expect("big");
        assert_eq!(big.verdict, small.verdict, "{tag}");
        assert_eq!(big.structural_zeros, small.structural_zeros, "{tag}");
        assert_eq!(
            verdict_fast(&big_model).expect("fast").verdict,
            small.verdict,
            "{tag}"
        );
        assert_eq!(
            abscissa_and_verdict(&big_model).expect("lean").verdict,
            small.verdict,
            "{tag}"
        );
        // the spectrum: the rotor's and the oscillators' analytic roots
        let omega = p.omega();
        let mut want = small.eigenvalues.clone();
        for j in 0..k {
            let wj = (2.0 + j as f64) * w0;
            let (c, kk) = (2.0 * 0.05 * m_osc * wj, m_osc * wj * wj);
            let disc = Complex::new(c * c - 4.0 * m_osc * kk, 0.0).sqrt();
            for s in [(-c + disc) / (2.0 * m_osc), (-c - disc) / (2.0 * m_osc)] {
                for sign in [1.0, -1.0] {
                    want.push(s + Complex::new(0.0, sign * omega));
                }
            }
        }
        let r = radius(&want);
        let err = match_err(&want, &big.eigenvalues);
        assert!(err <= 1e-10 * r, "{tag}: {err:e} of {r:e}");
        seen.insert(small.verdict.name());
    }
    // the cases cover every verdict the small path gives here
    assert!(
        seen.contains("stable") && seen.contains("unstable") && seen.contains("marginal"),
        "{seen:?}"
    );
}

/// An oversize request is refused up front with a typed error naming its size; the FE sizes of
/// the issue (up to 400 rotor coordinates) and the budget's edge pass.
#[test]
fn hostile_oversize_problem_is_refused() {
    for d in [22, 402, 2000] {
        assert!(check_problem_size(d).is_ok(), "{d}");
    }
    match check_problem_size(100_000) {
        Err(AbbError::InvalidOption { name, value, rule }) => {
            assert_eq!(name, "model size");
            assert!(value.contains("100000 coordinates"), "{value}");
            assert!(
                rule.contains("200000 x 200000") && rule.contains("GiB"),
                "{rule}"
            );
        }
        other => panic!("{other:?}"),
    }
}

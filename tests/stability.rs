//! Linear stability of the balanced state (issue 5): analytic, cross-method and literature
//! tests. Everything runs on the paper's baseline (section 5, m = 0.01 kg per ERRATA 1) unless
//! a test says otherwise.
mod common;

use abbsim::core::eom::mass_and_force;
use abbsim::core::equilibrium::{balanced, balanced_state};
use abbsim::core::linearize::linearize;
use abbsim::core::stability::{
    Verdict, analyze, eigenvalues_of, onset_speeds, onset_speeds_with_cancel, verdict_fast,
};
use abbsim::{Model, Param, Params};
use nalgebra::{Complex, DMatrix};

/// (ω1, ω2), rad/s: the first two undamped natural frequencies per whirl pair of the rotor of
/// `p` without balls at rest (from its matrices).
fn natural_frequencies(p: &Params) -> (f64, f64) {
    let w = Model::new(p)
        .natural_frequencies_per_pair()
        .expect("SPD mass");
    (w[0], w.get(1).copied().unwrap_or(w[0]))
}

fn at(w: f64) -> Params {
    Params::paper().with(Param::OmegaRatio, w).expect("valid")
}

fn horner(c: &[f64], z: Complex<f64>) -> Complex<f64> {
    c.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &a| acc * z + a)
}

// ---------------------------------------------------------------------------------------------
// analytic
// ---------------------------------------------------------------------------------------------

/// analytic: ω1, ω2 are the roots of det(K − ω²M) = 0 of the corrected eq. (37) (ERRATA 3);
/// at the baseline (J = MR²/4, L = R) the quartic is ω⁴ − 700·… in units of ω0 with
/// (ω/ω0)² = (7 ∓ √37)/10 · … ; checked as (ω1/ω0)² = (700 − √370000)/(0.005·120000).
#[test]
fn analytic_natural_frequencies_baseline() {
    let p = Params::paper();
    let (w1, w2) = natural_frequencies(&p);
    let w0 = p.omega0();
    let s = 370_000f64.sqrt();
    assert!(((w1 / w0).powi(2) - (700.0 - s) / 600.0).abs() < 1e-13);
    assert!(((w2 / w0).powi(2) - (700.0 + s) / 600.0).abs() < 1e-13);
    // det(K − ω² M) = 0 at both, for a non-paper rotor too
    let q = Params::paper()
        .with(Param::LengthRatio, 2.3)
        .and_then(|q| q.with(Param::InertiaRatio, 0.13))
        .expect("valid");
    let (m, j, l, ei) = (q.mass_rotor(), q.j(), q.length(), q.ei());
    let (k, kc, kr) = (12.0 * ei / l.powi(3), 6.0 * ei / (l * l), 4.0 * ei / l);
    let (a1, a2) = natural_frequencies(&q);
    assert!(a1 < a2);
    for w in [a1, a2] {
        let det = (k - w * w * m) * (kr - w * w * j) - kc * kc;
        assert!(det.abs() < 1e-9 * k * kr, "{det}");
    }
}

/// analytic: the state matrix has the block form [[0, I], [−M⁻¹K, −M⁻¹C]].
#[test]
fn analytic_state_matrix_blocks() {
    let p = at(3.0).nondimensional();
    let q = balanced_state(&Model::new(&p)).expect("exists");
    let lin = linearize(&Model::new(&p), &q).expect("linearizes");
    let d = p.ndof();
    let minv = lin.m.clone().try_inverse().expect("invertible");
    let lower_k = -(&minv * &lin.k);
    let lower_c = -(&minv * &lin.c);
    for i in 0..d {
        for j in 0..d {
            assert_eq!(lin.a[(i, j)], 0.0);
            assert_eq!(lin.a[(i, d + j)], if i == j { 1.0 } else { 0.0 });
            assert!((lin.a[(d + i, j)] - lower_k[(i, j)]).abs() < 1e-12);
            assert!((lin.a[(d + i, d + j)] - lower_c[(i, j)]).abs() < 1e-12);
        }
    }
}

/// Number of eigenvalues of the raw (undeflated) state matrix with |λ| < 1e-6 ω0.
fn near_zero_roots(p: &Params) -> usize {
    let nd = p.nondimensional();
    let lin = linearize(
        &Model::new(&nd),
        &balanced_state(&Model::new(&nd)).expect("exists"),
    )
    .expect("linearizes");
    let ev = eigenvalues_of(&lin.a).expect("converges");
    ev.iter().filter(|z| z.norm() < 1e-6).count()
}

/// analytic: the structural zero roots of ERRATA 9 are counted from the parameters; the count
/// equals the number of numerically tiny roots of the raw spectrum, and the report carries
/// exactly that many exact zeros. Zero structural roots off the structural set.
#[test]
fn analytic_structural_zeros() {
    let base = at(3.0);
    let cases: Vec<(&str, Params, usize, Verdict)> = vec![
        ("generic n=2", base, 0, Verdict::Stable),
        (
            "omega = 0",
            base.with(Param::OmegaRatio, 0.0).expect("valid"),
            2,
            Verdict::Marginal,
        ),
        (
            "eps = 0 (balls opposite)",
            base.with(Param::EccentricityRatio, 0.0).expect("valid"),
            1,
            Verdict::Marginal,
        ),
        (
            "2mR = M eps (both balls at 180 deg)",
            base.with(Param::EccentricityRatio, 0.02).expect("valid"),
            1,
            Verdict::Marginal,
        ),
        (
            "n = 3 family",
            base.with(Param::NBalls, 3.0).expect("valid"),
            1,
            Verdict::Stable,
        ),
        (
            "n = 5 family",
            base.with(Param::NBalls, 5.0).expect("valid"),
            3,
            Verdict::Stable,
        ),
        (
            "n = 4, eps = 0",
            base.with(Param::NBalls, 4.0)
                .and_then(|q| q.with(Param::EccentricityRatio, 0.0))
                .expect("valid"),
            2,
            Verdict::Stable,
        ),
        (
            "n = 3 at the edge 3mR = M eps",
            base.with(Param::NBalls, 3.0)
                .and_then(|q| q.with(Param::EccentricityRatio, 0.03))
                .expect("valid"),
            2,
            Verdict::Marginal,
        ),
    ];
    for (name, p, z, v) in cases {
        let rep = analyze(&Model::new(&p)).expect("analyzes");
        assert_eq!(rep.structural_zeros, z, "{name}");
        assert_eq!(near_zero_roots(&p), z, "{name}: raw spectrum");
        let exact = rep
            .eigenvalues
            .iter()
            .filter(|e| e.re == 0.0 && e.im == 0.0)
            .count();
        assert_eq!(exact, z, "{name}: exact zeros in the report");
        assert!(rep.char_poly[..z].iter().all(|&c| c == 0.0), "{name}");
        assert!(rep.char_poly[z] != 0.0, "{name}");
        assert_eq!(rep.verdict, v, "{name}");
        let f = verdict_fast(&Model::new(&p)).expect("fast");
        assert_eq!(f.verdict, v, "{name}: fast path");
    }
}

/// analytic: with D = 0 the structural zeros are double (Jordan blocks, the balls drift), so
/// the n = 3 family is Marginal at best; the n − 2 ball-drag roots −D/(mR²) are present for
/// n ≥ 3.
#[test]
fn analytic_drag_free_family_and_drag_roots() {
    let p3 = at(3.0).with(Param::NBalls, 3.0).expect("valid");
    let rep = analyze(&Model::new(&p3)).expect("analyzes");
    let nd = p3.nondimensional();
    let drag_root = -nd.drag() / (nd.mass_ball() * nd.radius().powi(2)) * p3.omega0();
    assert!(
        rep.eigenvalues
            .iter()
            .any(|z| (z.re - drag_root).abs() < 1e-9 * drag_root.abs() && z.im.abs() < 1e-9)
    );
    let p0 = p3.with(Param::DragRatio, 0.0).expect("valid");
    let rep0 = analyze(&Model::new(&p0)).expect("analyzes");
    assert_eq!(rep0.structural_zeros, 2);
    assert_ne!(rep0.verdict, Verdict::Stable);
    assert_eq!(
        verdict_fast(&Model::new(&p0)).expect("fast").verdict,
        rep0.verdict
    );
}

// ---------------------------------------------------------------------------------------------
// cross-method
// ---------------------------------------------------------------------------------------------

/// cross-method: the analytic K, C of `linearize` equal central finite differences of the
/// non-linear force N(q, q̇) of `eom`, at the balanced state and at a displaced state with
/// J_z ≠ 2J (ERRATA 8); M equals the mass matrix of `eom`.
#[test]
fn cross_linearization_matches_finite_differences() {
    let mut rng = common::rng(11);
    let mut cases = vec![at(3.0).nondimensional(), at(0.5).nondimensional()];
    for n in [2, 3] {
        cases.push(common::random_params(&mut rng, n).nondimensional());
    }
    for (ci, p) in cases.iter().enumerate() {
        let d = p.ndof();
        let mut q = vec![0.0; d];
        if let Ok(b) = balanced_state(&Model::new(p)) {
            q = b;
        }
        if ci >= 2 {
            // a displaced, non-equilibrium state: the tangent is still ∂N at (q, 0)
            q[0] = 0.01;
            q[1] = -0.02;
            q[2] = 0.03;
            q[3] = -0.04;
            for (i, v) in q[4..].iter_mut().enumerate() {
                *v = 0.7 + 1.9 * i as f64;
            }
        }
        let lin = linearize(&Model::new(p), &q).expect("linearizes");
        let zero = vec![0.0; d];
        let (m0, _) = mass_and_force(&Model::new(p), &q, &zero).expect("ok");
        assert_eq!(lin.m, m0);
        let h = 1e-6;
        for j in 0..d {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let fp = mass_and_force(&Model::new(p), &qp, &zero).expect("ok").1;
            let fm = mass_and_force(&Model::new(p), &qm, &zero).expect("ok").1;
            let mut vp = zero.clone();
            let mut vm = zero.clone();
            vp[j] = h;
            vm[j] = -h;
            let gp = mass_and_force(&Model::new(p), &q, &vp).expect("ok").1;
            let gm = mass_and_force(&Model::new(p), &q, &vm).expect("ok").1;
            for i in 0..d {
                let fk = (fp[i] - fm[i]) / (2.0 * h);
                let fc = (gp[i] - gm[i]) / (2.0 * h);
                let sk = 1.0 + lin.k[(i, j)].abs();
                let sc = 1.0 + lin.c[(i, j)].abs();
                assert!(
                    (fk - lin.k[(i, j)]).abs() < 1e-7 * sk,
                    "K[{i}][{j}] case {ci}"
                );
                assert!(
                    (fc - lin.c[(i, j)]).abs() < 1e-7 * sc,
                    "C[{i}][{j}] case {ci}"
                );
            }
        }
    }
}

/// cross-method: the structured characteristic polynomial equals det(λ²M + λC + K)/det(M),
/// evaluated by a complex LU at points in the complex plane; its constant term is
/// det(K)/det(M); its roots are the eigenvalues of the state matrix. For n = 2, 3 and 4.
#[test]
fn cross_char_poly_vs_determinant_and_eigenvalues() {
    let mut rng = common::rng(5);
    let mut cases = vec![at(0.5), at(1.0), at(3.0)];
    for n in [2, 2, 3, 4] {
        loop {
            let p = common::random_params(&mut rng, n);
            if balanced(&Model::new(&p)).is_ok() {
                cases.push(p);
                break;
            }
        }
    }
    for p in cases {
        let nd = p.nondimensional();
        let rep = analyze(&Model::new(&p)).expect("analyzes");
        let q = balanced_state(&Model::new(&nd)).expect("exists");
        let lin = linearize(&Model::new(&nd), &q).expect("ok");
        let detm = lin.m.determinant();
        let detk = lin.k.determinant();
        let c0 = rep.char_poly[0];
        // for n ≥ 3 the family makes det K structurally zero (c0 = 0 exactly, det K rounding)
        let want0 = if rep.structural_zeros > 0 {
            0.0
        } else {
            detk / detm
        };
        assert!(
            (c0 - want0).abs() <= 1e-9 * c0.abs().max(1e-20),
            "constant term {c0} vs det K/det M {}",
            want0
        );
        let d = nd.ndof();
        for z in [
            Complex::new(0.3, 0.7),
            Complex::new(-1.1, 2.0),
            Complex::new(0.05, -0.4),
            Complex::new(2.5, 0.1),
        ] {
            let pz = DMatrix::<Complex<f64>>::from_fn(d, d, |i, j| {
                z * z * lin.m[(i, j)] + z * lin.c[(i, j)] + Complex::new(lin.k[(i, j)], 0.0)
            });
            let want = pz.determinant() / detm;
            let got = horner(&rep.char_poly, z);
            assert!(
                (got - want).norm() <= 1e-10 * want.norm().max(1e-300),
                "n = {}: {got} vs {want} at {z}",
                p.n_balls()
            );
        }
        // roots: each eigenvalue (λ/ω0) makes the polynomial small relative to its terms
        for ev in &rep.eigenvalues {
            let z = *ev / p.omega0();
            let mag: f64 = rep
                .char_poly
                .iter()
                .enumerate()
                .map(|(k, c)| c.abs() * z.norm().powi(k as i32))
                .sum();
            assert!(horner(&rep.char_poly, z).norm() <= 1e-9 * mag, "root {z}");
        }
    }
}

/// cross-method: the fast Routh–Hurwitz verdict equals the eigenvalue verdict at 12,000 random
/// parameter points (n = 2, 3, 4; continuous distributions, hence off the structural set), and
/// the report's own Routh–Hurwitz verdict, where it decides, agrees too. The fast path must
/// fall back to eigenvalues rarely (< 2 % of the points).
fn random_agreement(points: usize, seed: u64) -> (usize, usize) {
    let mut rng = common::rng(seed);
    let (mut tried, mut fell, mut decided_rh, mut noeq) = (0usize, 0usize, 0usize, 0usize);
    let mut counts = [0usize; 4];
    while tried < points {
        let n = match tried % 10 {
            8 => 3,
            9 => 4,
            _ => 2,
        };
        let p = common::random_params(&mut rng, n);
        let rep = analyze(&Model::new(&p)).expect("analyzes");
        if rep.verdict == Verdict::NoEquilibrium {
            noeq += 1;
            assert_eq!(
                verdict_fast(&Model::new(&p)).expect("fast").verdict,
                Verdict::NoEquilibrium
            );
            continue;
        }
        tried += 1;
        // the eigenvalue verdict alone (D > 0, off the structural set: no Marginal case)
        let eig = if rep.abscissa < 0.0 {
            Verdict::Stable
        } else {
            Verdict::Unstable
        };
        assert_eq!(rep.eigen_verdict, eig, "params {p:?}");
        assert_eq!(rep.verdict, eig, "params {p:?}");
        let f = verdict_fast(&Model::new(&p)).expect("fast");
        assert_eq!(f.verdict, eig, "params {p:?}");
        if f.fell_back {
            fell += 1;
        }
        if let Some(v) = rep.routh_hurwitz {
            decided_rh += 1;
            assert_eq!(v, rep.verdict, "params {p:?}");
        }
        counts[rep.verdict as usize] += 1;
    }
    assert!(noeq > 0);
    assert!(
        counts[0] > points / 12 && counts[1] > points / 12,
        "both verdicts occur: {counts:?}"
    );
    assert!(fell * 50 < tried, "fell back at {fell} of {tried} points");
    assert!(decided_rh + fell >= tried);
    (tried, fell)
}

#[test]
fn cross_routh_hurwitz_equals_eigenvalues_random() {
    random_agreement(12_000, 2024);
}

/// cross-method: eigenvalues on the non-dimensional problem agree with eigenvalues of the SI
/// state matrix to the accuracy the SI problem allows (1e-6 ω0), and the abscissa is the
/// largest real part.
#[test]
fn cross_si_vs_nondimensional() {
    for w in [0.5, 3.0] {
        let p = at(w);
        let rep = analyze(&Model::new(&p)).expect("analyzes");
        let lin = linearize(
            &Model::new(&p),
            &balanced_state(&Model::new(&p)).expect("exists"),
        )
        .expect("ok");
        let ev = eigenvalues_of(&lin.a).expect("converges");
        for z in &rep.eigenvalues {
            let best = ev
                .iter()
                .map(|e| (e - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-6 * p.omega0(), "{z}: {best}");
        }
        let max = rep
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .fold(f64::MIN, f64::max);
        assert_eq!(max, rep.abscissa);
    }
}

// ---------------------------------------------------------------------------------------------
// literature (the paper's statements, ERRATA applied)
// ---------------------------------------------------------------------------------------------

/// literature (section 5, Figs. 5–7): ω/ω0 = 0.5 and 1 are unstable, 3 is stable.
#[test]
fn literature_paper_speeds() {
    for (w, v) in [
        (0.5, Verdict::Unstable),
        (1.0, Verdict::Unstable),
        (3.0, Verdict::Stable),
    ] {
        let rep = analyze(&Model::new(&at(w))).expect("analyzes");
        assert_eq!(rep.verdict, v, "omega/omega0 = {w}");
        assert_eq!(rep.routh_hurwitz, Some(v), "omega/omega0 = {w}");
        assert_eq!(verdict_fast(&Model::new(&at(w))).expect("fast").verdict, v);
    }
}

/// literature (eq. 36, Fig. 3): 2m/M < ε/R leaves no balanced equilibrium at any speed.
#[test]
fn literature_no_equilibrium_below_the_straight_boundary() {
    for w in [0.5, 1.0, 3.0] {
        for (mr, er) in [(0.004, 0.01), (0.01, 0.0201), (0.001, 0.05)] {
            let p = at(w)
                .with(Param::MassRatio, mr)
                .and_then(|q| q.with(Param::EccentricityRatio, er))
                .expect("valid");
            let rep = analyze(&Model::new(&p)).expect("analyzes");
            assert_eq!(rep.verdict, Verdict::NoEquilibrium);
            assert!(rep.abscissa.is_nan());
            assert_eq!(
                verdict_fast(&Model::new(&p)).expect("fast").verdict,
                Verdict::NoEquilibrium
            );
        }
    }
}

fn speeds() -> impl Iterator<Item = f64> {
    (1..=50).map(|i| 0.1 * i as f64)
}

/// literature (Fig. 4a, b; conclusion 4): with D = 0, or with ζ_t = 0, the balanced state is
/// unstable at every speed tried (ω/ω0 = 0.1, 0.2, …, 5).
#[test]
fn literature_no_drag_or_no_translational_damping_is_unstable() {
    for (param, name) in [(Param::DragRatio, "D"), (Param::ZetaT, "zeta_t")] {
        for w in speeds() {
            let p = at(w).with(param, 0.0).expect("valid");
            let rep = analyze(&Model::new(&p)).expect("analyzes");
            assert_eq!(rep.verdict, Verdict::Unstable, "{name} = 0 at {w}");
            assert_eq!(
                verdict_fast(&Model::new(&p)).expect("fast").verdict,
                Verdict::Unstable
            );
        }
    }
}

/// literature (Fig. 4c; conclusion 4): without rotational damping, ζ_r = 0, the balanced state
/// is stable at ω/ω0 = 3.
#[test]
fn literature_no_rotational_damping_still_stable_at_3() {
    let p = at(3.0).with(Param::ZetaR, 0.0).expect("valid");
    assert_eq!(
        analyze(&Model::new(&p)).expect("analyzes").verdict,
        Verdict::Stable
    );
    assert_eq!(
        verdict_fast(&Model::new(&p)).expect("fast").verdict,
        Verdict::Stable
    );
}

/// literature (Fig. 7d, ERRATA 2): for n = 2 the balanced ball angles are ±120°.
#[test]
fn literature_balanced_angles_120_degrees() {
    let phi = balanced(&Model::new(&Params::paper())).expect("exists");
    assert!((phi[0].to_degrees() - 120.0).abs() < 1e-12);
    assert!((phi[1].to_degrees() + 120.0).abs() < 1e-12);
}

/// literature, conclusion (3) (ERRATA 11): "stable when ω exceeds the first natural
/// frequency" is contradicted: ω1 < ω0 but ω = ω0 is unstable; the balancer becomes stable only
/// above the onset speed, which lies between ω1 and ω2 at the baseline (so the second part of
/// the conclusion, ω may be below ω2, holds).
#[test]
fn literature_conclusion_3_is_contradicted() {
    let p = Params::paper();
    let (w1, w2) = natural_frequencies(&p);
    let w0 = p.omega0();
    assert!(w1 < w0);
    assert_eq!(
        analyze(&Model::new(&p)).expect("analyzes").verdict,
        Verdict::Unstable
    );
    let onsets = onset_speeds(&Model::new(&p), 0.0, 5.0).expect("scan");
    let last = onsets.last().expect("a transition");
    assert_eq!(last.to, Verdict::Stable);
    assert!(last.omega_ratio > w1 / w0 && last.omega_ratio < w2 / w0);
}

/// analytic: each onset speed is a genuine change of verdict to 1e-9 relative, and the scan
/// finds the same changes as a direct check at the bracket ends.
#[test]
fn analytic_onset_speeds_bracket_a_change() {
    let p = Params::paper();
    let onsets = onset_speeds(&Model::new(&p), 0.0, 5.0).expect("scan");
    assert!(!onsets.is_empty());
    for o in &onsets {
        let below = verdict_fast(&Model::new(&at(o.omega_ratio * (1.0 - 2e-9))))
            .expect("ok")
            .verdict;
        let above = verdict_fast(&Model::new(&at(o.omega_ratio * (1.0 + 2e-9))))
            .expect("ok")
            .verdict;
        assert_eq!((below, above), (o.from, o.to), "{o:?}");
        assert_eq!(
            analyze(&Model::new(&at(o.omega_ratio * (1.0 - 2e-9))))
                .expect("ok")
                .verdict,
            o.from
        );
        assert_eq!(
            analyze(&Model::new(&at(o.omega_ratio * (1.0 + 2e-9))))
                .expect("ok")
                .verdict,
            o.to
        );
    }
    assert!(onset_speeds(&Model::new(&p), 1.0, 1.0).is_err());
    assert!(onset_speeds(&Model::new(&p), -1.0, 1.0).is_err());
    assert!(onset_speeds(&Model::new(&p), 0.0, f64::NAN).is_err());
}

/// analytic: degenerate, undamped and strongly structured systems (no damping at all, ε = 0,
/// several balls, extreme ratios) still give an answer: the eigenvalue iteration converges and
/// the fast path agrees. The first case was found by hypothesis (n = 4, D = ζ_t = ε = 0).
#[test]
fn analytic_degenerate_systems_converge() {
    let d = Params::paper().dimensional();
    let found = Params::new(abbsim::Dimensional {
        mass_ball: 0.1875,
        length: 0.0303353701406532,
        jz: 0.00125,
        eccentricity: 0.0,
        drag: 0.0,
        c_t: 0.0,
        c_r: 0.9078108209039737,
        omega: 4.5 * 2073.3216152313435,
        n_balls: 4,
        ..d
    })
    .expect("valid");
    // found by hypothesis: ω = 0 with D and ε ≈ 3e-19 (a cluster of 10 roots within 1e-19)
    let r = |n: usize, mr: f64, er: f64, dr: f64, zt: f64, zr: f64, lr: f64, pr: f64| {
        Params::from_ratios(abbsim::Ratios {
            omega_ratio: 0.0,
            mass_ratio: mr,
            eccentricity_ratio: er,
            drag_ratio: dr,
            zeta_t: zt,
            zeta_r: zr,
            length_ratio: lr,
            polar_inertia_ratio: pr,
            n_balls: n,
            ..abbsim::Ratios::paper()
        })
        .expect("valid")
    };
    let tiny = 2.829926951245623e-19;
    let mut cases = vec![
        found,
        r(
            5,
            0.04844577135105196,
            tiny,
            tiny,
            1e-6,
            0.1349067952198916,
            1.8163921992019942,
            1.0,
        ),
        r(2, 0.125, 0.0, tiny, 0.0, 0.25, 1.0, 1.0),
    ];
    for n in [2.0, 3.0, 4.0, 6.0] {
        for (dr, zt, zr, er) in [
            (0.0, 0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0, 0.01),
            (0.01, 0.0, 0.0, 0.0),
            (0.0, 0.01, 0.0, 0.0),
        ] {
            for w in [0.0, 0.7, 1.0, 4.5] {
                let p = at(w)
                    .with(Param::NBalls, n)
                    .and_then(|p| p.with(Param::DragRatio, dr))
                    .and_then(|p| p.with(Param::ZetaT, zt))
                    .and_then(|p| p.with(Param::ZetaR, zr))
                    .and_then(|p| p.with(Param::EccentricityRatio, er))
                    .expect("valid");
                cases.push(p);
            }
        }
    }
    // one ball at its only balanced case m R = M ε (the baseline ratios), at several speeds
    for w in [0.0, 0.5, 3.0] {
        cases.push(at(w).with(Param::NBalls, 1.0).expect("valid"));
    }
    for p in cases {
        let rep = analyze(&Model::new(&p)).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        assert!(rep.abscissa.is_finite());
        assert_eq!(
            verdict_fast(&Model::new(&p)).expect("fast").verdict,
            rep.verdict,
            "{p:?}"
        );
    }
}

/// analytic: with no dissipation at all the linearization is gyroscopic-conservative (M, K
/// symmetric, C skew), its spectrum is symmetric about the imaginary axis, and the verdict is
/// never Stable (Marginal when every root is on the axis to 1e-8 of the spectral radius).
#[test]
fn analytic_conservative_never_stable() {
    for w in [0.5, 1.0, 3.0, 4.5] {
        let p = at(w)
            .with(Param::DragRatio, 0.0)
            .and_then(|p| p.with(Param::ZetaT, 0.0))
            .and_then(|p| p.with(Param::ZetaR, 0.0))
            .expect("valid");
        let nd = p.nondimensional();
        let lin = linearize(
            &Model::new(&nd),
            &balanced_state(&Model::new(&nd)).expect("exists"),
        )
        .expect("ok");
        assert!((&lin.m - lin.m.transpose()).amax() == 0.0);
        assert!((&lin.k - lin.k.transpose()).amax() < 1e-15 * lin.k.amax());
        assert!((&lin.c + lin.c.transpose()).amax() < 1e-15 * lin.c.amax());
        let rep = analyze(&Model::new(&p)).expect("analyzes");
        assert_ne!(rep.verdict, Verdict::Stable, "{w}");
        assert_eq!(
            verdict_fast(&Model::new(&p)).expect("fast").verdict,
            rep.verdict
        );
        // spectrum symmetric about the imaginary axis
        for z in &rep.eigenvalues {
            let mirror = Complex::new(-z.re, z.im);
            let best = rep
                .eigenvalues
                .iter()
                .map(|e| (e - mirror).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-6 * p.omega0(), "{z}");
        }
    }
}

/// The five figure-3/4 grids (ω/ω0 ∈ [0, 5] against m/M, ε/R, D/(mR²ω0), ζ_t, ζ_r ∈ [0, 0.05],
/// m/M from one step above 0, the paper's other ratios) at `nx × ny` points: (cells with an
/// equilibrium, fast-path fallbacks, disagreements of fast with analyze or with the eigenvalue
/// verdict).
fn figure_grid_stats(nx: usize, ny: usize) -> (usize, usize, usize) {
    let (mut cells, mut fell, mut differ) = (0, 0, 0);
    for y in [
        Param::MassRatio,
        Param::EccentricityRatio,
        Param::DragRatio,
        Param::ZetaT,
        Param::ZetaR,
    ] {
        for j in 0..ny {
            let yv = if y == Param::MassRatio {
                0.05 * (j + 1) as f64 / ny as f64
            } else {
                0.05 * j as f64 / (ny - 1) as f64
            };
            for i in 0..nx {
                let w = 5.0 * i as f64 / (nx - 1) as f64;
                let p = at(w).with(y, yv).expect("valid");
                let f = verdict_fast(&Model::new(&p)).expect("fast");
                if f.verdict == Verdict::NoEquilibrium {
                    continue;
                }
                cells += 1;
                fell += usize::from(f.fell_back);
                let full = analyze(&Model::new(&p)).expect("full");
                differ += usize::from(full.verdict != f.verdict);
                differ += usize::from(full.eigen_verdict != f.verdict);
            }
        }
    }
    (cells, fell, differ)
}

/// cross-method: on the figure-3/4 grids (coarse here, 51 × 21 per figure; the report gives the
/// 501 × 201 figures) the fast path equals `analyze` everywhere and falls back to eigenvalues at
/// under 5 % of the cells (the structural lines ω = 0 and ε = 0, and the boundaries).
#[test]
fn cross_fast_path_on_figure_grids() {
    let (cells, fell, differ) = figure_grid_stats(51, 21);
    assert!(cells > 4000);
    assert_eq!(differ, 0);
    assert!(fell * 20 < cells, "fell back at {fell} of {cells} cells");
}

/// Report helper (run with `cargo test --release --test stability -- --ignored --nocapture`):
/// fallback counts on the full-size figure grids.
#[test]
#[ignore]
#[allow(clippy::print_stdout)]
fn report_fallbacks_on_figure_grids() {
    let (tried, fell_r) = random_agreement(200_000, 99);
    println!("random points: {tried}, fast-path fallbacks {fell_r}");
    let (cells, fell, differ) = figure_grid_stats(501, 201);
    println!(
        "figure grids 501 x 201 x 5: {cells} cells with an equilibrium, {fell} fallbacks ({:.3} %), {differ} differences",
        100.0 * fell as f64 / cells as f64
    );
}

/// cross-method: for n ≥ 3 the eigenvalues come from the reduced 12 × 12 pencil plus the
/// analytic family roots; they equal the eigenvalues of the full (2n+8)-dimensional state
/// matrix; and the largest count, n = 200 (MAX_BALLS), is analysed (the full matrix with two
/// 198-fold roots is not needed).
#[test]
fn cross_reduced_pencil_vs_full_state_matrix() {
    for n in [3.0, 4.0, 7.0] {
        for w in [0.5, 3.0] {
            let p = at(w).with(Param::NBalls, n).expect("valid");
            let rep = analyze(&Model::new(&p)).expect("analyzes");
            let nd = p.nondimensional();
            let lin = linearize(
                &Model::new(&nd),
                &balanced_state(&Model::new(&nd)).expect("exists"),
            )
            .expect("ok");
            let full = eigenvalues_of(&lin.a).expect("converges");
            assert_eq!(full.len(), rep.eigenvalues.len());
            for z in &rep.eigenvalues {
                let z = *z / p.omega0();
                let best = full
                    .iter()
                    .map(|e| (e - z).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-7, "n = {n}, w = {w}: {z} ({best})");
            }
        }
    }
    let big = at(3.0).with(Param::NBalls, 200.0).expect("valid");
    let rep = analyze(&Model::new(&big)).expect("analyzes");
    assert_eq!(rep.eigenvalues.len(), 408);
    assert_eq!(rep.char_poly.len(), 409);
    assert!(rep.char_poly.iter().all(|c| c.is_finite()));
    assert_eq!(rep.structural_zeros, 198);
    assert_eq!(
        verdict_fast(&Model::new(&big)).expect("fast").verdict,
        rep.verdict
    );
}

fn ratio_value() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![
        2 => Just(0.0),
        6 => (-8.0f64..0.5).prop_map(|e| 10f64.powf(e)),
    ]
}

use proptest::prelude::Strategy as _;

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]

    /// property: for any valid parameters (zeros and extreme ratios included) `analyze` and
    /// `verdict_fast` return a result or a typed error, never a panic; a result with an
    /// equilibrium has a finite abscissa and 2n + 8 finite eigenvalues; the two verdicts agree;
    /// and relabelling the balls of the balanced state leaves the spectrum (hence the verdict)
    /// unchanged.
    #[test]
    fn property_analyze_is_total_and_relabelling_invariant(
        w in ratio_value(), mr in (-4.0f64..-0.3).prop_map(|e| 10f64.powf(e)),
        er in ratio_value(), dr in ratio_value(), zt in ratio_value(), zr in ratio_value(),
        lr in (-0.7f64..0.7).prop_map(|e| 10f64.powf(e)), n in 1usize..6, shift in 1usize..5,
    ) {
        let r = abbsim::Ratios { omega_ratio: w, mass_ratio: mr, eccentricity_ratio: er,
            drag_ratio: dr, zeta_t: zt, zeta_r: zr, length_ratio: lr, n_balls: n,
            ..abbsim::Ratios::paper() };
        let p = Params::from_ratios(r).expect("valid ratios");
        let rep = match analyze(&Model::new(&p)) {
            Ok(rep) => rep,
            Err(e) => { proptest::prop_assert!(false, "unexpected error {e}"); unreachable!() }
        };
        let fast = verdict_fast(&Model::new(&p)).expect("fast path after a successful analyze");
        proptest::prop_assert_eq!(fast.verdict, rep.verdict);
        if rep.verdict == Verdict::NoEquilibrium {
            proptest::prop_assert!(rep.abscissa.is_nan());
            return Ok(());
        }
        proptest::prop_assert!(rep.abscissa.is_finite());
        proptest::prop_assert_eq!(rep.eigenvalues.len(), 2 * n + 8);
        proptest::prop_assert!(rep.eigenvalues.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
        // relabel the balls: the state matrix is permutation-similar. Compared off the
        // structural set only: structural zeros with D = 0 are defective (Jordan blocks), whose
        // computed eigenvalues move by ~√u under any rounding change, relabelling included.
        if rep.structural_zeros > 0 && dr == 0.0 {
            return Ok(());
        }
        let nd = p.nondimensional();
        let q = balanced_state(&Model::new(&nd)).expect("exists");
        let mut q2 = q.clone();
        for i in 0..n {
            q2[4 + i] = q[4 + (i + shift) % n];
        }
        let e1 = eigenvalues_of(&linearize(&Model::new(&nd), &q).expect("ok").a).expect("converges");
        let e2 = eigenvalues_of(&linearize(&Model::new(&nd), &q2).expect("ok").a).expect("converges");
        let a1 = e1.iter().map(|z| z.re).fold(f64::MIN, f64::max);
        let a2 = e2.iter().map(|z| z.re).fold(f64::MIN, f64::max);
        let scale = e1.iter().map(|z| z.norm()).fold(1.0, f64::max);
        proptest::prop_assert!((a1 - a2).abs() <= 1e-8 * scale, "{} vs {}", a1, a2);
    }
}

/// The uniform scan of `onset_speeds` before issue 11 (points 0.005 apart, at least 100
/// intervals), as the reference for the scan that grows its step with ω.
fn uniform_scan(p: &Params, lo: f64, hi: f64) -> Vec<abbsim::core::stability::Onset> {
    use abbsim::core::stability::Onset;
    let verdict_at = |w: f64| {
        verdict_fast(&Model::new(&p.with(Param::OmegaRatio, w).expect("valid")))
            .expect("ok")
            .verdict
    };
    let steps = (((hi - lo) / 0.005).ceil() as usize).clamp(100, 1_000_000);
    let mut out = Vec::new();
    let mut prev: Option<(f64, Verdict)> = None;
    for i in 0..=steps {
        let w = if i == steps {
            hi
        } else {
            lo + (hi - lo) * (i as f64 / steps as f64)
        };
        if w == 0.0 {
            continue;
        }
        let v = verdict_at(w);
        if let Some((wa, va)) = prev
            && va != v
        {
            let (mut a, mut b, mut vb) = (wa, w, v);
            for _ in 0..200 {
                if b - a <= 1e-9 * b {
                    break;
                }
                let mid = 0.5 * (a + b);
                let vm = verdict_at(mid);
                if vm == va {
                    a = mid;
                } else {
                    b = mid;
                    vb = vm;
                }
            }
            let r = 0.5 * (a + b);
            out.push(Onset {
                omega_ratio: r,
                omega: r * p.omega0(),
                from: va,
                to: vb,
            });
        }
        prev = Some((w, v));
    }
    out
}

/// cross-method (issue 11): on ranges within ω/ω0 ≤ 5 the scan is the uniform 0.005 scan bit
/// for bit (the baseline onset 1.0831543 on (0, 5)); over (0, 1e4) it finds the same single
/// transition; and at random parameters (one to three balls) over (0, 20) it finds the same
/// transitions as the uniform scan, to 1e-8 relative.
#[test]
fn cross_onset_scan_matches_the_uniform_scan() {
    let p = Params::paper();
    for (lo, hi) in [(0.0, 5.0), (0.5, 1.5), (1.0, 1.2), (2.0, 5.0)] {
        assert_eq!(
            onset_speeds(&Model::new(&p), lo, hi).expect("scan"),
            uniform_scan(&p, lo, hi),
            "({lo}, {hi})"
        );
    }
    let base = onset_speeds(&Model::new(&p), 0.0, 5.0).expect("scan");
    assert_eq!(base.len(), 1);
    assert!((base[0].omega_ratio - 1.0831543).abs() < 1e-7, "{base:?}");
    assert_eq!(onset_speeds(&Model::new(&p), 0.0, 1e4).expect("scan"), base);
    let mut rng = common::rng(11);
    let mut compared = 0;
    for i in 0..12 {
        let q = common::random_params(&mut rng, 1 + i % 3);
        let (new, old) = (
            onset_speeds(&Model::new(&q), 0.0, 20.0).expect("scan"),
            uniform_scan(&q, 0.0, 20.0),
        );
        assert_eq!(new.len(), old.len(), "{q:?}: {new:?} vs {old:?}");
        for (a, b) in new.iter().zip(&old) {
            assert_eq!((a.from, a.to), (b.from, b.to));
            assert!(
                (a.omega_ratio - b.omega_ratio).abs() <= 1e-8 * b.omega_ratio,
                "{a:?} vs {b:?}"
            );
        }
        compared += old.len();
    }
    assert!(compared >= 6, "{compared} transitions compared");
}

/// analytic (issue 11): the onset scan honours its cancellation hook: 200 balls over (0, 50)
/// (seconds of work) with a hook that asks to stop ends with `Cancelled` at the first poll.
#[test]
fn analytic_onset_scan_is_cancellable() {
    let p = Params::paper().with(Param::NBalls, 200.0).expect("valid");
    let mut calls = 0;
    let r = onset_speeds_with_cancel(&Model::new(&p), 0.0, 50.0, &mut || {
        calls += 1;
        true
    });
    assert_eq!(r, Err(abbsim::AbbError::Cancelled));
    assert_eq!(calls, 1);
    // a hook that never asks to stop changes nothing
    let q = Params::paper();
    assert_eq!(
        onset_speeds_with_cancel(&Model::new(&q), 0.0, 5.0, &mut || false),
        onset_speeds(&Model::new(&q), 0.0, 5.0)
    );
}

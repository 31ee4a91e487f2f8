//! Modal analysis (issue 14): Campbell diagrams, whirl, damping, critical speeds.
//!
//! * analytic: at rest the rotor's frequencies are `natural_frequencies`; the Stodola–Green
//!   stationary-frame eigenvalues at every speed are the roots of its closed-form whirl
//!   equation (derived below by hand from the rotor's spinning-frame matrices); the Jeffcott
//!   rotor has no gyroscopic split; the forward critical speeds are the closed-form roots;
//! * cross-method: faer's eigenvalues (through the documented frame map) against the project's
//!   own QR eigenvalue solver on the rotating-frame state matrix, for the rotor alone and with
//!   the balancer (against `stability::analyze`);
//! * hostile input: typed errors.
#![allow(clippy::unwrap_used)]

use abbsim::modal::track::mac;
use abbsim::modal::{
    Whirl, campbell, campbell_with_cancel, critical_speeds, modes, modes_rotor_eigenpairs,
};
use abbsim::model::{Imbalance, Model};
use abbsim::stability::{analyze, eigenvalues_of};
use abbsim::{AbbError, Param, Params, RotorKind, linearize};
use nalgebra::Complex;

type C = Complex<f64>;

fn undamped(p: &Params) -> Params {
    let p = p.with(Param::CT, 0.0).unwrap();
    // c_r only where the rotor has it (the rigid two-plane rotor's tilt damping is its bearings')
    if Param::CR.rotors().contains(&p.rotor()) {
        p.with(Param::CR, 0.0).unwrap()
    } else {
        p
    }
}

/// Roots of the complex polynomial `Σ a_i s^i` (ascending coefficients) by Durand–Kerner,
/// polished by Newton: an independent root finder for the closed-form whirl equations.
fn poly_roots(a: &[C]) -> Vec<C> {
    let n = a.len() - 1;
    let lead = a[n];
    let c: Vec<C> = a.iter().map(|x| x / lead).collect();
    let eval = |s: C| c.iter().rev().fold(C::new(0.0, 0.0), |acc, x| acc * s + x);
    let deriv = |s: C| {
        (1..=n)
            .rev()
            .fold(C::new(0.0, 0.0), |acc, i| acc * s + c[i] * i as f64)
    };
    let radius = 1.0 + c[..n].iter().map(|x| x.norm()).fold(0.0, f64::max);
    let mut z: Vec<C> = (0..n)
        .map(|k| C::new(0.4, 0.9).powu(k as u32 + 1) * radius)
        .collect();
    for _ in 0..2000 {
        for i in 0..n {
            let mut den = C::new(1.0, 0.0);
            for j in 0..n {
                if i != j {
                    den *= z[i] - z[j];
                }
            }
            let zi = z[i];
            z[i] = zi - eval(zi) / den;
        }
    }
    for zi in &mut z {
        for _ in 0..5 {
            let d = deriv(*zi);
            if d.norm() > 0.0 {
                *zi -= eval(*zi) / d;
            }
        }
    }
    z
}

/// Every `a` has a partner in `b` within `tol · scale` (one-to-one, greedy nearest).
fn assert_same_set(a: &[C], b: &[C], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: sizes");
    let scale = b.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let mut used = vec![false; b.len()];
    for x in a {
        let (j, d) = b
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, y)| (j, (x - y).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap();
        assert!(
            d <= tol * scale,
            "{what}: {x} has no partner (nearest at {d:e}); {a:?} vs {b:?}"
        );
        used[j] = true;
    }
}

/// (ω1, ω2), rad/s: the first two undamped natural frequencies per whirl pair of the rotor of
/// `p` without balls at rest (from its matrices).
fn natural_frequencies(p: &Params) -> (f64, f64) {
    let w = Model::new(p)
        .natural_frequencies_per_pair()
        .expect("SPD mass");
    (w[0], w.get(1).copied().unwrap_or(w[0]))
}

/// Analytic: at ω = 0 the rotor alone (no damping) whirls at the natural frequencies, each once
/// forward and once backward.
#[test]
fn analytic_at_rest_frequencies_equal_natural_frequencies() {
    let p = undamped(&Params::paper());
    let (w1, w2) = natural_frequencies(&p);
    let m = modes(&Model::new(&p), 0.0, false).unwrap();
    let f: Vec<f64> = m.iter().map(|m| m.frequency).collect();
    for (got, want) in f.iter().zip([w1, w1, w2, w2]) {
        assert!((got - want).abs() <= 1e-12 * want, "{f:?} vs {w1}, {w2}");
    }
    let mut whirls: Vec<Whirl> = m.iter().map(|m| m.whirl).collect();
    whirls.sort_by_key(|w| w.name());
    assert_eq!(
        whirls,
        [
            Whirl::Backward,
            Whirl::Backward,
            Whirl::Forward,
            Whirl::Forward
        ]
    );
    let pj = undamped(&Params::paper()).with_rotor(RotorKind::Jeffcott);
    let (w, _) = natural_frequencies(&pj);
    let mj = modes(&Model::new(&pj), 0.0, false).unwrap();
    assert_eq!(mj.len(), 2);
    for m in &mj {
        assert!((m.frequency - w).abs() <= 1e-12 * w);
    }
}

/// Analytic: the Stodola–Green whirl equation.
///
/// The rotor's spinning-frame equations (MODEL_API.md: M = diag(M, M, J, J), frame pair (x, y),
/// C_s = c_t on x, y, C0 = c_r on α, β, C1 = (J_z − 2J)[[0, 1], [−1, 0]], K0 with k, k_c, k_r,
/// K2 = (J_z − J) on α, β), with z = x + iy, θ = α + iβ (rows x + i·y and α + i·β):
///
/// ```text
/// M(z̈ + 2iωż − ω²z) + c_t(ż + iωz) + k z + i k_c θ = 0
/// J θ̈ + c_r θ̇ − iω(J_z − 2J) θ̇ + (k_r + ω²(J_z − J)) θ − i k_c z = 0
/// ```
///
/// With z = Z e^{−iωt}, θ = Θ e^{−iωt} (stationary frame):
///
/// ```text
/// M Z̈ + c_t Ż + k Z + i k_c Θ = 0
/// J Θ̈ + (c_r − iωJ_z) Θ̇ + (k_r − iω c_r) Θ − i k_c Z = 0
/// ```
///
/// so `Z, Θ ∝ e^{st}` requires the whirl equation
///
/// ```text
/// (M s² + c_t s + k)(J s² + (c_r − iωJ_z) s + k_r − iωc_r) − k_c² = 0,
/// ```
///
/// a complex quartic whose four roots are the stationary eigenvalues (Im s > 0 forward). With no
/// damping and s = iΩ: (k − MΩ²)(k_r − JΩ² + J_z ω Ω) = k_c² (gyroscopic stiffening of the
/// forward tilt mode, softening of the backward one). Checked at 13 speeds up to 3ω0, with the
/// paper's damping and without, and with a polar inertia J_z ≠ 2J.
#[test]
fn analytic_stodola_green_split_equals_whirl_equation_roots() {
    let paper = Params::paper();
    let cases = [
        paper,
        undamped(&paper),
        paper.with(Param::Jz, 1.3 * paper.j()).unwrap(),
    ];
    for p in &cases {
        let (l, ei) = (p.length(), p.ei());
        let (k, kc, kr) = (12.0 * ei / l.powi(3), 6.0 * ei / l.powi(2), 4.0 * ei / l);
        let (mm, j, jz, ct, cr) = (p.mass_rotor(), p.j(), p.jz(), p.c_t(), p.c_r());
        let speeds: Vec<f64> = (0..13).map(|i| 0.25 * i as f64 * p.omega0()).collect();
        let c = campbell(&Model::new(p), &speeds, false).unwrap();
        assert_eq!(c.n_modes, 4);
        for (i, &w) in speeds.iter().enumerate() {
            let b1 = C::new(cr, -w * jz);
            let b0 = C::new(kr, -w * cr);
            let r = |x: f64| C::new(x, 0.0);
            let a = [
                r(k) * b0 - r(kc * kc),
                r(ct) * b0 + r(k) * b1,
                r(mm) * b0 + r(ct) * b1 + r(k * j),
                r(mm) * b1 + r(ct * j),
                r(mm * j),
            ];
            let roots = poly_roots(&a);
            let got = &c.eigenvalue[i * 4..i * 4 + 4];
            assert_same_set(got, &roots, 1e-10, &format!("omega = {w}"));
            for (s, wh) in got.iter().zip(&c.whirl[i * 4..i * 4 + 4]) {
                let want = if s.im > 0.0 {
                    Whirl::Forward
                } else {
                    Whirl::Backward
                };
                assert_eq!(wh.unwrap(), want, "omega = {w}, s = {s}");
            }
            // ascending per speed
            let f = &c.frequency[i * 4..i * 4 + 4];
            assert!(f.windows(2).all(|x| x[0] <= x[1]), "{f:?}");
        }
    }
}

/// Analytic: the Jeffcott rotor has no gyroscopic split. Its stationary frame equation is
/// `M Z̈ + c_t Ż + k Z = 0` at every speed (the frame terms cancel), so s = −ζω_n ± iω_n√(1−ζ²)
/// with ω_n = √(k/M), ζ = c_t/(2√(kM)): forward and backward whirl at the same frequency, the
/// damped frequency shifted from ω_n by the factor √(1−ζ²), log decrement 2πζ/√(1−ζ²),
/// independent of the spin.
#[test]
fn analytic_jeffcott_whirl_without_gyroscopic_split() {
    for zeta_t in [0.0, 0.05, 0.3] {
        let p = Params::paper()
            .with_rotor(RotorKind::Jeffcott)
            .with(Param::ZetaT, zeta_t)
            .unwrap();
        let k = 12.0 * p.ei() / p.length().powi(3);
        let wn = (k / p.mass_rotor()).sqrt();
        let zeta = p.c_t() / (2.0 * (k * p.mass_rotor()).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let speeds: Vec<f64> = (0..9).map(|i| 0.4 * i as f64 * wn).collect();
        let c = campbell(&Model::new(&p), &speeds, false).unwrap();
        assert_eq!(c.n_modes, 2);
        for i in 0..speeds.len() {
            let mut wh: Vec<&str> = (0..2).map(|j| c.whirl[2 * i + j].unwrap().name()).collect();
            wh.sort();
            assert_eq!(wh, ["backward", "forward"]);
            for j in 0..2 {
                let at = 2 * i + j;
                assert!(
                    (c.frequency[at] - wd).abs() <= 1e-12 * wn,
                    "{} vs {wd}",
                    c.frequency[at]
                );
                assert!((c.damping_ratio[at] - zeta).abs() <= 1e-12);
                let ld = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
                assert!(
                    (c.log_dec[at] - ld).abs() <= 1e-11,
                    "{} vs {ld}",
                    c.log_dec[at]
                );
            }
        }
        // the tracked lines keep their whirl across all speeds
        for line in 0..2 {
            let w: Vec<_> = (0..c.omega.len() * 2)
                .filter(|&at| c.line[at] == line)
                .map(|at| c.whirl[at])
                .collect();
            assert_eq!(w.len(), c.omega.len());
            assert!(w.iter().all(|x| *x == w[0]), "line {line}: {w:?}");
        }
        // critical speed: the forward line (constant ω_d) meets 1× at ω_d
        let crit = critical_speeds(&Model::new(&p), 0.1 * wn, 3.0 * wn).unwrap();
        assert_eq!(crit.len(), 1, "{crit:?}");
        assert!((crit[0] - wd).abs() <= 1e-10 * wd, "{} vs {wd}", crit[0]);
    }
}

/// Analytic: the undamped Stodola–Green forward synchronous critical speeds are the roots of the
/// whirl equation with Ω = ω: (k − Mω²)(k_r + (J_z − J)ω²) = k_c², a quadratic in x = ω²:
/// −M(J_z − J) x² + (k(J_z − J) − M k_r) x + k k_r − k_c² = 0 (one positive root for J_z > J;
/// two for J_z < J, where the tilt mode crosses 1× too).
#[test]
fn analytic_stodola_green_critical_speeds_closed_form() {
    let paper = undamped(&Params::paper());
    for p in [paper, paper.with(Param::Jz, 0.5 * paper.j()).unwrap()] {
        let (l, ei) = (p.length(), p.ei());
        let (k, kc, kr) = (12.0 * ei / l.powi(3), 6.0 * ei / l.powi(2), 4.0 * ei / l);
        let (mm, j, jz) = (p.mass_rotor(), p.j(), p.jz());
        let (a, b, c0) = (-mm * (jz - j), k * (jz - j) - mm * kr, k * kr - kc * kc);
        let disc = (b * b - 4.0 * a * c0).sqrt();
        let mut want: Vec<f64> = [(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)]
            .into_iter()
            .filter(|x| *x > 0.0)
            .map(f64::sqrt)
            .collect();
        want.sort_by(f64::total_cmp);
        let got = critical_speeds(&Model::new(&p), 0.0, 5.0 * p.omega0()).unwrap();
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-10 * w, "{g} vs {w}");
        }
    }
}

/// Cross-method: faer's stationary-frame eigenvalues mapped back (s − iω and its conjugate) are
/// the eigenvalues of the rotor's rotating-frame state matrix by the project's own QR, to
/// 64 ε ‖A‖_F (both are backward stable; the state matrix is badly scaled, ‖A‖ ≈ 2.4e6 s⁻²).
#[test]
fn cross_method_faer_stationary_vs_own_solver_rotating() {
    for p in [
        Params::paper(),
        Params::paper().with_rotor(RotorKind::Jeffcott),
    ] {
        let model = Model::new(&p);
        let nr = model.rotor_ndof();
        let bare =
            Model::from_parts(model.rotor().clone(), vec![], Imbalance::none(nr), 0.0).unwrap();
        for ratio in [0.0, 0.7, 1.0, 2.5] {
            let w = ratio * p.omega0();
            let lin = linearize::linearize_model(&bare.with_omega(w), &vec![0.0; nr]).unwrap();
            let own = eigenvalues_of(&lin.a).unwrap();
            let m = modes(&Model::new(&p), w, false).unwrap();
            let mut mapped: Vec<C> = m.iter().map(|m| m.eigenvalue - C::new(0.0, w)).collect();
            mapped.extend(m.iter().map(|m| (m.eigenvalue - C::new(0.0, w)).conj()));
            // both solvers are backward stable: eigenvalue errors of order ε‖A‖ (‖A‖ ≈ 2.4e6 here,
            // from k_c/J), so the bound is 64 ε ‖A‖_F absolute, expressed relative to the scale
            let scale = own.iter().map(|z| z.norm()).fold(1.0, f64::max);
            let tol = 64.0 * f64::EPSILON * lin.a.norm() / scale;
            assert_same_set(
                &mapped,
                &own,
                tol,
                &format!("{} at {ratio}", p.rotor().name()),
            );
        }
    }
}

/// Cross-method: the rotor-alone modes of the eigenvalue-only solve (shapes from the null
/// vector of the stationary pencil) against faer's eigenpairs of the same first-order matrix
/// (the path before): the same eigenvalues to 1e-10 of the spectral radius, and every shape the
/// displacement part of faer's eigenvector (MAC ≥ 1 − 1e-9), for the three built-in rotors,
/// damped and undamped, at rest and spinning (whirl and stability flags equal too).
#[test]
fn cross_method_eigenvalue_only_modes_vs_faer_eigenpairs() {
    let mut checked = 0;
    for p in [
        Params::paper(),
        Params::paper().with_rotor(RotorKind::Jeffcott),
        undamped(&Params::paper()),
        Params::rodrigues_2011(0.01, 0.005, 0.004, 0.7, 0.05, 2.0).unwrap(),
    ] {
        let model = Model::new(&p);
        for ratio in [0.0, 0.45, 1.0, 2.5, 7.0, 9.5] {
            let w = ratio * p.omega0();
            let new = modes(&model, w, false).unwrap();
            let old = modes_rotor_eigenpairs(&model, w).unwrap();
            assert_eq!(new.len(), old.len());
            let radius = old.iter().map(|m| m.eigenvalue.norm()).fold(0.0, f64::max);
            for (a, b) in new.iter().zip(&old) {
                let tag = format!(
                    "{} at {ratio}: {} vs {}",
                    p.rotor().name(),
                    a.eigenvalue,
                    b.eigenvalue
                );
                assert!(
                    (a.eigenvalue - b.eigenvalue).norm() <= 1e-10 * radius,
                    "{tag}"
                );
                assert_eq!(a.whirl, b.whirl, "{tag}");
                assert_eq!(a.stable, b.stable, "{tag}");
                let m = mac(&a.shape, &b.shape);
                assert!(m >= 1.0 - 1e-9, "{tag}: MAC {m}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 60, "{checked}");
}

/// Cross-method: with the balancer, the rotating-frame eigenvalues of the modes (with their
/// conjugates) are `stability::analyze`'s eigenvalues (rotor frame), and the shares add to 1.
#[test]
fn cross_method_balancer_modes_vs_stability_eigenvalues() {
    for n in [2usize, 3] {
        for ratio in [0.5, 1.5, 3.0] {
            let p = Params::paper()
                .with(Param::NBalls, n as f64)
                .unwrap()
                .with(Param::OmegaRatio, ratio)
                .unwrap();
            let m = modes(&Model::new(&p), p.omega(), true).unwrap();
            let mut ev: Vec<C> = Vec::new();
            for mode in &m {
                ev.push(mode.eigenvalue_rotating);
                if mode.eigenvalue_rotating.im != 0.0 {
                    ev.push(mode.eigenvalue_rotating.conj());
                }
                assert!((mode.rotor_share + mode.ball_share - 1.0).abs() < 1e-12);
                // the documented map: s − iω is λ or λ̄ (rotor modes), s = λ (ball-only modes)
                let s = mode.eigenvalue;
                let l = mode.eigenvalue_rotating;
                let w = C::new(0.0, p.omega());
                let d = ((s - w) - l)
                    .norm()
                    .min(((s - w) - l.conj()).norm())
                    .min((s - l).norm());
                assert!(d <= 1e-12 * (1.0 + l.norm()));
            }
            let want = analyze(&Model::new(&p)).unwrap().eigenvalues;
            assert_same_set(&ev, &want, 1e-9, &format!("n = {n}, ratio = {ratio}"));
        }
    }
}

/// Hostile input: typed errors naming the parameter.
#[test]
fn hostile_input_typed_errors() {
    let p = Params::paper();
    let opt = |e: AbbError, name: &str| match e {
        AbbError::InvalidOption { name: n, .. } => assert!(n.contains(name), "{n} vs {name}"),
        e => panic!("{e:?}"),
    };
    opt(campbell(&Model::new(&p), &[], false).unwrap_err(), "speeds");
    opt(
        campbell(&Model::new(&p), &[1.0, f64::NAN], false).unwrap_err(),
        "speeds[1]",
    );
    opt(
        campbell(&Model::new(&p), &[-1.0], false).unwrap_err(),
        "speeds[0]",
    );
    opt(
        campbell(&Model::new(&p), &[2.0, 1.0], false).unwrap_err(),
        "speeds[1]",
    );
    opt(
        campbell(&Model::new(&p), &[1.0, 1.0], false).unwrap_err(),
        "speeds[1]",
    );
    let p0 = p.with(Param::NBalls, 0.0).unwrap();
    opt(
        campbell(&Model::new(&p0), &[1.0], true).unwrap_err(),
        "balancer",
    );
    assert!(campbell(&Model::new(&p0), &[1.0], false).is_ok());
    opt(
        critical_speeds(&Model::new(&p), 10.0, 5.0).unwrap_err(),
        "hi",
    );
    opt(
        critical_speeds(&Model::new(&p), f64::NAN, 5.0).unwrap_err(),
        "lo",
    );
    opt(
        critical_speeds(&Model::new(&p), 0.0, f64::INFINITY).unwrap_err(),
        "hi",
    );
}

/// Literature: the critical speeds of the symmetric isotropic two-plane rotor that Rodrigues et
/// al. quote (2011 eq. (11) p. 8; 2008 eq. (19) p. 12; docs/rigid-two-plane-literature.md N1):
/// Ω_cyl = √(2k/M) = 1 and Ω_con = √(2kl²/(J_t − J_p)) ≃ 1.81, at their printed precision with
/// the papers' bearing damping, and undamped to 1e-10 against the closed forms (k = 0.5 N/m,
/// l = 3 m, M = 1 kg, J_t − J_p = 2.75 kg·m²). The coupled-bearing set (l_1 = 9, l_2 = 3:
/// 0.89, 4.07) is not expressible: `Params` holds symmetric bearings only.
#[test]
fn literature_rodrigues_2011_two_plane_critical_speeds() {
    let p = Params::rodrigues_2011(0.01, 0.005, 0.005, 1.0, 0.01, 3.0).unwrap();
    let got = critical_speeds(&Model::new(&p), 0.0, 3.0).unwrap();
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!(format!("{:.2}", got[0]), "1.00", "{got:?}");
    assert_eq!(format!("{:.2}", got[1]), "1.81", "{got:?}");
    let (k, l, mm, jt, jp): (f64, f64, f64, f64, f64) = (0.5, 3.0, 1.0, 3.25, 0.5);
    let want = [(2.0 * k / mm).sqrt(), (2.0 * k * l * l / (jt - jp)).sqrt()];
    let got = critical_speeds(&Model::new(&undamped(&p)), 0.0, 3.0).unwrap();
    assert_eq!(got.len(), 2, "{got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-10 * w, "{g} vs {w}");
    }
}

/// The cancel hook of `campbell_with_cancel` runs before every batch of speeds (one speed per
/// thread of rayon's current pool): on one thread before every speed — returning true at the
/// k-th call ends the diagram with `Cancelled` after k − 1 speeds — on three threads before
/// every third; never returning true gives the diagram of `campbell` exactly, the same on any
/// number of threads (and the same critical speeds).
#[test]
fn campbell_cancel_hook_is_polled_before_every_batch_and_threads_do_not_matter() {
    let p = Params::paper();
    let w0 = p.omega0();
    let speeds: Vec<f64> = (1..=20).map(|i| w0 * 0.1 * f64::from(i)).collect();
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("pool")
    };
    let one = pool(1);
    for stop_at in [1, 7, 20] {
        let mut calls = 0;
        let r = one.install(|| {
            campbell_with_cancel(&Model::new(&p), &speeds, true, &mut || {
                calls += 1;
                calls == stop_at
            })
        });
        assert!(matches!(r, Err(AbbError::Cancelled)), "{stop_at}: {r:?}");
        assert_eq!(calls, stop_at);
    }
    let mut printed = Vec::new();
    for (threads, polls) in [(1, 20), (3, 7)] {
        for balancer in [true, false] {
            let mut calls = 0;
            let c = pool(threads)
                .install(|| {
                    campbell_with_cancel(&Model::new(&p), &speeds, balancer, &mut || {
                        calls += 1;
                        false
                    })
                })
                .expect("runs");
            assert_eq!(calls, polls, "{threads} threads");
            // the same diagram (its NaN padding defeats `==`: compare the printed values)
            printed.push((balancer, format!("{c:?}")));
        }
        let crit = pool(threads)
            .install(|| critical_speeds(&Model::new(&p), 0.0, 5.0 * w0))
            .expect("critical");
        printed.push((false, format!("{crit:?}")));
    }
    let plain = campbell(&Model::new(&p), &speeds, true).expect("runs");
    assert_eq!(printed[0].1, format!("{plain:?}"));
    assert_eq!(printed[0..3], printed[3..6]);
}

//! Equations of motion: cross-method checks of the regular form.
//!
//! * regular equations against the printed polar equations (18)–(22) after the coordinate map;
//! * analytic tangents against central finite differences;
//! * the mass matrix at r = 0: finite, invertible, condition number independent of r.

mod common;

use abbsim::Model;
use abbsim::eom::{Abb, PolarState, mass_and_force, polar_accelerations, residual_tangents};
use abbsim::{AbbError, Params};
use nalgebra::DMatrix;
use rand::RngExt;

/// The test's oracle: the printed polar equations (18)–(22) of the paper, left side minus right
/// side, at a polar state and its accelerations `(r̈, ψ̈, α̈, β̈, φ̈_i)`, written out from the
/// paper independently of the library's model. Singular at r = 0 in the sense of ERRATA 6; used
/// only to verify the regular form.
fn polar_residual(p: &Params, s: &PolarState, acc: &[f64]) -> Vec<f64> {
    let n = p.n_balls();
    let (mm, m, rr, l, ei) = (
        p.mass_rotor(),
        p.mass_ball(),
        p.radius(),
        p.length(),
        p.ei(),
    );
    let (j, jz, eps, dd, ct, cr, w) = (
        p.j(),
        p.jz(),
        p.eccentricity(),
        p.drag(),
        p.c_t(),
        p.c_r(),
        p.omega(),
    );
    let mt = mm + n as f64 * m;
    let (k, kc, kr) = (12.0 * ei / l.powi(3), 6.0 * ei / (l * l), 4.0 * ei / l);
    let (r, psi, al, be) = (s.r, s.psi, s.alpha, s.beta);
    let (rd, psd, ald, bed) = (s.r_dot, s.psi_dot, s.alpha_dot, s.beta_dot);
    let (rdd, psdd, aldd, bedd) = (acc[0], acc[1], acc[2], acc[3]);
    let (sp, cp) = psi.sin_cos();
    let th = w - psd;
    let mut e = vec![0.0; n + 4];
    let mut b18 = 0.0;
    let mut b19 = 0.0;
    let (mut s2, mut c2, mut cs, mut pcs, mut ps2, mut pc2, mut us2, mut uc2, mut ucs) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let (ph, pd, pdd) = (s.phi[i], s.phi_dot[i], acc[4 + i]);
        let (sa, ca) = (ph + psi).sin_cos();
        b18 += pdd * sa + (pd + w).powi(2) * ca;
        b19 += pdd * ca - (pd + w).powi(2) * sa;
        let (si, ci) = ph.sin_cos();
        let u = 2.0 * w * pd + w * w;
        s2 += si * si;
        c2 += ci * ci;
        cs += ci * si;
        pcs += pd * ci * si;
        ps2 += pd * si * si;
        pc2 += pd * ci * ci;
        us2 += u * si * si;
        uc2 += u * ci * ci;
        ucs += u * ci * si;
        // eq. (22)
        e[4 + i] = m * rr * rr * pdd + dd * pd - m * rr * (rdd - r * th * th) * sa
            + m * rr * (-r * psdd + 2.0 * rd * th) * ca;
    }
    // eq. (18)
    e[0] = mt * (rdd - r * th * th) + ct * rd + k * r
        - kc * al * sp
        - kc * be * cp
        - m * rr * b18
        - mm * eps * w * w * cp;
    // eq. (19)
    e[1] = mt * (r * psdd - 2.0 * rd * th) - ct * r * th - kc * al * cp + kc * be * sp
        - m * rr * b19
        + mm * eps * w * w * sp;
    // eq. (20)
    let mr2 = m * rr * rr;
    let sum_pdd: f64 = acc[4..].iter().sum();
    e[2] = (j + mr2 * s2) * aldd - mr2 * bedd * cs
        + (cr + 2.0 * mr2 * pcs) * ald
        + ((jz - 2.0 * j) * w + 2.0 * mr2 * ps2) * bed
        - kc * r * sp
        + (kr + (jz - j) * w * w + mr2 * us2) * al
        + mr2 * be * (sum_pdd - ucs);
    // eq. (21)
    e[3] = -mr2 * aldd * cs + (j + mr2 * c2) * bedd - ((jz - 2.0 * j) * w + 2.0 * mr2 * pc2) * ald
        + (cr - 2.0 * mr2 * pcs) * bed
        - kc * r * cp
        - mr2 * al * ucs
        + (kr + (jz - j) * w * w + mr2 * uc2) * be;
    e
}

fn residual(p: &Params, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let d = p.ndof();
    let mut work = vec![0.0; d * d];
    let mut out = vec![0.0; d];
    Abb::new(p).residual(q, qd, qdd, &mut work, &mut out);
    out
}

/// Scale of each equation's terms, to judge "equal to rounding" relative to what is summed.
fn term_scale(p: &Params, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    // the residual of |M| |q̈| + |N| evaluated with absolute values is awkward to get exactly;
    // use the sum of the absolute values of M q̈ and the largest force terms instead.
    let (m, f) = mass_and_force(&Model::new(p), q, qd).expect("valid state");
    let d = p.ndof();
    let w = p.omega();
    let big = (p.mass_rotor() * p.eccentricity() * w * w).max(
        p.mass_ball()
            * p.radius()
            * (w + qd[4..].iter().fold(0.0f64, |a, b| a.max(b.abs()))).powi(2),
    );
    (0..d)
        .map(|i| {
            let mq: f64 = (0..d).map(|j| (m[(i, j)] * qdd[j]).abs()).sum();
            mq + f[i].abs() + if i < 2 { big } else { 0.0 }
        })
        .collect()
}

#[test]
fn regular_equations_reproduce_printed_polar_equations() {
    let mut rng = common::rng(11);
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for &n in &[1usize, 2, 3, 5] {
        for _ in 0..1500 {
            let p = common::random_params(&mut rng, n);
            let (q, qd, qdd) = common::random_state(&mut rng, &p);
            let reg = residual(&p, &q, &qd, &qdd);
            let s = PolarState::from_regular(&q, &qd);
            let (rdd, psdd) = polar_accelerations(&q, &qd, &qdd);
            let mut acc = vec![rdd, psdd, qdd[2], qdd[3]];
            acc.extend_from_slice(&qdd[4..]);
            let pol = polar_residual(&p, &s, &acc);
            let (sp, cp) = s.psi.sin_cos();
            // E_x = E18 cos ψ − E19 sin ψ, E_y = −E18 sin ψ − E19 cos ψ
            let ex = pol[0] * cp - pol[1] * sp;
            let ey = -pol[0] * sp - pol[1] * cp;
            let mut mapped = vec![ex, ey];
            mapped.extend_from_slice(&pol[2..]);
            let scale = term_scale(&p, &q, &qd, &qdd);
            for i in 0..p.ndof() {
                let err = (mapped[i] - reg[i]).abs() / scale[i];
                worst = worst.max(err);
                assert!(
                    err < 1e-11,
                    "n={n} eq {i}: polar {} vs regular {} (scale {})",
                    mapped[i],
                    reg[i],
                    scale[i]
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 6000);
    assert!(worst < 1e-11, "worst relative discrepancy {worst:e}");
}

#[test]
fn polar_state_round_trips() {
    let mut rng = common::rng(5);
    for _ in 0..1000 {
        let p = common::random_params(&mut rng, 3);
        let (q, qd, _) = common::random_state(&mut rng, &p);
        let s = PolarState::from_regular(&q, &qd);
        let (q2, qd2) = s.to_regular().expect("finite");
        for i in 0..q.len() {
            assert!(
                (q[i] - q2[i]).abs() <= 1e-14 * (q[i].abs() + p.radius()),
                "q[{i}]"
            );
            assert!(
                (qd[i] - qd2[i]).abs() <= 1e-12 * (qd[i].abs() + p.radius() * p.omega0()),
                "qd[{i}]"
            );
        }
    }
    // ψ at r = 0 is defined as 0
    let s = PolarState::from_regular(&[0.0; 6], &[0.0; 6]);
    assert_eq!((s.r, s.psi, s.psi_dot), (0.0, 0.0, 0.0));
}

#[test]
fn analytic_tangents_match_central_differences() {
    let mut rng = common::rng(23);
    let mut worst: f64 = 0.0;
    for &n in &[1usize, 2, 3, 5] {
        for _ in 0..200 {
            let p = common::random_params(&mut rng, n);
            let (q, qd, qdd) = common::random_state(&mut rng, &p);
            let (kq, cq) = residual_tangents(&Model::new(&p), &q, &qd, &qdd).expect("valid");
            let d = p.ndof();
            for (which, analytic) in [(0, &kq), (1, &cq)] {
                for j in 0..d {
                    let base = if which == 0 { &q } else { &qd };
                    // step: 1e-4 of the variable's natural scale (R/100 or 1 rad; times ω for
                    // rates), small for truncation (O(h²) ≈ 1e-8) yet far above rounding
                    let w = p.omega().max(p.omega0());
                    let natural = if j < 2 { p.radius() * 1e-2 } else { 1.0 }
                        * if which == 0 { 1.0 } else { w };
                    let h = 1e-4 * base[j].abs().max(natural);
                    let mut plus = base.clone();
                    let mut minus = base.clone();
                    plus[j] += h;
                    minus[j] -= h;
                    let (rp, rm) = if which == 0 {
                        (
                            residual(&p, &plus, &qd, &qdd),
                            residual(&p, &minus, &qd, &qdd),
                        )
                    } else {
                        (
                            residual(&p, &q, &plus, &qdd),
                            residual(&p, &q, &minus, &qdd),
                        )
                    };
                    // column scale: the largest entry of the analytic column and of the FD column
                    let fd: Vec<f64> = (0..d).map(|i| (rp[i] - rm[i]) / (2.0 * h)).collect();
                    let col_scale = (0..d)
                        .map(|i| analytic[(i, j)].abs().max(fd[i].abs()))
                        .fold(0.0, f64::max);
                    for i in 0..d {
                        let scale = col_scale.max(1e-300);
                        let err = (fd[i] - analytic[(i, j)]).abs() / scale;
                        worst = worst.max(err);
                        assert!(
                            err <= 1e-6,
                            "n={n} d{}[{i},{j}]: analytic {} fd {}",
                            if which == 0 { "q" } else { "qd" },
                            analytic[(i, j)],
                            fd[i]
                        );
                    }
                }
            }
        }
    }
    assert!(worst <= 1e-6);
}

fn cond(m: &DMatrix<f64>) -> f64 {
    let sv = m.clone().svd(false, false).singular_values;
    sv.max() / sv.min()
}

#[test]
fn mass_matrix_is_regular_at_balance() {
    let p = Params::paper();
    let phi = (
        2.0f64 / 3.0 * std::f64::consts::PI,
        -2.0f64 / 3.0 * std::f64::consts::PI,
    );
    let mut conds = Vec::new();
    for r in [0.0, 1e-16, 1e-12, 1e-8, 1e-4] {
        let q = [r, 0.0, 0.0, 0.0, phi.0, phi.1];
        let (m, _) = mass_and_force(&Model::new(&p), &q, &[0.0; 6]).expect("valid");
        assert!(m.iter().all(|v| v.is_finite()));
        let c = cond(&m);
        assert!(c.is_finite() && c < 1e5, "cond {c} at r = {r}");
        // with the units taken out (Jacobi scaling) the matrix is close to the identity
        let dinv = m.diagonal().map(|v| 1.0 / v.sqrt());
        let scaled = DMatrix::from_fn(6, 6, |i, j| dinv[i] * m[(i, j)] * dinv[j]);
        let cs = cond(&scaled);
        assert!(cs < 10.0, "scaled cond {cs} at r = {r}");
        conds.push(c);
    }
    // the mass matrix does not depend on x, y at all: identical condition numbers
    for c in &conds {
        assert_eq!(*c, conds[0]);
    }
}

#[test]
fn balanced_state_is_an_equilibrium() {
    // Σ cos φ = −Mε/(mR) = −1 and Σ sin φ = 0 at the paper's baseline: φ = ±120°.
    let p = Params::paper();
    let a = 2.0 * std::f64::consts::PI / 3.0;
    let (_, f) =
        mass_and_force(&Model::new(&p), &[0.0, 0.0, 0.0, 0.0, a, -a], &[0.0; 6]).expect("valid");
    let scale = p.mass_rotor() * p.eccentricity() * p.omega().powi(2);
    assert!(f.amax() < 1e-13 * scale, "{f}");
}

#[test]
fn bad_states_are_typed_errors() {
    let p = Params::paper();
    let e = mass_and_force(&Model::new(&p), &[0.0; 5], &[0.0; 6]).unwrap_err();
    assert!(
        matches!(e, AbbError::InvalidOption { ref name, .. } if name == "q"),
        "{e}"
    );
    let e = mass_and_force(
        &Model::new(&p),
        &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0],
        &[0.0; 6],
    )
    .unwrap_err();
    assert!(e.to_string().contains("q[1]"), "{e}");
    let mut rng = common::rng(1);
    let _ = rng.random::<f64>();
}

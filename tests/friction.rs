//! Ball friction, the static part (issue 24): the held state, the stick condition and the stick
//! set of a two-ball race.
//!
//! * analytic: the grid's required friction coefficient equals the Jeffcott closed form
//!   `max_j |Im(z e^{−iφ_j})| / (R + Re(z e^{−iφ_j}))`, `z = ω² U / (k − (M + 2m) ω² + i c ω)`, in
//!   every cell; to first order in η = μ (M + 2m)/m the worst residual whirl over the dead band
//!   of a two-ball balanced state is `μ R / min(|sin Δ/2|, |cos Δ/2|)` (Δ the angle between the
//!   balanced balls: 2 μ R at the paper's baseline), independent of speed, damping and rotor
//!   (derivation: two strips |Im(z e^{−iφ_j*})| ≤ μ R, whose rhombus has that corner);
//! * cross-method: the same worst case on the paper's rotor (tilting disk) as on the Jeffcott
//!   rotor, and the residual imbalance there equal to the whirl over the receptance.

use abbsim::core::friction::{
    dead_band_corners, freeze_speed, held, label_components, max_ratio, stick_grid,
    stick_grid_with_cancel,
};
use abbsim::{Model, Param, Params, RotorKind};

fn jeffcott(w: f64, zeta: f64) -> Params {
    Params::paper()
        .with_rotor(RotorKind::Jeffcott)
        .with(Param::OmegaRatio, w)
        .and_then(|p| p.with(Param::ZetaT, zeta))
        .expect("valid")
}

/// z of the Jeffcott rotor with both balls held at (a, b).
fn closed_form_whirl(p: &Params, f2: (f64, f64), a: f64, b: f64) -> (f64, f64) {
    let (mm, m, r, w) = (p.mass_rotor(), p.mass_ball(), p.radius(), p.omega());
    let k = 12.0 * p.ei() / p.length().powi(3);
    let (ux, uy) = (
        f2.0 + m * r * (a.cos() + b.cos()),
        f2.1 + m * r * (a.sin() + b.sin()),
    );
    let (re, im) = (k - (mm + 2.0 * m) * w * w, p.c_t() * w);
    let den = re * re + im * im;
    (
        w * w * (ux * re + uy * im) / den,
        w * w * (uy * re - ux * im) / den,
    )
}

#[test]
fn analytic_jeffcott_required_friction_in_every_cell() {
    for (w, zeta) in [(0.6, 0.01), (2.5, 0.01), (4.0, 0.2)] {
        let p = jeffcott(w, zeta);
        let model = Model::new(&p);
        let f2 = (model.imbalance().omega2[0], model.imbalance().omega2[1]);
        let n = 48;
        let g = stick_grid(&model, 0, n).expect("grid");
        let r = p.radius();
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (g.angles_a[j], g.angles_b[i]);
                let (x, y) = closed_form_whirl(&p, f2, a, b);
                let need = [a, b]
                    .iter()
                    .map(|f| {
                        let (s, c) = f.sin_cos();
                        (x * s - y * c).abs() / (r + x * c + y * s)
                    })
                    .fold(0.0, f64::max);
                let at = i * n + j;
                assert!(
                    (g.ratio[at] - need).abs() <= 1e-9 * need + 1e-15,
                    "w {w} cell ({i}, {j}): {} vs {need}",
                    g.ratio[at]
                );
                assert!((g.whirl[at] - x.hypot(y)).abs() <= 1e-10 * x.hypot(y) + 1e-18);
            }
        }
    }
}

/// The worst whirl over the dead band (the stick component holding the balanced state) on a
/// window grid about it.
fn worst_whirl(model: &Model, mu: f64, half: f64, n: usize) -> (f64, f64) {
    let phi = model.balance().expect("balanced").phi;
    let win = [
        [phi[0] - half, phi[0] + half],
        [phi[1] - half, phi[1] + half],
    ];
    let g = stick_grid_with_cancel(model, 0, n, Some(win), &mut || false).expect("grid");
    let mask: Vec<bool> = g.ratio.iter().map(|r| *r <= mu).collect();
    let label = label_components(&mask, n, false);
    let centre = label[(n / 2) * n + n / 2];
    assert!(centre >= 0, "the balanced state's cell must stick");
    let mut worst: (f64, f64) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            if label[i * n + j] == centre {
                // the dead band must lie inside the window (else the window is too small)
                assert!(
                    i > 0 && j > 0 && i + 1 < n && j + 1 < n,
                    "the dead band reaches the window's edge"
                );
                let at = i * n + j;
                if g.whirl[at] > worst.0 {
                    worst = (g.whirl[at], g.imbalance[at]);
                }
            }
        }
    }
    worst
}

#[test]
fn analytic_first_order_worst_whirl_is_independent_of_speed_damping_and_rotor() {
    // η = μ M_t / m = 1.02e-2 at μ = 1e-4 (M = 1 kg, m = 0.01 kg): the exact corners differ from
    // the first-order rhombus by about 0.1-0.45 η (independent derivation, /work/notes at the
    // time; the expansion is in η, not μ), so 1 % holds it
    let mu = 1e-4;
    let base = Params::paper();
    let r = base.radius();
    // the paper's baseline: b = M ε / (m R) = 1, balls at ±120°, Δ = 240°: μR / |cos 120°|
    let expect = 2.0 * mu * r;
    for kind in [RotorKind::Jeffcott, RotorKind::StodolaGreen] {
        for (w, zeta) in [(1.5, 0.01), (3.0, 0.01), (6.0, 0.01), (3.0, 0.1)] {
            let p = base
                .with_rotor(kind)
                .with(Param::OmegaRatio, w)
                .and_then(|p| p.with(Param::ZetaT, zeta))
                .expect("valid");
            let model = Model::new(&p);
            let corners = dead_band_corners(&model, 0, mu).expect("corners");
            let worst = corners.iter().map(|c| c.whirl).fold(0.0, f64::max);
            assert!(
                (worst / expect - 1.0).abs() <= 0.01,
                "{kind:?} w {w} zeta {zeta}: worst whirl {worst:e} m vs first order {expect:e} m"
            );
            // the two corners along the imbalance line sit at μR / |sin 120°|
            let least = corners
                .iter()
                .map(|c| c.whirl)
                .fold(f64::INFINITY, f64::min);
            let side = mu * r / (120f64.to_radians().sin());
            assert!((least / side - 1.0).abs() <= 0.01, "{least:e} vs {side:e}");
            // cross-method: a window grid about the balanced state finds its largest whirl just
            // inside the corners (its cells miss the sharp corners by up to a few cell widths)
            let k = 12.0 * p.ei() / p.length().powi(3);
            let mt = p.mass_rotor() + 2.0 * p.mass_ball();
            let om = p.omega();
            let g = om * om / (k - mt * om * om).hypot(p.c_t() * om);
            let half = 4.0 * expect / (g * p.mass_ball() * r);
            let (grid, imb) = worst_whirl(&model, mu, half, 201);
            assert!(
                grid <= worst * (1.0 + 1e-9) && grid >= 0.9 * worst,
                "{kind:?} w {w}: grid {grid:e} vs corners {worst:e}"
            );
            if kind == RotorKind::Jeffcott {
                // the residual imbalance is the whirl over the receptance
                assert!(
                    (imb - grid / g).abs() <= 1e-9 * imb,
                    "{imb} vs {}",
                    grid / g
                );
                for c in &corners {
                    assert!((c.imbalance - c.whirl / g).abs() <= 1e-9 * c.imbalance);
                }
            }
        }
    }
}

#[test]
fn hostile_corner_input_is_refused_by_name() {
    let model = Model::new(&Params::paper());
    for mu in [0.0, -1e-3, f64::NAN, 2.0] {
        let e = dead_band_corners(&model, 0, mu).unwrap_err().to_string();
        assert!(e.contains("`mu_static`"), "{e}");
    }
    let e = dead_band_corners(&model, 3, 1e-3).unwrap_err().to_string();
    assert!(e.contains("`race`"), "{e}");
}

#[test]
fn analytic_zero_friction_holds_only_the_balanced_state() {
    // the held torques vanish at the balanced state and nowhere near it
    let p = jeffcott(3.0, 0.01);
    let model = Model::new(&p);
    let phi = model.balance().expect("balanced").phi;
    let h = held(&model, &phi).expect("held");
    assert!(h.ratio.iter().all(|r| *r <= 1e-13), "{:?}", h.ratio);
    let h = held(&model, &[phi[0] + 1e-6, phi[1]]).expect("held");
    assert!(h.ratio.iter().any(|r| *r > 1e-9), "{:?}", h.ratio);
}

/// The freeze speed of the Jeffcott rotor against the closed form of friction/freeze.rs: every
/// configuration sticks iff `√(1 + μ²)|G|(|f2| + m R) + m R(|Im G| − μ Re G) ≤ μ R` (n = 2), and
/// the largest required coefficient `max_ratio` equals the μ at which that holds with equality.
#[test]
fn analytic_jeffcott_freeze_speed_closed_form() {
    for (mu, zeta) in [(1e-3f64, 0.01), (1e-2, 0.01), (1e-2, 0.2)] {
        let p = jeffcott(1.0, zeta);
        let model = Model::new(&p);
        let (mm, m, r) = (p.mass_rotor(), p.mass_ball(), p.radius());
        let k = 12.0 * p.ei() / p.length().powi(3);
        let f2 = model.imbalance().omega2[0].hypot(model.imbalance().omega2[1]);
        let c = p.c_t();
        let h = |w: f64| {
            let (re, im) = (k - (mm + 2.0 * m) * w * w, c * w);
            let den = re * re + im * im;
            let (gr, gi) = (w * w * re / den, -w * w * im / den);
            (1.0 + mu * mu).sqrt() * gr.hypot(gi) * (f2 + m * r) + m * r * (gi.abs() - mu * gr)
                - mu * r
        };
        // the closed form's root by bisection below ω0 (h < 0 at low speed)
        let w0 = p.omega0();
        let (mut a, mut b) = (1e-3 * w0, w0);
        assert!(h(a) < 0.0 && h(b) > 0.0);
        while b - a > 1e-13 * b {
            let mid = 0.5 * (a + b);
            if h(mid) > 0.0 { b = mid } else { a = mid }
        }
        let exact = 0.5 * (a + b);
        let got = freeze_speed(&model, 0, mu, 0.01 * w0, 2.0 * w0, 45, &mut || false)
            .expect("freeze")
            .expect("found");
        assert!(
            (got / exact - 1.0).abs() <= 1e-7,
            "mu {mu} zeta {zeta}: freeze {got} vs closed form {exact} rad/s"
        );
        // at that speed the largest required coefficient is mu itself
        let (top, _) = max_ratio(&model.with_omega(exact), 0, 45).expect("max");
        assert!((top / mu - 1.0).abs() <= 1e-7, "{top} vs {mu}");
    }
    // refusals: the range, mu, and a range that starts above the freeze speed
    let model = Model::new(&jeffcott(1.0, 0.01));
    let w0 = Params::paper().omega0();
    for (lo, hi) in [(0.0, 1.0), (2.0, 1.0), (1.0, f64::INFINITY)] {
        let e = freeze_speed(&model, 0, 1e-3, lo, hi, 16, &mut || false).unwrap_err();
        assert!(e.to_string().contains("`omega`"), "{e}");
    }
    let e = freeze_speed(&model, 0, 0.0, 1.0, 2.0, 16, &mut || false).unwrap_err();
    assert!(e.to_string().contains("`mu_static`"), "{e}");
    let e = freeze_speed(&model, 0, 1e-3, w0, 2.0 * w0, 16, &mut || false).unwrap_err();
    assert!(e.to_string().contains("already slips"), "{e}");
}

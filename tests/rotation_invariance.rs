//! Rotation invariance (issue 21, item 4): an axisymmetric rotor's equations must not depend on
//! where the spinning x axis points. Turning the whole configuration about the spin axis by γ —
//! the imbalance phases + γ (`Imbalance::add_static` / `add_couple`), every node's translation
//! and tilt pair rotated by γ, the ball angles φ_i + γ, the rates likewise — must give the same
//! motion, turned by γ, for every rotor, at constant spin and during a run-up.
//!
//! The turned models are built through the model layer: `Model::from_parts` with the built-in
//! rotor's `LinearRotor`, its races and the imbalance rebuilt at the turned phases (at γ = 0
//! equal to the built-in imbalance). Motions: DOP853 with a fixed step 0.01/ω0 over 200/ω0, so
//! both runs take the same steps and differ only by rounding where the equations are
//! equivariant. Each comparison carries two controls of how much the motion amplifies rounding:
//! a "twin" run from the start changed by 1e-14 relative, and a turn by γ = π (for which even the
//! printed ball term below is equivariant). The set-ups are chosen where that amplification is
//! small (the two-plane rotor's ball motion through its critical speeds turns 1e-14 into 5e-3
//! within 200/ω0, so its run-up is 4 → 5 ω0).
//!
//! Findings (docs/spin-euler-terms.md, "Rotation invariance"):
//!
//! * Exact — residuals to 1e-13 of their scale, motions to 1e-9 relative (observed ≤ 3.4e-10, at
//!   the twin runs' level): the Stodola–Green rotor alone, the Jeffcott rotor and the compact
//!   rigid two-plane rotor with their balls, at constant spin and during run-ups. With the
//!   Euler-angle form (A) that Stodola–Green had before issue 21 its run-up was not: turning by
//!   γ = 0.7 changed the motion by 1.9 % of the peak deflection (rotor alone, 0.2 → 1.7 ω0 in
//!   200/ω0); the residual, motion and symmetrised tests below failed on that code.
//! * Not exact, and kept: the paper's printed constant-spin terms (eqs. 20–21 as derived, ERRATA
//!   5) carry m R² β Σφ̈_i in the α row and no α Σφ̈_i in the β row (m R² φ̇ α̇β in the kinetic
//!   energy: the ball angle is measured from the x'' axis of the Euler sequence, which does not
//!   turn with the configuration). Its symmetric part ½ m R² Σφ̈_i (β, α) is not equivariant: the
//!   residual of a turned state differs from the turned residual by exactly
//!   ½ m R² Σφ̈ (P R − R P)(α, β), P = [[0, 1], [1, 0]]. So the equations are exact for the rotor
//!   alone and wherever Σφ̈_i = 0 per tilting race (balls at rest or circulating uniformly
//!   relative to the rotor), and not when the balls accelerate relative to the tilted disk, even
//!   at constant spin. Measured (largest deviation of the deflection relative to its peak,
//!   γ = 0.7 / −2.3): Stodola–Green with two balls from a small start 1.4e-4 / 1.5e-4 at 1.7 ω0
//!   and 2.6e-2 / 3.1e-2 during 0.2 → 1.7 ω0; from the paper's initial state (18° tilt)
//!   1.0e-1 / 1.2e-1 and 3.0e-2 / 3.5e-2; the two-plane rotor with tilted-plane terms 5.8e-3 /
//!   6.1e-3 at 5 ω0 and 0.42 during 4 → 5 ω0. With the term replaced by its equivariant part
//!   ½ m R² Σφ̈ (β, −α) (the fully rotation-invariant Lagrangian: the invariant spin angle
//!   prescribed, the same ball angles; `Symmetrised` below) the same motions are exact: nothing
//!   else breaks it.

use std::f64::consts::{FRAC_PI_2, PI};

use abbsim::integrate::{Method, SimOptions, Solution, paper_initial_state, simulate_system};
use abbsim::model::{Imbalance, MechanicalSystem, Model, RotorKind, SpinState, rigid_two_plane};
use abbsim::spin::Scheduled;
use abbsim::{Param, Params, Spin};

fn never() -> impl FnMut() -> bool {
    || false
}

/// The pairs (u, v) of a model that turn with the spin: frame pairs, node translations, tilts.
fn pairs(m: &Model) -> Vec<[usize; 2]> {
    let r = m.rotor();
    let mut out: Vec<[usize; 2]> = r.frame_pairs.clone();
    for n in &r.nodes {
        for p in std::iter::once(n.translation).chain(n.tilt) {
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    out
}

/// Turn by γ: coordinates (`angles`: ball angles + γ) or a vector that transforms like the
/// rates, accelerations and residual rows (ball entries unchanged).
fn rotate(m: &Model, gamma: f64, v: &[f64], angles: bool) -> Vec<f64> {
    let (s, c) = gamma.sin_cos();
    let mut out = v.to_vec();
    for [a, b] in pairs(m) {
        out[a] = c * v[a] - s * v[b];
        out[b] = s * v[a] + c * v[b];
    }
    if angles {
        for k in m.rotor_ndof()..m.ndof() {
            out[k] = v[k] + gamma;
        }
    }
    out
}

fn rotate_state(m: &Model, gamma: f64, y: &[f64]) -> Vec<f64> {
    let d = m.ndof();
    let mut out = rotate(m, gamma, &y[..d], true);
    out.extend(rotate(m, gamma, &y[d..], false));
    out
}

/// The imbalance of the built-in model of `p`, rebuilt at its phases turned by γ.
fn imbalance(p: &Params, built: &Model, gamma: f64) -> Imbalance {
    let r = built.rotor();
    let mut imb = Imbalance::none(r.ndof());
    let m_eps = p.mass_rotor() * p.eccentricity();
    match p.rotor() {
        RotorKind::StodolaGreen | RotorKind::Jeffcott => {
            imb.add_static(r, 0, m_eps, gamma).expect("valid");
        }
        RotorKind::RigidTwoPlane => {
            imb.add_static(r, 0, m_eps, p.imbalance_phase() + gamma)
                .expect("valid");
            // the couple χ(J_t − J_p) acts on row b: phase π/2 of the tilt pair (a, b)
            let moment = p.couple() * (p.j() - p.jz());
            imb.add_couple(r, 0, moment, FRAC_PI_2 + gamma)
                .expect("valid");
        }
    }
    imb.polar_inertia = built.imbalance().polar_inertia;
    imb
}

/// The built-in model's parts with the imbalance turned by γ.
fn turned(p: &Params, built: &Model, gamma: f64) -> Model {
    Model::from_parts(
        built.rotor().clone(),
        built.races().to_vec(),
        imbalance(p, built, gamma),
        built.omega(),
    )
    .expect("valid")
}

/// The paper's rotor with J_z = 0.7 M R² (≠ 2J, so that its gyroscopic and Euler terms are not
/// zero) and `n` balls.
fn stodola_green(n: usize) -> Params {
    Params::paper()
        .with(Param::PolarInertiaRatio, 0.7)
        .expect("valid")
        .with(Param::NBalls, n as f64)
        .expect("valid")
}

/// The two-plane rotor with static and couple imbalance and four balls, in a well-conditioned
/// regime (ω = 5 ω0, drag ratio 0.1: its ball motion at lower speeds amplifies rounding by
/// 1e9 within 200/ω0, which would hide what is tested).
fn two_plane() -> Params {
    Params::rodrigues_2011(0.01, 0.02, 0.01, 0.7, 0.1, 5.0).expect("valid")
}

/// The models of the test: name, params, model (with tilted-plane ball terms or not).
fn models() -> Vec<(&'static str, Params, Model)> {
    let two = two_plane();
    vec![
        (
            "stodola-green, no balls",
            stodola_green(0),
            Model::new(&stodola_green(0)),
        ),
        (
            "stodola-green, 3 balls",
            stodola_green(3),
            Model::new(&stodola_green(3)),
        ),
        (
            "jeffcott, 2 balls",
            stodola_green(2).with_rotor(RotorKind::Jeffcott),
            Model::new(&stodola_green(2).with_rotor(RotorKind::Jeffcott)),
        ),
        ("rigid-two-plane", two, Model::new(&two)),
        (
            "rigid-two-plane with tilted-plane terms",
            two,
            rigid_two_plane::model_with_tilt_terms(&two, true).expect("valid"),
        ),
    ]
}

#[test]
fn analytic_rebuilt_imbalance_at_zero_turn_is_the_built_in_one() {
    for (name, p, built) in models() {
        let imb = imbalance(&p, &built, 0.0);
        let scale = built
            .imbalance()
            .omega2
            .iter()
            .chain(&built.imbalance().omega_dot)
            .fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(scale > 0.0, "{name}");
        for (a, b) in [
            (&imb.omega2, &built.imbalance().omega2),
            (&imb.omega_dot, &built.imbalance().omega_dot),
        ] {
            for (x, y) in a.iter().zip(b.iter()) {
                assert!((x - y).abs() <= 1e-15 * scale, "{name}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn analytic_residuals_are_equivariant_but_for_the_printed_ball_term() {
    // R_γ(turned q, q̇, q̈) − turned R_0(q, q̇, q̈) at random states, spins and accelerations:
    // zero to rounding for every rotor, except exactly ½ m R² Σφ̈ (P R − R P)(a, b) in the tilt
    // rows of a race with tilted-plane terms (the printed m R² b Σφ̈ of row a, eq. 20)
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for (name, p, built) in models() {
        let base = turned(&p, &built, 0.0);
        let d = base.ndof();
        let nr = base.rotor_ndof();
        let mut largest = 0.0f64;
        for trial in 0..12 {
            let q: Vec<f64> = (0..d)
                .map(|k| if k < nr { 0.02 * rnd() } else { 3.0 * rnd() })
                .collect();
            let qd: Vec<f64> = (0..d)
                .map(|k| if k < nr { rnd() } else { 50.0 * rnd() })
                .collect();
            let mut qdd: Vec<f64> = (0..d).map(|_| 100.0 * rnd()).collect();
            if trial % 3 == 0 {
                // balls without angular acceleration relative to the rotor
                for k in nr..d {
                    qdd[k] = 0.0;
                }
            }
            let spin = SpinState {
                omega: p.omega0() * (1.0 + rnd().abs()),
                omega_dot: if trial % 2 == 0 { 0.0 } else { 1e3 * rnd() },
                theta: 0.0,
            };
            let (mut work, mut r0) = (vec![0.0; d * d], vec![0.0; d]);
            base.residual_spin(spin, &q, &qd, &qdd, &mut work, &mut r0);
            let scale = r0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for gamma in [0.7, -2.3, 2.0] {
                let m = turned(&p, &built, gamma);
                let mut rg = vec![0.0; d];
                m.residual_spin(
                    spin,
                    &rotate(&base, gamma, &q, true),
                    &rotate(&base, gamma, &qd, false),
                    &rotate(&base, gamma, &qdd, false),
                    &mut work,
                    &mut rg,
                );
                let want = rotate(&base, gamma, &r0, false);
                // the predicted defect of the printed ball term
                let mut defect = vec![0.0; d];
                for (k, race) in base.races().iter().enumerate() {
                    let node = &base.rotor().nodes[race.node];
                    if let (true, Some([a, b])) = (race.tilt_terms, node.tilt) {
                        let first = base.first_ball(k).expect("valid");
                        let spdd: f64 = qdd[first..first + race.n_balls].iter().sum();
                        let h = 0.5 * race.ball_mass * race.radius * race.radius * spdd;
                        let (s, c) = gamma.sin_cos();
                        let (al, be) = (q[a], q[b]);
                        let (ra, rb) = (c * al - s * be, s * al + c * be); // R v
                        // P R v − R P v
                        defect[a] += h * (rb - (c * be - s * al));
                        defect[b] += h * (ra - (s * be + c * al));
                    }
                }
                for i in 0..d {
                    let dev = rg[i] - want[i];
                    assert!(
                        (dev - defect[i]).abs() <= 1e-13 * scale,
                        "{name}, trial {trial}, gamma {gamma}, row {i}: deviation {dev:e}, \
                         predicted {:e} (scale {scale:e})",
                        defect[i]
                    );
                }
                let big = defect.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                largest = largest.max(big / scale);
            }
        }
        // the printed term does break it where it is (the check above is not vacuous)
        let tilted = built.races().iter().any(|r| r.tilt_terms && r.n_balls > 0);
        assert_eq!(
            largest > 1e-9,
            tilted,
            "{name}: largest defect {largest:e} of the scale"
        );
    }
}

fn opts(t_end: f64, n_out: usize, dt: f64) -> SimOptions {
    let mut o = SimOptions::new(t_end);
    o.method = Method::Dop853;
    o.dt = Some(dt);
    o.t_eval = Some(
        (0..=n_out)
            .map(|k| k as f64 * t_end / n_out as f64)
            .collect(),
    );
    o
}

/// The printed ball term m R² b Σφ̈ of row a (tilted races) replaced by its equivariant part
/// ½ m R² Σφ̈ (b, −a) in rows (a, b): the Lagrangian with the rotation-invariant spin angle
/// prescribed and the same ball angles, fully invariant (`test_sympy_spin.py`,
/// `test_analytic_form_b_is_rotation_invariant_but_for_the_printed_ball_term`).
struct Symmetrised<'a> {
    inner: Scheduled<'a>,
    /// (a, b, first ball, n balls, m R²)
    races: Vec<(usize, usize, usize, usize, f64)>,
}

impl<'a> Symmetrised<'a> {
    fn new(m: &'a Model, spin: &Spin) -> Self {
        let races = m
            .races()
            .iter()
            .enumerate()
            .filter_map(|(k, r)| {
                let tilt = m.rotor().nodes[r.node].tilt.filter(|_| r.tilt_terms)?;
                Some((
                    tilt[0],
                    tilt[1],
                    m.first_ball(k).expect("valid"),
                    r.n_balls,
                    r.ball_mass * r.radius * r.radius,
                ))
            })
            .collect();
        Symmetrised {
            inner: Scheduled::for_model(m, spin).expect("valid"),
            races,
        }
    }
}

impl MechanicalSystem for Symmetrised<'_> {
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    fn n_balls(&self) -> usize {
        self.inner.n_balls()
    }
    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.inner.mass_force(t, q, qd, mass, force);
        let d = self.ndof();
        for &(a, b, first, n, mr2) in &self.races {
            for i in first..first + n {
                mass[a * d + i] -= 0.5 * mr2 * q[b];
                mass[b * d + i] -= 0.5 * mr2 * q[a];
            }
        }
    }
    fn tangents(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        self.inner.tangents(t, q, qd, qdd, dq, dqd);
        let d = self.ndof();
        for &(a, b, first, n, mr2) in &self.races {
            let s: f64 = qdd[first..first + n].iter().sum();
            dq[a * d + b] -= 0.5 * mr2 * s;
            dq[b * d + a] -= 0.5 * mr2 * s;
        }
    }
    fn breakpoints(&self) -> &[f64] {
        self.inner.breakpoints()
    }
    fn begin_step(&self, t: f64) {
        self.inner.begin_step(t)
    }
}

fn run<S: MechanicalSystem>(sys: &S, y0: &[f64], o: &SimOptions) -> Solution {
    let s = simulate_system(sys, y0, o, &mut never()).expect("valid");
    assert!(s.success, "{}", s.message);
    s
}

/// Largest deviation of run `b` (turned model) from run `a` turned by γ: (translation relative
/// to the peak deflection, tilt relative to the peak tilt (0 without tilt), ball angles in rad).
fn deviation(m: &Model, gamma: f64, a: &Solution, b: &Solution) -> [f64; 3] {
    let node = &m.rotor().nodes[0];
    let [u, v] = node.translation;
    let (mut pk_r, mut pk_t) = (0.0f64, 0.0f64);
    let (mut dr, mut dt, mut dphi) = (0.0f64, 0.0f64, 0.0f64);
    for (qa, qb) in a.q.iter().zip(&b.q) {
        let qa = rotate(m, gamma, qa, true);
        pk_r = pk_r.max(qa[u].hypot(qa[v]));
        dr = dr.max((qa[u] - qb[u]).hypot(qa[v] - qb[v]));
        if let Some([ta, tb]) = node.tilt {
            pk_t = pk_t.max(qa[ta].hypot(qa[tb]));
            dt = dt.max((qa[ta] - qb[ta]).hypot(qa[tb] - qb[tb]));
        }
        for k in m.rotor_ndof()..m.ndof() {
            let e = (qa[k] - qb[k] + PI).rem_euclid(2.0 * PI) - PI;
            dphi = dphi.max(e.abs());
        }
    }
    [dr / pk_r, if pk_t > 0.0 { dt / pk_t } else { 0.0 }, dphi]
}

/// A small start: r ≈ 0.11 mm, tilt ≈ 0.011 rad with α̇ = 0.3 rad/s, balls spread.
fn small_start(m: &Model) -> Vec<f64> {
    let d = m.ndof();
    let nr = m.rotor_ndof();
    let mut y = vec![0.0; 2 * d];
    let node = &m.rotor().nodes[0];
    y[node.translation[0]] = 1e-4;
    y[node.translation[1]] = -0.5e-4;
    if let Some([a, b]) = node.tilt {
        y[a] = 0.01;
        y[b] = -0.004;
        y[d + a] = 0.3;
    }
    for k in nr..d {
        y[k] = 0.7 + 1.9 * (k - nr) as f64;
    }
    y
}

/// The spins of the motion tests, as ratios of ω0: constant `w`, and a ramp `lo` → `w` over
/// the run.
fn spins(p: &Params, (lo, w): (f64, f64), t_end: f64) -> [(&'static str, Spin); 2] {
    let w0 = p.omega0();
    [
        ("constant", Spin::constant(w * w0).expect("valid")),
        (
            "run-up",
            Spin::ramp(lo * w0, w * w0, t_end, 0.0).expect("valid"),
        ),
    ]
}

/// The speeds of the motion tests (ratios of ω0): the paper's rotor and Jeffcott constant 1.7,
/// run-up 0.2 → 1.7 (through the critical speed); the two-plane rotor constant 5, run-up 4 → 5
/// (from lower speeds its ball motion amplifies a relative change of 1e-14 in the start to 5e-3
/// within 200/ω0: ill-conditioned, it would measure that instead).
fn speeds(p: &Params) -> (f64, f64) {
    if p.rotor() == RotorKind::RigidTwoPlane {
        (4.0, 5.0)
    } else {
        (0.2, 1.7)
    }
}

/// Deviations of the turned runs, for each spin and γ, with a `wrap` of the scheduled system.
fn turned_runs<F>(p: &Params, built: &Model, y0: &[f64], wrap: F) -> Vec<(String, [f64; 3])>
where
    F: Fn(&Model, &Spin, &[f64], &SimOptions) -> Solution,
{
    let w0 = p.omega0();
    let t_end = 200.0 / w0;
    let o = opts(t_end, 400, 0.01 / w0);
    let base = turned(p, built, 0.0);
    let mut out = Vec::new();
    for (sname, spin) in spins(p, speeds(p), t_end) {
        let a = wrap(&base, &spin, y0, &o);
        // conditioning: the same run from a start changed by 1e-14 relative
        let y1: Vec<f64> = y0.iter().map(|v| v * (1.0 + 1e-14)).collect();
        let twin = wrap(&base, &spin, &y1, &o);
        out.push((format!("{sname}, twin"), deviation(&base, 0.0, &a, &twin)));
        for gamma in [0.7, -2.3, PI] {
            let m = turned(p, built, gamma);
            let b = wrap(&m, &spin, &rotate_state(&base, gamma, y0), &o);
            out.push((
                format!("{sname}, gamma {gamma:.3}"),
                deviation(&base, gamma, &a, &b),
            ));
        }
    }
    out
}

fn show(dev: &[f64; 3]) -> String {
    format!(
        "r {:.2e}, tilt {:.2e}, phi {:.2e} rad",
        dev[0], dev[1], dev[2]
    )
}

fn scheduled(m: &Model, spin: &Spin, y0: &[f64], o: &SimOptions) -> Solution {
    run(&Scheduled::for_model(m, spin).expect("valid"), y0, o)
}

#[test]
fn analytic_motions_without_tilted_races_are_equivariant() {
    // the Stodola–Green rotor alone (fails before form (B): 2.4 % during the run-up), the
    // Jeffcott rotor with its balls, the two-plane rotor (compact form) with its balls
    for (name, p, built) in models() {
        if built.races().iter().any(|r| r.tilt_terms && r.n_balls > 0) {
            continue;
        }
        let y0 = small_start(&built);
        for (what, dev) in turned_runs(&p, &built, &y0, scheduled) {
            eprintln!("{name}, {what}: {}", show(&dev));
            assert!(dev.iter().all(|v| *v <= 1e-9), "{name}, {what}: {dev:?}");
        }
    }
}

#[test]
fn analytic_stodola_green_with_the_ball_term_symmetrised_is_equivariant() {
    // with the printed m R² β Σφ̈ replaced by its equivariant part, the paper's rotor with its
    // balls (and the two-plane rotor with tilted-plane terms) is equivariant at constant spin
    // and during a run-up: the Euler terms of form (B), the ball forces, everything else is
    let sym =
        |m: &Model, spin: &Spin, y0: &[f64], o: &SimOptions| run(&Symmetrised::new(m, spin), y0, o);
    let sg = stodola_green(2);
    let two = two_plane();
    let cases = [
        (
            "stodola-green, 2 balls, small start",
            sg,
            Model::new(&sg),
            small_start(&Model::new(&sg)),
        ),
        (
            "stodola-green, 2 balls, paper's start",
            sg,
            Model::new(&sg),
            paper_initial_state(&Model::new(&sg)),
        ),
        (
            "rigid-two-plane with tilted-plane terms",
            two,
            rigid_two_plane::model_with_tilt_terms(&two, true).expect("valid"),
            small_start(&Model::new(&two)),
        ),
    ];
    for (name, p, built, y0) in cases {
        for (what, dev) in turned_runs(&p, &built, &y0, sym) {
            eprintln!("{name} (symmetrised), {what}: {}", show(&dev));
            assert!(dev.iter().all(|v| *v <= 1e-9), "{name}, {what}: {dev:?}");
        }
    }
}

#[test]
fn cross_method_printed_ball_term_breaks_equivariance_by_a_measured_amount() {
    // The printed equations, the same motions as the symmetrised test: equivariant for γ = π
    // (P commutes with −I; the control), not for γ = 0.7, −2.3. Measured largest deviation of
    // the deflection relative to its peak, over 200/ω0 (DOP853, fixed step 0.01/ω0):
    //
    //   case                                        constant        run-up
    //   stodola-green, 2 balls, small start         1.44e-4 1.51e-4 2.59e-2 3.09e-2
    //   stodola-green, 2 balls, paper's start       1.02e-1 1.19e-1 2.97e-2 3.48e-2
    //   rigid-two-plane with tilted-plane terms     5.83e-3 6.05e-3 4.17e-1 4.22e-1
    //
    // (speeds: Stodola–Green 1.7 ω0 and 0.2 → 1.7 ω0, two-plane 5 ω0 and 4 → 5 ω0). From the
    // paper's start (18° tilt) the ball angles slip by up to ~π against each other during the
    // transient; both runs settle to the same balanced set of angles (sometimes with the two
    // balls exchanged). The bands below are a factor 3 around these numbers.
    let sg = stodola_green(2);
    let two = two_plane();
    let cases = [
        (
            "stodola-green, 2 balls, small start",
            sg,
            Model::new(&sg),
            small_start(&Model::new(&sg)),
            [1.44e-4f64, 1.51e-4, 2.59e-2, 3.09e-2],
        ),
        (
            "stodola-green, 2 balls, paper's start",
            sg,
            Model::new(&sg),
            paper_initial_state(&Model::new(&sg)),
            [1.02e-1, 1.19e-1, 2.97e-2, 3.48e-2],
        ),
        (
            "rigid-two-plane with tilted-plane terms",
            two,
            rigid_two_plane::model_with_tilt_terms(&two, true).expect("valid"),
            small_start(&Model::new(&two)),
            [5.83e-3, 6.05e-3, 4.17e-1, 4.22e-1],
        ),
    ];
    for (name, p, built, y0, measured) in cases {
        let runs = turned_runs(&p, &built, &y0, scheduled);
        for (what, dev) in &runs {
            eprintln!("{name} (printed), {what}: {}", show(dev));
        }
        for (k, spin) in ["constant", "run-up"].iter().enumerate() {
            let get = |tail: &str| {
                runs.iter()
                    .find(|(w, _)| w.starts_with(spin) && w.ends_with(tail))
                    .map(|(_, d)| *d)
                    .expect("valid")
            };
            // the control: rounding, amplified by the motion (twin: a start changed by 1e-14)
            for tail in ["twin", "3.142"] {
                let dev = get(tail);
                assert!(
                    dev.iter().all(|v| *v <= 1e-7),
                    "{name}, {spin}, {tail}: {dev:?}"
                );
            }
            let (lo, hi) = (
                measured[2 * k].min(measured[2 * k + 1]) / 3.0,
                measured[2 * k].max(measured[2 * k + 1]) * 3.0,
            );
            for tail in ["0.700", "-2.300"] {
                let r = get(tail)[0];
                assert!(
                    r > lo && r < hi,
                    "{name}, {spin}, gamma {tail}: {r:e} not in [{lo:e}, {hi:e}]"
                );
            }
        }
    }
}

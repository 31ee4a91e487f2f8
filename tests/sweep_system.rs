//! Stability maps over the named quantities of a machine of one's own ([`abbsim::system::System`],
//! issue 22 item 4): a preset given as a system maps like its parameter set; a map over a matrix
//! scale and the spin speed agrees with the stability analysis cell by cell (also where the
//! balanced state has a residual whirl and so depends on ω, which the row cache must not
//! reuse); hostile quantities are refused with typed errors.

use abbsim::core::stability::{abscissa_and_verdict, analyze};
use abbsim::sweep::fill::{CellVerdict, FillOptions};
use abbsim::sweep::grid::{Axis, Grid};
use abbsim::sweep::method::{self, Method};
use abbsim::system::{Quantity, System};
use abbsim::{AbbError, Param, Params};

fn opts() -> FillOptions {
    FillOptions::default().threads(Some(2))
}

/// The paper's rotor as a system gives the map of the parameter set over (ω, ball mass): the
/// parameter axes ω (rad/s) and m (kg), the system's `omega` and `balancers[0].ball_mass` with
/// the same values, the ball masses chosen as m/M ratios times M. (The parameter `mass_ratio`
/// keeps the drag ratio D/(m R² ω0), so it scales the drag with m: its map is not one over the
/// ball mass alone.) Same verdict in every cell with both methods, the full abscissa to 1e-9 of
/// ω0 (the system takes the general path: its own scaling, the general polynomial;
/// tests/own_rotor.rs bounds the eigenvalues to 1e-10 of the spectral radius).
#[test]
fn cross_method_preset_as_system_maps_like_its_params() {
    let p = Params::paper();
    let w0 = p.omega0();
    let big_m = p.mass_rotor();
    let omegas: Vec<f64> = (0..24).map(|i| w0 * (0.1 + 0.2 * i as f64)).collect();
    let ratios = [0.004, 0.008, 0.012, 0.02, 0.03, 0.045];
    let px = Axis::from_values(Param::Omega, omegas.clone()).expect("x");
    let masses: Vec<f64> = ratios.iter().map(|r| r * big_m).collect();
    let py = Axis::from_values(Param::MassBall, masses.clone()).expect("y");
    let pg = Grid::new(p, px, py).expect("grid");
    let sys = System::from_params(&p).expect("system");
    let sx = Axis::from_values(sys.quantity("omega").expect("q"), omegas).expect("x");
    let sy =
        Axis::from_values(sys.quantity("balancers[0].ball_mass").expect("q"), masses).expect("y");
    let sg = Grid::new(sys, sx, sy).expect("grid");
    // cell by cell, the system is the parameter set's preset
    for iy in 0..ratios.len() {
        for ix in [0, 7, 23] {
            let want = System::from_params(&pg.cell_params(iy, ix).expect("p")).expect("s");
            assert_eq!(sg.cell_params(iy, ix).expect("s"), want, "({iy}, {ix})");
        }
    }
    let mut kinds = std::collections::HashSet::new();
    for m in [Method::Full, Method::Fast] {
        let a = method::fill(&pg, m, &opts(), &mut |_, _| false).expect("params map");
        let b = method::fill(&sg, m, &opts(), &mut |_, _| false).expect("system map");
        assert_eq!(a.failures, 0, "{:?}", a.first_failure);
        assert_eq!(b.failures, 0, "{:?}", b.first_failure);
        assert_eq!(a.verdict, b.verdict, "{m:?}");
        if m == Method::Full {
            for (x, y) in a.abscissa.iter().zip(&b.abscissa) {
                assert!(
                    x.is_nan() && y.is_nan() || (x - y).abs() <= 1e-9 * w0,
                    "{x} vs {y}"
                );
            }
        }
        kinds.extend(a.verdict.iter().copied());
    }
    // the map is not trivial: stable, unstable and no-equilibrium cells
    for v in [
        CellVerdict::Stable,
        CellVerdict::Unstable,
        CellVerdict::NoEquilibrium,
    ] {
        assert!(kinds.contains(&v), "{v:?} missing: {kinds:?}");
    }
}

/// A system whose balancer sits 2 cm off the imbalance's plane (the paper's rotor tilts at the
/// disk): its balanced state has a residual whirl that depends on ω.
fn off_plane() -> System {
    let mut s = System::from_params(&Params::paper()).expect("system");
    s.balancers[0].offset = 0.02;
    System::new(s.rotor, s.balancers, s.imbalances, s.omega).expect("off-plane system")
}

/// A map over `rotor.K` × `omega` of a rotor from matrices: every cell's verdict is
/// `stability::analyze` of that cell's system (the scaled stiffness, the speed) and its full
/// abscissa is `abscissa_and_verdict`'s bit for bit — for the paper's rotor as matrices and for
/// the balancer off the imbalance's plane, whose balanced state changes with ω (a row cache
/// that reused the first cell's problem along the row would give other abscissae there).
#[test]
fn analytic_matrix_scale_by_omega_map_is_the_analysis_cell_by_cell() {
    for (tag, sys) in [
        (
            "in plane",
            System::from_params(&Params::paper()).expect("s"),
        ),
        ("off plane", off_plane()),
    ] {
        let k = sys.quantity("rotor.K").expect("q");
        let om = sys.quantity("omega").expect("q");
        let x = Axis::linear(om, 30.0, 1500.0, 9).expect("x");
        let y = Axis::log(k, 0.5, 2.0, 3).expect("y");
        let g = Grid::new(sys.clone(), x, y).expect("grid");
        let full = method::fill(&g, Method::Full, &opts(), &mut |_, _| false).expect("full");
        let fast = method::fill(&g, Method::Fast, &opts(), &mut |_, _| false).expect("fast");
        assert_eq!(full.failures, 0, "{tag}: {:?}", full.first_failure);
        let mut seen = std::collections::HashSet::new();
        for iy in 0..3 {
            for ix in 0..9 {
                let cell = g.cell_params(iy, ix).expect("cell");
                assert_eq!(cell.get(k), g.y.values()[iy]);
                assert_eq!(cell.get(om), g.x.values()[ix]);
                let model = cell.model().expect("model");
                let want = analyze(&model).expect("analyze");
                let lean = abscissa_and_verdict(&model).expect("lean");
                let v = full.verdict_at(iy, ix);
                assert_eq!(v, method::cell_verdict(want.verdict), "{tag} ({iy}, {ix})");
                assert_eq!(fast.verdict_at(iy, ix), v, "{tag} ({iy}, {ix})");
                assert_eq!(
                    full.abscissa_at(iy, ix).to_bits(),
                    lean.abscissa.to_bits(),
                    "{tag} ({iy}, {ix})"
                );
                seen.insert(v);
            }
        }
        assert!(seen.len() > 1, "{tag}: one verdict only: {seen:?}");
    }
}

/// The off-plane system's balanced state does depend on ω (so the test above exercises the
/// cache rule): the residual whirl differs between two speeds.
#[test]
fn physics_off_plane_balance_depends_on_omega() {
    let s = off_plane();
    let a = s
        .with(Quantity::Omega, 300.0)
        .expect("a")
        .model()
        .expect("m");
    let b = s
        .with(Quantity::Omega, 900.0)
        .expect("b")
        .model()
        .expect("m");
    let (ba, bb) = (a.balance().expect("a"), b.balance().expect("b"));
    assert!(ba.rotor.iter().any(|v| *v != 0.0), "{:?}", ba.rotor);
    let d = ba
        .rotor
        .iter()
        .zip(&bb.rotor)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(d > 1e-9, "residual whirl the same at both speeds: {d}");
}

/// Hostile quantities: an unknown name, an index past the balancers, ball counts that are not
/// whole numbers, a negative ball mass — each a typed error naming the quantity and the value,
/// up front (not a map of failed cells).
#[test]
fn hostile_quantities_are_typed_errors() {
    let sys = System::from_params(&Params::paper()).expect("system");
    for bad in [
        "balancers[0].mass=0.01:0.02:3",
        "balancers[1].ball_mass=0.01:0.02:3",
        "rotor.X=1:2:3",
        "omega_ratio=0:5:3",
    ] {
        match Axis::parse_for(&sys, bad) {
            Err(AbbError::InvalidOption { name, .. }) => assert_eq!(name, "quantity", "{bad}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    let om = Axis::parse_for(&sys, "omega=100:900:5").expect("omega axis");
    let cases = [
        (
            "balancers[0].n_balls=1.5,2,2.5",
            "balancers[0].n_balls",
            1.5,
        ),
        (
            "balancers[0].ball_mass=-0.01,0.01",
            "balancers[0].ball_mass",
            -0.01,
        ),
        (
            "balancers[0].n_balls=2,3,500",
            "balancers[0].n_balls",
            500.0,
        ),
    ];
    for (spec, want, value) in cases {
        let y = Axis::parse_for(&sys, spec).expect("the axis itself parses");
        match Grid::new(sys.clone(), om.clone(), y) {
            Err(AbbError::Parameter { name, value: v, .. }) => {
                assert_eq!(name, want, "{spec}");
                assert_eq!(v, value, "{spec}");
            }
            other => panic!("{spec}: {other:?}"),
        }
    }
    // the same quantity twice, and coupled quantities, as for parameter sets
    let e = Grid::new(sys.clone(), om.clone(), om.clone()).expect_err("same");
    assert!(e.to_string().contains("omega"), "{e}");
}

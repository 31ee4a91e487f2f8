//! Tests of the stability-map machinery (abbsim-sweep) with a stand-in cell function whose
//! boundary is known in closed form, so that the fill, the boundary tracing and the writers are
//! checked independently of the physics.
//!
//! Stand-in: no equilibrium where 2 m/M < ε/R; otherwise stable iff ω/ω0 > 1 + 20 m/M, with
//! abscissa (1 + 20 m/M − ω/ω0)·ω0 rad/s.
#![allow(missing_docs)]

use abbsim::Model;
use abbsim::sweep::boundary::{self, Direction};
use abbsim::sweep::fill::{CellResult, CellVerdict, FillOptions, fill_with};
use abbsim::sweep::grid::{Axis, Grid};
use abbsim::sweep::write::write_map;
use abbsim::{AbbError, Param, Params, Result};

fn stand_in(p: &Params) -> Result<CellResult> {
    let r = p.ratios();
    if 2.0 * r.mass_ratio < r.eccentricity_ratio {
        return Err(AbbError::NoEquilibrium {
            n_balls: 2,
            capacity: 0.0,
            imbalance: 0.0,
        });
    }
    let edge = 1.0 + 20.0 * r.mass_ratio;
    let a = (edge - r.omega_ratio) * p.omega0();
    let v = if a < 0.0 {
        CellVerdict::Stable
    } else {
        CellVerdict::Unstable
    };
    Ok(CellResult::new(v, a))
}

fn grid(nx: usize, ny: usize) -> Grid {
    let x = Axis::linear(Param::OmegaRatio, 0.0, 5.0, nx).expect("x axis");
    let y = Axis::linear(Param::MassRatio, 0.0, 0.05, ny).expect("y axis");
    Grid::new(Params::paper(), x, y).expect("grid")
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|a| a.to_bits()).collect()
}

/// Cross-method: the map on 1 and 2 threads (and with different chunk sizes) is bit-identical.
#[test]
fn cross_method_fill_is_bit_identical_for_any_thread_count_and_chunking() {
    let g = grid(53, 41);
    let run = |threads: usize, chunk: usize| {
        let o = FillOptions {
            threads: Some(threads),
            chunk,
            adaptive: chunk.is_multiple_of(2),
        };
        fill_with(&g, &o, "stand-in", stand_in, &mut |_, _| false).expect("fill")
    };
    let a = run(1, 4096);
    for (t, c) in [(2, 4096), (2, 7), (3, 1), (1, 100)] {
        let b = run(t, c);
        assert_eq!(a.verdict, b.verdict, "threads {t} chunk {c}");
        assert_eq!(
            bits(&a.abscissa),
            bits(&b.abscissa),
            "threads {t} chunk {c}"
        );
        assert_eq!(a.failures, b.failures);
        assert_eq!(a.first_failure, b.first_failure);
    }
}

/// Analytic: every cell equals the stand-in evaluated at that cell's parameters, the layout is
/// row-major (len(y), len(x)), and out-of-domain cells are Failed data with the error counted.
#[test]
fn analytic_cells_layout_and_failed_cells() {
    let g = grid(11, 6);
    let m = fill_with(
        &g,
        &FillOptions::default(),
        "stand-in",
        stand_in,
        &mut |_, _| false,
    )
    .expect("fill");
    assert_eq!(m.shape(), (6, 11));
    assert_eq!(m.verdict.len(), 66);
    // row 0 has mass_ratio = 0: out of domain (m > 0), every cell Failed
    assert_eq!(m.failures, 11);
    let f = m.first_failure.as_ref().expect("a failure");
    assert_eq!((f.iy, f.ix), (0, 0));
    assert!(f.message.contains("mass_ratio"), "{}", f.message);
    for iy in 1..6 {
        for ix in 0..11 {
            let p = g.cell_params(iy, ix).expect("valid");
            let want = stand_in(&p).expect("equilibrium");
            assert_eq!(m.verdict[iy * 11 + ix], want.verdict);
            assert_eq!(m.abscissa_at(iy, ix).to_bits(), want.abscissa.to_bits());
        }
    }
    let c = m.counts();
    assert_eq!(c.iter().sum::<usize>(), 66);
    assert_eq!(c[CellVerdict::Failed as usize], 11);
}

/// The hook sees monotone progress and can cancel between chunks.
#[test]
fn analytic_hook_progress_and_cancel() {
    let g = grid(20, 10);
    let o = FillOptions {
        threads: Some(2),
        chunk: 30,
        adaptive: false,
    };
    let mut seen = Vec::new();
    fill_with(&g, &o, "s", stand_in, &mut |d, t| {
        seen.push((d, t));
        false
    })
    .expect("fill");
    assert_eq!(seen.len(), 7);
    assert_eq!(seen.last(), Some(&(200, 200)));
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0));
    let mut calls = 0;
    let r = fill_with(&g, &o, "s", stand_in, &mut |_, _| {
        calls += 1;
        calls == 2
    });
    assert_eq!(r, Err(AbbError::Cancelled));
    assert_eq!(calls, 2);
    // adaptive chunks start at one cell per thread: the hook runs early even on a small map
    let mut first = None;
    let o_adapt = FillOptions::default().threads(Some(2));
    fill_with(&g, &o_adapt, "s", stand_in, &mut |d, _| {
        first.get_or_insert(d);
        false
    })
    .expect("fill");
    assert_eq!(first, Some(2));
    for bad in [Some(0), Some(100_000)] {
        let o = FillOptions {
            threads: bad,
            chunk: 10,
            adaptive: true,
        };
        assert!(matches!(
            fill_with(&g, &o, "s", stand_in, &mut |_, _| false),
            Err(AbbError::InvalidOption { ref name, .. }) if name == "threads"
        ));
    }
}

/// Analytic: the traced boundary lies on ω/ω0 = 1 + 20 m/M within the tolerance, with far
/// fewer evaluations than a grid fine enough to resolve it as well; along y it finds the
/// existence edge m/M = ε/(2R) = 0.005.
#[test]
fn analytic_boundary_by_bisection() {
    let g = grid(26, 21);
    let o = FillOptions::default().threads(Some(2));
    let m = fill_with(&g, &o, "s", stand_in, &mut |_, _| false).expect("fill");
    let rel_tol = 1e-9;
    let b = boundary::trace(&m, &[Direction::AlongX], rel_tol, &o, stand_in).expect("trace");
    let stable_edges: Vec<_> = b
        .crossings
        .iter()
        .filter(|c| c.from == CellVerdict::Unstable && c.to == CellVerdict::Stable)
        .collect();
    // rows with 1 + 20 m/M < 5 and an equilibrium: m/M = 0.0050 .. 0.05 step 0.0025 → 19 rows
    assert_eq!(stable_edges.len(), 19);
    for c in &stable_edges {
        let exact = 1.0 + 20.0 * c.y;
        assert!((c.x - exact).abs() <= 5.0 * rel_tol, "{} vs {exact}", c.x);
        assert!(c.width <= 5.0 * rel_tol);
    }
    // the crossings of one kind on consecutive rows form one curve
    let curve = b
        .curves
        .iter()
        .find(|c| c.to == CellVerdict::Stable)
        .expect("a stable curve");
    assert_eq!(curve.points.len(), 19);
    // ~log2(0.2/(5e-9)) ≈ 25 evaluations per crossing, versus 5e9 cells for a uniform grid
    assert!(b.evaluations <= 19 * 30, "{}", b.evaluations);

    let by = boundary::trace(&m, &[Direction::AlongY], 1e-9, &o, stand_in).expect("trace y");
    let ne: Vec<_> = by
        .crossings
        .iter()
        .filter(|c| c.from == CellVerdict::NoEquilibrium)
        .collect();
    assert_eq!(ne.len(), 26);
    for c in ne {
        assert!((c.y - 0.005).abs() <= 1e-10, "{}", c.y);
    }
    // deterministic in the thread count
    let b1 = boundary::trace(
        &m,
        &[Direction::AlongX, Direction::AlongY],
        1e-9,
        &FillOptions::default().threads(Some(1)),
        stand_in,
    )
    .expect("trace");
    let b2 = boundary::trace(
        &m,
        &[Direction::AlongX, Direction::AlongY],
        1e-9,
        &o,
        stand_in,
    )
    .expect("trace");
    assert_eq!(b1, b2);
    assert!(boundary::trace(&m, &[Direction::AlongX], 0.0, &o, stand_in).is_err());
}

/// The writers produce every file, NPY headers with the map's shape, and the PNG signature.
#[test]
fn writers_and_png() {
    let g = grid(12, 7);
    let o = FillOptions::default().threads(Some(2));
    let m = fill_with(&g, &o, "s", stand_in, &mut |_, _| false).expect("fill");
    let b = boundary::trace(
        &m,
        &[Direction::AlongX, Direction::AlongY],
        1e-6,
        &o,
        stand_in,
    )
    .expect("trace");
    let dir = std::env::temp_dir().join(format!("abbsim-sweep-test-{}", std::process::id()));
    let files = write_map(&m, Some(&b), &dir, "map").expect("write");
    assert_eq!(files.len(), 6);
    let csv = std::fs::read_to_string(dir.join("map.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 84);
    assert!(csv.starts_with("iy,ix,omega_ratio,mass_ratio,verdict,code,abscissa"));
    let npy = std::fs::read(dir.join("map_verdict.npy")).expect("npy");
    let hl = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    assert_eq!(npy.len(), 10 + hl + 84);
    let meta = std::fs::read_to_string(dir.join("map.json")).expect("json");
    let compact: String = meta.split_whitespace().collect();
    assert!(compact.contains("\"shape\":[7,12]"), "{meta}");
    assert!(compact.contains("\"name\":\"omega_ratio\""));
    assert!(compact.contains("\"failures\":12"));
    let png = dir.join("map.png");
    abbsim::sweep::plot::map_png(&m, Some(&b), "stand-in", &png, (640, 480)).expect("png");
    let bytes = std::fs::read(&png).expect("png bytes");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(abbsim::sweep::plot::map_png(&m, None, "t", &png, (10, 10)).is_err());
    if std::env::var_os("ABBSIM_KEEP_TEST_OUTPUT").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

// ---- with the real per-cell methods of abbsim-core's stability ----

use abbsim::stability;
use abbsim::sweep::method::{self, Method};

fn figure_grid(y: Param, ny: usize, nx: usize) -> Grid {
    let x = Axis::linear(Param::OmegaRatio, 0.05, 5.0, nx).expect("x");
    let lo = if y == Param::MassRatio {
        0.05 / ny as f64
    } else {
        0.0
    };
    let y = Axis::linear(y, lo, 0.05, ny).expect("y");
    Grid::new(Params::paper(), x, y).expect("grid")
}

/// Cross-method: every cell of the full map equals the single-point `stability::analyze`, bit
/// for bit, on 1 and 2 threads.
#[test]
fn cross_method_full_map_cells_equal_single_point_analyze() {
    let g = figure_grid(Param::MassRatio, 7, 9);
    let m1 = method::fill(
        &g,
        Method::Full,
        &FillOptions::default().threads(Some(1)),
        &mut |_, _| false,
    )
    .expect("fill");
    let m2 = method::fill(
        &g,
        Method::Full,
        &FillOptions::default().threads(Some(2)),
        &mut |_, _| false,
    )
    .expect("fill");
    assert_eq!(m1.verdict, m2.verdict);
    assert_eq!(bits(&m1.abscissa), bits(&m2.abscissa));
    for iy in 0..7 {
        for ix in 0..9 {
            let r = stability::analyze(&Model::new(&g.cell_params(iy, ix).expect("valid")))
                .expect("analyze");
            assert_eq!(
                m1.verdict_at(iy, ix),
                method::cell_verdict(r.verdict),
                "({iy}, {ix})"
            );
            assert_eq!(
                m1.abscissa_at(iy, ix).to_bits(),
                r.abscissa.to_bits(),
                "({iy}, {ix})"
            );
        }
    }
}

/// Cross-method: fast and full give the same verdict in every cell of coarse (10 × 20) versions
/// of the five figure-3/4 grids (the full-size grids are compared in release runs, see notes).
#[test]
fn cross_method_fast_equals_full_on_figure_grids() {
    let o = FillOptions::default().threads(Some(2));
    for y in [
        Param::MassRatio,
        Param::EccentricityRatio,
        Param::DragRatio,
        Param::ZetaT,
        Param::ZetaR,
    ] {
        let g = figure_grid(y, 10, 20);
        let fast = method::fill(&g, Method::Fast, &o, &mut |_, _| false).expect("fast");
        let full = method::fill(&g, Method::Full, &o, &mut |_, _| false).expect("full");
        assert_eq!(fast.failures + full.failures, 0);
        for i in 0..fast.verdict.len() {
            assert_eq!(fast.verdict[i], full.verdict[i], "{y} cell {i}");
        }
        // where the fast method fell back, its abscissa is the full one
        for i in 0..fast.verdict.len() {
            if fast.abscissa[i].is_finite() {
                assert_eq!(fast.abscissa[i].to_bits(), full.abscissa[i].to_bits());
            }
        }
    }
}

/// The per-row work of the fast map (the x-axis `Params::sweep` of the fill and the per-thread
/// row cache of `verdict_fast`) never leaks between rows: with chunks that end in the middle of
/// rows (7 and 13 cells on rows of 20), 1 to 3 threads, and a one-column grid (every cell a new
/// row at the same ω, back to back on one thread), every cell is the verdict of
/// `stability::analyze` on that cell's parameters alone, and the verdicts and the failure and
/// fallback counts do not depend on the chunking or the threads.
#[test]
fn cross_method_fast_map_rows_do_not_leak() {
    let wide = Axis::linear(Param::OmegaRatio, 0.05, 5.0, 20).expect("x");
    let one = Axis::from_values(Param::OmegaRatio, vec![1.9]).expect("x");
    for (x, yp, ys) in [
        (&wide, Param::MassRatio, vec![0.0004, 0.002, 0.011, 0.03]),
        (&wide, Param::EccentricityRatio, vec![0.0, 0.01, 0.02, 0.03]),
        (&wide, Param::DragRatio, vec![0.0, 0.01, 0.2, 0.5]),
        (
            &one,
            Param::MassRatio,
            (1..=30).map(|k| k as f64 * 0.0015).collect(),
        ),
        (
            &one,
            Param::ZetaT,
            (0..30).map(|k| k as f64 * 0.002).collect(),
        ),
    ] {
        let nx = x.len();
        let y = Axis::from_values(yp, ys.clone()).expect("y");
        let g = Grid::new(Params::paper(), x.clone(), y).expect("grid");
        let mut first: Option<(Vec<CellVerdict>, usize, usize)> = None;
        for (threads, chunk) in [(1, 7), (2, 13), (3, 7), (1, 4096)] {
            let o = FillOptions {
                threads: Some(threads),
                chunk,
                adaptive: false,
            };
            let m = method::fill(&g, Method::Fast, &o, &mut |_, _| false).expect("fill");
            for iy in 0..ys.len() {
                for ix in 0..nx {
                    let p = g.cell_params(iy, ix).expect("valid");
                    let want = stability::analyze(&Model::new(&p))
                        .expect("analyze")
                        .verdict;
                    assert_eq!(
                        m.verdict_at(iy, ix),
                        method::cell_verdict(want),
                        "{yp} = {} ω/ω0 = {}, threads {threads} chunk {chunk}",
                        ys[iy],
                        x.values()[ix]
                    );
                }
            }
            let now = (m.verdict.clone(), m.failures, m.fallbacks);
            match &first {
                None => first = Some(now),
                Some(f) => assert_eq!(f, &now, "{yp}: threads {threads} chunk {chunk}"),
            }
        }
        // neighbouring rows differ somewhere (a stale row would show)
        let (v, _, _) = first.expect("filled");
        assert!(
            (1..ys.len()).any(|iy| v[iy * nx..(iy + 1) * nx] != v[(iy - 1) * nx..iy * nx]),
            "{yp}"
        );
    }
}

/// Literature (paper, section 4): fig. 3 has no stable cell where 2 m/M < ε/R; fig. 4 has no
/// stable cell at D = 0 or ζ_t = 0 and a stable region at ζ_r = 0; ω/ω0 = 3 is stable and 0.5 is
/// not at the baseline.
#[test]
fn literature_figures_3_and_4_statements() {
    let o = FillOptions::default().threads(Some(2));
    let fill = |y: Param, ny: usize| {
        method::fill(&figure_grid(y, ny, 25), Method::Fast, &o, &mut |_, _| false).expect("fill")
    };
    let a = fill(Param::MassRatio, 20);
    let nx = a.grid.x.len();
    let mut stable_above = 0;
    for (iy, &mr) in a.grid.y.values().iter().enumerate() {
        for ix in 0..nx {
            let v = a.verdict_at(iy, ix);
            if 2.0 * mr < 0.01 {
                assert_eq!(v, CellVerdict::NoEquilibrium, "m/M = {mr}");
            } else if v == CellVerdict::Stable {
                stable_above += 1;
            }
        }
    }
    assert!(stable_above > 0);
    let b = fill(Param::EccentricityRatio, 21);
    for (iy, &er) in b.grid.y.values().iter().enumerate() {
        for ix in 0..nx {
            if er > 0.02 {
                assert_eq!(
                    b.verdict_at(iy, ix),
                    CellVerdict::NoEquilibrium,
                    "eps/R = {er}"
                );
            }
        }
    }
    for (y, zero_row_stable) in [
        (Param::DragRatio, false),
        (Param::ZetaT, false),
        (Param::ZetaR, true),
    ] {
        let m = fill(y, 6);
        assert_eq!(m.grid.y.values()[0], 0.0);
        let row0 = (0..nx)
            .filter(|&ix| m.verdict_at(0, ix) == CellVerdict::Stable)
            .count();
        assert_eq!(row0 > 0, zero_row_stable, "{y} = 0: {row0} stable cells");
        let rest = (nx..m.verdict.len())
            .filter(|&i| m.verdict[i] == CellVerdict::Stable)
            .count();
        assert!(rest > 0, "{y}: a stable region above 0");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]

    /// Property: for random grids over random pairs of ratios, the map (verdicts, abscissa bits,
    /// failure count) and its boundary do not depend on the thread count, and every cell is a
    /// verdict or a counted failure (never a panic, never NaN in a full-method stable/unstable cell).
    #[test]
    fn property_map_independent_of_threads(
        nx in 1usize..10, ny in 1usize..6, lo in 0.0f64..4.0, span in 0.01f64..2.0,
        yi in 0usize..5, full in proptest::bool::ANY, chunk in 1usize..50,
    ) {
        let ys = [Param::MassRatio, Param::DragRatio, Param::ZetaT, Param::EccentricityRatio, Param::LengthRatio];
        let x = if nx == 1 {
            Axis::from_values(Param::OmegaRatio, vec![lo]).expect("x")
        } else {
            Axis::linear(Param::OmegaRatio, lo, lo + span, nx).expect("x")
        };
        let y = if ny == 1 {
            Axis::from_values(ys[yi], vec![0.02]).expect("y")
        } else {
            Axis::linear(ys[yi], 0.0, 0.04, ny).expect("y")
        };
        let g = Grid::new(Params::paper(), x, y).expect("grid");
        let m = if full { Method::Full } else { Method::Fast };
        let o1 = FillOptions { threads: Some(1), chunk, adaptive: false };
        let o2 = FillOptions { threads: Some(2), ..Default::default() };
        let a = method::fill(&g, m, &o1, &mut |_, _| false).expect("fill");
        let b = method::fill(&g, m, &o2, &mut |_, _| false).expect("fill");
        proptest::prop_assert_eq!(&a.verdict, &b.verdict);
        proptest::prop_assert_eq!(bits(&a.abscissa), bits(&b.abscissa));
        proptest::prop_assert_eq!(a.failures, b.failures);
        let ta = method::trace(&a, m, &[Direction::AlongX, Direction::AlongY], 1e-6, &o1).expect("trace");
        let tb = method::trace(&b, m, &[Direction::AlongX, Direction::AlongY], 1e-6, &o2).expect("trace");
        proptest::prop_assert_eq!(ta, tb);
        let failed = a.verdict.iter().filter(|v| **v == CellVerdict::Failed).count();
        proptest::prop_assert_eq!(failed, a.failures);
        if full {
            for (v, ab) in a.verdict.iter().zip(&a.abscissa) {
                if matches!(v, CellVerdict::Stable | CellVerdict::Unstable) {
                    proptest::prop_assert!(ab.is_finite());
                }
            }
        }
    }
}

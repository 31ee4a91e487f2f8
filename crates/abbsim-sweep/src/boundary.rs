//! Stability boundaries of a filled map, located to a tolerance by bracketing and bisection.
//!
//! Along every row (fixed y, [`Direction::AlongX`]) and/or every column (fixed x,
//! [`Direction::AlongY`]), each pair of neighbouring cells with different verdicts brackets a
//! boundary; the bracket is bisected in that coordinate, evaluating the per-cell function at the
//! midpoint, until it is at most `rel_tol × span of the axis` wide (at most [`MAX_BISECTIONS`]
//! halvings). Pairs that involve a Failed cell are not boundaries and are skipped. A bisection follows the first change from the verdict at the bracket's start
//! (when a third verdict appears inside the bracket, the crossing is the one to it).
//! Each bisection costs one evaluation per halving: about log2(1/rel_tol) ≈ 20 per crossing for
//! `rel_tol = 1e-6`, instead of a grid 10⁶ times finer.
//!
//! The crossings are returned as points, and linked into [`Curve`]s: crossings of the same
//! kind (same `from`/`to` verdicts, same direction) on consecutive rows (or columns) are joined
//! to the nearest one within a tenth of the bisected axis' span. Curves are polylines in axis
//! units `(x, y)`; a curve ends where the next line has no matching crossing.

use abbsim_core::Result;
use rayon::prelude::*;
use serde::Serialize;

use crate::base::MapBase;
use crate::fill::{CellResult, CellVerdict, FillOptions, StabilityMap};

/// Most halvings of one bracket.
pub const MAX_BISECTIONS: usize = 200;

/// In which coordinate boundaries are bisected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Along each row: y fixed at a grid value, x bisected.
    AlongX,
    /// Along each column: x fixed at a grid value, y bisected.
    AlongY,
}

/// One located verdict change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// x of the crossing (midpoint of the final bracket for [`Direction::AlongX`]; a grid value
    /// otherwise), units of the x parameter.
    pub x: f64,
    /// y of the crossing (units of the y parameter).
    pub y: f64,
    /// Width of the final bracket in the bisected coordinate.
    pub width: f64,
    /// Verdict on the side of smaller index.
    pub from: CellVerdict,
    /// Verdict on the other side.
    pub to: CellVerdict,
    /// The coordinate that was bisected.
    pub direction: Direction,
}

/// Crossings of one kind on consecutive lines, as a polyline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// The coordinate that was bisected.
    pub direction: Direction,
    /// Verdict on the side of smaller index.
    pub from: CellVerdict,
    /// Verdict on the other side.
    pub to: CellVerdict,
    /// Points `(x, y)` in axis units, one per row (or column), in line order.
    pub points: Vec<(f64, f64)>,
}

/// The boundary of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// Every located crossing, by line then position.
    pub crossings: Vec<Crossing>,
    /// The crossings linked into curves.
    pub curves: Vec<Curve>,
    /// Number of evaluations of the per-cell function spent.
    pub evaluations: usize,
    /// The relative tolerance used.
    pub rel_tol: f64,
}

fn verdict_of(r: Result<CellResult>) -> CellVerdict {
    match r {
        Ok(c) => c.verdict,
        Err(abbsim_core::AbbError::NoEquilibrium { .. }) => CellVerdict::NoEquilibrium,
        Err(_) => CellVerdict::Failed,
    }
}

/// Bisect between `a` (verdict `va`) and `b` (verdict `vb != va`) until `|b − a| <= tol`.
/// Returns (final a, final b, verdict at b, evaluations).
fn bisect(
    mut a: f64,
    mut b: f64,
    va: CellVerdict,
    mut vb: CellVerdict,
    tol: f64,
    eval: &dyn Fn(f64) -> CellVerdict,
) -> (f64, f64, CellVerdict, usize) {
    let mut n = 0;
    while (b - a).abs() > tol && n < MAX_BISECTIONS {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        let vm = eval(m);
        n += 1;
        if vm == va {
            a = m;
        } else {
            b = m;
            vb = vm;
        }
    }
    (a, b, vb, n)
}

/// Locate the boundaries of `map` with the per-cell function that filled it (or any other),
/// on a local pool of `opts.threads` threads; the result does not depend on the thread count.
///
/// `rel_tol` is the bracket width relative to the span of the bisected axis (e.g. 1e-6).
///
/// # Errors
/// [`abbsim_core::AbbError::InvalidOption`] for a `rel_tol` that is not in (0, 1) or invalid
/// thread options. Evaluation failures inside a bracket count as Failed verdicts.
pub fn trace<B, F>(
    map: &StabilityMap<B>,
    directions: &[Direction],
    rel_tol: f64,
    opts: &FillOptions,
    cell: F,
) -> Result<Boundary>
where
    B: MapBase,
    F: Fn(&B) -> Result<CellResult> + Sync,
{
    if rel_tol.is_nan() || rel_tol <= 0.0 || rel_tol >= 1.0 {
        return Err(abbsim_core::AbbError::option(
            "rel_tol",
            rel_tol,
            "must be in (0, 1)",
        ));
    }
    let pool = opts.pool()?;
    let g = &map.grid;
    let (nx, ny) = (g.x.len(), g.y.len());
    let (xs, ys) = (g.x.values(), g.y.values());
    let (xp, yp) = (g.x.param(), g.y.param());
    let mut crossings = Vec::new();
    let mut curves = Vec::new();
    let mut evaluations = 0;
    for &dir in directions {
        let (lines, along, span) = match dir {
            Direction::AlongX => (ny, nx, g.x.bounds()),
            Direction::AlongY => (nx, ny, g.y.bounds()),
        };
        let tol = rel_tol * (span.1 - span.0);
        let per_line: Vec<(Vec<Crossing>, usize)> = pool.install(|| {
            (0..lines)
                .into_par_iter()
                .map(|line| {
                    let at = |k: usize| match dir {
                        Direction::AlongX => map.verdict[line * nx + k],
                        Direction::AlongY => map.verdict[k * nx + line],
                    };
                    let eval = |v: f64| -> CellVerdict {
                        let p = match dir {
                            Direction::AlongX => {
                                g.base.with(yp, ys[line]).and_then(|p| p.with(xp, v))
                            }
                            Direction::AlongY => {
                                g.base.with(yp, v).and_then(|p| p.with(xp, xs[line]))
                            }
                        };
                        verdict_of(p.and_then(|p| cell(&p)))
                    };
                    let coord = |k: usize| match dir {
                        Direction::AlongX => xs[k],
                        Direction::AlongY => ys[k],
                    };
                    let mut out = Vec::new();
                    let mut n = 0;
                    for k in 0..along.saturating_sub(1) {
                        let (va, vb) = (at(k), at(k + 1));
                        if va == vb || va == CellVerdict::Failed || vb == CellVerdict::Failed {
                            continue;
                        }
                        let (a, b, to, e) = bisect(coord(k), coord(k + 1), va, vb, tol, &eval);
                        n += e;
                        let mid = 0.5 * (a + b);
                        let (x, y) = match dir {
                            Direction::AlongX => (mid, ys[line]),
                            Direction::AlongY => (xs[line], mid),
                        };
                        out.push(Crossing {
                            x,
                            y,
                            width: (b - a).abs(),
                            from: va,
                            to,
                            direction: dir,
                        });
                    }
                    (out, n)
                })
                .collect()
        });
        let reach = 0.1 * (span.1 - span.0);
        curves.extend(link(&per_line, dir, reach));
        for (c, n) in per_line {
            crossings.extend(c);
            evaluations += n;
        }
    }
    Ok(Boundary {
        crossings,
        curves,
        evaluations,
        rel_tol,
    })
}

/// Join crossings of the same kind on consecutive lines into curves (greedy, nearest first).
fn link(per_line: &[(Vec<Crossing>, usize)], dir: Direction, reach: f64) -> Vec<Curve> {
    let pos = |c: &Crossing| match dir {
        Direction::AlongX => c.x,
        Direction::AlongY => c.y,
    };
    let mut done: Vec<Curve> = Vec::new();
    // open curves: (curve, position of its last point)
    let mut open: Vec<(Curve, f64)> = Vec::new();
    for (line, _) in per_line {
        let mut next: Vec<(Curve, f64)> = Vec::new();
        let mut taken = vec![false; open.len()];
        for c in line {
            let p = pos(c);
            let best = open
                .iter()
                .enumerate()
                .filter(|(i, (cv, last))| {
                    !taken[*i] && cv.from == c.from && cv.to == c.to && (last - p).abs() <= reach
                })
                .min_by(|a, b| (a.1.1 - p).abs().total_cmp(&(b.1.1 - p).abs()))
                .map(|(i, _)| i);
            match best {
                Some(i) => {
                    taken[i] = true;
                    let mut cv = open[i].0.clone();
                    cv.points.push((c.x, c.y));
                    next.push((cv, p));
                }
                None => next.push((
                    Curve {
                        direction: dir,
                        from: c.from,
                        to: c.to,
                        points: vec![(c.x, c.y)],
                    },
                    p,
                )),
            }
        }
        for (i, (cv, _)) in open.into_iter().enumerate() {
            if !taken[i] {
                done.push(cv);
            }
        }
        open = next;
    }
    done.extend(open.into_iter().map(|(c, _)| c));
    done
}

//! The two per-cell methods of a stability map, on top of [`abbsim_core::stability`].
//!
//! * [`Method::Full`]: [`Problem::abscissa_and_verdict`](abbsim_core::stability::Problem::abscissa_and_verdict) in every cell: the eigenvalue solve of
//!   [`abbsim_core::stability::analyze`], its verdict and spectral abscissa (rad/s), bit for bit,
//!   without the eigenvalue list and characteristic polynomial.
//! * [`Method::Fast`]: [`Problem::verdict_fast`](abbsim_core::stability::Problem::verdict_fast): the verdict from Routh–Hurwitz on the
//!   characteristic polynomial, falling back to eigenvalues near a tie or a structural zero
//!   root; the abscissa is NaN where Routh–Hurwitz decided alone.
//!
//! Both give the same verdicts (tested on the figure-3/4 grids).
//!
//! # One model per row
//!
//! A cell's parameter set is turned into a model here, at the entry of the analysis, and the
//! stability problem of that model ([`Problem`](abbsim_core::stability::Problem): the scaled model, its balanced state, the
//! structured polynomial's ω-independent part) is kept per thread while the next cell differs
//! from it in ω only (compared bit for bit in every other field, the rotor and its
//! rotor-specific slots: [`Params::same_but_omega`](abbsim_core::Params::same_but_omega)). Along a row of ω/ω0 — the x axis of every
//! figure of the paper — it is built once per row and thread instead of once per cell. The
//! results do not depend on it: the problem of a key evaluated at a cell's ω is the problem of
//! the cell, bit for bit (the problem does not depend on ω, and the cell's scaled speed is its
//! ω divided by the ω0 that the key and the cell share).
//!
//! A map around a [`abbsim_core::system::System`] keeps the same per-thread cache keyed by the
//! system bit for bit but ω ([`crate::base::system_same_but_omega`]), with one more condition:
//! the cached problem is reused at another ω only if its balanced state does not depend on ω —
//! the balls cancel the imbalance in every rotor row. A balanced state with a residual whirl
//! (a balancer off the imbalance's plane, imbalances at several nodes) changes with ω, and such
//! cells get their own problem ([`crate::base::MapBase::with_problem`]).
//!
//! ```
//! use abbsim_core::{Param, Params};
//! use abbsim_sweep::grid::{Axis, Grid};
//! use abbsim_sweep::method::{Method, fill};
//! use abbsim_sweep::fill::{CellVerdict, FillOptions};
//! let x = Axis::linear(Param::OmegaRatio, 0.5, 3.0, 6).unwrap();
//! let y = Axis::from_values(Param::MassRatio, vec![0.01]).unwrap();
//! let g = Grid::new(Params::paper(), x, y).unwrap();
//! let m = fill(&g, Method::Full, &FillOptions::default(), &mut |_, _| false).unwrap();
//! assert_eq!(m.verdict_at(0, 0), CellVerdict::Unstable);   // ω/ω0 = 0.5
//! assert_eq!(m.verdict_at(0, 5), CellVerdict::Stable);     // ω/ω0 = 3
//! ```

use std::str::FromStr;

use abbsim_core::stability::Verdict;
use abbsim_core::{AbbError, Result};

use crate::base::MapBase;
use crate::boundary::{self, Boundary, Direction};
use crate::fill::{CellResult, CellVerdict, FillOptions, StabilityMap, fill_with};
use crate::grid::Grid;

/// How each cell is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Routh–Hurwitz verdict with eigenvalue fallback (abscissa only where it fell back).
    Fast,
    /// Eigenvalues, verdict and abscissa in every cell.
    Full,
}

impl Method {
    /// `"fast"` or `"full"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Fast => "fast",
            Method::Full => "full",
        }
    }

    /// Evaluate one cell: a parameter set or a system (the stability problem from the per-thread
    /// row cache, module docs).
    ///
    /// # Errors
    /// Whatever the core returns; [`fill_with`] turns it into a Failed (or NoEquilibrium) cell.
    pub fn evaluate<B: MapBase>(self, p: &B) -> Result<CellResult> {
        let omega = p.omega();
        p.with_problem(|problem| match self {
            Method::Full => {
                let r = problem.abscissa_and_verdict(omega)?;
                Ok(CellResult::new(cell_verdict(r.verdict), r.abscissa))
            }
            Method::Fast => {
                let f = problem.verdict_fast(omega)?;
                Ok(CellResult {
                    verdict: cell_verdict(f.verdict),
                    abscissa: f.abscissa.unwrap_or(f64::NAN),
                    fell_back: f.fell_back,
                })
            }
        })
    }
}

impl FromStr for Method {
    type Err = AbbError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "fast" => Ok(Method::Fast),
            "full" => Ok(Method::Full),
            _ => Err(AbbError::option("method", s, "must be `fast` or `full`")),
        }
    }
}

/// The map verdict of a core verdict.
pub fn cell_verdict(v: Verdict) -> CellVerdict {
    match v {
        Verdict::Stable => CellVerdict::Stable,
        Verdict::Unstable => CellVerdict::Unstable,
        Verdict::Marginal => CellVerdict::Marginal,
        Verdict::NoEquilibrium => CellVerdict::NoEquilibrium,
        #[allow(unreachable_patterns)]
        _ => CellVerdict::Failed,
    }
}

/// Fill a map with one of the two methods (see [`fill_with`] for the layout, threads and hook).
///
/// # Errors
/// As [`fill_with`].
pub fn fill<B: MapBase>(
    grid: &Grid<B>,
    method: Method,
    opts: &FillOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<StabilityMap<B>> {
    fill_with(grid, opts, method.name(), |p| method.evaluate(p), hook)
}

/// Trace the boundaries of a map with one of the two methods (see [`boundary::trace`]).
///
/// # Errors
/// As [`boundary::trace`].
pub fn trace<B: MapBase>(
    map: &StabilityMap<B>,
    method: Method,
    directions: &[Direction],
    rel_tol: f64,
    opts: &FillOptions,
) -> Result<Boundary> {
    boundary::trace(map, directions, rel_tol, opts, |p| method.evaluate(p))
}

/// The boundaries along both rows and columns when `rel_tol` is given, `None` otherwise: what
/// the `abbsim map` command and the Python `stability_map` return.
///
/// # Errors
/// As [`boundary::trace`].
pub fn trace_both<B: MapBase>(
    map: &StabilityMap<B>,
    method: Method,
    rel_tol: Option<f64>,
    opts: &FillOptions,
) -> Result<Option<Boundary>> {
    rel_tol
        .map(|tol| {
            trace(
                map,
                method,
                &[Direction::AlongX, Direction::AlongY],
                tol,
                opts,
            )
        })
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use abbsim_core::stability::Problem;
    use abbsim_core::{Model, Param, Params, RotorKind};

    /// What a cell gives without the cache: its own problem, built cold.
    fn cold(method: Method, p: &Params) -> CellResult {
        let problem = Problem::new(&Model::new(p));
        match method {
            Method::Full => {
                let r = problem.abscissa_and_verdict(p.omega()).expect("full");
                CellResult::new(cell_verdict(r.verdict), r.abscissa)
            }
            Method::Fast => {
                let f = problem.verdict_fast(p.omega()).expect("fast");
                CellResult {
                    verdict: cell_verdict(f.verdict),
                    abscissa: f.abscissa.unwrap_or(f64::NAN),
                    fell_back: f.fell_back,
                }
            }
        }
    }

    fn same(a: &CellResult, b: &CellResult) -> bool {
        a.verdict == b.verdict
            && a.fell_back == b.fell_back
            && a.abscissa.to_bits() == b.abscissa.to_bits()
    }

    /// The per-thread row cache is never stale: rows that differ from a base row in exactly one
    /// field each (every dimensional field but ω, the ball count, the rotor, a rotor-specific
    /// slot, the sign of a zero), evaluated interleaved with the base row at equal ω — so that
    /// every call follows a call at the same ω for parameters that differ in that one field — on
    /// this thread and on two others in other orders, give what a cold evaluation gives
    /// (verdict, abscissa, fallback, bit for bit), with both methods. The rows do differ: the
    /// verdicts of some rows differ from the base row's at some ω, so a stale row would show.
    #[test]
    fn row_cache_is_never_stale() {
        let base = Params::paper()
            .with(Param::MassRatio, 0.02)
            .and_then(|p| p.with(Param::EccentricityRatio, 0.0))
            .expect("valid");
        let mut rows = vec![base];
        let d0 = base.dimensional();
        type Field = fn(&mut abbsim_core::Dimensional) -> &mut f64;
        let fields: [Field; 11] = [
            |d| &mut d.mass_rotor,
            |d| &mut d.mass_ball,
            |d| &mut d.radius,
            |d| &mut d.length,
            |d| &mut d.ei,
            |d| &mut d.j,
            |d| &mut d.jz,
            |d| &mut d.eccentricity,
            |d| &mut d.drag,
            |d| &mut d.c_t,
            |d| &mut d.c_r,
        ];
        for f in fields {
            let mut d = d0;
            let v = f(&mut d);
            *v = if *v == 0.0 { 5e-5 } else { *v * 1.75 };
            rows.push(base.with_dimensional(d).expect("valid"));
        }
        let mut d = d0;
        d.n_balls = 3;
        rows.push(base.with_dimensional(d).expect("valid"));
        rows.push(base.with_rotor(RotorKind::Jeffcott));
        rows.push(
            base.with_rotor(RotorKind::RigidTwoPlane)
                .with(Param::ImbalancePhase, 0.5)
                .expect("valid"),
        );
        rows.push(base.with_extension_slots(&[0.5]).expect("valid"));
        let mut d = d0;
        d.eccentricity = -0.0;
        rows.push(base.with_dimensional(d).expect("valid"));
        let ws = [0.0, 0.3, 0.9, 1.1, 1.7, 3.0, 4.6];
        let cells: Vec<Vec<Params>> = rows
            .iter()
            .map(|r| {
                ws.iter()
                    .map(|&w| r.with(Param::OmegaRatio, w).expect("valid"))
                    .collect()
            })
            .collect();
        for method in [Method::Fast, Method::Full] {
            let want: Vec<Vec<CellResult>> = cells
                .iter()
                .map(|c| c.iter().map(|p| cold(method, p)).collect())
                .collect();
            let verdict_sets: std::collections::HashSet<Vec<CellVerdict>> = (0..ws.len())
                .map(|iw| want.iter().map(|r| r[iw].verdict).collect())
                .collect();
            assert!(verdict_sets.len() > 1);
            let run = |order: Vec<(usize, usize)>| {
                for (iw, r) in order {
                    let got = method.evaluate(&cells[r][iw]).expect("cell");
                    assert!(
                        same(&got, &want[r][iw]),
                        "{method:?} row {r}, ω/ω0 = {}",
                        ws[iw]
                    );
                }
            };
            let mut order: Vec<(usize, usize)> = Vec::new();
            for iw in 0..ws.len() {
                for r in 1..rows.len() {
                    order.push((iw, 0));
                    order.push((iw, r));
                }
            }
            run(order.clone());
            let backwards: Vec<(usize, usize)> = order.iter().rev().copied().collect();
            let strided: Vec<(usize, usize)> = (0..order.len())
                .map(|i| order[(i * 7) % order.len()])
                .collect();
            std::thread::scope(|sc| {
                sc.spawn(|| run(backwards));
                sc.spawn(|| run(strided));
            });
            // row by row as in a map: the cache hits, same results
            for (r, row) in cells.iter().enumerate() {
                for (iw, c) in row.iter().enumerate() {
                    assert!(same(&method.evaluate(c).expect("cell"), &want[r][iw]));
                }
            }
        }
    }
}

//! `abbsim.stability_map`: the binding of abbsim-sweep's parallel map fill and boundary tracing.
//!
//! The fill runs with the GIL released; between chunks the hook re-attaches to call the
//! optional progress callback and `check_signals`, so Ctrl-C (or any pending signal handler
//! that raises) interrupts the fill within one chunk.
//!
//! The base of a map is an [`Input`]: a `Params` (axes named by `Params` fields and ratios) or
//! a `System` (axes named by its quantities, `System::quantity`: `omega`,
//! `balancers[0].ball_mass`, `rotor.K`, ...), through abbsim-sweep's generic [`MapBase`].

use abbsim_core::system::System;
use abbsim_core::{AbbError, Param, Params};
use abbsim_sweep::base::MapBase;
use abbsim_sweep::boundary::Direction;
use abbsim_sweep::fill::{CellVerdict, FillOptions, StabilityMap};
use abbsim_sweep::grid::{Axis, Grid};
use abbsim_sweep::method::{self, Method};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{IntoPy, to_py};
use crate::raw;
use crate::system::Input;

/// What a map needs of its base beyond [`MapBase`]: reading an axis name.
trait Base: MapBase {
    /// The axis key called `name` on this base.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the unknown name.
    fn key(&self, name: &str) -> abbsim_core::Result<Self::Key>;
}

impl Base for Params {
    fn key(&self, name: &str) -> abbsim_core::Result<Param> {
        name.parse()
    }
}

impl Base for System {
    fn key(&self, name: &str) -> abbsim_core::Result<abbsim_core::system::Quantity> {
        self.quantity(name)
    }
}

/// Call `$f` (a generic function over [`Base`]) with the core base of the input `$p` first.
macro_rules! with_base {
    ($p:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match &$p {
            Input::Params(p) => $f(p.inner, $($arg),*),
            Input::System(s) => $f(s.inner.clone(), $($arg),*),
        }
    };
}

/// The map and (optionally) its boundary, computed without the GIL.
fn compute<B: MapBase>(
    py: Python<'_>,
    grid: &Grid<B>,
    method: Method,
    opts: &FillOptions,
    rel_tol: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(StabilityMap<B>, Option<abbsim_sweep::Boundary>)> {
    let mut stop: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut hook = |done: usize, total: usize| -> bool {
            Python::attach(|py| {
                if let Some(cb) = &progress
                    && let Err(e) = cb.bind(py).call1((done, total))
                {
                    stop = Some(e);
                    return true;
                }
                if let Err(e) = py.check_signals() {
                    stop = Some(e);
                    return true;
                }
                false
            })
        };
        let map = method::fill(grid, method, opts, &mut hook)?;
        let boundary = method::trace_both(&map, method, rel_tol, opts)?;
        Ok::<_, AbbError>((map, boundary))
    });
    match result {
        Err(AbbError::Cancelled) => Err(stop.unwrap_or_else(|| to_py(AbbError::Cancelled))),
        other => other.py(),
    }
}

/// Fill a stability map (see ``abbsim.stability_map`` for the documented wrapper).
///
/// Returns a ``RawStabilityMap``.
#[pyfunction]
#[pyo3(
    name = "_stability_map",
    signature = (p, x_name, x_values, y_name, y_values, method = "fast", n_threads = None,
                 boundary = true, rel_tol = 1e-6, progress = None)
)]
pub fn stability_map_py<'py>(
    py: Python<'py>,
    p: Input<'py>,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    method: &str,
    n_threads: Option<usize>,
    boundary: bool,
    rel_tol: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<RawStabilityMap> {
    let rel_tol = boundary.then_some(rel_tol);
    with_base!(
        p,
        map_of(
            py, x_name, x_values, y_name, y_values, method, n_threads, rel_tol, progress
        )
    )
}

/// The map of `base` (see `stability_map_py`).
#[allow(clippy::too_many_arguments)]
fn map_of<B: Base>(
    base: B,
    py: Python<'_>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
    rel_tol: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<RawStabilityMap> {
    let (grid, method, opts) =
        checked_grid(base, x_name, x_values, y_name, y_values, method, n_threads)?;
    let (map, boundary) = compute(py, &grid, method, &opts, rel_tol, progress)?;
    map_raw(py, &grid, &map, boundary.as_ref(), method)
}

/// The grid, method and fill options of a map, checked in the order of ``_stability_map``
/// (names, axes, method, grid and its cell cap, for a system every axis value in its
/// quantity's domain, threads).
fn checked_grid<B: Base>(
    base: B,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
) -> PyResult<(Grid<B>, Method, FillOptions)> {
    let xp = base.key(x_name).py()?;
    let yp = base.key(y_name).py()?;
    let x = Axis::from_values(xp, x_values.as_array().iter().copied().collect()).py()?;
    let y = Axis::from_values(yp, y_values.as_array().iter().copied().collect()).py()?;
    let method: Method = method.parse().py()?;
    let grid = Grid::new(base, x, y).py()?;
    let opts = FillOptions::default().threads(n_threads);
    opts.resolved_threads().py()?;
    Ok((grid, method, opts))
}

/// Refuse, without filling anything, what ``_stability_map`` would refuse for this grid
/// (unknown or coupled names, non-monotonic axes, more than ``MAX_CELLS`` cells, method,
/// threads): the client side of ``abbsim.dask.stability_map`` before any tile is submitted.
#[pyfunction]
#[pyo3(
    name = "_map_check",
    signature = (p, x_name, x_values, y_name, y_values, method = "fast", n_threads = None)
)]
pub fn map_check_py(
    p: Input<'_>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
) -> PyResult<()> {
    fn check<B: Base>(
        base: B,
        x_name: &str,
        x_values: PyReadonlyArray1<'_, f64>,
        y_name: &str,
        y_values: PyReadonlyArray1<'_, f64>,
        method: &str,
        n_threads: Option<usize>,
    ) -> PyResult<()> {
        checked_grid(base, x_name, x_values, y_name, y_values, method, n_threads).map(|_| ())
    }
    with_base!(
        p,
        check(x_name, x_values, y_name, y_values, method, n_threads)
    )
}

/// One traced stability boundary of a ``RawStabilityMap`` (frozen; read-only arrays), from
/// which ``abbsim.BoundaryCurve`` is built.
#[pyclass(name = "RawBoundaryCurve", module = "abbsim._abbsim", frozen)]
pub struct RawBoundaryCurve {
    /// Verdict on the side of smaller index.
    #[pyo3(get)]
    from_verdict: &'static str,
    /// Verdict on the side of larger index.
    #[pyo3(get)]
    to_verdict: &'static str,
    /// ``"x"``: located by bisection in x along rows; ``"y"``: in y along columns.
    #[pyo3(get)]
    direction: &'static str,
    /// x of each point, units of the x parameter, shape (k,).
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    /// y of each point, units of the y parameter, shape (k,).
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
}

/// The raw result of ``_stability_map`` and ``_trace_map``, from which
/// ``abbsim.StabilityMap`` is built (frozen; its arrays are read-only). Cell arrays have shape
/// (len(y), len(x)), row-major.
#[pyclass(name = "RawStabilityMap", module = "abbsim._abbsim", frozen)]
pub struct RawStabilityMap {
    /// Verdict codes (indices into ``abbsim.VERDICTS``, see ``_MAP_VERDICTS``), uint8.
    #[pyo3(get)]
    codes: Py<PyArray2<u8>>,
    /// Spectral abscissa, rad/s; NaN where not computed.
    #[pyo3(get)]
    abscissa: Py<PyArray2<f64>>,
    /// Axis values of x.
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    /// Axis values of y.
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
    /// ``"fast"`` or ``"full"``.
    #[pyo3(get)]
    method: &'static str,
    /// Number of failed cells.
    #[pyo3(get)]
    failures: usize,
    /// The first failed cell, ``"cell (iy I, ix J): message"``, or None.
    #[pyo3(get)]
    first_failure: Option<String>,
    /// Cells where the fast method fell back to eigenvalues.
    #[pyo3(get)]
    fallbacks: usize,
    /// The traced boundaries (empty if not traced).
    #[pyo3(get)]
    curves: Py<PyTuple>,
    /// Every located crossing: (x, y, width of the final bracket), shape (c, 3).
    #[pyo3(get)]
    crossings: Py<PyArray2<f64>>,
    /// Cell evaluations spent on the boundary.
    #[pyo3(get)]
    evaluations: usize,
}

/// Verdict names in code order (``abbsim.VERDICTS`` must equal it).
pub fn verdict_names() -> Vec<&'static str> {
    CellVerdict::ALL.iter().map(|v| v.name()).collect()
}

/// The typed raw result of a map and its boundary (see `stability_map_py`).
fn map_raw<B: MapBase>(
    py: Python<'_>,
    grid: &Grid<B>,
    map: &StabilityMap<B>,
    boundary: Option<&abbsim_sweep::Boundary>,
    method: Method,
) -> PyResult<RawStabilityMap> {
    let (ny, nx) = map.shape();
    let codes: Vec<u8> = map.verdict.iter().map(|v| v.code()).collect();
    let mut curves = Vec::new();
    let mut crossings = Vec::new();
    let mut evaluations = 0;
    if let Some(b) = boundary {
        for c in &b.curves {
            let curve = RawBoundaryCurve {
                from_verdict: c.from.name(),
                to_verdict: c.to.name(),
                direction: match c.direction {
                    Direction::AlongX => "x",
                    Direction::AlongY => "y",
                },
                x: raw::vector(py, c.points.iter().map(|p| p.0).collect())?,
                y: raw::vector(py, c.points.iter().map(|p| p.1).collect())?,
            };
            curves.push(Py::new(py, curve)?);
        }
        for c in &b.crossings {
            crossings.extend([c.x, c.y, c.width]);
        }
        evaluations = b.evaluations;
    }
    let k = crossings.len() / 3;
    Ok(RawStabilityMap {
        codes: raw::shaped(py, codes, [ny, nx])?,
        abscissa: raw::shaped(py, map.abscissa.clone(), [ny, nx])?,
        x: raw::vector(py, grid.x.values().to_vec())?,
        y: raw::vector(py, grid.y.values().to_vec())?,
        method: method.name(),
        failures: map.failures,
        first_failure: map
            .first_failure
            .as_ref()
            .map(|f| format!("cell (iy {}, ix {}): {}", f.iy, f.ix, f.message)),
        fallbacks: map.fallbacks,
        curves: PyTuple::new(py, curves)?.unbind(),
        crossings: raw::shaped(py, crossings, [k, 3])?,
        evaluations,
    })
}

/// The boundary of a map assembled from tiles (``abbsim.dask.stability_map``): the map of
/// these verdict codes and abscissae (shape (len(y), len(x)), as filled by
/// ``_stability_map``) traced exactly as ``_stability_map`` traces it. Returns a
/// ``RawStabilityMap``, as ``_stability_map`` (its ``failures`` and ``first_failure`` are not
/// meaningful here).
#[pyfunction]
#[pyo3(
    name = "_trace_map",
    signature = (p, x_name, x_values, y_name, y_values, codes, abscissa, method = "fast",
                 n_threads = None, rel_tol = 1e-6)
)]
#[allow(clippy::too_many_arguments)]
pub fn trace_map_py<'py>(
    py: Python<'py>,
    p: Input<'py>,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    codes: PyReadonlyArray1<'py, u8>,
    abscissa: PyReadonlyArray1<'py, f64>,
    method: &str,
    n_threads: Option<usize>,
    rel_tol: f64,
) -> PyResult<RawStabilityMap> {
    with_base!(
        p,
        trace_of(
            py, x_name, x_values, y_name, y_values, codes, abscissa, method, n_threads, rel_tol
        )
    )
}

/// The boundary of an assembled map around `base` (see `trace_map_py`).
#[allow(clippy::too_many_arguments)]
fn trace_of<B: Base>(
    base: B,
    py: Python<'_>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    codes: PyReadonlyArray1<'_, u8>,
    abscissa: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
    rel_tol: f64,
) -> PyResult<RawStabilityMap> {
    let (grid, method, opts) =
        checked_grid(base, x_name, x_values, y_name, y_values, method, n_threads)?;
    let cells = grid.cells();
    let verdict: Option<Vec<CellVerdict>> = codes
        .as_array()
        .iter()
        .map(|&c| CellVerdict::from_code(c))
        .collect();
    let abscissa: Vec<f64> = abscissa.as_array().iter().copied().collect();
    let Some(verdict) = verdict.filter(|v| v.len() == cells && abscissa.len() == cells) else {
        return Err(to_py(AbbError::option(
            "codes",
            format!("{} codes", codes.len()?),
            format!("must be {cells} verdict codes (0 to 4) with as many abscissae"),
        )));
    };
    let failures = verdict
        .iter()
        .filter(|v| **v == CellVerdict::Failed)
        .count();
    let map = StabilityMap {
        grid: grid.clone(),
        method: method.name().to_string(),
        verdict,
        abscissa,
        failures,
        first_failure: None,
        fallbacks: 0,
    };
    let boundary = py
        .detach(|| method::trace_both(&map, method, Some(rel_tol), &opts))
        .py()?;
    map_raw(py, &grid, &map, boundary.as_ref(), method)
}

//! `abbsim.stability_map`: the binding of abbsim-sweep's parallel map fill and boundary tracing.
//!
//! The fill runs with the GIL released; between chunks the hook re-attaches to call the
//! optional progress callback and `check_signals`, so Ctrl-C (or any pending signal handler
//! that raises) interrupts the fill within one chunk.

use abbsim_core::{AbbError, Param};
use abbsim_sweep::boundary::Direction;
use abbsim_sweep::fill::{CellVerdict, FillOptions, StabilityMap};
use abbsim_sweep::grid::{Axis, Grid};
use abbsim_sweep::method::{self, Method};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{IntoPy, to_py};
use crate::params::PyParams;

/// The map and (optionally) its boundary, computed without the GIL.
fn compute(
    py: Python<'_>,
    grid: &Grid,
    method: Method,
    opts: &FillOptions,
    rel_tol: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(StabilityMap, Option<abbsim_sweep::Boundary>)> {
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
/// Returns a dict: ``verdict`` (uint8 codes, shape (len(y), len(x))), ``abscissa`` (float64,
/// rad/s, same shape, NaN where not computed), ``x``, ``y``, ``method``, ``failures``,
/// ``first_failure`` (str or None), ``fallbacks``, ``codes`` (name -> code), and ``curves``
/// (list of dicts with ``from``, ``to``, ``direction`` ("x" or "y") and ``points``, a float64
/// array of shape (k, 2) of (x, y)), ``crossings`` (float64 array (k, 3): x, y, width),
/// ``evaluations``.
#[pyfunction]
#[pyo3(
    name = "_stability_map",
    signature = (p, x_name, x_values, y_name, y_values, method = "fast", n_threads = None,
                 boundary = true, rel_tol = 1e-6, progress = None)
)]
pub fn stability_map_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    method: &str,
    n_threads: Option<usize>,
    boundary: bool,
    rel_tol: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (grid, method, opts) =
        checked_grid(p, x_name, x_values, y_name, y_values, method, n_threads)?;
    let rel_tol = boundary.then_some(rel_tol);
    let (map, boundary) = compute(py, &grid, method, &opts, rel_tol, progress)?;

    map_dict(py, &grid, &map, boundary.as_ref(), method)
}

/// The grid, method and fill options of a map, checked in the order of ``_stability_map``
/// (names, axes, method, grid and its cell cap, threads).
fn checked_grid(
    p: &PyParams,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
) -> PyResult<(Grid, Method, FillOptions)> {
    let xp: Param = x_name.parse().py()?;
    let yp: Param = y_name.parse().py()?;
    let x = Axis::from_values(xp, x_values.as_array().iter().copied().collect()).py()?;
    let y = Axis::from_values(yp, y_values.as_array().iter().copied().collect()).py()?;
    let method: Method = method.parse().py()?;
    let grid = Grid::new(p.inner, x, y).py()?;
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
    p: &PyParams,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    method: &str,
    n_threads: Option<usize>,
) -> PyResult<()> {
    checked_grid(p, x_name, x_values, y_name, y_values, method, n_threads).map(|_| ())
}

/// The result dict of a map and its boundary (see `stability_map_py`).
fn map_dict<'py>(
    py: Python<'py>,
    grid: &Grid,
    map: &StabilityMap,
    boundary: Option<&abbsim_sweep::Boundary>,
    method: Method,
) -> PyResult<Bound<'py, PyDict>> {
    let (ny, nx) = map.shape();
    let d = PyDict::new(py);
    let codes: Vec<u8> = map.verdict.iter().map(|v| v.code()).collect();
    d.set_item("verdict", PyArray1::from_vec(py, codes).reshape([ny, nx])?)?;
    d.set_item(
        "abscissa",
        PyArray1::from_vec(py, map.abscissa.clone()).reshape([ny, nx])?,
    )?;
    d.set_item("x", PyArray1::from_slice(py, grid.x.values()))?;
    d.set_item("y", PyArray1::from_slice(py, grid.y.values()))?;
    d.set_item("method", method.name())?;
    d.set_item("failures", map.failures)?;
    d.set_item(
        "first_failure",
        map.first_failure
            .as_ref()
            .map(|f| format!("cell (iy {}, ix {}): {}", f.iy, f.ix, f.message)),
    )?;
    d.set_item("fallbacks", map.fallbacks)?;
    let names = PyDict::new(py);
    for v in abbsim_sweep::CellVerdict::ALL {
        names.set_item(v.name(), v.code())?;
    }
    d.set_item("codes", names)?;
    let curves = PyList::empty(py);
    let mut crossings = Vec::new();
    let mut evaluations = 0;
    if let Some(b) = boundary {
        for c in &b.curves {
            let cd = PyDict::new(py);
            cd.set_item("from", c.from.name())?;
            cd.set_item("to", c.to.name())?;
            cd.set_item(
                "direction",
                match c.direction {
                    Direction::AlongX => "x",
                    Direction::AlongY => "y",
                },
            )?;
            let flat: Vec<f64> = c.points.iter().flat_map(|&(a, b)| [a, b]).collect();
            cd.set_item(
                "points",
                PyArray1::from_vec(py, flat).reshape([c.points.len(), 2])?,
            )?;
            curves.append(cd)?;
        }
        for c in &b.crossings {
            crossings.extend([c.x, c.y, c.width]);
        }
        evaluations = b.evaluations;
    }
    let k = crossings.len() / 3;
    d.set_item("curves", curves)?;
    d.set_item(
        "crossings",
        PyArray1::from_vec(py, crossings).reshape([k, 3])?,
    )?;
    d.set_item("evaluations", evaluations)?;
    Ok(d)
}

/// The boundary of a map assembled from tiles (``abbsim.dask.stability_map``): the map of
/// these verdict codes and abscissae (shape (len(y), len(x)), as filled by
/// ``_stability_map``) traced exactly as ``_stability_map`` traces it. Returns the dict of
/// ``_stability_map`` (its ``failures`` and ``first_failure`` are not meaningful here).
#[pyfunction]
#[pyo3(
    name = "_trace_map",
    signature = (p, x_name, x_values, y_name, y_values, codes, abscissa, method = "fast",
                 n_threads = None, rel_tol = 1e-6)
)]
#[allow(clippy::too_many_arguments)]
pub fn trace_map_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    codes: PyReadonlyArray1<'py, u8>,
    abscissa: PyReadonlyArray1<'py, f64>,
    method: &str,
    n_threads: Option<usize>,
    rel_tol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let xp: Param = x_name.parse().py()?;
    let yp: Param = y_name.parse().py()?;
    let x = Axis::from_values(xp, x_values.as_array().iter().copied().collect()).py()?;
    let y = Axis::from_values(yp, y_values.as_array().iter().copied().collect()).py()?;
    let method: Method = method.parse().py()?;
    let grid = Grid::new(p.inner, x, y).py()?;
    let opts = FillOptions::default().threads(n_threads);
    opts.resolved_threads().py()?;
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
    map_dict(py, &grid, &map, boundary.as_ref(), method)
}

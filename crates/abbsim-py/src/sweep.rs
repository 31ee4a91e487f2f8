//! `abbsim.stability_map`: the binding of abbsim-sweep's parallel map fill and boundary tracing.
//!
//! The fill runs with the GIL released; between chunks the hook re-attaches to call the
//! optional progress callback and `check_signals`, so Ctrl-C (or any pending signal handler
//! that raises) interrupts the fill within one chunk.

use abbsim_core::{AbbError, Param};
use abbsim_sweep::boundary::Direction;
use abbsim_sweep::fill::{FillOptions, StabilityMap};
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
    let xp: Param = x_name.parse().py()?;
    let yp: Param = y_name.parse().py()?;
    let x = Axis::from_values(xp, x_values.as_array().iter().copied().collect()).py()?;
    let y = Axis::from_values(yp, y_values.as_array().iter().copied().collect()).py()?;
    let method: Method = method.parse().py()?;
    let grid = Grid::new(p.inner, x, y).py()?;
    let opts = FillOptions::default().threads(n_threads);
    opts.resolved_threads().py()?;
    let rel_tol = boundary.then_some(rel_tol);
    let (map, boundary) = compute(py, &grid, method, &opts, rel_tol, progress)?;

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
    if let Some(b) = &boundary {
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

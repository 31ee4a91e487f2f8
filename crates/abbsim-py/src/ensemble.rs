//! `abbsim.ensemble` and `abbsim.basin_map`: bindings of `abbsim_sweep::ensemble`.
//!
//! The runs happen with the GIL released; between chunks the hook re-attaches to call the
//! optional progress callback and `check_signals`, so Ctrl-C interrupts within one chunk.

use abbsim_core::integrate::{Method, SimOptions};
use abbsim_core::{AbbError, Params};
use abbsim_sweep::ensemble::{self, BasinSpec, Criteria, Ensemble, EnsembleOptions, StartCoord};
use abbsim_sweep::fill::FillOptions;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{IntoPy, to_py};
use crate::params::PyParams;

/// The ensemble options from the binding's arguments.
#[allow(clippy::too_many_arguments)]
fn options(
    t_end: f64,
    method: &str,
    rtol: f64,
    atol: f64,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    samples: usize,
    store_times: Option<PyReadonlyArray1<'_, f64>>,
    criteria: (f64, f64, f64, f64, f64),
    n_threads: Option<usize>,
    chunk: Option<usize>,
) -> PyResult<EnsembleOptions> {
    let mut sim = SimOptions::new(t_end);
    sim.method = method.parse::<Method>().py()?;
    sim.rtol = rtol;
    sim.atol = atol;
    sim.rho_inf = rho_inf;
    sim.first_step = first_step;
    if let Some(h) = max_step {
        sim.max_step = h;
    }
    sim.max_steps = max_steps;
    let mut o = EnsembleOptions::new(sim);
    o.samples = samples;
    o.store_times = store_times.map_or_else(Vec::new, |a| a.as_array().iter().copied().collect());
    let (r_tol, imbalance_tol, rate_tol, circulating_tol, late_fraction) = criteria;
    o.criteria = Criteria {
        r_tol,
        imbalance_tol,
        rate_tol,
        circulating_tol,
        late_fraction,
    };
    let mut fill = FillOptions::default().threads(n_threads);
    if let Some(c) = chunk {
        fill.chunk = c;
    }
    o.fill = fill;
    Ok(o)
}

/// Run `f` without the GIL with a hook that calls `progress(done, total)` and checks signals.
fn detached<F>(py: Python<'_>, progress: Option<Py<PyAny>>, f: F) -> PyResult<Ensemble>
where
    F: FnOnce(&mut dyn FnMut(usize, usize) -> bool) -> abbsim_core::Result<Ensemble> + Send,
{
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
        f(&mut hook)
    });
    match result {
        Err(AbbError::Cancelled) => Err(stop.unwrap_or_else(|| to_py(AbbError::Cancelled))),
        other => other.py(),
    }
}

/// The result as a dict of numpy arrays.
fn to_dict<'py>(py: Python<'py>, e: Ensemble, o: &EnsembleOptions) -> PyResult<Bound<'py, PyDict>> {
    let k = e.len();
    let d = e.ndof;
    let s = e.store_times.len();
    let out = PyDict::new(py);
    let codes: Vec<u8> = e.outcome.iter().map(|v| v.code()).collect();
    out.set_item("codes", PyArray1::from_vec(py, codes))?;
    out.set_item(
        "final_q",
        PyArray1::from_vec(py, e.final_q).reshape([k, d])?,
    )?;
    out.set_item(
        "final_qdot",
        PyArray1::from_vec(py, e.final_qdot).reshape([k, d])?,
    )?;
    out.set_item("peak_r", PyArray1::from_vec(py, e.peak_r))?;
    out.set_item("late_peak_r", PyArray1::from_vec(py, e.late_peak_r))?;
    out.set_item("settle_time", PyArray1::from_vec(py, e.settle_time))?;
    let idx: Vec<u64> = e.errors.iter().map(|(i, _)| *i as u64).collect();
    out.set_item("error_index", PyArray1::from_vec(py, idx))?;
    let texts = PyList::empty(py);
    for (_, t) in &e.errors {
        texts.append(t)?;
    }
    out.set_item("error_text", texts)?;
    out.set_item("store_times", PyArray1::from_slice(py, &e.store_times))?;
    out.set_item(
        "stored",
        PyArray1::from_vec(py, e.stored).reshape([k, s, 2 * d])?,
    )?;
    out.set_item("sample_times", PyArray1::from_vec(py, o.sample_times()))?;
    out.set_item("method", o.sim.method.name())?;
    Ok(out)
}

/// Ensemble over lists (see ``abbsim.ensemble`` for the documented wrapper).
///
/// ``params``: a list of 1 or k Params; ``y0``: float64 (k * 2 ndof,) member-major or None
/// (each member's paper start). ``criteria``: (r_tol, imbalance_tol, rate_tol,
/// circulating_tol, late_fraction). Returns a dict: ``codes`` (uint8 (k,)), ``final_q``,
/// ``final_qdot`` ((k, ndof)), ``peak_r``, ``late_peak_r``, ``settle_time`` ((k,)),
/// ``error_index`` (uint64), ``error_text`` (list of str), ``store_times``, ``stored``
/// ((k, len(store_times), 2 ndof)), ``sample_times``, ``method``.
#[pyfunction]
#[pyo3(
    name = "_ensemble",
    signature = (params, y0, k, t_end, method, rtol, atol, rho_inf, first_step, max_step,
                 max_steps, samples, store_times, criteria, n_threads = None, chunk = None,
                 progress = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn ensemble_py<'py>(
    py: Python<'py>,
    params: Vec<PyRef<'py, PyParams>>,
    y0: Option<PyReadonlyArray1<'py, f64>>,
    k: usize,
    t_end: f64,
    method: &str,
    rtol: f64,
    atol: f64,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    samples: usize,
    store_times: Option<PyReadonlyArray1<'py, f64>>,
    criteria: (f64, f64, f64, f64, f64),
    n_threads: Option<usize>,
    chunk: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = options(
        t_end,
        method,
        rtol,
        atol,
        rho_inf,
        first_step,
        max_step,
        max_steps,
        samples,
        store_times,
        criteria,
        n_threads,
        chunk,
    )?;
    let ps: Vec<Params> = params.iter().map(|p| p.inner).collect();
    let y: Option<Vec<f64>> = y0.map(|a| a.as_array().iter().copied().collect());
    let e = detached(py, progress, |hook| {
        ensemble::run_list(&ps, y.as_deref(), k, &o, hook)
    })?;
    to_dict(py, e, &o)
}

/// Basin ensemble, members ``start .. end`` of the row-major grid (see ``abbsim.basin_map``).
/// Returns the dict of ``_ensemble``.
#[pyfunction]
#[pyo3(
    name = "_basin",
    signature = (p, y0, x_name, x_values, y_name, y_values, start, end, t_end, method, rtol,
                 atol, rho_inf, first_step, max_step, max_steps, samples, criteria,
                 n_threads = None, chunk = None, progress = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn basin_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    y0: PyReadonlyArray1<'py, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    start: usize,
    end: usize,
    t_end: f64,
    method: &str,
    rtol: f64,
    atol: f64,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    samples: usize,
    criteria: (f64, f64, f64, f64, f64),
    n_threads: Option<usize>,
    chunk: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples, None,
        criteria, n_threads, chunk,
    )?;
    let spec = basin_spec(p, y0, x_name, x_values, y_name, y_values)?;
    let e = detached(py, progress, |hook| {
        ensemble::basin(&spec, start..end, &o, hook)
    })?;
    to_dict(py, e, &o)
}

/// Refuse, without running anything, what ``_ensemble`` would refuse for ``k`` members of
/// ``ndof`` degrees of freedom with these options: the integration options (the rule of
/// ``simulate``), samples, stored times, thresholds, threads, and the memory cap. The client
/// side of ``abbsim.dask`` and ``monte_carlo`` call it before any task or draw.
#[pyfunction]
#[pyo3(
    name = "_ensemble_check",
    signature = (ndof, k, t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps,
                 samples, store_times, criteria, n_threads = None, chunk = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn ensemble_check_py(
    ndof: usize,
    k: usize,
    t_end: f64,
    method: &str,
    rtol: f64,
    atol: f64,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    samples: usize,
    store_times: Option<PyReadonlyArray1<'_, f64>>,
    criteria: (f64, f64, f64, f64, f64),
    n_threads: Option<usize>,
    chunk: Option<usize>,
) -> PyResult<()> {
    let o = options(
        t_end,
        method,
        rtol,
        atol,
        rho_inf,
        first_step,
        max_step,
        max_steps,
        samples,
        store_times,
        criteria,
        n_threads,
        chunk,
    )?;
    o.validate().py()?;
    ensemble::check_size(k, ndof, o.store_times.len()).py()
}

/// Refuse, without running anything, what ``_basin`` would refuse for the whole grid: the
/// spec (coordinates, axes, base start), the options and the memory cap of all its members.
#[pyfunction]
#[pyo3(
    name = "_basin_check",
    signature = (p, y0, x_name, x_values, y_name, y_values, t_end, method, rtol, atol, rho_inf,
                 first_step, max_step, max_steps, samples, criteria, n_threads = None,
                 chunk = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn basin_check_py(
    p: &PyParams,
    y0: PyReadonlyArray1<'_, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
    t_end: f64,
    method: &str,
    rtol: f64,
    atol: f64,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    samples: usize,
    criteria: (f64, f64, f64, f64, f64),
    n_threads: Option<usize>,
    chunk: Option<usize>,
) -> PyResult<()> {
    let o = options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples, None,
        criteria, n_threads, chunk,
    )?;
    let spec = basin_spec(p, y0, x_name, x_values, y_name, y_values)?;
    spec.validate().py()?;
    o.validate().py()?;
    ensemble::check_size(spec.len(), p.inner.ndof(), 0).py()
}

/// The basin spec of the bindings' arguments (coordinate names parsed, values copied).
fn basin_spec(
    p: &PyParams,
    y0: PyReadonlyArray1<'_, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
) -> PyResult<BasinSpec> {
    let params = p.inner;
    Ok(BasinSpec {
        params,
        base: y0.as_array().iter().copied().collect(),
        x: (
            StartCoord::parse(x_name, &params).py()?,
            x_values.as_array().iter().copied().collect(),
        ),
        y: (
            StartCoord::parse(y_name, &params).py()?,
            y_values.as_array().iter().copied().collect(),
        ),
    })
}

/// The starts of members ``start .. end`` of a basin grid, float64 (end - start, 2 ndof).
#[pyfunction]
#[pyo3(name = "_basin_starts")]
#[allow(clippy::too_many_arguments)]
pub fn basin_starts_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    y0: PyReadonlyArray1<'py, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    start: usize,
    end: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let params = p.inner;
    let spec = basin_spec(p, y0, x_name, x_values, y_name, y_values)?;
    spec.validate().py()?;
    if start > end || end > spec.len() {
        return Err(to_py(AbbError::option(
            "range",
            format!("{start}..{end}"),
            format!("must lie within 0..{}", spec.len()),
        )));
    }
    let d = 2 * params.ndof();
    let flat: Vec<f64> = (start..end).flat_map(|i| spec.start(i)).collect();
    PyArray1::from_vec(py, flat).reshape([end - start, d])
}

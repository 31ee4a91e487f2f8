//! `abbsim.ensemble` and `abbsim.basin_map`: bindings of `abbsim_sweep::ensemble`.
//!
//! The runs happen with the GIL released; as members complete and at least every 50 ms the hook
//! re-attaches to call the optional progress callback and `check_signals`, so Ctrl-C interrupts
//! within about 50 ms (the running members stop within one integrator step).
//!
//! Every entry takes `Params` or `System` ([`Input`]): a parameter set runs the parameter-set
//! path of abbsim-sweep (`run_list`, `basin`), a system its model (`run_model_list`,
//! `ModelBasin`), each member the `simulate` of its model, bit for bit.

use abbsim_core::integrate::{Method, SimOptions};
use abbsim_core::{AbbError, Model, Params};
use abbsim_sweep::ensemble::{
    self, BasinSpec, Criteria, Ensemble, EnsembleOptions, ModelBasin, Outcome, StartCoord,
};
use abbsim_sweep::fill::FillOptions;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::{IntoPy, to_py};
use crate::raw;
use crate::spin::PySpin;
use crate::system::Input;

/// The members' inputs: all parameter sets or all systems (their models).
enum Members {
    Params(Vec<Params>),
    Models(Vec<Model>),
}

fn members(inputs: &[Input<'_>]) -> PyResult<Members> {
    if inputs.iter().all(|i| matches!(i, Input::Params(_))) {
        return Ok(Members::Params(
            inputs
                .iter()
                .filter_map(|i| match i {
                    Input::Params(p) => Some(p.inner),
                    Input::System(_) => None,
                })
                .collect(),
        ));
    }
    if inputs.iter().all(|i| matches!(i, Input::System(_))) {
        return inputs
            .iter()
            .map(Input::model)
            .collect::<PyResult<Vec<Model>>>()
            .map(Members::Models);
    }
    Err(to_py(AbbError::option(
        "params",
        "a list mixing Params and System",
        "every member must be a Params, or every member a System",
    )))
}

/// A start coordinate of a system's model, by the names of its ``Ensemble.dof_names``:
/// ``x``, ``y`` (coordinates 0 and 1), ``alpha``, ``beta`` (2 and 3, for 4 rotor coordinates),
/// ``q0`` .. ``q{rotor_ndof - 1}``, ``phi_1`` .. ``phi_n``, each with ``_dot`` for its rate;
/// polar ``r0``, ``psi0``, ``r_dot``, ``psi_dot`` of coordinates 0 and 1.
fn model_coord(name: &str, m: &Model) -> abbsim_core::Result<StartCoord> {
    let (d, n) = (m.ndof(), m.n_balls());
    let b0 = d - n;
    let (base, rate) = match name.strip_suffix("_dot") {
        Some(b) => (b, true),
        None => (name, false),
    };
    let idx = match base {
        "x" if b0 >= 2 => Some(0),
        "y" if b0 >= 2 => Some(1),
        "alpha" if b0 == 4 => Some(2),
        "beta" if b0 == 4 => Some(3),
        _ => base
            .strip_prefix("phi_")
            .and_then(|s| s.parse::<usize>().ok())
            .filter(|&i| (1..=n).contains(&i))
            .map(|i| b0 + i - 1)
            .or_else(|| {
                base.strip_prefix('q')
                    .and_then(|s| s.parse::<usize>().ok())
                    .filter(|&i| i < b0)
            }),
    };
    match (idx, base, rate) {
        (Some(i), _, false) => Ok(StartCoord::Q(i)),
        (Some(i), _, true) => Ok(StartCoord::Qdot(i)),
        (None, "r0" | "r", false) if b0 >= 2 => Ok(StartCoord::R),
        (None, "psi0" | "psi", false) if b0 >= 2 => Ok(StartCoord::Psi),
        (None, "r", true) if b0 >= 2 => Ok(StartCoord::RDot),
        (None, "psi", true) if b0 >= 2 => Ok(StartCoord::PsiDot),
        _ => Err(AbbError::option(
            "coordinate",
            format!("{name:?}"),
            format!(
                "must be x, y{}, q0 .. q{}, phi_1 .. phi_{n} (each also with _dot), r0, psi0, \
                 r_dot or psi_dot (a system's coordinates: {b0} rotor coordinates, {n} balls)",
                if b0 == 4 { ", alpha, beta" } else { "" },
                b0.saturating_sub(1)
            ),
        )),
    }
}

/// The name of a start coordinate of a system's model, as [`model_coord`] reads it.
fn model_coord_name(c: StartCoord, m: &Model) -> String {
    let b0 = m.ndof() - m.n_balls();
    let q = |i: usize| -> String {
        match i {
            0 => "x".into(),
            1 => "y".into(),
            2 if b0 == 4 => "alpha".into(),
            3 if b0 == 4 => "beta".into(),
            _ if i >= b0 => format!("phi_{}", i - b0 + 1),
            _ => format!("q{i}"),
        }
    };
    match c {
        StartCoord::Q(i) => q(i),
        StartCoord::Qdot(i) => format!("{}_dot", q(i)),
        StartCoord::R => "r0".into(),
        StartCoord::Psi => "psi0".into(),
        StartCoord::RDot => "r_dot".into(),
        StartCoord::PsiDot => "psi_dot".into(),
    }
}

/// A basin of a system: its model and the checked grid of starts.
fn model_basin<'m>(
    model: &'m Model,
    y0: PyReadonlyArray1<'_, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
) -> PyResult<ModelBasin<'m>> {
    let b = ModelBasin {
        model,
        base: y0.as_array().iter().copied().collect(),
        x: (
            model_coord(x_name, model).py()?,
            x_values.as_array().iter().copied().collect(),
        ),
        y: (
            model_coord(y_name, model).py()?,
            y_values.as_array().iter().copied().collect(),
        ),
    };
    b.validate(&|c| model_coord_name(c, model)).py()?;
    Ok(b)
}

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

/// The members' spin (None: constant, each model's ω) and friction law (``simulate``'s
/// ``friction_law`` / ``friction_velocity``).
fn dynamics(
    o: &mut EnsembleOptions,
    spin: Option<&PySpin>,
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<()> {
    o.spin = spin.map(|s| s.inner.clone());
    o.sim.friction_law = crate::integrate::friction_law(friction_law, friction_velocity)?;
    Ok(())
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

/// The raw result of ``_ensemble`` and ``_basin``, from which ``abbsim.Ensemble`` (and so
/// ``BasinMap`` and ``MonteCarlo``) is built (frozen; its arrays are read-only). ``k``
/// members of ``ndof`` coordinates, ``s`` stored times.
#[pyclass(name = "RawEnsemble", module = "abbsim._abbsim", frozen)]
pub struct RawEnsemble {
    /// Outcome codes (indices into ``abbsim.OUTCOMES``, see ``_OUTCOMES``), uint8, shape (k,).
    #[pyo3(get)]
    codes: Py<PyArray1<u8>>,
    /// Coordinates at t_end, m and rad, shape (k, ndof); NaN rows for failed members.
    #[pyo3(get)]
    final_q: Py<PyArray2<f64>>,
    /// Rates at t_end, m/s and rad/s, shape (k, ndof).
    #[pyo3(get)]
    final_qdot: Py<PyArray2<f64>>,
    /// Peak centroid displacement r over the samples, m, shape (k,).
    #[pyo3(get)]
    peak_r: Py<PyArray1<f64>>,
    /// Peak r over the late window, m, shape (k,).
    #[pyo3(get)]
    late_peak_r: Py<PyArray1<f64>>,
    /// Settling time, s (NaN where not settled), shape (k,).
    #[pyo3(get)]
    settle_time: Py<PyArray1<f64>>,
    /// Indices of the failed members, int64, ascending.
    #[pyo3(get)]
    error_index: Py<PyArray1<i64>>,
    /// Their error texts, one per entry of ``error_index``.
    #[pyo3(get)]
    error_text: Vec<String>,
    /// Times at which states were stored, s, shape (s,).
    #[pyo3(get)]
    store_times: Py<PyArray1<f64>>,
    /// States (q, qdot) at ``store_times``, shape (k, s, 2 ndof).
    #[pyo3(get)]
    stored: Py<PyArray3<f64>>,
    /// The summary sample times, s.
    #[pyo3(get)]
    sample_times: Py<PyArray1<f64>>,
    /// Integration method, ``"generalized-alpha"`` or ``"dop853"``.
    #[pyo3(get)]
    method: String,
    /// Degrees of freedom of every member.
    #[pyo3(get)]
    ndof: usize,
}

/// The typed raw result of an ensemble run.
fn to_raw(py: Python<'_>, e: Ensemble, o: &EnsembleOptions) -> PyResult<RawEnsemble> {
    let k = e.len();
    let d = e.ndof;
    let s = e.store_times.len();
    let codes: Vec<u8> = e.outcome.iter().map(|v| v.code()).collect();
    let mut error_index = Vec::with_capacity(e.errors.len());
    let mut error_text = Vec::with_capacity(e.errors.len());
    for (i, t) in e.errors {
        // a member index is below the 1 GiB cap of the summaries, far below i64::MAX
        error_index.push(i as i64);
        error_text.push(t);
    }
    Ok(RawEnsemble {
        codes: raw::vector(py, codes)?,
        final_q: raw::shaped(py, e.final_q, [k, d])?,
        final_qdot: raw::shaped(py, e.final_qdot, [k, d])?,
        peak_r: raw::vector(py, e.peak_r)?,
        late_peak_r: raw::vector(py, e.late_peak_r)?,
        settle_time: raw::vector(py, e.settle_time)?,
        error_index: raw::vector(py, error_index)?,
        error_text,
        store_times: raw::vector(py, e.store_times)?,
        stored: raw::shaped(py, e.stored, [k, s, 2 * d])?,
        sample_times: raw::vector(py, o.sample_times())?,
        method: o.sim.method.name().to_string(),
        ndof: d,
    })
}

/// Outcome names in code order (``abbsim.OUTCOMES`` must equal it).
pub fn outcome_names() -> Vec<&'static str> {
    Outcome::ALL.iter().map(|o| o.name()).collect()
}

/// Ensemble over lists (see ``abbsim.ensemble`` for the documented wrapper).
///
/// ``params``: a list of 1 or k Params, or of 1 or k System; ``y0``: float64 (k * 2 ndof,) member-major or None
/// (each member's paper start). ``criteria``: (r_tol, imbalance_tol, rate_tol,
/// circulating_tol, late_fraction). Returns a ``RawEnsemble``.
#[pyfunction]
#[pyo3(
    name = "_ensemble",
    signature = (params, y0, k, t_end, method, rtol, atol, rho_inf, first_step, max_step,
                 max_steps, samples, store_times, criteria, n_threads = None, chunk = None,
                 progress = None, spin = None, friction_law = "stick", friction_velocity = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn ensemble_py<'py>(
    py: Python<'py>,
    params: Vec<Input<'py>>,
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
    spin: Option<PyRef<'py, PySpin>>,
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<RawEnsemble> {
    let mut o = options(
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
    dynamics(&mut o, spin.as_deref(), friction_law, friction_velocity)?;
    let ms = members(&params)?;
    let y: Option<Vec<f64>> = y0.map(|a| a.as_array().iter().copied().collect());
    let e = detached(py, progress, |hook| match &ms {
        Members::Params(ps) => ensemble::run_list(ps, y.as_deref(), k, &o, hook),
        Members::Models(ms) => ensemble::run_model_list(ms, y.as_deref(), k, &o, hook),
    })?;
    to_raw(py, e, &o)
}

/// Basin ensemble, members ``start .. end`` of the row-major grid (see ``abbsim.basin_map``).
/// Returns a ``RawEnsemble``, as ``_ensemble``.
#[pyfunction]
#[pyo3(
    name = "_basin",
    signature = (p, y0, x_name, x_values, y_name, y_values, start, end, t_end, method, rtol,
                 atol, rho_inf, first_step, max_step, max_steps, samples, criteria,
                 n_threads = None, chunk = None, progress = None, spin = None,
                 friction_law = "stick", friction_velocity = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn basin_py<'py>(
    py: Python<'py>,
    p: Input<'py>,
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
    spin: Option<PyRef<'py, PySpin>>,
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<RawEnsemble> {
    let mut o = options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples, None,
        criteria, n_threads, chunk,
    )?;
    dynamics(&mut o, spin.as_deref(), friction_law, friction_velocity)?;
    let e = match &p {
        Input::Params(p) => {
            let spec = basin_spec(p.inner, y0, x_name, x_values, y_name, y_values)?;
            detached(py, progress, |hook| {
                ensemble::basin(&spec, start..end, &o, hook)
            })?
        }
        Input::System(s) => {
            let model = s.model()?;
            let b = model_basin(&model, y0, x_name, x_values, y_name, y_values)?;
            detached(py, progress, |hook| b.run(start..end, &o, hook))?
        }
    };
    to_raw(py, e, &o)
}

/// Refuse, without running anything, what ``_ensemble`` would refuse for ``k`` members of
/// ``ndof`` degrees of freedom with these options: the integration options (the rule of
/// ``simulate``), samples, stored times, thresholds, threads, and the memory cap. The client
/// side of ``abbsim.dask`` and ``monte_carlo`` call it before any task or draw.
#[pyfunction]
#[pyo3(
    name = "_ensemble_check",
    signature = (ndof, k, t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps,
                 samples, store_times, criteria, n_threads = None, chunk = None, spin = None,
                 friction_law = "stick", friction_velocity = None)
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
    spin: Option<PyRef<'_, PySpin>>,
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<()> {
    let mut o = options(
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
    dynamics(&mut o, spin.as_deref(), friction_law, friction_velocity)?;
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
                 chunk = None, spin = None, friction_law = "stick", friction_velocity = None)
)]
#[allow(clippy::too_many_arguments)]
pub fn basin_check_py(
    p: Input<'_>,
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
    spin: Option<PyRef<'_, PySpin>>,
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<()> {
    let mut o = options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples, None,
        criteria, n_threads, chunk,
    )?;
    dynamics(&mut o, spin.as_deref(), friction_law, friction_velocity)?;
    let (k, ndof) = match &p {
        Input::Params(p) => {
            let spec = basin_spec(p.inner, y0, x_name, x_values, y_name, y_values)?;
            spec.validate().py()?;
            (spec.len(), p.inner.ndof())
        }
        Input::System(s) => {
            let model = s.model()?;
            let b = model_basin(&model, y0, x_name, x_values, y_name, y_values)?;
            (b.len(), model.ndof())
        }
    };
    o.validate().py()?;
    ensemble::check_size(k, ndof, 0).py()
}

/// The basin spec of the bindings' arguments (coordinate names parsed, values copied).
fn basin_spec(
    params: Params,
    y0: PyReadonlyArray1<'_, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'_, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'_, f64>,
) -> PyResult<BasinSpec> {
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
    p: Input<'py>,
    y0: PyReadonlyArray1<'py, f64>,
    x_name: &str,
    x_values: PyReadonlyArray1<'py, f64>,
    y_name: &str,
    y_values: PyReadonlyArray1<'py, f64>,
    start: usize,
    end: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let model;
    let (len, d, starts): (usize, usize, Box<dyn Fn(usize) -> Vec<f64> + '_>) = match &p {
        Input::Params(p) => {
            let spec = basin_spec(p.inner, y0, x_name, x_values, y_name, y_values)?;
            spec.validate().py()?;
            (
                spec.len(),
                2 * p.inner.ndof(),
                Box::new(move |i| spec.start(i)),
            )
        }
        Input::System(s) => {
            model = s.model()?;
            let b = model_basin(&model, y0, x_name, x_values, y_name, y_values)?;
            (b.len(), 2 * model.ndof(), Box::new(move |i| b.start(i)))
        }
    };
    if start > end || end > len {
        return Err(to_py(AbbError::option(
            "range",
            format!("{start}..{end}"),
            format!("must lie within 0..{len}"),
        )));
    }
    let flat: Vec<f64> = (start..end).flat_map(starts).collect();
    PyArray1::from_vec(py, flat).reshape([end - start, d])
}

//! `abbsim.campbell`, `abbsim.critical_speeds`: thin wrappers over `abbsim_core::modal`
//! (the Python class `Campbell` in python/abbsim/_modal.py holds the arrays).

use std::time::Duration;

use abbsim_core::modal::{self, Whirl};
use numpy::{Complex64, PyArray1, PyArray2, ToPyArray};
use pyo3::prelude::*;

use crate::errors::IntoPy;
use crate::raw;
use crate::system::Input;

/// Whirl codes of `_campbell`: 0 forward, 1 backward, 2 mixed, 255 padding.
fn code(w: Option<Whirl>) -> u8 {
    match w {
        Some(Whirl::Forward) => 0,
        Some(Whirl::Backward) => 1,
        Some(Whirl::Mixed) => 2,
        None => 255,
    }
}

/// Whirl names in code order (``abbsim.WHIRLS`` must equal it; 255 is padding).
pub fn whirl_names() -> Vec<&'static str> {
    let mut all = [Whirl::Forward, Whirl::Backward, Whirl::Mixed];
    all.sort_by_key(|w| code(Some(*w)));
    all.iter().map(|w| w.name()).collect()
}

/// The raw result of ``_campbell``, from which ``abbsim.Campbell`` is built (frozen; its
/// arrays are read-only). Every array has shape (k, n_modes), k speeds, each row ascending
/// in frequency; speeds with fewer modes are padded (NaN, whirl code 255, False, line -1).
#[pyclass(name = "RawCampbell", module = "abbsim._abbsim", frozen)]
pub struct RawCampbell {
    /// Mode columns per speed.
    #[pyo3(get)]
    n_modes: usize,
    /// Stationary-frame eigenvalues s, rad/s, complex128.
    #[pyo3(get)]
    eigenvalue: Py<PyArray2<Complex64>>,
    /// The rotating-frame eigenvalues they come from, rad/s, complex128.
    #[pyo3(get)]
    eigenvalue_rotating: Py<PyArray2<Complex64>>,
    /// Stationary-frame whirl frequencies ``|Im s|``, rad/s.
    #[pyo3(get)]
    frequency: Py<PyArray2<f64>>,
    /// Whirl codes (indices into ``abbsim.WHIRLS``, see ``_WHIRLS``; 255 padding), uint8.
    #[pyo3(get)]
    whirl_code: Py<PyArray2<u8>>,
    /// Log decrements ``-2 pi Re(s) / |Im s|``.
    #[pyo3(get)]
    log_dec: Py<PyArray2<f64>>,
    /// Damping ratios ``-Re(s) / |s|``.
    #[pyo3(get)]
    damping_ratio: Py<PyArray2<f64>>,
    /// Kinetic-energy fraction of rotor motion.
    #[pyo3(get)]
    rotor_share: Py<PyArray2<f64>>,
    /// Kinetic-energy fraction of ball motion.
    #[pyo3(get)]
    ball_share: Py<PyArray2<f64>>,
    /// Whether each mode is stable.
    #[pyo3(get)]
    stable: Py<PyArray2<bool>>,
    /// Tracked line of each entry, int64 (-1 for padding).
    #[pyo3(get)]
    line: Py<PyArray2<i64>>,
}

/// A Campbell diagram at the speeds ``omega`` (rad/s) as a ``RawCampbell``.
#[pyfunction]
#[pyo3(name = "_campbell")]
pub fn campbell_py(
    py: Python<'_>,
    p: Input<'_>,
    omega: Vec<f64>,
    balancer: bool,
) -> PyResult<RawCampbell> {
    let model = p.model()?;
    // Ctrl-C (KeyboardInterrupt) between batches of speeds (one per thread), polled every 50 ms
    let c = crate::errors::detach_with_signals(py, Duration::from_millis(50), |hook| {
        modal::campbell_with_cancel(&model, &omega, balancer, hook)
    })?;
    let shape = [omega.len(), c.n_modes];
    let codes: Vec<u8> = c.whirl.iter().map(|w| code(*w)).collect();
    let line: Vec<i64> = c
        .line
        .iter()
        .map(|&l| if l == usize::MAX { -1 } else { l as i64 })
        .collect();
    Ok(RawCampbell {
        n_modes: c.n_modes,
        eigenvalue: raw::shaped(py, c.eigenvalue, shape)?,
        eigenvalue_rotating: raw::shaped(py, c.eigenvalue_rotating, shape)?,
        frequency: raw::shaped(py, c.frequency, shape)?,
        whirl_code: raw::shaped(py, codes, shape)?,
        log_dec: raw::shaped(py, c.log_dec, shape)?,
        damping_ratio: raw::shaped(py, c.damping_ratio, shape)?,
        rotor_share: raw::shaped(py, c.rotor_share, shape)?,
        ball_share: raw::shaped(py, c.ball_share, shape)?,
        stable: raw::shaped(py, c.stable, shape)?,
        line: raw::shaped(py, line, shape)?,
    })
}

/// Forward synchronous critical speeds in [lo, hi], rad/s.
#[pyfunction]
#[pyo3(name = "_critical_speeds")]
pub fn critical_speeds_py<'py>(
    py: Python<'py>,
    p: Input<'_>,
    lo: f64,
    hi: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let model = p.model()?;
    let v = py
        .detach(move || modal::critical_speeds(&model, lo, hi))
        .py()?;
    Ok(v.to_pyarray(py))
}

/// Synchronous critical speeds of the rotor alone in [lo, hi], rad/s, with the whirl name of
/// the mode at each (anisotropic supports: every line's crossing; isotropic: the forward ones).
#[pyfunction]
#[pyo3(name = "_critical_speeds_whirl")]
pub fn critical_speeds_whirl_py(
    py: Python<'_>,
    p: Input<'_>,
    lo: f64,
    hi: f64,
) -> PyResult<(Vec<f64>, Vec<&'static str>)> {
    let model = p.model()?;
    let v = py
        .detach(move || modal::critical_speeds_whirl(&model, lo, hi))
        .py()?;
    Ok(v.into_iter().map(|(w, h)| (w, h.name())).unzip())
}

/// The per-direction approximation of the critical speeds (x-direction, y-direction), rad/s.
#[pyfunction]
#[pyo3(name = "_critical_speeds_per_direction")]
pub fn critical_speeds_per_direction_py(
    py: Python<'_>,
    p: Input<'_>,
    lo: f64,
    hi: f64,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let model = p.model()?;
    py.detach(move || modal::critical_speeds_per_direction(&model, lo, hi))
        .py()
}

/// The unbalance response of the rotor without its balls (``abbsim.unbalance_response``):
/// ``(q, amplitude, phase, node_names, forward, backward, amplitude_x, amplitude_y, phase_x,
/// phase_y, stationary)`` with ``q`` of shape (k, rotor_ndof), the per-node arrays of shape
/// (nodes, k) and ``stationary`` complex of shape (k, rotor_ndof).
#[pyfunction]
#[pyo3(name = "_unbalance_response")]
#[allow(clippy::type_complexity)]
pub fn unbalance_response_py<'py>(
    py: Python<'py>,
    p: Input<'_>,
    omega: Vec<f64>,
) -> PyResult<(
    Py<PyArray2<f64>>,
    Py<PyArray2<f64>>,
    Py<PyArray2<f64>>,
    Vec<String>,
    [Py<PyArray2<f64>>; 6],
    Py<PyArray2<Complex64>>,
)> {
    let model = p.model()?;
    let names: Vec<String> = model.rotor().nodes.iter().map(|n| n.name.clone()).collect();
    let r = crate::errors::detach_with_signals(py, Duration::from_millis(50), |hook| {
        modal::unbalance_response_with_cancel(&model, &omega, hook)
    })?;
    let (k, nr, nn) = (r.omega.len(), model.rotor_ndof(), names.len());
    let flat = |rows: Vec<Vec<f64>>| rows.into_iter().flatten().collect::<Vec<f64>>();
    let stationary: Vec<Complex64> = r.stationary.into_iter().flatten().collect();
    Ok((
        raw::shaped(py, flat(r.q), [k, nr])?,
        raw::shaped(py, flat(r.amplitude), [nn, k])?,
        raw::shaped(py, flat(r.phase), [nn, k])?,
        names,
        [
            raw::shaped(py, flat(r.forward), [nn, k])?,
            raw::shaped(py, flat(r.backward), [nn, k])?,
            raw::shaped(py, flat(r.amplitude_x), [nn, k])?,
            raw::shaped(py, flat(r.amplitude_y), [nn, k])?,
            raw::shaped(py, flat(r.phase_x), [nn, k])?,
            raw::shaped(py, flat(r.phase_y), [nn, k])?,
        ],
        raw::shaped(py, stationary, [k, nr])?,
    ))
}

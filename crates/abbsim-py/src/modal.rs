//! `abbsim.campbell`, `abbsim.critical_speeds`: thin wrappers over `abbsim_core::modal`
//! (the Python class `Campbell` in python/abbsim/_modal.py holds the arrays).

use std::time::Duration;

use abbsim_core::Model;
use abbsim_core::modal::{self, Whirl};
use numpy::{Complex64, PyArray1, ToPyArray};
use pyo3::prelude::*;

use crate::errors::IntoPy;
use crate::params::PyParams;

/// Whirl codes of `_campbell`: 0 forward, 1 backward, 2 mixed, 255 padding.
fn code(w: Option<Whirl>) -> u8 {
    match w {
        Some(Whirl::Forward) => 0,
        Some(Whirl::Backward) => 1,
        Some(Whirl::Mixed) => 2,
        None => 255,
    }
}

/// Flat arrays of a Campbell diagram, row-major (k, n_modes):
/// (n_modes, eigenvalue, eigenvalue_rotating, frequency, whirl codes, log_dec, damping_ratio,
/// rotor_share, ball_share, stable, line (-1 = padding)).
#[pyfunction]
#[pyo3(name = "_campbell")]
#[allow(clippy::type_complexity)]
pub fn campbell_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    omega: Vec<f64>,
    balancer: bool,
) -> PyResult<(
    usize,
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let inner = p.inner;
    // Ctrl-C (KeyboardInterrupt) between speeds, polled every 50 ms
    let c = crate::errors::detach_with_signals(py, Duration::from_millis(50), |hook| {
        modal::campbell_with_cancel(&Model::new(&inner), &omega, balancer, hook)
    })?;
    let codes: Vec<u8> = c.whirl.iter().map(|w| code(*w)).collect();
    let line: Vec<i64> = c
        .line
        .iter()
        .map(|&l| if l == usize::MAX { -1 } else { l as i64 })
        .collect();
    Ok((
        c.n_modes,
        c.eigenvalue.to_pyarray(py),
        c.eigenvalue_rotating.to_pyarray(py),
        c.frequency.to_pyarray(py),
        codes.to_pyarray(py),
        c.log_dec.to_pyarray(py),
        c.damping_ratio.to_pyarray(py),
        c.rotor_share.to_pyarray(py),
        c.ball_share.to_pyarray(py),
        c.stable.to_pyarray(py),
        line.to_pyarray(py),
    ))
}

/// Forward synchronous critical speeds in [lo, hi], rad/s.
#[pyfunction]
#[pyo3(name = "_critical_speeds")]
pub fn critical_speeds_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    lo: f64,
    hi: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let inner = p.inner;
    let v = py
        .detach(move || modal::critical_speeds(&Model::new(&inner), lo, hi))
        .py()?;
    Ok(v.to_pyarray(py))
}

//! `abbsim.held_state`, `abbsim.stick_set`, `abbsim.dead_band`: thin wrappers over
//! `abbsim_core::friction` (the Python classes live in python/abbsim/_friction.py).

use std::time::Duration;

use abbsim_core::friction;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::IntoPy;
use crate::raw;
use crate::system::Input;

/// The held state: (q, torque, normal, ratio, whirl), SI.
type HeldArrays = (
    Py<PyArray1<f64>>,
    Py<PyArray1<f64>>,
    Py<PyArray1<f64>>,
    Py<PyArray1<f64>>,
    Py<PyArray1<f64>>,
);

/// The steady state with every ball held at `phi` (rad): (q, torque N·m, normal N, ratio,
/// whirl m per race).
#[pyfunction]
#[pyo3(name = "_held_state")]
pub fn held_state_py(py: Python<'_>, p: Input<'_>, phi: Vec<f64>) -> PyResult<HeldArrays> {
    let model = p.model()?;
    let h = py.detach(move || friction::held(&model, &phi)).py()?;
    let n = |v: Vec<f64>| raw::shaped(py, v.clone(), [v.len()]);
    Ok((
        n(h.q)?,
        n(h.torque)?,
        n(h.normal)?,
        n(h.ratio)?,
        n(h.whirl)?,
    ))
}

/// The stick grid: (angles_a, angles_b, ratio, whirl, imbalance, balanced), the three grids
/// (n, n), `balanced` the race's two balanced angles where the balanced state exists.
type GridArrays = (
    Py<PyArray1<f64>>,
    Py<PyArray1<f64>>,
    Py<PyArray2<f64>>,
    Py<PyArray2<f64>>,
    Py<PyArray2<f64>>,
    Option<(f64, f64)>,
);

/// The stick grid of race `race` on `n × n` angles, over the torus or `window` (rad).
#[pyfunction]
#[pyo3(name = "_stick_grid")]
pub fn stick_grid_py(
    py: Python<'_>,
    p: Input<'_>,
    race: usize,
    n: usize,
    window: Option<[[f64; 2]; 2]>,
) -> PyResult<GridArrays> {
    let model = p.model()?;
    // Ctrl-C (KeyboardInterrupt) between grid rows, polled every 50 ms
    let g = crate::errors::detach_with_signals(py, Duration::from_millis(50), |hook| {
        friction::stick_grid_with_cancel(&model, race, n, window, hook)
    })?;
    let nr = model.rotor_ndof();
    let balanced = match (model.first_ball(race), model.balance()) {
        (Some(f), Ok(b)) if f >= nr && f + 1 - nr < b.phi.len() => {
            Some((b.phi[f - nr], b.phi[f + 1 - nr]))
        }
        _ => None,
    };
    Ok((
        raw::shaped(py, g.angles_a, [n])?,
        raw::shaped(py, g.angles_b, [n])?,
        raw::shaped(py, g.ratio, [n, n])?,
        raw::shaped(py, g.whirl, [n, n])?,
        raw::shaped(py, g.imbalance, [n, n])?,
        balanced,
    ))
}

/// Component labels (n, n) of the cells with `ratio <= mu` (4-neighbours; periodic where asked).
#[pyfunction]
#[pyo3(name = "_stick_labels")]
pub fn stick_labels_py(
    py: Python<'_>,
    ratio: PyReadonlyArray1<'_, f64>,
    n: usize,
    mu: f64,
    periodic: bool,
) -> PyResult<Py<PyArray2<i32>>> {
    let r = ratio.as_slice()?;
    if r.len() != n * n {
        return Err(abbsim_core::AbbError::option(
            "ratio",
            format!("length {}", r.len()),
            format!("must have n * n = {} entries", n * n),
        ))
        .py();
    }
    let mask: Vec<bool> = r.iter().map(|v| *v <= mu).collect();
    let labels = py.detach(move || friction::label_components(&mask, n, periodic));
    raw::shaped(py, labels, [n, n])
}

/// One corner: (phi_a, phi_b, sign_a, sign_b, whirl m, imbalance kg·m, others).
type CornerTuple = (f64, f64, i8, i8, f64, f64, f64);

/// The four corners of the dead band of race `race` for `mu`.
#[pyfunction]
#[pyo3(name = "_dead_band_corners")]
pub fn dead_band_corners_py(
    py: Python<'_>,
    p: Input<'_>,
    race: usize,
    mu: f64,
) -> PyResult<Vec<CornerTuple>> {
    let model = p.model()?;
    let c = py
        .detach(move || friction::dead_band_corners(&model, race, mu))
        .py()?;
    Ok(c.into_iter()
        .map(|c| {
            (
                c.phi[0],
                c.phi[1],
                c.signs[0],
                c.signs[1],
                c.whirl,
                c.imbalance,
                c.others,
            )
        })
        .collect())
}

/// The freeze speed (rad/s) of race `race` for `mu` on `[lo, hi]` rad/s; `None` if every
/// configuration sticks on the whole range.
#[pyfunction]
#[pyo3(name = "_freeze_speed")]
pub fn freeze_speed_py(
    py: Python<'_>,
    p: Input<'_>,
    race: usize,
    mu: f64,
    lo: f64,
    hi: f64,
    n: usize,
) -> PyResult<Option<f64>> {
    let model = p.model()?;
    // Ctrl-C (KeyboardInterrupt) between speeds, polled every 50 ms
    crate::errors::detach_with_signals(py, Duration::from_millis(50), |hook| {
        friction::freeze_speed(&model, race, mu, lo, hi, n, hook)
    })
}

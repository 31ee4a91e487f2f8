//! `abbsim.simulate` and `abbsim.state_from_paper`: bindings of `abbsim_core::integrate`.
//!
//! The integration runs with the GIL released; every ~50 ms of wall time the cancel hook
//! re-attaches briefly and calls `check_signals`, so Ctrl-C (or any signal handler that
//! raises) stops the run with the handler's exception.

use std::time::Duration;

use abbsim_core::eom::PolarState;
use abbsim_core::integrate::{
    Method, SimOptions, paper_initial_state, simulate_spin, simulate_with_cancel,
};
use abbsim_core::{AbbError, Model};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{IntoPy, detach_with_signals, to_py};
use crate::params::PyParams;
use crate::spin::PySpin;

/// How often the released integration re-attaches to look for signals.
const SIGNAL_PERIOD: Duration = Duration::from_millis(50);

fn rows_to_array(rows: &[Vec<f64>], d: usize) -> Array2<f64> {
    let mut flat = Vec::with_capacity(rows.len() * d);
    for r in rows {
        flat.extend_from_slice(r);
    }
    // rows all have d entries by construction of the solution
    Array2::from_shape_vec((rows.len(), d), flat).unwrap_or_else(|_| Array2::zeros((0, d)))
}

/// Integrate the ABB (see ``abbsim.simulate`` for the documented wrapper).
///
/// Returns a dict: ``t`` (shape (k,)), ``q`` and ``qdot`` (shape (k, n_balls + 4)),
/// ``omega`` and ``torque`` (shape (k,), rad/s and N m), ``success``, ``message``, ``method``,
/// and the statistics ``nfev``, ``njev``, ``nlu``,
/// ``steps``, ``rejected``, ``newton_iterations``, ``newton_failures``.
#[pyfunction]
#[pyo3(
    name = "_simulate",
    signature = (p, t_end, y0 = None, t_eval = None, method = "generalized-alpha",
                 rtol = 1e-8, atol = 1e-10, dt = None, rho_inf = 0.8, first_step = None,
                 max_step = None, max_steps = 50_000_000, spin = None)
)]
pub fn simulate_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    t_end: f64,
    y0: Option<PyReadonlyArray1<'py, f64>>,
    t_eval: Option<PyReadonlyArray1<'py, f64>>,
    method: &str,
    rtol: f64,
    atol: f64,
    dt: Option<f64>,
    rho_inf: f64,
    first_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
    spin: Option<PyRef<'py, PySpin>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut o = SimOptions::new(t_end);
    o.method = method.parse::<Method>().py()?;
    o.y0 = y0.map(|a| a.as_array().iter().copied().collect());
    o.t_eval = t_eval.map(|a| a.as_array().iter().copied().collect());
    o.rtol = rtol;
    o.atol = atol;
    o.dt = dt;
    o.rho_inf = rho_inf;
    o.first_step = first_step;
    if let Some(h) = max_step {
        o.max_step = h;
    }
    o.max_steps = max_steps;
    let params = p.inner;
    let spin = spin.map(|s| s.inner.clone());
    let sol = detach_with_signals(py, SIGNAL_PERIOD, |cancel| match &spin {
        None => simulate_with_cancel(&Model::new(&params), &o, cancel),
        Some(s) => simulate_spin(&Model::new(&params), s, &o, cancel),
    })?;
    let d = params.ndof();
    let out = PyDict::new(py);
    out.set_item("t", sol.t.clone().into_pyarray(py))?;
    out.set_item("q", rows_to_array(&sol.q, d).into_pyarray(py))?;
    out.set_item("qdot", rows_to_array(&sol.qdot, d).into_pyarray(py))?;
    out.set_item("omega", sol.omega.clone().into_pyarray(py))?;
    out.set_item("torque", sol.torque.clone().into_pyarray(py))?;
    out.set_item("success", sol.success)?;
    out.set_item("message", sol.message.clone())?;
    out.set_item("method", o.method.name())?;
    let s = sol.stats;
    out.set_item("nfev", s.nfev)?;
    out.set_item("njev", s.njev)?;
    out.set_item("nlu", s.nlu)?;
    out.set_item("steps", s.steps)?;
    out.set_item("rejected", s.rejected)?;
    out.set_item("newton_iterations", s.newton_iterations)?;
    out.set_item("newton_failures", s.newton_failures)?;
    Ok(out)
}

/// The regular state ``(q, qdot)`` (shape (2 (n_balls + 4),)) of a state given in the
/// paper's polar coordinates (see ``abbsim.state_from_paper``).
#[pyfunction]
#[pyo3(
    name = "_state_from_paper",
    signature = (p, r, psi, alpha, beta, phi, r_dot, psi_dot, alpha_dot, beta_dot, phi_dot)
)]
pub fn state_from_paper_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    r: f64,
    psi: f64,
    alpha: f64,
    beta: f64,
    phi: PyReadonlyArray1<'py, f64>,
    r_dot: f64,
    psi_dot: f64,
    alpha_dot: f64,
    beta_dot: f64,
    phi_dot: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let n = p.inner.n_balls();
    let phi: Vec<f64> = phi.as_array().iter().copied().collect();
    let phi_dot: Vec<f64> = phi_dot.as_array().iter().copied().collect();
    if phi.len() != n {
        return Err(to_py(AbbError::option(
            "phi",
            format!("length {}", phi.len()),
            format!("must have n_balls = {n} entries"),
        )));
    }
    // each coordinate checked under its own name (the core names only the `polar state`)
    let scalars = [
        ("r", r),
        ("psi", psi),
        ("alpha", alpha),
        ("beta", beta),
        ("r_dot", r_dot),
        ("psi_dot", psi_dot),
        ("alpha_dot", alpha_dot),
        ("beta_dot", beta_dot),
    ];
    let entries = phi
        .iter()
        .enumerate()
        .map(|(i, &v)| (format!("phi[{i}]"), v))
        .chain(
            phi_dot
                .iter()
                .enumerate()
                .map(|(i, &v)| (format!("phi_dot[{i}]"), v)),
        );
    for (name, v) in scalars
        .iter()
        .map(|&(n, v)| (n.to_string(), v))
        .chain(entries)
    {
        if !v.is_finite() {
            return Err(to_py(AbbError::option(name, v, "must be finite")));
        }
    }
    if r < 0.0 {
        return Err(to_py(AbbError::option("r", r, "must be >= 0")));
    }
    // n_balls = 0 (the rotor without its balancer): the same polar -> regular map with one
    // placeholder ball, whose entries are then dropped, so that the rotor's state comes from
    // the one formula of `PolarState::to_regular`
    let placeholder = n == 0;
    let (phi, phi_dot) = if placeholder {
        (vec![0.0], vec![0.0])
    } else {
        (phi, phi_dot)
    };
    let s = PolarState {
        r,
        psi,
        alpha,
        beta,
        phi,
        r_dot,
        psi_dot,
        alpha_dot,
        beta_dot,
        phi_dot,
    };
    let (mut q, mut qd) = s.to_regular().py()?;
    if placeholder {
        q.truncate(4);
        qd.truncate(4);
    }
    if !p.inner.rotor().tilts() {
        // a rotor without tilt (jeffcott): q = (x, y, phi_1..phi_n); alpha, beta are ignored
        q.drain(2..4);
        qd.drain(2..4);
    }
    q.extend_from_slice(&qd);
    Ok(q.into_pyarray(py))
}

/// The paper's initial state (r = 1 mm, psi = 0, alpha = beta = 18 deg, phi_i = i * 45 deg,
/// zero rates) as a regular state of shape (2 (n_balls + 4),).
#[pyfunction]
#[pyo3(name = "_paper_initial_state")]
pub fn paper_initial_state_py<'py>(py: Python<'py>, p: &PyParams) -> Bound<'py, PyArray1<f64>> {
    paper_initial_state(&Model::new(&p.inner)).into_pyarray(py)
}

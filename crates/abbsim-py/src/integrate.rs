//! `abbsim.simulate` and `abbsim.state_from_paper`: bindings of `abbsim_core::integrate`.
//!
//! The integration runs with the GIL released; every ~50 ms of wall time the cancel hook
//! re-attaches briefly and calls `check_signals`, so Ctrl-C (or any signal handler that
//! raises) stops the run with the handler's exception.

use std::time::Duration;

use abbsim_core::AbbError;
use abbsim_core::eom::PolarState;
use abbsim_core::integrate::{
    Method, SimOptions, paper_initial_state, simulate_spin, simulate_with_cancel,
};
use abbsim_core::model::FrictionLaw;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::{IntoPy, detach_with_signals, to_py};
use crate::params::PyParams;
use crate::raw;
use crate::spin::PySpin;
use crate::system::Input;

/// How often the released integration re-attaches to look for signals.
const SIGNAL_PERIOD: Duration = Duration::from_millis(50);

/// The rows of a solution's `q` or `qdot`, `d` entries each, as one row-major vector.
fn flatten(rows: &[Vec<f64>], d: usize) -> Vec<f64> {
    let mut flat = Vec::with_capacity(rows.len() * d);
    for r in rows {
        flat.extend_from_slice(r);
    }
    flat
}

/// The raw result of ``_simulate``, from which ``abbsim.Solution`` is built (frozen; its
/// arrays are read-only). ``k`` output times, ``ndof`` coordinates (``n_balls + 4``, or
/// ``n_balls + 2`` for the Jeffcott rotor).
#[pyclass(name = "RawSolution", module = "abbsim._abbsim", frozen)]
pub struct RawSolution {
    /// Output times, s, shape (k,).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Regular coordinates (x, y, alpha, beta, phi_1..phi_n), m and rad, shape (k, ndof).
    #[pyo3(get)]
    q: Py<PyArray2<f64>>,
    /// Their rates, m/s and rad/s, shape (k, ndof).
    #[pyo3(get)]
    qdot: Py<PyArray2<f64>>,
    /// Spin speed at each output time, rad/s, shape (k,).
    #[pyo3(get)]
    omega: Py<PyArray1<f64>>,
    /// Drive torque about the spin axis at each output time, N m, shape (k,).
    #[pyo3(get)]
    torque: Py<PyArray1<f64>>,
    /// Whether the run reached t_end.
    #[pyo3(get)]
    success: bool,
    /// What happened, in words.
    #[pyo3(get)]
    message: String,
    /// ``"generalized-alpha"`` or ``"dop853"``.
    #[pyo3(get)]
    method: String,
    /// Evaluations of M and N.
    #[pyo3(get)]
    nfev: usize,
    /// Evaluations of the tangents.
    #[pyo3(get)]
    njev: usize,
    /// LU factorizations.
    #[pyo3(get)]
    nlu: usize,
    /// Accepted steps.
    #[pyo3(get)]
    steps: usize,
    /// Rejected steps.
    #[pyo3(get)]
    rejected: usize,
    /// Newton iterations (generalized-alpha).
    #[pyo3(get)]
    newton_iterations: usize,
    /// Newton failures (generalized-alpha).
    #[pyo3(get)]
    newton_failures: usize,
    /// Stick and slip events: times, s, shape (e,).
    #[pyo3(get)]
    event_t: Py<PyArray1<f64>>,
    /// The ball of each event (0-based over all balls), shape (e,).
    #[pyo3(get)]
    event_ball: Py<PyArray1<i64>>,
    /// What happened: ``"start"``, ``"stick"``, ``"slip"`` or ``"reverse"``.
    #[pyo3(get)]
    event_kind: Vec<&'static str>,
    /// The ball's mode from then on: ``"stuck"``, ``"forward"`` or ``"backward"``.
    #[pyo3(get)]
    event_mode: Vec<&'static str>,
}

/// The friction law named `law` (``"stick"`` or ``"smooth"``, the latter with its velocity).
pub(crate) fn friction_law(law: &str, velocity: Option<f64>) -> PyResult<FrictionLaw> {
    match (law.to_ascii_lowercase().as_str(), velocity) {
        ("stick", None) => Ok(FrictionLaw::Stick),
        ("stick", Some(v)) => Err(to_py(AbbError::option(
            "friction_velocity",
            v,
            "applies only to friction_law=\"smooth\"",
        ))),
        ("smooth", Some(v)) => Ok(FrictionLaw::Smooth { velocity: v }),
        ("smooth", None) => Err(to_py(AbbError::option(
            "friction_velocity",
            "None",
            "must be given (rad/s, > 0) for friction_law=\"smooth\"",
        ))),
        _ => Err(to_py(AbbError::option(
            "friction_law",
            format!("{law:?}"),
            "must be \"stick\" or \"smooth\"",
        ))),
    }
}

/// Integrate the ABB (see ``abbsim.simulate`` for the documented wrapper); returns a
/// ``RawSolution``.
#[pyfunction]
#[pyo3(
    name = "_simulate",
    signature = (p, t_end, y0 = None, t_eval = None, method = "generalized-alpha",
                 rtol = 1e-8, atol = 1e-10, dt = None, rho_inf = 0.8, first_step = None,
                 max_step = None, max_steps = 50_000_000, spin = None,
                 friction_law = "stick", friction_velocity = None)
)]
pub fn simulate_py<'py>(
    py: Python<'py>,
    p: Input<'py>,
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
    friction_law: &str,
    friction_velocity: Option<f64>,
) -> PyResult<RawSolution> {
    let mut o = SimOptions::new(t_end);
    o.friction_law = self::friction_law(friction_law, friction_velocity)?;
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
    let model = p.model()?;
    let spin = spin.map(|s| s.inner.clone());
    let d = model.ndof();
    let sol = detach_with_signals(py, SIGNAL_PERIOD, |cancel| match &spin {
        None => simulate_with_cancel(&model, &o, cancel),
        Some(s) => simulate_spin(&model, s, &o, cancel),
    })?;
    let k = sol.t.len();
    let s = sol.stats;
    let ev = &sol.ball_events;
    let event_t = raw::vector(py, ev.iter().map(|e| e.t).collect())?;
    let event_ball = raw::vector(py, ev.iter().map(|e| e.ball as i64).collect())?;
    let event_kind = ev.iter().map(|e| e.kind.name()).collect();
    let event_mode = ev.iter().map(|e| e.mode.name()).collect();
    Ok(RawSolution {
        event_t,
        event_ball,
        event_kind,
        event_mode,
        q: raw::shaped(py, flatten(&sol.q, d), [k, d])?,
        qdot: raw::shaped(py, flatten(&sol.qdot, d), [k, d])?,
        t: raw::vector(py, sol.t)?,
        omega: raw::vector(py, sol.omega)?,
        torque: raw::vector(py, sol.torque)?,
        success: sol.success,
        message: sol.message,
        method: o.method.name().to_string(),
        nfev: s.nfev,
        njev: s.njev,
        nlu: s.nlu,
        steps: s.steps,
        rejected: s.rejected,
        newton_iterations: s.newton_iterations,
        newton_failures: s.newton_failures,
    })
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
/// zero rates) as a regular state of shape (2 ndof,); for a System placed on its first
/// balancer's node (the default start of ``simulate``).
#[pyfunction]
#[pyo3(name = "_paper_initial_state")]
pub fn paper_initial_state_py<'py>(
    py: Python<'py>,
    p: Input<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    Ok(paper_initial_state(&p.model()?).into_pyarray(py))
}

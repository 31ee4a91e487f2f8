//! `abbsim.eom`: the mass matrix and force vector at a state.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, ToPyArray};
use pyo3::prelude::*;

use crate::errors::IntoPy;
use crate::params::PyParams;

/// Mass matrix M(q) (shape (n+4, n+4)) and force vector N(q, qdot) (shape (n+4,)) of the
/// equations M(q) qddot + N(q, qdot) = 0, in the regular coordinates
/// q = (x, y, alpha, beta, phi_1..phi_n) (m, m, rad, rad, rad), at the spin angle `theta`
/// (rad; read by anisotropic supports only).
#[pyfunction]
#[pyo3(name = "_eom", signature = (p, q, qdot, theta=0.0))]
pub fn eom_py<'py>(
    py: Python<'py>,
    p: &PyParams,
    q: PyReadonlyArray1<'py, f64>,
    qdot: PyReadonlyArray1<'py, f64>,
    theta: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>)> {
    let q: Vec<f64> = q.as_array().iter().copied().collect();
    let qd: Vec<f64> = qdot.as_array().iter().copied().collect();
    let (m, f) =
        abbsim_core::eom::mass_and_force_at(&abbsim_core::Model::new(&p.inner), &q, &qd, theta)
            .py()?;
    let d = m.nrows();
    let rows: Vec<Vec<f64>> = (0..d)
        .map(|i| (0..d).map(|j| m[(i, j)]).collect())
        .collect();
    let m = PyArray2::from_vec2(py, &rows)?;
    Ok((m, f.as_slice().to_pyarray(py)))
}

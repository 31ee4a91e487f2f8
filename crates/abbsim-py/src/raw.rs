//! Read-only numpy arrays for the typed raw results (`RawSolution`, `RawEnsemble`, ...) that
//! the bindings hand to the Python result classes: each array is made once, without a copy of
//! its `Vec`, and cannot be written through afterwards.

use numpy::ndarray::{Dimension, IntoDimension};
use numpy::{Element, PyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// `a` with numpy's WRITEABLE flag cleared, detached from the GIL lifetime.
pub fn frozen<T: Element, D: Dimension>(
    a: Bound<'_, PyArray<T, D>>,
) -> PyResult<Py<PyArray<T, D>>> {
    a.try_readwrite()?.make_nonwriteable();
    Ok(a.unbind())
}

/// A read-only 1-d array owning `v` (no copy).
pub fn vector<T: Element>(py: Python<'_>, v: Vec<T>) -> PyResult<Py<PyArray1<T>>> {
    frozen(PyArray1::from_vec(py, v))
}

/// A read-only array of `shape` over the row-major `v` (no copy); an error if the lengths
/// disagree (never, by construction of the results).
pub fn shaped<T: Element, S: IntoDimension>(
    py: Python<'_>,
    v: Vec<T>,
    shape: S,
) -> PyResult<Py<PyArray<T, S::Dim>>> {
    frozen(PyArray1::from_vec(py, v).reshape(shape)?)
}

//! Argument parsing of the system classes: every failure a ParameterError naming the argument.

use std::fmt::Display;

use abbsim_core::AbbError;
use abbsim_core::model::Node;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::to_py;
use crate::raw;

pub(super) fn bad(name: impl Into<String>, value: impl Display, rule: impl Into<String>) -> PyErr {
    to_py(AbbError::option(name, value.to_string(), rule))
}

pub(super) fn repr_of(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map_or_else(|_| "?".to_string(), |r| r.to_string())
}

pub(super) fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.get_type().name().is_ok_and(|n| {
        let n = n.to_string();
        n == "bool" || n == "bool_"
    })
}

/// A real scalar (int, float, numpy scalar), or ParameterError naming it (bools refused).
pub(super) fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if is_bool(obj) || obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad(name, repr_of(obj), "must be a real number"));
    }
    obj.extract::<f64>()
        .map_err(|_| bad(name, repr_of(obj), "must be a real number"))
}

/// A whole number >= 0 (int, numpy integer), or ParameterError naming it (bools and floats
/// refused).
pub(super) fn index(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if is_bool(obj) {
        return Err(bad(
            name,
            repr_of(obj),
            "must be an integer >= 0, not a bool",
        ));
    }
    let v: i64 = obj
        .extract()
        .map_err(|_| bad(name, repr_of(obj), "must be an integer >= 0"))?;
    usize::try_from(v).map_err(|_| bad(name, v, "must be an integer >= 0"))
}

/// A real n x n matrix as (n, row-major entries), or ParameterError naming it.
pub(super) fn matrix(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
) -> PyResult<(usize, Vec<f64>)> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        bad(
            name,
            repr_of(obj),
            format!("cannot be read as an array ({e})"),
        )
    })?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(bad(
            name,
            format!("an array of dtype {}", dtype.str()?),
            "must be a real matrix (float or integer entries)",
        ));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let text = format!(
        "shape ({})",
        shape
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    );
    if shape.len() != 2 {
        return Err(bad(name, text, "must be a 2-d (n x n) matrix"));
    }
    if shape[0] != shape[1] {
        return Err(bad(name, text, "must be square (n x n)"));
    }
    let a = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let a: PyReadonlyArray2<'_, f64> = a.extract()?;
    Ok((shape[0], a.as_slice()?.to_vec()))
}

/// An optional matrix that must be n x n (empty for None).
pub(super) fn matrix_n(
    py: Python<'_>,
    name: &str,
    obj: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> PyResult<Vec<f64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let (m, v) = matrix(py, name, obj)?;
    if m != n {
        return Err(bad(
            name,
            format!("shape ({m}, {m})"),
            format!("must be {n} x {n} (the size of M)"),
        ));
    }
    Ok(v)
}

pub(super) fn pair(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[usize; 2]> {
    let v = seq_indices(name, obj, true)?;
    match v.as_slice() {
        [Some(a), Some(b)] => Ok([*a, *b]),
        _ => Err(bad(
            name,
            repr_of(obj),
            "must be a pair of coordinate indices >= 0",
        )),
    }
}

/// Integers of a sequence; -1 allowed (as None) when `strict` is false.
pub(super) fn seq_indices(
    name: &str,
    obj: &Bound<'_, PyAny>,
    strict: bool,
) -> PyResult<Vec<Option<usize>>> {
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_instance_of::<PyDict>() {
        return Err(bad(
            name,
            repr_of(obj),
            "must be a sequence of coordinate indices",
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            bad(
                name,
                repr_of(obj),
                "must be a sequence of coordinate indices",
            )
        })?
        .collect::<PyResult<_>>()?;
    items
        .iter()
        .map(|it| {
            if is_bool(it) {
                return Err(bad(
                    name,
                    repr_of(obj),
                    "indices must be integers, not bools",
                ));
            }
            let v: i64 = it
                .extract()
                .map_err(|_| bad(name, repr_of(obj), "indices must be integers"))?;
            if v == -1 && !strict {
                Ok(None)
            } else {
                usize::try_from(v).map(Some).map_err(|_| {
                    bad(
                        name,
                        repr_of(obj),
                        "indices must be >= 0 (-1 only for a missing tilt pair)",
                    )
                })
            }
        })
        .collect()
}

/// One node entry: `(ix, iy)`, `(ix, iy, ia, ib)` (`ia = ib = -1`: no tilt) or a dict with
/// `translation`, optional `tilt` and `name`.
pub(super) fn node(what: &str, default_name: String, obj: &Bound<'_, PyAny>) -> PyResult<Node> {
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut name = default_name;
        let mut translation = None;
        let mut tilt = None;
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| bad(what, repr_of(&k), "keys must be strings"))?;
            match key.as_str() {
                "name" => {
                    name = v
                        .extract()
                        .map_err(|_| bad(format!("{what}.name"), repr_of(&v), "must be a string"))?
                }
                "translation" => translation = Some(pair(&format!("{what}.translation"), &v)?),
                "tilt" => {
                    if !v.is_none() {
                        tilt = Some(pair(&format!("{what}.tilt"), &v)?);
                    }
                }
                other => {
                    return Err(bad(
                        what,
                        format!("key {other:?}"),
                        "unknown key: a node has `translation`, `tilt` and `name`",
                    ));
                }
            }
        }
        let translation = translation.ok_or_else(|| {
            bad(
                what,
                repr_of(obj),
                "needs a `translation` pair (x, y indices)",
            )
        })?;
        return Ok(Node {
            name,
            translation,
            tilt,
        });
    }
    let v = seq_indices(what, obj, false)?;
    let (translation, tilt) = match v.as_slice() {
        [Some(x), Some(y)] => ([*x, *y], None),
        [Some(x), Some(y), None, None] => ([*x, *y], None),
        [Some(x), Some(y), Some(a), Some(b)] => ([*x, *y], Some([*a, *b])),
        _ => {
            return Err(bad(
                what,
                repr_of(obj),
                "must be (x, y) or (x, y, a, b) coordinate indices (a = b = -1: no tilt), or a \
                 dict with `translation`, `tilt`, `name`",
            ));
        }
    };
    Ok(Node {
        name: default_name,
        translation,
        tilt,
    })
}

/// The node layout: a sequence of entries (named `node{k}`) or a mapping name -> entry.
pub(super) fn nodes(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Node>> {
    if let Ok(d) = obj.cast::<PyDict>() {
        return d
            .iter()
            .map(|(key, v)| {
                let name = key.str()?.to_string();
                node(&format!("nodes[{}]", repr_of(&key)), name, &v)
            })
            .collect();
    }
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad(
            "nodes",
            repr_of(obj),
            "must be a sequence or dict of nodes",
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| bad("nodes", repr_of(obj), "must be a sequence or dict of nodes"))?
        .collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Err(bad("nodes", "[]", "a rotor needs at least one node"));
    }
    items
        .iter()
        .enumerate()
        .map(|(k, it)| node(&format!("nodes[{k}]"), format!("node{k}"), it))
        .collect()
}

pub(super) fn node_dict<'py>(py: Python<'py>, n: &Node) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &n.name)?;
    d.set_item("translation", PyTuple::new(py, n.translation)?)?;
    match n.tilt {
        Some(t) => d.set_item("tilt", PyTuple::new(py, t)?)?,
        None => d.set_item("tilt", py.None())?,
    }
    Ok(d)
}

pub(super) fn fmt(v: f64) -> String {
    abbsim_core::error::fmt_f64(v)
}

pub(super) fn square<'py>(
    py: Python<'py>,
    v: &[f64],
    n: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(raw::shaped(py, v.to_vec(), [n, n])?.into_bound(py))
}

pub(super) fn positive(name: &str, v: f64, strict: bool) -> PyResult<f64> {
    let ok = v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 };
    if ok {
        Ok(v)
    } else {
        Err(to_py(AbbError::parameter(
            name,
            v,
            if strict {
                "must be finite and > 0"
            } else {
                "must be finite and >= 0"
            },
        )))
    }
}

pub(super) fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(to_py(AbbError::parameter(name, v, "must be finite")))
    }
}

//! `abbsim.Rotor`, `abbsim.Balancer`, `abbsim.Imbalance`, `abbsim.System`: the Python face of
//! `abbsim_core::system` (a rotor of one's own from stationary-frame matrices, balancers on any
//! node, imbalances at any nodes), and [`Input`], the one argument type of every analysis that
//! takes either a `Params` or a `System`.
//!
//! Every class is frozen, compares by value (`==` on every field), hashes consistently, pickles
//! to an equal copy and has a repr. The checks are the core's (`StationaryRotor::new`,
//! `System::new`); a failure is an `abbsim.ParameterError` naming the field.

use std::fmt::Display;

use abbsim_core::model::Node;
use abbsim_core::model::Scales;
use abbsim_core::model::rotors::stationary::StationaryRotor;
use abbsim_core::system::{Balancer, Imbalance, MatrixScales, System};
use abbsim_core::{AbbError, MAX_BALLS, Model, Params};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::{IntoPy, to_py};
use crate::params::PyParams;
use crate::raw;
use crate::value::hash_values;

fn bad(name: impl Into<String>, value: impl Display, rule: impl Into<String>) -> PyErr {
    to_py(AbbError::option(name, value.to_string(), rule))
}

fn repr_of(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map_or_else(|_| "?".to_string(), |r| r.to_string())
}

fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.get_type().name().is_ok_and(|n| {
        let n = n.to_string();
        n == "bool" || n == "bool_"
    })
}

/// A real scalar (int, float, numpy scalar), or ParameterError naming it (bools refused).
fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if is_bool(obj) || obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad(name, repr_of(obj), "must be a real number"));
    }
    obj.extract::<f64>()
        .map_err(|_| bad(name, repr_of(obj), "must be a real number"))
}

/// A whole number >= 0 (int, numpy integer), or ParameterError naming it (bools and floats
/// refused).
fn index(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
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
fn matrix(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<(usize, Vec<f64>)> {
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
fn matrix_n(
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

fn pair(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[usize; 2]> {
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
fn seq_indices(name: &str, obj: &Bound<'_, PyAny>, strict: bool) -> PyResult<Vec<Option<usize>>> {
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
fn node(what: &str, default_name: String, obj: &Bound<'_, PyAny>) -> PyResult<Node> {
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
fn nodes(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Node>> {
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

fn node_dict<'py>(py: Python<'py>, n: &Node) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &n.name)?;
    d.set_item("translation", PyTuple::new(py, n.translation)?)?;
    match n.tilt {
        Some(t) => d.set_item("tilt", PyTuple::new(py, t)?)?,
        None => d.set_item("tilt", py.None())?,
    }
    Ok(d)
}

fn fmt(v: f64) -> String {
    abbsim_core::error::fmt_f64(v)
}

fn square<'py>(py: Python<'py>, v: &[f64], n: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(raw::shaped(py, v.to_vec(), [n, n])?.into_bound(py))
}

/// State of a pickled node: name, translation, tilt.
type NodeState = (String, [usize; 2], Option<[usize; 2]>);
/// State of a pickled rotor.
type RotorState = (
    Vec<String>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<NodeState>,
    Option<f64>,
);

/// A rotor given by its stationary-frame matrices (SI), checked at construction (frozen).
///
/// The equations, stationary frame: ``M q'' + (C + Omega G) q' + C_rot q'_rel + K q = f``
/// with ``Omega`` the spin speed (rad/s), ``C`` damping on absolute velocities (bearings),
/// ``C_rot`` damping rotating with the shaft (material damping, on velocities relative to the
/// spinning frame), ``G`` skew (gyroscopic). Coordinates are grouped per node into a translation
/// pair (x, y) and, where the node tilts, a tilt pair (a, b): a about x, b about y,
/// right-handed (a point of the node's plane at axial distance z moves by (z b, -z a)), ROSS's
/// convention (its ``alpha, beta``). Build it with :meth:`Rotor.from_matrices` or
/// :meth:`Rotor.from_ross`.
#[pyclass(name = "Rotor", module = "abbsim", frozen)]
#[derive(Clone)]
pub struct PyRotor {
    /// The checked core rotor.
    pub inner: StationaryRotor,
}

fn rotor_from(
    coords: Vec<String>,
    m: Vec<f64>,
    k: Vec<f64>,
    c: Vec<f64>,
    c_rot: Vec<f64>,
    g: Vec<f64>,
    nodes: Vec<Node>,
    polar_inertia: Option<f64>,
) -> PyResult<PyRotor> {
    StationaryRotor::new(coords, m, k, c, c_rot, g, nodes, polar_inertia)
        .py()
        .map(|inner| PyRotor { inner })
}

/// Rebuild a pickled `Rotor`.
#[pyfunction]
#[pyo3(name = "_rotor_from_state")]
pub fn rotor_from_state(state: RotorState) -> PyResult<PyRotor> {
    let (coords, m, k, c, cr, g, ns, j) = state;
    let nodes = ns
        .into_iter()
        .map(|(name, translation, tilt)| Node {
            name,
            translation,
            tilt,
        })
        .collect();
    rotor_from(coords, m, k, c, cr, g, nodes, j)
}

#[pymethods]
impl PyRotor {
    /// A rotor from its stationary-frame matrices.
    ///
    /// Parameters
    /// ----------
    /// M, K : array_like, shape (n, n)
    ///     Mass (symmetric positive definite) and stiffness (symmetric), SI (kg, N/m; kg m^2,
    ///     N m/rad for tilts).
    /// C, C_rot, G : array_like, shape (n, n), optional
    ///     Damping on absolute velocities (symmetric), damping rotating with the shaft
    ///     (symmetric), gyroscopic (skew; the term ``Omega G q'``). Default zero.
    /// nodes : sequence or dict (keyword)
    ///     The layout: per node ``(ix, iy)`` or ``(ix, iy, ia, ib)`` coordinate indices
    ///     (``ia = ib = -1``: no tilt, ROSS's support nodes) or a dict ``{"translation": (ix,
    ///     iy), "tilt": (ia, ib) or None, "name": str}``; a dict ``{name: entry}`` names the
    ///     nodes by its keys. Every coordinate in exactly one pair. Node ``k`` (the k-th entry)
    ///     is what ``Balancer(node=k)`` and ``Imbalance(node=k)`` refer to.
    /// polar_inertia : float, optional
    ///     Polar moment of inertia about the spin axis, kg m^2 (the drive torque and a motor
    ///     need it).
    /// coords : sequence of str, optional
    ///     Coordinate names (default ``q0 .. q{n-1}``).
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     Naming the matrix or node: a shape, a non-finite entry, ``M`` not symmetric
    ///     positive definite, ``K``/``C``/``C_rot`` not symmetric, ``G`` not skew, a
    ///     coordinate in no pair or two, a matrix that is not axisymmetric (does not commute
    ///     with the rotation of every node's pairs: the conversion to abbsim's spinning frame
    ///     is exact only for an axisymmetric rotor) with the node and the relative size.
    #[staticmethod]
    #[pyo3(signature = (M, K, C = None, C_rot = None, G = None, *, nodes, polar_inertia = None, coords = None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn from_matrices(
        py: Python<'_>,
        M: &Bound<'_, PyAny>,
        K: &Bound<'_, PyAny>,
        C: Option<&Bound<'_, PyAny>>,
        C_rot: Option<&Bound<'_, PyAny>>,
        G: Option<&Bound<'_, PyAny>>,
        nodes: &Bound<'_, PyAny>,
        polar_inertia: Option<&Bound<'_, PyAny>>,
        coords: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyRotor> {
        let coords: Option<Vec<String>> = match coords.filter(|c| !c.is_none()) {
            Some(c) if c.is_instance_of::<pyo3::types::PyString>() => {
                return Err(bad(
                    "coords",
                    repr_of(c),
                    "must be a sequence of names, not one string",
                ));
            }
            Some(c) => Some(
                c.extract()
                    .map_err(|_| bad("coords", repr_of(c), "must be a sequence of names (str)"))?,
            ),
            None => None,
        };
        let (n, m) = matrix(py, "M", M)?;
        let k = matrix_n(py, "K", Some(K), n)?;
        let c = matrix_n(py, "C", C, n)?;
        let cr = matrix_n(py, "C_rot", C_rot, n)?;
        let g = matrix_n(py, "G", G, n)?;
        let layout = self::nodes(nodes)?;
        let j = match polar_inertia.filter(|o| !o.is_none()) {
            Some(o) => Some(real("polar_inertia", o)?),
            None => None,
        };
        let coords = match coords {
            Some(c) if c.len() != n => {
                return Err(bad(
                    "coords",
                    format!("{} names", c.len()),
                    format!("must have {n} names (the size of M)"),
                ));
            }
            Some(c) => c,
            None => (0..n).map(|i| format!("q{i}")).collect(),
        };
        rotor_from(coords, m, k, c, cr, g, layout, j)
    }

    /// A rotor from a ``ross.Rotor`` (ROSS, ``pip install abbsim[ross]``; imported only here).
    ///
    /// The lateral DOFs of ROSS's ``M``, ``K``, ``C``, ``G`` (per node ``x, y, alpha, beta``,
    /// support nodes ``x, y``), unchanged: ROSS's equations ``M q'' + (C + Omega G) q' + K q =
    /// f`` and its tilt signs are abbsim's (``abbsim._ross`` documents how that was checked).
    /// Nodes are ROSS's, in ROSS's numbering (``Balancer(node=2)`` is ROSS's node 2), named
    /// ``"node 2"``; ROSS's damping (bearings and the rotor's own) acts on absolute velocities,
    /// as in ROSS.
    ///
    /// Parameters
    /// ----------
    /// rotor : ross.Rotor
    /// speed : float, optional
    ///     rad/s: take speed- or frequency-dependent bearing coefficients at this speed (as
    ///     ROSS's ``run_modal(speed=...)``; the matrices are then valid there only). Default
    ///     None: such bearings are refused.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     Not a ``ross.Rotor``; a speed-dependent bearing without ``speed`` (named with its
    ///     node); an anisotropic rotor (the matrix and node); non-contiguous node numbers.
    /// ImportError
    ///     ROSS is not installed.
    #[staticmethod]
    #[pyo3(signature = (rotor, speed = None))]
    fn from_ross(
        py: Python<'_>,
        rotor: &Bound<'_, PyAny>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyRotor> {
        let d = py
            .import("abbsim._ross")?
            .getattr("ross_matrices")?
            .call1((rotor, speed))?;
        let get = |k: &str| d.get_item(k);
        let numbers: Vec<i64> = get("nodes")?.call_method0("tolist")?.extract()?;
        if numbers.iter().enumerate().any(|(i, &n)| n != i as i64) {
            return Err(bad(
                "rotor",
                format!("node numbers {numbers:?}"),
                "must be 0 .. k-1 without gaps (abbsim's balancers and imbalances refer to \
                 nodes by their position)",
            ));
        }
        let layout: Vec<Vec<i64>> = get("layout")?.call_method0("tolist")?.extract()?;
        let nodes = layout
            .iter()
            .zip(&numbers)
            .map(|(row, n)| {
                let u = |i: usize| usize::try_from(row[i]).ok();
                let translation = match (u(0), u(1)) {
                    (Some(x), Some(y)) => [x, y],
                    _ => return Err(bad("rotor", format!("node {n}"), "has no x, y")),
                };
                let tilt = match (u(2), u(3)) {
                    (Some(a), Some(b)) => Some([a, b]),
                    _ => None,
                };
                Ok(Node {
                    name: format!("node {n}"),
                    translation,
                    tilt,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let (n, m) = matrix(py, "M", &get("M")?)?;
        let k = matrix_n(py, "K", Some(&get("K")?), n)?;
        let c = matrix_n(py, "C", Some(&get("C")?), n)?;
        let g = matrix_n(py, "G", Some(&get("G")?), n)?;
        let coords: Vec<String> = get("dofs")?.extract()?;
        rotor_from(coords, m, k, c, Vec::new(), g, nodes, None)
    }

    /// Mass matrix M, shape (n, n), stationary frame, SI (read-only copy).
    #[getter(M)]
    fn m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, &self.inner.mass, self.inner.ndof())
    }
    /// Stiffness K, shape (n, n).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, &self.inner.stiffness, self.inner.ndof())
    }
    /// Damping C on absolute velocities, shape (n, n).
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, &self.inner.damping, self.inner.ndof())
    }
    /// Damping C_rot rotating with the shaft, shape (n, n).
    #[getter(C_rot)]
    fn c_rot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, &self.inner.damping_rotating, self.inner.ndof())
    }
    /// Gyroscopic matrix G (skew; the term Omega G q'), shape (n, n).
    #[getter(G)]
    fn g<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, &self.inner.gyroscopic, self.inner.ndof())
    }
    /// Number of coordinates n.
    #[getter]
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    /// Coordinate names, length n.
    #[getter]
    fn coords(&self) -> Vec<String> {
        self.inner.coords.clone()
    }
    /// The nodes, each ``{"name", "translation": (ix, iy), "tilt": (ia, ib) or None}``.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .inner
            .nodes
            .iter()
            .map(|n| node_dict(py, n))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }
    /// Polar moment of inertia about the spin axis, kg m^2, or None.
    #[getter]
    fn polar_inertia(&self) -> Option<f64> {
        self.inner.polar_inertia
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyRotor>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> u64 {
        let r = &self.inner;
        hash_values(
            r.mass.iter().chain(&r.stiffness).copied(),
            &[r.ndof() as u64, r.nodes.len() as u64],
        )
    }
    fn __repr__(&self) -> String {
        let r = &self.inner;
        let tilting = r.nodes.iter().filter(|n| n.tilt.is_some()).count();
        let names: Vec<&str> = r.nodes.iter().take(6).map(|n| n.name.as_str()).collect();
        let more = if r.nodes.len() > 6 { ", ..." } else { "" };
        let has = |v: &[f64], s: &'static str| -> Option<&'static str> {
            if v.iter().any(|x| *x != 0.0) {
                Some(s)
            } else {
                None
            }
        };
        let parts: Vec<&str> = [
            Some("M"),
            has(&r.stiffness, "K"),
            has(&r.damping, "C"),
            has(&r.damping_rotating, "C_rot"),
            has(&r.gyroscopic, "G"),
        ]
        .into_iter()
        .flatten()
        .collect();
        format!(
            "Rotor(ndof={}, nodes={} ({} tilting): [{}{}], matrices={}, polar_inertia={})",
            r.ndof(),
            r.nodes.len(),
            tilting,
            names.join(", "),
            more,
            parts.join("+"),
            r.polar_inertia
                .map_or("None".to_string(), |j| format!("{} kg m^2", fmt(j)))
        )
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (RotorState,))> {
        let r = self.inner.clone();
        let nodes = r
            .nodes
            .into_iter()
            .map(|n| (n.name, n.translation, n.tilt))
            .collect();
        let state = (
            r.coords,
            r.mass,
            r.stiffness,
            r.damping,
            r.damping_rotating,
            r.gyroscopic,
            nodes,
            r.polar_inertia,
        );
        let f = py.import("abbsim._abbsim")?.getattr("_rotor_from_state")?;
        Ok((f, (state,)))
    }
}

/// A ball balancer (frozen): ``n_balls`` balls of mass ``ball_mass`` (kg) in a race of pitch
/// radius ``radius`` (m) on node ``node`` of the rotor, each with viscous drag ``drag``
/// (N m s) on its motion relative to the race; the race plane at axial distance ``offset`` (m)
/// from the node (only where the node tilts). ``tilt_terms``: keep the first-order terms of
/// balls in the tilted race plane (None: where the node tilts).
#[pyclass(name = "Balancer", module = "abbsim", frozen)]
#[derive(Clone)]
pub struct PyBalancer {
    /// The core balancer.
    pub inner: Balancer,
}

fn positive(name: &str, v: f64, strict: bool) -> PyResult<f64> {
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

fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(to_py(AbbError::parameter(name, v, "must be finite")))
    }
}

#[pymethods]
impl PyBalancer {
    #[new]
    #[pyo3(signature = (node, n_balls, ball_mass, radius, drag, offset = None, tilt_terms = None))]
    fn new(
        node: &Bound<'_, PyAny>,
        n_balls: &Bound<'_, PyAny>,
        ball_mass: &Bound<'_, PyAny>,
        radius: &Bound<'_, PyAny>,
        drag: &Bound<'_, PyAny>,
        offset: Option<&Bound<'_, PyAny>>,
        tilt_terms: Option<bool>,
    ) -> PyResult<Self> {
        let n = index("Balancer.n_balls", n_balls)?;
        if n > MAX_BALLS {
            return Err(to_py(AbbError::parameter(
                "Balancer.n_balls",
                n as f64,
                format!("must be an integer from 0 to {MAX_BALLS}"),
            )));
        }
        let offset = match offset {
            Some(o) => finite("Balancer.offset", real("Balancer.offset", o)?)?,
            None => 0.0,
        };
        Ok(PyBalancer {
            inner: Balancer {
                node: index("Balancer.node", node)?,
                n_balls: n,
                ball_mass: positive(
                    "Balancer.ball_mass",
                    real("Balancer.ball_mass", ball_mass)?,
                    true,
                )?,
                radius: positive("Balancer.radius", real("Balancer.radius", radius)?, true)?,
                drag: positive("Balancer.drag", real("Balancer.drag", drag)?, false)?,
                offset,
                tilt_terms,
            },
        })
    }
    /// Index of the node in the rotor's node list.
    #[getter]
    fn node(&self) -> usize {
        self.inner.node
    }
    /// Number of balls.
    #[getter]
    fn n_balls(&self) -> usize {
        self.inner.n_balls
    }
    /// Mass of one ball, kg.
    #[getter]
    fn ball_mass(&self) -> f64 {
        self.inner.ball_mass
    }
    /// Pitch radius of the race, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }
    /// Viscous drag of one ball, N m s.
    #[getter]
    fn drag(&self) -> f64 {
        self.inner.drag
    }
    /// Axial offset of the race plane from the node, m.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset
    }
    /// Whether the tilted-plane terms are kept (None: where the node tilts).
    #[getter]
    fn tilt_terms(&self) -> Option<bool> {
        self.inner.tilt_terms
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyBalancer>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> u64 {
        let b = &self.inner;
        hash_values(
            [b.ball_mass, b.radius, b.drag, b.offset],
            &[
                b.node as u64,
                b.n_balls as u64,
                b.tilt_terms.map_or(2, u64::from),
            ],
        )
    }
    fn __repr__(&self) -> String {
        let b = &self.inner;
        let tt = match b.tilt_terms {
            None => String::new(),
            Some(t) => format!(", tilt_terms={}", if t { "True" } else { "False" }),
        };
        format!(
            "Balancer(node={}, n_balls={}, ball_mass={} kg, radius={} m, drag={} N m s, offset={} m{tt})",
            b.node,
            b.n_balls,
            fmt(b.ball_mass),
            fmt(b.radius),
            fmt(b.drag),
            fmt(b.offset)
        )
    }
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (usize, usize, f64, f64, f64, f64, Option<bool>),
    )> {
        let b = &self.inner;
        Ok((
            py.get_type::<PyBalancer>().into_any(),
            (
                b.node,
                b.n_balls,
                b.ball_mass,
                b.radius,
                b.drag,
                b.offset,
                b.tilt_terms,
            ),
        ))
    }
}

/// An imbalance at node ``node`` (frozen): static ``me`` (kg m, mass times eccentricity) at
/// ``phase`` (rad, from the spinning x axis toward y) and, where the node tilts, a couple
/// ``couple`` (kg m^2, (J_t - J_p) chi for a principal axis tilted by chi) toward
/// ``couple_phase`` (rad); ``polar_inertia`` (kg m^2) is what it adds about the spin axis (the
/// drive torque only).
#[pyclass(name = "Imbalance", module = "abbsim", frozen)]
#[derive(Clone)]
pub struct PyImbalance {
    /// The core imbalance.
    pub inner: Imbalance,
}

#[pymethods]
impl PyImbalance {
    #[new]
    #[pyo3(signature = (node, me, phase = None, couple = None, couple_phase = None, polar_inertia = None))]
    fn new(
        node: &Bound<'_, PyAny>,
        me: &Bound<'_, PyAny>,
        phase: Option<&Bound<'_, PyAny>>,
        couple: Option<&Bound<'_, PyAny>>,
        couple_phase: Option<&Bound<'_, PyAny>>,
        polar_inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let opt = |name: &str, o: Option<&Bound<'_, PyAny>>| -> PyResult<f64> {
            match o {
                Some(o) => finite(name, real(name, o)?),
                None => Ok(0.0),
            }
        };
        Ok(PyImbalance {
            inner: Imbalance {
                node: index("Imbalance.node", node)?,
                me: positive("Imbalance.me", real("Imbalance.me", me)?, false)?,
                phase: opt("Imbalance.phase", phase)?,
                couple: opt("Imbalance.couple", couple)?,
                couple_phase: opt("Imbalance.couple_phase", couple_phase)?,
                polar_inertia: positive(
                    "Imbalance.polar_inertia",
                    opt("Imbalance.polar_inertia", polar_inertia)?,
                    false,
                )?,
            },
        })
    }
    /// Index of the node.
    #[getter]
    fn node(&self) -> usize {
        self.inner.node
    }
    /// Static imbalance m e, kg m.
    #[getter]
    fn me(&self) -> f64 {
        self.inner.me
    }
    /// Its phase, rad.
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase
    }
    /// Couple imbalance, kg m^2.
    #[getter]
    fn couple(&self) -> f64 {
        self.inner.couple
    }
    /// Direction the principal axis tilts toward, rad.
    #[getter]
    fn couple_phase(&self) -> f64 {
        self.inner.couple_phase
    }
    /// Polar inertia added about the spin axis, kg m^2.
    #[getter]
    fn polar_inertia(&self) -> f64 {
        self.inner.polar_inertia
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyImbalance>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> u64 {
        let m = &self.inner;
        hash_values(
            [m.me, m.phase, m.couple, m.couple_phase, m.polar_inertia],
            &[m.node as u64],
        )
    }
    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Imbalance(node={}, me={} kg m, phase={} rad, couple={} kg m^2, couple_phase={} rad, \
             polar_inertia={} kg m^2)",
            m.node,
            fmt(m.me),
            fmt(m.phase),
            fmt(m.couple),
            fmt(m.couple_phase),
            fmt(m.polar_inertia)
        )
    }
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (usize, f64, f64, f64, f64, f64))> {
        let m = &self.inner;
        Ok((
            py.get_type::<PyImbalance>().into_any(),
            (
                m.node,
                m.me,
                m.phase,
                m.couple,
                m.couple_phase,
                m.polar_inertia,
            ),
        ))
    }
}

/// A rotor with its balancers and imbalances at a spin speed ``omega`` (rad/s) (frozen): the
/// input of every analysis that takes a ``Params``. The built-in rotors are presets of it
/// (:meth:`System.paper`, :meth:`Params.to_system`).
///
/// Named quantities (:meth:`get`, :meth:`with_`, :meth:`replace`): ``omega`` (rad/s),
/// ``balancers[k].ball_mass`` (kg), ``.radius`` (m), ``.drag`` (N m s), ``.n_balls``,
/// ``.offset`` (m), ``imbalances[k].me`` (kg m), ``.phase`` (rad), ``.couple`` (kg m^2),
/// ``.couple_phase`` (rad), and the scale factors ``rotor.M``, ``rotor.K``, ``rotor.C``,
/// ``rotor.C_rot``, ``rotor.G`` (1 as given).
#[pyclass(name = "System", module = "abbsim", frozen)]
#[derive(Clone)]
pub struct PySystem {
    /// The checked core system.
    pub inner: System,
}

fn scales_from(d: Option<&Bound<'_, PyAny>>) -> PyResult<MatrixScales> {
    let mut s = MatrixScales::default();
    let Some(d) = d.filter(|o| !o.is_none()) else {
        return Ok(s);
    };
    let d = d
        .cast::<PyDict>()
        .map_err(|_| bad("scales", repr_of(d), "must be a dict of scale factors"))?;
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| bad("scales", repr_of(&k), "keys must be strings"))?;
        let name = format!("scales.{key}");
        let x = real(&name, &v)?;
        match key.as_str() {
            "mass" => s.mass = x,
            "stiffness" => s.stiffness = x,
            "damping" => s.damping = x,
            "damping_rotating" => s.damping_rotating = x,
            "gyroscopic" => s.gyroscopic = x,
            other => {
                return Err(bad(
                    "scales",
                    format!("key {other:?}"),
                    "unknown scale: mass, stiffness, damping, damping_rotating, gyroscopic",
                ));
            }
        }
    }
    Ok(s)
}

fn items<'py>(name: &str, obj: Option<&Bound<'py, PyAny>>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let kind = if name == "balancers" {
        "abbsim.Balancer"
    } else {
        "abbsim.Imbalance"
    };
    if obj.is_instance_of::<PyBalancer>() || obj.is_instance_of::<PyImbalance>() {
        return Err(bad(
            name,
            repr_of(obj),
            format!("must be a list of {kind} (wrap one in [ ])"),
        ));
    }
    obj.try_iter()
        .map_err(|_| bad(name, repr_of(obj), format!("must be a list of {kind}")))?
        .collect()
}

impl PySystem {
    fn built(inner: System) -> PySystem {
        PySystem { inner }
    }

    /// The built-in rotor of `p` as a system.
    pub fn from_core(p: &Params) -> PyResult<PySystem> {
        System::from_params(p).py().map(PySystem::built)
    }

    /// The model (the door to every analysis).
    pub fn model(&self) -> PyResult<Model> {
        self.inner.model().py()
    }
}

/// Rebuild a pickled `System`.
#[pyfunction]
#[pyo3(name = "_system_from_state")]
#[allow(clippy::type_complexity)]
pub fn system_from_state(
    state: (
        PyRef<'_, PyRotor>,
        Vec<PyRef<'_, PyBalancer>>,
        Vec<PyRef<'_, PyImbalance>>,
        f64,
        (f64, f64, f64, f64, f64),
    ),
) -> PyResult<PySystem> {
    let (r, b, i, omega, (mass, stiffness, damping, damping_rotating, gyroscopic)) = state;
    let mut s = System::new(
        r.inner.clone(),
        b.iter().map(|b| b.inner.clone()).collect(),
        i.iter().map(|i| i.inner.clone()).collect(),
        omega,
    )
    .py()?;
    s.scales = MatrixScales {
        mass,
        stiffness,
        damping,
        damping_rotating,
        gyroscopic,
    };
    // the scales checked by the core (one `with` of a quantity re-runs every check)
    let q = s.quantity("omega").py()?;
    let s = s.with(q, omega).py()?;
    Ok(PySystem::built(s))
}

#[pymethods]
impl PySystem {
    /// A checked system.
    ///
    /// Parameters
    /// ----------
    /// rotor : Rotor
    /// balancers : list of Balancer, optional
    ///     Any number (two-plane balancing: two); default none.
    /// imbalances : list of Imbalance, optional
    /// omega : float
    ///     Spin speed, rad/s (>= 0); default 0.
    /// scales : dict, optional (keyword)
    ///     Scale factors on the matrices: ``mass``, ``stiffness``, ``damping``,
    ///     ``damping_rotating``, ``gyroscopic`` (1 unless given).
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     Naming the field: ``balancers[k].node`` (a node that does not exist),
    ///     ``balancers[k].offset`` (an offset on a node that does not tilt),
    ///     ``imbalances[k].couple`` (a couple on a node that does not tilt), ``omega``, ...
    #[new]
    #[pyo3(signature = (rotor, balancers = None, imbalances = None, omega = None, *, scales = None))]
    fn new(
        rotor: &Bound<'_, PyAny>,
        balancers: Option<&Bound<'_, PyAny>>,
        imbalances: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
        scales: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rotor = rotor
            .cast::<PyRotor>()
            .map_err(|_| bad("rotor", repr_of(rotor), "must be an abbsim.Rotor"))?
            .get()
            .inner
            .clone();
        let bs = items("balancers", balancers)?
            .iter()
            .enumerate()
            .map(|(k, b)| {
                b.cast::<PyBalancer>()
                    .map(|b| b.get().inner.clone())
                    .map_err(|_| {
                        bad(
                            format!("balancers[{k}]"),
                            repr_of(b),
                            "must be an abbsim.Balancer",
                        )
                    })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let is = items("imbalances", imbalances)?
            .iter()
            .enumerate()
            .map(|(k, b)| {
                b.cast::<PyImbalance>()
                    .map(|b| b.get().inner.clone())
                    .map_err(|_| {
                        bad(
                            format!("imbalances[{k}]"),
                            repr_of(b),
                            "must be an abbsim.Imbalance",
                        )
                    })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let omega = match omega.filter(|o| !o.is_none()) {
            Some(o) => real("omega", o)?,
            None => 0.0,
        };
        let mut s = System::new(rotor, bs, is, omega).py()?;
        s.scales = scales_from(scales)?;
        let q = s.quantity("omega").py()?;
        Ok(PySystem::built(s.with(q, omega).py()?))
    }

    /// The paper's rotor (Params.paper()) as a system: its stationary-frame matrices, one
    /// balancer on the disk, the static imbalance, its spin speed.
    #[staticmethod]
    fn paper() -> PyResult<PySystem> {
        System::from_params(&Params::paper())
            .py()
            .map(PySystem::built)
    }

    /// The built-in rotor of ``p`` as a system (as :meth:`Params.to_system`).
    #[staticmethod]
    fn from_params(p: &PyParams) -> PyResult<PySystem> {
        System::from_params(&p.inner).py().map(PySystem::built)
    }

    /// The rotor.
    #[getter]
    fn rotor(&self) -> PyRotor {
        PyRotor {
            inner: self.inner.rotor.clone(),
        }
    }
    /// The balancers (a new list).
    #[getter]
    fn balancers(&self) -> Vec<PyBalancer> {
        self.inner
            .balancers
            .iter()
            .map(|b| PyBalancer { inner: b.clone() })
            .collect()
    }
    /// The imbalances (a new list).
    #[getter]
    fn imbalances(&self) -> Vec<PyImbalance> {
        self.inner
            .imbalances
            .iter()
            .map(|i| PyImbalance { inner: i.clone() })
            .collect()
    }
    /// Spin speed, rad/s.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega
    }
    /// The matrix scale factors as a dict (``mass``, ``stiffness``, ``damping``,
    /// ``damping_rotating``, ``gyroscopic``).
    #[getter]
    fn scales<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.scales;
        let d = PyDict::new(py);
        d.set_item("mass", s.mass)?;
        d.set_item("stiffness", s.stiffness)?;
        d.set_item("damping", s.damping)?;
        d.set_item("damping_rotating", s.damping_rotating)?;
        d.set_item("gyroscopic", s.gyroscopic)?;
        Ok(d)
    }
    /// Total number of balls.
    #[getter]
    fn n_balls(&self) -> usize {
        self.inner.balancers.iter().map(|b| b.n_balls).sum()
    }
    /// Number of coordinates of the model: the rotor's, then every ball angle.
    #[getter]
    fn ndof(&self) -> usize {
        self.inner.rotor.ndof() + self.n_balls()
    }
    /// Number of rotor coordinates (before the ball angles in a state).
    #[getter]
    fn rotor_ndof(&self) -> usize {
        self.inner.rotor.ndof()
    }
    /// The system's frequency unit, rad/s: its lowest undamped natural frequency without balls
    /// at rest (1 rad/s where there is none). ``omega_ratio`` arguments and results of the
    /// analyses (``onset_speeds``, ``campbell``, ``critical_speeds``) are in this unit, as
    /// they are in ``Params.omega0`` for a ``Params``.
    #[getter]
    fn omega0(&self) -> PyResult<f64> {
        Ok(Scales::of(&self.model()?).omega0)
    }
    /// ``omega / omega0``.
    #[getter]
    fn omega_ratio(&self) -> PyResult<f64> {
        Ok(self.inner.omega / self.omega0()?)
    }
    /// Every quantity name :meth:`get` and :meth:`with_` accept.
    fn quantities(&self) -> Vec<String> {
        abbsim_core::system::Quantity::names(
            self.inner.balancers.len(),
            self.inner.imbalances.len(),
        )
    }
    /// The value of the quantity ``name`` (see the class docs).
    fn get(&self, name: &str) -> PyResult<f64> {
        let q = self.inner.quantity(name).py()?;
        Ok(self.inner.get(q))
    }
    /// The SI unit of the quantity ``name`` (``"1"`` for a count or a scale factor).
    fn unit(&self, name: &str) -> PyResult<&'static str> {
        Ok(self.inner.quantity(name).py()?.unit())
    }
    /// A copy with the quantity ``name`` set to ``value``, checked.
    #[pyo3(name = "with_")]
    fn with_(&self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<PySystem> {
        let q = self.inner.quantity(name).py()?;
        let v = real(name, value)?;
        self.inner.with(q, v).py().map(PySystem::built)
    }
    /// A copy with the quantities given as keywords changed, e.g.
    /// ``s.replace(omega=300.0)`` or ``s.replace(**{"balancers[0].ball_mass": 0.02})``.
    #[pyo3(signature = (**kwargs))]
    fn replace(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<PySystem> {
        let mut s = self.inner.clone();
        if let Some(kw) = kwargs {
            for (k, v) in kw.iter() {
                let name: String = k.extract()?;
                let q = s.quantity(&name).py()?;
                let x = real(&name, &v)?;
                s = s.with(q, x).py()?;
            }
        }
        Ok(PySystem::built(s))
    }
    /// Write the system to ``path`` (``.json``; the matrices to ``<stem>.npz`` beside it, or
    /// to ``matrices`` relative to the JSON file's directory): the abbsim-system/1 format.
    #[pyo3(signature = (path, matrices = None))]
    fn save(
        slf: &Bound<'_, Self>,
        path: &Bound<'_, PyAny>,
        matrices: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        slf.py()
            .import("abbsim._system")?
            .getattr("save_system")?
            .call1((slf, path, matrices))?;
        Ok(())
    }
    /// Read a system written by :meth:`save` (or any abbsim-system/1 ``.json`` / ``.toml``).
    #[staticmethod]
    fn load(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        Ok(py
            .import("abbsim._system")?
            .getattr("load_system")?
            .call1((path,))?
            .unbind())
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySystem>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> u64 {
        let s = &self.inner;
        let r = &s.rotor;
        hash_values(
            r.mass
                .iter()
                .chain(&r.stiffness)
                .copied()
                .chain([s.omega])
                .chain(
                    s.balancers
                        .iter()
                        .flat_map(|b| [b.ball_mass, b.radius, b.drag]),
                )
                .chain(s.imbalances.iter().flat_map(|m| [m.me, m.phase])),
            &[s.balancers.len() as u64, s.imbalances.len() as u64],
        )
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        let b: Vec<String> = s
            .balancers
            .iter()
            .map(|b| format!("{} x {} kg at node {}", b.n_balls, fmt(b.ball_mass), b.node))
            .collect();
        let i: Vec<String> = s
            .imbalances
            .iter()
            .map(|m| format!("{} kg m at node {}", fmt(m.me), m.node))
            .collect();
        let sc = &s.scales;
        let scales = if *sc == MatrixScales::default() {
            String::new()
        } else {
            format!(
                ", scales=(M {}, K {}, C {}, C_rot {}, G {})",
                sc.mass, sc.stiffness, sc.damping, sc.damping_rotating, sc.gyroscopic
            )
        };
        format!(
            "System(rotor: ndof={}, {} nodes; balancers=[{}]; imbalances=[{}]; omega={} rad/s{scales})",
            s.rotor.ndof(),
            s.rotor.nodes.len(),
            b.join(", "),
            i.join(", "),
            fmt(s.omega)
        )
    }
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        ((
            PyRotor,
            Vec<PyBalancer>,
            Vec<PyImbalance>,
            f64,
            (f64, f64, f64, f64, f64),
        ),),
    )> {
        let sc = self.inner.scales;
        let state = (
            self.rotor(),
            self.balancers(),
            self.imbalances(),
            self.inner.omega,
            (
                sc.mass,
                sc.stiffness,
                sc.damping,
                sc.damping_rotating,
                sc.gyroscopic,
            ),
        );
        let f = py.import("abbsim._abbsim")?.getattr("_system_from_state")?;
        Ok((f, (state,)))
    }
}

/// The one input of the analyses that accept a ``Params`` or a ``System``.
#[derive(FromPyObject)]
pub enum Input<'py> {
    /// A parameter set (a built-in rotor).
    Params(PyRef<'py, PyParams>),
    /// A system of one's own.
    System(PyRef<'py, PySystem>),
}

impl Input<'_> {
    /// The model of the input: [`Model::new`] for a parameter set (its preset path), the
    /// system's [`System::model`] otherwise.
    pub fn model(&self) -> PyResult<Model> {
        match self {
            Input::Params(p) => Ok(Model::new(&p.inner)),
            Input::System(s) => s.model(),
        }
    }
}

/// Helper for the registration in lib.rs.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRotor>()?;
    m.add_class::<PyBalancer>()?;
    m.add_class::<PyImbalance>()?;
    m.add_class::<PySystem>()?;
    m.add_function(wrap_pyfunction!(rotor_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(system_from_state, m)?)?;
    Ok(())
}

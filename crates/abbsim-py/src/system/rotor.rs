//! `abbsim.Rotor`: a rotor from its stationary-frame matrices (or a ROSS rotor).

use abbsim_core::model::Node;
use abbsim_core::model::rotors::stationary::StationaryRotor;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyList;

use super::args::*;
use crate::errors::IntoPy;
use crate::value::hash_values;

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

pub(super) fn rotor_from(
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
    ///     Mass (symmetric positive definite, axisymmetric) and stiffness (may be anisotropic
    ///     or cross-coupled: see Notes), SI (kg, N/m; kg m^2, N m/rad for tilts).
    /// C, C_rot, G : array_like, shape (n, n), optional
    ///     Damping on absolute velocities (may be anisotropic or cross-coupled), damping rotating with the shaft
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
    ///     positive definite, ``C_rot`` not symmetric, ``G`` not skew, a coordinate in no pair
    ///     or two, an ``M``, ``C_rot`` or ``G`` that is not axisymmetric (does not commute with
    ///     the rotation of every node's pairs: a rotor that is not round) with the node and the
    ///     relative size.
    ///
    /// Notes
    /// -----
    /// ``K`` and ``C`` are the supports' too: they may differ in the two directions and be
    /// cross-coupled (not symmetric), the ROSS ``BearingElement`` convention ``kxx, kyy, kxy,
    /// kyx, cxx, ...``. Such anisotropic supports make the spinning-frame equations periodic
    /// (period pi/Omega): every simulation takes them, ``stability`` gives Floquet multipliers,
    /// the rotor alone has split critical speeds (guide page "Anisotropic and cross-coupled
    /// supports").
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
    ///     node); a mass or gyroscopic matrix that is not round (the matrix and node);
    ///     non-contiguous node numbers. Anisotropic bearings are taken (as ``from_matrices``).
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

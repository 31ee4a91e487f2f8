//! `abbsim.Rotor`, `abbsim.Balancer`, `abbsim.Imbalance`, `abbsim.System`: the Python face of
//! `abbsim_core::system` (a rotor of one's own from stationary-frame matrices, balancers on any
//! node, imbalances at any nodes), and [`Input`], the one argument type of every analysis that
//! takes either a `Params` or a `System`.
//!
//! Every class is frozen, compares by value (`==` on every field), hashes consistently, pickles
//! to an equal copy and has a repr. The checks are the core's (`StationaryRotor::new`,
//! `System::new`); a failure is an `abbsim.ParameterError` naming the field.

mod args;
mod parts;
mod rotor;

use abbsim_core::model::Scales;
use abbsim_core::system::{BalancerField, MatrixScales, Quantity, System};
use abbsim_core::{Model, Params};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;
use crate::params::PyParams;
use crate::value::hash_values;
use args::*;
pub use parts::{PyBalancer, PyImbalance};
pub use rotor::{PyRotor, rotor_from_state};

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

    /// The experimental rig of Rodrigues, Champneys, Friswell & Wilson, J. Sound Vib. 330 (2011)
    /// 385-403: a rigid rotor (M = 1.28 kg) on two bearings with different stiffness in X and
    /// Y (anisotropic supports, C = 2.5e-4 s x K), one race of two 0.44 g balls at R = 42.8 mm
    /// in the plane 20 mm from the centre toward bearing B2, and the imbalance of ``washers``
    /// removed washers (their Table 2, 0 .. 4).
    ///
    /// Parameters
    /// ----------
    /// washers : int, optional
    ///     Washers removed (Table 2): 0 .. 4. Default 3 (37.2 g mm, the paper's main case).
    /// drag_ratio : float, optional
    ///     c_b / (m R^2 Omega_cyl,X) with Omega_cyl,X = 1675 rpm (the measured peak; the paper
    ///     does not say which it uses); the paper simulates 0.01, 0.1 and 1. Default 0.1.
    /// omega : float, optional
    ///     Spin speed, rad/s. Default 2 pi 3000/60 (3000 rpm).
    /// printed_stiffness : bool, optional
    ///     Take Table 3's bearing stiffness (10,750 N/m in X, 7,900 N/m in Y) as each bearing's.
    ///     Default False: twice those (21,500 and 15,800 N/m per bearing), the reading that
    ///     reproduces the paper's simulated plain-rotor peaks (1455, 1700, 1920, 2280 rpm; read
    ///     as printed they fall at about 1031, 1201, 1356, 1614 rpm). See the guide page on
    ///     anisotropic supports.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     ``washers`` outside 0 .. 4, a negative ``drag_ratio`` or ``omega``.
    #[staticmethod]
    #[pyo3(signature = (washers = 3, drag_ratio = 0.1, omega = None, printed_stiffness = false))]
    fn jsv2011_rig(
        washers: i64,
        drag_ratio: f64,
        omega: Option<f64>,
        printed_stiffness: bool,
    ) -> PyResult<PySystem> {
        if !(0..=4).contains(&washers) {
            return Err(crate::errors::ParameterError::new_err(format!(
                "invalid parameter `washers` = {washers}: must be 0 to 4 (Table 2 of the paper)"
            )));
        }
        let omega = omega.unwrap_or(3000.0 * std::f64::consts::TAU / 60.0);
        System::jsv2011_rig(washers as usize, drag_ratio, omega, printed_stiffness)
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
        let mut changes = Vec::new();
        if let Some(kw) = kwargs {
            for (k, v) in kw.iter() {
                let name: String = k.extract()?;
                let q = self.inner.quantity(&name).py()?;
                let x = real(&name, &v)?;
                // each change alone first, so that the error names the quantity at fault
                self.inner
                    .with(q, x)
                    .or_else(|e| match (q, &e) {
                        // a friction pair is valid only as a whole: checked below
                        (
                            Quantity::Balancer(
                                _,
                                BalancerField::MuStatic | BalancerField::MuKinetic,
                            ),
                            _,
                        ) => Ok(self.inner.clone()),
                        _ => Err(e),
                    })
                    .py()?;
                changes.push((q, x));
            }
        }
        self.inner.with_all(&changes).py().map(PySystem::built)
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

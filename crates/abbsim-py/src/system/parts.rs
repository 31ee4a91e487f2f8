//! `abbsim.Balancer` and `abbsim.Imbalance`.

use abbsim_core::system::{Balancer, Imbalance};
use abbsim_core::{AbbError, MAX_BALLS};
use pyo3::prelude::*;

use super::args::*;
use crate::errors::to_py;
use crate::value::hash_values;

/// A ball balancer (frozen): ``n_balls`` balls of mass ``ball_mass`` (kg) in a race of pitch
/// radius ``radius`` (m) on node ``node`` of the rotor, each with viscous drag ``drag``
/// (N m s) on its motion relative to the race; the race plane at axial distance ``offset`` (m)
/// from the node (only where the node tilts). ``tilt_terms``: keep the first-order terms of
/// balls in the tilted race plane (None: where the node tilts). ``mu_static`` >= ``mu_kinetic``
/// >= 0 (dimensionless, at most 1): the balls' rolling resistance (a ball at rest stays while the
/// torque holding it is at most ``mu_static N R``, N its normal load; a rolling ball feels
/// ``mu_kinetic N R`` against its motion; 0: none).
#[pyclass(name = "Balancer", module = "abbsim", frozen)]
#[derive(Clone)]
pub struct PyBalancer {
    /// The core balancer.
    pub inner: Balancer,
}

#[pymethods]
impl PyBalancer {
    #[new]
    #[pyo3(signature = (node, n_balls, ball_mass, radius, drag, offset = None, tilt_terms = None,
                        mu_static = None, mu_kinetic = None))]
    fn new(
        node: &Bound<'_, PyAny>,
        n_balls: &Bound<'_, PyAny>,
        ball_mass: &Bound<'_, PyAny>,
        radius: &Bound<'_, PyAny>,
        drag: &Bound<'_, PyAny>,
        offset: Option<&Bound<'_, PyAny>>,
        tilt_terms: Option<bool>,
        mu_static: Option<&Bound<'_, PyAny>>,
        mu_kinetic: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let coefficient = |name: &str, v: Option<&Bound<'_, PyAny>>| -> PyResult<f64> {
            match v {
                Some(v) => positive(name, real(name, v)?, false),
                None => Ok(0.0),
            }
        };
        let mu_s = coefficient("Balancer.mu_static", mu_static)?;
        let mu_k = coefficient("Balancer.mu_kinetic", mu_kinetic)?;
        abbsim_core::params::check_friction("Balancer.", mu_s, mu_k).map_err(to_py)?;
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
                mu_static: mu_s,
                mu_kinetic: mu_k,
            },
        })
    }
    /// Static rolling-resistance coefficient of each ball (dimensionless).
    #[getter]
    fn mu_static(&self) -> f64 {
        self.inner.mu_static
    }
    /// Kinetic rolling-resistance coefficient of each ball (dimensionless).
    #[getter]
    fn mu_kinetic(&self) -> f64 {
        self.inner.mu_kinetic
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
            [
                b.ball_mass,
                b.radius,
                b.drag,
                b.offset,
                b.mu_static,
                b.mu_kinetic,
            ],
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
        let mu = if b.mu_static > 0.0 || b.mu_kinetic > 0.0 {
            format!(
                ", mu_static={}, mu_kinetic={}",
                fmt(b.mu_static),
                fmt(b.mu_kinetic)
            )
        } else {
            String::new()
        };
        format!(
            "Balancer(node={}, n_balls={}, ball_mass={} kg, radius={} m, drag={} N m s, offset={} m{tt}{mu})",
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
        (usize, usize, f64, f64, f64, f64, Option<bool>, f64, f64),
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
                b.mu_static,
                b.mu_kinetic,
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

//! `abbsim.Spin`: the spin of the rotor (constant, ramp, table, motor), a binding of
//! `abbsim_core::spin::Spin`.

use abbsim_core::Spin;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{IntoPy, ParameterError};

/// A real argument by the one scalar rule of ``abbsim._checks.real`` (numpy scalars and 0-d
/// arrays accepted; bools, strings, arrays refused with a ParameterError naming it).
fn real(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    v.py()
        .import("abbsim._checks")?
        .getattr("real")?
        .call1((name, v))?
        .extract()
}

/// The spin of the rotor: a prescribed spin speed omega(t) (rad/s) or a motor.
///
/// Build with ``Spin.constant(omega)``, ``Spin.ramp(omega_from, omega_to, duration,
/// start=0.0)``, ``Spin.table(t, omega)`` (piecewise linear, constant outside the table; the
/// spin acceleration is the slope of the current piece) or ``Spin.motor(stall_torque,
/// omega_no_load, omega_start=0.0, inertia=0.0)`` (the spin is a degree of freedom driven by
/// the torque curve ``tau(omega) = stall_torque (1 - omega/omega_no_load)``, N m, with the
/// rotor's polar inertia plus ``inertia`` kg m^2). Frozen, comparable, picklable.
#[pyclass(name = "Spin", module = "abbsim", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PySpin {
    /// The validated Rust spin.
    pub inner: Spin,
}

#[pymethods]
impl PySpin {
    /// Rebuild from ``(kind, values, t, omega)`` (what pickling stores); prefer the static
    /// constructors.
    #[new]
    #[pyo3(signature = (kind, values, t = None, omega = None))]
    fn new(
        kind: &str,
        values: Vec<f64>,
        t: Option<Vec<f64>>,
        omega: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let bad = || {
            ParameterError::new_err(format!(
                "invalid option `kind` = {kind:?}: must be \"constant\", \"ramp\", \"table\" or \
                 \"motor\" with its values"
            ))
        };
        let inner = match (kind, values.as_slice()) {
            ("constant", &[w]) => Spin::constant(w),
            ("ramp", &[a, b, d, s]) => Spin::ramp(a, b, d, s),
            ("table", &[]) => Spin::table(t.unwrap_or_default(), omega.unwrap_or_default()),
            ("motor", &[a, b, c, i]) => Spin::motor(a, b, c, i),
            _ => return Err(bad()),
        }
        .py()?;
        Ok(PySpin { inner })
    }

    /// A constant spin speed ``omega``, rad/s (finite, >= 0).
    #[staticmethod]
    fn constant(omega: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PySpin {
            inner: Spin::constant(real("omega", omega)?).py()?,
        })
    }

    /// A linear ramp from ``omega_from`` to ``omega_to`` (rad/s) over ``duration`` (s, > 0)
    /// starting at ``start`` (s, >= 0); constant before and after. Refused: a spin
    /// acceleration that overflows (a duration too short for the speed change) and a ramp
    /// lost to rounding (``start + duration == start``).
    #[staticmethod]
    #[pyo3(
        signature = (omega_from, omega_to, duration, start = None),
        text_signature = "(omega_from, omega_to, duration, start=0.0)"
    )]
    fn ramp(
        omega_from: &Bound<'_, PyAny>,
        omega_to: &Bound<'_, PyAny>,
        duration: &Bound<'_, PyAny>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let start = start.map(|s| real("start", s)).transpose()?.unwrap_or(0.0);
        Ok(PySpin {
            inner: Spin::ramp(
                real("omega_from", omega_from)?,
                real("omega_to", omega_to)?,
                real("duration", duration)?,
                start,
            )
            .py()?,
        })
    }

    /// Spin speeds ``omega`` (rad/s) at times ``t`` (s, strictly increasing, >= 0), linearly
    /// interpolated, constant before the first and after the last point.
    #[staticmethod]
    fn table(t: Vec<f64>, omega: Vec<f64>) -> PyResult<Self> {
        Ok(PySpin {
            inner: Spin::table(t, omega).py()?,
        })
    }

    /// A motor with the torque curve ``stall_torque (1 - omega/omega_no_load)`` (N m, rad/s),
    /// starting at ``omega_start`` rad/s (below the no-load speed), armature inertia
    /// ``inertia`` kg m^2 added to the rotor's polar inertia.
    #[staticmethod]
    #[pyo3(
        signature = (stall_torque, omega_no_load, omega_start = None, inertia = None),
        text_signature = "(stall_torque, omega_no_load, omega_start=0.0, inertia=0.0)"
    )]
    fn motor(
        stall_torque: &Bound<'_, PyAny>,
        omega_no_load: &Bound<'_, PyAny>,
        omega_start: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let start = omega_start
            .map(|s| real("omega_start", s))
            .transpose()?
            .unwrap_or(0.0);
        let inertia = inertia
            .map(|s| real("inertia", s))
            .transpose()?
            .unwrap_or(0.0);
        Ok(PySpin {
            inner: Spin::motor(
                real("stall_torque", stall_torque)?,
                real("omega_no_load", omega_no_load)?,
                start,
                inertia,
            )
            .py()?,
        })
    }

    /// ``"constant"``, ``"ramp"``, ``"table"`` or ``"motor"``.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            Spin::Constant { .. } => "constant",
            Spin::Ramp { .. } => "ramp",
            Spin::Table { .. } => "table",
            Spin::Motor(_) => "motor",
        }
    }

    /// Times (s) where the spin acceleration of a prescribed spin jumps; the integrators end a
    /// step exactly on each. Empty for a motor.
    #[getter]
    fn kinks(&self) -> Vec<f64> {
        self.inner.kinks()
    }

    /// Spin speed at time ``t`` (s), rad/s (a motor: its start speed); nan at t = nan.
    fn omega(&self, t: &Bound<'_, PyAny>) -> PyResult<f64> {
        let t = real("t", t)?;
        Ok(if t.is_nan() {
            f64::NAN
        } else {
            self.inner.omega(t)
        })
    }

    /// Spin acceleration at time ``t`` (s), rad/s^2: the slope of the piece containing t
    /// (right limit at a kink); nan for a motor and at t = nan.
    fn omega_dot(&self, t: &Bound<'_, PyAny>) -> PyResult<f64> {
        let t = real("t", t)?;
        Ok(if t.is_nan() {
            f64::NAN
        } else {
            self.inner.omega_dot(t)
        })
    }

    fn __getnewargs__(&self) -> (&'static str, Vec<f64>, Option<Vec<f64>>, Option<Vec<f64>>) {
        match &self.inner {
            Spin::Constant { omega } => ("constant", vec![*omega], None, None),
            Spin::Ramp {
                omega_from,
                omega_to,
                duration,
                start,
            } => (
                "ramp",
                vec![*omega_from, *omega_to, *duration, *start],
                None,
                None,
            ),
            Spin::Table { t, omega } => ("table", vec![], Some(t.clone()), Some(omega.clone())),
            Spin::Motor(m) => (
                "motor",
                vec![m.stall_torque, m.omega_no_load, m.omega_start, m.inertia],
                None,
                None,
            ),
        }
    }

    /// Pickling (every protocol): rebuild through the constructor from its arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, pyo3::types::PyType>,
        (&'static str, Vec<f64>, Option<Vec<f64>>, Option<Vec<f64>>),
    )> {
        Ok((slf.get_type(), slf.get().__getnewargs__()))
    }

    /// Hash consistent with ``==`` (``-0.0 == 0.0``): the hash of the constructor arguments.
    fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
        let (kind, values, t, omega) = self.__getnewargs__();
        let tup = |v: Option<Vec<f64>>| v.map(|v| PyTuple::new(py, v)).transpose();
        let args = (kind, PyTuple::new(py, values)?, tup(t)?, tup(omega)?);
        args.into_pyobject(py)?.hash()
    }

    fn __repr__(&self) -> String {
        self.inner.to_string()
    }
}

//! `abbsim.Params`: frozen, validated parameters.

use abbsim_core::{Dimensional, Param, Params, RotorKind};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{IntoPy, ParameterError};

/// Physical parameters of the rotor and balancer (SI units), validated at construction.
///
/// Build with ``Params.paper()``, ``Params.from_ratios(**ratios)`` or ``Params(M=..., ...)``
/// and change with ``p.replace(**changes)``. Dimensional fields: ``M`` (kg), ``m`` (kg, one
/// ball), ``R`` (m), ``L`` (m), ``EI`` (N m^2), ``J``, ``Jz`` (kg m^2), ``eps`` (m), ``D``
/// (N m s), ``c_t`` (N s/m), ``c_r`` (N m s), ``omega`` (rad/s), ``n_balls``. Ratios:
/// ``omega_ratio``, ``mass_ratio``, ``eccentricity_ratio``, ``drag_ratio``, ``zeta_t``,
/// ``zeta_r``, ``length_ratio``, ``inertia_ratio``, ``polar_inertia_ratio``. The rotor:
/// ``rotor`` = ``"stodola-green"`` (the paper's, default) or ``"jeffcott"`` (disk kept
/// parallel, q = (x, y, phi_1..phi_n)), e.g. ``p.replace(rotor="jeffcott")``.
///
/// Two Params are equal when every dimensional field is equal (``==``, so -0.0 equals 0.0)
/// and the rotor is the same; the hash agrees with ``==``. A Params pickles and copies to an
/// equal one.
#[pyclass(name = "Params", module = "abbsim", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyParams {
    /// The validated Rust parameters.
    pub inner: Params,
}

/// One keyword argument: a known parameter name and a real value, or ParameterError naming it.
/// The value follows the one rule for scalars of `abbsim._checks.real` (numpy scalars and 0-d
/// arrays accepted; bools, strings, arrays refused).
fn named_value(k: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<(Param, f64)> {
    let name: String = k.extract()?;
    let param: Param = name.parse().py()?;
    let value: f64 = k
        .py()
        .import("abbsim._checks")?
        .getattr("real")?
        .call1((&name, v, "parameter"))?
        .extract()?;
    Ok((param, value))
}

/// The twelve real dimensional fields, in the order of the module table of `abbsim_core::params`
/// (the pickled state of `Params`).
fn dimensional_fields(d: &Dimensional) -> [f64; 12] {
    [
        d.mass_rotor,
        d.mass_ball,
        d.radius,
        d.length,
        d.ei,
        d.j,
        d.jz,
        d.eccentricity,
        d.drag,
        d.c_t,
        d.c_r,
        d.omega,
    ]
}

/// Rebuild a pickled `Params` from its dimensional fields (see `Params.__reduce__`);
/// validated like every other constructor.
#[pyfunction]
#[pyo3(name = "_params_from_state", signature = (fields, n_balls, rotor = "stodola-green", slots = None))]
pub fn params_from_state(
    fields: Vec<f64>,
    n_balls: usize,
    rotor: &str,
    slots: Option<Vec<f64>>,
) -> PyResult<PyParams> {
    let [
        mass_rotor,
        mass_ball,
        radius,
        length,
        ei,
        j,
        jz,
        eccentricity,
        drag,
        c_t,
        c_r,
        omega,
    ] = <[f64; 12]>::try_from(fields.as_slice()).map_err(|_| {
        ParameterError::new_err(format!(
            "invalid option `state` of length {}: a pickled Params has 12 fields",
            fields.len()
        ))
    })?;
    let d = Dimensional {
        mass_rotor,
        mass_ball,
        radius,
        length,
        ei,
        j,
        jz,
        eccentricity,
        drag,
        c_t,
        c_r,
        omega,
        n_balls,
    };
    let rotor: RotorKind = rotor
        .parse()
        .map_err(|e: abbsim_core::AbbError| ParameterError::new_err(e.to_string()))?;
    let mut p = Params::new(d).py()?.with_rotor(rotor);
    if let Some(slots) = slots {
        p = p.with_extension_slots(&slots).py()?;
    }
    Ok(PyParams { inner: p })
}

/// The `rotor` keyword: a known rotor name, or ParameterError listing the known ones.
fn rotor_value(v: &Bound<'_, PyAny>) -> PyResult<RotorKind> {
    let name: String = v.extract().map_err(|_| {
        ParameterError::new_err(format!(
            "invalid parameter `rotor` = {v}: must be a rotor name (str)"
        ))
    })?;
    name.parse()
        .map_err(|e: abbsim_core::AbbError| ParameterError::new_err(e.to_string()))
}

fn apply(base: Params, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let Some(kw) = kwargs else { return Ok(base) };
    let mut dims = Vec::new();
    let mut ratios = Vec::new();
    let mut exts = Vec::new();
    let mut rotor = base.rotor();
    for (k, v) in kw.iter() {
        if k.extract::<String>().is_ok_and(|s| s == "rotor") {
            rotor = rotor_value(&v)?;
            continue;
        }
        let (param, value) = named_value(&k, &v)?;
        if param.is_ratio() {
            ratios.push((param, value))
        } else if matches!(
            param.spec().access,
            abbsim_core::params::Access::Extension(_)
        ) {
            exts.push((param, value))
        } else {
            dims.push((param, value))
        }
    }
    let mut p = base.with_rotor(rotor);
    // Dimensional fields first (all at once, so that their combination is validated and no
    // intermediate state can fail), then ratios one by one keeping the other ratios.
    if !dims.is_empty() {
        let mut d = p.dimensional();
        for &(param, v) in &dims {
            // each change alone first, so that the error names the parameter at fault
            p.with(param, v).py()?;
            d.set(param, v).py()?;
        }
        // keeps the rotor and its rotor-specific parameters
        p = p.with_dimensional(d).py()?;
    }
    // the friction pair at once (mu_kinetic <= mu_static holds for the pair, not for the
    // intermediate set)
    let mu = |which: Param| exts.iter().find(|(q, _)| *q == which).map(|(_, v)| *v);
    let pair = (mu(Param::MuStatic), mu(Param::MuKinetic));
    if let (Some(s), Some(k)) = pair {
        p = p.with_friction(s, k).py()?;
    }
    for (param, v) in exts {
        if matches!(param, Param::MuStatic | Param::MuKinetic)
            && pair.0.is_some()
            && pair.1.is_some()
        {
            continue;
        }
        p = p.with(param, v).py()?;
    }
    for (param, v) in ratios {
        p = p.with(param, v).py()?;
    }
    Ok(p)
}

#[pymethods]
impl PyParams {
    /// Dimensional constructor: every field of the paper's baseline may be overridden by name,
    /// e.g. ``Params(M=2.0, omega=500.0)``; ratio names are accepted too and applied after the
    /// dimensional ones.
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(PyParams {
            inner: apply(Params::paper(), kwargs)?,
        })
    }

    /// This built-in rotor as an ``abbsim.System``: its stationary-frame matrices, its
    /// balancer(s) and imbalance at its spin speed (the paper's rotor: one balancer on the
    /// disk; the rigid two-plane rotor: two races at +-z without the tilted-plane terms). Every
    /// analysis gives the same results for both (to rounding).
    fn to_system(&self) -> PyResult<crate::system::PySystem> {
        crate::system::PySystem::from_core(&self.inner)
    }

    /// Section 5 of the paper (m = 0.01 kg, ERRATA 1) at omega/omega0 = 1.
    #[staticmethod]
    fn paper() -> Self {
        PyParams {
            inner: Params::paper(),
        }
    }

    /// The rigid two-plane rotor of Rodrigues, Champneys, Friswell & Wilson (IJNLM 2008, 2011)
    /// with their symmetric isotropic set, in their units: M = R = 1, bearings at +-3 with
    /// k = 0.5 and c = 0.01 each, J_t = 3.25, J_p = 0.5, races at z = +-2 with two balls each,
    /// omega0 = sqrt(2k/M) = 1 rad/s (``p.rotor == "rigid-two-plane"``).
    ///
    /// Parameters
    /// ----------
    /// mass_ratio : float
    ///     m/M of one ball (> 0).
    /// eccentricity_ratio : float
    ///     eps/R of the static imbalance (>= 0).
    /// couple : float
    ///     Couple imbalance chi, rad: the polar principal axis tilted by chi.
    /// imbalance_phase : float
    ///     Phase beta of the static imbalance ahead of the body xi axis, rad.
    /// drag_ratio : float
    ///     c_b/(m R^2 omega0), the papers' cbar_b (>= 0).
    /// omega_ratio : float
    ///     Omega/omega0 (>= 0).
    ///
    /// Examples
    /// --------
    /// >>> import abbsim
    /// >>> p = abbsim.Params.rodrigues_2011(mass_ratio=0.01, eccentricity_ratio=0.005,
    /// ...     couple=0.005, imbalance_phase=1.0, drag_ratio=0.01, omega_ratio=3.0)
    /// >>> p.rotor, p.omega0, p.n_balls, p.couple
    /// ('rigid-two-plane', 1.0, 4, 0.005)
    #[staticmethod]
    #[pyo3(signature = (*, mass_ratio, eccentricity_ratio, couple=0.0, imbalance_phase=0.0, drag_ratio=0.01, omega_ratio=3.0))]
    fn rodrigues_2011(
        mass_ratio: f64,
        eccentricity_ratio: f64,
        couple: f64,
        imbalance_phase: f64,
        drag_ratio: f64,
        omega_ratio: f64,
    ) -> PyResult<Self> {
        Ok(PyParams {
            inner: Params::rodrigues_2011(
                mass_ratio,
                eccentricity_ratio,
                couple,
                imbalance_phase,
                drag_ratio,
                omega_ratio,
            )
            .py()?,
        })
    }

    /// Couple imbalance chi, rad (rigid-two-plane rotor; 0 for the others' defaults).
    #[getter]
    fn couple(&self) -> f64 {
        self.inner.couple()
    }

    /// Phase beta of the static imbalance, rad (rigid-two-plane rotor).
    #[getter]
    fn imbalance_phase(&self) -> f64 {
        self.inner.imbalance_phase()
    }

    /// Static rolling-resistance coefficient mu_s of every ball (dimensionless: the rolling
    /// resistance's lever arm over the ball radius; 0 unless set). A ball at rest relative to the
    /// race stays there while the torque holding it is at most mu_s N R (N its normal load).
    #[getter]
    fn mu_static(&self) -> f64 {
        self.inner.mu_static()
    }

    /// Kinetic rolling-resistance coefficient mu_k <= mu_s (dimensionless; 0 unless set): a
    /// rolling ball feels the torque mu_k N R against its motion relative to the race.
    #[getter]
    fn mu_kinetic(&self) -> f64 {
        self.inner.mu_kinetic()
    }

    /// Anisotropy delta of the supports' stiffness, ``abs(delta) < 1`` (dimensionless; 0 unless set):
    /// in the stationary frame the x-z plane's stiffness is (1 + delta) and the y-z plane's
    /// (1 - delta) times the nominal (for the rigid two-plane rotor its bearings', for the
    /// Jeffcott rotor its shaft's, for the paper's rotor the whole stationary stiffness of the
    /// shaft on its supports); damping stays isotropic. With delta != 0 the spinning-frame
    /// equations are periodic: ``stability`` gives Floquet multipliers.
    #[getter]
    fn anisotropy(&self) -> f64 {
        self.inner.anisotropy()
    }

    /// Axial position of the races z/R (rigid-two-plane rotor, races at +-z; 2 unless set).
    #[getter]
    fn race_ratio(&self) -> f64 {
        self.inner.race_ratio()
    }

    /// Build from the paper's ratios, starting from the paper's baseline ratios and scales
    /// (M = 1 kg, R = 0.1 m, EI = 10 N m^2); any ratio, and the scales ``M``, ``R``, ``EI`` or
    /// ``n_balls``, may be given.
    #[staticmethod]
    #[pyo3(signature = (**kwargs))]
    fn from_ratios(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut r = abbsim_core::Ratios::paper();
        let mut rotor = RotorKind::default();
        if let Some(kw) = kwargs {
            for (k, v) in kw.iter() {
                if k.extract::<String>().is_ok_and(|s| s == "rotor") {
                    rotor = rotor_value(&v)?;
                    continue;
                }
                let (param, value) = named_value(&k, &v)?;
                r.set(param, value).py()?;
            }
        }
        Ok(PyParams {
            inner: Params::from_ratios(r).py()?.with_rotor(rotor),
        })
    }

    /// A copy with some parameters changed. Dimensional names keep the other dimensional
    /// fields; ratio names keep the other ratios (and M, R, EI). Dimensional changes are
    /// applied first, then the ratios one by one.
    ///
    /// A ratio changes only the dimensional fields it determines (``omega_ratio``: ``omega``;
    /// ``mass_ratio``: ``m``, ``D``; ``eccentricity_ratio``: ``eps``; ``drag_ratio``: ``D``;
    /// ``zeta_t``: ``c_t``; ``zeta_r``: ``c_r``; ``length_ratio``: ``L`` and through omega0
    /// ``omega``, ``D``, ``c_t``, ``c_r``; ``inertia_ratio``: ``J``, ``c_r``;
    /// ``polar_inertia_ratio``: ``Jz``) and leaves the others bit for bit; a ratio given its
    /// current value changes nothing, so the round trip is exact:
    ///
    /// >>> import abbsim
    /// >>> p = abbsim.Params.paper()
    /// >>> p.replace(omega_ratio=1.0) == p, p.replace(omega_ratio=3.0).c_t == p.c_t
    /// (True, True)
    #[pyo3(signature = (**kwargs))]
    fn replace(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(PyParams {
            inner: apply(self.inner, kwargs)?,
        })
    }

    /// All dimensional fields and ratios as a dict (and the rotor-specific parameters of the
    /// rotor, e.g. ``couple``, ``imbalance_phase``, ``race_ratio`` for ``"rigid-two-plane"``;
    /// ``mu_static`` and ``mu_kinetic`` where the parameters have friction and ``anisotropy``
    /// where the supports are anisotropic, so that the dict of a set without either is the one
    /// before they existed).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let friction = self.inner.mu_static() > 0.0 || self.inner.mu_kinetic() > 0.0;
        for p in Param::ALL {
            if matches!(p, Param::MuStatic | Param::MuKinetic) && !friction {
                continue;
            }
            if p == Param::Anisotropy && self.inner.anisotropy() == 0.0 {
                continue;
            }
            // rotor-specific slots only for the rotors that have them
            let spec = p.spec();
            if matches!(spec.access, abbsim_core::params::Access::Extension(_))
                && !spec.rotors.contains(&self.inner.rotor())
            {
                continue;
            }
            if p == Param::NBalls {
                d.set_item(p.name(), self.inner.n_balls())?;
            } else {
                d.set_item(p.name(), self.inner.get(p))?;
            }
        }
        d.set_item("omega0", self.inner.omega0())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let d = self.inner.dimensional();
        let r = self.inner.ratios();
        let rotor = match self.inner.rotor() {
            RotorKind::StodolaGreen => String::new(),
            other => format!(", rotor={:?}", other.name()),
        };
        format!(
            "Params(M={} kg, m={} kg, R={} m, L={} m, EI={} N m^2, J={} kg m^2, Jz={} kg m^2, eps={} m, \
             D={:.6e} N m s, c_t={:.6} N s/m, c_r={:.6} N m s, omega={:.6} rad/s, n_balls={}; \
             omega0={:.6} rad/s, omega_ratio={:.6}, mass_ratio={:.6}, eccentricity_ratio={:.6}, \
             drag_ratio={:.6}, zeta_t={:.6}, zeta_r={:.6}, length_ratio={:.6}{})",
            d.mass_rotor,
            d.mass_ball,
            d.radius,
            d.length,
            d.ei,
            d.j,
            d.jz,
            d.eccentricity,
            d.drag,
            d.c_t,
            d.c_r,
            d.omega,
            d.n_balls,
            self.inner.omega0(),
            r.omega_ratio,
            r.mass_ratio,
            r.eccentricity_ratio,
            r.drag_ratio,
            r.zeta_t,
            r.zeta_r,
            r.length_ratio,
            rotor
        )
    }

    /// Consistent with ``==``: -0.0 hashes as 0.0 (``replace(eps=-0.0) == replace(eps=0.0)``).
    /// The dimensional fields determine every ratio, so they alone are hashed.
    fn __hash__(&self) -> u64 {
        let d = self.inner.dimensional();
        let fields = dimensional_fields(&d)
            .into_iter()
            .chain(self.inner.extension_slots());
        let rotor = RotorKind::ALL
            .iter()
            .position(|r| *r == self.inner.rotor())
            .unwrap_or(0);
        crate::value::hash_values(fields, &[d.n_balls as u64, rotor as u64])
    }

    /// Pickle support: rebuilt from the dimensional fields (bit for bit), the rotor and the
    /// rotor-specific slots by ``abbsim._abbsim._params_from_state``.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Vec<f64>, usize, &'static str, Vec<f64>))> {
        let d = self.inner.dimensional();
        let rebuild = py.import("abbsim._abbsim")?.getattr("_params_from_state")?;
        Ok((
            rebuild,
            (
                dimensional_fields(&d).to_vec(),
                d.n_balls,
                self.inner.rotor().name(),
                self.inner.extension_slots().to_vec(),
            ),
        ))
    }

    /// Reference frequency omega0 = sqrt(12 EI / (M L^3)), rad/s.
    #[getter]
    fn omega0(&self) -> f64 {
        self.inner.omega0()
    }
    /// Number of degrees of freedom: n_balls + 4 (stodola-green), n_balls + 2 (jeffcott).
    #[getter]
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    /// The rotor model: ``"stodola-green"`` (the paper's, default), ``"jeffcott"`` or
    /// ``"rigid-two-plane"``.
    #[getter]
    fn rotor(&self) -> &'static str {
        self.inner.rotor().name()
    }
    /// Number of balls.
    #[getter]
    fn n_balls(&self) -> usize {
        self.inner.n_balls()
    }
}

macro_rules! getters {
    ($($name:ident => $param:expr, $doc:literal;)*) => {
        #[pymethods]
        impl PyParams {
            $(
                #[doc = $doc]
                #[getter]
                #[allow(non_snake_case)]
                fn $name(&self) -> f64 { self.inner.get($param) }
            )*
        }
    };
}

getters! {
    M => Param::MassRotor, "Rotor mass M, kg.";
    m => Param::MassBall, "Mass of one ball m, kg.";
    R => Param::Radius, "Pitch radius of the ball race R, m.";
    L => Param::Length, "Shaft length L, m.";
    EI => Param::Ei, "Shaft bending stiffness EI, N m^2.";
    J => Param::J, "Transverse moment of inertia J, kg m^2.";
    Jz => Param::Jz, "Polar moment of inertia Jz, kg m^2.";
    eps => Param::Eccentricity, "Eccentricity eps, m.";
    D => Param::Drag, "Viscous drag coefficient of one ball D, N m s.";
    c_t => Param::CT, "Translational damping c_t, N s/m.";
    c_r => Param::CR, "Rotational damping c_r, N m s.";
    omega => Param::Omega, "Spin speed omega, rad/s.";
    omega_ratio => Param::OmegaRatio, "omega/omega0.";
    mass_ratio => Param::MassRatio, "m/M.";
    eccentricity_ratio => Param::EccentricityRatio, "eps/R.";
    drag_ratio => Param::DragRatio, "D/(m R^2 omega0).";
    zeta_t => Param::ZetaT, "zeta_t = (c_t/4) sqrt(L^3/(3 M EI)).";
    zeta_r => Param::ZetaR, "zeta_r = (c_r/4) sqrt(L/(J EI)).";
    length_ratio => Param::LengthRatio, "L/R.";
    inertia_ratio => Param::InertiaRatio, "J/(M R^2).";
    polar_inertia_ratio => Param::PolarInertiaRatio, "Jz/(M R^2).";
}

//! `abbsim.stability`, `balanced_equilibrium`, `unbalanced_equilibria`, `natural_frequencies`,
//! `onset_speeds`: thin wrappers over `abbsim_core::{equilibrium, stability}`. Every call that
//! can take more than a millisecond releases the GIL.

use std::time::Duration;

use abbsim_core::Model;
use abbsim_core::equilibrium::{self, UnbalancedEquilibrium};
use abbsim_core::stability::{self, StabilityReport, Verdict};
use numpy::{Complex64, PyArray1, ToPyArray};
use pyo3::prelude::*;

use crate::errors::{IntoPy, ParameterError, detach_with_signals};
use crate::params::PyParams;
use crate::system::Input;
use crate::value::{hash_values, same, same_all};

fn fmt_float(v: f64) -> String {
    format!("{v:.6e}")
}

fn verdict_from_name(name: &str) -> PyResult<Verdict> {
    [
        Verdict::Stable,
        Verdict::Unstable,
        Verdict::Marginal,
        Verdict::NoEquilibrium,
    ]
    .into_iter()
    .find(|v| v.name() == name)
    .ok_or_else(|| {
        ParameterError::new_err(format!(
            "invalid option `verdict` = {name:?}: must be stable, unstable, marginal or no_equilibrium"
        ))
    })
}

/// The pickled state of a `StabilityResult`: verdict, eigenvalue verdict, abscissa, real and
/// imaginary parts of the eigenvalues, Routh–Hurwitz verdict, characteristic polynomial,
/// equilibrium, structural zeros, real and imaginary parts of the Floquet multipliers, the
/// Floquet period.
type ReportState = (
    &'static str,
    &'static str,
    f64,
    Vec<f64>,
    Vec<f64>,
    Option<&'static str>,
    Vec<f64>,
    Vec<f64>,
    usize,
    Vec<f64>,
    Vec<f64>,
    Option<f64>,
);

/// The same fields, as received when unpickling.
type ReportStateIn = (
    String,
    String,
    f64,
    Vec<f64>,
    Vec<f64>,
    Option<String>,
    Vec<f64>,
    Vec<f64>,
    usize,
    Vec<f64>,
    Vec<f64>,
    Option<f64>,
);

/// Rebuild a pickled `StabilityResult` (see `StabilityResult.__reduce__`).
#[pyfunction]
#[pyo3(name = "_stability_result_from_state")]
pub fn stability_result_from_state(state: ReportStateIn) -> PyResult<PyStabilityResult> {
    let (
        verdict,
        eigen_verdict,
        abscissa,
        re,
        im,
        rh,
        char_poly,
        equilibrium,
        structural_zeros,
        mre,
        mim,
        period,
    ) = state;
    if re.len() != im.len() || mre.len() != mim.len() {
        return Err(ParameterError::new_err(format!(
            "invalid option `state`: {} real and {} imaginary parts",
            re.len().max(mre.len()),
            im.len().min(mim.len())
        )));
    }
    let rep = StabilityReport {
        verdict: verdict_from_name(&verdict)?,
        eigen_verdict: verdict_from_name(&eigen_verdict)?,
        abscissa,
        eigenvalues: re
            .iter()
            .zip(&im)
            .map(|(&a, &b)| Complex64::new(a, b))
            .collect(),
        routh_hurwitz: rh.as_deref().map(verdict_from_name).transpose()?,
        char_poly,
        equilibrium,
        structural_zeros,
        multipliers: mre
            .iter()
            .zip(&mim)
            .map(|(&a, &b)| Complex64::new(a, b))
            .collect(),
        period,
    };
    Ok(PyStabilityResult { rep })
}

/// Rebuild a pickled `UnbalancedEquilibrium` (see `UnbalancedEquilibrium.__reduce__`): the
/// state q, r, psi, alpha, beta, phi, stable, abscissa.
#[pyfunction]
#[pyo3(name = "_unbalanced_from_state")]
#[allow(clippy::type_complexity)]
pub fn unbalanced_from_state(
    state: (Vec<f64>, f64, f64, f64, f64, Vec<f64>, bool, f64),
) -> PyUnbalanced {
    let (q, r, psi, alpha, beta, phi, stable, abscissa) = state;
    PyUnbalanced {
        e: UnbalancedEquilibrium {
            q,
            r,
            psi,
            alpha,
            beta,
            phi,
            stable,
            abscissa,
        },
    }
}

/// Result of ``abbsim.stability``: the linear stability of the balanced state (frozen). Equal
/// to another result when every field holds the same value (NaN equals NaN); the hash agrees;
/// it pickles and copies to an equal result.
#[pyclass(name = "StabilityResult", module = "abbsim", frozen)]
pub struct PyStabilityResult {
    rep: StabilityReport,
}

#[pymethods]
impl PyStabilityResult {
    /// ``"stable"``, ``"unstable"``, ``"marginal"`` or ``"no_equilibrium"``.
    #[getter]
    fn verdict(&self) -> &'static str {
        self.rep.verdict.name()
    }
    /// Whether the verdict is ``"stable"``.
    #[getter]
    fn stable(&self) -> bool {
        self.rep.verdict == Verdict::Stable
    }
    /// Spectral abscissa (largest real part of the non-structural eigenvalues), rad/s; NaN when
    /// there is no balanced equilibrium.
    #[getter]
    fn abscissa(&self) -> f64 {
        self.rep.abscissa
    }
    /// All 2n + 8 eigenvalues of the state matrix, rad/s (complex, shape (2n+8,)); structural
    /// zeros are exactly 0; sorted by decreasing real part.
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        let v: Vec<Complex64> = self
            .rep
            .eigenvalues
            .iter()
            .map(|z| Complex64::new(z.re, z.im))
            .collect();
        v.to_pyarray(py)
    }
    /// The Routh–Hurwitz verdict on the characteristic polynomial, or None where it is a tie
    /// within the coefficient error bounds.
    #[getter]
    fn routh_hurwitz(&self) -> Option<&'static str> {
        self.rep.routh_hurwitz.map(|v| v.name())
    }
    /// Monic characteristic polynomial of the non-dimensional state matrix (λ in units of
    /// omega0), ascending coefficients, shape (2n+9,).
    #[getter]
    fn char_poly<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.rep.char_poly.to_pyarray(py)
    }
    /// The balanced state q* = (x, y, alpha, beta, phi_1..phi_n), m and rad, shape (n+4,).
    #[getter]
    fn equilibrium<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.rep.equilibrium.to_pyarray(py)
    }
    /// Number of structural zero eigenvalues removed (ERRATA 9).
    #[getter]
    fn structural_zeros(&self) -> usize {
        self.rep.structural_zeros
    }
    /// Floquet multipliers rho (complex array, sorted by decreasing modulus): the eigenvalues of the
    /// monodromy matrix over one period T = π/Ω of the balanced state's linearization, for
    /// anisotropic supports (the spinning-frame equations are periodic); the structural ones
    /// are exactly 1. Then ``eigenvalues`` are the Floquet exponents ln(ρ)/T (rad/s, principal
    /// branch, spinning frame) and ``abscissa`` the largest ``ln(abs(rho)) / T`` (the growth rate, 1/s).
    /// Empty for isotropic supports and at Ω = 0.
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        PyArray1::from_vec(py, self.rep.multipliers.clone())
    }
    /// The period T = π/Ω of the Floquet analysis, s (None: autonomous equations, isotropic
    /// supports or Ω = 0).
    #[getter]
    fn period(&self) -> Option<f64> {
        self.rep.period
    }
    /// Equal when every field holds the same value (NaN equals NaN, -0.0 equals 0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        let Ok(other) = other.cast::<PyStabilityResult>() else {
            return false;
        };
        let (a, b) = (&self.rep, &other.get().rep);
        a.verdict == b.verdict
            && a.eigen_verdict == b.eigen_verdict
            && same(a.abscissa, b.abscissa)
            && a.eigenvalues.len() == b.eigenvalues.len()
            && a.eigenvalues
                .iter()
                .zip(&b.eigenvalues)
                .all(|(x, y)| same(x.re, y.re) && same(x.im, y.im))
            && a.routh_hurwitz == b.routh_hurwitz
            && same_all(&a.char_poly, &b.char_poly)
            && same_all(&a.equilibrium, &b.equilibrium)
            && a.structural_zeros == b.structural_zeros
            && a.multipliers.len() == b.multipliers.len()
            && a.multipliers
                .iter()
                .zip(&b.multipliers)
                .all(|(x, y)| same(x.re, y.re) && same(x.im, y.im))
            && match (a.period, b.period) {
                (Some(x), Some(y)) => same(x, y),
                (x, y) => x.is_none() && y.is_none(),
            }
    }
    /// Consistent with ``==``.
    fn __hash__(&self) -> u64 {
        let r = &self.rep;
        let floats = std::iter::once(r.abscissa)
            .chain(r.eigenvalues.iter().flat_map(|z| [z.re, z.im]))
            .chain(r.char_poly.iter().copied())
            .chain(r.equilibrium.iter().copied())
            .chain(r.multipliers.iter().flat_map(|z| [z.re, z.im]))
            .chain(r.period);
        hash_values(
            floats,
            &[
                r.verdict as u64,
                r.eigen_verdict as u64,
                r.routh_hurwitz.map_or(99, |v| v as u64),
                r.structural_zeros as u64,
            ],
        )
    }
    /// Pickle support (``abbsim._abbsim._stability_result_from_state``); the copy is equal.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (ReportState,))> {
        let r = &self.rep;
        let state = (
            r.verdict.name(),
            r.eigen_verdict.name(),
            r.abscissa,
            r.eigenvalues.iter().map(|z| z.re).collect(),
            r.eigenvalues.iter().map(|z| z.im).collect(),
            r.routh_hurwitz.map(|v| v.name()),
            r.char_poly.clone(),
            r.equilibrium.clone(),
            r.structural_zeros,
            r.multipliers.iter().map(|z| z.re).collect(),
            r.multipliers.iter().map(|z| z.im).collect(),
            r.period,
        );
        let rebuild = py
            .import("abbsim._abbsim")?
            .getattr("_stability_result_from_state")?;
        Ok((rebuild, (state,)))
    }
    fn __repr__(&self) -> String {
        if let Some(t) = self.rep.period {
            return format!(
                "StabilityResult(verdict='{}', abscissa={} 1/s (largest Floquet exponent), \
                 n_multipliers={}, period={} s, structural_zeros={})",
                self.rep.verdict.name(),
                fmt_float(self.rep.abscissa),
                self.rep.multipliers.len(),
                fmt_float(t),
                self.rep.structural_zeros
            );
        }
        format!(
            "StabilityResult(verdict='{}', abscissa={} rad/s, routh_hurwitz={}, n_eigenvalues={}, \
             structural_zeros={})",
            self.rep.verdict.name(),
            fmt_float(self.rep.abscissa),
            self.rep
                .routh_hurwitz
                .map_or("None".to_string(), |v| format!("'{}'", v.name())),
            self.rep.eigenvalues.len(),
            self.rep.structural_zeros
        )
    }
}

/// One unbalanced equilibrium (r != 0), constant in the rotor-fixed frame (frozen). Equal to
/// another when every field holds the same value; it pickles and copies to an equal one.
#[pyclass(name = "UnbalancedEquilibrium", module = "abbsim", frozen)]
pub struct PyUnbalanced {
    e: UnbalancedEquilibrium,
}

#[pymethods]
impl PyUnbalanced {
    /// Radial displacement of the centroid, m.
    #[getter]
    fn r(&self) -> f64 {
        self.e.r
    }
    /// psi = omega t - theta, rad, in (-pi, pi].
    #[getter]
    fn psi(&self) -> f64 {
        self.e.psi
    }
    /// Rotation alpha, rad.
    #[getter]
    fn alpha(&self) -> f64 {
        self.e.alpha
    }
    /// Rotation beta, rad.
    #[getter]
    fn beta(&self) -> f64 {
        self.e.beta
    }
    /// Ball angles, rad, in (-pi, pi], decreasing, shape (n,).
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.e.phi.to_pyarray(py)
    }
    /// The regular state q = (x, y, alpha, beta, phi_1..phi_n), m and rad, shape (n+4,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.e.q.to_pyarray(py)
    }
    /// Whether its linearization is asymptotically stable.
    #[getter]
    fn stable(&self) -> bool {
        self.e.stable
    }
    /// Spectral abscissa of its linearization, rad/s.
    #[getter]
    fn abscissa(&self) -> f64 {
        self.e.abscissa
    }
    /// Equal when every field holds the same value (NaN equals NaN, -0.0 equals 0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        let Ok(other) = other.cast::<PyUnbalanced>() else {
            return false;
        };
        let (a, b) = (&self.e, &other.get().e);
        same_all(&a.q, &b.q)
            && same_all(
                &[a.r, a.psi, a.alpha, a.beta],
                &[b.r, b.psi, b.alpha, b.beta],
            )
            && same_all(&a.phi, &b.phi)
            && a.stable == b.stable
            && same(a.abscissa, b.abscissa)
    }
    /// Consistent with ``==``.
    fn __hash__(&self) -> u64 {
        let e = &self.e;
        let floats =
            e.q.iter()
                .chain(&e.phi)
                .copied()
                .chain([e.r, e.psi, e.alpha, e.beta, e.abscissa]);
        hash_values(floats, &[u64::from(e.stable)])
    }
    /// Pickle support (``abbsim._abbsim._unbalanced_from_state``); the copy is equal.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        ((Vec<f64>, f64, f64, f64, f64, Vec<f64>, bool, f64),),
    )> {
        let e = &self.e;
        let state = (
            e.q.clone(),
            e.r,
            e.psi,
            e.alpha,
            e.beta,
            e.phi.clone(),
            e.stable,
            e.abscissa,
        );
        let rebuild = py
            .import("abbsim._abbsim")?
            .getattr("_unbalanced_from_state")?;
        Ok((rebuild, (state,)))
    }
    fn __repr__(&self) -> String {
        let phi: Vec<String> = self.e.phi.iter().map(|v| format!("{v:.6}")).collect();
        format!(
            "UnbalancedEquilibrium(r={} m, psi={:.6}, alpha={}, beta={}, phi=[{}], stable={}, \
             abscissa={} rad/s)",
            fmt_float(self.e.r),
            self.e.psi,
            fmt_float(self.e.alpha),
            fmt_float(self.e.beta),
            phi.join(", "),
            if self.e.stable { "True" } else { "False" },
            fmt_float(self.e.abscissa)
        )
    }
}

/// Linear stability of the balanced state (see abbsim.stability).
#[pyfunction]
#[pyo3(name = "_stability")]
pub fn stability_py(py: Python<'_>, p: Input<'_>) -> PyResult<PyStabilityResult> {
    let model = p.model()?;
    let rep = py.detach(move || stability::analyze(&model)).py()?;
    Ok(PyStabilityResult { rep })
}

/// Fast verdict: (verdict, abscissa or None, fell_back).
#[pyfunction]
#[pyo3(name = "_verdict_fast")]
pub fn verdict_fast_py(p: Input<'_>) -> PyResult<(&'static str, Option<f64>, bool)> {
    let f = stability::verdict_fast(&p.model()?).py()?;
    Ok((f.verdict.name(), f.abscissa, f.fell_back))
}

/// Balanced ball angles, rad, shape (n,).
#[pyfunction]
#[pyo3(name = "_balanced_equilibrium")]
pub fn balanced_py<'py>(py: Python<'py>, p: &PyParams) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let phi = equilibrium::balanced(&Model::new(&p.inner)).py()?;
    Ok(phi.to_pyarray(py))
}

/// Unbalanced equilibria with their stability.
#[pyfunction]
#[pyo3(name = "_unbalanced_equilibria")]
pub fn unbalanced_py(py: Python<'_>, p: Input<'_>) -> PyResult<Vec<PyUnbalanced>> {
    let model = p.model()?;
    let v = py.detach(move || equilibrium::unbalanced(&model)).py()?;
    Ok(v.into_iter().map(|e| PyUnbalanced { e }).collect())
}

/// (omega_1, omega_2) rad/s.
#[pyfunction]
#[pyo3(name = "_natural_frequencies")]
pub fn natural_frequencies_py(p: &PyParams) -> PyResult<(f64, f64)> {
    let w = Model::new(&p.inner).natural_frequencies_per_pair().py()?;
    Ok((w[0], w.get(1).copied().unwrap_or(w[0])))
}

/// Every undamped natural frequency of a system's rotor without balls at rest, each whirl pair
/// once, rad/s, ascending.
#[pyfunction]
#[pyo3(name = "_natural_frequencies_all")]
pub fn natural_frequencies_all_py<'py>(
    py: Python<'py>,
    p: Input<'_>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let model = p.model()?;
    let w = py
        .detach(move || model.natural_frequencies_per_pair())
        .py()?;
    Ok(w.to_pyarray(py))
}

/// The balanced state of a system, raw: (ball angles, rotor part (the residual whirl in the
/// spinning frame; zeros where the balls cancel the imbalance in every rotor row), loads per
/// race (kg m, shape (k, 2))).
#[pyfunction]
#[pyo3(name = "_balanced_state")]
#[allow(clippy::type_complexity)]
pub fn balanced_state_py<'py>(
    py: Python<'py>,
    p: Input<'_>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Vec<[f64; 2]>,
)> {
    let model = p.model()?;
    let b = py.detach(move || model.balance()).py()?;
    Ok((b.phi.to_pyarray(py), b.rotor.to_pyarray(py), b.loads))
}

/// Transitions as (omega_ratio, from, to).
#[pyfunction]
#[pyo3(name = "_onset_speeds")]
pub fn onset_speeds_py(
    py: Python<'_>,
    p: Input<'_>,
    lo: f64,
    hi: f64,
) -> PyResult<Vec<(f64, &'static str, &'static str)>> {
    let model = p.model()?;
    // the scan polls the hook at least every 0.01 s; the hook re-attaches and checks signals,
    // so Ctrl-C (KeyboardInterrupt) stops it
    let v = detach_with_signals(py, Duration::ZERO, |hook| {
        stability::onset_speeds_with_cancel(&model, lo, hi, hook)
    })?;
    Ok(v.into_iter()
        .map(|o| (o.omega_ratio, o.from.name(), o.to.name()))
        .collect())
}

/// Floquet special points as (omega_ratio, from, to, kind, (re, im) of the multiplier,
/// frequency rad/s).
#[pyfunction]
#[pyo3(name = "_floquet_points")]
pub fn floquet_points_py(
    py: Python<'_>,
    p: Input<'_>,
    lo: f64,
    hi: f64,
) -> PyResult<Vec<crate::bifurcation::RawFloquetPoint>> {
    let model = p.model()?;
    let v = detach_with_signals(py, Duration::ZERO, |hook| {
        stability::floquet_points_with_cancel(&model, lo, hi, hook)
    })?;
    Ok(crate::bifurcation::raw_floquet(v))
}

/// The harmonic state matrices (A0, Ac, As) of the balanced state's linearization with
/// anisotropic supports, scaled units, and the scaled period pi/(omega/omega0): the linear
/// periodic system `x' = (A0 + cos(2 w t) Ac + sin(2 w t) As) x` whose monodromy gives the
/// Floquet multipliers (for the benchmark against scipy and the independent cross-check).
#[pyfunction]
#[pyo3(name = "_floquet_matrices")]
#[allow(clippy::type_complexity)]
pub fn floquet_matrices_py<'py>(
    py: Python<'py>,
    p: Input<'_>,
) -> PyResult<(
    Bound<'py, numpy::PyArray2<f64>>,
    Bound<'py, numpy::PyArray2<f64>>,
    Bound<'py, numpy::PyArray2<f64>>,
    f64,
)> {
    let model = p.model()?;
    let pr = abbsim_core::stability::Problem::new(&model);
    let [a0, ac, as_] = pr.harmonic_at(model.omega()).py()?;
    let period = std::f64::consts::PI / (model.omega() / pr.omega0());
    let n = a0.nrows();
    let arr = |m: Vec<f64>| -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        // nalgebra is column-major: the transpose's storage is the row-major matrix
        Ok(crate::raw::shaped(py, m, [n, n])?.into_bound(py))
    };
    let rm = |m: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
        (0..n * n).map(|k| m(k / n, k % n)).collect()
    };
    Ok((
        arr(rm(&|i, j| a0[(i, j)]))?,
        arr(rm(&|i, j| ac[(i, j)]))?,
        arr(rm(&|i, j| as_[(i, j)]))?,
        period,
    ))
}

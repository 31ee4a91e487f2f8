//! `abbsim.continuation`, `abbsim.periodic_orbits`, `abbsim.bifurcation_curve`: thin wrappers
//! over `abbsim_core::bifurcation`, for a `Params` (a parameter named by its table name) or a
//! `System` (a parameter named by one of its quantities, `omega`, `balancers[0].drag`, ...). The GIL is released; the cancel hook re-attaches and checks
//! signals (before every step of a branch or curve; for periodic orbits, polled before every
//! RK4 step and checking signals at most every 20 ms), so Ctrl-C (KeyboardInterrupt) stops the
//! call.

use std::time::Duration;

use abbsim_core::AbbError;
use abbsim_core::bifurcation::{
    self, BifurcationCurve, DEFAULT_MAX_STEP, EquilibriumBranch, OrbitBranch, Start,
};
use abbsim_core::continuation::Options;
use abbsim_core::model::ModelFamily;
use abbsim_core::params::Param;
use abbsim_core::system::{Quantity, System};
use pyo3::prelude::*;

use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::types::PyTuple;

use crate::errors::{IntoPy, detach_with_signals, to_py};
use crate::raw::{shaped, vector};
use crate::system::Input;

/// A special point of an equilibrium branch, from which ``abbsim.SpecialPoint`` is built
/// (frozen; arrays read-only).
#[pyclass(name = "RawSpecialPoint", module = "abbsim._abbsim", frozen)]
pub struct RawSpecialPoint {
    /// ``"fold"``, ``"hopf"`` or ``"branch_point"``.
    #[pyo3(get)]
    kind: &'static str,
    /// The parameter's value, in its own units.
    #[pyo3(get)]
    parameter: f64,
    /// The equilibrium there, m and rad, shape (ndof,).
    #[pyo3(get)]
    q: Py<PyArray1<f64>>,
    /// Hopf: the imaginary part of the critical pair, rad/s (undamped: Re = 0 there).
    #[pyo3(get)]
    frequency: Option<f64>,
    /// Hopf: the first Lyapunov coefficient ℓ1 (scaled units).
    #[pyo3(get)]
    lyapunov: Option<f64>,
    /// Whether Newton located the point (else the bracketing step's end).
    #[pyo3(get)]
    located: bool,
}

/// The equilibrium branch, from which ``abbsim.Branch`` is built (frozen; arrays read-only).
#[pyclass(name = "RawBranch", module = "abbsim._abbsim", frozen)]
pub struct RawBranch {
    /// The parameter along the branch, shape (k,).
    #[pyo3(get)]
    parameter: Py<PyArray1<f64>>,
    /// The equilibria, m and rad, shape (k, ndof).
    #[pyo3(get)]
    q: Py<PyArray2<f64>>,
    /// Linear stability of each point, shape (k,).
    #[pyo3(get)]
    stable: Py<PyArray1<bool>>,
    /// The special points (``RawSpecialPoint``), in order along the branch.
    #[pyo3(get)]
    special_points: Py<PyTuple>,
    /// Structural zero eigenvalues declared (and deflated) along the branch.
    #[pyo3(get)]
    structural_zeros: usize,
    /// Why each direction ended (backward first) and the parameter at its last point.
    #[pyo3(get)]
    stops: Vec<(&'static str, f64)>,
}

/// Row-major `rows` of `width` values each as a read-only (rows, width) array.
fn matrix(py: Python<'_>, rows: Vec<Vec<f64>>, width: usize) -> PyResult<Py<PyArray2<f64>>> {
    let k = rows.len();
    shaped(py, rows.concat(), [k, width])
}

/// How often the periodic-orbit hook, polled before every RK4 step, checks Python's signals.
const ORBIT_SIGNAL_PERIOD: Duration = Duration::from_millis(20);

/// The quantity of `sys` named `name` for the option `option`; a table name of `Params` that
/// is not a quantity (`omega_ratio`, `mass_ratio`, ...) is refused with the hint that a
/// `System` is continued in its own quantities (SI units).
fn quantity_of(sys: &System, option: &str, name: &str) -> PyResult<Quantity> {
    sys.quantity(name).map_err(|e| {
        if name.parse::<Param>().is_ok() {
            to_py(AbbError::option(
                option,
                name,
                format!(
                    "is a Params table name; a System is continued in one of its quantities \
                     (SI units: omega in rad/s, not omega_ratio): {}",
                    Quantity::names(sys.balancers.len(), sys.imbalances.len()).join(", ")
                ),
            ))
        } else if option == "quantity" {
            to_py(e)
        } else {
            match e {
                AbbError::InvalidOption { value, rule, .. } => {
                    to_py(AbbError::option(option, value, rule))
                }
                other => to_py(other),
            }
        }
    })
}

/// Number of coordinates of the model of `sys`: the rotor's, then every ball angle.
fn system_ndof(sys: &System) -> usize {
    sys.rotor.ndof() + sys.balancers.iter().map(|b| b.n_balls).sum::<usize>()
}

/// The equilibrium branch of the description `p` in `key` on (lo, hi) (GIL released).
fn branch_of<F: ModelFamily + Send + Sync>(
    py: Python<'_>,
    p: &F,
    key: F::Key,
    (lo, hi): (f64, f64),
    start: Option<&[f64]>,
) -> PyResult<EquilibriumBranch<F::Key>>
where
    F::Key: Send + Sync,
{
    detach_with_signals(py, Duration::ZERO, |hook| {
        let s = match start {
            None => Start::Balanced,
            Some(q) => Start::State(q),
        };
        let opts = Options {
            max_step: DEFAULT_MAX_STEP,
            ..Options::default()
        };
        bifurcation::equilibrium_branch(p, key, (lo, hi), s, &opts, hook)
    })
}

/// Equilibrium branch of `p` (a `Params` or a `System`) in the parameter named `param` (a
/// table name, or a quantity of the system) on (lo, hi), from the balanced state (`start`
/// None) or from the equilibrium `start` (q, SI units).
#[pyfunction]
#[pyo3(name = "_continuation", signature = (p, param, lo, hi, start=None))]
pub fn continuation_py(
    py: Python<'_>,
    p: Input<'_>,
    param: &str,
    lo: f64,
    hi: f64,
    start: Option<Vec<f64>>,
) -> PyResult<RawBranch> {
    match p {
        Input::Params(p) => {
            let inner = p.inner;
            let key: Param = param.parse::<Param>().py()?;
            let br = branch_of(py, &inner, key, (lo, hi), start.as_deref())?;
            raw_branch(py, br, inner.ndof())
        }
        Input::System(s) => {
            let sys = s.inner.clone();
            let key = quantity_of(&sys, "quantity", param)?;
            let br = branch_of(py, &sys, key, (lo, hi), start.as_deref())?;
            raw_branch(py, br, system_ndof(&sys))
        }
    }
}

/// One Floquet special point in a parameter: (value, from, to, kind, (re, im) of the critical
/// multiplier, frequency rad/s).
pub(crate) type RawFloquetPoint = (
    f64,
    &'static str,
    &'static str,
    &'static str,
    (f64, f64),
    f64,
);

/// The Python face of Floquet special points.
pub(crate) fn raw_floquet(
    v: impl IntoIterator<Item = abbsim_core::stability::FloquetPoint>,
) -> Vec<RawFloquetPoint> {
    v.into_iter()
        .map(|f| {
            (
                f.value,
                f.from.name(),
                f.to.name(),
                f.kind.name(),
                (f.multiplier.re, f.multiplier.im),
                f.frequency,
            )
        })
        .collect()
}

/// Floquet special points of the balanced state on anisotropic supports in the parameter
/// `param` (as ``_continuation`` names it) over (lo, hi).
#[pyfunction]
#[pyo3(name = "_floquet_points_in")]
pub fn floquet_points_in_py(
    py: Python<'_>,
    p: Input<'_>,
    param: &str,
    lo: f64,
    hi: f64,
) -> PyResult<Vec<RawFloquetPoint>> {
    match p {
        Input::Params(p) => {
            let inner = p.inner;
            let key: Param = param.parse::<Param>().py()?;
            let v = detach_with_signals(py, Duration::from_millis(50), |hook| {
                abbsim_core::stability::floquet_points_in(&inner, key, lo, hi, hook)
            })?;
            Ok(raw_floquet(v))
        }
        Input::System(s) => {
            let sys = s.inner.clone();
            let key = quantity_of(&sys, "quantity", param)?;
            let v = detach_with_signals(py, Duration::from_millis(50), |hook| {
                abbsim_core::stability::floquet_points_in(&sys, key, lo, hi, hook)
            })?;
            Ok(raw_floquet(v))
        }
    }
}

/// The Python face of a core branch with `ndof` coordinates.
fn raw_branch<K>(py: Python<'_>, br: EquilibriumBranch<K>, ndof: usize) -> PyResult<RawBranch> {
    let sp = br
        .special_points
        .into_iter()
        .map(|s| {
            Py::new(
                py,
                RawSpecialPoint {
                    kind: s.kind.name(),
                    parameter: s.parameter,
                    q: vector(py, s.q)?,
                    frequency: s.frequency,
                    lyapunov: s.lyapunov,
                    located: s.located,
                },
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    // the parameter at the last point of each direction: backward first
    let ends = [
        br.parameter.first().copied().unwrap_or(f64::NAN),
        br.parameter.last().copied().unwrap_or(f64::NAN),
    ];
    let stops = br
        .stops
        .iter()
        .zip(ends)
        .map(|(s, last)| (s.name(), last))
        .collect();
    Ok(RawBranch {
        parameter: vector(py, br.parameter)?,
        q: matrix(py, br.q, ndof)?,
        stable: vector(py, br.stable)?,
        special_points: PyTuple::new(py, sp)?.unbind(),
        structural_zeros: br.structural_zeros,
        stops,
    })
}

/// A special point of a branch of periodic orbits, from which ``abbsim.CycleSpecialPoint`` is
/// built (frozen; arrays read-only).
#[pyclass(name = "RawCycleSpecialPoint", module = "abbsim._abbsim", frozen)]
pub struct RawCycleSpecialPoint {
    /// ``"fold"``, ``"period_doubling"`` or ``"torus"``.
    #[pyo3(get)]
    kind: &'static str,
    /// The parameter's value, in its own units.
    #[pyo3(get)]
    parameter: f64,
    /// The period there, s.
    #[pyo3(get)]
    period: f64,
    /// The Floquet multipliers there, complex, shape (2 ndof,).
    #[pyo3(get)]
    floquet: Py<PyArray1<Complex64>>,
    /// The state (q, q̇) at the orbit's phase point, shape (2 ndof,).
    #[pyo3(get)]
    y0: Py<PyArray1<f64>>,
    /// Whether the point was located (else the bracketing step's end).
    #[pyo3(get)]
    located: bool,
}

/// The branch of periodic orbits, from which ``abbsim.PeriodicOrbits`` is built (frozen; arrays
/// read-only); k points, state size 2 ndof.
#[pyclass(name = "RawOrbitBranch", module = "abbsim._abbsim", frozen)]
pub struct RawOrbitBranch {
    /// The parameter, shape (k,).
    #[pyo3(get)]
    parameter: Py<PyArray1<f64>>,
    /// The periods, s, shape (k,).
    #[pyo3(get)]
    period: Py<PyArray1<f64>>,
    /// The Floquet multipliers, complex, shape (k, 2 ndof).
    #[pyo3(get)]
    floquet: Py<PyArray2<Complex64>>,
    /// Stability of each orbit (structural multipliers set aside), shape (k,).
    #[pyo3(get)]
    stable: Py<PyArray1<bool>>,
    /// Amplitude of each orbit: max over the period and the rotor's nodes of r/R (dimensionless;
    /// r the node's radial displacement, R the race radius), shape (k,).
    #[pyo3(get)]
    amplitude: Py<PyArray1<f64>>,
    /// The state (q, q̇) at each orbit's phase point, shape (k, 2 ndof).
    #[pyo3(get)]
    y0: Py<PyArray2<f64>>,
    /// The special points (``RawCycleSpecialPoint``), in order along the branch.
    #[pyo3(get)]
    special_points: Py<PyTuple>,
    /// Structural multipliers at 1 set aside.
    #[pyo3(get)]
    structural_zeros: usize,
    /// Why each direction ended.
    #[pyo3(get)]
    stops: Vec<&'static str>,
}

/// Branch of periodic orbits of `p` (a `Params` or a `System`) in `param` (a table name, or a
/// quantity of the system) on (lo, hi): from the Hopf point `hopf` = (parameter, q), through
/// the orbit near `start` = ((q, qdot), period guess in s), or from the period doubling
/// `doubling` = (parameter, None) of the balanced state on anisotropic supports or
/// (parameter, ((q, qdot), period)) of an orbit.
#[pyfunction]
#[pyo3(name = "_periodic_orbits", signature = (
    p, param, lo, hi, hopf=None, start=None, rotation=None, max_points=200,
    segments=4, steps_per_segment=150, step=0.01, max_step=0.1, doubling=None, balanced=false
))]
#[allow(clippy::too_many_arguments)]
pub fn periodic_orbits_py(
    py: Python<'_>,
    p: Input<'_>,
    param: &str,
    lo: f64,
    hi: f64,
    hopf: Option<(f64, Vec<f64>)>,
    start: Option<(Vec<f64>, f64)>,
    rotation: Option<Vec<i32>>,
    max_points: usize,
    segments: usize,
    steps_per_segment: usize,
    step: f64,
    max_step: f64,
    doubling: Option<(f64, Option<(Vec<f64>, f64)>)>,
    balanced: bool,
) -> PyResult<RawOrbitBranch> {
    use abbsim_core::continuation::CycleBranchOptions;
    let opts = CycleBranchOptions {
        max_points,
        segments,
        steps_per_segment,
        step,
        max_step,
        min_step: CycleBranchOptions::default().min_step.min(step),
        ..CycleBranchOptions::default()
    };
    let req = OrbitRequest {
        range: (lo, hi),
        hopf: hopf.as_ref(),
        start: start.as_ref(),
        doubling: doubling.as_ref(),
        balanced,
        rotation: rotation.as_deref(),
        opts: &opts,
    };
    match p {
        Input::Params(p) => {
            let inner = p.inner;
            let key: Param = param.parse::<Param>().py()?;
            let br = orbits_of(py, &inner, key, &req)?;
            raw_orbits(py, br, 2 * inner.ndof())
        }
        Input::System(s) => {
            let sys = s.inner.clone();
            let key = quantity_of(&sys, "quantity", param)?;
            let br = orbits_of(py, &sys, key, &req)?;
            raw_orbits(py, br, 2 * system_ndof(&sys))
        }
    }
}

/// The arguments of a cycle branch but the description and its parameter.
struct OrbitRequest<'a> {
    range: (f64, f64),
    hopf: Option<&'a (f64, Vec<f64>)>,
    start: Option<&'a (Vec<f64>, f64)>,
    doubling: Option<&'a (f64, Option<(Vec<f64>, f64)>)>,
    /// The balanced state with a residual whirl on anisotropic supports.
    balanced: bool,
    rotation: Option<&'a [i32]>,
    opts: &'a abbsim_core::continuation::CycleBranchOptions,
}

/// The cycle branch of the description `p` in `key` (GIL released, signals polled every
/// [`ORBIT_SIGNAL_PERIOD`]).
fn orbits_of<F: ModelFamily + Send + Sync>(
    py: Python<'_>,
    p: &F,
    key: F::Key,
    req: &OrbitRequest<'_>,
) -> PyResult<OrbitBranch<F::Key>>
where
    F::Key: Send + Sync,
{
    detach_with_signals(py, ORBIT_SIGNAL_PERIOD, |hook| {
        let s = match (req.hopf, req.start, req.doubling) {
            (None, None, None) if req.balanced => bifurcation::CycleStart::Balanced,
            _ if req.balanced => {
                return Err(AbbError::option(
                    "start",
                    "several starts",
                    "give exactly one of a Hopf point, a period doubling and a start",
                ));
            }
            (Some((parameter, q)), None, None) => bifurcation::CycleStart::Hopf {
                parameter: *parameter,
                q,
            },
            (None, Some((y, period)), None) => {
                bifurcation::CycleStart::Orbit { y, period: *period }
            }
            (None, None, Some((parameter, None))) => bifurcation::CycleStart::BalancedDoubling {
                parameter: *parameter,
            },
            (None, None, Some((parameter, Some((y, period))))) => {
                bifurcation::CycleStart::Doubling {
                    parameter: *parameter,
                    y,
                    period: *period,
                }
            }
            _ => {
                return Err(AbbError::option(
                    "start",
                    "several starts",
                    "give exactly one of a Hopf point, a period doubling and a start (y0, period)",
                ));
            }
        };
        bifurcation::cycle_branch(p, key, req.range, s, req.rotation, req.opts, hook)
    })
}

/// The Python face of a core cycle branch with states of `width` = 2 ndof values.
fn raw_orbits<K>(py: Python<'_>, br: OrbitBranch<K>, width: usize) -> PyResult<RawOrbitBranch> {
    use abbsim_core::continuation::CycleStop;
    let sp = br
        .special_points
        .iter()
        .map(|s| {
            Py::new(
                py,
                RawCycleSpecialPoint {
                    kind: s.kind.name(),
                    parameter: s.parameter,
                    period: s.period,
                    floquet: vector(py, s.floquet.clone())?,
                    y0: vector(py, s.y0.clone())?,
                    located: s.located,
                },
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    let stops = br
        .stops
        .iter()
        .map(|s| match s {
            CycleStop::ParameterBound(_) => "parameter_bound",
            CycleStop::MaxPoints => "max_points",
            CycleStop::PeriodBound => "period_bound",
            CycleStop::Collapsed => "collapsed",
        })
        .collect();
    let k = br.parameter.len();
    let floquet: Vec<Complex64> = br.floquet.concat();
    let fw = floquet.len().checked_div(k).unwrap_or(width);
    Ok(RawOrbitBranch {
        parameter: vector(py, br.parameter)?,
        period: vector(py, br.period)?,
        floquet: shaped(py, floquet, [k, fw])?,
        stable: vector(py, br.stable)?,
        amplitude: vector(py, br.amplitude)?,
        y0: matrix(py, br.y0, width)?,
        special_points: PyTuple::new(py, sp)?.unbind(),
        structural_zeros: br.structural_zeros,
        stops,
    })
}

/// The two-parameter curve, from which ``abbsim.BifurcationCurve`` is built (frozen; arrays
/// read-only); k points.
#[pyclass(name = "RawCurve", module = "abbsim._abbsim", frozen)]
pub struct RawCurve {
    /// The first parameter along the curve, shape (k,).
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    /// The second parameter, shape (k,).
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
    /// The equilibria, m and rad, shape (k, ndof).
    #[pyo3(get)]
    q: Py<PyArray2<f64>>,
    /// Hopf curves: the frequency of the critical pair, rad/s (NaN on fold curves), shape (k,).
    #[pyo3(get)]
    frequency: Py<PyArray1<f64>>,
    /// Hopf curves: ℓ1, shape (k,).
    #[pyo3(get)]
    lyapunov: Py<PyArray1<f64>>,
    /// Hopf curves: the error estimate of ℓ1, shape (k,).
    #[pyo3(get)]
    lyapunov_error: Py<PyArray1<f64>>,
    /// Bracketed codimension-2 points (kind, x, y).
    #[pyo3(get)]
    codim2: Vec<(&'static str, f64, f64)>,
    /// Why each direction ended (backward first), in the parameters' units: ("bound", y) |
    /// ("x_bound", x) | ("equilibrium_fold", y at the fold) | ("closed", nan) |
    /// ("max_points", nan).
    #[pyo3(get)]
    stops: Vec<(&'static str, f64)>,
    /// Index of the start point.
    #[pyo3(get)]
    start: usize,
    /// Structural zero eigenvalues declared along the curve.
    #[pyo3(get)]
    structural_zeros: usize,
}

/// Two-parameter curve of `kind` ("hopf" | "fold") of `p` (a `Params` or a `System`) in the
/// plane (x, y) (table names, or quantities of the system): from the special point nearest x0
/// on the branch through the balanced state (`start` None) or the equilibrium `start`, y in
/// (lo, hi).
#[pyfunction]
#[pyo3(
    name = "_bifurcation_curve",
    signature = (p, kind, x, x0, y, lo, hi, start=None, x_window=None, x_bounds=None, max_step=None)
)]
#[allow(clippy::too_many_arguments)]
pub fn bifurcation_curve_py(
    py: Python<'_>,
    p: Input<'_>,
    kind: &str,
    x: &str,
    x0: f64,
    y: &str,
    lo: f64,
    hi: f64,
    start: Option<Vec<f64>>,
    x_window: Option<(f64, f64)>,
    x_bounds: Option<(f64, f64)>,
    max_step: Option<f64>,
) -> PyResult<RawCurve> {
    use abbsim_core::continuation::CurveKind;
    let kind = match kind {
        "hopf" => CurveKind::Hopf,
        "fold" => CurveKind::Fold,
        other => {
            return Err(to_py(AbbError::option(
                "kind",
                other,
                "must be \"hopf\" or \"fold\"",
            )));
        }
    };
    let min_step = Options::default().min_step;
    if let Some(v) = max_step
        && !(v.is_finite() && v >= min_step)
    {
        return Err(to_py(AbbError::option(
            "max_step",
            v,
            format!("must be finite and at least the smallest step, {min_step:e}"),
        )));
    }
    let req = CurveRequest {
        kind,
        x0,
        range: (lo, hi),
        start: start.as_deref(),
        x_window,
        x_bounds,
        max_step,
    };
    match p {
        Input::Params(p) => {
            let inner = p.inner;
            let xp: Param = x.parse::<Param>().py()?;
            let yp: Param = y.parse::<Param>().py()?;
            let cv = curve_of(py, &inner, (xp, yp), &req)?;
            raw_curve(py, cv, inner.ndof())
        }
        Input::System(s) => {
            let sys = s.inner.clone();
            let xq = quantity_of(&sys, "x", x)?;
            let yq = quantity_of(&sys, "y", y)?;
            let cv = curve_of(py, &sys, (xq, yq), &req)?;
            raw_curve(py, cv, system_ndof(&sys))
        }
    }
}

/// The arguments of a two-parameter curve but the description and its parameters.
struct CurveRequest<'a> {
    kind: abbsim_core::continuation::CurveKind,
    x0: f64,
    range: (f64, f64),
    start: Option<&'a [f64]>,
    x_window: Option<(f64, f64)>,
    x_bounds: Option<(f64, f64)>,
    max_step: Option<f64>,
}

/// The curve of the description `p` in the plane `(x, y)` (GIL released).
fn curve_of<F: ModelFamily + Send + Sync>(
    py: Python<'_>,
    p: &F,
    (x, y): (F::Key, F::Key),
    req: &CurveRequest<'_>,
) -> PyResult<BifurcationCurve<F::Key>>
where
    F::Key: Send + Sync,
{
    detach_with_signals(py, Duration::ZERO, |hook| {
        let s = match req.start {
            None => Start::Balanced,
            Some(q) => Start::State(q),
        };
        let opts = Options {
            max_step: req.max_step.unwrap_or(5.0 * DEFAULT_MAX_STEP),
            step: 0.01f64.min(req.max_step.unwrap_or(1.0)),
            ..Options::default()
        };
        bifurcation::bifurcation_curve(
            p,
            req.kind,
            (x, req.x0),
            (y, req.range),
            s,
            req.x_window,
            req.x_bounds,
            &opts,
            hook,
        )
    })
}

/// The Python face of a core curve with `ndof` coordinates.
fn raw_curve<K>(py: Python<'_>, cv: BifurcationCurve<K>, ndof: usize) -> PyResult<RawCurve> {
    use abbsim_core::continuation::CurveStop;
    // the y of the last point of each direction (backward first), for a fold of equilibria
    let ends = [
        cv.y.first().copied().unwrap_or(f64::NAN),
        cv.y.last().copied().unwrap_or(f64::NAN),
    ];
    let stops = cv
        .stops
        .iter()
        .zip(ends)
        .map(|(s, y_end)| match *s {
            CurveStop::Bound(v) => ("bound", v),
            CurveStop::FirstParameterBound(v) => ("x_bound", v),
            CurveStop::EquilibriumFold => ("equilibrium_fold", y_end),
            CurveStop::Closed => ("closed", f64::NAN),
            CurveStop::MaxPoints => ("max_points", f64::NAN),
        })
        .collect();
    let codim2 = cv.codim2.iter().map(|c| (c.kind, c.x, c.y)).collect();
    Ok(RawCurve {
        x: vector(py, cv.x)?,
        y: vector(py, cv.y)?,
        q: matrix(py, cv.q, ndof)?,
        frequency: vector(py, cv.frequency)?,
        lyapunov: vector(py, cv.lyapunov)?,
        lyapunov_error: vector(py, cv.lyapunov_error)?,
        codim2,
        stops,
        start: cv.start,
        structural_zeros: cv.structural_zeros,
    })
}

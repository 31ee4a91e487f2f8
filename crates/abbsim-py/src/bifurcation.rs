//! `abbsim.continuation`, `abbsim.periodic_orbits`, `abbsim.bifurcation_curve`: thin wrappers
//! over `abbsim_core::bifurcation`. The GIL is released; the cancel hook re-attaches and checks
//! signals (before every step of a branch or curve; for periodic orbits, polled before every
//! RK4 step and checking signals at most every 20 ms), so Ctrl-C (KeyboardInterrupt) stops the
//! call.

use std::time::Duration;

use abbsim_core::AbbError;
use abbsim_core::bifurcation::{self, DEFAULT_MAX_STEP, Start};
use abbsim_core::continuation::Options;
use abbsim_core::params::Param;
use pyo3::prelude::*;

use crate::errors::{IntoPy, detach_with_signals, to_py};
use crate::params::PyParams;

/// One special point: (kind, parameter, q, frequency, lyapunov, located).
type SpecialTuple = (&'static str, f64, Vec<f64>, Option<f64>, Option<f64>, bool);

/// Why a direction ended and the parameter at its last point.
type StopTuple = (&'static str, f64);

/// The branch as (parameter, q, stable, special points, structural zeros, stops).
type BranchTuple = (
    Vec<f64>,
    Vec<Vec<f64>>,
    Vec<bool>,
    Vec<SpecialTuple>,
    usize,
    Vec<StopTuple>,
);

/// How often the periodic-orbit hook, polled before every RK4 step, checks Python's signals.
const ORBIT_SIGNAL_PERIOD: Duration = Duration::from_millis(20);

/// Equilibrium branch of `p` in the parameter named `param` on (lo, hi), from the balanced
/// state (`start` None) or from the equilibrium `start` (q, SI units).
#[pyfunction]
#[pyo3(name = "_continuation", signature = (p, param, lo, hi, start=None))]
pub fn continuation_py(
    py: Python<'_>,
    p: &PyParams,
    param: &str,
    lo: f64,
    hi: f64,
    start: Option<Vec<f64>>,
) -> PyResult<BranchTuple> {
    let inner = p.inner;
    let param: Param = param.parse::<Param>().py()?;
    let br = detach_with_signals(py, Duration::ZERO, |hook| {
        let s = match &start {
            None => Start::Balanced,
            Some(q) => Start::State(q),
        };
        let opts = Options {
            max_step: DEFAULT_MAX_STEP,
            ..Options::default()
        };
        bifurcation::equilibrium_branch(&inner, param, (lo, hi), s, &opts, hook)
    })?;
    let sp = br
        .special_points
        .into_iter()
        .map(|s| {
            (
                s.kind.name(),
                s.parameter,
                s.q,
                s.frequency,
                s.lyapunov,
                s.located,
            )
        })
        .collect();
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
    Ok((
        br.parameter,
        br.q,
        br.stable,
        sp,
        br.structural_zeros,
        stops,
    ))
}

/// Floquet multipliers as (re, im) pairs.
type Multipliers = Vec<(f64, f64)>;

/// One special point of a cycle branch: (kind, parameter, period, floquet, y0, located).
type OrbitSpecialTuple = (&'static str, f64, f64, Multipliers, Vec<f64>, bool);

/// The cycle branch as (parameter, period, floquet, stable, amplitude, y0, special points,
/// structural zeros, stops).
type OrbitTuple = (
    Vec<f64>,
    Vec<f64>,
    Vec<Multipliers>,
    Vec<bool>,
    Vec<f64>,
    Vec<Vec<f64>>,
    Vec<OrbitSpecialTuple>,
    usize,
    Vec<String>,
);

fn pairs(v: &[numpy::Complex64]) -> Multipliers {
    v.iter().map(|c| (c.re, c.im)).collect()
}

/// Branch of periodic orbits of `p` in `param` on (lo, hi): from the Hopf point `hopf` =
/// (parameter, q) or through the orbit near `start` = ((q, qdot), period guess in s).
#[pyfunction]
#[pyo3(name = "_periodic_orbits", signature = (
    p, param, lo, hi, hopf=None, start=None, rotation=None, max_points=200,
    segments=4, steps_per_segment=150, step=0.01, max_step=0.1
))]
#[allow(clippy::too_many_arguments)]
pub fn periodic_orbits_py(
    py: Python<'_>,
    p: &PyParams,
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
) -> PyResult<OrbitTuple> {
    use abbsim_core::continuation::{CycleBranchOptions, CycleStop};
    let inner = p.inner;
    let param: Param = param.parse::<Param>().py()?;
    let br = detach_with_signals(py, ORBIT_SIGNAL_PERIOD, |hook| {
        let s = match (&hopf, &start) {
            (Some((parameter, q)), None) => bifurcation::CycleStart::Hopf {
                parameter: *parameter,
                q,
            },
            (None, Some((y, period))) => bifurcation::CycleStart::Orbit { y, period: *period },
            _ => {
                return Err(AbbError::option(
                    "start",
                    "hopf and start",
                    "give exactly one of a Hopf point and a start (y0, period)",
                ));
            }
        };
        let opts = CycleBranchOptions {
            max_points,
            segments,
            steps_per_segment,
            step,
            max_step,
            min_step: CycleBranchOptions::default().min_step.min(step),
            ..CycleBranchOptions::default()
        };
        bifurcation::cycle_branch(&inner, param, (lo, hi), s, rotation.as_deref(), &opts, hook)
    })?;
    let sp = br
        .special_points
        .iter()
        .map(|s| {
            (
                s.kind.name(),
                s.parameter,
                s.period,
                pairs(&s.floquet),
                s.y0.clone(),
                s.located,
            )
        })
        .collect();
    let stops = br
        .stops
        .iter()
        .map(|s| match s {
            CycleStop::ParameterBound(_) => "parameter_bound".to_string(),
            CycleStop::MaxPoints => "max_points".to_string(),
            CycleStop::PeriodBound => "period_bound".to_string(),
            CycleStop::Collapsed => "collapsed".to_string(),
        })
        .collect();
    Ok((
        br.parameter,
        br.period,
        br.floquet.iter().map(|f| pairs(f)).collect(),
        br.stable,
        br.amplitude,
        br.y0,
        sp,
        br.structural_zeros,
        stops,
    ))
}

/// A bracketed codimension-2 point: (kind, x, y).
type Codim2Tuple = (&'static str, f64, f64);

/// The curve as (x, y, q, frequency, lyapunov, lyapunov error, codim2, stops, start index,
/// structural zeros); a stop is (reason, value), in the parameters' units: ("bound", y) |
/// ("x_bound", x) | ("equilibrium_fold", y at the fold) | ("closed", nan) | ("max_points", nan).
type CurveTuple = (
    Vec<f64>,
    Vec<f64>,
    Vec<Vec<f64>>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<Codim2Tuple>,
    Vec<(&'static str, f64)>,
    usize,
    usize,
);

/// Two-parameter curve of `kind` ("hopf" | "fold") of `p` in the plane (x, y): from the special
/// point nearest x0 on the branch through the balanced state (`start` None) or the equilibrium
/// `start`, y in (lo, hi).
#[pyfunction]
#[pyo3(
    name = "_bifurcation_curve",
    signature = (p, kind, x, x0, y, lo, hi, start=None, x_window=None, x_bounds=None, max_step=None)
)]
#[allow(clippy::too_many_arguments)]
pub fn bifurcation_curve_py(
    py: Python<'_>,
    p: &PyParams,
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
) -> PyResult<CurveTuple> {
    use abbsim_core::continuation::{CurveKind, CurveStop};
    let inner = p.inner;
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
    let xp: Param = x.parse::<Param>().py()?;
    let yp: Param = y.parse::<Param>().py()?;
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
    let cv = detach_with_signals(py, Duration::ZERO, |hook| {
        let s = match &start {
            None => Start::Balanced,
            Some(q) => Start::State(q),
        };
        let opts = Options {
            max_step: max_step.unwrap_or(5.0 * DEFAULT_MAX_STEP),
            step: 0.01f64.min(max_step.unwrap_or(1.0)),
            ..Options::default()
        };
        bifurcation::bifurcation_curve(
            &inner,
            kind,
            (xp, x0),
            (yp, (lo, hi)),
            s,
            x_window,
            x_bounds,
            &opts,
            hook,
        )
    })?;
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
    Ok((
        cv.x,
        cv.y,
        cv.q,
        cv.frequency,
        cv.lyapunov,
        cv.lyapunov_error,
        codim2,
        stops,
        cv.start,
        cv.structural_zeros,
    ))
}

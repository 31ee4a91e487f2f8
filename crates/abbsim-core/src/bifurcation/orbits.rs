//! Periodic orbits of the balancer: branches from a Hopf point or from a simulated orbit.

#[allow(unused_imports)]
use super::*;

// ---------------------------------------------------------------------------------------------
// Periodic orbits (issue 13, item 4)

/// Where a branch of periodic orbits of the balancer starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CycleStart<'a> {
    /// The Hopf point of an equilibrium branch at this parameter value with this equilibrium q
    /// (SI units, e.g. a [`BifurcationPoint`] of kind Hopf); it is polished by Newton
    /// on the Hopf system and must be a Hopf point.
    Hopf {
        /// The parameter's value at the Hopf point.
        parameter: f64,
        /// The equilibrium there (ndof values).
        q: &'a [f64],
    },
    /// A state (q, q̇) near a cycle of the description given (2·ndof values, SI units) and a guess of
    /// its period, s.
    Orbit {
        /// The state at phase 0.
        y: &'a [f64],
        /// Period guess, s.
        period: f64,
    },
    /// An orbit at a period doubling (an [`OrbitSpecialPoint`] of kind period doubling: its
    /// parameter, state and period): the branch of orbits of twice its period born there
    /// ([`crate::continuation::cycles_from_doubling`]), followed away from it. `rotation` is
    /// that of this orbit (the doubled orbits turn twice as often).
    Doubling {
        /// The parameter's value at the period doubling.
        parameter: f64,
        /// The orbit's state (q, q̇) at phase 0 there (2·ndof values, SI units).
        y: &'a [f64],
        /// Its period, s.
        period: f64,
    },
    /// The balanced state on anisotropic supports when it has a residual whirl (a balancer off
    /// the imbalance's plane): not an equilibrium but a motion of the supports' period π/ω,
    /// found by shooting from the balanced state of the supports' mean (isotropic part) and
    /// followed both ways, with its Floquet multipliers.
    Balanced,
    /// The balanced state on anisotropic supports at a period doubling of its Floquet
    /// multipliers (a [`crate::stability::FloquetPoint`] of that kind, in this parameter): the
    /// branch of motions of period 2π/ω (twice the supports' period π/ω) born there.
    BalancedDoubling {
        /// The parameter's value at the period doubling.
        parameter: f64,
    },
}

/// A located special point of a cycle branch of the balancer.
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitSpecialPoint {
    /// Period doubling, torus or fold of cycles.
    pub kind: crate::continuation::CycleSpecialKind,
    /// The parameter's value there.
    pub parameter: f64,
    /// The period there, s.
    pub period: f64,
    /// The Floquet multipliers there, by decreasing modulus (trivial ones included).
    pub floquet: Vec<Complex<f64>>,
    /// The state (q, q̇) at phase 0 of the orbit there, SI units.
    pub y0: Vec<f64>,
    /// Whether the location converged (|Δs| ≤ 1e-10 (1 + |s|) in the scaled parameter).
    pub located: bool,
}

/// A branch of periodic orbits of the balancer along one parameter (`K`: the parameter's key,
/// [`Param`] or [`crate::system::Quantity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitBranch<K = Param> {
    /// The continued parameter.
    pub param: K,
    /// Its value along the branch (k orbits, arclength order).
    pub parameter: Vec<f64>,
    /// The periods, s.
    pub period: Vec<f64>,
    /// The Floquet multipliers of every orbit (2·ndof each, by decreasing modulus, the trivial
    /// and structural ones included).
    pub floquet: Vec<Vec<Complex<f64>>>,
    /// Orbital stability: every multiplier but the 1 + k trivial/structural ones inside the
    /// unit circle.
    pub stable: Vec<bool>,
    /// max over the orbit and the rotor's nodes of r/R (r the node's radial displacement),
    /// sampled at every fifth RK4 step (30 points per shooting segment with the default 150
    /// steps; every step if 5 does not divide `steps_per_segment`).
    pub amplitude: Vec<f64>,
    /// The state (q, q̇) at phase 0 of every orbit, SI units (2·ndof values).
    pub y0: Vec<Vec<f64>>,
    /// Located special points, in branch order.
    pub special_points: Vec<OrbitSpecialPoint>,
    /// Structural multipliers at 1 besides the trivial one left out of the stability count: 0
    /// for the balancer. A family of balanced states (n ≥ 3 balls, ERRATA 9) is not a family
    /// of cycles: its n − 2 zero eigenvalues give multipliers 1 + O(a²) on a cycle of amplitude
    /// a, genuine ones, counted (see [`crate::continuation`], "A family of equilibria is not a
    /// family of cycles").
    pub structural_zeros: usize,
    /// Why each direction ended.
    pub stops: Vec<crate::continuation::CycleStop>,
}

impl<F: ModelFamily> BalancerSystem<F> {
    /// The scaled state of (q, q̇) in SI units (2·ndof values; with the supports' phase,
    /// [`BalancerSystem::periodic`], φ = 0 last: the state at θ = 0).
    pub fn scaled_state(&self, y: &[f64]) -> DVector<f64> {
        let d = self.ndof;
        DVector::from_fn(self.dim(), |i, _| {
            if i < d {
                y[i] / self.unit[i]
            } else if i < 2 * d {
                y[i] / (self.unit[i - d] * self.omega0)
            } else {
                0.0
            }
        })
    }

    /// (q, q̇) in SI units of a scaled state (the supports' phase, if any, left out).
    pub fn si_state(&self, y: &DVector<f64>) -> Vec<f64> {
        let d = self.ndof;
        (0..2 * d)
            .map(|i| {
                if i < d {
                    y[i] * self.unit[i]
                } else {
                    y[i] * self.unit[i - d] * self.omega0
                }
            })
            .collect()
    }

    /// Max over the rotor's nodes of the radial displacement r/R at a scaled state.
    pub(super) fn radial(&self, y: &DVector<f64>) -> f64 {
        self.with_model(
            self.scaled_parameter(self.base.value(self.param)),
            |_, m| {
                m.rotor()
                    .nodes
                    .iter()
                    .map(|nd| y[nd.translation[0]].hypot(y[nd.translation[1]]))
                    .fold(0.0, f64::max)
            },
        )
        .unwrap_or(f64::NAN)
    }
}

/// The model of `p` at a period doubling at `parameter`, which must lie in `range`.
///
/// # Errors
/// [`AbbError::InvalidOption`] naming the parameter outside the range; the model's errors.
fn doubling_model<F: ModelFamily>(
    p: &F,
    param: F::Key,
    parameter: f64,
    (lo, hi): (f64, f64),
) -> Result<Model> {
    if !(lo <= parameter && parameter <= hi) {
        return Err(AbbError::option(
            p.key_name(param),
            parameter,
            format!("the period doubling must lie in the range ({lo}, {hi})"),
        ));
    }
    p.with_value(param, parameter)?.to_model()
}

/// The checks of a start given as a state (q, q̇) (SI, 2·`d` values) and a period, s.
///
/// # Errors
/// [`AbbError::InvalidOption`] naming `start` (its length, or the first entry that is not
/// finite) or `period` (not finite and positive).
fn check_state_start(y: &[f64], period: f64, d: usize) -> Result<()> {
    if y.len() != 2 * d {
        return Err(AbbError::option(
            "start",
            format!("state of length {}", y.len()),
            format!("must have {} entries (q, qdot)", 2 * d),
        ));
    }
    if let Some((i, x)) = y.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(AbbError::option(format!("start[{i}]"), x, "must be finite"));
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(AbbError::option(
            "period",
            period,
            "must be finite and positive",
        ));
    }
    Ok(())
}

/// The multipliers of an orbit as reported: all of them, but with the supports' phase
/// ([`BalancerSystem::periodic`]) without the phase's trivial multiplier 1 (the others are the
/// Floquet multipliers of the time-periodic equations over the orbit's period).
fn genuine<F: ModelFamily>(
    sys: &BalancerSystem<F>,
    pt: &continuation::CyclePoint,
) -> Vec<Complex<f64>> {
    if !sys.has_phase() {
        return pt.floquet.clone();
    }
    pt.floquet
        .iter()
        .enumerate()
        .filter(|(i, _)| !pt.trivial.contains(i))
        .map(|(_, m)| *m)
        .collect()
}

/// The number k of the supports' periods π/ω in `period` (s) for the model's ω: the orbits of
/// a system on anisotropic supports have the periods kπ/ω.
///
/// # Errors
/// [`AbbError::InvalidOption`] naming `period` when it is not within 10 % of such a multiple,
/// or `omega` at a zero spin speed or one whose period π/ω exceeds `max_period` (scaled time,
/// `omega0` the time unit).
fn supports_turns(model: &Model, period: f64, omega0: f64, max_period: f64) -> Result<f64> {
    let w = model.omega();
    if !(w != 0.0 && w.is_finite()) {
        return Err(AbbError::option(
            "omega",
            w,
            "the supports' period pi/omega needs a nonzero spin speed",
        ));
    }
    let base = std::f64::consts::PI / w.abs();
    if base * omega0 > max_period {
        return Err(AbbError::option(
            "omega",
            w,
            format!(
                "the supports' period pi/omega = {base:.3e} s is longer than the longest period \
                 followed ({max_period:.0e} / omega0 = {:.3e} s): the speed is too low for the \
                 fixed-step shooting",
                max_period / omega0
            ),
        ));
    }
    let k = (period / base).round();
    if !(k >= 1.0 && (period - k * base).abs() <= 0.1 * base) {
        return Err(AbbError::option(
            "period",
            period,
            format!(
                "with anisotropic supports the periodic orbits have periods k pi/omega = k x \
                 {base:.6e} s (the supports' period; k = 1: synchronous, k = 2: period doubled)"
            ),
        ));
    }
    Ok(k)
}

/// The rotation shift of the orbits of `period` (s) of `model`: the balls' `shift`, with the
/// supports' phase turning 2πk per period kπ/ω ([`supports_turns`]) where the system has it.
///
/// # Errors
/// As [`supports_turns`].
fn with_phase<F: ModelFamily>(
    sys: &BalancerSystem<F>,
    model: &Model,
    mut shift: DVector<f64>,
    period: f64,
    max_period: f64,
) -> Result<DVector<f64>> {
    if sys.has_phase() {
        let turns = supports_turns(model, period, sys.omega0(), max_period)?;
        shift[2 * sys.ndof()] = 2.0 * std::f64::consts::PI * turns;
    }
    Ok(shift)
}

/// The doubled branch at a period doubling of the orbit through `y` (SI, 2·ndof values) of
/// `period` (s) at `parameter`, `model` the model there: the base orbit's rotation `shift` (of
/// the balls; the supports' phase set here from the period) doubled into `o`.
#[allow(clippy::too_many_arguments)]
fn doubled<F: ModelFamily>(
    sys: &BalancerSystem<F>,
    model: &Model,
    o: &mut continuation::CycleBranchOptions,
    shift: DVector<f64>,
    parameter: f64,
    y: &[f64],
    period: f64,
    srange: (f64, f64),
    cancel: &mut dyn FnMut() -> bool,
) -> Result<continuation::CycleBranch> {
    o.shift = Some(with_phase(sys, model, shift, period, o.max_period)? * 2.0);
    let ys = sys.scaled_state(y);
    continuation::cycles_from_doubling(
        sys,
        &ys,
        period * sys.omega0(),
        sys.scaled_parameter(parameter),
        srange,
        o,
        cancel,
    )
    .map_err(|e| AbbError::from(e.map_parameter(|x| sys.lambda(x))))
}

/// The branch of periodic orbits of `p` (a parameter set or a system of one's own,
/// [`ModelFamily`]) in the parameter `param` over `range` (units of the
/// parameter): from a Hopf point (away from it, on the side the first Lyapunov coefficient
/// predicts) or through an orbit near a given state (both ways), by the engine's multiple
/// shooting ([`crate::continuation::cycles_from_hopf`], [`crate::continuation::cycles_from_orbit`])
/// in the scaled state of this module. `rotation`: per ball angle, the number of turns it makes
/// per period relative to the rotor (lagging or circulating balls); `None` for none. `opts`'
/// `shift`, `structural_zeros` and `equilibrium_zeros` are set here: the zero singular values
/// of F_y at the Hopf point (the n − 2 of a family of balanced states) are the equilibrium's
/// zeros, used to locate the Hopf point and its critical slope; the cycles have none
/// (`structural_zeros` = 0, [`OrbitBranch::structural_zeros`]). The cancel hook is polled
/// before every RK4 step of the shooting.
///
/// # Errors
/// [`AbbError::InvalidOption`] for an empty, reversed or non-finite range or one outside the
/// parameter's domain (`range`), `n_balls` or a quantity the system does not have, a start
/// of the wrong length or non-finite, a Hopf start that is not (near) a Hopf point (`start`),
/// a rotation of the wrong length, options the engine refuses (among them a memory need above
/// [`crate::continuation::MAX_CYCLE_BYTES`], named `segments` or `max_points` with the size,
/// and more than [`crate::continuation::MAX_STEPS_PER_PERIOD`] RK4 steps per period); the
/// engine's errors converted (a start that does not converge to a cycle, step failures,
/// cancellation).
pub fn cycle_branch<F: ModelFamily>(
    p: &F,
    param: F::Key,
    range: (f64, f64),
    start: CycleStart<'_>,
    rotation: Option<&[i32]>,
    opts: &continuation::CycleBranchOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<OrbitBranch<F::Key>> {
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(AbbError::option(
            "range",
            format!("({lo}, {hi})"),
            "must be finite, non-empty and increasing (lo < hi)",
        ));
    }
    check_range("range", p, param, range)?;
    let sys = BalancerSystem::periodic(p, param)?;
    let d = sys.ndof();
    let dim = sys.dim();
    // the engine's checks (among them the memory cap) before any work
    opts.validate(dim)?;
    let model = p.to_model()?;
    let mut o = opts.clone();
    let mut shift = DVector::zeros(dim);
    if let Some(rot) = rotation {
        let nb = model.n_balls();
        if rot.len() != nb {
            return Err(AbbError::option(
                "rotation",
                format!("length {}", rot.len()),
                format!("must have one entry per ball ({nb})"),
            ));
        }
        let first = model.rotor_ndof();
        for (j, &k) in rot.iter().enumerate() {
            shift[first + j] = 2.0 * std::f64::consts::PI * f64::from(k);
        }
        o.shift = Some(shift.clone());
    }
    if sys.has_phase() {
        // the supports' phase: rotation k per period kπ/ω, set by the start; φ(0) = 0
        o.section = Some(2 * d);
    }
    let srange = (sys.scaled_parameter(lo), sys.scaled_parameter(hi));
    let br = match start {
        CycleStart::Hopf { .. } if sys.has_phase() => {
            return Err(AbbError::option(
                "start",
                "a Hopf point",
                "with anisotropic supports the balanced state is not an equilibrium of autonomous \
                 equations and has no Hopf points: its special points are Floquet points \
                 (floquet_points); start from one of kind period doubling, or from a state and \
                 a period near an orbit",
            ));
        }
        CycleStart::Hopf { parameter, q } => {
            if q.len() != d {
                return Err(AbbError::option(
                    "start",
                    format!("q of length {}", q.len()),
                    format!("must have {d} entries (ndof)"),
                ));
            }
            if !parameter.is_finite() || q.iter().any(|x| !x.is_finite()) {
                return Err(AbbError::option(
                    "start",
                    format!("parameter {parameter}"),
                    "the Hopf point must be finite",
                ));
            }
            let y = sys.state_of(q);
            let s = sys.scaled_parameter(parameter);
            let k = numerical_zeros(&sys, &y, s);
            let hopt = Options {
                structural_zeros: k,
                ..Options::default()
            };
            let not_hopf = |why: String| {
                AbbError::option(
                    "start",
                    format!("{} = {parameter}", p.key_name(param)),
                    format!("is not a Hopf point: {why}"),
                )
            };
            let hopf = continuation::locate_hopf(&sys, &y, s, &hopt).map_err(|e| match e {
                continuation::ContinuationError::Cancelled => AbbError::Cancelled,
                other => not_hopf(other.to_string()),
            })?;
            if (hopf.lambda - s).abs() > 1e-6 * (1.0 + s.abs()) {
                return Err(not_hopf(format!(
                    "the nearest Hopf point is at {}",
                    sys.lambda(hopf.lambda)
                )));
            }
            // a family of equilibria (n >= 3) is not a family of cycles: the cycles are born at
            // the member of the family where a small cycle does not drift along it, located
            // here; the shooting system is then regular and the multipliers that tend to 1 at
            // the Hopf point are genuine (engine docs, "A family of equilibria is not a family
            // of cycles")
            let hopf = if k > 0 {
                if cancel() {
                    return Err(AbbError::Cancelled);
                }
                let hf =
                    continuation::locate_family_hopf(&sys, &hopf.y, hopf.lambda, &hopt, cancel)
                        .map_err(|e| AbbError::from(e.map_parameter(|x| sys.lambda(x))))?;
                let lf = sys.lambda(hf.lambda);
                if !(lo <= lf && lf <= hi) {
                    return Err(AbbError::option(
                        "range",
                        format!("({lo}, {hi})"),
                        format!(
                            "with {} balls the balanced states form a family and the cycles are \
                             born at the Hopf point of its member at {} = {lf}, outside the range",
                            model.n_balls(),
                            p.key_name(param)
                        ),
                    ));
                }
                hf
            } else {
                hopf
            };
            o.equilibrium_zeros = k;
            o.structural_zeros = 0;
            continuation::cycles_from_hopf(&sys, &hopf, srange, &o, cancel)
                .map_err(|e| AbbError::from(e.map_parameter(|x| sys.lambda(x))))?
        }
        CycleStart::Orbit { .. } | CycleStart::Balanced => {
            if let CycleStart::Orbit { y, period } = start {
                check_state_start(y, period, d)?;
            } else if !sys.has_phase() {
                return Err(AbbError::option(
                    "start",
                    "the balanced state",
                    "on isotropic supports the balanced state is an equilibrium, not a periodic \
                     orbit: its stability is stability, its branch continuation",
                ));
            }
            let v = p.value(param);
            if !(lo <= v && v <= hi) {
                return Err(AbbError::option(
                    p.key_name(param),
                    v,
                    format!("the start's parameter must lie in the range ({lo}, {hi})"),
                ));
            }
            let (y, period) = match start {
                CycleStart::Orbit { y, period } => (y.to_vec(), period),
                _ => {
                    let mut y = model.balanced_state()?;
                    y.resize(2 * d, 0.0);
                    (y, std::f64::consts::PI / model.omega().abs())
                }
            };
            o.shift = Some(with_phase(&sys, &model, shift, period, o.max_period)?);
            continuation::cycles_from_orbit(
                &sys,
                &sys.scaled_state(&y),
                period * sys.omega0(),
                sys.scaled_parameter(v),
                srange,
                &o,
                cancel,
            )
            .map_err(|e| AbbError::from(e.map_parameter(|x| sys.lambda(x))))?
        }
        CycleStart::BalancedDoubling { parameter } => {
            if !sys.has_phase() {
                return Err(AbbError::option(
                    "start",
                    "a period doubling of the balanced state",
                    "the balanced state on isotropic supports is an equilibrium: its special \
                     points are Hopf points (continuation), not period doublings",
                ));
            }
            let at = doubling_model(p, param, parameter, range)?;
            let mut y = at.balanced_state()?;
            y.resize(2 * d, 0.0);
            // the supports' period at the period doubling (a zero speed is refused there)
            let period = std::f64::consts::PI / at.omega().abs();
            doubled(
                &sys, &at, &mut o, shift, parameter, &y, period, srange, cancel,
            )?
        }
        CycleStart::Doubling {
            parameter,
            y,
            period,
        } => {
            check_state_start(y, period, d)?;
            let at = doubling_model(p, param, parameter, range)?;
            doubled(
                &sys, &at, &mut o, shift, parameter, y, period, srange, cancel,
            )?
        }
    };
    let w0 = sys.omega0();
    let per = (o.steps_per_segment / 5).max(1);
    let per = if o.steps_per_segment.is_multiple_of(per) {
        per
    } else {
        1
    };
    let mut amplitude = Vec::with_capacity(br.points.len());
    for pt in &br.points {
        let a = continuation::orbit_max(&sys, pt, per, &o, &mut |y| sys.radial(y), cancel)?;
        amplitude.push(a.max(0.0));
    }
    let special_points = br
        .special_points
        .iter()
        .map(|sp| OrbitSpecialPoint {
            kind: sp.kind,
            parameter: sys.lambda(sp.orbit.lambda),
            period: sp.orbit.period / w0,
            floquet: genuine(&sys, &sp.orbit),
            y0: sys.si_state(&sp.orbit.states[0]),
            located: sp.located,
        })
        .collect();
    Ok(OrbitBranch {
        param,
        parameter: br.points.iter().map(|pt| sys.lambda(pt.lambda)).collect(),
        period: br.points.iter().map(|pt| pt.period / w0).collect(),
        floquet: br.points.iter().map(|pt| genuine(&sys, pt)).collect(),
        stable: br.points.iter().map(|pt| pt.stable).collect(),
        amplitude,
        y0: br
            .points
            .iter()
            .map(|pt| sys.si_state(&pt.states[0]))
            .collect(),
        special_points,
        structural_zeros: o.structural_zeros,
        stops: br.stops,
    })
}

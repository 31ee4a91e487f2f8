//! Two-parameter curves of the balancer: the balancer as a two-parameter system and its fold and Hopf curves.

#[allow(unused_imports)]
use super::*;

/// The balancer as a [`TwoParameterSystem`]: the scaled first-order system of
/// [`BalancerSystem`] with λ1 = the scaled `x` parameter and λ2 = the scaled `y` parameter
/// (each in units of its value in the description given, ratios unscaled). F_y is the model's
/// analytic tangent matrix, F_λ1 and F_λ2 the model's parameter derivatives
/// ([`ModelFamily::residual_derivative`]); D_y(F_y u) and (∂F_y/∂λi) u are central differences of these
/// Jacobians (the trait's defaults). Over a family of models `F` as [`BalancerSystem`].
pub struct BalancerPlane<F: ModelFamily = Params> {
    pub(super) sys: BalancerSystem<F>,
}

impl BalancerPlane<Params> {
    /// The plane (x, y) of `p`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for `n_balls` or x = y.
    pub fn new(p: &Params, x: Param, y: Param) -> Result<Self> {
        Self::of_family(p, x, y)
    }
}

impl BalancerPlane<crate::system::System> {
    /// The plane of the quantities (x, y) of a system of one's own.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a ball count, a quantity the system does not have, or
    /// x = y.
    pub fn of_system(
        sys: &crate::system::System,
        x: crate::system::Quantity,
        y: crate::system::Quantity,
    ) -> Result<Self> {
        Self::of_family(sys, x, y)
    }
}

impl<F: ModelFamily> BalancerPlane<F> {
    /// The plane (x, y) of the description `p` of a family.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a parameter the family refuses or x = y.
    pub fn of_family(p: &F, x: F::Key, y: F::Key) -> Result<Self> {
        if x == y {
            return Err(AbbError::option(
                "y",
                p.key_name(y),
                "the two parameters of a curve must differ",
            ));
        }
        p.check_key(y).map_err(|e| match e {
            AbbError::InvalidOption { value, rule, .. } => AbbError::InvalidOption {
                name: "y".into(),
                value,
                rule,
            },
            other => other,
        })?;
        let mut sys = BalancerSystem::of_family(p, x)?;
        let v = p.value(y).abs();
        let scale = if p.is_ratio(y) || v == 0.0 { 1.0 } else { v };
        sys.second = Some((y, scale));
        sys.s2.set(p.value(y) / scale);
        Ok(Self { sys })
    }

    /// The one-parameter system in x (its scaling, `state_of`, `q_of`).
    pub fn system(&self) -> &BalancerSystem<F> {
        &self.sys
    }

    /// The value of y for its scaled value s2.
    pub fn second_value(&self, s2: f64) -> f64 {
        s2 * self.sys.second.map_or(1.0, |s| s.1)
    }

    /// The scaled value of y.
    pub fn second_scaled(&self, value: f64) -> f64 {
        value / self.sys.second.map_or(1.0, |s| s.1)
    }
}

impl<F: ModelFamily> TwoParameterSystem for BalancerPlane<F> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn residual(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DVector<f64>) {
        self.sys.s2.set(l[1]);
        self.sys.residual(y, l[0], out);
    }
    fn jacobian(&self, y: &DVector<f64>, l: [f64; 2], out: &mut DMatrix<f64>) {
        self.sys.s2.set(l[1]);
        self.sys.jacobian(y, l[0], out);
    }
    fn parameter_derivative(
        &self,
        y: &DVector<f64>,
        l: [f64; 2],
        which: usize,
        out: &mut DVector<f64>,
    ) {
        self.sys.s2.set(l[1]);
        match (which, self.sys.second) {
            (0, _) | (_, None) => self.sys.parameter_derivative(y, l[0], out),
            (_, Some((p2, scale))) => self.sys.derivative_in(y, l[0], p2, scale, out),
        }
    }
}

/// A codimension-2 point bracketed on a curve (see [`crate::continuation::Codim2`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CurveCodim2 {
    /// `"generalized_hopf"` or `"zero_hopf"`.
    pub kind: &'static str,
    /// x and y there (linear interpolate between the bracketing points).
    pub x: f64,
    /// See `x`.
    pub y: f64,
}

/// A curve of Hopf points or folds of the balancer in a plane of two parameters (`K`: the
/// parameters' key, [`Param`] or [`crate::system::Quantity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationCurve<K = Param> {
    /// Hopf or fold.
    pub kind: CurveKind,
    /// The first parameter (the one the starting point was found along).
    pub x_param: K,
    /// The second parameter (the continuation parameter of the curve).
    pub y_param: K,
    /// x along the curve (units of the parameter), k points in curve order.
    pub x: Vec<f64>,
    /// y along the curve.
    pub y: Vec<f64>,
    /// The equilibria (SI units), k × ndof.
    pub q: Vec<Vec<f64>>,
    /// Hopf curves: the critical frequency, rad/s, rotor frame (k values); empty for folds.
    pub frequency: Vec<f64>,
    /// Hopf curves: the first Lyapunov coefficient (scaled system), NaN where not computed.
    pub lyapunov: Vec<f64>,
    /// Hopf curves: the error estimate of `lyapunov` ([`continuation::lyapunov_with_error`]);
    /// its sign is resolved where |ℓ1| > this. NaN where not computed.
    pub lyapunov_error: Vec<f64>,
    /// Bracketed codimension-2 points.
    pub codim2: Vec<CurveCodim2>,
    /// Why each direction ended (backward first), values in the parameters' units
    /// (`Bound`: y, `FirstParameterBound`: x).
    pub stops: Vec<CurveStop>,
    /// Index of the start.
    pub start: usize,
    /// Structural zeros declared.
    pub structural_zeros: usize,
}

/// The curve of `kind` ("hopf" or "fold") in the plane (x, y) of `p` (a parameter set or a
/// system of one's own, [`ModelFamily`]): the special point of that
/// kind nearest x0 on the equilibrium branch through `start` (searched by
/// [`equilibrium_branch`] over `x_window`, default x0 ± 0.1·max(|x0|, 1e-3); for a state start
/// the window is widened to contain the parameter's value in `p`), at y = its value in `p`
/// (the balanced start: clamped into `y_range`), then followed both ways by
/// [`continuation::bifurcation_curve`] until y leaves `y_range`, x leaves `x_bounds` (default:
/// the parameter's domain), or the curve closes.
///
/// # Errors
/// [`AbbError::InvalidOption`] for equal or non-continuous parameters, an empty, reversed or
/// non-finite range or window, a state start whose y lies outside `y_range`, no special point of
/// `kind` on the branch in the window (named `x`); the errors of [`equilibrium_branch`] and of
/// the engine (location and step failures, cancellation).
#[allow(clippy::too_many_arguments)]
pub fn bifurcation_curve<F: ModelFamily>(
    p: &F,
    kind: CurveKind,
    x: (F::Key, f64),
    y: (F::Key, (f64, f64)),
    start: Start<'_>,
    x_window: Option<(f64, f64)>,
    x_bounds: Option<(f64, f64)>,
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<BifurcationCurve<F::Key>> {
    let (xp, x0) = x;
    let (yp, (lo, hi)) = y;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(AbbError::option(
            "y",
            format!("({lo}, {hi})"),
            "the range must be finite, non-empty and increasing (lo < hi)",
        ));
    }
    check_range("y", p, yp, (lo, hi))?;
    if !x0.is_finite() {
        return Err(AbbError::option("x", x0, "x0 must be finite"));
    }
    if let Some((a, b)) = x_window {
        check_range("x_window", p, xp, (a, b))?;
    }
    if let Some((a, b)) = x_bounds
        && a.partial_cmp(&b) != Some(std::cmp::Ordering::Less)
    {
        return Err(AbbError::option(
            "x_bounds",
            format!("({a}, {b})"),
            "must be increasing (lo < hi; either may be infinite)",
        ));
    }
    let plane_check = BalancerPlane::of_family(p, xp, yp)?;
    drop(plane_check);
    let vy = p.value(yp);
    let p0 = match start {
        Start::Balanced => {
            let c = vy.clamp(lo, hi);
            if c == vy {
                p.clone()
            } else {
                p.with_value(yp, c)?
            }
        }
        Start::State(_) => {
            if !(lo <= vy && vy <= hi) {
                return Err(AbbError::option(
                    p.key_name(yp),
                    vy,
                    format!("a state start's parameter must lie in the range ({lo}, {hi})"),
                ));
            }
            p.clone()
        }
    };
    let vx = p0.value(xp);
    let w = 0.1 * x0.abs().max(1e-3);
    let window = match (x_window, start) {
        (Some(wd), _) => wd,
        (None, Start::Balanced) => (x0 - w, x0 + w),
        (None, Start::State(_)) => (vx.min(x0) - w, vx.max(x0) + w),
    };
    // the default window stays in x's domain (a non-negative parameter's from 0)
    let window = match (x_window, p.domain(xp)) {
        (None, Domain::NonNegative | Domain::Positive) => (window.0.max(0.0), window.1),
        _ => window,
    };
    if x_window.is_none() {
        // the default window around x0 (x0 outside x's domain leaves none)
        check_range("x", p, xp, window)?;
    }
    let (p1, branch_start) = match start {
        Start::Balanced => {
            let c = x0.clamp(window.0, window.1);
            let p1 = if c == vx {
                p0.clone()
            } else {
                p0.with_value(xp, c)?
            };
            (p1, Start::Balanced)
        }
        s @ Start::State(_) => (p0.clone(), s),
    };
    let mut o1 = opts.clone();
    o1.detect_folds = kind == CurveKind::Fold;
    o1.detect_hopf = kind == CurveKind::Hopf;
    // the search uses the step of the one-parameter bindings (module docs)
    o1.max_step = o1.max_step.min(DEFAULT_MAX_STEP);
    o1.step = o1.step.min(o1.max_step);
    let br = equilibrium_branch(&p1, xp, window, branch_start, &o1, cancel)?;
    let want = match kind {
        CurveKind::Hopf => SpecialKind::Hopf,
        CurveKind::Fold => SpecialKind::Fold,
    };
    let sp = br
        .special_points
        .iter()
        .filter(|s| s.kind == want)
        .min_by(|a, b| {
            (a.parameter - x0)
                .abs()
                .total_cmp(&(b.parameter - x0).abs())
        })
        .ok_or_else(|| {
            AbbError::option(
                "x",
                format!("({}, {x0})", p.key_name(xp)),
                format!(
                    "no {} point on the equilibrium branch for {} in ({}, {})",
                    kind.name(),
                    p.key_name(xp),
                    window.0,
                    window.1
                ),
            )
        })?;
    let plane = BalancerPlane::of_family(&p0, xp, yp)?;
    let sys = plane.system();
    let bounds_x = x_bounds.unwrap_or_else(|| match p.domain(xp) {
        Domain::Positive | Domain::NonNegative => (0.0, f64::INFINITY),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    });
    if !(bounds_x.0 <= sp.parameter && sp.parameter <= bounds_x.1) {
        return Err(AbbError::option(
            "x_bounds",
            format!("({}, {})", bounds_x.0, bounds_x.1),
            format!(
                "must contain the curve's start: the {} point at {} = {}",
                kind.name(),
                p.key_name(xp),
                sp.parameter
            ),
        ));
    }
    let bounds = CurveBounds {
        range: (plane.second_scaled(lo), plane.second_scaled(hi)),
        first_bounds: (
            sys.scaled_parameter(bounds_x.0),
            sys.scaled_parameter(bounds_x.1),
        ),
    };
    let mut o = opts.clone();
    o.structural_zeros = br.structural_zeros;
    let cv = continuation::bifurcation_curve(
        &plane,
        kind,
        &sys.state_of(&sp.q),
        sys.scaled_parameter(sp.parameter),
        plane.second_scaled(p0.value(yp)),
        bounds,
        &o,
        cancel,
    )
    .map_err(|e| AbbError::from(e.map_parameter(|v| sys.lambda(v))))?;
    let w0 = sys.omega0();
    // the stops in the parameters' units (the bounds exactly as given)
    let y_of = |v: f64| {
        if v == bounds.range.0 {
            lo
        } else if v == bounds.range.1 {
            hi
        } else {
            plane.second_value(v)
        }
    };
    let x_of = |v: f64| {
        if v == bounds.first_bounds.0 {
            bounds_x.0
        } else if v == bounds.first_bounds.1 {
            bounds_x.1
        } else {
            sys.lambda(v)
        }
    };
    let stops = cv
        .stops
        .iter()
        .map(|st| match *st {
            CurveStop::Bound(v) => CurveStop::Bound(y_of(v)),
            CurveStop::FirstParameterBound(v) => CurveStop::FirstParameterBound(x_of(v)),
            other => other,
        })
        .collect();
    Ok(BifurcationCurve {
        kind,
        x_param: xp,
        y_param: yp,
        x: cv
            .points
            .iter()
            .map(|pt| sys.lambda(pt.lambda[0]))
            .collect(),
        y: cv
            .points
            .iter()
            .map(|pt| plane.second_value(pt.lambda[1]))
            .collect(),
        q: cv.points.iter().map(|pt| sys.q_of(&pt.y)).collect(),
        frequency: cv
            .points
            .iter()
            .filter_map(|pt| pt.frequency.map(|f| f * w0))
            .collect(),
        lyapunov: if kind == CurveKind::Hopf {
            cv.points
                .iter()
                .map(|pt| pt.lyapunov.unwrap_or(f64::NAN))
                .collect()
        } else {
            Vec::new()
        },
        lyapunov_error: if kind == CurveKind::Hopf {
            cv.points
                .iter()
                .map(|pt| pt.lyapunov_error.unwrap_or(f64::NAN))
                .collect()
        } else {
            Vec::new()
        },
        codim2: cv
            .codim2
            .iter()
            .map(|c| CurveCodim2 {
                kind: c.kind,
                x: sys.lambda(c.lambda[0]),
                y: plane.second_value(c.lambda[1]),
            })
            .collect(),
        stops,
        start: cv.start,
        structural_zeros: br.structural_zeros,
    })
}

//! Pseudo-arclength predictor–corrector: the start, one direction, and both directions.

use nalgebra::DVector;

use super::error::ContinuationError;
use super::extended::Extended;
use super::system::System;
use super::test_functions::{Node, detect, node};
use super::{Branch, Options, Point, SpecialPoint, StopReason, is_stop, validate_start};

/// Counters of one traced direction.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Stats {
    pub rejected: usize,
    pub newton: usize,
}

/// Follows the branch through (y0, λ0) in both directions until each leaves `range`, the branch
/// closes, or `max_points` per direction; special points are located on the way.
///
/// `y0` may be an approximate solution: it is first corrected by Newton at λ = λ0.
/// `cancel` is called before every step; when it returns `true` the call ends with
/// [`ContinuationError::Cancelled`].
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for bad options, an empty, reversed or non-finite range,
/// λ0 outside it, a non-finite or wrongly sized y0; [`ContinuationError::StartNotSolution`] if
/// Newton at λ0 does not converge (no solution near y0, or none at all);
/// [`ContinuationError::StructuralZeros`] if the declared zero eigenvalues are not there;
/// [`ContinuationError::NonFinite`] if the system returns NaN at the start;
/// [`ContinuationError::Cancelled`]. A failure part way (the corrector keeps failing:
/// [`ContinuationError::StepTooSmall`] / [`ContinuationError::TooManyFailures`]; NaN along the
/// branch) is not an error: that direction ends with [`StopReason::Failed`] and the branch keeps
/// its points ([`Branch::failure`]).
pub fn continuation<S: System + ?Sized>(
    sys: &S,
    y0: &DVector<f64>,
    lambda0: f64,
    range: (f64, f64),
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Branch, ContinuationError> {
    validate_start(sys, y0, lambda0, range, opts)?;
    let mut ext = Extended::new(sys, y0, lambda0, opts.structural_zeros)?;
    let z0 = start(&mut ext, y0, lambda0, opts)?;
    let first = first_node(&ext, z0, 1.0)?;
    two_way(&ext, first, range, opts, cancel)
}

/// As [`continuation`], in one direction only: `direction` > 0 starts towards increasing λ,
/// < 0 towards decreasing λ.
pub fn continue_one_way<S: System + ?Sized>(
    sys: &S,
    y0: &DVector<f64>,
    lambda0: f64,
    range: (f64, f64),
    direction: f64,
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Branch, ContinuationError> {
    validate_start(sys, y0, lambda0, range, opts)?;
    if !(direction.is_finite() && direction != 0.0) {
        return Err(ContinuationError::option(
            "direction",
            direction,
            "must be finite and non-zero",
        ));
    }
    let mut ext = Extended::new(sys, y0, lambda0, opts.structural_zeros)?;
    let z0 = start(&mut ext, y0, lambda0, opts)?;
    let first = first_node(&ext, z0, direction)?;
    let mut stats = Stats::default();
    let (nodes, special, stop) = trace(&ext, first, range, opts, cancel, &mut stats)?;
    Ok(Branch {
        points: to_points(&ext, &nodes, opts),
        special_points: special,
        stops: vec![stop],
        start: 0,
        rejected_steps: stats.rejected,
        newton_iterations: stats.newton,
    })
}

/// Corrects the start at fixed λ (and, with structural zeros, rebases the bordering there and
/// checks the zeros).
fn start<S: System + ?Sized>(
    ext: &mut Extended<S>,
    y0: &DVector<f64>,
    lambda0: f64,
    opts: &Options,
) -> Result<DVector<f64>, ContinuationError> {
    // a NaN at the start is the system's fault, not the start's
    ext.f(y0, lambda0)?;
    ext.fy(y0, lambda0)?;
    ext.flambda(y0, lambda0)?;
    let cap = opts.max_newton.max(8).saturating_mul(4);
    let fail = |(residual, iterations): (f64, usize)| ContinuationError::StartNotSolution {
        lambda: lambda0,
        residual,
        iterations,
    };
    let (mut z, _) = ext
        .correct_fixed(&ext.pack(y0, lambda0), opts.tol, cap)
        .map_err(fail)?;
    if ext.k > 0 {
        let y = ext.y(&z);
        ext.rebase(&y, lambda0, true)?;
        z = ext
            .correct_fixed(&ext.pack(&y, lambda0), opts.tol, cap)
            .map_err(fail)?
            .0;
    }
    Ok(z)
}

/// The start node with its tangent oriented so that λ moves along `direction` (and its
/// determinant in the convention det [DG; tᵀ]).
fn first_node<S: System + ?Sized>(
    ext: &Extended<S>,
    z0: DVector<f64>,
    direction: f64,
) -> Result<Node, ContinuationError> {
    let nn = ext.size();
    let li = nn - 1;
    // border with e_λ first, then with each coordinate direction (a start at a fold)
    let mut last_err = None;
    for c in std::iter::once(li).chain(0..li) {
        let mut border = DVector::zeros(nn);
        border[c] = 1.0;
        match node(ext, z0.clone(), &border) {
            Ok(mut nd) => {
                if nd.t[li] * direction < 0.0 {
                    nd.t = -nd.t;
                }
                nd.det = ext.augmented(&nd.z, &nd.t)?.lu().determinant();
                return Ok(nd);
            }
            Err(e @ ContinuationError::Singular { .. }) => last_err = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last_err.unwrap_or(ContinuationError::Singular {
        what: "augmented Jacobian at the start",
        lambda: ext.lambda(&z0),
    }))
}

/// Both directions from `first` (backward along −t first), merged in branch order.
pub(crate) fn two_way<S: System + ?Sized>(
    ext: &Extended<S>,
    first: Node,
    range: (f64, f64),
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Branch, ContinuationError> {
    let mut stats = Stats::default();
    let mut back_first = first.clone();
    back_first.t = -&first.t;
    back_first.det = -first.det;
    let (back, back_special, back_stop) = trace(ext, back_first, range, opts, cancel, &mut stats)?;
    let m = back.len() - 1;
    let mut nodes: Vec<Node> = back.into_iter().rev().collect();
    let mut special: Vec<SpecialPoint> = back_special
        .into_iter()
        .rev()
        .map(|mut sp| {
            sp.after = m - (sp.after + 1);
            sp.tangent = -sp.tangent;
            sp
        })
        .collect();
    let closed = back_stop == StopReason::Closed;
    let mut stops = vec![back_stop];
    if !closed {
        let (fwd, fwd_special, fwd_stop) = trace(ext, first, range, opts, cancel, &mut stats)?;
        nodes.extend(fwd.into_iter().skip(1));
        special.extend(fwd_special.into_iter().map(|mut sp| {
            sp.after += m;
            sp
        }));
        stops.push(fwd_stop);
    }
    Ok(Branch {
        points: to_points(ext, &nodes, opts),
        special_points: special,
        stops,
        start: m,
        rejected_steps: stats.rejected,
        newton_iterations: stats.newton,
    })
}

fn to_points<S: System + ?Sized>(ext: &Extended<S>, nodes: &[Node], _opts: &Options) -> Vec<Point> {
    nodes
        .iter()
        .map(|nd| Point {
            lambda: ext.lambda(&nd.z),
            y: ext.y(&nd.z),
            eigenvalues: nd.eig.clone(),
            unstable: nd.unstable(),
            stable: nd.unstable() == 0,
        })
        .collect()
}

/// One direction from `first` along `first.t`. A numerical failure part way ends the direction
/// with [`StopReason::Failed`], the points so far kept ([`super::is_stop`]); cancellation and
/// invalid input are errors.
pub(crate) fn trace<S: System + ?Sized>(
    ext: &Extended<S>,
    first: Node,
    range: (f64, f64),
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
    stats: &mut Stats,
) -> Result<(Vec<Node>, Vec<SpecialPoint>, StopReason), ContinuationError> {
    let mut nodes = vec![first];
    let mut special = Vec::new();
    match trace_into(ext, range, opts, cancel, stats, &mut nodes, &mut special) {
        Ok(stop) => Ok((nodes, special, stop)),
        Err(e) if is_stop(&e) => Ok((nodes, special, StopReason::Failed(e))),
        Err(e) => Err(e),
    }
}

/// The point on the bound λ = `bound` on the chord from `cur` to `target` (a corrected point or
/// a predictor beyond the bound), corrected by Newton at fixed λ; `None` if that fails.
fn land_on_bound<S: System + ?Sized>(
    ext: &Extended<S>,
    cur: &Node,
    target: &DVector<f64>,
    bound: f64,
    opts: &Options,
) -> Option<Node> {
    let li = ext.size() - 1;
    let lambda_cur = ext.lambda(&cur.z);
    let frac = (bound - lambda_cur) / (ext.lambda(target) - lambda_cur);
    if !frac.is_finite() {
        return None;
    }
    let mut zg = &cur.z + (target - &cur.z) * frac;
    zg[li] = bound;
    let (zb, _) = ext
        .correct_fixed(&zg, opts.tol, opts.max_newton.saturating_mul(2))
        .ok()?;
    node(ext, zb, &cur.t).ok()
}

/// The body of [`trace`]: pushes the accepted points and special points, returns the stop.
fn trace_into<S: System + ?Sized>(
    ext: &Extended<S>,
    range: (f64, f64),
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
    stats: &mut Stats,
    nodes: &mut Vec<Node>,
    special: &mut Vec<SpecialPoint>,
) -> Result<StopReason, ContinuationError> {
    let (lo, hi) = range;
    let cos_max = opts.max_turn.cos();
    let mut h = opts.step;
    let mut failures = 0usize;
    let mut arclength = 0.0;
    // every pass either accepts a point or counts a failure, both capped
    for _ in 0..opts
        .max_points
        .saturating_add(opts.max_failures)
        .saturating_add(1)
    {
        if nodes.len() >= opts.max_points {
            return Ok(StopReason::MaxPoints);
        }
        if cancel() {
            return Err(ContinuationError::Cancelled);
        }
        let cur = &nodes[nodes.len() - 1];
        let lambda_cur = ext.lambda(&cur.z);
        let z_pred = &cur.z + &cur.t * h;
        let lambda_pred = ext.lambda(&z_pred);
        let mut accepted = None;
        if let Some((z, it)) = ext.correct(&z_pred, &cur.t, opts.tol, opts.max_newton) {
            match node(ext, z, &cur.t) {
                Ok(nd) if nd.t.dot(&cur.t) >= cos_max => accepted = Some((nd, it)),
                Ok(_) | Err(ContinuationError::Singular { .. }) => {}
                Err(ContinuationError::NonFinite { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        let after = nodes.len() - 1;
        let Some((nd, it)) = accepted else {
            // a predictor beyond an end of the range whose correction failed (the system may
            // not be defined there, e.g. a parameter below 0): land on the bound from the chord
            if lambda_pred < lo || lambda_pred > hi {
                let bound = if lambda_pred < lo { lo } else { hi };
                if lambda_cur == bound {
                    // started on the bound, heading out
                    return Ok(StopReason::ParameterBound(bound));
                }
                if let Some(nb) = land_on_bound(ext, cur, &z_pred, bound, opts) {
                    special.extend(detect(ext, cur, &nb, after, opts)?);
                    nodes.push(nb);
                    return Ok(StopReason::ParameterBound(bound));
                }
            }
            failures += 1;
            stats.rejected += 1;
            if failures > opts.max_failures {
                return Err(ContinuationError::TooManyFailures {
                    lambda: lambda_cur,
                    failures,
                });
            }
            h *= 0.5;
            if h < opts.min_step {
                return Err(ContinuationError::StepTooSmall {
                    lambda: lambda_cur,
                    step: h,
                    min_step: opts.min_step,
                    failures,
                });
            }
            continue;
        };
        stats.newton += it;
        let lambda = ext.lambda(&nd.z);
        if lambda < lo || lambda > hi {
            // put the last point on the bound: Newton at fixed λ from the chord
            let bound = if lambda < lo { lo } else { hi };
            if lambda_cur == bound {
                // started on the bound, heading out
                return Ok(StopReason::ParameterBound(bound));
            }
            if let Some(nb) = land_on_bound(ext, cur, &nd.z, bound, opts) {
                special.extend(detect(ext, cur, &nb, after, opts)?);
                nodes.push(nb);
            }
            return Ok(StopReason::ParameterBound(bound));
        }
        special.extend(detect(ext, cur, &nd, after, opts)?);
        arclength += (&nd.z - &cur.z).norm();
        let closed = nodes.len() >= 3
            && arclength > 3.0 * h
            && (&nd.z - &nodes[0].z).norm() < h.min(0.5 * arclength);
        nodes.push(nd);
        if closed {
            return Ok(StopReason::Closed);
        }
        if it <= 3 {
            h = (h * opts.grow).min(opts.max_step);
        }
    }
    Ok(StopReason::MaxPoints)
}

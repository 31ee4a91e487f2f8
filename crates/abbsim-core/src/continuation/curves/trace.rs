//! Tracing a curve: pseudo-arclength along H = 0, the fold of the equilibrium and the codimension-2 points met on the way.

#[allow(unused_imports)]
use super::*;

/// A sign of ℓ1 is resolved where |ℓ1| > RESOLVED · e, e its error estimate
/// ([`crate::continuation::lyapunov_with_error`]): e is one sample of the size of the error, not a bound, so
/// a margin of three is asked (measured on the Hopf curve of the paper's rotor over
/// ζ_t ∈ (0, 0.05), where ℓ1 is round-off, |ℓ1| ≈ 1e-9, over 1,950 points: 271 of them pass
/// |ℓ1| > e with 105 sign changes among them, 64 pass |ℓ1| > 3e with one sign change, the genuine
/// one, and 46 still pass |ℓ1| > 10e).
pub const RESOLVED: f64 = 3.0;

/// Largest |μ| / spectral radius of the real eigenvalue nearest zero at which a turn of a Hopf
/// curve counts as touching a fold of equilibria (module docs).
pub(super) const TOUCH: f64 = 1e-6;

/// A fold of equilibria on the accepted step cur → z of a Hopf curve (module docs): the located
/// point, or `None`.
pub(super) fn equilibrium_fold<S: TwoParameterSystem + ?Sized>(
    def: &Defining<S>,
    cur: &DVector<f64>,
    t: &DVector<f64>,
    z: &DVector<f64>,
    tz: &DVector<f64>,
    opts: &Options,
) -> Option<DVector<f64>> {
    let sb = t.dot(&(z - cur));
    // a real eigenvalue through zero
    if let (Some((m0, r0)), Some((m1, r1))) =
        (real_nearest_zero(def, cur), real_nearest_zero(def, z))
    {
        let noise = 1e-9 * r0.max(r1);
        if m0.abs() > noise && m1.abs() > noise && m0 * m1 < 0.0 {
            let g = |zz: &DVector<f64>, _: &DVector<f64>| real_nearest_zero(def, zz).map(|m| m.0);
            // the located point, or (if the corrector cannot get near it) the step's end
            return Some(
                locate_on_step(def, cur, t, ((0.0, m0), (sb, m1)), &g, opts)
                    .map_or_else(|| z.clone(), |p| p.0),
            );
        }
    }
    // a turn in λ1 or λ2 where a real eigenvalue touches zero
    for il in [def.il2(), def.il1()] {
        if t[il] * tz[il] < 0.0 {
            let g = move |_: &DVector<f64>, tt: &DVector<f64>| Some(tt[il]);
            let Some((zt, _)) = locate_on_step(def, cur, t, ((0.0, t[il]), (sb, tz[il])), &g, opts)
            else {
                continue;
            };
            if let Some((mt, rt)) = real_nearest_zero(def, &zt)
                && mt.abs() <= TOUCH * rt
            {
                return Some(zt);
            }
        }
    }
    None
}

pub(super) struct Ctx<'o> {
    pub(super) bounds: CurveBounds,
    pub(super) opts: &'o Options,
    pub(super) start: DVector<f64>,
}

/// One direction of a curve from z0 along t0.
pub(super) fn trace<S: TwoParameterSystem + ?Sized>(
    def: &mut Defining<S>,
    ctx: &Ctx,
    z0: DVector<f64>,
    t0: DVector<f64>,
    cancel: &mut dyn FnMut() -> bool,
    rejected: &mut usize,
) -> Result<(Vec<DVector<f64>>, CurveStop), ContinuationError> {
    let opts = ctx.opts;
    let (lo, hi) = ctx.bounds.range;
    let (fl, fh) = ctx.bounds.first_bounds;
    let (il1, il2) = (def.il1(), def.il2());
    let cos_max = opts.max_turn.cos();
    let mut h = opts.step;
    let mut failures = 0usize;
    let mut arclength = 0.0;
    let mut zs = vec![z0];
    let mut t = t0;
    for _ in 0..opts
        .max_points
        .saturating_add(opts.max_failures)
        .saturating_add(1)
    {
        if zs.len() >= opts.max_points {
            return Ok((zs, CurveStop::MaxPoints));
        }
        if cancel() {
            return Err(ContinuationError::Cancelled);
        }
        let cur = zs[zs.len() - 1].clone();
        let pred = &cur + &t * h;
        let target = t.dot(&pred);
        let accepted = def
            .correct(&pred, &t, target, opts.tol, opts.max_newton)
            .and_then(|(z, it)| {
                let tn = def.tangent(&z, &t)?;
                (tn.dot(&t) >= cos_max).then_some((z, tn, it))
            });
        let Some((mut z, tn, it)) = accepted else {
            failures += 1;
            *rejected += 1;
            if failures > opts.max_failures {
                return Err(ContinuationError::TooManyFailures {
                    lambda: cur[il1],
                    failures,
                });
            }
            h *= 0.5;
            if h < opts.min_step {
                return Err(ContinuationError::StepTooSmall {
                    lambda: cur[il1],
                    step: h,
                    min_step: opts.min_step,
                    failures,
                });
            }
            continue;
        };
        let mut tn = tn;
        let l2 = z[il2];
        if l2 < lo || l2 > hi {
            let bound = if l2 < lo { lo } else { hi };
            if cur[il2] == bound {
                return Ok((zs, CurveStop::Bound(bound)));
            }
            let frac = (bound - cur[il2]) / (l2 - cur[il2]);
            let mut zg = &cur + (&z - &cur) * frac;
            zg[il2] = bound;
            let mut e2 = DVector::zeros(def.size());
            e2[il2] = 1.0;
            if let Some((zb, _)) =
                def.correct(&zg, &e2, bound, opts.tol, opts.max_newton.saturating_mul(2))
                && (fl..=fh).contains(&zb[il1])
            {
                zs.push(zb);
            }
            return Ok((zs, CurveStop::Bound(bound)));
        }
        if z[il1] < fl || z[il1] > fh {
            let b = if z[il1] < fl { fl } else { fh };
            return Ok((zs, CurveStop::FirstParameterBound(b)));
        }
        if def.kind == CurveKind::Hopf
            && let Some(zf) = equilibrium_fold(def, &cur, &t, &z, &tn, opts)
        {
            zs.push(zf);
            return Ok((zs, CurveStop::EquilibriumFold));
        }
        arclength += def.distance(&z, &cur);
        let closed = zs.len() >= 3
            && arclength > 3.0 * h
            && def.distance(&z, &ctx.start) < h.min(0.5 * arclength);
        def.rebase(&mut z, &mut tn);
        // the new normalisation has its own tangent: recompute it, oriented by the carried one
        let Some(tn) = def.tangent(&z, &tn) else {
            return Err(ContinuationError::Singular {
                what: "augmented Jacobian of the curve's defining system",
                lambda: z[il1],
            });
        };
        zs.push(z);
        t = tn;
        if closed {
            return Ok((zs, CurveStop::Closed));
        }
        if it <= 3 {
            h = (h * opts.grow).min(opts.max_step);
        }
    }
    Ok((zs, CurveStop::MaxPoints))
}

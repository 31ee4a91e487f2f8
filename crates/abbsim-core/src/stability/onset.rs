//! Onset speeds: every change of verdict of the balanced state along the spin speed, scanned
//! with the fast verdict and bisected.

use super::engine::Problem;
use super::{Onset, Verdict};
use crate::error::{AbbError, Result};
use crate::model::Model;

/// Scan step of [`onset_speeds`] in ω/ω0, up to ω/ω0 = [`ONSET_SCAN_STEP`] /
/// [`ONSET_SCAN_REL`] = 5.
pub const ONSET_SCAN_STEP: f64 = 0.005;

/// Relative scan step of [`onset_speeds`] above ω/ω0 = 5: neighbouring points there are in the
/// ratio 1 + `ONSET_SCAN_REL`, so the step is 0.1 % of ω (and 0.005 at ω/ω0 = 5, where the two
/// rules meet).
pub const ONSET_SCAN_REL: f64 = 1e-3;

/// Wall-clock interval between two calls of the cancellation hook of
/// [`onset_speeds_with_cancel`], s (checked before every verdict evaluation).
pub const ONSET_CANCEL_POLL: f64 = 0.01;

/// Every change of verdict of the balanced state of `model` along ω/ω0 ∈ [lo, hi] (ω0 the
/// model's frequency unit, [`Problem::omega0`]: for a built-in rotor the paper's ω0), in
/// increasing order.
///
/// # Scan
///
/// The range is scanned with [`Problem::verdict_fast`] (the model prepared once); the point ω = 0 itself is skipped (the balls are
/// free there: every speed-zero state is Marginal). Up to ω/ω0 = 5 the points are equally
/// spaced no further apart than [`ONSET_SCAN_STEP`] = 0.005 (at least 100 intervals); above 5
/// they are in geometric progression with ratio at most 1 + [`ONSET_SCAN_REL`] (at least 100
/// intervals when the whole range lies above 5). The cost is therefore about 1,000 evaluations
/// on (0, 5) plus ln(hi/5)/ln(1.001) above, ≈ 8,600 on (0, 1e4), instead of growing with
/// hi − lo, plus about 30 per transition found.
///
/// Which transitions can be missed: two changes of verdict between the same pair of
/// neighbouring points cancel and are not seen. For a range with hi ≤ 5 the points are exactly
/// those of the uniform 0.005 scan (bit for bit), so nothing is missed that it would find. Above
/// ω/ω0 = 5 the uniform step would be finer in relative terms than at the top of the paper's
/// range; the relative step keeps the resolution of that point instead: the verdict depends on
/// ω only through the coefficients ω and ω² of the non-dimensional equations (gyroscopic,
/// centrifugal and rotating-damping terms of the scaled model), and between neighbouring
/// points each of them changes by at most 0.2 % (≈ 2 · `ONSET_SCAN_REL`), the same relative change
/// as one 0.005 step at ω/ω0 = 5. A pair of transitions closer together than 0.1 % of ω above
/// ω/ω0 = 5 (or than 0.005 below) can be missed.
///
/// Each change between neighbouring points is bisected until the bracket is below 1e-9
/// relative (at most 200 halvings) and reported at the bracket's midpoint with the verdicts on
/// either side.
///
/// # Errors
/// [`AbbError::InvalidOption`] unless 0 ≤ lo < hi ≤ 1e4 (finite); errors of
/// [`Problem::verdict_fast`].
pub fn onset_speeds(model: &Model, lo: f64, hi: f64) -> Result<Vec<Onset>> {
    onset_speeds_with_cancel(model, lo, hi, &mut || false)
}

/// [`onset_speeds`] with a cancellation hook, called before a verdict evaluation whenever
/// [`ONSET_CANCEL_POLL`] = 0.01 s have passed since the last call (so at least every 0.01 s plus
/// one evaluation); when it returns `true` the scan stops with [`AbbError::Cancelled`].
///
/// # Errors
/// As [`onset_speeds`], plus [`AbbError::Cancelled`].
pub fn onset_speeds_with_cancel(
    model: &Model,
    lo: f64,
    hi: f64,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Vec<Onset>> {
    if !(lo.is_finite() && lo >= 0.0) {
        return Err(AbbError::option(
            "omega_ratio range start",
            lo,
            "must be finite and >= 0",
        ));
    }
    if !(hi.is_finite() && hi > lo && hi <= 1e4) {
        return Err(AbbError::option(
            "omega_ratio range end",
            hi,
            format!("must be finite, greater than the start {lo} and at most 1e4"),
        ));
    }
    let problem = Problem::new(model);
    let w0 = problem.omega0();
    let poll = std::time::Duration::from_secs_f64(ONSET_CANCEL_POLL);
    let mut last_poll = std::time::Instant::now();
    let mut verdict_at = |w: f64| -> Result<Verdict> {
        if last_poll.elapsed() >= poll {
            if cancel() {
                return Err(AbbError::Cancelled);
            }
            last_poll = std::time::Instant::now();
        }
        Ok(problem.verdict_fast_scaled(w)?.verdict)
    };
    // uniform points on [lo, c], geometric ones on [c, hi]
    let c = (ONSET_SCAN_STEP / ONSET_SCAN_REL).clamp(lo, hi);
    let uniform = if c > lo {
        (((c - lo) / ONSET_SCAN_STEP).ceil() as usize).clamp(100, 1_000_000)
    } else {
        0
    };
    let geometric = if hi > c {
        let k = ((hi / c).ln() / ONSET_SCAN_REL.ln_1p()).ceil() as usize;
        k.clamp(if uniform == 0 { 100 } else { 1 }, 1_000_000)
    } else {
        0
    };
    let point = |i: usize| -> f64 {
        if i < uniform {
            lo + (c - lo) * (i as f64 / uniform as f64)
        } else if i == uniform {
            c
        } else if i == uniform + geometric {
            hi
        } else {
            c * (hi / c).powf((i - uniform) as f64 / geometric as f64)
        }
    };
    let mut out = Vec::new();
    let mut prev: Option<(f64, Verdict)> = None;
    for i in 0..=uniform + geometric {
        let w = point(i);
        if w == 0.0 {
            continue;
        }
        let v = verdict_at(w)?;
        if let Some((wa, va)) = prev
            && va != v
        {
            let (mut a, mut b, mut vb) = (wa, w, v);
            for _ in 0..200 {
                if b - a <= 1e-9 * b {
                    break;
                }
                let mid = 0.5 * (a + b);
                let vm = verdict_at(mid)?;
                if vm == va {
                    a = mid;
                } else {
                    b = mid;
                    vb = vm;
                }
            }
            let r = 0.5 * (a + b);
            out.push(Onset {
                omega_ratio: r,
                omega: r * w0,
                from: va,
                to: vb,
            });
        }
        prev = Some((w, v));
    }
    Ok(out)
}

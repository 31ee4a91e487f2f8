//! Onset speeds: every change of verdict of the balanced state along the spin speed, scanned
//! with the fast verdict and bisected.

use super::StabilityReport;
use super::engine::Problem;
use super::{Onset, Verdict};
use crate::error::{AbbError, Result};
use crate::model::{Model, ModelFamily};
use nalgebra::Complex;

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

/// The kind of a Floquet special point of the balanced state on anisotropic supports: how its
/// critical multiplier leaves (or enters) the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloquetKind {
    /// A real multiplier through +1: a fold or symmetry-breaking point of the balanced state
    /// (a new state of the same period π/Ω).
    Fold,
    /// A real multiplier through −1: period doubling (a motion of period 2π/Ω, i.e. once per
    /// revolution in the spinning frame).
    PeriodDoubling,
    /// A complex pair through the unit circle: Neimark–Sacker (a quasi-periodic motion with a
    /// new frequency, [`FloquetPoint::frequency`]).
    NeimarkSacker,
}

impl FloquetKind {
    /// `"fold"`, `"period_doubling"`, `"neimark_sacker"`.
    pub fn name(self) -> &'static str {
        match self {
            FloquetKind::Fold => "fold",
            FloquetKind::PeriodDoubling => "period_doubling",
            FloquetKind::NeimarkSacker => "neimark_sacker",
        }
    }
}

/// Angle, rad, within which a critical multiplier counts as real (+1 or −1).
pub const FLOQUET_REAL_ANGLE: f64 = 1e-3;

/// The critical multiplier of a Floquet report at a special point (the structural ones are
/// exactly 1; the critical one is the nearest other to the unit circle, with Im ρ ≥ 0), its
/// kind by its angle ([`FLOQUET_REAL_ANGLE`]) and the frequency `|arg ρ| / T` (rad/s).
fn critical_multiplier(rep: &StabilityReport) -> (FloquetKind, Complex<f64>, f64) {
    let period = rep.period.unwrap_or(f64::NAN);
    let rho = rep
        .multipliers
        .iter()
        .filter(|z| **z != Complex::new(1.0, 0.0))
        .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
        .copied()
        .map(|z| if z.im < 0.0 { z.conj() } else { z })
        .unwrap_or(Complex::new(f64::NAN, f64::NAN));
    let angle = rho.im.atan2(rho.re).abs();
    let kind = if angle <= FLOQUET_REAL_ANGLE {
        FloquetKind::Fold
    } else if std::f64::consts::PI - angle <= FLOQUET_REAL_ANGLE {
        FloquetKind::PeriodDoubling
    } else {
        FloquetKind::NeimarkSacker
    };
    (kind, rho, angle / period)
}

/// The Floquet special points of the balanced state on anisotropic supports along the spin
/// speed in `[lo, hi]` (ω/ω0): every change of verdict of [`onset_speeds`], each with its
/// critical multiplier (the non-structural multiplier nearest the unit circle at the point)
/// and its kind: a real multiplier through +1 ([`FloquetKind::Fold`]) or −1
/// ([`FloquetKind::PeriodDoubling`]), within [`FLOQUET_REAL_ANGLE`] of the real axis, or a
/// complex pair ([`FloquetKind::NeimarkSacker`]).
///
/// # Errors
/// [`AbbError::InvalidOption`] naming `supports` for isotropic supports (their special points
/// are Hopf points: `onset_speeds`, and continuation); as [`onset_speeds_with_cancel`].
pub fn floquet_points_with_cancel(
    model: &Model,
    lo: f64,
    hi: f64,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Vec<FloquetPoint>> {
    if !model.rotor().is_anisotropic() {
        return Err(AbbError::option(
            "supports",
            "isotropic",
            "Floquet special points are for anisotropic supports (isotropic ones have Hopf points: \
             onset_speeds, continuation)",
        ));
    }
    let onsets = onset_speeds_with_cancel(model, lo, hi, cancel)?;
    let problem = Problem::new(model);
    let mut out = Vec::with_capacity(onsets.len());
    for o in onsets {
        if cancel() {
            return Err(AbbError::Cancelled);
        }
        let (kind, multiplier, frequency) = critical_multiplier(&problem.analyze(o.omega)?);
        out.push(FloquetPoint {
            value: o.omega_ratio,
            from: o.from,
            to: o.to,
            kind,
            multiplier,
            frequency,
        });
    }
    Ok(out)
}

/// Points of the scan of [`floquet_points_in`] (equally spaced on the range).
pub const FLOQUET_SCAN_POINTS: usize = 401;

/// A Floquet special point of the balanced state in a parameter (ω/ω0 for
/// [`floquet_points_with_cancel`], any parameter of a family for [`floquet_points_in`]): a
/// change of verdict with its critical multiplier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetPoint {
    /// The parameter's value there (its own unit; ω/ω0 along the speed), bisected to 1e-9
    /// (relative along the speed, of the range in another parameter).
    pub value: f64,
    /// The verdict just below.
    pub from: Verdict,
    /// The verdict just above.
    pub to: Verdict,
    /// How the critical multiplier crosses the unit circle.
    pub kind: FloquetKind,
    /// The critical multiplier ρ at the point (|ρ| = 1 to the bisection's resolution; the one
    /// with Im ρ ≥ 0 of a complex pair).
    pub multiplier: Complex<f64>,
    /// The frequency of the motion it starts, `|arg ρ| / T` (rad/s, spinning frame, modulo
    /// 2Ω): 0 at a fold, Ω at a period doubling.
    pub frequency: f64,
}

/// The Floquet special points of the balanced state on anisotropic supports in the parameter
/// `key` of the description `p` (any parameter a continuation takes: a `Params` table name, a
/// `System` quantity) over `[lo, hi]`: the balanced state is known in closed form at every value
/// (rotor at rest, balls at their balancing angles), so this is its continuation, with the
/// verdict at [`FLOQUET_SCAN_POINTS`] equally spaced values, every change bisected to 1e-9 of
/// the range and classified as in [`floquet_points_with_cancel`]. Values the description
/// refuses, or where there is no balanced state, are skipped (no change is reported across
/// them).
///
/// # Errors
/// [`AbbError::InvalidOption`] for an empty or non-finite range, isotropic supports, or the
/// parameter refused ([`ModelFamily::check_key`]); errors of the Floquet analysis other than
/// a missing balanced state; [`AbbError::Cancelled`].
pub fn floquet_points_in<F: ModelFamily>(
    p: &F,
    key: F::Key,
    lo: f64,
    hi: f64,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Vec<FloquetPoint>> {
    p.check_key(key)?;
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(AbbError::option(
            "range",
            format!("({lo}, {hi})"),
            "must be finite with hi > lo",
        ));
    }
    if !p.to_model()?.rotor().is_anisotropic() {
        return Err(AbbError::option(
            "supports",
            "isotropic",
            "Floquet special points are for anisotropic supports (isotropic ones have Hopf points: \
             continuation)",
        ));
    }
    // (verdict, multiplier analysis) at a value; None where the description refuses it or has
    // no balanced state
    let mut at = |v: f64, full: bool| -> Result<Option<(Verdict, Option<StabilityReport>)>> {
        if cancel() {
            return Err(AbbError::Cancelled);
        }
        let Ok(q) = p.with_value(key, v) else {
            return Ok(None);
        };
        let model = q.to_model()?;
        let problem = Problem::new(&model);
        if full {
            let rep = problem.analyze(model.omega())?;
            return Ok(Some((rep.verdict, Some(rep))));
        }
        match problem.verdict_fast(model.omega()) {
            Ok(f) => Ok(Some((f.verdict, None))),
            Err(AbbError::NoEquilibrium { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    };
    let n = FLOQUET_SCAN_POINTS;
    let value = |i: usize| lo + (hi - lo) * (i as f64 / (n - 1) as f64);
    let mut out = Vec::new();
    let mut prev: Option<(f64, Verdict)> = None;
    for i in 0..n {
        let v = value(i);
        let Some((verdict, _)) = at(v, false)? else {
            prev = None;
            continue;
        };
        if let Some((va, pa)) = prev
            && pa != verdict
            && pa != Verdict::NoEquilibrium
            && verdict != Verdict::NoEquilibrium
        {
            let (mut a, mut b, mut vb) = (va, v, verdict);
            for _ in 0..200 {
                if b - a <= 1e-9 * (hi - lo) {
                    break;
                }
                let mid = 0.5 * (a + b);
                match at(mid, false)? {
                    Some((m, _)) if m == pa => a = mid,
                    Some((m, _)) => {
                        b = mid;
                        vb = m;
                    }
                    None => break,
                }
            }
            let mid = 0.5 * (a + b);
            if let Some((_, Some(rep))) = at(mid, true)? {
                let (kind, multiplier, frequency) = critical_multiplier(&rep);
                out.push(FloquetPoint {
                    value: mid,
                    from: pa,
                    to: vb,
                    kind,
                    multiplier,
                    frequency,
                });
            }
        }
        prev = Some((v, verdict));
    }
    Ok(out)
}

//! The freeze speed of a two-ball race: the spin speed below which every ball configuration
//! sticks (the low-speed band, where the balls stay wherever they are), from the largest friction
//! coefficient any configuration needs, [`max_ratio`].
//!
//! For the Jeffcott rotor the condition is in closed form (tests/friction.rs): with
//! `G = ω² / (k − (M + n m) ω² + i c ω)`, every configuration sticks iff
//! `√(1 + μ²) |G| (|f2| + (n − 1) m R) + m R (|Im G| − μ Re G) ≤ μ R` (the disk of whirls
//! `R + G m R + G e^{−iφ_j}(f2 + m R Σ_{k≠j} e^{iφ_k})` seen by ball j inside the friction cone
//! `|Im w| ≤ μ Re w`).

use std::f64::consts::PI;

use super::HeldSolver;
use super::stick::RacePlane;
use crate::error::{AbbError, Result};
use crate::model::Model;

/// Speeds of the scan of [`freeze_speed`] before the bisection.
pub const FREEZE_SCAN: usize = 32;

/// The largest friction coefficient any configuration of race `race` (two balls; the other
/// races' balls at their balanced angles) needs at the model's spin speed: the maximum over an
/// `n × n` torus grid, refined from its best cell by a compass search down to 1e-10 rad.
/// Returns (the maximum, the two angles where it is reached).
///
/// # Errors
/// As [`super::stick_grid`].
pub fn max_ratio(model: &Model, race: usize, n: usize) -> Result<(f64, [f64; 2])> {
    let g = super::stick_grid(model, race, n)?;
    let best = g
        .ratio
        .iter()
        .enumerate()
        .fold((0usize, f64::NEG_INFINITY), |b, (i, &r)| {
            if r > b.1 { (i, r) } else { b }
        });
    let mut plane = RacePlane::of(model, race)?;
    let slot = plane.slot;
    let mut solver = HeldSolver::new(model)?;
    let mut f = |a: [f64; 2]| -> Result<f64> {
        solver.solve(plane.set(a))?;
        Ok(solver.summary(slot).0)
    };
    let mut at = [g.angles_a[best.0 % n], g.angles_b[best.0 / n]];
    let mut val = f(at)?;
    let mut step = 2.0 * PI / n as f64;
    while step > 1e-10 {
        let mut moved = false;
        for d in [[step, 0.0], [-step, 0.0], [0.0, step], [0.0, -step]] {
            let t = [at[0] + d[0], at[1] + d[1]];
            let v = f(t)?;
            if v > val {
                (at, val, moved) = (t, v, true);
                break;
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    Ok((val, at))
}

/// The freeze speed of race `race` for the static friction coefficient `mu` on `[lo, hi]`
/// (rad/s, 0 < lo < hi): [`max_ratio`] (grid `n`) at [`FREEZE_SCAN`] equally spaced speeds,
/// then bisection on the first interval where it exceeds `mu`, to 1e-9 of the speed.
/// `Ok(None)` if every configuration sticks on the whole range. A slip window narrower than
/// the scan's spacing below the first one found can be missed.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `mu` not in (0, 1], a range that is not `0 < lo < hi`
/// (finite), or when some configuration slips already at `lo` (the freeze speed is below the
/// range); those of [`max_ratio`]; [`AbbError::Cancelled`] when `cancel` returns true (polled
/// before every speed).
pub fn freeze_speed(
    model: &Model,
    race: usize,
    mu: f64,
    lo: f64,
    hi: f64,
    n: usize,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Option<f64>> {
    if !(mu.is_finite() && mu > 0.0 && mu <= 1.0) {
        return Err(AbbError::option(
            "mu_static",
            mu,
            "must be in (0, 1] (rolling-resistance lever arm / ball radius)",
        ));
    }
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(AbbError::option(
            "omega",
            format!("({lo}, {hi})"),
            "must be a range 0 < lo < hi, finite, rad/s",
        ));
    }
    let mut slips = |w: f64| -> Result<bool> {
        if cancel() {
            return Err(AbbError::Cancelled);
        }
        Ok(max_ratio(&model.with_omega(w), race, n)?.0 > mu)
    };
    if slips(lo)? {
        return Err(AbbError::option(
            "omega",
            format!("({lo}, {hi})"),
            format!(
                "some configuration already slips at the start of the range, {lo} rad/s: the \
                 freeze speed is below it"
            ),
        ));
    }
    let mut prev = lo;
    for k in 1..FREEZE_SCAN {
        let w = lo + (hi - lo) * k as f64 / (FREEZE_SCAN - 1) as f64;
        if slips(w)? {
            let (mut a, mut b) = (prev, w);
            while b - a > 1e-9 * b {
                let m = 0.5 * (a + b);
                if slips(m)? {
                    b = m;
                } else {
                    a = m;
                }
            }
            return Ok(Some(0.5 * (a + b)));
        }
        prev = w;
    }
    Ok(None)
}

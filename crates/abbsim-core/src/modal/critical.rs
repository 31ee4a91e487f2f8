//! The forward synchronous critical speeds of the rotor alone (where a forward whirl line of
//! the Campbell diagram crosses the 1× line): a scan of the speeds and Brent's method on each
//! sign change.

use rayon::prelude::*;

use crate::error::{AbbError, Result};
use crate::model::Model;

use super::{
    CRITICAL_RTOL, CRITICAL_SCAN_MAX, CRITICAL_SCAN_POINTS, CRITICAL_SCAN_REL, CRITICAL_SCAN_SPAN,
    Mode, Setup, Whirl, check_speed, modes_at, modes_at_with, setup, track, tracked,
};

/// The range `[lo, hi]` of a critical-speed search: 0 ≤ lo < hi, finite.
fn check_range(lo: f64, hi: f64) -> Result<()> {
    check_speed("lo", lo)?;
    if !(hi.is_finite() && hi > lo) {
        return Err(AbbError::option(
            "hi",
            hi,
            format!("must be finite and greater than lo = {lo}"),
        ));
    }
    Ok(())
}

/// The synchronous critical speeds of every mode line (any whirl) on the scan `speeds`, with
/// the whirl of the mode at each: the roots of `g_k(ω) = f_(k)(ω) − ω` for the k-th smallest
/// frequency `f_(k)` (an order statistic of continuous lines is continuous, and some line
/// crosses 1× exactly where some `g_k` does), by Brent's method on each sign change. For the
/// anisotropic rotor, whose imbalance excites forward and backward whirl alike.
fn critical_any(st: &Setup, speeds: &[f64]) -> Result<Vec<(f64, Whirl)>> {
    let freqs =
        |w: f64| -> Result<Vec<f64>> { Ok(modes_at(st, w)?.iter().map(|m| m.frequency).collect()) };
    let solved: Vec<Result<Vec<f64>>> = speeds.par_iter().map(|&w| freqs(w)).collect();
    let mut table = Vec::with_capacity(speeds.len());
    for s in solved {
        table.push(s?);
    }
    let mut roots = Vec::new();
    for i in 1..speeds.len() {
        let (wa, wb) = (speeds[i - 1], speeds[i]);
        let (fa, fb) = (&table[i - 1], &table[i]);
        for k in 0..fa.len().min(fb.len()) {
            let (ga, gb) = (fa[k] - wa, fb[k] - wb);
            let root = if gb == 0.0 {
                wb
            } else if ga == 0.0 && i == 1 {
                wa
            } else if ga != 0.0 && ga.signum() != gb.signum() {
                let g = |x: f64| -> Result<f64> {
                    let f = freqs(x)?;
                    Ok(f.get(k).copied().unwrap_or(f64::NAN) - x)
                };
                brent(g, wa, wb, ga, gb, CRITICAL_RTOL * wb, 200)?
            } else {
                continue;
            };
            let whirl = modes_at(st, root)?
                .iter()
                .min_by(|a, b| {
                    (a.frequency - root)
                        .abs()
                        .total_cmp(&(b.frequency - root).abs())
                })
                .map_or(Whirl::Mixed, |m| m.whirl);
            roots.push((root, whirl));
        }
    }
    roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    roots.dedup_by(|a, b| (a.0 - b.0).abs() <= 2.0 * CRITICAL_RTOL * a.0.abs().max(1.0));
    Ok(roots)
}

/// The synchronous critical speeds of the rotor alone in `[lo, hi]` (rad/s) with the whirl of
/// the mode that crosses the 1× line at each, ascending. For isotropic supports the forward
/// critical speeds of [`critical_speeds`] (whirl `Forward`); for anisotropic supports every
/// crossing of a mode line (the split criticals: the imbalance excites the backward whirl
/// between them too), each with its mode's whirl there.
///
/// # Errors
/// As [`critical_speeds`].
pub fn critical_speeds_whirl(model: &Model, lo: f64, hi: f64) -> Result<Vec<(f64, Whirl)>> {
    if !model.rotor().is_anisotropic() {
        return Ok(critical_speeds(model, lo, hi)?
            .into_iter()
            .map(|w| (w, Whirl::Forward))
            .collect());
    }
    check_range(lo, hi)?;
    let st = setup(model, false)?;
    let speeds = critical_scan(lo, hi, model.scales().omega0)?;
    critical_any(&st, &speeds)
}

/// The per-direction approximation of the critical speeds that the literature prints for
/// anisotropic supports (e.g. Rodrigues et al., ENOC 2008: `√(k_x/M)` per direction): the
/// forward critical speeds of the isotropic rotor with the x-direction supports in both
/// directions, and those of the one with the y-direction supports, each **undamped** (damping
/// left out, as in the formula) and with the rotor's gyroscopic terms. Not the rotor's
/// critical speeds: [`critical_speeds`] gives those (exact for the rotor without balls); this
/// is for comparison with published values. Returns (x-direction, y-direction) lists.
///
/// # Errors
/// [`AbbError::InvalidOption`] for isotropic supports (the two lists would be the rotor's own)
/// or a rotor whose coordinates are not all in pairs; as [`critical_speeds`].
pub fn critical_speeds_per_direction(
    model: &Model,
    lo: f64,
    hi: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let r = model.rotor();
    if !r.is_anisotropic() {
        return Err(AbbError::option(
            "supports",
            "isotropic",
            "the per-direction approximation is for anisotropic supports (for isotropic ones \
             it is critical_speeds)",
        ));
    }
    let nr = r.ndof();
    // the stationary K = K_c + K_a, read per direction
    let k: Vec<f64> = r
        .stiffness
        .iter()
        .zip(r.stiffness_aniso.iter().chain(std::iter::repeat(&0.0)))
        .map(|(a, b)| a + b)
        .collect();
    // each pair as (x-plane coordinate, y-plane coordinate, sign of the y one): a translation
    // (u, v) is (u, v, +1); a tilt (a, b) is (b, a, −1), the x–z plane holding x and the
    // rotation about y (b), the y–z plane y and −a (the rotation about x)
    let planes: Vec<(usize, usize, f64)> = r
        .nodes
        .iter()
        .flat_map(|n| {
            std::iter::once((n.translation[0], n.translation[1], 1.0))
                .chain(n.tilt.map(|[a, b]| (b, a, -1.0)))
        })
        .collect();
    let direction = |which: usize| -> Result<Vec<f64>> {
        let mut iso = r.clone();
        let mut kd = vec![0.0; nr * nr];
        for &(xi, yi, si) in &planes {
            for &(xj, yj, sj) in &planes {
                // the chosen plane's block, in plane coordinates, copied to both planes
                let v = if which == 0 {
                    k[xi * nr + xj]
                } else {
                    si * sj * k[yi * nr + yj]
                };
                kd[xi * nr + xj] = v;
                kd[yi * nr + yj] = si * sj * v;
            }
        }
        iso.stiffness = kd;
        iso.stiffness_aniso = vec![];
        iso.damping_aniso = vec![];
        iso.damping_stationary = vec![0.0; nr * nr];
        iso.damping = vec![0.0; nr * nr];
        iso.stiffness_omega = vec![0.0; nr * nr];
        let m = Model::from_parts(
            iso,
            vec![],
            crate::model::Imbalance::none(nr),
            model.omega(),
        )?;
        critical_speeds(&m, lo, hi)
    };
    Ok((direction(0)?, direction(1)?))
}

/// Brent's method (Brent 1973, *Algorithms for Minimization without Derivatives*, ch. 4; as in
/// Press et al. §9.3) for a root of `f` in `[a, b]` with `f(a)·f(b) < 0`, to `|bracket| ≤ xtol`,
/// at most `max_iter` iterations.
fn brent(
    mut f: impl FnMut(f64) -> Result<f64>,
    a0: f64,
    b0: f64,
    fa0: f64,
    fb0: f64,
    xtol: f64,
    max_iter: usize,
) -> Result<f64> {
    let (mut a, mut b, mut fa, mut fb) = (a0, b0, fa0, fb0);
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..max_iter {
        if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Err(AbbError::Convergence {
        t: b,
        h: (c - b).abs(),
        iterations: max_iter,
        residual: fb.abs(),
        reason: "critical speed: Brent iteration cap reached".into(),
    })
}

/// The speeds at which [`critical_speeds`] scans `[lo, hi]` (rad/s) for `omega0` (rad/s): see
/// [`CRITICAL_SCAN_SPAN`].
fn critical_scan(lo: f64, hi: f64, omega0: f64) -> Result<Vec<f64>> {
    let n = CRITICAL_SCAN_POINTS;
    let h_lin = (hi - lo) / (n - 1) as f64;
    let h_floor = CRITICAL_SCAN_SPAN * omega0 / (n - 1) as f64;
    if h_lin.is_nan() || h_floor.is_nan() || h_lin <= h_floor {
        // a range of up to 5 omega0 (or a degenerate omega0): the equally spaced scan
        return Ok((0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect());
    }
    let mut speeds = vec![lo];
    let mut w = lo;
    while w < hi {
        let h = h_lin.min(h_floor.max(CRITICAL_SCAN_REL * w));
        w = (w + h).min(hi);
        speeds.push(w);
        if speeds.len() > CRITICAL_SCAN_MAX {
            return Err(AbbError::option(
                "hi",
                hi,
                format!(
                    "a scan from {:e} to {:e} omega0 (omega0 = {omega0} rad/s) would take more \
                     than {CRITICAL_SCAN_MAX} speeds at 1 % steps; give a narrower range",
                    lo / omega0,
                    hi / omega0
                ),
            ));
        }
    }
    Ok(speeds)
}

/// Forward synchronous critical speeds of the rotor alone in `[lo, hi]` (rad/s), ascending: the
/// speeds where a forward whirl line crosses the 1× line, `frequency(ω) = ω`.
///
/// The range is scanned at [`CRITICAL_SCAN_POINTS`] equally spaced speeds with mode tracking
/// (a range wider than [`CRITICAL_SCAN_SPAN`] ω0 at steps that grow geometrically above it);
/// every sign change of `g(ω) = frequency − ω` along a forward line is solved by Brent's method
/// on `g`, the line followed by MAC against the bracket's left end, to a bracket of
/// [`CRITICAL_RTOL`] · ω. Crossings closer together than the scan spacing can be missed; a
/// tangency (touching the 1× line without crossing) is not reported.
///
/// # Errors
/// [`AbbError::InvalidOption`] unless 0 ≤ lo < hi (finite), or for a range that would take
/// more than [`CRITICAL_SCAN_MAX`] speeds to scan; errors of [`super::campbell`].
pub fn critical_speeds(model: &Model, lo: f64, hi: f64) -> Result<Vec<f64>> {
    check_range(lo, hi)?;
    let st = setup(model, false)?;
    let speeds = critical_scan(lo, hi, model.scales().omega0)?;
    if let Setup::RotorAniso { .. } = &st {
        return Ok(critical_any(&st, &speeds)?
            .into_iter()
            .map(|c| c.0)
            .collect());
    }
    let mut roots: Vec<f64> = Vec::new();
    let mut prev = modes_at(&st, speeds[0])?;
    let mut prev_ids: Vec<usize> = (0..prev.len()).collect();
    let mut next_id = prev.len();
    if prev
        .iter()
        .any(|m| m.whirl == Whirl::Forward && m.frequency == speeds[0])
    {
        roots.push(speeds[0]);
    }
    // the scan's eigen-solves (forward shapes only) in parallel, a batch at a time; the
    // tracking and the root solves below in speed order
    let batch = rayon::current_num_threads().clamp(1, 256);
    let mut ahead: std::collections::VecDeque<Result<Vec<Mode>>> = Default::default();
    let mut next = 1usize;
    for w in speeds.windows(2) {
        let (wa, wb) = (w[0], w[1]);
        if ahead.is_empty() {
            let end = (next + batch).min(speeds.len());
            ahead.extend(
                speeds[next..end]
                    .par_iter()
                    .map(|&x| modes_at_with(&st, x, false))
                    .collect::<Vec<_>>(),
            );
            next = end;
        }
        let Some(solved) = ahead.pop_front() else {
            return Err(AbbError::option(
                "critical speed",
                wb,
                "the scan's batch of eigen-solves ended early (a bug: please report it)",
            ));
        };
        // Only the forward lines matter here. Where neither speed has a mode of undetermined
        // whirl (zero frequency), forward modes can only continue forward lines (track::assign
        // never pairs opposite whirls), so the backward modes are left out of the tracking and
        // their shapes are not computed: the forward lines' assignment is the one of the full
        // tracking. Otherwise both speeds are tracked with every shape.
        let mut cur = solved?;
        let mixed = |m: &[Mode]| m.iter().any(|m| m.whirl == Whirl::Mixed);
        let ids = if mixed(&prev) || mixed(&cur) {
            if prev.iter().any(|m| m.shape.is_empty()) {
                prev = modes_at(&st, wa)?;
            }
            if cur.iter().any(|m| m.shape.is_empty()) {
                cur = modes_at(&st, wb)?;
            }
            track::assign(&tracked(&prev), &prev_ids, &tracked(&cur), &mut next_id)
        } else {
            let fwd = |m: &[Mode]| -> Vec<usize> {
                (0..m.len())
                    .filter(|&j| m[j].whirl == Whirl::Forward)
                    .collect()
            };
            let (pf, cf) = (fwd(&prev), fwd(&cur));
            let pick = |m: &[Mode], at: &[usize]| -> Vec<Mode> {
                at.iter().map(|&j| m[j].clone()).collect()
            };
            let (pm, cm) = (pick(&prev, &pf), pick(&cur, &cf));
            let pids: Vec<usize> = pf.iter().map(|&j| prev_ids[j]).collect();
            let sub = track::assign(&tracked(&pm), &pids, &tracked(&cm), &mut next_id);
            // backward modes: lines of their own (never compared with forward ones below)
            let mut ids = vec![usize::MAX; cur.len()];
            for (k, &j) in cf.iter().enumerate() {
                ids[j] = sub[k];
            }
            for id in ids.iter_mut().filter(|id| **id == usize::MAX) {
                *id = next_id;
                next_id += 1;
            }
            ids
        };
        for (j, mb) in cur.iter().enumerate() {
            if mb.whirl != Whirl::Forward {
                continue;
            }
            let Some(ia) = prev_ids.iter().position(|&id| id == ids[j]) else {
                continue;
            };
            let ma = &prev[ia];
            if ma.whirl != Whirl::Forward {
                continue;
            }
            let (ga, gb) = (ma.frequency - wa, mb.frequency - wb);
            if gb == 0.0 {
                roots.push(wb);
                continue;
            }
            if ga == 0.0 || ga.signum() == gb.signum() {
                continue;
            }
            let shape = ma.shape.clone();
            let g = |x: f64| -> Result<f64> {
                let ms = modes_at_with(&st, x, false)?;
                let best = ms
                    .iter()
                    .filter(|m| m.whirl == Whirl::Forward)
                    .map(|m| (track::mac(&shape, &m.shape), m.frequency))
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                match best {
                    Some((_, f)) => Ok(f - x),
                    None => Err(AbbError::option(
                        "critical speed",
                        x,
                        "lost the forward line",
                    )),
                }
            };
            roots.push(brent(g, wa, wb, ga, gb, CRITICAL_RTOL * wb, 200)?);
        }
        prev = cur;
        prev_ids = ids;
    }
    roots.sort_by(f64::total_cmp);
    roots.dedup_by(|a, b| (*a - *b).abs() <= 2.0 * CRITICAL_RTOL * a.abs().max(1.0));
    Ok(roots)
}

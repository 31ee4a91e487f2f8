//! The stick set of a two-ball race: over a grid of its ball-angle plane (φ_a, φ_b), the
//! friction coefficient each configuration needs to stay at rest ([`super::Held::ratio`], the
//! worst over every ball of the model), the residual whirl of the race's centre and the
//! residual imbalance at its node. For a static coefficient μ_s the stick set is the cells with
//! `ratio ≤ μ_s`; one grid answers every μ_s. The dead band around a balanced state is the
//! connected component of the stick set that holds it ([`label_components`]: 4-neighbour,
//! periodic in both angles).
//!
//! Grid: the whole torus `angles[j] = −π + 2π j / n`, j = 0 … n−1 (periodic), or a window
//! `[lo, hi]` per ball with n points each, ends included (to resolve a small dead band); cell
//! `(i, j)` (row-major, `i·n + j`) has the race's first ball at `angles_a[j]` and its second at
//! `angles_b[i]`. The balls of the other races
//! are held at their balanced angles (the model's balanced state, which must then exist).
//! Each cell is one held-state solve (simplified Newton from the neighbouring cell with one
//! kept LU of the rotor rows), O(d²) per cell for d coordinates.

use std::f64::consts::PI;

use super::HeldSolver;
use crate::error::{AbbError, Result};
use crate::model::Model;

/// Largest grid size n of [`stick_grid`] (n² cells, three f64 per cell: 100 MB at the cap).
pub const MAX_STICK_GRID: usize = 2048;

/// The stick grid of one two-ball race (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StickGrid {
    /// The race (index into the model's races).
    pub race: usize,
    /// Spin speed, rad/s.
    pub omega: f64,
    /// The first ball's grid angles, rad (n entries), spinning frame.
    pub angles_a: Vec<f64>,
    /// The second ball's grid angles, rad (n entries).
    pub angles_b: Vec<f64>,
    /// The grid is the whole torus (periodic in both angles), not a window.
    pub periodic: bool,
    /// n × n, row-major (second ball by row, first by column): the smallest static friction
    /// coefficient that holds every ball of the model at rest in that configuration.
    pub ratio: Vec<f64>,
    /// n × n: distance of the race's centre from the axis, m (the residual whirl there).
    pub whirl: Vec<f64>,
    /// n × n: the residual imbalance at the race's node, kg·m: `|f2_(u,v) + m R Σ e^{iφ}|`, the
    /// static imbalance of that node's translation rows plus the race's balls (for a balancer in
    /// the plane of the imbalance, the residual imbalance of the rotor).
    pub imbalance: Vec<f64>,
}

/// Where the two balls of race `race` sit: their first index in the ball angles (`at`) and in
/// q (`q_at`), the race's slot among the races with balls, and a vector of every ball angle
/// with the other races' balls at their balanced angles (the race's own two free).
pub(crate) struct RacePlane {
    pub(crate) at: usize,
    pub(crate) q_at: usize,
    pub(crate) slot: usize,
    pub(crate) phi: Vec<f64>,
}

impl RacePlane {
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `race` when it is out of range or has not exactly two
    /// balls; the balanced state's error where other races have balls and it does not exist.
    pub(crate) fn of(model: &Model, race: usize) -> Result<RacePlane> {
        let races = model.races();
        if race >= races.len() {
            return Err(AbbError::option(
                "race",
                race,
                format!("the model has {} race(s)", races.len()),
            ));
        }
        if races[race].n_balls != 2 {
            return Err(AbbError::option(
                "race",
                race,
                format!(
                    "the stick set is over the ball-angle plane of a two-ball race; race {race} \
                     has {} ball(s)",
                    races[race].n_balls
                ),
            ));
        }
        let nr = model.rotor_ndof();
        let q_at = model.first_ball(race).unwrap_or(nr);
        let phi = if model.n_balls() > 2 {
            model.balance()?.phi
        } else {
            vec![0.0; 2]
        };
        Ok(RacePlane {
            at: q_at - nr,
            q_at,
            slot: races[..race].iter().filter(|r| r.n_balls > 0).count(),
            phi,
        })
    }

    /// The ball angles with the race's two at `a`.
    pub(crate) fn set(&mut self, a: [f64; 2]) -> &[f64] {
        self.phi[self.at] = a[0];
        self.phi[self.at + 1] = a[1];
        &self.phi
    }
}

/// [`stick_grid_with_cancel`] without a cancel hook.
///
/// # Errors
/// As [`stick_grid_with_cancel`].
pub fn stick_grid(model: &Model, race: usize, n: usize) -> Result<StickGrid> {
    stick_grid_with_cancel(model, race, n, None, &mut || false)
}

/// A window of the ball-angle plane: `[[lo_a, hi_a], [lo_b, hi_b]]`, rad, for the race's first
/// and second ball.
pub type Window = [[f64; 2]; 2];

/// The stick grid of race `race` of `model` at its spin speed on an `n × n` grid over the whole
/// torus (`window = None`) or over `window` (module docs); `cancel` is called before every row.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `race` out of range or a race without exactly two balls, `n`
/// outside 4 … [`MAX_STICK_GRID`], a window whose ends are not finite or not increasing (or
/// wider than 2π), ω ≤ 0, or a speed where the held whirl is singular; the
/// balanced state's error where other races have balls and it does not exist;
/// [`AbbError::Convergence`] if a cell's held state does not converge; [`AbbError::Cancelled`].
pub fn stick_grid_with_cancel(
    model: &Model,
    race: usize,
    n: usize,
    window: Option<Window>,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<StickGrid> {
    let mut plane = RacePlane::of(model, race)?;
    if !(4..=MAX_STICK_GRID).contains(&n) {
        return Err(AbbError::option(
            "n",
            n,
            format!("must be 4 to {MAX_STICK_GRID} grid angles per ball"),
        ));
    }
    if let Some(w) = window {
        for (k, [lo, hi]) in w.iter().enumerate() {
            let ok = lo.is_finite() && hi.is_finite() && lo < hi && hi - lo <= 2.0 * PI;
            if !ok {
                return Err(AbbError::option(
                    format!("window[{k}]"),
                    format!("({lo}, {hi})"),
                    "must be finite with lo < hi and hi - lo <= 2 pi (rad)",
                ));
            }
        }
    }
    let mut solver = HeldSolver::new(model)?;
    let line = |k: usize| -> Vec<f64> {
        match window {
            None => (0..n)
                .map(|j| -PI + 2.0 * PI * j as f64 / n as f64)
                .collect(),
            Some(w) => {
                let [lo, hi] = w[k];
                (0..n)
                    .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
                    .collect()
            }
        }
    };
    let (angles_a, angles_b) = (line(0), line(1));
    let cells = n * n;
    let mut out = StickGrid {
        race,
        omega: model.omega(),
        angles_a: angles_a.clone(),
        angles_b: angles_b.clone(),
        periodic: window.is_none(),
        ratio: vec![0.0; cells],
        whirl: vec![0.0; cells],
        imbalance: vec![0.0; cells],
    };
    for i in 0..n {
        if cancel() {
            return Err(AbbError::Cancelled);
        }
        // serpentine order: every cell starts from a neighbour's whirl
        let cols: Box<dyn Iterator<Item = usize>> = if i % 2 == 0 {
            Box::new(0..n)
        } else {
            Box::new((0..n).rev())
        };
        for j in cols {
            solver.solve(plane.set([angles_a[j], angles_b[i]]))?;
            let (r, w, u) = solver.summary(plane.slot);
            let at = i * n + j;
            out.ratio[at] = r;
            out.whirl[at] = w;
            out.imbalance[at] = u;
        }
    }
    Ok(out)
}

/// Connected components of `mask` (n × n, row-major) with 4-neighbours, periodic in both
/// directions where `periodic` (a grid over the whole torus of two angles): `-1` outside the
/// mask, else the component's label 0, 1, … in the order of the first cell met row by row.
pub fn label_components(mask: &[bool], n: usize, periodic: bool) -> Vec<i32> {
    let mut label = vec![-1i32; mask.len()];
    if mask.len() != n * n {
        return label;
    }
    let mut next = 0i32;
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || label[start] >= 0 {
            continue;
        }
        label[start] = next;
        stack.push(start);
        while let Some(c) = stack.pop() {
            let (i, j) = (c / n, c % n);
            let edge = [i == 0, i + 1 == n, j == 0, j + 1 == n];
            let nb = [
                ((i + n - 1) % n) * n + j,
                ((i + 1) % n) * n + j,
                i * n + (j + n - 1) % n,
                i * n + (j + 1) % n,
            ];
            for (x, at_edge) in nb.into_iter().zip(edge) {
                if (periodic || !at_edge) && mask[x] && label[x] < 0 {
                    label[x] = next;
                    stack.push(x);
                }
            }
        }
        next += 1;
    }
    label
}

/// A corner of the dead band about the balanced state of a two-ball race: both balls exactly
/// at their friction limit, `τ_a = s_a μ_s N_a R` and `τ_b = s_b μ_s N_b R` (signs `s = ±1`).
/// To first order the dead band is the rhombus these four corners span in the whirl plane, so
/// the largest residual whirl over the band is the largest at a corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Corner {
    /// The race's two ball angles, rad, spinning frame.
    pub phi: [f64; 2],
    /// The signs (s_a, s_b) of the torques at the limit.
    pub signs: [i8; 2],
    /// Distance of the race's centre from the axis there, m.
    pub whirl: f64,
    /// The residual imbalance at the race's node there, kg·m ([`StickGrid::imbalance`]).
    pub imbalance: f64,
    /// The largest friction coefficient any other ball of the model needs there (the other
    /// races' balls held at their balanced angles; 0 without them).
    pub others: f64,
}

/// Newton iterations at most per corner of [`dead_band_corners`].
pub const CORNER_MAX_ITER: usize = 50;

/// Points on the segment from the balanced state to each corner at which
/// [`dead_band_corners`] checks that the balls stick (the corner is the band's).
pub const CORNER_SEGMENT: usize = 32;

/// The four corners of the dead band of race `race` (two balls) about the model's balanced
/// state for the static friction coefficient `mu` (> 0): each by Newton's method on the two
/// limit equations (central-difference Jacobian, step 1e-7 rad scaled to the band) from the
/// first-order rhombus, to `|τ/(N R) − s μ| ≤ 1e-10 μ`, then checked to be the band's (the
/// race's balls stick at [`CORNER_SEGMENT`] points of the segment from the balanced state to
/// it, within 1e-6 μ). Exact for the held-state model (module
/// docs of [`super`]), unlike a grid, whose cells miss the sharp corners by a cell's width.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `mu` not in (0, 1], `race` out of range or without exactly
/// two balls, a collinear balanced state (the band is not bounded to first order); the errors of
/// the balanced state and of the held state; [`AbbError::Convergence`] if a corner does not
/// converge or is not joined to the balanced state (a band too wide for the first-order guess:
/// the band is then not small, see a grid instead).
pub fn dead_band_corners(model: &Model, race: usize, mu: f64) -> Result<Vec<Corner>> {
    if !(mu.is_finite() && mu > 0.0 && mu <= 1.0) {
        return Err(AbbError::option(
            "mu_static",
            mu,
            "must be in (0, 1] (rolling-resistance lever arm / ball radius)",
        ));
    }
    let mut plane = RacePlane::of(model, race)?;
    let (first, slot) = (plane.q_at, plane.slot);
    let bal = model.balance()?;
    let star = [bal.phi[plane.at], bal.phi[plane.at + 1]];
    plane.phi = bal.phi.clone();
    let mut solver = HeldSolver::new(model)?;
    let mut eval = |solver: &mut HeldSolver, a: [f64; 2]| -> Result<[f64; 2]> {
        solver.solve(plane.set(a))?;
        Ok([
            solver.signed_ratio(slot, first),
            solver.signed_ratio(slot, first + 1),
        ])
    };
    let jac = |solver: &mut HeldSolver,
               eval: &mut dyn FnMut(&mut HeldSolver, [f64; 2]) -> Result<[f64; 2]>,
               a: [f64; 2],
               h: f64|
     -> Result<[[f64; 2]; 2]> {
        let mut j = [[0.0; 2]; 2];
        for c in 0..2 {
            let (mut ap, mut am) = (a, a);
            ap[c] += h;
            am[c] -= h;
            let (fp, fm) = (eval(solver, ap)?, eval(solver, am)?);
            for r in 0..2 {
                j[r][c] = (fp[r] - fm[r]) / (2.0 * h);
            }
        }
        Ok(j)
    };
    let solve2 = |j: [[f64; 2]; 2], b: [f64; 2]| -> Option<[f64; 2]> {
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let size = j.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        if !det.is_finite() || det.abs() <= 1e-12 * size * size {
            return None;
        }
        Some([
            (b[0] * j[1][1] - b[1] * j[0][1]) / det,
            (j[0][0] * b[1] - j[1][0] * b[0]) / det,
        ])
    };
    let j0 = jac(&mut solver, &mut eval, star, 1e-7)?;
    let mut out = Vec::with_capacity(4);
    for signs in [[1i8, 1i8], [1, -1], [-1, 1], [-1, -1]] {
        let target = [f64::from(signs[0]) * mu, f64::from(signs[1]) * mu];
        let Some(d) = solve2(j0, target) else {
            return Err(AbbError::option(
                "race",
                race,
                "the balanced state's balls are collinear: the dead band is not bounded to first \
                 order (use a stick grid)",
            ));
        };
        let mut a = [star[0] + d[0], star[1] + d[1]];
        let width = d[0].abs().max(d[1].abs()).max(1e-300);
        let turn = (star[0] - star[1]).rem_euclid(2.0 * PI);
        let apart = turn.min(2.0 * PI - turn).to_degrees();
        let why = format!(
            "the band is not small here (the balanced balls are {apart:.1} deg apart; the \
             first-order corner lies {width:.3e} rad from the balanced state): use a stick grid"
        );
        let mut done = false;
        let mut last = f64::INFINITY;
        for _ in 0..CORNER_MAX_ITER {
            let f = eval(&mut solver, a)?;
            let g = [f[0] - target[0], f[1] - target[1]];
            last = g[0].abs().max(g[1].abs());
            if last <= 1e-10 * mu {
                done = true;
                break;
            }
            let j = jac(&mut solver, &mut eval, a, 1e-7 * width.min(1.0))?;
            let Some(step) = solve2(j, g) else { break };
            a = [a[0] - step[0], a[1] - step[1]];
        }
        if !done {
            return Err(AbbError::Convergence {
                t: f64::NAN,
                h: f64::NAN,
                iterations: CORNER_MAX_ITER,
                residual: last,
                reason: format!(
                    "a corner of the dead band (signs {signs:?}) did not converge for mu_static = \
                     {mu}: {why}"
                ),
            });
        }
        // the corner must be the band's: the segment from the balanced state to it sticks
        // (the first-order rhombus is convex); Newton can land on a limit point elsewhere once
        // the band is not small
        for s in 1..CORNER_SEGMENT {
            let t = s as f64 / CORNER_SEGMENT as f64;
            let f = eval(
                &mut solver,
                [
                    star[0] + t * (a[0] - star[0]),
                    star[1] + t * (a[1] - star[1]),
                ],
            )?;
            if f[0].abs().max(f[1].abs()) > mu * (1.0 + 1e-6) {
                return Err(AbbError::Convergence {
                    t: f64::NAN,
                    h: f64::NAN,
                    iterations: CORNER_MAX_ITER,
                    residual: f[0].abs().max(f[1].abs()) / mu - 1.0,
                    reason: format!(
                        "the corner of the dead band with signs {signs:?} found for mu_static = \
                         {mu} is not joined to the balanced state by sticking configurations: \
                         {why}"
                    ),
                });
            }
        }
        eval(&mut solver, a)?;
        let (_, whirl, imbalance) = solver.summary(slot);
        let mut others: f64 = 0.0;
        solver.for_balls(|i, _, _, r| {
            if i != first && i != first + 1 {
                others = others.max(r);
            }
        });
        out.push(Corner {
            phi: a,
            signs,
            whirl,
            imbalance,
            others,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Param, Params, RotorKind};

    #[test]
    fn analytic_components_wrap_around_both_angles() {
        // a 4 x 4 mask whose corners touch only through the periodic edges
        let mut m = vec![false; 16];
        for c in [0, 3, 12, 15, 6] {
            m[c] = true;
        }
        let l = label_components(&m, 4, true);
        assert_eq!(l[0], l[3]);
        assert_eq!(l[0], l[12]);
        assert_eq!(l[0], l[15]);
        assert_ne!(l[6], l[0]);
        assert_eq!(l.iter().filter(|v| **v < 0).count(), 11);
        // a window does not wrap: five separate cells
        let w = label_components(&m, 4, false);
        assert_eq!(w.iter().cloned().max(), Some(4));
    }

    #[test]
    fn hostile_race_and_grid_are_refused_by_name() {
        let model = Model::new(&Params::paper());
        let e = stick_grid(&model, 1, 16).unwrap_err().to_string();
        assert!(e.contains("`race`"), "{e}");
        let e = stick_grid(&model, 0, 3).unwrap_err().to_string();
        assert!(e.contains("`n`"), "{e}");
        let three = Model::new(&Params::paper().with(Param::NBalls, 3.0).unwrap());
        let e = stick_grid(&three, 0, 16).unwrap_err().to_string();
        assert!(e.contains("3 ball"), "{e}");
        let mut calls = 0;
        let e =
            stick_grid_with_cancel(&model, 0, 16, Some([[0.0, 1.0], [1.0, 1.0]]), &mut || false)
                .unwrap_err()
                .to_string();
        assert!(e.contains("`window[1]`"), "{e}");
        let e = stick_grid_with_cancel(&model, 0, 16, None, &mut || {
            calls += 1;
            calls > 2
        });
        assert_eq!(e.unwrap_err(), AbbError::Cancelled);
    }

    /// Every cell of the grid is the held state of its configuration.
    #[test]
    fn cross_method_grid_cells_equal_single_held_states() {
        let p = Params::paper()
            .with_rotor(RotorKind::Jeffcott)
            .with(Param::OmegaRatio, 2.0)
            .unwrap();
        let model = Model::new(&p);
        let g = stick_grid(&model, 0, 12).unwrap();
        for &(i, j) in &[(0usize, 0usize), (3, 7), (11, 5), (6, 6)] {
            let h = super::super::held(&model, &[g.angles_a[j], g.angles_b[i]]).unwrap();
            let at = i * 12 + j;
            let worst = h.ratio.iter().cloned().fold(0.0, f64::max);
            assert!(
                (g.ratio[at] - worst).abs() <= 1e-9 * worst.max(1e-300),
                "{at}"
            );
            assert!((g.whirl[at] - h.whirl[0]).abs() <= 1e-12 * h.whirl[0].max(1e-300));
        }
    }
}

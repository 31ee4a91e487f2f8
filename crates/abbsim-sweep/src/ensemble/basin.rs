//! Basins of attraction: an ensemble over a grid of two initial coordinates ([`StartCoord`]) around
//! a base start ([`BasinSpec`], [`basin`]).

use abbsim_core::{AbbError, Params, Result};

use super::options::EnsembleOptions;
use super::run::{Ensemble, run, run_model};

/// An initial coordinate that a basin map sets (see [`StartCoord::parse`] for the names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StartCoord {
    /// Entry `i` of q (`x`, `y`, `alpha`, `beta`, `phi_1` … by name), m or rad.
    Q(usize),
    /// Entry `i` of q̇ (names with `_dot`), m/s or rad/s.
    Qdot(usize),
    /// The centroid's radius r = |(x, y)|, m (`r0` or `r`); ψ and the polar rates are kept.
    R,
    /// The angle ψ with x = r cos ψ, y = −r sin ψ, rad (`psi0` or `psi`).
    Psi,
    /// ṙ, m/s (`r_dot`).
    RDot,
    /// ψ̇, rad/s (`psi_dot`).
    PsiDot,
}

impl StartCoord {
    /// Parse a coordinate name for parameters `p`: `x`, `y`, `alpha`, `beta` (rotors that
    /// have them), `phi_1` … `phi_n`, each with a `_dot` suffix for its rate (`x_dot`,
    /// `phi_2_dot`); polar `r0`/`r`, `psi0`/`psi`, `r_dot`, `psi_dot`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `coordinate` for an unknown name.
    pub fn parse(name: &str, p: &Params) -> Result<Self> {
        let d = p.ndof();
        let n = p.n_balls();
        let b0 = d - n;
        let (base, rate) = match name.strip_suffix("_dot") {
            Some(b) => (b, true),
            None => (name, false),
        };
        let idx = match base {
            "x" => Some(0),
            "y" => Some(1),
            "alpha" if b0 >= 4 => Some(2),
            "beta" if b0 >= 4 => Some(3),
            _ => base
                .strip_prefix("phi_")
                .and_then(|s| s.parse::<usize>().ok())
                .filter(|&i| (1..=n).contains(&i))
                .map(|i| b0 + i - 1),
        };
        match (idx, base, rate) {
            (Some(i), _, false) => Ok(StartCoord::Q(i)),
            (Some(i), _, true) => Ok(StartCoord::Qdot(i)),
            (None, "r0" | "r", false) => Ok(StartCoord::R),
            (None, "psi0" | "psi", false) => Ok(StartCoord::Psi),
            (None, "r", true) => Ok(StartCoord::RDot),
            (None, "psi", true) => Ok(StartCoord::PsiDot),
            _ => Err(AbbError::option(
                "coordinate",
                format!("{name:?}"),
                format!(
                    "must be x, y{}, phi_1 .. phi_{n} (each also with _dot), r0, psi0, r_dot or psi_dot",
                    if b0 >= 4 { ", alpha, beta" } else { "" }
                ),
            )),
        }
    }

    /// The name of this coordinate for parameters `p`, as [`StartCoord::parse`] reads it
    /// (`phi_1`, `x_dot`, `r0`, ...): what error messages call it.
    pub fn name(self, p: &Params) -> String {
        let b0 = p.ndof() - p.n_balls();
        let q = |i: usize| -> String {
            match i {
                0 => "x".into(),
                1 => "y".into(),
                2 if b0 >= 4 => "alpha".into(),
                3 if b0 >= 4 => "beta".into(),
                _ if i >= b0 => format!("phi_{}", i - b0 + 1),
                _ => format!("q{i}"),
            }
        };
        match self {
            StartCoord::Q(i) => q(i),
            StartCoord::Qdot(i) => format!("{}_dot", q(i)),
            StartCoord::R => "r0".into(),
            StartCoord::Psi => "psi0".into(),
            StartCoord::RDot => "r_dot".into(),
            StartCoord::PsiDot => "psi_dot".into(),
        }
    }

    fn is_polar(self) -> bool {
        matches!(
            self,
            StartCoord::R | StartCoord::Psi | StartCoord::RDot | StartCoord::PsiDot
        )
    }

    /// Set this coordinate to `v` in the state `y = (q, q̇)` of `ndof` degrees of freedom.
    pub fn apply(self, y: &mut [f64], ndof: usize, v: f64) {
        match self {
            StartCoord::Q(i) => y[i] = v,
            StartCoord::Qdot(i) => y[ndof + i] = v,
            _ => {
                // polar (r, ψ, ṙ, ψ̇) of (x, y, ẋ, ẏ), as abbsim_core::eom::PolarState
                let (x, yy, xd, yd) = (y[0], y[1], y[ndof], y[ndof + 1]);
                let r = x.hypot(yy);
                let (mut r, mut psi, mut r_dot, mut psi_dot) = if r > 0.0 {
                    (
                        r,
                        (-yy).atan2(x),
                        (x * xd + yy * yd) / r,
                        (yy * xd - x * yd) / (r * r),
                    )
                } else {
                    (0.0, 0.0, xd.hypot(yd), 0.0)
                };
                match self {
                    StartCoord::R => r = v,
                    StartCoord::Psi => psi = v,
                    StartCoord::RDot => r_dot = v,
                    _ => psi_dot = v,
                }
                let (s, c) = psi.sin_cos();
                y[0] = r * c;
                y[1] = -r * s;
                y[ndof] = r_dot * c - r * psi_dot * s;
                y[ndof + 1] = -r_dot * s - r * psi_dot * c;
            }
        }
    }
}

/// A basin: the starts `base` with coordinate `y.0` set to `y.1[iy]` and then `x.0` to
/// `x.1[ix]`, member `iy · len(x) + ix` (row-major, shape `(len(y), len(x))`).
#[derive(Debug, Clone, PartialEq)]
pub struct BasinSpec {
    /// Parameters of every member.
    pub params: Params,
    /// The base start `(q, q̇)`, 2 ndof values.
    pub base: Vec<f64>,
    /// Coordinate and values along x (columns).
    pub x: (StartCoord, Vec<f64>),
    /// Coordinate and values along y (rows).
    pub y: (StartCoord, Vec<f64>),
}

impl BasinSpec {
    /// Check the spec: base length, finite values, axes strictly monotonic (increasing or
    /// decreasing, as the axes of a stability map), a radius `r0` ≥ 0, two different
    /// coordinates (a polar one may not be paired with `x` or `y` or their rates).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `y0`, `x` or `y` (and the coordinates by their names).
    pub fn validate(&self) -> Result<()> {
        let p = self.params;
        check_grid(p.ndof(), &self.base, &self.x, &self.y, &|c| c.name(&p))
    }

    /// Number of members len(x) · len(y).
    pub fn len(&self) -> usize {
        self.x.1.len() * self.y.1.len()
    }

    /// `true` for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The start of member `i` (row-major).
    pub fn start(&self, i: usize) -> Vec<f64> {
        start_of(self.params.ndof(), &self.base, &self.x, &self.y, i)
    }
}

/// The start of member `i` (row-major) of the basin grid `x`, `y` around `base`.
fn start_of(
    d: usize,
    base: &[f64],
    x: &(StartCoord, Vec<f64>),
    y: &(StartCoord, Vec<f64>),
    i: usize,
) -> Vec<f64> {
    let nx = x.1.len();
    let mut s = base.to_vec();
    y.0.apply(&mut s, d, y.1[i / nx]);
    x.0.apply(&mut s, d, x.1[i % nx]);
    s
}

/// The checks of [`BasinSpec::validate`] for `d` degrees of freedom, the coordinates named by
/// `cname` in the messages.
fn check_grid(
    d: usize,
    base: &[f64],
    x: &(StartCoord, Vec<f64>),
    y: &(StartCoord, Vec<f64>),
    cname_of: &dyn Fn(StartCoord) -> String,
) -> Result<()> {
    if base.len() != 2 * d || base.iter().any(|v| !v.is_finite()) {
        return Err(AbbError::option(
            "y0",
            format!("{} values", base.len()),
            format!("must be 2 ndof = {} finite values", 2 * d),
        ));
    }
    for (name, (coord, vals)) in [("x", x), ("y", y)] {
        let cname = cname_of(*coord);
        if vals.is_empty() || vals.iter().any(|v| !v.is_finite()) {
            return Err(AbbError::option(
                name,
                format!("{cname:?} with {} values", vals.len()),
                "must be a non-empty list of finite values",
            ));
        }
        let up = vals.windows(2).all(|w| w[1] > w[0]);
        let down = vals.windows(2).all(|w| w[1] < w[0]);
        if !(up || down) {
            let i = vals
                .windows(2)
                .position(|w| (w[1] - w[0]) * (vals[1] - vals[0]) <= 0.0)
                .map_or(1, |i| i + 1);
            return Err(AbbError::option(
                name,
                format!(
                    "{cname:?} with values[{i}] = {} after {}",
                    vals[i],
                    vals[i - 1]
                ),
                "the values must be strictly monotonic (all increasing or all decreasing)",
            ));
        }
        if *coord == StartCoord::R
            && let Some(v) = vals.iter().find(|v| **v < 0.0)
        {
            return Err(AbbError::option(
                name,
                format!("\"r0\" with a value {v}"),
                "the radius r0 must be >= 0 m (turn the start with psi0 instead)",
            ));
        }
    }
    let (a, b) = (x.0, y.0);
    let cartesian = |c: StartCoord| matches!(c, StartCoord::Q(0 | 1) | StartCoord::Qdot(0 | 1));
    if a == b || (a.is_polar() && cartesian(b)) || (b.is_polar() && cartesian(a)) {
        let (an, bn) = (cname_of(a), cname_of(b));
        let why = if a == b {
            "the two coordinates must differ (both axes set the same one)"
        } else {
            "the polar coordinates (r0, psi0, r_dot, psi_dot) cannot be paired with x, y or \
                 their rates (both set the centroid)"
        };
        return Err(AbbError::option(
            "y",
            format!("{bn:?} with x = {an:?}"),
            why,
        ));
    }
    Ok(())
}

/// The basin ensemble over `spec`, members `range` of its row-major order (all members for
/// `0 .. spec.len()`; a sub-range is one chunk of a distributed map).
///
/// # Errors
/// As [`super::run`], plus [`BasinSpec::validate`]'s errors and an out-of-bounds `range`.
pub fn basin(
    spec: &BasinSpec,
    range: std::ops::Range<usize>,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble> {
    spec.validate()?;
    if range.start > range.end || range.end > spec.len() {
        return Err(AbbError::option(
            "range",
            format!("{}..{}", range.start, range.end),
            format!("must lie within 0..{}", spec.len()),
        ));
    }
    let p = spec.params;
    let start = range.start;
    run(
        range.len(),
        p.ndof(),
        |i| Ok((p, spec.start(start + i))),
        o,
        hook,
    )
}

/// A basin of one model (a system's, [`abbsim_core::System::model`]): the starts `base` with
/// coordinate `y.0` set to `y.1[iy]` and then `x.0` to `x.1[ix]`, member `iy · len(x) + ix`,
/// as [`BasinSpec`] for a parameter set; the coordinates are named by `cname` in messages.
#[derive(Debug, Clone)]
pub struct ModelBasin<'a> {
    /// The model of every member.
    pub model: &'a abbsim_core::Model,
    /// The base start `(q, q̇)`, 2 ndof values.
    pub base: Vec<f64>,
    /// Coordinate and values along x (columns).
    pub x: (StartCoord, Vec<f64>),
    /// Coordinate and values along y (rows).
    pub y: (StartCoord, Vec<f64>),
}

impl ModelBasin<'_> {
    /// The checks of [`BasinSpec::validate`], the coordinates named by `cname`.
    ///
    /// # Errors
    /// As [`BasinSpec::validate`].
    pub fn validate(&self, cname: &dyn Fn(StartCoord) -> String) -> Result<()> {
        check_grid(self.model.ndof(), &self.base, &self.x, &self.y, cname)
    }

    /// Number of members len(x) · len(y).
    pub fn len(&self) -> usize {
        self.x.1.len() * self.y.1.len()
    }

    /// `true` for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The start of member `i` (row-major).
    pub fn start(&self, i: usize) -> Vec<f64> {
        start_of(self.model.ndof(), &self.base, &self.x, &self.y, i)
    }

    /// The basin ensemble, members `range` of the row-major order (as [`basin`]).
    ///
    /// # Errors
    /// As [`basin`] (call [`ModelBasin::validate`] first).
    pub fn run(
        &self,
        range: std::ops::Range<usize>,
        o: &EnsembleOptions,
        hook: &mut dyn FnMut(usize, usize) -> bool,
    ) -> Result<Ensemble> {
        if range.start > range.end || range.end > self.len() {
            return Err(AbbError::option(
                "range",
                format!("{}..{}", range.start, range.end),
                format!("must lie within 0..{}", self.len()),
            ));
        }
        let start = range.start;
        run_model(self.model, range.len(), |i| self.start(start + i), o, hook)
    }
}

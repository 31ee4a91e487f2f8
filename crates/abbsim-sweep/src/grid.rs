//! Grid specification: two named parameter axes around a base [`Params`].
//!
//! An [`Axis`] is one [`Param`] (any dimensional field in SI or any ratio of the contract)
//! with a strictly monotonic list of finite values (increasing or decreasing), built linearly,
//! logarithmically or from explicit values. A [`Grid`] pairs an x axis and a y axis; cell
//! `(iy, ix)` has the parameters `base.with(y, y[iy]).with(x, x[ix])` and lives at the
//! row-major index `iy * len(x) + ix` of every map array (shape `(len(y), len(x))`).
//!
//! The command-line form of an axis is parsed by [`Axis::parse`]:
//! `NAME=LO:HI:N` (linear, N points, both ends included), `NAME=LO:HI:N:log` (logarithmic,
//! LO and HI > 0), `NAME=V1,V2,...` (explicit values) or `NAME=V` (a single point).
//!
//! ```
//! use abbsim_sweep::grid::{Axis, Scale};
//! let a = Axis::parse("omega_ratio=0:5:501").unwrap();
//! assert_eq!(a.len(), 501);
//! assert_eq!(a.values()[100], 1.0);
//! assert_eq!(a.scale(), Scale::Linear);
//! assert!(Axis::parse("omega_ratio=0:5:0").is_err());      // empty axis
//! assert!(Axis::parse("omega_ratiox=0:5:3").is_err());     // unknown name
//! ```

use abbsim_core::system::System;
use abbsim_core::{AbbError, Param, Params, Result};
use serde::Serialize;

use crate::base::{AxisKey, MapBase};

/// Largest number of cells (and of points on one axis) a grid may have: 50 million cells take
/// 450 MB for the verdict (1 byte) and abscissa (8 bytes) arrays alone. Larger grids are
/// refused up front with [`AbbError::InvalidOption`] giving the size.
pub const MAX_CELLS: usize = 50_000_000;

/// Bytes one map cell occupies in memory (verdict code + abscissa).
pub const BYTES_PER_CELL: usize = 9;

/// How the values of an axis are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced in log10 (all values > 0).
    Log,
    /// Values given explicitly.
    Explicit,
}

impl Scale {
    /// `"linear"`, `"log"` or `"explicit"`.
    pub fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
            Scale::Explicit => "explicit",
        }
    }
}

/// One axis of a grid: a key — a [`Param`] of a parameter set (the default) or a
/// [`abbsim_core::system::Quantity`] of a system — and its strictly monotonic values (units of
/// the key: SI for dimensional fields, 1 for ratios, counts and scale factors).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis<K = Param> {
    param: K,
    values: Vec<f64>,
    scale: Scale,
}

fn check_len(name: &str, n: usize) -> Result<()> {
    if n == 0 {
        return Err(AbbError::option(
            name,
            n,
            "an axis needs at least one point (the grid would be empty)",
        ));
    }
    if n > MAX_CELLS {
        return Err(AbbError::option(
            name,
            n,
            format!("an axis may have at most {MAX_CELLS} points"),
        ));
    }
    Ok(())
}

fn check_finite(name: &str, what: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(AbbError::option(
            name,
            v,
            format!("the {what} of an axis must be finite"),
        ))
    }
}

impl<K: AxisKey> Axis<K> {
    /// `n` evenly spaced values from `lo` to `hi`, both included (`lo > hi` gives a decreasing
    /// axis). `n = 1` requires `lo == hi`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] (named after the parameter) for non-finite ends, `n = 0`,
    /// `n > MAX_CELLS`, or `lo == hi` with `n > 1`.
    pub fn linear(param: K, lo: f64, hi: f64, n: usize) -> Result<Self> {
        let name = &param.key_name();
        check_finite(name, "start", lo)?;
        check_finite(name, "end", hi)?;
        check_len(name, n)?;
        let values = if n == 1 {
            if lo != hi {
                return Err(AbbError::option(
                    name,
                    format!("{lo}:{hi}:1"),
                    "a one-point axis needs start == end (write NAME=VALUE)",
                ));
            }
            vec![lo]
        } else {
            let step = (hi - lo) / (n - 1) as f64;
            (0..n)
                .map(|i| if i == n - 1 { hi } else { lo + step * i as f64 })
                .collect()
        };
        Self::checked(param, values, Scale::Linear)
    }

    /// `n` values evenly spaced in log10 from `lo` to `hi` (both > 0, both included).
    ///
    /// # Errors
    /// As [`Axis::linear`], and for `lo <= 0` or `hi <= 0`.
    pub fn log(param: K, lo: f64, hi: f64, n: usize) -> Result<Self> {
        let name = &param.key_name();
        check_finite(name, "start", lo)?;
        check_finite(name, "end", hi)?;
        for v in [lo, hi] {
            if v <= 0.0 {
                return Err(AbbError::option(
                    name,
                    v,
                    "the ends of a logarithmic axis must be > 0",
                ));
            }
        }
        check_len(name, n)?;
        if n == 1 {
            let mut a = Self::linear(param, lo, hi, 1)?;
            a.scale = Scale::Log;
            return Ok(a);
        }
        let (a, b) = (lo.log10(), hi.log10());
        let step = (b - a) / (n - 1) as f64;
        let values = (0..n)
            .map(|i| match i {
                0 => lo,
                _ if i == n - 1 => hi,
                _ => 10f64.powf(a + step * i as f64),
            })
            .collect();
        Self::checked(param, values, Scale::Log)
    }

    /// Explicit values, finite and strictly monotonic (increasing or decreasing).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for an empty or too long list, a non-finite value, or a list
    /// that is not strictly monotonic (the message gives the first offending index).
    pub fn from_values(param: K, values: Vec<f64>) -> Result<Self> {
        Self::checked(param, values, Scale::Explicit)
    }

    fn checked(param: K, values: Vec<f64>, scale: Scale) -> Result<Self> {
        let name = &param.key_name();
        check_len(name, values.len())?;
        for &v in &values {
            check_finite(name, "value", v)?;
        }
        if values.len() >= 2 {
            let up = values[1] > values[0];
            for i in 1..values.len() {
                let ok = if up {
                    values[i] > values[i - 1]
                } else {
                    values[i] < values[i - 1]
                };
                if !ok {
                    return Err(AbbError::option(
                        name,
                        format!("{} then {} at index {i}", values[i - 1], values[i]),
                        "axis values must be strictly increasing or strictly decreasing",
                    ));
                }
            }
        }
        Ok(Axis {
            param,
            values,
            scale,
        })
    }

    /// Parse the command-line form `NAME=LO:HI:N[:log]`, `NAME=V1,V2,...` or `NAME=V`, the name
    /// read by `key` (e.g. [`System::quantity`]).
    ///
    /// # Errors
    /// `key`'s error for an unknown name, [`AbbError::InvalidOption`] for a malformed range, or
    /// any rule of the constructors.
    pub fn parse_with(spec: &str, key: impl FnOnce(&str) -> Result<K>) -> Result<Self> {
        let (name, range) = spec.split_once('=').ok_or_else(|| {
            AbbError::option(
                "axis",
                spec,
                "must be NAME=LO:HI:N, NAME=LO:HI:N:log, NAME=V1,V2,... or NAME=V",
            )
        })?;
        let param = key(name.trim())?;
        let pname = param.key_name();
        let num = |s: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| AbbError::option(&pname, range, format!("`{s}` is not a number")))
        };
        let parts: Vec<&str> = range.split(':').collect();
        match parts.as_slice() {
            [one] if one.contains(',') => {
                let values = one.split(',').map(num).collect::<Result<Vec<f64>>>()?;
                Self::from_values(param, values)
            }
            [one] => Self::from_values(param, vec![num(one)?]),
            [lo, hi, n] | [lo, hi, n, _] => {
                let n: usize = n.trim().parse().map_err(|_| {
                    AbbError::option(
                        &pname,
                        range,
                        format!("the point count `{n}` is not a whole number >= 1"),
                    )
                })?;
                let (lo, hi) = (num(lo)?, num(hi)?);
                match parts.get(3).map(|s| s.trim()) {
                    None | Some("lin") | Some("linear") => Self::linear(param, lo, hi, n),
                    Some("log") => Self::log(param, lo, hi, n),
                    Some(other) => Err(AbbError::option(
                        &pname,
                        range,
                        format!("unknown axis scale `{other}`; use `log` or `linear`"),
                    )),
                }
            }
            _ => Err(AbbError::option(
                &pname,
                range,
                "a range must be LO:HI:N or LO:HI:N:log",
            )),
        }
    }

    /// The key (parameter or quantity) this axis varies.
    pub fn param(&self) -> K {
        self.param
    }
    /// The values, in the units of the parameter.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// How the values were spaced.
    pub fn scale(&self) -> Scale {
        self.scale
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    /// Always false: an axis has at least one point.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// Smallest and largest value.
    pub fn bounds(&self) -> (f64, f64) {
        let (a, b) = (self.values[0], self.values[self.values.len() - 1]);
        (a.min(b), a.max(b))
    }
}

impl Axis<Param> {
    /// Parse the command-line form `NAME=LO:HI:N[:log]`, `NAME=V1,V2,...` or `NAME=V` of a
    /// parameter axis ([`Axis::parse_with`] with [`Param`]'s names).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for an unknown name (listing the known ones), a malformed
    /// range, or any rule of the constructors.
    pub fn parse(spec: &str) -> Result<Self> {
        Self::parse_with(spec, |name| name.parse())
    }
}

impl Axis<abbsim_core::system::Quantity> {
    /// Parse the command-line form of an axis over a quantity of `system`
    /// (`balancers[0].ball_mass=0.005:0.05:10`, `omega=100:2000:50`, `rotor.K=0.5:2:7:log`).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `quantity` for a name the system does not have (the
    /// message lists the known ones), and as [`Axis::parse_with`].
    pub fn parse_for(system: &System, spec: &str) -> Result<Self> {
        Self::parse_with(spec, |name| system.quantity(name))
    }
}

/// Two axes around a base — a parameter set (the default) or a [`System`]: the grid of a
/// stability map.
///
/// Arrays over the grid are row-major with shape `(y.len(), x.len())`: cell `(iy, ix)` is at
/// index `iy * x.len() + ix` and has the parameters `base.with(y, y[iy])` then `.with(x, x[ix])`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(bound(serialize = "B: Serialize, B::Key: Serialize"))]
pub struct Grid<B: MapBase = Params> {
    /// The base (SI); every cell changes only the two axis quantities.
    pub base: B,
    /// The x axis (columns).
    pub x: Axis<B::Key>,
    /// The y axis (rows).
    pub y: Axis<B::Key>,
}

impl<B: MapBase> Grid<B> {
    /// A grid, checked: the two parameters differ and are independent (setting x keeps y's
    /// value, checked at the corners), the number of cells is at most [`MAX_CELLS`], and (for a
    /// system) every axis value is in its quantity's domain ([`MapBase::check_axis`]).
    ///
    /// # Errors
    /// [`AbbError::Parameter`] naming the quantity for an axis value a system refuses;
    /// [`AbbError::InvalidOption`] naming `grid` with the size in cells and bytes for a grid too
    /// large, or naming the axes when they are the same or coupled (e.g. `m` and `mass_ratio`).
    pub fn new(base: B, x: Axis<B::Key>, y: Axis<B::Key>) -> Result<Self> {
        let cells = x.len().saturating_mul(y.len());
        if cells > MAX_CELLS {
            return Err(AbbError::option(
                "grid",
                format!(
                    "{} x {} = {} cells ({:.1} GB)",
                    y.len(),
                    x.len(),
                    cells,
                    cells as f64 * BYTES_PER_CELL as f64 / 1e9
                ),
                format!(
                    "a map may have at most {MAX_CELLS} cells ({:.2} GB)",
                    (MAX_CELLS * BYTES_PER_CELL) as f64 / 1e9
                ),
            ));
        }
        if x.param == y.param {
            return Err(AbbError::option(
                "grid",
                format!("x = y = {}", x.param.key_name()),
                "the two axes must vary different parameters",
            ));
        }
        base.check_axis(x.param, &x.values)?;
        base.check_axis(y.param, &y.values)?;
        // friction: a map of the stability of the balanced state has no answer there (the one
        // statement of abbsim_core::model::friction), so it is refused, not filled with failures
        let what = "a stability map of the balanced state";
        if let Ok(m) = base.model() {
            m.refuse_friction(what)?;
        }
        for axis in [&x, &y] {
            for &v in &axis.values {
                if let Ok(m) = base.with(axis.param, v).and_then(|c| c.model()) {
                    m.refuse_friction(what)?;
                }
            }
        }
        // Coupled parameters: setting x after y must keep y's value. Checked on the corners
        // whose parameters are valid (invalid cells become Failed cells later).
        let g = Grid { base, x, y };
        for &yv in [g.y.values[0], g.y.values[g.y.len() - 1]].iter() {
            for &xv in [g.x.values[0], g.x.values[g.x.len() - 1]].iter() {
                if let Ok(p) = g
                    .base
                    .with(g.y.param, yv)
                    .and_then(|p| p.with(g.x.param, xv))
                {
                    let got = p.get(g.y.param);
                    if (got - yv).abs() > 1e-9 * yv.abs().max(f64::MIN_POSITIVE) {
                        return Err(AbbError::option(
                            "grid",
                            format!("x = {}, y = {}", g.x.param.key_name(), g.y.param.key_name()),
                            format!(
                                "the axes are coupled: setting {} = {xv} changes {} from {yv} to {got}",
                                g.x.param.key_name(),
                                g.y.param.key_name()
                            ),
                        ));
                    }
                }
            }
        }
        Ok(g)
    }

    /// Number of cells, `y.len() * x.len()`.
    pub fn cells(&self) -> usize {
        self.x.len() * self.y.len()
    }

    /// Shape `(rows, columns)` = `(y.len(), x.len())`.
    pub fn shape(&self) -> (usize, usize) {
        (self.y.len(), self.x.len())
    }

    /// Parameters of the row `iy` (the base with y set), or the error that makes it invalid.
    pub fn row_params(&self, iy: usize) -> Result<B> {
        self.base.with(self.y.param, self.y.values[iy])
    }

    /// Parameters of cell `(iy, ix)`, or the error that makes it invalid.
    pub fn cell_params(&self, iy: usize, ix: usize) -> Result<B> {
        self.row_params(iy)?.with(self.x.param, self.x.values[ix])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_linear_axis_hits_both_ends_and_grid_points() {
        let a = Axis::linear(Param::OmegaRatio, 0.0, 5.0, 501).expect("valid");
        assert_eq!(a.values()[0], 0.0);
        assert_eq!(a.values()[500], 5.0);
        assert_eq!(a.values()[300], 3.0);
        let r = Axis::linear(Param::OmegaRatio, 5.0, 0.0, 11).expect("reversed is valid");
        assert_eq!(r.values()[10], 0.0);
        assert!(r.values()[1] < r.values()[0]);
    }

    #[test]
    fn analytic_log_axis_is_geometric() {
        let a = Axis::log(Param::ZetaT, 1e-4, 1.0, 5).expect("valid");
        for (v, e) in a.values().iter().zip([1e-4, 1e-3, 1e-2, 1e-1, 1.0]) {
            assert!((v / e - 1.0).abs() < 1e-14, "{v} vs {e}");
        }
        assert!(Axis::log(Param::ZetaT, 0.0, 1.0, 5).is_err());
    }

    #[test]
    fn parse_forms_and_errors() {
        assert_eq!(Axis::parse("zeta_t=0.5").expect("point").values(), &[0.5]);
        assert_eq!(
            Axis::parse("zeta_t=0.1,0.2,0.4").expect("list").values(),
            &[0.1, 0.2, 0.4]
        );
        assert_eq!(
            Axis::parse("m=1e-3:1e-1:3:log").expect("log").scale(),
            Scale::Log
        );
        for bad in [
            "omega_ratio",
            "omega_ratio=",
            "omega_ratio=0:5",
            "omega_ratio=0:5:x",
            "omega_ratio=0:5:-3",
            "omega_ratio=0:5:0",
            "omega_ratio=0:5:3:cubic",
            "omega_ratio=a:5:3",
            "omega_ratio=0:5:3:log",
            "omega_ratio=0:nan:3",
            "omega_ratio=1:1:3",
            "omega_ratio=0:5:1",
            "omega_ratio=0.1,0.1",
            "omega_ratio=0.1,0.3,0.2",
            "omega_ratio=0:5:99999999999",
            "nope=0:5:3",
        ] {
            match Axis::parse(bad) {
                Err(AbbError::InvalidOption { .. }) => {}
                other => panic!("{bad}: expected InvalidOption, got {other:?}"),
            }
        }
        let msg = Axis::parse("nope=0:5:3").expect_err("unknown").to_string();
        assert!(msg.contains("nope") && msg.contains("omega_ratio"), "{msg}");
    }

    #[test]
    fn grid_refuses_too_large_same_and_coupled_axes() {
        let base = Params::paper();
        let big = Axis::linear(Param::OmegaRatio, 0.0, 5.0, 100_000).expect("axis");
        let big_y = Axis::linear(Param::MassRatio, 0.0, 0.05, 100_000).expect("axis");
        let e = Grid::new(base, big, big_y).expect_err("too large");
        assert!(e.to_string().contains("10000000000 cells"), "{e}");
        let x = Axis::linear(Param::OmegaRatio, 0.0, 5.0, 3).expect("axis");
        assert!(Grid::new(base, x.clone(), x.clone()).is_err());
        let om = Axis::linear(Param::Omega, 100.0, 500.0, 3).expect("axis");
        let e = Grid::new(base, x.clone(), om).expect_err("coupled");
        assert!(e.to_string().contains("coupled"), "{e}");
        let y = Axis::linear(Param::MassRatio, 0.0, 0.05, 3).expect("axis");
        let g = Grid::new(base, x, y).expect("independent");
        assert_eq!(g.shape(), (3, 3));
        let p = g.cell_params(2, 1).expect("valid cell");
        assert!((p.ratios().mass_ratio - 0.05).abs() < 1e-15);
        assert!((p.ratios().omega_ratio - 2.5).abs() < 1e-14);
        assert!(
            g.cell_params(0, 0).is_err(),
            "mass_ratio = 0 is out of domain"
        );
    }
}

//! What a map is drawn around: a parameter set ([`Params`], axes over [`Param`]) or a machine of
//! one's own ([`System`], axes over its named [`Quantity`]s: `omega`, `balancers[0].ball_mass`,
//! `rotor.K`, …; see [`abbsim_core::system`]).
//!
//! [`MapBase`] is the little a grid, its fill and its boundary trace need of the base: set and
//! read one axis quantity, the stability problem of a cell (with the per-thread row cache of
//! [`crate::method`]) and the base's description for the metadata. [`AxisKey`] is what an axis
//! needs of its key: a name, a label and a unit.

use std::cell::RefCell;
use std::fmt::Debug;

use abbsim_core::stability::Problem;
use abbsim_core::system::{Quantity, System};
use abbsim_core::{Model, Param, ParamSweep, Params, Result};
use serde_json::json;

/// The key of an axis: a [`Param`] of a parameter set or a [`Quantity`] of a system.
pub trait AxisKey: Copy + PartialEq + Debug + Send + Sync {
    /// The name the command line and the metadata use (`omega_ratio`, `balancers[0].ball_mass`).
    fn key_name(&self) -> String;
    /// The label of a plot axis.
    fn key_label(&self) -> String;
    /// The unit, SI (`"1"` for a ratio, a count or a scale factor).
    fn key_unit(&self) -> &'static str;
}

impl AxisKey for Param {
    fn key_name(&self) -> String {
        self.name().to_string()
    }
    fn key_label(&self) -> String {
        self.label().to_string()
    }
    fn key_unit(&self) -> &'static str {
        self.unit()
    }
}

impl AxisKey for Quantity {
    fn key_name(&self) -> String {
        self.name()
    }
    fn key_label(&self) -> String {
        let u = self.unit();
        if u == "1" {
            self.name()
        } else {
            format!("{} [{u}]", self.name())
        }
    }
    fn key_unit(&self) -> &'static str {
        self.unit()
    }
}

/// The base of a map (module docs).
pub trait MapBase: Clone + PartialEq + Debug + Send + Sync + Sized {
    /// What an axis varies.
    type Key: AxisKey;
    /// A row of cells along the x key, with the x-independent work of [`MapBase::with`] done
    /// once ([`MapBase::row`]).
    type Row: Sync;

    /// A copy with `key` set to `value`, checked.
    ///
    /// # Errors
    /// The base's own domain errors, naming the key.
    fn with(&self, key: Self::Key, value: f64) -> Result<Self>;
    /// The value of `key`.
    fn get(&self, key: Self::Key) -> f64;
    /// The row of cells along `x` (see [`MapBase::Row`]).
    fn row(&self, x: Self::Key) -> Self::Row;
    /// The cell of `row` at `x = value`: exactly `row_base.with(x, value)`.
    ///
    /// # Errors
    /// As [`MapBase::with`].
    fn row_at(row: &Self::Row, value: f64) -> Result<Self>;
    /// Whether every value of an axis over `key` is in its domain on this base, checked when a
    /// grid is made: a parameter set accepts all (its invalid cells are Failed cells of the map,
    /// as before); a system refuses a value its `with` refuses.
    ///
    /// # Errors
    /// The base's domain error of the first value out of it.
    fn check_axis(&self, key: Self::Key, values: &[f64]) -> Result<()>;
    /// The spin speed, rad/s.
    fn omega(&self) -> f64;
    /// The model (the door to every analysis).
    ///
    /// # Errors
    /// Those of building the model.
    fn model(&self) -> Result<Model>;
    /// `f` with the stability problem of this cell, from the per-thread row cache where the
    /// previous cell on this thread differs from this one in ω only (see [`crate::method`]).
    ///
    /// # Errors
    /// Those of building the model, and `f`'s.
    fn with_problem<R>(&self, f: impl FnOnce(&Problem) -> Result<R>) -> Result<R>;
    /// What the metadata of a map says about its base.
    fn describe(&self) -> serde_json::Value;
}

thread_local! {
    /// The stability problem of the last parameter-set cell evaluated on this thread, with the
    /// parameters it was built from (the key; see the docs of [`crate::method`]).
    static ROW: RefCell<Option<(Params, Problem)>> = const { RefCell::new(None) };
    /// The same for systems: the system the problem was built from, and whether that problem
    /// holds at every ω (its balanced state does not depend on ω).
    static SYSTEM_ROW: RefCell<Option<(System, bool, Problem)>> = const { RefCell::new(None) };
}

impl MapBase for Params {
    type Key = Param;
    type Row = ParamSweep;

    fn with(&self, key: Param, value: f64) -> Result<Self> {
        Params::with(self, key, value)
    }
    fn get(&self, key: Param) -> f64 {
        Params::get(self, key)
    }
    fn row(&self, x: Param) -> ParamSweep {
        self.sweep(x)
    }
    fn row_at(row: &ParamSweep, value: f64) -> Result<Self> {
        row.at(value)
    }
    fn check_axis(&self, _key: Param, _values: &[f64]) -> Result<()> {
        Ok(())
    }
    fn omega(&self) -> f64 {
        Params::omega(self)
    }
    fn model(&self) -> Result<Model> {
        Ok(Model::new(self))
    }
    fn with_problem<R>(&self, f: impl FnOnce(&Problem) -> Result<R>) -> Result<R> {
        ROW.with(|cell| {
            let mut slot = cell.borrow_mut();
            let problem = match &mut *slot {
                Some((k, pr)) if k.same_but_omega(self) => pr,
                other => {
                    &mut other
                        .insert((*self, Problem::from_scaled(Model::scaled_preset(self))))
                        .1
                }
            };
            f(problem)
        })
    }
    fn describe(&self) -> serde_json::Value {
        json!({
            "dimensional_si": self.dimensional(),
            "ratios": self.ratios(),
            "omega0_rad_s": self.omega0(),
        })
    }
}

/// Whether `a` and `b` are equal, bit for bit, in everything but ω (the rotor's matrices and
/// layout, the balancers, the imbalances, the scales).
pub fn system_same_but_omega(a: &System, b: &System) -> bool {
    let bits = |x: &[f64], y: &[f64]| {
        x.len() == y.len() && x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits())
    };
    let (ra, rb) = (&a.rotor, &b.rotor);
    let s = |x: f64, y: f64| x.to_bits() == y.to_bits();
    let (sa, sb) = (&a.scales, &b.scales);
    s(sa.mass, sb.mass)
        && s(sa.stiffness, sb.stiffness)
        && s(sa.damping, sb.damping)
        && s(sa.damping_rotating, sb.damping_rotating)
        && s(sa.gyroscopic, sb.gyroscopic)
        && a.balancers.len() == b.balancers.len()
        && a.balancers.iter().zip(&b.balancers).all(|(x, y)| {
            x.node == y.node
                && x.n_balls == y.n_balls
                && x.tilt_terms == y.tilt_terms
                && s(x.ball_mass, y.ball_mass)
                && s(x.radius, y.radius)
                && s(x.drag, y.drag)
                && s(x.offset, y.offset)
        })
        && a.imbalances.len() == b.imbalances.len()
        && a.imbalances.iter().zip(&b.imbalances).all(|(x, y)| {
            x.node == y.node
                && s(x.me, y.me)
                && s(x.phase, y.phase)
                && s(x.couple, y.couple)
                && s(x.couple_phase, y.couple_phase)
                && s(x.polar_inertia, y.polar_inertia)
        })
        && ra.nodes == rb.nodes
        && ra.coords == rb.coords
        && ra.polar_inertia.map(f64::to_bits) == rb.polar_inertia.map(f64::to_bits)
        && bits(&ra.mass, &rb.mass)
        && bits(&ra.stiffness, &rb.stiffness)
        && bits(&ra.damping, &rb.damping)
        && bits(&ra.damping_rotating, &rb.damping_rotating)
        && bits(&ra.gyroscopic, &rb.gyroscopic)
}

/// A row of system cells: the row's system and the x quantity.
#[derive(Debug, Clone)]
pub struct SystemRow {
    base: System,
    x: Quantity,
}

impl MapBase for System {
    type Key = Quantity;
    type Row = SystemRow;

    fn with(&self, key: Quantity, value: f64) -> Result<Self> {
        System::with(self, key, value)
    }
    fn get(&self, key: Quantity) -> f64 {
        System::get(self, key)
    }
    fn row(&self, x: Quantity) -> SystemRow {
        SystemRow {
            base: self.clone(),
            x,
        }
    }
    fn row_at(row: &SystemRow, value: f64) -> Result<Self> {
        row.base.with(row.x, value)
    }
    /// Each value alone on this system ([`System::with`]): a ball count that is not a whole
    /// number from 0 to 200, a ball mass or radius ≤ 0, a negative drag or imbalance, … is
    /// refused up front, naming the quantity and the value.
    fn check_axis(&self, key: Quantity, values: &[f64]) -> Result<()> {
        values.iter().try_for_each(|v| self.with(key, *v).map(drop))
    }
    fn omega(&self) -> f64 {
        self.omega
    }
    fn model(&self) -> Result<Model> {
        System::model(self)
    }
    /// The problem of the previous cell is reused when this cell differs from it in ω only and
    /// its balanced state does not depend on ω: the balls cancel the imbalance in every rotor
    /// row (no residual whirl; found at a cell with ω ≠ 0, where a residual whirl is not zero).
    /// A balanced state with a residual whirl (a balancer off the imbalance's plane) depends on
    /// ω, and so does the lack of one: such cells get their own problem.
    fn with_problem<R>(&self, f: impl FnOnce(&Problem) -> Result<R>) -> Result<R> {
        SYSTEM_ROW.with(|cell| {
            let mut slot = cell.borrow_mut();
            let hit = matches!(&*slot, Some((k, any_omega, _))
                if (*any_omega || k.omega.to_bits() == self.omega.to_bits())
                    && system_same_but_omega(k, self));
            match &mut *slot {
                Some((_, _, problem)) if hit => f(problem),
                other => {
                    let problem = Problem::new(&self.model()?);
                    let any_omega = self.omega != 0.0
                        && problem
                            .balance()
                            .is_ok_and(|b| b.rotor.iter().all(|v| *v == 0.0));
                    f(&other.insert((self.clone(), any_omega, problem)).2)
                }
            }
        })
    }
    fn describe(&self) -> serde_json::Value {
        json!({
            "system": {
                "ndof": self.rotor.mass.len().isqrt(),
                "nodes": self.rotor.nodes.iter().map(|n| json!({
                    "name": n.name, "translation": n.translation, "tilt": n.tilt,
                })).collect::<Vec<_>>(),
                "balancers": self.balancers,
                "imbalances": self.imbalances,
                "omega_rad_s": self.omega,
                "scales": self.scales,
            }
        })
    }
}

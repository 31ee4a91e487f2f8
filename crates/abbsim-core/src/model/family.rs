//! Families of models along a parameter ([`ModelFamily`]: a parameter set or a system of one's
//! own, the model at λ, the parameter's scale and ∂R/∂λ) — what the continuation engine follows.

use super::core::Model;
use super::system::SpinState;
use crate::error::{AbbError, Result};
use crate::params::{Domain, Param, Params};

/// Derivative of the residual `R = M(q) q̈ + N(q, q̇)` of `p`'s model with respect to the table
/// parameter `param` (holding the other parameters as [`Params::with`] does: dimensional fields
/// keep the other dimensional fields, ratios keep the other ratios), at (q, q̇, q̈), in residual
/// units per unit of the parameter.
///
/// For `omega` and `omega_ratio` the derivative is exact ([`Model::residual_spin_derivatives`];
/// ∂ω/∂omega_ratio = ω0). Other parameters, method: central difference `(R(v + h) − R(v − h)) / 2h` with `h = 1e-6 · max(|v|, 1e-3·s)`,
/// `s` the parameter's scale (1 for ratios, its value at `Params::paper()` otherwise); a
/// one-sided difference where `v − h` leaves the domain. Truncation error O(h²) ≈ 1e-12 relative
/// for these smooth (polynomial and trigonometric) dependencies, rounding ≈ 1e-10 relative;
/// checked in the tests against the exact derivative for parameters that enter linearly.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `n_balls` (not continuous) or vectors of the wrong length;
/// [`AbbError::Parameter`] if neither `v ± h` is a valid parameter set.
pub fn residual_param_derivative(
    p: &Params,
    param: Param,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>> {
    if param == Param::NBalls {
        return Err(AbbError::option(
            "param",
            param.name(),
            "n_balls is not a continuous parameter",
        ));
    }
    if matches!(param, Param::MuStatic | Param::MuKinetic) {
        return Err(AbbError::option(
            "param",
            param.name(),
            "friction is not a continuation parameter: with friction the balanced state is a set (the dead band), not a point to follow",
        ));
    }
    let d = p.ndof();
    for (name, v) in [("q", q), ("qdot", qd), ("qddot", qdd)] {
        if v.len() != d {
            return Err(AbbError::option(
                name,
                format!("length {}", v.len()),
                format!("must have {d} entries"),
            ));
        }
    }
    if matches!(param, Param::Omega | Param::OmegaRatio) {
        // exact: the residual is a quadratic polynomial in ω (Model::residual_spin_derivatives)
        let m = Model::new(p);
        let (mut work, mut tmp) = (vec![0.0; d * d], vec![0.0; d]);
        let (mut dw, mut dwd) = (vec![0.0; d], vec![0.0; d]);
        m.residual_spin_derivatives(
            SpinState::constant(p.omega()),
            q,
            qd,
            qdd,
            &mut work,
            &mut tmp,
            &mut dw,
            &mut dwd,
        );
        let f = if param == Param::OmegaRatio {
            p.omega0()
        } else {
            1.0
        };
        return Ok(dw.iter().map(|x| x * f).collect());
    }
    let v = p.get(param);
    let scale = if param.is_ratio() {
        1.0
    } else {
        Params::paper().get(param).abs()
    };
    let h = 1e-6 * v.abs().max(1e-3 * scale).max(f64::MIN_POSITIVE);
    let eval = |pv: &Params| {
        let m = Model::new(pv);
        let mut work = vec![0.0; d * d];
        let mut out = vec![0.0; d];
        m.residual(q, qd, qdd, &mut work, &mut out);
        out
    };
    let plus = p.with(param, v + h);
    let minus = p.with(param, v - h);
    let (a, b, span) = match (plus, minus) {
        (Ok(pp), Ok(pm)) => (eval(&pp), eval(&pm), 2.0 * h),
        (Ok(pp), Err(_)) => (eval(&pp), eval(p), h),
        (Err(_), Ok(pm)) => (eval(p), eval(&pm), h),
        (Err(e), Err(_)) => return Err(e),
    };
    Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / span).collect())
}

/// A family of models along named continuous parameters of a description — a parameter set
/// ([`Params`], keyed by [`Param`]) or a system of one's own (`crate::system::System`, keyed by
/// its named quantities): what continuation, periodic orbits and two-parameter curves follow
/// (`crate::bifurcation`). The model at λ is the model of the description with the parameter set
/// to λ ([`ModelFamily::with_value`], then [`ModelFamily::to_model`]).
pub trait ModelFamily: Clone {
    /// The name of one parameter of the family.
    type Key: Copy + PartialEq + std::fmt::Debug;

    /// The parameter's value in this description, in its own unit.
    fn value(&self, key: Self::Key) -> f64;

    /// A copy with the parameter set to `value`, checked.
    ///
    /// # Errors
    /// The description's own refusal of the value (typed, naming the parameter).
    fn with_value(&self, key: Self::Key, value: f64) -> Result<Self>;

    /// The model of this description.
    ///
    /// # Errors
    /// The model's refusal of its parts.
    fn to_model(&self) -> Result<Model>;

    /// The parameter's name (as errors and results give it).
    fn key_name(&self, key: Self::Key) -> String;

    /// The parameter's domain.
    fn domain(&self, key: Self::Key) -> Domain;

    /// Whether the parameter is a ratio or a scale factor (unit 1): a family scales it by 1,
    /// any other parameter by the magnitude of its value in the description (1 where that is 0).
    fn is_ratio(&self, key: Self::Key) -> bool;

    /// Refuses a parameter that a family cannot follow: not continuous (a ball count), or not
    /// a parameter of this description.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the parameter.
    fn check_key(&self, key: Self::Key) -> Result<()>;

    /// The length unit (m) and the frequency unit ω0 (rad/s) of the scaled first-order system
    /// built on this description's `model`.
    fn units(&self, model: &Model) -> (f64, f64);

    /// ∂R/∂λ of the residual `R = M(q) q̈ + N(q, q̇)` of this description's `model` at
    /// (q, q̇, q̈), residual units per unit of the parameter; `scale` is the family's scale of
    /// the parameter (a step reference where its value is 0).
    ///
    /// # Errors
    /// As [`residual_param_derivative`].
    fn residual_derivative(
        &self,
        model: &Model,
        key: Self::Key,
        scale: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<Vec<f64>>;

    /// Why the value `value` of the parameter is a degenerate end of an equilibrium branch
    /// (equilibria not isolated there), `None` if it is not one. `balanced_families`: the start
    /// is a balanced state with a family (some race with n ≥ 3 balls).
    fn degenerate(
        &self,
        key: Self::Key,
        value: f64,
        balanced_families: bool,
    ) -> Option<&'static str>;
}

/// The reason at ω = 0 (module [`ModelFamily::degenerate`]).
pub const DEGENERATE_OMEGA: &str = "at omega = 0 every ball angle is an equilibrium (no \
     centrifugal force): the equilibria are not isolated there";
/// The reason at zero imbalance.
pub const DEGENERATE_IMBALANCE: &str = "at eps = 0 the rotor is axisymmetric and every \
     equilibrium lies on a circle of equilibria (the whole configuration turned by any angle): \
     not isolated there";
/// The reason at zero drag with a family of balanced states.
pub const DEGENERATE_DRAG: &str = "at D = 0 the zero eigenvalues of the family of balanced \
     states (n >= 3) are double: stability is not decided by the eigenvalues there";

/// The built-in rotors along a parameter of their table: the model at λ is
/// `Model::new(&p.with(param, λ))`, the units R and ω0 of `p`, ∂R/∂λ
/// [`residual_param_derivative`] (exact for ω, central differences otherwise).
impl ModelFamily for Params {
    type Key = Param;

    fn value(&self, key: Param) -> f64 {
        self.get(key)
    }

    fn with_value(&self, key: Param, value: f64) -> Result<Self> {
        self.with(key, value)
    }

    fn to_model(&self) -> Result<Model> {
        Ok(Model::new(self))
    }

    fn key_name(&self, key: Param) -> String {
        key.name().to_string()
    }

    fn domain(&self, key: Param) -> Domain {
        key.spec().domain
    }

    fn is_ratio(&self, key: Param) -> bool {
        key.is_ratio()
    }

    fn check_key(&self, key: Param) -> Result<()> {
        if key == Param::NBalls {
            return Err(AbbError::option(
                "param",
                key.name(),
                "n_balls is not a continuous parameter",
            ));
        }
        if matches!(key, Param::MuStatic | Param::MuKinetic) {
            return Err(AbbError::option(
                "param",
                key.name(),
                "friction is not a continuation parameter: with friction the balanced state is a set (the dead band), not a point to follow",
            ));
        }
        Ok(())
    }

    fn units(&self, _model: &Model) -> (f64, f64) {
        (self.radius(), self.omega0())
    }

    fn residual_derivative(
        &self,
        _model: &Model,
        key: Param,
        _scale: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<Vec<f64>> {
        residual_param_derivative(self, key, q, qd, qdd)
    }

    fn degenerate(&self, key: Param, value: f64, balanced_families: bool) -> Option<&'static str> {
        if value != 0.0 {
            return None;
        }
        match key {
            Param::Omega | Param::OmegaRatio => Some(DEGENERATE_OMEGA),
            Param::Eccentricity | Param::EccentricityRatio => Some(DEGENERATE_IMBALANCE),
            Param::Drag | Param::DragRatio if balanced_families => Some(DEGENERATE_DRAG),
            _ => None,
        }
    }
}

/// ∂R/∂ω of `model` at its spin speed (exact, [`Model::residual_spin_derivatives`]).
pub fn residual_omega_derivative(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let d = model.ndof();
    let (mut work, mut tmp) = (vec![0.0; d * d], vec![0.0; d]);
    let (mut dw, mut dwd) = (vec![0.0; d], vec![0.0; d]);
    model.residual_spin_derivatives(
        SpinState::constant(model.omega()),
        q,
        qd,
        qdd,
        &mut work,
        &mut tmp,
        &mut dw,
        &mut dwd,
    );
    dw
}

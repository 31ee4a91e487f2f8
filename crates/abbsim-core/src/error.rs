//! The one error type of abbsim. Every variant carries the numbers that explain it.

use thiserror::Error;

/// Everything that can go wrong in abbsim, with the values that made it go wrong.
///
/// The Python binding maps each variant to one exception class
/// (`ParameterError`, `NoEquilibriumError`, `ConvergenceError`, all subclasses of `AbbError`).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AbbError {
    /// A physical parameter is out of its domain (non-finite, negative, zero where forbidden).
    #[error("invalid parameter `{name}` = {}: {rule}", fmt_f64(*.value))]
    Parameter {
        /// Name of the parameter, as in [`crate::Param`] (e.g. `M`, `mass_ratio`).
        name: String,
        /// The value received.
        value: f64,
        /// The rule it broke, in words.
        rule: String,
    },
    /// An option of a numerical method (tolerance, step, grid, state vector) is invalid.
    #[error("invalid option `{name}` = {value}: {rule}")]
    InvalidOption {
        /// Name of the option (e.g. `rtol`, `t_end`, `y0`).
        name: String,
        /// The value received, as text (a number, a length, a name).
        value: String,
        /// The rule it broke, in words.
        rule: String,
    },
    /// The balls cannot cancel the imbalance: n·m·R < M·ε (or, for one ball, m·R ≠ M·ε), so no
    /// balanced equilibrium exists.
    #[error(
        "no balanced equilibrium: the {n_balls} balls can cancel at most n*m*R = {capacity:e} kg*m \
         but the imbalance is M*eps = {imbalance:e} kg*m (a single ball needs m*R = M*eps exactly)"
    )]
    NoEquilibrium {
        /// Number of balls.
        n_balls: usize,
        /// n·m·R in kg·m.
        capacity: f64,
        /// M·ε in kg·m.
        imbalance: f64,
    },
    /// A Newton iteration or a time step failed to converge. Failures without a time axis
    /// (continuation of equilibria, cycles and curves) carry `t = h = residual = NaN` and
    /// `iterations = 0`, and their message is `no convergence: {reason}` only.
    #[error("{}", fmt_convergence(*.t, *.h, *.iterations, *.residual, reason))]
    Convergence {
        /// Time reached, s.
        t: f64,
        /// Last step size tried, s.
        h: f64,
        /// Iterations of the last attempt.
        iterations: usize,
        /// Norm of the last residual.
        residual: f64,
        /// What failed, in words.
        reason: String,
    },
    /// An eigenvalue iteration did not converge within its cap.
    #[error(
        "eigenvalue iteration did not converge within {max_iterations} iterations (matrix of size {dim})"
    )]
    Eigen {
        /// Size of the matrix.
        dim: usize,
        /// The iteration cap that was reached.
        max_iterations: usize,
    },
    /// The computation was cancelled by the caller (e.g. Ctrl-C from Python).
    #[error("cancelled")]
    Cancelled,
}

/// Result type of abbsim.
pub type Result<T> = std::result::Result<T, AbbError>;

impl AbbError {
    /// Shorthand for [`AbbError::Parameter`].
    pub fn parameter(name: impl Into<String>, value: f64, rule: impl Into<String>) -> Self {
        Self::Parameter {
            name: name.into(),
            value,
            rule: rule.into(),
        }
    }

    /// Shorthand for [`AbbError::InvalidOption`]. A value whose text is a long or tiny number
    /// (as `f64`'s `Display` writes 1e300 with 301 digits) is written in exponent form, as
    /// [`fmt_f64`] does; any other text (a length, a name, a short number) is kept as given.
    pub fn option(name: impl Into<String>, value: impl ToString, rule: impl Into<String>) -> Self {
        Self::InvalidOption {
            name: name.into(),
            value: readable(value.to_string()),
            rule: rule.into(),
        }
    }
}

/// A float as text in messages: the shortest digits that round-trip, in exponent form
/// (`1e300`, `-5e-324`) when the plain form would be long, i.e. outside 1e-4 ≤ |v| < 1e16 (the
/// rule of Python's `repr`); `-1`, `0.5`, `NaN`, `inf` stay plain.
pub fn fmt_f64(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The message of [`AbbError::Convergence`]: the time, step, iterations and residual where the
/// failure has a time axis (`t` not NaN), the reason alone otherwise.
fn fmt_convergence(t: f64, h: f64, iterations: usize, residual: f64, reason: &str) -> String {
    if t.is_nan() {
        format!("no convergence: {reason}")
    } else {
        format!(
            "no convergence at t = {} s with step h = {h:e} s after {iterations} iterations \
             (residual {residual:e}): {reason}",
            fmt_f64(t)
        )
    }
}

/// `text` rewritten by [`fmt_f64`] if it is a number written with more than 20 characters or
/// with a fraction below 1e-4 (what `Display` makes of extreme floats); otherwise unchanged.
/// Integers up to 20 digits (every `u64`) keep their exact digits.
fn readable(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v)
            if v.is_finite()
                && (text.len() > 20 || (text.contains('.') && v != 0.0 && v.abs() < 1e-4)) =>
        {
            fmt_f64(v)
        }
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extreme_floats_are_short_in_messages() {
        let e = AbbError::parameter("M", -1e300, "must be > 0");
        assert_eq!(e.to_string(), "invalid parameter `M` = -1e300: must be > 0");
        let e = AbbError::parameter("eps", -5e-324, "must be >= 0");
        assert_eq!(
            e.to_string(),
            "invalid parameter `eps` = -5e-324: must be >= 0"
        );
        assert_eq!(
            AbbError::parameter("M", -1.0, "r").to_string(),
            "invalid parameter `M` = -1: r"
        );
        assert_eq!(
            AbbError::parameter("D", 0.5, "r").to_string(),
            "invalid parameter `D` = 0.5: r"
        );
        assert_eq!(
            AbbError::option("t_end", 1e300, "r").to_string(),
            "invalid option `t_end` = 1e300: r"
        );
        assert_eq!(
            AbbError::option("rtol", 1e-300, "r").to_string(),
            "invalid option `rtol` = 1e-300: r"
        );
        assert_eq!(
            AbbError::option("rtol", 1e-3, "r").to_string(),
            "invalid option `rtol` = 0.001: r"
        );
        assert_eq!(
            AbbError::option("max_steps", u64::MAX, "r").to_string(),
            format!("invalid option `max_steps` = {}: r", u64::MAX)
        );
        assert_eq!(
            AbbError::option("y0", "length 3", "r").to_string(),
            "invalid option `y0` = length 3: r"
        );
        assert_eq!(
            AbbError::option("t", f64::NAN, "r").to_string(),
            "invalid option `t` = NaN: r"
        );
        let c = AbbError::Convergence {
            t: 1e-310,
            h: 0.0,
            iterations: 0,
            residual: 1.0,
            reason: "x".into(),
        };
        assert!(
            c.to_string().starts_with("no convergence at t = 1e-310 s"),
            "{c}"
        );
        // no time axis (continuation): the reason alone, no `t = NaN s`
        let c = AbbError::Convergence {
            t: f64::NAN,
            h: f64::NAN,
            iterations: 0,
            residual: f64::NAN,
            reason: "continuation: step too small".into(),
        };
        assert_eq!(
            c.to_string(),
            "no convergence: continuation: step too small"
        );
    }
}

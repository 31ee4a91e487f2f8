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
    #[error("invalid parameter `{name}` = {value}: {rule}")]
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
    /// A Newton iteration or a time step failed to converge.
    #[error(
        "no convergence at t = {t} s with step h = {h:e} s after {iterations} iterations \
         (residual {residual:e}): {reason}"
    )]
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

    /// Shorthand for [`AbbError::InvalidOption`].
    pub fn option(name: impl Into<String>, value: impl ToString, rule: impl Into<String>) -> Self {
        Self::InvalidOption {
            name: name.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}

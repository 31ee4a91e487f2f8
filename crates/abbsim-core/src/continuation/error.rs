//! The error type of the continuation engine and its conversion into [`AbbError`].

use thiserror::Error;

use crate::AbbError;

/// Everything that can go wrong in continuation, with the numbers that explain it.
///
/// Converts into [`AbbError`] (`?` works in functions returning [`crate::Result`]): option and
/// start errors become [`AbbError::InvalidOption`], cancellation [`AbbError::Cancelled`],
/// eigenvalue failures the wrapped error, and convergence failures [`AbbError::Convergence`]
/// with `t = NaN` (continuation has no time) and the parameter value in the reason.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ContinuationError {
    /// An argument or option is out of its domain.
    #[error("invalid option `{name}` = {value}: {rule}")]
    InvalidOption {
        /// Name of the argument or option (e.g. `range`, `step`, `y0`).
        name: &'static str,
        /// The value received, as text.
        value: String,
        /// The rule it broke, in words.
        rule: &'static str,
    },
    /// The system returned a non-finite residual or derivative.
    #[error("the system returned a non-finite {what} at parameter = {lambda}")]
    NonFinite {
        /// Which output (`residual`, `jacobian`, `parameter derivative`, …).
        what: &'static str,
        /// Parameter value at which it happened.
        lambda: f64,
    },
    /// Newton at fixed parameter from the given start did not converge: it is not (near) a
    /// solution, or there is none.
    #[error("{}", start_not_solution(*.lambda, *.residual, *.iterations))]
    StartNotSolution {
        /// Parameter of the start.
        lambda: f64,
        /// Max-norm of the residual at the last iterate.
        residual: f64,
        /// Newton iterations made.
        iterations: usize,
    },
    /// The declared structural zero eigenvalues are not there (or the Jacobian is otherwise
    /// singular where it must not be).
    #[error(
        "{declared} structural zero eigenvalues declared at parameter = {lambda}, but the \
         Jacobian has {found} singular values below {threshold:e} (smallest non-structural \
         singular value {next:e})"
    )]
    StructuralZeros {
        /// Parameter value.
        lambda: f64,
        /// `structural_zeros` of the options.
        declared: usize,
        /// Singular values of F_y below the threshold.
        found: usize,
        /// The threshold (relative 1e-7 of the largest singular value).
        threshold: f64,
        /// The (declared + 1)-th smallest singular value.
        next: f64,
    },
    /// A linear system that must be regular is singular.
    #[error("singular {what} at parameter = {lambda}")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Parameter value.
        lambda: f64,
    },
    /// The step size fell below `min_step` after repeated corrector failures.
    #[error(
        "step size {step:e} fell below min_step = {min_step:e} at parameter = {lambda} \
         ({failures} rejected steps)"
    )]
    StepTooSmall {
        /// Parameter of the last accepted point.
        lambda: f64,
        /// The step that would have been tried next.
        step: f64,
        /// The option `min_step`.
        min_step: f64,
        /// Rejected steps so far on this direction.
        failures: usize,
    },
    /// More rejected steps than `max_failures` on one direction.
    #[error("{failures} rejected steps (max_failures) at parameter = {lambda}")]
    TooManyFailures {
        /// Parameter of the last accepted point.
        lambda: f64,
        /// Rejected steps.
        failures: usize,
    },
    /// A Hopf location was asked at a point whose Jacobian has no complex eigenvalue pair
    /// (after removing the structural zeros).
    #[error("no complex eigenvalue pair at parameter = {lambda}: not near a Hopf point")]
    NoComplexPair {
        /// Parameter value.
        lambda: f64,
    },
    /// Newton on a defining system (Hopf, fold) did not converge.
    #[error(
        "{what} location did not converge from parameter = {lambda}: {iterations} iterations, \
         last correction {correction:e}"
    )]
    LocationFailed {
        /// `hopf`, `fold`, `branch point`.
        what: &'static str,
        /// Parameter where it started.
        lambda: f64,
        /// Iterations made.
        iterations: usize,
        /// Max-norm of the last Newton correction.
        correction: f64,
    },
    /// Newton on the Hopf system converged to a point whose critical frequency is zero
    /// (a real double eigenvalue, e.g. Bogdanov–Takens), not a Hopf point.
    #[error("not a Hopf point: converged to parameter = {lambda} with frequency {frequency:e}")]
    NotHopf {
        /// Parameter reached.
        lambda: f64,
        /// |ω| reached, rad/s (in the system's time unit).
        frequency: f64,
    },
    /// Branch switching was asked at a point that is not a simple branch point.
    #[error("not a branch point at parameter = {lambda}: {reason}")]
    NotBranchPoint {
        /// Parameter value.
        lambda: f64,
        /// Why, in words.
        reason: &'static str,
    },
    /// The test function of `kind` does not change sign between the two given points.
    #[error(
        "no {kind} between parameter = {lambda_a} and {lambda_b}: its test function does not change sign"
    )]
    NotBracketed {
        /// `fold`, `hopf`, `branch_point`.
        kind: &'static str,
        /// Parameter of the first point.
        lambda_a: f64,
        /// Parameter of the second point.
        lambda_b: f64,
    },
    /// Newton on the periodic-orbit system converged to an equilibrium (zero amplitude).
    #[error(
        "the cycle collapsed to an equilibrium at parameter = {lambda} (amplitude {amplitude:e})"
    )]
    CycleCollapsed {
        /// Parameter value.
        lambda: f64,
        /// Largest distance between the segment starts.
        amplitude: f64,
    },
    /// On a family of equilibria, no Hopf point without drift along the family was found near
    /// the given one ([`super::locate_family_hopf`]): no periodic orbits are born near it.
    #[error(
        "no cycles are born at the Hopf point at parameter = {lambda}: the equilibria form a \
         family there, and a small cycle drifts along it (the component of the quadratic forcing \
         B(q, conj q) along the family is {drift:.3} of its size); Newton found no member of the \
         family near it whose Hopf point has no drift (stalled at residual {residual:e} after \
         {iterations} iterations)"
    )]
    FamilyDrift {
        /// Parameter of the given Hopf point.
        lambda: f64,
        /// |component of B(q, q̄) along the family| / |B(q, q̄)| there.
        drift: f64,
        /// Residual of the drift-free Hopf system where Newton stalled.
        residual: f64,
        /// Newton iterations made.
        iterations: usize,
    },
    /// The eigenvalue solver failed.
    #[error("eigenvalues: {0}")]
    Eigen(AbbError),
    /// The caller's cancel hook returned `true`.
    #[error("cancelled")]
    Cancelled,
}

/// Residual (max-norm of the scaled equations) below which a start that Newton rejects does
/// satisfy the equations: its failure is a singular Jacobian, not a wrong start.
const SOLVED_RESIDUAL: f64 = 1e-10;

/// The text of [`ContinuationError::StartNotSolution`]: a start that satisfies the equations but
/// cannot be corrected is named as such (a singular Jacobian: the equilibrium is not isolated)
/// instead of "not a solution ... residual 0".
fn start_not_solution(lambda: f64, residual: f64, iterations: usize) -> String {
    if residual <= SOLVED_RESIDUAL {
        format!(
            "the start satisfies the equations at parameter = {lambda} (residual {residual:e}) \
             but Newton cannot correct it (after {iterations} iterations): the Jacobian there is \
             singular, so the equilibrium is not isolated (e.g. at zero spin speed or without \
             imbalance the balls' angles are not determined); start at a parameter value where \
             it is"
        )
    } else {
        format!(
            "the start is not a solution: Newton at parameter = {lambda} left residual \
             {residual:e} after {iterations} iterations"
        )
    }
}

impl ContinuationError {
    /// The same error with every parameter value it carries mapped by `f` (e.g. from a system's
    /// scaled parameter back to the user's units).
    pub fn map_parameter(self, f: impl Fn(f64) -> f64) -> Self {
        use ContinuationError as E;
        match self {
            E::NonFinite { what, lambda } => E::NonFinite {
                what,
                lambda: f(lambda),
            },
            E::StartNotSolution {
                lambda,
                residual,
                iterations,
            } => E::StartNotSolution {
                lambda: f(lambda),
                residual,
                iterations,
            },
            E::StructuralZeros {
                lambda,
                declared,
                found,
                threshold,
                next,
            } => E::StructuralZeros {
                lambda: f(lambda),
                declared,
                found,
                threshold,
                next,
            },
            E::Singular { what, lambda } => E::Singular {
                what,
                lambda: f(lambda),
            },
            E::StepTooSmall {
                lambda,
                step,
                min_step,
                failures,
            } => E::StepTooSmall {
                lambda: f(lambda),
                step,
                min_step,
                failures,
            },
            E::TooManyFailures { lambda, failures } => E::TooManyFailures {
                lambda: f(lambda),
                failures,
            },
            E::NoComplexPair { lambda } => E::NoComplexPair { lambda: f(lambda) },
            E::LocationFailed {
                what,
                lambda,
                iterations,
                correction,
            } => E::LocationFailed {
                what,
                lambda: f(lambda),
                iterations,
                correction,
            },
            E::NotHopf { lambda, frequency } => E::NotHopf {
                lambda: f(lambda),
                frequency,
            },
            E::NotBranchPoint { lambda, reason } => E::NotBranchPoint {
                lambda: f(lambda),
                reason,
            },
            E::NotBracketed {
                kind,
                lambda_a,
                lambda_b,
            } => E::NotBracketed {
                kind,
                lambda_a: f(lambda_a),
                lambda_b: f(lambda_b),
            },
            E::CycleCollapsed { lambda, amplitude } => E::CycleCollapsed {
                lambda: f(lambda),
                amplitude,
            },
            E::FamilyDrift {
                lambda,
                drift,
                residual,
                iterations,
            } => E::FamilyDrift {
                lambda: f(lambda),
                drift,
                residual,
                iterations,
            },
            other => other,
        }
    }

    pub(crate) fn option(name: &'static str, value: impl ToString, rule: &'static str) -> Self {
        Self::InvalidOption {
            name,
            value: value.to_string(),
            rule,
        }
    }
}

impl From<ContinuationError> for AbbError {
    fn from(e: ContinuationError) -> Self {
        match e {
            ContinuationError::InvalidOption { name, value, rule } => AbbError::InvalidOption {
                name: name.to_string(),
                value,
                rule: rule.to_string(),
            },
            ContinuationError::StartNotSolution { .. }
            | ContinuationError::NoComplexPair { .. } => AbbError::InvalidOption {
                name: "start".to_string(),
                value: "(y, parameter)".to_string(),
                rule: e.to_string(),
            },
            ContinuationError::Eigen(inner) => inner,
            ContinuationError::Cancelled => AbbError::Cancelled,
            other => AbbError::Convergence {
                t: f64::NAN,
                h: f64::NAN,
                iterations: 0,
                residual: f64::NAN,
                reason: format!("continuation: {other}"),
            },
        }
    }
}

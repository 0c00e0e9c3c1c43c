//! The error of the planning stage.

use crate::error::InputError;
#[cfg(feature = "yang")]
use crate::math::Real;

/// Why a planner refused its parameters or its input.
///
/// A plan whose *timing* cannot be met is not an error: it is returned with
/// `feasible = false` and a reason (see [`super::YangPlan`]).
// Not `Eq`: `TimeInfeasible` carries a time.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The named parameter is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    /// The named parameter must be strictly positive.
    #[error("{0} must be > 0")]
    NonPositive(&'static str),
    /// The named parameter is outside its range.
    #[error("{0} is out of range")]
    OutOfRange(&'static str),
    /// The named input (strike point, time, ball velocity) is NaN, infinite or out of range.
    #[error("invalid input: {0}")]
    InvalidInput(&'static str),
    /// The planner could not build the named part of the plan.
    #[error("infeasible: {0}")]
    Infeasible(&'static str),
    /// The request cannot be met at its time `t_hit_s` but can at `earliest_t_hit_s`
    /// (s from the same "now"; the earliest feasible time after the requested one) — the
    /// strike planner's answer, so that the strategy can pick another point. `reason`
    /// names the axis that fails at the requested time.
    #[error("infeasible at the requested time: {reason}; earliest {earliest_t_hit_s} s")]
    TimeInfeasible {
        /// Which axis fails at the requested time, and why.
        reason: &'static str,
        /// The earliest strike time, s, at which the same request succeeds.
        earliest_t_hit_s: f64,
    },
}

impl From<InputError> for PlanError {
    fn from(e: InputError) -> Self {
        match e {
            InputError::NonFinite(n) => PlanError::NonFinite(n),
            InputError::NonPositive(n) => PlanError::NonPositive(n),
            InputError::OutOfRange(n) => PlanError::OutOfRange(n),
        }
    }
}

/// Checks that `x` is finite and `> 0` ([`crate::error`], in this stage's error).
#[cfg(feature = "yang")]
pub(crate) fn check_positive<T: Real>(x: T, name: &'static str) -> Result<(), PlanError> {
    Ok(crate::error::check_positive(x, name)?)
}

/// Checks that `x` is finite and in `[lo, hi]`.
#[cfg(feature = "yang")]
pub(crate) fn check_range<T: Real>(
    x: T,
    lo: T,
    hi: T,
    name: &'static str,
) -> Result<(), PlanError> {
    Ok(crate::error::check_range(x, lo, hi, name)?)
}

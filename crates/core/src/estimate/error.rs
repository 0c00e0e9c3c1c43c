//! The error of the estimation stage.

use crate::ball::ModelError;

/// Why an observation, a parameter set or a query was refused by the estimator.
///
/// A refused observation leaves the estimator unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EstimateError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value is outside its valid range.
    InvalidInput(&'static str),
    /// The observation's timestamp is not later than the newest one already taken, or a
    /// query asks for a time before the estimate.
    OutOfOrder,
    /// A query needs an estimate and the estimator has none yet (still buffering frames).
    NotInitialized,
    /// The filter's numbers stopped being finite or its covariance lost positive
    /// definiteness; the estimator has reset itself.
    Diverged,
    /// The ball model was refused.
    Model(ModelError),
}

impl From<ModelError> for EstimateError {
    fn from(e: ModelError) -> Self {
        EstimateError::Model(e)
    }
}

impl core::fmt::Display for EstimateError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EstimateError::NonFinite(n) => write!(f, "{n} is not finite"),
            EstimateError::InvalidInput(n) => write!(f, "{n} is out of range"),
            EstimateError::OutOfOrder => write!(f, "timestamp not after the newest one"),
            EstimateError::NotInitialized => write!(f, "no estimate yet"),
            EstimateError::Diverged => write!(f, "the filter diverged and was reset"),
            EstimateError::Model(e) => write!(f, "ball model: {e}"),
        }
    }
}

impl core::error::Error for EstimateError {}

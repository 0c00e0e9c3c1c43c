//! The error of the prediction stage.

use crate::ball::ModelError;

/// Why a prediction query was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PredictError {
    /// The named input is NaN or infinite.
    NonFinite(&'static str),
    /// The named input is outside its valid range.
    InvalidInput(&'static str),
    /// The ball model, the state or the rollout options were refused.
    Model(ModelError),
}

impl From<ModelError> for PredictError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::NonFinite(n) => PredictError::NonFinite(n),
            other => PredictError::Model(other),
        }
    }
}

impl core::fmt::Display for PredictError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PredictError::NonFinite(n) => write!(f, "{n} is not finite"),
            PredictError::InvalidInput(n) => write!(f, "{n} is out of range"),
            PredictError::Model(e) => write!(f, "ball model: {e}"),
        }
    }
}

impl core::error::Error for PredictError {}

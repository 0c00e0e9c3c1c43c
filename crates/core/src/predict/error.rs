//! The error of the prediction stage.

use crate::ball::ModelError;

/// Why a prediction query was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PredictError {
    /// The named input is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    /// The named input is outside its valid range.
    #[error("{0} is out of range")]
    InvalidInput(&'static str),
    /// The ball model, the state or the rollout options were refused.
    #[error("ball model: {0}")]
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

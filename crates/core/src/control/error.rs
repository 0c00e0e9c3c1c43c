//! The error of the control stage: what refused the controller's configuration or a query,
//! with the refusing stage's error kept as the cause.

use crate::ball::ModelError;
use crate::error::InputError;
use crate::estimate::EstimateError;
use crate::strike::StrikeError;

/// Why the controller (or its replay) refused a configuration or a query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ControlError {
    /// A value of the controller's own configuration or input is invalid (named).
    InvalidInput(&'static str),
    /// The ball model was refused.
    Model(ModelError),
    /// The estimator refused its parameters, or had no usable track for a prediction.
    Estimate(EstimateError),
    /// The gantry limits were refused.
    Limits(InputError),
    /// The strike stage refused its part of the configuration, or found no strike.
    Strike(StrikeError),
    /// The replay's text sink failed.
    Output,
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlError::InvalidInput(n) => write!(f, "invalid input: {n}"),
            ControlError::Model(e) => write!(f, "ball model: {e}"),
            ControlError::Estimate(e) => write!(f, "estimator: {e}"),
            ControlError::Limits(e) => write!(f, "gantry limits: {e}"),
            ControlError::Strike(e) => write!(f, "strike: {e}"),
            ControlError::Output => write!(f, "the output sink failed"),
        }
    }
}

impl core::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            ControlError::Model(e) | ControlError::Limits(e) => Some(e),
            ControlError::Estimate(e) => Some(e),
            ControlError::Strike(e) => Some(e),
            ControlError::InvalidInput(_) | ControlError::Output => None,
        }
    }
}

impl From<EstimateError> for ControlError {
    fn from(e: EstimateError) -> Self {
        ControlError::Estimate(e)
    }
}

impl From<StrikeError> for ControlError {
    fn from(e: StrikeError) -> Self {
        ControlError::Strike(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::error::Error;
    use std::format;

    #[test]
    fn keeps_and_names_the_cause() {
        let e = ControlError::Model(ModelError::NonPositive("mass_kg"));
        assert_eq!(format!("{e}"), "ball model: mass_kg must be > 0");
        assert!(e.source().is_some());
        let e: ControlError = StrikeError::InvalidInput("target").into();
        assert_eq!(e, ControlError::Strike(StrikeError::InvalidInput("target")));
        assert!(ControlError::Output.source().is_none());
    }
}

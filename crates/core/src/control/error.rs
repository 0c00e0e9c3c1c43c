//! The error of the control stage: what refused the controller's configuration or a query,
//! with the refusing stage's error kept as the cause.

use crate::ball::ModelError;
use crate::error::InputError;
use crate::estimate::EstimateError;
use crate::strike::StrikeError;

/// Why the controller (or its replay) refused a configuration or a query.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A value of the controller's own configuration or input is invalid (named).
    #[error("invalid input: {0}")]
    InvalidInput(&'static str),
    /// The ball model was refused.
    #[error("ball model: {0}")]
    Model(#[source] ModelError),
    /// The estimator refused its parameters, or had no usable track for a prediction.
    #[error("estimator: {0}")]
    Estimate(#[from] EstimateError),
    /// The gantry limits were refused.
    #[error("gantry limits: {0}")]
    Limits(#[source] InputError),
    /// The strike stage refused its part of the configuration, or found no strike.
    #[error("strike: {0}")]
    Strike(#[from] StrikeError),
    /// The replay's text sink failed.
    #[error("the output sink failed")]
    Output,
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

//! The one error type of the strike stage.

/// Why a strike query was refused. Every variant names its reason.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum StrikeError {
    /// The input is malformed: empty, mismatched lengths, NaN or infinite values, a
    /// parameter out of its range.
    #[error("invalid input: {0}")]
    InvalidInput(&'static str),
    /// The input is valid but no solution exists within the model or the robot's limits
    /// (net in the way, speed beyond the limit, joint limit, …).
    #[error("infeasible: {0}")]
    Infeasible(&'static str),
    /// An iterative solver hit its iteration cap or stalled before meeting its tolerance.
    #[error("not converged: {0}")]
    NotConverged(&'static str),
}

/// Refuses NaN and infinite scalars.
pub(crate) fn check_finite<T: crate::math::Real>(
    x: T,
    name: &'static str,
) -> Result<(), StrikeError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(StrikeError::InvalidInput(name))
    }
}

/// Refuses NaN, infinite and non-positive scalars.
pub(crate) fn check_positive<T: crate::math::Real>(
    x: T,
    name: &'static str,
) -> Result<(), StrikeError> {
    check_finite(x, name)?;
    if x > T::zero() {
        Ok(())
    } else {
        Err(StrikeError::InvalidInput(name))
    }
}

/// Refuses NaN, infinite and non-finite vector components.
pub(crate) fn check_finite3<T: crate::math::Real>(
    v: &crate::math::Vec3<T>,
    name: &'static str,
) -> Result<(), StrikeError> {
    if crate::math::finite3(v) {
        Ok(())
    } else {
        Err(StrikeError::InvalidInput(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::format;

    #[test]
    fn display_names_the_reason() {
        let e = StrikeError::Infeasible("net in the way");
        assert_eq!(format!("{e}"), "infeasible: net in the way");
        assert_eq!(
            format!("{}", StrikeError::InvalidInput("x")),
            "invalid input: x"
        );
        assert_eq!(
            format!("{}", StrikeError::NotConverged("y")),
            "not converged: y"
        );
    }
}

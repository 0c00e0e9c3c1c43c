//! The error kinds every stage shares: what is wrong with one named input value.
//!
//! Each stage's error ([`crate::ball::ModelError`], [`crate::plan::PlanError`],
//! [`crate::pulse::PulseError`], …) uses the same variant names for the same meaning
//! (`NonFinite`, `NonPositive`, `OutOfRange`, `InvalidInput`) and converts an
//! [`InputError`] into its variant of the same name, so a check written once here is reported
//! in the caller's stage.

use crate::math::Real;

/// A named input value that is refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The value is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    /// The value must be strictly positive.
    #[error("{0} must be > 0")]
    NonPositive(&'static str),
    /// The value lies outside its allowed range.
    #[error("{0} is out of range")]
    OutOfRange(&'static str),
}

/// `x` must be finite.
pub(crate) fn check_finite<T: Real>(x: T, name: &'static str) -> Result<(), InputError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(InputError::NonFinite(name))
    }
}

/// `x` must be finite and > 0.
pub(crate) fn check_positive<T: Real>(x: T, name: &'static str) -> Result<(), InputError> {
    check_finite(x, name)?;
    if x > T::zero() {
        Ok(())
    } else {
        Err(InputError::NonPositive(name))
    }
}

/// `x` must be finite and in `[lo, hi]`.
pub(crate) fn check_range<T: Real>(
    x: T,
    lo: T,
    hi: T,
    name: &'static str,
) -> Result<(), InputError> {
    check_finite(x, name)?;
    if x >= lo && x <= hi {
        Ok(())
    } else {
        Err(InputError::OutOfRange(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::format;

    #[test]
    fn checks_name_the_value() {
        assert_eq!(check_finite(f64::NAN, "a"), Err(InputError::NonFinite("a")));
        assert_eq!(
            check_positive(0.0_f32, "b"),
            Err(InputError::NonPositive("b"))
        );
        assert_eq!(
            check_positive(f64::INFINITY, "b"),
            Err(InputError::NonFinite("b"))
        );
        assert_eq!(
            check_range(2.0_f64, 0.0, 1.0, "c"),
            Err(InputError::OutOfRange("c"))
        );
        assert_eq!(check_range(1.0_f64, 0.0, 1.0, "c"), Ok(()));
        assert_eq!(
            format!("{}", InputError::OutOfRange("x")),
            "x is out of range"
        );
    }
}

//! The error of model parameters and of model queries.

/// Why a parameter set or a state was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ModelError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value must be strictly positive.
    NonPositive(&'static str),
    /// The named value is outside its physical range.
    OutOfRange(&'static str),
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::NonFinite(n) => write!(f, "{n} is not finite"),
            ModelError::NonPositive(n) => write!(f, "{n} must be > 0"),
            ModelError::OutOfRange(n) => write!(f, "{n} is out of range"),
        }
    }
}

impl core::error::Error for ModelError {}

/// Checks that `x` is finite.
pub(crate) fn check_finite<T: crate::math::Real>(
    x: T,
    name: &'static str,
) -> Result<(), ModelError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NonFinite(name))
    }
}

/// Checks that `x` is finite and `> 0`.
pub(crate) fn check_positive<T: crate::math::Real>(
    x: T,
    name: &'static str,
) -> Result<(), ModelError> {
    check_finite(x, name)?;
    if x > T::zero() {
        Ok(())
    } else {
        Err(ModelError::NonPositive(name))
    }
}

/// Checks that `x` is finite and in `[lo, hi]`.
pub(crate) fn check_range<T: crate::math::Real>(
    x: T,
    lo: T,
    hi: T,
    name: &'static str,
) -> Result<(), ModelError> {
    check_finite(x, name)?;
    if x >= lo && x <= hi {
        Ok(())
    } else {
        Err(ModelError::OutOfRange(name))
    }
}

//! The error of model parameters and of model queries.
//!
//! A refused parameter or state is one named value that is not finite, not positive or out of
//! range: the core's shared [`InputError`](crate::error::InputError), under the ball stage's
//! name.

/// Why a parameter set or a state was refused (the shared [`crate::error::InputError`]).
pub use crate::error::InputError as ModelError;

pub(crate) use crate::error::{check_finite, check_positive, check_range};

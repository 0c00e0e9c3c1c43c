//! The error of the drive stage.

use crate::pulse::PulseError;

/// Why a driver configuration or an update was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DriveError {
    /// The named configuration value is invalid.
    #[error("invalid drive configuration: {0}")]
    Config(&'static str),
    /// The pulse stage refused a configuration or a window's motion.
    #[error("pulse stage: {0}")]
    Pulse(#[from] PulseError),
    /// The tick time went backwards.
    #[error("the tick time went backwards")]
    TimeReversed,
}

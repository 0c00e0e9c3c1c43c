//! The error of the drive stage.

use crate::pulse::PulseError;

/// Why a driver configuration or an update was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DriveError {
    /// The named configuration value is invalid.
    Config(&'static str),
    /// The pulse stage refused a configuration or a window's motion.
    Pulse(PulseError),
    /// The tick time went backwards.
    TimeReversed,
}

impl core::fmt::Display for DriveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DriveError::Config(n) => write!(f, "invalid drive configuration: {n}"),
            DriveError::Pulse(e) => write!(f, "pulse stage: {e}"),
            DriveError::TimeReversed => write!(f, "the tick time went backwards"),
        }
    }
}

impl core::error::Error for DriveError {}

impl From<PulseError> for DriveError {
    fn from(e: PulseError) -> Self {
        DriveError::Pulse(e)
    }
}

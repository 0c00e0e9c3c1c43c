//! The error of the pulse stage.

/// Why a configuration, a trajectory or an emitted step sequence was refused.
///
/// Every variant carries a static description of *what* failed; the step generators stop at
/// the first error and keep returning it (they never skip or drop a step silently).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PulseError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value is outside its range (zero, negative, too large, inconsistent).
    OutOfRange(&'static str),
    /// The trajectory cannot be turned into steps (empty, before time 0, too long for the
    /// tick counter or for the scalar type's resolution).
    InvalidTrajectory(&'static str),
    /// Two consecutive steps in the same direction are closer than the minimum step
    /// interval (the motion demands more than the maximum step rate).
    StepRate(&'static str),
    /// A step after a direction reversal comes sooner than pulse width + direction set-up
    /// after the previous (opposite) step, and the pair could not be cancelled.
    DirectionSetup(&'static str),
    /// [`verify_steps`](super::verify_steps) found a step sequence that breaks the stated
    /// bound.
    Verify(&'static str),
}

impl core::fmt::Display for PulseError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PulseError::NonFinite(n) => write!(f, "{n} is not finite"),
            PulseError::OutOfRange(n) => write!(f, "{n} is out of range"),
            PulseError::InvalidTrajectory(n) => write!(f, "invalid trajectory: {n}"),
            PulseError::StepRate(n) => write!(f, "step rate exceeded: {n}"),
            PulseError::DirectionSetup(n) => write!(f, "direction set-up violated: {n}"),
            PulseError::Verify(n) => write!(f, "step verification failed: {n}"),
        }
    }
}

impl core::error::Error for PulseError {}

//! The error of the pulse stage.

/// Why a configuration, a trajectory or an emitted step sequence was refused.
///
/// Every variant carries a static description of *what* failed; the step generators stop at
/// the first error and keep returning it (they never skip or drop a step silently).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PulseError {
    /// The named value is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    /// The named value is outside its range (zero, negative, too large, inconsistent).
    #[error("{0} is out of range")]
    OutOfRange(&'static str),
    /// The trajectory cannot be turned into steps (empty, before time 0, too long for the
    /// tick counter or for the scalar type's resolution).
    #[error("invalid trajectory: {0}")]
    InvalidTrajectory(&'static str),
    /// Two consecutive steps in the same direction are closer than the minimum step
    /// interval (the motion demands more than the maximum step rate).
    #[error("step rate exceeded: {0}")]
    StepRate(&'static str),
    /// A step after a direction reversal comes sooner than pulse width + direction set-up
    /// after the previous (opposite) step, and the pair could not be cancelled.
    #[error("direction set-up violated: {0}")]
    DirectionSetup(&'static str),
    /// [`verify_steps`](super::verify_steps) found a step sequence that breaks the stated
    /// bound.
    #[error("step verification failed: {0}")]
    Verify(&'static str),
}

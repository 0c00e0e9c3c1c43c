//! The step event: what the step-time search ([`super::step_times`]) produces and the
//! generator ([`super::stepper`]) emits. Its own module so that the two depend on it, not on
//! each other.

/// One step: the timer tick of its rising edge and its direction (`true`: motor count + 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct StepEvent {
    /// Tick of the rising edge (trajectory time 0 is tick
    /// [`StepGenerator::with_epoch_tick`](super::StepGenerator::with_epoch_tick), default 0).
    pub tick: u64,
    /// Direction: `true` increases the motor step count.
    pub dir: bool,
}

//! Timing of a step/direction output: the timer tick and the driver's limits, in ticks.

use super::error::PulseError;

/// The timer and driver timing of one stepper output.
///
/// All durations are whole timer ticks. A step is a pulse: the step line goes high at the
/// step's tick and low `pulse_ticks` later; it then stays low for at least `pulse_ticks`
/// (so `min_interval_ticks ≥ 2 · pulse_ticks`). The direction line changes when the step
/// line falls and must be stable `dir_setup_ticks` before the next rising edge.
///
/// Derived limits:
/// - [`StepperConfig::step_interval_ticks`] `= max(min_interval_ticks, ⌈tick_hz / max_step_rate_hz⌉)`:
///   the smallest tick distance between two consecutive emitted steps;
/// - [`StepperConfig::reversal_ticks`] `= max(min_interval_ticks, pulse_ticks + dir_setup_ticks)`:
///   the smallest distance between a step and the next one in the other direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepperConfig {
    /// Timer frequency, Hz (1 000 000: 1 µs ticks).
    pub tick_hz: u32,
    /// Minimum step pulse width (high time, and minimum low time), ticks ≥ 1.
    pub pulse_ticks: u32,
    /// Minimum distance between two rising edges, ticks ≥ 2 · `pulse_ticks`.
    pub min_interval_ticks: u32,
    /// Direction set-up time before the first rising edge after a reversal, ticks.
    pub dir_setup_ticks: u32,
    /// Maximum step rate, steps/s ≥ 1.
    pub max_step_rate_hz: u32,
}

impl Default for StepperConfig {
    /// 1 µs ticks, 2 µs pulses, ≥ 4 µs between steps, 2 µs direction set-up, ≤ 200 kHz.
    fn default() -> Self {
        Self {
            tick_hz: 1_000_000,
            pulse_ticks: 2,
            min_interval_ticks: 4,
            dir_setup_ticks: 2,
            max_step_rate_hz: 200_000,
        }
    }
}

impl StepperConfig {
    /// The same configuration with another timer frequency.
    #[must_use]
    pub fn with_tick_hz(mut self, tick_hz: u32) -> Self {
        self.tick_hz = tick_hz;
        self
    }

    /// The same configuration with another pulse width.
    #[must_use]
    pub fn with_pulse_ticks(mut self, ticks: u32) -> Self {
        self.pulse_ticks = ticks;
        self
    }

    /// The same configuration with another minimum step interval.
    #[must_use]
    pub fn with_min_interval_ticks(mut self, ticks: u32) -> Self {
        self.min_interval_ticks = ticks;
        self
    }

    /// The same configuration with another direction set-up time.
    #[must_use]
    pub fn with_dir_setup_ticks(mut self, ticks: u32) -> Self {
        self.dir_setup_ticks = ticks;
        self
    }

    /// The same configuration with another maximum step rate.
    #[must_use]
    pub fn with_max_step_rate_hz(mut self, hz: u32) -> Self {
        self.max_step_rate_hz = hz;
        self
    }

    /// One tick, s.
    pub fn tick_s(&self) -> f64 {
        1.0 / f64::from(self.tick_hz)
    }

    /// Smallest tick distance between two consecutive emitted steps (same direction).
    pub fn step_interval_ticks(&self) -> u64 {
        let rate = u64::from(self.max_step_rate_hz.max(1));
        let by_rate = u64::from(self.tick_hz).div_ceil(rate);
        by_rate.max(u64::from(self.min_interval_ticks))
    }

    /// Smallest tick distance between a step and the next one in the opposite direction:
    /// the pulse, then the direction set-up, and never less than the minimum interval.
    pub fn reversal_ticks(&self) -> u64 {
        let setup = u64::from(self.pulse_ticks) + u64::from(self.dir_setup_ticks);
        setup.max(u64::from(self.min_interval_ticks))
    }

    /// Checks that every count is in range.
    pub fn validate(&self) -> Result<(), PulseError> {
        if self.tick_hz == 0 {
            return Err(PulseError::OutOfRange("stepper tick_hz must be >= 1"));
        }
        if self.pulse_ticks == 0 {
            return Err(PulseError::OutOfRange("stepper pulse_ticks must be >= 1"));
        }
        if u64::from(self.min_interval_ticks) < 2 * u64::from(self.pulse_ticks) {
            return Err(PulseError::OutOfRange(
                "stepper min_interval_ticks must be >= 2 * pulse_ticks",
            ));
        }
        if self.max_step_rate_hz == 0 {
            return Err(PulseError::OutOfRange(
                "stepper max_step_rate_hz must be >= 1",
            ));
        }
        if self.reversal_ticks() > u64::from(u32::MAX) {
            return Err(PulseError::OutOfRange(
                "stepper pulse_ticks + dir_setup_ticks overflow",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_limits() {
        let c = StepperConfig::default();
        c.validate().expect("valid");
        assert_eq!(c.step_interval_ticks(), 5); // 200 kHz at 1 MHz
        assert_eq!(c.reversal_ticks(), 4);
        let c = c.with_max_step_rate_hz(300_000).with_dir_setup_ticks(7);
        assert_eq!(c.step_interval_ticks(), 4); // ⌈3.33⌉ = 4 = min interval
        assert_eq!(c.reversal_ticks(), 9);
        assert!((c.tick_s() - 1e-6).abs() < 1e-18);
    }

    #[test]
    fn invalid_configs_are_named() {
        let c = StepperConfig::default();
        assert!(matches!(
            c.with_tick_hz(0).validate(),
            Err(PulseError::OutOfRange(_))
        ));
        assert!(matches!(
            c.with_pulse_ticks(0).validate(),
            Err(PulseError::OutOfRange(_))
        ));
        assert!(matches!(
            c.with_pulse_ticks(3).validate(),
            Err(PulseError::OutOfRange(_))
        ));
        assert!(matches!(
            c.with_max_step_rate_hz(0).validate(),
            Err(PulseError::OutOfRange(_))
        ));
    }
}

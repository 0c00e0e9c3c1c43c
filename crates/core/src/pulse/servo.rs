//! Servo axes (velocity mode through a motion card): velocity commands at the servo rate.
//!
//! Each period `[t, t + T]` the command is
//! `v = sat_a(sat_v(ff + clamp(kp · (p(t) − measured), ±max_correction)))` with the
//! feed-forward `ff = (p(t + T) − p(t)) / T` — the plan's mean velocity over the period,
//! which a velocity-mode drive integrates back into exactly the planned displacement —
//! `sat_v` the axis velocity limit and `sat_a` the change limit `max_accel · T` per period.
//! Every saturation is flagged in the command. The update is infallible: non-finite inputs
//! ramp the command to zero within the acceleration limit and raise
//! [`Saturation::invalid_input`].

use super::error::PulseError;
use super::scaling::AxisScaling;
use crate::math::{Real, lit};
use crate::motion::AxisTrajectory;

/// Configuration of one servo axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoConfig<T: Real> {
    /// Servo (command) rate, Hz, e.g. 1000.
    pub rate_hz: u32,
    /// Proportional position gain, 1/s (`kp · T ≤ 1`: the discrete loop never overshoots).
    pub kp: T,
    /// Clamp of the correction term `kp · error`, units/s (≥ 0).
    pub max_correction: T,
    /// Axis velocity limit, units/s (> 0).
    pub max_velocity: T,
    /// Limit of the command's change per period divided by the period, units/s² (> 0).
    pub max_accel: T,
    /// Axis units → motion-card counts.
    pub scaling: AxisScaling<T>,
}

impl<T: Real> ServoConfig<T> {
    /// 1 kHz, `kp` = 50/s, correction ≤ 0.1 units/s, with the given limits and scaling.
    pub fn new(max_velocity: T, max_accel: T, scaling: AxisScaling<T>) -> Self {
        Self {
            rate_hz: 1000,
            kp: lit(50.0),
            max_correction: lit(0.1),
            max_velocity,
            max_accel,
            scaling,
        }
    }

    /// The same configuration at another servo rate.
    #[must_use]
    pub fn with_rate_hz(mut self, hz: u32) -> Self {
        self.rate_hz = hz;
        self
    }

    /// The same configuration with another gain and correction clamp.
    #[must_use]
    pub fn with_correction(mut self, kp: T, max_correction: T) -> Self {
        self.kp = kp;
        self.max_correction = max_correction;
        self
    }

    /// The servo period, s.
    pub fn period_s(&self) -> T {
        lit(1.0 / f64::from(self.rate_hz.max(1)))
    }

    /// Checks ranges and finiteness.
    pub fn validate(&self) -> Result<(), PulseError> {
        if self.rate_hz == 0 {
            return Err(PulseError::OutOfRange("servo rate_hz must be >= 1"));
        }
        for (x, name) in [
            (self.kp, "servo kp"),
            (self.max_correction, "servo max_correction"),
            (self.max_velocity, "servo max_velocity"),
            (self.max_accel, "servo max_accel"),
        ] {
            if !x.is_finite() {
                return Err(PulseError::NonFinite(name));
            }
        }
        if self.kp < T::zero() || self.kp * self.period_s() > T::one() {
            return Err(PulseError::OutOfRange("servo kp must be in [0, rate_hz]"));
        }
        if self.max_correction < T::zero() {
            return Err(PulseError::OutOfRange("servo max_correction must be >= 0"));
        }
        if self.max_velocity <= T::zero() {
            return Err(PulseError::OutOfRange("servo max_velocity must be > 0"));
        }
        if self.max_accel <= T::zero() {
            return Err(PulseError::OutOfRange("servo max_accel must be > 0"));
        }
        self.scaling.validate()
    }
}

/// Which limits shaped a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Saturation {
    /// The correction `kp · error` was clamped to `±max_correction`.
    pub correction: bool,
    /// The command was clamped to `±max_velocity`.
    pub velocity: bool,
    /// The command's change was clamped to `±max_accel · T`.
    pub accel: bool,
    /// An input was NaN or infinite; the command ramps to zero.
    pub invalid_input: bool,
}

impl Saturation {
    /// `true` when any limit acted.
    pub fn any(&self) -> bool {
        self.correction || self.velocity || self.accel || self.invalid_input
    }
}

/// One velocity command, for the period starting at `t_s`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ServoCommand<T: Real> {
    /// Start of the period, s.
    pub t_s: T,
    /// Commanded velocity, axis units/s.
    pub velocity: T,
    /// The same in motion-card counts/s (scaling and direction applied).
    pub counts_per_s: T,
    /// The feed-forward term (plan's mean velocity over the period), units/s.
    pub feed_forward: T,
    /// The correction term after its clamp, units/s.
    pub correction: T,
    /// Which limits acted.
    pub saturation: Saturation,
}

/// The state of one servo axis: the last command (for the acceleration limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoAxis<T: Real> {
    config: ServoConfig<T>,
    period: T,
    last_velocity: T,
}

impl<T: Real> ServoAxis<T> {
    /// A servo axis at rest (last command 0).
    pub fn new(config: ServoConfig<T>) -> Result<Self, PulseError> {
        config.validate()?;
        Ok(Self {
            config,
            period: config.period_s(),
            last_velocity: T::zero(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ServoConfig<T> {
        &self.config
    }

    /// The last commanded velocity, units/s.
    pub fn last_velocity(&self) -> T {
        self.last_velocity
    }

    /// Sets the last command (e.g. the drive's current velocity at a hand-over); clamped to
    /// the velocity limit, 0 when not finite.
    pub fn reset(&mut self, velocity: T) {
        let v = if velocity.is_finite() {
            velocity
        } else {
            T::zero()
        };
        let vmax = self.config.max_velocity;
        self.last_velocity = v.max(-vmax).min(vmax);
    }

    /// The command for the period starting at `t_s`, from the plan and the measured
    /// position (axis units).
    pub fn command<const N: usize>(
        &mut self,
        plan: &AxisTrajectory<T, N>,
        t_s: T,
        measured_pos: T,
    ) -> ServoCommand<T> {
        let now = plan.at_time(t_s).pos;
        let next = plan.at_time(t_s + self.period).pos;
        self.update(t_s, now, next, measured_pos)
    }

    /// The command from the planned positions at the period's start and end and the
    /// measured position.
    pub fn update(
        &mut self,
        t_s: T,
        planned_now: T,
        planned_next: T,
        measured_pos: T,
    ) -> ServoCommand<T> {
        let c = &self.config;
        let dv = c.max_accel * self.period;
        let mut sat = Saturation::default();
        let ff = (planned_next - planned_now) / self.period;
        let err = planned_now - measured_pos;
        let (ff, correction, target) = if ff.is_finite() && err.is_finite() {
            let raw = c.kp * err;
            let corr = raw.max(-c.max_correction).min(c.max_correction);
            sat.correction = corr != raw;
            (ff, corr, ff + corr)
        } else {
            sat.invalid_input = true;
            (T::zero(), T::zero(), T::zero())
        };
        let limited = target.max(-c.max_velocity).min(c.max_velocity);
        sat.velocity = limited != target;
        let lo = self.last_velocity - dv;
        let hi = self.last_velocity + dv;
        let v = limited.max(lo).min(hi);
        sat.accel = v != limited;
        self.last_velocity = v;
        ServoCommand {
            t_s,
            velocity: v,
            counts_per_s: c.scaling.to_steps(v),
            feed_forward: ff,
            correction,
            saturation: sat,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::{AxisState, Piece};

    /// 1 m/s² up to 0.5 m/s, cruise, −1 m/s² down (0.5 s + 0.5 s + 0.5 s).
    fn plan<T: Real>() -> AxisTrajectory<T, 4> {
        let mut a = AxisTrajectory::<T, 4>::new();
        let mut s = AxisState::default();
        for (i, acc) in [1.0, 0.0, -1.0].into_iter().enumerate() {
            s.acc = lit(acc);
            let p = Piece::from_state(lit(0.5 * i as f64), lit(0.5), s, T::zero());
            a.push(p).expect("fits");
            s = p.end();
        }
        a
    }

    /// A velocity-mode drive integrating the commands (exact over each period).
    fn tracks_the_plan<T: Real>(tol: f64) {
        let scaling = AxisScaling::linear(10_000, 1, T::one(), lit(0.01));
        let cfg = ServoConfig::new(lit(2.0), lit(20.0), scaling);
        let mut axis = ServoAxis::new(cfg).expect("valid");
        let traj = plan::<T>();
        let period = cfg.period_s();
        let mut x = lit::<T>(0.002); // 2 mm initial error
        let mut worst_late = 0.0f64;
        for k in 0..2000 {
            let t = period * lit(k as f64);
            let cmd = axis.command(&traj, t, x);
            assert!(cmd.velocity.abs() <= cfg.max_velocity);
            x += cmd.velocity * period;
            if k > 300 {
                let e = crate::math::to_f64((traj.at_time(t + period).pos - x).abs());
                worst_late = worst_late.max(e);
            }
            assert!(
                (cmd.counts_per_s - cmd.velocity * lit(1e6)).abs()
                    <= lit::<T>(1e-3) * (T::one() + cmd.counts_per_s.abs())
            );
        }
        // The correction removed the error (50/s gain: e·(1 − 0.05)^k).
        assert!(worst_late < tol, "tracking error {worst_late}");
    }

    #[test]
    fn tracks_f64() {
        tracks_the_plan::<f64>(1e-9);
    }

    #[test]
    fn tracks_f32() {
        tracks_the_plan::<f32>(1e-5);
    }

    #[test]
    fn limits_are_flagged() {
        let scaling = AxisScaling::<f64>::from_steps_per_unit(1000.0);
        let cfg = ServoConfig::new(1.0, 10.0, scaling).with_correction(100.0, 0.2);
        let mut axis = ServoAxis::new(cfg).expect("valid");
        // Huge error: correction clamped; first period also acceleration-limited.
        let c = axis.update(0.0, 0.0, 0.0, -1.0);
        assert!(c.saturation.correction && c.saturation.accel && !c.saturation.velocity);
        assert!((c.velocity - 0.01).abs() < 1e-12);
        // Plan faster than the axis: velocity clamp.
        axis.reset(1.0);
        let c = axis.update(0.0, 0.0, 0.005, 0.0);
        assert!(c.saturation.velocity && (c.velocity - 1.0).abs() < 1e-12);
        // NaN measurement: ramps down, flagged.
        let c = axis.update(0.0, 0.0, 0.0, f64::NAN);
        assert!(c.saturation.invalid_input && (c.velocity - 0.99).abs() < 1e-12);
        assert!(c.velocity.is_finite());
    }

    #[test]
    fn invalid_configs_are_named() {
        let scaling = AxisScaling::<f64>::from_steps_per_unit(1000.0);
        let ok = ServoConfig::new(1.0, 10.0, scaling);
        assert!(ok.validate().is_ok());
        assert!(matches!(
            ok.with_rate_hz(0).validate(),
            Err(PulseError::OutOfRange(_))
        ));
        assert!(matches!(
            ok.with_correction(2000.0, 0.1).validate(),
            Err(PulseError::OutOfRange(_))
        ));
        assert!(matches!(
            ok.with_correction(f64::NAN, 0.1).validate(),
            Err(PulseError::NonFinite(_))
        ));
        let mut bad = ok;
        bad.max_accel = 0.0;
        assert!(matches!(bad.validate(), Err(PulseError::OutOfRange(_))));
    }
}

//! The wire's types to and from the core's (any scalar: the device runs `f32`, the host
//! `f64`). Numbers travel as `f32`.

use pingpong_core::control::{self, AbandonReason, ControllerConfig, StrikeInfo};
use pingpong_core::drive::{
    AxisDriveConfig, AxisOutput, DriveConfig, ServoAxisConfig, StepperAxisConfig,
};
use pingpong_core::math::{Real, Vec3, lit, to_f64};
use pingpong_core::pulse::{AxisScaling, ServoConfig, StepperConfig};
use pingpong_core::strike::{FuzzyParams, MarginParams, Strategy, StrategyKind};

use crate::WireError;
use crate::message::{
    AxisCommand, AxisDriveSpec, ControlEvent, Phase, ServoSpec, StepperSpec, StrategySpec,
    StrategySpecKind, Strike,
};

/// A core scalar as it travels.
pub fn wire<T: Real>(x: T) -> f32 {
    to_f64(x) as f32
}

/// A travelled number as a core scalar.
pub fn core<T: Real>(x: f32) -> T {
    lit(f64::from(x))
}

fn vec3<T: Real>(v: &Vec3<T>) -> [f32; 3] {
    [wire(v.x), wire(v.y), wire(v.z)]
}

fn vec3_core<T: Real>(v: [f32; 3]) -> Vec3<T> {
    Vec3::new(core(v[0]), core(v[1]), core(v[2]))
}

impl From<control::Phase> for Phase {
    fn from(p: control::Phase) -> Self {
        match p {
            control::Phase::Waiting => Phase::Waiting,
            control::Phase::Tracking => Phase::Tracking,
            control::Phase::Approach => Phase::Approach,
            control::Phase::FollowThrough => Phase::FollowThrough,
            control::Phase::Return => Phase::Return,
            control::Phase::EStop => Phase::EStop,
        }
    }
}

impl From<Phase> for control::Phase {
    fn from(p: Phase) -> Self {
        match p {
            Phase::Waiting => control::Phase::Waiting,
            Phase::Tracking => control::Phase::Tracking,
            Phase::Approach => control::Phase::Approach,
            Phase::FollowThrough => control::Phase::FollowThrough,
            Phase::Return => control::Phase::Return,
            Phase::EStop => control::Phase::EStop,
        }
    }
}

impl From<control::ControlEvent> for ControlEvent {
    fn from(e: control::ControlEvent) -> Self {
        use control::ControlEvent as C;
        match e {
            C::Tracking => ControlEvent::Tracking,
            C::Planned => ControlEvent::Planned,
            C::Hit => ControlEvent::Hit,
            C::Abandoned(AbandonReason::Unreachable) => ControlEvent::AbandonedUnreachable,
            C::Abandoned(AbandonReason::LostFrames) => ControlEvent::AbandonedLostFrames,
            C::Abandoned(AbandonReason::BallGone) => ControlEvent::AbandonedBallGone,
            C::Prepositioned => ControlEvent::Prepositioned,
            C::Home => ControlEvent::Home,
            C::EStop => ControlEvent::EStop,
            C::FrameRefused => ControlEvent::FrameRefused,
        }
    }
}

impl From<ControlEvent> for control::ControlEvent {
    fn from(e: ControlEvent) -> Self {
        use control::ControlEvent as C;
        match e {
            ControlEvent::Tracking => C::Tracking,
            ControlEvent::Planned => C::Planned,
            ControlEvent::Hit => C::Hit,
            ControlEvent::AbandonedUnreachable => C::Abandoned(AbandonReason::Unreachable),
            ControlEvent::AbandonedLostFrames => C::Abandoned(AbandonReason::LostFrames),
            ControlEvent::AbandonedBallGone => C::Abandoned(AbandonReason::BallGone),
            ControlEvent::Prepositioned => C::Prepositioned,
            ControlEvent::Home => C::Home,
            ControlEvent::EStop => C::EStop,
            ControlEvent::FrameRefused => C::FrameRefused,
        }
    }
}

impl From<StrategyKind> for StrategySpecKind {
    fn from(k: StrategyKind) -> Self {
        match k {
            StrategyKind::Fuzzy => StrategySpecKind::Fuzzy,
            StrategyKind::FixedHeight => StrategySpecKind::FixedHeight,
            StrategyKind::VirtualPlane => StrategySpecKind::VirtualPlane,
            StrategyKind::Margin => StrategySpecKind::Margin,
        }
    }
}

impl From<StrategySpecKind> for StrategyKind {
    fn from(k: StrategySpecKind) -> Self {
        match k {
            StrategySpecKind::Fuzzy => StrategyKind::Fuzzy,
            StrategySpecKind::FixedHeight => StrategyKind::FixedHeight,
            StrategySpecKind::VirtualPlane => StrategyKind::VirtualPlane,
            StrategySpecKind::Margin => StrategyKind::Margin,
        }
    }
}

/// A core axis output as it travels.
pub fn axis_command<T: Real>(o: &AxisOutput<T>) -> AxisCommand {
    match o {
        AxisOutput::Steps(n) => AxisCommand::Steps(*n),
        AxisOutput::Velocity(c) => AxisCommand::Velocity(wire(c.velocity)),
    }
}

/// A strategy as a session carries it; the fuzzy decision only with its default parameters
/// (the wire does not carry them).
pub fn strategy_spec<T: Real>(s: &Strategy<T>) -> Result<StrategySpec, WireError> {
    match s {
        Strategy::FixedHeight { z_m } => Ok(StrategySpec::FixedHeight { z_m: wire(*z_m) }),
        Strategy::VirtualPlane { y_m } => Ok(StrategySpec::VirtualPlane { y_m: wire(*y_m) }),
        Strategy::Fuzzy(p) if *p == FuzzyParams::default() => Ok(StrategySpec::Fuzzy),
        Strategy::Fuzzy(_) => Err(WireError::OutOfRange(
            "the fuzzy strategy travels with its default parameters only",
        )),
        Strategy::Margin(p) if *p == MarginParams::default() => Ok(StrategySpec::Margin),
        Strategy::Margin(_) => Err(WireError::OutOfRange(
            "the margin strategy travels with its default parameters only",
        )),
    }
}

/// The strategy a session runs.
pub fn strategy<T: Real>(s: StrategySpec) -> Strategy<T> {
    match s {
        StrategySpec::Fuzzy => Strategy::Fuzzy(FuzzyParams::default()),
        StrategySpec::Margin => Strategy::Margin(MarginParams::default()),
        StrategySpec::FixedHeight { z_m } => Strategy::FixedHeight { z_m: core(z_m) },
        StrategySpec::VirtualPlane { y_m } => Strategy::VirtualPlane { y_m: core(y_m) },
    }
}

/// The controller configuration of a session: `base` with the session's strategy.
pub fn session_config<T: Real>(base: &ControllerConfig<T>, s: StrategySpec) -> ControllerConfig<T> {
    let mut c = *base;
    c.strategy = strategy(s);
    c
}

/// A drive configuration as a session carries it.
pub fn drive_spec<T: Real>(cfg: &DriveConfig<T>) -> [AxisDriveSpec; crate::AXES] {
    cfg.axes.map(|a| match a {
        AxisDriveConfig::Stepper(s) => AxisDriveSpec::Stepper(StepperSpec {
            full_steps_per_rev: s.scaling.full_steps_per_rev,
            microsteps: s.scaling.microsteps,
            gear_ratio: wire(s.scaling.gear_ratio),
            units_per_rev: wire(s.scaling.units_per_rev),
            invert: s.scaling.invert,
            tick_hz: s.timing.tick_hz,
            pulse_ticks: s.timing.pulse_ticks,
            min_interval_ticks: s.timing.min_interval_ticks,
            dir_setup_ticks: s.timing.dir_setup_ticks,
            max_step_rate_hz: s.timing.max_step_rate_hz,
        }),
        AxisDriveConfig::Servo(s) => AxisDriveSpec::Servo(ServoSpec {
            rate_hz: s.servo.rate_hz,
            kp: wire(s.servo.kp),
            max_correction: wire(s.servo.max_correction),
            max_velocity: wire(s.servo.max_velocity),
            max_accel: wire(s.servo.max_accel),
            full_steps_per_rev: s.servo.scaling.full_steps_per_rev,
            microsteps: s.servo.scaling.microsteps,
            gear_ratio: wire(s.servo.scaling.gear_ratio),
            units_per_rev: wire(s.servo.scaling.units_per_rev),
            invert: s.servo.scaling.invert,
            delay_s: wire(s.delay_s),
            time_constant_s: wire(s.time_constant_s),
        }),
    })
}

/// The drive configuration of a session (validated by the drivers when they are built).
pub fn drive_config<T: Real>(
    axes: &[AxisDriveSpec; crate::AXES],
    period_us: u32,
) -> DriveConfig<T> {
    let scaling = |full, micro, gear, units, invert| AxisScaling {
        full_steps_per_rev: full,
        microsteps: micro,
        gear_ratio: core(gear),
        units_per_rev: core(units),
        invert,
    };
    DriveConfig {
        axes: axes.map(|a| match a {
            AxisDriveSpec::Stepper(s) => AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling: scaling(
                    s.full_steps_per_rev,
                    s.microsteps,
                    s.gear_ratio,
                    s.units_per_rev,
                    s.invert,
                ),
                timing: StepperConfig {
                    tick_hz: s.tick_hz,
                    pulse_ticks: s.pulse_ticks,
                    min_interval_ticks: s.min_interval_ticks,
                    dir_setup_ticks: s.dir_setup_ticks,
                    max_step_rate_hz: s.max_step_rate_hz,
                },
            }),
            AxisDriveSpec::Servo(s) => AxisDriveConfig::Servo(ServoAxisConfig {
                servo: ServoConfig {
                    rate_hz: s.rate_hz,
                    kp: core(s.kp),
                    max_correction: core(s.max_correction),
                    max_velocity: core(s.max_velocity),
                    max_accel: core(s.max_accel),
                    scaling: scaling(
                        s.full_steps_per_rev,
                        s.microsteps,
                        s.gear_ratio,
                        s.units_per_rev,
                        s.invert,
                    ),
                },
                delay_s: core(s.delay_s),
                time_constant_s: core(s.time_constant_s),
            }),
        }),
        period_us,
    }
}

/// A strike as it travels.
pub fn strike<T: Real>(s: &StrikeInfo<T>) -> Strike {
    Strike {
        t_hit_us: s.t_hit_us,
        pose: s.pose.map(wire),
        paddle_velocity: vec3(&s.paddle_velocity),
        ball: [vec3(&s.ball.pos), vec3(&s.ball.vel), vec3(&s.ball.spin)],
        outgoing_velocity: vec3(&s.outgoing_velocity),
        strategy: s.strategy.into(),
    }
}

/// A travelled strike in the core's type.
pub fn strike_info<T: Real>(s: &Strike) -> StrikeInfo<T> {
    let [p, v, w] = s.ball;
    StrikeInfo {
        t_hit_us: s.t_hit_us,
        pose: s.pose.map(core),
        paddle_velocity: vec3_core(s.paddle_velocity),
        ball: pingpong_core::ball::BallState::new(vec3_core(p), vec3_core(v), vec3_core(w)),
        outgoing_velocity: vec3_core(s.outgoing_velocity),
        strategy: s.strategy.into(),
    }
}

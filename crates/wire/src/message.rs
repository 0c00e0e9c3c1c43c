//! The messages (protocol [`crate::VERSION`]). Units SI (m, rad, s; times in µs of the
//! controller's clock); positions in the table frame T, axis coordinates in the robot
//! frame M (`[X, Y, Z, S, P]`).

use serde::{Deserialize, Serialize};

use crate::{Refusal, WireError};

/// Axes of the gantry.
pub const AXES: usize = pingpong_core::robot::AXES;

/// A camera frame (host → device): capture time, ball centre, optional covariance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Capture time, µs (controller clock).
    pub t_us: u64,
    /// Ball centre, m, frame T.
    pub pos: [f32; 3],
    /// Position covariance, m², frame T, upper triangle `[xx, xy, xz, yy, yz, zz]`.
    pub cov: Option<[f32; 6]>,
}

/// A controller tick (host → device): the device ticks at `now_us` with the frame received
/// since the last tick, if any, and answers with [`Commands`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tick {
    /// Tick time, µs.
    pub now_us: u64,
    /// Measured axis positions `[X, Y, Z, S, P]`, m and rad, frame M (the servo axes close
    /// on them; on a real board the MCU reads its encoders instead).
    pub measured: [f32; AXES],
}

/// Emergency stop (host → device): latched until the next [`Hello`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct EStop {
    /// Time it was raised, µs.
    pub t_us: u64,
}

/// A stepper axis's drive (mirrors `pingpong_core::drive::StepperAxisConfig`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepperSpec {
    /// Full steps per motor revolution.
    pub full_steps_per_rev: u32,
    /// Microsteps per full step.
    pub microsteps: u32,
    /// Motor revolutions per output revolution.
    pub gear_ratio: f32,
    /// Axis travel per output revolution, m or rad.
    pub units_per_rev: f32,
    /// The count decreases when the coordinate increases.
    pub invert: bool,
    /// Timer frequency, Hz.
    pub tick_hz: u32,
    /// Minimum pulse width, timer ticks.
    pub pulse_ticks: u32,
    /// Minimum distance between rising edges, timer ticks.
    pub min_interval_ticks: u32,
    /// Direction set-up time, timer ticks.
    pub dir_setup_ticks: u32,
    /// Maximum step rate, steps/s.
    pub max_step_rate_hz: u32,
}

/// A servo axis's drive (mirrors `pingpong_core::drive::ServoAxisConfig`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ServoSpec {
    /// Command rate, Hz.
    pub rate_hz: u32,
    /// Position gain, 1/s.
    pub kp: f32,
    /// Correction clamp, units/s.
    pub max_correction: f32,
    /// Velocity limit, units/s.
    pub max_velocity: f32,
    /// Command change limit, units/s².
    pub max_accel: f32,
    /// Counts per axis unit (full steps × microsteps × gear / units per rev).
    pub full_steps_per_rev: u32,
    /// See [`StepperSpec::microsteps`].
    pub microsteps: u32,
    /// See [`StepperSpec::gear_ratio`].
    pub gear_ratio: f32,
    /// See [`StepperSpec::units_per_rev`].
    pub units_per_rev: f32,
    /// See [`StepperSpec::invert`].
    pub invert: bool,
    /// The drive's transport delay, s.
    pub delay_s: f32,
    /// The drive's velocity-loop time constant, s.
    pub time_constant_s: f32,
}

/// How one axis is driven.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum AxisDriveSpec {
    /// Step/direction, open loop.
    Stepper(StepperSpec),
    /// Velocity commands closed on the measured position.
    Servo(ServoSpec),
}

/// The strike strategy of a session (the fuzzy decision runs with its default parameters).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum StrategySpec {
    /// Su's two-stage fuzzy decision, default parameters.
    Fuzzy,
    /// The fixed-height plane z = `z_m`, m (frame T).
    FixedHeight {
        /// Height, m.
        z_m: f32,
    },
    /// The virtual plane Y_M = `y_m`, m (frame M).
    VirtualPlane {
        /// Y, m.
        y_m: f32,
    },
    /// The largest robustness margin, default parameters (issue 14; last, so that the
    /// earlier variants keep their encoding).
    Margin,
}

/// Starts (or restarts) a session (host → device): a fresh controller at home at rest at
/// `now_us`, driven as `drive` says. The device answers with [`Status`] (and an [`Event`]
/// refusal if the hash or the configuration is refused).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// The controller configuration's hash as the host computes it ([`crate::config_hash`]).
    pub config_hash: u32,
    /// Start time, µs.
    pub now_us: u64,
    /// The strike strategy.
    pub strategy: StrategySpec,
    /// `[X, Y, Z, S, P]`.
    pub drive: [AxisDriveSpec; AXES],
    /// Controller tick, µs.
    pub period_us: u32,
}

/// One axis's command for the coming tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum AxisCommand {
    /// A stepper's absolute motor count at the end of the tick.
    Steps(i64),
    /// A servo's velocity, units/s.
    Velocity(f32),
}

/// The controller's phase (mirrors `pingpong_core::control::Phase`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// At home, no ball.
    Waiting,
    /// A track, no strike planned.
    Tracking,
    /// Moving to a planned strike.
    Approach,
    /// After the hit.
    FollowThrough,
    /// Going home.
    Return,
    /// Emergency stop.
    EStop,
}

/// What happened in a tick (mirrors `pingpong_core::control::ControlEvent`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControlEvent {
    /// A usable track.
    Tracking,
    /// A new plan.
    Planned,
    /// The strike time was reached.
    Hit,
    /// Given up: unreachable.
    AbandonedUnreachable,
    /// Given up: lost frames.
    AbandonedLostFrames,
    /// Given up: the ball left.
    AbandonedBallGone,
    /// Pre-positioning move.
    Prepositioned,
    /// Home at rest.
    Home,
    /// The e-stop was taken.
    EStop,
    /// A frame was refused by the controller.
    FrameRefused,
}

/// The answer to a [`Tick`] (device → host): one command per axis for the coming tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Commands {
    /// The tick's time, µs.
    pub t_us: u64,
    /// `[X, Y, Z, S, P]`.
    pub axes: [AxisCommand; AXES],
    /// Phase after the tick.
    pub phase: Phase,
    /// Plan id (increments with every plan).
    pub plan_id: u32,
    /// The tick's event.
    pub event: Option<ControlEvent>,
}

/// The strike of a new plan (device → host, before the [`Commands`] of the tick that
/// issued the plan).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Strike {
    /// Planned hit time, µs.
    pub t_hit_us: u64,
    /// Strike pose `[X, Y, Z, S, P]`, frame M.
    pub pose: [f32; AXES],
    /// Paddle velocity at the hit, m/s.
    pub paddle_velocity: [f32; 3],
    /// Predicted ball position, velocity (m, m/s, frame T) and spin (rad/s) at the hit.
    pub ball: [[f32; 3]; 3],
    /// Desired outgoing velocity, m/s, frame T.
    pub outgoing_velocity: [f32; 3],
    /// The strategy that chose it.
    pub strategy: StrategySpecKind,
}

/// The strategy kind of a [`Strike`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StrategySpecKind {
    /// Fuzzy.
    Fuzzy,
    /// Fixed height.
    FixedHeight,
    /// Virtual plane.
    VirtualPlane,
    /// Margin.
    Margin,
}

/// Counters of refused input (one end's; every refusal counted once).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Messages accepted.
    pub accepted: u32,
    /// [`WireError::BadCrc`].
    pub bad_crc: u32,
    /// [`WireError::TooLong`].
    pub too_long: u32,
    /// [`WireError::BadVersion`].
    pub bad_version: u32,
    /// [`WireError::UnknownKind`].
    pub unknown_kind: u32,
    /// [`WireError::Truncated`].
    pub truncated: u32,
    /// [`WireError::BadCobs`], [`WireError::Malformed`], [`WireError::OutOfRange`].
    pub malformed: u32,
    /// [`WireError::ConfigMismatch`], [`WireError::BadConfig`].
    pub config: u32,
    /// [`WireError::NoSession`], [`WireError::Unexpected`].
    pub protocol: u32,
}

impl Counters {
    /// Counts one refusal.
    pub fn count(&mut self, e: &WireError) {
        let c = match e {
            WireError::BadCrc => &mut self.bad_crc,
            WireError::TooLong => &mut self.too_long,
            WireError::BadVersion(_) => &mut self.bad_version,
            WireError::UnknownKind(_) => &mut self.unknown_kind,
            WireError::Truncated => &mut self.truncated,
            WireError::BadCobs | WireError::Malformed | WireError::OutOfRange(_) => {
                &mut self.malformed
            }
            WireError::ConfigMismatch { .. } | WireError::BadConfig => &mut self.config,
            WireError::NoSession | WireError::Unexpected(_) => &mut self.protocol,
        };
        *c = c.saturating_add(1);
    }

    /// Refusals of every kind.
    pub fn refused(&self) -> u32 {
        [
            self.bad_crc,
            self.too_long,
            self.bad_version,
            self.unknown_kind,
            self.truncated,
            self.malformed,
            self.config,
            self.protocol,
        ]
        .iter()
        .fold(0u32, |a, b| a.saturating_add(*b))
    }
}

/// The device's state (device → host; the answer to [`Hello`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Status {
    /// The device's configuration hash.
    pub config_hash: u32,
    /// A session is running (the last `Hello` was accepted).
    pub session: bool,
    /// The device's counters.
    pub counters: Counters,
}

/// Something the device refused (device → host), sent when it happens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// The refusal.
    pub refused: Refusal,
    /// Refusals so far, every kind.
    pub count: u32,
}

/// Every message of the protocol.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Message {
    /// Host → device.
    Hello(Hello),
    /// Host → device.
    Frame(Frame),
    /// Host → device.
    Tick(Tick),
    /// Host → device.
    EStop(EStop),
    /// Device → host.
    Commands(Commands),
    /// Device → host.
    Strike(Strike),
    /// Device → host.
    Status(Status),
    /// Device → host.
    Event(Event),
}

fn finite(xs: &[f32], what: &'static str) -> Result<(), WireError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(WireError::OutOfRange(what))
    }
}

impl Message {
    /// The kind byte on the wire.
    pub const fn kind(&self) -> u8 {
        match self {
            Message::Hello(_) => 0x01,
            Message::Frame(_) => 0x02,
            Message::Tick(_) => 0x03,
            Message::EStop(_) => 0x04,
            Message::Commands(_) => 0x10,
            Message::Strike(_) => 0x11,
            Message::Status(_) => 0x12,
            Message::Event(_) => 0x13,
        }
    }

    /// Checks that every number is finite (both ends call it on what they decode and on
    /// what they encode).
    pub fn validate(&self) -> Result<(), WireError> {
        match self {
            Message::Hello(h) => {
                for d in &h.drive {
                    match d {
                        AxisDriveSpec::Stepper(s) => {
                            finite(&[s.gear_ratio, s.units_per_rev], "stepper scaling")?
                        }
                        AxisDriveSpec::Servo(s) => finite(
                            &[
                                s.kp,
                                s.max_correction,
                                s.max_velocity,
                                s.max_accel,
                                s.gear_ratio,
                                s.units_per_rev,
                                s.delay_s,
                                s.time_constant_s,
                            ],
                            "servo parameters",
                        )?,
                    }
                }
                match h.strategy {
                    StrategySpec::Fuzzy | StrategySpec::Margin => Ok(()),
                    StrategySpec::FixedHeight { z_m: x }
                    | StrategySpec::VirtualPlane { y_m: x } => finite(&[x], "strategy parameter"),
                }
            }
            Message::Frame(f) => {
                finite(&f.pos, "frame position")?;
                finite(
                    f.cov.as_ref().map_or(&[], |c| c.as_slice()),
                    "frame covariance",
                )
            }
            Message::Tick(t) => finite(&t.measured, "measured position"),
            Message::Commands(c) => {
                for a in &c.axes {
                    if let AxisCommand::Velocity(v) = a {
                        finite(&[*v], "velocity command")?;
                    }
                }
                Ok(())
            }
            Message::Strike(s) => {
                finite(&s.pose, "strike pose")?;
                finite(&s.paddle_velocity, "paddle velocity")?;
                finite(s.ball.as_flattened(), "strike ball")?;
                finite(&s.outgoing_velocity, "outgoing velocity")
            }
            Message::EStop(_) | Message::Status(_) | Message::Event(_) => Ok(()),
        }
    }
}

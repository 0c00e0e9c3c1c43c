//! Replay of a recorded frame sequence through the controller at a fixed tick rate, with
//! the commands written as text: the firmware image runs this under QEMU and the host test
//! runs the same function, so their outputs can be compared line by line.
//!
//! Frame record format (little-endian, [`FRAME_BYTES`] bytes each): capture time `u64` µs,
//! then the ball centre x, y, z as `f32` m (table frame T). Records are in time order.

use core::fmt::Write;

use super::config::ControllerConfig;
use super::controller::{Commands, ControlEvent, Controller, Phase};
use super::error::ControlError;
use crate::estimate::Observation;
use crate::math::{Real, Vec3, lit};

/// Bytes of one frame record.
pub const FRAME_BYTES: usize = 20;

/// Ticks replayed after the last frame (the strike, follow-through and return), at most.
pub const TAIL_TICKS: u64 = 1500;

/// Upper bound on the ticks of one replay (a bounded loop whatever the input).
pub const MAX_TICKS: u64 = 20_000;

/// How the replay went.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReplaySummary {
    /// Frames read.
    pub frames: u32,
    /// Ticks run.
    pub ticks: u64,
    /// Plans issued.
    pub plans: u32,
    /// Strikes executed (`ControlEvent::Hit`).
    pub hits: u32,
}

/// The `i`-th frame of `data`, if complete and finite.
pub fn frame_at<T: Real>(data: &[u8], i: usize) -> Option<Observation<T>> {
    let rec = data.get(i.checked_mul(FRAME_BYTES)?..i.checked_add(1)?.checked_mul(FRAME_BYTES)?)?;
    let (t, xyz) = rec.split_at_checked(8)?;
    let t_us = u64::from_le_bytes(t.try_into().ok()?);
    let f = |k: usize| -> Option<T> {
        let b: [u8; 4] = xyz.get(4 * k..4 * k + 4)?.try_into().ok()?;
        Some(lit::<T>(f64::from(f32::from_le_bytes(b))))
    };
    Observation::new(t_us, Vec3::new(f(0)?, f(1)?, f(2)?)).ok()
}

fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Waiting => "waiting",
        Phase::Tracking => "tracking",
        Phase::Approach => "approach",
        Phase::FollowThrough => "follow",
        Phase::Return => "return",
        Phase::EStop => "estop",
    }
}

fn event_name(e: Option<ControlEvent>) -> &'static str {
    match e {
        None => "-",
        Some(ControlEvent::Tracking) => "tracking",
        Some(ControlEvent::Planned) => "planned",
        Some(ControlEvent::Hit) => "hit",
        Some(ControlEvent::Abandoned(_)) => "abandoned",
        Some(ControlEvent::Prepositioned) => "preposition",
        Some(ControlEvent::Home) => "home",
        Some(ControlEvent::EStop) => "estop",
        Some(ControlEvent::FrameRefused) => "refused",
    }
}

fn line<T: Real, W: Write>(out: &mut W, tick: u64, c: &Commands<T>) -> core::fmt::Result {
    write!(
        out,
        "{tick} {} {} {}",
        phase_name(c.phase),
        c.plan_id,
        event_name(c.event)
    )?;
    for a in &c.reference {
        write!(out, " {:.6}", crate::math::to_f64(a.pos))?;
    }
    writeln!(out)
}

/// Replays `frames` through a controller built from `cfg`, ticking every `tick_us` from
/// the first frame's time until [`TAIL_TICKS`] after the last one, and writes one line per
/// 10th tick and per tick with an event: `tick phase plan_id event X Y Z S P`.
pub fn replay<T: Real, W: Write>(
    cfg: ControllerConfig<T>,
    frames: &[u8],
    tick_us: u64,
    out: &mut W,
) -> Result<ReplaySummary, ControlError> {
    if tick_us == 0 {
        return Err(ControlError::InvalidInput("tick_us must be > 0"));
    }
    let n = frames.len() / FRAME_BYTES;
    let (Some(first), Some(last)) = (
        frame_at::<T>(frames, 0),
        frame_at::<T>(frames, n.saturating_sub(1)),
    ) else {
        return Err(ControlError::InvalidInput(
            "no complete frame in the recording",
        ));
    };
    let mut c = Controller::new(cfg)?;
    let mut summary = ReplaySummary::default();
    let mut next = 0usize;
    let end_us = last.t_us.saturating_add(TAIL_TICKS.saturating_mul(tick_us));
    let mut tick = 0u64;
    while tick < MAX_TICKS {
        let now = first.t_us.saturating_add(tick.saturating_mul(tick_us));
        if now > end_us {
            break;
        }
        // The newest frame captured by now (older unread ones are skipped, as a loop that
        // only keeps the latest frame would).
        let mut frame = None;
        while let Some(f) = frame_at::<T>(frames, next) {
            if f.t_us > now {
                break;
            }
            frame = Some(f);
            next += 1;
            summary.frames += 1;
        }
        let cmd = c.tick(now, frame, false);
        match cmd.event {
            Some(ControlEvent::Planned) => summary.plans += 1,
            Some(ControlEvent::Hit) => summary.hits += 1,
            _ => {}
        }
        if tick.is_multiple_of(10) || cmd.event.is_some() {
            line(out, tick, &cmd).map_err(|_| ControlError::Output)?;
        }
        tick += 1;
    }
    summary.ticks = tick;
    Ok(summary)
}

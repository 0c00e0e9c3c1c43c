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
    write_u64(out, tick)?;
    out.write_char(' ')?;
    out.write_str(phase_name(c.phase))?;
    out.write_char(' ')?;
    write_u64(out, u64::from(c.plan_id))?;
    out.write_char(' ')?;
    out.write_str(event_name(c.event))?;
    for a in &c.reference {
        out.write_char(' ')?;
        write_micro(out, a.pos)?;
    }
    out.write_char('\n')
}

/// Writes `n` in decimal. The replay's lines use only this and [`write_micro`], no
/// `write!`: the firmware then links none of `core::fmt`'s formatting machinery
/// (`fmt::write`, `Formatter`, the float printers: about 10 KiB of flash).
pub fn write_u64<W: Write>(out: &mut W, n: u64) -> core::fmt::Result {
    // u64::MAX has 20 digits.
    let mut digits = [b'0'; 20];
    let mut rest = n;
    let mut start = digits.len();
    for d in digits.iter_mut().rev() {
        // `rest % 10 < 10`: the cast cannot truncate.
        *d = b'0' + (rest % 10) as u8;
        rest /= 10;
        start -= 1;
        if rest == 0 {
            break;
        }
    }
    digits
        .iter()
        .skip(start)
        .try_for_each(|&d| out.write_char(char::from(d)))
}

/// Writes `x` with six decimals (`-0.123457`), rounded to the nearest 1e-6 in `T`, as a
/// sign, an integer and a zero-padded fraction: integer formatting only, so that the
/// firmware links none of `core::fmt`'s float machinery (≈ 10 KiB of flash). NaN is
/// `NaN`, ±∞ is `inf`/`-inf`, and a magnitude ≥ 1e9 (never an axis position) `overflow`.
fn write_micro<T: Real, W: Write>(out: &mut W, x: T) -> core::fmt::Result {
    if !x.is_finite() {
        // NaN compares false both ways.
        let name = if x > T::zero() {
            "inf"
        } else if x < T::zero() {
            "-inf"
        } else {
            "NaN"
        };
        return out.write_str(name);
    }
    if x.abs() >= lit(1.0e9) {
        return out.write_str("overflow");
    }
    let micro = (x * lit(1.0e6)).round();
    // |micro| < 1e15: exact in f64 and in i64 (`as` saturates, never panics).
    let m = micro.as_i64();
    if m < 0 {
        out.write_char('-')?;
    }
    let u = m.unsigned_abs();
    write_u64(out, u / 1_000_000)?;
    out.write_char('.')?;
    // Six digits with leading zeros: 1_000_000 + frac has seven, the first a `1`.
    let mut frac = [0u8; 7];
    let mut rest = 1_000_000 + u % 1_000_000;
    for d in frac.iter_mut().rev() {
        *d = b'0' + (rest % 10) as u8;
        rest /= 10;
    }
    frac.iter()
        .skip(1)
        .try_for_each(|&d| out.write_char(char::from(d)))
}

/// Measures each controller tick of a replay (the firmware's instruction counter,
/// `crates/firmware/src/measure.rs`); `()` measures nothing.
pub trait TickMeter {
    /// Just before the controller's `tick`.
    fn start(&mut self);
    /// Just after it; `frame` tells whether the tick had a new ball frame.
    fn stop(&mut self, frame: bool);
}

impl TickMeter for () {
    fn start(&mut self) {}
    fn stop(&mut self, _frame: bool) {}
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
    let mut c = Controller::new(cfg)?;
    replay_on(&mut c, frames, tick_us, out, &mut ())
}

/// [`replay`] through an existing, freshly built controller `c` (the firmware keeps it in a
/// static, off the stack it measures), with `meter` around every controller tick (nothing
/// else inside the measurement: not the frame decoding, not the output).
pub fn replay_on<T: Real, W: Write, M: TickMeter>(
    c: &mut Controller<T>,
    frames: &[u8],
    tick_us: u64,
    out: &mut W,
    meter: &mut M,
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
        let with_frame = frame.is_some();
        meter.start();
        let cmd = c.tick(now, frame, false);
        meter.stop(with_frame);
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

#[cfg(test)]
mod tests {
    use super::write_micro;
    use std::string::String;

    fn fixed<T: crate::math::Real>(x: T) -> String {
        let mut s = String::new();
        write_micro(&mut s, x).expect("a String takes every write");
        s
    }

    #[test]
    fn six_decimals_like_the_float_formatter() {
        for x in [
            0.0,
            1.5,
            -0.25,
            0.123_456_7,
            -1.234_567_8,
            0.000_000_4,
            123.456_789_4,
        ] {
            let want = std::format!("{x:.6}");
            let want = if want == "-0.000000" {
                "0.000000".into()
            } else {
                want
            };
            assert_eq!(fixed(x), want, "{x}");
        }
        assert_eq!(fixed(-1.234_567_8_f32), "-1.234568");
        assert_eq!(fixed(f64::NAN), "NaN");
        assert_eq!(fixed(f64::NEG_INFINITY), "-inf");
        assert_eq!(fixed(2.0e9_f32), "overflow");
    }

    #[test]
    fn integers_like_display() {
        for n in [0, 7, 10, 1234, u64::MAX] {
            let mut s = String::new();
            super::write_u64(&mut s, n).expect("a String takes every write");
            assert_eq!(s, std::format!("{n}"));
        }
    }
}

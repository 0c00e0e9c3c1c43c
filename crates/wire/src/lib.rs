//! `pingpong-wire`: the wire protocol between a host (vision, simulator, analysis tools)
//! and the microcontroller that runs the controller. `#![no_std]`, no allocation, no
//! panics.
//!
//! - [`message`]: the versioned messages ([`Frame`], [`Tick`], [`EStop`], [`Hello`] with
//!   the [`config_hash`] both ends compute; [`Commands`], [`Strike`], [`Status`],
//!   [`Event`]), SI units, explicit frames;
//! - [`frame`]: `[version, kind, postcard payload, CRC-32]`, COBS-stuffed, `0x00`-ended,
//!   at most [`MAX_FRAME`] bytes; [`encode`], [`decode_frame`] and the streaming
//!   [`Decoder`], which resynchronises at the next delimiter after garbage;
//! - [`WireError`]: every refusal typed ([`Refusal`] as it travels in an [`Event`]);
//! - [`device`]: the firmware's message loop ([`Device`]: controller and drivers in `f32`);
//! - [`convert`]: the wire's types to and from the core's.
//!
//! `docs/wire.md` describes the protocol and the measured figures.
#![no_std]

pub mod convert;
pub mod device;
mod error;
pub mod frame;
pub mod message;

use core::fmt::Write;

pub use device::Device;
pub use error::{Refusal, WireError};
pub use frame::{DELIMITER, Decoder, MAX_FRAME, MAX_RAW, VERSION, decode_frame, encode};
pub use message::{
    AXES, AxisCommand, AxisDriveSpec, Commands, ControlEvent, Counters, EStop, Event, Frame, Hello,
    Message, Phase, ServoSpec, Status, StepperSpec, StrategySpec, StrategySpecKind, Strike, Tick,
};

use pingpong_core::control::ControllerConfig;
use pingpong_core::math::Real;

struct Digest<'a>(crc::Digest<'a, u32>);

impl Write for Digest<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.0.update(s.as_bytes());
        Ok(())
    }
}

/// The configuration hash both ends compute: the CRC-32 of the configuration's `Debug`
/// text (every field, in declaration order; Rust's float formatting is the same on every
/// target, so an `f32` configuration hashes the same on the host and on the MCU).
pub fn config_hash<T: Real>(cfg: &ControllerConfig<T>) -> u32 {
    let mut d = Digest(frame::CRC32.digest());
    // Writing into a digest cannot fail.
    let _ = write!(d, "{cfg:?}");
    d.0.finalize()
}

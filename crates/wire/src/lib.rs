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

pub use device::Device;
pub use error::{Refusal, WireError};
pub use frame::{DELIMITER, Decoder, MAX_FRAME, MAX_RAW, VERSION, decode_frame, encode};
pub use message::{
    AXES, AxisCommand, AxisDriveSpec, Commands, ControlEvent, Counters, EStop, Event, Frame, Hello,
    Message, Phase, ServoSpec, Status, StepperSpec, StrategySpec, StrategySpecKind, Strike, Tick,
};

use pingpong_core::control::ControllerConfig;
use pingpong_core::math::Real;

/// A postcard output that feeds the bytes to the CRC instead of storing them.
struct Digest<'a>(crc::Digest<'a, u32>);

impl postcard::ser_flavors::Flavor for Digest<'_> {
    type Output = u32;

    fn try_push(&mut self, b: u8) -> postcard::Result<()> {
        self.0.update(&[b]);
        Ok(())
    }

    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        self.0.update(bytes);
        Ok(())
    }

    fn finalize(self) -> postcard::Result<u32> {
        Ok(self.0.finalize())
    }
}

/// The configuration hash both ends compute: the CRC-32 of the configuration's postcard
/// bytes (every field in declaration order, floats as their IEEE-754 bits: the same on
/// every target, so an `f32` configuration hashes the same on the host and on the MCU).
/// Not its `Debug` text: that linked `core::fmt`'s float printing into the firmware,
/// 24 KB and its panic paths (docs/firmware.md).
///
/// # Errors
/// [`WireError::BadConfig`] if postcard refuses the configuration (it holds no type that
/// postcard refuses: sequences of unknown length, `collect_str`).
pub fn config_hash<T: Real + serde::Serialize>(
    cfg: &ControllerConfig<T>,
) -> Result<u32, WireError> {
    postcard::serialize_with_flavor(cfg, Digest(frame::CRC32.digest()))
        .map_err(|_| WireError::BadConfig)
}

//! The protocol's typed errors.

use serde::{Deserialize, Serialize};

/// Why bytes were refused (decoding) or a message could not be written (encoding), or a
/// session refused (the device side).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    /// The CRC-32 at the end of the frame does not match its bytes.
    #[error("bad CRC")]
    BadCrc,
    /// More bytes than [`crate::MAX_FRAME`] before a delimiter (or a message larger than
    /// [`crate::MAX_RAW`], or an output buffer too small to encode into).
    #[error("frame too long")]
    TooLong,
    /// The frame's protocol version is not [`crate::VERSION`].
    #[error("protocol version {0}, expected {v}", v = crate::VERSION)]
    BadVersion(u8),
    /// The frame's message kind is not one this version knows.
    #[error("unknown message kind {0:#04x}")]
    UnknownKind(u8),
    /// The frame ends before its header, CRC or payload does.
    #[error("truncated frame")]
    Truncated,
    /// The COBS stuffing is invalid.
    #[error("bad COBS encoding")]
    BadCobs,
    /// The payload does not parse as its kind (a bad tag or varint, trailing bytes).
    #[error("malformed payload")]
    Malformed,
    /// A number in the message is not finite, or out of its range.
    #[error("value out of range: {0}")]
    OutOfRange(&'static str),
    /// The peer's configuration hash is not this end's.
    #[error("configuration hash {got:#010x}, this end has {expected:#010x}")]
    ConfigMismatch {
        /// This end's hash.
        expected: u32,
        /// The peer's.
        got: u32,
    },
    /// The session's configuration (drive, strategy) was refused by the core.
    #[error("configuration refused by the core")]
    BadConfig,
    /// A frame, tick or e-stop arrived before a session was started (`Hello`).
    #[error("no session")]
    NoSession,
    /// A message that this end does not take (a device message sent to the device).
    #[error("unexpected message kind {0:#04x}")]
    Unexpected(u8),
}

/// A refusal as it travels in an [`Event`](crate::Event): the kind of a [`WireError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Refusal {
    /// [`WireError::BadCrc`].
    BadCrc,
    /// [`WireError::TooLong`].
    TooLong,
    /// [`WireError::BadVersion`].
    BadVersion,
    /// [`WireError::UnknownKind`].
    UnknownKind,
    /// [`WireError::Truncated`].
    Truncated,
    /// [`WireError::BadCobs`].
    BadCobs,
    /// [`WireError::Malformed`].
    Malformed,
    /// [`WireError::OutOfRange`].
    OutOfRange,
    /// [`WireError::ConfigMismatch`].
    ConfigMismatch,
    /// [`WireError::BadConfig`].
    BadConfig,
    /// [`WireError::NoSession`].
    NoSession,
    /// [`WireError::Unexpected`].
    Unexpected,
}

impl WireError {
    /// The error's kind, as an [`Event`](crate::Event) carries it.
    pub const fn refusal(&self) -> Refusal {
        match self {
            WireError::BadCrc => Refusal::BadCrc,
            WireError::TooLong => Refusal::TooLong,
            WireError::BadVersion(_) => Refusal::BadVersion,
            WireError::UnknownKind(_) => Refusal::UnknownKind,
            WireError::Truncated => Refusal::Truncated,
            WireError::BadCobs => Refusal::BadCobs,
            WireError::Malformed => Refusal::Malformed,
            WireError::OutOfRange(_) => Refusal::OutOfRange,
            WireError::ConfigMismatch { .. } => Refusal::ConfigMismatch,
            WireError::BadConfig => Refusal::BadConfig,
            WireError::NoSession => Refusal::NoSession,
            WireError::Unexpected(_) => Refusal::Unexpected,
        }
    }
}

//! Framing: `[version, kind, payload (postcard), CRC-32 (LE)]`, COBS-stuffed, ended by
//! one `0x00`. [`encode`] writes a frame; [`decode_frame`] reads one (without its
//! delimiter); [`Decoder`] reads a byte stream.

use crc::{CRC_32_ISO_HDLC, Crc};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::message::{Commands, EStop, Event, Frame, Hello, Message, Status, Strike, Tick};
use crate::{Counters, WireError};

/// The protocol version every frame starts with.
pub const VERSION: u8 = 1;

/// The largest unstuffed frame: version, kind, payload and CRC, bytes.
pub const MAX_RAW: usize = 192;

/// The largest frame on the wire (COBS-stuffed, with its delimiter), bytes.
pub const MAX_FRAME: usize = cobs::max_encoding_length(MAX_RAW) + 1;

/// The frame delimiter.
pub const DELIMITER: u8 = 0x00;

/// CRC-32 (ISO-HDLC: the Ethernet/zlib polynomial 0x04C11DB7, reflected).
pub(crate) const CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

const HEADER: usize = 2;
const CRC_BYTES: usize = 4;

fn payload<T: Serialize>(p: &T, raw: &mut [u8]) -> Result<usize, WireError> {
    postcard::to_slice(p, raw)
        .map(|s| s.len())
        .map_err(|_| WireError::TooLong)
}

/// Writes `msg` as one frame (delimiter included) into `out`; returns its length. Refuses a
/// message with a non-finite number ([`Message::validate`]) and an `out` shorter than the
/// frame ([`WireError::TooLong`]; [`MAX_FRAME`] bytes always suffice).
pub fn encode(msg: &Message, out: &mut [u8]) -> Result<usize, WireError> {
    msg.validate()?;
    let mut raw = [0u8; MAX_RAW];
    let (head, body) = raw.split_at_mut(HEADER);
    head.copy_from_slice(&[VERSION, msg.kind()]);
    let room = body.len().saturating_sub(CRC_BYTES);
    let body = body.get_mut(..room).ok_or(WireError::TooLong)?;
    let n = match msg {
        Message::Hello(m) => payload(m, body),
        Message::Frame(m) => payload(m, body),
        Message::Tick(m) => payload(m, body),
        Message::EStop(m) => payload(m, body),
        Message::Commands(m) => payload(m, body),
        Message::Strike(m) => payload(m, body),
        Message::Status(m) => payload(m, body),
        Message::Event(m) => payload(m, body),
    }?;
    let end = HEADER + n;
    let crc = CRC32.checksum(raw.get(..end).ok_or(WireError::TooLong)?);
    raw.get_mut(end..end + CRC_BYTES)
        .ok_or(WireError::TooLong)?
        .copy_from_slice(&crc.to_le_bytes());
    let raw = raw.get(..end + CRC_BYTES).ok_or(WireError::TooLong)?;
    let n = cobs::try_encode(raw, out).map_err(|_| WireError::TooLong)?;
    *out.get_mut(n).ok_or(WireError::TooLong)? = DELIMITER;
    Ok(n + 1)
}

fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, WireError> {
    match postcard::take_from_bytes::<T>(body) {
        Ok((v, [])) => Ok(v),
        Ok(_) => Err(WireError::Malformed),
        Err(postcard::Error::DeserializeUnexpectedEnd) => Err(WireError::Truncated),
        Err(_) => Err(WireError::Malformed),
    }
}

/// Reads one frame: `stuffed` is its bytes without the delimiter (decoded in place).
pub fn decode_frame(stuffed: &mut [u8]) -> Result<Message, WireError> {
    if stuffed.len() > MAX_FRAME - 1 {
        return Err(WireError::TooLong);
    }
    let n = cobs::decode_in_place(stuffed).map_err(|_| WireError::BadCobs)?;
    let raw = stuffed.get(..n).ok_or(WireError::BadCobs)?;
    let Some(split) = n.checked_sub(CRC_BYTES).filter(|s| *s >= HEADER) else {
        return Err(WireError::Truncated);
    };
    let (data, crc) = raw.split_at(split);
    let crc: [u8; CRC_BYTES] = crc.try_into().map_err(|_| WireError::Truncated)?;
    if CRC32.checksum(data) != u32::from_le_bytes(crc) {
        return Err(WireError::BadCrc);
    }
    let (head, body) = data.split_at(HEADER);
    let (&[version, kind], body) = (head, body) else {
        return Err(WireError::Truncated);
    };
    if version != VERSION {
        return Err(WireError::BadVersion(version));
    }
    let msg = match kind {
        0x01 => Message::Hello(parse::<Hello>(body)?),
        0x02 => Message::Frame(parse::<Frame>(body)?),
        0x03 => Message::Tick(parse::<Tick>(body)?),
        0x04 => Message::EStop(parse::<EStop>(body)?),
        0x10 => Message::Commands(parse::<Commands>(body)?),
        0x11 => Message::Strike(parse::<Strike>(body)?),
        0x12 => Message::Status(parse::<Status>(body)?),
        0x13 => Message::Event(parse::<Event>(body)?),
        k => return Err(WireError::UnknownKind(k)),
    };
    msg.validate()?;
    Ok(msg)
}

/// A streaming decoder: feed it bytes, get messages. Bytes up to a delimiter are one frame;
/// a bad frame is refused (typed, counted in [`Decoder::counters`]) and decoding goes on
/// at the next delimiter, so a stream recovers within one frame after garbage. More than
/// [`MAX_FRAME`] bytes without a delimiter are dropped as they come (bounded memory) and
/// refused once, as [`WireError::TooLong`], at the delimiter. Empty frames (two delimiters
/// in a row) are skipped.
#[derive(Clone, Debug)]
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
    counters: Counters,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
            counters: Counters {
                accepted: 0,
                bad_crc: 0,
                too_long: 0,
                bad_version: 0,
                unknown_kind: 0,
                truncated: 0,
                malformed: 0,
                config: 0,
                protocol: 0,
            },
        }
    }

    /// What it accepted and refused so far.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Counts a refusal of the layer above (the device's or host's session logic).
    pub fn count(&mut self, e: &WireError) {
        self.counters.count(e);
    }

    /// Bytes of an unfinished frame held.
    pub fn pending(&self) -> usize {
        self.len
    }

    /// Feeds one byte; a delimiter that ends a frame returns its message or refusal.
    pub fn push(&mut self, byte: u8) -> Option<Result<Message, WireError>> {
        if byte != DELIMITER {
            match self.buf.get_mut(self.len) {
                Some(slot) if !self.overflow && self.len < MAX_FRAME - 1 => {
                    *slot = byte;
                    self.len += 1;
                }
                _ => self.overflow = true,
            }
            return None;
        }
        let (len, overflow) = (self.len, self.overflow);
        self.len = 0;
        self.overflow = false;
        let r = if overflow {
            Err(WireError::TooLong)
        } else if len == 0 {
            return None;
        } else {
            match self.buf.get_mut(..len) {
                Some(frame) => decode_frame(frame),
                None => Err(WireError::TooLong),
            }
        };
        match &r {
            Ok(_) => self.counters.accepted = self.counters.accepted.saturating_add(1),
            Err(e) => self.counters.count(e),
        }
        Some(r)
    }

    /// Feeds `bytes`, calling `on` with every message or refusal they complete.
    pub fn feed(&mut self, bytes: &[u8], on: &mut impl FnMut(Result<Message, WireError>)) {
        for b in bytes {
            if let Some(r) = self.push(*b) {
                on(r);
            }
        }
    }
}

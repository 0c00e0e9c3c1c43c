//! `pingpong-sim bridge --udp ADDR --serial DEV`: wire frames between a vision system on UDP
//! and a microcontroller running the firmware on a serial line (`docs/wire.md`, "The bridge").
//!
//! - UDP → serial: every datagram holds one or more delimiter-ended frames
//!   ([`pingpong_wire::encode`]). Each is decoded; a host message (`Hello`, `Frame`, `Tick`,
//!   `EStop`) is written to the serial line, re-encoded (the MCU sees only checked frames).
//! - serial → UDP: the MCU's bytes are decoded as a stream; a device message (`Commands`,
//!   `Strike`, `Status`, `Event`) is sent as one datagram (one frame) to the reply peer:
//!   `--reply-to` when given, else the address of the last datagram with an accepted frame.
//!   Before there is one, the message is dropped and counted (`unrouted`).
//! - Bad bytes on either side (a bad CRC, a truncated frame, a wrong version, garbage, a
//!   datagram that ends inside a frame, a message going the wrong way) are refused with their
//!   [`WireError`], counted per side in [`BridgeStats`] and logged; nothing is forwarded for
//!   them and the bridge goes on. The configuration hash is the MCU's to check: a `Hello`
//!   with a wrong hash is forwarded and answered by the device's `Event` and `Status`.

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use nix::sys::termios::{self, BaudRate, SetArg, SpecialCharacterIndices};
use pingpong_wire::{Counters, DELIMITER, Decoder, MAX_FRAME, Message, WireError, encode};

/// How often the loops look at the stop flag (the reads' timeout).
const POLL: Duration = Duration::from_millis(100);

/// Refusals logged one by one per side; after these, every 1000th.
const LOGGED: u64 = 100;

/// The serial line's speeds, baud.
pub const BAUDS: [u32; 9] = [
    9600, 19_200, 38_400, 57_600, 115_200, 230_400, 460_800, 921_600, 1_000_000,
];

fn baud_rate(baud: u32) -> Option<BaudRate> {
    Some(match baud {
        9600 => BaudRate::B9600,
        19_200 => BaudRate::B19200,
        38_400 => BaudRate::B38400,
        57_600 => BaudRate::B57600,
        115_200 => BaudRate::B115200,
        230_400 => BaudRate::B230400,
        460_800 => BaudRate::B460800,
        921_600 => BaudRate::B921600,
        1_000_000 => BaudRate::B1000000,
        _ => return None,
    })
}

/// Why the bridge could not start or stopped.
#[derive(Debug)]
pub enum BridgeError {
    /// The UDP socket could not be bound or used.
    Udp(SocketAddr, std::io::Error),
    /// The serial device could not be opened, configured, read or written.
    Serial(PathBuf, std::io::Error),
    /// A speed the serial line does not take ([`BAUDS`]).
    Baud(u32),
}

impl core::fmt::Display for BridgeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BridgeError::Udp(a, e) => write!(f, "UDP {a}: {e}"),
            BridgeError::Serial(p, e) => write!(f, "serial {}: {e}", p.display()),
            BridgeError::Baud(b) => write!(f, "{b} baud is not one of {BAUDS:?}"),
        }
    }
}

impl std::error::Error for BridgeError {}

/// What the bridge passed and refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BridgeStats {
    /// Datagrams received.
    pub datagrams: u64,
    /// The UDP side's frames: accepted (forwarded to the serial line) and refused by kind.
    pub udp: Counters,
    /// The serial side's frames: accepted (sent to the peer or unrouted) and refused by kind.
    pub serial: Counters,
    /// Frames written to the serial line.
    pub to_serial: u64,
    /// Datagrams sent to the reply peer.
    pub to_udp: u64,
    /// Device messages dropped because no peer was known yet.
    pub unrouted: u64,
}

/// A serial line in raw mode (8 bits, no echo, no line editing), reads returning after at
/// most [`POLL`] (VMIN 0, VTIME 1).
fn open_serial(path: &Path, baud: u32) -> Result<File, BridgeError> {
    let speed = baud_rate(baud).ok_or(BridgeError::Baud(baud))?;
    let err = |e: std::io::Error| BridgeError::Serial(path.to_path_buf(), e);
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(nix::fcntl::OFlag::O_NOCTTY.bits())
        .open(path)
        .map_err(err)?;
    let mut t = termios::tcgetattr(&file).map_err(|e| err(e.into()))?;
    termios::cfmakeraw(&mut t);
    termios::cfsetspeed(&mut t, speed).map_err(|e| err(e.into()))?;
    t.control_chars[SpecialCharacterIndices::VMIN as usize] = 0;
    t.control_chars[SpecialCharacterIndices::VTIME as usize] = 1;
    termios::tcsetattr(&file, SetArg::TCSANOW, &t).map_err(|e| err(e.into()))?;
    Ok(file)
}

/// A host message (to the device).
fn to_device(m: &Message) -> bool {
    matches!(
        m,
        Message::Hello(_) | Message::Frame(_) | Message::Tick(_) | Message::EStop(_)
    )
}

/// One side's refusals, counted and logged (the first [`LOGGED`], then every 1000th).
struct Side {
    name: &'static str,
    decoder: Decoder,
    counters: Counters,
    refused: u64,
}

impl Side {
    fn new(name: &'static str) -> Self {
        Self {
            name,
            decoder: Decoder::new(),
            counters: Counters::default(),
            refused: 0,
        }
    }

    /// A frame passed on.
    fn accept(&mut self) {
        self.counters.accepted = self.counters.accepted.saturating_add(1);
    }

    /// Counts and logs a refusal.
    fn refusal(&mut self, what: &str, e: &WireError, log: &(impl Fn(&str) + Sync)) {
        self.counters.count(e);
        self.refused += 1;
        if self.refused <= LOGGED || self.refused.is_multiple_of(1000) {
            log(&format!(
                "bridge: {} refused {what}: {e} ({} refused on this side)",
                self.name, self.refused
            ));
        }
    }

    /// A message that goes the other way: refused, counted.
    fn wrong_way(&mut self, m: &Message, log: &(impl Fn(&str) + Sync)) {
        self.refusal("a frame", &WireError::Unexpected(m.kind()), log);
    }
}

/// The bridge: a bound UDP socket and an open serial line.
pub struct Bridge {
    udp: UdpSocket,
    serial: File,
    serial_path: PathBuf,
    reply_to: Option<SocketAddr>,
}

impl Bridge {
    /// Binds `udp` and opens `serial` at `baud`; replies go to `reply_to`, else to the last
    /// peer that sent an accepted frame.
    pub fn open(
        udp: SocketAddr,
        serial: &Path,
        baud: u32,
        reply_to: Option<SocketAddr>,
    ) -> Result<Self, BridgeError> {
        let sock = UdpSocket::bind(udp).map_err(|e| BridgeError::Udp(udp, e))?;
        sock.set_read_timeout(Some(POLL))
            .map_err(|e| BridgeError::Udp(udp, e))?;
        let file = open_serial(serial, baud)?;
        Ok(Self {
            udp: sock,
            serial: file,
            serial_path: serial.to_path_buf(),
            reply_to,
        })
    }

    /// The UDP address the bridge listens on.
    pub fn local_addr(&self) -> Result<SocketAddr, BridgeError> {
        self.udp
            .local_addr()
            .map_err(|e| BridgeError::Udp(SocketAddr::from(([0, 0, 0, 0], 0)), e))
    }

    /// Passes frames both ways until `stop` is set (checked every 100 ms) or a side fails;
    /// `log` gets the refusals, one line each.
    pub fn run(
        self,
        stop: &AtomicBool,
        log: &(impl Fn(&str) + Sync),
    ) -> Result<BridgeStats, BridgeError> {
        let addr = self.local_addr()?;
        let udp_err = |e| BridgeError::Udp(addr, e);
        let serial_err = |e| BridgeError::Serial(self.serial_path.clone(), e);
        let peer = Mutex::new(self.reply_to);
        let fixed_peer = self.reply_to.is_some();
        let serial_in = self.serial.try_clone().map_err(serial_err)?;
        let serial_out = self.serial;
        let udp_out = self.udp.try_clone().map_err(udp_err)?;
        let udp_in = self.udp;
        let failed = AtomicBool::new(false);
        let quit = || stop.load(Ordering::Relaxed) || failed.load(Ordering::Relaxed);

        let from_udp = || -> Result<(u64, u64, Counters), BridgeError> {
            let mut side = Side::new("UDP");
            let (mut datagrams, mut written) = (0u64, 0u64);
            let mut buf = [0u8; 65_536];
            let mut out = Vec::with_capacity(4 * MAX_FRAME);
            while !quit() {
                let (n, from) = match udp_in.recv_from(&mut buf) {
                    Ok(r) => r,
                    Err(e)
                        if matches!(
                            e.kind(),
                            ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                        ) =>
                    {
                        continue;
                    }
                    Err(e) => return Err(udp_err(e)),
                };
                datagrams += 1;
                out.clear();
                let mut accepted = false;
                let bytes = buf.get(..n).unwrap_or(&[]);
                let mut results = Vec::new();
                side.decoder.feed(bytes, &mut |r| results.push(r));
                if side.decoder.pending() > 0 {
                    // A frame does not span datagrams: the rest is one refused frame.
                    results.extend(side.decoder.push(DELIMITER));
                }
                for r in results {
                    match r {
                        Ok(m) if to_device(&m) => {
                            let mut frame = [0u8; MAX_FRAME];
                            // A decoded message is valid and re-encodes.
                            if let Ok(k) = encode(&m, &mut frame) {
                                out.extend_from_slice(frame.get(..k).unwrap_or(&[]));
                                side.accept();
                                accepted = true;
                                written += 1;
                            }
                        }
                        Ok(m) => side.wrong_way(&m, log),
                        Err(e) => side.refusal(&format!("a frame from {from}"), &e, log),
                    }
                }
                if accepted && !fixed_peer {
                    *peer.lock().unwrap_or_else(|p| p.into_inner()) = Some(from);
                }
                if !out.is_empty() {
                    (&serial_out).write_all(&out).map_err(serial_err)?;
                }
            }
            Ok((datagrams, written, side.counters))
        };

        let from_serial = || -> Result<(u64, u64, Counters), BridgeError> {
            let mut side = Side::new("serial");
            let (mut sent, mut unrouted) = (0u64, 0u64);
            let mut buf = [0u8; 4096];
            while !quit() {
                let n = match (&serial_in).read(&mut buf) {
                    Ok(n) => n,
                    Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                    Err(e) => return Err(serial_err(e)),
                };
                let mut results = Vec::new();
                side.decoder
                    .feed(buf.get(..n).unwrap_or(&[]), &mut |r| results.push(r));
                for r in results {
                    match r {
                        Ok(m) if !to_device(&m) => {
                            let to = *peer.lock().unwrap_or_else(|p| p.into_inner());
                            let mut frame = [0u8; MAX_FRAME];
                            match (to, encode(&m, &mut frame)) {
                                (Some(to), Ok(k)) => {
                                    udp_out
                                        .send_to(frame.get(..k).unwrap_or(&[]), to)
                                        .map_err(udp_err)?;
                                    sent += 1;
                                }
                                _ => unrouted += 1,
                            }
                            side.accept();
                        }
                        Ok(m) => side.wrong_way(&m, log),
                        Err(e) => side.refusal("bytes from the MCU", &e, log),
                    }
                }
            }
            Ok((sent, unrouted, side.counters))
        };

        let run = |f: &dyn Fn() -> Result<(u64, u64, Counters), BridgeError>| {
            let r = f();
            if r.is_err() {
                failed.store(true, Ordering::Relaxed);
            }
            r
        };
        let (a, b) = std::thread::scope(|s| {
            let t = s.spawn(|| run(&from_serial));
            let a = run(&from_udp);
            let b = t.join().unwrap_or_else(|_| {
                Err(BridgeError::Serial(
                    PathBuf::from("(reader)"),
                    std::io::Error::other("the serial reader panicked"),
                ))
            });
            (a, b)
        });
        let ((datagrams, to_serial, udp), (to_udp, unrouted, serial)) = (a?, b?);
        Ok(BridgeStats {
            datagrams,
            udp,
            serial,
            to_serial,
            to_udp,
            unrouted,
        })
    }
}

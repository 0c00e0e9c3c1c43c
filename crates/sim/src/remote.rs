//! A trial's controller across the wire (issue 17, `docs/wire.md`): the firmware image
//! under QEMU on its UART, or its twin in this process (`pingpong_wire::Device`, the same
//! `f32` code), spoken to in the wire protocol, lock-step: every tick the host sends the
//! camera frame of the tick (if any) and a `Tick` with the measured axis positions, and
//! reads the device's answer (a `Strike` for a new plan, then `Commands`).
//!
//! The device runs its built-in controller configuration (`ControllerConfig::<f32>::default()`)
//! with the session's strategy: a run whose controller configuration differs is refused
//! before it starts ([`RemoteError::Config`]), and the session's configuration hash must
//! be the device's ([`pingpong_wire::WireError::ConfigMismatch`]).
//!
//! Every read has a timeout: a QEMU that dies is [`RemoteError::Died`] (with its exit
//! status and the end of its stderr), one that stops answering [`RemoteError::Hung`]. Bad
//! bytes from the device are a typed [`RemoteError::Wire`], a refusal by the device
//! [`RemoteError::Refused`]; both are counted ([`Remote::counters`]) and logged on stderr.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use pingpong_core::control::{ControllerConfig, StrikeInfo};
use pingpong_core::estimate::Observation;
use pingpong_core::robot::AXES;
use pingpong_core::strike::Strategy;
use pingpong_wire::convert::{drive_spec, session_config, strategy_spec, strike_info, wire};
use pingpong_wire::{
    Commands, Counters, Decoder, Device, Frame, Hello, MAX_FRAME, Message, Refusal, Status, Tick,
    WireError, config_hash, encode,
};

use crate::gantry::{AxisCommand, AxisCommands};
use crate::trial::TrialSetup;

/// Which controller a trial runs.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ControllerChoice {
    /// The core's `Controller<f64>` called directly (the default).
    #[default]
    F64,
    /// The firmware's twin in this process: `pingpong_wire::Device` (`f32`) over the wire
    /// protocol's bytes.
    F32,
    /// The firmware image under `qemu-system-arm` (mps2-an386), over its UART.
    Qemu(QemuOptions),
}

impl ControllerChoice {
    /// `"f64"`, `"f32"` or `"qemu"`.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerChoice::F64 => "f64",
            ControllerChoice::F32 => "f32",
            ControllerChoice::Qemu(_) => "qemu",
        }
    }
}

/// How QEMU is run.
#[derive(Clone, Debug, PartialEq)]
pub struct QemuOptions {
    /// The serial-mode firmware image (`pingpong-firmware-serial`, ELF).
    pub firmware: PathBuf,
    /// The QEMU binary.
    pub qemu: PathBuf,
    /// How long a read may wait for the device (its start included).
    pub timeout: Duration,
}

impl QemuOptions {
    /// `firmware` under `qemu-system-arm` from the path, 5 s per read.
    pub fn new(firmware: PathBuf) -> Self {
        Self {
            firmware,
            qemu: PathBuf::from("qemu-system-arm"),
            timeout: Duration::from_secs(5),
        }
    }
}

/// Why the controller across the wire failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum RemoteError {
    /// The run's controller configuration cannot run on the device.
    Config(String),
    /// QEMU could not be started, or the socket failed.
    Io(String),
    /// QEMU exited.
    Died(String),
    /// No answer within the timeout.
    Hung(Duration),
    /// Bad bytes from the device.
    Wire(WireError),
    /// The device refused a message of the host.
    Refused(Refusal),
    /// The device answered out of protocol (another message than the one awaited).
    Protocol(&'static str),
    /// The device did not start the session.
    NoSession(Status),
}

impl core::fmt::Display for RemoteError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RemoteError::Config(e) => write!(f, "controller configuration: {e}"),
            RemoteError::Io(e) => write!(f, "{e}"),
            RemoteError::Died(e) => write!(f, "the device died: {e}"),
            RemoteError::Hung(t) => write!(f, "the device did not answer within {t:?}"),
            RemoteError::Wire(e) => write!(f, "bad bytes from the device: {e}"),
            RemoteError::Refused(r) => write!(f, "the device refused: {r:?}"),
            RemoteError::Protocol(e) => write!(f, "the device answered out of protocol: {e}"),
            RemoteError::NoSession(s) => write!(
                f,
                "the device started no session (its config hash {:#010x}, refusals {})",
                s.config_hash,
                s.counters.refused()
            ),
        }
    }
}

impl std::error::Error for RemoteError {}

/// A QEMU process and its UART's socket.
struct Qemu {
    child: Child,
    stream: UnixStream,
    timeout: Duration,
    _dir: tempfile::TempDir,
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Qemu {
    fn start(o: &QemuOptions) -> Result<Self, RemoteError> {
        let io = |what: &str, e: std::io::Error| RemoteError::Io(format!("{what}: {e}"));
        if !o.firmware.is_file() {
            return Err(RemoteError::Io(format!(
                "no firmware image at {} (build it: cd crates/firmware && cargo build --release)",
                o.firmware.display()
            )));
        }
        let dir = tempfile::tempdir().map_err(|e| io("temporary directory", e))?;
        let sock = dir.path().join("uart0.sock");
        let listener = UnixListener::bind(&sock).map_err(|e| io("socket", e))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| io("socket", e))?;
        let mut child = Command::new(&o.qemu)
            .args(["-M", "mps2-an386", "-cpu", "cortex-m4", "-display", "none"])
            .args(["-monitor", "none", "-chardev"])
            .arg(format!("socket,id=uart0,path={}", sock.display()))
            .args(["-serial", "chardev:uart0", "-kernel"])
            .arg(&o.firmware)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| io(&format!("cannot start {}", o.qemu.display()), e))?;
        let deadline = Instant::now() + o.timeout;
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == ErrorKind::WouldBlock => {
                    if let Ok(Some(st)) = child.try_wait() {
                        return Err(RemoteError::Died(died(&mut child, st)));
                    }
                    if Instant::now() > deadline {
                        let _ = child.kill();
                        let _ = child.wait();
                        return Err(RemoteError::Hung(o.timeout));
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
                Err(e) => return Err(io("socket", e)),
            }
        };
        stream
            .set_nonblocking(false)
            .and_then(|()| stream.set_read_timeout(Some(o.timeout)))
            .map_err(|e| io("socket", e))?;
        Ok(Self {
            child,
            stream,
            timeout: o.timeout,
            _dir: dir,
        })
    }

    fn lost(&mut self, e: std::io::Error) -> RemoteError {
        // Give a dying QEMU a moment to be reaped, so that its status is the reason.
        for _ in 0..50 {
            if let Ok(Some(st)) = self.child.try_wait() {
                return RemoteError::Died(died(&mut self.child, st));
            }
            if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) {
                return RemoteError::Hung(self.timeout);
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        RemoteError::Io(format!("UART socket: {e}"))
    }
}

/// The exit status and the end of QEMU's stderr.
fn died(child: &mut Child, status: std::process::ExitStatus) -> String {
    let mut err = String::new();
    if let Some(mut s) = child.stderr.take() {
        let _ = s.read_to_string(&mut err);
    }
    let tail: String = err.lines().rev().take(3).collect::<Vec<_>>().join(" | ");
    format!(
        "qemu exited ({status}){}",
        if tail.is_empty() {
            String::new()
        } else {
            format!(": {tail}")
        }
    )
}

enum Link {
    /// The device in this process; its answers' bytes queued.
    Twin {
        device: Box<Device>,
        decoder: Box<Decoder>,
        out: Vec<u8>,
    },
    Qemu(Qemu),
}

/// A device's answer to one tick.
pub struct TickReply {
    /// The commands.
    pub commands: Commands,
    /// The new plan's strike, if the tick issued one.
    pub strike: Option<StrikeInfo<f64>>,
    /// Frames the device refused in this exchange.
    pub frames_refused: u32,
}

/// A session with a device.
pub struct Remote {
    link: Link,
    decoder: Decoder,
    name: &'static str,
}

fn send_bytes(msgs: &[Message]) -> Result<Vec<u8>, RemoteError> {
    let mut bytes = Vec::with_capacity(msgs.len() * 64);
    let mut buf = [0u8; MAX_FRAME];
    for m in msgs {
        let n = encode(m, &mut buf).map_err(RemoteError::Wire)?;
        bytes.extend_from_slice(buf.get(..n).unwrap_or(&[]));
    }
    Ok(bytes)
}

/// The session's `Hello` for `setup` at `now_us`: the strategy, the drives, and the hash of
/// the configuration the device will run; refuses a controller configuration the device
/// does not run.
pub fn hello(setup: &TrialSetup, now_us: u64) -> Result<Hello, RemoteError> {
    let mut c = setup.controller;
    c.strategy = Strategy::default();
    if c != ControllerConfig::<f64>::default() {
        return Err(RemoteError::Config(
            "the device runs the default controller configuration (with the run's strategy); \
             this run's differs"
                .into(),
        ));
    }
    let strategy = strategy_spec(&setup.controller.strategy)
        .map_err(|e| RemoteError::Config(e.to_string()))?;
    let cfg = session_config(&ControllerConfig::<f32>::default(), strategy);
    Ok(Hello {
        config_hash: config_hash(&cfg).map_err(|e| RemoteError::Config(e.to_string()))?,
        now_us,
        strategy,
        drive: drive_spec(&setup.drive),
        period_us: setup.drive.period_us,
    })
}

impl Remote {
    /// Connects to the chosen device (`None` for [`ControllerChoice::F64`]) and starts a
    /// session (`Hello`).
    pub fn connect(choice: &ControllerChoice, hello: &Hello) -> Result<Option<Self>, RemoteError> {
        let link = match choice {
            ControllerChoice::F64 => return Ok(None),
            ControllerChoice::F32 => Link::Twin {
                device: Box::new(
                    Device::new(ControllerConfig::<f32>::default())
                        .map_err(|e| RemoteError::Config(e.to_string()))?,
                ),
                decoder: Box::new(Decoder::new()),
                out: Vec::new(),
            },
            ControllerChoice::Qemu(o) => Link::Qemu(Qemu::start(o)?),
        };
        let mut r = Self {
            link,
            decoder: Decoder::new(),
            name: choice.name(),
        };
        // A delimiter first: whatever the device's UART held before is one refused frame.
        r.write(&[pingpong_wire::DELIMITER])?;
        let answer = r.exchange(&[Message::Hello(*hello)], &mut |m| {
            matches!(m, Message::Status(_))
        })?;
        match answer.last() {
            Some(Message::Status(s)) if s.session => Ok(Some(r)),
            Some(Message::Status(s)) => Err(RemoteError::NoSession(*s)),
            _ => Err(RemoteError::Protocol("no status after hello")),
        }
    }

    /// The host side's counters (what it decoded and refused).
    pub fn counters(&self) -> &Counters {
        self.decoder.counters()
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), RemoteError> {
        match &mut self.link {
            Link::Twin {
                device,
                decoder,
                out,
            } => {
                let mut buf = [0u8; MAX_FRAME];
                decoder.feed(bytes, &mut |r| {
                    device.handle(r, &mut |m| {
                        if let Ok(n) = encode(m, &mut buf) {
                            out.extend_from_slice(buf.get(..n).unwrap_or(&[]));
                        }
                    })
                });
                Ok(())
            }
            Link::Qemu(q) => match q.stream.write_all(bytes) {
                Ok(()) => Ok(()),
                Err(e) => Err(q.lost(e)),
            },
        }
    }

    /// Sends `msgs`, then reads until `last` accepts a message; returns what was read.
    fn exchange(
        &mut self,
        msgs: &[Message],
        last: &mut dyn FnMut(&Message) -> bool,
    ) -> Result<Vec<Message>, RemoteError> {
        let bytes = send_bytes(msgs)?;
        self.write(&bytes)?;
        let mut got = Vec::with_capacity(2);
        let mut buf = [0u8; 256];
        loop {
            let chunk: Vec<u8> = match &mut self.link {
                Link::Twin { out, .. } => {
                    if out.is_empty() {
                        return Err(RemoteError::Protocol("the device sent no answer"));
                    }
                    std::mem::take(out)
                }
                Link::Qemu(q) => match q.stream.read(&mut buf) {
                    Ok(0) => {
                        return Err(q.lost(std::io::Error::new(ErrorKind::UnexpectedEof, "closed")));
                    }
                    Ok(n) => buf.get(..n).unwrap_or(&[]).to_vec(),
                    Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                    Err(e) => return Err(q.lost(e)),
                },
            };
            let mut done = false;
            let mut bad = None;
            for b in chunk {
                match self.decoder.push(b) {
                    None => {}
                    Some(Ok(m)) => {
                        done |= last(&m);
                        got.push(m);
                    }
                    Some(Err(e)) => {
                        eprintln!(
                            "{}: refused bytes from the device: {e} ({} refused so far)",
                            self.name,
                            self.decoder.counters().refused()
                        );
                        bad.get_or_insert(e);
                    }
                }
            }
            if let Some(e) = bad {
                return Err(RemoteError::Wire(e));
            }
            if done {
                return Ok(got);
            }
        }
    }

    /// One lock-step tick: the frame of the tick (if any) and the tick; the device's answer.
    pub fn tick(
        &mut self,
        now_us: u64,
        frame: Option<&Observation<f64>>,
        measured: &[f64; AXES],
    ) -> Result<TickReply, RemoteError> {
        let mut msgs = Vec::with_capacity(2);
        if let Some(f) = frame {
            msgs.push(Message::Frame(Frame {
                t_us: f.t_us,
                pos: [wire(f.pos.x), wire(f.pos.y), wire(f.pos.z)],
                cov: f.cov.map(|c| {
                    [
                        c[(0, 0)],
                        c[(0, 1)],
                        c[(0, 2)],
                        c[(1, 1)],
                        c[(1, 2)],
                        c[(2, 2)],
                    ]
                    .map(wire)
                }),
            }));
        }
        msgs.push(Message::Tick(Tick {
            now_us,
            measured: measured.map(wire),
        }));
        let got = self.exchange(&msgs, &mut |m| matches!(m, Message::Commands(_)))?;
        let mut reply = TickReply {
            commands: Commands {
                t_us: now_us,
                axes: [pingpong_wire::AxisCommand::Steps(0); AXES],
                phase: pingpong_wire::Phase::Waiting,
                plan_id: 0,
                event: None,
            },
            strike: None,
            frames_refused: 0,
        };
        for m in got {
            match m {
                Message::Commands(c) => reply.commands = c,
                Message::Strike(s) => reply.strike = Some(strike_info(&s)),
                // A frame the device's estimator checks refuse is the controller's refusal.
                Message::Event(e) if e.refused == Refusal::OutOfRange && frame.is_some() => {
                    reply.frames_refused += 1;
                }
                Message::Event(e) => {
                    eprintln!(
                        "{}: the device refused: {:?} ({} refusals so far)",
                        self.name, e.refused, e.count
                    );
                    return Err(RemoteError::Refused(e.refused));
                }
                _ => return Err(RemoteError::Protocol("an unexpected message")),
            }
        }
        if reply.commands.t_us != now_us {
            return Err(RemoteError::Protocol("commands for another tick"));
        }
        Ok(reply)
    }
}

/// The world's commands for the device's.
pub fn axis_commands(c: &Commands) -> AxisCommands {
    AxisCommands(c.axes.map(|a| match a {
        pingpong_wire::AxisCommand::Steps(n) => AxisCommand::StepperSteps(n),
        pingpong_wire::AxisCommand::Velocity(v) => AxisCommand::ServoVelocity(f64::from(v)),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;
    use crate::trial::{Incoming, TrialError, run_trial, run_trial_on};

    fn default_setup() -> TrialSetup {
        TrialSetup::new(SimConfig::default(), ControllerConfig::default()).expect("fits")
    }

    /// The firmware's twin (f32 over the wire) returns the launched ball that the f64
    /// controller returns, within the limits, home at the end.
    #[test]
    fn the_f32_twin_over_the_wire_returns_a_launched_ball() {
        let s = default_setup();
        let a = run_trial(&s, 11, 0, &Incoming::Launcher).expect("runs");
        let b = run_trial_on(&s, 11, 0, &Incoming::Launcher, &ControllerChoice::F32).expect("runs");
        assert!(a.legal && b.legal, "{:?} {:?}", b.verdict, b.controller);
        assert_eq!(b.limit_violations, 0);
        assert!(b.controller.home_at_end && b.controller.hits == 1);
        assert!(b.controller.plans > 0 && b.controller.frames > 20);
        let strike = b.strike.expect("a strike");
        assert!(strike.error_m.expect("a hit") < 0.03, "{strike:?}");
    }

    /// A controller configuration the device does not run is refused before the trial.
    #[test]
    fn a_configuration_the_device_does_not_run_is_refused() {
        let mut s = default_setup();
        s.controller.commit_s = 0.05;
        let r = run_trial_on(&s, 11, 0, &Incoming::Launcher, &ControllerChoice::F32);
        assert!(
            matches!(r, Err(TrialError::Remote(RemoteError::Config(_)))),
            "{r:?}"
        );
        // A missing firmware image is an error with the path, not a hang.
        let q = ControllerChoice::Qemu(QemuOptions::new(PathBuf::from("/nonexistent.elf")));
        let r = run_trial_on(&default_setup(), 11, 0, &Incoming::Launcher, &q);
        assert!(
            matches!(&r, Err(TrialError::Remote(RemoteError::Io(e))) if e.contains("/nonexistent.elf")),
            "{r:?}"
        );
    }
}

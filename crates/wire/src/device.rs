//! The device side of the protocol: the message loop the firmware runs on its UART (and the
//! host runs in-process as the firmware's twin). Lock-step: the host drives time.
//!
//! - [`Hello`]: a new session: the built-in controller configuration with the session's
//!   strategy, whose [`config_hash`] must be the host's ([`WireError::ConfigMismatch`]
//!   otherwise), and the session's drive configuration; a fresh controller at home at rest.
//!   Answered with [`Status`].
//! - [`Frame`]: kept for the next tick (a newer one replaces it).
//! - [`Tick`]: one controller tick with the kept frame, then the drivers; answered with a
//!   [`Strike`] when a new plan carries one, then [`Commands`].
//! - [`EStop`]: latched until the next `Hello`; every tick passes it to the controller.
//!
//! Every refusal (a bad frame from the decoder, a message before a session, a refused
//! configuration) is counted and answered with an [`Event`] at once; nothing stops the loop.

use pingpong_core::control::{Controller, ControllerConfig};
use pingpong_core::drive::AxisDrivers;
use pingpong_core::estimate::Observation;
use pingpong_core::math::{Mat3, Vec3};

use crate::convert::{axis_command, core, drive_config, session_config, strike};
use crate::message::{Commands, Event, Frame, Hello, Message, Status, Tick};
use crate::{Counters, WireError, config_hash};

struct Session {
    ctrl: Controller<f32>,
    drivers: AxisDrivers<f32>,
    frame: Option<Observation<f32>>,
    estop: bool,
    plan_id: u32,
    hash: u32,
}

/// The device's state: its built-in configuration, the session, the counters.
pub struct Device {
    base: ControllerConfig<f32>,
    base_hash: u32,
    session: Option<Session>,
    counters: Counters,
}

fn observation(f: &Frame) -> Result<Observation<f32>, WireError> {
    let pos: Vec3<f32> = Vec3::new(core(f.pos[0]), core(f.pos[1]), core(f.pos[2]));
    let r = match f.cov {
        None => Observation::new(f.t_us, pos),
        Some([xx, xy, xz, yy, yz, zz]) => {
            Observation::with_covariance(f.t_us, pos, Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz))
        }
    };
    r.map_err(|_| WireError::OutOfRange("frame refused by the estimator's checks"))
}

impl Device {
    /// A device whose controller runs `base` (with each session's strategy).
    ///
    /// # Errors
    /// [`WireError::BadConfig`] if `base` cannot be hashed ([`config_hash`]).
    pub fn new(base: ControllerConfig<f32>) -> Result<Self, WireError> {
        Ok(Self {
            base,
            base_hash: config_hash(&base)?,
            session: None,
            counters: Counters::default(),
        })
    }

    /// What it accepted and refused so far (its decoder's refusals included, as they are
    /// handed to [`Device::handle`]).
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The hash of the configuration the device runs (the session's, else the built-in).
    pub fn config_hash(&self) -> u32 {
        match &self.session {
            Some(s) => s.hash,
            None => self.base_hash,
        }
    }

    fn status(&self) -> Message {
        Message::Status(Status {
            config_hash: self.config_hash(),
            session: self.session.is_some(),
            counters: self.counters,
        })
    }

    fn refuse(&mut self, e: &WireError, send: &mut impl FnMut(&Message)) {
        self.counters.count(e);
        send(&Message::Event(Event {
            refused: e.refusal(),
            count: self.counters.refused(),
        }));
    }

    /// Handles one decoded message (or the decoder's refusal), sending the answers.
    pub fn handle(&mut self, msg: Result<Message, WireError>, send: &mut impl FnMut(&Message)) {
        let r = match msg {
            Ok(Message::Hello(h)) => {
                let r = self.hello(&h);
                self.done(r, send);
                send(&self.status());
                return;
            }
            Ok(m) => self.message(&m, send),
            Err(e) => Err(e),
        };
        self.done(r, send);
    }

    fn done(&mut self, r: Result<(), WireError>, send: &mut impl FnMut(&Message)) {
        match r {
            Ok(()) => self.counters.accepted = self.counters.accepted.saturating_add(1),
            Err(e) => self.refuse(&e, send),
        }
    }

    fn message(&mut self, m: &Message, send: &mut impl FnMut(&Message)) -> Result<(), WireError> {
        match m {
            Message::Frame(f) => {
                let s = self.session.as_mut().ok_or(WireError::NoSession)?;
                s.frame = Some(observation(f)?);
                Ok(())
            }
            Message::EStop(_) => {
                let s = self.session.as_mut().ok_or(WireError::NoSession)?;
                s.estop = true;
                Ok(())
            }
            Message::Tick(t) => self.tick(t, send),
            other => Err(WireError::Unexpected(other.kind())),
        }
    }

    fn hello(&mut self, h: &Hello) -> Result<(), WireError> {
        self.session = None;
        let cfg = session_config(&self.base, h.strategy);
        let hash = config_hash(&cfg)?;
        if hash != h.config_hash {
            return Err(WireError::ConfigMismatch {
                expected: hash,
                got: h.config_hash,
            });
        }
        let ctrl = Controller::new(cfg).map_err(|_| WireError::BadConfig)?;
        let drivers = AxisDrivers::new(drive_config(&h.drive, h.period_us), cfg.home, h.now_us)
            .map_err(|_| WireError::BadConfig)?;
        self.session = Some(Session {
            ctrl,
            drivers,
            frame: None,
            estop: false,
            plan_id: 0,
            hash,
        });
        Ok(())
    }

    fn tick(&mut self, t: &Tick, send: &mut impl FnMut(&Message)) -> Result<(), WireError> {
        let s = self.session.as_mut().ok_or(WireError::NoSession)?;
        let c = s.ctrl.tick(t.now_us, s.frame.take(), s.estop);
        let measured = t.measured.map(core);
        let out = s
            .drivers
            .update_from(&s.ctrl, &c, t.now_us, &measured)
            .map_err(|_| WireError::OutOfRange("the axis drivers refused the tick"))?;
        if c.plan_id != s.plan_id {
            s.plan_id = c.plan_id;
            if let Some(k) = &c.strike {
                send(&Message::Strike(strike(k)));
            }
        }
        send(&Message::Commands(Commands {
            t_us: t.now_us,
            axes: out.each_ref().map(axis_command),
            phase: c.phase.into(),
            plan_id: c.plan_id,
            event: c.event.map(Into::into),
        }));
        Ok(())
    }
}

//! The device's message loop: sessions, refusals answered and counted, and the same
//! commands as the controller and drivers called directly.

mod common;

use common::{decode_all, encoded, servo, stepper};
use pingpong_core::control::replay::frame_at;
use pingpong_core::control::{Controller, ControllerConfig};
use pingpong_core::drive::AxisDrivers;
use pingpong_wire::convert::{axis_command, drive_config, session_config};
use pingpong_wire::*;

const FRAMES: &[u8] = include_bytes!("../../firmware/frames.bin");

fn hello(hash: u32) -> Message {
    Message::Hello(Hello {
        config_hash: hash,
        now_us: 0,
        strategy: StrategySpec::Fuzzy,
        drive: [servo(), servo(), stepper(), stepper(), stepper()],
        period_us: 1000,
    })
}

/// Feeds `bytes` to the device; returns what it sent.
fn run(dev: &mut Device, bytes: &[u8]) -> Vec<Message> {
    let mut dec = Decoder::new();
    let mut sent = Vec::new();
    dec.feed(bytes, &mut |r| dev.handle(r, &mut |m| sent.push(*m)));
    sent
}

fn tick(now_us: u64) -> Message {
    Message::Tick(Tick {
        now_us,
        measured: [0.0, 0.3, 0.25, 0.0, 0.0],
    })
}

#[test]
fn refusals_are_answered_counted_and_the_device_goes_on() {
    let base = ControllerConfig::<f32>::default();
    let hash = config_hash(&session_config(&base, StrategySpec::Fuzzy)).expect("hash");
    let mut dev = Device::new(base).expect("device");
    // A tick before any session.
    let sent = run(&mut dev, &encoded(&tick(0)));
    assert_eq!(
        sent,
        vec![Message::Event(Event {
            refused: Refusal::NoSession,
            count: 1
        })]
    );
    // A wrong hash: refused, no session.
    let sent = run(&mut dev, &encoded(&hello(hash ^ 1)));
    assert!(
        matches!(
            sent[..],
            [
                Message::Event(Event {
                    refused: Refusal::ConfigMismatch,
                    count: 2
                }),
                Message::Status(Status { session: false, .. })
            ]
        ),
        "{sent:?}"
    );
    // Garbage, then a good session: refused once, then accepted.
    let mut b = vec![0x13, 0x37, 0x00];
    b.extend(encoded(&hello(hash)));
    let sent = run(&mut dev, &b);
    assert!(
        matches!(
            sent[..],
            [
                Message::Event(Event {
                    refused: Refusal::BadCobs | Refusal::Truncated,
                    count: 3
                }),
                Message::Status(Status { session: true, .. })
            ]
        ),
        "{sent:?}"
    );
    // A device message sent to the device.
    let sent = run(&mut dev, &encoded(&Message::EStop(EStop { t_us: 0 })));
    assert!(sent.is_empty());
    let sent = run(&mut dev, &encoded(&tick(1000)));
    assert!(
        matches!(
            sent[..],
            [Message::Commands(Commands {
                phase: Phase::EStop,
                ..
            })]
        ),
        "{sent:?}"
    );
    let c = dev.counters();
    assert_eq!(
        (c.protocol, c.config, c.refused(), c.accepted),
        (1, 1, 3, 3)
    );
    let sent = run(
        &mut dev,
        &encoded(&Message::Event(Event {
            refused: Refusal::BadCrc,
            count: 0,
        })),
    );
    assert!(matches!(
        sent[..],
        [Message::Event(Event {
            refused: Refusal::Unexpected,
            ..
        })]
    ));
}

/// The recorded replay through the device over the wire gives the commands of the
/// controller and drivers called directly (the firmware's twin is the same code).
#[test]
fn the_device_over_the_wire_equals_the_direct_calls() {
    let base = ControllerConfig::<f32>::default();
    let cfg = session_config(&base, StrategySpec::Fuzzy);
    let mut dev = Device::new(base).expect("device");
    let first = frame_at::<f32>(FRAMES, 0).expect("a frame").t_us;
    let Message::Hello(mut h) = hello(config_hash(&cfg).expect("hash")) else {
        unreachable!()
    };
    h.now_us = first;
    assert!(matches!(
        run(&mut dev, &encoded(&Message::Hello(h)))[..],
        [Message::Status(Status { session: true, .. })]
    ));
    let mut ctrl = Controller::new(cfg).expect("config");
    let mut drv =
        AxisDrivers::new(drive_config::<f32>(&h.drive, 1000), cfg.home, first).expect("drive");
    let (mut next, mut plans, mut strikes, mut hits) = (0, 0, 0, 0);
    for k in 0..2600u64 {
        let now = first + 1000 * k;
        let mut bytes = Vec::new();
        let mut frame = None;
        while let Some(f) = frame_at::<f32>(FRAMES, next).filter(|f| f.t_us <= now) {
            frame = Some(f);
            next += 1;
        }
        if let Some(f) = frame {
            bytes.extend(encoded(&Message::Frame(Frame {
                t_us: f.t_us,
                pos: [f.pos.x, f.pos.y, f.pos.z],
                cov: None,
            })));
        }
        let measured = [0.0, 0.3, 0.25, 0.0, 0.0];
        bytes.extend(encoded(&Message::Tick(Tick {
            now_us: now,
            measured,
        })));
        let sent = run(&mut dev, &bytes);
        let c = ctrl.tick(now, frame, false);
        let out = drv.update_from(&ctrl, &c, now, &measured).expect("drive");
        let Some(Message::Commands(got)) = sent.last() else {
            panic!("no commands: {sent:?}");
        };
        strikes += sent
            .iter()
            .filter(|m| matches!(m, Message::Strike(_)))
            .count();
        assert_eq!(got.axes, out.each_ref().map(axis_command), "tick {k}");
        assert_eq!((got.plan_id, got.phase), (c.plan_id, c.phase.into()));
        assert_eq!(got.event, c.event.map(Into::into));
        plans += usize::from(c.event == Some(pingpong_core::control::ControlEvent::Planned));
        hits += usize::from(got.event == Some(ControlEvent::Hit));
    }
    assert_eq!(hits, 1);
    assert!(
        plans > 10 && strikes > 10,
        "{plans} plans, {strikes} strikes"
    );
    assert_eq!(dev.counters().refused(), 0);
    assert!(decode_all(&[]).is_empty());
}

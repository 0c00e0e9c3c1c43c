//! The bridge over a UDP socket and a pty loopback: the test plays the vision system on UDP
//! and the microcontroller on the pty's master side (crates/wire's `Device`, the firmware's
//! twin), with bad bytes on both sides.

use std::fs::File;
use std::io::{Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::os::fd::AsFd;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use nix::poll::{PollFd, PollFlags, PollTimeout, poll};
use pingpong_core::control::ControllerConfig;
use pingpong_sim::bridge::Bridge;
use pingpong_sim::config::SimConfig;
use pingpong_sim::remote::hello;
use pingpong_sim::trial::TrialSetup;
use pingpong_wire::{
    Commands, Decoder, Device, Frame, MAX_FRAME, Message, Refusal, Tick, WireError, encode,
};

fn frame(m: &Message) -> Vec<u8> {
    let mut b = [0u8; MAX_FRAME];
    let n = encode(m, &mut b).expect("encodes");
    b[..n].to_vec()
}

/// The messages of the datagrams that arrive within `wait`, until `n` have come.
fn receive(sock: &UdpSocket, n: usize) -> Vec<Message> {
    let mut out = Vec::new();
    let mut buf = [0u8; 2048];
    let mut d = Decoder::new();
    while out.len() < n {
        let Ok(k) = sock.recv(&mut buf) else { break };
        d.feed(&buf[..k], &mut |r| {
            out.push(r.expect("the bridge forwards valid frames"))
        });
    }
    out
}

#[test]
fn frames_pass_both_ways_and_bad_bytes_are_refused_counted_and_logged() {
    let pty = nix::pty::openpty(None, None).expect("a pty");
    let path = nix::unistd::ttyname(pty.slave.as_fd()).expect("its name");
    let bridge = Bridge::open("127.0.0.1:0".parse().expect("addr"), &path, 115_200, None)
        .expect("the bridge opens");
    let at: SocketAddr = bridge.local_addr().expect("bound");
    let stop = AtomicBool::new(false);
    let log = Mutex::new(Vec::<String>::new());

    // The MCU: garbage and a host message first (the bridge refuses both), then the device.
    let mcu_stop = Arc::new(AtomicBool::new(false));
    let mut master = File::from(pty.master);
    let mcu = {
        let stop = Arc::clone(&mcu_stop);
        let mut w = master.try_clone().expect("clone");
        std::thread::spawn(move || {
            let mut device = Device::new(ControllerConfig::<f32>::default()).expect("device");
            let mut d = Decoder::new();
            let mut buf = [0u8; 1024];
            let mut first = true;
            while !stop.load(Ordering::Relaxed) {
                let mut fds = [PollFd::new(master.as_fd(), PollFlags::POLLIN)];
                if poll(&mut fds, PollTimeout::from(50u16)).unwrap_or(0) == 0 {
                    continue;
                }
                let Ok(n) = master.read(&mut buf) else { break };
                if first {
                    first = false;
                    let mut junk = vec![0x42, 0x17, 0x99, 0x00];
                    junk.extend(frame(&Message::Tick(Tick {
                        now_us: 1,
                        measured: [0.0; 5],
                    })));
                    w.write_all(&junk).expect("writes");
                }
                let mut replies = Vec::new();
                d.feed(&buf[..n], &mut |r| {
                    device.handle(r, &mut |m| replies.extend(frame(m)));
                });
                w.write_all(&replies).expect("writes");
            }
            *device.counters()
        })
    };

    std::thread::scope(|s| {
        let run = s.spawn(|| {
            bridge.run(&stop, &|l: &str| {
                log.lock().expect("log").push(l.to_string());
            })
        });
        let vision = UdpSocket::bind("127.0.0.1:0").expect("client");
        vision
            .set_read_timeout(Some(Duration::from_secs(5)))
            .expect("timeout");
        let setup =
            TrialSetup::new(SimConfig::default(), ControllerConfig::default()).expect("setup");
        let h = hello(&setup, 0).expect("hello");
        // Garbage: refused on the UDP side, nothing reaches the MCU.
        vision.send_to(&[0x55, 0x66, 0x77, 0x00], at).expect("send");
        // A session: the MCU's Status comes back to the sender.
        vision
            .send_to(&frame(&Message::Hello(h)), at)
            .expect("send");
        let r = receive(&vision, 1);
        assert!(matches!(r[..], [Message::Status(s)] if s.session), "{r:?}");
        // A frame and a tick in one datagram: the MCU's Commands.
        let mut dg = frame(&Message::Frame(Frame {
            t_us: 500,
            pos: [0.0, 1.0, 0.3],
            cov: None,
        }));
        dg.extend(frame(&Message::Tick(Tick {
            now_us: 1000,
            measured: [0.0, 0.3, 0.3, 0.0, 0.0],
        })));
        vision.send_to(&dg, at).expect("send");
        let r = receive(&vision, 1);
        assert!(
            matches!(r[..], [Message::Commands(Commands { t_us: 1000, .. })]),
            "{r:?}"
        );
        // A device message from the vision side, a frame cut short, a bad CRC: refused.
        let c = match r[0] {
            Message::Commands(c) => c,
            _ => unreachable!(),
        };
        vision
            .send_to(&frame(&Message::Commands(c)), at)
            .expect("send");
        let t = frame(&Message::Tick(Tick {
            now_us: 2000,
            measured: [0.0, 0.3, 0.3, 0.0, 0.0],
        }));
        vision.send_to(&t[..t.len() / 2], at).expect("send");
        let mut bad = t.clone();
        bad[3] ^= 0x01;
        vision.send_to(&bad, at).expect("send");
        // A wrong configuration hash: forwarded; the MCU refuses it (an Event, then a Status
        // without a session), and the bridge passes both back.
        vision
            .send_to(
                &frame(&Message::Hello(pingpong_wire::Hello {
                    config_hash: h.config_hash ^ 1,
                    ..h
                })),
                at,
            )
            .expect("send");
        let r = receive(&vision, 2);
        assert!(
            matches!(r[..], [Message::Event(e), Message::Status(s)] if e.refused == Refusal::ConfigMismatch && !s.session),
            "{r:?}"
        );
        stop.store(true, Ordering::Relaxed);
        let stats = run.join().expect("joins").expect("the bridge ran");
        assert_eq!(stats.datagrams, 7);
        assert_eq!((stats.to_serial, stats.udp.accepted), (4, 4));
        // Garbage (a bad COBS or CRC), the device message, the cut frame, the bad CRC.
        assert_eq!(stats.udp.refused(), 4, "{:?}", stats.udp);
        assert_eq!(stats.udp.protocol, 1);
        assert!(stats.udp.bad_crc >= 1, "{:?}", stats.udp);
        // The MCU's garbage and its host message refused; Status, Commands, Event, Status passed.
        assert_eq!(
            (stats.serial.accepted, stats.to_udp, stats.unrouted),
            (4, 4, 0)
        );
        assert_eq!(stats.serial.refused(), 2, "{:?}", stats.serial);
        assert_eq!(stats.serial.protocol, 1);
    });
    mcu_stop.store(true, Ordering::Relaxed);
    let device = mcu.join().expect("the MCU thread");
    // The device saw only checked frames: no bad bytes reached it, the wrong hash was its own
    // refusal.
    assert_eq!((device.refused(), device.config), (1, 1), "{device:?}");
    let log = log.into_inner().expect("log");
    assert_eq!(log.len(), 6, "{log:#?}");
    assert!(
        log.iter()
            .any(|l| l.contains("UDP refused")
                && l.contains(&WireError::Unexpected(0x10).to_string())),
        "{log:#?}"
    );
    assert!(
        log.iter()
            .any(|l| l.starts_with("bridge: serial refused bytes from the MCU")),
        "{log:#?}"
    );
}

#[test]
fn a_missing_device_or_speed_is_a_clear_error() {
    let any: SocketAddr = "127.0.0.1:0".parse().expect("addr");
    let e = Bridge::open(
        any,
        std::path::Path::new("/nonexistent/ttyX"),
        115_200,
        None,
    )
    .err()
    .expect("refused");
    assert!(
        e.to_string().starts_with("serial /nonexistent/ttyX: "),
        "{e}"
    );
    let pty = nix::pty::openpty(None, None).expect("a pty");
    let path = nix::unistd::ttyname(pty.slave.as_fd()).expect("its name");
    let e = Bridge::open(any, &path, 1234, None).err().expect("refused");
    assert!(e.to_string().starts_with("1234 baud is not one of"), "{e}");
}

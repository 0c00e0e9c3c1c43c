//! The controller's tick (the firmware's entry point) fed arbitrary frame streams: times that
//! jump, stall or go back, positions in and far out of the arena, NaN and ±∞, the e-stop.
//! Checked on every tick: no panic, and the commanded reference of every axis within its
//! travel, speed and acceleration limits (the machine's limits are never commanded past).
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use pingpong_core::control::{Controller, ControllerConfig};
use pingpong_core::estimate::Observation;
use pingpong_core::math::Vec3;

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let cfg = ControllerConfig::<f64>::default();
    let limits = cfg.limits;
    let Ok(mut ctrl) = Controller::new(cfg) else { return };
    let mut now_us: u64 = 1_000_000;
    for _ in 0..400 {
        if b.is_empty() {
            break;
        }
        let op = b.u8();
        now_us = now_us.saturating_add(u64::from(b.u16()) * 8);
        let frame = if op & 1 == 1 {
            let back = u64::from(b.u16());
            let t_us = if op & 2 == 2 { now_us.saturating_sub(back) } else { now_us };
            let p = Vec3::new(b.real(2.0), b.real(3.0), b.real(1.5));
            Observation::new(t_us, p).ok()
        } else {
            None
        };
        let estop = op == 0xff;
        let c = ctrl.tick(now_us, frame, estop);
        for (r, l) in c.reference.iter().zip(limits.axes.iter()) {
            let tol = 1e-9;
            assert!(r.pos.is_finite() && r.vel.is_finite() && r.acc.is_finite(), "{c:?}");
            assert!(r.pos >= l.min - tol && r.pos <= l.max + tol, "travel: {r:?} {l:?}");
            assert!(r.vel.abs() <= l.vel_max * (1.0 + 1e-9) + tol, "speed: {r:?} {l:?}");
            assert!(r.acc.abs() <= l.acc_max * (1.0 + 1e-9) + tol, "acceleration: {r:?} {l:?}");
        }
    }
});

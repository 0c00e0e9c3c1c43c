//! The strike planner asked with arbitrary requests (current axis states, pose, velocity and
//! time of the hit). Checked: no panic; a plan, when one is returned, stays within every
//! axis's travel, speed and acceleration at every sampled time and reaches the pose at the hit.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use pingpong_core::motion::AxisState;
use pingpong_core::plan::{StrikeInput, plan_strike};
use pingpong_core::robot::GantryLimits;

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let limits = GantryLimits::<f64>::default();
    let mut current = [AxisState::default(); 5];
    let mut pose = [0.0; 5];
    let mut vel = [0.0; 5];
    for (i, l) in limits.axes.iter().enumerate() {
        let span = (l.max - l.min).abs().max(1e-3);
        let mid = 0.5 * (l.min + l.max);
        current[i] = AxisState {
            pos: mid + b.real(0.6 * span),
            vel: b.real(1.2 * l.vel_max),
            acc: b.real(1.2 * l.acc_max),
        };
        pose[i] = mid + b.real(0.6 * span);
        vel[i] = b.real(0.8 * l.vel_max);
    }
    let t_hit = b.real(1.0).abs();
    let input = StrikeInput::new(current, pose, vel, t_hit);
    let Ok(plan) = plan_strike(&input, &limits) else { return };
    let end = plan.duration_s();
    assert!(end.is_finite() && end >= 0.0);
    for k in 0..=200 {
        let t = end * f64::from(k) / 200.0;
        for (s, l) in plan.at_time(t).iter().zip(limits.axes.iter()) {
            let tol = 1e-9;
            assert!(s.pos >= l.min - tol && s.pos <= l.max + tol, "travel at {t}: {s:?} {l:?}");
            assert!(s.vel.abs() <= l.vel_max * (1.0 + 1e-9) + tol, "speed at {t}: {s:?} {l:?}");
            assert!(s.acc.abs() <= l.acc_max * (1.0 + 1e-9) + tol, "acceleration at {t}: {s:?} {l:?}");
        }
    }
    let at_hit = plan.pose_at(plan.t_hit_s());
    for (p, q) in at_hit.iter().zip(pose.iter()) {
        assert!((p - q).abs() <= 1e-6, "pose at the hit {at_hit:?} against {pose:?}");
    }
});

//! The core's entry points under hostile input (issue 15), as property tests that run in
//! `cargo test`; the same properties are the cargo-fuzz targets of `crates/core/fuzz`, run
//! for millions of inputs (`docs/hardening.md`).
//!
//! - The controller's tick: whatever the frames (times that jump, stall or go back; positions
//!   far out of the arena; NaN, ±∞) and the e-stop, the commanded reference of every axis stays
//!   within its travel, speed and acceleration.
//! - The strike planner: a plan, when it returns one, stays within the limits at every sampled
//!   time and reaches the requested pose at the hit.
//! - The predictions from any ball state: an error, or a finite answer in the future.

use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::control::{Controller, ControllerConfig};
use pingpong_core::estimate::Observation;
use pingpong_core::math::Vec3;
use pingpong_core::motion::AxisState;
use pingpong_core::plan::{StrikeInput, plan_strike};
use pingpong_core::predict::{
    BounceSelector, Plane, PredictOptions, predict_bounce, predict_crossing,
};
use pingpong_core::robot::{AxisLimits, GantryLimits};
use proptest::prelude::*;

/// A number as a hostile source sends it: mostly plausible, sometimes any bit pattern.
fn real(scale: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -scale..scale,
        1 => any::<u64>().prop_map(f64::from_bits),
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(1e300),
            Just(-1e300),
            Just(5e-324),
            Just(0.0),
        ],
    ]
}

fn within(s: &AxisState<f64>, l: &AxisLimits<f64>) -> Result<(), TestCaseError> {
    let tol = 1e-9;
    prop_assert!(
        s.pos.is_finite() && s.vel.is_finite() && s.acc.is_finite(),
        "{s:?}"
    );
    prop_assert!(
        s.pos >= l.min - tol && s.pos <= l.max + tol,
        "travel {s:?} {l:?}"
    );
    prop_assert!(
        s.vel.abs() <= l.vel_max * (1.0 + 1e-9) + tol,
        "speed {s:?} {l:?}"
    );
    prop_assert!(
        s.acc.abs() <= l.acc_max * (1.0 + 1e-9) + tol,
        "acceleration {s:?} {l:?}"
    );
    Ok(())
}

/// One controller input: time step (8 µs units), a frame (how far back in time, position) or
/// none, the e-stop.
type TickInput = (u16, Option<(bool, u16, (f64, f64, f64))>, bool);

fn tick_input() -> impl Strategy<Value = TickInput> {
    (
        any::<u16>(),
        proptest::option::of((
            any::<bool>(),
            any::<u16>(),
            (real(2.0), real(3.0), real(1.5)),
        )),
        proptest::bool::weighted(0.005),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn the_controller_never_commands_past_the_limits(ticks in proptest::collection::vec(tick_input(), 1..300)) {
        let cfg = ControllerConfig::<f64>::default();
        let limits = cfg.limits;
        let mut ctrl = Controller::new(cfg).expect("default config");
        let mut now_us: u64 = 1_000_000;
        for (dt, frame, estop) in ticks {
            now_us += u64::from(dt) * 8;
            let obs = frame.and_then(|(back, d, (x, y, z))| {
                let t = if back { now_us.saturating_sub(u64::from(d)) } else { now_us };
                Observation::new(t, Vec3::new(x, y, z)).ok()
            });
            let c = ctrl.tick(now_us, obs, estop);
            for (r, l) in c.reference.iter().zip(limits.axes.iter()) {
                within(r, l)?;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn a_strike_plan_stays_within_the_limits(
        cur in proptest::collection::vec((real(0.6), real(1.2), real(1.2)), 5),
        target in proptest::collection::vec((real(0.6), real(0.8)), 5),
        t_hit in real(1.0),
    ) {
        let limits = GantryLimits::<f64>::default();
        let mut current = [AxisState::default(); 5];
        let mut pose = [0.0; 5];
        let mut vel = [0.0; 5];
        for (i, l) in limits.axes.iter().enumerate() {
            let span = (l.max - l.min).abs().max(1e-3);
            let mid = 0.5 * (l.min + l.max);
            let (p, v, a) = cur[i];
            current[i] = AxisState { pos: mid + p * span, vel: v * l.vel_max, acc: a * l.acc_max };
            pose[i] = mid + target[i].0 * span;
            vel[i] = target[i].1 * l.vel_max;
        }
        let input = StrikeInput::new(current, pose, vel, t_hit.abs());
        if let Ok(plan) = plan_strike(&input, &limits) {
            let end = plan.duration_s();
            prop_assert!(end.is_finite() && end >= 0.0);
            for k in 0..=100 {
                let t = end * f64::from(k) / 100.0;
                for (s, l) in plan.at_time(t).iter().zip(limits.axes.iter()) {
                    within(s, l)?;
                }
            }
            for (p, q) in plan.pose_at(plan.t_hit_s()).iter().zip(pose.iter()) {
                prop_assert!((p - q).abs() <= 1e-6, "pose at the hit {p} against {q}");
            }
        }
    }

    #[test]
    fn predictions_from_any_state_are_finite_or_refused(
        p in (real(2.0), real(3.0), real(1.5)),
        v in (real(15.0), real(25.0), real(15.0)),
        w in (real(800.0), real(800.0), real(800.0)),
        t0 in real(10.0),
        z in real(1.0),
    ) {
        let model = BallModel::<f64>::default();
        let s = BallState::new(Vec3::new(p.0, p.1, p.2), Vec3::new(v.0, v.1, v.2), Vec3::new(w.0, w.1, w.2));
        let opts = PredictOptions::default();
        for which in [BounceSelector::Next, BounceSelector::OwnHalf] {
            if let Ok(Some(b)) = predict_bounce(&s, t0, &model, which, opts) {
                prop_assert!(b.dt_s.is_finite() && b.dt_s >= 0.0 && b.point.iter().all(|x| x.is_finite()), "{b:?}");
            }
        }
        if let Ok(Some(c)) = predict_crossing(&s, t0, &model, Plane::height_rising_after_own_bounce(z.abs()), opts) {
            prop_assert!(c.dt_s.is_finite() && c.dt_s >= 0.0 && c.state.pos.iter().all(|x| x.is_finite()), "{c:?}");
        }
    }
}

//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Tests of the axis drivers.

use super::*;
use crate::drive::ServoAxisConfig;
use crate::plan::{StrikeInput, plan_strike};
use crate::pulse::ServoConfig;
use crate::robot::GantryLimits;
use std::vec::Vec;

fn config() -> DriveConfig<f64> {
    let lim = GantryLimits::<f64>::default();
    let servo = |a: Axis| {
        let l = lim.axis(a);
        AxisDriveConfig::Servo(ServoAxisConfig {
            servo: ServoConfig::new(
                l.vel_max,
                1.5 * l.acc_max,
                AxisScaling::from_steps_per_unit(1e6),
            ),
            delay_s: 0.001,
            time_constant_s: 0.004,
        })
    };
    let stepper = |scaling| {
        AxisDriveConfig::Stepper(StepperAxisConfig {
            scaling,
            timing: StepperConfig::default(),
        })
    };
    DriveConfig {
        axes: [
            servo(Axis::X),
            servo(Axis::Y),
            stepper(AxisScaling::linear(200, 8, 1.0, 0.04)),
            stepper(AxisScaling::rotary(200, 8, 5.0)),
            stepper(AxisScaling::rotary(200, 8, 5.0).with_invert(true)),
        ],
        period_us: 1000,
    }
}

fn strike_plan(start: [AxisState<f64>; AXES]) -> StrikeTrajectory<f64> {
    let input = StrikeInput::new(
        start,
        [0.3, 0.6, 0.25, 0.4, -0.3],
        [0.5, 2.0, 0.3, 0.0, 0.0],
        0.45,
    );
    plan_strike(&input, &GantryLimits::default()).expect("feasible")
}

fn rest(p: [f64; AXES]) -> [AxisState<f64>; AXES] {
    p.map(|pos| AxisState {
        pos,
        vel: 0.0,
        acc: 0.0,
    })
}

/// The counts follow round(s·p(t_end)) of the plan through a re-plan in mid-motion, the
/// step events add up to the counts and keep the driver's spacing.
#[test]
fn stepper_counts_follow_the_plan_across_plans() {
    let cfg = config();
    let home = crate::plan::DEFAULT_HOME;
    let t0 = 1_000_000u64;
    let mut d = AxisDrivers::new(cfg, home, t0).expect("valid");
    let first = strike_plan(rest(home));
    let mut plan = first;
    let (mut id, mut plan_t0) = (1u32, t0);
    let mut events: [Vec<StepEvent>; AXES] = Default::default();
    let measured = home;
    for k in 0..1500u64 {
        let now = t0 + k * 1000;
        if k == 200 {
            // Re-plan from the current reference, as the controller does.
            let cur = plan.at_time(plan_time(now, plan_t0));
            let input = StrikeInput::new(
                cur,
                [0.1, 0.7, 0.3, -0.2, 0.2],
                [0.0, 1.5, 0.2, 0.0, 0.0],
                0.3,
            );
            plan = plan_strike(&input, &GantryLimits::default()).expect("feasible");
            id = 2;
            plan_t0 = now;
        }
        let out = d
            .update_with(id, &plan, plan_t0, now, &measured, &mut |a, e| {
                events[a.index()].push(e);
            })
            .expect("update");
        let end = plan.at_time(plan_time(now + 1000, plan_t0));
        for a in [Axis::Z, Axis::S, Axis::P] {
            let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
                panic!("stepper");
            };
            let exact = s.scaling.to_steps(end[a.index()].pos);
            let n = out[a.index()].steps().expect("stepper output");
            assert!(
                (n as f64 - exact).abs() <= 0.5 + 1e-6,
                "tick {k} axis {a:?}: {n} vs {exact}"
            );
        }
    }
    let st = d.stats();
    assert_eq!(st.resync_steps, 0);
    assert_eq!(st.plans_loaded, 2);
    for a in [Axis::Z, Axis::S, Axis::P] {
        let ev = &events[a.index()];
        assert!(!ev.is_empty());
        let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
            panic!("stepper");
        };
        let n0 = nearest_count(s.scaling.to_steps(home[a.index()])).expect("count");
        let net: i64 = ev.iter().map(|e| if e.dir { 1 } else { -1 }).sum();
        assert_eq!(n0 + net, d.steps(a).expect("stepper"));
        for w in ev.windows(2) {
            let gap = w[1].tick - w[0].tick;
            let min = if w[0].dir == w[1].dir {
                s.timing.step_interval_ticks()
            } else {
                s.timing.reversal_ticks()
            };
            assert!(gap >= min, "{a:?}: {w:?}");
        }
    }
    // Back home at the end: the counts of home.
    for a in [Axis::Z, Axis::S, Axis::P] {
        let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
            panic!("stepper");
        };
        let n0 = nearest_count(s.scaling.to_steps(home[a.index()])).expect("count");
        assert_eq!(d.steps(a), Some(n0));
    }
}

/// The drive of `servo_feed_forward_tracks_a_lagging_drive`: a transport delay of one tick
/// and a first-order velocity loop of 4 ms, its step over dt exact (`Exact`) or backward
/// Euler (`Backward`: the simulator's implicit motor).
#[derive(Clone, Copy, Debug)]
enum Lag {
    Exact,
    Backward,
}

/// Drives X and Y of [`strike_plan`] through the model drive `lag` with the drivers'
/// `delay_s`, `time_constant_s`. Returns the worst position error (m) and the worst error of
/// the axis's mean velocity over the tick before and the tick after the hit against the
/// plan's over the same tick (m/s): what the ball meets.
fn track_through(lag: Lag, delay_s: f64, time_constant_s: f64) -> (f64, f64) {
    let mut cfg = config();
    for a in &mut cfg.axes {
        if let AxisDriveConfig::Servo(s) = a {
            s.delay_s = delay_s;
            s.time_constant_s = time_constant_s;
        }
    }
    let home = crate::plan::DEFAULT_HOME;
    let plan = strike_plan(rest(home));
    let hit_us = (plan.t_hit_s() * 1e6).round() as u64;
    let mut d = AxisDrivers::new(cfg, home, 0).expect("valid");
    let (tau, dt): (f64, f64) = (0.004, 0.001);
    let mut pos = home;
    let mut vel = [0.0; AXES];
    let mut queue = [0.0; AXES];
    let (mut worst_pos, mut worst_vel) = (0.0f64, 0.0f64);
    for k in 0..1200u64 {
        let now = k * 1000;
        let out = d.update(1, &plan, 0, now, &pos).expect("update");
        let applied = queue;
        let before = pos;
        for i in [0usize, 1] {
            queue[i] = out[i].velocity().expect("servo");
            let u = applied[i];
            match lag {
                Lag::Exact => {
                    let a = (-dt / tau).exp();
                    pos[i] += u * dt + (vel[i] - u) * tau * (1.0 - a);
                    vel[i] = u + (vel[i] - u) * a;
                }
                Lag::Backward => {
                    vel[i] = (vel[i] + u * dt / tau) / (1.0 + dt / tau);
                    pos[i] += vel[i] * dt;
                }
            }
        }
        let (r0, r1) = (
            plan.at_time(now as f64 * 1e-6),
            plan.at_time((now + 1000) as f64 * 1e-6),
        );
        for i in [0usize, 1] {
            worst_pos = worst_pos.max((r1[i].pos - pos[i]).abs());
            if now + 1000 == hit_us || now == hit_us {
                let planned = (r1[i].pos - r0[i].pos) / dt;
                worst_vel = worst_vel.max(((pos[i] - before[i]) / dt - planned).abs());
            }
        }
    }
    (worst_pos, worst_vel)
}

/// The servo's feed-forward ([`servo_feed_forward`]) makes a lagging drive (delay 1 tick,
/// first-order lag 4 ms) track the plan, and meet the ball at the hit, where the run-up's
/// acceleration ends, with the plan's velocity; the plain feed-forward lags in position, the
/// plan's velocity sampled d + τ ahead in velocity at the hit. The correction removes an
/// initial offset.
#[test]
fn servo_feed_forward_tracks_a_lagging_drive() {
    for lag in [Lag::Exact, Lag::Backward] {
        let (pos, vel) = track_through(lag, 0.001, 0.004);
        let (plain_pos, _) = track_through(lag, 0.0, 0.0);
        let (ahead_pos, ahead_vel) = track_through(lag, 0.005, 0.0);
        assert!(pos < 2e-3, "{lag:?}: position {pos}");
        assert!(plain_pos > 2.0 * pos, "{lag:?}: {pos} vs plain {plain_pos}");
        assert!(ahead_pos < 2e-3, "{lag:?}: sampled ahead {ahead_pos}");
        // Measured: 4.5 / 3.5 mm/s (exact / backward; the command's rate limit, 1.5 a_max
        // here, spreads the step of τ·a where the acceleration ends), 29 / 32 sampled ahead.
        assert!(vel < 5e-3, "{lag:?}: velocity at the hit {vel}");
        assert!(ahead_vel > 2e-2, "{lag:?}: sampled ahead {ahead_vel}");
    }
}

#[test]
fn holds_before_the_first_plan_and_refuses_bad_input() {
    let cfg = config();
    let home = crate::plan::DEFAULT_HOME;
    let mut d = AxisDrivers::new(cfg, home, 0).expect("valid");
    let none = StrikeTrajectory::default();
    let out = d.update(0, &none, 0, 0, &home).expect("update");
    assert_eq!(out[2], AxisOutput::Steps(12_000));
    assert_eq!(out[0].velocity(), Some(0.0));
    assert_eq!(
        d.update(0, &none, 0, 0, &home).map(|_| ()),
        Ok(()),
        "same tick twice is fine"
    );
    let _ = d.update(0, &none, 0, 5_000, &home).expect("update");
    assert_eq!(
        d.update(0, &none, 0, 4_000, &home),
        Err(DriveError::TimeReversed)
    );
    let mut bad = cfg;
    bad.period_us = 0;
    assert!(AxisDrivers::new(bad, home, 0).is_err());
    let mut bad = cfg;
    if let AxisDriveConfig::Servo(s) = &mut bad.axes[0] {
        s.servo = s.servo.with_rate_hz(500);
    }
    assert!(matches!(
        AxisDrivers::new(bad, home, 0),
        Err(DriveError::Config(_))
    ));
    let mut bad = cfg;
    if let AxisDriveConfig::Stepper(s) = &mut bad.axes[2] {
        s.timing = s.timing.with_tick_hz(1_500_000);
    }
    assert!(AxisDrivers::new(bad, home, 0).is_err());
    assert!(AxisDrivers::new(cfg, [f64::NAN; AXES], 0).is_err());
}

#[test]
fn f32_drivers_follow_the_plan() {
    let lim = GantryLimits::<f32>::default();
    let home = crate::plan::DEFAULT_HOME.map(|x| x as f32);
    let cfg = DriveConfig::<f32> {
        axes: [
            AxisDriveConfig::Servo(ServoAxisConfig {
                servo: ServoConfig::new(3.5, 30.0, AxisScaling::from_steps_per_unit(1e5)),
                delay_s: 0.001,
                time_constant_s: 0.004,
            }),
            AxisDriveConfig::Servo(ServoAxisConfig {
                servo: ServoConfig::new(4.0, 30.0, AxisScaling::from_steps_per_unit(1e5)),
                delay_s: 0.001,
                time_constant_s: 0.004,
            }),
            AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling: AxisScaling::linear(200, 8, 1.0, 0.04),
                timing: StepperConfig::default(),
            }),
            AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling: AxisScaling::rotary(200, 8, 5.0),
                timing: StepperConfig::default(),
            }),
            AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling: AxisScaling::rotary(200, 8, 5.0),
                timing: StepperConfig::default(),
            }),
        ],
        period_us: 1000,
    };
    let start = home.map(|pos| AxisState {
        pos,
        vel: 0.0,
        acc: 0.0,
    });
    let input = StrikeInput::new(
        start,
        [0.3, 0.6, 0.25, 0.4, -0.3],
        [0.5, 2.0, 0.3, 0.0, 0.0],
        0.45,
    )
    .with_home(home);
    let plan = plan_strike(&input, &lim).expect("feasible");
    let t0 = 3_000_000u64;
    let mut d = AxisDrivers::new(cfg, home, t0).expect("valid");
    for k in 0..1200u64 {
        let now = t0 + k * 1000;
        let out = d.update(1, &plan, t0, now, &home).expect("update");
        let end = plan.at_time(((k + 1) as f64 * 1e-3) as f32);
        let AxisDriveConfig::Stepper(s) = cfg.axes[2] else {
            panic!("stepper");
        };
        let exact = f64::from(s.scaling.to_steps(end[2].pos));
        let n = out[2].steps().expect("stepper");
        assert!(
            (n as f64 - exact).abs() <= 0.5 + 0.01,
            "tick {k}: {n} vs {exact}"
        );
    }
    assert_eq!(d.stats().resync_steps, 0);
}

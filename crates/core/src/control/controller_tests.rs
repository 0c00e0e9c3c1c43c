//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Closed-loop tests of the controller on the core's own ball model with ideal axes.

use super::*;
use crate::ball::{BallModel, Rollout, RolloutOptions};
use crate::control::ControllerConfig;
use crate::frames::robot_to_table;
use std::vec::Vec;

/// A seeded xorshift for frame noise.
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.next_f64().max(1e-300), self.next_f64());
        (-2.0 * u.ln()).sqrt() * (2.0 * core::f64::consts::PI * v).cos()
    }
}

/// The truth path at 1 ms from a state (frame T).
fn truth(p: [f64; 3], v: [f64; 3], w: [f64; 3]) -> Vec<BallState<f64>> {
    let s = BallState::new(Vec3::from(p), Vec3::from(v), Vec3::from(w));
    let model = BallModel::<f64>::default();
    let opts = RolloutOptions::default().with_max_steps(1500);
    Rollout::new(s, 0.0, &model, opts)
        .expect("valid")
        .map(|x| x.state)
        .collect()
}

/// Where the ball's centre is at the contact for a paddle at `rf` (frame M → T): the
/// paddle centre plus `offset` along its normal `(−sin S cos P, cos S cos P, sin P)`.
fn contact_point(rf: &[AxisState<f64>; 5], offset: f64) -> Vec3<f64> {
    let (s, p) = (rf[3].pos, rf[4].pos);
    let n = Vec3::new(-s.sin() * p.cos(), s.cos() * p.cos(), p.sin());
    robot_to_table(&Vec3::new(rf[0].pos, rf[1].pos, rf[2].pos)) + n * offset
}

struct Run {
    cmds: Vec<Commands<f64>>,
}

/// Runs the controller at 1 kHz for the truth path; frames at 100 Hz with σ noise; frames
/// stop after `frames_until_ms`; e-stop from `estop_at_ms`.
fn run(
    cfg: ControllerConfig<f64>,
    tr: &[BallState<f64>],
    sigma_m: f64,
    frames_until_ms: usize,
    estop_at_ms: usize,
    total_ms: usize,
) -> Run {
    run_late(cfg, tr, sigma_m, frames_until_ms, estop_at_ms, total_ms, 0)
}

/// [`run`] with every frame delivered `latency_ms` after its capture (stamped at capture).
fn run_late(
    cfg: ControllerConfig<f64>,
    tr: &[BallState<f64>],
    sigma_m: f64,
    frames_until_ms: usize,
    estop_at_ms: usize,
    total_ms: usize,
    latency_ms: usize,
) -> Run {
    let mut c = Controller::new(cfg).expect("valid config");
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let t0_us = 5_000_000u64;
    let mut cmds = Vec::new();
    for k in 0..total_ms {
        let now = t0_us + k as u64 * 1000;
        let frame = k
            .checked_sub(latency_ms)
            .filter(|cap| k % 10 == 0 && *cap < frames_until_ms && *cap < tr.len())
            .map(|cap| {
                let n = Vec3::new(rng.gauss(), rng.gauss(), rng.gauss()) * sigma_m;
                Observation::new(t0_us + cap as u64 * 1000, tr[cap].pos + n).expect("finite")
            });
        cmds.push(c.tick(now, frame, k >= estop_at_ms));
    }
    Run { cmds }
}

fn within_limits(cfg: &ControllerConfig<f64>, cmds: &[Commands<f64>]) {
    for (k, c) in cmds.iter().enumerate() {
        for (s, lim) in c.reference.iter().zip(cfg.limits.axes.iter()) {
            let tol = 1e-9;
            assert!(
                s.pos >= lim.min - tol && s.pos <= lim.max + tol,
                "tick {k}: pos {s:?}"
            );
            assert!(s.vel.abs() <= lim.vel_max + tol, "tick {k}: vel {s:?}");
            assert!(s.acc.abs() <= lim.acc_max + tol, "tick {k}: acc {s:?}");
        }
    }
}

fn incoming() -> Vec<BallState<f64>> {
    truth([0.1, 1.2, 0.40], [-0.3, -5.0, 0.8], [-20.0, 0.0, 5.0])
}

#[test]
fn strikes_an_incoming_ball_and_returns_home() {
    let cfg = ControllerConfig::<f64> {
        strategy: Strategy::fixed_height(),
        ..Default::default()
    };
    let tr = incoming();
    let r = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 2500);
    within_limits(&cfg, &r.cmds);
    let hit = r
        .cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Hit))
        .expect("a hit");
    let strike = r.cmds[hit].strike.expect("strike info");
    // At the hit, the ball's centre is where the paddle (reference, frame M) holds it: the
    // paddle centre plus the contact offset along the normal (frame T → M).
    let ball = tr[hit].pos;
    let paddle = contact_point(&r.cmds[hit].reference, cfg.paddle_offset_m);
    let miss = (ball - paddle).norm();
    assert!(miss < 0.02, "paddle {paddle:?} vs ball {ball:?}: {miss} m");
    assert_eq!(strike.strategy, StrategyKind::FixedHeight);
    assert!(
        (strike.pose[2] - 0.22).abs() < 0.01,
        "fixed-height plane at 0.22 m: {:?}",
        strike.pose
    );
    // Phases in order, and home at the end.
    let phases: Vec<Phase> = r.cmds.iter().map(|c| c.phase).collect();
    let first = |p: Phase| phases.iter().position(|&q| q == p).expect("phase seen");
    let planned = r
        .cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Planned));
    assert_eq!(planned, Some(first(Phase::Approach)));
    assert!(first(Phase::Approach) < first(Phase::FollowThrough));
    assert!(first(Phase::FollowThrough) < first(Phase::Return));
    assert!(r.cmds.iter().any(|c| c.event == Some(ControlEvent::Home)));
    let last = r.cmds.last().expect("ticks");
    assert_eq!(last.phase, Phase::Waiting);
    for (s, h) in last.reference.iter().zip(cfg.home.iter()) {
        assert!((s.pos - h).abs() < 1e-9 && s.vel == 0.0);
    }
    // It re-planned as the prediction sharpened.
    assert!(
        r.cmds[hit].plan_id > 1,
        "plans issued: {}",
        r.cmds[hit].plan_id
    );
}

#[test]
fn fuzzy_strategy_strikes_too() {
    let cfg = ControllerConfig::<f64>::default();
    let tr = incoming();
    let r = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 1500);
    within_limits(&cfg, &r.cmds);
    let hit = r
        .cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Hit))
        .expect("a hit");
    let ball = tr[hit].pos;
    let rf = r.cmds[hit].reference;
    let paddle = contact_point(&rf, cfg.paddle_offset_m);
    assert!(
        (ball - paddle).norm() < 0.02,
        "miss {}",
        (ball - paddle).norm()
    );
    assert_eq!(
        r.cmds[hit].strike.map(|s| s.strategy),
        Some(StrategyKind::Fuzzy)
    );
}

#[test]
fn same_frames_give_the_same_commands() {
    let cfg = ControllerConfig::<f64>::default();
    let tr = incoming();
    let a = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 1200);
    let b = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 1200);
    assert_eq!(a.cmds, b.cmds);
}

#[test]
fn lost_frames_give_up_and_go_home() {
    let cfg = ControllerConfig::<f64>::default();
    let tr = incoming();
    // Frames stop 150 ms in: tracking, maybe planned, then nothing.
    let r = run(cfg, &tr, 0.002, 150, usize::MAX, 2500);
    within_limits(&cfg, &r.cmds);
    assert!(
        r.cmds
            .iter()
            .any(|c| c.event == Some(ControlEvent::Abandoned(AbandonReason::LostFrames)))
    );
    assert!(!r.cmds.iter().any(|c| c.event == Some(ControlEvent::Hit)));
    let last = r.cmds.last().expect("ticks");
    assert_eq!(last.phase, Phase::Waiting);
    for (s, h) in last.reference.iter().zip(cfg.home.iter()) {
        assert!((s.pos - h).abs() < 1e-9);
    }
}

#[test]
fn a_late_camera_is_not_a_lost_camera() {
    // Every frame arrives 60 ms after its capture (longer than coast_us): the controller
    // still plans and strikes, because frames keep arriving.
    let cfg = ControllerConfig::<f64> {
        strategy: Strategy::fixed_height(),
        ..Default::default()
    };
    let r = run_late(cfg, &incoming(), 0.002, usize::MAX, usize::MAX, 2500, 60);
    within_limits(&cfg, &r.cmds);
    assert!(r.cmds.iter().any(|c| c.event == Some(ControlEvent::Hit)));
    assert!(
        !r.cmds
            .iter()
            .any(|c| c.event == Some(ControlEvent::Abandoned(AbandonReason::LostFrames)))
    );
}

#[test]
fn estop_brakes_within_limits_and_holds() {
    let cfg = ControllerConfig::<f64>::default();
    let tr = incoming();
    // E-stop in the middle of the approach.
    let r = run(cfg, &tr, 0.002, usize::MAX, 380, 1200);
    within_limits(&cfg, &r.cmds);
    assert!(r.cmds[380].event == Some(ControlEvent::EStop));
    let last = r.cmds.last().expect("ticks");
    assert_eq!(last.phase, Phase::EStop);
    assert!(last.reference.iter().all(|s| s.vel.abs() < 1e-9));
    // Braking never speeds an axis up.
    for w in r.cmds[380..].windows(2) {
        for (a, b) in w[0].reference.iter().zip(w[1].reference.iter()) {
            assert!(b.vel.abs() <= a.vel.abs() + 1e-12);
        }
    }
}

#[test]
fn unreachable_ball_is_never_planned() {
    let cfg = ControllerConfig::<f64>::default();
    // A ball far to the side: bounces at x ≈ 0.7 and leaves the travel box sideways.
    let tr = truth([0.6, 1.2, 0.35], [1.5, -5.0, 0.8], [0.0; 3]);
    let r = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 1500);
    within_limits(&cfg, &r.cmds);
    assert!(!r.cmds.iter().any(|c| c.event == Some(ControlEvent::Hit)));
    assert!(r.cmds.iter().all(|c| c.phase != Phase::FollowThrough));
}

#[test]
fn garbage_frames_are_refused_and_config_is_validated() {
    let cfg = ControllerConfig::<f64>::default();
    let mut c = Controller::new(cfg).expect("valid");
    let ok = Observation::new(1_000, Vec3::new(0.0, 1.0, 0.3)).expect("finite");
    let _ = c.tick(1_000, Some(ok), false);
    // Out of order.
    let old = Observation {
        t_us: 10,
        pos: Vec3::new(0.0, 1.0, 0.3),
        cov: None,
    };
    assert_eq!(
        c.tick(2_000, Some(old), false).event,
        Some(ControlEvent::FrameRefused)
    );
    let mut bad = cfg;
    bad.home[2] = 5.0;
    assert!(Controller::new(bad).is_err());
    let mut bad = cfg;
    bad.coast_us = bad.give_up_us + 1;
    assert!(Controller::new(bad).is_err());
}

#[test]
fn f32_controller_strikes() {
    let cfg = ControllerConfig::<f32> {
        strategy: Strategy::fixed_height(),
        ..Default::default()
    };
    let tr = incoming();
    let mut c = Controller::new(cfg).expect("valid");
    let mut hit = None;
    for k in 0..1500usize {
        let now = 1_000_000 + k as u64 * 1000;
        let frame = (k % 10 == 0 && k < tr.len()).then(|| {
            let p = tr[k].pos;
            Observation::new(now, Vec3::new(p.x as f32, p.y as f32, p.z as f32)).expect("finite")
        });
        let cmd = c.tick(now, frame, false);
        if cmd.event == Some(ControlEvent::Hit) {
            hit = Some((k, cmd));
        }
    }
    let (k, cmd) = hit.expect("a hit in f32");
    let ball = tr[k].pos;
    let rf = cmd.reference;
    let rf64 = rf.map(|a| AxisState {
        pos: f64::from(a.pos),
        vel: f64::from(a.vel),
        acc: f64::from(a.acc),
    });
    let paddle = contact_point(&rf64, f64::from(cfg.paddle_offset_m));
    assert!(
        (ball - paddle).norm() < 0.02,
        "f32 miss {}",
        (ball - paddle).norm()
    );
}

/// Like [`run`] (frames at 100 Hz, σ noise, from tick 0), calling `each(controller, tick,
/// commands, had_frame)` after every tick.
fn run_observed(
    cfg: ControllerConfig<f64>,
    tr: &[BallState<f64>],
    sigma_m: f64,
    total_ms: usize,
    mut each: impl FnMut(&Controller<f64>, usize, &Commands<f64>, bool),
) -> Vec<Commands<f64>> {
    let mut c = Controller::new(cfg).expect("valid config");
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let t0_us = 5_000_000u64;
    let mut cmds = Vec::new();
    for k in 0..total_ms {
        let now = t0_us + k as u64 * 1000;
        let frame = (k % 10 == 0 && k < tr.len()).then(|| {
            let n = Vec3::new(rng.gauss(), rng.gauss(), rng.gauss()) * sigma_m;
            Observation::new(now, tr[k].pos + n).expect("finite")
        });
        let cmd = c.tick(now, frame, false);
        each(&c, k, &cmd, frame.is_some());
        cmds.push(cmd);
    }
    cmds
}

/// The likely strike's σ at tick `k` of a run started at 5 s (see [`run_observed`]).
fn likely_sigma(c: &Controller<f64>, k: usize) -> Option<f64> {
    let now = 5_000_000u64 + k as u64 * 1000;
    let e = c.estimator().predict(now).ok()?;
    c.likely_strike(now, &e).sigma_m
}

/// Between two ticks (1 ms) no axis moves faster or changes its velocity faster than its
/// limits allow: a new plan (a re-target, a strike, an abandon) starts where the reference
/// was.
fn continuous(cfg: &ControllerConfig<f64>, cmds: &[Commands<f64>]) {
    for (k, w) in cmds.windows(2).enumerate() {
        for ((a, b), lim) in w[0]
            .reference
            .iter()
            .zip(w[1].reference.iter())
            .zip(cfg.limits.axes.iter())
        {
            assert!(
                (b.pos - a.pos).abs() <= lim.vel_max * 1e-3 + 1e-9,
                "tick {k}: {a:?} -> {b:?}"
            );
            assert!(
                (b.vel - a.vel).abs() <= lim.acc_max * 1e-3 + 1e-9,
                "tick {k}: {a:?} -> {b:?}"
            );
        }
    }
}

/// A ball that goes wide and fast: from home, no strike is reachable in time at first.
/// Since the selection checks its points from the moving axes' state (not from rest) and
/// on the executed pose, the former ball (1, −6, 0.8) m/s was reachable at once; this one
/// (faster, steeper, with spin about +X) is refused first in the whole family
/// v_y −6.3 … −6.5 m/s around it.
fn wide_fast() -> Vec<BallState<f64>> {
    truth([0.0, 1.2, 0.40], [1.0, -6.4, 1.2], [40.0, 0.0, 0.0])
}

#[test]
fn uncertain_refusals_preposition_then_strike() {
    // One refusal on a confident prediction after the bounce would abandon.
    let cfg = ControllerConfig::<f64> {
        abandon_frames: 1,
        ..Default::default()
    };
    let tr = wide_fast();
    let limit = cfg.paddle_radius_m / cfg.confidence_sigmas;
    let mut refused_uncertain = 0;
    let mut last_plan_sigma = None;
    let cmds = run_observed(cfg, &tr, 0.002, 1500, |c, k, cmd, _| match cmd.event {
        Some(ControlEvent::Prepositioned) => {
            let s = likely_sigma(c, k).expect("a predicted crossing");
            assert!(
                s > limit,
                "tick {k}: refused on a confident prediction, σ {s}"
            );
            refused_uncertain += 1;
        }
        Some(ControlEvent::Planned) => last_plan_sigma = likely_sigma(c, k),
        _ => {}
    });
    within_limits(&cfg, &cmds);
    continuous(&cfg, &cmds);
    assert!(refused_uncertain >= 1, "the first selections are refused");
    let hit = cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Hit))
        .expect("a hit");
    assert!(
        !cmds[..hit]
            .iter()
            .any(|c| matches!(c.event, Some(ControlEvent::Abandoned(_)))),
        "abandoned before the strike"
    );
    let first_plan = cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Planned))
        .expect("planned");
    let first_pre = cmds
        .iter()
        .position(|c| c.event == Some(ControlEvent::Prepositioned))
        .expect("pre-positioned");
    assert!(first_pre < first_plan);
    // The last re-plan was made on a confident prediction, and the paddle meets the ball.
    let s = last_plan_sigma.expect("σ at the last plan");
    assert!(s <= limit, "σ at the last plan {s}");
    let paddle = contact_point(&cmds[hit].reference, cfg.paddle_offset_m);
    let miss = (tr[hit].pos - paddle).norm();
    assert!(miss < 0.02, "miss {miss} m");
}

/// A ball too fast and too wide for the gantry (7 m/s, 1 m/s sideways).
fn too_fast() -> Vec<BallState<f64>> {
    truth([0.0, 1.2, 0.40], [1.0, -7.0, 0.8], [-20.0, 0.0, 0.0])
}

#[test]
fn confident_unreachable_ball_is_abandoned_and_its_bounce_kept() {
    let cfg = ControllerConfig::<f64>::default();
    let tr = too_fast();
    let limit = cfg.paddle_radius_m / cfg.confidence_sigmas;
    let mut abandoned = None;
    let mut bounce_after = Vec::new();
    let mut events_after = Vec::new();
    let cmds = run_observed(cfg, &tr, 0.002, 1500, |c, k, cmd, frame| {
        if cmd.event == Some(ControlEvent::Abandoned(AbandonReason::Unreachable)) {
            let s = likely_sigma(c, k).expect("a predicted crossing");
            assert!(s <= limit, "abandoned on an uncertain prediction, σ {s}");
            assert!(c.estimator().own_half_bounce_seen());
            abandoned = Some(k);
        }
        if let Some(a) = abandoned.filter(|&a| k > a) {
            events_after.extend(cmd.event);
            // While the ball still comes (frames arrive, it is over the table), the track
            // and its bounce survive the refused selections.
            if frame && k < a + 100 {
                bounce_after.push(c.estimator().own_half_bounce_seen());
            }
        }
    });
    within_limits(&cfg, &cmds);
    continuous(&cfg, &cmds);
    let a = abandoned.expect("abandoned as unreachable");
    assert!(!cmds.iter().any(|c| c.event == Some(ControlEvent::Hit)));
    assert!(bounce_after.len() >= 5, "{bounce_after:?}");
    assert!(bounce_after.iter().all(|&b| b), "{bounce_after:?}");
    // No pre-positioning and no second abandon once given up; home at the end.
    assert!(
        !events_after.iter().any(|e| matches!(
            e,
            ControlEvent::Prepositioned | ControlEvent::Abandoned(_) | ControlEvent::Tracking
        )),
        "after the abandon at tick {a}: {events_after:?}"
    );
    let last = cmds.last().expect("ticks");
    assert_eq!(last.phase, Phase::Waiting);
    for (s, h) in last.reference.iter().zip(cfg.home.iter()) {
        assert!((s.pos - h).abs() < 1e-9 && s.vel == 0.0);
    }
}

#[test]
fn uncertain_unreachable_ball_is_not_abandoned() {
    // The same ball, with a paddle that absorbs nothing: no prediction is ever confident,
    // so the refusals pre-position until the ball is gone, never "unreachable".
    let cfg = ControllerConfig::<f64> {
        paddle_radius_m: 1e-6,
        ..Default::default()
    };
    let tr = too_fast();
    let cmds = run(cfg, &tr, 0.002, usize::MAX, usize::MAX, 1500);
    within_limits(&cfg, &cmds.cmds);
    continuous(&cfg, &cmds.cmds);
    let events: Vec<ControlEvent> = cmds.cmds.iter().filter_map(|c| c.event).collect();
    assert!(events.contains(&ControlEvent::Prepositioned));
    assert!(!events.contains(&ControlEvent::Abandoned(AbandonReason::Unreachable)));
    assert!(
        events.contains(&ControlEvent::Abandoned(AbandonReason::BallGone))
            || events.contains(&ControlEvent::Abandoned(AbandonReason::LostFrames)),
        "{events:?}"
    );
    assert_eq!(cmds.cmds.last().map(|c| c.phase), Some(Phase::Waiting));
}

#[test]
fn prepositioning_stays_within_the_limits() {
    // Balls across and beyond the travel, low, fast: every tick's reference within travel,
    // speed and acceleration, continuous across re-targets, and at most one re-target per
    // `preposition_frames` frames.
    let cfg = ControllerConfig::<f64>::default();
    let mut moves = 0;
    for x0 in [-0.6, 0.0, 0.3, 0.5] {
        for vx in [-1.6, -0.5, 0.8, 1.6] {
            for (vy, vz) in [(-5.0, 0.8), (-7.0, 0.3)] {
                let tr = truth([x0, 1.2, 0.35], [vx, vy, vz], [-20.0, 0.0, 5.0]);
                let mut frames_since = usize::MAX;
                let cmds = run_observed(cfg, &tr, 0.002, 1500, |_, k, cmd, frame| {
                    if frame {
                        frames_since = frames_since.saturating_add(1);
                    }
                    if cmd.event == Some(ControlEvent::Prepositioned) {
                        assert!(
                            frames_since >= usize::from(cfg.preposition_frames),
                            "tick {k}: re-targeted after {frames_since} frames"
                        );
                        frames_since = 0;
                        moves += 1;
                    }
                });
                within_limits(&cfg, &cmds);
                continuous(&cfg, &cmds);
                assert_eq!(cmds.last().map(|c| c.phase), Some(Phase::Waiting));
            }
        }
    }
    assert!(moves >= 10, "pre-positioning moves: {moves}");
}

#[test]
fn the_reach_check_keeps_the_refinement_of_the_selected_strike() {
    use crate::control::refine::refine_strike;
    use crate::strike::{Robot, Strike, select_strike};
    let cfg = ControllerConfig::<f64>::default();
    let ball = incoming()[150];
    let robot = Robot {
        limits: cfg.limits,
        current: cfg.home.map(|pos| AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        }),
        home: cfg.home,
    };
    let reach = ExecutedReach::new(&cfg);
    let c = select_strike(
        &cfg.strategy,
        &ball,
        0.0,
        &cfg.model,
        &robot,
        &cfg.target,
        &cfg.select,
        &reach,
    )
    .expect("a strike");
    let fresh = refine_strike(&cfg, &c.strike).expect("refined");
    assert_eq!(reach.refined(&c.strike), Some(fresh));
    let other = Strike {
        time_left_s: c.strike.time_left_s + 1e-3,
        ..c.strike
    };
    assert!(reach.refined(&other).is_none());
    assert!(ExecutedReach::new(&cfg).refined(&c.strike).is_none());
}

#[test]
fn a_frame_that_does_not_move_the_prediction_keeps_the_plan() {
    // Noise-free frames: once planned, a frame whose prediction at the planned strike time
    // stays within keep_pos_m / keep_vel_mps keeps the plan (no event, the same plan id);
    // with the tolerances at 0 every such frame re-plans.
    let tr = incoming();
    let count = |cfg: ControllerConfig<f64>| {
        let r = run(cfg, &tr, 0.0, usize::MAX, usize::MAX, 1500);
        within_limits(&cfg, &r.cmds);
        let planned = r
            .cmds
            .iter()
            .filter(|c| c.event == Some(ControlEvent::Planned))
            .count();
        let hit = r.cmds.iter().any(|c| c.event == Some(ControlEvent::Hit));
        (planned, hit)
    };
    let every = ControllerConfig::<f64> {
        keep_pos_m: 0.0,
        keep_vel_mps: 0.0,
        ..ControllerConfig::default()
    };
    let (kept, hit_kept) = count(ControllerConfig::default());
    let (replanned, hit_every) = count(every);
    std::println!("planned {kept} with the keep tolerances, {replanned} without");
    assert!(hit_kept && hit_every);
    assert!(kept < replanned, "{kept} vs {replanned}");
}

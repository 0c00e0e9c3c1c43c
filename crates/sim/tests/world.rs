//! The world end to end: determinism, gantry tracking, the paddle's rubber in the loop,
//! the limit monitor, a launched ball seen by the camera.

use pingpong_core::ball::BallState;
use pingpong_core::math::Vec3;
use pingpong_core::robot::Axis;
use pingpong_sim::config::{Drive, Randomisation, SimConfig};
use pingpong_sim::gantry::{AxisCommand, AxisCommands, LimitKind};
use pingpong_sim::launcher::Launch;
use pingpong_sim::paddle::{Face, rubber_impact};
use pingpong_sim::truth_ball::BallEventKind;
use pingpong_sim::world::{StepOutput, World, WorldEvent};

fn nominal() -> SimConfig {
    SimConfig {
        randomise: Randomisation::off(),
        ..SimConfig::default()
    }
}

fn steps_of(w: &World, a: Axis, pos: f64) -> AxisCommand {
    AxisCommand::StepperSteps(w.gantry().steps_for(a, pos).expect("a stepper axis"))
}

/// A scripted controller: Y and X by velocity, Z, S, P by steps, all smooth.
fn script(w: &World, k: u64) -> AxisCommands {
    let t = k as f64 * 1e-3;
    let home = w.config().gantry.home;
    let wave = |amp: f64, f: f64| amp * (core::f64::consts::TAU * f * t).sin();
    let dwave = |amp: f64, f: f64| {
        amp * core::f64::consts::TAU * f * (core::f64::consts::TAU * f * t).cos()
    };
    AxisCommands::hold()
        .with(Axis::X, AxisCommand::ServoVelocity(dwave(0.3, 1.0)))
        .with(Axis::Y, AxisCommand::ServoVelocity(dwave(0.2, 1.5)))
        .with(Axis::Z, steps_of(w, Axis::Z, home[2] + wave(0.05, 1.0)))
        .with(Axis::S, steps_of(w, Axis::S, wave(0.5, 1.0)))
        .with(Axis::P, steps_of(w, Axis::P, wave(0.3, 2.0)))
}

fn run_scripted(seed: u64, steps: u64) -> Vec<StepOutput> {
    let mut w = World::new(SimConfig::default(), seed).expect("valid config");
    w.launch_drawn().expect("a launch");
    let mut outs = Vec::new();
    for k in 0..steps {
        let c = script(&w, k);
        outs.push(w.step(&c).clone());
    }
    outs
}

#[test]
fn same_seed_same_world_bit_for_bit() {
    let a = run_scripted(11, 1500);
    let b = run_scripted(11, 1500);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        // PartialEq on f64 is bitwise equality here (no NaN anywhere).
        assert_eq!(x, y, "diverged at t = {} µs", x.t_us);
    }
    let frames: usize = a.iter().map(|o| o.frames.len()).sum();
    let events: usize = a.iter().map(|o| o.events.len()).sum();
    assert!(frames > 40, "the camera saw the ball ({frames} frames)");
    assert!(events > 2, "{events} events");
    let c = run_scripted(12, 1500);
    assert_ne!(a, c, "another seed, another trial");
}

#[test]
fn servo_follows_a_velocity_trapezoid() {
    // Y: 0 → 3 m/s at 15 m/s², cruise, → 0; the drive answers after its 1 ms command
    // delay with a first-order lag τ = 4 ms: the tracking error on the ramps is a·τ.
    let mut w = World::new(nominal(), 0).expect("valid");
    let Drive::Servo(d) = w.config().gantry.axis(Axis::Y).drive else {
        panic!("Y is a servo");
    };
    let (acc, vmax) = (15.0, 3.0);
    let v_cmd = |k: u64| {
        let t = k as f64 * 1e-3;
        (acc * t).min(vmax).min((acc * (0.45 - t)).max(0.0))
    };
    let delay = u64::from(d.delay_steps);
    let mut worst = 0.0f64;
    let mut worst_late = 0.0f64;
    for k in 0..500 {
        let out = w.step(&AxisCommands::hold().with(Axis::Y, AxisCommand::ServoVelocity(v_cmd(k))));
        let v = out.joints.vel[Axis::Y.index()];
        // The command the drive acted on in this step.
        let applied = if k >= delay { v_cmd(k - delay) } else { 0.0 };
        let err = (v - applied).abs();
        worst = worst.max(err);
        // Late in the cruise the lag has decayed.
        if (225..250).contains(&k) {
            worst_late = worst_late.max(err);
        }
    }
    let bound = acc * d.time_constant_s + 0.01;
    println!(
        "servo Y: worst velocity error {worst:.4} m/s (bound a·τ + 1 cm/s = {bound:.4}), cruise {worst_late:.2e}"
    );
    assert!(worst <= bound, "{worst} > {bound}");
    assert!(worst_late < 1e-3, "cruise error {worst_late}");
    assert!(w.limits().violations() == 0);
}

#[test]
fn steppers_follow_their_step_counts() {
    // Z: 0.3 → 0.35 m and S, P: ±0.5 rad in smooth cosine moves (0.3 s), commanded as
    // step counts every ms: each command is the count at the end of its step.
    let mut w = World::new(nominal(), 0).expect("valid");
    let cos_move = |a: f64, b: f64, t: f64| {
        let s = (t / 0.3).clamp(0.0, 1.0);
        a + (b - a) * 0.5 * (1.0 - (core::f64::consts::PI * s).cos())
    };
    let home = w.config().gantry.home;
    let targets = |t: f64| {
        [
            cos_move(home[2], 0.35, t),
            cos_move(0.0, 0.5, t),
            cos_move(0.0, -0.5, t),
        ]
    };
    let mut worst = [0.0f64; 3];
    for k in 0..400 {
        let t = (k + 1) as f64 * 1e-3;
        let [z, s, p] = targets(t);
        let c = AxisCommands::hold()
            .with(Axis::Z, steps_of(&w, Axis::Z, z))
            .with(Axis::S, steps_of(&w, Axis::S, s))
            .with(Axis::P, steps_of(&w, Axis::P, p));
        let out = w.step(&c);
        for (i, a) in [Axis::Z, Axis::S, Axis::P].into_iter().enumerate() {
            let want = [z, s, p][i];
            worst[i] = worst[i].max((out.joints.pos[a.index()] - want).abs());
        }
    }
    println!(
        "steppers: worst tracking error Z {:.1} µm, S {:.2} mrad, P {:.2} mrad",
        worst[0] * 1e6,
        worst[1] * 1e3,
        worst[2] * 1e3
    );
    assert!(worst[0] < 1e-4, "Z {}", worst[0]);
    assert!(
        worst[1] < 2e-3 && worst[2] < 2e-3,
        "S {} P {}",
        worst[1],
        worst[2]
    );
    assert_eq!(w.limits().violations(), 0);
    assert_eq!(w.limits().stall_steps.iter().sum::<u64>(), 0);
}

#[test]
fn limit_monitor_counts_travel_and_speed() {
    let mut w = World::new(nominal(), 0).expect("valid");
    // Y at 4.5 m/s (limit 4): a speed violation, then it runs past 1.5 m (travel).
    let mut events = Vec::new();
    for _ in 0..600 {
        let out = w.step(&AxisCommands::hold().with(Axis::Y, AxisCommand::ServoVelocity(4.5)));
        events.extend(out.events.iter().filter_map(|e| match e {
            WorldEvent::Limit(l) => Some(*l),
            _ => None,
        }));
    }
    let r = w.limits();
    assert!(r.speed_violation_steps[Axis::Y.index()] > 0);
    assert!(r.travel_violation_steps[Axis::Y.index()] > 0);
    assert!(r.min_travel_margin[Axis::Y.index()] < 0.0);
    assert!(
        events
            .iter()
            .any(|e| e.axis == Axis::Y && e.kind == LimitKind::Speed)
    );
    assert!(
        events
            .iter()
            .any(|e| e.axis == Axis::Y && e.kind == LimitKind::Travel)
    );
    // One event per episode, not per step.
    assert!(events.len() <= 3, "{events:?}");
    // The end stop holds it 20 mm beyond the travel.
    let y = w.joints().pos[Axis::Y.index()];
    assert!(y < 1.5 + 0.025, "{y}");
    // A mismatched command is counted and ignored.
    let out = w.step(&AxisCommands::hold().with(Axis::Z, AxisCommand::ServoVelocity(1.0)));
    assert!(out.events.contains(&WorldEvent::CommandMismatch(1)));
}

/// Puts the paddle at (x, y_m, z) frame M with pitch `p`, lets it settle, launches `ball`
/// and returns the paddle-hit event's (before, after, normal, surface velocity, face).
fn hit_static_paddle(
    p_rad: f64,
    ball: BallState<f64>,
) -> (BallState<f64>, BallState<f64>, Vec3<f64>, Vec3<f64>, Face) {
    let mut w = World::new(nominal(), 0).expect("valid");
    let hold = AxisCommands::hold().with(Axis::P, steps_of(&w, Axis::P, p_rad));
    for _ in 0..300 {
        w.step(&hold);
    }
    w.launch(Launch {
        state: ball,
        aimed_bounce: None,
        real_id: None,
    });
    for _ in 0..400 {
        let out = w.step(&hold);
        for e in &out.events {
            if let WorldEvent::Ball(b) = e
                && let BallEventKind::Paddle {
                    after,
                    contact,
                    surface_vel,
                } = b.kind
            {
                return (b.state, after, contact.normal, surface_vel, contact.face);
            }
        }
    }
    panic!("the ball never met the paddle");
}

#[test]
fn a_ball_on_a_still_paddle_leaves_as_the_rubber_model_says() {
    let cfg = nominal();
    let ball = cfg.ball.model().ball;
    let rubber = cfg.paddle.rubber;
    // Paddle at home: centre (0, 0.3 − 1.37, 0.3) in T, facing +y. A ball straight at it
    // with backspin.
    let incoming = BallState::new(
        Vec3::new(0.01, -0.7, 0.33),
        Vec3::new(0.0, -5.0, 0.0),
        Vec3::new(-40.0, 0.0, 0.0),
    );
    let (before, after, n, v_p, face) = hit_static_paddle(0.0, incoming);
    assert_eq!(face, Face::Front);
    assert!((n - Vec3::y()).norm() < 2e-3, "normal {n:?}");
    assert!(v_p.norm() < 1e-3, "the paddle is still: {v_p:?}");
    // Contact when the centre is r + half thickness in front of the face.
    assert!(
        (before.pos.y - (cfg.gantry.home[1] - 1.37 + cfg.paddle.half_thickness_m + 0.02)).abs()
            < 1e-4,
        "{:?}",
        before.pos
    );
    let expect = rubber_impact(&before, &Vec3::y(), &Vec3::zeros(), &rubber, &ball);
    assert!(
        (after.vel - expect.vel).norm() < 2e-3,
        "{:?} vs {:?}",
        after.vel,
        expect.vel
    );
    assert!(
        (after.spin - expect.spin).norm() < 0.5,
        "{:?} vs {:?}",
        after.spin,
        expect.spin
    );
    // The normal speed comes back scaled by ε.
    assert!((after.vel.y + rubber.restitution * before.vel.y).abs() < 2e-3);
    // Backspin (ω_x < 0 for a ball going to −y) leaves as topspin-like ω_x for +y travel.
    println!(
        "still paddle: in v {:?} ω {:?} → out v {:?} ω {:?}",
        before.vel.as_slice(),
        before.spin.as_slice(),
        after.vel.as_slice(),
        after.spin.as_slice()
    );
}

#[test]
fn a_tilted_paddle_sends_the_ball_up() {
    let cfg = nominal();
    let p = 0.4f64;
    let incoming = BallState::new(
        Vec3::new(0.0, -0.7, 0.33),
        Vec3::new(0.0, -5.0, 0.0),
        Vec3::zeros(),
    );
    let (before, after, n, v_p, face) = hit_static_paddle(p, incoming);
    assert_eq!(face, Face::Front);
    let n_expect = Vec3::new(0.0, p.cos(), p.sin());
    assert!((n - n_expect).norm() < 5e-3, "{n:?} vs {n_expect:?}");
    let expect = rubber_impact(
        &before,
        &n,
        &v_p,
        &cfg.paddle.rubber,
        &cfg.ball.model().ball,
    );
    assert!((after.vel - expect.vel).norm() < 1e-9);
    assert!(after.vel.z > 1.0 && after.vel.y > 0.0, "{:?}", after.vel);
}

#[test]
fn camera_sees_a_launched_ball_late_and_noisy() {
    let mut w = World::new(SimConfig::default(), 4).expect("valid");
    let launch = w.launch_drawn().expect("a launch");
    assert!(launch.aimed_bounce.is_some());
    let latency = u64::from(w.config().vision.latency_us);
    let mut seen = Vec::new();
    for _ in 0..2000 {
        let out = w.step(&AxisCommands::hold());
        for (o, t) in out.frames.iter().zip(&out.frame_truth) {
            // Delivered `latency` after the frame's timestamp, within this step.
            assert!(out.now_us >= o.t_us + latency && out.now_us < o.t_us + latency + 1000);
            if !t.outlier {
                assert!((o.pos - t.true_pos).norm() < 0.02);
            }
            seen.push(*o);
        }
    }
    assert!(seen.len() > 40, "{} frames", seen.len());
    assert!(seen.windows(2).all(|p| p[1].t_us > p[0].t_us));
    // The ball was never hit: the referee calls it a miss without a hit (or not in play
    // if the drawn physics sent it off the robot's half).
    let r = w.records().first().expect("a verdict");
    assert!(matches!(
        r.verdict,
        pingpong_sim::Verdict::Miss(pingpong_sim::MissReason::NoHit)
            | pingpong_sim::Verdict::NotInPlay
    ));
    assert!(r.closest_approach_m.is_some() || r.verdict == pingpong_sim::Verdict::NotInPlay);
    // Everything a trial record needs serialises.
    let json = serde_json::json!({
        "records": w.records(),
        "limits": w.limits(),
        "vision": w.vision_stats(),
        "physics": w.physics().record(),
    });
    let text = json.to_string();
    assert!(
        text.contains("\"verdict\"") && text.contains("table_restitution"),
        "{text}"
    );
}

#[test]
fn opponent_returns_a_ball_that_lands_on_its_half() {
    let mut cfg = nominal();
    cfg.opponent.enabled = true;
    cfg.opponent.miss_probability = 0.0;
    let mut w = World::new(cfg, 8).expect("valid");
    // As if the robot had returned it: from the robot's end toward the opponent's half.
    w.launch(Launch {
        state: BallState::new(
            Vec3::new(0.4, -1.0, 0.3),
            Vec3::new(0.0, 4.5, 1.6),
            Vec3::zeros(),
        ),
        aimed_bounce: None,
        real_id: None,
    });
    let mut hit = false;
    let mut robot_bounce_after_hit = false;
    for _ in 0..2500 {
        let out = w.step(&AxisCommands::hold());
        for e in &out.events {
            match e {
                WorldEvent::OpponentHit(l) => {
                    hit = true;
                    assert!(l.state.vel.y < 0.0);
                }
                WorldEvent::Ball(b) if hit && matches!(b.kind, BallEventKind::Table { .. }) => {
                    robot_bounce_after_hit |= b.state.pos.y < 0.0;
                }
                _ => {}
            }
        }
    }
    assert!(hit, "the opponent hit the ball");
    assert!(
        robot_bounce_after_hit,
        "its return bounced on the robot's half"
    );
}

#[test]
fn a_moving_paddle_adds_its_speed() {
    // Y driven toward the ball at 1.5 m/s; the ball comes straight at the paddle.
    let cfg = nominal();
    let eps = cfg.paddle.rubber.restitution;
    let mut w = World::new(cfg, 0).expect("valid");
    let drive = AxisCommands::hold().with(Axis::Y, AxisCommand::ServoVelocity(1.5));
    for _ in 0..30 {
        w.step(&drive);
    }
    w.launch(Launch {
        state: BallState::new(
            Vec3::new(0.0, -0.5, 0.33),
            Vec3::new(0.0, -5.0, 0.0),
            Vec3::zeros(),
        ),
        aimed_bounce: None,
        real_id: None,
    });
    let mut hit = None;
    for _ in 0..300 {
        let out = w.step(&drive);
        for e in &out.events {
            if let WorldEvent::Ball(b) = e
                && let BallEventKind::Paddle {
                    after, surface_vel, ..
                } = b.kind
            {
                hit.get_or_insert((b.state, after, surface_vel));
            }
        }
    }
    let (before, after, v_p) = hit.expect("a hit");
    assert!((v_p.y - 1.5).abs() < 0.01, "paddle speed {v_p:?}");
    // Relative normal speed reversed and scaled by ε.
    let rel_in = before.vel.y - v_p.y;
    let rel_out = after.vel.y - v_p.y;
    assert!(
        (rel_out + eps * rel_in).abs() < 0.02,
        "{rel_in} → {rel_out}"
    );
    assert!(after.vel.y > 5.0, "{:?}", after.vel);
}

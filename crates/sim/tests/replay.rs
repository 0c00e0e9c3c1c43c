//! Closed-loop replay of the committed real flights (`pingpong_sim::replay`).

use pingpong_core::control::ControllerConfig;
use pingpong_sim::replay::{Replay, load_replays, run_replay_trial};
use pingpong_sim::trial::TrialSetup;
use pingpong_sim::{AxisCommands, SimConfig, World};

const FLIGHTS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/real-flights-125hz/trajectories.csv"
);

fn replays() -> Vec<Replay> {
    let r = SimConfig::default().ball.model().ball.radius_m;
    load_replays(FLIGHTS, true, r)
        .expect("the committed flights load")
        .replays
}

/// Before the paddle touches it the truth ball is on the recording's smooth path: at every
/// recorded frame time within the recording's noise of the point, the world's ball on the
/// path at every step end, and the camera delivers the recorded points with their own times.
#[test]
fn the_truth_follows_the_recording_before_the_contact() {
    let replays = replays();
    assert_eq!(replays.len(), 100);
    let rp = &replays[3];
    // The truth is the smooth path the frames measure: its residuals are the recording's
    // noise (per axis, RMS within [0.5, 1.1] of the noise σ the local fits give), never a
    // frame's jump (each within 5 σ).
    let sigma = rp.recorded_noise_m;
    let mut sq = pingpong_core::math::Vec3::<f64>::zeros();
    for (t, p) in rp.t_s.iter().zip(&rp.pos_m) {
        let r = rp.at(*t).0 - p;
        for k in 0..3 {
            assert!(
                r[k].abs() < 5.0 * sigma[k],
                "{t}: {r:?} against σ {sigma:?}"
            );
            sq[k] += r[k] * r[k];
        }
    }
    let rms = (sq / rp.t_s.len() as f64).map(f64::sqrt);
    eprintln!("residual rms {rms:?} m, recorded noise {sigma:?} m");
    for k in 0..3 {
        assert!(
            rms[k] > 0.5 * sigma[k] && rms[k] < 1.1 * sigma[k],
            "{rms:?} {sigma:?}"
        );
    }
    let mut w = World::new(SimConfig::default(), 5).expect("world");
    w.launch_replay(rp);
    let latency_us = u64::from(w.config().vision.latency_us);
    let mut delivered = Vec::new();
    // The paddle holds at home: the ball never touches it on the recording.
    while (w.time_us() + 1000) as f64 * 1e-6 <= rp.end_s() {
        let out = w.step(&AxisCommands::hold());
        let t = out.t_us as f64 * 1e-6;
        delivered.extend(out.frames.iter().map(|f| (out.t_us, *f)));
        assert!(w.replay_scripted());
        let b = w.ball().expect("in play");
        assert!((b.pos - rp.at(t).0).norm() < 1e-12, "{t}");
    }
    let end_us = w.time_us();
    // Every frame that was due has been delivered, on time, exactly as recorded.
    let due = rp
        .t_s
        .iter()
        .filter(|t| ((**t * 1e6).round() as u64) + latency_us <= end_us)
        .count();
    assert!(due > 30, "{due}");
    assert_eq!(delivered.len(), due);
    for ((t_del, f), (t, p)) in delivered.iter().zip(rp.t_s.iter().zip(&rp.pos_m)) {
        let stamp = (t * 1e6).round() as u64;
        assert_eq!(f.t_us, stamp);
        assert!(*t_del >= stamp + latency_us && *t_del < stamp + latency_us + 1000);
        assert_eq!(f.pos, *p);
    }
    // Past the last frame the physics carries the ball.
    w.step(&AxisCommands::hold());
    assert!(!w.replay_scripted());
}

/// The robot returns replayed real flights closed loop (12 flights; fuzzy strategy, seed 0:
/// 11 returned on the smoothed truth when this was written, 9 on the interpolating spline
/// it replaced).
#[test]
fn replayed_flights_are_returned_closed_loop() {
    let setup = TrialSetup::new(SimConfig::default(), ControllerConfig::default()).expect("setup");
    let replays = replays();
    let mut legal = 0;
    let mut hits = 0;
    for (i, rp) in replays.iter().take(12).enumerate() {
        let r = run_replay_trial(&setup, 0, i as u64, rp).expect("runs");
        assert_eq!(r.track_id.as_deref(), Some(rp.track_id.as_str()));
        assert_eq!(r.limit_violations, 0);
        assert!(r.controller.frames > 40, "{:?}", r.controller);
        hits += usize::from(r.stroke.and_then(|s| s.strike).is_some());
        legal += usize::from(r.legal);
    }
    eprintln!("{hits} hits, {legal} legal of 12");
    assert!(hits >= 10, "{hits} hits");
    assert!(legal >= 9, "{legal} legal returns of 12");
}

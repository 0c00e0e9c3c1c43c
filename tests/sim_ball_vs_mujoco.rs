//! Issue 5: the simulator's truth ball (its own sub-stepped integration, nominal
//! parameters) against DeepMind's system-identified MuJoCo model, with the bounds of the
//! core's ball model (issue 2): ≤ 2 mm RMS over the pre-bounce flight; ≤ 12 mm median and
//! ≤ 25 mm p95 at 0.3 s after the first bounce.

mod common;

use common::fixture::{Fixture, Trajectory};
use pingpong::core::ball::BallState;
use pingpong::core::math::Vec3;
use pingpong::sim::config::{BallConfig, PaddleConfig, Randomisation};
use pingpong::sim::rng::{Rng, Stream};
use pingpong::sim::truth_ball::{TruthBall, TruthPhysics};

/// The truth ball's position at every 1 ms world step from t = 0 to `t_end`.
fn positions(tr: &Trajectory, cfg: &BallConfig, phys: &TruthPhysics, t_end: f64) -> Vec<Vec3<f64>> {
    let s = &tr.state0;
    let v = |i: usize| Vec3::new(s[i], s[i + 1], s[i + 2]);
    let mut ball = TruthBall::new(BallState::new(v(0), v(3), v(6)), 0.0, phys, cfg);
    let (mut trace, mut events) = (Vec::new(), Vec::new());
    let n = (t_end / 1e-3).ceil() as usize + 1;
    let mut out = vec![ball.state().pos];
    for k in 0..n {
        let t0 = k as f64 * 1e-3;
        trace.clear();
        ball.advance(t0, t0 + 1e-3, None, &mut trace, &mut events);
        assert!(
            ball.alive(),
            "trajectory {} ended at {t0} s: {:?}",
            tr.id,
            events.last()
        );
        out.push(ball.state().pos);
    }
    out
}

fn dist(a: &Vec3<f64>, b: [f64; 3]) -> f64 {
    (a - Vec3::from(b)).norm()
}

#[test]
fn sim_truth_ball_matches_mujoco() {
    let fix = Fixture::load();
    assert!(fix.trajectories.len() >= 200);
    let cfg = BallConfig::default();
    let phys = TruthPhysics::nominal(&cfg, &PaddleConfig::default());
    let mut pre_sq = Vec::new();
    let mut after = Vec::new();
    for tr in &fix.trajectories {
        let target = &tr.pos_at_first_bounce_plus_0_3;
        let pos = positions(tr, &cfg, &phys, target.t);
        for s in tr
            .samples
            .iter()
            .take_while(|s| s[0] < tr.first_bounce.t_touch_s)
        {
            let k = (s[0] / 1e-3).round() as usize;
            pre_sq.push(dist(&pos[k], [s[1], s[2], s[3]]).powi(2));
        }
        let k = (target.t / 1e-3).round() as usize;
        after.push(dist(&pos[k], target.pos));
    }
    let rms_mm = 1e3 * (pre_sq.iter().sum::<f64>() / pre_sq.len() as f64).sqrt();
    let med_mm = 1e3 * common::percentile(&after, 50.0);
    let p95_mm = 1e3 * common::percentile(&after, 95.0);
    println!(
        "sim truth ball: {} trajectories, pre-bounce RMS {rms_mm:.3} mm; 0.3 s after the first bounce: \
         median {med_mm:.2} mm, p95 {p95_mm:.2} mm",
        fix.trajectories.len()
    );
    // The model error a trial's drawn physics puts between the core (nominal) and the truth.
    let spread = Randomisation::default();
    let mut drawn_dev = Vec::new();
    for (i, tr) in fix.trajectories.iter().enumerate() {
        let mut rng = Rng::stream(i as u64, Stream::Physics);
        let drawn = TruthPhysics::draw(&cfg, &PaddleConfig::default(), &spread, &mut rng);
        let t = tr.pos_at_first_bounce_plus_0_3.t;
        let a = positions(tr, &cfg, &phys, t);
        let b = positions(tr, &cfg, &drawn, t);
        let k = (t / 1e-3).round() as usize;
        drawn_dev.push((a[k] - b[k]).norm());
    }
    println!(
        "drawn vs nominal physics at the first bounce + 0.3 s: median {:.1} mm, p95 {:.1} mm",
        1e3 * common::percentile(&drawn_dev, 50.0),
        1e3 * common::percentile(&drawn_dev, 95.0)
    );
    assert!(rms_mm <= 2.0, "pre-bounce RMS {rms_mm:.3} mm > 2 mm");
    assert!(med_mm <= 12.0, "median after bounce {med_mm:.2} mm > 12 mm");
    assert!(p95_mm <= 25.0, "p95 after bounce {p95_mm:.2} mm > 25 mm");
}

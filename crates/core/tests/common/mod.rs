//! Support shared by the estimator's integration tests.

use pingpong_core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};

/// The true flight from `s0` through `model`: `(t_us, state)` every 8 ms (a 125 Hz camera) for
/// `duration_ms`, from t = 1 s.
pub fn truth_125hz(
    s0: BallState<f64>,
    model: &BallModel<f64>,
    duration_ms: u32,
) -> Vec<(u64, BallState<f64>)> {
    let opts = RolloutOptions::default()
        .with_dt_s(1e-3)
        .with_max_steps(duration_ms);
    Rollout::new(s0, 0.0, model, opts)
        .expect("valid")
        .take_while(|s| !matches!(s.event, Some(Event::StepLimit)))
        .step_by(8)
        .map(|s| (1_000_000 + (s.t_s * 1e6).round() as u64, s.state))
        .collect()
}

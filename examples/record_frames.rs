//! Writes the firmware's embedded frame recording `crates/firmware/frames.bin`: a rally-like
//! ball toward the robot rolled out through the core's model (f64), seen at 100 Hz with
//! σ = 2 mm Gaussian noise (seeded), stored as the replay format (u64 µs + 3 × f32 m).
//! Run: `cargo run --example record_frames`.
use pingpong::core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong::core::control::replay::FRAME_BYTES;
use pingpong::core::math::Vec3;

fn main() -> std::io::Result<()> {
    let s = BallState::new(
        Vec3::new(0.1, 1.2, 0.40),
        Vec3::new(-0.3, -5.0, 0.8),
        Vec3::new(-20.0, 0.0, 5.0),
    );
    let model = BallModel::<f64>::default();
    let opts = RolloutOptions::default().with_max_steps(1200);
    let path: Vec<_> = Rollout::new(s, 0.0, &model, opts)
        .expect("valid state")
        .collect();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        ((seed >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut out = Vec::new();
    for sample in path.iter().step_by(10) {
        let mut p = [sample.state.pos.x, sample.state.pos.y, sample.state.pos.z];
        for c in &mut p {
            let (u, v) = (uniform(), uniform());
            *c += 0.002 * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
        }
        let t_us = 2_000_000 + (sample.t_s * 1e6).round() as u64;
        out.extend_from_slice(&t_us.to_le_bytes());
        for c in p {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    assert_eq!(out.len() % FRAME_BYTES, 0);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/firmware/frames.bin");
    std::fs::write(path, &out)?;
    println!("wrote {} frames to {path}", out.len() / FRAME_BYTES);
    Ok(())
}

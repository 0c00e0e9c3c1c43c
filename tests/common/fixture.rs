//! The MuJoCo rollout fixture (`tests/data/mujoco_rollouts.json`, see `tests/data/README.md`).

use serde::Deserialize;

#[derive(Deserialize)]
pub struct Fixture {
    pub dt_s: f64,
    pub sample_period_s: f64,
    pub trajectories: Vec<Trajectory>,
}

#[derive(Deserialize)]
pub struct Trajectory {
    pub id: u64,
    pub set: String,
    /// Position, velocity, angular velocity at t = 0 (table frame T).
    pub state0: [f64; 9],
    pub first_bounce: Bounce,
    pub robot_bounce: Bounce,
    pub pos_at_first_bounce_plus_0_3: TimedPos,
    pub cross_z_0_25: Option<Crossing>,
    /// `[t, x, y, z]` every `sample_period_s`.
    pub samples: Vec<[f64; 4]>,
}

#[derive(Deserialize)]
pub struct Bounce {
    pub t_touch_s: f64,
    pub pos: [f64; 3],
    pub t_after_s: f64,
    pub vel_after: [f64; 3],
    pub w_after: [f64; 3],
}

#[derive(Deserialize)]
pub struct TimedPos {
    pub t: f64,
    pub pos: [f64; 3],
}

#[derive(Deserialize)]
pub struct Crossing {
    pub t: f64,
    pub pos: [f64; 3],
    pub vel: [f64; 3],
}

impl Fixture {
    pub fn load() -> Fixture {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/mujoco_rollouts.json"
        );
        let text = std::fs::read_to_string(path).expect("read the fixture");
        serde_json::from_str(&text).expect("parse the fixture")
    }
}

//! Real post-hit ball states from DeepMind's open data set (CC-BY 4.0,
//! D'Ambrosio et al., ICRA 2025): JSON arrays of
//! `{id, pos_x, pos_y, pos_z, vel_x, vel_y, vel_z, w_vel_x, w_vel_y, w_vel_z}`, frame T, SI.
//! A subset is committed under `data/deepmind/`.

use std::path::Path;

use pingpong_core::ball::BallState;
use pingpong_core::math::Vec3;
use serde::Deserialize;

/// One real state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealState {
    /// The data set's id.
    pub id: u64,
    /// The ball just after the hit, frame T.
    pub state: BallState<f64>,
}

/// Why a state file was refused.
#[derive(Debug)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    Io(std::io::Error),
    /// The file is not a JSON array of states (serde's message).
    Format(String),
    /// A state has a non-finite value or is physically implausible.
    Invalid {
        /// The state's id.
        id: u64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The file holds no state.
    Empty,
}

impl core::fmt::Display for LoadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LoadError::Io(e) => write!(f, "cannot read the states: {e}"),
            LoadError::Format(e) => write!(f, "not a ball-state file: {e}"),
            LoadError::Invalid { id, reason } => write!(f, "state {id}: {reason}"),
            LoadError::Empty => write!(f, "the file holds no state"),
        }
    }
}

impl std::error::Error for LoadError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    id: u64,
    pos_x: f64,
    pos_y: f64,
    pos_z: f64,
    vel_x: f64,
    vel_y: f64,
    vel_z: f64,
    w_vel_x: f64,
    w_vel_y: f64,
    w_vel_z: f64,
}

/// Largest speed accepted, m/s (the real data tops out at 13.7 m/s).
pub const MAX_SPEED_M_S: f64 = 40.0;
/// Largest spin accepted, rad/s (the real data tops out at 363 rad/s).
pub const MAX_SPIN_RAD_S: f64 = 1500.0;
/// The arena a ball may start in, table frame T, m: |x| ≤ 5, |y| ≤ 10, floor ≤ z ≤ 5 (the
/// table is 1.525 × 2.74 m; the rest is room around it).
pub const ARENA_HALF_X_M: f64 = 5.0;
/// See [`ARENA_HALF_X_M`].
pub const ARENA_HALF_Y_M: f64 = 10.0;
/// See [`ARENA_HALF_X_M`].
pub const ARENA_TOP_Z_M: f64 = 5.0;

/// The physical range of a ball state given from outside (a state file, an array of states, a
/// ball to simulate): finite; speed ≤ [`MAX_SPEED_M_S`]; spin ≤ [`MAX_SPIN_RAD_S`]; the centre in
/// the arena, at least a radius above the floor; and not under the table top within its outline
/// (the model has no underside: a ball there moving up would pass through the top).
///
/// # Errors
/// What is out of range, with the range.
pub fn check_state(s: &BallState<f64>) -> Result<(), &'static str> {
    let r = pingpong_core::ball::BallParams::<f64>::default().radius_m;
    let table = pingpong_core::ball::Table::<f64>::default();
    s.validate().map_err(|_| "non-finite value")?;
    if s.vel.norm() > MAX_SPEED_M_S {
        return Err("speed above 40 m/s");
    }
    if s.spin.norm() > MAX_SPIN_RAD_S {
        return Err("spin above 1500 rad/s");
    }
    if s.pos.x.abs() > ARENA_HALF_X_M || s.pos.y.abs() > ARENA_HALF_Y_M || s.pos.z > ARENA_TOP_Z_M {
        return Err("outside the arena (|x| <= 5 m, |y| <= 10 m, z <= 5 m)");
    }
    if s.pos.z < table.floor_z_m + r {
        return Err("below the floor (z < -0.74 m, the ball's centre a radius above it)");
    }
    if s.pos.z < r && table.over_top(s.pos.x, s.pos.y) {
        return Err("under the table top (z < 0.02 m over the table)");
    }
    Ok(())
}

/// Parses states from JSON text.
pub fn parse_states(text: &str) -> Result<Vec<RealState>, LoadError> {
    let raw: Vec<Raw> = serde_json::from_str(text).map_err(|e| LoadError::Format(e.to_string()))?;
    if raw.is_empty() {
        return Err(LoadError::Empty);
    }
    raw.into_iter().map(check).collect()
}

/// Reads and parses a state file.
pub fn load_states(path: impl AsRef<Path>) -> Result<Vec<RealState>, LoadError> {
    let text = crate::files::read_input(path.as_ref()).map_err(|e| LoadError::Io(e.into()))?;
    parse_states(&text)
}

fn check(r: Raw) -> Result<RealState, LoadError> {
    let state = BallState::new(
        Vec3::new(r.pos_x, r.pos_y, r.pos_z),
        Vec3::new(r.vel_x, r.vel_y, r.vel_z),
        Vec3::new(r.w_vel_x, r.w_vel_y, r.w_vel_z),
    );
    check_state(&state).map_err(|reason| LoadError::Invalid { id: r.id, reason })?;
    Ok(RealState { id: r.id, state })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loads_the_committed_subsets() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/deepmind/");
        let rallies = load_states(format!("{dir}rallies-1000.json")).expect("rallies");
        assert_eq!(rallies.len(), 1000);
        assert!(rallies.iter().all(|s| s.state.vel.y < 0.0));
        let serves = load_states(format!("{dir}serves-300.json")).expect("serves");
        assert_eq!(serves.len(), 300);
    }

    #[test]
    fn refuses_bad_files() {
        assert!(matches!(parse_states("[]"), Err(LoadError::Empty)));
        assert!(matches!(parse_states("{}"), Err(LoadError::Format(_))));
        let one = r#"[{"id": 3, "pos_x": 0, "pos_y": 1, "pos_z": 0.3, "vel_x": 0, "vel_y": -5,
            "vel_z": 0, "w_vel_x": 0, "w_vel_y": 0, "w_vel_z": 0}]"#;
        assert_eq!(parse_states(one).expect("valid").len(), 1);
        let fast = one.replace("\"vel_y\": -5", "\"vel_y\": -500");
        assert!(matches!(
            parse_states(&fast),
            Err(LoadError::Invalid { id: 3, .. })
        ));
        let extra = one.replace("\"id\": 3,", "\"id\": 3, \"foo\": 1,");
        assert!(matches!(parse_states(&extra), Err(LoadError::Format(_))));
        let missing = one.replace("\"pos_x\": 0,", "");
        assert!(matches!(parse_states(&missing), Err(LoadError::Format(_))));
        assert!(matches!(
            load_states("/nonexistent/x.json"),
            Err(LoadError::Io(_))
        ));
    }
}

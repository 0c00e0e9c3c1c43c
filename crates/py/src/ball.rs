//! Ball flight and bounce.

use numpy::{PyArray2, ndarray::Array2};
use pingpong_core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use pingpong_core::math::Vec3;
use pyo3::prelude::*;

use crate::errors::{model_error, value_error};

/// Largest number of rows `simulate_ball` produces.
const MAX_SAMPLES: f64 = 1.0e6;

/// Rolls the ball out with the core's model (default parameters), bounces included, until
/// the floor, the net, an edge of the table, or `duration_s`. Returns (N, 10) rows
/// `t, x, y, z, vx, vy, vz, wx, wy, wz` (table frame T, SI units).
#[pyfunction]
#[pyo3(signature = (position, velocity, spin, duration_s, dt_s = 0.001))]
pub fn simulate_ball<'py>(
    py: Python<'py>,
    position: [f64; 3],
    velocity: [f64; 3],
    spin: [f64; 3],
    duration_s: f64,
    dt_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(value_error(format!(
            "duration_s must be finite and > 0, got {duration_s}"
        )));
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(value_error(format!(
            "dt_s must be finite and > 0, got {dt_s}"
        )));
    }
    let steps = (duration_s / dt_s).ceil();
    if steps > MAX_SAMPLES {
        return Err(value_error(format!(
            "duration_s / dt_s = {steps} steps exceeds the limit of {MAX_SAMPLES}"
        )));
    }
    let v = |a: [f64; 3]| Vec3::new(a[0], a[1], a[2]);
    let state = BallState::new(v(position), v(velocity), v(spin));
    pingpong_sim::states::check_state(&state)
        .map_err(|why| value_error(format!("the ball: {why}")))?;
    let opts = RolloutOptions::default()
        .with_dt_s(dt_s)
        .with_max_steps(steps as u32);
    let model = BallModel::<f64>::default();
    let rollout = Rollout::new(state, 0.0, &model, opts).map_err(model_error)?;
    let rows = py.detach(|| {
        let mut rows: Vec<[f64; 10]> = Vec::with_capacity(steps as usize + 2);
        for s in rollout {
            if matches!(s.event, Some(Event::StepLimit)) {
                break;
            }
            let (p, u, w) = (s.state.pos, s.state.vel, s.state.spin);
            rows.push([s.t_s, p.x, p.y, p.z, u.x, u.y, u.z, w.x, w.y, w.z]);
        }
        rows
    });
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    let arr = Array2::from_shape_vec((n, 10), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, arr))
}

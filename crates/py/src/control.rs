//! The fixed-rate controller: `pingpong._core.Controller`, one [`Controller::tick`] per call,
//! to replay recorded frame logs from Python (f64).

use numpy::{PyArray2, ndarray::Array2};
use pingpong_core::control::{
    AbandonReason, ControlEvent, Controller, ControllerConfig, Phase, StrikeInfo,
};
use pingpong_core::estimate::Observation;
use pingpong_core::math::Vec3;
use pingpong_core::strike::DEFAULT_STRIKE_HEIGHT_M;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;
use crate::plan::PyStrikeTrajectory;
use crate::sim::strategy_of;

/// The phase's name.
fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Waiting => "waiting",
        Phase::Tracking => "tracking",
        Phase::Approach => "approach",
        Phase::FollowThrough => "follow_through",
        Phase::Return => "return",
        Phase::EStop => "estop",
    }
}

/// The event's name and, for an abandon, the reason's.
fn event_names(e: Option<ControlEvent>) -> (Option<&'static str>, Option<&'static str>) {
    let Some(e) = e else {
        return (None, None);
    };
    match e {
        ControlEvent::Tracking => (Some("tracking"), None),
        ControlEvent::Planned => (Some("planned"), None),
        ControlEvent::Hit => (Some("hit"), None),
        ControlEvent::Abandoned(r) => (
            Some("abandoned"),
            Some(match r {
                AbandonReason::Unreachable => "unreachable",
                AbandonReason::LostFrames => "lost_frames",
                AbandonReason::BallGone => "ball_gone",
            }),
        ),
        ControlEvent::Prepositioned => (Some("prepositioned"), None),
        ControlEvent::Home => (Some("home"), None),
        ControlEvent::EStop => (Some("estop"), None),
        ControlEvent::FrameRefused => (Some("frame_refused"), None),
    }
}

fn v3(v: Vec3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

fn strike_dict<'py>(py: Python<'py>, s: &StrikeInfo<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_hit_us", s.t_hit_us)?;
    d.set_item("pose", s.pose.to_vec())?;
    d.set_item("paddle_velocity", v3(s.paddle_velocity))?;
    d.set_item("ball_position", v3(s.ball.pos))?;
    d.set_item("ball_velocity", v3(s.ball.vel))?;
    d.set_item("ball_spin", v3(s.ball.spin))?;
    d.set_item("outgoing_velocity", v3(s.outgoing_velocity))?;
    d.set_item("strategy", s.strategy.name())?;
    Ok(d)
}

/// The hitting cycle's state machine with the default configuration and a chosen strategy.
#[pyclass(module = "pingpong._core", name = "Controller")]
pub struct PyController {
    c: Controller<f64>,
    plan_id: u32,
    /// The newest tick's (or reset's) time, µs: ticks are non-decreasing.
    last_now_us: Option<u64>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (strategy = "fuzzy", height_m = DEFAULT_STRIKE_HEIGHT_M, plane_y_m = 0.2))]
    fn new(strategy: &str, height_m: f64, plane_y_m: f64) -> PyResult<Self> {
        let cfg = ControllerConfig::<f64> {
            strategy: strategy_of(strategy, height_m, plane_y_m)?,
            ..Default::default()
        };
        let c = Controller::new(cfg).map_err(|e| value_error(e.to_string()))?;
        Ok(Self {
            c,
            plan_id: 0,
            last_now_us: None,
        })
    }

    /// The current phase's name.
    #[getter]
    fn phase(&self) -> &'static str {
        phase_name(self.c.phase())
    }

    /// One tick at `now_us` with the newest frame `(t_us, (x, y, z))` (frame T, m) captured
    /// since the last tick, or None; `estop` latches the emergency stop.
    #[pyo3(signature = (now_us, frame = None, estop = false))]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        now_us: u64,
        frame: Option<(u64, [f64; 3])>,
        estop: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some(last) = self.last_now_us.filter(|last| now_us < *last) {
            return Err(value_error(format!(
                "now_us = {now_us} is before the previous tick's {last} us (ticks are non-decreasing)"
            )));
        }
        let obs = match frame {
            None => None,
            Some((t_us, [x, y, z])) => {
                if t_us > now_us {
                    return Err(value_error(format!(
                        "frame time {t_us} us is after now_us = {now_us}"
                    )));
                }
                Some(
                    Observation::new(t_us, Vec3::new(x, y, z))
                        .map_err(|e| value_error(format!("bad frame: {e}")))?,
                )
            }
        };
        let cmd = self.c.tick(now_us, obs, estop);
        self.last_now_us = Some(now_us);
        self.plan_id = cmd.plan_id;
        let flat: Vec<f64> = cmd
            .reference
            .iter()
            .flat_map(|a| [a.pos, a.vel, a.acc])
            .collect();
        let reference =
            Array2::from_shape_vec((5, 3), flat).map_err(|e| value_error(e.to_string()))?;
        let (event, reason) = event_names(cmd.event);
        let d = PyDict::new(py);
        d.set_item("phase", phase_name(cmd.phase))?;
        d.set_item("reference", PyArray2::from_owned_array(py, reference))?;
        d.set_item("plan_id", cmd.plan_id)?;
        d.set_item("event", event)?;
        d.set_item("abandon_reason", reason)?;
        d.set_item(
            "strike",
            cmd.strike
                .as_ref()
                .map(|s| strike_dict(py, s))
                .transpose()?,
        )?;
        Ok(d)
    }

    /// The active plan and the tick time (µs) of its time 0, or None before the first plan.
    fn plan(&self) -> Option<(PyStrikeTrajectory, u64)> {
        (self.plan_id != 0).then(|| {
            let (traj, t0) = self.c.plan();
            (PyStrikeTrajectory { traj: *traj }, t0)
        })
    }

    /// Releases a latched e-stop and forgets the ball.
    fn reset(&mut self, now_us: u64) {
        self.c.reset(now_us);
        self.last_now_us = Some(now_us);
    }
}

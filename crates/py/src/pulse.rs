//! Step generation: `pingpong._core.StepGenerator`, the batch step-time API of the core
//! ([`StepGenerator::fill_step_times`]) over one axis of a planned strike.

use numpy::PyArray1;
use pingpong_core::pulse::{AxisScaling, StepEvent, StepGenerator, StepperConfig};
use pyo3::prelude::*;

use crate::errors::value_error;
use crate::plan::{PyStrikeTrajectory, axis_index};

/// Events per `fill_step_times` call (the bounded buffer of the streaming loop).
const BUFFER: usize = 4096;

/// Largest number of steps one call returns.
const MAX_STEPS: usize = 50_000_000;

/// The step/direction output of one stepper axis: its scaling and driver timing.
#[pyclass(module = "pingpong._core", name = "StepGenerator", frozen)]
pub struct PyStepGenerator {
    scaling: AxisScaling<f64>,
    config: StepperConfig,
}

#[pymethods]
impl PyStepGenerator {
    #[new]
    #[pyo3(signature = (
        steps_per_unit,
        *,
        tick_hz = 1_000_000,
        pulse_ticks = 2,
        min_interval_ticks = 4,
        dir_setup_ticks = 2,
        max_step_rate_hz = 200_000,
        invert = false,
    ))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python signature: the scaling and the five driver timings"
    )]
    fn new(
        steps_per_unit: f64,
        tick_hz: u32,
        pulse_ticks: u32,
        min_interval_ticks: u32,
        dir_setup_ticks: u32,
        max_step_rate_hz: u32,
        invert: bool,
    ) -> PyResult<Self> {
        if !steps_per_unit.is_finite() || steps_per_unit <= 0.0 {
            return Err(value_error(format!(
                "steps_per_unit must be finite and > 0, got {steps_per_unit}"
            )));
        }
        let scaling = AxisScaling::from_steps_per_unit(steps_per_unit).with_invert(invert);
        let config = StepperConfig {
            tick_hz,
            pulse_ticks,
            min_interval_ticks,
            dir_setup_ticks,
            max_step_rate_hz,
        };
        scaling
            .validate()
            .and_then(|()| config.validate())
            .map_err(|e| value_error(e.to_string()))?;
        Ok(Self { scaling, config })
    }

    /// Motor steps per axis unit (m or rad), negative when inverted.
    #[getter]
    fn signed_steps_per_unit(&self) -> f64 {
        self.scaling.signed_steps_per_unit()
    }

    /// Smallest tick distance between two consecutive steps in the same direction.
    #[getter]
    fn step_interval_ticks(&self) -> u64 {
        self.config.step_interval_ticks()
    }

    /// Smallest tick distance between a step and the next one in the other direction.
    #[getter]
    fn reversal_ticks(&self) -> u64 {
        self.config.reversal_ticks()
    }

    /// The steps of axis `axis` (0..4 = X, Y, Z, S, P) of `trajectory`: tick of each rising
    /// edge (trajectory time 0 = tick 0) and direction (`True`: motor count + 1).
    #[allow(clippy::type_complexity, reason = "a tuple of two arrays")]
    fn step_times<'py>(
        &self,
        py: Python<'py>,
        trajectory: PyRef<'py, PyStrikeTrajectory>,
        axis: usize,
    ) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<bool>>)> {
        let axis = axis_index(axis)?;
        let traj = trajectory.traj;
        let (scaling, config) = (self.scaling, self.config);
        let (ticks, dirs) = py
            .detach(move || -> Result<(Vec<i64>, Vec<bool>), String> {
                let mut g = StepGenerator::new(traj.axis(axis), &scaling, &config)
                    .map_err(|e| e.to_string())?;
                let mut buf = [StepEvent::default(); BUFFER];
                let (mut ticks, mut dirs) = (Vec::new(), Vec::new());
                loop {
                    let n = g.fill_step_times(&mut buf).map_err(|e| e.to_string())?;
                    if n == 0 {
                        break;
                    }
                    if ticks.len() + n > MAX_STEPS {
                        return Err(format!(
                            "the motion needs more than {MAX_STEPS} steps on this axis"
                        ));
                    }
                    for ev in buf.iter().take(n) {
                        let t = i64::try_from(ev.tick)
                            .map_err(|_| "a step tick exceeds the int64 range".to_owned())?;
                        ticks.push(t);
                        dirs.push(ev.dir);
                    }
                }
                Ok((ticks, dirs))
            })
            .map_err(value_error)?;
        Ok((PyArray1::from_vec(py, ticks), PyArray1::from_vec(py, dirs)))
    }
}

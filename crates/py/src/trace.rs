//! One closed-loop trial recorded tick by tick (`pingpong.sim.trace_trial`): the sim's
//! `trace::trace_trial`, the same trial as `run_trials` runs (`crates/sim/src/trace.rs`).

use numpy::{PyArray1, PyArray2, ndarray::Array2};
use pingpong_core::control::{AbandonReason, ControlEvent};
use pingpong_sim::trace::{TrialTrace, trace_trial as sim_trace};
use pingpong_sim::trial::StrikeComparison;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;
use crate::sim::{incoming_row, setup_of};
use crate::strike::evaluation_dict;

fn rows<'py, const K: usize>(
    py: Python<'py>,
    v: &[[f64; K]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    let arr = Array2::from_shape_vec((v.len(), K), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, arr))
}

fn strike_dict<'py>(py: Python<'py>, s: &StrikeComparison) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("strategy", s.strategy)?;
    d.set_item("predicted_t_s", s.predicted_t_s)?;
    d.set_item("predicted_pos", PyArray1::from_slice(py, &s.predicted_pos))?;
    d.set_item(
        "predicted_vel_in",
        PyArray1::from_slice(py, &s.predicted_vel_in),
    )?;
    d.set_item(
        "predicted_spin_in",
        PyArray1::from_slice(py, &s.predicted_spin_in),
    )?;
    d.set_item(
        "desired_vel_out",
        PyArray1::from_slice(py, &s.desired_vel_out),
    )?;
    d.set_item(
        "planned_paddle_vel",
        PyArray1::from_slice(py, &s.planned_paddle_vel),
    )?;
    d.set_item("planned_pose", PyArray1::from_slice(py, &s.planned_pose))?;
    d.set_item("actual_t_s", s.actual_t_s)?;
    d.set_item(
        "actual_pos",
        s.actual_pos.map(|p| PyArray1::from_slice(py, &p)),
    )?;
    d.set_item("error_m", s.error_m)?;
    d.set_item("time_error_s", s.time_error_s)?;
    d.set_item("vel_out_error_mps", s.vel_out_error_mps)?;
    Ok(d)
}

/// A controller event's name (`planned`, `abandoned: unreachable`, …).
fn event_name(e: &ControlEvent) -> &'static str {
    match e {
        ControlEvent::Tracking => "tracking",
        ControlEvent::Planned => "planned",
        ControlEvent::Hit => "hit",
        ControlEvent::Abandoned(AbandonReason::Unreachable) => "abandoned: unreachable",
        ControlEvent::Abandoned(AbandonReason::LostFrames) => "abandoned: lost frames",
        ControlEvent::Abandoned(AbandonReason::BallGone) => "abandoned: ball gone",
        ControlEvent::Prepositioned => "prepositioned",
        ControlEvent::Home => "home",
        ControlEvent::EStop => "estop",
        ControlEvent::FrameRefused => "frame refused",
    }
}

fn trace_dict<'py>(py: Python<'py>, tr: &TrialTrace) -> PyResult<Bound<'py, PyDict>> {
    let r = &tr.record;
    let rec = PyDict::new(py);
    rec.set_item("index", r.index)?;
    rec.set_item("seed", r.seed)?;
    rec.set_item("strategy", r.strategy)?;
    rec.set_item("verdict", r.verdict)?;
    rec.set_item("legal", r.legal)?;
    rec.set_item("in_play", r.in_play)?;
    rec.set_item("reachable", r.reachable)?;
    rec.set_item("landing_xy", r.landing_xy)?;
    rec.set_item("landing_error_m", r.landing_error_m)?;
    rec.set_item("limit_violations", r.limit_violations)?;
    rec.set_item("plans", r.controller.plans)?;
    rec.set_item("hits", r.controller.hits)?;
    rec.set_item("frames", r.controller.frames)?;
    rec.set_item("sim_time_s", r.sim_time_s)?;
    rec.set_item(
        "strike",
        r.strike.as_ref().map(|s| strike_dict(py, s)).transpose()?,
    )?;
    let d = PyDict::new(py);
    d.set_item("record", rec)?;
    d.set_item("t_s", PyArray1::from_slice(py, &tr.t_s))?;
    d.set_item("ball", rows(py, &tr.ball)?)?;
    let delivered: Vec<i64> = tr.frames_delivered.iter().map(|&n| i64::from(n)).collect();
    d.set_item("frames_delivered", PyArray1::from_vec(py, delivered))?;
    d.set_item("planned_pos", rows(py, &tr.planned_pos)?)?;
    d.set_item("planned_vel", rows(py, &tr.planned_vel)?)?;
    d.set_item("executed_pos", rows(py, &tr.executed_pos)?)?;
    d.set_item("executed_vel", rows(py, &tr.executed_vel)?)?;
    d.set_item("estimate", rows(py, &tr.estimate)?)?;
    let events: Vec<(f64, &str)> = tr.events.iter().map(|(t, e)| (*t, event_name(e))).collect();
    d.set_item("events", events)?;
    d.set_item("frames", rows(py, &tr.frames)?)?;
    d.set_item("plan_t_s", PyArray1::from_slice(py, &tr.plan_t_s))?;
    match &tr.selection {
        Some(sel) => {
            let e = evaluation_dict(py, &sel.evaluation)?;
            e.set_item("t_s", sel.t_s)?;
            d.set_item("selection", e)?;
        }
        None => d.set_item("selection", py.None())?,
    }
    Ok(d)
}

/// Runs trial `index` of a run on one incoming ball `state` (position, velocity, spin; frame
/// T; SI) in the world and with the controller of the run configuration `config` (TOML text,
/// as `run_trials`; the run's seed is `[sim] seed`) exactly as `run_trials` runs row `index`
/// of its states, the GIL released, and records every control tick. Returns a dict: `record`
/// (verdict, legal, reachable, landing, the strike against the actual hit, ...), per tick
/// `t_s` (n,), `ball` (n, 3, frame T, NaN without a ball), `frames_delivered` (n,),
/// `planned_pos`, `planned_vel`, `executed_pos`, `executed_vel` (n, 5: X, Y, Z, S, P, frame
/// M), `estimate` (n, 9: the controller's ball estimate after the tick: its frame's t_s,
/// position, velocity, frame T, largest position and velocity σ; NaN without a track),
/// `events` (the controller's events, `(t_s, name)`), `frames` (m, 4: t_s, x, y, z of every
/// delivered frame), `plan_t_s` and `selection`
/// (None, or the strategy's evaluation behind the last plan with its tick's `t_s`).
#[pyfunction]
#[pyo3(signature = (state, config = "", index = 0))]
pub fn trace_trial<'py>(
    py: Python<'py>,
    state: [f64; 9],
    config: &str,
    index: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let (setup, seed) = setup_of(config)?;
    let incoming = incoming_row(&state, index, "state")?;
    let tr = py
        .detach(|| sim_trace(&setup, seed, index, &incoming))
        .map_err(|e| value_error(e.to_string()))?;
    trace_dict(py, &tr)
}

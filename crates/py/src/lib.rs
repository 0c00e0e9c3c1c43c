//! `pingpong._core`: the thin pyo3 extension over `pingpong-core` (f64).
//!
//! The typed Python package `pingpong` (python/pingpong) validates and converts its inputs
//! (numpy float64 in and out) and calls these functions; they validate again and raise
//! `ValueError` for bad values, so the extension is safe to call directly too.

use pyo3::prelude::*;

mod ball;
mod config;
mod control;
mod errors;
mod plan;
mod predict;
mod pulse;
mod sim;
mod strike;
mod trace;
mod tracks;
mod wire;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(ball::simulate_ball, m)?)?;
    m.add_class::<predict::PyPredictor>()?;
    plan::register(m)?;
    m.add_function(wrap_pyfunction!(strike::fuzzy_decide, m)?)?;
    m.add_function(wrap_pyfunction!(strike::outgoing_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(strike::racket_for, m)?)?;
    m.add_function(wrap_pyfunction!(strike::select_strike, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_trials, m)?)?;
    m.add_function(wrap_pyfunction!(sim::load_states, m)?)?;
    m.add_function(wrap_pyfunction!(config::parse_config, m)?)?;
    m.add_function(wrap_pyfunction!(trace::trace_trial, m)?)?;
    m.add_function(wrap_pyfunction!(tracks::load_tracks, m)?)?;
    m.add_function(wrap_pyfunction!(tracks::save_tracks, m)?)?;
    m.add_function(wrap_pyfunction!(tracks::prepare_flights, m)?)?;
    m.add_function(wrap_pyfunction!(tracks::track_crossing_z, m)?)?;
    m.add_function(wrap_pyfunction!(wire::wire_encode, m)?)?;
    m.add_function(wrap_pyfunction!(wire::wire_decode, m)?)?;
    m.add_class::<pulse::PyStepGenerator>()?;
    m.add_class::<control::PyController>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

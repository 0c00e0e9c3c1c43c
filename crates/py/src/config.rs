//! The run configuration (`pingpong.config`): the TOML file shared with `pingpong-sim
//! --config`, parsed and validated once, in Rust (`pingpong_sim::run_config`,
//! `docs/config.md`).

use pingpong_sim::RunConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;

/// Parses and validates a TOML run configuration; returns the whole configuration (missing
/// keys at their defaults) as `{"sim": {...}, "strategy": {...}, "demo": {...}}`. Raises
/// `ValueError` for invalid TOML, an unknown section or key, a wrong type or an
/// out-of-range value; the message names the key (`sim.noise_mm`).
#[pyfunction]
pub fn parse_config<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let c = RunConfig::from_toml(text).map_err(|e| value_error(e.to_string()))?;
    let sim = PyDict::new(py);
    sim.set_item("noise_mm", c.sim.noise_mm)?;
    sim.set_item("drop", c.sim.drop)?;
    sim.set_item("outliers", c.sim.outliers)?;
    sim.set_item("seed", c.sim.seed)?;
    let strategy = PyDict::new(py);
    strategy.set_item("name", c.strategy.name.as_str())?;
    strategy.set_item("height_m", c.strategy.height_m)?;
    strategy.set_item("plane_y_m", c.strategy.plane_y_m)?;
    let demo = PyDict::new(py);
    demo.set_item("limit", c.demo.limit)?;
    let d = PyDict::new(py);
    d.set_item("sim", sim)?;
    d.set_item("strategy", strategy)?;
    d.set_item("demo", demo)?;
    Ok(d)
}

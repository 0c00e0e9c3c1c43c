//! The run configuration (`pingpong.config`): the TOML file shared with `pingpong-sim
//! --config`, parsed and validated once, in Rust (`pingpong_sim::run_config`,
//! `docs/config.md`).

use pingpong_sim::RunConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;

/// Parses and validates a TOML run configuration; returns the whole configuration (missing
/// keys at their defaults) as nested dicts, section → key → value (`{"sim": {...}, "vision":
/// {..., "cameras": [{...}, ...]}, "estimator": {...}, "randomise": {...}, "strategy": {...},
/// "demo": {...}}`). Raises `ValueError` for invalid TOML, an unknown section or key, a wrong
/// type or an out-of-range value; the message names the key (`vision.noise_mm`).
#[pyfunction]
pub fn parse_config<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let c = RunConfig::from_toml(text).map_err(|e| value_error(e.to_string()))?;
    // Every section as serde writes it (numbers, integers, booleans, strings, arrays), read
    // back by Python's json: a key added to the configuration reaches Python unchanged.
    let json = serde_json::to_string(&c).map_err(|e| value_error(e.to_string()))?;
    py.import("json")?
        .call_method1("loads", (json,))?
        .cast_into::<PyDict>()
        .map_err(|e| value_error(e.to_string()))
}

//! Mapping of the core's typed errors to Python exceptions.

use pingpong_core::ball::ModelError;
use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// A `ValueError` from a model error.
pub fn model_error(e: ModelError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` with a message.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A `ValueError` unless `x` is finite.
pub fn check_finite(x: f64, name: &str) -> pyo3::PyResult<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(value_error(format!("{name} must be finite, got {x}")))
    }
}

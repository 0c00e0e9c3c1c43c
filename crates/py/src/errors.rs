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

/// The value that `got` names among `choices` (name, value); a `ValueError` naming the
/// option (`name must be "a", "b" or "c", got "x"`) for any other name.
pub fn named<T: Copy>(name: &str, got: &str, choices: &[(&str, T)]) -> pyo3::PyResult<T> {
    if let Some((_, v)) = choices.iter().find(|(n, _)| *n == got) {
        return Ok(*v);
    }
    let quoted: Vec<String> = choices.iter().map(|(n, _)| format!("{n:?}")).collect();
    let list = match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => quoted.concat(),
    };
    Err(value_error(format!("{name} must be {list}, got {got:?}")))
}

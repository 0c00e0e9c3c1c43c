//! `pingpong._core`: the thin pyo3 extension over `pingpong-core` (f64).
//!
//! The typed Python package `pingpong` (python/pingpong) validates and converts its inputs
//! (numpy float64 in and out) and calls these functions; they validate again and raise
//! `ValueError` for bad values, so the extension is safe to call directly too.

use pyo3::prelude::*;

mod ball;
mod errors;
mod predict;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(ball::simulate_ball, m)?)?;
    m.add_class::<predict::PyPredictor>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

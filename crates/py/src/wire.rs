//! The wire protocol for analysis tools (`pingpong.wire`, `docs/wire.md`): a message as its
//! JSON text (serde's externally tagged form, `{"Tick": {"now_us": 1, "measured": [...]}}`)
//! to one frame's bytes, and a byte stream back to the messages' JSON texts. Bad input is a
//! `ValueError` naming the refusal.

use pingpong_wire::{Decoder, MAX_FRAME, Message, encode};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::value_error;

/// Encodes one message (its JSON text) as one frame (the `0x00` delimiter included).
#[pyfunction]
pub fn wire_encode<'py>(py: Python<'py>, message_json: &str) -> PyResult<Bound<'py, PyBytes>> {
    let m: Message = serde_json::from_str(message_json)
        .map_err(|e| value_error(format!("not a wire message: {e}")))?;
    let mut out = [0u8; MAX_FRAME];
    let n = encode(&m, &mut out).map_err(|e| value_error(format!("cannot encode: {e}")))?;
    Ok(PyBytes::new(py, out.get(..n).unwrap_or(&[])))
}

/// Decodes a byte stream of whole frames into the messages' JSON texts, in order; the
/// first refused frame, or bytes after the last delimiter, is a `ValueError`.
#[pyfunction]
pub fn wire_decode(data: &[u8]) -> PyResult<Vec<String>> {
    let mut d = Decoder::new();
    let mut out = Vec::new();
    for (i, b) in data.iter().enumerate() {
        match d.push(*b) {
            None => {}
            Some(Ok(m)) => {
                out.push(serde_json::to_string(&m).map_err(|e| value_error(e.to_string()))?)
            }
            Some(Err(e)) => {
                return Err(value_error(format!(
                    "frame {} (ending at byte {i}) refused: {e}",
                    out.len()
                )));
            }
        }
    }
    if d.pending() > 0 {
        return Err(value_error(format!(
            "truncated: {} bytes after the last frame's delimiter",
            d.pending()
        )));
    }
    Ok(out)
}

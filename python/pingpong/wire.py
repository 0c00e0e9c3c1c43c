"""The wire protocol between a host and the robot's microcontroller (``docs/wire.md``), for
analysis tools: :func:`encode` a message to one frame's bytes, :func:`decode` a captured byte
stream back into messages. The Rust crate ``pingpong-wire`` does the work (postcard payload,
CRC-32, COBS, ``0x00``-delimited frames).

A message is a dict with one key, its kind, as serde writes it: ``{"Tick": {"now_us": 1000,
"measured": [0.0, 0.3, 0.25, 0.0, 0.0]}}``, ``{"Frame": {"t_us": 1000, "pos": [x, y, z],
"cov": None}}``, ``{"Commands": {...}}``, ``{"Hello": {...}}``, ``{"Strike": {...}}``,
``{"Status": {...}}``, ``{"Event": {...}}``, ``{"EStop": {"t_us": 0}}``. Units SI, times in µs,
positions in the table frame T, axes ``[X, Y, Z, S, P]`` in the robot frame M. Numbers travel
as float32.

Bad input raises ``ValueError`` (a message of no known kind, a missing or mistyped field, a
non-finite number; a frame with a bad CRC, version, kind, COBS stuffing or payload, or bytes
after the last delimiter) or ``TypeError`` (not a dict, not bytes).
"""

from __future__ import annotations

import json
from typing import Any

from pingpong import _core

WireMessage = dict[str, Any]
"""One message: ``{kind: fields}``."""

__all__ = ["WireMessage", "decode", "encode"]


def encode(message: WireMessage) -> bytes:
    """One frame (the ``0x00`` delimiter included) for ``message``."""
    if not isinstance(message, dict):
        raise TypeError(f"a wire message is a dict {{kind: fields}}, got {type(message).__name__}")
    try:
        text = json.dumps(message, allow_nan=False)
    except ValueError as e:
        raise ValueError(f"not a wire message: {e}") from None
    return _core.wire_encode(text)


def decode(data: bytes | bytearray) -> list[WireMessage]:
    """The messages of a stream of whole frames, in order."""
    if not isinstance(data, (bytes, bytearray)):
        raise TypeError(f"data must be bytes, got {type(data).__name__}")
    out: list[WireMessage] = [json.loads(s) for s in _core.wire_decode(bytes(data))]
    return out

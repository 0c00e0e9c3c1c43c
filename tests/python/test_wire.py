"""pingpong.wire: encode/decode through the Rust crate (docs/wire.md)."""

from __future__ import annotations

import pytest

from pingpong import wire

TICK = {"Tick": {"now_us": 1000, "measured": [0.0, 0.3, 0.25, 0.0, 0.0]}}
FRAME = {"Frame": {"t_us": 990, "pos": [0.125, -1.5, 0.25], "cov": [4e-6, 0.0, 0.0, 4e-6, 0.0, 9e-6]}}
COMMANDS = {
    "Commands": {
        "t_us": 1000,
        "axes": [{"Velocity": -0.5}, {"Velocity": 1.25}, {"Steps": -12000}, {"Steps": 3}, {"Steps": 0}],
        "phase": "Approach",
        "plan_id": 3,
        "event": "Hit",
    }
}


def test_messages_round_trip_one_delimited_frame_each() -> None:
    for m in (TICK, FRAME, COMMANDS, {"EStop": {"t_us": 7}}):
        b = wire.encode(m)
        assert b.endswith(b"\x00") and b.count(0) == 1
        assert wire.decode(b) == [m]
    stream = wire.encode(FRAME) + wire.encode(TICK)
    assert wire.decode(bytearray(stream)) == [FRAME, TICK]
    assert wire.decode(b"") == []


def test_bad_frames_raise_value_error_naming_the_refusal() -> None:
    b = bytearray(wire.encode(TICK))
    b[4] ^= 0x01 if b[4] != 0x01 else 0x02
    with pytest.raises(ValueError, match="bad CRC"):
        wire.decode(bytes(b))
    with pytest.raises(ValueError, match="truncated"):
        wire.decode(wire.encode(TICK)[:-1])
    with pytest.raises(ValueError, match="too long"):
        wire.decode(b"\x11" * 400 + b"\x00")


def test_bad_messages_raise() -> None:
    with pytest.raises(ValueError, match="not a wire message"):
        wire.encode({"Nope": {}})
    with pytest.raises(ValueError, match="not a wire message"):
        wire.encode({"Tick": {"now_us": 1}})
    with pytest.raises(ValueError, match="not a wire message"):
        wire.encode({"Tick": {"now_us": 1, "measured": [float("nan"), 0.0, 0.0, 0.0, 0.0]}})
    with pytest.raises(ValueError, match="not a wire message"):
        wire.encode({"Tick": {"now_us": -1, "measured": [0.0] * 5}})
    with pytest.raises(TypeError):
        wire.encode([1, 2])  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        wire.decode("text")  # type: ignore[arg-type]

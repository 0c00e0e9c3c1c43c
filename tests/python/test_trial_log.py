"""Trial logs in MCAP (pingpong.trial_log, TrialTrace.to_mcap, python -m pingpong trace --mcap):
read back with the mcap reader: the channels, their schemas and the message counts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pingpong import trial_log
from pingpong.__main__ import main
from pingpong.data import load_states
from pingpong.sim import TrialTrace, trace_trial

REPO = Path(__file__).resolve().parents[2]
STATES = REPO / "data" / "deepmind" / "rallies-1000.json"
_, ALL = load_states(STATES)

pytest.importorskip("foxglove")
reader = pytest.importorskip("mcap.reader")


@pytest.fixture(scope="module")
def trace() -> TrialTrace:
    tr = trace_trial(ALL[3], "fuzzy", 0, 3)
    assert tr.verdict == "legal" and tr.selection is not None and tr.strike is not None
    return tr


def _read(path: Path) -> tuple[dict[str, tuple[str, str, str]], dict[str, int], dict[str, list[tuple[int, bytes]]]]:
    with open(path, "rb") as f:
        r = reader.make_reader(f)
        summary = r.get_summary()
        assert summary is not None and summary.statistics is not None
        channels = {
            c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding, c.message_encoding)
            for c in summary.channels.values()
        }
        counts = {summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()}
        messages: dict[str, list[tuple[int, bytes]]] = {}
        for _schema, channel, message in r.iter_messages():
            messages.setdefault(channel.topic, []).append((message.log_time, message.data))
    return channels, counts, messages


def test_the_log_reads_back_with_its_channels_schemas_and_counts(trace: TrialTrace, tmp_path: Path) -> None:
    out = trace.to_mcap(tmp_path / "t.mcap")
    assert out == tmp_path / "t.mcap" and not list(tmp_path.glob(".pingpong-*"))
    channels, counts, messages = _read(out)
    assert {t: s for t, (s, _e, _m) in channels.items()} == trial_log.CHANNELS
    for topic, (schema, schema_enc, msg_enc) in channels.items():
        if schema.startswith("foxglove."):
            assert (schema_enc, msg_enc) == ("protobuf", "protobuf"), topic
        else:
            assert (schema_enc, msg_enc) == ("jsonschema", "json"), topic
    n = len(trace)
    ball = int(np.all(np.isfinite(trace.ball_xyz), axis=1).sum())
    tracked = int(np.isfinite(trace.estimate[:, 0]).sum())
    assert 0 < ball <= n and 0 < tracked < n
    assert counts == {
        "/tf": 1, "/scene": n, "/ball/truth": ball, "/camera/frames": len(trace.frames), "/estimate": tracked,
        "/strike/candidates": 1, "/strike/selected": 1, "/axes/planned": n, "/axes/executed": n,
        "/controller/events": len(trace.events) + 1,
    }  # fmt: skip
    # Log times are the trial's world times.
    assert [t for t, _ in messages["/axes/executed"]] == [round(t * 1e9) for t in trace.t_s]
    assert [t for t, _ in messages["/camera/frames"]] == sorted(round(t * 1e9) for t in trace.frames[:, 0])
    # The JSON channels carry the numbers of the trace.
    sel = json.loads(messages["/strike/selected"][0][1])
    s = trace.strike
    assert s is not None and sel["verdict"] == "legal"
    assert [sel["predicted_pos_m"][k] for k in "xyz"] == [float(v) for v in s["predicted_pos"]]
    k = int(np.flatnonzero(np.isfinite(trace.estimate[:, 0]))[0])
    first = json.loads(messages["/estimate"][0][1])
    assert first["frame_t_s"] == trace.estimate[k, 0] and first["position_m"]["y"] == trace.estimate[k, 2]
    assert {"planned", "hit"} <= {name for _t, name in trace.events}


def test_the_paddle_cylinder_faces_along_the_paddle_normal() -> None:
    for s_rad, p_rad in ((0.0, 0.0), (0.4, -0.3), (-1.0, 0.9)):
        x, y, z, w = trial_log._paddle_quaternion(s_rad, p_rad)
        # The rotated local z axis: the third column of the rotation matrix.
        axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        normal = np.array([-np.sin(s_rad) * np.cos(p_rad), np.cos(s_rad) * np.cos(p_rad), np.sin(p_rad)])
        np.testing.assert_allclose(axis, normal, atol=1e-12)


def test_the_trace_command_writes_the_log(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "t3.mcap"
    assert main(["trace", "--states", str(STATES), "--index", "3", "--mcap", str(out)]) == 0
    text = capsys.readouterr().out
    assert "trial 3 of" in text and "legal" in text and f"wrote {out}" in text
    channels, counts, _ = _read(out)
    assert set(channels) == set(trial_log.CHANNELS) and counts["/strike/selected"] == 1
    with pytest.raises(SystemExit) as e:
        main(["trace", "--index", "1000", "--mcap", str(tmp_path / "x.mcap")])
    assert e.value.code == 2 and "has 1000 states" in capsys.readouterr().err
    monkeypatch.setattr(trial_log, "available", lambda: False)
    with pytest.raises(SystemExit) as e:
        main(["trace", "--mcap", str(tmp_path / "y.mcap")])
    assert e.value.code == 2 and "pip install '.[mcap]'" in capsys.readouterr().err

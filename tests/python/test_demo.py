"""The demo CLI and the real-state loader."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pingpong.__main__ import main
from pingpong.data import default_states_path, load_states

REPO = Path(__file__).resolve().parents[2]


def test_load_committed_states() -> None:
    ids, states = load_states(REPO / "data" / "deepmind" / "rallies-1000.json")
    assert ids.shape == (1000,) and states.shape == (1000, 9)
    assert np.all(states[:, 4] < 0), "rally subset travels toward the robot"


def test_bad_state_files(tmp_path: Path) -> None:
    p = tmp_path / "s.json"
    p.write_text("[]")
    with pytest.raises(ValueError):
        load_states(p)
    p.write_text(json.dumps([{"id": 1, "pos_x": 0.0}]))
    with pytest.raises(ValueError):
        load_states(p)
    row = {k: 0.0 for k in ("pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z", "w_vel_x", "w_vel_y", "w_vel_z")}
    p.write_text(json.dumps([{"id": 1, **row, "pos_x": float("nan")}]))
    with pytest.raises(ValueError):
        load_states(p)


def test_demo_writes_plots(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(REPO)
    assert default_states_path().is_file()
    assert main(["demo", "--limit", "12", "--out", str(tmp_path), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "150ms" in text and "pos median" in text
    assert "return rate of reachable" in text
    for strategy in ("fuzzy", "margin", "fixed-height", "virtual-plane"):
        assert f"{strategy} |" in text
    assert "traced trial" in text and "|executed - planned| paddle position at the hit" in text
    names = ["return_rates.png", "landing_points.png", "prediction_side_view.png", "prediction_errors.png"]
    names += [f"paddle_path_{s}.png" for s in ("fuzzy", "margin", "fixed-height", "virtual-plane")] + ["strike_candidates.png"]
    for name in names:
        png = tmp_path / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert png.stat().st_size > 20_000, name


def test_demo_rejects_bad_arguments() -> None:
    with pytest.raises(SystemExit) as e:
        main(["demo", "--limit", "0"])
    assert e.value.code == 2
    with pytest.raises(SystemExit):
        main(["demo", "--limit", "abc"])
    with pytest.raises(SystemExit):
        main(["demo", "--seed", "-1"])

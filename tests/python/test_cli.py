"""The CLI subcommands (trials, plan, plot, demo --config) and the TOML configuration."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import pytest

from pingpong import config
from pingpong.__main__ import main

REPO = Path(__file__).resolve().parents[2]
STATES = REPO / "data" / "deepmind" / "rallies-1000.json"
PNG = b"\x89PNG\r\n\x1a\n"


def _exit_code(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return int(e.value.code or 0), err


def test_trials_json_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fuzzy.json"
    assert main(["trials", "--states", str(STATES), "--limit", "4", "--seed", "1", "--noise-mm", "1.5", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "strategy fuzzy, seed 1: 4 trials" in text and "return rate of reachable" in text
    rec = json.loads(out.read_text())  # strict JSON: NaN written as null
    assert rec["summary"]["trials"] == 4 and rec["options"]["noise_mm"] == 1.5
    assert len(rec["trials"]["landing_xy"]) == 4 and len(rec["trials"]["verdict"]) == 4
    assert all(len(row) == 2 for row in rec["trials"]["landing_xy"])
    other = tmp_path / "plane.json"
    assert main(["trials", "--states", str(STATES), "--limit", "4", "--strategy", "virtual-plane", "--json", str(other)]) == 0
    assert json.loads(other.read_text())["summary"]["strategy"] == "virtual-plane"
    figs = tmp_path / "figs"
    assert main(["plot", "--json", str(out), str(other), "--out", str(figs)]) == 0
    for name in ("return_rates.png", "landing_points.png"):
        assert (figs / name).read_bytes()[:8] == PNG


def test_trials_config(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sim]\nseed = 7\n[vision]\nnoise_mm = 1\n[strategy]\nname = "fixed-height"\nheight_m = 0.25\n')
    out = tmp_path / "t.json"
    assert main(["trials", "--limit", "4", "--config", str(cfg), "--json", str(out)]) == 0
    o = json.loads(out.read_text())["options"]
    assert o == {**o, "strategy": "fixed-height", "seed": 7, "noise_mm": 1.0, "height_m": 0.25}
    assert main(["trials", "--limit", "4", "--config", str(cfg), "--seed", "2", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["options"]["seed"] == 2  # the command line wins
    capsys.readouterr()


def test_plan_prints_and_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "plan.png"
    assert main(["plan", "--strike", "0.3", "0.7", "0.3", "--t-hit", "0.3", "--velocity", "0.5", "2", "0.3", "--out", str(png)]) == 0
    text = capsys.readouterr().out
    assert "t_hit 0.3000 s" in text and "X +0.3000  Y +0.7000  Z +0.3000" in text
    assert "X +0.5000  Y +2.0000  Z +0.3000" in text
    assert png.read_bytes()[:8] == PNG


def test_plan_infeasible_is_a_message(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--strike", "0.3", "0.7", "0.3", "--t-hit", "0.05"]) == 1
    assert "earliest feasible --t-hit" in capsys.readouterr().err
    assert main(["plan", "--strike", "3", "0.7", "0.3", "--t-hit", "0.3"]) == 1
    assert "no strike time works" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["trials", "--limit", "0"],
        ["trials", "--limit", "x"],
        ["trials", "--strategy", "lob"],
        ["trials", "--seed", "-1"],
        ["trials", "--noise-mm", "nan"],
        ["trials", "--noise-mm", "600"],
        ["trials", "--states", "/nonexistent.json"],
        ["plan", "--strike", "0.3", "0.7", "--t-hit", "0.3"],
        ["plan", "--strike", "0.3", "inf", "0.3", "--t-hit", "0.3"],
        ["plan", "--strike", "0.3", "0.7", "0.3", "--t-hit", "0"],
        ["plan", "--strike", "0.3", "0.7", "0.3"],
        ["plan", "--strike", "0.3", "0.7", "0.3", "--t-hit", "0.3", "--velocity", "1", "a", "0"],
        ["plot"],
        ["plot", "--json", "/nonexistent.json"],
        ["demo", "--limit", "-3"],
        ["demo", "--config", "/nonexistent.toml"],
        [],
    ],
)
def test_bad_arguments_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, err = _exit_code(argv, capsys)
    assert code == 2 and "error:" in err


def test_bad_files_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    code, err = _exit_code(["plot", "--json", str(bad)], capsys)
    assert code == 2 and "bad.json" in err
    bad.write_text('{"summary": {}}')
    code, err = _exit_code(["plot", "--json", str(bad)], capsys)
    assert code == 2 and "trials --json" in err
    code, err = _exit_code(["trials", "--states", str(bad)], capsys)
    assert code == 2 and "--states" in err
    cfg = tmp_path / "c.toml"
    cfg.write_text("[vision]\nnosie_mm = 1\n")
    code, err = _exit_code(["trials", "--limit", "4", "--config", str(cfg)], capsys)
    assert code == 2 and "vision.nosie_mm" in err
    code, err = _exit_code(["demo", "--limit", "4", "--config", str(cfg)], capsys)
    assert code == 2 and "vision.nosie_mm" in err


def test_demo_with_config(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(REPO)
    cfg = tmp_path / "c.toml"
    cfg.write_text("[demo]\nlimit = 4\n[sim]\nseed = 3\n[vision]\nnoise_mm = 1.0\n")
    assert main(["demo", "--config", str(cfg), "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "4 real rally states" in text and "seed 3" in text
    assert (tmp_path / "return_rates.png").read_bytes()[:8] == PNG


# ------------------------------------------------------------------------- config


def test_config_defaults_and_values(tmp_path: Path) -> None:
    assert config.loads("") == config.Config()
    c = config.loads(
        '[sim]\nseed = 5\n[vision]\nnoise_mm = 3\ndrop = 0.1\noutliers = 0.0\nmodel = "stereo"\n'
        "[[vision.cameras]]\npixel_noise_px = 0.3\n[[vision.cameras]]\nfocal_px = 1000\n"
        '[estimator]\nmeas_sigma_m = 0.004\n[randomise]\nscale = 2\n[strategy]\nname = "virtual-plane"\nplane_y_m = 0.4\n[demo]\nlimit = 10\n'
    )
    assert (c.vision.noise_mm, c.vision.drop, c.vision.outliers, c.sim.seed) == (3.0, 0.1, 0.0, 5)
    assert isinstance(c.vision.noise_mm, float) and c.vision.model == "stereo"
    assert [cam.pixel_noise_px for cam in c.vision.cameras] == [0.3, 0.5]
    assert c.vision.cameras[1].focal_px == 1000.0 and c.vision.cameras[0].resolution_px == (1280, 1024)
    assert c.estimator["meas_sigma_m"] == 0.004 and c.estimator["gate_chi2"] == 16.27
    assert c.randomise["scale"] == 2.0
    with pytest.raises(TypeError):
        c.estimator["meas_sigma_m"] = 1.0  # type: ignore[index]
    assert (c.strategy.name, c.strategy.height_m, c.strategy.plane_y_m) == ("virtual-plane", 0.22, 0.4)
    assert c.demo.limit == 10 and c.as_dict()["demo"] == {"limit": 10}
    p = tmp_path / "c.toml"
    p.write_text("[demo]\nlimit = 2\n")
    assert config.load(p).demo.limit == 2


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[sims]\n", "sims"),
        ("[sim]\nnoise = 1\n", "sim.noise"),
        ("[sim]\nnoise_mm = 1\n", "sim.noise_mm"),
        ("[vision]\nnoise_mm = 'a'\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = true\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = nan\n", "vision.noise_mm"),
        ("[vision]\nnoise_mm = 501\n", "vision.noise_mm"),
        ("[vision]\ndrop = 1.5\n", "vision.drop"),
        ("[vision]\noutliers = -0.1\n", "vision.outliers"),
        ("[vision]\nmodel = 'mono'\n", "vision.model"),
        ("[[vision.cameras]]\nfocal_px = 1\n[[vision.cameras]]\n", "vision.cameras[0].focal_px"),
        ("[estimator]\ninit_frames = 2\n", "estimator.init_frames"),
        ("[randomise]\nscale = -1\n", "randomise.scale"),
        ("[sim]\nseed = 1.0\n", "sim.seed"),
        ("[sim]\nseed = -1\n", "sim.seed"),
        ("[strategy]\nname = 'lob'\n", "strategy.name"),
        ("[strategy]\nname = 3\n", "strategy.name"),
        ("[strategy]\nheight_m = 2\n", "strategy.height_m"),
        ("[strategy]\nplane_y_m = [1]\n", "strategy.plane_y_m"),
        ("[demo]\nlimit = 0\n", "demo.limit"),
        ("[demo]\nlimit = '4'\n", "demo.limit"),
        ("[demo]\nlimits = 4\n", "demo.limits"),
        ("sim = 3\n", "sim"),
    ],
)
def test_config_errors_name_the_key(text: str, key: str) -> None:
    with pytest.raises(ValueError, match=re.escape(key)):
        config.loads(text)


def test_every_key_of_the_file_is_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A key only the file reaches (not an option of the command) changes the trials.
    outs = []
    for name, text in (("a", ""), ("b", "[vision]\nlatency_ms = 39\n")):
        cfg, out = tmp_path / f"{name}.toml", tmp_path / f"{name}.json"
        cfg.write_text(text)
        assert main(["trials", "--limit", "4", "--config", str(cfg), "--json", str(out), "--no-progress"]) == 0
        outs.append(json.loads(out.read_text())["trials"]["strike_error_m"])
    assert outs[0] != outs[1]


def test_config_file_errors(tmp_path: Path) -> None:
    p = tmp_path / "c.toml"
    p.write_text("[sim\n")
    with pytest.raises(ValueError, match="c.toml"):
        config.load(p)
    with pytest.raises(OSError):
        config.load(tmp_path / "missing.toml")


# The example file and the Rust parser shared with `pingpong-sim --config`.

EXAMPLE = REPO / "config" / "default.toml"


def test_the_example_file_is_the_defaults() -> None:
    assert config.load(EXAMPLE) == config.Config()
    d = config.load(str(EXAMPLE)).as_dict()
    assert list(d) == ["sim", "vision", "estimator", "randomise", "ball", "paddle", "gantry", "referee", "controller", "strategy", "demo"]
    assert d["sim"] == {"seed": 0}
    v = d["vision"]
    assert (v["model"], v["noise_mm"], v["drop"], v["outliers"], v["latency_ms"]) == ("isotropic", 2.0, 0.01, 0.005, 20.0)
    assert len(v["cameras"]) == 2 and v["cameras"][0]["pixel_noise_px"] == 0.5
    assert d["estimator"]["meas_sigma_m"] == 0.002 and d["randomise"]["scale"] == 1.0
    assert d["strategy"] == {"name": "fuzzy", "height_m": 0.22, "plane_y_m": 0.2}
    assert d["demo"] == {"limit": 300}
    assert d["controller"] == {"ball_model": "default"} and d["paddle"]["rubber"]["restitution"] == 0.8
    assert d["gantry"]["home"] == [0.0, 0.3, 0.3, 0.0, 0.0] and d["gantry"]["x"]["drive"]["kind"] == "servo"
    assert d["referee"] == {"target_t": [0.0, 0.8], "max_stroke_s": 4.0}


EVERY_KEY = REPO / "tests" / "data" / "config_every_key.toml"


def _leaves(v: Any, key: str = "") -> dict[str, Any]:
    """The leaves of a parsed configuration by dotted key (``vision.cameras[1].focal_px``)."""
    if isinstance(v, dict):
        return {k: x for name, sub in v.items() for k, x in _leaves(sub, f"{key}.{name}" if key else name).items()}
    if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
        return {k: x for i, sub in enumerate(v) for k, x in _leaves(sub, f"{key}[{i}]").items()}
    return {key: v}


def test_a_file_with_every_key_changed_round_trips_through_both_sides(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from pingpong import _core

    c = config.load(EVERY_KEY)
    ours, defaults = _leaves(c.as_dict()), _leaves(config.Config().as_dict())
    assert len(defaults) > 150
    for k, d in defaults.items():  # every key differs; a drive whose kind changed has other keys
        assert k in ours or ".drive." in k, k
        assert k not in ours or ours[k] != d, f"{k} is at its default"
    # Python writes it back, Rust reads it equal, both ways.
    assert config.loads(c.to_toml()) == c
    assert _core.parse_config(c.to_toml()) == _core.parse_config(EVERY_KEY.read_text()) == c.as_dict()
    assert config.from_dict(c.as_dict()) == c
    assert c.gantry["x"]["max"] == 0.75 and c.gantry["x"]["drive"]["kind"] == "stepper"
    assert c.controller["ball_model"] == "truth" and c.referee["target_t"] == (0.1, 0.7)
    # The CLI runs it (the world and the controller of the file).
    out = tmp_path / "t.json"
    assert main(["trials", "--limit", "2", "--config", str(EVERY_KEY), "--json", str(out), "--no-progress"]) == 0
    assert json.loads(out.read_text())["summary"]["trials"] == 2


def test_parse_config_is_the_rust_parser() -> None:
    from pingpong import _core

    d = _core.parse_config('[sim]\nseed = 18446744073709551615\n[strategy]\nname = "fixed-height"\n')
    assert d["sim"]["seed"] == 2**64 - 1 and d["strategy"]["name"] == "fixed-height"
    assert d == config.loads('[sim]\nseed = 18446744073709551615\n[strategy]\nname = "fixed-height"\n').as_dict()
    with pytest.raises(ValueError, match=r"unknown key sim\.noise_mm \(line 2, column 1\); keys of \[sim\] are seed"):
        _core.parse_config("[sim]\nnoise_mm = 1\n")
    with pytest.raises(ValueError, match=r"vision\.drop must be in \[0, 1\], got 1\.5"):
        _core.parse_config("[vision]\ndrop = 1.5\n")
    with pytest.raises(ValueError, match=r"invalid TOML \(line 2"):
        _core.parse_config("[vision]\nnoise_mm = \n")
    with pytest.raises(ValueError, match="invalid TOML"):
        _core.parse_config("[sim]\nseed = 1\nseed = 2\n")  # a key twice
    with pytest.raises(TypeError):
        config.loads(b"[sim]\n")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[vision]\nnosie_mm = 1\n", "unknown key vision.nosie_mm"),
        ("[vision]\nnoise_mm = 'a'\n", "vision.noise_mm must be a number"),
        ("[sim]\nseed = 1.5\n", "sim.seed must be an integer"),
        ("[vision]\ndrop = 1.5\n", "vision.drop must be in [0, 1], got 1.5"),
        ("[strategy]\nname = 'lob'\n", "strategy.name must be one of fuzzy, margin, fixed-height, virtual-plane"),
        ("[demo]\nlimit = 0\n", "demo.limit must be in [1, 2^64), got 0"),
        ("[gantry.x]\nmax = 5\n", "gantry.x.max must be in [-3, 3], got 5"),
        ("[gantry.z.drive]\nkind = 'servo'\n", "gantry.z.drive must be a drive table"),
        ("[paddle.rubber]\nfrixion = 1\n", "unknown key paddle.rubber.frixion"),
        ("[controller]\nball_model = 'mujoco'\n", "controller.ball_model must be one of default, truth, real-flights-125hz"),
        ("[referee]\ntarget_t = [0, -0.5]\n", "referee.target_t is refused"),
    ],
)
def test_bad_files_name_the_file_and_the_key(tmp_path: Path, text: str, needle: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError) as e:
        config.load(p)
    assert str(e.value).startswith(f"{p}: ") and needle in str(e.value)


def test_from_dict_is_checked_like_a_file() -> None:
    raw = {
        "sim": {"seed": 7},
        "vision": {"noise_mm": 3, "cameras": [{"focal_px": 800}, {"pixel_noise_px": 1}]},
        "strategy": {"name": "virtual-plane", "plane_y_m": -0.5},
        "demo": {"limit": 5},
    }
    c = config.from_dict(raw)
    assert (c.vision.noise_mm, c.sim.seed, c.strategy.name, c.strategy.plane_y_m, c.demo.limit) == (3.0, 7, "virtual-plane", -0.5, 5)
    assert (c.vision.cameras[0].focal_px, c.vision.cameras[1].pixel_noise_px) == (800.0, 1.0)
    assert config.from_dict({}) == config.Config()
    for bad, key in [
        ({"vision": {"noise_mm": float("nan")}}, "vision.noise_mm"),
        ({"sim": {"seed": True}}, "sim.seed"),
        ({"sim": {"seed": 2**64}}, "sim.seed"),
        ({"vision": {"drop": None}}, "vision.drop"),
        ({"vision": {"cameras": [{}]}}, "vision.cameras"),
        ({"sim": None}, "sim"),
        ({"strategy": {"name": ["fuzzy"]}}, "strategy.name"),
        ({"demo": {"limit": "3"}}, "demo.limit"),
        ({"sims": {}}, "sims"),
        ({1: {}}, "keys must be strings"),
    ]:
        with pytest.raises(ValueError, match=re.escape(key)):
            config.from_dict(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="must be a table"):
        config.from_dict([("sim", {})])  # type: ignore[arg-type]


def test_outputs_never_overwrite_inputs_or_land_on_devices(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 15, data loss: refused before any work, one line on stderr, status 2, input unchanged."""
    states = tmp_path / "states.json"
    states.write_bytes(STATES.read_bytes())
    before = states.read_bytes()
    real = REPO / "data" / "real-flights-125hz" / "trajectories.csv"
    plan = ["plan", "--strike", "0.1", "0.3", "0.25", "--velocity", "0", "2", "1", "--t-hit", "0.5"]
    cases = [
        (["trials", "--states", str(states), "--limit", "2", "--json", str(states)], "would overwrite the input"),
        (["trials", "--states", str(states), "--limit", "2", "--json", str(tmp_path / "." / "states.json")], "would overwrite the input"),
        (["trials", "--states", str(states), "--limit", "2", "--json", "/dev/null"], "not a regular file"),
        (["trials", "--states", str(states), "--limit", "2", "--json", str(tmp_path)], "not a regular file"),
        (["trials", "--states", str(states), "--limit", "2", "--json", ""], "an empty output path"),
        (["trials", "--states", str(states), "--limit", "2", "--json", str(tmp_path / "no" / "x.json")], "its directory does not exist"),
        ([*plan, "--out", str(tmp_path)], "not a regular file"),
        ([*plan, "--out", str(tmp_path / "fig.jpg")], "a figure must end in"),
        ([*plan, "--out", "/dev/full"], "not a regular file"),
        (["eval-prediction", "--tracks", str(real), "--json", str(real)], "would overwrite the input"),
        (["eval-prediction", "--tracks", str(real), "--json", str(tmp_path / "e.json"), "--plot", str(tmp_path / "e.json")], "two outputs"),
    ]
    for argv, needle in cases:
        code, err = _exit_code(argv, capsys)
        assert code == 2 and needle in err, (argv, err)
        lines = err.strip().splitlines()  # argparse's usage, then one error line
        assert "error:" in lines[-1] and sum("error:" in line for line in lines) == 1, err
    assert states.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["states.json"]


def test_outputs_are_written_whole(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "t.json"
    assert main(["trials", "--limit", "2", "--states", str(STATES), "--json", str(out)]) == 0
    capsys.readouterr()
    assert json.loads(out.read_text())["summary"]["trials"] == 2
    # No temporary file is left beside it, and the mode is a normal file's.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_bad_inputs_and_unwritable_outputs_fail_before_the_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 15: no traceback for a bad --states in demo or a deep JSON in plot, and an output in
    a directory that cannot take it fails before the summary is printed."""
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 200_000)
    cases = [
        (["demo", "--states", str(deep), "--limit", "2", "--out", str(tmp_path)], "--states"),
        (["plot", "--json", str(deep), "--out", str(tmp_path)], "nested too deeply"),
        (["trials", "--states", str(STATES), "--limit", "1", "--json", "/proc/x.json"], "cannot write in /proc"),
    ]
    for argv, needle in cases:
        code, err = _exit_code(argv, capsys)
        assert code == 2 and needle in err, (argv, err)
    assert "legal returns" not in capsys.readouterr().out


def test_ctrl_c_stops_a_run_with_one_line_and_130() -> None:
    """Issue 15: with --no-progress Ctrl-C was ignored until the run ended; with the bar it gave
    a traceback. Both now stop between chunks of trials."""
    import signal
    import subprocess
    import sys
    import time

    for extra in (["--no-progress"], []):
        proc = subprocess.Popen(
            [sys.executable, "-m", "pingpong", "trials", "--states", str(STATES), *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=REPO,
            # As at a terminal: a shell's background job (a CI runner's, say) inherits SIGINT
            # ignored, and Python then leaves it ignored.
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        time.sleep(6.0)  # imported (≈ 1 s) and running (1000 trials take tens of seconds here)
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=120)
        assert proc.returncode == 130, err
        assert "Traceback" not in err and "interrupted" in err, err

"""The CLI subcommands (trials, plan, plot, demo --config) and the TOML configuration."""

from __future__ import annotations

import json
from pathlib import Path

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
    cfg.write_text('[sim]\nseed = 7\nnoise_mm = 1\n[strategy]\nname = "fixed-height"\nheight_m = 0.25\n')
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
    cfg.write_text("[sim]\nnosie_mm = 1\n")
    code, err = _exit_code(["trials", "--limit", "4", "--config", str(cfg)], capsys)
    assert code == 2 and "sim.nosie_mm" in err
    code, err = _exit_code(["demo", "--limit", "4", "--config", str(cfg)], capsys)
    assert code == 2 and "sim.nosie_mm" in err


def test_demo_with_config(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(REPO)
    cfg = tmp_path / "c.toml"
    cfg.write_text("[demo]\nlimit = 4\n[sim]\nseed = 3\nnoise_mm = 1.0\n")
    assert main(["demo", "--config", str(cfg), "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "4 real rally states" in text and "seed 3" in text
    assert (tmp_path / "return_rates.png").read_bytes()[:8] == PNG


# ------------------------------------------------------------------------- config


def test_config_defaults_and_values(tmp_path: Path) -> None:
    assert config.loads("") == config.Config()
    c = config.loads('[sim]\nnoise_mm = 3\ndrop = 0.1\noutliers = 0.0\nseed = 5\n[strategy]\nname = "virtual-plane"\nplane_y_m = 0.4\n[demo]\nlimit = 10\n')
    assert (c.sim.noise_mm, c.sim.drop, c.sim.outliers, c.sim.seed) == (3.0, 0.1, 0.0, 5)
    assert isinstance(c.sim.noise_mm, float)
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
        ("[sim]\nnoise_mm = 'a'\n", "sim.noise_mm"),
        ("[sim]\nnoise_mm = true\n", "sim.noise_mm"),
        ("[sim]\nnoise_mm = nan\n", "sim.noise_mm"),
        ("[sim]\nnoise_mm = 501\n", "sim.noise_mm"),
        ("[sim]\ndrop = 1.5\n", "sim.drop"),
        ("[sim]\noutliers = -0.1\n", "sim.outliers"),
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
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        config.loads(text)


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
    assert config.load(str(EXAMPLE)).as_dict() == {
        "sim": {"noise_mm": 2.0, "drop": 0.01, "outliers": 0.005, "seed": 0},
        "strategy": {"name": "fuzzy", "height_m": 0.22, "plane_y_m": 0.2},
        "demo": {"limit": 300},
    }


def test_parse_config_is_the_rust_parser() -> None:
    from pingpong import _core

    d = _core.parse_config('[sim]\nseed = 18446744073709551615\n[strategy]\nname = "fixed-height"\n')
    assert d["sim"]["seed"] == 2**64 - 1 and d["strategy"]["name"] == "fixed-height"
    assert d == config.loads('[sim]\nseed = 18446744073709551615\n[strategy]\nname = "fixed-height"\n').as_dict()
    with pytest.raises(ValueError, match=r"unknown key sim\.nosie_mm \(line 2, column 1\); keys of \[sim\] are noise_mm, drop, outliers, seed"):
        _core.parse_config("[sim]\nnosie_mm = 1\n")
    with pytest.raises(ValueError, match=r"sim\.drop must be in \[0, 1\], got 1\.5"):
        _core.parse_config("[sim]\ndrop = 1.5\n")
    with pytest.raises(ValueError, match=r"invalid TOML \(line 2"):
        _core.parse_config("[sim]\nnoise_mm = \n")
    with pytest.raises(ValueError, match="invalid TOML"):
        _core.parse_config("[sim]\nseed = 1\nseed = 2\n")  # a key twice
    with pytest.raises(TypeError):
        config.loads(b"[sim]\n")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[sim]\nnosie_mm = 1\n", "unknown key sim.nosie_mm"),
        ("[sim]\nnoise_mm = 'a'\n", "sim.noise_mm must be a number"),
        ("[sim]\nseed = 1.5\n", "sim.seed must be an integer"),
        ("[sim]\ndrop = 1.5\n", "sim.drop must be in [0, 1], got 1.5"),
        ("[strategy]\nname = 'lob'\n", "strategy.name must be one of fuzzy, fixed-height, virtual-plane"),
        ("[demo]\nlimit = 0\n", "demo.limit must be in [1, 2^64), got 0"),
    ],
)
def test_bad_files_name_the_file_and_the_key(tmp_path: Path, text: str, needle: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError) as e:
        config.load(p)
    assert str(e.value).startswith(f"{p}: ") and needle in str(e.value)


def test_from_dict_is_checked_like_a_file() -> None:
    raw = {"sim": {"noise_mm": 3, "seed": 7}, "strategy": {"name": "virtual-plane", "plane_y_m": -0.5}, "demo": {"limit": 5}}
    c = config.from_dict(raw)
    assert (c.sim.noise_mm, c.sim.seed, c.strategy.name, c.strategy.plane_y_m, c.demo.limit) == (3.0, 7, "virtual-plane", -0.5, 5)
    assert config.from_dict({}) == config.Config()
    for bad, key in [
        ({"sim": {"noise_mm": float("nan")}}, "sim.noise_mm"),
        ({"sim": {"seed": True}}, "sim.seed"),
        ({"sim": {"seed": 2**64}}, "sim.seed"),
        ({"sim": {"drop": None}}, "sim.drop"),
        ({"sim": None}, "sim"),
        ({"strategy": {"name": ["fuzzy"]}}, "strategy.name"),
        ({"demo": {"limit": "3"}}, "demo.limit"),
        ({"sims": {}}, "sims"),
        ({1: {}}, "keys must be strings"),
    ]:
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            config.from_dict(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="must be a table"):
        config.from_dict([("sim", {})])  # type: ignore[arg-type]

"""pingpong.sweep and ``python -m pingpong sweep``: grids, chunks = one call, resuming, Ctrl-C, Ray."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pingpong import config, sweep
from pingpong.__main__ import main
from pingpong.data import load_states
from pingpong.sim import run_trials

REPO = Path(__file__).resolve().parents[2]
STATES = REPO / "data" / "deepmind" / "rallies-1000.json"
_, ALL = load_states(STATES)

#: Small: 2 x 2 cells of 23 trials in chunks of 7 (the last one short).
GRID = f"""
[run]
states = "{STATES}"
limit = 23
chunk = 7
"vision.drop" = 0.02
[grid]
strategy = ["fuzzy", "fixed-height"]
vision.noise_mm = [1.0, 4.0]
"""

TIMING = {"wall_time_s", "trial_wall_time_s", "realtime_factor", "realtime_factor_per_core", "threads", "sim_time_s"}


def _grid(tmp_path: Path, text: str = GRID, name: str = "g.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_cell_is_one_call_of_run_trials(tmp_path: Path) -> None:
    g = sweep.load_grid(_grid(tmp_path))
    assert list(g.factors) == ["strategy", "vision.noise_mm"] and len(g.cells) == 4
    assert [c.count for c in g.chunks()[:4]] == [7, 7, 7, 2]
    out = tmp_path / "out"
    out.mkdir()
    res = sweep.run_sweep(g, out, workers=2)
    assert res.ran == 16 and res.skipped == 0
    for cell, s in zip(g.cells, res.cells):
        assert cell.config.vision.drop == 0.02 and cell.config.vision.noise_mm == s["vision.noise_mm"]
        assert s["strategy"] == cell.config.strategy.name
        whole = run_trials(ALL[:23], config=cell.config).summary
        for k, v in whole.items():
            if k not in TIMING and k not in ("strategy", "seed"):
                assert s[k] == v, (cell.factors, k, s[k], v)
        lo, hi = s["return_rate_reachable_ci95"]
        assert lo <= s["return_rate_reachable"] <= hi
    # The cells differ where their factors do (noise changes the strike errors).
    assert res.cells[0]["median_strike_error_m"] != res.cells[1]["median_strike_error_m"]


def test_resuming_runs_only_the_missing_chunks(tmp_path: Path) -> None:
    g = sweep.load_grid(_grid(tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    first = sweep.run_sweep(g, out, workers=2)
    files = sorted((out / "chunks").iterdir())
    assert len(files) == 16
    for f in files[3:8]:
        f.unlink()
    again = sweep.run_sweep(g, out, workers=1)
    assert again.ran == 5 and again.skipped == 11
    assert again.cells == first.cells
    assert sweep.table_csv(again) == sweep.table_csv(first)
    # A grid with one more value reuses the cells it shares (their chunks are named by the cell).
    bigger = sweep.load_grid(_grid(tmp_path, GRID.replace("[1.0, 4.0]", "[1.0, 4.0, 2.0]"), "h.toml"))
    assert sweep.run_sweep(bigger, out, workers=2).ran == 8
    # A file that is not its chunk's record is refused, not overwritten.
    files[0].write_text('{"format": 1}')
    with pytest.raises(sweep.GridError, match="remove it"):
        sweep.run_sweep(g, out)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[grid]\nstrategy = [\n", "invalid TOML"),
        ("[run]\nlimit = 3\n", "names no factor"),
        ("[gird]\nseed = [1]\n", "unknown section gird"),
        ("[grid]\nvision.nois_mm = [1.0]\n", "unknown key vision.nois_mm; keys of [vision] are"),
        ("[grid]\ncamera = [1.0]\n", "unknown key camera"),
        ("[grid]\nseed = 3\n", "grid.seed must be a non-empty list"),
        ("[grid]\nseed = []\n", "non-empty list"),
        ("[grid]\nseed = [1, 1]\n", "given twice"),
        ('[grid]\nstrategy = ["fuzzy"]\n"strategy.name" = ["fuzzy"]\n', "set twice"),
        ("[run]\nlimit = 0\n[grid]\nseed = [1]\n", "run.limit must be an integer >= 1"),
        ("[run]\nchunk = 1.5\n[grid]\nseed = [1]\n", "run.chunk"),
        ('[run]\nstates = "/nonexistent.json"\n[grid]\nseed = [1]\n', "run.states"),
        ('[grid]\n"vision.noise_mm" = [1.0, 600.0]\n', "the cell vision.noise_mm = 600.0: vision.noise_mm must be in [0, 500]"),
        ('[grid]\nstrategy = ["fuzzy", "spin"]\n', "strategy.name must be one of"),
        ("[grid]\nseed = [-1]\n", "sim.seed must be"),
        ("[grid]\ngantry.x.maxx = [0.5]\n", "unknown key gantry.x.maxx; keys of [gantry.x] are min, max"),
        ("[grid]\ngantry.x = [0.5]\n", "gantry.x is a table; a factor is one of its keys"),
        ("[grid]\n\"gantry.x.max\" = [0.5, 4.0]\n", "the cell gantry.x.max = 4.0: gantry.x.max must be in [-3, 3], got 4"),
    ],
)
def test_bad_grids_are_refused_naming_the_key(tmp_path: Path, text: str, needle: str) -> None:
    with pytest.raises(sweep.GridError) as e:
        sweep.load_grid(_grid(tmp_path, text))
    assert needle in str(e.value) and str(tmp_path / "g.toml") in str(e.value)


def test_the_cli_writes_the_summary_table_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    grid = _grid(tmp_path, GRID.replace("limit = 23", "limit = 8").replace("chunk = 7", "chunk = 4"))
    out = tmp_path / "out"
    assert main(["sweep", "--grid", str(grid), "--out", str(out), "--no-progress"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert doc["factors"] == {"strategy": ["fuzzy", "fixed-height"], "vision.noise_mm": [1.0, 4.0]}
    cells = doc["cells"]
    assert [(c["strategy"], c["vision.noise_mm"]) for c in cells] == [("fuzzy", 1.0), ("fuzzy", 4.0), ("fixed-height", 1.0), ("fixed-height", 4.0)]
    for c in cells:
        assert c["trials"] == 8 and {"reachable", "returned", "return_rate_reachable", "misses_reachable"} <= set(c)
    rows = (out / "cells.csv").read_text().splitlines()
    assert rows[0].startswith("strategy,vision.noise_mm,trials,") and len(rows) == 5
    for name in ("return_rate_strategy.png", "return_rate_vision.noise_mm.png", "heatmap_strategy_vision.noise_mm.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "chunks: 8 run, 0 found" in capsys.readouterr().out
    # Again: every chunk is found, the same table.
    table = (out / "cells.csv").read_text()
    assert main(["sweep", "--grid", str(grid), "--out", str(out), "--no-progress"]) == 0
    assert "chunks: 0 run, 8 found" in capsys.readouterr().out
    assert (out / "cells.csv").read_text() == table


def test_cli_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    grid = _grid(tmp_path)
    afile = tmp_path / "afile"
    afile.write_text("x")
    cases = [
        (["--out", str(afile)], "not a directory"),
        (["--out", str(tmp_path / "no" / "out")], "parent directory does not exist"),
        (["--out", str(tmp_path / "o"), "--address", "auto"], "--address is for --backend ray"),
        (["--out", str(tmp_path / "o"), "--backend", "ray", "--address", "nowhere"], "HOST:PORT"),
    ]
    for extra, needle in cases:
        with pytest.raises(SystemExit) as e:
            main(["sweep", "--grid", str(grid), *extra])
        err = capsys.readouterr().err
        assert e.value.code == 2 and needle in err and "Traceback" not in err, (extra, err)
    bad = _grid(tmp_path, "[grid]\nseed = [1, 1]\n", "bad.toml")
    with pytest.raises(SystemExit) as e:
        main(["sweep", "--grid", str(bad), "--out", str(tmp_path / "o")])
    assert e.value.code == 2 and "given twice" in capsys.readouterr().err


def test_without_ray_the_ray_backend_says_how_to_install_it(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sweep, "ray_available", lambda: False)
    with pytest.raises(SystemExit) as e:
        main(["sweep", "--grid", str(_grid(tmp_path)), "--out", str(tmp_path / "o"), "--backend", "ray"])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 2 and "pip install '.[ray]'" in err[1]  # usage line + one line


def test_ctrl_c_keeps_the_finished_chunks_and_a_resumed_run_gives_the_same_table(tmp_path: Path) -> None:
    text = GRID.replace("limit = 23", "limit = 36").replace("chunk = 7", "chunk = 3")
    grid = _grid(tmp_path, text)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "pingpong", "sweep", "--grid", str(grid), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / "chunks").glob("[!.]*.json")) if (out / "chunks").is_dir() else []) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _o, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.strip() == "pingpong: interrupted", err
    kept = len(list((out / "chunks").glob("[!.]*.json")))
    assert 3 <= kept < 48, kept  # 4 cells of 12 chunks
    assert not list(out.glob("*.csv")) and not list((out / "chunks").glob(".pingpong-*"))
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"chunks: {48 - kept} run, {kept} found" in done.stdout
    # The same table as a run in one go (here: each cell as one call of the trials).
    doc = json.loads((out / "summary.json").read_text())
    for c in doc["cells"]:
        cfg = config.loads(f"[vision]\ndrop = 0.02\nnoise_mm = {c['vision.noise_mm']}\n[strategy]\nname = \"{c['strategy']}\"\n")
        whole = run_trials(ALL[:36], config=cfg).summary
        assert (c["returned_reachable"], c["reachable"], c["misses"]) == (whole["returned_reachable"], whole["reachable"], whole["misses"])
        assert c["median_landing_error_m"] == whole["median_landing_error_m"]


def test_a_local_ray_gives_the_local_results_bit_for_bit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("ray")
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    g = sweep.load_grid(_grid(tmp_path))
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    local.mkdir()
    on_ray.mkdir()
    a = sweep.run_sweep(g, local, "local")
    b = sweep.run_sweep(g, on_ray, "ray")
    assert b.ran == 16 and a.cells == b.cells
    for f in sorted((local / "chunks").iterdir()):
        assert json.loads(f.read_text())["trials"] == json.loads((on_ray / "chunks" / f.name).read_text())["trials"]


def test_a_factor_may_be_a_key_of_a_nested_table(tmp_path: Path) -> None:
    g = sweep.load_grid(_grid(tmp_path, '[run]\nlimit = 2\ngantry.z.drive.holding_force = 150.0\n[grid]\n"gantry.x.max" = [0.6, 0.8]\ncontroller.ball_model = ["default", "real-flights-125hz"]\n'))
    assert [(c.config.gantry["x"]["max"], c.config.controller["ball_model"]) for c in g.cells] == [
        (0.6, "default"),
        (0.6, "real-flights-125hz"),
        (0.8, "default"),
        (0.8, "real-flights-125hz"),
    ]
    assert all(c.config.gantry["z"]["drive"]["holding_force"] == 150.0 for c in g.cells)
    assert len({c.key for c in g.cells}) == 4

"""pingpong.sim.trace_trial (one trial tick by tick), chunked run_trials and progress, and
the trace figures."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pingpong import _core, _progress, plot
from pingpong.data import load_states
from pingpong.sim import STRATEGIES, TrialResults, TrialTrace, run_trials, trace_trial

REPO = Path(__file__).resolve().parents[2]
_, STATES = load_states(REPO / "data" / "deepmind" / "rallies-1000.json")
SIX = STATES[:6]
SEED = 3
PNG = b"\x89PNG\r\n\x1a\n"
#: |executed - planned| paddle centre (X, Y, Z) at the planned hit time, m, and paddle
#: velocity, m/s: the servo rails (X, Y) follow the plan's velocity with a lead and a
#: position loop, the steppers within a microstep. Measured on the first 100 rally states,
#: seed 0, every strategy's legal returns: at most 0.12 mm and 0.058 m/s (the a·τ lag of
#: the 4 ms velocity loop while the paddle still accelerates).
HIT_TRACKING_BOUND_M = 0.001
HIT_VELOCITY_BOUND_MPS = 0.1


@pytest.fixture(scope="module")
def runs() -> dict[str, TrialResults]:
    return {name: run_trials(SIX, name, SEED) for name in STRATEGIES}


@pytest.fixture(scope="module")
def traces() -> dict[str, list[TrialTrace]]:
    return {name: [trace_trial(SIX[i], name, SEED, i) for i in range(len(SIX))] for name in STRATEGIES}


def _same(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True))


def test_the_trace_is_the_trial_of_run_trials(runs: dict[str, TrialResults], traces: dict[str, list[TrialTrace]]) -> None:
    for name in STRATEGIES:
        r = runs[name]
        for i, tr in enumerate(traces[name]):
            assert tr.strategy == name and tr.index == i and tr.seed == SEED
            assert tr.verdict == r.verdict[i], (name, i)
            assert bool(tr.record["legal"]) == bool(r.returned[i])
            assert bool(tr.record["reachable"]) == bool(r.reachable[i])
            land = tr.record["landing_xy"]
            assert _same(np.full(2, np.nan) if land is None else land, r.landing_xy[i])
            s = tr.strike
            assert _same(np.full(3, np.nan) if s is None else s["predicted_pos"], r.strike_xyz[i])
            hit = None if s is None else s["actual_pos"]
            assert _same(np.full(3, np.nan) if hit is None else hit, r.hit_xyz[i])
    assert sum(bool(t.record["legal"]) for t in traces["fuzzy"]) >= 3, "the balls are mostly returnable"
    # Another trial index is another world: the index matters, as in run_trials.
    a, b = trace_trial(SIX[0], "fuzzy", SEED, 0), trace_trial(SIX[0], "fuzzy", SEED, 1)
    assert not np.array_equal(a.frames, b.frames)


def test_trace_arrays(traces: dict[str, list[TrialTrace]]) -> None:
    tr = traces["fuzzy"][0]
    n = len(tr)
    assert n > 500 and tr.t_s.shape == (n,) and tr.t_s.dtype == np.float64
    np.testing.assert_allclose(np.diff(tr.t_s), 1e-3, atol=1e-9)  # one row per 1 ms tick
    for a in (tr.planned_pos, tr.planned_vel, tr.executed_pos, tr.executed_vel):
        assert a.shape == (n, 5) and a.dtype == np.float64 and np.all(np.isfinite(a))
    assert tr.ball_xyz.shape == (n, 3)
    assert tr.frames_delivered.shape == (n,) and tr.frames_delivered.dtype == np.int64
    assert tr.frames.shape == (int(tr.frames_delivered.sum()), 4)
    assert tr.record["frames"] <= len(tr.frames)  # one frame fed per tick, refused ones too
    # 100 Hz frames, in order, near the truth ball at their timestamps (2 mm noise; outliers
    # and the ball's motion over the exposure jitter aside).
    assert np.all(np.diff(tr.frames[:, 0]) > 0)
    assert 80 <= len(tr.frames) / tr.t_s[-1] <= 101
    live = np.isfinite(tr.ball_xyz[:, 0])
    truth = np.column_stack([np.interp(tr.frames[:, 0], tr.t_s[live], tr.ball_xyz[live, k]) for k in range(3)])
    err = np.linalg.norm(tr.frames[:, 1:] - truth, axis=1)
    assert float(np.median(err)) < 0.006
    # Planned reference: at home at rest before the first plan, a sample of the plan after.
    first = tr.tick_at(float(tr.plan_t_s[0]))
    np.testing.assert_allclose(tr.planned_pos[:first, :3], [[0.0, 0.3, 0.3]] * first, atol=1e-12)
    assert np.all(tr.planned_vel[:first] == 0.0)
    assert np.max(np.abs(tr.planned_vel[first:, 1])) > 0.5, "the Y axis moves"
    assert len(tr.plan_t_s) == tr.record["plans"] >= 1


@pytest.mark.parametrize("name", STRATEGIES)
def test_planned_against_executed_at_the_strike(traces: dict[str, list[TrialTrace]], name: str) -> None:
    hits = 0
    for tr in traces[name]:
        s = tr.strike
        if s is None or not tr.record["legal"]:
            continue
        hits += 1
        k = tr.tick_at(s["predicted_t_s"])
        assert abs(tr.t_s[k] - s["predicted_t_s"]) <= 1e-3
        err = float(np.linalg.norm(tr.executed_pos[k, :3] - tr.planned_pos[k, :3]))
        assert err < HIT_TRACKING_BOUND_M, (name, tr.index, err)
        # The plan's pose at the hit is the committed strike pose.
        np.testing.assert_allclose(tr.planned_pos[k, :3], s["planned_pose"][:3], atol=0.02)
        # The executed paddle speed at the hit is near the planned paddle velocity.
        assert float(np.linalg.norm(tr.executed_vel[k, :3] - s["planned_paddle_vel"])) < HIT_VELOCITY_BOUND_MPS
    assert hits >= 1


def test_the_selection_is_the_executed_strike(traces: dict[str, list[TrialTrace]]) -> None:
    for name in STRATEGIES:
        for tr in traces[name]:
            s = tr.strike
            if s is None:
                assert tr.selection is None
                continue
            e = tr.selection
            assert e is not None and e.strategy == name and e.strike is not None
            assert tr.selection_t_s is not None and tr.selection_t_s == pytest.approx(float(tr.plan_t_s[-1]))
            np.testing.assert_allclose(e.strike.position, s["predicted_pos"], atol=1e-12)
            assert tr.selection_t_s + e.strike.time_left_s == pytest.approx(s["predicted_t_s"], abs=1e-5)
            m = len(e.tables.candidate_t_s)
            assert m >= 1 and e.tables.candidate_positions.shape == (m, 3)
            if name == "fuzzy":
                assert len(e.tables.stage2_positions) >= 1
            elif name == "margin":
                # The margin strategy chooses among the stage-1 candidates and its stage-2
                # points, fully checked.
                assert e.strike.source in ("stage1", "stage2")
            else:
                assert e.strike.source == "crossing"
                if name == "fixed-height":
                    assert e.strike.position[2] == pytest.approx(tr.height_m, abs=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "exc"),
    [
        ({"state": np.zeros(8)}, ValueError),
        ({"state": np.zeros((1, 9))}, ValueError),
        ({"state": np.full(9, np.nan)}, ValueError),
        ({"state": [0, 1, 0.3, 0, -500, 0, 0, 0, 0]}, ValueError),
        ({"state": [0, 1, -1.0, 0, -5, 0, 0, 0, 0]}, ValueError),
        ({"state": ["a"] * 9}, TypeError),
        ({"state": None}, TypeError),
        ({"strategy": "spin"}, ValueError),
        ({"strategy": 3}, TypeError),
        ({"seed": -1}, ValueError),
        ({"seed": 2.0}, TypeError),
        ({"index": -1}, ValueError),
        ({"index": 2**64}, ValueError),
        ({"index": True}, TypeError),
        ({"noise_mm": 600.0}, ValueError),
        ({"drop": -0.1}, ValueError),
        ({"outliers": float("nan")}, ValueError),
        ({"height_m": 0.0}, ValueError),
        ({"plane_y_m": "0.2"}, TypeError),
    ],
)
def test_trace_bad_input_raises(kwargs: dict[str, object], exc: type[Exception]) -> None:
    args: dict[str, object] = {"state": SIX[0]}
    args.update(kwargs)
    with pytest.raises(exc):
        trace_trial(**args)  # type: ignore[arg-type]


def test_the_extension_validates_the_trace_too() -> None:
    good = [float(v) for v in SIX[0]]
    with pytest.raises(ValueError, match="NaN"):
        _core.trace_trial([math.nan] * 9)
    with pytest.raises(ValueError, match="speed"):
        _core.trace_trial([0.0, 1.0, 0.3, 0.0, -50.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="strategy.name"):
        _core.trace_trial(good, '[strategy]\nname = "nope"\n')
    with pytest.raises(ValueError, match="vision.noise_mm"):
        _core.trace_trial(good, "[vision]\nnoise_mm = -1.0\n")
    with pytest.raises((TypeError, ValueError)):
        _core.trace_trial(good[:8])


def test_chunked_runs_give_the_same_results(runs: dict[str, TrialResults]) -> None:
    whole = run_trials(STATES[:20], "fuzzy", SEED)
    calls: list[int] = []
    for chunk in (1, 7):
        calls.clear()
        part = run_trials(STATES[:20], "fuzzy", SEED, chunk_size=chunk, progress=calls.append)
        assert calls == [min(k * chunk, 20) for k in range(1, math.ceil(20 / chunk) + 1)]
        for name in ("landing_xy", "landing_error_m", "strike_xyz", "hit_xyz", "strike_error_m", "returned", "reachable", "in_play"):
            np.testing.assert_array_equal(getattr(part, name), getattr(whole, name), err_msg=f"{name}, chunk {chunk}")
        assert part.verdict == whole.verdict and part.error == whole.error
        timing = {"wall_time_s", "trial_wall_time_s", "realtime_factor", "realtime_factor_per_core"}
        assert {k: v for k, v in part.summary.items() if k not in timing} == {
            k: v for k, v in whole.summary.items() if k not in timing
        }
    # The first six of these are the fixture's trials: the same seeds per index.
    np.testing.assert_array_equal(whole.strike_xyz[:6], runs["fuzzy"].strike_xyz)
    # A progress callback alone picks a chunk size; the results stay the same.
    calls.clear()
    auto = run_trials(STATES[:20], "fuzzy", SEED, progress=calls.append)
    assert calls and calls[-1] == 20
    assert auto.verdict == whole.verdict


def test_chunk_and_progress_arguments() -> None:
    with pytest.raises(ValueError, match="chunk_size"):
        run_trials(SIX[:1], chunk_size=0)
    with pytest.raises(TypeError, match="chunk_size"):
        run_trials(SIX[:1], chunk_size=1.5)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="progress"):
        run_trials(SIX[:1], progress=3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="chunk"):
        _core.run_trials(SIX[:1], chunk=0)

    def boom(done: int) -> None:
        raise RuntimeError(f"stop at {done}")

    with pytest.raises(RuntimeError, match="stop at 1"):
        run_trials(SIX[:2], chunk_size=1, progress=boom)


def test_progress_switches(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(_progress.ENV_OFF, raising=False)
    assert _progress.wanted() and not _progress.wanted(False)
    for off in ("1", "yes"):
        monkeypatch.setenv(_progress.ENV_OFF, off)
        assert not _progress.wanted()
        assert _progress.bar(3, "x").disable
    monkeypatch.setenv(_progress.ENV_OFF, "0")
    assert _progress.wanted()
    # Under pytest stderr is not a terminal: tqdm leaves the bar off by itself.
    b = _progress.bar(3, "x")
    assert b.disable
    _progress.trial_updater(b)(2)
    b.close()


def _not_blank(png: Path) -> None:
    import matplotlib.image

    assert png.read_bytes()[:8] == PNG
    img = matplotlib.image.imread(str(png))
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert float(img[..., :3].std()) > 0.05, "the figure has content"


def test_trace_figures(tmp_path: Path, traces: dict[str, list[TrialTrace]]) -> None:
    legal = [tr for tr in traces["fuzzy"] if tr.record["legal"]]
    p = plot.paddle_path_figure(legal[0], tmp_path / "path.png")
    _not_blank(p)
    q = plot.strike_candidates_figure({name: traces[name][legal[0].index] for name in STRATEGIES}, tmp_path / "cands.png")
    _not_blank(q)
    # A ball going away from the robot is never planned for; it still plots (no strike, no
    # candidates).
    away = trace_trial([0.0, 0.5, 0.3, 0.0, 4.0, 1.0, 0.0, 0.0, 0.0], "fuzzy", SEED)
    assert away.strike is None and away.selection is None and len(away.plan_t_s) == 0
    assert away.verdict == "not_in_play"
    _not_blank(plot.paddle_path_figure(away, tmp_path / "none.png"))
    _not_blank(plot.strike_candidates_figure({"fuzzy": away}, tmp_path / "none_c.png"))

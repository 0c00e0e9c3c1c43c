"""pingpong.sim.run_trials: the closed-loop trials on a few committed real states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pingpong
from pingpong import _core
from pingpong.data import load_states
from pingpong.sim import STRATEGIES, TrialResults, run_trials, wilson_interval

REPO = Path(__file__).resolve().parents[2]
_, STATES = load_states(REPO / "data" / "deepmind" / "rallies-1000.json")
SIX = STATES[:6]

SUMMARY_KEYS = {
    "strategy", "seed", "trials", "errors", "in_play", "reachable", "returned", "returned_reachable",
    "return_rate", "return_rate_reachable", "median_landing_error_m", "median_strike_error_m",
    "misses", "misses_reachable", "unreachable_reasons", "limit_violations", "wall_time_s", "threads",
}  # fmt: skip


@pytest.fixture(scope="module")
def fuzzy() -> TrialResults:
    return run_trials(SIX, "fuzzy", seed=3)


def test_keys_shapes_and_consistency(fuzzy: TrialResults) -> None:
    r = fuzzy
    assert pingpong.sim.run_trials is run_trials
    assert SUMMARY_KEYS <= set(r.summary)
    s = r.summary
    assert s["strategy"] == "fuzzy" and s["seed"] == 3 and s["trials"] == 6 and s["errors"] == 0
    assert len(r) == 6 and r.strategy == "fuzzy"
    assert r.landing_xy.shape == (6, 2) and r.landing_xy.dtype == np.float64
    assert r.strike_xyz.shape == (6, 3) and r.hit_xyz.shape == (6, 3)
    for a in (r.landing_error_m, r.strike_error_m):
        assert a.shape == (6,) and a.dtype == np.float64
    for b in (r.returned, r.reachable, r.in_play):
        assert b.shape == (6,) and b.dtype == np.bool_
    assert len(r.verdict) == len(r.miss_reason) == len(r.error) == 6
    # Per-trial arrays agree with the summary.
    assert int(r.returned.sum()) == s["returned"]
    assert int(r.reachable.sum()) == s["reachable"]
    assert int((r.returned & r.reachable).sum()) == s["returned_reachable"]
    assert s["limit_violations"] == 0
    # Landing points exactly for the legal returns; a miss reason exactly for the others.
    assert np.array_equal(np.all(np.isfinite(r.landing_xy), axis=1), r.returned)
    assert np.array_equal(np.isfinite(r.landing_error_m), r.returned)
    for legal, v, m in zip(r.returned, r.verdict, r.miss_reason):
        assert (v == "legal") == bool(legal)
        assert (m is None) == bool(legal) and (m is None or m == v)
    assert sum(m is not None for m in r.miss_reason) == sum(s["misses"].values())
    if s["returned"]:
        land = r.landing_xy[r.returned]
        assert np.all(land[:, 1] > 0), "legal returns land on the opponent's half"
        med = float(np.median(r.landing_error_m[r.returned]))
        assert med == pytest.approx(s["median_landing_error_m"])
    hit = np.isfinite(r.strike_error_m)
    if hit.any():
        assert float(np.median(r.strike_error_m[hit])) == pytest.approx(s["median_strike_error_m"])


def test_deterministic_per_seed(fuzzy: TrialResults) -> None:
    again = run_trials(SIX, "fuzzy", seed=3, threads=1)
    for name in ("landing_xy", "landing_error_m", "strike_xyz", "hit_xyz", "strike_error_m", "returned", "reachable"):
        np.testing.assert_array_equal(getattr(again, name), getattr(fuzzy, name), err_msg=name)
    assert again.verdict == fuzzy.verdict
    other = run_trials(SIX, "fuzzy", seed=4)
    assert not np.array_equal(other.strike_error_m, fuzzy.strike_error_m, equal_nan=True)


def test_every_strategy_runs_on_lists() -> None:
    rows = SIX[:2].tolist()
    for name in STRATEGIES:
        r = run_trials(rows, name, seed=0, noise_mm=0.0, drop=0.0, outliers=0.0)
        assert r.summary["strategy"] == name and r.summary["trials"] == 2


@pytest.mark.parametrize(
    ("kwargs", "exc"),
    [
        ({"states": np.zeros((0, 9))}, ValueError),
        ({"states": np.zeros((3, 8))}, ValueError),
        ({"states": np.zeros(9)}, ValueError),
        ({"states": np.full((1, 9), np.nan)}, ValueError),
        ({"states": np.array([[0, 1, 0.3, 0, -500, 0, 0, 0, 0]])}, ValueError),
        ({"states": np.array([["a"] * 9])}, TypeError),
        ({"states": "abc"}, TypeError),
        ({"strategy": "spin"}, ValueError),
        ({"seed": -1}, ValueError),
        ({"seed": 1.5}, TypeError),
        ({"noise_mm": -1.0}, ValueError),
        ({"noise_mm": float("inf")}, ValueError),
        ({"drop": 1.5}, ValueError),
        ({"outliers": float("nan")}, ValueError),
        ({"height_m": 3.0}, ValueError),
        ({"threads": 0}, ValueError),
    ],
)
def test_bad_input_raises(kwargs: dict[str, object], exc: type[Exception]) -> None:
    args: dict[str, object] = {"states": SIX[:1]}
    args.update(kwargs)
    with pytest.raises(exc):
        run_trials(**args)  # type: ignore[arg-type]


def test_the_extension_validates_too() -> None:
    with pytest.raises(ValueError, match="shape"):
        _core.run_trials(np.zeros((2, 5)))
    with pytest.raises(ValueError, match="strategy.name"):
        _core.run_trials(SIX[:1], '[strategy]\nname = "nope"\n')
    with pytest.raises(ValueError, match="NaN"):
        _core.run_trials(np.full((1, 9), np.inf))
    with pytest.raises(ValueError, match="vision.drop"):
        _core.run_trials(SIX[:1], "[vision]\ndrop = -0.1\n")
    with pytest.raises(ValueError, match="unknown key"):
        _core.run_trials(SIX[:1], "[sim]\nnoise_mm = 1\n")


def test_wilson_interval() -> None:
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert wilson_interval(5, 5)[1] == 1.0


def _same_trials(a: TrialResults, b: TrialResults) -> None:
    for name in ("landing_xy", "landing_error_m", "strike_xyz", "hit_xyz", "strike_error_m", "strike_time_error_s", "returned", "reachable"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.verdict == b.verdict and a.unreachable_reason == b.unreachable_reason


def test_the_run_configuration_is_the_world(fuzzy: TrialResults) -> None:
    from pingpong import config

    # The arguments are keys of the configuration: the same trials either way.
    cfg = config.loads("[sim]\nseed = 3\n[vision]\nnoise_mm = 3.5\n[strategy]\nname = 'fixed-height'\nheight_m = 0.25\n")
    _same_trials(run_trials(SIX, config=cfg), run_trials(SIX, "fixed-height", 3, 3.5, height_m=0.25))
    # An argument given replaces its key; the others keep the configuration's.
    _same_trials(run_trials(SIX, "fuzzy", config=cfg), run_trials(SIX, "fuzzy", 3, 3.5))
    # A key that only the configuration reaches changes the world.
    late = run_trials(SIX, config=config.loads("[sim]\nseed = 3\n[vision]\nlatency_ms = 39\n"))
    assert not np.array_equal(late.strike_error_m, fuzzy.strike_error_m, equal_nan=True)
    # Unreachable reasons: exactly for the unreachable balls, counted by the summary.
    assert [r is None for r in fuzzy.unreachable_reason] == list(fuzzy.reachable)
    assert sum(r is not None for r in fuzzy.unreachable_reason) == sum(fuzzy.summary["unreachable_reasons"].values())
    with pytest.raises(TypeError, match="config"):
        run_trials(SIX, config={"sim": {"seed": 3}})  # type: ignore[arg-type]


def test_a_run_in_slices_is_the_run_in_one(fuzzy: TrialResults) -> None:
    head, tail = run_trials(SIX[:4], "fuzzy", 3), run_trials(SIX[4:], "fuzzy", 3, first_index=4)
    for name in ("strike_error_m", "landing_xy", "strike_time_error_s"):
        whole = getattr(fuzzy, name)
        np.testing.assert_array_equal(np.concatenate([getattr(head, name), getattr(tail, name)]), whole, err_msg=name)
    assert head.verdict + tail.verdict == fuzzy.verdict
    # Another first index is other worlds.
    other = run_trials(SIX[4:], "fuzzy", 3)
    assert not np.array_equal(other.strike_error_m, tail.strike_error_m, equal_nan=True)
    with pytest.raises(ValueError, match="first_index"):
        run_trials(SIX, first_index=-1)
    with pytest.raises(TypeError, match="first_index"):
        run_trials(SIX, first_index=1.0)  # type: ignore[arg-type]

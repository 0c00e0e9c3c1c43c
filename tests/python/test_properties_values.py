"""Hypothesis on good input: random valid calls give finite results that agree with the Rust
side (the extension called directly, the Rust config parser) or with an independent
closed form. Bad input is swept in ``test_properties_inputs.py``; the per-module test files
hold the hand-worked and Rust-computed values.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pingpong
from pingpong import _core, config, data, sim
from pingpong.pulse import axis_index

EXAMPLES = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def fl(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def vec(lo: float, hi: float) -> st.SearchStrategy[list[float]]:
    return st.lists(fl(lo, hi), min_size=3, max_size=3)


# An incoming ball toward the robot (frame T): from the opponent's half, moving to -y.
incoming = st.tuples(
    st.tuples(fl(-0.3, 0.3), fl(0.9, 1.4), fl(0.2, 0.45)),
    st.tuples(fl(-0.6, 0.6), fl(-6.0, -3.5), fl(0.3, 2.0)),
    st.tuples(fl(-40.0, 40.0), fl(-10.0, 10.0), fl(-20.0, 20.0)),
)


@EXAMPLES
@given(
    p=vec(-1.0, 1.0).map(lambda v: [v[0], v[1], abs(v[2]) + 0.05]),
    v=vec(-8.0, 8.0),
    w=vec(-300.0, 300.0),
    duration=fl(0.01, 1.5),
    dt=st.sampled_from([0.0005, 0.001, 0.002, 0.01]),
)
def test_simulate_ball_is_the_extension_and_finite(p: list[float], v: list[float], w: list[float], duration: float, dt: float) -> None:
    path = pingpong.simulate_ball(np.array(p), v, tuple(w), duration, dt)
    direct = _core.simulate_ball(tuple(p), tuple(v), tuple(w), duration, dt)  # type: ignore[arg-type]
    np.testing.assert_array_equal(path, direct)
    assert path.dtype == np.float64 and path.ndim == 2 and path.shape[1] == 10 and np.all(np.isfinite(path))
    np.testing.assert_allclose(path[0, 1:], [*p, *v, *w])
    # The rollout takes whole steps: it may end up to one step past duration_s.
    assert path[0, 0] == 0.0 and np.all(np.diff(path[:, 0]) > 0) and path[-1, 0] <= duration + dt + 1e-9


@EXAMPLES
@given(ball=incoming, sigma=st.sampled_from([0.0, 0.001, 0.002]), seed=st.integers(0, 2**32 - 1))
def test_predictor_tracks_the_model_ball(ball: tuple[Any, Any, Any], sigma: float, seed: int) -> None:
    p0, v0, w0 = ball
    truth = pingpong.simulate_ball(p0, v0, w0, 0.25)
    rows = truth[::10][:20]  # 100 Hz for 0.2 s, before any bounce
    assume(np.all(rows[:, 3] > 0.05))
    frames = rows[:, :4].copy()
    frames[:, 1:] += np.random.default_rng(seed).normal(0.0, sigma, size=(len(frames), 3))
    pred = pingpong.Predictor(meas_sigma_m=max(sigma, 0.0005))
    outcomes = pred.feed(frames)
    assert outcomes[0] == "buffering" and set(outcomes) <= {"buffering", "initialized", "accepted", "rejected", "reinitialized", "other"}
    e = pred.estimate()
    assert e is not None
    for x in (e.position, e.velocity, e.spin):
        assert x.shape == (3,) and np.all(np.isfinite(x))
    assert all(math.isfinite(x) for x in (e.t_s, e.pos_sigma_m, e.vel_sigma_m_s, e.spin_sigma_rad_s))
    i = int(round(e.t_s / 0.001))
    assert np.linalg.norm(e.position - truth[i, 1:4]) < 0.005 + 3 * sigma
    q = pred.quality()
    assert q.frames_used + q.frames_rejected <= len(frames) and math.isfinite(q.nis_mean)
    c = pred.predict_crossing("z", 0.25)
    if c is not None:
        assert all(np.all(np.isfinite(x)) for x in (c.position, c.velocity, c.spin)) and math.isfinite(c.t_s)
        assert abs(c.position[2] - 0.25) < 1e-6
    b = pred.predict_bounce()
    if b is not None:
        assert b.point[1] < 0 and np.all(np.isfinite(b.velocity)) and b.t_s > e.t_s - 1e-9


@EXAMPLES
@given(
    n=st.integers(1, 5),
    m=st.integers(1, 8),
    data_=st.data(),
)
def test_fuzzy_decide_matches_eqs_3_to_7(n: int, m: int, data_: st.DataObject) -> None:
    c = np.array(data_.draw(st.lists(st.lists(fl(-100, 100), min_size=m, max_size=m), min_size=n, max_size=n)))
    w = np.array(data_.draw(st.lists(fl(0.0, 10.0), min_size=n, max_size=n)))
    assume(np.any(w > 0.0))
    index, d = pingpong.fuzzy_decide(c, w)
    # Eq 3: each row to [0, 1] (a constant row gives 0); eq 6: d_j = |a * delta_j| / mean(a)
    # (the hand-worked values of test_strike.py); eq 7 takes the argmin.
    lo, hi = c.min(axis=1, keepdims=True), c.max(axis=1, keepdims=True)
    span = hi - lo
    mu = np.where(span > 0, (c - lo) / np.where(span > 0, span, 1.0), 0.0)
    assert d.shape == (m,) and np.all(np.isfinite(d))
    assert d[index] == d.min() and index == int(np.argmin(d))
    wn = w / w.max()  # scale-free; keeps subnormal weights from underflowing
    ref = np.sqrt((((wn / wn.mean())[:, None] * mu) ** 2).sum(axis=0))
    np.testing.assert_allclose(d, ref, rtol=1e-9, atol=1e-12)


def test_fuzzy_decide_takes_subnormal_weights() -> None:
    # Found by hypothesis: the mean of (0, 5e-324) underflows to 0 and the core refused it.
    i, d = pingpong.fuzzy_decide([[0.0, 1.0], [2.0, 0.0]], [0.0, 5e-324])
    assert i == 1 and np.all(np.isfinite(d))
    np.testing.assert_allclose(d, [2.0, 0.0])


@EXAMPLES
@given(
    hit=st.tuples(fl(-0.6, 0.6), fl(-1.5, -0.8), fl(0.1, 0.5)),
    land=st.tuples(fl(-0.6, 0.6), fl(0.3, 1.2)),
    speed=fl(2.0, 8.0),
    method=st.sampled_from(["paper", "exact"]),
)
def test_outgoing_velocity_drag_free_is_the_closed_form(hit: tuple[float, float, float], land: tuple[float, float], speed: float, method: str) -> None:
    out, tf = pingpong.outgoing_velocity(hit, land, speed, method=method, drag=0.0)  # type: ignore[arg-type]
    d_xy = np.array(land) - np.array(hit[:2])
    t = float(np.linalg.norm(d_xy)) / speed
    want = np.array([*(d_xy / t), (0.02 - hit[2] + 0.5 * 9.81 * t * t) / t])
    assert np.all(np.isfinite(out)) and math.isfinite(tf)
    np.testing.assert_allclose(out, want, atol=1e-4 * max(1.0, float(np.abs(want).max())))
    assert math.isclose(tf, t, rel_tol=1e-4)


@EXAMPLES
@given(
    spu=fl(1_000.0, 50_000.0),
    axis=st.sampled_from([0, 1, 2, "X", "Y", "Z"]),
    pose=st.tuples(fl(-0.3, 0.3), fl(0.3, 0.8), fl(0.22, 0.38)),
    t_hit=fl(0.35, 0.8),
    invert=st.booleans(),
)
def test_step_count_is_the_planned_displacement(spu: float, axis: int | str, pose: tuple[float, float, float], t_hit: float, invert: bool) -> None:
    home = np.array([[0.0, 0, 0], [0.3, 0, 0], [0.3, 0, 0], [0, 0, 0], [0, 0, 0]])
    try:
        traj = pingpong.plan_strike(home, [*pose, 0.0, 0.0], [0.0, 1.0, 0.0], t_hit)
    except pingpong.InfeasibleError:
        assume(False)
        return
    g = pingpong.StepGenerator(spu, invert=invert, max_step_rate_hz=400_000)
    try:
        ticks, dirs = g.step_times(traj, axis)
    except ValueError as e:  # a driver limit (step rate): said so, not a crash
        assert "rate" in str(e) or "interval" in str(e) or "tick" in str(e), str(e)
        return
    i = axis_index(axis)
    p0 = traj.sample(0.0)[0][i]
    p1 = traj.sample(traj.duration_s)[0][i]
    sign = -1 if invert else 1
    net = int(np.sum(np.where(dirs, 1, -1)))
    assert net == round(sign * spu * p1) - round(sign * spu * p0)
    assert math.isclose(g.signed_steps_per_unit, sign * spu, rel_tol=1e-12)
    assert ticks.dtype == np.int64 and np.all(np.diff(ticks) > 0)


@EXAMPLES
@given(
    strategy=st.sampled_from(["fuzzy", "fixed-height", "virtual-plane"]),
    ball=incoming,
    estop_at=st.one_of(st.none(), st.integers(0, 400)),
)
def test_controller_references_are_finite(strategy: str, ball: tuple[Any, Any, Any], estop_at: int | None) -> None:
    c = pingpong.Controller(strategy)  # type: ignore[arg-type]
    truth = pingpong.simulate_ball(*ball, 0.6)
    t0 = 1_000_000
    phases = set()
    for k in range(0, 600, 2):
        now = t0 + 1000 * k
        frame = (now, truth[k, 1:4]) if k % 10 == 0 and k < len(truth) else None
        out = c.tick(now, frame, estop=estop_at is not None and k >= estop_at)
        ref = out["reference"]
        assert ref.shape == (5, 3) and np.all(np.isfinite(ref))
        phases.add(out["phase"])
    assert phases <= {"waiting", "tracking", "approach", "follow_through", "return", "estop"}
    if estop_at is not None:
        assert c.phase == "estop"
    plan = c.plan()
    if plan is not None:
        traj, t_us = plan
        pos, vel, acc = traj.sample_many(np.linspace(0.0, traj.duration_s, 20))
        assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)) and np.all(np.isfinite(acc)) and t_us >= t0


@EXAMPLES
@given(
    xy=st.tuples(fl(-0.6, 0.6), fl(0.2, 1.0)),
    t_hit=fl(0.05, 2.0),
    v=st.tuples(fl(-2.0, 2.0), fl(-6.0, -1.0), fl(-2.0, 3.0)),
    acc=st.one_of(st.none(), fl(5.0, 80.0)),
)
def test_yang_plans_are_finite(xy: tuple[float, float], t_hit: float, v: tuple[float, float, float], acc: float | None) -> None:
    params = {} if acc is None else {"acc": acc}
    plan = pingpong.yang_plan(xy, t_hit, v, **params)
    path = plan.sample_path(50)
    assert np.all(np.isfinite(path))
    if plan.mode != "abandon":
        assert path.shape == (50, 4) and np.isclose(path[0, 1:3], [0.0, 0.0], atol=1e-9).all()
        one = plan.sample_length(plan.length / 2)
        assert one.shape == (4,) and np.all(np.isfinite(one))
    if plan.feasible:
        s = plan.sample(np.linspace(-0.1, plan.duration_s + 0.1, 40))
        assert s.shape == (40, 7) and np.all(np.isfinite(s))


@EXAMPLES
@given(trials=st.integers(0, 10_000), data_=st.data(), z=fl(0.1, 5.0))
def test_wilson_interval_brackets_the_rate(trials: int, data_: st.DataObject, z: float) -> None:
    k = data_.draw(st.integers(0, trials))
    lo, hi = sim.wilson_interval(k, trials, z)
    assert 0.0 <= lo <= hi <= 1.0
    if trials:
        p = k / trials
        assert lo <= p + 1e-12 and p - 1e-12 <= hi
        # A wider z gives a wider interval.
        lo2, hi2 = sim.wilson_interval(k, trials, z * 2)
        assert lo2 <= lo + 1e-12 and hi2 >= hi - 1e-12


sim_section = st.fixed_dictionaries({}, optional={"seed": st.integers(0, 2**64 - 1)})
vision_section = st.fixed_dictionaries(
    {},
    optional={
        "model": st.sampled_from(["isotropic", "stereo"]),
        "noise_mm": st.one_of(fl(0.0, 500.0), st.integers(0, 500)),
        "drop": fl(0.0, 1.0),
        "outliers": fl(0.0, 1.0),
        "latency_ms": fl(0.0, 1000.0),
        "jitter_ms": fl(0.0, 10.0),
        "provides_covariance": st.booleans(),
    },
)
randomise_section = st.fixed_dictionaries({}, optional={"scale": fl(0.0, 4.0), "enabled": st.booleans()})
strategy_section = st.fixed_dictionaries(
    {},
    optional={
        "name": st.sampled_from(["fuzzy", "fixed-height", "virtual-plane"]),
        "height_m": fl(0.05, 1.0),
        "plane_y_m": fl(-1.0, 3.0),
    },
)
demo_section = st.fixed_dictionaries({}, optional={"limit": st.integers(1, 2**63 - 1)})


@EXAMPLES
@given(
    raw=st.fixed_dictionaries(
        {},
        optional={
            "sim": sim_section,
            "vision": vision_section,
            "randomise": randomise_section,
            "strategy": strategy_section,
            "demo": demo_section,
        },
    )
)
def test_valid_configs_read_back_as_given_on_both_sides(raw: dict[str, dict[str, Any]]) -> None:
    c = config.from_dict(raw)
    d = c.as_dict()
    default = config.Config().as_dict()
    for section, keys in default.items():
        for key, value in keys.items():
            want = raw.get(section, {}).get(key, value)
            assert d[section][key] == want and type(d[section][key]) is type(value), (section, key)
    # The same document as TOML text, through the Rust parser directly.
    lines = []
    for section, keys in raw.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {json.dumps(v) if isinstance(v, (str, bool)) else repr(v)}" for k, v in keys.items()]
    assert _core.parse_config("\n".join(lines) + "\n") == d
    assert config.loads("\n".join(lines) + "\n") == c


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    states=st.lists(
        st.tuples(fl(-4.0, 4.0), fl(-9.0, 9.0), fl(0.03, 4.0), *[fl(-20.0, 20.0)] * 3, *[fl(-800.0, 800.0)] * 3).map(list),
        min_size=1,
        max_size=5,
    ),
    ids=st.integers(0, 2**40),
)
def test_load_states_reads_what_was_written(tmp_path: Path, states: list[list[float]], ids: int) -> None:
    p = tmp_path / "s.json"
    p.write_text(json.dumps([{"id": ids + i, **dict(zip(data._KEYS, s))} for i, s in enumerate(states)]))
    got_ids, got = data.load_states(p)
    np.testing.assert_array_equal(got, np.array(states))
    np.testing.assert_array_equal(got_ids, np.arange(ids, ids + len(states)))


def test_the_constant_functions() -> None:
    lim = pingpong.default_limits()
    assert lim.shape == (5, 4) and lim.dtype == np.float64 and np.all(np.isfinite(lim))
    assert np.all(lim[:, 0] < lim[:, 1]) and np.all(lim[:, 2:] > 0)
    np.testing.assert_array_equal(lim, np.array(_core.default_limits()))
    params = pingpong.plan.yang_paper_params()
    assert params and all(math.isfinite(v) for v in params.values())
    assert [axis_index(n) for n in "XYZSP"] == [0, 1, 2, 3, 4] == [axis_index(i) for i in range(5)]
    assert isinstance(pingpong.__version__, str) and pingpong.__version__


@settings(max_examples=8, deadline=None)
@given(
    rows=st.lists(st.tuples(fl(-0.3, 0.3), fl(0.9, 1.4), fl(0.1, 0.4), fl(-0.6, 0.6), fl(-6.5, -3.0), fl(0.0, 2.5), fl(-50, 50), fl(-20, 20), fl(-50, 50)), min_size=1, max_size=3),
    strategy=st.sampled_from(["fuzzy", "fixed-height", "virtual-plane"]),
    seed=st.integers(0, 2**64 - 1),
)
def test_run_trials_results_are_consistent(rows: list[tuple[float, ...]], strategy: str, seed: int) -> None:
    r = sim.run_trials(rows, strategy, seed, threads=1)  # type: ignore[arg-type]
    n = len(rows)
    assert len(r) == n and r.strategy == strategy and r.summary["seed"] == seed
    assert r.landing_xy.shape == (n, 2) and r.strike_xyz.shape == (n, 3) and r.hit_xyz.shape == (n, 3)
    # NaN only where documented: no landing without a legal return, and always one with it.
    assert np.all(np.isfinite(r.landing_xy[r.returned])) and np.all(np.isnan(r.landing_xy[~r.returned]))
    assert np.all(np.isfinite(r.landing_error_m[r.returned]))
    assert np.all(np.isfinite(r.strike_error_m) == np.all(np.isfinite(r.hit_xyz), axis=1))
    assert r.summary["trials"] + r.summary["errors"] == n
    assert r.summary["returned"] == int(r.returned.sum()) and r.summary["reachable"] == int(r.reachable.sum())
    for key in ("return_rate", "return_rate_reachable", "sim_time_s", "wall_time_s"):
        assert math.isfinite(r.summary[key])
    assert all((m is None) == ok for m, ok in zip(r.miss_reason, r.returned))


@pytest.mark.parametrize("strategy", ["fuzzy", "fixed-height", "virtual-plane"])
def test_run_trials_is_the_extension(strategy: str) -> None:
    rows = np.array([[0.03, 1.2, 0.15, -0.2, -5.5, 1.6, 0.0, 0.0, 0.0], [0.1, 1.3, 0.3, -0.2, -4.0, 2.0, -30.0, 4.0, 8.0]])
    r = sim.run_trials(rows, strategy, 3, threads=1)  # type: ignore[arg-type]
    d = _core.run_trials(rows, f'[sim]\nseed = 3\n[strategy]\nname = "{strategy}"\n', 0, 1)
    np.testing.assert_array_equal(r.landing_xy, d["landing_xy"])
    np.testing.assert_array_equal(r.returned, d["returned"])
    assert r.verdict == list(d["verdict"])

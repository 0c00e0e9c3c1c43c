"""pingpong.StepGenerator and pingpong.Controller (issue 7's Python entry points)."""

from __future__ import annotations

import numpy as np
import pytest

import pingpong

REST = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
POSE = [0.3, 0.7, 0.3, 0.2, 0.1]
PADDLE_V = [0.5, 2.0, 0.3]
# Home differs from the start on every axis: the net displacement is not zero.
HOME = [0.1, 0.25, 0.28, 0.05, -0.05]
SPU = 20_000.0  # 50 µm per step on X, Y, Z (4 m/s on Y: 80 000 steps/s)
SPU_ROT = 10_000.0  # steps per rad on S, P (12 rad/s: 120 000 steps/s)


def _traj() -> pingpong.StrikeTrajectory:
    return pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3, home=HOME)


@pytest.mark.parametrize("axis", [0, 1, 2, "S", "P"])
def test_step_count_is_the_planned_displacement(axis: int | str) -> None:
    traj = _traj()
    i = axis if isinstance(axis, int) else "XYZSP".index(axis)
    spu = SPU if i < 3 else SPU_ROT
    g = pingpong.StepGenerator(spu)
    ticks, dirs = g.step_times(traj, axis)
    assert ticks.dtype == np.int64 and dirs.dtype == np.bool_ and ticks.shape == dirs.shape
    p0 = traj.sample(0.0)[0][i]
    p1 = traj.sample(traj.duration_s)[0][i]
    net = int(np.sum(np.where(dirs, 1, -1)))
    assert net == round(spu * p1) - round(spu * p0)
    assert len(ticks) > 0
    assert np.all(np.diff(ticks) >= g.reversal_ticks)  # strictly increasing, driver spacing
    # Every step within half a step + one tick's motion of the plan (at the step's tick).
    count = round(spu * p0) + np.cumsum(np.where(dirs, 1, -1))
    pos, vel, _ = traj.sample_many(ticks * 1e-6)
    err = np.abs(count - spu * pos[:, i])
    assert np.all(err <= 0.5 + spu * np.abs(vel[:, i]) * 1e-6 + 1e-6)


def test_invert_mirrors_directions_and_total_matches_piecewise() -> None:
    traj = _traj()
    t_a, d_a = pingpong.StepGenerator(SPU).step_times(traj, "Y")
    t_b, d_b = pingpong.StepGenerator(SPU, invert=True).step_times(traj, 1)
    assert len(t_a) == len(t_b)
    assert np.array_equal(d_a, ~d_b)
    # Y goes 0.3 -> 0.7 (strike) -> ... -> home 0.25: at least the out-and-back distance.
    assert len(t_a) >= round(SPU * 0.4) + round(SPU * 0.45) - 2


def test_step_rate_and_bad_input_raise() -> None:
    traj = _traj()
    with pytest.raises(ValueError, match="step rate"):
        pingpong.StepGenerator(SPU, max_step_rate_hz=1000).step_times(traj, "Y")
    with pytest.raises(ValueError):
        pingpong.StepGenerator(0.0)
    with pytest.raises(ValueError):
        pingpong.StepGenerator(float("nan"))
    with pytest.raises(ValueError):
        pingpong.StepGenerator(SPU, pulse_ticks=3, min_interval_ticks=4)
    with pytest.raises(ValueError):
        pingpong.StepGenerator(SPU, tick_hz=0)
    with pytest.raises(TypeError):
        pingpong.StepGenerator(SPU, tick_hz=1.5)  # type: ignore[arg-type]
    g = pingpong.StepGenerator(SPU)
    with pytest.raises(ValueError):
        g.step_times(traj, 5)
    with pytest.raises(ValueError):
        g.step_times(traj, "Q")
    with pytest.raises(TypeError):
        g.step_times(np.zeros(3), 0)  # type: ignore[arg-type]


def _incoming() -> np.ndarray:
    return pingpong.simulate_ball([0.1, 1.2, 0.40], [-0.3, -5.0, 0.8], [-20.0, 0.0, 5.0], 1.5)


def _replay(c: pingpong.Controller, n_ms: int = 1500) -> list[pingpong.control.Commands]:
    tr = _incoming()
    t0 = 5_000_000
    out = []
    for k in range(n_ms):
        now = t0 + 1000 * k
        frame = (now, tr[k, 1:4]) if k % 10 == 0 and k < len(tr) else None
        out.append(c.tick(now, frame))
    return out


def test_replay_reaches_approach_and_hits() -> None:
    c = pingpong.Controller()
    assert c.phase == "waiting" and c.plan() is None
    cmds = _replay(c)
    phases = [x["phase"] for x in cmds]
    events = [x["event"] for x in cmds]
    assert phases[0] == "waiting" and "approach" in phases and "planned" in events
    # The first plan is issued on the tick the approach starts.
    assert events.index("planned") == phases.index("approach")
    first = next(x for x in cmds if x["phase"] == "approach")
    assert first["plan_id"] >= 1 and first["strike"] is not None
    assert first["strike"]["strategy"] == "fuzzy" and len(first["strike"]["pose"]) == 5
    ref = first["reference"]
    assert isinstance(ref, np.ndarray) and ref.shape == (5, 3) and ref.dtype == np.float64
    assert "hit" in events
    lim = pingpong.default_limits()
    for x in cmds:
        r = x["reference"]
        assert np.all(r[:, 0] >= lim[:, 0] - 1e-9) and np.all(r[:, 0] <= lim[:, 1] + 1e-9)
    plan = c.plan()
    assert plan is not None and isinstance(plan[0], pingpong.StrikeTrajectory)
    # Deterministic: the same frames give the same commands.
    again = _replay(pingpong.Controller())
    for a, b in zip(cmds, again):
        assert a["phase"] == b["phase"] and a["plan_id"] == b["plan_id"]
        assert np.array_equal(a["reference"], b["reference"])


def test_estop_latches_and_reset_releases() -> None:
    c = pingpong.Controller("fixed-height")
    c.tick(1000)
    assert c.tick(2000, None, estop=True)["event"] == "estop"
    assert c.tick(3000)["phase"] == "estop"
    c.reset(4000)
    assert c.tick(5000)["phase"] == "waiting"


def test_bad_frames_raise() -> None:
    c = pingpong.Controller()
    with pytest.raises(ValueError):
        c.tick(1000, (1000, (0.0, float("nan"), 0.3)))
    with pytest.raises(ValueError):
        c.tick(1000, (1000, (0.0, 0.3)))
    with pytest.raises(ValueError):
        c.tick(1000, (2000, (0.0, 1.0, 0.3)))  # captured after now
    with pytest.raises(ValueError):
        c.tick(1000, (1000,))  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        c.tick(-1)
    with pytest.raises(TypeError):
        c.tick(1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        pingpong.Controller("nope")  # type: ignore[arg-type]
    # Still usable after the refusals.
    assert c.tick(2000)["phase"] == "waiting"


def test_tick_refuses_a_truthy_estop_and_time_going_back() -> None:
    """Issue 15: "no" is not an e-stop, and ticks are non-decreasing as documented."""
    c = pingpong.Controller()
    with pytest.raises(TypeError, match="estop must be a bool"):
        c.tick(10, None, "no")  # type: ignore[arg-type]
    assert c.phase != "estop"
    c.tick(1000)
    c.tick(1000)
    with pytest.raises(ValueError, match="non-decreasing"):
        c.tick(999)
    c.reset(2000)
    with pytest.raises(ValueError, match="non-decreasing"):
        c.tick(1999)

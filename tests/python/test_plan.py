"""Planning from Python: Yang's worked examples, the strike planner's guarantees, bad input."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pingpong
from pingpong import _core
from pingpong.plan import AXIS_NAMES, YANG_PARAM_NAMES, YANG_SAMPLE_COLUMNS, yang_paper_params

TOL = 1e-6  # the reference values have 6 decimals

EX1 = dict(strike_xy=[0.073, 0.653], t_hit_s=0.411, ball_velocity=[0.087, -2.660, 1.692])
EX2 = dict(strike_xy=[0.045, 0.535], t_hit_s=0.427, ball_velocity=[0.096, -2.726, 1.621])

AS_DICT_KEYS = {
    "mode", "points", "r1", "r2", "r3", "theta1", "theta2", "segments", "v_in", "v_hit",
    "t_ap", "S", "t1", "v_ap", "v_rtn1", "v_rtn2", "theta_s", "feasible",
}  # fmt: skip
POINT_KEYS = {"P1", "P2", "P3", "P4", "P5", "O1", "O2", "O3"}


def close_pt(got: Any, want: tuple[float, float], tol: float = TOL) -> None:
    assert got is not None
    assert abs(got[0] - want[0]) <= tol and abs(got[1] - want[1]) <= tol, (got, want)


# ------------------------------------------------------------------------ Yang: examples


@pytest.mark.parametrize("k, v_hit, acc_needed", [(0.85, 1.998379, 15.73), (1.0, 1.927505, 18.92)])
def test_yang_example1(k: float, v_hit: float, acc_needed: float) -> None:
    plan = pingpong.yang_plan(**EX1, k=k)  # type: ignore[arg-type]
    d = plan.as_dict()
    assert set(d) == AS_DICT_KEYS and set(d["points"]) == POINT_KEYS
    assert d["mode"] == "curved" and plan.turn == "ccw"
    pts = d["points"]
    close_pt(pts["P1"], (0.0, 0.0))
    close_pt(pts["P2"], (0.073, 0.073))
    close_pt(pts["P3"], (0.073, 0.653))
    close_pt(pts["P4"], (0.073, 0.803))
    close_pt(pts["P5"], (0.024432, 0.852980))
    close_pt(pts["O1"], (0.0, 0.073))
    close_pt(pts["O2"], (0.023, 0.803))
    close_pt(pts["O3"], (0.012216, 0.426490))
    close_pt(plan.p3_pre, (0.073, 0.603))
    assert d["r1"] == pytest.approx(0.073, abs=TOL)
    assert d["r2"] == pytest.approx(0.05, abs=TOL)
    assert d["r3"] == pytest.approx(0.426665, abs=TOL)
    assert d["theta1"] is None
    assert d["theta2"] == pytest.approx(1.542162, abs=TOL)
    # r1 = |x3|: P1 = O, no approach line
    names = [n for n, _ in d["segments"]]
    assert names == ["P1-P2", "P2-P3", "P3-P4", "P4-P5", "P5-O"]
    lengths = dict(d["segments"])
    for name, want in [("P1-P2", 0.114668), ("P2-P3", 0.580), ("P3-P4", 0.150), ("P4-P5", 0.077108), ("P5-O", 1.340407)]:
        assert lengths[name] == pytest.approx(want, abs=TOL), name
    assert plan.ball_speed == pytest.approx(3.153733, abs=TOL)
    assert d["v_in"] == pytest.approx(0.472495, abs=TOL)
    assert d["v_hit"] == pytest.approx(v_hit, abs=TOL)
    assert d["theta_s"] == pytest.approx(0.016348, abs=TOL)
    assert plan.theta_xy == pytest.approx(-1.538101, abs=TOL)
    assert d["v_rtn1"] == pytest.approx((v_hit + 1.8) / 2, abs=TOL)
    assert d["v_rtn2"] == 1.8
    assert d["S"] == pytest.approx(0.114668, abs=TOL)
    assert d["t_ap"] == pytest.approx(0.411 - 0.580 / v_hit, abs=TOL)
    # timing infeasible at the paper's a_cc = 4.5 m/s²
    assert d["feasible"] is False and plan.feasible is False
    assert plan.infeasibility == "acceleration_too_low"
    assert d["t1"] is None and d["v_ap"] is None
    assert plan.acc_needed == pytest.approx(acc_needed, abs=0.005)
    assert plan.t_p3 is None and plan.duration_s is None
    with pytest.raises(ValueError, match="infeasible"):
        plan.sample(0.1)
    # the geometry is still there to plot
    path = plan.sample_path(400)
    assert path.shape == (400, 4) and path.dtype == np.float64
    assert np.allclose(path[[0, -1], 1:3], 0.0, atol=1e-12)
    assert plan.length == pytest.approx(sum(lengths.values()), abs=1e-12)


@pytest.mark.parametrize("k, v_hit, acc_needed", [(0.85, 1.993700, 6.03), (1.0, 1.922000, 6.06)])
def test_yang_example2(k: float, v_hit: float, acc_needed: float) -> None:
    plan = pingpong.yang_plan(**EX2, k=k)  # type: ignore[arg-type]
    d = plan.as_dict()
    assert set(d) == AS_DICT_KEYS
    assert d["mode"] == "straight" and plan.turn is None
    pts = d["points"]
    close_pt(pts["P2"], (0.040809, 0.485176))
    close_pt(pts["P3"], (0.045, 0.535))
    close_pt(pts["P4"], (0.057572, 0.684472))
    for absent in ("P1", "P5", "O1", "O2", "O3"):
        assert pts[absent] is None
    assert d["r1"] is None and d["r2"] is None and d["r3"] is None and d["theta2"] is None
    assert d["theta1"] == pytest.approx(math.atan2(0.535, 0.045), abs=1e-12)
    assert d["theta1"] == pytest.approx(1.486882, abs=TOL)
    assert [n for n, _ in d["segments"]] == ["O-P2", "P2-P3", "P3-P4", "P4-O"]
    lengths = dict(d["segments"])
    assert lengths["O-P2"] == pytest.approx(0.486889, abs=TOL)
    assert lengths["P2-P3"] == pytest.approx(0.05, abs=TOL)
    assert lengths["P3-P4"] == pytest.approx(0.15, abs=TOL)
    assert lengths["P4-O"] == pytest.approx(0.686889, abs=TOL)
    assert d["S"] == pytest.approx(0.486889, abs=TOL)
    assert d["v_in"] == pytest.approx(0.478000, abs=TOL)
    assert d["v_hit"] == pytest.approx(v_hit, abs=TOL)
    assert d["theta_s"] == pytest.approx(0.017601, abs=TOL)
    assert d["v_rtn1"] is None and d["v_rtn2"] == 1.8
    assert d["feasible"] is False and plan.infeasibility == "acceleration_too_low"
    assert d["t1"] is None and d["v_ap"] is None
    assert plan.acc_needed == pytest.approx(acc_needed, abs=0.005)


def test_yang_k_defaults_to_the_paper_and_preset_is_exposed() -> None:
    preset = yang_paper_params()
    assert set(preset) == set(YANG_PARAM_NAMES) and len(YANG_PARAM_NAMES) == 14
    assert preset["k"] == 0.85 and preset["acc"] == 4.5 and preset["theta_d_deg"] == pytest.approx(90.0)
    default = pingpong.yang_plan(**EX1).as_dict()  # type: ignore[arg-type]
    explicit = pingpong.yang_plan(**EX1, **preset).as_dict()  # type: ignore[arg-type]
    assert default == explicit


def test_yang_feasible_with_more_acceleration() -> None:
    # Example 2 needs about 6.03 m/s² (eq 18): at 6.5 it is feasible.
    plan = pingpong.yang_plan(**EX2, acc=6.5)  # type: ignore[arg-type]
    d = plan.as_dict()
    assert d["feasible"] is True and plan.infeasibility is None
    assert d["t1"] is not None and 0.0 < d["t1"] <= d["t_ap"]
    assert d["v_ap"] == pytest.approx(min(max(6.5 * d["t1"], d["v_hit"] - 0.2), d["v_hit"] + 0.2))
    assert plan.t_p3 is not None and plan.duration_s is not None
    # a scalar sample is one row, an array a table
    row = plan.sample(plan.t_p3)
    assert row.shape == (len(YANG_SAMPLE_COLUMNS),) and row[0] == plan.t_p3
    np.testing.assert_allclose(row[1:3], [0.045, 0.535], atol=1e-9)
    ts = np.linspace(-0.1, plan.duration_s + 0.1, 501)
    tab = plan.sample(ts)
    assert tab.shape == (501, 7) and tab.dtype == np.float64
    np.testing.assert_allclose(tab[[0, -1], 1:5], 0.0, atol=1e-9)  # at O, at rest, both ends
    speed = np.hypot(tab[:, 3], tab[:, 4])
    assert speed.max() <= max(d["v_hit"], d["v_ap"], d["v_rtn2"]) + 1e-9
    assert np.all(np.diff(tab[:, 6]) >= -1e-12)  # arc length never decreases
    # the path by arc length
    pt = plan.sample_length(0.486889)
    np.testing.assert_allclose(pt[1:3], d["points"]["P2"], atol=1e-5)
    assert plan.sample_length([0.0, 0.1]).shape == (2, 4)
    # the paper's theta_d in degrees
    turned = pingpong.yang_plan(**EX2, theta_d_deg=60.0).as_dict()  # type: ignore[arg-type]
    assert turned["theta_s"] == pytest.approx((plan.theta_xy + math.radians(60.0)) / 2, abs=1e-12)


def test_yang_abandon_and_approach_time() -> None:
    plan = pingpong.yang_plan([0.2, 0.05], 0.5, [0.0, -3.0, 1.0])
    d = plan.as_dict()
    assert d["mode"] == "abandon" and not d["feasible"] and plan.infeasibility == "abandoned"
    assert d["segments"] == [] and d["S"] is None and d["t_ap"] is None and d["t1"] is None
    assert all(v is None for k, v in d["points"].items() if k != "P3")
    assert math.isfinite(d["v_hit"]) and math.isfinite(d["theta_s"])
    assert plan.sample_path().shape == (0, 4)
    with pytest.raises(ValueError):
        plan.sample(0.1)
    with pytest.raises(ValueError):
        plan.sample_length(0.1)
    late = pingpong.yang_plan([0.1, 0.9], 0.2, [0.0, -3.0, 1.0])
    assert late.infeasibility == "approach_time_non_positive" and late.as_dict()["t_ap"] <= 0.0
    assert late.acc_needed is None


def test_yang_as_dict_is_a_copy() -> None:
    plan = pingpong.yang_plan(**EX1)  # type: ignore[arg-type]
    d = plan.as_dict()
    d["points"]["P1"] = (9.0, 9.0)
    d["segments"].clear()
    assert plan.as_dict()["points"]["P1"] == (0.0, 0.0) and plan.as_dict()["segments"]


def test_yang_unknown_and_bad_params() -> None:
    with pytest.raises(TypeError, match="R1, R2, L1, L2, k, Vd"):
        pingpong.yang_plan(**EX1, kk=1.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        pingpong.yang_plan(**EX1, k="1")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="acc"):
        pingpong.yang_plan(**EX1, acc=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="Vd"):
        pingpong.yang_plan(**EX1, Vd=1.0)  # type: ignore[arg-type]  # Vd - k Vh1 - VT <= 0
    with pytest.raises(ValueError, match="Vh2"):
        pingpong.yang_plan(**EX1, Vh2=1.5)  # type: ignore[arg-type]
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError):
            pingpong.yang_plan(**EX1, R2=bad)  # type: ignore[arg-type]
    # the extension checks again
    with pytest.raises(TypeError, match="valid names"):
        _core.yang_plan((0.073, 0.653), 0.411, (0.0, -3.0, 1.0), {"foo": 1.0})
    with pytest.raises(ValueError):
        _core.yang_plan((0.073, 0.653), 0.411, (0.0, -3.0, 1.0), {"k": math.nan})
    with pytest.raises(ValueError):
        _core.yang_plan((math.nan, 0.653), 0.411, (0.0, -3.0, 1.0))
    with pytest.raises(ValueError):
        _core.yang_plan((0.073, 0.653), -1.0, (0.0, -3.0, 1.0))


good_xy = [0.1, 0.6]
good_v = [0.0, -3.0, 1.0]
anyfloat = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=200, deadline=None)
@given(st.lists(anyfloat, min_size=0, max_size=4), st.lists(anyfloat, min_size=0, max_size=4), anyfloat)
def test_yang_bad_values_raise_value_error(xy: list[float], v: list[float], t: float) -> None:
    ok = (
        len(xy) == 2
        and len(v) == 3
        and all(math.isfinite(x) and abs(x) <= 1e3 for x in [*xy, *v])
        and math.isfinite(t)
        and 0.0 < t <= 1e3
    )
    if ok:
        pingpong.yang_plan(xy, t, v)
    else:
        with pytest.raises(ValueError):
            pingpong.yang_plan(xy, t, v)


@pytest.mark.parametrize(
    "kw",
    [
        dict(strike_xy="ab"),
        dict(strike_xy=["a", "b"]),
        dict(ball_velocity=[None, 1.0, 2.0]),
        dict(ball_velocity=np.array([1 + 1j, 0, 0])),
        dict(t_hit_s="0.4"),
        dict(t_hit_s=None),
        dict(t_hit_s=True),
    ],
)
def test_yang_bad_types_raise_type_error(kw: dict[str, Any]) -> None:
    args: dict[str, Any] = dict(strike_xy=good_xy, t_hit_s=0.4, ball_velocity=good_v)
    args.update(kw)
    with pytest.raises(TypeError):
        pingpong.yang_plan(**args)


def test_yang_bad_samples() -> None:
    plan = pingpong.yang_plan(**EX2, acc=6.5)  # type: ignore[arg-type]
    for bad in ([], [math.nan], [0.1, math.inf], [[0.1, 0.2]]):
        with pytest.raises(ValueError):
            plan.sample(bad)
    with pytest.raises(ValueError):
        plan.sample(math.nan)
    with pytest.raises(TypeError):
        plan.sample("0.1")
    with pytest.raises(ValueError):
        plan.sample_path(1)
    with pytest.raises(TypeError):
        plan.sample_path(10.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        plan._p.sample_time(np.array([math.nan]))  # the extension checks again


# ---------------------------------------------------------------- strike planner: basics


REST = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
POSE = [0.3, 0.7, 0.3, 0.2, 0.1]
PADDLE_V = [0.5, 2.0, 0.3]


def test_default_limits_are_su_table1() -> None:
    lim = pingpong.default_limits()
    assert lim.shape == (5, 4) and lim.dtype == np.float64
    deg60 = math.radians(60.0)
    want = [
        [-0.8, 0.8, 3.5, 20.0],
        [0.0, 1.5, 4.0, 20.0],
        [0.2, 0.4, 1.0, 10.0],
        [-deg60, deg60, 12.0, 200.0],
        [-deg60, deg60, 12.0, 200.0],
    ]
    np.testing.assert_allclose(lim, want, rtol=0, atol=1e-15)
    lim[0, 0] = 5.0  # a fresh copy each time
    assert pingpong.default_limits()[0, 0] == -0.8


def test_plan_strike_hits_and_shapes() -> None:
    traj = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3)
    assert isinstance(traj, pingpong.StrikeTrajectory)
    assert traj.t_hit_s == 0.3 and traj.t_hit_s < traj.t_stopped_s < traj.duration_s
    pos, vel, acc = traj.sample(0.3)
    assert pos.shape == vel.shape == acc.shape == (5,) and pos.dtype == np.float64
    np.testing.assert_allclose(pos, POSE, atol=1e-9)
    np.testing.assert_allclose(vel, [*PADDLE_V, 0.0, 0.0], atol=1e-9)
    p0, v0, _ = traj.sample(0.0)
    np.testing.assert_allclose(p0, REST[:, 0], atol=1e-12)
    np.testing.assert_allclose(v0, 0.0, atol=1e-12)
    pe, ve, ae = traj.sample(traj.duration_s + 1.0)
    np.testing.assert_allclose(pe, pingpong.plan.DEFAULT_HOME, atol=1e-9)
    np.testing.assert_allclose(ve, 0.0, atol=1e-9)
    np.testing.assert_allclose(ae, 0.0, atol=1e-9)
    ts = np.linspace(0.0, traj.duration_s, 11)
    P, V, A = traj.sample_many(ts)
    assert P.shape == V.shape == A.shape == (11, 5)
    for i, t in enumerate(ts):
        p, v, a = traj.sample(float(t))
        np.testing.assert_array_equal(P[i], p)
        np.testing.assert_array_equal(V[i], v)
        np.testing.assert_array_equal(A[i], a)
    # forms: (5, 2) current state, (5,) paddle velocity, array and dict limits, axis names
    same = [
        pingpong.plan_strike(REST[:, :2], POSE, PADDLE_V, 0.3),
        pingpong.plan_strike(REST, POSE, [*PADDLE_V, 0.0, 0.0], 0.3),
        pingpong.plan_strike(REST.tolist(), tuple(POSE), np.array(PADDLE_V), 0.3, pingpong.default_limits()),
        pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3, {"X": {"acc_max": 20.0}}),
    ]
    for other in same:
        for axis in range(5):
            np.testing.assert_array_equal(other.pieces(axis), traj.pieces(axis))
    np.testing.assert_array_equal(traj.pieces("Y"), traj.pieces(1))
    assert traj.pieces(0).shape[1] == 6
    assert "StrikeTrajectory(" in repr(traj)


def test_plan_strike_home_and_follow_through() -> None:
    home = [0.1, 0.2, 0.25, 0.0, 0.0]
    traj = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3, home=home, follow_through_s=0.05)
    p, v, _ = traj.sample(0.3 + 0.04)
    np.testing.assert_allclose(v[:3], PADDLE_V, atol=1e-9)  # still following through
    np.testing.assert_allclose(p[:3], np.array(POSE[:3]) + 0.04 * np.array(PADDLE_V), atol=1e-9)
    np.testing.assert_allclose(traj.sample(traj.duration_s)[0], home, atol=1e-9)
    with pytest.raises(ValueError):
        pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3, follow_through_s=-0.01)
    with pytest.raises(ValueError):
        pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3, home=[0.0, 0.3, 0.9, 0.0, 0.0])  # Z travel


# ---------------------------------------------------- strike planner: random requests


def piece_extrema(pieces: np.ndarray) -> tuple[float, float, float, float]:
    """Smallest and largest position, largest |velocity| and |acceleration| over the pieces,
    from each piece's ends and the zeros of its velocity and acceleration."""
    lo, hi, vmax, amax = math.inf, -math.inf, 0.0, 0.0
    for t0, d, c0, c1, c2, c3 in pieces:
        taus = [0.0, d]
        # velocity zeros: c1 + 2 c2 τ + 3 c3 τ² = 0; acceleration zero: 2 c2 + 6 c3 τ = 0
        for r in np.roots([3 * c3, 2 * c2, c1]) if (c3 or c2) else []:
            if abs(r.imag) < 1e-12 and 0.0 <= r.real <= d:
                taus.append(float(r.real))
        if c3:
            taus.append(min(max(-c2 / (3 * c3), 0.0), d))
        for tau in taus:
            p = c0 + c1 * tau + c2 * tau**2 + c3 * tau**3
            v = c1 + 2 * c2 * tau + 3 * c3 * tau**2
            a = 2 * c2 + 6 * c3 * tau
            lo, hi = min(lo, p), max(hi, p)
            vmax, amax = max(vmax, abs(v)), max(amax, abs(a))
    return lo, hi, vmax, amax


def check_trajectory(
    traj: pingpong.StrikeTrajectory, cur: np.ndarray, pose: np.ndarray, vel: np.ndarray, lim: np.ndarray
) -> None:
    t_hit = traj.t_hit_s
    p, v, _ = traj.sample(t_hit)
    # pose within 0.1 mm / 1 mrad, velocity within 1 % (of the larger of |v| and 0.1 % vel_max)
    assert np.all(np.abs(p[:3] - pose[:3]) <= 1e-4) and np.all(np.abs(p[3:] - pose[3:]) <= 1e-3)
    scale = np.maximum(np.abs(vel), 1e-3 * lim[:, 2])
    assert np.all(np.abs(v - vel) <= 0.01 * scale), (v, vel)
    p0, v0, _ = traj.sample(0.0)
    np.testing.assert_allclose(p0, cur[:, 0], atol=1e-12)
    np.testing.assert_allclose(v0, cur[:, 1], atol=1e-12)
    tol_p = 1e-9 * (1.0 + np.abs(lim[:, :2]).max(axis=1))
    tol_v = 1e-9 * (1.0 + lim[:, 2])
    tol_a = 1e-9 * (1.0 + lim[:, 3])
    # sampled at <= 1 ms
    ts = np.linspace(0.0, traj.duration_s, max(2, int(math.ceil(traj.duration_s / 1e-3)) + 1))
    P, V, A = traj.sample_many(ts)
    assert np.all(P >= lim[:, 0] - tol_p) and np.all(P <= lim[:, 1] + tol_p)
    assert np.all(np.abs(V) <= lim[:, 2] + tol_v)
    assert np.all(np.abs(A) <= lim[:, 3] + tol_a)
    # and by the pieces' own extrema
    for axis in range(5):
        lo, hi, vmax, amax = piece_extrema(traj.pieces(axis))
        assert lo >= lim[axis, 0] - tol_p[axis] and hi <= lim[axis, 1] + tol_p[axis], (axis, lo, hi)
        assert vmax <= lim[axis, 2] + tol_v[axis] and amax <= lim[axis, 3] + tol_a[axis]


def stop_point(p: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    return np.asarray(p + v * np.abs(v) / (2 * a))


def random_request(
    rng: np.random.Generator, lim: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    lo, hi, vm, am = lim.T
    while True:
        pos = rng.uniform(lo, hi)
        vel0 = rng.uniform(-0.8, 0.8, 5) * vm
        stop = stop_point(pos, vel0, am)
        if np.all((stop >= lo) & (stop <= hi)):
            break
    cur = np.column_stack([pos, vel0, np.zeros(5)])
    while True:
        pose = rng.uniform(lo, hi)
        vel = rng.uniform(-1.0, 1.0, 5) * vm
        vel[3:] = 0.0
        stop = stop_point(pose + vel * 0.02, vel, am)
        if np.all((stop >= lo) & (stop <= hi)):
            break
    return cur, pose, vel, float(rng.uniform(0.2, 0.8))


@pytest.mark.parametrize(
    "limits",
    [None, {"X": {"acc_max": 8.0}, "Y": [0.0, 1.5, 3.0, 12.0], "S": {"vel_max": 6.0, "acc_max": 80.0}}],
)
def test_plan_strike_random_requests(limits: Any) -> None:
    rng = np.random.default_rng(4)
    lim = pingpong.default_limits()
    if limits is not None:
        lim[0, 3] = 8.0
        lim[1] = [0.0, 1.5, 3.0, 12.0]
        lim[3, 2:] = [6.0, 80.0]
    counts = {"ok": 0, "retried": 0, "never": 0}
    for _ in range(400):
        cur, pose, vel, t_hit = random_request(rng, lim)
        try:
            traj = pingpong.plan_strike(cur, pose, vel, t_hit, limits)
            counts["ok"] += 1
        except pingpong.InfeasibleError as e:
            assert isinstance(e, ValueError) and isinstance(e.reason, str) and e.reason
            if e.earliest_t_hit_s is None:
                counts["never"] += 1
                for later in (t_hit + 0.1, t_hit + 1.0):
                    with pytest.raises(pingpong.InfeasibleError):
                        pingpong.plan_strike(cur, pose, vel, later, limits)
                continue
            t_e = e.earliest_t_hit_s
            assert t_e > t_hit and f"{t_e}" in str(e)
            traj = pingpong.plan_strike(cur, pose, vel, t_e, limits)  # the earliest time works
            assert traj.t_hit_s == t_e
            counts["retried"] += 1
        check_trajectory(traj, cur, pose, vel, lim)
    assert all(n >= 10 for n in counts.values()), counts


JERK = np.array([1000.0, 1000.0, 500.0, 2e4, 2e4])


@pytest.mark.parametrize("form", ["array", "mapping"])
def test_plan_strike_with_jerk_limits(form: str) -> None:
    # Jerk-limited on every axis, from states with an acceleration: the jerk stays within
    # jerk_max on every piece, the start acceleration is the current one, the acceleration
    # is continuous, and every time-infeasible request succeeds at its earliest time.
    lim = pingpong.default_limits()
    limits: Any = np.column_stack([lim, JERK])
    if form == "mapping":
        limits = {name: {"jerk_max": float(j)} for name, j in zip(pingpong.plan.AXIS_NAMES, JERK)}
    rng = np.random.default_rng(5)
    counts = {"ok": 0, "retried": 0, "never": 0}
    for _ in range(300):
        cur, pose, vel, t_hit = random_request(rng, lim)
        # an acceleration that settles within vel_max and still stops inside (else Infeasible)
        cur[:, 2] = rng.uniform(-0.3, 0.3, 5) * lim[:, 3]
        try:
            traj = pingpong.plan_strike(cur, pose, vel, t_hit, limits)
            counts["ok"] += 1
        except pingpong.InfeasibleError as e:
            if e.earliest_t_hit_s is None:
                counts["never"] += 1
                continue
            traj = pingpong.plan_strike(cur, pose, vel, e.earliest_t_hit_s, limits)
            assert traj.t_hit_s == e.earliest_t_hit_s
            counts["retried"] += 1
        check_trajectory(traj, cur, pose, vel, lim)
        _, _, a0 = traj.sample(0.0)
        np.testing.assert_allclose(a0, cur[:, 2], atol=1e-9)
        for axis in range(5):
            pieces = traj.pieces(axis)
            assert len(pieces) <= 24
            jerk = 6.0 * pieces[:, 5]
            assert np.all(np.abs(jerk) <= JERK[axis] * (1 + 1e-9)), (axis, jerk)
            # acceleration continuous at the joints
            d = pieces[:, 1]
            a_end = 2.0 * pieces[:, 4] + 6.0 * pieces[:, 5] * d
            np.testing.assert_allclose(a_end[:-1], 2.0 * pieces[1:, 4], atol=1e-6 * lim[axis, 3])
    assert counts["ok"] >= 50 and counts["retried"] >= 10, counts


def test_jerk_inf_is_no_jerk_limit() -> None:
    inf = np.column_stack([pingpong.default_limits(), np.full(5, math.inf)])
    a = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.4)
    for limits in (inf, {"X": {"jerk_max": math.inf}}, {"X": [-0.8, 0.8, 3.5, 20.0, math.inf]}):
        b = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.4, limits)
        for axis in range(5):
            np.testing.assert_array_equal(a.pieces(axis), b.pieces(axis))
    # a full row of 5 and the (5, 5) array give the same jerk-limited plan
    row = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.4, {"X": [-0.8, 0.8, 3.5, 20.0, 800.0]})
    arr = np.column_stack([pingpong.default_limits(), [800.0] + [math.inf] * 4])
    np.testing.assert_array_equal(row.pieces(0), pingpong.plan_strike(REST, POSE, PADDLE_V, 0.4, arr).pieces(0))
    assert np.any(row.pieces(0)[:, 5] != 0.0)  # cubic pieces: jerk-limited
    # a jerk limit makes the rest-to-rest move longer: the earliest time grows
    pose = [0.5, 0.3, 0.3, 0.0, 0.0]
    with pytest.raises(pingpong.InfeasibleError) as plain:
        pingpong.plan_strike(REST, pose, [0.0, 0.0, 0.0], 0.1)
    with pytest.raises(pingpong.InfeasibleError) as jerky:
        pingpong.plan_strike(REST, pose, [0.0, 0.0, 0.0], 0.1, {"X": {"jerk_max": 500.0}})
    t_jerky, t_plain = jerky.value.earliest_t_hit_s, plain.value.earliest_t_hit_s
    assert t_jerky is not None and t_plain is not None and t_jerky > t_plain


def test_infeasible_error_examples() -> None:
    # X from rest at 0 to rest at 0.5 m: at least 2*sqrt(0.5/20) s (peak 3.2 m/s < vel_max)
    with pytest.raises(pingpong.InfeasibleError) as info:
        pingpong.plan_strike(REST, [0.5, 0.3, 0.3, 0.0, 0.0], [0.0, 0.0, 0.0], 0.1)
    e = info.value
    assert e.earliest_t_hit_s is not None
    assert e.earliest_t_hit_s == pytest.approx(2 * math.sqrt(0.5 / 20.0), rel=1e-9)
    assert e.reason is not None and e.reason.startswith("X")
    traj = pingpong.plan_strike(REST, [0.5, 0.3, 0.3, 0.0, 0.0], [0.0, 0.0, 0.0], e.earliest_t_hit_s)
    np.testing.assert_allclose(traj.sample(traj.t_hit_s)[0][0], 0.5, atol=1e-9)
    # no time helps: the pose is outside the travel, the speed beyond vel_max
    with pytest.raises(pingpong.InfeasibleError, match="outside the travel") as info:
        pingpong.plan_strike(REST, [0.0, 0.3, 0.5, 0.0, 0.0], [0.0, 0.0, 0.0], 0.5)
    assert info.value.earliest_t_hit_s is None
    with pytest.raises(pingpong.InfeasibleError, match="vel_max"):
        pingpong.plan_strike(REST, POSE, [4.0, 0.0, 0.0], 0.5)
    # a plain InfeasibleError has the attributes too
    assert pingpong.InfeasibleError("x").earliest_t_hit_s is None
    assert issubclass(pingpong.InfeasibleError, ValueError)


# ------------------------------------------------------------ strike planner: bad input


def valid_args() -> dict[str, Any]:
    return dict(current_state=REST.copy(), strike_pose=list(POSE), paddle_velocity=list(PADDLE_V), t_hit_s=0.3)


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(["current_state", "strike_pose", "paddle_velocity"]),
    st.integers(min_value=0, max_value=14),
    st.sampled_from([math.nan, math.inf, -math.inf]),
)
def test_strike_non_finite_raises_value_error(which: str, index: int, bad: float) -> None:
    kw = valid_args()
    arr = np.array(kw[which], dtype=np.float64)
    arr.flat[index % arr.size] = bad
    kw[which] = arr
    with pytest.raises(ValueError) as info:
        pingpong.plan_strike(**kw)
    assert not isinstance(info.value, pingpong.InfeasibleError)


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(["current_state", "strike_pose", "paddle_velocity", "limits", "home"]),
    st.lists(st.integers(min_value=0, max_value=7), min_size=0, max_size=3),
)
def test_strike_wrong_shapes_raise_value_error(which: str, shape: list[int]) -> None:
    ok_shapes: dict[str, list[tuple[int, ...]]] = {
        "current_state": [(5, 2), (5, 3)],
        "strike_pose": [(5,)],
        "paddle_velocity": [(3,), (5,)],
        "limits": [(5, 4), (5, 5)],
        "home": [(5,)],
    }
    if tuple(shape) in ok_shapes[which]:
        return
    kw = valid_args()
    kw[which] = np.full(shape, 0.1)
    with pytest.raises(ValueError):
        pingpong.plan_strike(**kw)


@settings(max_examples=100, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(0.0), st.just(-1.0), st.just(61.0)))
def test_strike_bad_times_raise_value_error(t: float) -> None:
    if math.isfinite(t) and 0.0 < t <= 60.0:
        return
    with pytest.raises(ValueError):
        pingpong.plan_strike(REST, POSE, PADDLE_V, t)


@pytest.mark.parametrize(
    "kw",
    [
        dict(current_state="abc"),
        dict(current_state=np.full((5, 3), "a")),
        dict(strike_pose=[None] * 5),
        dict(paddle_velocity=np.array([1j, 0, 0])),
        dict(t_hit_s="0.3"),
        dict(t_hit_s=None),
        dict(limits="limits"),
        dict(limits={"X": {"acc_max": "fast"}}),
        dict(limits={"X": {"jerk_max": "fast"}}),
        dict(limits={"X": {"jerk_max": True}}),
    ],
)
def test_strike_bad_types_raise_type_error(kw: dict[str, Any]) -> None:
    args = valid_args()
    args.update(kw)
    with pytest.raises(TypeError):
        pingpong.plan_strike(**args)


@pytest.mark.parametrize(
    "kw",
    [
        dict(current_state=[]),
        dict(current_state=[[0.0, 0.0]] * 4 + [[0.0]]),  # ragged
        dict(strike_pose=[]),
        dict(limits=np.empty((0, 4))),
        dict(limits={"W": {"acc_max": 1.0}}),
        dict(limits={"X": {"jerk_max": 0.0}}),
        dict(limits={"X": {"jerk_max": -1.0}}),
        dict(limits={"X": {"jerk_max": math.nan}}),
        dict(limits={"X": {"jerk_max": -math.inf}}),
        dict(limits=np.column_stack([pingpong.default_limits(), [1e3, 0.0, 1e3, 1e3, 1e3]])),
        dict(limits=np.column_stack([pingpong.default_limits(), [math.nan] * 5])),
        dict(limits={"X": [-0.8, 0.8, 3.5, 20.0, -5.0]}),
        dict(current_state=np.column_stack([REST[:, 0], np.zeros(5), [25.0, 0, 0, 0, 0]]), limits={"X": {"jerk_max": 1e3}}),  # |acc| > acc_max
        dict(limits={"X": [0.8, -0.8, 3.5, 20.0]}),  # min > max
        dict(limits={"Z": {"acc_max": 0.0}}),
        dict(limits={"Z": {"vel_max": -1.0}}),
        dict(limits={"Z": {"acc_max": math.nan}}),
        dict(current_state=np.column_stack([REST[:, 0] + [0, 0, 0.5, 0, 0], np.zeros((5, 2))])),  # Z outside
        dict(current_state=np.column_stack([REST[:, 0], [5.0, 0, 0, 0, 0], np.zeros(5)])),  # X too fast
    ],
)
def test_strike_bad_values_raise_value_error(kw: dict[str, Any]) -> None:
    args = valid_args()
    args.update(kw)
    with pytest.raises(ValueError):
        pingpong.plan_strike(**args)


def test_strike_extension_checks_again() -> None:
    pose, vel = list(POSE), [*PADDLE_V, 0.0, 0.0]
    with pytest.raises(ValueError):
        _core.plan_strike(np.full((5, 3), math.nan), pose, vel, 0.3)
    with pytest.raises(ValueError):
        _core.plan_strike(np.zeros((4, 3)), pose, vel, 0.3)
    with pytest.raises(ValueError):
        _core.plan_strike(REST, pose, vel, math.nan)
    with pytest.raises(ValueError):
        _core.plan_strike(REST, pose, vel, 0.3, np.zeros((5, 4)))
    with pytest.raises(ValueError):
        _core.plan_strike(REST, pose, vel, 0.3, np.zeros((5, 3)))
    traj = _core.plan_strike(REST, pose, vel, 0.3)
    with pytest.raises(ValueError):
        traj.sample(math.nan)
    with pytest.raises(ValueError):
        traj.sample_many(np.array([0.1, math.inf]))
    with pytest.raises(ValueError):
        traj.sample_many(np.array([], dtype=np.float64))
    with pytest.raises(ValueError):
        traj.pieces(5)


def test_trajectory_bad_samples() -> None:
    traj = pingpong.plan_strike(REST, POSE, PADDLE_V, 0.3)
    for bad in ([], [math.nan], [[0.1, 0.2]], "0.1"):
        with pytest.raises((ValueError, TypeError)):
            traj.sample_many(bad)
    with pytest.raises(ValueError):
        traj.sample(math.inf)
    with pytest.raises(TypeError):
        traj.sample("0.1")  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        traj.pieces("Q")
    with pytest.raises(ValueError):
        traj.pieces(-1)
    with pytest.raises(TypeError):
        traj.pieces(1.0)  # type: ignore[arg-type]
    assert AXIS_NAMES == ("X", "Y", "Z", "S", "P")

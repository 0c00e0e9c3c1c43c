"""Strike: fuzzy decision, outgoing velocity, racket, strategies — closed forms, Rust values,
and bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pingpong
from pingpong.strike import STAGE1_CRITERIA, InfeasibleError, StrikeOptions

#: A rally-like ball just after the opponent's hit (frame T): bounces at Y_M 0.77 and rises
#: through the travel box (the Rust unit tests use the same ball).
RALLY = ([0.1, 1.3, 0.3], [-0.2, -4.0, 2.0], [-30.0, 4.0, 8.0])

# ----------------------------------------------------------------------------- fuzzy_decide


def test_fuzzy_decide_hand_worked() -> None:
    f = [[1.0, 2.0, 3.0], [3.0, 1.0, 2.0]]
    # delta1 = [0, 1/2, 1], delta2 = [1, 0, 1/2]; equal weights: d = [1, 1/2, sqrt(5)/2].
    i, d = pingpong.fuzzy_decide(f, [1.0, 1.0])
    assert i == 1
    np.testing.assert_allclose(d, [1.0, 0.5, math.sqrt(1.25)], rtol=1e-12)
    # weights (3, 1): mean 2, d = 1/2 sqrt((3 delta1)^2 + delta2^2).
    i, d = pingpong.fuzzy_decide(f, [3.0, 1.0])
    assert i == 0
    np.testing.assert_allclose(d, [0.5, 0.75, 0.5 * math.sqrt(9.25)], rtol=1e-12)
    assert d.dtype == np.float64 and d.shape == (3,)


def test_fuzzy_decide_constant_rows_and_ties() -> None:
    i, d = pingpong.fuzzy_decide([[4.0, 1.0, 2.0], [7.0, 7.0, 7.0]], [1.0, 5.0])
    assert i == 1
    np.testing.assert_allclose(d, [1.0 / 3.0, 0.0, 1.0 / 9.0], atol=1e-15)
    i, d = pingpong.fuzzy_decide(np.full((3, 4), 2.0), [1.0, 2.0, 3.0])
    assert i == 0 and np.all(d == 0.0)


@given(
    st.integers(1, 6).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.integers(1, 8),
        )
    ),
    st.data(),
)
@settings(max_examples=60, deadline=None)
def test_fuzzy_decide_is_the_argmin_of_its_distances(nm: tuple[int, int], data: st.DataObject) -> None:
    n, m = nm
    finite = st.floats(-1e6, 1e6, allow_nan=False)
    f = np.array(data.draw(st.lists(st.lists(finite, min_size=m, max_size=m), min_size=n, max_size=n)))
    w = np.array(data.draw(st.lists(st.floats(0.0, 10.0), min_size=n, max_size=n)))
    if not np.any(w > 0.0):
        w[0] = 1.0
    i, d = pingpong.fuzzy_decide(f, w)
    assert 0 <= i < m
    assert np.all(np.isfinite(d)) and np.all(d >= 0.0)
    assert d[i] == d.min() and i == int(np.argmin(d))


@pytest.mark.parametrize(
    ("criteria", "weights"),
    [
        (np.zeros((0, 3)), []),
        (np.zeros((2, 0)), [1.0, 1.0]),
        ([[1.0, np.nan]], [1.0]),
        ([[1.0, np.inf]], [1.0]),
        ([[1.0, 2.0]], [1.0, 1.0]),
        ([[1.0, 2.0]], [-1.0]),
        ([[1.0, 2.0]], [0.0]),
        ([[1.0, 2.0]], [np.nan]),
        ([1.0, 2.0], [1.0]),
        ([[1.0, 2.0], [3.0]], [1.0, 1.0]),
    ],
)
def test_fuzzy_decide_bad_values(criteria: object, weights: object) -> None:
    with pytest.raises(ValueError):
        pingpong.fuzzy_decide(criteria, weights)


@given(st.integers(0, 5), st.integers(0, 5), st.sampled_from([np.nan, np.inf, -np.inf]))
def test_fuzzy_decide_rejects_any_non_finite(i: int, j: int, bad: float) -> None:
    f = np.ones((6, 6))
    f[i, j] = bad
    with pytest.raises(ValueError, match="NaN or infinite"):
        pingpong.fuzzy_decide(f, np.ones(6))


@pytest.mark.parametrize(("criteria", "weights"), [("abc", [1.0]), ([["a", "b"]], [1.0]), ([[1.0]], "x")])
def test_fuzzy_decide_bad_types(criteria: object, weights: object) -> None:
    with pytest.raises(TypeError):
        pingpong.fuzzy_decide(criteria, weights)


# ------------------------------------------------------------------------ outgoing_velocity


@pytest.mark.parametrize("method", ["paper", "exact"])
def test_outgoing_velocity_drag_free_closed_form(method: str) -> None:
    h, land, v = np.array([0.1, -1.1, 0.25]), np.array([-0.3, 0.8]), 4.0
    out, tf = pingpong.outgoing_velocity(h, land, v, method=method, drag=0.0)  # type: ignore[arg-type]
    d_xy = land - h[:2]
    t = float(np.linalg.norm(d_xy)) / v
    dz = 0.02 - h[2]
    want = np.array([*(d_xy / t), (dz + 0.5 * 9.81 * t * t) / t])
    np.testing.assert_allclose(out, want, atol=2e-5)
    assert math.isclose(tf, t, rel_tol=1e-5)


def test_outgoing_velocity_rust_values_and_the_landing_point_z() -> None:
    h = [0.1, -1.1, 0.25]
    paper, tf_p = pingpong.outgoing_velocity(h, [0.0, 0.9], 5.0)
    np.testing.assert_allclose(paper, [-0.314115, 6.28229996, 0.81867492], atol=1e-7)
    assert math.isclose(tf_p, 0.3547337823633103, rel_tol=1e-9)
    exact, tf_e = pingpong.outgoing_velocity(h, [0.0, 0.9, 0.02], 5.0, method="exact", net_y=0.0)
    np.testing.assert_allclose(exact, [-0.32837928, 6.56758561, 1.04785883], atol=1e-6)
    assert math.isclose(tf_e, 0.3497409289303752, rel_tol=1e-6)
    # The paper's model under-estimates drag: the exact answer is faster.
    assert np.linalg.norm(exact) > np.linalg.norm(paper)


def test_outgoing_velocity_net_in_the_way_is_infeasible() -> None:
    with pytest.raises(InfeasibleError) as e:
        pingpong.outgoing_velocity([0.0, -0.3, 0.05], [0.0, 0.3], 9.0, method="exact", net_y=0.0)
    assert e.value.reason == "net in the way"
    # Without the net (frame-agnostic) the same request is solved.
    out, _ = pingpong.outgoing_velocity([0.0, -0.3, 0.05], [0.0, 0.3], 9.0, method="exact")
    assert out[1] > 0.0


@pytest.mark.parametrize(
    "bad",
    [
        dict(hit_point=[0.0, -1.0]),
        dict(hit_point=[np.nan, -1.0, 0.3]),
        dict(hit_point=[0.0, -1.0, 0.01]),
        dict(land_point=[0.0]),
        dict(land_point=[0.0, 0.9, 0.5]),
        dict(land_point=[0.0, np.inf]),
        dict(land_speed_xy=0.0),
        dict(land_speed_xy=-3.0),
        dict(land_speed_xy=float("nan")),
        dict(method="magic"),
        dict(drag=-0.1),
        dict(gravity=0.0),
        dict(ball_radius=-0.02),
        dict(net_y=-2.0),
        dict(land_point=[0.1, -1.1]),
    ],
)
def test_outgoing_velocity_bad_values(bad: dict[str, object]) -> None:
    kw: dict[str, object] = dict(hit_point=[0.1, -1.1, 0.25], land_point=[0.0, 0.9], land_speed_xy=5.0, net_y=0.0)
    kw.update(bad)
    with pytest.raises(ValueError):
        pingpong.outgoing_velocity(**kw)  # type: ignore[arg-type]


@given(
    st.sampled_from(["hit_point", "land_point", "land_speed_xy", "drag", "gravity"]),
    st.sampled_from([np.nan, np.inf, -np.inf, -1.0, 0.0]),
)
def test_outgoing_velocity_rejects_bad_numbers(key: str, bad: float) -> None:
    kw: dict[str, object] = dict(hit_point=[0.1, -1.1, 0.25], land_point=[0.0, 0.9], land_speed_xy=5.0)
    if key in ("hit_point", "land_point"):
        if np.isfinite(bad):
            return  # any finite coordinate is a point (frame-agnostic)
        v = list(kw[key])  # type: ignore[call-overload]
        v[0] = bad
        kw[key] = v
    elif key == "drag" and bad == 0.0:
        return  # no drag is valid
    else:
        kw[key] = bad
    with pytest.raises(ValueError):
        pingpong.outgoing_velocity(**kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [dict(hit_point="abc"), dict(land_speed_xy="5"), dict(drag=[0.1])])
def test_outgoing_velocity_bad_types(bad: dict[str, object]) -> None:
    kw: dict[str, object] = dict(hit_point=[0.1, -1.1, 0.25], land_point=[0.0, 0.9], land_speed_xy=5.0)
    kw.update(bad)
    with pytest.raises(TypeError):
        pingpong.outgoing_velocity(**kw)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ racket_for


def _mirror(v_in: np.ndarray, n: np.ndarray, v: np.ndarray, e: float) -> np.ndarray:
    return v_in + (1.0 + e) * n * float(n @ (v - v_in))


def test_racket_for_closed_form() -> None:
    # Head-on: N = +Y, sigma = (N.O + e N.I) / (1 + e).
    r = pingpong.racket_for([0.0, -3.0, 1.0], [0.0, 5.0, 1.0], 0.78)
    np.testing.assert_allclose(r.normal, [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(r.velocity, [0.0, (5.0 - 0.78 * 3.0) / 1.78, 0.0], atol=1e-12)
    assert r.yaw_rad == 0.0 and r.pitch_rad == 0.0
    # Lateral: N = (O - I)/|O - I| = (1, 6, 0)/sqrt(37); S = atan2(-N_x, N_y).
    v_in, v_out = np.array([0.0, -3.0, 0.0]), np.array([1.0, 3.0, 0.0])
    r = pingpong.racket_for(v_in, v_out)
    n = np.array([1.0, 6.0, 0.0]) / math.sqrt(37.0)
    np.testing.assert_allclose(r.normal, n, atol=1e-12)
    assert math.isclose(r.yaw_rad, math.atan2(-1.0, 6.0), rel_tol=1e-12)
    np.testing.assert_allclose(_mirror(v_in, r.normal, r.velocity, 0.78), v_out, atol=1e-12)
    assert isinstance(r, pingpong.RacketState) and r.normal.dtype == np.float64


@given(
    st.lists(st.floats(-8.0, 8.0), min_size=3, max_size=3),
    st.lists(st.floats(-8.0, 8.0), min_size=3, max_size=3),
    st.floats(0.3, 1.0),
)
@settings(max_examples=80, deadline=None)
def test_racket_for_round_trips_through_the_mirror_law(a: list[float], b: list[float], e: float) -> None:
    v_in, v_out = np.array(a), np.array(b)
    try:
        r = pingpong.racket_for(v_in, v_out, e, check_limits=False)
    except InfeasibleError:
        return  # no hit produces it (no change, or the ball would not meet the face)
    np.testing.assert_allclose(_mirror(v_in, r.normal, r.velocity, e), v_out, atol=1e-9)
    assert math.isclose(float(np.linalg.norm(r.normal)), 1.0, rel_tol=1e-12)


def test_racket_for_y_stroke_and_limits() -> None:
    r = pingpong.racket_for([0.2, -3.0, 1.0], [-0.3, 5.0, 1.2], motion="y")
    assert r.velocity[0] == 0.0 and r.velocity[2] == 0.0 and r.velocity[1] > 0.0
    with pytest.raises(InfeasibleError) as e:
        pingpong.racket_for([0.0, -3.0, 0.0], [8.0, 0.0, 0.0])
    assert e.value.reason == "paddle yaw beyond its joint limit"
    r = pingpong.racket_for([0.0, -3.0, 0.0], [8.0, 0.0, 0.0], check_limits=False)
    assert r.yaw_rad < -math.radians(60.0)
    with pytest.raises(InfeasibleError):
        pingpong.racket_for([0.0, -3.0, 0.0], [0.0, -3.0, 0.0])


@pytest.mark.parametrize(
    "bad",
    [
        dict(v_in=[0.0, -3.0]),
        dict(v_out=[np.nan, 1.0, 0.0]),
        dict(restitution=0.0),
        dict(restitution=1.5),
        dict(grip=1.0),
        dict(grip=-0.1),
        dict(motion="z"),
    ],
)
def test_racket_for_bad_values(bad: dict[str, object]) -> None:
    kw: dict[str, object] = dict(v_in=[0.0, -3.0, 1.0], v_out=[0.0, 5.0, 1.0])
    kw.update(bad)
    with pytest.raises(ValueError):
        pingpong.racket_for(**kw)  # type: ignore[arg-type]


def test_racket_for_bad_types() -> None:
    with pytest.raises(TypeError):
        pingpong.racket_for("abc", [0.0, 5.0, 1.0])
    with pytest.raises(TypeError):
        pingpong.racket_for([0.0, -3.0, 1.0], [0.0, 5.0, 1.0], check_limits=1)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- select_strike


def test_fixed_height_is_the_first_rising_crossing() -> None:
    s = pingpong.select_strike(*RALLY, "fixed-height")
    p = s.strike
    assert s.strategy == "fixed-height" and p.source == "crossing" and p.index == -1
    assert math.isclose(p.position[2], 0.22, abs_tol=1e-12)
    assert p.ball_velocity[2] > 0.0
    # Rust-computed values (crates/core, f64, default options: 20 ms rollout steps, exact
    # solver at 25 ms to 0.5 mm). Finer rollout steps move them by ~1e-8 s, ~1e-7 m.
    assert math.isclose(p.t_s, 0.6405644334589196, rel_tol=1e-9)
    np.testing.assert_allclose(p.position, [0.03289730792041166, -0.8352965663840274, 0.22], atol=1e-9)
    np.testing.assert_allclose(p.outgoing_velocity, [-0.12018725, 6.33974418, 0.84881133], atol=1e-6)
    # Frame M = T shifted by (0, -1.37, 0).
    np.testing.assert_allclose(p.position_robot, p.position + [0.0, 1.37, 0.0], atol=1e-12)
    assert p.time_left_s == p.t_s
    # Nothing among the candidates before it is above the plane.
    before = s.tables.candidate_t_s < p.t_s
    assert np.all(s.tables.candidate_positions[before, 2] < 0.22)


def test_virtual_plane_crossing() -> None:
    s = pingpong.select_strike(*RALLY, "virtual-plane", StrikeOptions(y_m=0.45))
    assert math.isclose(s.strike.position_robot[1], 0.45, abs_tol=1e-9)
    assert math.isclose(s.strike.t_s, 0.675230931655677, rel_tol=1e-8)


def test_fuzzy_stage1_agrees_with_fuzzy_decide() -> None:
    s = pingpong.select_strike(*RALLY)
    t = s.tables
    assert s.strategy == "fuzzy" and s.strike.source == "stage2"
    m = t.candidate_t_s.shape[0]
    assert t.criteria.shape == (len(STAGE1_CRITERIA), m)
    assert t.candidate_positions.shape == (m, 3) and t.feasible.shape == (m,)
    assert all((r is None) == f for r, f in zip(t.reasons, t.feasible))
    # Stage 1 = Su eqs 3-7 on the feasible candidates with eq 10's weights a_i = 1/range_i
    # of the default region, the one derived for this gantry (docs/strike.md, "The derived
    # region"): X_M -0.217..0.359, Y_M 0.181..0.417, Z 0.233..0.325 m, V -0.42..0.66,
    # -3.54..-2.68, 0.88..1.90 m/s.
    lo = np.array([-0.217, 0.181, 0.233, -0.42, -3.54, 0.88])
    hi = np.array([0.359, 0.417, 0.325, 0.66, -2.68, 1.90])
    ranges = hi - lo
    idx = np.flatnonzero(t.feasible)
    i, d = pingpong.fuzzy_decide(t.criteria[:, idx], 1.0 / ranges)
    assert t.stage1_best == idx[i]
    np.testing.assert_allclose(t.distances[idx], d, rtol=1e-12)
    assert np.all(np.isnan(np.delete(t.distances, idx)))
    # Stage 2 on [p_{j-1}, p_{j+1}]: five points, (F1, F2, F3) each.
    j = t.stage1_best
    assert j is not None
    n = t.stage2_t_s.shape[0]
    assert n == 5 and t.stage2_criteria.shape == (3, n)
    assert math.isclose(t.stage2_along_m[0], t.candidate_along_m[j - 1], abs_tol=1e-12)
    assert math.isclose(t.stage2_along_m[-1], t.candidate_along_m[j + 1], abs_tol=1e-12)
    k = s.strike.index
    assert t.stage2_distances[k] == np.nanmin(t.stage2_distances)
    # The paddle produces the desired return (mirror law, e = 0.78).
    pad = s.strike.paddle
    out = _mirror(s.strike.ball_velocity, pad.normal, pad.velocity, 0.78)
    np.testing.assert_allclose(out, s.strike.outgoing_velocity, atol=1e-9)


def test_the_stage2_reading_and_the_penalty_are_selectable() -> None:
    side = StrikeOptions(land_point=(-0.6, 1.1), land_speed_xy=4.0)
    m = pingpong.select_strike(*RALLY, options=side)
    p = pingpong.select_strike(*RALLY, options=dataclasses.replace(side, reading="paper"))
    assert m.tables.stage1_best == p.tables.stage1_best
    # Same points, different F2/F3 (F1 does not depend on the reading).
    np.testing.assert_allclose(m.tables.stage2_criteria[0], p.tables.stage2_criteria[0])
    assert not np.allclose(m.tables.stage2_criteria[1:], p.tables.stage2_criteria[1:])
    printed = pingpong.select_strike(*RALLY, options=StrikeOptions(penalty="printed"))
    outside = printed.tables.criteria > 0.0
    assert np.all(printed.tables.criteria[outside] >= 1.0)


def test_post_bounce_state_and_the_paper_method() -> None:
    a = pingpong.select_strike(*RALLY, options=StrikeOptions(reach="bound"))
    paper = pingpong.select_strike(*RALLY, options=StrikeOptions(outgoing="paper"))
    assert paper.strike.outgoing_method == "paper"
    # From a state after the bounce (the 3rd candidate), the bounce is found behind it.
    t = a.tables
    c = 2
    b = pingpong.evaluate_strike(
        t.candidate_positions[c],
        t.candidate_velocities[c],
        [0.0, 0.0, 0.0],
        "fixed-height",
        StrikeOptions(t_now=float(t.candidate_t_s[c]), bounce="behind"),
    )
    # (Without the spin the path differs a little; the bounce is the same within 1 ms.)
    assert math.isclose(b.tables.bounce_t_s, t.bounce_t_s, abs_tol=1e-3)
    np.testing.assert_allclose(b.tables.bounce_point, t.bounce_point, atol=5e-3)
    # A few ms before the plane, from home: the paddle cannot get there.
    assert b.strike is None
    assert b.reason == "infeasible: the paddle cannot reach the strike point in time"


def test_infeasible_requests() -> None:
    with pytest.raises(InfeasibleError) as e:
        pingpong.select_strike([0.0, 1.0, 0.08], [0.0, -5.0, 0.0], [0.0, 0.0, 0.0])
    assert e.value.reason == "the ball hits the net before bouncing on the robot's half"
    with pytest.raises(InfeasibleError) as e:
        pingpong.select_strike(*RALLY, "fixed-height", StrikeOptions(z_m=0.45))
    assert e.value.reason == "the ball does not rise to the strike height"
    ev = pingpong.evaluate_strike(*RALLY, "fixed-height", StrikeOptions(z_m=0.45))
    assert ev.strike is None and ev.reason == "infeasible: the ball does not rise to the strike height"
    assert ev.tables.candidate_t_s.shape[0] == 12
    # A robot far away with its Y axis crawling: nothing reachable in time.
    limits = np.array(pingpong.default_limits())
    limits[1, 2] = 0.05
    ev = pingpong.evaluate_strike(*RALLY, options=StrikeOptions(pose=[0.0, 1.5, 0.3, 0.0, 0.0], limits=limits))
    assert ev.strike is None and ev.reason is not None
    assert not ev.tables.feasible.any()


_GOOD: dict[str, object] = dict(position=RALLY[0], velocity=RALLY[1], spin=RALLY[2])
_BALL = ("position", "velocity", "spin", "strategy")


def _select(kw: dict[str, object]) -> pingpong.StrikeSelection:
    """``select_strike`` with the ball's keys of ``kw`` as arguments and the others as the
    :class:`StrikeOptions` (a bad value raises in either)."""
    ball = {k: v for k, v in kw.items() if k in _BALL}
    options = {k: v for k, v in kw.items() if k not in _BALL}
    return pingpong.select_strike(**ball, options=StrikeOptions(**options))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "bad",
    [
        dict(position=[0.0, 1.0]),
        dict(position=[np.nan, 1.3, 0.3]),
        dict(velocity=[0.0, np.inf, 0.0]),
        dict(strategy="random"),
        dict(land_point=(0.0, -0.5)),
        dict(land_point=(0.0, 0.0)),
        dict(land_point=(0.0, 2.0)),
        dict(land_point=(2.0, 0.5)),
        dict(land_point=(0.0,)),
        dict(land_speed_xy=0.0),
        dict(land_speed_xy=-5.0),
        dict(restitution=0.0),
        dict(restitution=1.2),
        dict(stage2_points=0),
        dict(stage2_points=17),
        dict(candidate_count=0),
        dict(candidate_spacing_m=0.0),
        dict(candidate_first_m=-0.1),
        dict(z_m=0.01),
        dict(y_m=float("nan")),
        dict(t_now=float("inf")),
        dict(reading="both"),
        dict(penalty="step"),
        dict(outgoing="guess"),
        dict(reach="hope"),
        dict(bounce="sideways"),
        dict(pose=[0.0, 0.3, 0.3]),
        dict(pose=[5.0, 0.3, 0.3, 0.0, 0.0]),
        dict(limits=np.zeros((5, 3))),
        dict(limits=np.zeros((5, 4))),
    ],
)
def test_select_strike_bad_values(bad: dict[str, object]) -> None:
    kw = dict(_GOOD)
    kw.update(bad)
    with pytest.raises(ValueError) as e:
        _select(kw)
    assert not isinstance(e.value, InfeasibleError)


@given(
    st.sampled_from(["position", "velocity", "spin", "land_speed_xy", "t_now", "z_m", "restitution"]),
    st.sampled_from([np.nan, np.inf, -np.inf]),
)
@settings(max_examples=30, deadline=None)
def test_select_strike_rejects_non_finite(key: str, bad: float) -> None:
    kw = dict(_GOOD)
    if key in ("position", "velocity", "spin"):
        v = list(kw[key])  # type: ignore[call-overload]
        v[1] = bad
        kw[key] = v
    else:
        kw[key] = bad
    with pytest.raises(ValueError):
        _select(kw)


def test_strike_options_are_checked_once_and_plain() -> None:
    # numpy values are accepted and stored as plain floats, ints and tuples.
    n = np.int64(3)
    o = StrikeOptions(land_point=np.array([0.1, 1.0]), stage2_points=n, pose=np.array([0.0, 0.3, 0.3, 0.0, 0.0]))  # type: ignore[arg-type]
    assert o.land_point == (0.1, 1.0) and type(o.stage2_points) is int
    assert o.pose == (0.0, 0.3, 0.3, 0.0, 0.0)
    assert o == StrikeOptions(land_point=[0.1, 1.0], stage2_points=3, pose=[0.0, 0.3, 0.3, 0.0, 0.0])
    lim = StrikeOptions(limits=pingpong.default_limits()).limits
    assert isinstance(lim, tuple) and np.array_equal(np.asarray(lim), np.asarray(pingpong.default_limits()))
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.z_m = 0.3  # type: ignore[misc]
    with pytest.raises(TypeError):
        pingpong.select_strike(*RALLY, options={"z_m": 0.3})  # type: ignore[arg-type]
    # The same options give the same strike as the defaults spelt out.
    a = pingpong.select_strike(*RALLY, "fixed-height")
    b = pingpong.select_strike(*RALLY, "fixed-height", StrikeOptions(z_m=0.22, land_point=(0.0, 0.9), limits=pingpong.default_limits()))
    assert a.strike.t_s == b.strike.t_s
    np.testing.assert_array_equal(a.strike.position, b.strike.position)


@pytest.mark.parametrize(
    "bad",
    [
        dict(position="abc"),
        dict(strategy=3),
        dict(land_speed_xy="5"),
        dict(stage2_points=2.5),
        dict(stage2_points=True),
        dict(reading=None),
    ],
)
def test_select_strike_bad_types(bad: dict[str, object]) -> None:
    kw = dict(_GOOD)
    kw.update(bad)
    with pytest.raises(TypeError):
        _select(kw)


@given(
    st.floats(-0.5, 0.5),
    st.floats(0.9, 1.4),
    st.floats(-0.6, 0.6),
    st.floats(-6.0, -3.5),
    st.floats(0.5, 2.5),
    st.sampled_from(["fuzzy", "fixed-height", "virtual-plane"]),
)
@settings(max_examples=40, deadline=None)
def test_select_strike_never_returns_nan(x: float, y: float, vx: float, vy: float, vz: float, strategy: str) -> None:
    try:
        e = pingpong.evaluate_strike([x, y, 0.3], [vx, vy, vz], [0.0, 0.0, 0.0], strategy)  # type: ignore[arg-type]
    except InfeasibleError:
        return
    assert np.all(np.isfinite(e.tables.criteria))
    if e.strike is not None:
        s = e.strike
        for a in (s.position, s.ball_velocity, s.outgoing_velocity, s.paddle.normal, s.paddle.velocity):
            assert np.all(np.isfinite(a))
        assert s.time_left_s > 0.0 and s.min_time_s <= s.time_left_s


def test_select_strike_refuses_a_time_or_a_ball_out_of_range() -> None:
    """Issue 15: t_now = 1e15 s quietly picked another strike; now it is refused, as is a ball
    1e300 m away."""
    from pingpong.strike import StrikeOptions, select_strike

    ball = ([0.1, 1.2, 0.4], [-0.3, -5.0, 0.8], [-20.0, 0.0, 5.0])
    with pytest.raises(ValueError, match="t_now must be in"):
        select_strike(*ball, options=StrikeOptions(t_now=1e15))
    with pytest.raises(ValueError, match="outside the arena"):
        select_strike([1e300, 1.2, 0.4], ball[1], ball[2])


def test_the_core_names_the_choices_of_an_unknown_name() -> None:
    # The extension checks its names too (the wrappers check them first).
    from pingpong import _core

    with pytest.raises(ValueError, match='motion must be "normal" or "y", got "sideways"'):
        _core.racket_for((0.0, -3.0, 1.0), (0.0, 5.0, 1.0), 0.78, 0.0, "sideways", False)
    with pytest.raises(ValueError, match='direction must be "rising", "falling" or "either", got "up"'):
        _core.Predictor().predict_crossing("z", 0.2, "up")

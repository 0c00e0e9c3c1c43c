"""simulate_ball: values against closed forms and the model, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pingpong
from pingpong.ball import BALL_COLUMNS


def test_shape_columns_and_start() -> None:
    out = pingpong.simulate_ball([0.0, 1.2, 0.3], [0.1, -5.0, 1.0], [0.0, 0.0, 0.0], 2.0)
    assert out.dtype == np.float64
    assert out.shape[1] == len(BALL_COLUMNS) == 10
    np.testing.assert_allclose(out[0, 1:7], [0.0, 1.2, 0.3, 0.1, -5.0, 1.0])
    assert out[0, 0] == 0.0
    np.testing.assert_allclose(np.diff(out[:, 0]), 0.001, rtol=1e-9, atol=1e-12)


def test_ends_at_the_floor_after_bouncing() -> None:
    out = pingpong.simulate_ball([0.0, 1.2, 0.4], [0.0, -4.5, 1.5], [0.0, 0.0, 0.0], 5.0)
    t_end = out[-1, 0]
    assert t_end < 5.0, "a ball to -y leaves the table and reaches the floor"
    assert out[-1, 3] <= -0.76 + 0.02 + 0.05
    vz = out[:, 6]
    # at least one bounce: vz jumps from negative to positive near z = r
    jumps = np.nonzero((vz[:-1] < 0) & (vz[1:] > 0))[0]
    assert len(jumps) >= 1
    assert np.all(np.abs(out[jumps, 3] - 0.02) < 0.01)


def test_drag_decelerates_against_vacuum() -> None:
    out = pingpong.simulate_ball([0.0, 1.0, 1.0], [0.0, -6.0, 0.0], [0.0, 0.0, 0.0], 0.1)
    # with no drag y(0.1) = 1.0 - 0.6; drag makes it travel less far
    assert out[-1, 2] > 0.4
    # free fall part: z close to 1 - g t^2 / 2 (drag is along -v, mostly horizontal)
    assert math.isclose(out[-1, 3], 1.0 - 0.5 * 9.81 * 0.01, abs_tol=5e-3)


def test_backspin_lifts() -> None:
    # ball to -y with backspin: omega along -x ... (w x v)_z = w_x v_y - w_y v_x
    args = ([0.0, 1.0, 1.0], [0.0, -6.0, 0.0])
    plain = pingpong.simulate_ball(*args, [0.0, 0.0, 0.0], 0.2)
    lifted = pingpong.simulate_ball(*args, [-100.0, 0.0, 0.0], 0.2)
    assert lifted[-1, 3] > plain[-1, 3] + 0.01


@pytest.mark.parametrize(
    "bad",
    [
        dict(position=[0.0, 0.0]),
        dict(position=[[0.0, 0.0, 0.3]]),
        dict(position=[np.nan, 0.0, 0.3]),
        dict(velocity=[np.inf, 0.0, 0.0]),
        dict(spin=[]),
        dict(duration_s=0.0),
        dict(duration_s=-1.0),
        dict(duration_s=float("nan")),
        dict(dt_s=0.0),
        dict(dt_s=0.5),
        dict(duration_s=1e9),
    ],
)
def test_bad_values_raise_value_error(bad: dict[str, object]) -> None:
    kw: dict[str, object] = dict(
        position=[0.0, 1.0, 0.3], velocity=[0.0, -4.0, 0.0], spin=[0.0, 0.0, 0.0], duration_s=0.5
    )
    kw.update(bad)
    with pytest.raises(ValueError):
        pingpong.simulate_ball(**kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [dict(position="abc"), dict(spin=["a", "b", "c"]), dict(duration_s="1")])
def test_bad_types_raise_type_error(bad: dict[str, object]) -> None:
    kw: dict[str, object] = dict(
        position=[0.0, 1.0, 0.3], velocity=[0.0, -4.0, 0.0], spin=[0.0, 0.0, 0.0], duration_s=0.5
    )
    kw.update(bad)
    with pytest.raises(TypeError):
        pingpong.simulate_ball(**kw)  # type: ignore[arg-type]


finite = st.floats(-10, 10, allow_nan=False)
anyfloat = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=200, deadline=None)
@given(st.lists(anyfloat, min_size=0, max_size=5), finite)
def test_fuzzed_positions_never_crash(pos: list[float], vy: float) -> None:
    try:
        out = pingpong.simulate_ball(pos, [0.0, vy, 0.0], [0.0, 0.0, 0.0], 0.05)
    except ValueError:
        assert len(pos) != 3 or not _in_arena(pos)
    else:
        assert len(pos) == 3 and _in_arena(pos) and np.all(np.isfinite(out))


def _in_arena(p: list[float]) -> bool:
    """The documented start range (docs/simulator.md, "Ranges of the inputs")."""
    x, y, z = p
    if not all(math.isfinite(c) for c in p):
        return False
    if abs(x) > 5.0 or abs(y) > 10.0 or z > 5.0 or z < -0.74:
        return False
    return not (z < 0.02 and abs(x) <= 0.7625 and abs(y) <= 1.37)


@pytest.mark.parametrize(
    ("position", "velocity", "spin", "needle"),
    [
        ([0.0, 1.0, 0.3], [0.0, -1e24, 0.0], [0.0, 0.0, 0.0], "speed above 40 m/s"),
        ([0.0, 1.0, 0.3], [0.0, -4.0, 0.0], [5e5, 0.0, 0.0], "spin above 1500 rad/s"),
        ([1e300, 1.0, 0.3], [0.0, -4.0, 0.0], [0.0, 0.0, 0.0], "outside the arena"),
        ([2.0, 1.0, -0.9], [0.0, -4.0, 0.0], [0.0, 0.0, 0.0], "below the floor"),
        ([0.0, 0.5, -0.1], [0.0, 0.0, 3.0], [0.0, 0.0, 0.0], "under the table top"),
    ],
)
def test_balls_out_of_range_are_refused(position: list[float], velocity: list[float], spin: list[float], needle: str) -> None:
    """Issue 15: nonsense is refused with a message naming the range, never rolled out to NaN."""
    with pytest.raises(ValueError, match=needle):
        pingpong.simulate_ball(position, velocity, spin, 0.5)

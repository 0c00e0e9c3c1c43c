"""Ball flight and table bounce (the core's model, DeepMind-fitted default parameters)."""

from __future__ import annotations

from typing import Any

from pingpong import _core
from pingpong._validate import FloatArray, as_float, vec3

#: Column names of :func:`simulate_ball`'s result.
BALL_COLUMNS = ("t", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")


def simulate_ball(
    position: Any,
    velocity: Any,
    spin: Any,
    duration_s: float,
    dt_s: float = 0.001,
) -> FloatArray:
    """Rolls a ball out through flight and table bounces.

    Args:
        position: ball centre (3,), m, table frame T.
        velocity: (3,), m/s, frame T.
        spin: angular velocity (3,), rad/s, frame T.
        duration_s: length of the rollout, s (> 0).
        dt_s: RK4 step, s (> 0, at most 0.05).

    Returns:
        float64 array (N, 10): columns ``t, x, y, z, vx, vy, vz, wx, wy, wz``, starting
        with the initial state at t = 0 and ending at the floor (z <= -0.76 m + r), on
        the net or a table edge, or after ``ceil(duration_s / dt_s)`` steps (the last row's
        ``t`` is ``duration_s`` rounded up to a whole step, so at most ``dt_s`` beyond it).

    Raises:
        ValueError: non-finite values, wrong shapes, non-positive durations or steps.
        TypeError: non-numeric input.
    """
    return _core.simulate_ball(
        vec3(position, "position"),
        vec3(velocity, "velocity"),
        vec3(spin, "spin"),
        as_float(duration_s, "duration_s", positive=True),
        as_float(dt_s, "dt_s", positive=True),
    )

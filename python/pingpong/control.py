"""The fixed-rate controller from Python: replay recorded ball frames through the core's
hitting cycle (waiting → tracking → approach → follow-through → return), one tick per call.
"""

from __future__ import annotations

import numbers
from typing import Any, Literal, cast

import numpy as np

from pingpong import _core
# The tick's output types, defined once with the stub (re-exported here).
from pingpong._core_types import Commands as Commands
from pingpong._core_types import EventName as EventName
from pingpong._core_types import PhaseName as PhaseName
from pingpong._core_types import StrikeDict as StrikeDict
from pingpong._validate import as_float, vec3
from pingpong.plan import StrikeTrajectory

StrategyName = Literal["fuzzy", "margin", "fixed-height", "virtual-plane"]


def _us(x: Any, name: str) -> int:
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be an int (µs), not {type(x).__name__}")
    v = int(x)
    if not 0 <= v < 2**64:
        raise ValueError(f"{name} must be in [0, 2**64), got {v}")
    return v


class Controller:
    """The core's controller (f64, default configuration) with a strike strategy.

    Args:
        strategy: ``"fuzzy"`` (Su's fuzzy decision), ``"margin"`` (the largest robustness
            margin), ``"fixed-height"`` or ``"virtual-plane"``.
        height_m: the fixed-height plane, m. plane_y_m: the virtual plane's Y (frame M), m.

    Raises:
        ValueError: unknown strategy or out-of-range parameter.
    """

    __slots__ = ("_c",)

    def __init__(self, strategy: StrategyName = "fuzzy", *, height_m: float = 0.22, plane_y_m: float = 0.2) -> None:
        if not isinstance(strategy, str):
            raise TypeError(f"strategy must be a str, not {type(strategy).__name__}")
        h = as_float(height_m, "height_m")
        y = as_float(plane_y_m, "plane_y_m")
        # Both ranges, whichever strategy uses them (as pingpong.sim.run_trials).
        if not 0.05 <= h <= 1.0:
            raise ValueError(f"height_m must be in [0.05, 1], got {h}")
        if not -1.0 <= y <= 3.0:
            raise ValueError(f"plane_y_m must be in [-1, 3], got {y}")
        self._c = _core.Controller(strategy, h, y)

    @property
    def phase(self) -> PhaseName:
        """The current phase."""
        return cast(PhaseName, self._c.phase)

    def tick(self, now_us: int, frame: tuple[int, Any] | None = None, estop: bool = False) -> Commands:
        """One controller step at ``now_us`` (µs).

        Args:
            now_us: the tick time, µs (same clock as the frames), non-decreasing.
            frame: the newest frame captured since the last tick, ``(t_us, (x, y, z))``
                (ball centre, frame T, m; ``t_us <= now_us``), or None.
            estop: the e-stop input (latched until :meth:`reset`).

        Raises:
            ValueError: a malformed frame (wrong shape, NaN/inf, captured after ``now_us``), or
                ``now_us`` before the previous tick's.
            TypeError: non-numeric input, an ``estop`` that is not a bool.
        """
        if not isinstance(estop, (bool, np.bool_)):
            raise TypeError(f"estop must be a bool, not {type(estop).__name__}")
        now = _us(now_us, "now_us")
        f: tuple[int, tuple[float, float, float]] | None = None
        if frame is not None:
            if not isinstance(frame, (tuple, list)) or len(frame) != 2:
                raise ValueError("frame must be (t_us, (x, y, z)) or None")
            f = (_us(frame[0], "frame t_us"), vec3(frame[1], "frame position"))
        return self._c.tick(now, f, bool(estop))

    def plan(self) -> tuple[StrikeTrajectory, int] | None:
        """The active plan and the tick time (µs) of its time 0, or None before any plan."""
        p = self._c.plan()
        return None if p is None else (StrikeTrajectory(p[0]), p[1])

    def reset(self, now_us: int) -> None:
        """Releases a latched e-stop and forgets the ball."""
        self._c.reset(_us(now_us, "now_us"))

"""Step/direction pulses of a stepper axis from a planned strike.

:class:`StepGenerator` runs the core's exact crossing solver (``docs/pulses.md``) over one
axis of a :class:`~pingpong.plan.StrikeTrajectory`: the motor count is the planned position
in steps rounded to the nearest integer, and every step is emitted at the timer tick at or
at most one tick before the exact half-step crossing, with the driver's pulse width, step
spacing, direction set-up and maximum step rate respected (or a ValueError).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
import numpy.typing as npt

from pingpong import _core
from pingpong._validate import as_float
from pingpong.plan import AXIS_NAMES, StrikeTrajectory

TickArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


def _count(x: Any, name: str, *, minimum: int = 0) -> int:
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be an int, not {type(x).__name__}")
    v = int(x)
    if not minimum <= v <= 0xFFFF_FFFF:
        raise ValueError(f"{name} must be in [{minimum}, 2**32 - 1], got {v}")
    return v


def axis_index(axis: Any) -> int:
    """An axis index 0..4 from an index or a name ``"X"``..``"P"``."""
    if isinstance(axis, str):
        if axis not in AXIS_NAMES:
            raise ValueError(f"axis must be one of {', '.join(AXIS_NAMES)}, got {axis!r}")
        return AXIS_NAMES.index(axis)
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        index = int(axis)
        if not 0 <= index < 5:
            raise ValueError(f"axis must be in 0..4, got {index}")
        return index
    raise TypeError(f"axis must be an int or an axis name, not {type(axis).__name__}")


class StepGenerator:
    """Step times of one stepper axis (f64).

    Args:
        steps_per_unit: motor steps per axis unit (per m for X, Y, Z; per rad for S, P),
            microstepping and gearing included, > 0 (e.g. 80 000 for 12.5 µm steps).
        tick_hz: timer frequency, Hz (1 000 000: 1 µs ticks).
        pulse_ticks: step pulse width (high and minimum low time), ticks >= 1.
        min_interval_ticks: minimum distance between rising edges, ticks >= 2 * pulse_ticks.
        dir_setup_ticks: direction set-up before the first step after a reversal, ticks.
        max_step_rate_hz: maximum step rate, steps/s >= 1.
        invert: the motor count decreases when the axis coordinate increases.

    Raises:
        ValueError: out-of-range values. TypeError: non-numeric values.
    """

    __slots__ = ("_g",)

    def __init__(
        self,
        steps_per_unit: float,
        *,
        tick_hz: int = 1_000_000,
        pulse_ticks: int = 2,
        min_interval_ticks: int = 4,
        dir_setup_ticks: int = 2,
        max_step_rate_hz: int = 200_000,
        invert: bool = False,
    ) -> None:
        if not isinstance(invert, (bool, np.bool_)):
            raise TypeError(f"invert must be a bool, not {type(invert).__name__}")
        self._g = _core.StepGenerator(
            as_float(steps_per_unit, "steps_per_unit", positive=True),
            tick_hz=_count(tick_hz, "tick_hz", minimum=1),
            pulse_ticks=_count(pulse_ticks, "pulse_ticks", minimum=1),
            min_interval_ticks=_count(min_interval_ticks, "min_interval_ticks"),
            dir_setup_ticks=_count(dir_setup_ticks, "dir_setup_ticks"),
            max_step_rate_hz=_count(max_step_rate_hz, "max_step_rate_hz", minimum=1),
            invert=bool(invert),
        )

    @property
    def signed_steps_per_unit(self) -> float:
        """Motor steps per axis unit, negative when inverted."""
        return self._g.signed_steps_per_unit

    @property
    def step_interval_ticks(self) -> int:
        """Smallest tick distance between consecutive steps in the same direction."""
        return self._g.step_interval_ticks

    @property
    def reversal_ticks(self) -> int:
        """Smallest tick distance between a step and the next one in the other direction."""
        return self._g.reversal_ticks

    def step_times(self, trajectory: StrikeTrajectory, axis: int | str) -> tuple[TickArray, BoolArray]:
        """Every step of ``axis`` (0..4 or ``"X"``..``"P"``) of ``trajectory``.

        Time 0 of the trajectory is tick 0; the motor count starts at the rounded start
        position and the steps run to the end of the return home.

        Returns:
            ``(ticks, directions)``: (n,) int64 ticks of the rising edges, increasing, and
            (n,) bool directions (True: motor count + 1).

        Raises:
            ValueError: the motion breaks the driver's limits (step rate, direction set-up)
                with the core's message, or a bad axis. TypeError: not a StrikeTrajectory.
        """
        if isinstance(trajectory, StrikeTrajectory):
            core = trajectory._t
        elif isinstance(trajectory, _core.StrikeTrajectory):
            core = trajectory
        else:
            raise TypeError(f"trajectory must be a StrikeTrajectory, not {type(trajectory).__name__}")
        return self._g.step_times(core, axis_index(axis))

    def __repr__(self) -> str:
        return (
            f"StepGenerator(signed_steps_per_unit={self.signed_steps_per_unit:.6g}, "
            f"step_interval_ticks={self.step_interval_ticks}, reversal_ticks={self.reversal_ticks})"
        )

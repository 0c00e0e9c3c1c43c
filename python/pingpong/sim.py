"""The closed-loop simulator: the robot's own controller and drivers against the world.

One trial per incoming ball: the world (rapier gantry, truth ball with drawn physics, a
noisy 1 kHz camera, the referee) is seeded from ``(seed, trial index)``, the ball is put
into play at t = 0, and the core's controller tracks it, chooses a strike with the given
strategy, plans and drives the axes. The referee judges the stroke; an oracle that knows the
true physics says whether a feasible strike existed (``reachable``, never shown to the
robot). Trials run in parallel in Rust (rayon) with the GIL released; the results are
deterministic per seed. See ``docs/simulator.md`` ("Trials").
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from pingpong import _core
from pingpong._validate import FloatArray, as_float, as_float_array

StrategyName = Literal["fuzzy", "fixed-height", "virtual-plane"]

#: The strike strategies of the controller.
STRATEGIES: tuple[StrategyName, ...] = ("fuzzy", "fixed-height", "virtual-plane")

#: The world's defaults (``SimConfig``): camera noise sigma per axis (mm), frame drop and
#: outlier probabilities.
DEFAULT_NOISE_MM = 2.0
DEFAULT_DROP = 0.01
DEFAULT_OUTLIERS = 0.005
#: Height of the fixed-height strategy's plane, m (frame M), and the virtual plane's Y, m (frame M).
DEFAULT_HEIGHT_M = 0.22
DEFAULT_PLANE_Y_M = 0.2


@dataclass(frozen=True)
class TrialResults:
    """The trials of one strategy. Arrays have one row per incoming ball, in input order.

    Attributes:
        summary: the simulator's summary: ``strategy, seed, trials, errors, in_play,
            reachable, returned, returned_reachable, returned_unreachable, return_rate,
            return_rate_in_play, return_rate_reachable, median_landing_error_m,
            p90_landing_error_m, median_strike_error_m, median_strike_time_error_ms``
            (None without data), ``misses, misses_reachable, unreachable_reasons`` (dicts
            of counts), ``limit_violations, trials_with_violations, stall_steps,
            min_travel_margin, max_speed_ratio, sim_time_s, trial_wall_time_s,
            realtime_factor_per_core, wall_time_s, realtime_factor, threads``.
        landing_xy: (n, 2) where a legal return landed, m, frame T (NaN where none).
        landing_error_m: (n,) its distance to the controller's target, m (NaN where none).
        returned: (n,) bool, a legal return.
        reachable: (n,) bool, the oracle found a feasible strike.
        in_play: (n,) bool, counted against the robot (verdict not ``not_in_play``).
        strike_xyz: (n, 3) the controller's predicted strike point, m, frame T (NaN where
            it chose none).
        hit_xyz: (n, 3) the actual ball centre at the paddle contact, m, frame T (NaN
            without a hit).
        strike_error_m: (n,) |actual - predicted| ball centre at the hit, m (NaN without a hit).
        verdict: the referee's verdict per trial (``legal``, ``not_in_play``, ``no_hit``,
            ``net``, ``long``, ..., or ``error``).
        miss_reason: the verdict of a trial that was not a legal return, None for one.
        error: None, or why the trial could not be run.
    """

    summary: dict[str, Any]
    landing_xy: FloatArray
    landing_error_m: FloatArray
    returned: npt.NDArray[np.bool_]
    reachable: npt.NDArray[np.bool_]
    in_play: npt.NDArray[np.bool_]
    strike_xyz: FloatArray
    hit_xyz: FloatArray
    strike_error_m: FloatArray
    verdict: list[str]
    miss_reason: list[str | None]
    error: list[str | None]

    @property
    def strategy(self) -> str:
        """The strategy's name."""
        return str(self.summary["strategy"])

    def __len__(self) -> int:
        return len(self.verdict)


def _probability(x: Any, name: str) -> float:
    v = as_float(x, name)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {v}")
    return v


def _seed(x: Any) -> int:
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise TypeError(f"seed must be an int, not {type(x).__name__}")
    s = int(x)
    if not 0 <= s < 2**64:
        raise ValueError(f"seed must be in [0, 2**64), got {s}")
    return s


def run_trials(
    states: Any,
    strategy: StrategyName = "fuzzy",
    seed: int = 0,
    noise_mm: float = DEFAULT_NOISE_MM,
    drop: float = DEFAULT_DROP,
    outliers: float = DEFAULT_OUTLIERS,
    *,
    height_m: float = DEFAULT_HEIGHT_M,
    plane_y_m: float = DEFAULT_PLANE_Y_M,
    threads: int | None = None,
) -> TrialResults:
    """Runs one closed-loop trial per incoming ball.

    Args:
        states: (n, 9) real ball states: position (m), velocity (m/s), spin (rad/s), table
            frame T (e.g. :func:`pingpong.data.load_states`); at most 40 m/s and 1500 rad/s.
        strategy: the controller's strike strategy: ``"fuzzy"`` (Su's two-stage fuzzy
            decision), ``"fixed-height"`` (first rising crossing of ``height_m`` after the
            bounce) or ``"virtual-plane"`` (the crossing of Y_M = ``plane_y_m``).
        seed: the run's seed (each trial's world: ``trial_seed(seed, index)``), 0 <= seed < 2**64.
        noise_mm: camera noise sigma per axis, mm, in [0, 500].
        drop: probability that a camera frame is dropped, in [0, 1].
        outliers: probability that a delivered frame is an outlier, in [0, 1].
        height_m: the fixed-height strategy's plane, m (frame M), in [0.05, 1].
        plane_y_m: the virtual plane's Y, m (frame M), in [-1, 3].
        threads: worker threads (default: all cores), in [1, 256].

    Returns:
        :class:`TrialResults`.

    Raises:
        ValueError: wrong shapes, empty or non-finite states, implausible states, an unknown
            strategy, values out of range.
        TypeError: non-numeric input.
    """
    arr = as_float_array(states, "states", (None, 9))
    if not isinstance(strategy, str):
        raise TypeError(f"strategy must be a str, not {type(strategy).__name__}")
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}")
    noise = as_float(noise_mm, "noise_mm")
    if not 0.0 <= noise <= 500.0:
        raise ValueError(f"noise_mm must be in [0, 500], got {noise}")
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, (numbers.Integral, np.integer)):
            raise TypeError(f"threads must be an int or None, not {type(threads).__name__}")
        if not 1 <= int(threads) <= 256:
            raise ValueError(f"threads must be in [1, 256], got {threads}")
        threads = int(threads)
    h = as_float(height_m, "height_m")
    y = as_float(plane_y_m, "plane_y_m")
    if not 0.05 <= h <= 1.0:
        raise ValueError(f"height_m must be in [0.05, 1], got {h}")
    if not -1.0 <= y <= 3.0:
        raise ValueError(f"plane_y_m must be in [-1, 3], got {y}")
    d = _core.run_trials(
        arr,
        strategy,
        _seed(seed),
        noise,
        _probability(drop, "drop"),
        _probability(outliers, "outliers"),
        h,
        y,
        threads,
    )
    return TrialResults(
        summary=d["summary"],
        landing_xy=d["landing_xy"],
        landing_error_m=d["landing_error_m"],
        returned=d["returned"],
        reachable=d["reachable"],
        in_play=d["in_play"],
        strike_xyz=d["strike_xyz"],
        hit_xyz=d["hit_xyz"],
        strike_error_m=d["strike_error_m"],
        verdict=list(d["verdict"]),
        miss_reason=list(d["miss_reason"]),
        error=list(d["error"]),
    )


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default); (0, 1) for 0 trials.

    Raises:
        TypeError: ``successes`` or ``trials`` not an int, ``z`` not a real number.
        ValueError: not ``0 <= successes <= trials < 2**63``, or ``z`` not finite and > 0.
    """
    for name, n in (("successes", successes), ("trials", trials)):
        if isinstance(n, bool) or not isinstance(n, (numbers.Integral, np.integer)):
            raise TypeError(f"{name} must be an int, not {type(n).__name__}")
    successes, trials = int(successes), int(trials)
    if not 0 <= successes <= trials < 2**63:
        raise ValueError(f"need 0 <= successes <= trials < 2**63, got {successes} of {trials}")
    z = as_float(z, "z", positive=True)
    if trials == 0:
        return (0.0, 1.0)
    p = successes / trials
    den = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / den
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))

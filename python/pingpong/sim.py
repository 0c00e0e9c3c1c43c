"""The closed-loop simulator: the robot's own controller and drivers against the world.

One trial per incoming ball: the world (rapier gantry, truth ball with drawn physics, a
noisy 1 kHz camera, the referee) is seeded from ``(seed, trial index)``, the ball is put
into play at t = 0, and the core's controller tracks it, chooses a strike with the given
strategy, plans and drives the axes. The referee judges the stroke; an oracle that knows the
true physics says whether a feasible strike existed (``reachable``, never shown to the
robot). Trials run in parallel in Rust (rayon) with the GIL released; the results are
deterministic per seed. See ``docs/simulator.md`` ("Trials").

:func:`trace_trial` runs one of those trials (the same one: same seed, same loop) and
records it tick by tick for plots (:class:`TrialTrace`).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from pingpong import _core
from pingpong._validate import FloatArray, as_float, as_float_array
from pingpong._core_types import TraceRecord as TraceRecord
from pingpong._core_types import TraceStrike as TraceStrike
from pingpong._core_types import TrialSummary as TrialSummary
from pingpong.strike import StrikeEvaluation, _evaluation

if TYPE_CHECKING:
    from pingpong.config import Config

StrategyName = Literal["fuzzy", "margin", "fixed-height", "virtual-plane"]

#: The strike strategies of the controller.
STRATEGIES: tuple[StrategyName, ...] = ("fuzzy", "margin", "fixed-height", "virtual-plane")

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
        strike_time_error_s: (n,) actual - predicted hit time, s (NaN without a hit).
        verdict: the referee's verdict per trial (``legal``, ``not_in_play``, ``no_hit``,
            ``net``, ``long``, ..., or ``error``).
        miss_reason: the verdict of a trial that was not a legal return, None for one.
        unreachable_reason: the oracle's reason for an unreachable ball, None for a reachable one.
        error: None, or why the trial could not be run.
    """

    summary: TrialSummary
    landing_xy: FloatArray
    landing_error_m: FloatArray
    returned: npt.NDArray[np.bool_]
    reachable: npt.NDArray[np.bool_]
    in_play: npt.NDArray[np.bool_]
    strike_xyz: FloatArray
    hit_xyz: FloatArray
    strike_error_m: FloatArray
    strike_time_error_s: FloatArray
    verdict: list[str]
    miss_reason: list[str | None]
    unreachable_reason: list[str | None]
    error: list[str | None]

    @property
    def strategy(self) -> str:
        """The strategy's name."""
        return self.summary["strategy"]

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


def _count(x: Any, name: str, lo: int, hi: int) -> int:
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be an int, not {type(x).__name__}")
    v = int(x)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {v}")
    return v


def _run_config(
    config: Any, strategy: Any, seed: Any, noise_mm: Any, drop: Any, outliers: Any, height_m: Any, plane_y_m: Any
) -> Config:
    """The run configuration ``config`` (default ``Config()``) with each argument that is not
    None in place of its key, the arguments checked here (types, ranges), the whole by the
    Rust parser when it runs."""
    from pingpong import config as _config

    if config is None:
        config = _config.Config()
    elif not isinstance(config, _config.Config):
        raise TypeError(f"config must be a pingpong.config.Config or None, not {type(config).__name__}")
    if strategy is not None:
        if not isinstance(strategy, str):
            raise TypeError(f"strategy must be a str, not {type(strategy).__name__}")
        if strategy not in STRATEGIES:
            raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}")
    vision: dict[str, float] = {}
    if noise_mm is not None:
        noise = as_float(noise_mm, "noise_mm")
        if not 0.0 <= noise <= 500.0:
            raise ValueError(f"noise_mm must be in [0, 500], got {noise}")
        vision["noise_mm"] = noise
    if drop is not None:
        vision["drop"] = _probability(drop, "drop")
    if outliers is not None:
        vision["outliers"] = _probability(outliers, "outliers")
    plan: dict[str, Any] = {} if strategy is None else {"name": strategy}
    if height_m is not None:
        h = as_float(height_m, "height_m")
        if not 0.05 <= h <= 1.0:
            raise ValueError(f"height_m must be in [0.05, 1], got {h}")
        plan["height_m"] = h
    if plane_y_m is not None:
        y = as_float(plane_y_m, "plane_y_m")
        if not -1.0 <= y <= 3.0:
            raise ValueError(f"plane_y_m must be in [-1, 3], got {y}")
        plan["plane_y_m"] = y
    out: Config = dataclasses.replace(
        config,
        sim=config.sim if seed is None else dataclasses.replace(config.sim, seed=_seed(seed)),
        vision=dataclasses.replace(config.vision, **vision),
        strategy=dataclasses.replace(config.strategy, **plan),
    )
    return out


def _index(x: Any, name: str) -> int:
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be an int, not {type(x).__name__}")
    if not 0 <= int(x) < 2**64:
        raise ValueError(f"{name} must be in [0, 2**64), got {int(x)}")
    return int(x)


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def run_trials(
    states: Any,
    strategy: StrategyName | None = None,
    seed: int | None = None,
    noise_mm: float | None = None,
    drop: float | None = None,
    outliers: float | None = None,
    *,
    height_m: float | None = None,
    plane_y_m: float | None = None,
    config: Config | None = None,
    first_index: int = 0,
    threads: int | None = None,
    chunk_size: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> TrialResults:
    """Runs one closed-loop trial per incoming ball.

    The world and the controller are those of the run configuration ``config`` (every key of
    ``docs/config.md``: the camera, the estimator, the physics draws, the strategy, the seed);
    each of ``strategy`` … ``plane_y_m`` that is given replaces its key (``strategy.name``,
    ``sim.seed``, ``vision.noise_mm``, ``vision.drop``, ``vision.outliers``,
    ``strategy.height_m``, ``strategy.plane_y_m``).

    Args:
        states: (n, 9) real ball states: position (m), velocity (m/s), spin (rad/s), table
            frame T (e.g. :func:`pingpong.data.load_states`); at most 40 m/s and 1500 rad/s.
        strategy: the controller's strike strategy: ``"fuzzy"`` (Su's two-stage fuzzy
            decision), ``"margin"`` (the feasible point with the largest robustness margin),
            ``"fixed-height"`` (first rising crossing of ``height_m`` after the
            bounce) or ``"virtual-plane"`` (the crossing of Y_M = ``plane_y_m``); default the
            configuration's (``fuzzy``).
        seed: the run's seed (each trial's world: ``trial_seed(seed, index)``), 0 <= seed < 2**64
            (default the configuration's, 0).
        noise_mm: camera noise sigma per axis, mm, in [0, 500] (default 2).
        drop: probability that a camera frame is dropped, in [0, 1] (default 0.01).
        outliers: probability that a delivered frame is an outlier, in [0, 1] (default 0.005).
        height_m: the fixed-height strategy's plane, m (frame M), in [0.05, 1] (default 0.22).
        plane_y_m: the virtual plane's Y, m (frame M), in [-1, 3] (default 0.2).
        config: a :class:`pingpong.config.Config` (default ``Config()``, every key at its default).
        first_index: row ``i`` is trial ``first_index + i`` of the run (its world seeded
            ``trial_seed(seed, first_index + i)``): a run split into consecutive slices gives
            the same trials as one call (tested; ``pingpong.sweep`` runs its chunks so).
        threads: worker threads (default: all cores), in [1, 256].
        chunk_size: run the trials this many at a time, each chunk in parallel with the GIL
            released (default: chunks of at least 8 per worker thread, at most 100 chunks). Trial ``i`` keeps its seed whatever the chunks: the results do
            not depend on it (tested). Ctrl-C is honoured between chunks.
        progress: called with the GIL held after each chunk with the number of trials done
            so far (e.g. to move a progress bar).

    Returns:
        :class:`TrialResults`.

    Raises:
        ValueError: wrong shapes, empty or non-finite states, implausible states, an unknown
            strategy, values out of range.
        TypeError: non-numeric input, a ``config`` that is not a ``Config``, a ``progress``
            that is not callable.
    """
    arr = as_float_array(states, "states", (None, 9))
    cfg = _run_config(config, strategy, seed, noise_mm, drop, outliers, height_m, plane_y_m)
    first = _index(first_index, "first_index")
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, (numbers.Integral, np.integer)):
            raise TypeError(f"threads must be an int or None, not {type(threads).__name__}")
        threads = _count(threads, "threads", 1, 256)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be callable or None, not {type(progress).__name__}")
    chunk = None if chunk_size is None else _count(chunk_size, "chunk_size", 1, 1_000_000)
    if chunk is None:
        # Chunks keep Ctrl-C (checked between them) and the progress prompt.
        chunk = max(8 * (threads or _cores()), math.ceil(len(arr) / 100))
    d = _core.run_trials(arr, cfg.to_toml(), first, threads, chunk, progress)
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
        strike_time_error_s=d["strike_time_error_s"],
        verdict=list(d["verdict"]),
        miss_reason=list(d["miss_reason"]),
        unreachable_reason=list(d["unreachable_reason"]),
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
    # The bounds are exactly 0 and 1 at p = 0 and p = 1 (float rounding would miss them).
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == trials else min(1.0, centre + half)
    return (lo, hi)


@dataclass(frozen=True)
class TrialTrace:
    """One closed-loop trial recorded at every control tick (1 kHz), from :func:`trace_trial`.

    Times are world time, s, 0 at the launch. The ball and camera frames are in the table
    frame T (m); the gantry's axes ``[X, Y, Z, S, P]`` in the robot frame M (m, rad; m/s,
    rad/s). Row ``k`` of the per-tick arrays is the tick at ``t_s[k]``.

    Attributes:
        strategy: the controller's strike strategy; ``height_m``, ``plane_y_m``: the
            fixed-height plane (Z_M) and the virtual plane (Y_M), m.
        config: the whole run configuration the trial ran with.
        seed: the run's seed; ``index``: the trial's index in the run (its world is seeded
            ``trial_seed(seed, index)``, as row ``index`` of :func:`run_trials`).
        record: the trial's record: ``verdict, legal, in_play, reachable, landing_xy``
            (m, frame T, or None), ``landing_error_m, limit_violations, plans, hits, frames,
            sim_time_s``, ``strike`` (None, or the controller's strike against the actual
            hit: ``predicted_t_s`` (world s), ``predicted_pos`` (3,) ball centre, frame T,
            ``planned_pose`` (5,) frame M, ``planned_paddle_vel`` (3,) m/s,
            ``desired_vel_out``, ``actual_t_s``, ``actual_pos``, ``error_m``,
            ``time_error_s``, ``vel_out_error_mps``).
        t_s: (n,) tick times, s.
        ball_xyz: (n, 3) the truth ball's centre, m, frame T (NaN while none is in play).
        frames_delivered: (n,) int64, camera frames delivered in the step before the tick.
        planned_pos, planned_vel: (n, 5) the controller's reference at the tick — the active
            plan's sample at the tick time (at home at rest before the first plan).
        executed_pos, executed_vel: (n, 5) the simulated gantry's joint positions and
            velocities at the tick.
        estimate: (n, 9) the controller's ball estimate after the tick: the world time of its
            newest frame (s), position (m) and velocity (m/s), frame T, and its largest
            per-axis position and velocity sigma (m, m/s); NaN rows while it has no track.
        events: the controller's events, ``(t_s, name)`` (``tracking``, ``planned``, ``hit``,
            ``prepositioned``, ``abandoned: unreachable``, ``home``, ...).
        frames: (m, 4) every delivered frame: timestamp (world s) and measured x, y, z (m,
            frame T).
        plan_t_s: (k,) ticks that issued a plan (the first plan, then the re-plans), s.
        selection: the strategy's evaluation behind the last plan (every candidate with its
            criteria and the chosen point, as :func:`pingpong.evaluate_strike` returns it;
            its times are s after ``selection_t_s``), or None when the controller never
            planned.
        selection_t_s: the world time of that plan's tick, s (None without one).
    """

    strategy: str
    seed: int
    index: int
    height_m: float
    plane_y_m: float
    config: Config
    record: TraceRecord
    t_s: FloatArray
    ball_xyz: FloatArray
    frames_delivered: npt.NDArray[np.int64]
    planned_pos: FloatArray
    planned_vel: FloatArray
    executed_pos: FloatArray
    executed_vel: FloatArray
    estimate: FloatArray
    events: list[tuple[float, str]]
    frames: FloatArray
    plan_t_s: FloatArray
    selection: StrikeEvaluation | None
    selection_t_s: float | None

    @property
    def verdict(self) -> str:
        """The referee's verdict (``legal``, ``no_hit``, ...)."""
        return self.record["verdict"]

    @property
    def strike(self) -> TraceStrike | None:
        """The controller's strike against the actual hit (see ``record``), or None."""
        s = self.record["strike"]
        return None if s is None else s.copy()

    def tick_at(self, t_s: float) -> int:
        """Index of the first tick at or after ``t_s`` (world s), clipped to the trace."""
        t = as_float(t_s, "t_s")
        k = int(np.searchsorted(self.t_s, t - 1e-9))
        return min(k, len(self.t_s) - 1)

    def __len__(self) -> int:
        return len(self.t_s)

    def to_mcap(self, path: str | os.PathLike[str]) -> Path:
        """Writes the trial as an MCAP file for Foxglove (``pingpong.trial_log``: a 3D scene of
        the table, net, ball and paddle, the truth, the frames, the estimate, the strike, the
        axes and the events on Foxglove's well-known schemas), atomically; returns the path.

        Needs the ``mcap`` extra (``pip install '.[mcap]'``: foxglove-sdk)."""
        from pingpong import trial_log

        return trial_log.write_mcap(self, Path(path))


def trace_trial(
    state: Any,
    strategy: StrategyName | None = None,
    seed: int | None = None,
    index: int = 0,
    noise_mm: float | None = None,
    drop: float | None = None,
    outliers: float | None = None,
    *,
    height_m: float | None = None,
    plane_y_m: float | None = None,
    config: Config | None = None,
) -> TrialTrace:
    """Runs one closed-loop trial and records every control tick (the GIL released).

    The trial is the one :func:`run_trials` runs for row ``index`` of its states with the
    same ``seed`` and options (the same world seed, the same loop): ``trace_trial(states[i],
    s, seed, i)`` has the verdict, landing and strike of ``run_trials(states, s, seed)``'s
    trial ``i``.

    Args:
        state: (9,) the incoming ball: position (m), velocity (m/s), spin (rad/s), table frame
            T; at most 40 m/s and 1500 rad/s, above the floor (z >= -0.76 m).
        strategy: ``"fuzzy"``, ``"margin"``, ``"fixed-height"`` or ``"virtual-plane"`` (see
            :func:`run_trials`).
        seed: the run's seed, 0 <= seed < 2**64.
        index: the trial's index in the run, 0 <= index < 2**64.
        noise_mm, drop, outliers, height_m, plane_y_m, config: as :func:`run_trials` (the
            configuration with the arguments given in place of their keys).

    Returns:
        :class:`TrialTrace`.

    Raises:
        ValueError: a state of the wrong shape, non-finite or implausible; an unknown
            strategy; values out of range.
        TypeError: non-numeric input, a non-integer seed or index.
    """
    arr = as_float_array(state, "state", (9,))
    cfg = _run_config(config, strategy, seed, noise_mm, drop, outliers, height_m, plane_y_m)
    i = _index(index, "index")
    d = _core.trace_trial([float(v) for v in arr], cfg.to_toml(), i)
    sel = d["selection"]
    return TrialTrace(
        strategy=cfg.strategy.name,
        seed=cfg.sim.seed,
        index=i,
        height_m=cfg.strategy.height_m,
        plane_y_m=cfg.strategy.plane_y_m,
        config=cfg,
        record=d["record"],
        t_s=d["t_s"],
        ball_xyz=d["ball"],
        frames_delivered=d["frames_delivered"],
        planned_pos=d["planned_pos"],
        planned_vel=d["planned_vel"],
        executed_pos=d["executed_pos"],
        executed_vel=d["executed_vel"],
        estimate=d["estimate"],
        events=[(float(t), str(e)) for t, e in d["events"]],
        frames=d["frames"],
        plan_t_s=d["plan_t_s"],
        selection=None if sel is None else _evaluation(sel),
        selection_t_s=None if sel is None else float(sel["t_s"]),
    )

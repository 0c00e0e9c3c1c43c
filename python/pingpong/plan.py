"""Paddle motion planning: Yang 2010's planner ("paper mode") and the product strike planner.

Frame M throughout: origin at the centre of the robot's end line on the table surface, X across
the table, Y toward the opponent, Z up; S (yaw) and P (pitch) are the paddle's rotary axes, rad.
SI units. See ``docs/planning-yang.md`` and ``docs/planning.md``.

- :func:`yang_plan` -> :class:`YangPlan`: mode, path points and circles, segment lengths, the
  speed plan with its feasibility (eq 18), and the paddle yaw, exactly as the paper; the
  parameters are the paper's preset, overridden by their symbol names.
- :func:`plan_strike` -> :class:`StrikeTrajectory`: from the gantry's current state of the five
  axes X, Y, Z, S, P to the strike pose with the paddle velocity at exactly ``t_hit_s``,
  follow-through and return home, within every axis limit; refusals raise
  :class:`InfeasibleError` with the earliest strike time that works.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from pingpong import _core
from pingpong._core_types import Infeasibility as Infeasibility
from pingpong._core_types import Mode as Mode
from pingpong._core_types import YangPlanDict
from pingpong._validate import FloatArray, as_float, as_float_array

#: The exception of :func:`plan_strike`'s refusals: a ``ValueError`` with ``reason`` (str) and
#: ``earliest_t_hit_s`` (float, or None when no strike time works).
InfeasibleError = _core.InfeasibleError

#: Yang's parameters by symbol name, as :func:`yang_plan` accepts them.
YANG_PARAM_NAMES: tuple[str, ...] = tuple(_core.YANG_PARAM_NAMES)

#: Columns of :meth:`YangPlan.sample`.
YANG_SAMPLE_COLUMNS = ("t", "x", "y", "vx", "vy", "heading", "s")

#: Columns of :meth:`YangPlan.sample_path`.
YANG_PATH_COLUMNS = ("s", "x", "y", "heading")

#: The five axes, in the order of every (5,) array and of the rows of the limits.
AXIS_NAMES = ("X", "Y", "Z", "S", "P")

#: Columns of the (5, 4) limits array.
LIMIT_COLUMNS = ("min", "max", "vel_max", "acc_max")

#: Columns of the (5, 5) limits array with jerk limits: :data:`LIMIT_COLUMNS` and
#: ``jerk_max`` (m/s³ or rad/s³; ``inf`` = no jerk limit on that axis).
LIMIT_COLUMNS_JERK = LIMIT_COLUMNS + ("jerk_max",)

#: Columns of :meth:`StrikeTrajectory.pieces`.
PIECE_COLUMNS = ("t0", "duration", "c0", "c1", "c2", "c3")

#: Default home ``X, Y, Z, S, P`` (m, rad) the trajectory returns to.
DEFAULT_HOME: tuple[float, ...] = tuple(_core.DEFAULT_HOME)

#: Default follow-through at constant strike velocity, s.
DEFAULT_FOLLOW_THROUGH_S: float = float(_core.DEFAULT_FOLLOW_THROUGH_S)



def yang_paper_params() -> dict[str, float]:
    """The paper's section-4 preset by symbol name (``theta_d_deg`` in degrees)."""
    return dict(_core.yang_paper_params())


# ---------------------------------------------------------------------------------- Yang


class YangPlan:
    """A plan of Yang 2010's planner (paper mode). Build it with :func:`yang_plan`.

    :meth:`as_dict` gives the paper's quantities under the stable keys of issue 4; the other
    values are attributes:

    - ``mode``: "abandon" | "straight" | "curved"; ``feasible``: the timing can be executed;
    - ``infeasibility``: None | "abandoned" | "approach_time_non_positive" (eq 16, t_ap <= 0)
      | "acceleration_too_low" (eq 18 has no real root at ``acc``);
    - ``acc_needed``: 2S/t_ap², the least ``acc`` for which eq 18 has a root (None if t_ap <= 0
      or abandoned);
    - ``turn``: "ccw" | "cw" | None (curved only); ``p3_pre``: P3' of eq 3 (curved only);
    - ``t_hit_s``, ``ball_speed`` (|v3|), ``theta_xy`` (eq 22), ``v_ap_unclamped`` (a_cc·t1);
    - ``t_p3``: when the profile reaches P3 (= t_hit unless eq 19 clamps v_ap), ``duration_s``:
      when it is back at O (both None unless feasible); ``length``: path length, m;
    - ``z``, ``pitch``: the path plane's height and the fixed paddle pitch.
    """

    __slots__ = (
        "_p",
        "_d",
        "mode",
        "feasible",
        "infeasibility",
        "acc_needed",
        "turn",
        "p3_pre",
        "t_hit_s",
        "ball_speed",
        "theta_xy",
        "v_ap_unclamped",
        "t_p3",
        "duration_s",
        "length",
        "z",
        "pitch",
    )

    mode: Mode
    feasible: bool
    infeasibility: Infeasibility | None
    acc_needed: float | None
    turn: Literal["ccw", "cw"] | None
    p3_pre: tuple[float, float] | None
    t_hit_s: float
    ball_speed: float
    theta_xy: float
    v_ap_unclamped: float | None
    t_p3: float | None
    duration_s: float | None
    length: float
    z: float
    pitch: float

    def __init__(self, core: _core.YangPlan) -> None:
        self._p = core
        self._d = core.as_dict()
        info = core.info()
        self.mode = self._d["mode"]
        self.feasible = bool(self._d["feasible"])
        self.infeasibility = info["infeasibility"]
        self.acc_needed = info["acc_needed"]
        self.turn = info["turn"]
        self.p3_pre = info["p3_pre"]
        self.t_hit_s = info["t_hit_s"]
        self.ball_speed = info["ball_speed"]
        self.theta_xy = info["theta_xy"]
        self.v_ap_unclamped = info["v_ap_unclamped"]
        self.t_p3 = info["t_p3"]
        self.duration_s = info["duration_s"]
        self.length = info["length"]
        self.z = info["z"]
        self.pitch = info["pitch"]

    def as_dict(self) -> YangPlanDict:
        """The paper's quantities (a fresh copy).

        Keys: ``mode``; ``points`` (``P1``..``P5``, ``O1``..``O3`` -> (x, y) or None when the
        mode has no such point); ``r1``, ``r2``, ``r3`` (curved), ``theta1`` (straight),
        ``theta2`` (curved), rad; ``segments``: list of (name, length_m) in path order (empty
        when abandoned); ``v_in``, ``v_hit``, m/s; ``t_ap``, s, and ``S``, m (None when
        abandoned); ``t1``, s, and ``v_ap``, m/s (None unless feasible); ``v_rtn1`` (curved),
        ``v_rtn2``, m/s; ``theta_s``, rad (paddle yaw from +Y); ``feasible``.
        """
        d = self._d.copy()
        d["points"] = dict(self._d["points"])
        d["segments"] = list(self._d["segments"])
        return d

    def sample(self, t: Any) -> FloatArray:
        """The paddle on the path at time(s) ``t`` (s from now) along the speed profile.

        Columns :data:`YANG_SAMPLE_COLUMNS` ``t, x, y, vx, vy, heading, s`` (m, m/s, rad, m
        of arc): shape (7,) for a scalar ``t``, (n, 7) for a 1-D array. Before 0 the paddle
        is at O at rest, after ``duration_s`` back at O at rest; speed jumps at P2, P4, P5 (the
        paper's idealisation).

        Raises:
            ValueError: the plan is not feasible (no speed profile; use :meth:`sample_path`),
                or ``t`` is empty, non-finite or not 0-/1-D.
            TypeError: non-numeric ``t``.
        """
        if not self.feasible:
            raise ValueError(
                f"the plan's timing is infeasible ({self.infeasibility}): it has no speed profile; "
                "use sample_path() for the geometry"
            )
        scalar = np.ndim(t) == 0
        ts = np.array([as_float(t, "t")]) if scalar else as_float_array(t, "t", (None,))
        out = self._p.sample_time(ts)
        return out[0] if scalar else out

    def sample_path(self, n: int = 200) -> FloatArray:
        """``n`` points evenly spaced in arc length from O along the path back to O.

        Columns :data:`YANG_PATH_COLUMNS` ``s, x, y, heading`` (m, m, m, rad), shape (n, 4);
        independent of the timing (works for infeasible plans); (0, 4) when abandoned. The
        heading is the tangent direction from +X, not wrapped (continuous along the arcs); at a
        joint the later segment's heading is given.

        Raises:
            ValueError: ``n < 2`` or ``n > 10**7``.
            TypeError: ``n`` is not an int.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n must be an int, not {type(n).__name__}")
        if not 2 <= int(n) <= 10_000_000:
            raise ValueError(f"n must be in [2, 10**7], got {n}")
        if self.mode == "abandon":
            return np.empty((0, 4), dtype=np.float64)
        return self._p.sample_length(np.linspace(0.0, self.length, int(n)))

    def sample_length(self, s: Any) -> FloatArray:
        """The path at arc length(s) ``s`` (m from O, clamped to ``[0, length]``).

        Columns ``s, x, y, heading``: shape (4,) for a scalar, (n, 4) for a 1-D array.

        Raises:
            ValueError: abandoned plan (no path), empty or non-finite ``s``.
            TypeError: non-numeric ``s``.
        """
        if self.mode == "abandon":
            raise ValueError("the strike is abandoned: the plan has no path")
        scalar = np.ndim(s) == 0
        ss = np.array([as_float(s, "s")]) if scalar else as_float_array(s, "s", (None,))
        out = self._p.sample_length(ss)
        return out[0] if scalar else out

    def __repr__(self) -> str:
        return (
            f"YangPlan(mode={self.mode!r}, feasible={self.feasible}, "
            f"infeasibility={self.infeasibility!r}, v_hit={self._d['v_hit']:.6g})"
        )


def yang_plan(strike_xy: Any, t_hit_s: float, ball_velocity: Any, **params: float) -> YangPlan:
    """Yang 2010's planner, paper mode (``docs/planning-yang.md``).

    Args:
        strike_xy: the strike point P3 (2,), m, frame M (the paddle waits at O = (0, 0)).
        t_hit_s: time left to the strike, s (> 0, at most 1000).
        ball_velocity: the predicted ball velocity at P3 (3,), m/s, frame M.
        **params: overrides of the paper preset (:func:`yang_paper_params`) by symbol name:
            ``R1``, ``R2``, ``L1``, ``L2`` (m), ``k``, ``Vd``, ``Vl1``, ``Vh1``, ``Vl2``,
            ``Vh2``, ``VT`` (m/s), ``acc`` (m/s²), ``vrtn2`` (m/s), ``theta_d_deg`` (deg).

    Returns:
        The plan. An abandoned strike or an infeasible timing is a plan with
        ``feasible = False`` (and the reason in ``infeasibility``), not an error.

    Raises:
        TypeError: an unknown parameter name, non-numeric input or parameter.
        ValueError: NaN/inf, wrong shapes, ``t_hit_s <= 0``, magnitudes beyond 1000, or a
            parameter set the equations refuse (e.g. ``Vd - k*Vh1 - VT <= 0``).
    """
    unknown = [name for name in params if name not in YANG_PARAM_NAMES]
    if unknown:
        raise TypeError(
            f"yang_plan() got unexpected keyword argument(s) {', '.join(map(repr, unknown))}; "
            f"valid parameters: {', '.join(YANG_PARAM_NAMES)}"
        )
    checked = {name: as_float(value, name) for name, value in params.items()}
    xy = as_float_array(strike_xy, "strike_xy", (2,))
    v = as_float_array(ball_velocity, "ball_velocity", (3,))
    core = _core.yang_plan(
        (float(xy[0]), float(xy[1])),
        as_float(t_hit_s, "t_hit_s", positive=True),
        (float(v[0]), float(v[1]), float(v[2])),
        checked,
    )
    return YangPlan(core)


# ------------------------------------------------------------------------ strike planner


def default_limits() -> FloatArray:
    """The default axis limits (Su et al. table 1, accelerations of ``docs/planning.md``).

    Returns:
        float64 (5, 4): rows X, Y, Z, S, P (:data:`AXIS_NAMES`), columns ``min, max,
        vel_max, acc_max`` (:data:`LIMIT_COLUMNS`) in m, m/s, m/s² (rails) and rad, rad/s,
        rad/s² (S, P). No jerk limit.
    """
    return np.array(_core.default_limits(), dtype=np.float64)


def _jerk_value(x: Any, name: str) -> float:
    """A ``jerk_max`` value: a real number > 0, or ``inf`` for none."""
    if isinstance(x, (str, bytes, bool)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(x).__name__}")
    j = float(x)
    if not (j > 0.0):  # also NaN
        raise ValueError(f"{name}: jerk_max must be > 0 or inf (none), got {j}")
    return j


def _limits_with_jerk(x: Any, name: str, shape: tuple[int, ...]) -> FloatArray:
    """``x`` of ``shape`` with 4 or 5 in its last place (the 5th column ``jerk_max``, which
    may be ``inf``) as a float64 array whose last dimension is 5 (``inf`` added)."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be numeric, not {type(x).__name__}")
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError) as e:  # ragged nested lists
        raise ValueError(f"{name} is not a regular array: {e}") from e
    if raw.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a real numeric array, got dtype {raw.dtype}")
    raw = np.asarray(raw, dtype=np.float64, order="C")
    if raw.shape not in (shape + (4,), shape + (5,)):
        want = " or ".join(str(shape + (k,)).replace(",)", ",)") for k in (4, 5))
        raise ValueError(f"{name} must have shape {want}, got {raw.shape}")
    base = as_float_array(np.ascontiguousarray(raw[..., :4]), name, shape + (4,))
    if raw.shape[-1] == 5:
        jerk = raw[..., 4]
        if not np.all(jerk > 0.0):  # also NaN
            raise ValueError(f"{name}: jerk_max must be > 0 or inf (none), got {jerk.tolist()}")
    else:
        jerk = np.full(shape, np.inf)
    return np.ascontiguousarray(np.concatenate([base, np.asarray(jerk)[..., None]], axis=-1))


def _limits(limits: Any) -> FloatArray | None:
    """Validates ``limits`` (None, (5, 4) or (5, 5) array-like, or a mapping) into a (5, 5)
    array (columns :data:`LIMIT_COLUMNS_JERK`, ``inf`` jerk = none)."""
    if limits is None:
        return None
    if isinstance(limits, Mapping):
        out = np.column_stack([default_limits(), np.full(5, np.inf)])
        for axis, value in limits.items():
            if axis not in AXIS_NAMES:
                raise ValueError(f"limits: unknown axis {axis!r}; axes are {', '.join(AXIS_NAMES)}")
            row = AXIS_NAMES.index(axis)
            if isinstance(value, Mapping):
                for key, x in value.items():
                    if key not in LIMIT_COLUMNS_JERK:
                        raise ValueError(
                            f"limits[{axis!r}]: unknown key {key!r}; keys are {', '.join(LIMIT_COLUMNS_JERK)}"
                        )
                    where = f"limits[{axis!r}][{key!r}]"
                    out[row, LIMIT_COLUMNS_JERK.index(key)] = (
                        _jerk_value(x, where) if key == "jerk_max" else as_float(x, where)
                    )
            else:
                out[row] = _limits_with_jerk(value, f"limits[{axis!r}]", ())
        arr = out
    else:
        arr = _limits_with_jerk(limits, "limits", (5,))
    for name, (lo, hi, v, a, _j) in zip(AXIS_NAMES, arr):
        if not lo < hi:
            raise ValueError(f"limits of axis {name}: min must be < max, got {lo} >= {hi}")
        if not (v > 0.0 and a > 0.0):
            raise ValueError(f"limits of axis {name}: vel_max and acc_max must be > 0, got {v}, {a}")
    return arr


class StrikeTrajectory:
    """A planned strike of the five axes X, Y, Z, S, P. Build it with :func:`plan_strike`.

    Time 0 is the planning instant (the time of ``current_state``). Defined at any time:
    before 0 the start state, after :attr:`duration_s` at rest at home. Per axis:
    approach (<= 3 constant-acceleration pieces) to the strike state at :attr:`t_hit_s`,
    follow-through at the strike velocity, braking to rest (:attr:`t_stopped_s`), return home.
    """

    __slots__ = ("_t",)

    def __init__(self, core: _core.StrikeTrajectory) -> None:
        self._t = core

    @property
    def t_hit_s(self) -> float:
        """The strike time, s from the planning instant."""
        return self._t.t_hit_s

    @property
    def t_stopped_s(self) -> float:
        """When every axis has finished its follow-through and is at rest, s."""
        return self._t.t_stopped_s

    @property
    def duration_s(self) -> float:
        """When every axis is home at rest, s."""
        return self._t.duration_s

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity, acceleration of the five axes at ``t`` (s): three (5,) arrays.

        Raises:
            ValueError: non-finite ``t``. TypeError: non-numeric ``t``.
        """
        return self._t.sample(as_float(t, "t"))

    def sample_many(self, ts: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity, acceleration at the times ``ts`` (n,): three (n, 5) arrays.

        Raises:
            ValueError: empty, non-finite or not 1-D ``ts``. TypeError: non-numeric ``ts``.
        """
        return self._t.sample_many(as_float_array(ts, "ts", (None,)))

    def pieces(self, axis: int | str) -> FloatArray:
        """The constant-jerk pieces of one axis (index 0..4 or name ``"X"``..``"P"``).

        Returns:
            (k, 6) rows :data:`PIECE_COLUMNS` ``t0, duration, c0, c1, c2, c3``: on
            ``[t0, t0 + duration]`` the position is ``c0 + c1 τ + c2 τ² + c3 τ³``, ``τ = t − t0``.
        """
        if isinstance(axis, str):
            if axis not in AXIS_NAMES:
                raise ValueError(f"axis must be one of {', '.join(AXIS_NAMES)}, got {axis!r}")
            index = AXIS_NAMES.index(axis)
        elif isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
            index = int(axis)
            if not 0 <= index < 5:
                raise ValueError(f"axis must be in 0..4, got {index}")
        else:
            raise TypeError(f"axis must be an int or an axis name, not {type(axis).__name__}")
        return self._t.pieces(index)

    def __repr__(self) -> str:
        return (
            f"StrikeTrajectory(t_hit_s={self.t_hit_s:.6g}, t_stopped_s={self.t_stopped_s:.6g}, "
            f"duration_s={self.duration_s:.6g})"
        )


def plan_strike(
    current_state: Any,
    strike_pose: Any,
    paddle_velocity: Any,
    t_hit_s: float,
    limits: Any = None,
    *,
    home: Any = None,
    follow_through_s: float = DEFAULT_FOLLOW_THROUGH_S,
) -> StrikeTrajectory:
    """Plans the strike: be at ``strike_pose`` with ``paddle_velocity`` at exactly ``t_hit_s``.

    Per-axis, time-synchronised, acceleration-limited profiles (``docs/planning.md``), or
    jerk-limited ones on the axes with a ``jerk_max``, then a follow-through at the strike
    velocity for ``follow_through_s``, braking to rest and the time-optimal return ``home``.
    Re-plan every frame from the current state.

    Args:
        current_state: (5, 3) rows X, Y, Z, S, P of ``pos, vel, acc`` now (m, m/s, m/s²;
            rad, rad/s, rad/s²), or (5, 2) ``pos, vel`` (acceleration 0). The acceleration is
            honoured on jerk-limited axes (``|acc| <= acc_max``, else ValueError); elsewhere
            the profiles may step it at time 0.
        strike_pose: (5,) ``X, Y, Z`` (m), ``S, P`` (rad) at the hit.
        paddle_velocity: (3,) ``X, Y, Z`` velocity at the hit, m/s (S, P rates 0), or (5,)
            including the S, P rates, rad/s.
        t_hit_s: strike time, s from now (> 0, at most 60).
        limits: None for :func:`default_limits`; a (5, 4) array-like with rows X..P and
            columns ``min, max, vel_max, acc_max``, or (5, 5) with a 5th column ``jerk_max``
            (m/s³, rad/s³; ``inf`` = no jerk limit on that axis); or a mapping overriding the
            defaults per axis, ``{"X": {"acc_max": 15.0, "jerk_max": 1000.0}, "Z": [0.2, 0.4,
            1.0, 8.0]}`` (axis -> mapping of columns of :data:`LIMIT_COLUMNS_JERK`, or a full
            row of 4 or 5). ``jerk_max`` must be > 0 or ``inf`` (ValueError otherwise).
        home: (5,) where the axes return to, at rest (default :data:`DEFAULT_HOME`).
        follow_through_s: how long the strike velocity is held after the hit, s (>= 0).

    Returns:
        The trajectory.

    Raises:
        InfeasibleError: (a ValueError) the request cannot be met at ``t_hit_s``
            (``earliest_t_hit_s`` is the earliest time that works) or at any time
            (``earliest_t_hit_s`` None: strike pose outside the travel, strike velocity beyond
            ``vel_max``, follow-through or run-up leaving the travel, current motion unable to
            stop inside the travel); ``reason`` names the axis and why.
        ValueError: NaN/inf, wrong shapes, empty input, a current state or home outside the
            limits, invalid limits, times out of range.
        TypeError: non-numeric input.
    """
    cur = as_float_array(current_state, "current_state", (5, None))
    if cur.shape[1] == 2:
        cur = np.ascontiguousarray(np.column_stack([cur, np.zeros(5)]))
    elif cur.shape[1] != 3:
        raise ValueError(f"current_state must have shape (5, 3) or (5, 2), got {cur.shape}")
    pose = as_float_array(strike_pose, "strike_pose", (5,))
    vel = as_float_array(paddle_velocity, "paddle_velocity", (None,))
    if vel.shape[0] == 3:
        vel = np.concatenate([vel, np.zeros(2)])
    elif vel.shape[0] != 5:
        raise ValueError(f"paddle_velocity must have shape (3,) or (5,), got {vel.shape}")
    t_hit = as_float(t_hit_s, "t_hit_s", positive=True)
    lim = _limits(limits)
    home_l = None if home is None else as_float_array(home, "home", (5,)).tolist()
    follow = as_float(follow_through_s, "follow_through_s")
    if follow < 0.0:
        raise ValueError(f"follow_through_s must be >= 0, got {follow}")
    core = _core.plan_strike(cur, pose.tolist(), vel.tolist(), t_hit, lim, home_l, follow)
    return StrikeTrajectory(core)

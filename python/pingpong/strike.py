"""Strike: Su's fuzzy decision, the desired outgoing velocity, the racket, the strategies.

Frames: table frame T (origin at the centre of the table top, x across, y along the length,
z up; the robot stands at the -y end, the opponent's half is y > 0) and robot frame M = T
shifted by (0, -1.37, 0) (same axes). SI units. See ``docs/strike.md``.

- :func:`fuzzy_decide`: the generic multi-objective fuzzy decision (Su, eqs 1-7).
- :func:`outgoing_velocity`: the ball's velocity after the hit that lands it on a target at a
  given horizontal speed, by the paper's method (eqs 11-16) or the exact solver.
- :func:`racket_for` -> :class:`RacketState`: the paddle normal, velocity, yaw and pitch that
  produce a desired outgoing velocity (mirror law with restitution).
- :func:`select_strike` -> :class:`StrikeSelection`: the strike point of a strategy
  (``"fuzzy"``, ``"margin"``, ``"fixed-height"``, ``"virtual-plane"``) on the predicted post-bounce path,
  with the candidates' criteria; :func:`evaluate_strike` returns the same tables when no point
  is feasible. Both take their options as one :class:`StrikeOptions`.

Bad input raises ``ValueError`` (``TypeError`` for wrong types); a valid request without a
solution raises :class:`InfeasibleError` (a ``ValueError`` with ``reason``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple

import numpy as np
import numpy.typing as npt

from pingpong import _core
from pingpong._core_types import CheckedStrikeOptions, EvaluationDict, SelectOptionsDict, StrikePointDict
from pingpong._validate import FloatArray, as_float, as_float_array, vec3

#: Valid requests without a solution (net in the way, joint limits, no reachable point):
#: a ``ValueError`` with ``reason`` (str).
InfeasibleError = _core.InfeasibleError

#: Su's fixed-height plane, m.
DEFAULT_STRIKE_HEIGHT_M = 0.22
#: MPI's racket restitution (a stand-in until ours is identified).
MPI_RACKET_RESTITUTION = 0.78
#: Names of the six stage-1 criteria (rows of :attr:`StrikeTables.criteria`), frame M.
STAGE1_CRITERIA = ("P_x", "P_y", "P_z", "V_x", "V_y", "V_z")
#: Names of the three stage-2 criteria (rows of :attr:`StrikeTables.stage2_criteria`).
STAGE2_CRITERIA = ("F1", "F2", "F3")
#: Table half length and width, m (the landing target must be on the opponent's half).
_HALF_LENGTH_M = 1.37
_HALF_WIDTH_M = 0.7625

Strategy = Literal["fuzzy", "margin", "fixed-height", "virtual-plane"]


def fuzzy_decide(criteria: Any, weights: Any) -> tuple[int, FloatArray]:
    """Su's multi-objective fuzzy decision (eqs 1-7).

    Args:
        criteria: (n, m): n criteria (rows, smaller is better) of m candidates (columns).
        weights: (n,): the importance a_i of each criterion, >= 0, not all 0.

    Returns:
        (index of the chosen candidate, distances d_j (m,)): eq 3 normalises each row to
        [0, 1] (a constant row gives 0), eq 6 weighs it, eq 7 takes the argmin (the lowest
        index of equals).

    Raises:
        ValueError: empty, NaN/inf, wrong shapes, negative or all-zero weights.
        TypeError: non-numeric input.
    """
    c = as_float_array(criteria, "criteria", (None, None))
    w = as_float_array(weights, "weights", (c.shape[0],))
    if np.any(w < 0.0):
        raise ValueError("weights must be >= 0")
    if not np.any(w > 0.0):
        raise ValueError("weights must not all be 0")
    # Eq 6 uses a_i / mean(a): scale-free, so scale by the largest weight first; otherwise
    # subnormal weights (5e-324) have a mean that underflows to 0 and the core refuses them.
    index, distances = _core.fuzzy_decide(c, np.ascontiguousarray(w / w.max()))
    return int(index), distances


def outgoing_velocity(
    hit_point: Any,
    land_point: Any,
    land_speed_xy: float,
    *,
    method: Literal["paper", "exact"] = "paper",
    drag: float = 0.13398,
    gravity: float = 9.81,
    ball_radius: float = 0.02,
    net_y: float | None = None,
) -> tuple[FloatArray, float]:
    """The desired outgoing velocity (frame-agnostic, z up, table surface at z = 0).

    Both methods use the paper's physics, ``a = -drag |v| v - g z``, no spin, so that they
    can be compared; :func:`select_strike` uses the full model.

    Args:
        hit_point: (3,) the hit point, m (z above ``ball_radius``).
        land_point: (2,) or (3,) the landing point; its z, if given, must be ``ball_radius``
            (the ball's centre at touch-down).
        land_speed_xy: horizontal speed at the landing, m/s (> 0).
        method: ``"paper"`` (Su eqs 11-16, Levenberg-Marquardt) or ``"exact"`` (shooting
            through the flight; with ``net_y`` it also checks the net clearance).
        drag: quadratic drag k_d, 1/m (>= 0).
        gravity: m/s^2 (> 0).
        ball_radius: m (>= 0).
        net_y: the net as the plane y = net_y (top 0.1525 m); then hit and landing must be on
            opposite sides. None: no net (frame-agnostic).

    Returns:
        (velocity (3,), flight time to the landing, s).

    Raises:
        ValueError: bad input; InfeasibleError: net in the way, speed beyond 20 m/s.
    """
    h = vec3(hit_point, "hit_point")
    lp = as_float_array(land_point, "land_point", (None,))
    r = as_float(ball_radius, "ball_radius")
    if r < 0.0:
        raise ValueError(f"ball_radius must be >= 0, got {r}")
    if lp.shape[0] == 3:
        if abs(float(lp[2]) - r) > 1e-9:
            raise ValueError(f"land_point z must be the ball radius {r}, got {float(lp[2])}")
    elif lp.shape[0] != 2:
        raise ValueError(f"land_point must have shape (2,) or (3,), got {lp.shape}")
    speed = as_float(land_speed_xy, "land_speed_xy", positive=True)
    k = as_float(drag, "drag")
    if k < 0.0:
        raise ValueError(f"drag must be >= 0, got {k}")
    g = as_float(gravity, "gravity", positive=True)
    if h[2] <= r:
        raise ValueError(f"hit_point z = {h[2]} must be above the ball radius {r}")
    if method not in ("paper", "exact"):
        raise ValueError(f'method must be "paper" or "exact", got {method!r}')
    ny = None if net_y is None else as_float(net_y, "net_y")
    v, tf = _core.outgoing_velocity(
        h, (float(lp[0]), float(lp[1])), speed, method, k, g, r, ny
    )
    return np.asarray(v, dtype=np.float64), float(tf)


class RacketState(NamedTuple):
    """The paddle at the hit (frame M or T: same axes)."""

    #: Unit normal of the hitting face (3,), toward the side the ball leaves on.
    normal: FloatArray
    #: Paddle velocity (3,), m/s.
    velocity: FloatArray
    #: Yaw S about +Z from +Y, counter-clockwise positive, rad.
    yaw_rad: float
    #: Pitch P: tilt of the normal out of the horizontal, up positive, rad.
    pitch_rad: float


def racket_for(
    v_in: Any,
    v_out: Any,
    restitution: float = MPI_RACKET_RESTITUTION,
    *,
    grip: float = 0.0,
    motion: Literal["normal", "y"] = "normal",
    check_limits: bool = True,
) -> RacketState:
    """The paddle state that turns a ball arriving at ``v_in`` into ``v_out``.

    Model: ``O = I + (1 + e) N N^T (V - I) + grip (I - N N^T)(V - I)`` (grip 0: MPI's mirror
    law). ``motion="normal"``: the paddle moves along its normal (least speed);
    ``motion="y"``: along +Y only (Su's Y stroke).

    Args:
        v_in, v_out: (3,) incoming and desired outgoing ball velocities, m/s.
        restitution: the rubber's normal restitution e, in (0, 1] (default MPI's 0.78).
        grip: fraction of the tangential slip removed, in [0, 1).
        check_limits: refuse yaw/pitch beyond +-60 deg, speed beyond 4 m/s, axis speeds
            beyond (3.5, 4, 1) m/s.

    Returns:
        :class:`RacketState` (normal, velocity, yaw_rad, pitch_rad).

    Raises:
        ValueError: bad input; InfeasibleError: no hit produces ``v_out``, or a limit.
    """
    a = vec3(v_in, "v_in")
    b = vec3(v_out, "v_out")
    e = as_float(restitution, "restitution", positive=True)
    if e > 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    k = as_float(grip, "grip")
    if not 0.0 <= k < 1.0:
        raise ValueError(f"grip must be in [0, 1), got {k}")
    if motion not in ("normal", "y"):
        raise ValueError(f'motion must be "normal" or "y", got {motion!r}')
    if not isinstance(check_limits, bool):
        raise TypeError("check_limits must be a bool")
    n, v, yaw, pitch = _core.racket_for(a, b, e, k, motion, check_limits)
    return RacketState(np.asarray(n, dtype=np.float64), np.asarray(v, dtype=np.float64), yaw, pitch)


@dataclass(frozen=True)
class StrikePoint:
    """The chosen strike (frame T unless named ``_robot``)."""

    #: ``"crossing"`` (plane strategies), ``"stage1"`` (fuzzy fallback, margin) or ``"stage2"`` (fuzzy, margin).
    source: str
    #: Index into the stage-1 candidates or the stage-2 points (-1 for a crossing).
    index: int
    #: Ball centre at the strike (3,), m.
    position: FloatArray
    #: The same in frame M (3,), m.
    position_robot: FloatArray
    #: Strike time, s (the clock of ``t_now``).
    t_s: float
    #: ``t_s - t_now``, s.
    time_left_s: float
    #: Distance travelled in -y from the bounce's touch point, m.
    along_m: float
    #: Incoming ball velocity (3,), m/s, and spin (3,), rad/s.
    ball_velocity: FloatArray
    ball_spin: FloatArray
    #: Desired outgoing velocity (3,), m/s, and the return's flight time, s.
    outgoing_velocity: FloatArray
    flight_time_s: float
    #: ``"exact"`` or ``"paper"`` (after a fallback).
    outgoing_method: str
    #: The paddle state that produces it.
    paddle: RacketState
    #: Per-axis minimum time from the current pose (from rest), s.
    min_time_s: float
    #: Su's six stage-1 criteria of the point (6,) (eq 9), and its distances from the optimal
    #: region: in region widths (all six components), m (position), m/s (velocity).
    region_criteria: FloatArray
    region_distance: float
    position_distance_m: float
    velocity_distance_mps: float


@dataclass(frozen=True)
class StrikeTables:
    """What was computed on the way, for plots (m stage-1 candidates, n stage-2 points)."""

    #: The robot-half bounce: touch time (s) and point (3,), frame T.
    bounce_t_s: float
    bounce_point: FloatArray
    #: Why the followed path ended (``"Complete"``, ``"SecondBounce"``, ``"BehindRobot"``, ...).
    path_end: str
    #: Stage-1 candidates U1: times (m,), along-track distances (m,), positions and incoming
    #: velocities (m, 3), frame T.
    candidate_t_s: FloatArray
    candidate_along_m: FloatArray
    candidate_positions: FloatArray
    candidate_velocities: FloatArray
    #: The stage-1 criteria matrix F (6, m) (eqs 8-9; rows :data:`STAGE1_CRITERIA`), the
    #: shape :func:`fuzzy_decide` takes.
    criteria: FloatArray
    #: Each candidate's distance from the optimal region, in region widths (m,).
    region_distance: FloatArray
    #: d_j of eq 6 among the feasible candidates (m,), NaN for the others (fuzzy only).
    distances: FloatArray
    #: Whether each candidate passed its checks (m,), and why not (None when it did).
    feasible: npt.NDArray[np.bool_]
    reasons: tuple[str | None, ...]
    #: The stage-1 winner j (fuzzy), else None.
    stage1_best: int | None
    #: Stage-2 points U2 in [p_{j-1}, p_{j+1}]: times, along, positions (n, 3).
    stage2_t_s: FloatArray
    stage2_along_m: FloatArray
    stage2_positions: FloatArray
    #: (F1, F2, F3) of eqs 17-19, (3, n), NaN where the point was refused.
    stage2_criteria: FloatArray
    #: d_j among the feasible stage-2 points (n,), NaN for the others.
    stage2_distances: FloatArray
    stage2_feasible: npt.NDArray[np.bool_]
    stage2_reasons: tuple[str | None, ...]


@dataclass(frozen=True)
class StrikeSelection:
    """The answer of :func:`select_strike`."""

    strategy: str
    strike: StrikePoint
    tables: StrikeTables


@dataclass(frozen=True)
class StrikeEvaluation:
    """The answer of :func:`evaluate_strike`: ``strike`` is None (with ``reason``) when no
    point is feasible."""

    strategy: str
    strike: StrikePoint | None
    reason: str | None
    tables: StrikeTables


def _arr(x: Any) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def _strike(d: StrikePointDict) -> StrikePoint:
    return StrikePoint(
        source=d["source"],
        index=d["index"],
        position=_arr(d["position"]),
        position_robot=_arr(d["position_robot"]),
        t_s=d["t_s"],
        time_left_s=d["time_left_s"],
        along_m=d["along_m"],
        ball_velocity=_arr(d["ball_velocity"]),
        ball_spin=_arr(d["ball_spin"]),
        outgoing_velocity=_arr(d["outgoing_velocity"]),
        flight_time_s=d["flight_time_s"],
        outgoing_method=d["outgoing_method"],
        paddle=RacketState(
            _arr(d["paddle_normal"]),
            _arr(d["paddle_velocity"]),
            d["paddle_yaw_rad"],
            d["paddle_pitch_rad"],
        ),
        min_time_s=d["min_time_s"],
        region_criteria=_arr(d["region_criteria"]),
        region_distance=d["region_distance"],
        position_distance_m=d["position_distance_m"],
        velocity_distance_mps=d["velocity_distance_mps"],
    )


def _tables(d: EvaluationDict) -> StrikeTables:
    return StrikeTables(
        bounce_t_s=d["bounce_t_s"],
        bounce_point=_arr(d["bounce_point"]),
        path_end=d["path_end"],
        candidate_t_s=d["candidate_t_s"],
        candidate_along_m=d["candidate_along_m"],
        candidate_positions=d["candidate_positions"],
        candidate_velocities=d["candidate_velocities"],
        criteria=d["criteria"],
        region_distance=d["region_distance"],
        distances=d["distances"],
        feasible=d["feasible"],
        reasons=tuple(d["reasons"]),
        stage1_best=d["stage1_best"],
        stage2_t_s=d["stage2_t_s"],
        stage2_along_m=d["stage2_along_m"],
        stage2_positions=d["stage2_positions"],
        stage2_criteria=d["stage2_criteria"],
        stage2_distances=d["stage2_distances"],
        stage2_feasible=d["stage2_feasible"],
        stage2_reasons=tuple(d["stage2_reasons"]),
    )


def _evaluation(d: EvaluationDict) -> StrikeEvaluation:
    """The core's evaluation as the typed answer (also ``pingpong.sim.trace_trial``'s)."""
    strike = None if d["strike"] is None else _strike(d["strike"])
    return StrikeEvaluation(d["strategy"], strike, d["reason"], _tables(d))


def _choice(name: str, allowed: tuple[str, ...], value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, not {type(value).__name__}")
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


def _count(name: str, n: Any, lo: int, hi: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"{name} must be an int, not {type(n).__name__}")
    if not lo <= int(n) <= hi:
        raise ValueError(f"{name} must be in {lo}..{hi}, got {n}")
    return int(n)


@dataclass(frozen=True, kw_only=True)
class StrikeOptions:
    """The options of :func:`select_strike` and :func:`evaluate_strike` besides the ball and
    the strategy; ``StrikeOptions()`` is the defaults. Every value is checked (and numbers
    and arrays made plain floats and tuples) when the options are built.

    Attributes:
        t_now: the ball state's time, s.
        z_m: fixed-height plane, m (> 0.02). y_m: virtual plane, frame M, m.
        land_point: (2,) landing target (x, y), frame T, on the opponent's half (y > 0).
        land_speed_xy: horizontal landing speed, m/s (> 0).
        restitution: racket restitution (k_eta of eqs 17-19), in (0, 1].
        stage2_points: points of the stage-2 universe in [p_{j-1}, p_{j+1}] (1..16).
        reading: eqs 18-19 read as ``"mirror"`` (default) or ``"paper"`` (printed sign).
        penalty: eq 9 as ``"exp-1"`` (continuous, default) or ``"printed"``.
        outgoing: ``"exact"`` (full flight model, default) or ``"paper"`` (eqs 11-16).
        reach: ``"planner"`` (travel box, time bound, joint limits, then the strike planner)
            or ``"bound"`` (without the planner).
        bounce: where the robot-half bounce is: ``"auto"``, ``"ahead"``, ``"behind"``.
        candidate_first_m, candidate_spacing_m, candidate_count: the candidates U1 along the
            path after the bounce (Su: 0.07, 0.07, 6; default 12 to cover the travel box).
        pose: (5,) the robot at rest now, X, Y, Z (m, frame M), S, P (rad); default home.
        limits: (5, 4) rows X, Y, Z, S, P; columns min, max, vel_max, acc_max; default Su's
            table 1 (``pingpong.default_limits()``).

    Raises:
        ValueError: NaN, shapes, non-positive speeds, a target on the wrong side of the net
            or off the table, unknown names. TypeError: wrong types.
    """

    t_now: float = 0.0
    z_m: float = DEFAULT_STRIKE_HEIGHT_M
    y_m: float = 0.2
    land_point: npt.ArrayLike = (0.0, 0.9)
    land_speed_xy: float = 5.0
    restitution: float = MPI_RACKET_RESTITUTION
    stage2_points: int = 5
    reading: Literal["mirror", "paper"] = "mirror"
    penalty: Literal["exp-1", "printed"] = "exp-1"
    outgoing: Literal["exact", "paper"] = "exact"
    reach: Literal["planner", "bound"] = "planner"
    bounce: Literal["auto", "ahead", "behind"] = "auto"
    candidate_first_m: float = 0.07
    candidate_spacing_m: float = 0.07
    candidate_count: int = 12
    pose: npt.ArrayLike | None = None
    limits: npt.ArrayLike | None = None
    #: The checked values as the core takes them (set by ``__post_init__``).
    _checked: CheckedStrikeOptions = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lp = as_float_array(self.land_point, "land_point", (2,))
        x_l, y_l = float(lp[0]), float(lp[1])
        if y_l <= 0.0:
            raise ValueError(
                f"land_point must be on the opponent's half (y > 0 in frame T), got y = {y_l}"
            )
        if abs(x_l) > _HALF_WIDTH_M or y_l > _HALF_LENGTH_M:
            raise ValueError(f"land_point ({x_l}, {y_l}) must be on the table")
        e = as_float(self.restitution, "restitution", positive=True)
        if e > 1.0:
            raise ValueError(f"restitution must be in (0, 1], got {e}")
        z = as_float(self.z_m, "z_m")
        if z <= 0.02:
            raise ValueError(f"z_m must be above the ball radius (0.02 m), got {z}")
        first = as_float(self.candidate_first_m, "candidate_first_m")
        if first < 0.0:
            raise ValueError(f"candidate_first_m must be >= 0, got {first}")
        pose = None if self.pose is None else tuple(float(x) for x in as_float_array(self.pose, "pose", (5,)))
        limits = None
        if self.limits is not None:
            limits = tuple(tuple(float(x) for x in row) for row in as_float_array(self.limits, "limits", (5, 4)))
        checked: CheckedStrikeOptions = {
            "t_now": as_float(self.t_now, "t_now"),
            "z_m": z,
            "y_m": as_float(self.y_m, "y_m"),
            "land_point": (x_l, y_l),
            "land_speed_xy": as_float(self.land_speed_xy, "land_speed_xy", positive=True),
            "restitution": e,
            "stage2_points": _count("stage2_points", self.stage2_points, 1, 16),
            "reading": _choice("reading", ("mirror", "paper"), self.reading),
            "penalty": _choice("penalty", ("exp-1", "printed"), self.penalty),
            "outgoing": _choice("outgoing", ("exact", "paper"), self.outgoing),
            "reach": _choice("reach", ("planner", "bound"), self.reach),
            "bounce": _choice("bounce", ("auto", "ahead", "behind"), self.bounce),
            "candidate_first_m": first,
            "candidate_spacing_m": as_float(self.candidate_spacing_m, "candidate_spacing_m", positive=True),
            "candidate_count": _count("candidate_count", self.candidate_count, 1, 16),
            "pose": pose,
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "limits", limits)
        object.__setattr__(self, "_checked", checked)

    def _core_options(self, strategy: str) -> SelectOptionsDict:
        return {**self._checked, "strategy": strategy}


def evaluate_strike(
    position: Any,
    velocity: Any,
    spin: Any,
    strategy: Strategy = "fuzzy",
    options: StrikeOptions | None = None,
) -> StrikeEvaluation:
    """:func:`select_strike`, keeping the tables when no point is feasible (``strike`` is
    None and ``reason`` says why). Raises only for bad input and for balls that do not
    bounce on the robot's half (:class:`InfeasibleError`)."""
    p = vec3(position, "position")
    v = vec3(velocity, "velocity")
    w = vec3(spin, "spin")
    _choice("strategy", ("fuzzy", "margin", "fixed-height", "virtual-plane"), strategy)
    if options is None:
        options = StrikeOptions()
    elif not isinstance(options, StrikeOptions):
        raise TypeError(f"options must be StrikeOptions or None, not {type(options).__name__}")
    lim = None if options.limits is None else np.asarray(options.limits, dtype=np.float64)
    return _evaluation(_core.select_strike(p, v, w, options._core_options(strategy), lim))


def select_strike(
    position: Any,
    velocity: Any,
    spin: Any,
    strategy: Strategy = "fuzzy",
    options: StrikeOptions | None = None,
) -> StrikeSelection:
    """The strike point of a strategy on the predicted path of a ball.

    Args:
        position, velocity, spin: (3,) the predicted ball at ``options.t_now``, frame T
            (before or after its bounce on the robot's half).
        strategy: ``"fuzzy"`` (Su's two-stage decision), ``"margin"`` (the feasible
            candidate with the largest robustness margin), ``"fixed-height"`` (first rising
            crossing of z = ``options.z_m``) or ``"virtual-plane"`` (crossing of Y_M =
            ``options.y_m``).
        options: :class:`StrikeOptions` (target, candidates, readings, the robot's pose and
            limits); default ``StrikeOptions()``.

    Returns:
        :class:`StrikeSelection` (the strike and the tables).

    Raises:
        ValueError: bad input (NaN, shapes, unknown names). TypeError: wrong types.
        InfeasibleError: no robot-half bounce, or no point passes the checks (``reason``).
    """
    e = evaluate_strike(position, velocity, spin, strategy, options)
    if e.strike is None:
        reason = e.reason or "no feasible strike point"
        err = InfeasibleError(reason)
        err.reason = reason.removeprefix("infeasible: ")
        raise err
    return StrikeSelection(e.strategy, e.strike, e.tables)

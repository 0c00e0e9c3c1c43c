"""The shapes of the dicts that ``pingpong._core`` takes and returns (TypedDicts).

One definition each, used by the stub (``_core.pyi``) and the wrappers; the Rust side that
builds them is named on each (``crates/py/src/``). Frames and units as in the wrappers:
frame T for the ball, frame M for the robot's axes, SI units. Vectors built from Rust
arrays are lists; tables built as numpy arrays are arrays.
"""

from __future__ import annotations

from typing import Any, Literal, TypedDict

import numpy as np
import numpy.typing as npt

from pingpong._validate import FloatArray

BoolArray = npt.NDArray[np.bool_]

# --------------------------------------------------------------------- predict.rs


class StateDict(TypedDict):
    """A ball state: position (m), velocity (m/s), spin (rad/s), frame T."""

    position: list[float]
    velocity: list[float]
    spin: list[float]


class EstimateDict(StateDict):
    """``Predictor.estimate``: the state at ``t_s`` with its uncertainty."""

    t_s: float
    pos_sigma_m: float
    vel_sigma_m_s: float
    spin_sigma_rad_s: float
    contact_left_s: float


class QualityDict(TypedDict):
    """``Predictor.quality``."""

    usable: bool
    initialized: bool
    frames_used: int
    frames_rejected: int
    consecutive_rejections: int
    nis_mean: float
    pos_sigma_m: float
    vel_sigma_m_s: float
    spin_sigma_rad_s: float
    bounces_seen: int


class BounceDict(StateDict):
    """``Predictor.predict_bounce``: the touch and the state right after it."""

    t_s: float
    time_left_s: float
    point: list[float]
    velocity_before: list[float]
    takeoff_t_s: float


class CrossingDict(StateDict):
    """``Predictor.predict_crossing``: the state at the plane."""

    t_s: float
    time_left_s: float
    bounces: int


class BounceMapDict(TypedDict):
    """``Predictor.bounce_map``: the table-bounce map in use (``learned_from``: bounces it was
    learned from, 0 for the model's own)."""

    restitution: float
    friction: float
    alpha_max: float
    learned_from: int


class SpinPriorDict(TypedDict):
    """``Predictor.spin_prior``: the learned spin prior (``learned_from`` bounces; the mean
    and σ per ball axis, topspin / sidespin / about the velocity, rad/s, or None before it is
    learned)."""

    learned_from: int
    mean_rad_s: tuple[float, float, float] | None
    sigma_rad_s: tuple[float, float, float] | None


# ------------------------------------------------------------------------ plan.rs

Mode = Literal["abandon", "straight", "curved"]
Infeasibility = Literal["abandoned", "approach_time_non_positive", "acceleration_too_low"]


class YangPlanDict(TypedDict):
    """``YangPlan.as_dict``: the paper's quantities (None where the mode has none)."""

    mode: Mode
    points: dict[str, tuple[float, float] | None]
    r1: float | None
    r2: float | None
    r3: float | None
    theta1: float | None
    theta2: float | None
    segments: list[tuple[str, float]]
    v_in: float
    v_hit: float
    t_ap: float | None
    S: float | None
    t1: float | None
    v_ap: float | None
    v_rtn1: float | None
    v_rtn2: float
    theta_s: float
    feasible: bool


class YangInfoDict(TypedDict):
    """``YangPlan.info``: the plan's other values."""

    infeasibility: Infeasibility | None
    turn: Literal["ccw", "cw"] | None
    p3_pre: tuple[float, float] | None
    t_hit_s: float
    ball_speed: float
    theta_xy: float
    acc_needed: float | None
    v_ap_unclamped: float | None
    t_p3: float | None
    duration_s: float | None
    length: float
    z: float
    pitch: float


# ---------------------------------------------------------------------- strike.rs


class CheckedStrikeOptions(TypedDict):
    """``pingpong.StrikeOptions`` checked: plain floats, ints, names and tuples (every key)."""

    t_now: float
    z_m: float
    y_m: float
    land_point: tuple[float, float]
    land_speed_xy: float
    restitution: float
    stage2_points: int
    reading: str
    penalty: str
    outgoing: str
    reach: str
    bounce: str
    candidate_first_m: float
    candidate_spacing_m: float
    candidate_count: int
    pose: tuple[float, ...] | None


class SelectOptionsDict(CheckedStrikeOptions):
    """What ``select_strike`` takes besides the ball and the limits: the checked options
    and the strategy."""

    strategy: str


class StrikePointDict(TypedDict):
    """The chosen strike of ``select_strike`` (frame T unless ``_robot``)."""

    source: str
    index: int
    position: list[float]
    position_robot: list[float]
    t_s: float
    time_left_s: float
    along_m: float
    ball_velocity: list[float]
    ball_spin: list[float]
    outgoing_velocity: list[float]
    flight_time_s: float
    outgoing_method: str
    paddle_normal: list[float]
    paddle_velocity: list[float]
    paddle_yaw_rad: float
    paddle_pitch_rad: float
    min_time_s: float
    region_criteria: list[float]
    region_distance: float
    position_distance_m: float
    velocity_distance_mps: float


class EvaluationDict(TypedDict):
    """``select_strike``: the strike (or None and the reason) and the per-candidate tables."""

    strategy: str
    strike: StrikePointDict | None
    reason: str | None
    bounce_t_s: float
    bounce_point: list[float]
    path_end: str
    candidate_t_s: FloatArray
    candidate_along_m: FloatArray
    candidate_positions: FloatArray
    candidate_velocities: FloatArray
    criteria: FloatArray
    region_distance: FloatArray
    distances: FloatArray
    feasible: BoolArray
    reasons: list[str | None]
    stage1_best: int | None
    stage2_t_s: FloatArray
    stage2_along_m: FloatArray
    stage2_positions: FloatArray
    stage2_criteria: FloatArray
    stage2_distances: FloatArray
    stage2_feasible: BoolArray
    stage2_reasons: list[str | None]


# ------------------------------------------------------------------ sim.rs, trace.rs


class TrialSummary(TypedDict):
    """The simulator's summary of a run (``pingpong_sim::trial::Summary``; None without data)."""

    strategy: str
    seed: int
    trials: int
    errors: int
    in_play: int
    reachable: int
    returned: int
    returned_reachable: int
    returned_unreachable: int
    return_rate: float
    return_rate_in_play: float
    return_rate_reachable: float
    median_landing_error_m: float | None
    p90_landing_error_m: float | None
    median_strike_error_m: float | None
    median_strike_time_error_ms: float | None
    misses: dict[str, int]
    misses_reachable: dict[str, int]
    unreachable_reasons: dict[str, int]
    limit_violations: int
    trials_with_violations: int
    stall_steps: int
    min_travel_margin: list[float]
    max_speed_ratio: list[float]
    sim_time_s: float
    trial_wall_time_s: float
    realtime_factor_per_core: float
    wall_time_s: float
    realtime_factor: float
    threads: int


class TrialsDict(TypedDict):
    """``run_trials``: the summary and one row per incoming ball."""

    summary: TrialSummary
    landing_xy: FloatArray
    landing_error_m: FloatArray
    returned: BoolArray
    reachable: BoolArray
    in_play: BoolArray
    strike_xyz: FloatArray
    hit_xyz: FloatArray
    strike_error_m: FloatArray
    strike_time_error_s: FloatArray
    verdict: list[str]
    miss_reason: list[str | None]
    unreachable_reason: list[str | None]
    error: list[str | None]


class TraceStrike(TypedDict):
    """The controller's strike against the actual hit (``StrikeComparison``)."""

    strategy: str
    predicted_t_s: float
    predicted_pos: FloatArray
    predicted_vel_in: FloatArray
    predicted_spin_in: FloatArray
    desired_vel_out: FloatArray
    planned_paddle_vel: FloatArray
    planned_pose: FloatArray
    actual_t_s: float | None
    actual_pos: FloatArray | None
    error_m: float | None
    time_error_s: float | None
    vel_out_error_mps: float | None


class TraceRecord(TypedDict):
    """The traced trial's record (a part of the simulator's ``TrialRecord``)."""

    index: int
    seed: int
    strategy: str
    verdict: str
    legal: bool
    in_play: bool
    reachable: bool
    landing_xy: list[float] | None
    landing_error_m: float | None
    limit_violations: int
    plans: int
    hits: int
    frames: int
    sim_time_s: float
    strike: TraceStrike | None


class TraceSelectionDict(EvaluationDict):
    """The strategy's evaluation behind the last plan, with its tick's time."""

    t_s: float


class TraceDict(TypedDict):
    """``trace_trial``: the record and the trial tick by tick."""

    record: TraceRecord
    t_s: FloatArray
    ball: FloatArray
    frames_delivered: npt.NDArray[np.int64]
    planned_pos: FloatArray
    planned_vel: FloatArray
    executed_pos: FloatArray
    executed_vel: FloatArray
    estimate: FloatArray
    events: list[tuple[float, str]]
    frames: FloatArray
    plan_t_s: FloatArray
    selection: TraceSelectionDict | None


# ---------------------------------------------------------------------- config.rs


class SimSectionDict(TypedDict):
    """``[sim]``."""

    seed: int


class CameraDict(TypedDict):
    """One ``[[vision.cameras]]``."""

    position_m: list[float]
    look_at_m: list[float]
    focal_px: float
    resolution_px: list[int]
    pixel_noise_px: float
    clock_offset_us: float
    exposure_us: float


class VisionSectionDict(TypedDict):
    """``[vision]``."""

    model: Literal["isotropic", "stereo"]
    rate_hz: float
    latency_ms: float
    jitter_ms: float
    noise_mm: float
    drop: float
    outliers: float
    outlier_min_m: float
    outlier_max_m: float
    provides_covariance: bool
    occlusion: bool
    cameras: list[CameraDict]


class StrategySectionDict(TypedDict):
    """``[strategy]``."""

    name: Literal["fuzzy", "margin", "fixed-height", "virtual-plane"]
    height_m: float
    plane_y_m: float


class DemoSectionDict(TypedDict):
    """``[demo]``."""

    limit: int


class RunConfigDict(TypedDict):
    """``parse_config``: every section, missing keys at their defaults. ``[estimator]`` (the
    core's ``EstimatorParams``), ``[randomise]``, ``[ball]``, ``[paddle]``, ``[gantry]``,
    ``[referee]`` and ``[controller]`` pass through by name (nested tables as dicts): a key added in Rust reaches
    Python unchanged."""

    sim: SimSectionDict
    vision: VisionSectionDict
    estimator: dict[str, float | bool]
    randomise: dict[str, float | bool]
    ball: dict[str, Any]
    paddle: dict[str, Any]
    gantry: dict[str, Any]
    referee: dict[str, Any]
    controller: dict[str, Any]
    strategy: StrategySectionDict
    demo: DemoSectionDict


# ---------------------------------------------------------------------- tracks.rs


class TrackDict(TypedDict):
    """A recorded track: times (n,), s; positions (n, 3), m; spins (n, 3) or None."""

    id: str
    t_s: FloatArray
    pos_m: FloatArray
    spin_rad_s: FloatArray | None


class MeasuredBounceDict(TypedDict):
    """A bounce found in a flight."""

    frame: int
    t_s: float
    pos_m: list[float]
    vel_before_m_s: list[float]
    vel_after_m_s: list[float]
    refined: bool


class TableFitDict(TypedDict):
    """The table plane fitted from the recorded bounces, and its transform."""

    height_m: float
    slope_x: float
    slope_y: float
    tilt_deg: float
    tilt_fitted: bool
    bounces_used: int
    bounces_dropped: int
    rms_residual_m: float
    rotation: list[list[float]]
    offset_m: list[float]


class FlightStatsDict(TypedDict):
    """A flight's statistics."""

    frames: int
    duration_s: float
    rate_hz: float
    gaps: int
    missing_frames: int
    max_gap_s: float
    noise_m: list[float]
    noise_windows: int
    bounces: int


class FlightDict(TypedDict):
    """One flight of ``prepare_flights``."""

    track: TrackDict
    source_id: str
    first_frame: int
    bounces: list[MeasuredBounceDict]
    turned: bool
    stats: FlightStatsDict


class PreparedFlightsDict(TypedDict):
    """``prepare_flights``: the flights, the table fit (or None) and the split's counts."""

    flights: list[FlightDict]
    table_fit: TableFitDict | None
    contacts: int
    gap_splits: int
    dropped_short: int
    dropped_frames: int


# --------------------------------------------------------------------- control.rs

PhaseName = Literal["waiting", "tracking", "approach", "follow_through", "return", "estop"]
EventName = Literal["tracking", "planned", "prepositioned", "hit", "abandoned", "home", "estop", "frame_refused"]


class StrikeDict(TypedDict):
    """The strike being executed (frame M for the pose, frame T for the ball)."""

    t_hit_us: int
    pose: list[float]
    paddle_velocity: tuple[float, float, float]
    ball_position: tuple[float, float, float]
    ball_velocity: tuple[float, float, float]
    ball_spin: tuple[float, float, float]
    outgoing_velocity: tuple[float, float, float]
    strategy: str


class Commands(TypedDict):
    """One tick's output. ``reference``: (5, 3) rows X, Y, Z, S, P of ``pos, vel, acc``."""

    phase: PhaseName
    reference: FloatArray
    plan_id: int
    event: EventName | None
    abandon_reason: Literal["unreachable", "lost_frames", "ball_gone"] | None
    strike: StrikeDict | None

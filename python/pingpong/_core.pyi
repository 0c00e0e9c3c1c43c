"""Type stubs of the Rust extension ``pingpong._core`` (f64)."""

import os
from collections.abc import Callable, Sequence
from typing import Literal, Self, final

import numpy as np
import numpy.typing as npt

from pingpong._core_types import (
    BounceDict,
    BounceMapDict,
    Commands,
    CrossingDict,
    EstimateDict,
    EvaluationDict,
    PreparedFlightsDict,
    QualityDict,
    RunConfigDict,
    SelectOptionsDict,
    SpinPriorDict,
    TraceDict,
    TrackDict,
    TrialsDict,
    YangInfoDict,
    YangPlanDict,
)

# The extension's classes are pyo3 classes: not subclassable (@final); their constructors are
# `__new__` (pyo3 #[new]). Defaults that are Rust constants show as `...` in the runtime
# signature, so the stub gives `...` there too, with the value in a comment.

__all__ = [
    "simulate_ball",
    "Predictor",
    "InfeasibleError",
    "yang_plan",
    "yang_paper_params",
    "plan_strike",
    "default_limits",
    "YangPlan",
    "StrikeTrajectory",
    "YANG_PARAM_NAMES",
    "DEFAULT_HOME",
    "DEFAULT_FOLLOW_THROUGH_S",
    "fuzzy_decide",
    "outgoing_velocity",
    "racket_for",
    "select_strike",
    "run_trials",
    "load_states",
    "trace_trial",
    "parse_config",
    "load_tracks",
    "save_tracks",
    "prepare_flights",
    "track_crossing_z",
    "wire_encode",
    "wire_decode",
    "StepGenerator",
    "Controller",
    "__version__",
]

__version__: str

def simulate_ball(
    position: tuple[float, float, float],
    velocity: tuple[float, float, float],
    spin: tuple[float, float, float],
    duration_s: float,
    dt_s: float = 0.001,
) -> npt.NDArray[np.float64]: ...

@final
class Predictor:
    def __new__(
        cls,
        estimator: str = "",
        model: Literal["default", "real-flights-125hz"] = "default",
    ) -> Self: ...
    def bounce_map(self) -> BounceMapDict: ...
    def reset_bounce_map(self) -> None: ...
    def spin_prior(self) -> SpinPriorDict: ...
    def reset_spin_prior(self) -> None: ...
    def noise_sigma_m(self) -> tuple[float, float, float]: ...
    def reset_noise(self) -> None: ...
    def update(
        self, t_s: float, position: tuple[float, float, float]
    ) -> Literal["buffering", "initialized", "accepted", "rejected", "reinitialized", "other"]: ...
    def reset(self) -> None: ...
    def estimate(self) -> EstimateDict | None: ...
    def quality(self) -> QualityDict: ...
    def predict_bounce(self, own_half: bool = True) -> BounceDict | None: ...
    def predict_crossing(
        self, axis: str, value_m: float, direction: str = "rising", after_own_bounce: bool = True
    ) -> CrossingDict | None: ...

# --- planning (crates/py/src/plan.rs) ---

class InfeasibleError(ValueError):
    reason: str | None
    earliest_t_hit_s: float | None

YANG_PARAM_NAMES: list[str]
DEFAULT_HOME: list[float]
DEFAULT_FOLLOW_THROUGH_S: float

def yang_paper_params() -> dict[str, float]: ...

@final
class YangPlan:
    def as_dict(self) -> YangPlanDict: ...
    def info(self) -> YangInfoDict: ...
    def sample_time(self, ts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def sample_length(self, ss: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...

def yang_plan(
    strike_xy: tuple[float, float],
    t_hit_s: float,
    ball_velocity: tuple[float, float, float],
    params: dict[str, float] | None = None,
) -> YangPlan: ...
def default_limits() -> list[list[float]]: ...

@final
class StrikeTrajectory:
    @property
    def t_hit_s(self) -> float: ...
    @property
    def t_stopped_s(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    def sample(
        self, t_s: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def sample_many(
        self, ts: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def pieces(self, axis: int) -> npt.NDArray[np.float64]: ...

def plan_strike(
    current_state: npt.NDArray[np.float64],
    strike_pose: list[float],
    strike_velocity: list[float],
    t_hit_s: float,
    # (5, 4) min, max, vel_max, acc_max, or (5, 5) plus jerk_max (inf = no jerk limit)
    limits: npt.NDArray[np.float64] | None = None,
    home: list[float] | None = None,
    follow_through_s: float = ...,  # DEFAULT_FOLLOW_THROUGH_S (0.02)
) -> StrikeTrajectory: ...

# --- strike (crates/py/src/strike.rs) ---

def fuzzy_decide(
    criteria: npt.NDArray[np.float64], weights: npt.NDArray[np.float64]
) -> tuple[int, npt.NDArray[np.float64]]: ...
def outgoing_velocity(
    hit_point: tuple[float, float, float],
    land_point: tuple[float, float],
    land_speed_xy: float,
    method: str,
    drag: float,
    gravity: float,
    ball_radius: float,
    net_y: float | None,
) -> tuple[tuple[float, float, float], float]: ...
def racket_for(
    v_in: tuple[float, float, float],
    v_out: tuple[float, float, float],
    restitution: float,
    grip: float,
    motion: str,
    check_limits: bool,
) -> tuple[tuple[float, float, float], tuple[float, float, float], float, float]: ...
def select_strike(
    position: tuple[float, float, float],
    velocity: tuple[float, float, float],
    spin: tuple[float, float, float],
    options: SelectOptionsDict,
    limits: npt.NDArray[np.float64] | None = None,
) -> EvaluationDict: ...

# --- simulator trials (crates/py/src/sim.rs) ---

def load_states(path: str | os.PathLike[str]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...

def run_trials(
    states: npt.NDArray[np.float64],
    config: str = "",
    first_index: int = 0,
    threads: int | None = None,
    chunk: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> TrialsDict: ...
def trace_trial(state: Sequence[float], config: str = "", index: int = 0) -> TraceDict: ...

# --- run configuration (crates/py/src/config.rs) ---

def parse_config(text: str) -> RunConfigDict: ...

# --- recorded tracks (crates/py/src/tracks.rs) ---

def load_tracks(path: str) -> tuple[list[TrackDict], list[str]]: ...
def save_tracks(
    path: str,
    tracks: Sequence[
        tuple[str, npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64] | None]
    ],
) -> None: ...
def prepare_flights(
    tracks: Sequence[
        tuple[str, npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64] | None]
    ],
    rotation: Sequence[Sequence[float]],
    offset_m: Sequence[float],
    turn: str = "auto",
    fit_table: bool = False,
    radius_m: float = 0.02,
    max_gap_s: float = 0.1,
    min_speed_m_s: float = 0.5,
    min_flight_frames: int = 8,
    window: int = 7,
) -> PreparedFlightsDict: ...
def track_crossing_z(
    t_s: npt.NDArray[np.float64],
    pos_m: npt.NDArray[np.float64],
    z_m: float,
    after_t_s: float,
    rising: bool = True,
) -> tuple[float, tuple[float, float, float]] | None: ...

# --- pulses (crates/py/src/pulse.rs) ---

@final
class StepGenerator:
    def __new__(
        cls,
        steps_per_unit: float,
        *,
        tick_hz: int = 1_000_000,
        pulse_ticks: int = 2,
        min_interval_ticks: int = 4,
        dir_setup_ticks: int = 2,
        max_step_rate_hz: int = 200_000,
        invert: bool = False,
    ) -> Self: ...
    @property
    def signed_steps_per_unit(self) -> float: ...
    @property
    def step_interval_ticks(self) -> int: ...
    @property
    def reversal_ticks(self) -> int: ...
    def step_times(
        self, trajectory: StrikeTrajectory, axis: int
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.bool_]]: ...

# --- controller (crates/py/src/control.rs) ---

@final
class Controller:
    def __new__(
        cls, strategy: str = "fuzzy", height_m: float = ..., plane_y_m: float = 0.2  # height_m: DEFAULT_STRIKE_HEIGHT_M (0.22)
    ) -> Self: ...
    @property
    def phase(self) -> str: ...
    def tick(
        self, now_us: int, frame: tuple[int, tuple[float, float, float]] | None = None, estop: bool = False
    ) -> Commands: ...
    def plan(self) -> tuple[StrikeTrajectory, int] | None: ...
    def reset(self, now_us: int) -> None: ...

# --- wire protocol (crates/py/src/wire.rs) ---

def wire_encode(message_json: str) -> bytes: ...
def wire_decode(data: bytes) -> list[str]: ...

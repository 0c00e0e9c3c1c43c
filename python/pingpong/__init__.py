"""pingpong: the real-time software of a 5-DOF table-tennis robot, from Python.

The heavy lifting is in the Rust core (``pingpong._core``, f64); this package validates
inputs, converts them to numpy float64, and documents units and frames.

Frames: table frame T (origin at the centre of the table top, x across the 1.525 m width,
y along the 2.74 m length, z up); robot frame M = T shifted by (0, -1.37, 0). SI units.
"""

from __future__ import annotations

from pingpong import sim
from pingpong._core import __version__
from pingpong.ball import simulate_ball
from pingpong.control import Controller
from pingpong.plan import InfeasibleError, StrikeTrajectory, YangPlan, default_limits, plan_strike, yang_plan
from pingpong.predict import Predictor
from pingpong.pulse import StepGenerator
from pingpong.strike import (
    RacketState,
    StrikeEvaluation,
    StrikeOptions,
    StrikePoint,
    StrikeSelection,
    StrikeTables,
    evaluate_strike,
    fuzzy_decide,
    outgoing_velocity,
    racket_for,
    select_strike,
)

__all__ = ["Predictor", "__version__", "sim", "simulate_ball"]
__all__ += ["InfeasibleError", "StrikeTrajectory", "YangPlan", "default_limits", "plan_strike", "yang_plan"]
__all__ += [
    "RacketState",
    "StrikeEvaluation",
    "StrikeOptions",
    "StrikePoint",
    "StrikeSelection",
    "StrikeTables",
    "evaluate_strike",
    "fuzzy_decide",
    "outgoing_velocity",
    "racket_for",
    "select_strike",
]
__all__ += ["Controller", "StepGenerator"]

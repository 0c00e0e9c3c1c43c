"""One traced trial as an MCAP file for Foxglove (``TrialTrace.to_mcap``, ``python -m pingpong
trace --mcap OUT``; ``docs/sweep.md``, "Trial logs").

Written with the Foxglove SDK (``foxglove-sdk``: its well-known schemas, protobuf-encoded, in an
MCAP file); where no well-known schema fits, a JSON channel with its JSON schema. Times are the
trial's world time (s from the launch) as log times from the Unix epoch. Positions are in the
table frame ``T`` (m); the robot frame ``M`` is published as a transform (M = T shifted by
(0, -1.37, 0)); the axes ``X, Y, Z, S, P`` are joints of frame M (m, rad).

Channels (:data:`CHANNELS`):

- ``/tf`` (foxglove.FrameTransform): T -> M, once.
- ``/scene`` (foxglove.SceneUpdate): the table and the net (first message), then the ball and the
  paddle at every tick (the paddle at the executed pose: centre (X, Y - 1.37, Z), normal
  R_z(S) R_x(P) (0, 1, 0)).
- ``/ball/truth`` (foxglove.Point3InFrame): the truth ball's centre at each tick with a ball.
- ``/camera/frames`` (foxglove.Point3InFrame): each delivered frame at its timestamp.
- ``/estimate`` (JSON ``pingpong.Estimate``): the controller's estimate after each tick with a
  track: its frame's time, position, velocity and their largest sigmas.
- ``/strike/candidates`` (foxglove.SceneUpdate): at the last plan's tick, the stage-1 candidates
  (green: feasible, red: refused), the stage-2 points and the selected strike point.
- ``/strike/selected`` (JSON ``pingpong.Strike``): the controller's strike against the actual hit.
- ``/axes/planned``, ``/axes/executed`` (foxglove.JointStates): the controller's reference and the
  simulated gantry's joints at each tick (position, velocity).
- ``/controller/events`` (foxglove.Log): the controller's events (tracking, planned, hit, ...) and
  the referee's verdict at the end.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pingpong import _files

if TYPE_CHECKING:
    from pingpong.sim import TrialTrace

#: Topic -> schema name of every channel written.
CHANNELS = {
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/ball/truth": "foxglove.Point3InFrame",
    "/camera/frames": "foxglove.Point3InFrame",
    "/estimate": "pingpong.Estimate",
    "/strike/candidates": "foxglove.SceneUpdate",
    "/strike/selected": "pingpong.Strike",
    "/axes/planned": "foxglove.JointStates",
    "/axes/executed": "foxglove.JointStates",
    "/controller/events": "foxglove.Log",
}
#: The install hint when the SDK is missing.
MCAP_HINT = "MCAP trial logs need the Foxglove SDK: pip install '.[mcap]' (or pip install foxglove-sdk)"

#: Frame M's origin in frame T, m.
ROBOT_OFFSET_Y_M = -1.37
AXIS_NAMES = ("X", "Y", "Z", "S", "P")
BALL_RADIUS_M = 0.02
PADDLE_RADIUS_M = 0.075
PADDLE_THICKNESS_M = 0.01

_VEC3 = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_ESTIMATE_SCHEMA = {
    "title": "pingpong.Estimate",
    "type": "object",
    "properties": {
        "frame_t_s": {"type": "number", "description": "world time of the estimate's newest frame, s"},
        "position_m": {**_VEC3, "description": "ball centre, frame T, m"},
        "velocity_mps": {**_VEC3, "description": "ball velocity, frame T, m/s"},
        "pos_sigma_m": {"type": "number", "description": "largest per-axis position sigma, m"},
        "vel_sigma_mps": {"type": "number", "description": "largest per-axis velocity sigma, m/s"},
    },
}
_STRIKE_SCHEMA = {
    "title": "pingpong.Strike",
    "type": "object",
    "properties": {
        "strategy": {"type": "string"},
        "verdict": {"type": "string"},
        "predicted_t_s": {"type": "number"},
        "predicted_pos_m": _VEC3,
        "planned_pose": {"type": "array", "items": {"type": "number"}, "description": "X, Y, Z (m), S, P (rad), frame M"},
        "actual_t_s": {"type": ["number", "null"]},
        "actual_pos_m": {"anyOf": [_VEC3, {"type": "null"}]},
        "error_m": {"type": ["number", "null"]},
        "time_error_s": {"type": ["number", "null"]},
    },
}


def available() -> bool:
    """Whether the Foxglove SDK can be imported."""
    import importlib.util

    return importlib.util.find_spec("foxglove") is not None


def _ns(t_s: float) -> int:
    return max(0, round(t_s * 1e9))


def _paddle_quaternion(s_rad: float, p_rad: float) -> tuple[float, float, float, float]:
    """q_z(S) q_x(P - 90 deg): the cylinder's axis (local z) along the paddle's normal
    R_z(S) R_x(P) (0, 1, 0). Returns (x, y, z, w)."""
    a, b = 0.5 * s_rad, 0.5 * (p_rad - math.pi / 2)
    cz, sz, cx, sx = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    return (cz * sx, sz * sx, cx * sz, cz * cx)


def _xyz(v: Any) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def write_mcap(trace: TrialTrace, path: Path) -> Path:
    """Writes ``trace`` to ``path`` (MCAP, atomically: a temporary file in the same directory
    renamed into place); returns ``path``.

    Raises:
        ImportError: the Foxglove SDK is not installed (:data:`MCAP_HINT`).
        OSError: the file cannot be written.
    """
    if not available():
        raise ImportError(MCAP_HINT)
    import foxglove
    from foxglove import channels as ch
    from foxglove import messages as m

    path = Path(path)
    with _files.atomic(path) as tmp:
        ctx = foxglove.Context()
        writer = foxglove.open_mcap(str(tmp), allow_overwrite=True, context=ctx)
        try:
            _log(trace, ctx, ch, m, foxglove)
        finally:
            writer.close()
    return path


def _log(trace: TrialTrace, ctx: Any, ch: Any, m: Any, foxglove: Any) -> None:
    def stamp(t_s: float) -> Any:
        ns = _ns(t_s)
        return m.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def vec(x: float, y: float, z: float) -> Any:
        return m.Vector3(x=float(x), y=float(y), z=float(z))

    def pose(x: float, y: float, z: float, q: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> Any:
        return m.Pose(position=vec(x, y, z), orientation=m.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))

    def color(r: float, g: float, b: float, a: float = 1.0) -> Any:
        return m.Color(r=r, g=g, b=b, a=a)

    def sphere(q: Any, d: float, c: Any) -> Any:
        return m.SpherePrimitive(pose=pose(float(q[0]), float(q[1]), float(q[2])), size=vec(d, d, d), color=c)

    tf = ch.FrameTransformChannel("/tf", context=ctx)
    scene = ch.SceneUpdateChannel("/scene", context=ctx)
    truth = ch.Point3InFrameChannel("/ball/truth", context=ctx)
    frames = ch.Point3InFrameChannel("/camera/frames", context=ctx)
    estimate = foxglove.Channel("/estimate", schema=_ESTIMATE_SCHEMA, context=ctx)
    candidates = ch.SceneUpdateChannel("/strike/candidates", context=ctx)
    selected = foxglove.Channel("/strike/selected", schema=_STRIKE_SCHEMA, context=ctx)
    planned = ch.JointStatesChannel("/axes/planned", context=ctx)
    executed = ch.JointStatesChannel("/axes/executed", context=ctx)
    events = ch.LogChannel("/controller/events", context=ctx)

    t0 = float(trace.t_s[0]) if len(trace.t_s) else 0.0
    tf.log(
        m.FrameTransform(timestamp=stamp(t0), parent_frame_id="T", child_frame_id="M",
                         translation=vec(0.0, ROBOT_OFFSET_Y_M, 0.0), rotation=m.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
        log_time=_ns(t0),
    )  # fmt: skip
    table = m.SceneEntity(
        timestamp=stamp(t0), frame_id="T", id="table",
        cubes=[m.CubePrimitive(pose=pose(0.0, 0.0, -0.015), size=vec(1.525, 2.74, 0.03), color=color(0.1, 0.35, 0.6))],
    )  # fmt: skip
    net = m.SceneEntity(
        timestamp=stamp(t0), frame_id="T", id="net",
        cubes=[m.CubePrimitive(pose=pose(0.0, 0.0, 0.07625), size=vec(1.83, 0.01, 0.1525), color=color(0.9, 0.9, 0.9, 0.6))],
    )  # fmt: skip
    for k, t in enumerate(trace.t_s):
        t = float(t)
        ts = stamp(t)
        x, y, z, s, p = (float(v) for v in trace.executed_pos[k])
        paddle = m.SceneEntity(
            timestamp=ts, frame_id="T", id="paddle",
            cylinders=[m.CylinderPrimitive(pose=pose(x, y + ROBOT_OFFSET_Y_M, z, _paddle_quaternion(s, p)),
                                           size=vec(2 * PADDLE_RADIUS_M, 2 * PADDLE_RADIUS_M, PADDLE_THICKNESS_M),
                                           bottom_scale=1.0, top_scale=1.0, color=color(0.8, 0.1, 0.1))],
        )  # fmt: skip
        entities = [table, net] if k == 0 else []
        entities.append(paddle)
        b = trace.ball_xyz[k]
        deletions = []
        if np.all(np.isfinite(b)):
            entities.append(m.SceneEntity(timestamp=ts, frame_id="T", id="ball", spheres=[sphere(b, 2 * BALL_RADIUS_M, color(1.0, 0.55, 0.0))]))
            truth.log(m.Point3InFrame(timestamp=ts, frame_id="T", point=m.Point3(x=float(b[0]), y=float(b[1]), z=float(b[2]))), log_time=_ns(t))
        elif k > 0 and np.all(np.isfinite(trace.ball_xyz[k - 1])):
            deletions.append(m.SceneEntityDeletion(timestamp=ts, type=m.SceneEntityDeletionType.MatchingId, id="ball"))
        scene.log(m.SceneUpdate(deletions=deletions, entities=entities), log_time=_ns(t))
        for channel, pos, vel in ((planned, trace.planned_pos, trace.planned_vel), (executed, trace.executed_pos, trace.executed_vel)):
            joints = [m.JointState(name=n, position=float(pos[k, i]), velocity=float(vel[k, i])) for i, n in enumerate(AXIS_NAMES)]
            channel.log(m.JointStates(timestamp=ts, joints=joints), log_time=_ns(t))
        e = trace.estimate[k]
        if np.isfinite(e[0]):
            msg = {"frame_t_s": float(e[0]), "position_m": _xyz(e[1:4]), "velocity_mps": _xyz(e[4:7]),
                   "pos_sigma_m": float(e[7]), "vel_sigma_mps": float(e[8])}  # fmt: skip
            estimate.log(json.dumps(msg).encode(), log_time=_ns(t))
    for f in trace.frames:
        frames.log(m.Point3InFrame(timestamp=stamp(float(f[0])), frame_id="T", point=m.Point3(x=float(f[1]), y=float(f[2]), z=float(f[3]))), log_time=_ns(float(f[0])))
    for t, name in trace.events:
        events.log(m.Log(timestamp=stamp(t), level=m.LogLevel.Info, message=name, name="controller"), log_time=_ns(t))
    t_end = float(trace.t_s[-1]) if len(trace.t_s) else t0
    events.log(m.Log(timestamp=stamp(t_end), level=m.LogLevel.Info, message=f"verdict: {trace.verdict}", name="referee"), log_time=_ns(t_end))
    if trace.selection is not None and trace.selection_t_s is not None:
        t_sel = trace.selection_t_s
        tab = trace.selection.tables
        ents = []
        for i, (q, ok) in enumerate(zip(tab.candidate_positions, tab.feasible)):
            c = color(0.1, 0.8, 0.2) if ok else color(0.9, 0.1, 0.1)
            ents.append(m.SceneEntity(timestamp=stamp(t_sel), frame_id="T", id=f"candidate-{i}", spheres=[sphere(q, 0.015, c)]))
        for i, q in enumerate(tab.stage2_positions):
            ents.append(m.SceneEntity(timestamp=stamp(t_sel), frame_id="T", id=f"stage2-{i}", spheres=[sphere(q, 0.01, color(0.2, 0.4, 1.0))]))
        if trace.selection.strike is not None:
            q = trace.selection.strike.position
            ents.append(m.SceneEntity(timestamp=stamp(t_sel), frame_id="T", id="selected", spheres=[sphere(q, 0.045, color(1.0, 0.85, 0.0, 0.7))]))
        candidates.log(m.SceneUpdate(entities=ents), log_time=_ns(t_sel))
    st = trace.strike
    if st is not None:
        actual = st["actual_pos"]
        msg = {
            "strategy": trace.strategy, "verdict": trace.verdict, "predicted_t_s": float(st["predicted_t_s"]),
            "predicted_pos_m": _xyz(st["predicted_pos"]), "planned_pose": [float(v) for v in st["planned_pose"]],
            "actual_t_s": st["actual_t_s"], "actual_pos_m": None if actual is None else _xyz(actual),
            "error_m": st["error_m"], "time_error_s": st["time_error_s"],
        }  # fmt: skip
        t_pred = float(st["predicted_t_s"])
        selected.log(json.dumps(msg).encode(), log_time=_ns(t_pred))

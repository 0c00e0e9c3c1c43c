"""Recorded ball tracks: load real camera frames, move them into the table frame T, cut them into
flights, measure them (``docs/real-flights.md``).

The work is done by the Rust loader ``pingpong_sim::tracks`` (through ``pingpong._core``):

- :func:`load` / :func:`save`: CSV (a header: an id column ``id``/``track_id``/``shot_id``/
  ``flight_id``, a time column ``t_s`` in seconds, ``x_m``/``x_mm`` etc. with the unit in the name,
  optional ``wx_rad_s, wy_rad_s, wz_rad_s``) and the project's JSON format. A bad file raises
  ``ValueError`` naming its line; nothing is half-loaded.
- :func:`flights`: a rigid transform ``p -> R p + offset``, the split of rally recordings at paddle
  contacts (reversals of vy), the table bounces (z minima) of each flight with their sub-frame
  time and point, ``fit_table`` (the table plane from the bounces, applied so that the table top
  is z = 0), and the 180 degree turn about z that makes each flight travel toward the robot
  (-y); each flight carries its statistics (frame rate, gaps, noise from local quadratic fits).
- :func:`crossing_z`: where a measured track crosses a height, interpolated between frames.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from pingpong import _core
from pingpong._core_types import TrackDict
from pingpong._validate import FloatArray, as_float, as_float_array

TurnMode = Literal["never", "always", "auto"]


@dataclass(frozen=True)
class Track:
    """One recorded track: ``t_s`` (n,) strictly increasing, ``pos_m`` (n, 3) ball centres, and
    ``spin_rad_s`` (n, 3) when the recording has spin. SI units."""

    id: str
    t_s: FloatArray
    pos_m: FloatArray
    spin_rad_s: FloatArray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise TypeError("Track.id must be a non-empty str")
        t = as_float_array(self.t_s, "t_s", (None,))
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "pos_m", as_float_array(self.pos_m, "pos_m", (len(t), 3)))
        if self.spin_rad_s is not None:
            object.__setattr__(self, "spin_rad_s", as_float_array(self.spin_rad_s, "spin_rad_s", (len(t), 3)))

    @property
    def frames(self) -> FloatArray:
        """The frames as an (n, 4) array ``t_s, x, y, z`` (what :meth:`pingpong.Predictor.feed` takes)."""
        return np.column_stack([self.t_s, self.pos_m])

    def __len__(self) -> int:
        return len(self.t_s)


@dataclass(frozen=True)
class Bounce:
    """A table bounce measured in a flight: the frame with the lowest z, and the touch time and
    ball centre where the quadratic fits of the frames before and after it meet (``refined``;
    else the frame itself), with the velocities just before and after from gravity-constrained
    fits of up to 8 frames on each side (drag neglected)."""

    frame: int
    t_s: float
    pos_m: FloatArray
    vel_before_m_s: FloatArray
    vel_after_m_s: FloatArray
    refined: bool


@dataclass(frozen=True)
class Stats:
    """A flight's statistics: frame rate (1 / median interval), gaps (intervals > 1.5 median),
    and the noise per axis from the residuals of local quadratic fits away from bounces."""

    frames: int
    duration_s: float
    rate_hz: float
    gaps: int
    missing_frames: int
    max_gap_s: float
    noise_m: FloatArray
    noise_windows: int
    bounces: int


@dataclass(frozen=True)
class Flight:
    """One flight (between two paddle contacts) in frame T: its track (id ``source`` or
    ``source#k``), where it came from, its bounces, whether it was turned, its statistics."""

    track: Track
    source_id: str
    first_frame: int
    bounces: list[Bounce]
    turned: bool
    stats: Stats


@dataclass(frozen=True)
class TableFit:
    """The table plane fitted to the bounces: table-top height at x = y = 0 and slopes in the
    input frame, tilt, the fit's bounces and residual, and the applied transform
    ``p -> rotation @ p + offset_m`` (after the input transform)."""

    height_m: float
    slope_x: float
    slope_y: float
    tilt_deg: float
    tilt_fitted: bool
    bounces_used: int
    bounces_dropped: int
    rms_residual_m: float
    rotation: FloatArray
    offset_m: FloatArray


@dataclass(frozen=True)
class FlightSet:
    """The flights of a recording and what the split did: paddle contacts found, gaps that
    ended a flight, short pieces dropped and the frames left out (pieces and turning frames)."""

    flights: list[Flight]
    table_fit: TableFit | None
    contacts: int
    gap_splits: int
    dropped_short: int
    dropped_frames: int


def _a(x: Any) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def _track(d: TrackDict) -> Track:
    return Track(d["id"], d["t_s"], d["pos_m"], d["spin_rad_s"])


def _path(path: str | os.PathLike[str], name: str = "path") -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name} must be a str or a path, not {type(path).__name__}")
    return os.fspath(path)


def load(path: str | os.PathLike[str]) -> list[Track]:
    """Reads a ``.csv`` or ``.json`` track file (SI units, the recording's frame).

    Raises:
        ValueError: a malformed file (the message names the line), an unknown extension.
        OSError: the file cannot be read.
    """
    tracks, _ignored = _core.load_tracks(_path(path))
    return [_track(d) for d in tracks]


def ignored_columns(path: str | os.PathLike[str]) -> list[str]:
    """The columns of a CSV track file that :func:`load` does not use."""
    _tracks, ignored = _core.load_tracks(_path(path))
    return ignored


def _as_tracks(tracks: Any) -> list[Track]:
    if isinstance(tracks, Track):
        return [tracks]
    if isinstance(tracks, (str, bytes)) or not hasattr(tracks, "__iter__"):
        raise TypeError(f"tracks must be a Track or a sequence of Track, not {type(tracks).__name__}")
    out = list(tracks)
    if not out:
        raise ValueError("tracks is empty")
    for t in out:
        if not isinstance(t, Track):
            raise TypeError(f"tracks must hold Track objects, got {type(t).__name__}")
    return out


def _core_tracks(tracks: list[Track]) -> list[tuple[str, FloatArray, FloatArray, FloatArray | None]]:
    return [(t.id, t.t_s, t.pos_m, t.spin_rad_s) for t in tracks]


def save(path: str | os.PathLike[str], tracks: Track | list[Track]) -> Path:
    """Writes tracks to ``path`` (``.csv`` in metres, or ``.json``); returns the path.

    Raises:
        ValueError: an unknown extension, duplicate ids, tracks that break the invariants, or a
            CSV mixing tracks with and without spin.
    """
    p = _path(path)
    _core.save_tracks(p, _core_tracks(_as_tracks(tracks)))
    return Path(p)


def _turn(turn: Any) -> TurnMode:
    if turn not in ("never", "always", "auto"):
        raise ValueError(f"turn must be 'never', 'always' or 'auto', got {turn!r}")
    out: TurnMode = turn
    return out


def flights(
    tracks: Track | list[Track] | str | os.PathLike[str],
    *,
    rotation: Any = None,
    offset_m: Any = None,
    turn: TurnMode = "auto",
    fit_table: bool = False,
    radius_m: float = 0.02,
    max_gap_s: float = 0.1,
    min_speed_m_s: float = 0.5,
    min_flight_frames: int = 8,
    window: int = 7,
) -> FlightSet:
    """The flights of a recording (a path or tracks) in frame T.

    Order: the rigid transform ``p -> rotation @ p + offset_m`` (default identity), the split at
    paddle contacts and long gaps (``max_gap_s``), the table fit (``fit_table``: the plane of the
    bounces, applied so that the table top is z = 0 and a bounce's ball centre z = ``radius_m``),
    then the 180 degree turn about z (``turn``: ``"auto"`` turns each flight that travels toward
    +y, ``"always"``, ``"never"``). Spins are rotated with the positions.

    Raises:
        ValueError: bad options, a rotation that is not proper orthonormal, no bounce to fit.
        TypeError: non-numeric input.
    """
    if isinstance(tracks, (str, os.PathLike)):
        tracks = load(tracks)
    ts = _as_tracks(tracks)
    rot = np.eye(3) if rotation is None else as_float_array(rotation, "rotation", (3, 3))
    off = np.zeros(3) if offset_m is None else as_float_array(offset_m, "offset_m", (3,))
    if not isinstance(fit_table, bool):
        raise TypeError("fit_table must be a bool")
    for name, v in (("min_flight_frames", min_flight_frames), ("window", window)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise TypeError(f"{name} must be an int, not {type(v).__name__}")
    if min_flight_frames < 1:
        raise ValueError(f"min_flight_frames must be >= 1, got {min_flight_frames}")
    d = _core.prepare_flights(
        _core_tracks(ts),
        [[float(x) for x in row] for row in rot],
        [float(x) for x in off],
        _turn(turn),
        fit_table,
        as_float(radius_m, "radius_m", positive=True),
        as_float(max_gap_s, "max_gap_s", positive=True),
        as_float(min_speed_m_s, "min_speed_m_s"),
        int(min_flight_frames),
        int(window),
    )
    fl = []
    for f in d["flights"]:
        s = f["stats"]
        fl.append(
            Flight(
                track=_track(f["track"]),
                source_id=f["source_id"],
                first_frame=f["first_frame"],
                bounces=[
                    Bounce(b["frame"], b["t_s"], _a(b["pos_m"]), _a(b["vel_before_m_s"]), _a(b["vel_after_m_s"]), b["refined"])
                    for b in f["bounces"]
                ],
                turned=f["turned"],
                stats=Stats(
                    frames=s["frames"],
                    duration_s=s["duration_s"],
                    rate_hz=s["rate_hz"],
                    gaps=s["gaps"],
                    missing_frames=s["missing_frames"],
                    max_gap_s=s["max_gap_s"],
                    noise_m=_a(s["noise_m"]),
                    noise_windows=s["noise_windows"],
                    bounces=s["bounces"],
                ),
            )
        )
    tf = d["table_fit"]
    table = None
    if tf is not None:
        table = TableFit(
            height_m=tf["height_m"],
            slope_x=tf["slope_x"],
            slope_y=tf["slope_y"],
            tilt_deg=tf["tilt_deg"],
            tilt_fitted=tf["tilt_fitted"],
            bounces_used=tf["bounces_used"],
            bounces_dropped=tf["bounces_dropped"],
            rms_residual_m=tf["rms_residual_m"],
            rotation=_a(tf["rotation"]),
            offset_m=_a(tf["offset_m"]),
        )
    return FlightSet(fl, table, d["contacts"], d["gap_splits"], d["dropped_short"], d["dropped_frames"])


def crossing_z(track: Track, z_m: float, after_t_s: float, rising: bool = True) -> tuple[float, FloatArray] | None:
    """The first crossing of ``z = z_m`` by the measured track after ``after_t_s`` (rising or
    falling): ``(t_s, position)`` linearly interpolated between the two frames around it, or
    None."""
    if not isinstance(track, Track):
        raise TypeError(f"track must be a Track, not {type(track).__name__}")
    c = _core.track_crossing_z(track.t_s, track.pos_m, as_float(z_m, "z_m"), as_float(after_t_s, "after_t_s"), bool(rising))
    if c is None:
        return None
    return c[0], _a(c[1])

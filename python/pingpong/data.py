"""Real ball states (DeepMind's open data set, CC-BY 4.0; a subset ships in ``data/deepmind``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pingpong._validate import FloatArray

_KEYS = ("pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z", "w_vel_x", "w_vel_y", "w_vel_z")


def default_states_path(name: str = "rallies-1000.json") -> Path:
    """The committed subset ``data/deepmind/<name>``, searched from the working directory up."""
    here = Path.cwd().resolve()
    for d in (here, *here.parents):
        p = d / "data" / "deepmind" / name
        if p.is_file():
            return p
    raise FileNotFoundError(f"data/deepmind/{name} not found from {here}; pass a path")


def load_states(path: str | Path) -> tuple[np.ndarray, FloatArray]:
    """Loads a DeepMind ball-state JSON file.

    Returns:
        ``(ids, states)``: int64 ids (N,) and float64 states (N, 9): position (m),
        velocity (m/s), angular velocity (rad/s), table frame T.

    Raises:
        ValueError: not a list of complete, finite states.
    """
    with open(path, encoding="utf-8") as f:
        raw = json.load(f)
    if not isinstance(raw, list) or not raw:
        raise ValueError(f"{path}: expected a non-empty JSON list of states")
    try:
        ids = np.array([int(r["id"]) for r in raw], dtype=np.int64)
        states = np.array([[float(r[k]) for k in _KEYS] for r in raw], dtype=np.float64)
    except (KeyError, TypeError, ValueError, OverflowError) as e:  # OverflowError: int(inf)
        raise ValueError(f"{path}: malformed state: {e}") from e
    if not np.all(np.isfinite(states)):
        raise ValueError(f"{path}: non-finite values")
    return ids, states

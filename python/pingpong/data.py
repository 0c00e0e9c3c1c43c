"""Real ball states (DeepMind's open data set, CC-BY 4.0; a subset ships in ``data/deepmind``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pingpong import _core
from pingpong._validate import FloatArray

#: The fields of a state in the file, after ``id`` (position, velocity, spin; frame T, SI).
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
    """Loads a DeepMind ball-state JSON file with the simulator's strict loader (the one
    ``pingpong-sim --states`` uses): every field present and a JSON number (an integer id),
    no other field, every state in its physical range (``docs/simulator.md``).

    Returns:
        ``(ids, states)``: int64 ids (N,) and float64 states (N, 9): position (m),
        velocity (m/s), angular velocity (rad/s), table frame T.

    Raises:
        OSError: the file cannot be read (missing, not a regular file, over 256 MiB).
        ValueError: not a list of complete states in range (the message names the state).
    """
    ids, states = _core.load_states(Path(path))
    return ids, states

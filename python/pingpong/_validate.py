"""Input validation shared by the package: numpy float64 out, ValueError/TypeError in."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def as_float_array(x: Any, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    """Converts ``x`` to a C-contiguous float64 array of ``shape`` (None = any length).

    Raises TypeError for non-numeric input and ValueError for a wrong shape, an empty
    array or a non-finite value.
    """
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be numeric, not {type(x).__name__}")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as e:  # ragged nested lists
        raise ValueError(f"{name} is not a regular array: {e}") from e
    # Kinds f, i, u only: not bool, complex, object, strings, nor timedelta64 (which numpy
    # counts as an integer subtype).
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a real numeric array, got dtype {arr.dtype}")
    # Not np.ascontiguousarray: it turns a 0-d array into shape (1,).
    arr = np.asarray(arr, dtype=np.float64, order="C")
    if arr.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(arr.shape, shape)
    ):
        want_s = "(" + ", ".join("n" if w is None else str(w) for w in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ValueError(f"{name} must have shape {want_s}, got {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def as_float(x: Any, name: str, *, positive: bool = False) -> float:
    """Converts a real scalar to float; rejects NaN/inf (and values <= 0 when ``positive``)."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"{name} must be a real number, not {type(x).__name__}")
    try:
        v = float(x)
    except OverflowError:  # an int (or Fraction) beyond the float range
        raise ValueError(f"{name} must be finite, got an integer too large for a float") from None
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    if positive and v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {v}")
    return v


def vec3(x: Any, name: str) -> tuple[float, float, float]:
    """A finite 3-vector as a tuple of floats."""
    a = as_float_array(x, name, (3,))
    return (float(a[0]), float(a[1]), float(a[2]))

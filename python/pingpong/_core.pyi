"""Type stubs of the Rust extension ``pingpong._core`` (f64)."""

import numpy as np
import numpy.typing as npt

__version__: str

def simulate_ball(
    position: tuple[float, float, float],
    velocity: tuple[float, float, float],
    spin: tuple[float, float, float],
    duration_s: float,
    dt_s: float = 0.001,
) -> npt.NDArray[np.float64]: ...

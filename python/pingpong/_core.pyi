"""Type stubs of the Rust extension ``pingpong._core`` (f64)."""

from typing import Any, Literal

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

class Predictor:
    def __init__(
        self, meas_sigma_m: float = 0.002, gate_chi2: float = 16.27, time_jitter_sigma_s: float = 0.0003
    ) -> None: ...
    def update(
        self, t_s: float, position: tuple[float, float, float]
    ) -> Literal["buffering", "initialized", "accepted", "rejected", "reinitialized", "other"]: ...
    def reset(self) -> None: ...
    def estimate(self) -> dict[str, Any] | None: ...
    def quality(self) -> dict[str, Any]: ...
    def predict_bounce(self, own_half: bool = True) -> dict[str, Any] | None: ...
    def predict_crossing(
        self, axis: str, value_m: float, direction: str = "rising", after_own_bounce: bool = True
    ) -> dict[str, Any] | None: ...

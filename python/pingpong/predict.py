"""Ball-state estimation and prediction from timestamped stereo frames.

:class:`Predictor` wraps the core's EKF on ``[p, v, omega]`` (see ``docs/estimation.md``):
feed it frames ``(t_s, xyz)`` (table frame T, seconds, metres), read the estimate, its
quality, and the predicted bounce and plane crossings.
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from pingpong import _core
from pingpong._validate import FloatArray, as_float, as_float_array, vec3
from pingpong.config import config_toml

Outcome = Literal["buffering", "initialized", "accepted", "rejected", "reinitialized", "other"]


@dataclass(frozen=True)
class Estimate:
    """The ball's estimated state at ``t_s`` (frame T, SI units) with its uncertainty."""

    t_s: float
    position: FloatArray
    velocity: FloatArray
    spin: FloatArray
    pos_sigma_m: float
    vel_sigma_m_s: float
    spin_sigma_rad_s: float
    contact_left_s: float


@dataclass(frozen=True)
class Quality:
    """The estimator's account of its estimate (``usable``: good enough to act on)."""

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


@dataclass(frozen=True)
class Bounce:
    """A predicted table bounce: touch time and point, and the state right after it."""

    t_s: float
    time_left_s: float
    point: FloatArray
    velocity_before: FloatArray
    position: FloatArray
    velocity: FloatArray
    spin: FloatArray
    takeoff_t_s: float


@dataclass(frozen=True)
class Crossing:
    """A predicted plane crossing: time, time left from the estimate, state there."""

    t_s: float
    time_left_s: float
    position: FloatArray
    velocity: FloatArray
    spin: FloatArray
    bounces: int


def _a(x: Any) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


@dataclass(frozen=True)
class BounceMap:
    """The table-bounce map a :class:`Predictor` uses (``ball/bounce.rs``)."""

    restitution: float
    friction: float
    alpha_max: float
    #: Bounces it was learned from (0: the model's own map).
    learned_from: int


@dataclass(frozen=True)
class SpinPrior:
    """The spin prior a :class:`Predictor` learned (``estimate/spin_prior.rs``)."""

    #: Bounces it was learned from.
    learned_from: int
    #: Mean per ball axis (topspin, sidespin, about the velocity), rad/s; None before learned.
    mean_rad_s: FloatArray | None
    #: σ per ball axis, rad/s; None before learned.
    sigma_rad_s: FloatArray | None


class Predictor:
    """EKF ball-state estimator over the core's flight and bounce model (f64).

    Args:
        meas_sigma_m: standard deviation of each measured coordinate, m (default 2 mm).
        gate_chi2: outlier gate on the normalised innovation squared (chi2, 3 dof; default
            16.27).
        time_jitter_sigma_s: standard deviation of the frames' timestamp error, s (default
            0.3 ms).
        model: the ball model, ``"default"`` (matched to MuJoCo) or ``"real-flights-125hz"``
            (the bounce fitted to the real flights of ``data/real-flights-125hz``).
        learn_bounce: learn the table's bounce (restitution and tangential impulse) from
            the bounces seen, across :meth:`reset` (default off; ``docs/estimation.md``).
        learn_spin_prior: learn the incoming balls' spin (mean and spread in the ball's
            axes) from the bounces seen, as the prior of the next flight's spin, across
            :meth:`reset` (default on; ``docs/estimation.md``, "The learned spin prior";
            :meth:`reset_spin_prior` forgets it).
        estimator: any keys of the run configuration's ``[estimator]`` section
            (``docs/config.md``; e.g. ``{"accel_noise_psd": 0.05, "reinit_after": 6}``), the
            others at their defaults. A key may be given here or as a keyword above, not both.

    Raises:
        TypeError: a parameter of the wrong type, ``estimator`` not a mapping.
        ValueError: non-finite or out-of-range parameters (the message names the
            ``estimator.`` key), an unknown key or model, a key given twice.
    """

    def __init__(
        self,
        meas_sigma_m: float | None = None,
        gate_chi2: float | None = None,
        time_jitter_sigma_s: float | None = None,
        model: Literal["default", "real-flights-125hz"] = "default",
        learn_bounce: bool | None = None,
        learn_spin_prior: bool | None = None,
        estimator: Mapping[str, Any] | None = None,
    ) -> None:
        if estimator is not None and not isinstance(estimator, Mapping):
            raise TypeError(f"estimator must be a mapping of [estimator] keys, not {type(estimator).__name__}")
        keys: dict[str, Any] = dict(estimator or {})
        named: dict[str, Any] = {}
        for name, flag in (("learn_bounce", learn_bounce), ("learn_spin_prior", learn_spin_prior)):
            if flag is not None:
                if not isinstance(flag, bool):
                    raise TypeError(f"{name} must be a bool, got {type(flag).__name__}")
                named[name] = flag
        for name, val, positive in (
            ("meas_sigma_m", meas_sigma_m, True),
            ("gate_chi2", gate_chi2, True),
            ("time_jitter_sigma_s", time_jitter_sigma_s, False),
        ):
            if val is not None:
                named[name] = as_float(val, name, positive=positive)
        for name, val in named.items():
            if name in keys:
                raise ValueError(f"{name} is given both as a keyword and in estimator")
            keys[name] = val
        if not isinstance(model, str):
            raise TypeError(f"model must be a str, got {type(model).__name__}")
        self._p = _core.Predictor(config_toml({"estimator": keys}), model)

    def bounce_map(self) -> BounceMap:
        """The bounce map in use: learned from ``learned_from`` bounces, or the model's."""
        return BounceMap(**self._p.bounce_map())

    def reset_bounce_map(self) -> None:
        """Forgets the learned bounce (a new table); the adapted noise is kept."""
        self._p.reset_bounce_map()

    def spin_prior(self) -> SpinPrior:
        """The learned spin prior: ``learned_from`` bounces, and once learned its mean and σ
        per ball axis (topspin, sidespin, about the velocity), rad/s."""
        d = self._p.spin_prior()
        return SpinPrior(
            learned_from=d["learned_from"],
            mean_rad_s=None if d["mean_rad_s"] is None else np.asarray(d["mean_rad_s"], dtype=np.float64),
            sigma_rad_s=None if d["sigma_rad_s"] is None else np.asarray(d["sigma_rad_s"], dtype=np.float64),
        )

    def reset_spin_prior(self) -> None:
        """Forgets the learned spin prior (another opponent); the rest is kept."""
        self._p.reset_spin_prior()

    def noise_sigma_m(self) -> FloatArray:
        """The measurement noise σ per axis of frame T as adapted so far (the configured
        ``meas_sigma_m`` before any adaptation), m."""
        return np.asarray(self._p.noise_sigma_m(), dtype=np.float64)

    def reset_noise(self) -> None:
        """Forgets the adapted measurement noise (another camera); the rest is kept."""
        self._p.reset_noise()

    def update(self, t_s: float, position: Any) -> Outcome:
        """Feeds one frame: time ``t_s`` (s, >= 0, increasing), ball centre (3,) in frame T."""
        out: Outcome = self._p.update(as_float(t_s, "t_s"), vec3(position, "position"))
        return out

    def feed(self, frames: Any) -> list[Outcome]:
        """Feeds an (N, 4) array of frames ``t_s, x, y, z`` in time order."""
        arr = as_float_array(frames, "frames", (None, 4))
        return [self.update(float(r[0]), r[1:4]) for r in arr]

    def reset(self) -> None:
        """Drops the track (a new flight); the adapted noise and the learned bounce are kept."""
        self._p.reset()

    def estimate(self) -> Estimate | None:
        """The current estimate, or None before the first one."""
        d = self._p.estimate()
        if d is None:
            return None
        return Estimate(
            t_s=d["t_s"],
            position=_a(d["position"]),
            velocity=_a(d["velocity"]),
            spin=_a(d["spin"]),
            pos_sigma_m=d["pos_sigma_m"],
            vel_sigma_m_s=d["vel_sigma_m_s"],
            spin_sigma_rad_s=d["spin_sigma_rad_s"],
            contact_left_s=d["contact_left_s"],
        )

    def quality(self) -> Quality:
        """The estimator's quality measure."""
        return Quality(**self._p.quality())

    def predict_bounce(self, own_half: bool = True) -> Bounce | None:
        """The predicted bounce (``own_half``: the first on the robot's half, y < 0)."""
        d = self._p.predict_bounce(bool(own_half))
        if d is None:
            return None
        return Bounce(
            t_s=d["t_s"],
            time_left_s=d["time_left_s"],
            point=_a(d["point"]),
            velocity_before=_a(d["velocity_before"]),
            position=_a(d["position"]),
            velocity=_a(d["velocity"]),
            spin=_a(d["spin"]),
            takeoff_t_s=d["takeoff_t_s"],
        )

    def predict_crossing(
        self,
        axis: Literal["z", "y"],
        value_m: float,
        direction: Literal["rising", "falling", "either"] = "rising",
        after_own_bounce: bool = True,
    ) -> Crossing | None:
        """The predicted crossing of the plane ``axis = value_m`` (frame T), or None.

        ``after_own_bounce`` counts only crossings after the robot's bounce (from now on
        once the estimator has seen that bounce). Returns None
        without an estimate or when the ball never gets there (net, edge, floor, horizon).
        """
        if axis not in ("z", "y"):
            raise ValueError(f"axis must be 'z' or 'y', got {axis!r}")
        if direction not in ("rising", "falling", "either"):
            raise ValueError(f"direction must be 'rising', 'falling' or 'either', got {direction!r}")
        d = self._p.predict_crossing(axis, as_float(value_m, "value_m"), direction, bool(after_own_bounce))
        if d is None:
            return None
        return Crossing(
            t_s=d["t_s"],
            time_left_s=d["time_left_s"],
            position=_a(d["position"]),
            velocity=_a(d["velocity"]),
            spin=_a(d["spin"]),
            bounces=d["bounces"],
        )

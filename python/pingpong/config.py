"""The TOML configuration of ``python -m pingpong demo|trials --config FILE`` (``docs/config.md``).

Eleven sections, every key optional (missing keys keep the defaults of the simulated world and the
controller)::

    [sim]
    seed = 0            # the run's seed, an integer >= 0

    [vision]            # the camera system
    model = "isotropic" # isotropic | stereo
    rate_hz = 100.0     # frame rate, Hz
    latency_ms = 20.0   # capture-to-delivery latency, ms
    jitter_ms = 0.05    # sigma of the capture instant about the timestamp, ms
    noise_mm = 2.0      # isotropic: camera noise sigma per axis, mm, in [0, 500]
    drop = 0.01         # probability of a dropped camera frame, in [0, 1]
    outliers = 0.005    # probability that a delivered frame is an outlier, in [0, 1]
    ...                 # outlier distances, provides_covariance, occlusion, [[vision.cameras]]

    [estimator]         # every field of the core's EstimatorParams
    [randomise]         # the per-trial physics draws: enabled, scale, the widths
    [ball]              # the truth ball's nominal physics
    [paddle]            # the world's paddle; [paddle.rubber]
    [gantry]            # home; [gantry.x] ... [gantry.p]: travel, speed, acceleration, [gantry.x.drive]
    [referee]           # target_t (the controller aims at it), max_stroke_s
    [controller]        # ball_model: default | truth | real-flights-125hz

    [strategy]
    name = "fuzzy"      # fuzzy | margin | fixed-height | virtual-plane
    height_m = 0.22     # the fixed-height strategy's plane, m (frame M), in [0.05, 1]
    plane_y_m = 0.2     # the virtual plane's Y, m (frame M), in [-1, 3]

    [demo]
    limit = 300         # number of real rally states, > 0

``config/default.toml`` in the repository is this file with every key. Unknown sections or keys,
wrong types and out-of-range values raise ``ValueError`` naming the key (``vision.noise_mm``).
The text is parsed and validated by the Rust side (``pingpong._core.parse_config``, serde over
``crates/sim/src/run_config.rs``): the same parser and checks as ``pingpong-sim --config FILE``;
the dataclasses here are the typed view (``[estimator]``, ``[randomise]``, ``[ball]``,
``[paddle]``, ``[gantry]``, ``[referee]`` and ``[controller]`` as read-only mappings of their keys, nested tables
as nested mappings and arrays as tuples, so that a key added in Rust needs nothing here).
"""

from __future__ import annotations

import datetime
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

from pingpong import _core
from pingpong._core_types import RunConfigDict
from pingpong.sim import (
    DEFAULT_DROP,
    DEFAULT_HEIGHT_M,
    DEFAULT_NOISE_MM,
    DEFAULT_OUTLIERS,
    DEFAULT_PLANE_Y_M,
    StrategyName,
)

#: The demo's default number of states.
DEFAULT_DEMO_LIMIT = 300

#: The camera models of ``[vision] model``.
VisionModel = Literal["isotropic", "stereo"]

#: Every section at its defaults, from the Rust parser.
_DEFAULTS: RunConfigDict = _core.parse_config("")


@dataclass(frozen=True)
class SimSection:
    """``[sim]``: the run's seed."""

    seed: int = 0


@dataclass(frozen=True)
class CameraSection:
    """One ``[[vision.cameras]]`` table: a pinhole camera of the stereo model (frame T, m)."""

    position_m: tuple[float, float, float]
    look_at_m: tuple[float, float, float]
    focal_px: float
    resolution_px: tuple[int, int]
    pixel_noise_px: float
    clock_offset_us: float
    exposure_us: float

    @classmethod
    def of(cls, d: Mapping[str, Any]) -> CameraSection:
        """The camera of a parsed table (arrays as tuples)."""
        values: dict[str, Any] = {f.name: tuple(d[f.name]) if isinstance(d[f.name], list) else d[f.name] for f in fields(cls)}
        return cls(**values)


def _default_cameras() -> tuple[CameraSection, ...]:
    return tuple(CameraSection.of(c) for c in _DEFAULTS["vision"]["cameras"])


@dataclass(frozen=True)
class VisionSection:
    """``[vision]``: the camera system."""

    model: VisionModel = "isotropic"
    rate_hz: float = 100.0
    latency_ms: float = 20.0
    jitter_ms: float = 0.05
    noise_mm: float = DEFAULT_NOISE_MM
    drop: float = DEFAULT_DROP
    outliers: float = DEFAULT_OUTLIERS
    outlier_min_m: float = 0.05
    outlier_max_m: float = 0.5
    provides_covariance: bool = False
    occlusion: bool = True
    cameras: tuple[CameraSection, ...] = field(default_factory=_default_cameras)


def _frozen(d: Mapping[str, Any]) -> Mapping[str, Any]:
    """A read-only copy: tables as read-only mappings, arrays as tuples, all the way down."""

    def freeze(v: Any) -> Any:
        if isinstance(v, Mapping):
            return MappingProxyType({k: freeze(x) for k, x in v.items()})
        if isinstance(v, list):
            return tuple(freeze(x) for x in v)
        return v

    frozen: Mapping[str, Any] = freeze(d)
    return frozen


@dataclass(frozen=True)
class StrategySection:
    """``[strategy]``: the controller's strike strategy and its parameters."""

    name: StrategyName = "fuzzy"
    height_m: float = DEFAULT_HEIGHT_M
    plane_y_m: float = DEFAULT_PLANE_Y_M


@dataclass(frozen=True)
class DemoSection:
    """``[demo]``: the main job."""

    limit: int = DEFAULT_DEMO_LIMIT


@dataclass(frozen=True)
class Config:
    """A whole configuration; ``Config()`` is the defaults."""

    sim: SimSection = field(default_factory=SimSection)
    vision: VisionSection = field(default_factory=VisionSection)
    #: ``[estimator]``: every field of the core's ``EstimatorParams``, read-only.
    estimator: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["estimator"]))
    #: ``[randomise]``: enabled, scale and the widths of the physics draws, read-only.
    randomise: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["randomise"]))
    #: ``[ball]``: the truth ball's nominal physics, read-only.
    ball: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["ball"]))
    #: ``[paddle]``: the world's paddle and its ``rubber``, read-only.
    paddle: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["paddle"]))
    #: ``[gantry]``: ``home`` and the axes ``x`` ... ``p`` (each with its ``drive``), read-only.
    gantry: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["gantry"]))
    #: ``[referee]``: the landing target and the stroke time-out, read-only.
    referee: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["referee"]))
    #: ``[controller]``: the controller's ``ball_model``, read-only.
    controller: Mapping[str, Any] = field(default_factory=lambda: _frozen(_DEFAULTS["controller"]))
    strategy: StrategySection = field(default_factory=StrategySection)
    demo: DemoSection = field(default_factory=DemoSection)

    def as_dict(self) -> dict[str, Any]:
        """The configuration as nested plain dicts and lists (section -> key -> value), as
        ``pingpong._core.parse_config`` gives it."""

        def plain(v: Any) -> Any:
            if isinstance(v, (SimSection, CameraSection, VisionSection, StrategySection, DemoSection)):
                return {f.name: plain(getattr(v, f.name)) for f in fields(v)}
            if isinstance(v, Mapping):
                return {k: plain(x) for k, x in v.items()}
            if isinstance(v, tuple):
                return [plain(x) for x in v]
            return v

        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}

    def to_toml(self) -> str:
        """The configuration as TOML text (every key), which :func:`loads` reads back equal
        (``pingpong.sim.run_trials`` hands it to the Rust side this way)."""
        return config_toml(self.as_dict())


def _toml_key(k: Any, where: str) -> str:
    if not isinstance(k, str):
        raise ValueError(f"{where}: keys must be strings, not {type(k).__name__} ({k!r})")
    return json.dumps(k)  # a TOML quoted key (JSON's escapes are TOML's)


def _toml_value(v: Any, where: str) -> str:
    """One value of a parsed TOML document (as :mod:`tomllib` gives them) written as TOML."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (datetime.date, datetime.time)):  # datetime is a date
        return v.isoformat()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    if isinstance(v, dict):
        items = (f"{_toml_key(k, where)} = {_toml_value(x, f'{where}.{k}')}" for k, x in v.items())
        return "{" + ", ".join(items) + "}"
    raise ValueError(f"{where} must be a TOML value, not {type(v).__name__} ({v!r})")


def from_dict(raw: dict[str, Any]) -> Config:
    """Validates a parsed TOML document (section -> key -> value) into a :class:`Config`.

    The mapping is written back as TOML and read by :func:`loads`, so it is checked exactly
    as a file is.

    Raises:
        ValueError: an unknown section or key, a wrong type or an out-of-range value; the
            message names the key (``section.key``).
    """
    if not isinstance(raw, dict):
        raise ValueError(f"a configuration must be a table, not {type(raw).__name__}")
    return loads(config_toml(raw))


def config_toml(raw: Mapping[str, Any]) -> str:
    """A table (section -> key -> value) as a TOML document, one line per section (not
    validated here: the Rust side reads it as a run configuration)."""
    lines = [f"{_toml_key(k, 'the configuration')} = {_toml_value(v, str(k))}" for k, v in raw.items()]
    return "\n".join(lines) + "\n"


def loads(text: str) -> Config:
    """Parses TOML text into a :class:`Config` (``pingpong._core.parse_config``).

    Raises:
        TypeError: ``text`` is not a str.
        ValueError: invalid TOML, an unknown section or key, a wrong type or an out-of-range
            value; the message names the key (``vision.noise_mm``) or, for invalid TOML, the line.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, not {type(text).__name__}")
    d = _core.parse_config(text)
    s, v, t, m = d["sim"], d["vision"], d["strategy"], d["demo"]
    cameras = tuple(CameraSection.of(c) for c in v["cameras"])
    return Config(
        sim=SimSection(seed=s["seed"]),
        vision=VisionSection(
            model=v["model"],
            rate_hz=v["rate_hz"],
            latency_ms=v["latency_ms"],
            jitter_ms=v["jitter_ms"],
            noise_mm=v["noise_mm"],
            drop=v["drop"],
            outliers=v["outliers"],
            outlier_min_m=v["outlier_min_m"],
            outlier_max_m=v["outlier_max_m"],
            provides_covariance=v["provides_covariance"],
            occlusion=v["occlusion"],
            cameras=cameras,
        ),
        estimator=_frozen(d["estimator"]),
        randomise=_frozen(d["randomise"]),
        ball=_frozen(d["ball"]),
        paddle=_frozen(d["paddle"]),
        gantry=_frozen(d["gantry"]),
        referee=_frozen(d["referee"]),
        controller=_frozen(d["controller"]),
        strategy=StrategySection(name=t["name"], height_m=t["height_m"], plane_y_m=t["plane_y_m"]),
        demo=DemoSection(limit=m["limit"]),
    )


def load(path: str | Path) -> Config:
    """Reads a TOML configuration file.

    Raises:
        OSError: the file cannot be read.
        ValueError: invalid TOML, an unknown key, a wrong type or an out-of-range value; the
            message starts with the path and names the key.
    """
    p = Path(path)
    with open(p, "rb") as f:
        data = f.read()
    try:
        return loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise ValueError(f"{p}: not UTF-8 text: {e}") from e
    except ValueError as e:
        raise ValueError(f"{p}: {e}") from e

"""The TOML configuration of ``python -m pingpong demo|trials --config FILE`` (``docs/config.md``).

Three sections, every key optional (missing keys keep the defaults of :mod:`pingpong.sim`)::

    [sim]
    noise_mm = 2.0      # camera noise sigma per axis, mm, in [0, 500]
    drop = 0.01         # probability of a dropped camera frame, in [0, 1]
    outliers = 0.005    # probability that a delivered frame is an outlier, in [0, 1]
    seed = 0            # the run's seed, 0 <= seed < 2**64

    [strategy]
    name = "fuzzy"      # fuzzy | fixed-height | virtual-plane
    height_m = 0.22     # the fixed-height strategy's plane, m (frame M), in [0.05, 1]
    plane_y_m = 0.2     # the virtual plane's Y, m (frame M), in [-1, 3]

    [demo]
    limit = 300         # number of real rally states, > 0

Unknown sections or keys, wrong types and out-of-range values raise ``ValueError`` naming the
key (``sim.noise_mm``). Read with the standard library's :mod:`tomllib`.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from pingpong.sim import (
    DEFAULT_DROP,
    DEFAULT_HEIGHT_M,
    DEFAULT_NOISE_MM,
    DEFAULT_OUTLIERS,
    DEFAULT_PLANE_Y_M,
    STRATEGIES,
    StrategyName,
)

#: The demo's default number of states.
DEFAULT_DEMO_LIMIT = 300


@dataclass(frozen=True)
class SimSection:
    """``[sim]``: the simulated world (``pingpong.sim.run_trials``)."""

    noise_mm: float = DEFAULT_NOISE_MM
    drop: float = DEFAULT_DROP
    outliers: float = DEFAULT_OUTLIERS
    seed: int = 0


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
    strategy: StrategySection = field(default_factory=StrategySection)
    demo: DemoSection = field(default_factory=DemoSection)

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """The configuration as nested plain dicts (section -> key -> value)."""
        return asdict(self)


def _float(section: str, key: str, v: Any, lo: float, hi: float) -> float:
    name = f"{section}.{key}"
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{name} must be a number, not {type(v).__name__} ({v!r})")
    x = float(v)
    if not lo <= x <= hi:  # also rejects nan
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}], got {x}")
    return x


def _int(section: str, key: str, v: Any, lo: int, hi: int) -> int:
    name = f"{section}.{key}"
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"{name} must be an integer, not {type(v).__name__} ({v!r})")
    if not lo <= v < hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}), got {v}")
    return v


def _section(raw: dict[str, Any], name: str, keys: tuple[str, ...]) -> dict[str, Any]:
    sec = raw.get(name, {})
    if not isinstance(sec, dict):
        raise ValueError(f"{name} must be a table ([{name}]), not {type(sec).__name__}")
    unknown = sorted(k for k in sec if k not in keys)
    if unknown:
        raise ValueError(f"unknown key {name}.{unknown[0]}; keys of [{name}] are {', '.join(keys)}")
    return sec


def from_dict(raw: dict[str, Any]) -> Config:
    """Validates a parsed TOML document into a :class:`Config`.

    Raises:
        ValueError: an unknown section or key, a wrong type or an out-of-range value; the
            message names the key (``section.key``).
    """
    if not isinstance(raw, dict):
        raise ValueError(f"a configuration must be a table, not {type(raw).__name__}")
    sections = ("sim", "strategy", "demo")
    unknown = sorted(k for k in raw if k not in sections)
    if unknown:
        raise ValueError(f"unknown section {unknown[0]}; sections are {', '.join(sections)}")

    s = _section(raw, "sim", ("noise_mm", "drop", "outliers", "seed"))
    d = SimSection()
    sim = SimSection(
        noise_mm=_float("sim", "noise_mm", s["noise_mm"], 0.0, 500.0) if "noise_mm" in s else d.noise_mm,
        drop=_float("sim", "drop", s["drop"], 0.0, 1.0) if "drop" in s else d.drop,
        outliers=_float("sim", "outliers", s["outliers"], 0.0, 1.0) if "outliers" in s else d.outliers,
        seed=_int("sim", "seed", s["seed"], 0, 2**64) if "seed" in s else d.seed,
    )

    t = _section(raw, "strategy", ("name", "height_m", "plane_y_m"))
    ds = StrategySection()
    name = t.get("name", ds.name)
    if not isinstance(name, str):
        raise ValueError(f"strategy.name must be a string, not {type(name).__name__} ({name!r})")
    if name not in STRATEGIES:
        raise ValueError(f"strategy.name must be one of {', '.join(STRATEGIES)}, got {name!r}")
    strategy = StrategySection(
        name=name,
        height_m=_float("strategy", "height_m", t["height_m"], 0.05, 1.0) if "height_m" in t else ds.height_m,
        plane_y_m=_float("strategy", "plane_y_m", t["plane_y_m"], -1.0, 3.0) if "plane_y_m" in t else ds.plane_y_m,
    )

    m = _section(raw, "demo", ("limit",))
    demo = DemoSection(limit=_int("demo", "limit", m["limit"], 1, 2**63) if "limit" in m else DEFAULT_DEMO_LIMIT)
    return Config(sim=sim, strategy=strategy, demo=demo)


def loads(text: str) -> Config:
    """Parses TOML text into a :class:`Config`.

    Raises:
        ValueError: invalid TOML (``tomllib.TOMLDecodeError`` is a ValueError), or as
            :func:`from_dict`.
    """
    return from_dict(tomllib.loads(text))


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

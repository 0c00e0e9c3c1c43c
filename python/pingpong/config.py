"""The TOML configuration of ``python -m pingpong demo|trials --config FILE`` (``docs/config.md``).

Three sections, every key optional (missing keys keep the defaults of :mod:`pingpong.sim`)::

    [sim]
    noise_mm = 2.0      # camera noise sigma per axis, mm, in [0, 500]
    drop = 0.01         # probability of a dropped camera frame, in [0, 1]
    outliers = 0.005    # probability that a delivered frame is an outlier, in [0, 1]
    seed = 0            # the run's seed, an integer >= 0

    [strategy]
    name = "fuzzy"      # fuzzy | fixed-height | virtual-plane
    height_m = 0.22     # the fixed-height strategy's plane, m (frame M), in [0.05, 1]
    plane_y_m = 0.2     # the virtual plane's Y, m (frame M), in [-1, 3]

    [demo]
    limit = 300         # number of real rally states, > 0

``config/default.toml`` in the repository is this file. Unknown sections or keys, wrong types and out-of-range values raise ``ValueError`` naming the
key (``sim.noise_mm``). The text is parsed and validated by the Rust side
(``pingpong._core.parse_config``, serde over ``crates/sim/src/run_config.rs``): the same parser
and checks as ``pingpong-sim --config FILE``; the dataclasses here are the typed view.
"""

from __future__ import annotations

import datetime
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from pingpong import _core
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
    lines = [f"{_toml_key(k, 'the configuration')} = {_toml_value(v, str(k))}" for k, v in raw.items()]
    return loads("\n".join(lines) + "\n")


def loads(text: str) -> Config:
    """Parses TOML text into a :class:`Config` (``pingpong._core.parse_config``).

    Raises:
        TypeError: ``text`` is not a str.
        ValueError: invalid TOML, an unknown section or key, a wrong type or an out-of-range
            value; the message names the key (``sim.noise_mm``) or, for invalid TOML, the line.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, not {type(text).__name__}")
    d = _core.parse_config(text)
    s, t, m = d["sim"], d["strategy"], d["demo"]
    return Config(
        sim=SimSection(noise_mm=s["noise_mm"], drop=s["drop"], outliers=s["outliers"], seed=s["seed"]),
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

"""Sweeps: the closed-loop trials over a grid of run configurations (``python -m pingpong sweep``,
``docs/sweep.md``).

A grid file (TOML) names what is fixed (``[run]``) and the factors whose cross product makes
the cells (``[grid]``)::

    [run]                                  # fixed for every cell
    states = "data/deepmind/rallies-1000.json"
    limit = 300                            # the first 300 states of each state file
    chunk = 50                             # trials per chunk (the unit of work and of resuming)
    config = "config/default.toml"         # optional base run configuration (docs/config.md)
    "vision.latency_ms" = 30.0             # any key of the run configuration, dotted

    [grid]                                 # the cross product of these lists
    strategy = ["fuzzy", "fixed-height"]   # = strategy.name
    "vision.noise_mm" = [1.0, 3.0, 5.0]
    seed = [0, 1]                          # = sim.seed
    states = ["data/deepmind/rallies-1000.json"]

Each cell runs its trials in chunks through the Rust trials (:func:`pingpong.sim.run_trials`,
the GIL released), chunk ``k`` as trials ``k * chunk …`` of the cell's run (``first_index``), so
the chunks give the trials of one call, bit for bit, whatever the backend and the order. A
finished chunk is a file under ``DIR/chunks`` named by the cell's key (a hash of its whole
configuration, its states, the limit and the chunk size) and written atomically: a run that
stopped resumes where it was. ``local`` runs the chunks on a thread per core; ``ray`` sends them
as Ray tasks (``pip install .[ray]``).
"""

from __future__ import annotations

import concurrent.futures
import csv
import hashlib
import io
import itertools
import json
import logging
import math
import os
import tomllib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pingpong import _files
from pingpong import config as _config

#: Version of the chunk files and of ``summary.json``.
SWEEP_FORMAT = 1
#: The grid names that are not dotted keys, and the key each stands for.
ALIASES = {"strategy": "strategy.name", "seed": "sim.seed"}
#: Keys of ``[run]`` besides the run configuration's.
RUN_KEYS = ("states", "limit", "chunk", "config")
#: Largest number of cells of a grid.
MAX_CELLS = 100_000
#: Default trials per chunk.
DEFAULT_CHUNK = 50
#: What one sweep installs Ray with.
RAY_HINT = "the ray backend needs Ray: pip install '.[ray]' (or pip install 'ray>=2.9')"

#: The counts a cell's summary sums over its chunks.
_SUMS = ("trials", "errors", "in_play", "reachable", "returned", "returned_reachable", "returned_unreachable",
         "limit_violations", "trials_with_violations", "stall_steps")  # fmt: skip
#: The per-trial arrays a chunk file keeps.
_ARRAYS = ("returned", "reachable", "in_play", "landing_xy", "landing_error_m", "strike_error_m",
           "strike_time_error_s", "verdict", "miss_reason", "unreachable_reason", "error")  # fmt: skip


class GridError(ValueError):
    """A grid file that cannot be run; the message names the file and the key."""


@dataclass(frozen=True)
class Cell:
    """One point of the grid: its factor values (grid name -> value), its run configuration,
    its states and the key that names its chunk files."""

    index: int
    factors: dict[str, Any]
    config: _config.Config
    states: Path
    key: str


@dataclass(frozen=True)
class Chunk:
    """Trials ``first … first + count - 1`` of a cell."""

    cell: Cell
    index: int
    first: int
    count: int

    @property
    def name(self) -> str:
        """The chunk's file name under ``DIR/chunks``."""
        return f"{self.cell.key}-{self.index:05d}.json"


@dataclass(frozen=True)
class Grid:
    """A parsed grid: the factors in file order, the cells, and the states of each file."""

    path: Path
    factors: dict[str, list[Any]]
    cells: list[Cell]
    limit: int | None
    chunk: int
    base: Path | None
    states: dict[Path, np.ndarray]

    def chunks(self) -> list[Chunk]:
        """Every chunk of every cell, cell by cell."""
        out = []
        for c in self.cells:
            n = len(self.states[c.states])
            for k, first in enumerate(range(0, n, self.chunk)):
                out.append(Chunk(c, k, first, min(self.chunk, n - first)))
        return out

    def inputs(self) -> list[Path]:
        """The files the sweep reads."""
        return [self.path, *([self.base] if self.base is not None else []), *self.states]


def _flatten(table: Mapping[str, Any], where: str, prefix: str = "") -> dict[str, Any]:
    """A TOML table with dotted keys: ``vision.noise_mm = 1`` and ``"vision.noise_mm" = 1`` alike."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and name not in RUN_KEYS:
            out.update(_flatten(v, where, f"{name}."))
        else:
            if name in out:
                raise GridError(f"{where}: {name} given twice")
            out[name] = v
    return out


def _config_key(name: str, where: str) -> str:
    """The run configuration's key of a grid name (``strategy`` -> ``strategy.name``; a dotted
    key of any depth, ``gantry.x.max``)."""
    key = ALIASES.get(name, name)
    section, *path = key.split(".")
    defaults = _config.Config().as_dict()
    if section not in defaults or section == "demo" or not path:
        known = ", ".join([*ALIASES, "states", *(s for s in defaults if s != "demo")])
        raise GridError(f"{where}: unknown key {name}; a factor is one of {known} or a dotted key of the run configuration (docs/config.md)")
    table, prefix = defaults[section], section
    for i, field in enumerate(path):
        if not isinstance(table, dict) or field not in table:
            keys = ", ".join(table) if isinstance(table, dict) else "none (it is a value)"
            raise GridError(f"{where}: unknown key {name}; keys of [{prefix}] are {keys}")
        table, prefix = table[field], f"{prefix}.{field}"
        if i == len(path) - 1 and isinstance(table, dict):
            raise GridError(f"{where}: {name} is a table; a factor is one of its keys: {', '.join(table)}")
    return key


def _states_path(v: Any, where: str) -> Path:
    if not isinstance(v, str) or v == "":
        raise GridError(f"{where} must be a path (a string), got {v!r}")
    p = Path(v)
    try:
        _files.check_input(p)
    except _files.FileRuleError as e:
        raise GridError(f"{where}: {e}") from None
    return p


def _positive(v: Any, where: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise GridError(f"{where} must be an integer >= 1, got {v!r}")
    return v


def _set(d: dict[str, Any], key: str, value: Any) -> None:
    *tables, field = key.split(".")
    for t in tables:
        d = d[t]
    d[field] = value


def load_grid(path: Path) -> Grid:
    """Reads and checks a grid file: every cell's configuration goes through the run
    configuration's parser (``pingpong.config.from_dict``) before anything runs.

    Raises:
        GridError: not TOML (with its line and column), an unknown section or key, a factor that
            is not a non-empty list of distinct values, a value the run configuration refuses
            (the message names the grid key and the cell).
        OSError: a file cannot be read.
    """
    from pingpong.data import load_states

    p = Path(path)
    _files.check_input(p)
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise GridError(f"{p}: invalid TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise GridError(f"{p}: not UTF-8 text: {e}") from None
    unknown = sorted(set(raw) - {"run", "grid"})
    if unknown:
        raise GridError(f"{p}: unknown section {unknown[0]}; sections are run, grid")
    for s in ("run", "grid"):
        if s in raw and not isinstance(raw[s], dict):
            raise GridError(f"{p}: [{s}] must be a table")
    run = _flatten(raw.get("run", {}), f"{p}: [run]")
    grid = _flatten(raw.get("grid", {}), f"{p}: [grid]")
    if not grid:
        raise GridError(f"{p}: [grid] names no factor")
    limit = None if "limit" not in run else _positive(run.pop("limit"), f"{p}: run.limit")
    chunk = _positive(run.pop("chunk", DEFAULT_CHUNK), f"{p}: run.chunk")
    base_path = None if "config" not in run else _states_path(run.pop("config"), f"{p}: run.config")
    try:
        base = _config.Config() if base_path is None else _config.load(base_path)
    except ValueError as e:
        raise GridError(f"{p}: run.config: {e}") from None
    fixed_states = None if "states" not in run else _states_path(run.pop("states"), f"{p}: run.states")
    fixed: dict[str, Any] = {_config_key(k, f"{p}: [run]"): v for k, v in run.items()}
    factors: dict[str, list[Any]] = {}
    keys: dict[str, str] = {}
    for name, values in grid.items():
        where = f"{p}: grid.{name}"
        if not isinstance(values, list) or not values:
            raise GridError(f"{where} must be a non-empty list of values, got {values!r}")
        seen = [json.dumps(v, sort_keys=True, default=str) for v in values]
        if len(set(seen)) != len(seen):
            raise GridError(f"{where}: a value is given twice in {values!r}")
        if name == "states":
            if fixed_states is not None:
                raise GridError(f"{where}: states is in [run] and in [grid]")
            values = [str(_states_path(v, f"{where}[{i}]")) for i, v in enumerate(values)]
        else:
            keys[name] = _config_key(name, f"{p}: [grid]")
            if keys[name] in fixed or keys[name] in [keys[n] for n in keys if n != name]:
                raise GridError(f"{where}: {keys[name]} is set twice (in [run], or under two names)")
        factors[name] = values
    n_cells = math.prod(len(v) for v in factors.values())
    if n_cells > MAX_CELLS:
        raise GridError(f"{p}: {n_cells} cells, more than {MAX_CELLS}")
    default_states = None
    if fixed_states is None and "states" not in factors:
        from pingpong.data import default_states_path

        default_states = default_states_path()
    states: dict[Path, np.ndarray] = {}
    for sp in [fixed_states, default_states, *(Path(v) for v in factors.get("states", []))]:
        if sp is not None and sp not in states:
            try:
                _ids, arr = load_states(sp)
            except (OSError, ValueError) as e:
                raise GridError(f"{p}: states {sp}: {e}") from None
            states[sp] = arr[:limit] if limit is not None else arr
    digests = {sp: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest() for sp, a in states.items()}
    fallback = fixed_states or default_states
    cells = []
    for i, combo in enumerate(itertools.product(*factors.values())):
        values = dict(zip(factors, combo))
        d = base.as_dict()
        for k, v in fixed.items():
            _set(d, k, v)
        for name, v in values.items():
            if name != "states":
                _set(d, keys[name], v)
        try:
            cfg = _config.from_dict(d)
        except ValueError as e:
            raise GridError(f"{p}: the cell {_label(values)}: {e}") from None
        cell_states = Path(values["states"]) if "states" in values else fallback
        if cell_states is None:  # pragma: no cover (a fallback exists when no factor names states)
            raise GridError(f"{p}: the cell {_label(values)} has no states")
        ident = json.dumps({"config": cfg.to_toml(), "states": digests[cell_states], "limit": limit, "chunk": chunk})
        key = hashlib.sha256(ident.encode()).hexdigest()[:20]
        cells.append(Cell(i, values, cfg, cell_states, key))
    return Grid(p, factors, cells, limit, chunk, base_path, states)


def _label(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v}" for k, v in values.items())


def run_chunk(states: np.ndarray, config_toml: str, first: int) -> dict[str, Any]:
    """One chunk's trials (one thread, the GIL released) as a JSON-able record: the chunk's
    summary and its per-trial arrays. The same function runs on every backend."""
    from pingpong.sim import run_trials

    r = run_trials(states, config=_config.loads(config_toml), first_index=first, threads=1, chunk_size=len(states))
    return {
        "summary": _files.jsonable(r.summary),
        "trials": {name: _files.jsonable(getattr(r, name)) for name in _ARRAYS},
    }


def _chunk_record(chunk: Chunk, result: Mapping[str, Any]) -> dict[str, Any]:
    return {"format": SWEEP_FORMAT, "cell": chunk.cell.key, "chunk": chunk.index, "first": chunk.first,
            "count": chunk.count, **result}  # fmt: skip


def read_chunk(path: Path, chunk: Chunk) -> dict[str, Any] | None:
    """The finished chunk at ``path``, None when there is none.

    Raises:
        GridError: a file there that is not this chunk's record.
    """
    if not path.exists():
        return None
    try:
        _files.check_input(path)
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise GridError(f"{path}: not a chunk record ({e}); remove it to run the chunk again") from None
    want = {"format": SWEEP_FORMAT, "cell": chunk.cell.key, "chunk": chunk.index, "first": chunk.first, "count": chunk.count}
    if not isinstance(rec, dict) or any(rec.get(k) != v for k, v in want.items()):
        raise GridError(f"{path}: not the record of chunk {chunk.index} of cell {chunk.cell.key}; remove it to run the chunk again")
    return rec


def _quantile(values: list[float], q: float) -> float | None:
    """The simulator's quantile (``trial/summary.rs``: linear between order statistics, the
    same float operations), so that a cell's medians are those of one call."""
    if not values:
        return None
    v = sorted(values)
    pos = q * (len(v) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    f = pos - lo
    return v[lo] * (1.0 - f) + v[hi] * f


def _rate(a: int, b: int) -> float:
    return 0.0 if b == 0 else a / b


def cell_summary(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """A cell's summary from its chunk records (in chunk order): the counts, rates, medians and
    misses of :func:`pingpong.sim.run_trials` over the whole cell (equal to one call's, tested),
    with the Wilson interval of the return rate of the reachable balls."""
    from pingpong.sim import wilson_interval

    s: dict[str, Any] = {k: sum(int(r["summary"][k]) for r in records) for k in _SUMS}
    for k in ("misses", "misses_reachable", "unreachable_reasons"):
        total: dict[str, int] = {}
        for r in records:
            for reason, n in r["summary"][k].items():
                total[reason] = total.get(reason, 0) + int(n)
        s[k] = dict(sorted(total.items()))
    s["return_rate"] = _rate(s["returned"], s["trials"])
    s["return_rate_in_play"] = _rate(s["returned"], s["in_play"])
    s["return_rate_reachable"] = _rate(s["returned_reachable"], s["reachable"])
    lo, hi = wilson_interval(s["returned_reachable"], s["reachable"])
    s["return_rate_reachable_ci95"] = [lo, hi]

    def values(name: str) -> list[float]:
        return [float(x) for r in records for x in r["trials"][name] if x is not None]

    landing = values("landing_error_m")
    s["median_landing_error_m"] = _quantile(landing, 0.5)
    s["p90_landing_error_m"] = _quantile(landing, 0.9)
    s["median_strike_error_m"] = _quantile(values("strike_error_m"), 0.5)
    s["median_strike_time_error_ms"] = _quantile([abs(t) * 1e3 for t in values("strike_time_error_s")], 0.5)
    s["min_travel_margin"] = [min(r["summary"]["min_travel_margin"][i] for r in records) for i in range(5)]
    s["max_speed_ratio"] = [max(r["summary"]["max_speed_ratio"][i] for r in records) for i in range(5)]
    s["sim_time_s"] = sum(float(r["summary"]["sim_time_s"]) for r in records)
    return s


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: one summary per cell (factor values first), in grid order."""

    grid: Grid
    cells: list[dict[str, Any]]
    ran: int
    skipped: int


def _local(pending: list[Chunk], grid: Grid, workers: int) -> Iterable[tuple[Chunk, dict[str, Any]]]:
    """The chunks on a pool of ``workers`` threads (each chunk on one thread, the GIL released
    in the trials); results as they finish."""
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=workers)
    try:
        futures = {
            pool.submit(run_chunk, grid.states[c.cell.states][c.first : c.first + c.count], c.cell.config.to_toml(), c.first): c
            for c in pending
        }
        for f in concurrent.futures.as_completed(futures):
            yield futures[f], f.result()
    finally:
        # Ctrl-C or an error: the chunks not started are dropped, the running ones end.
        pool.shutdown(wait=True, cancel_futures=True)


def _ray(pending: list[Chunk], grid: Grid, address: str | None) -> Iterable[tuple[Chunk, dict[str, Any]]]:
    """The chunks as Ray tasks (one CPU each) on the cluster at ``address`` or a local Ray."""
    import ray  # type: ignore[import-not-found, unused-ignore]

    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False)
    task = ray.remote(num_cpus=1)(run_chunk)
    futures: dict[Any, Chunk] = {}
    try:
        for c in pending:
            rows = grid.states[c.cell.states][c.first : c.first + c.count]
            futures[task.remote(rows, c.cell.config.to_toml(), c.first)] = c
        waiting = list(futures)
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            for ref in done:
                yield futures[ref], ray.get(ref)
    finally:
        # Ctrl-C or an error: the tasks not finished are cancelled.
        for ref in futures:
            ray.cancel(ref, force=True)
        if started_here:
            ray.shutdown()


def ray_available() -> bool:
    """Whether Ray can be imported."""
    import importlib.util

    return importlib.util.find_spec("ray") is not None


def run_sweep(
    grid: Grid,
    out_dir: Path,
    backend: str = "local",
    address: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> SweepResult:
    """Runs the chunks of ``grid`` not yet under ``out_dir/chunks`` and summarises every cell.

    ``progress(done, total)`` is called with trial counts after each chunk (the finished
    chunks found on disk count as done from the start).

    Raises:
        GridError: a file under ``out_dir/chunks`` that is not its chunk's record.
        ImportError: ``backend="ray"`` without Ray installed.
        OSError: a chunk cannot be written.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be local or ray, got {backend!r}")
    chunk_dir = out_dir / "chunks"
    chunk_dir.mkdir(exist_ok=True)
    records: dict[tuple[str, int], dict[str, Any]] = {}
    pending = []
    chunks = grid.chunks()
    for c in chunks:
        rec = read_chunk(chunk_dir / c.name, c)
        if rec is None:
            pending.append(c)
        else:
            records[(c.cell.key, c.index)] = rec
    total = sum(c.count for c in chunks)
    done = total - sum(c.count for c in pending)
    if progress is not None:
        progress(done, total)
    if pending:
        if backend == "ray":
            if not ray_available():
                raise ImportError(RAY_HINT)
            results = _ray(pending, grid, address)
        else:
            results = _local(pending, grid, workers or _cores())
        for c, result in results:
            rec = _chunk_record(c, result)
            _files.write_text(chunk_dir / c.name, json.dumps(rec, allow_nan=False) + "\n")
            records[(c.cell.key, c.index)] = rec
            done += c.count
            if progress is not None:
                progress(done, total)
    by_cell: dict[str, list[dict[str, Any]]] = {}
    for c in chunks:
        by_cell.setdefault(c.cell.key, []).append(records[(c.cell.key, c.index)])
    cells = [{**cell.factors, **cell_summary(by_cell[cell.key])} for cell in grid.cells]
    return SweepResult(grid, cells, len(pending), len(chunks) - len(pending))


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


#: The columns of the CSV table after the factors.
TABLE_COLUMNS = ("trials", "errors", "in_play", "reachable", "returned", "returned_reachable", "return_rate_reachable",
                 "ci95_low", "ci95_high", "return_rate", "median_landing_error_m", "p90_landing_error_m",
                 "median_strike_error_m", "median_strike_time_error_ms", "limit_violations")  # fmt: skip


def table_csv(result: SweepResult) -> str:
    """The CSV table: one row per cell, the factors, :data:`TABLE_COLUMNS`, then the misses of
    the reachable balls and of all trials by reason (``misses_reachable.no_hit``, ...)."""
    reasons_r = sorted({k for c in result.cells for k in c["misses_reachable"]})
    reasons = sorted({k for c in result.cells for k in c["misses"]})
    header = [*result.grid.factors, *TABLE_COLUMNS, *(f"misses_reachable.{r}" for r in reasons_r), *(f"misses.{r}" for r in reasons)]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for c in result.cells:
        lo, hi = c["return_rate_reachable_ci95"]
        row = {**c, "ci95_low": lo, "ci95_high": hi}
        w.writerow(
            [*(row[f] for f in result.grid.factors), *("" if row[k] is None else row[k] for k in TABLE_COLUMNS),
             *(c["misses_reachable"].get(r, 0) for r in reasons_r), *(c["misses"].get(r, 0) for r in reasons)]
        )  # fmt: skip
    return buf.getvalue()


def summary_json(result: SweepResult) -> str:
    """``summary.json``: the grid (its file, fixed settings, factors) and the ``cells``."""
    g = result.grid
    doc = {
        "format": SWEEP_FORMAT,
        "grid": str(g.path),
        "factors": g.factors,
        "limit": g.limit,
        "chunk": g.chunk,
        "config": None if g.base is None else str(g.base),
        "cells": [{**c, "key": cell.key, "states": str(cell.states)} for c, cell in zip(result.cells, g.cells)],
    }
    return json.dumps(_files.jsonable(doc), indent=1, allow_nan=False) + "\n"


def figure_paths(grid: Grid, out_dir: Path) -> list[Path]:
    """The figures a sweep writes: the return rate against each factor with more than one
    value, and a heat map of the first two such factors."""
    varied = [f for f, v in grid.factors.items() if len(v) > 1]
    paths = [out_dir / f"return_rate_{_safe(f)}.png" for f in varied]
    if len(varied) >= 2:
        paths.append(out_dir / f"heatmap_{_safe(varied[0])}_{_safe(varied[1])}.png")
    return paths


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in name)

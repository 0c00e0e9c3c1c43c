"""The pingpong command line: ``python -m pingpong demo|trials|trace|sweep|plan|plot|eval-prediction`` (also ``pingpong``).

- ``demo``: the README's main job (a simulated match of real incoming balls per strategy,
  then the predictor); summary table and PNGs under ``--out``.
- ``trials``: the closed-loop trials of one strategy; prints the summary, ``--json`` saves it
  with the per-trial arrays.
- ``trace``: one trial tick by tick (``pingpong.sim.trace_trial``); ``--mcap OUT`` writes it for
  Foxglove (``pingpong.trial_log``).
- ``sweep``: the trials over a grid of run configurations (``--grid FILE``, ``docs/sweep.md``),
  in chunks on every core or on Ray; resumable; ``summary.json``, ``cells.csv`` and figures in ``--out``.
- ``plan``: one strike plan from home at rest; prints it, ``--out`` plots the X/Y/Z axes.
- ``plot``: the return-rate and landing figures from saved ``trials --json`` files.
- ``eval-prediction``: the predictor on recorded flights (``--tracks FILE``, CSV or JSON): the
  bounce and the rising plane crossing seen from each horizon, the estimator through the real
  bounce, and with ``--observe-frames N`` the paper's metric against its published predictors
  (``docs/real-flights.md``).

``--config FILE`` (demo, trials) reads a TOML file (``docs/config.md``); options given on the
command line win over the file. Bad arguments exit with status 2 and a message.

Progress bars (demo, trials: tqdm on stderr) show only when stderr is a terminal; turn them
off with ``--no-progress`` or the environment variable ``PINGPONG_NO_PROGRESS=1``. They do
not change any result.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pingpong import _files
from pingpong import config as _config
from pingpong import demo

if TYPE_CHECKING:
    from pingpong._core_types import TrialSummary

#: Version of the ``trials --json`` file layout.
TRIALS_JSON_FORMAT = 1


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return v


def _positive_float(text: str) -> float:
    v = _finite(text)
    if v <= 0.0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return v


def _int_in(text: str, lo: int, hi: int | None, what: str) -> int:
    """An integer in ``[lo, hi)`` (no upper end when ``hi`` is None); ``what`` for the message."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v < lo or (hi is not None and v >= hi):
        raise argparse.ArgumentTypeError(f"must be {what}, got {v}")
    return v


def _positive_int(text: str) -> int:
    return _int_in(text, 1, None, "> 0")


def _seed(text: str) -> int:
    return _int_in(text, 0, 2**64, "in [0, 2**64)")


def _noise(text: str) -> float:
    v = _finite(text)
    if not 0.0 <= v <= 500.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 500] mm, got {text!r}")
    return v


def _horizons(text: str) -> tuple[float, ...]:
    parts = [p.strip() for p in text.split(",")]
    if not parts or any(not p for p in parts):
        raise argparse.ArgumentTypeError(f"a comma-separated list of horizons in ms, got {text!r}")
    out = []
    for p in parts:
        v = _finite(p)
        if not 0.0 < v <= 2000.0:
            raise argparse.ArgumentTypeError(f"each horizon must be in (0, 2000] ms, got {p!r}")
        out.append(v)
    if len(set(out)) != len(out):
        raise argparse.ArgumentTypeError(f"horizons given twice in {text!r}")
    return tuple(out)


def _plane_z(text: str) -> float:
    v = _finite(text)
    if not 0.03 <= v <= 2.0:
        raise argparse.ArgumentTypeError(f"must be in [0.03, 2] m (above the ball's radius), got {text!r}")
    return v


def _lead_ms(text: str) -> float:
    v = _finite(text)
    if not 0.0 < v <= 2000.0:
        raise argparse.ArgumentTypeError(f"must be in (0, 2000] ms, got {text!r}")
    return v


def _output_path(text: str) -> Path:
    if text == "":
        raise argparse.ArgumentTypeError("an empty output path")
    return Path(text)


def _index(text: str) -> int:
    return _int_in(text, 0, None, ">= 0")


def _ray_address(text: str) -> str:
    if text == "auto":
        return text
    rest = text.removeprefix("ray://")
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise argparse.ArgumentTypeError(f"auto, HOST:PORT or ray://HOST:PORT, got {text!r}")
    return text


def _existing_file(text: str) -> Path:
    p = Path(text)
    if not p.is_file():
        raise argparse.ArgumentTypeError(f"no such file: {text}")
    return p


_NO_PROGRESS_HELP = (
    "no progress bar (bars go to stderr and show only on a terminal; "
    "PINGPONG_NO_PROGRESS=1 turns them off too)"
)


def _run_options(p: argparse.ArgumentParser, *names: str) -> None:
    """The options the trial commands share (``states``, ``strategy``, ``seed``, ``config``,
    ``no-progress``), added to ``p`` in the order given."""
    options: dict[str, tuple[str, dict[str, Any]]] = {
        "states": ("--states", {"type": _existing_file, "default": None, "help": "DeepMind state JSON (default: data/deepmind/rallies-1000.json)"}),
        "strategy": ("--strategy", {"choices": ("fuzzy", "margin", "fixed-height", "virtual-plane"), "default": None, "help": "strike strategy (default: [strategy] name, fuzzy)"}),
        "seed": ("--seed", {"type": _seed, "default": None, "help": "the run's seed (default: [sim] seed, 0)"}),
        "config": ("--config", {"type": _existing_file, "default": None, "help": "TOML configuration (docs/config.md)"}),
        "no-progress": ("--no-progress", {"action": "store_true", "help": _NO_PROGRESS_HELP}),
    }
    for n in names:
        flag, kw = options[n]
        p.add_argument(flag, **kw)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pingpong", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)

    d = sub.add_parser(
        "demo",
        help="run the main job: a simulated match of real incoming balls per strategy, then prediction; summary and plots",
    )
    _run_options(d, "states")
    d.add_argument("--limit", type=_positive_int, default=None, help="number of states (default: [demo] limit, 300)")
    d.add_argument("--seed", type=_seed, default=None, help="seed of the trials and of the prediction noise (default: [sim] seed, 0)")
    d.add_argument("--out", type=_output_path, default=Path("out"), help="folder for the PNGs (default out)")
    _run_options(d, "config", "no-progress")

    t = sub.add_parser("trials", help="closed-loop trials of one strategy; summary, optional JSON record")
    _run_options(t, "states")
    t.add_argument("--limit", type=_positive_int, default=None, help="use the first N states (default: all)")
    _run_options(t, "strategy", "seed")
    t.add_argument("--noise-mm", type=_noise, default=None, help="camera noise sigma per axis, mm, in [0, 500] (default: [vision] noise_mm, 2)")
    t.add_argument("--json", type=_output_path, default=None, metavar="OUT", help="write the summary and per-trial arrays to OUT")
    _run_options(t, "config", "no-progress")

    p = sub.add_parser("plan", help="one strike plan from home at rest: printed, optionally plotted")
    p.add_argument("--strike", type=_finite, nargs=3, required=True, metavar=("X", "Y", "Z"), help="strike position, m, frame M")
    p.add_argument("--t-hit", type=_positive_float, required=True, metavar="T", help="strike time, s from now (> 0)")
    p.add_argument(
        "--velocity", type=_finite, nargs=3, default=[0.0, 1.0, 0.0], metavar=("VX", "VY", "VZ"),
        help="paddle velocity at the hit, m/s, frame M (default 0 1 0)",
    )
    p.add_argument("--out", type=_output_path, default=None, metavar="PNG", help="plot the X/Y/Z positions and speeds into PNG")

    r = sub.add_parser("trace", help="one closed-loop trial tick by tick: its record, and with --mcap a Foxglove log")
    _run_options(r, "states")
    r.add_argument("--index", type=_index, default=0, help="the trial: row INDEX of the states, trial INDEX of the run (default 0)")
    _run_options(r, "strategy", "seed", "config")
    r.add_argument("--mcap", type=_output_path, default=None, metavar="OUT", help="write the trial as MCAP for Foxglove (pip install '.[mcap]')")

    w = sub.add_parser("sweep", help="closed-loop trials over a grid of run configurations (docs/sweep.md); resumable")
    w.add_argument("--grid", type=_existing_file, required=True, metavar="GRID", help="the grid file, TOML: [run] fixed settings, [grid] the factors")
    w.add_argument("--out", type=_output_path, required=True, metavar="DIR", help="folder for summary.json, cells.csv, the figures and the finished chunks (created if missing; its parent must exist)")
    w.add_argument("--backend", choices=("local", "ray"), default="local", help="local: a thread per core (default); ray: Ray tasks (pip install '.[ray]')")
    w.add_argument("--address", type=_ray_address, default=None, metavar="auto|HOST:PORT", help="the Ray cluster (default: a local Ray started for the run)")
    w.add_argument("--workers", type=_positive_int, default=None, metavar="N", help="local: chunks run at once (default: one per core)")
    _run_options(w, "no-progress")

    q = sub.add_parser("plot", help="return-rate and landing figures from saved `trials --json` files")
    q.add_argument("--json", type=_existing_file, nargs="+", required=True, metavar="FILE", help="one or more trials JSON files")
    q.add_argument("--out", type=_output_path, default=Path("out"), metavar="DIR", help="folder for the PNGs (default out)")

    e = sub.add_parser(
        "eval-prediction",
        help="the predictor on recorded flights: bounce, plane crossings per horizon, the paper's metric",
    )
    e.add_argument("--tracks", type=_existing_file, required=True, metavar="FILE", help="recorded tracks, .csv or .json (docs/real-flights.md)")
    e.add_argument("--fit-table", action="store_true", help="fit the table plane to the recorded bounces and move it to z = 0")
    e.add_argument("--turn", choices=("auto", "always", "never"), default="auto", help="turn flights by 180 deg about z toward -y (default auto: those travelling toward +y)")
    e.add_argument("--horizons-ms", type=_horizons, default=(300.0, 150.0, 50.0), metavar="H,H,...", help="horizons before the measured crossing, ms (default 300,150,50)")
    e.add_argument("--plane-z", type=_plane_z, default=0.25, metavar="Z", help="height of the rising crossing after the bounce, m (default 0.25)")
    e.add_argument("--bounce-lead-ms", type=_lead_ms, default=100.0, metavar="MS", help="the bounce is predicted this long before it, ms (default 100)")
    e.add_argument("--observe-frames", type=_positive_int, default=None, metavar="N", help="also the paper's metric: predict from the first N frames only")
    e.add_argument("--paper-errors", type=_existing_file, default=None, metavar="CSV", help="the paper's per-shot errors (default: crossing_errors.csv beside --tracks, if any)")
    e.add_argument("--limit", type=_positive_int, default=None, help="use the first N flights")
    e.add_argument("--session", action="store_true", help="one predictor for the flights in order, reset between them, keeping what it learned (default: a fresh one per flight)")
    e.add_argument("--model", choices=("default", "real-flights-125hz"), default="default", help="the predictor's ball model (default: default, matched to MuJoCo)")
    e.add_argument("--config", type=_existing_file, default=None, metavar="FILE", help="a run configuration (docs/config.md) whose [estimator] section the predictor takes (its other sections are not used)")
    e.add_argument("--learn-bounce", action=argparse.BooleanOptionalAction, default=None, help="learn the table's bounce online (with --session: across flights; default: the configuration's, off)")
    e.add_argument("--learn-spin-prior", action=argparse.BooleanOptionalAction, default=None, help="learn the incoming balls' spin as the next flight's prior (with --session: across flights; default: the configuration's, on)")
    e.add_argument("--json", type=_output_path, default=None, metavar="OUT", help="write the summary to OUT and per-flight records to OUT.flights.jsonl")
    e.add_argument("--plot", type=_output_path, default=None, metavar="PNG", help="error against horizon and the per-flight scatter")
    return parser


def _outputs(
    parser: argparse.ArgumentParser,
    inputs: list[Path | None],
    outputs: list[Path | None],
    figures: Sequence[Path | None] = (),
) -> None:
    """Checks a command's outputs before any work (``pingpong._files``); a usage error if one breaks a rule."""
    try:
        _files.check_outputs(inputs, [p for p in outputs if p is not None])
        for f in figures:
            if f is not None:
                _files.check_figure_path(f)
    except _files.FileRuleError as e:
        parser.error(str(e))


def _write(parser: argparse.ArgumentParser, path: Path, text: str) -> None:
    """Writes an output atomically; a failure ends the run with one line and status 1."""
    try:
        _files.write_text(path, text)
    except OSError as e:
        parser.exit(1, f"{parser.prog}: error: cannot write {path}: {e.strerror or e}\n")


def _load_config(parser: argparse.ArgumentParser, path: Path | None) -> _config.Config:
    """The ``--config`` file (the defaults without one); a bad file is a usage error."""
    if path is None:
        return _config.Config()
    try:
        return _config.load(path)
    except (OSError, ValueError) as e:
        parser.error(f"--config: {e}")


def _states(parser: argparse.ArgumentParser, path: Path | None) -> tuple[Path, np.ndarray]:
    from pingpong.data import default_states_path, load_states

    try:
        p = path or default_states_path()
        _ids, states = load_states(p)
    except (OSError, ValueError) as e:
        parser.error(f"--states: {e}")
    return p, states


def _print_summary(s: TrialSummary) -> None:
    from pingpong.sim import wilson_interval

    lo, hi = wilson_interval(int(s["returned_reachable"]), int(s["reachable"]))
    print(f"strategy {s['strategy']}, seed {s['seed']}: {s['trials']} trials, {s['errors']} failed")
    print(f"  in play {s['in_play']}, reachable {s['reachable']}, legal returns {s['returned']}")
    print(f"  return rate of reachable: {100 * s['return_rate_reachable']:.1f} % [95 % CI {100 * lo:.1f}, {100 * hi:.1f}]")
    print(f"  return rate of all trials: {100 * s['return_rate']:.1f} %")
    print(f"  median landing error: {demo._mm(s['median_landing_error_m'])}, median strike error: {demo._mm(s['median_strike_error_m'])}")
    print(f"  top misses: {demo._top_misses(s['misses'])}")
    print(f"  limit violations: {s['limit_violations']}")
    print(f"  wall {s['wall_time_s']:.2f} s ({s['threads']} threads, {s['realtime_factor']:.0f}x real time)")


def _trials(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong import _progress
    from pingpong.sim import StrategyName, run_trials

    _outputs(parser, [args.config, args.states], [args.json])
    cfg = _load_config(parser, args.config)
    path, states = _states(parser, args.states)
    if args.limit is not None:
        states = states[: args.limit]
    strategy: StrategyName = args.strategy or cfg.strategy.name
    seed = cfg.sim.seed if args.seed is None else args.seed
    noise = cfg.vision.noise_mm if args.noise_mm is None else args.noise_mm
    try:
        with _progress.bar(len(states), strategy, not args.no_progress, unit="trial") as bar:
            r = run_trials(
                states, strategy, seed, noise, config=cfg, progress=_progress.trial_updater(bar),
            )  # fmt: skip
    except (TypeError, ValueError) as e:
        parser.error(str(e))
    _print_summary(r.summary)
    if args.json is not None:
        record = {
            "format": TRIALS_JSON_FORMAT,
            "states": str(path),
            "target_xy": list(demo.TARGET_XY),
            "options": {
                "strategy": strategy, "seed": seed, "noise_mm": noise, "drop": cfg.vision.drop,
                "outliers": cfg.vision.outliers, "height_m": cfg.strategy.height_m, "plane_y_m": cfg.strategy.plane_y_m,
            },
            "summary": r.summary,
            "trials": {
                "landing_xy": r.landing_xy, "landing_error_m": r.landing_error_m, "returned": r.returned,
                "reachable": r.reachable, "in_play": r.in_play, "strike_xyz": r.strike_xyz, "hit_xyz": r.hit_xyz,
                "strike_error_m": r.strike_error_m, "verdict": r.verdict, "miss_reason": r.miss_reason, "error": r.error,
            },
        }  # fmt: skip
        _write(parser, args.json, json.dumps(_files.jsonable(record), indent=1, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    return 0


def _trace(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong import trial_log
    from pingpong.sim import trace_trial

    if args.mcap is not None:
        if not trial_log.available():
            parser.error(trial_log.MCAP_HINT)
        _outputs(parser, [args.config, args.states], [args.mcap])
    cfg = _load_config(parser, args.config)
    path, states = _states(parser, args.states)
    if args.index >= len(states):
        parser.error(f"--index {args.index}: {path} has {len(states)} states")
    try:
        tr = trace_trial(states[args.index], args.strategy, args.seed, args.index, config=cfg)
    except (TypeError, ValueError) as e:
        parser.error(str(e))
    s = tr.strike
    print(f"trial {tr.index} of {path} (strategy {tr.strategy}, seed {tr.seed}): {tr.verdict}, {len(tr)} ticks, {len(tr.frames)} frames, {len(tr.plan_t_s)} plans")
    if s is not None:
        err = "no hit" if s["error_m"] is None else f"{1e3 * s['error_m']:.1f} mm off the prediction"
        print(f"  strike planned for t = {s['predicted_t_s']:.3f} s: {err}")
    print("  events: " + (", ".join(f"{name} {t:.3f} s" for t, name in tr.events) or "-"))
    if args.mcap is not None:
        try:
            print(f"wrote {tr.to_mcap(args.mcap)}")
        except OSError as e:
            parser.exit(1, f"{parser.prog}: error: cannot write {args.mcap}: {e.strerror or e}\n")
    return 0


def _sweep(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong import _progress, plot, sweep

    if args.address is not None and args.backend != "ray":
        parser.error("--address is for --backend ray")
    if args.backend == "ray" and not sweep.ray_available():
        parser.error(sweep.RAY_HINT)
    try:
        grid = sweep.load_grid(args.grid)
    except (OSError, ValueError) as e:
        parser.error(f"--grid: {e}")
    out: Path = args.out
    if out.exists() and not out.is_dir():
        parser.error(f"--out {out}: not a directory")
    if not out.exists():
        if not out.parent.is_dir():
            parser.error(f"--out {out}: its parent directory does not exist")
        try:
            out.mkdir()
        except OSError as e:
            parser.error(f"--out {out}: {e.strerror or e}")
    figures = sweep.figure_paths(grid, out)
    summary_path, table_path = out / "summary.json", out / "cells.csv"
    _outputs(parser, list(grid.inputs()), [summary_path, table_path, *figures], figures=figures)
    n_chunks = len(grid.chunks())
    print(f"sweep {args.grid}: {len(grid.cells)} cells, {n_chunks} chunks of up to {grid.chunk} trials, backend {args.backend}")
    with _progress.bar(0, "sweep", not args.no_progress, unit="trial") as bar:

        def moved(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        try:
            result = sweep.run_sweep(grid, out, args.backend, args.address, args.workers, progress=moved)
        except sweep.GridError as e:
            parser.error(str(e))
        except OSError as e:
            parser.exit(1, f"{parser.prog}: error: cannot write a chunk in {out}: {e.strerror or e}\n")
    print(f"chunks: {result.ran} run, {result.skipped} found finished in {out / 'chunks'}")
    for c in result.cells:
        lo, hi = c["return_rate_reachable_ci95"]
        label = ", ".join(f"{f} {c[f]}" for f in grid.factors)
        print(
            f"  {label}: {c['returned_reachable']}/{c['reachable']} = {100 * c['return_rate_reachable']:.1f} % "
            f"[{100 * lo:.1f}, {100 * hi:.1f}], landing {demo._mm(c['median_landing_error_m'])}, "
            f"strike {demo._mm(c['median_strike_error_m'])}"
        )
    _write(parser, summary_path, sweep.summary_json(result))
    _write(parser, table_path, sweep.table_csv(result))
    try:
        written = plot.sweep_figures(grid.factors, result.cells, figures)
    except OSError as e:
        parser.exit(1, f"{parser.prog}: error: cannot write a figure in {out}: {e.strerror or e}\n")
    for p in [summary_path, table_path, *written]:
        print(f"wrote {p}")
    return 0


def _plan(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong.plan import DEFAULT_HOME, AXIS_NAMES, InfeasibleError, plan_strike

    if args.out is not None:
        _outputs(parser, [], [args.out], figures=[args.out])
    home = np.array(DEFAULT_HOME, dtype=np.float64)
    current = np.column_stack([home, np.zeros(5), np.zeros(5)])
    pose = [*args.strike, 0.0, 0.0]
    try:
        traj = plan_strike(current, pose, args.velocity, args.t_hit)
    except InfeasibleError as e:
        earliest = e.earliest_t_hit_s
        hint = f"; earliest feasible --t-hit {earliest:.4f}" if earliest is not None else "; no strike time works"
        print(f"pingpong plan: infeasible: {e.reason}{hint}", file=sys.stderr)
        return 1
    except (TypeError, ValueError) as e:
        parser.error(str(e))
    pos, vel, _acc = traj.sample(traj.t_hit_s)
    print(f"t_hit {traj.t_hit_s:.4f} s, follow-through done {traj.t_stopped_s:.4f} s, home at rest {traj.duration_s:.4f} s")
    print("at t_hit:  " + "  ".join(f"{n} {x:+.4f}" for n, x in zip(AXIS_NAMES, pos)) + "   (m, rad; frame M)")
    print("velocity:  " + "  ".join(f"{n} {x:+.4f}" for n, x in zip(AXIS_NAMES, vel)) + "   (m/s, rad/s)")
    if args.out is not None:
        from pingpong.plot import strike_plan_figure

        try:
            print(f"wrote {strike_plan_figure(traj, args.out)}")
        except OSError as e:
            parser.exit(1, f"pingpong plan: error: cannot write {args.out}: {e.strerror or e}\n")
    return 0


def _read_trials_json(parser: argparse.ArgumentParser, path: Path) -> dict[str, Any]:
    try:
        _files.check_input(path)
        rec = json.loads(path.read_text(encoding="utf-8"))
    except RecursionError:
        parser.error(f"--json {path}: nested too deeply to be a trials record")
    except (OSError, ValueError) as e:
        parser.error(f"--json {path}: {e}")
    if not isinstance(rec, dict) or not isinstance(rec.get("summary"), dict) or not isinstance(rec.get("trials"), dict):
        parser.error(f"--json {path}: not a `pingpong trials --json` record (needs 'summary' and 'trials')")
    s = rec["summary"]
    missing = [k for k in ("strategy", "trials", "reachable", "returned", "returned_reachable") if k not in s]
    if missing or "landing_xy" not in rec["trials"]:
        parser.error(f"--json {path}: the record lacks {', '.join(missing or ['trials.landing_xy'])}")
    try:
        xy = np.array(rec["trials"]["landing_xy"], dtype=np.float64).reshape(-1, 2)  # null -> NaN
    except (TypeError, ValueError) as e:
        parser.error(f"--json {path}: trials.landing_xy is not an (n, 2) array: {e}")
    rec["trials"]["landing_xy"] = xy
    return rec


def _plot(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong import plot

    records = [_read_trials_json(parser, p) for p in args.json]
    names = [str(r["summary"]["strategy"]) for r in records]
    if len(set(names)) != len(names):
        parser.error(f"--json: one file per strategy, got {', '.join(names)}")
    target = records[0].get("target_xy", list(demo.TARGET_XY))
    args.out.mkdir(parents=True, exist_ok=True)
    written = [plot.return_rate_figure([r["summary"] for r in records], args.out / "return_rates.png")]
    written.append(
        plot.landing_points_figure(
            {n: r["trials"]["landing_xy"] for n, r in zip(names, records)},
            (float(target[0]), float(target[1])),
            args.out / "landing_points.png",
            {n: r["summary"].get("median_landing_error_m") for n, r in zip(names, records)},
        )
    )
    for w in written:
        print(f"wrote {w}")
    return 0


def _estimator_keys(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, Any]:
    """The predictor's ``[estimator]`` keys: the configuration's (``--config``, else the
    defaults), with ``--[no-]learn-bounce`` / ``--[no-]learn-spin-prior`` over them."""
    keys = dict(_load_config(parser, args.config).estimator)
    for key in ("learn_bounce", "learn_spin_prior"):
        flag = getattr(args, key)
        if flag is not None:
            keys[key] = flag
    return keys


def _eval_prediction(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from pingpong import eval_prediction as ev
    from pingpong import tracks

    per = None if args.json is None else args.json.with_suffix(".flights.jsonl")
    _outputs(parser, [args.tracks, args.paper_errors], [args.json, per, args.plot], figures=[args.plot])
    try:
        recorded = tracks.load(args.tracks)
        fs = tracks.flights(recorded, turn=args.turn, fit_table=args.fit_table)
    except (OSError, ValueError) as e:
        parser.error(f"--tracks {args.tracks}: {e}")
    if not fs.flights:
        parser.error(f"--tracks {args.tracks}: no flight of at least 8 frames")
    flights = fs.flights[: args.limit] if args.limit is not None else fs.flights
    paper_path = args.paper_errors
    if paper_path is None and args.observe_frames is not None:
        beside = args.tracks.parent / "crossing_errors.csv"
        paper_path = beside if beside.is_file() else None
    shots: dict[str, ev.PaperShot] = {}
    paper_z: dict[str, float] = {}
    z_note = f"z = {args.plane_z:g} m"
    if paper_path is not None and args.observe_frames is not None:
        try:
            shots = ev.load_paper_errors(paper_path)
            z_raw, spread = ev.paper_height_m(recorded, shots)
        except (OSError, ValueError) as e:
            parser.error(f"--paper-errors {paper_path}: {e}")
        # The paper's crossings lie at z_raw in the recording's frame; in each flight's frame the
        # same points are at the flight's measured z at the paper's crossing time.
        for f in flights:
            s = shots.get(f.source_id)
            t = f.track.t_s
            if s is not None and s.crossing_t_s is not None and t[0] <= s.crossing_t_s <= t[-1]:
                paper_z[f.track.id] = float(np.interp(s.crossing_t_s, t, f.track.pos_m[:, 2]))
        z_note = f"the paper's height: z = {1e3 * z_raw:.1f} mm in the recording's frame (all within {1e3 * spread:.2f} mm)"
    estimator = _estimator_keys(parser, args)
    opts = ev.EvalOptions(
        horizons_ms=args.horizons_ms, plane_z_m=args.plane_z, bounce_lead_ms=args.bounce_lead_ms,
        observe_frames=args.observe_frames, paper_z_m=paper_z, session=args.session, model=args.model,
        estimator=estimator,
    )  # fmt: skip
    try:
        opts.predictor()
    except ValueError as err:
        parser.error(f"--config {args.config}: {err}")
    summary, records = ev.evaluate(flights, opts)
    if fs.table_fit is not None:
        tf = fs.table_fit
        print(
            f"table fit: top at {1e3 * tf.height_m:+.1f} mm, tilt {tf.tilt_deg:.2f} deg (dz/dx {tf.slope_x:+.4f}, "
            f"dz/dy {tf.slope_y:+.4f}{'' if tf.tilt_fitted else ', height only'}), {tf.bounces_used} bounces "
            f"({tf.bounces_dropped} dropped), rms {1e3 * tf.rms_residual_m:.1f} mm"
        )
        summary["table_fit"] = {k: v for k, v in tf.__dict__.items()}
    rates = [f.stats.rate_hz for f in flights]
    noise = np.array([f.stats.noise_m for f in flights]) * 1e3
    print(
        f"{args.tracks}: {len(flights)} flights ({fs.contacts} paddle contacts, {fs.gap_splits} gap splits, "
        f"{fs.dropped_short} short pieces dropped), frame rate {np.median(rates):.1f} Hz, "
        f"noise (median, mm) x {np.nanmedian(noise[:, 0]):.2f} y {np.nanmedian(noise[:, 1]):.2f} z {np.nanmedian(noise[:, 2]):.2f}"
    )
    print(ev.format_summary(summary, opts))
    bm = summary.get("bounce_map_end")
    if bm is not None:
        print(
            f"bounce map at the end: e {bm['restitution']:.4f}, mu {bm['friction']:.4f}, alpha_max {bm['alpha_max']:.4f} "
            f"(learned from {bm['learned_from']} bounces)"
        )
    sp = summary.get("spin_prior_end")
    if sp is not None and sp["mean_rad_s"] is not None:
        m, sg = sp["mean_rad_s"], sp["sigma_rad_s"]
        print(
            f"spin prior at the end: topspin {m[0]:.1f} +- {sg[0]:.1f}, sidespin {m[1]:.1f} +- {sg[1]:.1f}, "
            f"about the velocity {m[2]:.1f} +- {sg[2]:.1f} rad/s (learned from {sp['learned_from']} bounces)"
        )
    summary["options"] = {
        "tracks": str(args.tracks), "fit_table": args.fit_table, "turn": args.turn, "horizons_ms": list(args.horizons_ms),
        "plane_z_m": args.plane_z, "bounce_lead_ms": args.bounce_lead_ms, "observe_frames": args.observe_frames,
        "limit": args.limit, "session": args.session, "model": args.model,
        "config": None if args.config is None else str(args.config), "estimator": dict(estimator),
        "learn_bounce": estimator["learn_bounce"], "learn_spin_prior": estimator["learn_spin_prior"],
    }  # fmt: skip
    if args.observe_frames is not None and shots:
        table = ev.paper_table(records, shots)
        summary["paper_table"] = table
        print(ev.format_paper(table, args.observe_frames, z_note))
    if args.json is not None:
        per = args.json.with_suffix(".flights.jsonl")
        _write(parser, per, "".join(json.dumps(_files.jsonable(r), allow_nan=False) + "\n" for r in records))
        _write(parser, args.json, json.dumps(_files.jsonable(summary), indent=1, allow_nan=False) + "\n")
        print(f"wrote {args.json} and {per}")
    if args.plot is not None:
        try:
            print(f"wrote {ev.figure(records, summary, opts, args.plot)}")
        except OSError as e:
            parser.exit(1, f"pingpong eval-prediction: error: cannot write {args.plot}: {e.strerror or e}\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Runs the CLI; returns the exit code (argparse exits with 2 on bad arguments, Ctrl-C
    ends with one line and 130)."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("pingpong: interrupted", file=sys.stderr)
        return 130


def _main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "demo":
        cfg = _load_config(parser, args.config)
        limit = cfg.demo.limit if args.limit is None else args.limit
        seed = cfg.sim.seed if args.seed is None else args.seed
        from pingpong.data import default_states_path, load_states

        try:
            # The states are read (and refused) before the run starts.
            load_states(args.states if args.states is not None else default_states_path())
        except (OSError, ValueError) as e:
            parser.error(f"--states: {e}")
        return demo.run(args.states, limit, seed, args.out, cfg, progress=not args.no_progress)
    if args.command == "trials":
        return _trials(parser, args)
    if args.command == "plan":
        return _plan(parser, args)
    if args.command == "sweep":
        return _sweep(parser, args)
    if args.command == "trace":
        return _trace(parser, args)
    if args.command == "plot":
        return _plot(parser, args)
    if args.command == "eval-prediction":
        return _eval_prediction(parser, args)
    return 2  # pragma: no cover (argparse requires a command)


if __name__ == "__main__":
    sys.exit(main())

"""The main job: a simulated match against real incoming balls, then the predictor alone.

Part 1 (closed loop): for every real rally state (DeepMind's data, frame T) and each strike
strategy (fuzzy, margin, fixed-height, virtual-plane), the robot's own controller and drivers play the
ball in the simulated world (``pingpong.sim.run_trials``: rapier gantry, drawn ball physics,
a 2 mm camera with dropped frames and outliers, the referee). Prints a summary table and
writes ``return_rates.png`` and ``landing_points.png``. Then one representative ball (the
first that every strategy returned legally) is traced tick by tick per strategy
(``pingpong.sim.trace_trial``, the same trial): ``paddle_path_<strategy>.png`` (the paddle
path planned against executed, the X/Y axis speeds; Yang 2010, figs 5-6) and
``strike_candidates.png`` (the ball's side view with the candidate and selected striking
points per strategy; Su, fig 5).

Part 2 (prediction): the truth is the core's own ball model (``simulate_ball``); the camera
sees it at 100 Hz with sigma = 2 mm noise, 10 % dropped frames and 1 % outliers of 0.3 m. The
predictor is fed until 300, 150 and 50 ms before the ball rises through z = 0.25 m after its
bounce on the robot's half, and predicts that crossing. Writes ``prediction_side_view.png``
and ``prediction_errors.png``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from pingpong import _progress, plot
from pingpong.ball import simulate_ball
from pingpong.data import default_states_path, load_states
from pingpong.predict import Predictor
from pingpong.config import Config
from pingpong.sim import (
    STRATEGIES,
    TrialResults,
    TrialTrace,
    run_trials,
    trace_trial,
    wilson_interval,
)

STRIKE_Z_M = 0.25
HORIZONS_S = (0.30, 0.15, 0.05)
#: The controller's landing target, m, frame T.
TARGET_XY = (0.0, 0.8)
#: States used by the prediction part (the second, smaller part).
PREDICTION_STATES = 100


def _crossing(tr: np.ndarray) -> tuple[float, np.ndarray] | None:
    """Truth: first rising crossing of z = STRIKE_Z_M after the first bounce with y < 0."""
    vz = tr[:, 6]
    bounces = np.nonzero((vz[:-1] < 0) & (vz[1:] > 0) & (tr[1:, 2] < 0))[0]
    if len(bounces) == 0:
        return None
    a = bounces[0] + 1
    up = np.nonzero((tr[a:-1, 3] < STRIKE_Z_M) & (tr[a + 1 :, 3] >= STRIKE_Z_M))[0]
    if len(up) == 0:
        return None
    i = up[0] + a
    w = (STRIKE_Z_M - tr[i, 3]) / (tr[i + 1, 3] - tr[i, 3])
    return float(tr[i, 0] + w * (tr[i + 1, 0] - tr[i, 0])), tr[i, 1:4] + w * (tr[i + 1, 1:4] - tr[i, 1:4])


def _frames(tr: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    rows = tr[::10, :4].copy()  # 100 Hz from the 1 ms truth
    rows[:, 1:] += rng.normal(0.0, 0.002, size=(len(rows), 3))
    out = rng.random(len(rows)) < 0.01
    rows[out, 1:] += rng.normal(0.0, 1.0, size=(int(out.sum()), 3)) * (0.3 / np.sqrt(3))
    keep = rng.random(len(rows)) >= 0.10
    return rows[keep]


def prediction_part(path: Path, states: np.ndarray, seed: int, out_dir: Path, progress: bool = True) -> list[Path]:
    """Part 2: the predictor alone on noisy frames of the model's truth (``progress``: a bar on a TTY)."""
    print(f"\n== Part 2: the predictor alone, {len(states)} real rally states ==")
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    errors: dict[float, list[tuple[float, float]]] = {h: [] for h in HORIZONS_S}
    misses = {h: 0 for h in HORIZONS_S}
    examples: list[tuple[np.ndarray, np.ndarray, float, np.ndarray]] = []
    n_cross = 0
    bar = _progress.bar(len(states), "prediction", progress)
    for s in states:
        bar.update(1)
        tr = simulate_ball(s[0:3], s[3:6], s[6:9], 1.5)
        truth = _crossing(tr)
        if truth is None:
            continue
        n_cross += 1
        t_cross, p_cross = truth
        frames = _frames(tr, rng)
        for h in HORIZONS_S:
            p = Predictor()
            p.feed(frames[frames[:, 0] <= t_cross - h])
            c = p.predict_crossing("z", STRIKE_Z_M)
            if c is None:
                misses[h] += 1
                continue
            errors[h].append((float(np.linalg.norm(c.position[:2] - p_cross[:2])), abs(c.t_s - t_cross)))
            if h == 0.15 and len(examples) < 8:
                examples.append((tr, frames, c.t_s, c.position))
    bar.close()
    dt = time.perf_counter() - t0
    print(f"{n_cross} rise through z = {STRIKE_Z_M} m after their bounce on the robot's half")
    print("frames: 100 Hz, sigma 2 mm, 10 % dropped, 1 % outliers of 0.3 m\n")
    print(f"{'ahead':>8} | {'pos median':>10} {'pos p95':>8} | {'time median':>11} {'time p95':>8} | misses")
    for h in HORIZONS_S:
        e = np.array(errors[h]) if errors[h] else np.zeros((0, 2))
        if len(e) == 0:
            print(f"{h * 1e3:6.0f}ms | no predictions")
            continue
        pm, pp = np.median(e[:, 0]) * 1e3, np.percentile(e[:, 0], 95) * 1e3
        tm, tp = np.median(e[:, 1]) * 1e3, np.percentile(e[:, 1], 95) * 1e3
        print(f"{h * 1e3:6.0f}ms | {pm:8.2f}mm {pp:6.1f}mm | {tm:9.2f}ms {tp:6.2f}ms | {misses[h]}")
    print(f"({dt:.1f} s)")
    return plot.prediction_figures(examples, {h: np.array(v) for h, v in errors.items()}, out_dir)


def _mm(x: float | None) -> str:
    return "-" if x is None else f"{x * 1e3:.1f} mm"


def _top_misses(misses: dict[str, int], k: int = 3) -> str:
    top = sorted(misses.items(), key=lambda kv: (-kv[1], kv[0]))[:k]
    return ", ".join(f"{name} {n}" for name, n in top) or "-"


def representative(results: list[TrialResults]) -> int:
    """The trial to trace: of the balls every strategy returned legally (else those the first
    strategy returned), the one whose landing error under the first strategy is nearest that
    strategy's median; 0 when there is none."""
    if not results:
        return 0
    legal = np.logical_and.reduce([r.returned for r in results])
    if not legal.any():
        legal = results[0].returned
    if not legal.any():
        return 0
    err = results[0].landing_error_m
    med = float(np.median(err[legal]))
    gap = np.where(legal, np.abs(err - med), np.inf)
    return int(np.argmin(gap))


def trace_part(
    states: np.ndarray, index: int, seed: int, out_dir: Path, config: Config | None = None
) -> tuple[dict[str, TrialTrace], list[Path]]:
    """One ball traced per strategy (the same trial as the match's ``index``) and its figures."""
    traces: dict[str, TrialTrace] = {
        name: trace_trial(states[index], name, seed, index, config=config) for name in STRATEGIES
    }
    print(f"\ntraced trial {index} (tick by tick, the same trial as above; landing error near the median):")
    written = []
    for name, tr in traces.items():
        s = tr.strike
        if s is None:
            print(f"  {name:>13}: {tr.verdict}, no strike planned")
        else:
            k = tr.tick_at(s["predicted_t_s"])
            err = float(np.linalg.norm(tr.executed_pos[k, :3] - tr.planned_pos[k, :3]))
            print(
                f"  {name:>13}: {tr.verdict}, {len(tr.plan_t_s)} plans, strike at t = {s['predicted_t_s']:.3f} s, "
                f"|executed - planned| paddle position at the hit {err * 1e3:.1f} mm"
            )
        written.append(plot.paddle_path_figure(tr, out_dir / f"paddle_path_{name}.png"))
    written.append(plot.strike_candidates_figure(traces, out_dir / "strike_candidates.png"))
    return traces, written


def match_part(
    path: Path,
    states: np.ndarray,
    seed: int,
    out_dir: Path,
    config: Config | None = None,
    progress: bool = True,
) -> list[Path]:
    """Part 1: the closed-loop trials per strategy, the summary table and its figures, and
    one representative ball traced per strategy with its figures.

    ``config``: the run configuration (every key but the strategy and the seed; default
    ``Config()``), e.g. from ``--config``; ``progress``: a bar per strategy on a TTY.
    """
    print(f"== Part 1: simulated match, {len(states)} real rally states from {path}, seed {seed} ==")
    results: list[TrialResults] = []
    for name in STRATEGIES:
        with _progress.bar(len(states), name, progress, unit="trial") as bar:
            r = run_trials(states, name, seed, config=config, progress=_progress.trial_updater(bar))
        s = r.summary
        print(
            f"  {name}: {len(states)} trials, {s['wall_time_s']:.1f} s ({s['threads']} threads, "
            f"{s['realtime_factor']:.0f}x real time)",
            flush=True,
        )
        results.append(r)
    print()
    head = (
        f"{'strategy':>13} | {'trials':>6} {'reachable':>9} {'legal':>5} | "
        f"{'return rate of reachable [95 % CI]':>34} | {'landing err':>11} {'p90':>9} {'strike err':>10} | "
        f"{'top misses':<48} | {'wall':>6}"
    )
    print(head)
    print("-" * len(head))
    for r in results:
        s = r.summary
        lo, hi = wilson_interval(s["returned_reachable"], s["reachable"])
        rate = f"{100 * s['return_rate_reachable']:5.1f} % [{100 * lo:4.1f}, {100 * hi:5.1f}]"
        print(
            f"{s['strategy']:>13} | {s['trials']:>6} {s['reachable']:>9} {s['returned']:>5} | {rate:>34} | "
            f"{_mm(s['median_landing_error_m']):>11} {_mm(s['p90_landing_error_m']):>9} "
            f"{_mm(s['median_strike_error_m']):>10} | "
            f"{_top_misses(s['misses']):<48} | {s['wall_time_s']:5.1f}s"
        )
    violations = sum(int(r.summary["limit_violations"]) for r in results)
    errors = sum(int(r.summary["errors"]) for r in results)
    print(
        "\nlegal = legal returns of all trials; reachable = the oracle found a feasible strike; "
        "landing err = median distance of the legal returns' landing to the target (p90: its 90th percentile) "
        f"{TARGET_XY} m; strike err = median |actual - predicted| ball centre at the hit. "
        f"Limit violations: {violations}; failed trials: {errors}."
    )
    rows = [dict(r.summary) for r in results]
    written = [plot.return_rate_figure(rows, out_dir / "return_rates.png")]
    written.append(
        plot.landing_points_figure(
            {r.strategy: r.landing_xy for r in results},
            TARGET_XY,
            out_dir / "landing_points.png",
            {r.strategy: r.summary["median_landing_error_m"] for r in results},
        )
    )
    written += trace_part(states, representative(results), seed, out_dir, config)[1]
    return written


def run(
    states_path: Path | None,
    limit: int,
    seed: int,
    out_dir: Path,
    config: Config | None = None,
    progress: bool = True,
) -> int:
    """``python -m pingpong demo``: both parts; returns the exit code (``config``: see
    :func:`match_part`; ``progress``: bars on stderr when it is a TTY)."""
    path = states_path or default_states_path()
    _ids, states = load_states(path)
    states = states[:limit]
    t0 = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    written = match_part(path, states, seed, out_dir, config, progress)
    written += prediction_part(path, states[:PREDICTION_STATES], seed, out_dir, progress)
    print()
    for w in written:
        print(f"wrote {w}")
    print(f"demo: {time.perf_counter() - t0:.1f} s")
    return 0

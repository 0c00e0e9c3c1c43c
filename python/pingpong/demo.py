"""The main job: track real incoming balls from noisy simulated stereo frames and predict
where they cross the strike plane; print a summary and write plots under ``out/``.

For every real state (DeepMind's data, frame T) the truth is the core's own ball model
(``simulate_ball``); the camera sees it at 100 Hz with sigma = 2 mm noise, 10 % dropped
frames and 1 % outliers of 0.3 m. The predictor is fed until 300, 150 and 50 ms before the
ball rises through z = 0.25 m after its bounce on the robot's half, and predicts that crossing.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from pingpong import plot
from pingpong.ball import simulate_ball
from pingpong.data import default_states_path, load_states
from pingpong.predict import Predictor

STRIKE_Z_M = 0.25
HORIZONS_S = (0.30, 0.15, 0.05)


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


def run(states_path: Path | None, limit: int, seed: int, out_dir: Path) -> int:
    path = states_path or default_states_path()
    ids, states = load_states(path)
    states = states[:limit]
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    errors: dict[float, list[tuple[float, float]]] = {h: [] for h in HORIZONS_S}
    misses = {h: 0 for h in HORIZONS_S}
    examples: list[tuple[np.ndarray, np.ndarray, float, np.ndarray]] = []
    n_cross = 0
    for k, s in enumerate(states):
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
        if (k + 1) % 50 == 0:
            print(f"  {k + 1}/{len(states)} balls", flush=True)
    dt = time.perf_counter() - t0
    print(f"\npingpong demo: {len(states)} real rally states from {path}")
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
    print(f"\n{dt:.1f} s")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = plot.prediction_figures(examples, {h: np.array(v) for h, v in errors.items()}, out_dir)
    for w in written:
        print(f"wrote {w}")
    return 0

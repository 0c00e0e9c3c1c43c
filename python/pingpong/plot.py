"""Plots (matplotlib, Agg backend): imported lazily so that ``import pingpong`` stays fast."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

TABLE_HALF_LENGTH_M = 1.37
NET_HEIGHT_M = 0.1525


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def prediction_figures(
    examples: list[tuple[np.ndarray, np.ndarray, float, np.ndarray]],
    errors: dict[float, np.ndarray],
    out_dir: Path,
) -> list[Path]:
    """Side view of tracked balls with the predicted strike crossing, and error histograms.

    ``examples``: (truth (N, 10), frames (M, 4), predicted t_s, predicted position (3,));
    ``errors``: horizon_s -> (K, 2) array of (position error m, time error s).
    """
    plt = _pyplot()
    paths = []
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot([-TABLE_HALF_LENGTH_M, TABLE_HALF_LENGTH_M], [0, 0], color="green", lw=4, label="table")
    ax.plot([0, 0], [0, NET_HEIGHT_M], color="gray", lw=3, label="net")
    for i, (tr, frames, _t, pos) in enumerate(examples):
        ax.plot(tr[:, 2], tr[:, 3], color="C0", lw=0.8, alpha=0.7, label="true path" if i == 0 else None)
        ax.plot(frames[:, 2], frames[:, 3], ".", color="C1", ms=2, label="frames" if i == 0 else None)
        ax.plot(pos[1], pos[2], "x", color="C3", ms=8, mew=2, label="predicted strike (150 ms ahead)" if i == 0 else None)
    ax.axhline(0.25, color="C3", lw=0.5, ls="--")
    ax.set_xlabel("y, table frame T (m)  (robot at -y)")
    ax.set_ylabel("z (m)")
    ax.set_title("Real incoming balls: truth, camera frames, and the predicted strike-plane crossing")
    ax.set_xlim(-1.8, 1.6)
    ax.set_ylim(-0.05, 0.8)
    ax.legend(loc="upper right", fontsize=8)
    p = out_dir / "prediction_side_view.png"
    fig.tight_layout()
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for h, e in sorted(errors.items(), reverse=True):
        if len(e) == 0:
            continue
        axes[0].hist(e[:, 0] * 1e3, bins=np.linspace(0, 60, 41), histtype="step", label=f"{h * 1e3:.0f} ms ahead")
        axes[1].hist(e[:, 1] * 1e3, bins=np.linspace(0, 15, 41), histtype="step", label=f"{h * 1e3:.0f} ms ahead")
    axes[0].set_xlabel("horizontal position error at z = 0.25 m (mm)")
    axes[1].set_xlabel("time error (ms)")
    for a in axes:
        a.set_ylabel("balls")
        a.legend()
    fig.suptitle("Strike-plane prediction error")
    fig.tight_layout()
    p = out_dir / "prediction_errors.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths

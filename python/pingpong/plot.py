"""Plots (matplotlib, Agg backend): imported lazily so that ``import pingpong`` stays fast."""

from __future__ import annotations

import numbers
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pingpong import _files

TABLE_HALF_LENGTH_M = 1.37
NET_HEIGHT_M = 0.1525


def _check_path(path: Any) -> None:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or a Path, not {type(path).__name__}")


def _check_trace(trace: Any, name: str) -> None:
    from pingpong.sim import TrialTrace

    if not isinstance(trace, TrialTrace):
        raise TypeError(f"{name} must be a pingpong.sim.TrialTrace, not {type(trace).__name__}")


def _check_rows(rows: Any) -> None:
    """Summaries of :func:`return_rate_figure`: counts that are ints with 0 <= n <= d."""
    if not isinstance(rows, (list, tuple)):
        raise TypeError(f"rows must be a list of summaries, not {type(rows).__name__}")
    for i, r in enumerate(rows):
        if not isinstance(r, Mapping):
            raise TypeError(f"rows[{i}] must be a summary mapping, not {type(r).__name__}")
        missing = [k for k in ("strategy", "returned_reachable", "reachable", "returned", "trials") if k not in r]
        if missing:
            raise ValueError(f"rows[{i}] lacks {', '.join(missing)}")
        for n, d in (("returned_reachable", "reachable"), ("returned", "trials")):
            for k in (n, d):
                if isinstance(r[k], bool) or not isinstance(r[k], (numbers.Integral, np.integer)):
                    raise TypeError(f"rows[{i}][{k!r}] must be an int, not {type(r[k]).__name__}")
            if not 0 <= r[n] <= r[d]:
                raise ValueError(f"rows[{i}]: need 0 <= {n} <= {d}, got {r[n]} and {r[d]}")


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
    _files.save_figure(fig, p, dpi=120)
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
    _files.save_figure(fig, p, dpi=120)
    plt.close(fig)
    paths.append(p)
    return paths


TABLE_HALF_WIDTH_M = 0.7625
#: Colours of the strategies in every figure.
STRATEGY_COLOURS = {"fuzzy": "C0", "margin": "C3", "fixed-height": "C1", "virtual-plane": "C2"}


def _table_top_view(ax: Any) -> None:
    """Table outline (frame T, top view), centre line and net."""
    w, h = TABLE_HALF_WIDTH_M, TABLE_HALF_LENGTH_M
    ax.fill([-w, w, w, -w], [-h, -h, h, h], color="#2e7d4f", alpha=0.18, zorder=0)
    ax.plot([-w, w, w, -w, -w], [-h, -h, h, h, -h], color="#1b5e20", lw=2, zorder=1)
    ax.plot([0, 0], [-h, h], color="#1b5e20", lw=0.6, ls=":", zorder=1)
    ax.plot([-w - 0.15, w + 0.15], [0, 0], color="0.3", lw=3, zorder=1, label="net")
    ax.set_aspect("equal")
    ax.set_xlim(-w - 0.25, w + 0.25)
    ax.set_ylim(-h - 0.15, h + 0.15)
    ax.set_xlabel("x (m), table frame T")


def return_rate_figure(rows: list[dict[str, Any]], path: Path) -> Path:
    """Bars of legal-return rates per strategy with 95 % Wilson intervals.

    ``rows``: per strategy ``{"strategy", "returned_reachable", "reachable", "returned",
    "trials"}``; two bars each: of the reachable balls and of all trials.

    Raises:
        TypeError, ValueError: rows that are not such summaries (counts not ints, more
            returns than balls), a path that is not a path.
    """
    _check_rows(rows)
    _check_path(path)
    from pingpong.sim import wilson_interval

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    x = np.arange(len(rows))
    width = 0.38
    for k, (key_n, key_d, label, hatch) in enumerate(
        (("returned_reachable", "reachable", "of reachable balls", ""), ("returned", "trials", "of all trials", "//"))
    ):
        rates, lo, hi = [], [], []
        for r in rows:
            n, d = int(r[key_n]), int(r[key_d])
            p = n / d if d else 0.0
            a, b = wilson_interval(n, d)
            rates.append(100 * p)
            lo.append(max(0.0, 100 * (p - a)))  # rounding at p = 0 or 1
            hi.append(max(0.0, 100 * (b - p)))
        colours = [STRATEGY_COLOURS.get(r["strategy"], "C7") for r in rows]
        bars = ax.bar(
            x + (k - 0.5) * width,
            rates,
            width,
            yerr=[lo, hi],
            capsize=5,
            color=colours,
            alpha=1.0 if k == 0 else 0.45,
            hatch=hatch,
            edgecolor="black",
            label=label,
        )
        for bar, v in zip(bars, rates):
            ax.text(bar.get_x() + bar.get_width() / 2, 2, f"{v:.0f} %", ha="center", va="bottom", fontsize=9)
    ax.set_xticks(x, [f"{r['strategy']}\n(n = {r['trials']}, {r['reachable']} reachable)" for r in rows])
    ax.set_ylabel("legal returns (%)")
    ax.set_ylim(0, 105)
    ax.set_title("Simulated returns of real incoming balls, 95 % Wilson intervals")
    ax.legend(loc="upper right", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    _files.save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def landing_points_figure(
    landings: dict[str, np.ndarray], target_xy: tuple[float, float], path: Path, errors_m: dict[str, float | None] | None = None
) -> Path:
    """Top view of the table with the legal returns' landing points per strategy and the target.

    ``landings``: strategy -> (k, 2) landing points, m, frame T (NaN rows are skipped);
    ``errors_m``: strategy -> median landing error, m (drawn as a circle round the target).

    Raises:
        TypeError, ValueError: landings that are not (k, 2) real arrays, a non-finite or
            misshapen target, a path that is not a path.
    """
    from pingpong._validate import as_float_array

    if not isinstance(landings, Mapping):
        raise TypeError(f"landings must be a mapping strategy -> (k, 2) array, not {type(landings).__name__}")
    checked = {}
    for name, xy in landings.items():
        if isinstance(xy, (str, bytes)) or not isinstance(xy, (np.ndarray, list, tuple)):
            raise TypeError(f"landings[{name!r}] must be a (k, 2) array, not {type(xy).__name__}")
        a = np.asarray(xy)
        if a.size == 0:
            a = np.zeros((0, 2))
        if a.dtype.kind not in "fiu":
            raise TypeError(f"landings[{name!r}] must be a real array, got dtype {a.dtype}")
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"landings[{name!r}] must have shape (k, 2), got {a.shape}")
        checked[name] = a.astype(np.float64)  # NaN rows allowed: skipped
    landings = checked
    t = as_float_array(target_xy, "target_xy", (2,))
    target_xy = (float(t[0]), float(t[1]))
    _check_path(path)
    plt = _pyplot()
    n = max(len(landings), 1)
    fig, axes = plt.subplots(
        2, n, figsize=(3.6 * n, 9.0), squeeze=False, gridspec_kw={"height_ratios": [2.0, 1.0]}
    )
    zoom = 0.3
    for k, (name, xy) in enumerate(landings.items()):
        ax, az = axes[0][k], axes[1][k]
        _table_top_view(ax)
        pts = xy[np.all(np.isfinite(xy), axis=1)] if len(xy) else np.zeros((0, 2))
        c = STRATEGY_COLOURS.get(name, "C7")
        med = (errors_m or {}).get(name)
        for a, size in ((ax, 7), (az, 12)):
            a.scatter(pts[:, 0], pts[:, 1], s=size, color=c, alpha=0.6, edgecolors="none", zorder=2, label=f"landing ({len(pts)})")
            a.plot(*target_xy, marker="+", ms=14, mew=2, color="red", zorder=4, ls="none", label="target")
            if med is not None:
                a.add_patch(
                    plt.Circle(target_xy, med, fill=False, color="red", ls="--", lw=1.2, zorder=3, label=f"median error {med * 1e3:.0f} mm")
                )
        ax.add_patch(
            plt.Rectangle((target_xy[0] - zoom, target_xy[1] - zoom), 2 * zoom, 2 * zoom, fill=False, color="0.2", lw=0.8, ls="-.", zorder=3)
        )
        ax.text(0, -TABLE_HALF_LENGTH_M + 0.08, "robot's half", ha="center", fontsize=8, color="0.3")
        ax.text(0, TABLE_HALF_LENGTH_M - 0.15, "opponent's half", ha="center", fontsize=8, color="0.3")
        ax.set_title(name)
        ax.legend(loc="upper center", fontsize=7, framealpha=0.9, bbox_to_anchor=(0.5, 0.46))
        az.set_xlim(target_xy[0] - zoom, target_xy[0] + zoom)
        az.set_ylim(target_xy[1] - zoom, target_xy[1] + zoom)
        az.set_aspect("equal")
        az.set_facecolor("#e3efe7")
        az.grid(alpha=0.4)
        az.set_xlabel("x (m), frame T")
        az.set_title(f"{name}: around the target", fontsize=9)
    axes[0][0].set_ylabel("y (m), table frame T (robot at -y)")
    axes[1][0].set_ylabel("y (m), frame T")
    fig.suptitle("Where the legal returns landed (top view)")
    fig.tight_layout()
    _files.save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def strike_plan_figure(traj: Any, path: Path, n: int = 600) -> Path:
    """The X/Y/Z axis positions and speeds of a strike plan against time, the hit marked.

    As the first paper's figures 5-6: ``traj`` is a :class:`pingpong.StrikeTrajectory`
    (frame M, m and m/s); sampled at ``n`` times over ``[0, duration_s]``.

    Raises:
        TypeError: ``traj`` is not a StrikeTrajectory, ``n`` not an int, a path that is not
            a path. ValueError: ``n < 2``.
    """
    from pingpong.plan import StrikeTrajectory

    if not isinstance(traj, StrikeTrajectory):
        raise TypeError(f"traj must be a pingpong.StrikeTrajectory, not {type(traj).__name__}")
    if isinstance(n, bool) or not isinstance(n, (numbers.Integral, np.integer)):
        raise TypeError(f"n must be an int, not {type(n).__name__}")
    if not 2 <= int(n) <= 10**7:
        raise ValueError(f"n must be in [2, 10**7], got {n}")
    _check_path(path)
    plt = _pyplot()
    t_end = max(float(traj.duration_s), float(traj.t_hit_s)) * 1.05
    ts = np.linspace(0.0, t_end, n)
    pos, vel, _acc = traj.sample_many(ts)
    p_hit, v_hit, _ = traj.sample(traj.t_hit_s)
    fig, (ax_p, ax_v) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    for k, name in enumerate(("X", "Y", "Z")):
        c = f"C{k}"
        ax_p.plot(ts, pos[:, k], color=c, label=name)
        ax_v.plot(ts, vel[:, k], color=c, label=f"v{name}")
        ax_p.plot(traj.t_hit_s, p_hit[k], "o", color=c, ms=6, zorder=3)
        ax_v.plot(traj.t_hit_s, v_hit[k], "o", color=c, ms=6, zorder=3)
    for ax in (ax_p, ax_v):
        ax.axvline(traj.t_hit_s, color="red", ls="--", lw=1.0, label=f"hit, t = {traj.t_hit_s:.3f} s")
        ax.axvline(traj.t_stopped_s, color="0.5", ls=":", lw=1.0, label="follow-through done")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    ax_p.set_ylabel("axis position (m), frame M")
    ax_v.set_ylabel("axis speed (m/s)")
    ax_v.set_xlabel("time from planning (s)")
    ax_p.set_title("Strike plan: X/Y/Z axes (approach, hit, follow-through, return home)")
    fig.tight_layout()
    _files.save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


#: The robot frame M's origin in frame T: y_T = Y_M - 1.37.
M_ORIGIN_Y_T_M = -1.37
AXIS_LABELS = ("X", "Y", "Z", "S", "P")


def _window(trace: Any) -> tuple[float, float]:
    """The time span worth plotting: from shortly before the first plan to the end."""
    t = trace.t_s
    start = float(trace.plan_t_s[0]) - 0.05 if len(trace.plan_t_s) else float(t[0])
    return max(float(t[0]), start), float(t[-1])


def paddle_path_figure(trace: Any, path: Path) -> Path:
    """The paddle path, planned against executed, and the X and Y axis speeds (Yang 2010, figs 5-6).

    ``trace``: a :class:`pingpong.sim.TrialTrace`. Left: top view of the paddle centre (X_M,
    Y_M, frame M, m), the plan's reference (dashed) against the simulated gantry (solid),
    the planned strike point ``*`` and where the executed paddle was at the planned hit
    time; the ball's track near the robot in grey. Right: the X and Y axis speeds (m/s)
    against world time (s), planned and executed, the planned hit time and paddle velocity.

    Raises:
        TypeError: ``trace`` is not a TrialTrace, a path that is not a path.
    """
    _check_trace(trace, "trace")
    _check_path(path)
    plt = _pyplot()
    a, b = _window(trace)
    k = (trace.t_s >= a) & (trace.t_s <= b)
    t = trace.t_s[k]
    plan_p, exe_p = trace.planned_pos[k], trace.executed_pos[k]
    plan_v, exe_v = trace.planned_vel[k], trace.executed_vel[k]
    s = trace.strike
    fig = plt.figure(figsize=(12.0, 5.0))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.25])
    ax = fig.add_subplot(grid[:, 0])
    ax_x = fig.add_subplot(grid[0, 1])
    ax_y = fig.add_subplot(grid[1, 1], sharex=ax_x)
    ax.plot(plan_p[:, 0], plan_p[:, 1], "--", color="C0", lw=1.6, label="planned", zorder=3)
    ax.plot(exe_p[:, 0], exe_p[:, 1], "-", color="C1", lw=1.0, label="executed (simulated gantry)", zorder=2)
    ax.plot(plan_p[0, 0], plan_p[0, 1], "s", color="0.3", ms=6, label="home", zorder=4)
    xs = np.concatenate([plan_p[:, 0], exe_p[:, 0]])
    ys = np.concatenate([plan_p[:, 1], exe_p[:, 1]])
    if s is not None:
        pose = np.asarray(s["planned_pose"])
        ax.plot(pose[0], pose[1], "*", color="red", ms=16, mec="black", zorder=5, label="planned strike point")
        j = trace.tick_at(s["predicted_t_s"])
        err = np.hypot(*(trace.executed_pos[j, :2] - trace.planned_pos[j, :2]))
        ax.plot(*trace.executed_pos[j, :2], "x", color="black", ms=9, mew=2, zorder=6,
                label=f"executed at the hit time ({err * 1e3:.1f} mm off the plan)")  # fmt: skip
        xs, ys = np.append(xs, pose[0]), np.append(ys, pose[1])
    pad = 0.08
    lo_x, hi_x = float(xs.min()) - pad, float(xs.max()) + pad
    lo_y, hi_y = float(ys.min()) - pad, float(ys.max()) + pad
    ball_m = trace.ball_xyz[:, :2] - np.array([0.0, M_ORIGIN_Y_T_M])
    ax.plot(ball_m[:, 0], ball_m[:, 1], ":", color="0.55", lw=1.0, label="ball (truth), top view", zorder=1)
    half = max(hi_x - lo_x, hi_y - lo_y) / 2
    cx, cy = (lo_x + hi_x) / 2, (lo_y + hi_y) / 2
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("X_M (m), robot frame M")
    ax.set_ylabel("Y_M (m), toward the opponent")
    ax.set_title(f"(a) paddle path, top view ({trace.strategy}: {trace.verdict})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="best")
    for axis, (a_k, name) in ((ax_x, (0, "X")), (ax_y, (1, "Y"))):
        axis.plot(t, plan_v[:, a_k], "--", color="C0", lw=1.6, label=f"{name} planned")
        axis.plot(t, exe_v[:, a_k], "-", color="C1", lw=1.0, label=f"{name} executed")
        if s is not None:
            axis.axvline(s["predicted_t_s"], color="red", lw=0.9, ls="--", label=f"planned hit, t = {s['predicted_t_s']:.3f} s")
            v_hit = float(np.asarray(s["planned_paddle_vel"])[a_k])
            axis.plot(s["predicted_t_s"], v_hit, "*", color="red", ms=12, mec="black", zorder=5,
                      label=f"planned paddle v{name.lower()} {v_hit:+.2f} m/s")  # fmt: skip
        for tp in trace.plan_t_s:
            axis.axvline(tp, color="0.85", lw=0.4, zorder=0)
        axis.set_ylabel(f"{name} axis speed (m/s)")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="best")
    ax_x.set_title("(b) X axis speed, (c) Y axis speed (grey: plan updates)")
    ax_y.set_xlabel("world time (s), 0 at the launch")
    plt.setp(ax_x.get_xticklabels(), visible=False)
    fig.suptitle(f"Planned against executed paddle motion, one simulated strike (trial {trace.index}, seed {trace.seed})")
    fig.tight_layout()
    _files.save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def strike_candidates_figure(traces: Mapping[str, Any], path: Path) -> Path:
    """The ball's side view with the candidate striking points and the selected one, per
    strategy (Su, fig 5).

    ``traces``: strategy -> :class:`pingpong.sim.TrialTrace` (usually the same ball). Per
    strategy: the truth path and the camera frames (y, z; frame T, m), the stage-1 candidates
    U1 on the path the controller predicted at its last plan (filled: passed the travel-box
    and time checks; hollow: refused), the fuzzy stage-2 points, the selected point and the
    actual contact; the travel box of the paddle centre shaded, the strategy's plane drawn.

    Raises:
        TypeError: not a mapping of TrialTrace, a path that is not a path.
    """
    if not isinstance(traces, Mapping):
        raise TypeError(f"traces must be a mapping strategy -> TrialTrace, not {type(traces).__name__}")
    for name, tr in traces.items():
        _check_trace(tr, f"traces[{name!r}]")
    _check_path(path)
    plt = _pyplot()
    n = max(len(traces), 1)
    fig, axes = plt.subplots(n, 1, figsize=(12.0, 3.0 * n), squeeze=False, sharex=True)
    y_lo, y_hi = -1.75, 0.15
    for ax, (name, tr) in zip(axes[:, 0], traces.items()):
        c = STRATEGY_COLOURS.get(name, "C7")
        ax.plot([-TABLE_HALF_LENGTH_M, TABLE_HALF_LENGTH_M], [0, 0], color="green", lw=4, zorder=1)
        ax.plot([0, 0], [0, NET_HEIGHT_M], color="gray", lw=3, zorder=1)
        # The paddle centre's travel (frame M: Y 0..1.5, Z 0.2..0.4) in frame T.
        ax.add_patch(
            plt.Rectangle((M_ORIGIN_Y_T_M, 0.2), 1.5, 0.2, color="C2", alpha=0.08, zorder=0, label="paddle travel (Y, Z)")
        )
        s = tr.strike
        t_hit = None if s is None else s["actual_t_s"]
        t_cut = np.inf if t_hit is None else float(t_hit)
        inc = tr.t_s <= t_cut
        ax.plot(tr.ball_xyz[inc, 1], tr.ball_xyz[inc, 2], color="0.3", lw=1.1, zorder=2, label="incoming ball (truth)")
        if not inc.all():
            ax.plot(tr.ball_xyz[~inc, 1], tr.ball_xyz[~inc, 2], color="0.6", lw=0.9, ls="--", zorder=2, label="return (truth)")
        f = tr.frames[tr.frames[:, 0] <= t_cut]
        ax.plot(f[:, 2], f[:, 3], ".", color="C1", ms=2.5, zorder=2, label="camera frames")
        if name == "fixed-height":
            ax.axhline(tr.height_m, color=c, lw=0.8, ls="--", label=f"z = {tr.height_m:g} m plane")
        if name == "virtual-plane":
            y_t = tr.plane_y_m + M_ORIGIN_Y_T_M
            ax.axvline(y_t, color=c, lw=0.8, ls="--", label=f"Y_M = {tr.plane_y_m:g} m plane")
        e = tr.selection
        if e is not None:
            tb = e.tables
            p, ok = tb.candidate_positions, tb.feasible
            ax.scatter(p[ok, 1], p[ok, 2], s=34, color=c, edgecolors="black", lw=0.6, zorder=4,
                       label=f"candidates U1, feasible ({int(ok.sum())})")  # fmt: skip
            ax.scatter(p[~ok, 1], p[~ok, 2], s=34, facecolors="none", edgecolors=c, lw=1.0, zorder=4,
                       label=f"candidates U1, refused ({int((~ok).sum())})")  # fmt: skip
            if len(tb.stage2_positions):
                q, ok2 = tb.stage2_positions, tb.stage2_feasible
                ax.scatter(q[:, 1], q[:, 2], s=18, marker="^", color=np.where(ok2, "black", "white"),
                           edgecolors="black", lw=0.6, zorder=5, label=f"stage-2 points U2 ({len(q)})")  # fmt: skip
            if e.strike is not None:
                sp = e.strike.position
                src = e.strike.source if e.strike.index < 0 else f"{e.strike.source} point {e.strike.index}"
                ax.plot(sp[1], sp[2], "*", color="red", ms=17, mec="black", zorder=6, label=f"selected ({src})")
        if s is not None and s["actual_pos"] is not None:
            ap = np.asarray(s["actual_pos"])
            ax.plot(ap[1], ap[2], "x", color="black", ms=10, mew=2, zorder=7,
                    label=f"actual contact ({s['error_m'] * 1e3:.1f} mm off)")  # fmt: skip
        ax.set_xlim(y_lo, y_hi)
        ax.set_ylim(-0.03, 0.62)
        ax.set_ylabel("z (m)")
        ax.set_title(f"{name}: {tr.verdict}", fontsize=10)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    axes[-1, 0].set_xlabel("y (m), table frame T (robot's end line at y = -1.37 m)")
    fig.suptitle("Candidate and selected striking points on the incoming ball's path (side view)")
    fig.tight_layout()
    _files.save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path



def _pooled(cells: Sequence[Mapping[str, Any]], by: list[str]) -> dict[tuple[Any, ...], tuple[int, int]]:
    """Returns of the reachable balls and reachable balls summed over the cells per value of ``by``."""
    out: dict[tuple[Any, ...], tuple[int, int]] = {}
    for c in cells:
        k = tuple(c[f] for f in by)
        a, b = out.get(k, (0, 0))
        out[k] = (a + int(c["returned_reachable"]), b + int(c["reachable"]))
    return out


def _axis_values(values: list[Any]) -> tuple[list[float], list[str] | None]:
    """Numeric factor values on a numeric axis; others (strategies, paths) as categories."""
    if all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in values):
        return [float(v) for v in values], None
    return [float(i) for i in range(len(values))], [str(v) for v in values]


def sweep_figures(factors: Mapping[str, list[Any]], cells: Sequence[Mapping[str, Any]], paths: Sequence[Path]) -> list[Path]:
    """A sweep's figures (``pingpong.sweep.figure_paths`` names them): the return rate of the
    reachable balls against each factor with more than one value, pooled over the other factors
    (one line per strategy when the strategy is another factor), with 95 % Wilson intervals;
    and a heat map of the first two such factors."""
    from pingpong.sim import wilson_interval

    plt = _pyplot()
    varied = [f for f, v in factors.items() if len(v) > 1]
    written = []
    for f, path in zip(varied, paths):
        fig, ax = plt.subplots(figsize=(6.5, 4))
        groups = ["strategy"] if "strategy" in factors and f != "strategy" else []
        pooled = _pooled(cells, [f, *groups])
        xs, ticks = _axis_values(factors[f])
        lines = [()] if not groups else [(s,) for s in factors["strategy"]]
        for i, g in enumerate(lines):
            rate, lo, hi = [], [], []
            for v in factors[f]:
                a, b = pooled[(v, *g)]
                iv = wilson_interval(a, b)
                rate.append(100 * _rate_or_nan(a, b))
                lo.append(100 * iv[0])
                hi.append(100 * iv[1])
            r = np.array(rate)
            shift = 0.0 if ticks is None else (i - (len(lines) - 1) / 2) * 0.08
            ax.errorbar(np.array(xs) + shift, r, yerr=np.clip([r - np.array(lo), np.array(hi) - r], 0.0, None), marker="o", capsize=3,
                        label=str(g[0]) if g else None)  # fmt: skip
        if ticks is not None:
            ax.set_xticks(xs, ticks)
        ax.set_xlabel(f)
        ax.set_ylabel("legal returns of the reachable balls (%)")
        ax.set_title(f"Return rate against {f} (95 % Wilson intervals)")
        ax.grid(alpha=0.3)
        if groups:
            ax.legend(fontsize=8)
        fig.tight_layout()
        _files.save_figure(fig, path, dpi=110)
        plt.close(fig)
        written.append(path)
    if len(varied) >= 2 and len(paths) > len(varied):
        fa, fb = varied[0], varied[1]
        pooled = _pooled(cells, [fa, fb])
        grid = np.array([[100 * _rate_or_nan(*pooled[(a, b)]) for b in factors[fb]] for a in factors[fa]])
        fig, ax = plt.subplots(figsize=(1.2 * len(factors[fb]) + 3, 0.6 * len(factors[fa]) + 2.5))
        im = ax.imshow(grid, cmap="viridis", vmin=max(0.0, float(np.nanmin(grid)) - 5) if np.isfinite(grid).any() else 0, vmax=100, aspect="auto")
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                light = np.isfinite(grid[i, j]) and grid[i, j] > 0.5 * (im.norm.vmin + 100)
                ax.text(j, i, f"{grid[i, j]:.1f}", ha="center", va="center", color="k" if light else "w", fontsize=9)
        ax.set_xticks(range(len(factors[fb])), [str(v) for v in factors[fb]])
        ax.set_yticks(range(len(factors[fa])), [str(v) for v in factors[fa]])
        ax.set_xlabel(fb)
        ax.set_ylabel(fa)
        ax.set_title("Legal returns of the reachable balls (%)")
        fig.colorbar(im, ax=ax)
        fig.tight_layout()
        _files.save_figure(fig, paths[len(varied)], dpi=110)
        plt.close(fig)
        written.append(paths[len(varied)])
    return written


def _rate_or_nan(a: int, b: int) -> float:
    return float("nan") if b == 0 else a / b

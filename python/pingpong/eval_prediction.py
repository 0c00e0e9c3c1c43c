"""The predictor on recorded flights (``python -m pingpong eval-prediction``, ``docs/real-flights.md``).

Each flight's frames go to a :class:`pingpong.Predictor` one at a time, in time order, as a
camera would deliver them. Each flight gets a fresh predictor; with ``session=True`` one
predictor sees the flights in the file's order instead, as a robot sees the balls of a session:
it is :meth:`~pingpong.Predictor.reset` between flights and keeps what it learned from the
earlier ones (the camera's noise, and with ``learn_bounce`` the table's bounce). At chosen frames
the predictor is asked:

- **the bounce**: at the last frame at least ``bounce_lead_ms`` (100 ms) before the measured bounce,
  ``predict_bounce(own_half=True)``; the error is the distance between the predicted and the
  measured ball centre at the touch;
- **the crossing**: for each horizon H, at the last frame at least H before the measured rising
  crossing of ``z = plane_z_m`` after the bounce, ``predict_crossing("z", plane_z_m, "rising",
  after_own_bounce=True)``; the errors are the distance between the predicted and the measured
  crossing points and the difference of their times (medians of the absolute values);
- **the paper's metric** (``observe_frames`` = N): the predictor sees only the first N frames of
  the flight and predicts the rising crossing after the bounce of the height where the paper
  scored it (see :func:`paper_height_m`).

The measured events come from the recording itself (:mod:`pingpong.tracks`): the bounce is where
the quadratic fits of the 5 frames before and the 5 after the z minimum meet (the ball centre
there); the crossing is interpolated linearly between the two frames around it (at 125 Hz the
chord departs from the parabola by at most g dt^2 / 8 = 0.08 mm).

The estimator's behaviour through the real bounce is recorded too: re-initialisations after the
measured bounce (and within 60 ms of it), frames it rejected there, and **lost bounces** (at the
last frame before the measured crossing, or the flight's end, it counts no bounce although the
ball has bounced).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from pingpong import _files
from pingpong.predict import Predictor
from pingpong.tracks import Bounce, Flight, crossing_z

#: The predictors of the paper's table (``crossing_errors.csv``), in the order printed.
PAPER_PREDICTORS = ("Physics-only", "Hybrid-GP", "End-to-End GP")
#: Re-initialisations within this time after the measured bounce count as "at the bounce", s.
REINIT_WINDOW_S = 0.060


@dataclass(frozen=True)
class EvalOptions:
    """What :func:`evaluate` measures (see the module docs)."""

    horizons_ms: tuple[float, ...] = (300.0, 150.0, 50.0)
    plane_z_m: float = 0.25
    bounce_lead_ms: float = 100.0
    observe_frames: int | None = None
    #: Height of the paper's crossing in each flight's frame, by flight id (``observe_frames``).
    paper_z_m: dict[str, float] = field(default_factory=dict)
    #: One predictor for all flights in order (reset between them), or a fresh one per flight.
    session: bool = False
    #: The predictor's ball model (:class:`pingpong.Predictor`).
    model: Literal["default", "real-flights-125hz"] = "default"
    #: The predictor's ``[estimator]`` keys (``docs/config.md``; bounce learning, spin prior,
    #: noise, gate ...), the others at their defaults.
    estimator: Mapping[str, Any] = field(default_factory=dict)

    def predictor(self) -> Predictor:
        """A fresh predictor with these options."""
        return Predictor(model=self.model, estimator=self.estimator)


def _own_bounce(f: Flight) -> Bounce | None:
    """The flight's first measured bounce on the robot's half (y < 0)."""
    for b in f.bounces:
        if b.pos_m[1] < 0.0:
            return b
    return None


def _query_index(t: np.ndarray, target: float) -> int | None:
    """The last frame at or before ``target``, or None when there is none."""
    i = int(np.searchsorted(t, target, side="right")) - 1
    return i if i >= 0 else None


def _f(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _key(h: float) -> str:
    return f"{h:g}"


def evaluate_flight(flight: Flight, opts: EvalOptions, p: Predictor | None = None) -> dict[str, Any]:
    """The per-flight record of :func:`evaluate` (JSON-ready; ``track_id`` names the flight).

    ``p``: the session's predictor (reset here before each use, so it keeps only what it learned
    from earlier flights), or None for fresh ones."""
    tr = flight.track
    t = tr.t_s
    rec: dict[str, Any] = {
        "track_id": tr.id,
        "source_id": flight.source_id,
        "frames": len(tr),
        "turned": flight.turned,
        "noise_mm": [float(x) * 1e3 for x in flight.stats.noise_m],
        "rate_hz": float(flight.stats.rate_hz),
        "gaps": flight.stats.gaps,
    }
    bounce = _own_bounce(flight)
    cross = None if bounce is None else crossing_z(tr, opts.plane_z_m, bounce.t_s, rising=True)
    rec["status"] = "no_bounce" if bounce is None else ("no_crossing" if cross is None else "ok")
    rec["bounce_t_s"] = None if bounce is None else bounce.t_s
    rec["bounce_pos_m"] = None if bounce is None else bounce.pos_m.tolist()
    rec["crossing_t_s"] = None if cross is None else cross[0]
    rec["crossing_pos_m"] = None if cross is None else cross[1].tolist()

    # Query frames: for each event, the frame after whose update the predictor is asked.
    queries: dict[int, list[str]] = {}
    if bounce is not None:
        i = _query_index(t, bounce.t_s - opts.bounce_lead_ms * 1e-3)
        if i is not None:
            queries.setdefault(i, []).append("bounce")
    if cross is not None:
        for h in opts.horizons_ms:
            i = _query_index(t, cross[0] - h * 1e-3)
            if i is not None:
                queries.setdefault(i, []).append(f"h{_key(h)}")

    if opts.observe_frames is not None:
        # Before this flight's own frames teach the session anything.
        rec["paper"] = _paper_flight(flight, bounce, opts, p)
    if p is None:
        p = opts.predictor()
    p.reset()
    rec["bounce_map_before"] = p.bounce_map().__dict__
    rec["spin_prior_before"] = p.spin_prior().learned_from
    outcomes: list[str] = []
    bounces_seen = 0
    end = len(tr) - 1 if cross is None else max(0, int(np.searchsorted(t, cross[0], side="right")) - 1)
    bounce_res: dict[str, Any] | None = None
    crossing_res: dict[str, dict[str, Any]] = {}
    for i in range(len(tr)):
        outcomes.append(p.update(float(t[i]), tr.pos_m[i]))
        if i == end:
            bounces_seen = p.quality().bounces_seen
        for what in queries.get(i, []):
            usable = p.quality().usable
            if what == "bounce" and bounce is not None:
                b = p.predict_bounce(own_half=True)
                bounce_res = {"query_t_s": float(t[i]), "usable": usable, "predicted": b is not None}
                if b is not None:
                    bounce_res["pos_err_mm"] = float(np.linalg.norm(b.point - bounce.pos_m)) * 1e3
                    bounce_res["xy_err_mm"] = float(np.linalg.norm(b.point[:2] - bounce.pos_m[:2])) * 1e3
                    bounce_res["time_err_ms"] = (b.t_s - bounce.t_s) * 1e3
            elif cross is not None:
                c = p.predict_crossing("z", opts.plane_z_m, "rising", after_own_bounce=True)
                r: dict[str, Any] = {"query_t_s": float(t[i]), "usable": usable, "predicted": c is not None}
                if c is not None:
                    r["pos_err_mm"] = float(np.linalg.norm(c.position - cross[1])) * 1e3
                    r["time_err_ms"] = (c.t_s - cross[0]) * 1e3
                crossing_res[what[1:]] = r
    rec["bounce_prediction"] = bounce_res
    rec["crossing_predictions"] = crossing_res
    rec["outcomes"] = {k: outcomes.count(k) for k in sorted(set(outcomes))}
    rec["bounces_seen"] = bounces_seen
    if bounce is not None:
        after = [i for i in range(len(tr)) if t[i] > bounce.t_s]
        reinit = [i for i in after if outcomes[i] == "reinitialized"]
        rec["reinit_after_bounce"] = bool(reinit)
        rec["reinit_after_bounce_ms"] = None if not reinit else (float(t[reinit[0]]) - bounce.t_s) * 1e3
        rec["reinit_within_60ms"] = bool(reinit) and float(t[reinit[0]]) - bounce.t_s <= REINIT_WINDOW_S
        # Where a robot strikes: between the bounce and the measured crossing of the plane
        # (after it the ball is past the strike region; a later restart is often a contact).
        rec["reinit_before_crossing"] = bool(reinit) and cross is not None and float(t[reinit[0]]) < cross[0]
        rec["rejected_after_bounce"] = sum(outcomes[i] == "rejected" for i in after)
        # Through the bounce only if the end frame lies after it.
        rec["lost_bounce"] = bool(t[end] > bounce.t_s and bounces_seen == 0)
    return rec


def _paper_flight(flight: Flight, bounce: Bounce | None, opts: EvalOptions, p: Predictor | None) -> dict[str, Any]:
    tr = flight.track
    z = opts.paper_z_m.get(tr.id, opts.plane_z_m)
    n = opts.observe_frames or 0
    out: dict[str, Any] = {"z_m": z, "observe_frames": n}
    if bounce is None or len(tr) <= n:
        out["status"] = "no_bounce" if bounce is None else "too_short"
        return out
    cross = crossing_z(tr, z, bounce.t_s, rising=True)
    if cross is None:
        out["status"] = "no_crossing"
        return out
    if p is None:
        p = opts.predictor()
    p.reset()
    p.feed(tr.frames[:n])
    c = p.predict_crossing("z", z, "rising", after_own_bounce=True)
    out["status"] = "ok" if c is not None else "no_prediction"
    out["crossing_t_s"] = cross[0]
    if c is not None:
        out["pos_err_mm"] = float(np.linalg.norm(c.position - cross[1])) * 1e3
        out["time_err_ms"] = (c.t_s - cross[0]) * 1e3
    return out


def _stats(x: Sequence[float | None]) -> dict[str, float | None]:
    a = np.asarray([v for v in x if v is not None], dtype=np.float64)
    if a.size == 0:
        return {"median": None, "p90": None, "mean": None}
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)), "mean": float(np.mean(a))}


def summarize(records: list[dict[str, Any]], opts: EvalOptions) -> dict[str, Any]:
    """The summary of per-flight records (the ``--json`` file's fields)."""
    s: dict[str, Any] = {"flights": len(records)}
    s["scored"] = sum(r["status"] == "ok" for r in records)
    s["no_bounce"] = sum(r["status"] == "no_bounce" for r in records)
    s["no_crossing"] = sum(r["status"] == "no_crossing" for r in records)
    bp = [r["bounce_prediction"] for r in records if r["bounce_prediction"] is not None]
    s["bounce_scored"] = sum(b["predicted"] for b in bp)
    s["bounce_none"] = sum(not b["predicted"] for b in bp)
    st = _stats([b.get("pos_err_mm") for b in bp])
    s["bounce_pos_err_mm_median"], s["bounce_pos_err_mm_p90"] = st["median"], st["p90"]
    s["bounce_xy_err_mm_median"] = _stats([b.get("xy_err_mm") for b in bp])["median"]
    s["bounce_time_err_ms_median"] = _stats([abs(b["time_err_ms"]) for b in bp if "time_err_ms" in b])["median"]
    for h in opts.horizons_ms:
        k = _key(h)
        cp = [r["crossing_predictions"][k] for r in records if k in r["crossing_predictions"]]
        s[f"crossing_scored_{k}"] = sum(c["predicted"] for c in cp)
        s[f"crossing_none_{k}"] = sum(not c["predicted"] for c in cp)
        pe = _stats([c.get("pos_err_mm") for c in cp])
        s[f"crossing_pos_err_mm_median_{k}"], s[f"crossing_pos_err_mm_p90_{k}"] = pe["median"], pe["p90"]
        s[f"crossing_time_err_ms_median_{k}"] = _stats([abs(c["time_err_ms"]) for c in cp if "time_err_ms" in c])["median"]
        s[f"crossing_time_bias_ms_median_{k}"] = _stats([c["time_err_ms"] for c in cp if "time_err_ms" in c])["median"]
    through = [r for r in records if "reinit_after_bounce" in r]
    s["flights_with_bounce"] = len(through)
    s["reinit_after_bounce"] = sum(r["reinit_after_bounce"] for r in through)
    s["reinit_within_60ms"] = sum(r["reinit_within_60ms"] for r in through)
    s["reinit_before_crossing"] = sum(r["reinit_before_crossing"] for r in through)
    s["no_reinit_before_crossing_fraction"] = (
        None if not through else 1.0 - s["reinit_before_crossing"] / len(through)
    )
    s["no_reinit_after_bounce_fraction"] = (
        None if not through else 1.0 - s["reinit_after_bounce"] / len(through)
    )
    s["rejected_after_bounce"] = sum(r["rejected_after_bounce"] for r in through)
    s["lost_bounces"] = sum(r["lost_bounce"] for r in through)
    if opts.observe_frames is not None:
        pp = [r["paper"] for r in records if "paper" in r]
        s["paper_observe_frames"] = opts.observe_frames
        s["paper_scored"] = sum(p["status"] == "ok" for p in pp)
        s["paper_pos_err_mm_median"] = _stats([p.get("pos_err_mm") for p in pp])["median"]
    return s


def evaluate(flights: list[Flight], opts: EvalOptions) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The predictor on every flight: ``(summary, per-flight records)``."""
    p = opts.predictor() if opts.session else None
    records = [evaluate_flight(f, opts, p) for f in flights]
    s = summarize(records, opts)
    s["session"] = opts.session
    s["bounce_map_end"] = None if p is None else p.bounce_map().__dict__
    sp = None if p is None else p.spin_prior()
    s["spin_prior_end"] = None if sp is None else {
        "learned_from": sp.learned_from,
        "mean_rad_s": None if sp.mean_rad_s is None else sp.mean_rad_s.tolist(),
        "sigma_rad_s": None if sp.sigma_rad_s is None else sp.sigma_rad_s.tolist(),
    }
    return s, records


# --- the paper's table (crossing_errors.csv) ---


@dataclass(frozen=True)
class PaperShot:
    """One shot of the paper's table: its crossing time and each predictor's error (mm, or
    None where that predictor was not scored)."""

    shot_id: str
    crossing_t_s: float | None
    errors_mm: dict[str, float | None]


def load_paper_errors(path: str | Path) -> dict[str, PaperShot]:
    """Reads ``crossing_errors.csv`` (``shot_id,cv_fold,predictor,status,crossing_t_s,error_mm``).

    Raises:
        ValueError: a missing column or a malformed value (with the line).
    """
    shots: dict[str, PaperShot] = {}
    with open(path, encoding="utf-8", newline="") as fh:
        rd = csv.DictReader(fh)
        need = {"shot_id", "predictor", "status", "crossing_t_s", "error_mm"}
        if rd.fieldnames is None or not need <= set(rd.fieldnames):
            raise ValueError(f"{path}: needs the columns {', '.join(sorted(need))}")
        for row in rd:
            line = rd.line_num
            sid, pred = row["shot_id"], row["predictor"]
            try:
                ok = row["status"] == "ok"
                tc = float(row["crossing_t_s"]) if ok and row["crossing_t_s"] else None
                err = float(row["error_mm"]) if ok and row["error_mm"] else None
            except ValueError as e:
                raise ValueError(f"{path}: line {line}: {e}") from None
            if (tc is not None and not math.isfinite(tc)) or (err is not None and not (math.isfinite(err) and err >= 0)):
                raise ValueError(f"{path}: line {line}: non-finite time or negative error")
            old = shots.get(sid)
            errs = dict(old.errors_mm) if old else {}
            errs[pred] = err
            shots[sid] = PaperShot(sid, tc if tc is not None else (old.crossing_t_s if old else None), errs)
    if not shots:
        raise ValueError(f"{path}: no shot")
    return shots


def paper_height_m(recorded: Sequence[Any], shots: dict[str, PaperShot]) -> tuple[float, float]:
    """The height of the paper's crossings in the recording's own frame: the measured z at
    each shot's ``crossing_t_s`` (linear between frames). ``recorded``: the file's tracks
    (:class:`pingpong.tracks.Track`, before any transform). Returns (median, max |deviation|)
    over the shots, m."""
    zs = []
    by_id = {t.id: t for t in recorded}
    for s in shots.values():
        tr = by_id.get(s.shot_id)
        if tr is None or s.crossing_t_s is None:
            continue
        if not tr.t_s[0] <= s.crossing_t_s <= tr.t_s[-1]:
            continue
        zs.append(float(np.interp(s.crossing_t_s, tr.t_s, tr.pos_m[:, 2])))
    if not zs:
        raise ValueError("no paper shot lies inside a recorded track")
    med = float(np.median(zs))
    return med, float(np.max(np.abs(np.asarray(zs) - med)))


def paper_table(records: list[dict[str, Any]], shots: dict[str, PaperShot]) -> dict[str, Any]:
    """The four-predictor comparison on the shots every paper predictor scored: per predictor
    the shots, median, mean and p90 of the error (mm); pingpong's shots without a prediction
    are counted apart (``pingpong_unscored``)."""
    ours = {r["source_id"]: r.get("paper", {}) for r in records}
    common = [
        s for s in shots.values()
        if s.shot_id in ours and all(s.errors_mm.get(p) is not None for p in PAPER_PREDICTORS)
    ]  # fmt: skip
    scored = [s for s in common if ours[s.shot_id].get("status") == "ok"]
    rows: dict[str, dict[str, Any]] = {}
    for p in PAPER_PREDICTORS:
        rows[p] = {"shots": len(scored), **_stats([s.errors_mm[p] for s in scored])}
    rows["pingpong"] = {"shots": len(scored), **_stats([ours[s.shot_id]["pos_err_mm"] for s in scored])}
    return {"shots_paper_scored": len(common), "pingpong_unscored": len(common) - len(scored), "rows": rows}


# --- printing and the figure ---


def _mm(x: float | None, unit: str = "mm") -> str:
    return "—" if x is None else f"{x:.1f} {unit}"


def format_summary(s: dict[str, Any], opts: EvalOptions) -> str:
    """The printed table."""
    lines = [
        f"flights {s['flights']}: scored {s['scored']} (no bounce {s['no_bounce']}, no crossing {s['no_crossing']})",
        f"  bounce point, seen {opts.bounce_lead_ms:g} ms before: median {_mm(s['bounce_pos_err_mm_median'])} "
        f"(xy {_mm(s['bounce_xy_err_mm_median'])}, p90 {_mm(s['bounce_pos_err_mm_p90'])}, "
        f"|dt| {_mm(s['bounce_time_err_ms_median'], 'ms')}), {s['bounce_scored']} scored, {s['bounce_none']} without a prediction",
        f"  rising crossing of z = {opts.plane_z_m:g} m after the bounce:",
        "    horizon   scored  none   median pos   p90 pos      median |dt|  median dt",
    ]
    for h in opts.horizons_ms:
        k = _key(h)
        lines.append(
            f"    {h:5g} ms  {s[f'crossing_scored_{k}']:6d}  {s[f'crossing_none_{k}']:4d}   "
            f"{_mm(s[f'crossing_pos_err_mm_median_{k}']):>10}   {_mm(s[f'crossing_pos_err_mm_p90_{k}']):>10}   "
            f"{_mm(s[f'crossing_time_err_ms_median_{k}'], 'ms'):>10}   {_mm(s[f'crossing_time_bias_ms_median_{k}'], 'ms'):>10}"
        )
    n = s["flights_with_bounce"]
    lines.append(
        f"  estimator through the real bounce ({n} flights): re-initialised after it in {s['reinit_after_bounce']} "
        f"({s['reinit_within_60ms']} within 60 ms, {s['reinit_before_crossing']} before the crossing), "
        f"{s['rejected_after_bounce']} frames rejected after it, "
        f"{s['lost_bounces']} lost bounces"
    )
    return "\n".join(lines)


def format_paper(table: dict[str, Any], observe_frames: int, z_note: str) -> str:
    """The printed four-predictor table."""
    lines = [
        f"the paper's metric: first {observe_frames} frames only, error of the rising crossing after the bounce ({z_note})",
        f"  {table['shots_paper_scored']} shots scored by all three paper predictors; pingpong predicts "
        f"{table['shots_paper_scored'] - table['pingpong_unscored']} of them (compared on those)",
        "    predictor        shots   median      mean        p90",
    ]
    for name, r in table["rows"].items():
        lines.append(f"    {name:15s}  {r['shots']:5d}   {_mm(r['median']):>9}  {_mm(r['mean']):>9}  {_mm(r['p90']):>9}")
    return "\n".join(lines)


def figure(records: list[dict[str, Any]], s: dict[str, Any], opts: EvalOptions, path: Path) -> Path:
    """Error against horizon (median and p90, with the bounce point) and the per-flight scatter
    of position against time error at each horizon."""
    from pingpong.plot import _pyplot

    plt = _pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    hs = list(opts.horizons_ms)
    for key, style, label in (("median", "o-", "median"), ("p90", "s--", "p90")):
        ys = [s.get(f"crossing_pos_err_mm_{key}_{_key(h)}") for h in hs]
        a.plot(hs, [np.nan if y is None else y for y in ys], style, label=f"crossing z = {opts.plane_z_m:g} m, {label}")
    if s.get("bounce_pos_err_mm_median") is not None:
        a.plot([opts.bounce_lead_ms], [s["bounce_pos_err_mm_median"]], "k*", ms=12, label="bounce point, median")
    a.set_xlabel("horizon before the measured event (ms)")
    a.set_ylabel("position error (mm)")
    a.invert_xaxis()
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    a.set_title(f"{s['flights']} recorded flights")
    for h in hs:
        k = _key(h)
        pts = [
            (r["crossing_predictions"][k]["time_err_ms"], r["crossing_predictions"][k]["pos_err_mm"])
            for r in records
            if k in r["crossing_predictions"] and r["crossing_predictions"][k]["predicted"]
        ]
        if pts:
            arr = np.asarray(pts)
            b.scatter(arr[:, 0], arr[:, 1], s=12, alpha=0.7, label=f"{h:g} ms before")
    b.set_xlabel("crossing time error (ms), predicted − measured")
    b.set_ylabel("crossing position error (mm)")
    b.set_yscale("log")
    b.grid(alpha=0.3)
    b.legend(fontsize=8)
    b.set_title("per flight")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    _files.save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path

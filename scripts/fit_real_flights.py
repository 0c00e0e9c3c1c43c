#!/usr/bin/env python3
"""Fit the ball model (drag, Magnus, table bounce) to real recorded flights (issue 12, item 6).

Reads a `trajectories.csv` of the real-flights set (`shot_id,t_s,x_mm,y_mm,z_mm`, 125 Hz,
millimetres; see its README) with numpy, and fits, per flight segment and pooled:

- the flight law of `docs/ball-physics.md`, `a = g − (k_d|v| + c_v) v + k_m ω×v`,
  `dω/dt = −c_w ω`, integrated with the core's RK4 on a 1 ms grid (this file re-implements
  the core's rollout exactly; `--check-bindings` compares it with `pingpong.simulate_ball`);
- the table-bounce map (e, μ, α_max; λ and the dwell fixed at the defaults) with the touch
  found as in `crates/core/src/ball/rollout.rs` (cubic Hermite root, dwell slide);

with per-flight nuisance parameters: the initial position and velocity, the spin (3
components) and, for the whole-flight fits, the table height at the bounce (the recording's
table is neither at z = 0 nor flat).

The positions are first rotated into the plane through the flights' lowest frames (the
table frame; `--recording-frame` keeps the recording's axes); `--gravity-tilt` also fits a
pooled horizontal part of gravity on the pre-bounce segments (a test of the frame).

Fits (Levenberg–Marquardt on finite-difference Jacobians, block-sparse normal equations):
1. per segment (before / after the bounce, flight law only): state + spin free, with the
   defaults' k_d, and with k_d free per segment;
2. pooled flight law: one k_d for all segments (spin free per segment);
3. whole flights through the bounce: per flight state + spin + table height, globals
   e, μ, α_max, k_m (k_d pooled), against the same with the defaults;
4. the bounce departure: the pre-bounce segment fit mapped through the bounce map against
   the post-bounce segment fit at take-off (per-axis velocity error, spin change,
   tangential speed retention).

Usage (from the repo root):
    .venv/bin/python scripts/fit_real_flights.py [CSV] [--json OUT] [--flights N]
Default CSV: data/real-flights-125hz/trajectories.csv if present, else
../shared/data/real-flights-125hz/trajectories.csv.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

F = NDArray[np.float64]

# ---------------------------------------------------------------------------------------
# The model (the core's defaults: crates/core/src/ball/params.rs)

MASS = 2.7e-3
RADIUS = 0.02
GRAVITY = 9.81
STOKES = 0.002513
SPIN_DECAY = 0.005027
LEVER = 0.935
DWELL = 0.00298
DT = 1e-3
TOUCH_ITERATIONS = 8
EPS = float(np.finfo(np.float64).eps)
ITERATIONS = 40

# Parameter layout of one row: local state, then the model's coefficients.
P0, V0, W0, ZT = slice(0, 3), slice(3, 6), slice(6, 9), 9
KD, KM, E, MU, AMAX, GX, GY = 10, 11, 12, 13, 14, 15, 16
NPAR = 17
NAMES = ["px", "py", "pz", "vx", "vy", "vz", "wx", "wy", "wz", "z_table",
         "k_d", "k_m", "e", "mu", "alpha_max", "g_x", "g_y"]
DEFAULTS = {KD: 0.13398, KM: 0.0076019, E: 0.9736, MU: 0.0997, AMAX: 0.187}


def deriv(v: F, w: F, kd: F, km: F, gxy: F | None = None) -> tuple[F, F]:
    speed = np.linalg.norm(v, axis=1)
    acc = -v * (kd * speed + STOKES)[:, None] + km[:, None] * np.cross(w, v)
    acc[:, 2] -= GRAVITY
    if gxy is not None:  # a horizontal part of gravity (a test of the frame's tilt)
        acc[:, :2] += gxy
    return acc, -SPIN_DECAY * w


def rk4(p: F, v: F, w: F, h: F, kd: F, km: F, gxy: F | None = None) -> tuple[F, F, F]:
    """One RK4 step of length h (per row), as `flight::rk4_step`."""
    hh = (0.5 * h)[:, None]
    hc = h[:, None]
    a1, dw1 = deriv(v, w, kd, km, gxy)
    v2, w2 = v + a1 * hh, w + dw1 * hh
    a2, dw2 = deriv(v2, w2, kd, km, gxy)
    v3, w3 = v + a2 * hh, w + dw2 * hh
    a3, dw3 = deriv(v3, w3, kd, km, gxy)
    v4, w4 = v + a3 * hc, w + dw3 * hc
    a4, dw4 = deriv(v4, w4, kd, km, gxy)
    s = hc / 6.0
    return (p + (v + 2.0 * (v2 + v3) + v4) * s,
            v + (a1 + 2.0 * (a2 + a3) + a4) * s,
            w + (dw1 + 2.0 * (dw2 + dw3) + dw4) * s)


def bounce_map(v: F, w: F, e: F, mu: F, amax: F) -> tuple[F, F]:
    """`bounce::table_bounce` for balls moving down (rows with v_z ≥ 0 unchanged)."""
    lr = LEVER * RADIUS
    ux = v[:, 0] - lr * w[:, 1]
    uy = v[:, 1] + lr * w[:, 0]
    slip = np.hypot(ux, uy)
    vz_in = -v[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(slip > EPS, np.minimum(mu * (1.0 + e) * vz_in / slip, amax), 0.0)
    px, py = -alpha * ux, -alpha * uy
    k = MASS * lr / (2.0 / 3.0 * MASS * RADIUS * RADIUS)
    down = v[:, 2] < 0.0
    v2 = v.copy()
    w2 = w.copy()
    v2[down, 0] += px[down]
    v2[down, 1] += py[down]
    v2[down, 2] = (e * vz_in)[down]
    w2[down, 0] += (k * py)[down]
    w2[down, 1] -= (k * px)[down]
    return v2, w2


def touch_fraction(z0: F, z1: F, d0: F, d1: F) -> F:
    """`rollout::touch_fraction`: root of the cubic Hermite interpolant of z − r."""
    c0, c1 = z0, d0
    c2 = 3.0 * (z1 - z0) - 2.0 * d0 - d1
    c3 = 2.0 * (z0 - z1) + d0 + d1
    denom = z0 - z1
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(denom > 0.0, np.clip(z0 / denom, 0.0, 1.0), 1.0)
    active = np.ones_like(tau, dtype=bool)
    for _ in range(TOUCH_ITERATIONS):
        f = c0 + tau * (c1 + tau * (c2 + tau * c3))
        df = c1 + tau * (2.0 * c2 + tau * 3.0 * c3)
        ok = active & (np.abs(df) > EPS)
        with np.errstate(divide="ignore", invalid="ignore"):
            nxt = np.clip(tau - f / df, 0.0, 1.0)
        done = ok & (np.abs(nxt - tau) <= EPS)
        tau = np.where(ok, nxt, tau)
        active = ok & ~done
        if not active.any():
            break
    return tau


@dataclass
class Rollout:
    """Positions on the 1 ms grid, the touch and take-off states, per row."""

    pos: F  # (n_rows, n_steps + 1, 3), table frame (table top at z = 0)
    t_touch: F  # s after the start, NaN without a bounce
    before: F  # (n_rows, 9): p, v, w at the touch
    after: F  # (n_rows, 9): p, v, w right after the impact map


def simulate(par: F, n_steps: int, bounce: NDArray[np.bool_]) -> Rollout:
    """The core's rollout (flight, the first table bounce with its dwell) for each row of
    `par` (NPAR columns), on the 1 ms grid; `bounce[i]` false: flight only."""
    n = par.shape[0]
    p = par[:, P0].copy()
    v = par[:, V0].copy()
    w = par[:, W0].copy()
    kd, km = par[:, KD], par[:, KM]
    gxy = par[:, GX:GY + 1] if np.any(par[:, GX:GY + 1]) else None
    e, mu, amax = par[:, E], par[:, MU], par[:, AMAX]
    r = RADIUS
    out = np.empty((n, n_steps + 1, 3))
    out[:, 0] = p
    dwell_left = np.zeros(n)
    armed = bounce.copy()
    t_touch = np.full(n, np.nan)
    before = np.full((n, 9), np.nan)
    after = np.full((n, 9), np.nan)
    for k in range(n_steps):
        h = np.full(n, DT)
        sl = dwell_left > 0.0
        if sl.any():
            used = np.minimum(dwell_left[sl], h[sl])
            p[sl, 0] += v[sl, 0] * used
            p[sl, 1] += v[sl, 1] * used
            p[sl, 2] = r
            dwell_left[sl] -= used
            h[sl] -= used
        fly = h > 0.0
        hf = np.where(fly, h, 0.0)
        p1, v1, w1 = rk4(p, v, w, hf, kd, km, gxy)
        cross = fly & armed & (p[:, 2] > r) & (p1[:, 2] <= r)
        if cross.any():
            i = np.nonzero(cross)[0]
            tau = touch_fraction(p[i, 2] - r, p1[i, 2] - r, v[i, 2] * hf[i], v1[i, 2] * hf[i])
            hc = tau * hf[i]
            gi = None if gxy is None else gxy[i]
            pc, vc, wc = rk4(p[i], v[i], w[i], hc, kd[i], km[i], gi)
            pc[:, 2] = r
            va, wa = bounce_map(vc, wc, e[i], mu[i], amax[i])
            t_touch[i] = k * DT + (DT - h[i]) + hc
            before[i] = np.c_[pc, vc, wc]
            after[i] = np.c_[pc, va, wa]
            rest = hf[i] - hc
            used = np.minimum(DWELL, rest)
            pa = pc.copy()
            pa[:, 0] += va[:, 0] * used
            pa[:, 1] += va[:, 1] * used
            dwell_left[i] = DWELL - used
            fl = rest - used
            pf, vf, wf = rk4(pa, va, wa, np.maximum(fl, 0.0), kd[i], km[i], gi)
            keep = fl > 0.0
            p1[i] = np.where(keep[:, None], pf, pa)
            v1[i] = np.where(keep[:, None], vf, va)
            w1[i] = np.where(keep[:, None], wf, wa)
            armed[i] = False
        p = np.where(fly[:, None], p1, p)
        v = np.where(fly[:, None], v1, v)
        w = np.where(fly[:, None], w1, w)
        out[:, k + 1] = p
    return Rollout(out, t_touch, before, after)


def flight_to(par: F, t: F) -> F:
    """State (p, v, w) of each row flown (no table) for `t` seconds (t may be negative),
    in 1 ms RK4 steps plus a last partial step."""
    p, v, w = par[:, P0].copy(), par[:, V0].copy(), par[:, W0].copy()
    kd, km = par[:, KD], par[:, KM]
    n_full = np.floor(np.abs(t) / DT).astype(int)
    sign = np.sign(t)
    for k in range(int(n_full.max(initial=0))):
        h = np.where(k < n_full, sign * DT, 0.0)
        p, v, w = rk4(p, v, w, h, kd, km)
    rem = t - sign * n_full * DT
    p, v, w = rk4(p, v, w, rem, kd, km)
    out: F = np.c_[p, v, w]
    return out


# ---------------------------------------------------------------------------------------
# Data


@dataclass
class Track:
    shot: str
    t: F  # s, from the first frame (0.1 ms resolution, ≈ 8.04 ms apart)
    xyz: F  # m, recording frame
    i_min: int  # frame of the lowest z (the bounce)


def table_plane(tracks: list[Track]) -> tuple[F, F]:
    """The plane z = a + b x + c y through the lowest frame of each flight (the bounces), and
    the rotation R whose rows are its axes (x' ⟂ y, normal z') in the recording's frame."""
    pts = np.array([t.xyz[t.i_min] for t in tracks])
    A = np.c_[np.ones(len(pts)), pts[:, 0], pts[:, 1]]
    plane, *_ = np.linalg.lstsq(A, pts[:, 2] - RADIUS, rcond=None)
    nrm = np.array([-plane[1], -plane[2], 1.0])
    nrm /= np.linalg.norm(nrm)
    ex = np.cross([0.0, 1.0, 0.0], nrm)
    ex /= np.linalg.norm(ex)
    return plane, np.vstack([ex, np.cross(nrm, ex), nrm])


def to_table_frame(tracks: list[Track], plane: F, R: F) -> list[Track]:
    """Positions in the plane's frame: origin under the recording's origin on the plane."""
    o = np.array([0.0, 0.0, plane[0]])
    return [Track(t.shot, t.t, (t.xyz - o) @ R.T, t.i_min) for t in tracks]


def load(path: Path) -> list[Track]:
    rows: dict[str, list[tuple[float, float, float, float]]] = {}
    with path.open(newline="") as f:
        rd = csv.DictReader(f)
        need = {"shot_id", "t_s", "x_mm", "y_mm", "z_mm"}
        if rd.fieldnames is None or not need <= set(rd.fieldnames):
            raise SystemExit(f"{path}: header must hold {sorted(need)}, got {rd.fieldnames}")
        for n, r in enumerate(rd, start=2):
            try:
                vals = tuple(float(r[c]) for c in ("t_s", "x_mm", "y_mm", "z_mm"))
            except (TypeError, ValueError) as exc:
                raise SystemExit(f"{path}:{n}: {exc}") from exc
            if not all(math.isfinite(x) for x in vals):
                raise SystemExit(f"{path}:{n}: non-finite value")
            rows.setdefault(r["shot_id"], []).append(vals)  # type: ignore[arg-type]
    tracks = []
    for shot, rr in rows.items():
        a = np.array(sorted(rr))
        t = a[:, 0] - a[0, 0]
        if np.any(np.diff(t) <= 0):
            raise SystemExit(f"{path}: {shot}: frame times do not increase")
        xyz = a[:, 1:4] * 1e-3
        i_min = int(np.argmin(xyz[:, 2]))
        tracks.append(Track(shot, t, xyz, i_min))
    return tracks


@dataclass
class Segment:
    """Frames of one fit row: indices into its track, and whether the fit crosses the bounce."""

    track: Track
    idx: NDArray[np.int64]
    bounce: bool
    t0: float = field(init=False)

    def __post_init__(self) -> None:
        self.t0 = float(self.track.t[self.idx[0]])

    @property
    def k(self) -> F:
        return (self.track.t[self.idx] - self.t0) / DT

    def n_steps(self) -> int:
        return int(math.ceil(float(self.k[-1]))) + 1


def segments(tr: Track) -> tuple[Segment, Segment, Segment] | None:
    """Pre-bounce, post-bounce and whole-flight rows; the lowest frame (in or next to the
    contact) is left out of the two flight-only segments."""
    i = tr.i_min
    n = len(tr.t)
    if i < 8 or n - i < 8:
        return None
    pre = Segment(tr, np.arange(0, i), False)
    post = Segment(tr, np.arange(i + 1, n), False)
    whole = Segment(tr, np.arange(0, n), True)
    return pre, post, whole


# ---------------------------------------------------------------------------------------
# Fitting


def initial_guess(seg: Segment, base: dict[int, float]) -> F:
    """State from a quadratic fit of the first frames; spin 0; table height from z_min."""
    x = np.zeros(NPAR)
    for j, val in base.items():
        x[j] = val
    tt = seg.k[:6] * DT
    pts = seg.track.xyz[seg.idx[:6]]
    for a in range(3):
        c = np.polyfit(tt, pts[:, a], 2)
        x[a] = c[2]
        x[3 + a] = c[1]
    z_min = float(seg.track.xyz[seg.track.i_min, 2])
    x[ZT] = z_min - RADIUS if seg.bounce else 0.0
    x[2] -= x[ZT]
    return x


def residuals(par: F, segs: list[Segment]) -> list[F]:
    """Model − data, m, (n_frames, 3) per row of `par` (row i ↔ segs[i % len(segs)])."""
    n_steps = max(s.n_steps() for s in segs)
    nseg = len(segs)
    bounce = np.array([segs[i % nseg].bounce for i in range(par.shape[0])])
    ro = simulate(par, n_steps, bounce)
    out = []
    for i in range(par.shape[0]):
        s = segs[i % nseg]
        # Linear between the 1 ms grid points (≤ a h²/8 ≈ 1–6 µm in flight).
        k0 = np.floor(s.k).astype(np.int64)
        f = (s.k - k0)[:, None]
        m = ro.pos[i, k0] * (1.0 - f) + ro.pos[i, k0 + 1] * f
        m[:, 2] += par[i, ZT]
        out.append(m - s.track.xyz[s.idx])
    return out


STEPS = {0: 1e-6, 1: 1e-6, 2: 1e-6, 3: 1e-5, 4: 1e-5, 5: 1e-5, 6: 1e-2, 7: 1e-2, 8: 1e-2,
         ZT: 1e-6, KD: 1e-5, KM: 1e-6, E: 1e-5, MU: 1e-5, AMAX: 1e-5, GX: 1e-4, GY: 1e-4}


@dataclass
class Fit:
    x: F  # (n_rows, NPAR)
    res: list[F]
    cost: float
    cov_global: F | None
    iterations: int


def lm_fit(segs: list[Segment], x0: F, local: list[int], glob: list[int],
           iters: int | None = None) -> Fit:
    """Levenberg–Marquardt over per-row `local` and shared `glob` parameters (the other
    columns of x0 stay fixed). Jacobian columns by forward differences, one batched rollout
    per parameter (the rows are independent)."""
    iters = ITERATIONS if iters is None else iters
    x = x0.copy()
    n, nl, ng = len(segs), len(local), len(glob)
    if ng:
        x[:, glob] = x[0, glob]
    lam = 1e-3
    res = residuals(x, segs)
    cost = sum(float((r**2).sum()) for r in res)
    it = 0
    cov = None
    for it in range(1, iters + 1):
        batch = [x]
        for j in local + glob:
            xp = x.copy()
            xp[:, j] += STEPS[j]
            batch.append(xp)
        allres = residuals(np.vstack(batch), segs)
        r0 = [allres[i].ravel() for i in range(n)]
        jl = [np.stack([(allres[(1 + a) * n + i].ravel() - r0[i]) / STEPS[local[a]]
                        for a in range(nl)], axis=1) for i in range(n)]
        jg = [np.stack([(allres[(1 + nl + b) * n + i].ravel() - r0[i]) / STEPS[glob[b]]
                        for b in range(ng)], axis=1) if ng else np.zeros((r0[i].size, 0))
              for i in range(n)]
        dim = n * nl + ng
        H = np.zeros((dim, dim))
        g = np.zeros(dim)
        for i in range(n):
            s = slice(i * nl, (i + 1) * nl)
            H[s, s] = jl[i].T @ jl[i]
            g[s] = jl[i].T @ r0[i]
            if ng:
                H[s, n * nl:] = jl[i].T @ jg[i]
                H[n * nl:, s] = H[s, n * nl:].T
                H[n * nl:, n * nl:] += jg[i].T @ jg[i]
                g[n * nl:] += jg[i].T @ r0[i]
        improved = False
        for _ in range(10):
            A = H + lam * np.diag(np.maximum(np.diag(H), 1e-12))
            try:
                step = -np.linalg.solve(A, g)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            xn = x.copy()
            for i in range(n):
                xn[i, local] += step[i * nl:(i + 1) * nl]
            if ng:
                xn[:, glob] += step[n * nl:]
            rn = residuals(xn, segs)
            cn = sum(float((r**2).sum()) for r in rn)
            if cn < cost:
                rel = (cost - cn) / cost
                x, res, cost = xn, rn, cn
                lam = max(lam / 3.0, 1e-9)
                improved = True
                break
            lam *= 10.0
        if not improved or rel < 1e-10:
            break
    if ng:
        nobs = sum(r.size for r in res)
        s2 = cost / max(nobs - (n * nl + ng), 1)
        try:
            cov = np.linalg.inv(H)[n * nl:, n * nl:] * s2
        except np.linalg.LinAlgError:
            cov = None
    return Fit(x, res, cost, cov, it)


def rms_mm(r: F) -> float:
    return float(1e3 * np.sqrt(np.mean(np.sum(r**2, axis=1))))


def summary(vals: list[float]) -> dict[str, float]:
    a = np.array(vals)
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)),
            "max": float(a.max()), "mean": float(a.mean())}


# ---------------------------------------------------------------------------------------


def check_bindings() -> None:
    """This file's rollout against the core's (`pingpong.simulate_ball`, defaults)."""
    import pingpong  # noqa: PLC0415

    cases = [([0.0, 0.6, 0.3], [0.3, -4.0, 0.5], [50.0, -20.0, 10.0]),
             ([0.1, 1.2, 0.35], [-0.5, -6.0, -0.5], [-80.0, 30.0, 0.0])]
    worst = 0.0
    for p, v, w in cases:
        ref = np.asarray(pingpong.simulate_ball(p, v, w, 0.8))
        row = np.zeros((1, NPAR))
        row[0, P0], row[0, V0], row[0, W0] = p, v, w
        for j, val in DEFAULTS.items():
            row[0, j] = val
        n = ref.shape[0] - 1
        ro = simulate(row, n, np.array([True]))
        worst = max(worst, float(np.abs(ro.pos[0] - ref[:, 1:4]).max()))
    print(f"re-implementation vs pingpong.simulate_ball: max |Δp| = {worst:.2e} m")
    if worst > 1e-9:
        raise SystemExit("the numpy rollout departs from the core's")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    root = Path(__file__).resolve().parent.parent
    own = root / "data/real-flights-125hz/trajectories.csv"
    shared = root.parent / "shared/data/real-flights-125hz/trajectories.csv"
    ap.add_argument("csv", nargs="?", type=Path, default=own if own.exists() else shared)
    ap.add_argument("--json", type=Path, help="write the numbers here")
    ap.add_argument("--flights", type=int, default=0, help="only the first N flights")
    ap.add_argument("--dt-ms", type=float, default=1.0,
                    help="integration step, ms (the core's default: 1; a multiple of it is "
                    "faster and departs from the 1 ms path by micrometres)")
    ap.add_argument("--iterations", type=int, default=40, help="LM iteration cap per fit")
    ap.add_argument("--recording-frame", dest="table_frame", action="store_false",
                    help="fit in the recording's frame (default: rotate into the plane of the "
                    "bounces first, the table frame T)")
    ap.add_argument("--gravity-tilt", action="store_true",
                    help="also fit a horizontal part of gravity (pooled, pre-bounce segments)")
    ap.add_argument("--check-bindings", action="store_true",
                    help="compare the re-implementation with pingpong.simulate_ball first")
    a = ap.parse_args()
    if a.check_bindings:
        check_bindings()
    global DT, ITERATIONS
    DT = a.dt_ms * 1e-3
    ITERATIONS = a.iterations
    tracks = load(a.csv)
    if a.flights:
        tracks = tracks[: a.flights]
    plane, R = table_plane(tracks)
    tilt = float(np.degrees(np.arccos(R[2, 2])))
    print(f"table plane from the bounces: z = {1e3 * plane[0]:.1f} mm {plane[1]:+.4f} x "
          f"{plane[2]:+.4f} y (tilt {tilt:.2f}°)" + ("; fitting in its frame" if a.table_frame
                                                     else "; fitting in the recording's frame"))
    if a.table_frame:
        tracks = to_table_frame(tracks, plane, R)
    trip = [s for s in (segments(t) for t in tracks) if s is not None]
    print(f"{a.csv}: {len(tracks)} flights, {len(trip)} with a bounce and ≥ 8 frames each side")
    pre = [s[0] for s in trip]
    post = [s[1] for s in trip]
    whole = [s[2] for s in trip]
    out: dict[str, object] = {
        "csv": str(a.csv), "flights": len(trip), "dt_ms": a.dt_ms, "frame": "table" if
        a.table_frame else "recording",
        "bounce_plane": {"z0_mm": float(1e3 * plane[0]), "dz_dx": float(plane[1]),
                         "dz_dy": float(plane[2]), "tilt_deg": tilt}}
    state = list(range(9))

    def per_segment(segs: list[Segment], kd_free: bool, kd: float) -> Fit:
        x0 = np.vstack([initial_guess(s, DEFAULTS | {KD: kd}) for s in segs])
        return lm_fit(segs, x0, state + ([KD] if kd_free else []), [])

    report: dict[str, dict[str, object]] = {}
    # 1. Per segment, defaults' k_d, and k_d free.
    fits: dict[str, Fit] = {}
    for name, segs in (("pre", pre), ("post", post)):
        f_def = per_segment(segs, False, DEFAULTS[KD])
        f_free = per_segment(segs, True, DEFAULTS[KD])
        fits[name] = f_def
        kd_vals = [float(v) for v in f_free.x[:, KD]]
        xf = f_free.x
        speed = np.linalg.norm(xf[:, V0], axis=1)
        vh = xf[:, V0] / speed[:, None]
        wf = xf[:, W0]
        w_perp = np.linalg.norm(wf - np.sum(wf * vh, axis=1)[:, None] * vh, axis=1)
        spin_par = RADIUS * w_perp / speed  # spin parameter S = r|ω⊥|/|v| at the km default
        lo = spin_par < np.median(spin_par)
        report[f"segment_{name}_drag_vs_spin"] = {
            "speed_m_s": summary([float(v) for v in speed]),
            "spin_parameter_S": summary([float(v) for v in spin_par]),
            "corr_kd_S": float(np.corrcoef(xf[:, KD], spin_par)[0, 1]),
            "corr_kd_speed": float(np.corrcoef(xf[:, KD], speed)[0, 1]),
            "kd_median_low_S": float(np.median(xf[lo, KD])),
            "kd_median_high_S": float(np.median(xf[~lo, KD])),
            "frames": summary([float(len(sg.idx)) for sg in segs]),
        }
        print(f"[{name}] drag vs spin: {report[f'segment_{name}_drag_vs_spin']}")
        report[f"segment_{name}"] = {
            "rms_mm_default_kd": summary([rms_mm(r) for r in f_def.res]),
            "rms_mm_free_kd": summary([rms_mm(r) for r in f_free.res]),
            "k_d_per_segment": summary(kd_vals),
            "k_m_omega_perp_per_segment": summary(
                [float(DEFAULTS[KM] * np.linalg.norm(np.cross(x[W0], x[V0]))
                       / max(np.linalg.norm(x[V0]), 1e-9)) for x in f_def.x]),
        }
        print(f"[{name}] RMS mm (defaults' k_d): {report[f'segment_{name}']['rms_mm_default_kd']}")
        print(f"[{name}] RMS mm (k_d free):      {report[f'segment_{name}']['rms_mm_free_kd']}")
        print(f"[{name}] k_d per segment:        {report[f'segment_{name}']['k_d_per_segment']}")
    # 2. Pooled k_d: over the pre-bounce segments, over the post-bounce ones.
    kd_pool = {}
    for name, segs in (("pre", pre), ("post", post)):
        x0 = fits[name].x.copy()
        f_pool = lm_fit(segs, x0, state, [KD])
        kd_pool[name] = float(f_pool.x[0, KD])
        kd_sd = (float(np.sqrt(f_pool.cov_global[0, 0])) if f_pool.cov_global is not None
                 else math.nan)
        report[f"pooled_flight_{name}"] = {
            "k_d": kd_pool[name], "k_d_sd": kd_sd,
            "rms_mm": summary([rms_mm(r) for r in f_pool.res]),
        }
        print(f"[pooled {name}] k_d = {kd_pool[name]:.5f} ± {kd_sd:.5f} 1/m "
              f"(default {DEFAULTS[KD]}); RMS {report[f'pooled_flight_{name}']['rms_mm']}")
        if name == "pre":
            fits["pre_pooled"] = f_pool

    if a.gravity_tilt:
        f_g = lm_fit(pre, fits["pre_pooled"].x.copy(), state, [KD, GX, GY])
        gx, gy = float(f_g.x[0, GX]), float(f_g.x[0, GY])
        g_sd = ([float(np.sqrt(f_g.cov_global[q, q])) for q in range(3)]
                if f_g.cov_global is not None else [math.nan] * 3)
        report["gravity_tilt_pre"] = {
            "g_x": gx, "g_y": gy, "sd_kd_gx_gy": g_sd, "k_d": float(f_g.x[0, KD]),
            "tilt_deg": float(np.degrees(np.arctan(math.hypot(gx, gy) / GRAVITY))),
            "rms_mm": summary([rms_mm(r) for r in f_g.res]),
        }
        print(f"[gravity tilt] {report['gravity_tilt_pre']}")

    # 3. Whole flights through the bounce.
    def whole_fit(glob: list[int], base: dict[int, float], x_start: F | None = None) -> Fit:
        x0 = np.vstack([initial_guess(s, base) for s in whole]) if x_start is None else x_start
        for j, v in base.items():
            x0[:, j] = v
        # Seed the state and spin from the pre-bounce fit.
        if x_start is None:
            x0[:, :9] = fits["pre"].x[:, :9]
            x0[:, 2] -= x0[:, ZT]
        return lm_fit(whole, x0, state + [ZT], glob)

    def split_rms(f: Fit) -> tuple[list[float], list[float]]:
        a, b = [], []
        for s, r in zip(whole, f.res):
            i = s.track.i_min
            a.append(rms_mm(r[:i]))
            b.append(rms_mm(r[i + 1:]))
        return a, b

    f_wd = whole_fit([], DEFAULTS)
    bounce_globals = [E, MU, AMAX]
    f_wb = whole_fit(bounce_globals, DEFAULTS | {KD: kd_pool["pre"]}, None)
    f_wm = whole_fit(bounce_globals + [KM], DEFAULTS | {KD: kd_pool["pre"]}, f_wb.x.copy())
    for key, f, glob in (("whole_defaults", f_wd, []), ("whole_fit_bounce", f_wb, bounce_globals),
                         ("whole_fit_bounce_km", f_wm, bounce_globals + [KM])):
        a_, b_ = split_rms(f)
        vals = {NAMES[j]: float(f.x[0, j]) for j in (KD, KM, E, MU, AMAX)}
        sd = ({NAMES[j]: float(np.sqrt(f.cov_global[q, q])) for q, j in enumerate(glob)}
              if f.cov_global is not None else {})
        report[key] = {"params": vals, "sd": sd, "rms_mm_pre": summary(a_),
                       "rms_mm_post": summary(b_),
                       "table_z_mm": summary([float(1e3 * z) for z in f.x[:, ZT]])}
        print(f"[{key}] {vals} sd {sd}")
        print(f"[{key}] RMS pre {summary(a_)}")
        print(f"[{key}] RMS post {summary(b_)}")

    # 4. Bounce departure: pre-segment fit at the touch → map, against the post-segment fit
    # at take-off (touch + dwell). Touch time and table height from the whole-flight fit.
    fw = f_wb
    ro = simulate(fw.x, max(s.n_steps() for s in whole), np.ones(len(whole), bool))
    t_touch = ro.t_touch
    z_t = fw.x[:, ZT]
    x_pre = fits["pre"].x.copy()
    x_post = fits["post"].x.copy()
    pre_at = flight_to(x_pre, t_touch - np.array([s.t0 for s in pre]))
    post_at = flight_to(x_post, t_touch + DWELL - np.array([s.t0 for s in post]))
    # The recording's table is tilted: fit a plane to the per-flight table heights at the
    # touch points, and compare velocities and spins in the plane's frame (normal = z').
    xy = ro.before[:, 0:2]
    A = np.c_[np.ones(len(whole)), xy]
    tplane, *_ = np.linalg.lstsq(A, z_t, rcond=None)
    plane_rms = float(np.sqrt(np.mean((A @ tplane - z_t) ** 2)))
    nrm = np.array([-tplane[1], -tplane[2], 1.0])
    nrm /= np.linalg.norm(nrm)
    ex = np.cross([0.0, 1.0, 0.0], nrm)
    ex /= np.linalg.norm(ex)
    ey = np.cross(nrm, ex)
    R = np.vstack([ex, ey, nrm])  # rows: the plane's axes in the recording frame
    for arr in (pre_at, post_at):
        for sl in (slice(3, 6), slice(6, 9)):
            arr[:, sl] = arr[:, sl] @ R.T
    report["table_plane"] = {
        "z0_mm": float(1e3 * tplane[0]), "dz_dx": float(tplane[1]),
        "dz_dy": float(tplane[2]), "tilt_deg": float(np.degrees(np.arccos(nrm[2]))),
        "rms_mm": 1e3 * plane_rms,
    }
    print(f"[table plane] {report['table_plane']}")
    dep: dict[str, object] = {}
    for label, prm in (("defaults", DEFAULTS), ("fitted", {j: float(fw.x[0, j]) for j in DEFAULTS})):
        n_ = len(whole)
        va, wa = bounce_map(pre_at[:, 3:6], pre_at[:, 6:9], np.full(n_, prm[E]),
                            np.full(n_, prm[MU]), np.full(n_, prm[AMAX]))
        dv = va - post_at[:, 3:6]
        # Spin is seen only through k_m ω (flight) at the defaults' k_m: compare ω⊥v.
        vhat = post_at[:, 3:6] / np.linalg.norm(post_at[:, 3:6], axis=1)[:, None]
        dw = wa - post_at[:, 6:9]
        dw_perp = dw - np.sum(dw * vhat, axis=1)[:, None] * vhat
        dep[label] = {
            "takeoff_vel_err_rms_m_s": [float(np.sqrt(np.mean(dv[:, i] ** 2))) for i in range(3)],
            "takeoff_vel_err_median_abs_m_s": [float(np.median(np.abs(dv[:, i]))) for i in range(3)],
            "spin_err_perp_rms_rad_s": float(np.sqrt(np.mean(np.sum(dw_perp**2, axis=1)))),
            "spin_err_rms_rad_s": [float(np.sqrt(np.mean(dw[:, i] ** 2))) for i in range(3)],
        }
    # The map's e, μ, α_max that best carry the pre-bounce fits to the post-bounce fits
    # (least squares on the take-off velocity, all flights).
    def map_res(q: F) -> F:
        n_ = len(whole)
        va, _ = bounce_map(pre_at[:, 3:6], pre_at[:, 6:9], np.full(n_, q[0]),
                           np.full(n_, q[1]), np.full(n_, q[2]))
        return (va - post_at[:, 3:6]).ravel()

    q = np.array([DEFAULTS[E], DEFAULTS[MU], DEFAULTS[AMAX]])
    for _ in range(50):
        r0 = map_res(q)
        J = np.stack([(map_res(q + dq) - r0) / 1e-6 for dq in np.eye(3) * 1e-6], axis=1)
        step = np.linalg.lstsq(J, -r0, rcond=None)[0]
        q = q + step
        if np.abs(step).max() < 1e-9:
            break
    n_ = len(whole)
    va, wa = bounce_map(pre_at[:, 3:6], pre_at[:, 6:9], np.full(n_, q[0]), np.full(n_, q[1]),
                        np.full(n_, q[2]))
    dv = va - post_at[:, 3:6]
    dep["map_fit"] = {
        "e": float(q[0]), "mu": float(q[1]), "alpha_max": float(q[2]),
        "takeoff_vel_err_rms_m_s": [float(np.sqrt(np.mean(dv[:, i] ** 2))) for i in range(3)],
        "takeoff_vel_err_median_abs_m_s": [float(np.median(np.abs(dv[:, i]))) for i in range(3)],
        "tangential_retention_map": summary(
            [float(v) for v in np.hypot(va[:, 0], va[:, 1]) / np.hypot(pre_at[:, 3], pre_at[:, 4])]),
    }
    out["per_flight"] = [
        {"shot": sg.track.shot, "t_touch_s": float(t_touch[i]), "z_table_mm": float(1e3 * z_t[i]),
         "before": [float(x) for x in pre_at[i]], "takeoff": [float(x) for x in post_at[i]],
         "rms_pre_mm": rms_mm(fits["pre"].res[i]), "rms_post_mm": rms_mm(fits["post"].res[i])}
        for i, sg in enumerate(whole)]
    vt_in = np.hypot(pre_at[:, 3], pre_at[:, 4])
    vt_out = np.hypot(post_at[:, 3], post_at[:, 4])
    dep["tangential_retention_measured"] = summary([float(v) for v in vt_out / vt_in])
    dep["restitution_measured"] = summary([float(v) for v in -post_at[:, 5] / pre_at[:, 5]])
    va, _ = bounce_map(pre_at[:, 3:6], pre_at[:, 6:9], np.full(len(whole), DEFAULTS[E]),
                       np.full(len(whole), DEFAULTS[MU]), np.full(len(whole), DEFAULTS[AMAX]))
    dep["tangential_retention_defaults_map"] = summary(
        [float(v) for v in np.hypot(va[:, 0], va[:, 1]) / vt_in])
    dep["vz_in_m_s"] = summary([float(v) for v in -pre_at[:, 5]])
    dep["vt_in_m_s"] = summary([float(v) for v in vt_in])
    dep["spin_before_rad_s"] = summary([float(np.linalg.norm(w)) for w in pre_at[:, 6:9]])
    report["bounce_departure"] = dep
    print("[bounce departure]", json.dumps(dep, indent=1))
    out["report"] = report
    if a.json:
        a.json.write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Roll real ball states through DeepMind's MuJoCo ball+table model; write a JSON test fixture.

What it does
------------
Reads the real post-hit ball states (``serves.json``, ``rallies-open.json``) and the
system-identified MuJoCo ball/table model (``mujoco-ball-table.xml``, loaded verbatim as a
string) from the data directory, picks a seeded random sample of serves and of rally states
travelling toward the robot (vel_y < 0), and rolls each one out with ``mujoco.mj_step`` at the
model's 1 ms timestep.  A candidate is kept only if, within 2.0 s, it bounces on the robot's half
of the table (a ball-table contact at y < 0), never touches the net, and never touches the
table anywhere but its top surface.  The first N passing candidates of each set are written to
a compact JSON fixture that the Rust tests compare their ball model against.

Frame: table frame T (origin at the centre of the table top, y along the 2.74 m length, z up);
balls travel toward -y and the robot stands at the -y end.  SI units throughout.

Conventions (see tests/data/README.md for the full field list)
  * Initial state: qpos[:3] = pos, identity quaternion, qvel[:3] = vel, qvel[3:6] = w.
    MuJoCo's free-joint linear velocity is in the world frame but its angular velocity is in
    the *body* frame; with the identity initial quaternion the two frames coincide at t = 0.
    Every angular velocity written to the fixture after t = 0 is converted to the world frame.
  * The rollout starts from ``state0`` exactly as written (rounded to 1e-6), so the fixture is
    self-consistent.
  * A bounce's ``t_step_s`` is the ``data.time`` after the first ``mj_step`` that leaves a
    ball-table contact in ``data.contact``.  MuJoCo detects that contact on the state at the
    *start* of the step, i.e. at ``t_step_s - dt``.  ``t_touch_s`` is the linearly interpolated
    time at which the ball centre falls through z = radius (0.02 m).

How to rerun
------------
    pip install mujoco numpy
    python scripts/make_mujoco_fixture.py            # from the repo root

Options: ``--data DIR`` (default ../shared/data/deepmind-ball-states relative to the repo
root), ``--out FILE`` (default tests/data/mujoco_rollouts.json), ``--serves N`` / ``--rallies
N`` (default 150 each), ``--seed`` (default 2026).  Output is deterministic for a given seed,
data and MuJoCo version.

Attribution: ball states from D'Ambrosio et al., "Achieving Human Level Competitive Robot Table
Tennis", ICRA 2025 (github.com/google-deepmind/competitive_robot_table_tennis), CC-BY 4.0; the
MuJoCo model XML from the same repository, Apache-2.0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

import mujoco
import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent

BALL_RADIUS = 0.02
T_MAX = 2.0  # s: the robot-half bounce must happen within this
SAMPLE_EVERY = 10  # steps (10 ms at dt = 1 ms)
SAMPLE_TAIL = 0.35  # s of samples after the robot-half bounce
AFTER_BOUNCE = 0.005  # s: post-bounce state taken this long after the touch
FIRST_PLUS = 0.3  # s: position reported at t_touch(first bounce) + this
CROSS_Z = 0.25  # m: rising crossing height after the robot-half bounce

TABLE_HALF_X = 0.7625
TABLE_HALF_Y = 1.37

SOURCE = {
    "dataset": (
        "Real post-hit ball states from D'Ambrosio et al., \"Achieving Human Level Competitive "
        "Robot Table Tennis\", ICRA 2025; https://github.com/google-deepmind/"
        "competitive_robot_table_tennis; data licensed CC-BY 4.0"
    ),
    "model": (
        "System-identified MuJoCo ball+table model (mujoco-ball-table.xml, verbatim from the "
        "notebook ball_states_viz.ipynb of google-deepmind/competitive_robot_table_tennis); "
        "Apache-2.0, see tests/data/LICENSE-APACHE-2.0"
    ),
    "frame": (
        "table frame T: origin at the centre of the table top, x across (1.525 m), y along the "
        "2.74 m length, z up; balls travel toward -y, the robot is at the -y end; SI units"
    ),
}


def r6(x: float) -> float:
    """Round to 1e-6 (positions in m, times in s, velocities in m/s, spins in rad/s)."""
    v = round(float(x), 6)
    return 0.0 if v == 0.0 else v  # no "-0.0"


def r6v(a) -> list[float]:
    return [r6(x) for x in a]


class Model:
    def __init__(self, xml: str):
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        m = self.m
        self.dt = float(m.opt.timestep)
        self.ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "geom_ball")
        self.table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "geom_table")
        assert self.ball >= 0 and self.table >= 0
        # The net: the unnamed collidable box of the table body that is not the top.
        tbody = m.geom_bodyid[self.table]
        nets = [
            g
            for g in range(m.ngeom)
            if m.geom_bodyid[g] == tbody
            and g != self.table
            and mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) is None
            and (m.geom_contype[g] or m.geom_conaffinity[g])
        ]
        assert len(nets) == 1, nets
        self.net = nets[0]
        mujoco.mj_forward(m, self.d)
        # sanity: top surface at z = 0, net centred on y = 0, radius as assumed
        top = self.d.geom_xpos[self.table][2] + m.geom_size[self.table][2]
        assert abs(top) < 1e-9, top
        assert abs(self.d.geom_xpos[self.net][1]) < 1e-9
        assert abs(m.geom_size[self.ball][0] - BALL_RADIUS) < 1e-12
        self.qpos0 = self.d.qpos.copy()

    def rollout(self, s0: list[float], t_max: float = T_MAX) -> dict:
        """Step one state; return per-step history and contact events, or a discard reason."""
        m, d, dt = self.m, self.d, self.dt
        mujoco.mj_resetData(m, d)
        d.qpos[:3] = s0[0:3]
        d.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
        d.qvel[:3] = s0[3:6]
        d.qvel[3:6] = s0[6:9]
        mujoco.mj_forward(m, d)
        pos = [d.qpos[:3].copy()]
        vel = [d.qvel[:3].copy()]
        wwd = [d.xmat[1].reshape(3, 3) @ d.qvel[3:6]]  # world-frame angular velocity
        # per step k (state k = after k steps): list of contacts present after step k
        table_steps: list[tuple[int, np.ndarray, np.ndarray]] = []
        t_end_step = None  # last step we need
        robot_step = None
        k = 0
        limit = int(round(t_max / dt))
        while True:
            mujoco.mj_step(m, d)
            k += 1
            pos.append(d.qpos[:3].copy())
            vel.append(d.qvel[:3].copy())
            wwd.append(d.xmat[1].reshape(3, 3) @ d.qvel[3:6])
            for i in range(d.ncon):
                c = d.contact[i]
                pair = {int(c.geom1), int(c.geom2)}
                if self.ball not in pair:
                    continue
                if self.net in pair:
                    return {"discard": "net"}
                if self.table in pair:
                    n = np.array(c.frame[:3])
                    p = np.array(c.pos)
                    # ball is geom1 -> normal points from ball into the table: (0, 0, -1)
                    sgn = 1.0 if int(c.geom1) == self.ball else -1.0
                    on_top = (
                        sgn * n[2] < -0.999
                        and abs(p[0]) <= TABLE_HALF_X
                        and abs(p[1]) <= TABLE_HALF_Y
                    )
                    if not on_top:
                        return {"discard": "table_not_top"}
                    table_steps.append((k, p, n))
                    if robot_step is None and p[1] < 0.0:
                        robot_step = k
                else:
                    return {"discard": "other_contact"}
            if robot_step is None and k >= limit:
                return {"discard": "no_robot_bounce"}
            if robot_step is not None and t_end_step is None:
                t_touch_rb = self._touch(np.array(pos), robot_step)[0]
                t_end_step = SAMPLE_EVERY * int(math.floor((t_touch_rb + SAMPLE_TAIL) / dt / SAMPLE_EVERY + 1e-9))
                # also need the post-bounce states (+5 ms) and first bounce + 0.3 s
                t_end_step = max(t_end_step, robot_step + int(AFTER_BOUNCE / dt) + 2)
            if t_end_step is not None and k >= t_end_step:
                break
        return {
            "pos": np.array(pos),
            "vel": np.array(vel),
            "w": np.array(wwd),
            "table_steps": table_steps,
            "robot_step": robot_step,
            "sample_end_step": SAMPLE_EVERY * (t_end_step // SAMPLE_EVERY),
        }

    def _touch(self, pos: np.ndarray, k_contact: int):
        """Interpolated downward crossing of z = radius before the contact first seen at step k.

        The contact in data.contact after step k was detected on state k-1, so the crossing lies
        between some state j and j+1 with j+1 <= k-1.
        """
        dt = self.dt
        z = pos[:, 2]
        j = k_contact - 2
        while j >= 0 and not (z[j] >= BALL_RADIUS > z[j + 1]):
            j -= 1
        if j < 0:
            raise RuntimeError("no downward crossing of z = radius before contact")
        f = (z[j] - BALL_RADIUS) / (z[j] - z[j + 1])
        p = pos[j] + f * (pos[j + 1] - pos[j])
        return (j + f) * dt, p


def group_bounces(table_steps):
    """Group consecutive contact steps into bounces: (first_step, n_steps, contact_pos)."""
    out = []
    for k, p, _n in table_steps:
        if out and k == out[-1][0] + out[-1][1]:
            out[-1][1] += 1
        else:
            out.append([k, 1, p])
    return out


def build_record(mdl: Model, sid: int, set_name: str, s0: list[float], ro: dict) -> dict:
    dt = mdl.dt
    pos, vel, w = ro["pos"], ro["vel"], ro["w"]
    end = ro["sample_end_step"]
    bounces = group_bounces(ro["table_steps"])
    contacts = []
    for k0, n, cpos in bounces:
        if k0 > end:
            break
        t_touch, p_touch = mdl._touch(pos, k0)
        contacts.append(
            {
                "t_step_s": r6(k0 * dt),
                "n_steps": n,
                "t_touch_s": r6(t_touch),
                "pos": r6v(p_touch),
                "y_contact": r6(cpos[1]),
            }
        )
        contacts[-1]["_k0"] = k0

    def bounce_struct(c):
        k_after = int(round((c["t_touch_s"] + AFTER_BOUNCE) / dt))
        assert k_after >= c["_k0"] + c["n_steps"] - 1, "post-bounce state still in contact"
        return {
            "t_touch_s": c["t_touch_s"],
            "pos": c["pos"],
            "t_after_s": r6(k_after * dt),
            "pos_after": r6v(pos[k_after]),
            "vel_after": r6v(vel[k_after]),
            "w_after": r6v(w[k_after]),
        }

    first = contacts[0]
    robot = next(c for c in contacts if c["y_contact"] < 0.0)
    t_rb = robot["t_touch_s"]

    samples = [
        [r6(k * dt), *r6v(pos[k])] for k in range(0, end + 1, SAMPLE_EVERY)
    ]

    k_fp = int(round((first["t_touch_s"] + FIRST_PLUS) / dt))
    fp = (
        {"t": r6(k_fp * dt), "pos": r6v(pos[k_fp])} if k_fp < len(pos) else None
    )

    cross = None
    k_rb_after = robot["_k0"] + robot["n_steps"] - 1
    for k in range(k_rb_after, min(end, len(pos) - 1)):
        z0, z1 = pos[k][2], pos[k + 1][2]
        if z0 < CROSS_Z <= z1 and vel[k + 1][2] > 0.0:
            f = (CROSS_Z - z0) / (z1 - z0)
            cross = {
                "t": r6((k + f) * dt),
                "pos": r6v(pos[k] + f * (pos[k + 1] - pos[k])),
                "vel": r6v(vel[k] + f * (vel[k + 1] - vel[k])),
            }
            break

    first_bounce, robot_bounce = bounce_struct(first), bounce_struct(robot)
    for c in contacts:
        del c["_k0"]
    return {
        "id": sid,
        "set": set_name,
        "state0": s0,
        "contacts": contacts,
        "first_bounce": first_bounce,
        "robot_bounce": robot_bounce,
        "pos_at_first_bounce_plus_0_3": fp,
        "cross_z_0_25": cross,
        "samples": samples,
        "_tof_first": first["t_touch_s"],
        "_tof_robot": t_rb,
        "_first_on_robot_half": first is robot,
        "_dwell": [c["n_steps"] for c in contacts],
    }


def state0_of(row: dict) -> list[float]:
    keys = ("pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z", "w_vel_x", "w_vel_y", "w_vel_z")
    return [r6(row[k]) for k in keys]


def pct(a, q):
    return float(np.percentile(np.asarray(a), q)) if len(a) else float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=REPO_ROOT / ".." / "shared" / "data" / "deepmind-ball-states")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "tests" / "data" / "mujoco_rollouts.json")
    ap.add_argument("--serves", type=int, default=150)
    ap.add_argument("--rallies", type=int, default=150)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)

    xml = (args.data / "mujoco-ball-table.xml").read_text()
    mdl = Model(xml)
    rng = np.random.default_rng(args.seed)

    trajectories = []
    summary = {}
    for set_name, fname, want in (
        ("serves", "serves.json", args.serves),
        ("rallies", "rallies-open.json", args.rallies),
    ):
        rows = json.loads((args.data / fname).read_text())
        cand = [r for r in rows if r["vel_y"] < 0.0]
        order = rng.permutation(len(cand))
        kept, reasons, tried = [], {}, 0
        for i in order:
            if len(kept) >= want:
                break
            row = cand[int(i)]
            s0 = state0_of(row)
            tried += 1
            ro = mdl.rollout(s0)
            if "discard" in ro:
                reasons[ro["discard"]] = reasons.get(ro["discard"], 0) + 1
                continue
            kept.append(build_record(mdl, int(row["id"]), set_name, s0, ro))
        if len(kept) < want:
            print(f"warning: only {len(kept)} {set_name} passed (wanted {want})", file=sys.stderr)
        summary[set_name] = {
            "rows": len(rows),
            "vel_y<0": len(cand),
            "tried": tried,
            "kept": len(kept),
            "discarded": reasons,
            "first_bounce_on_robot_half": sum(t["_first_on_robot_half"] for t in kept),
            "tof_first": [t["_tof_first"] for t in kept],
            "tof_robot": [t["_tof_robot"] for t in kept],
            "dwell": [d for t in kept for d in t["_dwell"]],
            "cross_null": sum(t["cross_z_0_25"] is None for t in kept),
        }
        trajectories.extend(kept)

    for t in trajectories:
        for k in [k for k in t if k.startswith("_")]:
            del t[k]

    try:
        gen_path = str(Path(__file__).resolve().relative_to(REPO_ROOT))
    except ValueError:
        gen_path = str(Path(__file__))
    doc = {
        "source": SOURCE,
        "generator": {
            "script": gen_path,
            "mujoco_version": mujoco.__version__,
            "numpy_version": np.__version__,
            "seed": args.seed,
            "selection": (
                "numpy default_rng(seed).permutation over the vel_y<0 rows of serves.json, then "
                "the same generator over the vel_y<0 rows of rallies-open.json; first N passing "
                "kept. Rejected: any ball-net contact, any ball-table contact off the top "
                "surface, or no table contact at y<0 within 2.0 s."
            ),
            "command": "python scripts/make_mujoco_fixture.py"
            + ("" if (args.serves, args.rallies, args.seed) == (150, 150, 2026)
               else f" --serves {args.serves} --rallies {args.rallies} --seed {args.seed}"),
        },
        "dt_s": mdl.dt,
        "sample_period_s": r6(SAMPLE_EVERY * mdl.dt),
        "ball_radius_m": BALL_RADIUS,
        "trajectories": trajectories,
    }

    args.out.parent.mkdir(parents=True, exist_ok=True)
    # One trajectory per line: compact, yet diffs stay readable.
    head = {k: v for k, v in doc.items() if k != "trajectories"}
    text = json.dumps(head, indent=1)[:-2] + ',\n "trajectories": [\n'
    text += ",\n".join(json.dumps(t, separators=(",", ":")) for t in trajectories)
    text += "\n ]\n}\n"
    json.loads(text)  # must round-trip
    args.out.write_text(text)

    size = os.path.getsize(args.out)
    print(f"wrote {args.out} ({size / 1e6:.3f} MB, {len(trajectories)} trajectories), "
          f"mujoco {mujoco.__version__}, dt {mdl.dt}")
    for name, s in summary.items():
        print(f"\n[{name}] rows {s['rows']}, vel_y<0 {s['vel_y<0']}, tried {s['tried']}, "
              f"kept {s['kept']}, discarded {s['discarded'] or '{}'}")
        print(f"  first bounce on robot half: {s['first_bounce_on_robot_half']}/{s['kept']}; "
              f"no rising z=0.25 crossing: {s['cross_null']}")
        for lab, key in (("first bounce", "tof_first"), ("robot-half bounce", "tof_robot")):
            a = s[key]
            print(f"  time to {lab} (s): median {pct(a, 50):.3f}, p5 {pct(a, 5):.3f}, "
                  f"p25 {pct(a, 25):.3f}, p75 {pct(a, 75):.3f}, p95 {pct(a, 95):.3f}, "
                  f"min {min(a):.3f}, max {max(a):.3f}" if a else f"  {lab}: none")
        dw = s["dwell"]
        if dw:
            vals, cnts = np.unique(dw, return_counts=True)
            print("  contact dwell (steps with a ball-table contact): "
                  + ", ".join(f"{v}: {c}" for v, c in zip(vals, cnts)))
    if size > 2_000_000:
        print("warning: fixture larger than 2 MB", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

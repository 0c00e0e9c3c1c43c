"""pingpong.tracks: the recorded-track loader, its errors, the split, the table fit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pingpong import tracks

REPO = Path(__file__).resolve().parents[2]
REAL = REPO / "data" / "real-flights-125hz" / "trajectories.csv"


def _parabola(tid: str, p0: list[float], v0: list[float], n: int = 70, dt: float = 0.008, z_bounce: float = 0.02) -> tracks.Track:
    """A drag-free flight bouncing once at z = z_bounce (restitution 0.9), sampled at dt."""
    g = 9.81
    t = 1.0 + dt * np.arange(n)
    p0a, v0a = np.asarray(p0, dtype=np.float64), np.asarray(v0, dtype=np.float64)
    # Touch time of z0 + vz t - g t^2 / 2 = z_bounce.
    tb = (v0a[2] + np.sqrt(v0a[2] ** 2 + 2 * g * (p0a[2] - z_bounce))) / g
    out = np.empty((n, 3))
    for i, ti in enumerate(t - 1.0):
        if ti <= tb:
            out[i] = p0a + v0a * ti + np.array([0, 0, -0.5 * g * ti**2])
        else:
            s = ti - tb
            vz_up = 0.9 * (g * tb - v0a[2])
            pb = p0a + v0a * tb
            out[i] = [pb[0] + 0.85 * v0a[0] * s, pb[1] + 0.85 * v0a[1] * s, z_bounce + vz_up * s - 0.5 * g * s**2]
    return tracks.Track(tid, t, out)


def test_round_trips_csv_and_json(tmp_path: Path) -> None:
    a = _parabola("a", [0.1, 1.2, 0.3], [0.2, -5.0, 1.0])
    spin = np.tile([10.0, -20.5, 3.25], (len(a), 1))
    b = tracks.Track("b", a.t_s + 5.0, a.pos_m[::-1] * [1, 1, 1], spin)
    for name in ("t.json", "t_nospin.csv"):
        items = [a, b] if name.endswith(".json") else [a]
        p = tracks.save(tmp_path / name, items)
        back = tracks.load(p)
        assert [t.id for t in back] == [t.id for t in items]
        for x, y in zip(back, items):
            np.testing.assert_array_equal(x.t_s, y.t_s)
            np.testing.assert_array_equal(x.pos_m, y.pos_m)
            assert (x.spin_rad_s is None) == (y.spin_rad_s is None)
    back = tracks.load(tracks.save(tmp_path / "s.csv", [b]))
    assert back[0].spin_rad_s is not None
    np.testing.assert_array_equal(back[0].spin_rad_s, spin)
    with pytest.raises(ValueError, match="spin"):
        tracks.save(tmp_path / "mixed.csv", [a, b])
    with pytest.raises(ValueError, match="twice"):
        tracks.save(tmp_path / "dup.json", [a, a])


def test_bad_files_name_their_line(tmp_path: Path) -> None:
    good = "shot_id,t_s,x_mm,y_mm,z_mm\na,1.0,0,1000,300\na,1.008,0,960,310\n"
    (tmp_path / "ok.csv").write_text(good)
    assert len(tracks.load(tmp_path / "ok.csv")) == 1
    for text, line in (
        (good.replace("960", "abc"), 3),
        (good.replace("1.008", "0.9"), 3),
        (good.replace("0,1000", "0,inf"), 2),
        (good + "a,1.02,0,900\n", 4),
    ):
        (tmp_path / "bad.csv").write_text(text)
        with pytest.raises(ValueError, match=f"line {line}"):
            tracks.load(tmp_path / "bad.csv")
    (tmp_path / "bad.csv").write_text("shot_id,t_s,x_cm,y_mm,z_mm\n")
    with pytest.raises(ValueError, match="line 1"):
        tracks.load(tmp_path / "bad.csv")
    (tmp_path / "bad.json").write_text('{"format": "pingpong-tracks", "version": 1,\n "tracks": [\n {"id": "a", "frames": [[1, 0, 0]]}]}')
    with pytest.raises(ValueError, match="line 3"):
        tracks.load(tmp_path / "bad.json")
    (tmp_path / "x.txt").write_text(good)
    with pytest.raises(ValueError, match="unknown track format"):
        tracks.load(tmp_path / "x.txt")
    with pytest.raises(OSError):
        tracks.load(tmp_path / "missing.csv")
    with pytest.raises(TypeError):
        tracks.load(3)  # type: ignore[arg-type]


def test_track_checks_its_input() -> None:
    with pytest.raises(ValueError, match="shape"):
        tracks.Track("a", np.array([0.0, 1.0]), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        tracks.Track("a", np.array([0.0, np.nan]), np.zeros((2, 3)))
    with pytest.raises(TypeError):
        tracks.Track("", np.array([0.0]), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="increase"):
        tracks.flights(tracks.Track("a", np.array([0.0, 0.0]), np.zeros((2, 3))))


def test_split_turn_and_stats() -> None:
    a = _parabola("r", [0.1, 1.3, 0.3], [-0.2, -5.0, 0.8], n=60)
    back = _parabola("r", [0.0, -1.0, 0.3], [0.3, 6.0, 0.5], n=50)
    t = np.concatenate([a.t_s, back.t_s - back.t_s[0] + a.t_s[-1] + 0.008])
    rally = tracks.Track("r", t, np.vstack([a.pos_m, back.pos_m]))
    fs = tracks.flights(rally, turn="auto")
    assert [f.track.id for f in fs.flights] == ["r#1", "r#2"]
    assert fs.contacts == 1 and fs.dropped_frames == 1
    assert [f.turned for f in fs.flights] == [False, True]
    for f in fs.flights:
        assert f.track.pos_m[-1, 1] < f.track.pos_m[0, 1]
        assert len(f.bounces) == 1 and f.bounces[0].refined
        assert abs(f.bounces[0].pos_m[2] - 0.02) < 1e-3
        assert abs(f.stats.rate_hz - 125.0) < 1e-6 and f.stats.gaps == 0
        assert f.stats.noise_m.max() < 1e-4
    never = tracks.flights(rally, turn="never")
    assert not any(f.turned for f in never.flights)
    with pytest.raises(ValueError, match="turn"):
        tracks.flights(rally, turn="sideways")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="rotation"):
        tracks.flights(rally, rotation=np.eye(3) * 2)
    with pytest.raises(ValueError, match="window"):
        tracks.flights(rally, window=6)


def test_fit_table_on_a_tilted_recording() -> None:
    rng = np.random.default_rng(3)
    flat = [
        _parabola(f"f{i}", [rng.uniform(-0.6, 0.6), rng.uniform(0.6, 1.5), 0.3], [rng.uniform(-0.4, 0.4), rng.uniform(-6, -4), rng.uniform(0.1, 0.6)])
        for i in range(12)
    ]
    ang = np.radians(0.7)
    rot = np.array([[1, 0, 0], [0, np.cos(ang), -np.sin(ang)], [0, np.sin(ang), np.cos(ang)]])
    lift = np.array([0.0, 0.0, -0.031])
    recorded = [tracks.Track(t.id, t.t_s, t.pos_m @ rot.T + lift) for t in flat]
    fs = tracks.flights(recorded, fit_table=True, turn="never")
    tf = fs.table_fit
    assert tf is not None and tf.tilt_fitted and tf.bounces_used == 12
    assert abs(tf.tilt_deg - 0.7) < 0.05
    assert abs(tf.height_m + 0.031) < 1e-3
    for f, truth in zip(fs.flights, flat):
        assert abs(f.bounces[0].pos_m[2] - 0.02) < 1e-3
        assert np.abs(f.track.pos_m[:, 2] - truth.pos_m[:, 2]).max() < 1e-3
    assert tracks.flights(recorded).table_fit is None


def test_real_flights_load_and_split() -> None:
    recorded = tracks.load(REAL)
    assert len(recorded) == 100 and sum(len(t) for t in recorded) == 8305
    fs = tracks.flights(recorded, fit_table=True)
    assert len(fs.flights) == 100 and fs.contacts == 0
    assert all(f.track.pos_m[-1, 1] < f.track.pos_m[0, 1] for f in fs.flights)
    tf = fs.table_fit
    assert tf is not None and tf.bounces_used >= 90
    rates = [f.stats.rate_hz for f in fs.flights]
    assert 124 < np.median(rates) < 126
    c = tracks.crossing_z(fs.flights[0].track, 0.25, fs.flights[0].bounces[-1].t_s)
    assert c is not None and abs(c[1][2] - 0.25) < 1e-9

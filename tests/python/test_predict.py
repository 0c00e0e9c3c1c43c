"""Predictor: tracking simulated frames, predictions against the truth, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pingpong


def truth() -> np.ndarray:
    # a rally-like ball toward the robot, sampled by the core's model at 1 ms
    return pingpong.simulate_ball([0.1, 1.2, 0.40], [-0.3, -5.0, 0.8], [-20.0, 0.0, 5.0], 1.0)


def frames(tr: np.ndarray, t_end: float, sigma: float, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = tr[(np.arange(len(tr)) % 10 == 0) & (tr[:, 0] <= t_end)]
    out = rows[:, :4].copy()
    out[:, 1:] += rng.normal(0.0, sigma, size=(len(out), 3))
    return out


def test_tracks_and_predicts_the_strike_crossing() -> None:
    tr = truth()
    # the truth's rising crossing of z = 0.25 after the own-half bounce (interpolated)
    bounce_rows = np.nonzero((tr[:-1, 6] < 0) & (tr[1:, 6] > 0))[0]
    after = bounce_rows[0] + 1
    up = np.nonzero((tr[after:-1, 3] < 0.25) & (tr[after + 1 :, 3] >= 0.25))[0][0] + after
    w = (0.25 - tr[up, 3]) / (tr[up + 1, 3] - tr[up, 3])
    t_cross = tr[up, 0] + w * (tr[up + 1, 0] - tr[up, 0])
    xy_cross = tr[up, 1:3] + w * (tr[up + 1, 1:3] - tr[up, 1:3])
    p = pingpong.Predictor()
    assert p.estimate() is None and not p.quality().usable
    # frames until 150 ms before the crossing
    outcomes = p.feed(frames(tr, t_cross - 0.15, 0.002))
    assert outcomes[0] == "buffering" and "accepted" in outcomes
    q = p.quality()
    assert q.usable and q.initialized and q.frames_used >= 10
    e = p.estimate()
    assert e is not None and e.position.shape == (3,)
    i = int(round(e.t_s / 0.001))
    assert np.linalg.norm(e.position - tr[i, 1:4]) < 0.005
    assert np.linalg.norm(e.velocity - tr[i, 4:7]) < 0.15
    c = p.predict_crossing("z", 0.25)
    assert c is not None
    assert abs(c.t_s - t_cross) < 0.003
    assert np.linalg.norm(c.position[:2] - xy_cross) < 0.01
    assert c.time_left_s > 0 and c.bounces == 1
    b = p.predict_bounce()
    assert b is not None and b.point[1] < 0 and abs(b.point[2] - 0.02) < 1e-9
    assert abs(b.t_s - tr[bounce_rows[0], 0]) < 0.004


def test_outlier_is_rejected() -> None:
    tr = truth()
    fr = frames(tr, 0.2, 0.002)
    p = pingpong.Predictor()
    p.feed(fr[:-1])
    bad = fr[-1].copy()
    bad[3] += 0.3
    assert p.update(float(bad[0]), bad[1:]) == "rejected"


def test_no_crossing_for_a_plane_never_reached() -> None:
    p = pingpong.Predictor()
    p.feed(frames(truth(), 0.2, 0.002))
    assert p.predict_crossing("z", 3.0) is None


@pytest.mark.parametrize(
    "args",
    [
        (float("nan"), [0.0, 0.0, 0.3]),
        (-1.0, [0.0, 0.0, 0.3]),
        (0.1, [0.0, np.inf, 0.3]),
        (0.1, [0.0, 0.3]),
    ],
)
def test_bad_frames_raise(args: tuple[float, list[float]]) -> None:
    with pytest.raises(ValueError):
        pingpong.Predictor().update(*args)


def test_out_of_order_frames_raise() -> None:
    p = pingpong.Predictor()
    p.update(0.02, [0.0, 1.0, 0.3])
    with pytest.raises(ValueError):
        p.update(0.01, [0.0, 1.0, 0.3])


def test_bad_parameters_and_queries_raise() -> None:
    with pytest.raises(ValueError):
        pingpong.Predictor(meas_sigma_m=0.0)
    with pytest.raises(ValueError):
        pingpong.Predictor(gate_chi2=float("nan"))
    p = pingpong.Predictor()
    with pytest.raises(ValueError):
        p.predict_crossing("x", 0.2)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        p.predict_crossing("z", float("inf"))
    with pytest.raises(ValueError):
        p.feed(np.zeros((3, 3)))
    with pytest.raises(TypeError):
        p.feed("frames")


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=4, max_size=4))
def test_fuzzed_frames_never_crash(row: list[float]) -> None:
    p = pingpong.Predictor()
    try:
        p.update(row[0], row[1:])
    except ValueError:
        assert not all(np.isfinite(row)) or not 0 <= row[0] <= 1e9


def test_model_presets_and_the_learned_bounce_map() -> None:
    default = pingpong.Predictor().bounce_map()
    assert default.learned_from == 0 and abs(default.restitution - 0.9736) < 1e-12
    real = pingpong.Predictor(model="real-flights-125hz").bounce_map()
    assert abs(real.restitution - 0.8752) < 1e-12 and real.alpha_max > default.alpha_max
    with pytest.raises(ValueError, match="model"):
        pingpong.Predictor(model="mujoco")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="learn_bounce"):
        pingpong.Predictor(learn_bounce=1)  # type: ignore[arg-type]
    # Learning on: flights on the model's own table teach a map near the model's, kept
    # across reset() and forgotten by reset_bounce_map().
    p = pingpong.Predictor(learn_bounce=True)
    tr = truth()
    for seed in range(3):
        p.feed(frames(tr, 0.7, 0.002, seed=seed))
        p.reset()
    m = p.bounce_map()
    assert m.learned_from == 3
    assert abs(m.restitution - default.restitution) < 0.03
    p.reset_bounce_map()
    assert p.bounce_map() == default


def test_the_learned_spin_prior_and_the_adapted_noise() -> None:
    with pytest.raises(TypeError, match="learn_spin_prior"):
        pingpong.Predictor(learn_spin_prior="yes")  # type: ignore[arg-type]
    off = pingpong.Predictor(learn_spin_prior=False)
    on = pingpong.Predictor()
    tr = truth()
    for seed in range(6):
        for p in (off, on):
            p.feed(frames(tr, 0.7, 0.002, seed=seed))
            p.reset()
    assert off.spin_prior().learned_from == 0 and off.spin_prior().mean_rad_s is None
    sp = on.spin_prior()
    assert sp.learned_from == 6 and sp.mean_rad_s is not None and sp.sigma_rad_s is not None
    assert sp.mean_rad_s.shape == (3,) and np.all(np.isfinite(sp.mean_rad_s))
    assert np.all((sp.sigma_rad_s >= 5.0) & (sp.sigma_rad_s <= 300.0))
    on.reset_spin_prior()
    assert on.spin_prior().learned_from == 0
    # The noise adapts to the 2 mm frames, is kept across reset() and forgotten on request.
    sigma = on.noise_sigma_m()
    assert sigma.shape == (3,) and np.all((sigma > 0.0005) & (sigma < 0.01))
    on.reset_noise()
    assert np.allclose(on.noise_sigma_m(), 0.002)


def test_estimator_keys_of_the_run_configuration() -> None:
    # Any [estimator] key; the same frames give the same estimate as the keyword form.
    tr = truth()
    fr = frames(tr, 0.3, 0.002)
    a = pingpong.Predictor(meas_sigma_m=0.003)
    b = pingpong.Predictor(estimator={"meas_sigma_m": 0.003})
    for p in (a, b):
        p.feed(fr)
    ea, eb = a.estimate(), b.estimate()
    assert ea is not None and eb is not None
    assert np.array_equal(ea.position, eb.position) and np.array_equal(ea.velocity, eb.velocity)
    # A key changes the filter: a hard gate rejects the 6-sigma frame the soft gate uses.
    out = {}
    for soft in (True, False):
        p = pingpong.Predictor(estimator={"soft_gate": soft})
        bad = fr.copy()
        bad[20, 3] += 0.012
        out[soft] = [p.update(float(r[0]), (float(r[1]), float(r[2]), float(r[3]))) for r in bad][20]
    assert out == {True: "accepted", False: "rejected"}
    with pytest.raises(ValueError, match="estimator.gate_chi2"):
        pingpong.Predictor(estimator={"gate_chi2": -1.0})
    with pytest.raises(ValueError, match="no_such_key"):
        pingpong.Predictor(estimator={"no_such_key": 1.0})
    with pytest.raises(ValueError, match="both"):
        pingpong.Predictor(gate_chi2=20.0, estimator={"gate_chi2": 20.0})
    with pytest.raises(TypeError, match="mapping"):
        pingpong.Predictor(estimator=[("gate_chi2", 20.0)])  # type: ignore[arg-type]

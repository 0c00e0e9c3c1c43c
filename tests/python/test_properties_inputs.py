"""Hypothesis sweep of bad input over every public function and method of ``pingpong``.

Each case is a good call (known to succeed) and, per argument, the kind of value it takes.
For every argument, hypothesis replaces the good value with a bad one of many sorts (NaN,
±inf, wrong shapes, complex/object/string/bool dtypes, empty arrays, ragged lists, wrong
types, integers too large for a float, out-of-range values) and the call must raise the
documented ``ValueError`` or ``TypeError`` (pingpong's own errors are subclasses): never
another exception, never a crash, never a result. Good-input properties are in
``test_properties_values.py``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pingpong
from pingpong import config, data, sim
from pingpong.plan import StrikeTrajectory, YangPlan
from pingpong.pulse import axis_index

EXAMPLES = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

NONFINITE = (math.nan, math.inf, -math.inf)
HOME_STATE = np.array([[0.0, 0, 0], [0.3, 0, 0], [0.3, 0, 0], [0, 0, 0], [0, 0, 0]])


# --------------------------------------------------------------------------- argument kinds


@dataclass(frozen=True)
class Arr:
    """An array argument of ``shape`` (None: any length >= 1); ``also``: other accepted shapes."""

    shape: tuple[int | None, ...]
    also: tuple[tuple[int | None, ...], ...] = ()
    optional: bool = False  # None is accepted

    def accepts(self, shape: tuple[int, ...]) -> bool:
        def fits(want: tuple[int | None, ...]) -> bool:
            return len(shape) == len(want) and all(w is None or w == g for g, w in zip(shape, want))

        return any(fits(w) for w in (self.shape, *self.also))


@dataclass(frozen=True)
class Num:
    """A real scalar; ``bad``: values out of its range (besides NaN/inf, always bad)."""

    bad: tuple[float, ...] = ()
    optional: bool = False


@dataclass(frozen=True)
class Int:
    """An integer scalar; ``bad``: out-of-range integers."""

    bad: tuple[int, ...] = ()
    optional: bool = False


@dataclass(frozen=True)
class Choice:
    """A string out of a set."""

    optional: bool = False


@dataclass(frozen=True)
class Flag:
    """A bool (only for the functions that check it strictly)."""


@dataclass(frozen=True)
class Fn:
    """A callable or None."""


Kind = Arr | Num | Int | Choice | Flag | Fn


class _Opaque:
    def __repr__(self) -> str:
        return "<opaque>"


WRONG_TYPES: tuple[Any, ...] = (None, "1.0", b"1", {"a": 1}, _Opaque(), 1j, {1.0}, print)


def _good_like(shape: tuple[int | None, ...]) -> tuple[int, ...]:
    return tuple(3 if s is None else s for s in shape)


@st.composite
def bad_array(draw: st.DrawFn, kind: Arr) -> Any:
    good_shape = _good_like(kind.shape)
    sort = draw(st.sampled_from(["nonfinite", "shape", "dtype", "empty", "type", "ragged", "scalar", "huge"]))
    if sort == "nonfinite":
        a = np.zeros(good_shape)
        idx = tuple(draw(st.integers(0, n - 1)) for n in good_shape)
        a[idx] = draw(st.sampled_from(NONFINITE))
        return a if draw(st.booleans()) else a.tolist()
    if sort == "shape":
        shape = draw(
            st.lists(st.integers(1, 6), min_size=0, max_size=3).map(tuple).filter(lambda s: not kind.accepts(s))
        )
        return np.zeros(shape)
    if sort == "dtype":
        dt = draw(st.sampled_from(["complex", "object", "str", "bool", "datetime64[s]", "timedelta64[s]"]))
        z = np.zeros(good_shape)
        if dt == "complex":
            return z + 1j
        if dt == "object":
            return z.astype(object)
        if dt == "str":
            return np.full(good_shape, "0.5")
        if dt == "bool":
            return np.zeros(good_shape, dtype=bool)
        return np.zeros(good_shape, dtype=dt)
    if sort == "empty":
        shape = list(good_shape)
        shape[draw(st.integers(0, len(shape) - 1))] = 0
        return np.zeros(shape) if draw(st.booleans()) else np.zeros(shape).tolist()
    if sort == "type":
        return draw(st.sampled_from([v for v in WRONG_TYPES if not (v is None and kind.optional)]))
    if sort == "ragged":
        return [[1.0, 2.0], [3.0]] if len(good_shape) != 1 else [1.0, [2.0, 3.0], 4.0]
    if sort == "huge":  # a Python int beyond every float: an object array
        z: list[Any] = np.zeros(good_shape).tolist()
        cur = z
        while isinstance(cur[0], list):
            cur = cur[0]
        cur[0] = 10**400
        return z
    if kind.accepts(()):  # a scalar is fine here: a scalar of the wrong type instead
        return draw(st.sampled_from(["1.5", 1j, _Opaque()]))
    return 1.5  # a scalar where an array goes


@st.composite
def bad_number(draw: st.DrawFn, kind: Num) -> Any:
    options: list[Any] = [*NONFINITE, *kind.bad, 10**400, -(10**400), True, [1.0], np.array([1.0, 2.0]), np.complex128(1.0)]
    options += [v for v in WRONG_TYPES if not (v is None and kind.optional)]
    return draw(st.sampled_from(options))


@st.composite
def bad_int(draw: st.DrawFn, kind: Int) -> Any:
    options: list[Any] = [*kind.bad, 1.0, 2.5, math.nan, math.inf, True, "3", [1], np.float64(1.0), 2**64, -(2**64), 10**400]
    options += [v for v in WRONG_TYPES if not (v is None and kind.optional)]
    return draw(st.sampled_from(options))


def bad_value(kind: Kind) -> st.SearchStrategy[Any]:
    if isinstance(kind, Arr):
        return bad_array(kind)
    if isinstance(kind, Num):
        return bad_number(kind)
    if isinstance(kind, Int):
        return bad_int(kind)
    if isinstance(kind, Choice):
        wrong = [v for v in WRONG_TYPES if not (v is None and kind.optional)]
        return st.sampled_from(["", "bogus", "FUZZY", " fuzzy", "x" * 300, 1, 1.5, *wrong])
    if isinstance(kind, Fn):
        return st.sampled_from(["print", 1.5, [print], _Opaque(), True])
    return st.sampled_from([None, "yes", 1.5, [True], _Opaque()])


# --------------------------------------------------------------------------------- the cases


def _traj() -> StrikeTrajectory:
    return pingpong.plan_strike(HOME_STATE, [0.1, 0.5, 0.25, 0, 0], [0.0, 2.0, 0.3], 0.4)


def _yang() -> YangPlan:
    return pingpong.yang_plan([0.073, 0.653], 0.411, [0.087, -2.660, 1.692], acc=60.0)


def _predictor() -> pingpong.Predictor:
    p = pingpong.Predictor()
    path = pingpong.simulate_ball([0.0, 1.2, 0.4], [0.0, -4.5, 1.5], [0.0, 0.0, 0.0], duration_s=0.3)
    p.feed(np.c_[path[::10, 0], path[::10, 1:4]][:20])
    return p


STATES = np.array([[0.03, 1.2, 0.15, -0.2, -5.5, 1.6, 0.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Case:
    name: str
    call: Callable[..., Any]
    good: dict[str, Any]
    kinds: dict[str, Kind]
    skip: frozenset[str] = field(default_factory=frozenset)


def _method(make: Callable[[], Any], name: str) -> Callable[..., Any]:
    def call(**kw: Any) -> Any:
        return getattr(make(), name)(**kw)

    return call


def _ctor_then(cls: Callable[..., Any]) -> Callable[..., Any]:
    return lambda **kw: cls(**kw)


def _with_options(f: Callable[..., Any]) -> Callable[..., Any]:
    """A strike function called with the ball's keys as arguments, the others as its
    ``StrikeOptions``."""

    def call(**kw: Any) -> Any:
        ball = {k: kw.pop(k) for k in ("position", "velocity", "spin", "strategy") if k in kw}
        return f(**ball, options=pingpong.StrikeOptions(**kw))

    return call


V3 = Arr((3,))
CASES: list[Case] = [
    Case(
        "simulate_ball",
        pingpong.simulate_ball,
        dict(position=[0.0, 1.2, 0.4], velocity=[0.0, -4.5, 1.5], spin=[0.0, 0.0, 0.0], duration_s=0.2, dt_s=0.001),
        dict(position=V3, velocity=V3, spin=V3, duration_s=Num((0.0, -1.0)), dt_s=Num((0.0, -0.001, 0.5))),
    ),
    Case(
        "Predictor",
        _ctor_then(pingpong.Predictor),
        dict(meas_sigma_m=0.002, gate_chi2=16.27, time_jitter_sigma_s=0.0003),
        # None: the configuration's default (Predictor's keywords are optional).
        dict(meas_sigma_m=Num((0.0, -1.0), optional=True), gate_chi2=Num((0.0, -1.0), optional=True), time_jitter_sigma_s=Num((-1.0,), optional=True)),
    ),
    Case(
        "Predictor.update",
        _method(_predictor, "update"),
        dict(t_s=1.0, position=[0.0, 0.5, 0.3]),
        dict(t_s=Num((-1.0,)), position=V3),
    ),
    Case("Predictor.feed", _method(pingpong.Predictor, "feed"), dict(frames=[[0.0, 0.0, 1.0, 0.3]]), dict(frames=Arr((None, 4)))),
    Case(
        "Predictor.predict_crossing",
        _method(_predictor, "predict_crossing"),
        dict(axis="z", value_m=0.25, direction="rising"),
        dict(axis=Choice(), value_m=Num(), direction=Choice()),
    ),
    Case(
        "yang_plan",
        pingpong.yang_plan,
        dict(strike_xy=[0.073, 0.653], t_hit_s=0.411, ball_velocity=[0.087, -2.660, 1.692], acc=60.0),
        dict(strike_xy=Arr((2,)), t_hit_s=Num((0.0, -1.0, 1e4)), ball_velocity=V3, acc=Num()),
    ),
    Case("YangPlan.sample", _method(_yang, "sample"), dict(t=[0.1, 0.2]), dict(t=Arr((None,), also=((),)))),
    Case("YangPlan.sample_length", _method(_yang, "sample_length"), dict(s=[0.1]), dict(s=Arr((None,), also=((),)))),
    Case("YangPlan.sample_path", _method(_yang, "sample_path"), dict(n=10), dict(n=Int((0, 1, -5, 10**8)))),
    Case(
        "plan_strike",
        pingpong.plan_strike,
        dict(current_state=HOME_STATE, strike_pose=[0.1, 0.5, 0.25, 0, 0], paddle_velocity=[0.0, 2.0, 0.3], t_hit_s=0.4, follow_through_s=0.02),
        dict(
            current_state=Arr((5, 3), also=((5, 2),)),
            strike_pose=Arr((5,)),
            paddle_velocity=Arr((3,), also=((5,),)),
            t_hit_s=Num((0.0, -1.0, 61.0)),
            follow_through_s=Num((-0.1,)),
        ),
    ),
    Case("plan_strike limits", pingpong.plan_strike, dict(current_state=HOME_STATE, strike_pose=[0.1, 0.5, 0.25, 0, 0], paddle_velocity=[0.0, 2.0, 0.3], t_hit_s=0.4, limits=pingpong.default_limits()), dict(limits=Arr((5, 4), also=((5, 5),), optional=True))),  # (5, 5): with jerk_max
    Case("StrikeTrajectory.sample", _method(_traj, "sample"), dict(t=0.2), dict(t=Num())),
    Case("StrikeTrajectory.sample_many", _method(_traj, "sample_many"), dict(ts=[0.0, 0.2]), dict(ts=Arr((None,)))),
    Case("StrikeTrajectory.pieces", _method(_traj, "pieces"), dict(axis=1), dict(axis=Int((-1, 5)))),
    Case(
        "fuzzy_decide",
        pingpong.fuzzy_decide,
        dict(criteria=[[1.0, 2.0, 3.0], [3.0, 1.0, 2.0]], weights=[1.0, 2.0]),
        dict(criteria=Arr((2, None)), weights=Arr((2,))),
    ),
    Case(
        "outgoing_velocity",
        pingpong.outgoing_velocity,
        dict(hit_point=[0.0, -1.2, 0.3], land_point=[0.0, 0.9], land_speed_xy=5.0, method="exact", drag=0.13, gravity=9.81, ball_radius=0.02),
        dict(
            hit_point=V3,
            land_point=Arr((2,), also=((3,),)),
            land_speed_xy=Num((0.0, -1.0)),
            method=Choice(),
            drag=Num((-0.1,)),
            gravity=Num((0.0, -9.81)),
            ball_radius=Num((-0.01,)),
        ),
    ),
    Case(
        "racket_for",
        pingpong.racket_for,
        dict(v_in=[0.0, -4.0, -1.0], v_out=[0.0, 4.0, 1.5], restitution=0.78, grip=0.0, motion="normal", check_limits=False),
        dict(v_in=V3, v_out=V3, restitution=Num((0.0, -0.5, 1.5)), grip=Num((-0.1, 1.0)), motion=Choice(), check_limits=Flag()),
    ),
    Case(
        "select_strike",
        _with_options(pingpong.select_strike),
        dict(position=[0.1, 1.3, 0.3], velocity=[-0.2, -4.0, 2.0], spin=[-30.0, 4.0, 8.0], strategy="fixed-height", t_now=0.0, z_m=0.22, land_point=[0.0, 0.9], land_speed_xy=5.0, stage2_points=5, candidate_count=12),
        dict(
            position=V3,
            velocity=V3,
            spin=V3,
            strategy=Choice(),
            t_now=Num(),
            z_m=Num((0.0, 0.01)),
            land_point=Arr((2,)),
            land_speed_xy=Num((0.0, -2.0)),
            stage2_points=Int((0, 17)),
            candidate_count=Int((0, 17)),
        ),
    ),
    Case(
        "evaluate_strike",
        _with_options(pingpong.evaluate_strike),
        dict(position=[0.1, 1.3, 0.3], velocity=[-0.2, -4.0, 2.0], spin=[-30.0, 4.0, 8.0], strategy="fuzzy", restitution=0.78, reading="mirror", penalty="exp-1", outgoing="exact", reach="bound", bounce="auto", candidate_first_m=0.07, candidate_spacing_m=0.07, pose=[0.0, 0.3, 0.3, 0.0, 0.0], limits=pingpong.default_limits(), y_m=0.2),
        dict(
            restitution=Num((0.0, 1.5)),
            reading=Choice(),
            penalty=Choice(),
            outgoing=Choice(),
            reach=Choice(),
            bounce=Choice(),
            candidate_first_m=Num((-0.1,)),
            candidate_spacing_m=Num((0.0, -0.1)),
            pose=Arr((5,), optional=True),
            limits=Arr((5, 4), optional=True),
            y_m=Num(),
        ),
    ),
    Case(
        "StepGenerator",
        _ctor_then(pingpong.StepGenerator),
        dict(steps_per_unit=80_000.0, tick_hz=1_000_000, pulse_ticks=2, min_interval_ticks=4, dir_setup_ticks=2, max_step_rate_hz=200_000, invert=False),
        dict(
            steps_per_unit=Num((0.0, -1.0)),
            tick_hz=Int((0, -1, 2**32)),
            pulse_ticks=Int((0, -1, 2**32)),
            min_interval_ticks=Int((-1, 2**32)),
            dir_setup_ticks=Int((-1, 2**32)),
            max_step_rate_hz=Int((0, -1, 2**32)),
            invert=Flag(),
        ),
    ),
    Case(
        "StepGenerator.step_times",
        lambda **kw: pingpong.StepGenerator(80_000.0).step_times(**kw),
        dict(trajectory="TRAJ", axis="Z"),
        dict(axis=Int((-1, 5))),
    ),
    Case("axis_index", axis_index, dict(axis="X"), dict(axis=Int((-1, 5)))),
    Case(
        "Controller",
        _ctor_then(pingpong.Controller),
        dict(strategy="fixed-height", height_m=0.22, plane_y_m=0.2),
        dict(strategy=Choice(), height_m=Num((0.0, 5.0)), plane_y_m=Num((-5.0, 10.0))),
    ),
    Case("Controller.tick", _method(pingpong.Controller, "tick"), dict(now_us=1000, estop=False), dict(now_us=Int((-1, 2**64)))),
    Case("Controller.reset", _method(pingpong.Controller, "reset"), dict(now_us=1000), dict(now_us=Int((-1, 2**64)))),
    Case(
        "run_trials",
        sim.run_trials,
        dict(states=STATES, strategy="fuzzy", seed=0, noise_mm=2.0, drop=0.01, outliers=0.005, height_m=0.22, plane_y_m=0.2, threads=1),
        dict(
            states=Arr((None, 9)),
            strategy=Choice(optional=True),
            seed=Int((-1, 2**64), optional=True),
            noise_mm=Num((-1.0, 501.0), optional=True),
            drop=Num((-0.1, 1.5), optional=True),
            outliers=Num((-0.1, 1.5), optional=True),
            height_m=Num((0.0, 1.5), optional=True),
            plane_y_m=Num((-1.5, 3.5), optional=True),
            threads=Int((0, 257), optional=True),
        ),
    ),
    Case(
        "run_trials chunks",
        sim.run_trials,
        dict(states=STATES, threads=1, chunk_size=1, progress=lambda n: None),
        dict(chunk_size=Int((0, -1), optional=True), progress=Fn()),
    ),
    Case(
        "trace_trial",
        sim.trace_trial,
        dict(state=STATES[0], strategy="fixed-height", seed=0, index=0, noise_mm=2.0, drop=0.01, outliers=0.005, height_m=0.22, plane_y_m=0.2),
        dict(
            state=Arr((9,)),
            strategy=Choice(optional=True),
            seed=Int((-1, 2**64), optional=True),
            index=Int((-1, 2**64)),
            noise_mm=Num((-1.0, 501.0), optional=True),
            drop=Num((-0.1, 1.5), optional=True),
            outliers=Num((-0.1, 1.5), optional=True),
            height_m=Num((0.0, 1.5), optional=True),
            plane_y_m=Num((-1.5, 3.5), optional=True),
        ),
    ),
    Case("wilson_interval", sim.wilson_interval, dict(successes=3, trials=10, z=1.96), dict(successes=Int((-1, 11)), trials=Int((-1,)), z=Num((0.0, -1.0)))),
]

def _resolve(kw: dict[str, Any]) -> dict[str, Any]:
    """The good arguments, with the trajectory placeholder built (lazily: cheap collection)."""
    return {k: (_traj() if isinstance(v, str) and v == "TRAJ" else v) for k, v in kw.items()}


PAIRS = [(c, arg) for c in CASES for arg in c.kinds]


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_the_good_calls_succeed(case: Case) -> None:
    case.call(**_resolve(case.good))


@pytest.mark.parametrize(("case", "arg"), PAIRS, ids=[f"{c.name}-{a}" for c, a in PAIRS])
@EXAMPLES
@given(data=st.data())
def test_bad_input_raises_value_or_type_error(case: Case, arg: str, data: st.DataObject) -> None:
    bad = data.draw(bad_value(case.kinds[arg]), label=arg)
    kw = _resolve(case.good)
    kw[arg] = bad
    with pytest.raises((ValueError, TypeError)):
        out = case.call(**kw)
        print(f"{case.name}({arg}={bad!r}) returned {out!r}")


# ------------------------------------------------------------- the other public functions


def test_trajectory_methods_refuse_other_objects() -> None:
    g = pingpong.StepGenerator(80_000.0)
    for bad in (None, "traj", _yang(), np.zeros((5, 3)), _Opaque()):
        with pytest.raises(TypeError):
            g.step_times(bad, "Z")  # type: ignore[arg-type]


@EXAMPLES
@given(
    frame=st.one_of(
        st.tuples(st.integers(0, 1000), st.lists(st.sampled_from([*NONFINITE, 1.0]), min_size=3, max_size=3)).filter(
            lambda f: not all(math.isfinite(x) for x in f[1])
        ),
        st.tuples(st.integers(0, 1000), st.lists(st.floats(-1, 1), min_size=0, max_size=5).filter(lambda v: len(v) != 3)),
        st.tuples(st.integers(1001, 2**40), st.just([0.0, 0.5, 0.3])),  # captured after now
        st.tuples(st.sampled_from([-1, 1.5, "1", None, 2**64]), st.just([0.0, 0.5, 0.3])),
        st.sampled_from([(), (1,), (1, 2, 3), "frame", 5, {"t": 1}]),
    )
)
def test_controller_tick_rejects_bad_frames(frame: Any) -> None:
    c = pingpong.Controller()
    with pytest.raises((ValueError, TypeError)):
        c.tick(1000, frame)


@EXAMPLES
@given(st.one_of(st.text(max_size=200), st.binary(max_size=50).map(lambda b: b.decode("latin-1"))))
def test_config_loads_random_text_is_a_config_or_a_value_error(text: str) -> None:
    try:
        c = config.loads(text)
    except ValueError as e:
        assert str(e)
    else:
        assert isinstance(c, config.Config)


#: Every key of every section (the Rust parser's), cameras aside.
KEYS = {section: tuple(k for k in keys if k != "cameras") for section, keys in config.Config().as_dict().items()}
BAD_CONFIG_VALUES: tuple[Any, ...] = (math.nan, math.inf, -math.inf, -1, -1.5, 1e9, "x", True, [1], {"a": 1}, None, 2**64, 0.5, 0)


@EXAMPLES
@given(
    section=st.sampled_from(sorted(KEYS)),
    data=st.data(),
    value=st.sampled_from(BAD_CONFIG_VALUES),
)
def test_config_bad_values_name_the_key(section: str, data: st.DataObject, value: Any) -> None:
    key = data.draw(st.sampled_from(KEYS[section]))
    raw = {section: {key: value}}
    try:
        c = config.from_dict(raw)
    except ValueError as e:
        assert f"{section}.{key}" in str(e), str(e)
        return
    # Only values of the key's type and in range are accepted, and then read back as given.
    got = c.as_dict()[section][key]
    default = config.Config().as_dict()[section][key]
    if isinstance(default, bool):
        assert isinstance(value, bool) and got is value
    else:
        assert not isinstance(value, bool) and isinstance(value, (int, float)) and got == value
        assert isinstance(default, (int, float)), (section, key)


@EXAMPLES
@given(
    typo=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=12),
    section=st.sampled_from(sorted(KEYS)),
)
def test_config_unknown_keys_are_refused(typo: str, section: str) -> None:
    assume(typo not in KEYS[section])
    with pytest.raises(ValueError, match=f"unknown key {section}.{typo}"):
        config.loads(f"[{section}]\n{typo} = 1\n")
    if typo not in KEYS:
        with pytest.raises(ValueError, match=f"unknown section {typo}"):
            config.loads(f"[{typo}]\n")


@EXAMPLES
@given(
    raw=st.recursive(
        st.one_of(st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(), st.text(max_size=5)),
        lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
        max_leaves=8,
    )
)
def test_config_from_dict_of_anything_is_a_config_or_a_value_error(raw: Any) -> None:
    try:
        c = config.from_dict(raw)
    except ValueError:
        return
    assert isinstance(c, config.Config)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    doc=st.one_of(
        st.just("not json"),
        st.just("[]"),
        st.just("{}"),
        st.recursive(
            st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=4)),
            lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.sampled_from(["id", "pos_x", "vel_y", "x"]), inner, max_size=3),
            max_leaves=6,
        ).map(lambda x: json.dumps([x])),
        st.sampled_from(['[{"id": Infinity}]', '[{"id": 1e400}]', '[{"id": NaN}]']),
        st.lists(st.sampled_from([math.nan, math.inf, 1e400, 1.0, 10**400]), min_size=1, max_size=2).map(
            lambda v: json.dumps([{"id": 1, **{k: v[i % len(v)] for i, k in enumerate(data._KEYS)}}])
        ),
    )
)
def test_load_states_of_bad_files_raises_value_error(tmp_path: Path, doc: str) -> None:
    p = tmp_path / "states.json"
    p.write_text(doc)
    try:
        ids, states = data.load_states(p)
    except ValueError as e:
        assert str(p) in str(e) or isinstance(e, json.JSONDecodeError)
        return
    assert states.shape == (len(ids), 9) and np.all(np.isfinite(states))


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [("pos_x", "0.1", "invalid type"), ("pos_y", True, "invalid type"), ("id", 1.9, "invalid type"), ("id", -1, "invalid value"), ("pos_x", 1e300, "outside the arena")],
)
def test_load_states_is_the_strict_loader(tmp_path: Path, field: str, value: Any, needle: str) -> None:
    """Issue 15: strings, booleans and fractional ids are refused, as by pingpong-sim."""
    state: dict[str, Any] = {"id": 1, **{k: 0.0 for k in data._KEYS}}
    state.update({"pos_y": 1.0, "pos_z": 0.3, "vel_y": -5.0})
    state[field] = value
    p = tmp_path / "states.json"
    p.write_text(json.dumps([state]))
    with pytest.raises(ValueError, match=needle):
        data.load_states(p)


def test_default_states_path_errors_are_file_not_found(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError):
        data.default_states_path()
    with pytest.raises(FileNotFoundError):
        data.default_states_path("no-such-file.json")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    strike=st.lists(st.one_of(st.sampled_from(["nan", "inf", "-inf", "x", "", "1e400", "0.1", "0.5", "0.25"]), st.floats().map(repr)), min_size=3, max_size=3),
    t_hit=st.one_of(st.sampled_from(["0", "-1", "nan", "inf", "x", "0.4", "1e-300"]), st.floats().map(repr)),
)
def test_the_cli_plan_exits_cleanly_on_any_numbers(strike: list[str], t_hit: str, capsys: pytest.CaptureFixture[str]) -> None:
    from pingpong.__main__ import main

    try:
        code = main(["plan", "--strike", *strike, "--t-hit", t_hit])
    except SystemExit as e:  # argparse: a usage error
        code = int(e.code or 0)
        assert code == 2
    out = capsys.readouterr()
    assert code in (0, 1, 2) and "Traceback" not in out.err
    if code == 0:
        assert "t_hit" in out.out and "nan" not in out.out


# ------------------------------------------------------------------------------ the plots

PLOT_BAD: tuple[Any, ...] = (None, "x", 1.5, [1, 2], {"a": 1}, _Opaque(), np.zeros((2, 3)))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    which=st.sampled_from(["strike_plan", "paddle_path", "candidates", "return_rate", "landing", "landing_target"]),
    bad=st.sampled_from(PLOT_BAD),
)
def test_plots_refuse_bad_input_before_drawing(tmp_path: Path, which: str, bad: Any) -> None:
    from pingpong import plot

    assume(not (which == "landing_target" and isinstance(bad, list)))  # [1, 2] is a target
    out = tmp_path / "f.png"
    out.unlink(missing_ok=True)
    calls: dict[str, Callable[[], Any]] = {
        "strike_plan": lambda: plot.strike_plan_figure(bad, out),
        "paddle_path": lambda: plot.paddle_path_figure(bad, out),
        "candidates": lambda: plot.strike_candidates_figure({"fuzzy": bad}, out),
        "return_rate": lambda: plot.return_rate_figure([bad], out),
        "landing": lambda: plot.landing_points_figure({"fuzzy": bad}, (0.0, 0.9), out),
        "landing_target": lambda: plot.landing_points_figure({"fuzzy": np.zeros((1, 2))}, bad, out),
    }
    with pytest.raises((ValueError, TypeError)):
        calls[which]()
    assert not out.exists()

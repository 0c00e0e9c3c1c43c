//! The closed-loop simulator's trials (`pingpong.sim.run_trials`): one trial per real
//! incoming ball, the robot's controller and drivers against the world, judged by the referee
//! (`crates/sim/src/trial.rs`, `docs/simulator.md`, "Trials").

use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyReadonlyArray2, ndarray::Array2};
use pingpong_core::ball::BallState;
use pingpong_core::math::Vec3;
use pingpong_core::strike::{MarginParams, Strategy};
use pingpong_sim::RunConfig;
use pingpong_sim::states::{RealState, check_state};
use pingpong_sim::trial::{Incoming, Summary, TrialRecord, TrialSetup, run_trials_from};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;

/// Largest number of trials per call.
const MAX_TRIALS: usize = 1_000_000;

/// The strike strategy named `name` with its parameter.
pub(crate) fn strategy_of(name: &str, height_m: f64, plane_y_m: f64) -> PyResult<Strategy<f64>> {
    match name {
        "fuzzy" => Ok(Strategy::default()),
        "margin" => Ok(Strategy::Margin(MarginParams::default())),
        "fixed-height" => {
            if !(height_m.is_finite() && (0.05..=1.0).contains(&height_m)) {
                return Err(value_error(format!(
                    "height_m must be in [0.05, 1] m, got {height_m}"
                )));
            }
            Ok(Strategy::FixedHeight { z_m: height_m })
        }
        "virtual-plane" => {
            if !(plane_y_m.is_finite() && (-1.0..=3.0).contains(&plane_y_m)) {
                return Err(value_error(format!(
                    "plane_y_m must be in [-1, 3] m, got {plane_y_m}"
                )));
            }
            Ok(Strategy::VirtualPlane { y_m: plane_y_m })
        }
        other => Err(value_error(format!(
            "strategy must be 'fuzzy', 'margin', 'fixed-height' or 'virtual-plane', got {other:?}"
        ))),
    }
}

/// The rows of `states` as real incoming balls (the same checks as the state loader).
fn incoming_of(states: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Incoming>> {
    let a = states.as_array();
    let (n, cols) = a.dim();
    if cols != 9 {
        return Err(value_error(format!(
            "states must have shape (n, 9), got ({n}, {cols})"
        )));
    }
    if n == 0 {
        return Err(value_error("states is empty"));
    }
    if n > MAX_TRIALS {
        return Err(value_error(format!(
            "at most {MAX_TRIALS} states per call, got {n}"
        )));
    }
    let mut out = Vec::with_capacity(n);
    for (i, r) in a.outer_iter().enumerate() {
        let row: [f64; 9] = core::array::from_fn(|k| r[k]);
        out.push(incoming_row(&row, i as u64, &format!("states[{i}]"))?);
    }
    Ok(out)
}

/// One state (position, velocity, spin; frame T) as a real incoming ball with the data-set
/// id `id`; `name` prefixes the error messages.
pub(crate) fn incoming_row(r: &[f64; 9], id: u64, name: &str) -> PyResult<Incoming> {
    let bad = |why: &str| value_error(format!("{name}: {why}"));
    if r.iter().any(|x| !x.is_finite()) {
        return Err(bad("contains NaN or infinite values"));
    }
    let state = BallState::new(
        Vec3::new(r[0], r[1], r[2]),
        Vec3::new(r[3], r[4], r[5]),
        Vec3::new(r[6], r[7], r[8]),
    );
    check_state(&state).map_err(bad)?;
    Ok(Incoming::Real(RealState { id, state }))
}

/// The trials' setup of a run configuration (TOML text, parsed and validated by
/// `RunConfig::from_toml`, `docs/config.md`): its world, its controller with the strategy of
/// `[strategy]`, and the run's seed `[sim] seed`.
pub(crate) fn setup_of(config: &str) -> PyResult<(TrialSetup, u64)> {
    let c = RunConfig::from_toml(config).map_err(|e| value_error(format!("config: {e}")))?;
    let setup = TrialSetup::new(c.sim_config(), c.controller_config())
        .map_err(|e| value_error(e.to_string()))?;
    Ok((setup, c.sim.seed))
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("strategy", &s.strategy)?;
    d.set_item("seed", s.seed)?;
    d.set_item("trials", s.trials)?;
    d.set_item("errors", s.errors)?;
    d.set_item("in_play", s.in_play)?;
    d.set_item("reachable", s.reachable)?;
    d.set_item("returned", s.returned)?;
    d.set_item("returned_reachable", s.returned_reachable)?;
    d.set_item("returned_unreachable", s.returned_unreachable)?;
    d.set_item("return_rate", s.return_rate)?;
    d.set_item("return_rate_in_play", s.return_rate_in_play)?;
    d.set_item("return_rate_reachable", s.return_rate_reachable)?;
    d.set_item("median_landing_error_m", s.median_landing_error_m)?;
    d.set_item("p90_landing_error_m", s.p90_landing_error_m)?;
    d.set_item("median_strike_error_m", s.median_strike_error_m)?;
    d.set_item("median_strike_time_error_ms", s.median_strike_time_error_ms)?;
    d.set_item("misses", &s.misses)?;
    d.set_item("misses_reachable", &s.misses_reachable)?;
    d.set_item("unreachable_reasons", &s.unreachable_reasons)?;
    d.set_item("limit_violations", s.limit_violations)?;
    d.set_item("trials_with_violations", s.trials_with_violations)?;
    d.set_item("stall_steps", s.stall_steps)?;
    d.set_item("min_travel_margin", s.min_travel_margin)?;
    d.set_item("max_speed_ratio", s.max_speed_ratio)?;
    d.set_item("sim_time_s", s.sim_time_s)?;
    d.set_item("trial_wall_time_s", s.trial_wall_time_s)?;
    d.set_item("realtime_factor_per_core", s.realtime_factor_per_core)?;
    d.set_item("wall_time_s", s.wall_time_s)?;
    d.set_item("realtime_factor", s.realtime_factor)?;
    d.set_item("threads", s.threads)?;
    Ok(d)
}

fn rows<const K: usize>(py: Python<'_>, v: Vec<[f64; K]>) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = v.len();
    let flat: Vec<f64> = v.into_iter().flatten().collect();
    let arr = Array2::from_shape_vec((n, K), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, arr))
}

/// Runs one closed-loop trial per row of `states` (position, velocity, spin; frame T; SI) in
/// the world and with the controller of the run configuration `config` (TOML text, every key
/// of `docs/config.md`: the strategy is `[strategy] name`, the run's seed `[sim] seed`), in
/// parallel (rayon, all cores unless `threads`), the GIL released. Row `i` is trial
/// `first_index + i` of the run (its seed `trial_seed(seed, first_index + i)`), so a run split
/// into consecutive slices gives the same trials as one call. With `chunk`, the trials run
/// `chunk` at a time (the results do not depend on it) and `progress(done)` is called with
/// the GIL held after each chunk; Ctrl-C is checked between chunks. Returns a dict: `summary`
/// (the sim's `Summary`), and per trial `landing_xy` (n, 2), `landing_error_m`, `returned`,
/// `reachable`, `in_play`, `strike_xyz` (n, 3: the controller's predicted strike point, frame
/// T), `hit_xyz` (n, 3: the actual contact), `strike_error_m` and `strike_time_error_s`
/// (actual − predicted hit time; NaN where none), `verdict` and `miss_reason` (None for a
/// legal return), `unreachable_reason` (the oracle's, None for a reachable ball) and `error`
/// (None, or why the trial could not run).
#[pyfunction]
#[pyo3(signature = (states, config = "", first_index = 0, threads = None, chunk = None, progress = None))]
pub fn run_trials<'py>(
    py: Python<'py>,
    states: PyReadonlyArray2<'py, f64>,
    config: &str,
    first_index: u64,
    threads: Option<usize>,
    chunk: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (setup, seed) = setup_of(config)?;
    if let Some(t) = threads
        && !(1..=256).contains(&t)
    {
        return Err(value_error(format!("threads must be in [1, 256], got {t}")));
    }
    if chunk == Some(0) {
        return Err(value_error("chunk must be >= 1"));
    }
    if let Some(p) = &progress
        && !p.is_callable()
    {
        return Err(PyTypeError::new_err("progress must be callable or None"));
    }
    let incoming = incoming_of(&states)?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = threads {
            b = b.num_threads(t);
        }
        b.build()
            .map_err(|e| value_error(format!("thread pool: {e}")))?
    };
    let t0 = Instant::now();
    let mut results = Vec::with_capacity(incoming.len());
    for (k, part) in incoming
        .chunks(chunk.unwrap_or(incoming.len()).max(1))
        .enumerate()
    {
        let first = first_index.saturating_add((k * chunk.unwrap_or(0)) as u64);
        let r = py.detach(|| pool.install(|| run_trials_from(&setup, seed, first, part, &|_| {})));
        results.extend(r);
        if let Some(p) = &progress {
            p.call1((results.len(),))?;
        }
        py.check_signals()?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let n = results.len();
    let mut records: Vec<TrialRecord> = Vec::with_capacity(n);
    let mut errors: Vec<Option<String>> = Vec::with_capacity(n);
    let nan2 = [f64::NAN; 2];
    let nan3 = [f64::NAN; 3];
    let (mut landing_xy, mut strike_xyz, mut hit_xyz) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut landing_err, mut strike_err, mut strike_dt) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut unreachable: Vec<Option<&'static str>> = Vec::with_capacity(n);
    let (mut returned, mut reachable, mut in_play) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut verdict: Vec<&'static str> = Vec::with_capacity(n);
    let mut miss: Vec<Option<&'static str>> = Vec::with_capacity(n);
    for r in results {
        match r {
            Ok(r) => {
                landing_xy.push(r.landing_xy.unwrap_or(nan2));
                landing_err.push(r.landing_error_m.unwrap_or(f64::NAN));
                strike_xyz.push(r.strike.map_or(nan3, |s| s.predicted_pos));
                hit_xyz.push(r.strike.and_then(|s| s.actual_pos).unwrap_or(nan3));
                strike_err.push(r.strike.and_then(|s| s.error_m).unwrap_or(f64::NAN));
                strike_dt.push(r.strike.and_then(|s| s.time_error_s).unwrap_or(f64::NAN));
                unreachable.push((!r.reachable).then_some(r.oracle.reason));
                returned.push(r.legal);
                reachable.push(r.reachable);
                in_play.push(r.in_play);
                verdict.push(r.verdict);
                miss.push((!r.legal).then_some(r.verdict));
                errors.push(None);
                records.push(r);
            }
            Err(e) => {
                landing_xy.push(nan2);
                landing_err.push(f64::NAN);
                strike_xyz.push(nan3);
                hit_xyz.push(nan3);
                strike_err.push(f64::NAN);
                strike_dt.push(f64::NAN);
                unreachable.push(None);
                returned.push(false);
                reachable.push(false);
                in_play.push(false);
                verdict.push("error");
                miss.push(Some("error"));
                errors.push(Some(e.to_string()));
            }
        }
    }
    let n_err = errors.iter().filter(|e| e.is_some()).count();
    let name = setup.controller.strategy.kind().name();
    let summary = pingpong_sim::trial::summarise(
        name,
        seed,
        &records,
        n_err,
        wall,
        pool.current_num_threads(),
    );
    let d = PyDict::new(py);
    d.set_item("summary", summary_dict(py, &summary)?)?;
    d.set_item("landing_xy", rows(py, landing_xy)?)?;
    d.set_item("landing_error_m", PyArray1::from_vec(py, landing_err))?;
    d.set_item("returned", PyArray1::from_vec(py, returned))?;
    d.set_item("reachable", PyArray1::from_vec(py, reachable))?;
    d.set_item("in_play", PyArray1::from_vec(py, in_play))?;
    d.set_item("strike_xyz", rows(py, strike_xyz)?)?;
    d.set_item("hit_xyz", rows(py, hit_xyz)?)?;
    d.set_item("strike_error_m", PyArray1::from_vec(py, strike_err))?;
    d.set_item("strike_time_error_s", PyArray1::from_vec(py, strike_dt))?;
    d.set_item("verdict", verdict)?;
    d.set_item("miss_reason", miss)?;
    d.set_item("unreachable_reason", unreachable)?;
    d.set_item("error", errors)?;
    Ok(d)
}

/// The ids (N,) and the states (N, 9) of a state file.
type IdsAndStates<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<f64>>);

/// Reads a DeepMind ball-state JSON file with the simulator's strict loader
/// (`pingpong_sim::states::load_states`): `(ids, states)` with int64 ids (N,) and float64
/// states (N, 9), position, velocity, spin in frame T. A string, a boolean or a fractional id
/// is refused, as is every state out of range (`check_state`).
#[pyfunction]
pub fn load_states<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<IdsAndStates<'py>> {
    let states = pingpong_sim::states::load_states(&path).map_err(|e| {
        let msg = format!("{}: {e}", path.display());
        match e {
            pingpong_sim::states::LoadError::Io(_) => pyo3::exceptions::PyOSError::new_err(msg),
            _ => value_error(msg),
        }
    })?;
    let ids: Vec<i64> = states
        .iter()
        .map(|s| {
            i64::try_from(s.id).map_err(|_| {
                value_error(format!("{}: state id {} above 2^63", path.display(), s.id))
            })
        })
        .collect::<PyResult<_>>()?;
    let mut flat = Vec::with_capacity(states.len() * 9);
    for s in &states {
        let (p, v, w) = (s.state.pos, s.state.vel, s.state.spin);
        flat.extend_from_slice(&[p.x, p.y, p.z, v.x, v.y, v.z, w.x, w.y, w.z]);
    }
    let arr =
        Array2::from_shape_vec((states.len(), 9), flat).map_err(|e| value_error(e.to_string()))?;
    Ok((
        PyArray1::from_vec(py, ids),
        PyArray2::from_owned_array(py, arr),
    ))
}

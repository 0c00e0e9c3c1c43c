//! Strike: Su's fuzzy decision (`fuzzy_decide`), the desired outgoing velocity
//! (`outgoing_velocity`), the racket inverse (`racket_for`) and the strike-point strategies
//! (`select_strike`).
//!
//! Errors: `ValueError` for bad input and for solvers that do not converge; the package's
//! `InfeasibleError` (a `ValueError` subclass, looked up at run time in `pingpong._core`, with
//! `reason` set) when the input is valid but no solution exists.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, ndarray::Array2};
use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::control::PoseReach;
use pingpong_core::math::{Vec2, Vec3};
use pingpong_core::robot::{AXES, AxisLimits, GantryLimits};
use pingpong_core::strike::{
    BounceSearch, CandidateOptions, EnergyReading, ExactOptions, FuzzyParams, LandingTarget,
    MarginParams, NetSpec, OutgoingMethod, PaddleLimits, PaddleMotion, PaperOptions, RacketParams,
    ReachCheck, RegionPenalty, Robot, SelectParams, ShotPhysics, ShotRequest, Strategy, Strike,
    StrikeError, StrikeEvaluation, StrikeSource, evaluate_strike,
    fuzzy_decide as core_fuzzy_decide, outgoing_velocity_exact, outgoing_velocity_paper,
    racket_for as core_racket_for,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{check_finite, named, value_error};

/// Largest criteria matrix accepted by `fuzzy_decide` (entries).
const MAX_CRITERIA: usize = 10_000_000;

/// `InfeasibleError(msg)` with `reason` set, or a `ValueError` if the type is not there.
fn infeasible(py: Python<'_>, reason: &'static str) -> PyErr {
    let msg = format!("infeasible: {reason}");
    let made = py
        .import("pingpong._core")
        .and_then(|m| m.getattr("InfeasibleError"))
        .and_then(|t| t.call1((msg.clone(),)));
    match made {
        Ok(exc) => {
            let _ = exc.setattr("reason", reason);
            let _ = exc.setattr("earliest_t_hit_s", py.None());
            PyErr::from_value(exc)
        }
        Err(_) => PyValueError::new_err(msg),
    }
}

/// A strike error as a Python exception.
fn strike_error(py: Python<'_>, e: StrikeError) -> PyErr {
    match e {
        StrikeError::Infeasible(reason) => infeasible(py, reason),
        other => value_error(other.to_string()),
    }
}

fn v3(a: [f64; 3]) -> Vec3<f64> {
    Vec3::new(a[0], a[1], a[2])
}

fn arr3(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

// ------------------------------------------------------------------------------ fuzzy

/// Su's fuzzy decision (eqs 1-7): `criteria` (n, m), n criteria (smaller is better) of m
/// candidates; `weights` (n,). Returns (index of the best candidate, distances d_j (m,)).
#[pyfunction]
pub fn fuzzy_decide<'py>(
    py: Python<'py>,
    criteria: PyReadonlyArray2<'py, f64>,
    weights: PyReadonlyArray1<'py, f64>,
) -> PyResult<(usize, Bound<'py, PyArray1<f64>>)> {
    let c = criteria.as_array();
    let (n, m) = c.dim();
    if n == 0 || m == 0 {
        return Err(value_error(format!(
            "criteria must have at least one criterion and one candidate, got shape ({n}, {m})"
        )));
    }
    if n.saturating_mul(m) > MAX_CRITERIA {
        return Err(value_error(format!(
            "criteria has {} entries, more than the limit of {MAX_CRITERIA}",
            n.saturating_mul(m)
        )));
    }
    let flat: Vec<f64> = c.iter().copied().collect();
    let w: Vec<f64> = weights.as_array().iter().copied().collect();
    if w.len() != n {
        return Err(value_error(format!(
            "weights must have one entry per criterion: {n}, got {}",
            w.len()
        )));
    }
    let mut d = vec![0.0; m];
    let best = core_fuzzy_decide(&flat, n, m, &w, &mut d).map_err(|e| strike_error(py, e))?;
    Ok((best, PyArray1::from_vec(py, d)))
}

// ------------------------------------------------------------------------------ outgoing

/// The desired outgoing velocity from `hit_point` to land at `land_point` (x, y; the
/// centre at z = ball radius) with the horizontal speed `land_speed_xy`, by the paper's
/// method (Su eqs 11-16) or the exact solver, on the paper's physics (quadratic drag and
/// gravity). With `net_y` the net is the plane y = net_y (top 0.1525 m): hit and landing
/// must be on opposite sides, and the exact solver checks the clearance.
#[pyfunction]
#[pyo3(signature = (hit_point, land_point, land_speed_xy, method, drag, gravity, ball_radius, net_y))]
#[allow(clippy::too_many_arguments)]
pub fn outgoing_velocity(
    py: Python<'_>,
    hit_point: [f64; 3],
    land_point: [f64; 2],
    land_speed_xy: f64,
    method: &str,
    drag: f64,
    gravity: f64,
    ball_radius: f64,
    net_y: Option<f64>,
) -> PyResult<([f64; 3], f64)> {
    for (x, name) in [
        (land_speed_xy, "land_speed_xy"),
        (drag, "drag"),
        (gravity, "gravity"),
        (ball_radius, "ball_radius"),
    ] {
        check_finite(x, name)?;
    }
    if let Some(y) = net_y {
        check_finite(y, "net_y")?;
        if (hit_point[1] - y) * (land_point[1] - y) >= 0.0 {
            return Err(value_error(format!(
                "hit point (y = {}) and landing point (y = {}) must be on opposite sides of the \
                 net (y = {y})",
                hit_point[1], land_point[1]
            )));
        }
    }
    let physics = ShotPhysics::paper(drag, gravity, ball_radius);
    let req = ShotRequest::new(
        v3(hit_point),
        Vec2::new(land_point[0], land_point[1]),
        land_speed_xy,
    );
    match method {
        "paper" => {
            let s = py
                .detach(|| outgoing_velocity_paper(&req, &physics, PaperOptions::default()))
                .map_err(|e| strike_error(py, e))?;
            Ok((arr3(&s.velocity), s.flight_time_s))
        }
        "exact" => {
            let net = net_y.map(|y| NetSpec {
                plane_y_m: y,
                ..NetSpec::table_frame()
            });
            let opts = ExactOptions::default().with_net(net);
            let s = py
                .detach(|| outgoing_velocity_exact(&req, &physics, opts))
                .map_err(|e| strike_error(py, e))?;
            Ok((arr3(&s.velocity), s.landing.flight_time_s))
        }
        other => Err(value_error(format!(
            "method must be \"paper\" or \"exact\", got {other:?}"
        ))),
    }
}

// ------------------------------------------------------------------------------ racket

fn motion_of(name: &str) -> PyResult<PaddleMotion> {
    named(
        "motion",
        name,
        &[
            ("normal", PaddleMotion::AlongNormal),
            ("y", PaddleMotion::AlongY),
        ],
    )
}

/// The paddle normal, paddle velocity, yaw S and pitch P (rad) that turn a ball arriving at
/// `v_in` into `v_out` (mirror law with restitution and grip; `check_limits`: the default
/// paddle limits, else none).
#[pyfunction]
#[pyo3(signature = (v_in, v_out, restitution, grip, motion, check_limits))]
pub fn racket_for(
    py: Python<'_>,
    v_in: [f64; 3],
    v_out: [f64; 3],
    restitution: f64,
    grip: f64,
    motion: &str,
    check_limits: bool,
) -> PyResult<([f64; 3], [f64; 3], f64, f64)> {
    let limits = if check_limits {
        PaddleLimits::default()
    } else {
        PaddleLimits::unlimited()
    };
    let params = RacketParams::new(restitution)
        .with_grip(grip)
        .with_motion(motion_of(motion)?)
        .with_limits(limits);
    let p = core_racket_for(&v3(v_in), &v3(v_out), &params).map_err(|e| strike_error(py, e))?;
    Ok((arr3(&p.normal), arr3(&p.velocity), p.yaw_rad, p.pitch_rad))
}

// ------------------------------------------------------------------------------ strategies

fn limits_of(a: &PyReadonlyArray2<'_, f64>) -> PyResult<GantryLimits<f64>> {
    let a = a.as_array();
    if a.dim() != (AXES, 4) {
        return Err(value_error(format!(
            "limits must have shape (5, 4) (rows X, Y, Z, S, P; columns min, max, vel_max, \
             acc_max), got {:?}",
            a.dim()
        )));
    }
    let mut lim = GantryLimits::<f64>::default();
    for (i, axis) in lim.axes.iter_mut().enumerate() {
        let row = |j: usize| a.get((i, j)).copied().unwrap_or(f64::NAN);
        *axis = AxisLimits::new(row(0), row(1), row(2), row(3));
    }
    lim.validate()
        .map_err(|e| value_error(format!("limits refused: {e}")))?;
    Ok(lim)
}

/// Largest `t_now` of `select_strike`, s (a day: beyond it an f64 time loses the µs).
const MAX_T_NOW_S: f64 = 86_400.0;

/// The options of `select_strike` that are not arrays: a dict with every key (the Python
/// layer fills the defaults).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SelectOptions {
    strategy: String,
    t_now: f64,
    z_m: f64,
    y_m: f64,
    land_point: [f64; 2],
    land_speed_xy: f64,
    restitution: f64,
    stage2_points: usize,
    reading: String,
    penalty: String,
    outgoing: String,
    reach: String,
    bounce: String,
    candidate_first_m: f64,
    candidate_spacing_m: f64,
    candidate_count: usize,
    pose: Option<[f64; AXES]>,
}

fn strategy_of(o: &SelectOptions) -> PyResult<Strategy<f64>> {
    let reading = named(
        "reading",
        &o.reading,
        &[
            ("mirror", EnergyReading::Mirror),
            ("paper", EnergyReading::PaperLiteral),
        ],
    )?;
    let penalty = named(
        "penalty",
        &o.penalty,
        &[
            ("exp-1", RegionPenalty::ExpMinusOne),
            ("printed", RegionPenalty::Printed),
        ],
    )?;
    match o.strategy.as_str() {
        "fuzzy" => Ok(Strategy::Fuzzy(
            FuzzyParams::default()
                .with_reading(reading)
                .with_penalty(penalty)
                .with_stage2_points(o.stage2_points),
        )),
        "margin" => Ok(Strategy::Margin(MarginParams::default())),
        "fixed-height" => Ok(Strategy::FixedHeight { z_m: o.z_m }),
        "virtual-plane" => Ok(Strategy::VirtualPlane { y_m: o.y_m }),
        other => Err(value_error(format!(
            "strategy must be \"fuzzy\", \"margin\", \"fixed-height\" or \"virtual-plane\", got {other:?}"
        ))),
    }
}

fn params_of(o: &SelectOptions) -> PyResult<SelectParams<f64>> {
    let outgoing = named(
        "outgoing",
        &o.outgoing,
        &[
            ("exact", OutgoingMethod::Exact),
            ("paper", OutgoingMethod::Paper),
        ],
    )?;
    let reach = named(
        "reach",
        &o.reach,
        &[
            ("planner", ReachCheck::BoundThenPlanner),
            ("bound", ReachCheck::Bound),
        ],
    )?;
    let bounce = named(
        "bounce",
        &o.bounce,
        &[
            ("auto", BounceSearch::Auto),
            ("ahead", BounceSearch::Ahead),
            ("behind", BounceSearch::Behind),
        ],
    )?;
    let candidates = CandidateOptions::default()
        .with_spacing(o.candidate_first_m, o.candidate_spacing_m)
        .with_count(o.candidate_count)
        .with_bounce(bounce);
    Ok(SelectParams::default()
        .with_candidates(candidates)
        .with_outgoing(outgoing)
        .with_reach(reach)
        .with_racket(RacketParams::new(o.restitution)))
}

fn source_of(s: StrikeSource) -> (&'static str, i64) {
    match s {
        StrikeSource::Crossing => ("crossing", -1),
        StrikeSource::Stage1(i) => ("stage1", i as i64),
        StrikeSource::Stage2(i) => ("stage2", i as i64),
    }
}

fn strike_dict<'py>(py: Python<'py>, s: &Strike<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (source, index) = source_of(s.source);
    d.set_item("source", source)?;
    d.set_item("index", index)?;
    d.set_item("position", arr3(&s.ball.pos))?;
    d.set_item("position_robot", arr3(&s.pos_robot_m()))?;
    d.set_item("t_s", s.t_s)?;
    d.set_item("time_left_s", s.time_left_s)?;
    d.set_item("along_m", s.along_m)?;
    d.set_item("ball_velocity", arr3(&s.ball.vel))?;
    d.set_item("ball_spin", arr3(&s.ball.spin))?;
    d.set_item("outgoing_velocity", arr3(&s.outgoing_velocity))?;
    d.set_item("flight_time_s", s.flight_time_s)?;
    let method = match s.outgoing_method {
        OutgoingMethod::Exact => "exact",
        OutgoingMethod::Paper => "paper",
    };
    d.set_item("outgoing_method", method)?;
    d.set_item("paddle_normal", arr3(&s.paddle.normal))?;
    d.set_item("paddle_velocity", arr3(&s.paddle.velocity))?;
    d.set_item("paddle_yaw_rad", s.paddle.yaw_rad)?;
    d.set_item("paddle_pitch_rad", s.paddle.pitch_rad)?;
    d.set_item("min_time_s", s.min_time_s)?;
    d.set_item("region_criteria", s.region.criteria)?;
    d.set_item("region_distance", s.region.normalized_distance)?;
    d.set_item("position_distance_m", s.region.position_distance_m)?;
    d.set_item("velocity_distance_mps", s.region.velocity_distance_mps)?;
    Ok(d)
}

fn reason_of(r: &Result<(), StrikeError>) -> Option<String> {
    r.err().map(|e| e.to_string())
}

fn rows3(v: Vec<[f64; 3]>) -> PyResult<Array2<f64>> {
    let n = v.len();
    Array2::from_shape_vec((n, 3), v.into_iter().flatten().collect())
        .map_err(|e| value_error(e.to_string()))
}

pub(crate) fn evaluation_dict<'py>(
    py: Python<'py>,
    e: &StrikeEvaluation<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("strategy", e.kind.name())?;
    match &e.strike {
        Ok(s) => {
            d.set_item("strike", strike_dict(py, s)?)?;
            d.set_item("reason", py.None())?;
        }
        Err(err) => {
            d.set_item("strike", py.None())?;
            d.set_item("reason", err.to_string())?;
        }
    }
    let t = &e.tables;
    d.set_item("bounce_t_s", t.bounce.t_s)?;
    d.set_item("bounce_point", arr3(&t.bounce.touch))?;
    d.set_item("path_end", format!("{:?}", t.path_end))?;
    let rows = t.stage1.as_slice();
    let m = rows.len();
    let mut crit = Array2::<f64>::zeros((6, m));
    for (j, r) in rows.iter().enumerate() {
        for (i, c) in r.region.criteria.iter().enumerate() {
            if let Some(slot) = crit.get_mut((i, j)) {
                *slot = *c;
            }
        }
    }
    d.set_item(
        "candidate_t_s",
        PyArray1::from_vec(py, rows.iter().map(|r| r.candidate.t_s).collect()),
    )?;
    d.set_item(
        "candidate_along_m",
        PyArray1::from_vec(py, rows.iter().map(|r| r.candidate.along_m).collect()),
    )?;
    let pos = rows3(rows.iter().map(|r| arr3(&r.candidate.state.pos)).collect())?;
    let vel = rows3(rows.iter().map(|r| arr3(&r.candidate.state.vel)).collect())?;
    d.set_item("candidate_positions", PyArray2::from_owned_array(py, pos))?;
    d.set_item("candidate_velocities", PyArray2::from_owned_array(py, vel))?;
    d.set_item("criteria", PyArray2::from_owned_array(py, crit))?;
    d.set_item(
        "region_distance",
        PyArray1::from_vec(
            py,
            rows.iter().map(|r| r.region.normalized_distance).collect(),
        ),
    )?;
    d.set_item(
        "distances",
        PyArray1::from_vec(
            py,
            rows.iter()
                .map(|r| r.distance.unwrap_or(f64::NAN))
                .collect(),
        ),
    )?;
    d.set_item(
        "feasible",
        PyArray1::from_vec(py, rows.iter().map(|r| r.status.is_ok()).collect()),
    )?;
    d.set_item(
        "reasons",
        PyList::new(py, rows.iter().map(|r| reason_of(&r.status)))?,
    )?;
    d.set_item("stage1_best", t.stage1_best)?;
    let rows2 = t.stage2.as_slice();
    let n = rows2.len();
    let mut crit2 = Array2::<f64>::from_elem((3, n), f64::NAN);
    for (j, r) in rows2.iter().enumerate() {
        if let Some(f) = r.energy {
            for (i, c) in f.iter().enumerate() {
                if let Some(slot) = crit2.get_mut((i, j)) {
                    *slot = *c;
                }
            }
        }
    }
    d.set_item(
        "stage2_t_s",
        PyArray1::from_vec(py, rows2.iter().map(|r| r.candidate.t_s).collect()),
    )?;
    d.set_item(
        "stage2_along_m",
        PyArray1::from_vec(py, rows2.iter().map(|r| r.candidate.along_m).collect()),
    )?;
    let pos2 = rows3(rows2.iter().map(|r| arr3(&r.candidate.state.pos)).collect())?;
    d.set_item("stage2_positions", PyArray2::from_owned_array(py, pos2))?;
    d.set_item("stage2_criteria", PyArray2::from_owned_array(py, crit2))?;
    d.set_item(
        "stage2_distances",
        PyArray1::from_vec(
            py,
            rows2
                .iter()
                .map(|r| r.distance.unwrap_or(f64::NAN))
                .collect(),
        ),
    )?;
    d.set_item(
        "stage2_feasible",
        PyArray1::from_vec(py, rows2.iter().map(|r| r.status.is_ok()).collect()),
    )?;
    d.set_item(
        "stage2_reasons",
        PyList::new(py, rows2.iter().map(|r| reason_of(&r.status)))?,
    )?;
    Ok(d)
}

/// Evaluates a strike-point strategy on the predicted ball (position, velocity, spin at
/// `t_now`, frame T), the robot at rest at `pose` (default home) with `limits` ((5, 4),
/// default Su's table 1) and the landing target; returns a dict with the strike (or None and
/// the reason) and the per-candidate tables.
#[pyfunction]
#[pyo3(signature = (position, velocity, spin, options, limits = None))]
pub fn select_strike<'py>(
    py: Python<'py>,
    position: [f64; 3],
    velocity: [f64; 3],
    spin: [f64; 3],
    options: SelectOptions,
    limits: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let strategy = strategy_of(&options)?;
    let params = params_of(&options)?;
    let lim = match &limits {
        Some(l) => limits_of(l)?,
        None => GantryLimits::default(),
    };
    let robot = match options.pose {
        Some(p) => Robot::at_rest(p, lim),
        None => Robot::at_home(lim),
    };
    let target = LandingTarget::new(
        Vec2::new(options.land_point[0], options.land_point[1]),
        options.land_speed_xy,
    );
    let state = BallState::new(v3(position), v3(velocity), v3(spin));
    pingpong_sim::states::check_state(&state)
        .map_err(|why| value_error(format!("the ball: {why}")))?;
    let t_now = options.t_now;
    if !(t_now.is_finite() && (0.0..=MAX_T_NOW_S).contains(&t_now)) {
        return Err(value_error(format!(
            "t_now must be in [0, {MAX_T_NOW_S}] s, got {t_now}"
        )));
    }
    let model = BallModel::<f64>::default();
    let e = py
        .detach(|| {
            evaluate_strike(
                &strategy, &state, t_now, &model, &robot, &target, &params, &PoseReach,
            )
        })
        .map_err(|e| strike_error(py, e))?;
    evaluation_dict(py, &e)
}

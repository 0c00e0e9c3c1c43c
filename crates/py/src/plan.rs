//! Planning: Yang 2010's paper-mode planner (`pingpong.yang_plan`) and the product strike
//! planner (`pingpong.plan_strike`), with `InfeasibleError`.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, ndarray::Array2};
use pingpong_core::math::{Vec2, Vec3};
use pingpong_core::motion::AxisState;
use pingpong_core::plan::{
    DEFAULT_FOLLOW_THROUGH_S, DEFAULT_HOME, Infeasibility, PlanError, StrikeInput,
    StrikeTrajectory, Turn, YangMode, YangParams, YangPlan, plan_strike, yang_plan,
};
use pingpong_core::robot::{AXES, Axis, AxisLimits, GantryLimits};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{check_finite, value_error};

create_exception!(
    _core,
    InfeasibleError,
    PyValueError,
    "The strike cannot be planned as requested. `reason` says why; `earliest_t_hit_s` is the \
     earliest strike time (s from the same now) at which the same request succeeds, or None \
     when no time does."
);

/// Largest number of samples one call produces.
const MAX_SAMPLES: usize = 10_000_000;

/// The Yang parameters by their symbol names, in the order of the paper's section 4.
pub const YANG_PARAM_NAMES: [&str; 14] = [
    "R1",
    "R2",
    "L1",
    "L2",
    "k",
    "Vd",
    "Vl1",
    "Vh1",
    "Vl2",
    "Vh2",
    "VT",
    "acc",
    "vrtn2",
    "theta_d_deg",
];

/// Registers this module's functions, classes, the exception and the constants.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let exc = py.get_type::<InfeasibleError>();
    // Class-level defaults, so that an InfeasibleError raised from Python has them too.
    exc.setattr("reason", py.None())?;
    exc.setattr("earliest_t_hit_s", py.None())?;
    m.add("InfeasibleError", exc)?;
    m.add_function(wrap_pyfunction!(py_yang_plan, m)?)?;
    m.add_function(wrap_pyfunction!(yang_paper_params, m)?)?;
    m.add_function(wrap_pyfunction!(py_plan_strike, m)?)?;
    m.add_function(wrap_pyfunction!(default_limits, m)?)?;
    m.add_class::<PyYangPlan>()?;
    m.add_class::<PyStrikeTrajectory>()?;
    m.add("YANG_PARAM_NAMES", YANG_PARAM_NAMES.to_vec())?;
    m.add("DEFAULT_HOME", DEFAULT_HOME.to_vec())?;
    m.add("DEFAULT_FOLLOW_THROUGH_S", DEFAULT_FOLLOW_THROUGH_S)?;
    Ok(())
}

// ------------------------------------------------------------------------------ errors

/// `InfeasibleError` for the strike planner's refusals, `ValueError` for everything else.
fn strike_error(py: Python<'_>, e: PlanError) -> PyErr {
    let (reason, earliest) = match e {
        PlanError::TimeInfeasible {
            reason,
            earliest_t_hit_s,
        } => (reason, Some(earliest_t_hit_s)),
        PlanError::Infeasible(reason) => (reason, None),
        other => return value_error(other.to_string()),
    };
    let msg = match earliest {
        Some(t) => format!("cannot strike at the requested time: {reason}; earliest t_hit_s = {t}"),
        None => format!("cannot strike at any time: {reason}"),
    };
    let err = InfeasibleError::new_err(msg);
    let value = err.value(py);
    if let Err(set) = value
        .setattr("reason", reason)
        .and_then(|()| value.setattr("earliest_t_hit_s", earliest))
    {
        return set;
    }
    err
}

/// The symbol name of a `YangParams` field named in a `PlanError`.
fn symbol_of(field: &str) -> &'static str {
    match field {
        "r1_m" => "R1",
        "r2_m" => "R2",
        "l1_m" => "L1",
        "l2_m" => "L2",
        "k" => "k",
        "v_d_mps" => "Vd",
        "v_l1_mps" => "Vl1",
        "v_h1_mps" => "Vh1",
        "v_l2_mps" => "Vl2",
        "v_h2_mps" => "Vh2",
        "v_t_mps" => "VT",
        "acc_mps2" => "acc",
        "v_rtn2_mps" => "vrtn2",
        "theta_d_rad" => "theta_d_deg",
        _ => "",
    }
}

/// A `ValueError` for a refused Yang parameter set, naming the parameter by its symbol.
fn yang_params_error(e: PlanError) -> PyErr {
    let field = match e {
        PlanError::NonFinite(n) | PlanError::NonPositive(n) | PlanError::OutOfRange(n) => n,
        _ => "",
    };
    let sym = symbol_of(field);
    let rule = "R1, R2, L1, L2, Vd, acc, vrtn2 > 0; k >= 0; 0 <= Vl1 <= Vh1; \
                0 <= Vl2 < Vh2; VT >= 0; Vd - k*Vh1 - VT > 0; all <= 1000";
    if sym.is_empty() {
        value_error(format!("invalid Yang parameters: {e} ({rule})"))
    } else {
        value_error(format!("invalid Yang parameter {sym}: {e} ({rule})"))
    }
}

// ------------------------------------------------------------------------------ Yang

/// The paper preset by symbol name (`theta_d_deg` in degrees).
#[pyfunction]
fn yang_paper_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = YangParams::<f64>::paper();
    let d = PyDict::new(py);
    for (name, value) in [
        ("R1", p.r1_m),
        ("R2", p.r2_m),
        ("L1", p.l1_m),
        ("L2", p.l2_m),
        ("k", p.k),
        ("Vd", p.v_d_mps),
        ("Vl1", p.v_l1_mps),
        ("Vh1", p.v_h1_mps),
        ("Vl2", p.v_l2_mps),
        ("Vh2", p.v_h2_mps),
        ("VT", p.v_t_mps),
        ("acc", p.acc_mps2),
        ("vrtn2", p.v_rtn2_mps),
        ("theta_d_deg", p.theta_d_rad.to_degrees()),
    ] {
        d.set_item(name, value)?;
    }
    Ok(d)
}

/// The paper preset overridden by `params` (symbol names).
fn yang_params(params: Option<&Bound<'_, PyDict>>) -> PyResult<YangParams<f64>> {
    let mut p = YangParams::<f64>::paper();
    let Some(params) = params else {
        return Ok(p);
    };
    for (key, value) in params.iter() {
        let name: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "Yang parameter names must be str, got {}",
                key.get_type()
                    .name()
                    .map_or_else(|_| "?".to_owned(), |n| n.to_string())
            ))
        })?;
        let x: f64 = value.extract().map_err(|_| {
            PyTypeError::new_err(format!("Yang parameter {name} must be a real number"))
        })?;
        check_finite(x, &name)?;
        let slot = match name.as_str() {
            "R1" => &mut p.r1_m,
            "R2" => &mut p.r2_m,
            "L1" => &mut p.l1_m,
            "L2" => &mut p.l2_m,
            "k" => &mut p.k,
            "Vd" => &mut p.v_d_mps,
            "Vl1" => &mut p.v_l1_mps,
            "Vh1" => &mut p.v_h1_mps,
            "Vl2" => &mut p.v_l2_mps,
            "Vh2" => &mut p.v_h2_mps,
            "VT" => &mut p.v_t_mps,
            "acc" => &mut p.acc_mps2,
            "vrtn2" => &mut p.v_rtn2_mps,
            "theta_d_deg" => {
                p.theta_d_rad = x.to_radians();
                continue;
            }
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "unknown Yang parameter {name:?}; valid names: {}",
                    YANG_PARAM_NAMES.join(", ")
                )));
            }
        };
        *slot = x;
    }
    p.validate().map_err(yang_params_error)?;
    Ok(p)
}

fn mode_name(m: YangMode) -> &'static str {
    match m {
        YangMode::Abandon => "abandon",
        YangMode::Straight => "straight",
        YangMode::Curved => "curved",
    }
}

fn infeasibility_name(i: Infeasibility) -> &'static str {
    match i {
        Infeasibility::Abandoned => "abandoned",
        Infeasibility::ApproachTimeNonPositive => "approach_time_non_positive",
        Infeasibility::AccelerationTooLow => "acceleration_too_low",
    }
}

fn xy(p: Option<Vec2<f64>>) -> Option<(f64, f64)> {
    p.map(|p| (p.x, p.y))
}

/// A Yang plan (paper mode): geometry, speeds, timing, posture.
#[pyclass(module = "pingpong._core", name = "YangPlan", frozen)]
pub struct PyYangPlan {
    plan: YangPlan<f64>,
}

#[pymethods]
impl PyYangPlan {
    /// The paper's quantities (the stable keys of issue 4).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.plan;
        let d = PyDict::new(py);
        d.set_item("mode", mode_name(e.mode))?;
        let points = PyDict::new(py);
        for (name, p) in [
            ("P1", e.p1),
            ("P2", e.p2),
            ("P3", Some(e.p3)),
            ("P4", e.p4),
            ("P5", e.p5),
            ("O1", e.o1),
            ("O2", e.o2),
            ("O3", e.o3),
        ] {
            points.set_item(name, xy(p))?;
        }
        d.set_item("points", points)?;
        d.set_item("r1", e.r1_m)?;
        d.set_item("r2", e.r2_m)?;
        d.set_item("r3", e.r3_m)?;
        d.set_item("theta1", e.theta1_rad)?;
        d.set_item("theta2", e.theta2_rad)?;
        let segs: Vec<(&str, f64)> = e
            .segments
            .segments()
            .iter()
            .map(|s| (s.name, s.length_m))
            .collect();
        d.set_item("segments", PyList::new(py, segs)?)?;
        d.set_item("v_in", e.v_in_mps)?;
        d.set_item("v_hit", e.v_hit_mps)?;
        d.set_item("t_ap", e.t_ap_s)?;
        d.set_item("S", e.s_approach_m)?;
        d.set_item("t1", e.t1_s)?;
        d.set_item("v_ap", e.v_ap_mps)?;
        d.set_item("v_rtn1", e.v_rtn1_mps)?;
        d.set_item("v_rtn2", e.v_rtn2_mps)?;
        d.set_item("theta_s", e.theta_s_rad)?;
        d.set_item("feasible", e.feasible)?;
        Ok(d)
    }

    /// The other values of the plan (reason, turn, P3', needed acceleration, times…).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.plan;
        let d = PyDict::new(py);
        d.set_item("infeasibility", e.infeasibility.map(infeasibility_name))?;
        d.set_item(
            "turn",
            e.turn.map(|t| match t {
                Turn::Ccw => "ccw",
                Turn::Cw => "cw",
            }),
        )?;
        d.set_item("p3_pre", xy(e.p3_pre))?;
        d.set_item("t_hit_s", e.t_hit_s)?;
        d.set_item("ball_speed", e.ball_speed_mps)?;
        d.set_item("theta_xy", e.theta_xy_rad)?;
        d.set_item("acc_needed", e.acc_needed_mps2)?;
        d.set_item("v_ap_unclamped", e.v_ap_unclamped_mps)?;
        d.set_item("t_p3", e.t_p3_s)?;
        d.set_item("duration_s", e.duration_s)?;
        d.set_item("length", e.segments.length())?;
        d.set_item("z", e.z_m)?;
        d.set_item("pitch", e.pitch_rad)?;
        Ok(d)
    }

    /// (n, 7) rows `t, x, y, vx, vy, heading, s` along the speed profile at the times `ts`.
    /// ValueError when the timing is infeasible (there is no speed profile).
    fn sample_time<'py>(
        &self,
        py: Python<'py>,
        ts: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let Some(profile) = self.plan.profile else {
            let why = self.plan.infeasibility.map_or("?", infeasibility_name);
            return Err(value_error(format!(
                "the plan's timing is infeasible ({why}): it has no speed profile; \
                 sample the path by arc length instead"
            )));
        };
        let ts = samples(&ts, "ts")?;
        let path = self.plan.segments;
        let rows = py.detach(move || {
            let mut out = Vec::with_capacity(ts.len() * 7);
            for t in ts {
                let q = path.sample_at_time(&profile, t);
                let row = q.map_or([t, f64::NAN, f64::NAN, 0.0, 0.0, f64::NAN, 0.0], |q| {
                    [
                        t,
                        q.position.x,
                        q.position.y,
                        q.velocity.x,
                        q.velocity.y,
                        q.heading_rad,
                        q.s_m,
                    ]
                });
                out.extend_from_slice(&row);
            }
            out
        });
        table(py, rows, 7)
    }

    /// (n, 4) rows `s, x, y, heading` at the arc lengths `ss` (clamped to the path).
    /// ValueError for an abandoned plan (no path).
    fn sample_length<'py>(
        &self,
        py: Python<'py>,
        ss: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if self.plan.segments.is_empty() {
            return Err(value_error("the strike is abandoned: the plan has no path"));
        }
        let ss = samples(&ss, "ss")?;
        let path = self.plan.segments;
        let rows = py.detach(move || {
            let mut out = Vec::with_capacity(ss.len() * 4);
            for s in ss {
                let row = path
                    .sample_at_length(s)
                    .map_or([s, f64::NAN, f64::NAN, f64::NAN], |q| {
                        [s, q.position.x, q.position.y, q.heading_rad]
                    });
                out.extend_from_slice(&row);
            }
            out
        });
        table(py, rows, 4)
    }
}

/// A finite, non-empty, bounded 1-D array of sample points, copied.
fn samples(a: &PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    if v.is_empty() {
        return Err(value_error(format!("{name} is empty")));
    }
    if v.len() > MAX_SAMPLES {
        return Err(value_error(format!(
            "{name} has {} samples, more than the limit of {MAX_SAMPLES}",
            v.len()
        )));
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(value_error(format!(
            "{name} contains NaN or infinite values"
        )));
    }
    Ok(v)
}

/// A row-major `(len / cols, cols)` array.
fn table(py: Python<'_>, flat: Vec<f64>, cols: usize) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = flat.len() / cols;
    let arr = Array2::from_shape_vec((n, cols), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, arr))
}

/// Yang 2010's planner, paper mode: strike at `strike_xy` (frame M, m), `t_hit_s` from now,
/// ball velocity `ball_velocity` at the strike point (m/s, frame M); `params` override the
/// paper preset by symbol name.
#[pyfunction(name = "yang_plan")]
#[pyo3(signature = (strike_xy, t_hit_s, ball_velocity, params = None))]
fn py_yang_plan(
    strike_xy: [f64; 2],
    t_hit_s: f64,
    ball_velocity: [f64; 3],
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyYangPlan> {
    let p = yang_params(params)?;
    let [x, y] = strike_xy;
    let [vx, vy, vz] = ball_velocity;
    let plan = yang_plan(Vec2::new(x, y), t_hit_s, Vec3::new(vx, vy, vz), &p)
        .map_err(|e| value_error(e.to_string()))?;
    Ok(PyYangPlan { plan })
}

// ---------------------------------------------------------------------- strike planner

/// Rows `min, max, vel_max, acc_max` of the default limits (Su table 1, `docs/planning.md`).
#[pyfunction]
fn default_limits() -> Vec<[f64; 4]> {
    GantryLimits::<f64>::default()
        .axes
        .iter()
        .map(|a| [a.min, a.max, a.vel_max, a.acc_max])
        .collect()
}

/// The limits from a (5, 4) array (`min, max, vel_max, acc_max`; no jerk limit) or a
/// (5, 5) array whose 5th column is `jerk_max` (`inf` = no jerk limit on that axis).
fn limits_of(arr: &PyReadonlyArray2<'_, f64>) -> PyResult<GantryLimits<f64>> {
    let a = arr.as_array();
    if !(a.shape() == [AXES, 4] || a.shape() == [AXES, 5]) {
        return Err(value_error(format!(
            "limits must have shape (5, 4) (rows X, Y, Z, S, P; columns min, max, vel_max, \
             acc_max) or (5, 5) (plus jerk_max, inf = none), got {:?}",
            a.shape()
        )));
    }
    let mut lim = GantryLimits::<f64>::default();
    for (axis, row) in Axis::ALL.iter().zip(a.rows()) {
        let r: Vec<f64> = row.iter().copied().collect();
        let (&[min, max, vel_max, acc_max], jerk) = (r.get(..4).unwrap_or(&[]), r.get(4)) else {
            return Err(value_error("limits rows must have 4 or 5 values"));
        };
        let jerk_max = match jerk {
            None => None,
            Some(&j) if j == f64::INFINITY => None,
            Some(&j) if j.is_finite() && j > 0.0 => Some(j),
            Some(&j) => {
                return Err(value_error(format!(
                    "limits of axis {}: jerk_max must be > 0 or inf (none), got {j}",
                    axis.name()
                )));
            }
        };
        *lim.axis_mut(*axis) = AxisLimits::new(min, max, vel_max, acc_max).with_jerk_max(jerk_max);
    }
    lim.validate().map_err(|e| {
        value_error(format!(
            "{e} (each axis needs finite min < max, vel_max > 0, acc_max > 0, jerk_max > 0)"
        ))
    })?;
    Ok(lim)
}

fn current_of(arr: &PyReadonlyArray2<'_, f64>) -> PyResult<[AxisState<f64>; AXES]> {
    let a = arr.as_array();
    let cols = a.shape().get(1).copied().unwrap_or(0);
    if a.shape().first() != Some(&AXES) || !(cols == 2 || cols == 3) {
        return Err(value_error(format!(
            "current_state must have shape (5, 3) (rows X, Y, Z, S, P; columns pos, vel, acc) \
             or (5, 2), got {:?}",
            a.shape()
        )));
    }
    let mut out = [AxisState::default(); AXES];
    for (s, row) in out.iter_mut().zip(a.rows()) {
        let get = |i: usize| row.get(i).copied().unwrap_or(0.0);
        *s = AxisState {
            pos: get(0),
            vel: get(1),
            acc: if cols == 3 { get(2) } else { 0.0 },
        };
    }
    Ok(out)
}

/// The product strike planner: from `current_state` to `strike_pose` with `strike_velocity`
/// at exactly `t_hit_s`, follow-through, return `home`, within `limits`.
#[allow(
    clippy::too_many_arguments,
    reason = "the Python signature: the issue's five plus home and follow-through"
)]
#[pyfunction(name = "plan_strike")]
#[pyo3(signature = (
    current_state,
    strike_pose,
    strike_velocity,
    t_hit_s,
    limits = None,
    home = None,
    follow_through_s = DEFAULT_FOLLOW_THROUGH_S,
))]
fn py_plan_strike(
    py: Python<'_>,
    current_state: PyReadonlyArray2<'_, f64>,
    strike_pose: [f64; AXES],
    strike_velocity: [f64; AXES],
    t_hit_s: f64,
    limits: Option<PyReadonlyArray2<'_, f64>>,
    home: Option<[f64; AXES]>,
    follow_through_s: f64,
) -> PyResult<PyStrikeTrajectory> {
    let current = current_of(&current_state)?;
    let lim = match &limits {
        Some(l) => limits_of(l)?,
        None => GantryLimits::default(),
    };
    check_finite(t_hit_s, "t_hit_s")?;
    check_finite(follow_through_s, "follow_through_s")?;
    let input = StrikeInput::new(current, strike_pose, strike_velocity, t_hit_s)
        .with_home(home.unwrap_or(DEFAULT_HOME))
        .with_follow_through_s(follow_through_s);
    let traj = plan_strike(&input, &lim).map_err(|e| strike_error(py, e))?;
    Ok(PyStrikeTrajectory { traj })
}

/// A planned strike: five axis profiles sampled at any time (s from the planning instant).
#[pyclass(module = "pingpong._core", name = "StrikeTrajectory", frozen)]
pub struct PyStrikeTrajectory {
    pub(crate) traj: StrikeTrajectory<f64>,
}

pub(crate) fn axis_index(axis: usize) -> PyResult<Axis> {
    Axis::ALL
        .get(axis)
        .copied()
        .ok_or_else(|| value_error(format!("axis must be 0..4 (X, Y, Z, S, P), got {axis}")))
}

#[pymethods]
impl PyStrikeTrajectory {
    /// The strike time, s.
    #[getter]
    fn t_hit_s(&self) -> f64 {
        self.traj.t_hit_s()
    }

    /// When every axis has finished its follow-through, s.
    #[getter]
    fn t_stopped_s(&self) -> f64 {
        self.traj.t_stopped_s()
    }

    /// When every axis is home at rest, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.traj.duration_s()
    }

    /// Position, velocity, acceleration (5,) each at `t_s`.
    #[allow(clippy::type_complexity, reason = "a tuple of three arrays")]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t_s: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        check_finite(t_s, "t_s")?;
        let s = self.traj.at_time(t_s);
        Ok((
            PyArray1::from_slice(py, &s.map(|a| a.pos)),
            PyArray1::from_slice(py, &s.map(|a| a.vel)),
            PyArray1::from_slice(py, &s.map(|a| a.acc)),
        ))
    }

    /// Position, velocity, acceleration (n, 5) each at the times `ts`.
    #[allow(clippy::type_complexity, reason = "a tuple of three arrays")]
    fn sample_many<'py>(
        &self,
        py: Python<'py>,
        ts: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let ts = samples(&ts, "ts")?;
        let traj = self.traj;
        let (p, v, a) = py.detach(move || {
            let n = ts.len() * AXES;
            let (mut p, mut v, mut a) = (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            );
            for t in ts {
                for s in traj.at_time(t) {
                    p.push(s.pos);
                    v.push(s.vel);
                    a.push(s.acc);
                }
            }
            (p, v, a)
        });
        Ok((
            table(py, p, AXES)?,
            table(py, v, AXES)?,
            table(py, a, AXES)?,
        ))
    }

    /// The cubic pieces of one axis (0..4 = X, Y, Z, S, P): (k, 6) rows
    /// `t0, duration, c0, c1, c2, c3` with `p(t) = c0 + c1 τ + c2 τ² + c3 τ³`, `τ = t − t0`.
    fn pieces<'py>(&self, py: Python<'py>, axis: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let axis = axis_index(axis)?;
        let flat: Vec<f64> = self
            .traj
            .axis(axis)
            .pieces()
            .iter()
            .flat_map(|p| {
                let [c0, c1, c2, c3] = p.c;
                [p.t0_s, p.duration_s, c0, c1, c2, c3]
            })
            .collect();
        table(py, flat, 6)
    }
}

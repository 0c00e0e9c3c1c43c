//! The ball-state estimator and predictor (`pingpong.Predictor`).

use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::estimate::{Estimate, Estimator, Observation, UpdateOutcome};
use pingpong_core::math::Vec3;
use pingpong_core::predict::{
    BounceSelector, Direction, Plane, PredictOptions, predict_bounce, predict_crossing,
};
use pingpong_sim::RunConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{named, value_error};

/// Largest timestamp accepted, s (about 31 years in µs fits u64 easily; this guards f64
/// precision: 1e9 s still resolves 0.1 µs).
const MAX_T_S: f64 = 1.0e9;

fn vec(a: [f64; 3]) -> Vec3<f64> {
    Vec3::new(a[0], a[1], a[2])
}

fn arr(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The estimator over the core's model (f64, a 16-frame window).
#[pyclass(module = "pingpong._core", name = "Predictor")]
pub struct PyPredictor {
    est: Estimator<f64, 16>,
}

fn t_us_of(t_s: f64) -> PyResult<u64> {
    if !(t_s.is_finite() && (0.0..=MAX_T_S).contains(&t_s)) {
        return Err(value_error(format!(
            "t_s must be finite and in [0, {MAX_T_S}] s, got {t_s}"
        )));
    }
    Ok((t_s * 1e6).round() as u64)
}

fn state_dict<'py>(py: Python<'py>, s: &BallState<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("position", arr(&s.pos))?;
    d.set_item("velocity", arr(&s.vel))?;
    d.set_item("spin", arr(&s.spin))?;
    Ok(d)
}

impl PyPredictor {
    fn current(&self) -> Option<Estimate<f64>> {
        self.est.estimate()
    }

    fn opts(&self, e: &Estimate<f64>) -> PredictOptions<f64> {
        PredictOptions::default().with_contact_left_s(e.contact_left_s)
    }
}

#[pymethods]
impl PyPredictor {
    /// `estimator`: a TOML document whose `[estimator]` section holds any keys of the run
    /// configuration's `[estimator]` (`docs/config.md`), the others at their defaults;
    /// validated as a run configuration is (a refused value names its key).
    #[new]
    #[pyo3(signature = (estimator = "", model = "default"))]
    fn new(estimator: &str, model: &str) -> PyResult<Self> {
        let mut config = RunConfig::from_toml(estimator).map_err(|e| value_error(e.to_string()))?;
        let params = config.estimator.params();
        config.estimator = RunConfig::default().estimator;
        if config != RunConfig::default() {
            return Err(value_error(
                "estimator: only an [estimator] section is taken here".to_string(),
            ));
        }
        let model = match model {
            "default" => BallModel::default(),
            "real-flights-125hz" => BallModel::real_flights_125hz(),
            other => {
                return Err(value_error(format!(
                    "model must be 'default' or 'real-flights-125hz', got {other:?}"
                )));
            }
        };
        let est = Estimator::new(params, model).map_err(|e| value_error(e.to_string()))?;
        Ok(Self { est })
    }

    /// The bounce map in use (learned when `learn_bounce`) and how many bounces taught it.
    fn bounce_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.est.model();
        let d = PyDict::new(py);
        d.set_item("restitution", m.bounce.restitution)?;
        d.set_item("friction", m.bounce.friction)?;
        d.set_item("alpha_max", m.bounce.alpha_max)?;
        d.set_item("learned_from", self.est.bounce_learning().samples())?;
        Ok(d)
    }

    /// Forgets the learned bounce (a new table); the measurement noise is kept.
    fn reset_bounce_map(&mut self) {
        self.est.reset_bounce_learning();
    }

    /// The learned spin prior: bounces that taught it, and once learned its mean and σ in the
    /// ball's axes (topspin, sidespin, about the velocity), rad/s; `None` before.
    fn spin_prior<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.est.spin_prior();
        let d = PyDict::new(py);
        d.set_item("learned_from", p.samples())?;
        let learned = p.learned();
        d.set_item("mean_rad_s", learned.map(|(m, _)| [m.x, m.y, m.z]))?;
        d.set_item("sigma_rad_s", learned.map(|(_, s)| [s.x, s.y, s.z]))?;
        Ok(d)
    }

    /// Forgets the learned spin prior (another opponent).
    fn reset_spin_prior(&mut self) {
        self.est.reset_spin_prior();
    }

    /// The measurement noise σ per axis of frame T as adapted so far, m.
    fn noise_sigma_m(&self) -> [f64; 3] {
        let v = self.est.noise().variance();
        [v.x.sqrt(), v.y.sqrt(), v.z.sqrt()]
    }

    /// Forgets the adapted measurement noise (another camera): back to `meas_sigma_m`.
    fn reset_noise(&mut self) {
        self.est.reset_noise();
    }

    /// Feeds one frame; returns what the estimator did with it.
    fn update(&mut self, t_s: f64, position: [f64; 3]) -> PyResult<&'static str> {
        let obs = Observation::new(t_us_of(t_s)?, vec(position))
            .map_err(|e| value_error(e.to_string()))?;
        let out = self
            .est
            .update(obs)
            .map_err(|e| value_error(e.to_string()))?;
        Ok(match out {
            UpdateOutcome::Buffering => "buffering",
            UpdateOutcome::Initialized => "initialized",
            UpdateOutcome::Accepted { .. } => "accepted",
            UpdateOutcome::Rejected { .. } => "rejected",
            UpdateOutcome::Reinitialized { .. } => "reinitialized",
            _ => "other",
        })
    }

    /// Drops the track (a new flight); the adapted noise and the learned bounce are kept.
    fn reset(&mut self) {
        self.est.reset();
    }

    /// The current estimate as a dict, or None.
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = self.current() else {
            return Ok(None);
        };
        let d = state_dict(py, &e.state)?;
        d.set_item("t_s", e.t_us as f64 * 1e-6)?;
        d.set_item("pos_sigma_m", e.pos_sigma_m)?;
        d.set_item("vel_sigma_m_s", e.vel_sigma_m_s)?;
        d.set_item("spin_sigma_rad_s", e.spin_sigma_rad_s)?;
        d.set_item("contact_left_s", e.contact_left_s)?;
        Ok(Some(d))
    }

    /// The estimator's quality measure as a dict.
    fn quality<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let q = self.est.quality();
        let d = PyDict::new(py);
        d.set_item("usable", q.usable())?;
        d.set_item("initialized", q.initialized)?;
        d.set_item("frames_used", q.frames_used)?;
        d.set_item("frames_rejected", q.frames_rejected)?;
        d.set_item("consecutive_rejections", q.consecutive_rejections)?;
        d.set_item("nis_mean", q.nis_mean)?;
        d.set_item("pos_sigma_m", q.pos_sigma_m)?;
        d.set_item("vel_sigma_m_s", q.vel_sigma_m_s)?;
        d.set_item("spin_sigma_rad_s", q.spin_sigma_rad_s)?;
        d.set_item("bounces_seen", self.est.bounces_seen())?;
        Ok(d)
    }

    /// The next bounce (`own_half`: the first on the robot's half, y < 0), or None.
    #[pyo3(signature = (own_half = true))]
    fn predict_bounce<'py>(
        &self,
        py: Python<'py>,
        own_half: bool,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = self.current() else {
            return Ok(None);
        };
        let which = if own_half {
            BounceSelector::OwnHalf
        } else {
            BounceSelector::Next
        };
        let t0 = e.t_us as f64 * 1e-6;
        let b = predict_bounce(&e.state, t0, self.est.model(), which, self.opts(&e))
            .map_err(|e| value_error(e.to_string()))?;
        let Some(b) = b else { return Ok(None) };
        let d = state_dict(py, &b.after)?;
        d.set_item("t_s", b.t_s)?;
        d.set_item("time_left_s", b.dt_s)?;
        d.set_item("point", arr(&b.point))?;
        d.set_item("velocity_before", arr(&b.before.vel))?;
        d.set_item("takeoff_t_s", b.takeoff_t_s)?;
        Ok(Some(d))
    }

    /// The crossing with the plane `axis = value_m` (`axis` "z" or "y"; `direction`
    /// "rising", "falling" or "either"; `after_own_bounce`: only after the robot's bounce).
    #[pyo3(signature = (axis, value_m, direction = "rising", after_own_bounce = true))]
    fn predict_crossing<'py>(
        &self,
        py: Python<'py>,
        axis: &str,
        value_m: f64,
        direction: &str,
        after_own_bounce: bool,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        if !value_m.is_finite() {
            return Err(value_error(format!(
                "value_m must be finite, got {value_m}"
            )));
        }
        let direction = named(
            "direction",
            direction,
            &[
                ("rising", Direction::Rising),
                ("falling", Direction::Falling),
                ("either", Direction::Either),
            ],
        )?;
        // Once the robot's bounce is behind the estimate, "after it" means from now on.
        let after = (after_own_bounce && !self.est.own_half_bounce_seen())
            .then_some(BounceSelector::OwnHalf);
        let plane = match axis {
            "z" => Plane::Height {
                z_m: value_m,
                direction,
                after,
            },
            "y" => Plane::Y {
                y_m: value_m,
                direction,
                after,
            },
            other => {
                return Err(value_error(format!(
                    "axis must be 'z' or 'y', got {other:?}"
                )));
            }
        };
        let Some(e) = self.current() else {
            return Ok(None);
        };
        let t0 = e.t_us as f64 * 1e-6;
        let c = predict_crossing(&e.state, t0, self.est.model(), plane, self.opts(&e))
            .map_err(|e| value_error(e.to_string()))?;
        let Some(c) = c else { return Ok(None) };
        let d = state_dict(py, &c.state)?;
        d.set_item("t_s", c.t_s)?;
        d.set_item("time_left_s", c.dt_s)?;
        d.set_item("bounces", c.bounces)?;
        Ok(Some(d))
    }
}

//! The estimator fed arbitrary observations, then asked for its estimate and predictions.
//! Checked: no panic; an estimate, when there is one, is finite; a prediction either an
//! error or finite.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use pingpong_core::ball::BallModel;
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong_core::math::{Mat3, Vec3};
use pingpong_core::predict::{BounceSelector, Plane, PredictOptions, predict_bounce, predict_crossing};

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let model = BallModel::<f64>::default();
    let Ok(mut est) = Estimator::<f64>::new(EstimatorParams::default(), model) else { return };
    let mut t_us: u64 = 1_000_000;
    for _ in 0..300 {
        if b.is_empty() {
            break;
        }
        let op = b.u8();
        t_us = match op & 3 {
            0 => t_us.saturating_add(u64::from(b.u16())),
            1 => t_us.saturating_sub(u64::from(b.u16())),
            _ => t_us.saturating_add(8_000),
        };
        let p = Vec3::new(b.real(2.0), b.real(3.0), b.real(1.5));
        let obs = if op & 4 == 4 {
            let s = Vec3::new(b.real(0.05), b.real(0.05), b.real(0.05));
            Observation::with_covariance(t_us, p, Mat3::from_diagonal(&s.component_mul(&s)))
        } else {
            Observation::new(t_us, p)
        };
        if let Ok(o) = obs {
            let _ = est.update(o);
        }
        if op & 8 == 8 {
            est.reset();
        }
        if let Some(e) = est.estimate() {
            let s = e.state;
            assert!(
                s.pos.iter().chain(s.vel.iter()).chain(s.spin.iter()).all(|x| x.is_finite()),
                "{e:?}"
            );
            let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
            if let Ok(Some(bn)) = predict_bounce(&s, 0.0, est.model(), BounceSelector::OwnHalf, opts) {
                assert!(bn.t_s.is_finite() && bn.point.iter().all(|x| x.is_finite()));
            }
            let plane = Plane::height_rising_after_own_bounce(0.25);
            if let Ok(Some(c)) = predict_crossing(&s, 0.0, est.model(), plane, opts) {
                assert!(c.dt_s.is_finite() && c.state.pos.iter().all(|x| x.is_finite()));
            }
            let _ = est.predict(t_us.saturating_add(u64::from(b.u16()) * 10));
        }
    }
});

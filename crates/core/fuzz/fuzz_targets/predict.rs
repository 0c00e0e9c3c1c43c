//! The predictions from an arbitrary ball state (any position, velocity and spin, finite or
//! not). Checked: no panic; a prediction is either an error or finite and in the future.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::math::Vec3;
use pingpong_core::predict::{BounceSelector, Plane, PredictOptions, predict_bounce, predict_crossing};

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let model = BallModel::<f64>::default();
    let s = BallState::new(
        Vec3::new(b.real(2.0), b.real(3.0), b.real(1.5)),
        Vec3::new(b.real(15.0), b.real(25.0), b.real(15.0)),
        Vec3::new(b.real(800.0), b.real(800.0), b.real(800.0)),
    );
    let t0 = b.real(10.0);
    let opts = PredictOptions::default();
    let which = match b.u8() % 3 {
        0 => BounceSelector::Next,
        1 => BounceSelector::OwnHalf,
        _ => BounceSelector::OpponentHalf,
    };
    if let Ok(Some(bn)) = predict_bounce(&s, t0, &model, which, opts) {
        assert!(bn.dt_s.is_finite() && bn.dt_s >= 0.0 && bn.point.iter().all(|x| x.is_finite()), "{bn:?}");
    }
    let plane = match b.u8() % 2 {
        0 => Plane::height_rising_after_own_bounce(b.real(1.0).abs()),
        _ => Plane::height_rising_after_own_bounce(0.25),
    };
    if let Ok(Some(c)) = predict_crossing(&s, t0, &model, plane, opts) {
        assert!(c.dt_s.is_finite() && c.dt_s >= 0.0 && c.state.pos.iter().all(|x| x.is_finite()), "{c:?}");
    }
});

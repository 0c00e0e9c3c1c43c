//! Links pingpong-core into a bare-metal image without a global allocator, exercising the
//! public entry points so that they are compiled and linked (`f32`, as on the firmware).
//! Any allocation in these paths fails the link ("no global memory allocator found").
#![no_std]
#![no_main]

use core::hint::black_box;
use pingpong_core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong_core::math::Vec3;
use pingpong_core::predict::{BounceSelector, Plane, PredictOptions, predict_bounce, predict_crossing};

fn rollout() -> f32 {
    let model = BallModel::<f32>::default();
    let s = BallState::new(
        Vec3::new(black_box(0.1), 1.2, 0.3),
        Vec3::new(0.0, -5.0, -1.0),
        Vec3::new(10.0, 0.0, 0.0),
    );
    let mut z = 0.0;
    if let Ok(r) = Rollout::new(s, 0.0, &model, RolloutOptions::default()) {
        for sample in r {
            z += sample.state.pos.z;
        }
    }
    z
}

fn track_and_predict() -> f32 {
    let model = BallModel::<f32>::default();
    let Ok(mut est) = Estimator::<f32>::new(EstimatorParams::default(), model) else {
        return 0.0;
    };
    for k in 0..20u64 {
        let t = k as f32 * 0.01;
        let pos = Vec3::new(black_box(0.1), 0.8 - 4.0 * t, 0.3 - 4.9 * t * t);
        if let Ok(obs) = Observation::new(1_000_000 + k * 10_000, pos) {
            let _ = black_box(est.update(obs));
        }
    }
    let Some(e) = est.estimate() else { return 0.0 };
    let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
    let plane = Plane::height_rising_after_own_bounce(0.25);
    let mut out = 0.0;
    if let Ok(Some(c)) = predict_crossing(&e.state, 0.0, &model, plane, opts) {
        out += c.dt_s;
    }
    if let Ok(Some(b)) = predict_bounce(&e.state, 0.0, &model, BounceSelector::OwnHalf, opts) {
        out += b.dt_s;
    }
    out
}

/// Entry point of the image (no runtime crate: this binary is only linked, never run).
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    loop {
        black_box(rollout());
        black_box(track_and_predict());
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

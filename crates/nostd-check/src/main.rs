//! Links pingpong-core into a bare-metal image without a global allocator, exercising the
//! public entry points so that they are compiled and linked (`f32`, as on the firmware).
#![no_std]
#![no_main]

use core::hint::black_box;
use pingpong_core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong_core::math::Vec3;

fn run() -> f32 {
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

/// Entry point of the image (no runtime crate: this binary is only linked, never run).
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    loop {
        black_box(run());
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

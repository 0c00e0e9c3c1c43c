//! pingpong firmware image: replays the embedded ball-frame recording (`frames.bin`, made
//! by `cargo run --example record_frames`) through the core's controller (`f32`) at 1 kHz
//! and prints the commands by semihosting; exits 0 when the replay completes.
#![no_std]
#![no_main]

use core::fmt::Write;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use pingpong_core::control::ControllerConfig;
use pingpong_core::control::replay::replay;

/// The recorded frames (see `pingpong_core::control::replay` for the format).
static FRAMES: &[u8] = include_bytes!("../frames.bin");

/// Semihosting stdout as a `fmt::Write` sink.
struct HostOut(hio::HostStream);

impl Write for HostOut {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.0.write_all(s.as_bytes()).map_err(|_| core::fmt::Error)
    }
}

#[entry]
fn main() -> ! {
    let Ok(stdout) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    };
    let mut out = HostOut(stdout);
    match replay(ControllerConfig::<f32>::default(), FRAMES, 1000, &mut out) {
        Ok(s) => {
            let _ = writeln!(
                out,
                "done frames={} ticks={} plans={} hits={}",
                s.frames, s.ticks, s.plans, s.hits
            );
            debug::exit(debug::EXIT_SUCCESS);
        }
        Err(_) => debug::exit(debug::EXIT_FAILURE),
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Reached only if the core panicked (it has no panicking paths by design; the release
/// build reports whether any panic path was linked at all: see `docs/firmware.md`).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

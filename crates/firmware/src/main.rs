//! pingpong firmware image: replays the embedded ball-frame recording (`frames.bin`, made
//! by `cargo run --example record_frames`) through the core's controller (`f32`) at 1 kHz
//! and prints the commands by semihosting; exits 0 when the replay completes.
#![no_std]
#![no_main]

use core::fmt::Write;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use pingpong_core::control::ControllerConfig;
use pingpong_core::control::replay::{replay, write_u64};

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
            // `write_u64`, not `writeln!`: no `core::fmt` machinery in the image.
            let summary = [
                ("done frames=", u64::from(s.frames)),
                (" ticks=", s.ticks),
                (" plans=", u64::from(s.plans)),
                (" hits=", u64::from(s.hits)),
            ];
            let _ = summary
                .iter()
                .try_for_each(|&(label, n)| {
                    out.write_str(label)?;
                    write_u64(&mut out, n)
                })
                .and_then(|()| out.write_str("\n"));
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

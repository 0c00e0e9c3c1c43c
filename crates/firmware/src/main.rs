//! pingpong firmware image: replays the embedded ball-frame recording (`frames.bin`, made
//! by `cargo run --example record_frames`) through the core's controller (`f32`) at 1 kHz
//! and prints the commands by semihosting, then its measurements (`measure.rs`): the stack's
//! high-water mark, the static RAM and the instructions per tick; exits 0 when the replay
//! completes.
#![no_std]
#![no_main]

mod measure;

use core::fmt::Write;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use pingpong_core::control::replay::{replay_on, write_u64};
use pingpong_core::control::{Controller, ControllerConfig};

/// The recorded frames (see `pingpong_core::control::replay` for the format).
static FRAMES: &[u8] = include_bytes!("../frames.bin");

/// Semihosting stdout as a `fmt::Write` sink.
struct HostOut(hio::HostStream);

impl Write for HostOut {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.0.write_all(s.as_bytes()).map_err(|_| core::fmt::Error)
    }
}

/// Writes `label`, `n` and `suffix` (no `write!`: no `core::fmt` machinery in the image).
fn write_labelled<W: Write>(out: &mut W, label: &str, n: u64, suffix: &str) -> core::fmt::Result {
    out.write_str(label)?;
    write_u64(out, n)?;
    out.write_str(suffix)
}

/// The controller and the tick meter, built in statics (`.bss`) by a function whose frame
/// is gone before the stack is painted: the high-water mark is the replay's own stack.
#[inline(never)]
fn setup() -> Option<(&'static mut Controller<f32>, &'static mut measure::Meter)> {
    let peripherals = cortex_m::Peripherals::take()?;
    let meter = cortex_m::singleton!(: measure::Meter = measure::Meter::new(peripherals.SYST))?;
    let controller = Controller::new(ControllerConfig::<f32>::default()).ok()?;
    let controller = cortex_m::singleton!(: Controller<f32> = controller)?;
    Some((controller, meter))
}

/// The replay self-test: `Err` on a failed replay or output.
fn self_test() -> Result<(), ()> {
    let (controller, meter) = setup().ok_or(())?;
    let mut out = HostOut(hio::hstdout()?);
    measure::paint_stack();
    let s = replay_on(controller, FRAMES, 1000, &mut out, meter).map_err(|_| ())?;
    let stack = measure::stack_high_water();
    let mut report = |out: &mut HostOut| -> core::fmt::Result {
        write_labelled(out, "done frames=", u64::from(s.frames), "")?;
        write_labelled(out, " ticks=", s.ticks, "")?;
        write_labelled(out, " plans=", u64::from(s.plans), "")?;
        write_labelled(out, " hits=", u64::from(s.hits), "\n")?;
        write_labelled(out, "stack high-water: ", stack as u64, " B\n")?;
        write_labelled(out, "static RAM: ", measure::static_ram() as u64, " B\n")?;
        meter.report(out)
    };
    report(&mut out).map_err(|_| ())
}

#[entry]
fn main() -> ! {
    match self_test() {
        Ok(()) => debug::exit(debug::EXIT_SUCCESS),
        Err(()) => debug::exit(debug::EXIT_FAILURE),
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Reached only if the core panicked (it has no panicking paths: `make test` fails when a
/// panic symbol is linked, `scripts/firmware_budget.sh`).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

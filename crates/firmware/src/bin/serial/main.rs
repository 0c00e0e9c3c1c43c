//! pingpong firmware, serial mode (issue 17): the controller in the loop over UART0. It
//! reads wire frames (`pingpong-wire`: `Hello`, `Frame`, `Tick`, `EStop`), runs the
//! device's message loop (`Controller<f32>` and `AxisDrivers<f32>`, lock-step: the host
//! drives time) and writes the answers (`Status`, `Strike`, `Commands`, `Event`). Bad bytes
//! are refused, counted and answered; the loop never stops. No allocator, no semihosting.
#![no_std]
#![no_main]

mod uart;

use cortex_m_rt::entry;
use pingpong_core::control::ControllerConfig;
use pingpong_wire::{Decoder, Device, MAX_FRAME, encode};

#[entry]
fn main() -> ! {
    let mut uart = uart::Uart::init();
    let mut decoder = Decoder::new();
    // The built-in configuration always hashes (`config_hash`); if it did not, the device
    // would not answer and the host's read would time out.
    let Ok(mut device) = Device::new(ControllerConfig::<f32>::default()) else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    let mut out = [0u8; MAX_FRAME];
    loop {
        let byte = uart.read_byte();
        if let Some(msg) = decoder.push(byte) {
            device.handle(msg, &mut |m| {
                // Every message the device sends is valid and fits MAX_FRAME.
                if let Ok(n) = encode(m, &mut out) {
                    uart.write_all(out.get(..n).unwrap_or(&[]));
                }
            });
        }
    }
}

/// Reached only if the core panicked (no panicking paths by design): stop, so that the
/// host's read times out and reports a hung device.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

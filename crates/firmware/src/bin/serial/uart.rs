//! The mps2-an386's CMSDK APB UART0 (ARM DDI0479C; QEMU's `cmsdk-apb-uart` model): 8N1,
//! a one-byte buffer each way. Transmit is polled; receive sleeps (`wfi`) until the RX
//! interrupt is pending, with interrupts masked (PRIMASK: no handler runs, `wfi` still
//! wakes), so that an idle core does not spin on the UART's registers.

use core::ptr::{read_volatile, write_volatile};

/// UART0's registers on the mps2-an386.
const BASE: usize = 0x4000_4000;
/// Received / transmitted byte.
const DATA: usize = BASE;
/// Bit 0: TX buffer full; bit 1: RX buffer full.
const STATE: usize = BASE + 0x04;
/// Bit 0: TX enable; bit 1: RX enable.
const CTRL: usize = BASE + 0x08;
/// Interrupt status, write 1 to clear; bit 1: RX.
const INTSTATUS: usize = BASE + 0x0c;
/// PCLK / baud rate, at least 16 (QEMU refuses to transmit below).
const BAUDDIV: usize = BASE + 0x10;

const TX_FULL: u32 = 1 << 0;
const RX_FULL: u32 = 1 << 1;
const TX_EN: u32 = 1 << 0;
const RX_EN: u32 = 1 << 1;
const RX_INTEN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;

/// UART0's RX interrupt: IRQ 0 on the mps2-an386 (its TX interrupt is IRQ 1).
#[derive(Clone, Copy)]
struct Uart0Rx;

// SAFETY: 0 is UART0 RX's interrupt number on this board, a valid NVIC line.
unsafe impl cortex_m::interrupt::InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        0
    }
}

/// The board's peripheral clock, Hz.
const PCLK_HZ: u32 = 25_000_000;
/// The line's rate (QEMU's chardev is not rate-limited; a board's line is).
pub const BAUD: u32 = 921_600;

/// UART0, enabled both ways.
pub struct Uart(());

fn read(reg: usize) -> u32 {
    // SAFETY: `reg` is one of UART0's word-aligned registers, mapped on this board; reads
    // of STATE have no side effect, a read of DATA takes the received byte.
    unsafe { read_volatile(reg as *const u32) }
}

fn write(reg: usize, v: u32) {
    // SAFETY: as in `read`; the writes below are the ones the TRM defines for these
    // registers.
    unsafe { write_volatile(reg as *mut u32, v) }
}

impl Uart {
    /// Sets the baud divider, enables TX, RX and the RX interrupt (masked by PRIMASK: it
    /// only wakes `wfi`).
    pub fn init() -> Self {
        cortex_m::interrupt::disable();
        write(BAUDDIV, PCLK_HZ / BAUD);
        write(CTRL, TX_EN | RX_EN | RX_INTEN);
        // SAFETY: PRIMASK is set above and never cleared, so unmasking the line in the NVIC
        // cannot run a handler; it only lets the pending RX interrupt end a `wfi`.
        unsafe { cortex_m::peripheral::NVIC::unmask(Uart0Rx) };
        Uart(())
    }

    /// Waits for the next received byte.
    pub fn read_byte(&mut self) -> u8 {
        loop {
            if read(STATE) & RX_FULL != 0 {
                return (read(DATA) & 0xff) as u8;
            }
            write(INTSTATUS, INT_RX);
            cortex_m::peripheral::NVIC::unpend(Uart0Rx);
            // A byte that came in since the check above sets the interrupt pending again,
            // and `wfi` returns at once.
            if read(STATE) & RX_FULL == 0 {
                cortex_m::asm::wfi();
            }
        }
    }

    /// Sends `bytes`, waiting while the TX buffer is full.
    pub fn write_all(&mut self, bytes: &[u8]) {
        for b in bytes {
            while read(STATE) & TX_FULL != 0 {
                core::hint::spin_loop();
            }
            write(DATA, u32::from(*b));
        }
    }
}

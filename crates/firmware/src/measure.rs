//! The image's own measurements (issue 16): the stack's high-water mark (the stack painted at
//! start, the untouched words counted after the replay), the static RAM (from the linker's
//! symbols) and the instructions of each controller tick (SysTick under QEMU's `-icount`).
//!
//! Under `qemu-system-arm -icount shift=0` virtual time advances 1 ns per guest instruction,
//! and the mps2-an386's SysTick, clocked from the 25 MHz system clock (`CLKSOURCE` = core),
//! counts once per 40 ns: one count is [`INSNS_PER_COUNT`] instructions (checked in
//! `docs/firmware.md` against a loop of known length). The counter is 24 bits, counting down
//! from its reload: a tick's count is the difference modulo 2²⁴, exact while one tick stays
//! under 2²⁴ counts (671 M instructions).

use core::fmt::Write;
use core::ptr::{addr_of, read_volatile, write_volatile};

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use pingpong_core::control::replay::{TickMeter, write_u64};

/// Guest instructions per SysTick count under `-icount shift=0` (1 ns each) with the
/// 25 MHz system clock.
pub const INSNS_PER_COUNT: u32 = 40;

/// SysTick's reload: the full 24 bits.
const RELOAD: u32 = 0x00FF_FFFF;

/// The word painted over the free stack.
const PAINT: u32 = 0x5AC3_5AC3;

unsafe extern "C" {
    /// The lowest address the stack may reach (cortex-m-rt: the end of the statics).
    static _stack_end: u32;
    /// The initial stack pointer (cortex-m-rt: the end of RAM).
    static _stack_start: u32;
    /// The start of `.data`, the first static in RAM.
    static __sdata: u32;
}

fn stack_bounds() -> (usize, usize) {
    // Only the addresses of the linker's symbols are used, never their contents.
    (
        addr_of!(_stack_end) as usize,
        addr_of!(_stack_start) as usize,
    )
}

/// Paints the free stack, from its lowest address to a little below the current stack
/// pointer, with [`PAINT`]. Call it first in `main`.
#[inline(never)]
pub fn paint_stack() {
    let (bottom, _) = stack_bounds();
    // 64 B of margin under this function's own frame.
    let top = (cortex_m::register::msp::read() as usize).saturating_sub(64);
    let mut p = bottom;
    while p < top {
        // SAFETY: `p` is word-aligned (cortex-m-rt aligns `_stack_end` to 4) and between the
        // end of the statics and the live stack: memory nothing else uses.
        unsafe { write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// The deepest the stack has been since [`paint_stack`], bytes: from its top down to the
/// lowest word no longer painted.
pub fn stack_high_water() -> usize {
    let (bottom, top) = stack_bounds();
    let mut p = bottom;
    // SAFETY: word-aligned addresses within the stack region (see `paint_stack`).
    while p < top && unsafe { read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    top - p
}

/// The statics in RAM (`.data`, `.bss`, `.uninit`), bytes.
pub fn static_ram() -> usize {
    let (end, _) = stack_bounds();
    end.saturating_sub(addr_of!(__sdata) as usize)
}

/// The frame ticks kept for the percentiles (the replay has 111 frames).
const FRAME_TICKS: usize = 256;

/// The idle ticks' histogram: one bin per SysTick count, up to `IDLE_BINS` counts
/// (20,480 instructions); longer ones only count toward the maximum and the total.
const IDLE_BINS: usize = 512;

/// The tick meter: SysTick around each controller tick, counts of the frame ticks kept in a
/// fixed array, of the idle ticks in a histogram (no allocation).
pub struct Meter {
    /// Owned: nothing else reconfigures the counter.
    _syst: SYST,
    started: u32,
    frames: [u32; FRAME_TICKS],
    n_frames: usize,
    /// Frame ticks beyond `FRAME_TICKS` (then the percentiles are of the first ones).
    frames_dropped: u32,
    idle: [u32; IDLE_BINS],
    idle_over: u32,
    idle_max: u32,
}

impl Meter {
    /// Starts SysTick free-running from the core clock, without its interrupt.
    pub fn new(mut syst: SYST) -> Self {
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        Self {
            _syst: syst,
            started: 0,
            frames: [0; FRAME_TICKS],
            n_frames: 0,
            frames_dropped: 0,
            idle: [0; IDLE_BINS],
            idle_over: 0,
            idle_max: 0,
        }
    }

    /// The counts elapsed since `start`, modulo 2²⁴ (SysTick counts down).
    fn elapsed(&self) -> u32 {
        self.started.wrapping_sub(SYST::get_current()) & RELOAD
    }

    /// Writes `tick instructions: frame p50 A p99 B max C; idle p50 D max E`.
    pub fn report<W: Write>(&mut self, out: &mut W) -> core::fmt::Result {
        let frames = self.frames.iter().take(self.n_frames);
        let n = frames.len();
        // Nearest rank: the smallest count with at least p % of the ticks at or below it
        // (no sort: n² comparisons, n ≤ 256).
        let rank = |p: usize| -> u32 {
            let k = (p * n).div_ceil(100);
            frames
                .clone()
                .filter(|&&v| frames.clone().filter(|&&x| x <= v).count() >= k)
                .min()
                .copied()
                .unwrap_or(0)
        };
        let (f50, f99, fmax) = (rank(50), rank(99), rank(100));
        let idle_n: u32 = self.idle.iter().sum::<u32>() + self.idle_over;
        let mut seen = 0u32;
        let mut idle50 = None;
        for (count, &k) in (0u32..).zip(self.idle.iter()) {
            seen += k;
            if 2 * seen >= idle_n && idle50.is_none() {
                idle50 = Some(count);
            }
        }
        let idle50 = idle50.unwrap_or(self.idle_max);
        let insns = |c: u32| u64::from(c) * u64::from(INSNS_PER_COUNT);
        let parts = [
            ("tick instructions: frame p50 ", insns(f50)),
            (" p99 ", insns(f99)),
            (" max ", insns(fmax)),
            ("; idle p50 ", insns(idle50)),
            (" max ", insns(self.idle_max)),
        ];
        for (label, value) in parts {
            out.write_str(label)?;
            write_u64(out, value)?;
        }
        out.write_char('\n')?;
        if self.frames_dropped > 0 {
            out.write_str("tick instructions: frame ticks beyond the array: ")?;
            write_u64(out, u64::from(self.frames_dropped))?;
            out.write_char('\n')?;
        }
        Ok(())
    }
}

impl TickMeter for Meter {
    fn start(&mut self) {
        self.started = SYST::get_current();
    }

    fn stop(&mut self, frame: bool) {
        let c = self.elapsed();
        if frame {
            match self.frames.get_mut(self.n_frames) {
                Some(slot) => {
                    *slot = c;
                    self.n_frames += 1;
                }
                None => self.frames_dropped += 1,
            }
        } else {
            self.idle_max = self.idle_max.max(c);
            match usize::try_from(c).ok().and_then(|i| self.idle.get_mut(i)) {
                Some(bin) => *bin += 1,
                None => self.idle_over += 1,
            }
        }
    }
}

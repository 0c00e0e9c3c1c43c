//! Reading the fuzzer's bytes as the core's inputs: each number is either a plausible value
//! (a scaled integer within the arena) or a raw f64 bit pattern (NaN, ±∞, 1e300, subnormals),
//! chosen by a selector byte, so both the physics and the guards get exercised.

pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    #[allow(dead_code)] // not every target reads until the end
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }

    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        u64::from_le_bytes(b)
    }

    /// A value within ±`scale` most of the time; a raw bit pattern when the selector says so.
    pub fn real(&mut self, scale: f64) -> f64 {
        if self.u8() < 16 {
            f64::from_bits(self.u64())
        } else {
            f64::from(self.u16() as i16) / f64::from(i16::MAX) * scale
        }
    }
}

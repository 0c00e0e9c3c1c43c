//! A small seeded PRNG (xoshiro256++ seeded through SplitMix64) and the draws the world
//! needs: uniform, Gaussian (Box–Muller), Bernoulli, a unit vector.
//!
//! Own code rather than `rand` so that the streams are value-stable forever: a seed gives
//! the same trial on every build and every dependency update. Each subsystem (physics
//! draw, vision, launcher, opponent) gets its own [`Stream`] derived from the trial seed,
//! so changing one subsystem's configuration never shifts another's random numbers.

use pingpong_core::math::Vec3;

/// The independent random streams of a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The per-trial physics parameters (restitution, friction, drag, …).
    Physics = 1,
    /// Camera noise, drops, outliers, jitter.
    Vision = 2,
    /// The parametric launcher.
    Launcher = 3,
    /// The opponent's returns.
    Opponent = 4,
    /// The extra noise of replayed camera frames.
    Replay = 5,
}

/// xoshiro256++ (Blackman & Vigna), 2^256 − 1 period.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// A generator seeded from `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let s = [
            splitmix64(&mut x),
            splitmix64(&mut x),
            splitmix64(&mut x),
            splitmix64(&mut x),
        ];
        Self { s }
    }

    /// The generator of `stream` for the trial `seed`.
    pub fn stream(seed: u64, stream: Stream) -> Self {
        let mut x = seed ^ (stream as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
        Self::new(splitmix64(&mut x))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)` (`lo` when `hi <= lo`).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            // Keep the stream aligned: one draw per call whatever the range.
            let _ = self.next_u64();
            return lo;
        }
        lo + (hi - lo) * self.uniform()
    }

    /// `true` with probability `p` (one draw whatever `p`).
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A standard normal draw (Box–Muller; two uniforms per call, the second variate is
    /// discarded so that every call consumes the same amount of the stream).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }

    /// A normal draw with standard deviation `sigma`.
    pub fn gauss(&mut self, sigma: f64) -> f64 {
        sigma * self.normal()
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> Vec3<f64> {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, core::f64::consts::TAU);
        let rho = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(rho * phi.cos(), rho * phi.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_streams_differ() {
        let mut a = Rng::stream(7, Stream::Vision);
        let mut b = Rng::stream(7, Stream::Vision);
        let mut c = Rng::stream(7, Stream::Physics);
        let va: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let vb: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        let vc: Vec<u64> = (0..8).map(|_| c.next_u64()).collect();
        assert_eq!(va, vb);
        assert_ne!(va, vc);
    }

    #[test]
    fn value_stable() {
        // Pinned: a change here changes every seeded trial.
        let mut r = Rng::new(0);
        assert_eq!(r.next_u64(), 0x53175d61490b23df);
    }

    #[test]
    fn moments() {
        let mut r = Rng::new(42);
        let n = 200_000;
        let (mut s, mut s2, mut u) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let x = r.normal();
            s += x;
            s2 += x * x;
            u += r.uniform();
        }
        let n = n as f64;
        assert!((s / n).abs() < 0.01);
        assert!((s2 / n - 1.0).abs() < 0.01);
        assert!((u / n - 0.5).abs() < 0.005);
        let v = r.unit_vector();
        assert!((v.norm() - 1.0).abs() < 1e-12);
    }
}

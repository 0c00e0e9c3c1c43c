//! Test support shared by the workspace's tests: compiled for the core's own tests and,
//! with the `testing` feature, for the other crates' (`pingpong-sim` enables it for its
//! dev builds only); never in a product build.
//!
//! - [`NET_SKIMMERS`] and [`at_net_gap`]: balls whose free flight passes the net box at a set
//!   gap, in the regions where the box grown by the radius and the true rounded shape differ;
//! - `Rng` (the core's own tests only): the one seeded PRNG of the unit tests.

use crate::ball::{BallParams, BallState, Table, rk4_step};
use crate::math::Vec3;

/// A ball that skims the net: a start (frame T, no spin) and `y_in_box`, the y at which its
/// centre is within r of both planes of the skimmed edge (that point of the path lies inside
/// the net box grown by r).
#[derive(Clone, Copy, Debug)]
pub struct NetSkimmer {
    /// What it skims.
    pub name: &'static str,
    /// Start position, m, and velocity, m/s (frame T).
    pub pos: [f64; 3],
    /// See `pos`.
    pub vel: [f64; 3],
    /// See the type's docs, m.
    pub y_in_box: f64,
}

impl NetSkimmer {
    /// The start as a ball state (no spin).
    pub fn state(&self) -> BallState<f64> {
        BallState::new(Vec3::from(self.pos), Vec3::from(self.vel), Vec3::zeros())
    }
}

/// Three skimmers: over the far top edge (dropping, 45° at the net), over the near top edge
/// (rising, e.g. a low return's way up), over the top corner beside the end of the net
/// (14 mm out along x).
pub const NET_SKIMMERS: [NetSkimmer; 3] = [
    NetSkimmer {
        name: "far top edge",
        pos: [0.2, 0.6, 0.45],
        vel: [0.0, -5.0, -1.8],
        y_in_box: -0.015,
    },
    NetSkimmer {
        name: "near top edge",
        pos: [-0.3, 0.3, 0.04],
        vel: [0.0, -5.0, 2.5],
        y_in_box: 0.015,
    },
    NetSkimmer {
        name: "top corner",
        pos: [0.915 + 0.014, 0.6, 0.1],
        vel: [0.0, -6.0, 0.98],
        y_in_box: 0.0,
    },
];

/// The smallest distance from the centre to the net box along the free flight from `s`
/// (no obstacles; 10 µs RK4 steps in f64, until y < −0.3 m or 0.6 s), m.
pub fn closest_to_net(s: &BallState<f64>, ball: &BallParams<f64>, table: &Table<f64>) -> f64 {
    let mut x = *s;
    let mut best = f64::INFINITY;
    for _ in 0..60_000 {
        best = best.min(table.net_distance_sq(&x.pos).sqrt());
        if x.pos.y < -0.3 {
            break;
        }
        x = rk4_step(&x, 1e-5, ball);
    }
    best
}

/// `s` moved up or down so that its free flight passes at `gap` from the net box (bisection
/// on the start height, −0.1 to +0.3 m, to 1e-8 m of the gap); `None` when that range does
/// not bracket the gap.
pub fn at_net_gap(
    mut s: BallState<f64>,
    ball: &BallParams<f64>,
    table: &Table<f64>,
    gap: f64,
) -> Option<BallState<f64>> {
    let (mut lo, mut hi) = (s.pos.z - 0.1, s.pos.z + 0.3);
    let mut f = |z: f64| {
        s.pos.z = z;
        closest_to_net(&s, ball, table) - gap
    };
    if !(f(lo) < 0.0 && f(hi) > 0.0) {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    s.pos.z = 0.5 * (lo + hi);
    ((closest_to_net(&s, ball, table) - gap).abs() < 1e-8).then_some(s)
}

/// A seeded, deterministic PRNG for the core's unit tests (xorshift64*; Vigna 2016, "An
/// experimental exploration of Marsaglia's xorshift generators, scrambled"): the generator
/// the property tests were written and tuned with, so that the same seed gives the very same
/// cases as before it was shared. Core tests only (it uses `std`'s float functions);
/// integration tests use `rand_xoshiro`.
#[cfg(test)]
pub struct Rng(u64);

#[cfg(test)]
impl Rng {
    /// The generator whose state is `seed` (non-zero).
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in `[lo, hi)` (`0 < lo < hi`).
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Integer in `lo..=hi_incl` (modulo draw).
    pub fn int(&mut self, lo: u32, hi_incl: u32) -> u32 {
        lo + (self.next_u64() % u64::from(hi_incl - lo + 1)) as u32
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A standard normal draw (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.unit().max(1e-300), self.unit());
        (-2.0 * u.ln()).sqrt() * (2.0 * core::f64::consts::PI * v).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallModel;

    #[test]
    fn seeded_and_in_range() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        assert_eq!(a.next_u64(), b.next_u64());
        assert_ne!(Rng::new(8).next_u64(), Rng::new(7).next_u64());
        for _ in 0..1000 {
            let u = a.range(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&u));
            let l = a.log_range(1e-3, 1.0);
            assert!((1e-3..1.0).contains(&l));
            assert!((4..=9).contains(&a.int(4, 9)));
            assert!(a.normal().is_finite());
        }
        assert!(!a.chance(0.0) && a.chance(1.0));
    }

    #[test]
    fn the_skimmers_are_placed_at_their_gap() {
        let m = BallModel::<f64>::default();
        for k in NET_SKIMMERS {
            let s = at_net_gap(k.state(), &m.ball, &m.table, 0.021).expect(k.name);
            assert!((closest_to_net(&s, &m.ball, &m.table) - 0.021).abs() < 1e-8);
            assert_eq!(
                (s.pos.x, s.pos.y, s.vel),
                (k.pos[0], k.pos[1], k.state().vel)
            );
        }
        // A gap no start height in range gives.
        let far = at_net_gap(NET_SKIMMERS[0].state(), &m.ball, &m.table, 5.0);
        assert!(far.is_none());
    }
}

//! Test support shared by the workspace's tests: compiled for the core's own tests and,
//! with the `testing` feature, for the other crates' (`pingpong-sim` enables it for its
//! dev builds only); never in a product build.
//!
//! - [`NET_SKIMMERS`] and [`at_net_gap`]: balls whose free flight passes the net box at a set
//!   gap, in the regions where the box grown by the radius and the true rounded shape differ.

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallModel;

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

//! The table-bounce impact map with spin (hollow shell).

use super::params::{BallParams, BounceParams};
use super::state::BallState;
use crate::math::{Real, Vec2, Vec3};

/// The state just after an impact on the table top, from the state just before it
/// (the ball touching the top, `vel.z < 0`).
///
/// Slip of the contact point `u = v_T + λ r (−ω_y, ω_x)`;
/// `α = min(μ (1+e) |v_z| / |u|, α_max)`; `v_T' = v_T − α u`; `v_z' = −e v_z`;
/// `Δω = (m λ r / I) (P_y, −P_x, 0)` with `P = −α u` and `I = 2/3 m r²`
/// (`docs/physics.md`, impact map). Position is unchanged; ω_z is unchanged.
/// A ball moving up (`vel.z ≥ 0`) is returned unchanged.
pub fn table_bounce<T: Real>(
    s: &BallState<T>,
    ball: &BallParams<T>,
    bounce: &BounceParams<T>,
) -> BallState<T> {
    if s.vel.z >= T::zero() {
        return *s;
    }
    let r = ball.radius_m;
    let lr = bounce.lever * r;
    let u = Vec2::new(s.vel.x - lr * s.spin.y, s.vel.y + lr * s.spin.x);
    let slip = u.norm();
    let vz_in = -s.vel.z;
    let alpha = if slip > T::default_epsilon() {
        let a = bounce.friction * (T::one() + bounce.restitution) * vz_in / slip;
        a.min(bounce.alpha_max)
    } else {
        T::zero()
    };
    let impulse = u * (-alpha); // tangential impulse per unit mass, m/s
    let k = ball.mass_kg * lr / ball.inertia_kg_m2();
    BallState {
        pos: s.pos,
        vel: Vec3::new(s.vel.x + impulse.x, s.vel.y + impulse.y, bounce.restitution * vz_in),
        spin: Vec3::new(s.spin.x + k * impulse.y, s.spin.y - k * impulse.x, s.spin.z),
    }
}

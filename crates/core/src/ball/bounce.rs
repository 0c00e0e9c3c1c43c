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
        vel: Vec3::new(
            s.vel.x + impulse.x,
            s.vel.y + impulse.y,
            bounce.restitution * vz_in,
        ),
        spin: Vec3::new(s.spin.x + k * impulse.y, s.spin.y - k * impulse.x, s.spin.z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::lit;

    fn state<T: Real>(v: [f64; 3], w: [f64; 3]) -> BallState<T> {
        let f = |a: [f64; 3]| Vec3::new(lit::<T>(a[0]), lit(a[1]), lit(a[2]));
        BallState::new(Vec3::new(T::zero(), T::zero(), lit(0.02)), f(v), f(w))
    }

    fn vertical_impact_only_reverses_vz<T: Real>() {
        let (b, p) = (BallParams::<T>::default(), BounceParams::<T>::default());
        let out = table_bounce(&state::<T>([0.0, 0.0, -3.0], [0.0; 3]), &b, &p);
        assert_eq!(out.vel.x, T::zero());
        assert_eq!(out.vel.y, T::zero());
        assert!((out.vel.z - p.restitution * lit(3.0)).abs() < lit(1e-6));
        assert_eq!(out.spin, Vec3::zeros());
    }

    #[test]
    fn vertical_impact_f64() {
        vertical_impact_only_reverses_vz::<f64>();
    }

    #[test]
    fn vertical_impact_f32() {
        vertical_impact_only_reverses_vz::<f32>();
    }

    #[test]
    fn sliding_ball_slows_and_gains_topspin() {
        let (b, p) = (BallParams::<f64>::default(), BounceParams::<f64>::default());
        let out = table_bounce(&state::<f64>([0.0, -5.0, -3.0], [0.0; 3]), &b, &p);
        // Friction-limited: α = μ(1+e)|v_z|/|u| = 0.0997·1.9736·3/5 = 0.118 < α_max.
        let alpha = 0.0997 * 1.9736 * 3.0 / 5.0;
        assert!((out.vel.y - (-5.0 * (1.0 - alpha))).abs() < 1e-12);
        // Rolling toward −y means ω_x > 0 (contact point at rest: v_y + r ω_x = 0).
        assert!(out.spin.x > 0.0);
        // Δω_x = (m λ r / I) P_y with P_y = 5 α.
        let k = 0.935 * 0.02 / (2.0 / 3.0 * 0.02 * 0.02);
        assert!((out.spin.x - k * 5.0 * alpha).abs() < 1e-9);
    }

    #[test]
    fn tangential_impulse_never_exceeds_alpha_max() {
        let (b, p) = (BallParams::<f64>::default(), BounceParams::<f64>::default());
        // Slow slip, hard vertical impact: μ(1+e)|v_z|/|u| = 0.98 is capped at α_max.
        let s = state::<f64>([0.0, -1.0, -5.0], [0.0; 3]);
        let out = table_bounce(&s, &b, &p);
        assert!((out.vel.y + (1.0 - p.alpha_max)).abs() < 1e-12);
    }

    #[test]
    fn real_flights_preset_validates_and_keeps_less_speed() {
        let m = crate::ball::BallModel::<f64>::real_flights_125hz();
        assert_eq!(m.validate(), Ok(()));
        // A typical real incoming ball (docs/ball-physics.md): 3.6 m/s along, 3.1 m/s down.
        let s = state::<f64>([0.0, -3.6, -3.1], [0.0; 3]);
        let d = table_bounce(&s, &m.ball, &BounceParams::default());
        let r = table_bounce(&s, &m.ball, &m.bounce);
        assert!(
            r.vel.y.abs() < d.vel.y.abs() && r.vel.z < d.vel.z,
            "{r:?} {d:?}"
        );
        assert!((r.vel.z - 0.8752 * 3.1).abs() < 1e-12);
    }

    #[test]
    fn rising_ball_is_unchanged() {
        let (b, p) = (BallParams::<f64>::default(), BounceParams::<f64>::default());
        let s = state::<f64>([1.0, -2.0, 0.5], [3.0, 4.0, 5.0]);
        assert_eq!(table_bounce(&s, &b, &p), s);
    }
}

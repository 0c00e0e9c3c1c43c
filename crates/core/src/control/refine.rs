//! The strike refinement: the selected strike's paddle state with the ball's spin and the
//! paddle's thickness, before it is planned.
//!
//! The strategies ([`crate::strike`]) choose the strike point and the desired outgoing
//! velocity, and invert the racket map without spin: a ball without spin leaving without
//! spin. With a grip κ > 0 the rubber acts on the slip of the *contact point*, which the
//! ball's spin shifts, and the same friction impulse spins the ball up. For a hollow ball
//! (`I = 2/3 m r²`) hit on a face of unit normal N moving at V, with `u = I − V`,
//! `s = u − (u·N)N − r ω × N` the contact point's slip and `P = −κ s` the tangential
//! impulse per unit mass:
//!
//! ```text
//! O  = I − (1 + ε)(u·N) N + P  = I + (1+ε) N Nᵀ(V − I) + κ (I₃ − N Nᵀ)(V − I) + κ r ω × N
//! ω' = ω + (3 / 2r) P × N
//! ```
//!
//! (κ = 2/5 leaves the ball rolling on the face: its slip after the hit is `(1 − 5κ/2) s`.)
//! Without spin this is exactly [`racket_hit`](crate::strike::racket_hit)'s map. The
//! refinement:
//! 1. re-solves the paddle state for the predicted incoming spin: [`racket_for`] with the
//!    target `O − κ r ω × N`, iterated on N ([`racket_for_spin`]);
//! 2. predicts the outgoing spin ω' of that hit ([`hit_with_spin`]) and, with the exact
//!    outgoing solver, re-solves the outgoing velocity to the landing target for a ball
//!    leaving with ω' (Magnus bends a return with 70 rad/s of backspin by tens of cm), then
//!    the paddle state again — twice;
//! 3. checks the wrist travel and the rail speeds;
//! 4. places the paddle centre `paddle_offset_m` (ball radius + half the paddle's
//!    thickness) behind the predicted ball centre along N, so that the face meets the ball
//!    at the strike time.
//!
//! With κ = 0 (the mirror law) steps 1–2 change nothing and are skipped.

use super::config::ControllerConfig;
use crate::ball::BallState;
use crate::math::{Real, Vec3, lit};
use crate::robot::AXES;
use crate::strike::{
    OutgoingMethod, PaddleState, RacketParams, ShotPhysics, ShotRequest, Strike, StrikeError,
    outgoing_velocity_exact, racket_for,
};

/// Fixed-point iterations of the spin-aware racket inverse (the spin's share, κ r |ω| ≈
/// 1 m/s, is small against the velocity change of ≈ 10 m/s: three agree to < 1e-4 m/s).
pub const SPIN_ITERATIONS: usize = 3;

/// Re-solves of the outgoing velocity with the predicted outgoing spin.
pub const OUTGOING_ITERATIONS: usize = 2;

/// The strike as it is planned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefinedStrike<T: Real> {
    /// Paddle centre and wrist angles `[X, Y, Z, S, P]` at the hit (frame M).
    pub pose: [T; AXES],
    /// The paddle state (normal, velocity, S, P).
    pub paddle: PaddleState<T>,
    /// The desired outgoing velocity (frame T), m/s.
    pub outgoing_velocity: Vec3<T>,
    /// The predicted spin of the return, rad/s.
    pub outgoing_spin: Vec3<T>,
}

/// The ball's velocity and spin after a hit (see the module docs) of the ball `ball` by a
/// face of unit normal `normal` moving at `paddle_velocity`, ball radius `radius_m`.
pub fn hit_with_spin<T: Real>(
    ball: &BallState<T>,
    paddle_velocity: &Vec3<T>,
    normal: &Vec3<T>,
    racket: &RacketParams<T>,
    radius_m: T,
) -> (Vec3<T>, Vec3<T>) {
    let u = ball.vel - paddle_velocity;
    let un = u.dot(normal);
    let slip = u - normal * un - ball.spin.cross(normal) * radius_m;
    let p = slip * -racket.grip;
    let out = ball.vel - normal * ((T::one() + racket.restitution) * un) + p;
    let spin = ball.spin + p.cross(normal) * (lit::<T>(1.5) / radius_m);
    (out, spin)
}

/// The paddle state that sends a ball of velocity `v_in` and spin `spin` out at `v_out`
/// under the spin-aware map (see the module docs); [`racket_for`] when κ = 0.
pub fn racket_for_spin<T: Real>(
    v_in: &Vec3<T>,
    spin: &Vec3<T>,
    v_out: &Vec3<T>,
    racket: &RacketParams<T>,
    radius_m: T,
) -> Result<PaddleState<T>, StrikeError> {
    let mut paddle = racket_for(v_in, v_out, racket)?;
    if racket.grip == T::zero() || spin.iter().all(|w| *w == T::zero()) {
        return Ok(paddle);
    }
    let k = racket.grip * radius_m;
    for _ in 0..SPIN_ITERATIONS {
        let shift = spin.cross(&paddle.normal) * k;
        paddle = racket_for(v_in, &(v_out - shift), racket)?;
    }
    Ok(paddle)
}

/// Refines a selected strike (see the module docs). Errors: the racket inverse's, an
/// outgoing velocity that the exact solver finds infeasible with the predicted spin, and
/// [`StrikeError::Infeasible`] for a refined paddle beyond the wrist travel or a rail's
/// speed limit.
pub fn refine_strike<T: Real>(
    cfg: &ControllerConfig<T>,
    s: &Strike<T>,
) -> Result<RefinedStrike<T>, StrikeError> {
    let racket = &cfg.select.racket;
    let r = cfg.model.ball.radius_m;
    let ball = &s.ball;
    let mut out = s.outgoing_velocity;
    let mut paddle = s.paddle;
    let mut spin_out = Vec3::zeros();
    if racket.grip > T::zero() {
        paddle = racket_for_spin(&ball.vel, &ball.spin, &out, racket, r)?;
        spin_out = hit_with_spin(ball, &paddle.velocity, &paddle.normal, racket, r).1;
        if cfg.select.outgoing == OutgoingMethod::Exact {
            let physics = ShotPhysics::from_ball(&cfg.model.ball);
            let req = ShotRequest::new(ball.pos, cfg.target.point_xy_m, cfg.target.speed_xy_mps);
            for _ in 0..OUTGOING_ITERATIONS {
                let flight = cfg.select.exact.flight.with_spin(spin_out);
                let opts = cfg
                    .select
                    .exact
                    .with_flight(flight)
                    .with_initial_velocity(Some(out));
                match outgoing_velocity_exact(&req, &physics, opts) {
                    Ok(shot) => out = shot.velocity,
                    // Not converged from the spin-free solution: keep it.
                    Err(StrikeError::NotConverged(_)) => break,
                    Err(e) => return Err(e),
                }
                paddle = racket_for_spin(&ball.vel, &ball.spin, &out, racket, r)?;
                spin_out = hit_with_spin(ball, &paddle.velocity, &paddle.normal, racket, r).1;
            }
        }
        let lim = &cfg.limits;
        if !lim.s().contains(paddle.yaw_rad, T::zero())
            || !lim.p().contains(paddle.pitch_rad, T::zero())
        {
            return Err(StrikeError::Infeasible(
                "refined paddle beyond the wrist travel",
            ));
        }
        let v = &paddle.velocity;
        if v.x.abs() > lim.x().vel_max || v.y.abs() > lim.y().vel_max || v.z.abs() > lim.z().vel_max
        {
            return Err(StrikeError::Infeasible(
                "refined paddle velocity beyond a rail's speed limit",
            ));
        }
    }
    let p = s.pos_robot_m() - paddle.normal * cfg.paddle_offset_m;
    Ok(RefinedStrike {
        pose: [p.x, p.y, p.z, paddle.yaw_rad, paddle.pitch_rad],
        paddle,
        outgoing_velocity: out,
        outgoing_spin: spin_out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strike::racket_hit;

    fn ball() -> BallState<f64> {
        BallState::new(
            Vec3::new(0.1, -0.9, 0.25),
            Vec3::new(0.3, -4.2, 1.4),
            Vec3::new(120.0, -20.0, 10.0),
        )
    }

    /// Without spin the map is the core's racket map; with κ = 2/5 the ball leaves rolling.
    #[test]
    fn forward_map_matches_the_racket_map_and_rolls() {
        let racket = RacketParams::new(0.8).with_grip(0.4);
        let n = Vec3::new(0.1, 0.98, -0.05).normalize();
        let v = Vec3::new(0.1, 1.5, 0.05);
        let mut b = ball();
        b.spin = Vec3::zeros();
        let (o, _) = hit_with_spin(&b, &v, &n, &racket, 0.02);
        let expect = racket_hit(&b.vel, &nalgebra::Unit::new_normalize(n), &v, &racket);
        assert!((o - expect).norm() < 1e-12, "{o:?} vs {expect:?}");
        let b = ball();
        let (o, w) = hit_with_spin(&b, &v, &n, &racket, 0.02);
        let u = o - v;
        let slip = u - n * u.dot(&n) - w.cross(&n) * 0.02;
        assert!(slip.norm() < 1e-12, "slip after the hit {slip:?}");
    }

    /// The spin-aware inverse hits the requested outgoing velocity under the spin-aware map.
    #[test]
    fn inverse_with_spin_round_trips() {
        let racket = RacketParams::new(0.8).with_grip(0.4);
        let b = ball();
        let want = Vec3::new(-0.2, 5.1, 1.4);
        let p = racket_for_spin(&b.vel, &b.spin, &want, &racket, 0.02).expect("solvable");
        let (o, _) = hit_with_spin(&b, &p.velocity, &p.normal, &racket, 0.02);
        assert!((o - want).norm() < 1e-4, "{o:?} vs {want:?}");
        // The spin-free inverse misses by about κ r |ω × N|.
        let p0 = racket_for(&b.vel, &want, &racket).expect("solvable");
        let (o0, _) = hit_with_spin(&b, &p0.velocity, &p0.normal, &racket, 0.02);
        assert!((o0 - want).norm() > 0.5, "{o0:?}");
        // κ = 0: the plain inverse.
        let mirror = RacketParams::new(0.8);
        let a = racket_for_spin(&b.vel, &b.spin, &want, &mirror, 0.02).expect("solvable");
        let c = racket_for(&b.vel, &want, &mirror).expect("solvable");
        assert_eq!(a, c);
    }

    #[test]
    fn f32_inverse_with_spin() {
        let racket = RacketParams::<f32>::new(0.8).with_grip(0.4);
        let b = BallState::new(
            Vec3::new(0.1f32, -0.9, 0.25),
            Vec3::new(0.3, -4.2, 1.4),
            Vec3::new(120.0, -20.0, 10.0),
        );
        let want = Vec3::new(-0.2f32, 5.1, 1.4);
        let p = racket_for_spin(&b.vel, &b.spin, &want, &racket, 0.02).expect("solvable");
        let (o, _) = hit_with_spin(&b, &p.velocity, &p.normal, &racket, 0.02);
        assert!((o - want).norm() < 1e-3, "{o:?} vs {want:?}");
    }
}

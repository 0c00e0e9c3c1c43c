//! The strike refinement: the selected strike's paddle state with the ball's spin and the
//! paddle's thickness, before it is planned.
//!
//! The strategies ([`crate::strike`]) choose the strike point and the desired outgoing
//! velocity, and invert the racket map without spin: a ball without spin leaving without
//! spin. With a grip κ > 0 the ball's spin shifts the slip of the contact point and the same
//! friction impulse spins the ball up (the racket's physics: [`crate::strike::racket`],
//! "Spin"). The refinement:
//! 1. re-solves the paddle state for the predicted incoming spin ([`racket_for_spin`]);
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
use crate::math::{Real, Vec3};
use crate::robot::AXES;
use crate::strike::{
    OutgoingMethod, PaddleState, ShotPhysics, ShotRequest, Strike, StrikeError,
    check_paddle_limits, hit_with_spin, outgoing_velocity_exact, racket_for_spin,
};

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

/// Refines a selected strike (see the module docs). Errors: the racket inverse's, an
/// outgoing velocity that the exact solver finds infeasible with the predicted spin, and
/// [`check_paddle_limits`]'s for the refined paddle.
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
                    .with_initial_velocity(Some(out))
                    .with_landing_jacobian(false);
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
        check_paddle_limits(&paddle, &cfg.limits)?;
    }
    let p = s.pos_robot_m() - paddle.normal * cfg.paddle_offset_m;
    Ok(RefinedStrike {
        pose: [p.x, p.y, p.z, paddle.yaw_rad, paddle.pitch_rad],
        paddle,
        outgoing_velocity: out,
        outgoing_spin: spin_out,
    })
}

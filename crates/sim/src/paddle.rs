//! The paddle: a 15 cm disc (a thin parry cylinder on the gantry's P link) and the rubber's
//! impact model.
//!
//! # Contact
//! Each ball sub-step, the ball (a parry sphere, r = 20 mm, moving linearly over the
//! sub-step) is cast against the paddle moving rigidly from its rapier pose at the start of
//! the world step to the pose at its end (`cast_shapes_nonlinear`, constant linear and
//! angular velocity over the step). At the time of impact the contact normal `n` is taken
//! from the geometry (ball centre minus its closest point on the disc), and the hit is
//! classified as the front face (+y of the disc, toward the opponent at S = P = 0), the
//! back face or the rim. A hit is applied only while the ball approaches the paddle
//! (`(v − v_p)·n < 0`), so a ball leaving the rubber is never hit twice by the same
//! contact. The ball's reaction on the paddle (2.7 g against ≥ 0.2 kg on a driven joint) is
//! neglected.
//!
//! # Rubber impact model (the table's impact map, on a moving, tilted surface)
//! With `v_p` the velocity of the paddle's surface at the contact point, `u = v − v_p`,
//! `u_n = u·n`, the slip of the ball's contact point `s = (u − u_n n) − r ω × n`:
//!
//! ```text
//! α = min(μ (1 + ε) |u_n| / |s|, α_max)      P = −α s   (tangential impulse per unit mass)
//! v' = v − (1 + ε) u_n n + P                  ω' = ω + (m r / I) (P × n),  I = 2/3 m r²
//! ```
//!
//! ε is the rubber's restitution, μ its friction, α_max = 2/5 the rolling limit of a hollow
//! shell (at α = 2/5 the slip after the hit is zero). Friction both changes the outgoing
//! velocity and creates spin. For a ball without spin this is exactly the core's racket map
//! `O = I + (1+ε) N Nᵀ(V − I) + κ (I₃ − N Nᵀ)(V − I)` with grip κ = α: with the default
//! rubber (ε 0.80, μ 0.6, α_max 0.4) most strokes reach the rolling limit, κ = 0.4.
//! Incoming spin moves the slip, which the core's map does not see.

use rapier3d::parry::query::{NonlinearRigidMotion, cast_shapes_nonlinear};
use rapier3d::parry::shape::{Ball, Cylinder};
use rapier3d::prelude::{Pose, Vector};

use pingpong_core::ball::{BallParams, BallState};
use pingpong_core::math::Vec3;

use crate::config::RubberParams;

/// Converts a rapier (glam, f32) vector to the core's f64 vector.
pub fn to_na(v: Vector) -> Vec3<f64> {
    Vec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// Converts the core's f64 vector to a rapier (glam, f32) vector.
pub fn to_glam(v: &Vec3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// Which part of the paddle the ball touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Face {
    /// The face whose normal is the paddle's +y (toward the opponent at S = P = 0).
    Front,
    /// The opposite face.
    Back,
    /// The rim of the disc.
    Rim,
}

/// The rubber's impact map (see the module docs). `normal` is the unit contact normal
/// pointing from the paddle to the ball, `surface_vel` the paddle's velocity at the contact
/// point. A ball not approaching the surface is returned unchanged.
pub fn rubber_impact(
    s: &BallState<f64>,
    normal: &Vec3<f64>,
    surface_vel: &Vec3<f64>,
    rubber: &RubberParams,
    ball: &BallParams<f64>,
) -> BallState<f64> {
    let n = normal;
    let u = s.vel - surface_vel;
    let un = u.dot(n);
    if un >= 0.0 {
        return *s;
    }
    let r = ball.radius_m;
    let e = rubber.restitution;
    let slip = (u - n * un) - s.spin.cross(n) * r;
    let slip_norm = slip.norm();
    let alpha = if slip_norm > 1e-12 {
        (rubber.friction * (1.0 + e) * (-un) / slip_norm).min(rubber.alpha_max)
    } else {
        0.0
    };
    let p = slip * (-alpha);
    let k = ball.mass_kg * r / ball.inertia_kg_m2();
    BallState {
        pos: s.pos,
        vel: s.vel - n * ((1.0 + e) * un) + p,
        spin: s.spin + p.cross(n) * k,
    }
}

/// The paddle's rigid motion over one world step: its pose at the start and constant
/// linear and angular velocities that carry it to the pose at the end.
#[derive(Clone, Copy, Debug)]
pub struct PaddleMotion {
    /// Parry's description of the motion; time 0 is the start of the world step.
    pub motion: NonlinearRigidMotion,
    /// Length of the step, s.
    pub dt_s: f64,
}

impl PaddleMotion {
    /// The motion from `start` to `end` over `dt_s`.
    pub fn between(start: &Pose, end: &Pose, dt_s: f64) -> Self {
        let inv = (1.0 / dt_s) as f32;
        let linvel = (end.translation - start.translation) * inv;
        let dq = end.rotation * start.rotation.inverse();
        let angvel = dq.to_scaled_axis() * inv;
        Self {
            motion: NonlinearRigidMotion::new(*start, Vector::ZERO, linvel, angvel),
            dt_s,
        }
    }

    /// The pose at `t_s` after the start of the step.
    pub fn pose_at(&self, t_s: f64) -> Pose {
        self.motion.position_at_time(t_s as f32)
    }

    /// Velocity of the paddle's material point at `point` (frame T) at any time of the step.
    pub fn velocity_at(&self, t_s: f64, point: &Vec3<f64>) -> Vec3<f64> {
        let c = to_na(self.pose_at(t_s).translation);
        let w = to_na(self.motion.angvel);
        to_na(self.motion.linvel) + w.cross(&(point - c))
    }
}

/// A contact found between the ball and the paddle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Time after the start of the world step, s.
    pub t_s: f64,
    /// Unit normal from the paddle to the ball, frame T.
    pub normal: Vec3<f64>,
    /// The contact point on the paddle, frame T.
    pub point: Vec3<f64>,
    /// The part of the paddle touched.
    pub face: Face,
}

/// The closest point of the disc to `p` (frame T) with the paddle at `pose`, and which
/// part of the disc it lies on.
pub fn closest_on_disc(pose: &Pose, shape: &Cylinder, p: &Vec3<f64>) -> (Vec3<f64>, Face) {
    let q = pose.inverse_transform_point(to_glam(p));
    let (h, rad) = (shape.half_height, shape.radius);
    let radial = (q.x * q.x + q.z * q.z).sqrt();
    let scale = if radial > rad { rad / radial } else { 1.0 };
    let cy = q.y.clamp(-h, h);
    let c = Vector::new(q.x * scale, cy, q.z * scale);
    let face = if radial > rad && q.y.abs() <= h {
        Face::Rim
    } else if q.y >= 0.0 {
        Face::Front
    } else {
        Face::Back
    };
    (to_na(pose.transform_point(c)), face)
}

/// Distance from the ball's surface to the disc (negative: overlapping), m.
pub fn gap(pose: &Pose, shape: &Cylinder, ball_centre: &Vec3<f64>, ball_radius: f64) -> f64 {
    let (c, _) = closest_on_disc(pose, shape, ball_centre);
    (ball_centre - c).norm() - ball_radius
}

/// The first contact of a ball moving from `p0` to `p1` between `t0_s` and `t1_s` (times
/// after the start of the step) with the paddle in `motion`; `None` without contact, or
/// when the shapes overlap (or touch) at `t0_s` and separate.
///
/// The cast stops at a penetration (`stop_at_penetration = true`) and the separating case
/// is filtered here: parry's other mode treats every impact within 1e-5 time units of the
/// start (10 µs here) as an initial penetration and drops it unless the shapes are already
/// deep into each other, so a contact starting just after a sub-step boundary was missed
/// and the ball passed through the paddle (≈ 4 % of the hits).
pub fn find_contact(
    motion: &PaddleMotion,
    shape: &Cylinder,
    ball_radius: f64,
    p0: &Vec3<f64>,
    p1: &Vec3<f64>,
    t0_s: f64,
    t1_s: f64,
) -> Option<Contact> {
    let h = t1_s - t0_s;
    if h <= 0.0 {
        return None;
    }
    // Broad phase: the two bounding spheres' paths over the interval.
    let centre0 = to_na(motion.pose_at(t0_s).translation);
    let paddle_r = f64::from(shape.radius.hypot(shape.half_height));
    let paddle_move = to_na(motion.motion.linvel).norm() * h;
    let reach = paddle_r + ball_radius + (p1 - p0).norm() + paddle_move + 1e-3;
    if (p0 - centre0).norm() > reach {
        return None;
    }
    let v = (p1 - p0) / h;
    let start = p0 - v * t0_s;
    let ball_motion = NonlinearRigidMotion::new(
        Pose::from_translation(to_glam(&start)),
        Vector::ZERO,
        to_glam(&v),
        Vector::ZERO,
    );
    let ball = Ball::new(ball_radius as f32);
    let hit = cast_shapes_nonlinear(
        &motion.motion,
        shape,
        &ball_motion,
        &ball,
        t0_s as f32,
        t1_s as f32,
        true,
    )
    .ok()
    .flatten()?;
    let t = f64::from(hit.time_of_impact).clamp(t0_s, t1_s);
    let pose = motion.pose_at(t);
    let centre = p0 + v * (t - t0_s);
    let (point, face) = closest_on_disc(&pose, shape, &centre);
    let d = centre - point;
    let dist = d.norm();
    let normal = if dist > 1e-9 {
        d / dist
    } else {
        // Degenerate (centre on the disc): use the face normal.
        to_na(pose.rotation * Vector::Y)
    };
    // Overlapping or touching at the start: a contact only while the ball approaches the
    // surface (e.g. not the ball leaving the face after a hit).
    if t <= t0_s + 1e-9 && (v - motion.velocity_at(t, &point)).dot(&normal) >= 0.0 {
        return None;
    }
    Some(Contact {
        t_s: t,
        normal,
        point,
        face,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball() -> BallParams<f64> {
        BallParams::default()
    }

    #[test]
    fn normal_hit_on_a_still_paddle_keeps_direction() {
        let s = BallState::new(Vec3::zeros(), Vec3::new(0.0, -5.0, 0.0), Vec3::zeros());
        let rubber = RubberParams::default();
        let out = rubber_impact(&s, &Vec3::y(), &Vec3::zeros(), &rubber, &ball());
        assert!((out.vel - Vec3::new(0.0, 4.0, 0.0)).norm() < 1e-12);
        assert_eq!(out.spin, Vec3::zeros());
        // Leaving the surface: unchanged.
        let away = rubber_impact(&out, &Vec3::y(), &Vec3::zeros(), &rubber, &ball());
        assert_eq!(away, out);
    }

    #[test]
    fn oblique_hit_rolls_and_creates_spin() {
        // 45° incidence on a still paddle: slip 3 m/s, |u_n| 3 m/s, μ(1+ε)|u_n|/|s| = 1.08
        // is capped at α_max = 0.4: the ball leaves rolling.
        let s = BallState::new(Vec3::zeros(), Vec3::new(3.0, -3.0, 0.0), Vec3::zeros());
        let rubber = RubberParams::default();
        let b = ball();
        let out = rubber_impact(&s, &Vec3::y(), &Vec3::zeros(), &rubber, &b);
        assert!((out.vel.y - 2.4).abs() < 1e-12);
        assert!((out.vel.x - 3.0 * 0.6).abs() < 1e-12);
        // Rolling: the contact point (−r n) is at rest, v + ω × (−r n) = 0 tangentially.
        let contact_vel = out.vel + out.spin.cross(&(-Vec3::y() * b.radius_m));
        assert!(contact_vel.x.abs() < 1e-9, "{contact_vel:?}");
        // The slip was along +x on a face with normal +y: spin about z, negative.
        assert!(out.spin.z < 0.0);
    }

    #[test]
    fn moving_paddle_adds_its_velocity() {
        // A paddle moving at +2 m/s along its normal into a still ball: u_n = −2,
        // v' = 0 + (1+ε)·2 = 3.6 m/s.
        let s = BallState::new(Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        let out = rubber_impact(
            &s,
            &Vec3::y(),
            &Vec3::new(0.0, 2.0, 0.0),
            &RubberParams::default(),
            &ball(),
        );
        assert!((out.vel.y - 3.6).abs() < 1e-12);
    }

    #[test]
    fn toi_finds_the_face() {
        // Paddle at the origin facing +y, still; ball coming along −y at x = 0.03.
        let pose = Pose::IDENTITY;
        let m = PaddleMotion::between(&pose, &pose, 1e-3);
        let shape = Cylinder::new(0.005, 0.075);
        let p0 = Vec3::new(0.03, 0.03, 0.0);
        let p1 = Vec3::new(0.03, 0.02, 0.0);
        let c = find_contact(&m, &shape, 0.02, &p0, &p1, 0.0, 1e-3).expect("contact");
        // Touch when the centre is at y = 0.005 + 0.02 = 0.025: half-way.
        assert!((c.t_s - 0.5e-3).abs() < 2e-6, "{}", c.t_s);
        assert_eq!(c.face, Face::Front);
        assert!((c.normal - Vec3::y()).norm() < 1e-5);
        // Missing it to the side.
        let q0 = Vec3::new(0.2, 0.03, 0.0);
        let q1 = Vec3::new(0.2, 0.02, 0.0);
        assert!(find_contact(&m, &shape, 0.02, &q0, &q1, 0.0, 1e-3).is_none());
        assert!((gap(&pose, &shape, &q0, 0.02) - (0.125f64.hypot(0.025) - 0.02)).abs() < 1e-6);
    }

    #[test]
    fn toi_finds_a_contact_right_after_the_start() {
        // The touch 0.4 µs after the start of the interval (parry's directional mode drops
        // impacts within 1e-5 of the start).
        let pose = Pose::IDENTITY;
        let m = PaddleMotion::between(&pose, &pose, 1e-3);
        let shape = Cylinder::new(0.005, 0.075);
        let p0 = Vec3::new(0.03, 0.025 + 2e-6, 0.0);
        let p1 = Vec3::new(0.03, 0.020 + 2e-6, 0.0);
        let c = find_contact(&m, &shape, 0.02, &p0, &p1, 0.0, 1e-3).expect("contact");
        assert!(c.t_s < 2e-6, "{}", c.t_s);
        assert_eq!(c.face, Face::Front);
        // Touching at the start and leaving: no contact.
        let q0 = Vec3::new(0.03, 0.025 - 1e-7, 0.0);
        let q1 = Vec3::new(0.03, 0.030, 0.0);
        assert!(find_contact(&m, &shape, 0.02, &q0, &q1, 0.0, 1e-3).is_none());
        // Overlapping at the start and approaching (a contact the previous interval missed
        // by rounding): a contact at the start.
        let r0 = Vec3::new(0.03, 0.025 - 1e-5, 0.0);
        let r1 = Vec3::new(0.03, 0.020, 0.0);
        let c = find_contact(&m, &shape, 0.02, &r0, &r1, 0.0, 1e-3).expect("contact");
        assert!(c.t_s < 1e-9, "{}", c.t_s);
    }
}

//! The racket: the impact map of the paddle on the ball, its inverse (the paddle state that
//! turns a given incoming velocity into a desired outgoing one) and the robot's wrist angles.
//!
//! # Model
//! Ball velocity `I` before and `O` after the hit, paddle velocity `V`, paddle normal `N`
//! (unit). In the paddle's frame the relative velocity `u = I − V` splits into a normal part
//! `u_n = N Nᵀ u` and a tangential part `u_t = u − u_n`. The hit reverses the normal part with
//! the rubber's restitution ε and scales the tangential part by `1 − κ`:
//!
//! ```text
//! O − V = −ε u_n + (1 − κ) u_t
//! O = I + (1 + ε) N Nᵀ (V − I) + κ (I₃ − N Nᵀ)(V − I)
//! ```
//!
//! κ ∈ [0, 1) is the grip: 0 is a frictionless paddle and gives exactly the mirror law with
//! restitution of MPI's table-tennis code, `O = I + (1 + ε) N Nᵀ (V − I)` (`docs/physics.md`);
//! κ > 0 lets the rubber take away a fraction κ of the tangential slip (it ignores spin: the
//! ball's spin and the paddle's rotation are outside this model). Default κ = 0.
//!
//! # Spin
//! With a grip κ > 0 the rubber acts on the slip of the *contact point*, which the ball's
//! spin shifts, and the same friction impulse spins the ball up. For a hollow ball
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
//! Without spin this is exactly [`racket_hit`]'s map ([`hit_with_spin`]); [`racket_for_spin`]
//! inverts it: [`racket_for`] with the target `O − κ r ω × N`, iterated on N.
//!
//! # Wrist angles (frame M, or T: same axes)
//! The paddle at rest faces +Y_M (toward the opponent): normal `(0, 1, 0)`. The yaw joint S
//! turns about +Z_M, the pitch joint P about the yawed X axis, both right-handed:
//!
//! ```text
//! N = R_z(S) R_x(P) (0, 1, 0) = (−sin S cos P,  cos S cos P,  sin P)
//! S = atan2(−N_x, N_y)              (yaw of the normal measured from +Y_M, counter-clockwise)
//! P = atan2(N_z, sqrt(N_x² + N_y²))  (tilt of the normal out of the horizontal, up positive)
//! ```
//!
//! S is the θ_s of Yang et al. eq 21 ("the paddle normal's yaw measured from +Y_M",
//! `seed-notes.md`): for a horizontal mirror hit of a ball travelling at θ_xy into the
//! direction θ_d, `S = (θ_xy + θ_d)/2`.

use super::error::{StrikeError, check_finite, check_finite3, check_positive};
use crate::ball::BallState;
use crate::math::{Real, Vec3, lit};
use nalgebra::Unit;

/// MPI's racket restitution ε_R (optimpoly), a published comparison constant, not a value
/// identified on our paddle (`docs/physics.md`).
pub const MPI_RACKET_RESTITUTION: f64 = 0.78;

/// How the paddle is allowed to move at the instant of the hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum PaddleMotion {
    /// Along its own normal: `V = σ N`, the paddle velocity of least magnitude under the
    /// pure mirror law (its tangential part would do nothing there).
    #[default]
    AlongNormal,
    /// Along +Y only: `V = (0, V_y, 0)`, the Y-axis stroke of Su's and Yang's robots (Su's
    /// paddle parameters are V_y, θ_s, θ_p).
    AlongY,
}

/// The robot's wrist and stroke limits that make a paddle state infeasible.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PaddleLimits<T: Real> {
    /// |S| at most this, rad (Yang: ±60°).
    pub yaw_max_rad: T,
    /// |P| at most this, rad (Yang: ±60°).
    pub pitch_max_rad: T,
    /// |V| at most this, m/s.
    pub speed_max_mps: T,
    /// |V_x|, |V_y|, |V_z| at most these, m/s (Su, table 1: 3.5, 4, 1).
    pub axis_speed_max_mps: Vec3<T>,
}

impl<T: Real> Default for PaddleLimits<T> {
    /// S, P within ±60° (Yang, section 4); axis speeds of Su's table 1 (X 3.5, Y 4, Z 1 m/s);
    /// speed magnitude 4 m/s (the fastest axis).
    fn default() -> Self {
        let sixty = lit::<T>(core::f64::consts::FRAC_PI_3);
        Self {
            yaw_max_rad: sixty,
            pitch_max_rad: sixty,
            speed_max_mps: lit(4.0),
            axis_speed_max_mps: Vec3::new(lit(3.5), lit(4.0), lit(1.0)),
        }
    }
}

impl<T: Real> PaddleLimits<T> {
    /// Limits that never bind (for the pure model, tests, plots).
    pub fn unlimited() -> Self {
        let big = lit::<T>(1e30);
        Self {
            yaw_max_rad: T::pi(),
            pitch_max_rad: T::pi(),
            speed_max_mps: big,
            axis_speed_max_mps: Vec3::new(big, big, big),
        }
    }

    /// Refuses NaN, infinite or non-positive limits.
    pub fn validate(&self) -> Result<(), StrikeError> {
        check_positive(self.yaw_max_rad, "paddle yaw limit must be finite and > 0")?;
        check_positive(
            self.pitch_max_rad,
            "paddle pitch limit must be finite and > 0",
        )?;
        check_positive(
            self.speed_max_mps,
            "paddle speed limit must be finite and > 0",
        )?;
        let a = &self.axis_speed_max_mps;
        for x in [a.x, a.y, a.z] {
            check_positive(x, "paddle axis speed limit must be finite and > 0")?;
        }
        Ok(())
    }
}

/// The racket model and the robot's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RacketParams<T: Real> {
    /// Normal restitution ε of the rubber, (0, 1].
    pub restitution: T,
    /// Grip κ ∈ [0, 1): the fraction of the tangential slip the rubber removes (0: mirror law).
    pub grip: T,
    /// How the paddle moves at the hit (inverse model only).
    pub motion: PaddleMotion,
    /// Limits checked by [`racket_for`].
    pub limits: PaddleLimits<T>,
}

impl<T: Real> RacketParams<T> {
    /// The pure mirror law with restitution ε, paddle moving along its normal, default limits.
    pub fn new(restitution: T) -> Self {
        Self {
            restitution,
            grip: T::zero(),
            motion: PaddleMotion::AlongNormal,
            limits: PaddleLimits::default(),
        }
    }

    /// [`Self::new`] with MPI's ε_R = 0.78 ([`MPI_RACKET_RESTITUTION`]).
    pub fn mpi() -> Self {
        Self::new(lit(MPI_RACKET_RESTITUTION))
    }

    /// Sets the grip κ.
    #[must_use]
    pub fn with_grip(mut self, grip: T) -> Self {
        self.grip = grip;
        self
    }

    /// Sets how the paddle moves at the hit.
    #[must_use]
    pub fn with_motion(mut self, motion: PaddleMotion) -> Self {
        self.motion = motion;
        self
    }

    /// Sets the limits.
    #[must_use]
    pub fn with_limits(mut self, limits: PaddleLimits<T>) -> Self {
        self.limits = limits;
        self
    }

    /// Refuses ε outside (0, 1], κ outside [0, 1), and bad limits.
    pub fn validate(&self) -> Result<(), StrikeError> {
        check_finite(self.restitution, "racket restitution is NaN or infinite")?;
        if !(self.restitution > T::zero() && self.restitution <= T::one()) {
            return Err(StrikeError::InvalidInput(
                "racket restitution must be in (0, 1]",
            ));
        }
        check_finite(self.grip, "racket grip is NaN or infinite")?;
        if !(self.grip >= T::zero() && self.grip < T::one()) {
            return Err(StrikeError::InvalidInput("racket grip must be in [0, 1)"));
        }
        self.limits.validate()
    }
}

/// What the robot must do at the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaddleState<T: Real> {
    /// Unit normal of the hitting face, pointing to the side the ball leaves on.
    pub normal: Vec3<T>,
    /// Paddle velocity at the hit, m/s.
    pub velocity: Vec3<T>,
    /// Yaw S about Z, measured from +Y_M, counter-clockwise positive, rad.
    pub yaw_rad: T,
    /// Pitch P: tilt of the normal out of the horizontal plane, up positive, rad.
    pub pitch_rad: T,
}

/// The forward model: the ball's velocity after a hit (see the module docs).
///
/// `O = I + (1 + ε) N Nᵀ (V − I) + κ (I₃ − N Nᵀ)(V − I)`; with κ = 0 the mirror law with
/// restitution. The impact is assumed to happen (the caller knows the ball meets the face).
pub fn racket_hit<T: Real>(
    v_in: &Vec3<T>,
    normal: &Unit<Vec3<T>>,
    paddle_velocity: &Vec3<T>,
    params: &RacketParams<T>,
) -> Vec3<T> {
    let n = normal.as_ref();
    let w = paddle_velocity - v_in; // −u: paddle relative to the ball
    let w_n = n * n.dot(&w);
    let w_t = w - w_n;
    v_in + w_n * (T::one() + params.restitution) + w_t * params.grip
}

/// The inverse model: the paddle normal and velocity that send a ball arriving at `v_in` off
/// at `v_out`, and the wrist angles (see the module docs for the model and the angles).
///
/// With the paddle moving along its normal (`V = σN`, [`PaddleMotion::AlongNormal`]), the
/// tangential slip is `(I₃ − NNᵀ) I`, so `O − (1 − κ) I` is along N:
///
/// ```text
/// N = d/|d|,  d = O − (1 − κ) I           (κ = 0: N ∥ O − I, the mirror law)
/// σ = (Nᵀ O + ε Nᵀ I) / (1 + ε)
/// ```
///
/// With the paddle moving along Y ([`PaddleMotion::AlongY`], `V = β ŷ`): `O − (1 − κ) I − κβŷ`
/// is along N, and the impact condition gives the quadratic in β
///
/// ```text
/// κ(κ + q) β² − (2κ d_y + q d_y + qκ I_y) β + |d|² + q d·I = 0,   q = 1 + ε − κ
/// ```
///
/// (linear when κ = 0); the root of least |β| is taken, then `N ∥ d − κβŷ`.
///
/// Errors: [`StrikeError::InvalidInput`] for NaN/infinite velocities or bad parameters;
/// [`StrikeError::Infeasible`] when no hit produces `v_out` (no change needed, the ball would
/// not meet the face, no stroke along Y can do it) or the state breaks a limit (yaw, pitch,
/// paddle speed, axis speed — each named).
pub fn racket_for<T: Real>(
    v_in: &Vec3<T>,
    v_out: &Vec3<T>,
    params: &RacketParams<T>,
) -> Result<PaddleState<T>, StrikeError> {
    check_finite3(v_in, "incoming velocity is NaN or infinite")?;
    check_finite3(v_out, "outgoing velocity is NaN or infinite")?;
    params.validate()?;
    let eps = params.restitution;
    let kappa = params.grip;
    let one = T::one();
    let d = v_out - v_in * (one - kappa);
    let scale = v_in.norm().max(v_out.norm()).max(one);
    let tiny = T::default_epsilon().sqrt() * scale;

    let (normal, velocity) = match params.motion {
        PaddleMotion::AlongNormal => {
            let Some(n) = Unit::try_new(d, tiny) else {
                return Err(StrikeError::Infeasible(
                    "no paddle normal: the requested change is zero",
                ));
            };
            let n = n.into_inner();
            let sigma = (n.dot(v_out) + eps * n.dot(v_in)) / (one + eps);
            (n, n * sigma)
        }
        PaddleMotion::AlongY => {
            let beta = along_y_speed(v_in, &d, eps, kappa, tiny)?;
            let c = d - crate::math::ey() * (kappa * beta);
            let Some(n) = Unit::try_new(c, tiny) else {
                return Err(StrikeError::Infeasible(
                    "no paddle normal: the requested change is zero",
                ));
            };
            (n.into_inner(), Vec3::new(T::zero(), beta, T::zero()))
        }
    };
    // The ball must approach the face: Nᵀ(V − I) > 0.
    if normal.dot(&(velocity - v_in)) <= T::zero() {
        return Err(StrikeError::Infeasible(
            "the ball would not approach the paddle face",
        ));
    }
    let yaw_rad = (-normal.x).atan2(normal.y);
    let pitch_rad = normal
        .z
        .atan2((normal.x * normal.x + normal.y * normal.y).sqrt());
    let lim = &params.limits;
    if yaw_rad.abs() > lim.yaw_max_rad {
        return Err(StrikeError::Infeasible("paddle yaw beyond its joint limit"));
    }
    if pitch_rad.abs() > lim.pitch_max_rad {
        return Err(StrikeError::Infeasible(
            "paddle pitch beyond its joint limit",
        ));
    }
    if velocity.norm() > lim.speed_max_mps {
        return Err(StrikeError::Infeasible("paddle speed beyond its limit"));
    }
    let a = &lim.axis_speed_max_mps;
    if velocity.x.abs() > a.x || velocity.y.abs() > a.y || velocity.z.abs() > a.z {
        return Err(StrikeError::Infeasible(
            "paddle axis speed beyond its limit",
        ));
    }
    Ok(PaddleState {
        normal,
        velocity,
        yaw_rad,
        pitch_rad,
    })
}

/// β of a Y-axis stroke (see [`racket_for`]): `|c|² = q cᵀ(βŷ − I)` with `c = d − κβŷ`.
fn along_y_speed<T: Real>(
    v_in: &Vec3<T>,
    d: &Vec3<T>,
    eps: T,
    kappa: T,
    tiny: T,
) -> Result<T, StrikeError> {
    let q = T::one() + eps - kappa;
    let qa = kappa * (kappa + q);
    let qb = -(lit::<T>(2.0) * kappa * d.y + q * d.y + q * kappa * v_in.y);
    let qc = d.norm_squared() + q * d.dot(v_in);
    let no_stroke = StrikeError::Infeasible("no stroke along Y produces this outgoing velocity");
    if qa <= T::zero() {
        // κ = 0: −q d_y β + |d|² + q d·I = 0.
        if qb.abs() <= tiny * tiny {
            return Err(no_stroke);
        }
        return Ok(-qc / qb);
    }
    let disc = qb * qb - lit::<T>(4.0) * qa * qc;
    if disc < T::zero() {
        return Err(no_stroke);
    }
    // Numerically stable roots: r1 = −(b + sgn b √D)/(2a), r2 = c/(a r1).
    let s = disc.sqrt();
    let big = -(qb + if qb >= T::zero() { s } else { -s }) * lit::<T>(0.5);
    let r1 = big / qa;
    let r2 = if big != T::zero() { qc / big } else { r1 };
    Ok(if r1.abs() <= r2.abs() { r1 } else { r2 })
}

/// Fixed-point iterations of the spin-aware racket inverse (the spin's share, κ r |ω| ≈
/// 1 m/s, is small against the velocity change of ≈ 10 m/s: three agree to < 1e-4 m/s).
pub const SPIN_ITERATIONS: usize = 3;

/// The ball's velocity and spin after a hit (see "Spin" in the module docs) of the ball `ball` by a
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
/// under the spin-aware map (see "Spin" in the module docs); [`racket_for`] when κ = 0.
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

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64* in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    fn forward(v_in: &Vec3<f64>, st: &PaddleState<f64>, p: &RacketParams<f64>) -> Vec3<f64> {
        racket_hit(v_in, &Unit::new_normalize(st.normal), &st.velocity, p)
    }

    #[test]
    fn mirror_law_matches_mpi_form() {
        // κ = 0: O = I + (1 + ε) N Nᵀ (V − I).
        let p = RacketParams::<f64>::mpi();
        let n = Unit::new_normalize(Vec3::new(0.1, 0.9, 0.3));
        let v_in = Vec3::new(0.3, -3.0, 1.2);
        let v_pad = Vec3::new(0.2, 1.5, -0.4);
        let o = racket_hit(&v_in, &n, &v_pad, &p);
        let nn = n.as_ref() * n.as_ref().transpose();
        let mpi = v_in + nn * (v_pad - v_in) * (1.0 + 0.78);
        assert!((o - mpi).norm() < 1e-14);
        // Still paddle, head-on: O = −ε I.
        let o = racket_hit(
            &Vec3::new(0.0, -2.0, 0.0),
            &Unit::new_normalize(Vec3::y()),
            &Vec3::zeros(),
            &p,
        );
        assert!((o - Vec3::new(0.0, 1.56, 0.0)).norm() < 1e-14);
        // Grip κ: the tangential slip shrinks by (1 − κ) in the paddle frame.
        let g = p.with_grip(0.25);
        let o = racket_hit(
            &Vec3::new(1.0, -2.0, 0.0),
            &Unit::new_normalize(Vec3::y()),
            &Vec3::zeros(),
            &g,
        );
        assert!((o - Vec3::new(0.75, 1.56, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn inverse_then_forward_round_trips() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut checked = 0;
        for case in 0..4000 {
            let kappa = [0.0, 0.1, 0.3][case % 3];
            let motion = if case % 2 == 0 {
                PaddleMotion::AlongNormal
            } else {
                PaddleMotion::AlongY
            };
            let p = RacketParams::new(rng.range(0.6, 0.95))
                .with_grip(kappa)
                .with_motion(motion)
                .with_limits(PaddleLimits::unlimited());
            let v_in = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-6.0, -1.5),
                rng.range(-1.0, 3.0),
            );
            let v_out = Vec3::new(
                rng.range(-1.5, 1.5),
                rng.range(2.0, 8.0),
                rng.range(-1.0, 2.5),
            );
            match racket_for(&v_in, &v_out, &p) {
                Ok(st) => {
                    let o = forward(&v_in, &st, &p);
                    assert!((o - v_out).norm() < 1e-9, "case {case}: {o:?} vs {v_out:?}");
                    assert!((st.normal.norm() - 1.0).abs() < 1e-12);
                    // The angles reproduce the normal.
                    let (s, c) = (st.yaw_rad.sin_cos(), st.pitch_rad.sin_cos());
                    let n = Vec3::new(-s.0 * c.1, s.1 * c.1, c.0);
                    assert!((n - st.normal).norm() < 1e-12);
                    if motion == PaddleMotion::AlongY {
                        assert!(st.velocity.x == 0.0 && st.velocity.z == 0.0);
                    } else {
                        assert!(st.velocity.cross(&st.normal).norm() < 1e-12);
                    }
                    checked += 1;
                }
                Err(e) => panic!("case {case}: {e}"),
            }
        }
        assert_eq!(checked, 4000);
    }

    #[test]
    fn along_normal_is_the_least_speed_for_the_mirror_law() {
        // κ = 0: any V with the same Nᵀ V gives the same O; σN is the shortest of them.
        let p = RacketParams::<f64>::mpi().with_limits(PaddleLimits::unlimited());
        let v_in = Vec3::new(0.4, -3.0, 1.0);
        let v_out = Vec3::new(-0.2, 5.0, 1.0);
        let a = racket_for(&v_in, &v_out, &p).unwrap();
        let b = racket_for(&v_in, &v_out, &p.with_motion(PaddleMotion::AlongY)).unwrap();
        assert!((a.normal - b.normal).norm() < 1e-12);
        assert!(a.velocity.norm() <= b.velocity.norm());
        assert!((a.velocity.dot(&a.normal) - b.velocity.dot(&b.normal)).abs() < 1e-12);
    }

    #[test]
    fn yaw_matches_yang_theta_s() {
        // Yang example 1: v3 = (0.087, −2.660, 1.692), θ_d = 90° → θ_s = 0.016348 rad.
        // A horizontal mirror hit with |v_out,xy| = |v_in,xy| along +Y has N ∥ bisector.
        let v_in = Vec3::new(0.087, -2.660, 1.692);
        let h = (0.087f64.powi(2) + 2.660f64.powi(2)).sqrt();
        let v_out = Vec3::new(0.0, h, 1.692);
        let p = RacketParams::new(1.0).with_limits(PaddleLimits::unlimited());
        let st = racket_for(&v_in, &v_out, &p).unwrap();
        assert!((st.yaw_rad - 0.016348).abs() < 1e-6, "{}", st.yaw_rad);
        assert!(st.pitch_rad.abs() < 1e-12);
        // f32 gives the same angle.
        let p32 = RacketParams::<f32>::new(1.0).with_limits(PaddleLimits::unlimited());
        let st32 = racket_for(&v_in.cast::<f32>(), &v_out.cast::<f32>(), &p32).unwrap();
        assert!((st32.yaw_rad - 0.016348).abs() < 1e-5);
    }

    #[test]
    fn f32_round_trip() {
        let p = RacketParams::<f32>::new(0.8)
            .with_grip(0.2)
            .with_limits(PaddleLimits::unlimited());
        let v_in = Vec3::new(0.3f32, -4.0, 1.5);
        let v_out = Vec3::new(-0.4f32, 5.5, 0.8);
        let st = racket_for(&v_in, &v_out, &p).unwrap();
        let o = racket_hit(&v_in, &Unit::new_normalize(st.normal), &st.velocity, &p);
        assert!((o - v_out).norm() < 1e-5);
    }

    #[test]
    fn limits_are_enforced_with_reasons() {
        let p = RacketParams::<f64>::mpi();
        let v_in = Vec3::new(0.0, -3.0, 0.5);
        // Nominal: a return straight along +Y, slightly down: within every default limit.
        let ok = racket_for(&v_in, &Vec3::new(0.0, 4.0, -0.5), &p).unwrap();
        assert!(ok.yaw_rad.abs() < 1e-12 && ok.velocity.norm() < 4.0);
        // Sideways: the normal turns beyond 60°.
        assert_eq!(
            racket_for(&v_in, &Vec3::new(-8.0, 0.5, 0.0), &p),
            Err(StrikeError::Infeasible("paddle yaw beyond its joint limit"))
        );
        // Straight up: the normal tilts beyond 60°.
        assert_eq!(
            racket_for(&Vec3::new(0.0, -1.0, -1.0), &Vec3::new(0.0, 0.5, 6.0), &p),
            Err(StrikeError::Infeasible(
                "paddle pitch beyond its joint limit"
            ))
        );
        // A hard smash needs more than 4 m/s of paddle.
        assert_eq!(
            racket_for(&v_in, &Vec3::new(0.0, 12.0, -0.5), &p),
            Err(StrikeError::Infeasible("paddle speed beyond its limit"))
        );
        // A lifted return needs more than 1 m/s on Z.
        let lift = racket_for(&Vec3::new(0.0, -3.0, -2.0), &Vec3::new(0.0, 3.0, 5.0), &p);
        assert_eq!(
            lift,
            Err(StrikeError::Infeasible(
                "paddle axis speed beyond its limit"
            ))
        );
        // Tighter yaw limit.
        let tight = p.with_limits(PaddleLimits {
            yaw_max_rad: 0.01,
            ..PaddleLimits::default()
        });
        assert!(
            racket_for(
                &Vec3::new(0.5, -3.0, 0.5),
                &Vec3::new(0.0, 4.0, -0.5),
                &tight
            )
            .is_err()
        );
    }

    #[test]
    fn infeasible_and_invalid_requests_are_typed() {
        let p = RacketParams::<f64>::mpi().with_limits(PaddleLimits::unlimited());
        let v = Vec3::new(0.0, -3.0, 0.5);
        assert!(matches!(
            racket_for(&v, &v, &p),
            Err(StrikeError::Infeasible(_))
        ));
        assert!(matches!(
            racket_for(&Vec3::new(f64::NAN, 0.0, 0.0), &v, &p),
            Err(StrikeError::InvalidInput(_))
        ));
        assert!(matches!(
            racket_for(&v, &Vec3::new(0.0, f64::INFINITY, 0.0), &p),
            Err(StrikeError::InvalidInput(_))
        ));
        for bad in [
            RacketParams::new(0.0),
            RacketParams::new(1.5),
            RacketParams::new(f64::NAN),
            p.with_grip(1.0),
            p.with_grip(-0.1),
        ] {
            assert!(matches!(
                racket_for(&v, &Vec3::new(0.0, 3.0, 0.0), &bad),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        let neg = p.with_limits(PaddleLimits {
            speed_max_mps: -1.0,
            ..PaddleLimits::default()
        });
        assert!(matches!(
            racket_for(&v, &Vec3::new(0.0, 3.0, 0.0), &neg),
            Err(StrikeError::InvalidInput(_))
        ));
        // A Y stroke cannot deflect the ball sideways when nothing moves along Y.
        let y = p.with_motion(PaddleMotion::AlongY);
        assert_eq!(
            racket_for(&Vec3::new(1.0, 0.0, 0.0), &Vec3::new(-1.0, 0.0, 0.0), &y),
            Err(StrikeError::Infeasible(
                "no stroke along Y produces this outgoing velocity"
            ))
        );
    }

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

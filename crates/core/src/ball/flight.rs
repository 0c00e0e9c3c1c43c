//! The flight model and its integrator.

use super::params::BallParams;
use super::state::BallState;
use crate::math::{Real, Vec3, lit};

/// The flight law, written once for the core (the rollout, the outgoing solver):
/// `a = g − (k_d|v| + c_v) v + k_m ω×v` at velocity `v` and spin `w`
/// (DeepMind's MuJoCo ellipsoid fluid model reduced for a sphere, `docs/physics.md`).
#[inline]
pub fn acceleration<T: Real>(v: &Vec3<T>, w: &Vec3<T>, p: &BallParams<T>) -> Vec3<T> {
    let speed = v.norm();
    p.gravity() - v * (p.drag_per_m * speed + p.stokes_per_s) + w.cross(v) * p.magnus
}

/// The spin's law: `dω/dt = −c_w ω`.
#[inline]
pub fn spin_rate<T: Real>(w: &Vec3<T>, p: &BallParams<T>) -> Vec3<T> {
    w * (-p.spin_decay_per_s)
}

/// Time derivative of the state: `(v, a, dω/dt)` ([`acceleration`], [`spin_rate`]).
#[inline]
pub fn derivative<T: Real>(s: &BallState<T>, p: &BallParams<T>) -> (Vec3<T>, Vec3<T>, Vec3<T>) {
    (
        s.vel,
        acceleration(&s.vel, &s.spin, p),
        spin_rate(&s.spin, p),
    )
}

/// One classical Runge–Kutta (RK4) step of length `dt_s`.
#[inline]
pub fn rk4_step<T: Real>(s: &BallState<T>, dt_s: T, p: &BallParams<T>) -> BallState<T> {
    let half = dt_s * lit::<T>(0.5);
    let k1 = derivative(s, p);
    let s2 = offset(s, &k1, half);
    let k2 = derivative(&s2, p);
    let s3 = offset(s, &k2, half);
    let k3 = derivative(&s3, p);
    let s4 = offset(s, &k3, dt_s);
    let k4 = derivative(&s4, p);
    let w = dt_s / lit::<T>(6.0);
    let two = lit::<T>(2.0);
    BallState {
        pos: s.pos + (k1.0 + (k2.0 + k3.0) * two + k4.0) * w,
        vel: s.vel + (k1.1 + (k2.1 + k3.1) * two + k4.1) * w,
        spin: s.spin + (k1.2 + (k2.2 + k3.2) * two + k4.2) * w,
    }
}

#[inline]
fn offset<T: Real>(s: &BallState<T>, k: &(Vec3<T>, Vec3<T>, Vec3<T>), h: T) -> BallState<T> {
    BallState {
        pos: s.pos + k.0 * h,
        vel: s.vel + k.1 * h,
        spin: s.spin + k.2 * h,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vacuum<T: Real>() -> BallParams<T> {
        BallParams::default()
            .with_drag_per_m(T::zero())
            .with_magnus(T::zero())
    }

    fn free_fall_is_exact<T: Real>(tol: f64) {
        let mut p = vacuum::<T>();
        p.stokes_per_s = T::zero();
        let v0 = Vec3::new(lit::<T>(1.0), lit(-5.0), lit(2.0));
        let mut s = BallState::new(Vec3::zeros(), v0, Vec3::zeros());
        let dt = lit::<T>(1e-3);
        for _ in 0..500 {
            s = rk4_step(&s, dt, &p);
        }
        // RK4 integrates a quadratic exactly: z = v z0 t − g t²/2 at t = 0.5 s.
        let z = 2.0 * 0.5 - 0.5 * 9.81 * 0.25;
        assert!((crate::math::to_f64(s.pos.z) - z).abs() < tol);
        assert!((crate::math::to_f64(s.pos.y) + 2.5).abs() < tol);
    }

    #[test]
    fn free_fall_f64() {
        free_fall_is_exact::<f64>(1e-12);
    }

    #[test]
    fn free_fall_f32() {
        free_fall_is_exact::<f32>(1e-4);
    }

    #[test]
    fn drag_opposes_velocity_and_magnus_is_perpendicular() {
        let p = BallParams::<f64>::default();
        let s = BallState::new(
            Vec3::zeros(),
            Vec3::new(0.0, -6.0, 0.0),
            Vec3::new(50.0, 0.0, 0.0),
        );
        let (_, a, dw) = derivative(&s, &p);
        // ω×v = (50,0,0)×(0,−6,0) = (0, 0, −300): the Magnus term pushes down.
        assert!((a.z - (-9.81 - 300.0 * p.magnus)).abs() < 1e-12);
        // Drag decelerates along −v: a_y > 0.
        assert!(a.y > 0.0 && (a.y - (0.13398 * 6.0 + 0.002513) * 6.0).abs() < 1e-12);
        assert!((dw.x + 50.0 * p.spin_decay_per_s).abs() < 1e-12);
    }
}

//! Linearisations of the ball model for the covariance propagation of the filter.
//!
//! State order: `[p (0..3), v (3..6), ω (6..9)]`, table frame T, SI units.
//!
//! - [`flight_jacobian`]: `A = ∂f/∂x` of [`derivative`]:
//!   `∂a/∂v = −k_d(|v| I + v vᵀ/|v|) − c_v I + k_m [ω]×`, `∂a/∂ω = −k_m [v]×`,
//!   `∂ω̇/∂ω = −c_w I`;
//! - [`transition`]: `F ≈ I + A h + A² h²/2` over a sub-step `h`;
//! - [`bounce_jacobian`]: the exact Jacobian of [`table_bounce`](crate::ball::table_bounce)
//!   (sliding or rolling branch) at the state before the impact;
//! - [`saltation`]: the jump of the covariance across the impact, contact dwell included,
//!   with the shift of the touch time (`δt = −δz / v_z⁻`) folded in.

use crate::ball::{BallParams, BallState, BounceParams, derivative};
use crate::math::{Real, Vec3, lit};
use nalgebra::{Matrix3, SMatrix, SVector};

/// A 9 × 9 matrix over the state `[p, v, ω]`.
pub type Mat9<T> = SMatrix<T, 9, 9>;
/// A 9-vector over the state `[p, v, ω]`.
pub type Vec9<T> = SVector<T, 9>;

/// The cross-product matrix `[a]×` (`[a]× b = a × b`).
pub(crate) fn skew<T: Real>(a: &Vec3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// Writes the 3 × 3 block `m` at rows `3·br`, columns `3·bc` (`br, bc < 3`).
pub(crate) fn set_block<T: Real>(dst: &mut Mat9<T>, br: usize, bc: usize, m: &Matrix3<T>) {
    for i in 0..3 {
        for j in 0..3 {
            if let (Some(d), Some(s)) = (dst.get_mut((3 * br + i, 3 * bc + j)), m.get((i, j))) {
                *d = *s;
            }
        }
    }
}

/// Sets one entry (ignored when out of range: indices here are constants below 9).
#[inline]
pub(crate) fn set<T: Real>(m: &mut Mat9<T>, i: usize, j: usize, v: T) {
    if let Some(x) = m.get_mut((i, j)) {
        *x = v;
    }
}

/// Adds to one entry (ignored when out of range).
#[inline]
fn add<T: Real>(m: &mut Mat9<T>, i: usize, j: usize, v: T) {
    if let Some(x) = m.get_mut((i, j)) {
        *x += v;
    }
}

/// Reads one entry (zero when out of range).
#[inline]
pub(crate) fn at<T: Real>(m: &Mat9<T>, i: usize, j: usize) -> T {
    m.get((i, j)).copied().unwrap_or_else(T::zero)
}

/// The state as a 9-vector.
pub fn state_vector<T: Real>(s: &BallState<T>) -> Vec9<T> {
    Vec9::from([
        s.pos.x, s.pos.y, s.pos.z, s.vel.x, s.vel.y, s.vel.z, s.spin.x, s.spin.y, s.spin.z,
    ])
}

/// A state from a 9-vector.
pub fn vector_state<T: Real>(x: &Vec9<T>) -> BallState<T> {
    // The one column of the 9-vector's storage, destructured: no index to check.
    let [[px, py, pz, vx, vy, vz, wx, wy, wz]] = x.data.0;
    BallState::new(
        Vec3::new(px, py, pz),
        Vec3::new(vx, vy, vz),
        Vec3::new(wx, wy, wz),
    )
}

/// The time derivative of the state as a 9-vector.
fn flow<T: Real>(s: &BallState<T>, ball: &BallParams<T>) -> Vec9<T> {
    let (dp, dv, dw) = derivative(s, ball);
    Vec9::from([dp.x, dp.y, dp.z, dv.x, dv.y, dv.z, dw.x, dw.y, dw.z])
}

/// `A = ∂f/∂x` of the flight model at `s`.
pub fn flight_jacobian<T: Real>(s: &BallState<T>, ball: &BallParams<T>) -> Mat9<T> {
    let mut a = Mat9::zeros();
    set_block(&mut a, 0, 1, &Matrix3::identity());
    let v = s.vel;
    let speed = v.norm();
    let mut dadv = Matrix3::identity() * (-(ball.drag_per_m * speed + ball.stokes_per_s));
    if speed > T::default_epsilon() {
        dadv -= v * v.transpose() * (ball.drag_per_m / speed);
    }
    dadv += skew(&s.spin) * ball.magnus;
    set_block(&mut a, 1, 1, &dadv);
    set_block(&mut a, 1, 2, &(skew(&v) * (-ball.magnus)));
    set_block(
        &mut a,
        2,
        2,
        &(Matrix3::identity() * (-ball.spin_decay_per_s)),
    );
    a
}

/// The state transition over a sub-step `h`: `F ≈ I + A h + A² h²/2`, `A` at `s`.
pub fn transition<T: Real>(s: &BallState<T>, ball: &BallParams<T>, h: T) -> Mat9<T> {
    let a = flight_jacobian(s, ball);
    let ah = a * h;
    Mat9::identity() + ah + ah * ah * lit::<T>(0.5)
}

/// Discrete process noise of a sub-step `h`: white acceleration of PSD `q_a` (m²/s³) and
/// white spin rate of PSD `q_w` (rad²/s³).
pub fn process_noise<T: Real>(h: T, q_a: T, q_w: T) -> Mat9<T> {
    let mut q = Mat9::zeros();
    let pp = q_a * h * h * h / lit::<T>(3.0);
    let pv = q_a * h * h * lit::<T>(0.5);
    let vv = q_a * h;
    let ww = q_w * h;
    for i in 0..3 {
        set(&mut q, i, i, pp);
        set(&mut q, i, i + 3, pv);
        set(&mut q, i + 3, i, pv);
        set(&mut q, i + 3, i + 3, vv);
        set(&mut q, i + 6, i + 6, ww);
    }
    q
}

/// The Jacobian of [`table_bounce`](crate::ball::table_bounce) at the state `before` (the
/// ball touching the top, `v_z < 0`), in the branch the map takes there (sliding:
/// `α = μ(1+e)|v_z|/|u|`; rolling: `α = α_max`). Position rows are the identity.
pub fn bounce_jacobian<T: Real>(
    before: &BallState<T>,
    ball: &BallParams<T>,
    bounce: &BounceParams<T>,
) -> Mat9<T> {
    let mut j = Mat9::identity();
    if before.vel.z >= T::zero() {
        return j;
    }
    let e = bounce.restitution;
    set(&mut j, 5, 5, -e);
    let r = ball.radius_m;
    let lr = bounce.lever * r;
    let (v, w) = (before.vel, before.spin);
    let u = nalgebra::Vector2::new(v.x - lr * w.y, v.y + lr * w.x);
    let slip = u.norm();
    let vz_in = -v.z;
    // G = ∂I/∂u (2 × 2), gz = ∂I/∂v_z, with the tangential impulse I = −α u.
    let (g, gz) = if slip > T::default_epsilon() {
        let mu1e = bounce.friction * (T::one() + e);
        let a_slide = mu1e * vz_in / slip;
        if a_slide < bounce.alpha_max {
            let uh = u / slip;
            let proj = nalgebra::Matrix2::identity() - uh * uh.transpose();
            (proj * (-(mu1e * vz_in) / slip), uh * mu1e)
        } else {
            (
                nalgebra::Matrix2::identity() * (-bounce.alpha_max),
                nalgebra::Vector2::zeros(),
            )
        }
    } else {
        (nalgebra::Matrix2::zeros(), nalgebra::Vector2::zeros())
    };
    // ∂I/∂(v_x, v_y, v_z, ω_x, ω_y): u_x = v_x − λ r ω_y, u_y = v_y + λ r ω_x.
    // G's two columns (its storage is column-major): no index to check.
    let [col0, col1] = g.data.0.map(|[a, b]| nalgebra::Vector2::new(a, b));
    let d = [
        (3usize, col0),
        (4, col1),
        (5, gz),
        (6, col1 * lr),
        (7, col0 * (-lr)),
    ];
    let k = ball.mass_kg * lr / ball.inertia_kg_m2();
    for (c, di) in d {
        // v_x' = v_x + I_x, v_y' = v_y + I_y, ω_x' = ω_x + k I_y, ω_y' = ω_y − k I_x.
        add(&mut j, 3, c, di.x);
        add(&mut j, 4, c, di.y);
        add(&mut j, 6, c, k * di.y);
        add(&mut j, 7, c, -k * di.x);
    }
    j
}

/// The covariance jump across a table bounce with a contact dwell `dwell_s`:
/// `Ξ = M + (f⁺ − M f⁻) e_zᵀ / v_z⁻`, where `M` is the Jacobian of "impact map, then slide
/// for the dwell" at the touch state `before`, `f⁻` the flow just before the touch and
/// `f⁺` the flow at take-off (the state `takeoff`). `Ξ` maps a perturbation of the state
/// at the nominal touch time to the perturbation at the nominal take-off time.
pub fn saltation<T: Real>(
    before: &BallState<T>,
    takeoff: &BallState<T>,
    ball: &BallParams<T>,
    bounce: &BounceParams<T>,
    dwell_s: T,
) -> Mat9<T> {
    let jm = bounce_jacobian(before, ball, bounce);
    // Slide: p_x += v_x d, p_y += v_y d, p_z = r.
    let mut slide = Mat9::identity();
    set(&mut slide, 0, 3, dwell_s);
    set(&mut slide, 1, 4, dwell_s);
    set(&mut slide, 2, 2, T::zero());
    let m = slide * jm;
    let vz = before.vel.z;
    if vz.abs() <= T::default_epsilon() {
        return m;
    }
    let f_minus = flow(before, ball);
    let f_plus = flow(takeoff, ball);
    let jump = (f_plus - m * f_minus) / vz;
    let mut xi = m;
    for (i, ji) in jump.iter().enumerate() {
        set(&mut xi, i, 2, at(&m, i, 2) + *ji);
    }
    xi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::{BallModel, Rollout, RolloutOptions, rk4_step, table_bounce};

    fn state(p: [f64; 3], v: [f64; 3], w: [f64; 3]) -> BallState<f64> {
        BallState::new(Vec3::from(p), Vec3::from(v), Vec3::from(w))
    }

    fn perturbed(s: &BallState<f64>, i: usize, d: f64) -> BallState<f64> {
        let mut x = state_vector(s);
        x[i] += d;
        vector_state(&x)
    }

    #[test]
    fn flight_jacobian_matches_finite_differences() {
        let m = BallModel::<f64>::default();
        let s = state([0.1, 1.0, 0.3], [-1.0, -5.0, 1.5], [40.0, -20.0, 10.0]);
        let a = flight_jacobian(&s, &m.ball);
        for i in 0..9 {
            let h = 1e-6;
            let fp = flow(&perturbed(&s, i, h), &m.ball);
            let fm = flow(&perturbed(&s, i, -h), &m.ball);
            let col = (fp - fm) / (2.0 * h);
            for r in 0..9 {
                assert!(
                    (col[r] - a[(r, i)]).abs() < 1e-6,
                    "A[{r},{i}] {} vs {}",
                    a[(r, i)],
                    col[r]
                );
            }
        }
    }

    fn check_bounce_jacobian(s: BallState<f64>) {
        let m = BallModel::<f64>::default();
        let j = bounce_jacobian(&s, &m.ball, &m.bounce);
        for i in 0..9 {
            let h = 1e-7;
            let xp = state_vector(&table_bounce(&perturbed(&s, i, h), &m.ball, &m.bounce));
            let xm = state_vector(&table_bounce(&perturbed(&s, i, -h), &m.ball, &m.bounce));
            let col = (xp - xm) / (2.0 * h);
            for r in 0..9 {
                assert!(
                    (col[r] - j[(r, i)]).abs() < 1e-5,
                    "J[{r},{i}] {} vs {}",
                    j[(r, i)],
                    col[r]
                );
            }
        }
    }

    #[test]
    fn bounce_jacobian_sliding_matches_finite_differences() {
        // Fast ball, little spin: slip large, the sliding branch.
        check_bounce_jacobian(state(
            [0.0, -0.5, 0.02],
            [-1.0, -5.0, -2.5],
            [10.0, 5.0, 3.0],
        ));
    }

    #[test]
    fn bounce_jacobian_rolling_matches_finite_differences() {
        // Slow ball: α reaches α_max, the rolling branch.
        check_bounce_jacobian(state([0.0, -0.5, 0.02], [0.2, -0.5, -3.0], [0.0, 0.0, 0.0]));
    }

    /// The saltation matrix predicts how a perturbation of the state before a bounce moves
    /// the state after it, touch-time shift and dwell included, against two rollouts.
    #[test]
    fn saltation_matches_rollouts() {
        let m = BallModel::<f64>::default();
        let s0 = state([0.1, -0.2, 0.10], [-1.0, -4.0, -2.0], [30.0, -10.0, 5.0]);
        let dt = 1e-5;
        let t_end = 0.08;
        let run = |s: BallState<f64>| {
            let opts = RolloutOptions::default()
                .with_dt_s(dt)
                .with_max_steps(100_000);
            let mut touch = None;
            let mut last = s;
            for smp in Rollout::new(s, 0.0, &m, opts).expect("valid") {
                if let Some(crate::ball::Event::Bounce { t_s, before, after }) = smp.event {
                    touch.get_or_insert((t_s, before, after));
                }
                last = smp.state;
                if smp.t_s >= t_end - 0.5 * dt {
                    break;
                }
            }
            (touch.expect("bounces"), last)
        };
        let ((tc, before, after), end0) = run(s0);
        // Propagate a perturbation linearly: flight to the touch, Ξ, flight to t_end.
        let d = m.bounce.dwell_s;
        let mut takeoff = after;
        takeoff.pos.x += after.vel.x * d;
        takeoff.pos.y += after.vel.y * d;
        let xi = saltation(&before, &takeoff, &m.ball, &m.bounce, d);
        let steps = |s: &BallState<f64>, t: f64| {
            let n = (t / 1e-4).ceil().max(1.0) as usize;
            let h = t / n as f64;
            let mut f = Mat9::identity();
            let mut x = *s;
            for _ in 0..n {
                f = transition(&x, &m.ball, h) * f;
                x = rk4_step(&x, h, &m.ball);
            }
            f
        };
        let f_pre = steps(&s0, tc);
        let f_post = steps(&takeoff, t_end - tc - d);
        let total = f_post * xi * f_pre;
        for i in [2usize, 3, 5, 7] {
            let eps = if i == 2 { 2e-4 } else { 1e-3 };
            let (_, end1) = run(perturbed(&s0, i, eps));
            let got = (state_vector(&end1) - state_vector(&end0)) / eps;
            let lin = total.column(i);
            for r in 0..9 {
                let tol = 2e-2 * (1.0 + lin[r].abs());
                assert!(
                    (got[r] - lin[r]).abs() < tol,
                    "d x[{r}] / d x0[{i}]: {} vs {}",
                    got[r],
                    lin[r]
                );
            }
        }
    }
}

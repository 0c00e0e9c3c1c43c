//! The paper's method (Su et al. eqs 11-16): a quadratic per axis with a constant
//! acceleration equal to drag at the landing velocity plus gravity, solved by
//! Levenberg–Marquardt.

use super::super::error::StrikeError;
use super::{ShotPhysics, ShotRequest, SolveStatus};
use crate::math::{Real, Vec3, lit};
use nalgebra::{Matrix3, SMatrix, SVector};

/// Options of [`outgoing_velocity_paper`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PaperOptions {
    /// Levenberg–Marquardt iteration cap.
    pub max_iterations: usize,
    /// Return the last iterate with [`SolveStatus::OutOfIterations`] instead of
    /// [`StrikeError::NotConverged`] when the cap is hit.
    pub accept_unconverged: bool,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            accept_unconverged: false,
        }
    }
}

impl PaperOptions {
    /// Sets the iteration cap.
    #[must_use]
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }

    /// Accepts an unconverged answer (status [`SolveStatus::OutOfIterations`]).
    #[must_use]
    pub fn with_accept_unconverged(mut self, yes: bool) -> Self {
        self.accept_unconverged = yes;
        self
    }
}

/// The answer of the paper's method: the quadratic `p(t) = a t² + b t + p_h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperShot<T: Real> {
    /// The desired outgoing velocity V_back = b (Su, after eq 16), m/s.
    pub velocity: Vec3<T>,
    /// The model's constant acceleration 2a (Su, eq 15), m/s².
    pub acceleration_m_s2: Vec3<T>,
    /// The model's landing velocity 2a t_f + b (Su, eq 13 at t_f), m/s.
    pub landing_velocity: Vec3<T>,
    /// t_f, s.
    pub flight_time_s: T,
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
    /// max |r| of the seven residuals at the answer (m, m/s², m/s).
    pub residual: T,
    /// Whether the tolerance was met.
    pub status: SolveStatus,
}

/// The paper's desired outgoing velocity (Su et al., eqs 11-16, as read in `seed-notes.md`).
///
/// Model: each axis is a quadratic in t, `p(t) = a t² + b t + c` (eq 11); at t = 0 the ball
/// is at the hit point, so `c = p_h` (eq 12) and `v(t) = 2a t + b` (eq 13).
///
/// Unknowns (7): `a = (a_x, a_y, a_z)`, `b = (b_x, b_y, b_z)`, `t_f`.
///
/// Residuals (7), with `v_L = 2a t_f + b` and `s = sqrt(V_xyd² + v_Lz²)` (the speed at the
/// landing as eq 15 reads it, its horizontal part replaced by V_xyd from eq 16):
///
/// ```text
/// r_1..3 = a t_f² + b t_f − (p_L − p_h)              eq 14: at p_L at t_f     [m]
/// r_4..6 = 2a + k_d s v_L + g ẑ                        eq 15: constant accel.  [m/s²]
/// r_7    = (v_Lx² + v_Ly² − V_xyd²) / (2 V_xyd)        eq 16: landing speed    [m/s]
/// ```
///
/// (r_7 is eq 16 divided by 2V_xyd to give it the units of a speed; the root is the same.)
/// The system is square; it is solved by Levenberg–Marquardt with Marquardt's diagonal
/// scaling and the analytic Jacobian, from the drag-free solution (`a = −g ẑ/2`,
/// `t_f = D/V_xyd` with D the horizontal distance). The answer is V_back = b. The acceleration
/// is drag at the landing, the slowest point of the flight, so the model under-estimates drag
/// and its answer falls short when flown through the real flight (`docs/strike.md`).
///
/// Uses only `drag_per_m`, `gravity_m_s2` and `ball_radius_m` of `physics`.
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs (NaN, speed ≤ 0, hit point at or below
/// the landing height, landing point directly below the hit point);
/// [`StrikeError::NotConverged`] when the cap is hit (unless `accept_unconverged`), the step
/// system is singular, or the flight time comes out ≤ 0.
pub fn outgoing_velocity_paper<T: Real>(
    req: &ShotRequest<T>,
    physics: &ShotPhysics<T>,
    opts: PaperOptions,
) -> Result<PaperShot<T>, StrikeError> {
    physics.validate()?;
    req.validate(physics.ball_radius_m)?;
    let sys = PaperSystem {
        delta: req.land_point(physics.ball_radius_m) - req.hit_point_m,
        speed: req.land_speed_xy_mps,
        drag: physics.drag_per_m,
        g: physics.gravity_m_s2,
    };
    let eps = T::default_epsilon();
    let scale = T::one() + sys.delta.amax() + sys.g + sys.speed;
    let tol_stop = eps * lit::<T>(64.0) * scale;
    let tol_accept = eps.sqrt() * scale;

    // Drag-free start: t_f = D/V, b_xy = Δ_xy/t_f, b_z = (Δz + g t_f²/2)/t_f, a = −g ẑ/2.
    let t0 = sys.delta.xy().norm() / sys.speed;
    let half = lit::<T>(0.5);
    let mut u = SVector::<T, 7>::from_fn(|i, _| match i {
        2 => -sys.g * half,
        3 => sys.delta.x / t0,
        4 => sys.delta.y / t0,
        5 => (sys.delta.z + sys.g * t0 * t0 * half) / t0,
        6 => t0,
        _ => T::zero(),
    });
    let mut r = sys.residual(&u);
    let mut cost = r.norm_squared();
    let mut lambda = lit::<T>(1e-3);
    let mut status = SolveStatus::OutOfIterations;
    let mut iterations = 0;
    while iterations < opts.max_iterations {
        if r.amax() <= tol_stop {
            status = SolveStatus::Converged;
            break;
        }
        iterations += 1;
        let jac = sys.jacobian(&u);
        let jtj = jac.transpose() * jac;
        let grad = jac.transpose() * r;
        let mut improved = false;
        for _ in 0..16 {
            let mut damped = jtj;
            for (j, col) in damped.data.0.iter_mut().enumerate() {
                if let Some(x) = col.get_mut(j) {
                    *x = *x + lambda * (*x + eps);
                }
            }
            let Some(chol) = crate::linalg::cholesky(&damped) else {
                lambda *= lit(10.0);
                continue;
            };
            let step = -chol.solve(&grad);
            let trial = u + step;
            let r_trial = sys.residual(&trial);
            let cost_trial = r_trial.norm_squared();
            if cost_trial.is_finite() && cost_trial < cost {
                u = trial;
                r = r_trial;
                cost = cost_trial;
                lambda = (lambda * lit(0.1)).max(lit(1e-12));
                improved = true;
                break;
            }
            lambda *= lit(10.0);
        }
        if !improved {
            // No step lowers the cost: a minimum at rounding level, or a stall.
            if r.amax() <= tol_accept {
                status = SolveStatus::Converged;
            }
            break;
        }
    }
    if status != SolveStatus::Converged && r.amax() <= tol_stop {
        status = SolveStatus::Converged;
    }
    let t_f = flight_time(&u);
    if t_f.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) || !finite7(&u) {
        return Err(StrikeError::NotConverged(
            "paper method: no positive flight time",
        ));
    }
    if status != SolveStatus::Converged && !opts.accept_unconverged {
        return Err(StrikeError::NotConverged(
            "paper method: Levenberg-Marquardt iteration cap",
        ));
    }
    let (a, b) = split(&u);
    Ok(PaperShot {
        velocity: b,
        acceleration_m_s2: a * lit::<T>(2.0),
        landing_velocity: a * (lit::<T>(2.0) * t_f) + b,
        flight_time_s: t_f,
        iterations,
        residual: r.amax(),
        status,
    })
}

/// Su eqs 14-16 as residuals of u = (a, b, t_f).
pub(crate) struct PaperSystem<T: Real> {
    /// p_L − p_h, m.
    delta: Vec3<T>,
    /// V_xyd, m/s.
    speed: T,
    /// k_d, 1/m.
    drag: T,
    /// g, m/s².
    g: T,
}

pub(crate) fn split<T: Real>(u: &SVector<T, 7>) -> (Vec3<T>, Vec3<T>) {
    let [[a0, a1, a2, b0, b1, b2, _]] = u.data.0;
    (Vec3::new(a0, a1, a2), Vec3::new(b0, b1, b2))
}

/// The flight time t_f, the last component of u.
fn flight_time<T: Real>(u: &SVector<T, 7>) -> T {
    let [[.., t_f]] = u.data.0;
    t_f
}

pub(crate) fn finite7<T: Real>(u: &SVector<T, 7>) -> bool {
    u.iter().all(|x| x.is_finite())
}

impl<T: Real> PaperSystem<T> {
    fn residual(&self, u: &SVector<T, 7>) -> SVector<T, 7> {
        let (a, b) = split(u);
        let t = flight_time(u);
        let two = lit::<T>(2.0);
        let v_l = a * (two * t) + b; // Su, eq. 13 at t_f
        let s = (self.speed * self.speed + v_l.z * v_l.z).sqrt(); // Su, text after eq. 15
        let pos = a * (t * t) + b * t - self.delta; // Su, eq. 14 (c = p_h, eq. 12)
        let acc = a * two + v_l * (self.drag * s) + crate::math::ez() * self.g; // Su, eq. 15
        let spd = (v_l.x * v_l.x + v_l.y * v_l.y - self.speed * self.speed) / (two * self.speed); // Su, eq. 16
        SVector::<T, 7>::from_fn(|i, _| match i {
            0 => pos.x,
            1 => pos.y,
            2 => pos.z,
            3 => acc.x,
            4 => acc.y,
            5 => acc.z,
            _ => spd,
        })
    }

    /// ∂r/∂u. With `M = k_d (s I + (v_Lz/s) v_L e_zᵀ)` = ∂(k_d s v_L)/∂v_L and
    /// `h = (v_Lx, v_Ly, 0)/V`: rows 1-3 `[t² I, t I, v_L]`, rows 4-6 `[2I + 2t M, M, 2 M a]`,
    /// row 7 `[2t hᵀ, hᵀ, 2 hᵀa]`.
    fn jacobian(&self, u: &SVector<T, 7>) -> SMatrix<T, 7, 7> {
        let (a, b) = split(u);
        let t = flight_time(u);
        let two = lit::<T>(2.0);
        let v_l = a * (two * t) + b;
        let s = (self.speed * self.speed + v_l.z * v_l.z).sqrt();
        let mut m = Matrix3::identity() * (self.drag * s);
        if s > T::zero() {
            m += v_l * crate::math::ez().transpose() * (self.drag * v_l.z / s);
        }
        let h = Vec3::new(v_l.x, v_l.y, T::zero()) / self.speed;
        let ma = m * a * two;
        let ha = h.dot(&a) * two;
        // Column by column (u = a, b, t_f), from M's columns and the components: no index.
        let eye = |k: usize, r: usize| if k == r { T::one() } else { T::zero() };
        let a_col = |k: usize, [m0, m1, m2]: [T; 3], hk: T| {
            [
                eye(k, 0) * t * t,
                eye(k, 1) * t * t,
                eye(k, 2) * t * t,
                eye(k, 0) * two + m0 * two * t,
                eye(k, 1) * two + m1 * two * t,
                eye(k, 2) * two + m2 * two * t,
                hk * two * t,
            ]
        };
        let b_col = |k: usize, [m0, m1, m2]: [T; 3], hk: T| {
            [eye(k, 0) * t, eye(k, 1) * t, eye(k, 2) * t, m0, m1, m2, hk]
        };
        let [mc0, mc1, mc2] = m.data.0;
        let [[h0, h1, h2]] = h.data.0;
        let [[v0, v1, v2]] = v_l.data.0;
        let [[ma0, ma1, ma2]] = ma.data.0;
        SMatrix::from_data(nalgebra::ArrayStorage([
            a_col(0, mc0, h0),
            a_col(1, mc1, h1),
            a_col(2, mc2, h2),
            b_col(0, mc0, h0),
            b_col(1, mc1, h1),
            b_col(2, mc2, h2),
            [v0, v1, v2, ma0, ma1, ma2, ha],
        ]))
    }
}

/// The paper's system reduced to one scalar equation (used to seed the exact solver and to
/// check the Levenberg–Marquardt answer). Eliminating `b = v_L − 2a t_f` from eq 14 and `a`
/// with eq 15 gives `p_L − p_h = v_L τ' + g ẑ t_f²/2` with `τ' = t_f + k_d s t_f²/2`; eq 16
/// makes `τ' = D/V_xyd = τ`, so `v_Lz = (Δz − g t_f²/2)/τ` and
/// `f(t_f) = t_f + k_d s(t_f) t_f²/2 − τ = 0` on `(0, τ]` (f(0) < 0 ≤ f(τ)).
/// Returns `(t_f, b)`.
pub(crate) fn paper_reduced<T: Real>(
    delta: &Vec3<T>,
    speed: T,
    drag: T,
    g: T,
) -> Option<(T, Vec3<T>)> {
    let dist = delta.xy().norm();
    let tau = dist / speed;
    let half = lit::<T>(0.5);
    let vz = |t: T| (delta.z - g * t * t * half) / tau;
    let f = |t: T| {
        let v = vz(t);
        let s = (speed * speed + v * v).sqrt();
        t + drag * s * t * t * half - tau
    };
    let (mut lo, mut hi) = (T::zero(), tau);
    // Start from the estimate with s ≈ V: t + k V t²/2 = τ.
    let kv = drag * speed;
    let mut t = if kv > T::zero() {
        ((T::one() + lit::<T>(2.0) * kv * tau).sqrt() - T::one()) / kv
    } else {
        tau
    };
    for _ in 0..64 {
        let ft = f(t);
        if ft > T::zero() {
            hi = t
        } else {
            lo = t
        }
        if ft == T::zero() || hi - lo <= T::default_epsilon() * lit::<T>(4.0) * tau {
            break;
        }
        // Newton with a numerical slope, kept inside the bracket (else bisection).
        let h = (hi - lo) * lit::<T>(1e-3) + T::default_epsilon() * tau;
        let slope = (f(t + h) - ft) / h;
        let next = t - ft / slope;
        t = if slope > T::zero() && next > lo && next < hi {
            next
        } else {
            (lo + hi) * half
        };
    }
    let v_lz = vz(t);
    let v_l = Vec3::new(speed * delta.x / dist, speed * delta.y / dist, v_lz);
    let s = (speed * speed + v_lz * v_lz).sqrt();
    // b = v_L − 2a t_f with 2a = −(k_d s v_L + g ẑ).
    let b = v_l + (v_l * (drag * s) + crate::math::ez() * g) * t;
    if t > T::zero() && crate::math::finite3(&b) {
        Some((t, b))
    } else {
        None
    }
}

//! The desired outgoing velocity: the ball's velocity just after the hit that makes it land
//! on a target point of the opponent's half at a given horizontal landing speed.
//!
//! Two methods, on the same physics so that they can be compared:
//! - [`outgoing_velocity_paper`]: Su et al. eqs 11-16, a quadratic per axis with a constant
//!   acceleration equal to drag at the landing velocity plus gravity, solved by
//!   Levenberg–Marquardt;
//! - [`outgoing_velocity_exact`]: shooting through the real flight
//!   `a = −g ẑ − (k_d|v| + c_v) v + k_m ω×v`, `dω/dt = −c_w ω` (RK4, fixed step), Newton on
//!   the three components of the outgoing velocity with the sensitivity Jacobian integrated
//!   along the flight, and a net-clearance check.
//!
//! [`fly_to_landing`] flies a given outgoing velocity through the real flight: it tells how far
//! the paper's answer lands from the target.
//!
//! Frame-agnostic with z up and the table surface at z = 0: the ball's centre touches down at
//! z = ball radius. The net is a plane of constant y ([`NetSpec`], default: table frame T).

use super::error::{StrikeError, check_finite, check_finite3, check_positive};
use crate::ball::{BallParams, acceleration, spin_rate};
use crate::math::{Real, Vec2, Vec3, hermite_root, lit};
use nalgebra::{Matrix3, SMatrix, SVector};

/// Iteration cap of the Hermite start of a landing or net crossing inside a step.
const HERMITE_ITERATIONS: u32 = 8;

/// The flight model of the shot:
/// `a = −g ẑ − (k_d|v| + c_v) v + k_m ω×v`, `dω/dt = −c_w ω`.
///
/// The paper's physics (Su eq 15) is the quadratic drag and gravity alone
/// ([`ShotPhysics::paper`], also the default); the full model of `docs/physics.md` adds the
/// Stokes, Magnus and spin-decay terms ([`ShotPhysics::from_ball`]). The paper method uses
/// only `drag_per_m`, `gravity_m_s2` and `ball_radius_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotPhysics<T: Real> {
    /// Quadratic drag k_d, 1/m.
    pub drag_per_m: T,
    /// Linear (Stokes) drag c_v, 1/s.
    pub stokes_per_s: T,
    /// Magnus coefficient k_m (a = k_m ω×v).
    pub magnus: T,
    /// Spin decay c_w, 1/s.
    pub spin_decay_per_s: T,
    /// Gravity magnitude, m/s², along −z.
    pub gravity_m_s2: T,
    /// Ball radius, m: the height of the ball's centre at touch-down.
    pub ball_radius_m: T,
}

impl<T: Real> Default for ShotPhysics<T> {
    /// The paper's physics with the defaults of the issue: k_d = 0.13398 1/m (`docs/physics.md`),
    /// g = 9.81 m/s², r = 0.02 m; no Stokes, Magnus or spin.
    fn default() -> Self {
        Self::paper(lit(0.13398), lit(9.81), lit(0.02))
    }
}

impl<T: Real> ShotPhysics<T> {
    /// Drag and gravity only: `a = −k_d|v|v − g ẑ` (Su, eq. 15).
    pub fn paper(drag_per_m: T, gravity_m_s2: T, ball_radius_m: T) -> Self {
        Self {
            drag_per_m,
            stokes_per_s: T::zero(),
            magnus: T::zero(),
            spin_decay_per_s: T::zero(),
            gravity_m_s2,
            ball_radius_m,
        }
    }

    /// The full flight model of the ball module's parameters.
    pub fn from_ball(p: &BallParams<T>) -> Self {
        Self {
            drag_per_m: p.drag_per_m,
            stokes_per_s: p.stokes_per_s,
            magnus: p.magnus,
            spin_decay_per_s: p.spin_decay_per_s,
            gravity_m_s2: p.gravity_m_s2,
            ball_radius_m: p.radius_m,
        }
    }

    /// Refuses NaN/infinite values, negative drag, decay or radius, and gravity ≤ 0.
    pub fn validate(&self) -> Result<(), StrikeError> {
        check_finite(self.drag_per_m, "drag_per_m is NaN or infinite")?;
        check_finite(self.stokes_per_s, "stokes_per_s is NaN or infinite")?;
        check_finite(self.magnus, "magnus is NaN or infinite")?;
        check_finite(self.spin_decay_per_s, "spin_decay_per_s is NaN or infinite")?;
        check_finite(self.gravity_m_s2, "gravity_m_s2 is NaN or infinite")?;
        check_finite(self.ball_radius_m, "ball_radius_m is NaN or infinite")?;
        if self.drag_per_m < T::zero()
            || self.stokes_per_s < T::zero()
            || self.spin_decay_per_s < T::zero()
        {
            return Err(StrikeError::InvalidInput(
                "drag, Stokes and spin-decay coefficients must be >= 0",
            ));
        }
        if self.gravity_m_s2 <= T::zero() {
            return Err(StrikeError::InvalidInput("gravity_m_s2 must be > 0"));
        }
        if self.ball_radius_m < T::zero() {
            return Err(StrikeError::InvalidInput("ball_radius_m must be >= 0"));
        }
        Ok(())
    }

    /// The coefficients as the ball module's parameters (the mass is not in the law).
    #[inline]
    fn law(&self) -> BallParams<T> {
        BallParams {
            mass_kg: T::one(),
            radius_m: self.ball_radius_m,
            gravity_m_s2: self.gravity_m_s2,
            drag_per_m: self.drag_per_m,
            stokes_per_s: self.stokes_per_s,
            magnus: self.magnus,
            spin_decay_per_s: self.spin_decay_per_s,
        }
    }

    /// The acceleration at velocity `v` and spin `w`, m/s²: the flight law of
    /// [`crate::ball::acceleration`].
    #[inline]
    pub fn accel(&self, v: &Vec3<T>, w: &Vec3<T>) -> Vec3<T> {
        acceleration(v, w, &self.law())
    }

    /// ∂a/∂v = −(k_d|v| + c_v) I − k_d v vᵀ/|v| + k_m [ω]×.
    #[inline]
    fn accel_jacobian(&self, v: &Vec3<T>, w: &Vec3<T>) -> Matrix3<T> {
        let speed = v.norm();
        let mut jac = w.cross_matrix() * self.magnus
            - Matrix3::identity() * (self.drag_per_m * speed + self.stokes_per_s);
        if speed > T::zero() {
            jac -= v * v.transpose() * (self.drag_per_m / speed);
        }
        jac
    }
}

/// The net: a vertical plane of constant y that the ball's centre must cross at a height of at
/// least `top_z_m + ball radius + margin_m`. Its extent along x is not modelled (a wide net).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetSpec<T: Real> {
    /// y of the net plane, m.
    pub plane_y_m: T,
    /// Height of the net's top, m.
    pub top_z_m: T,
    /// Extra clearance above the ball radius, m.
    pub margin_m: T,
}

impl<T: Real> Default for NetSpec<T> {
    /// Table frame T: the net at y = 0, its top at 0.1525 m, no extra margin.
    fn default() -> Self {
        Self::table_frame()
    }
}

impl<T: Real> NetSpec<T> {
    /// Table frame T: net at y = 0, top at z = 0.1525 m (ITTF), no extra margin.
    pub fn table_frame() -> Self {
        Self {
            plane_y_m: T::zero(),
            top_z_m: lit(0.1525),
            margin_m: T::zero(),
        }
    }

    /// Robot frame M ([`crate::frames`]): net at Y_M = 1.37 m.
    pub fn robot_frame() -> Self {
        Self {
            plane_y_m: crate::frames::table_y_to_robot(T::zero()),
            ..Self::table_frame()
        }
    }

    /// Sets the extra margin, m.
    #[must_use]
    pub fn with_margin(mut self, margin_m: T) -> Self {
        self.margin_m = margin_m;
        self
    }

    fn validate(&self) -> Result<(), StrikeError> {
        check_finite(self.plane_y_m, "net plane_y_m is NaN or infinite")?;
        check_finite(self.top_z_m, "net top_z_m is NaN or infinite")?;
        check_finite(self.margin_m, "net margin_m is NaN or infinite")
    }
}

/// What the return must do: leave `hit_point_m`, land at `land_xy_m` (centre at z = ball
/// radius) with a horizontal speed `land_speed_xy_mps` (the V_xyd of Su, eq 16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotRequest<T: Real> {
    /// The hit point p_h, m.
    pub hit_point_m: Vec3<T>,
    /// (x_L, y_L) of the landing point p_L, m.
    pub land_xy_m: Vec2<T>,
    /// V_xyd: horizontal speed at the landing, m/s, > 0.
    pub land_speed_xy_mps: T,
}

impl<T: Real> ShotRequest<T> {
    /// A request from its three parts.
    pub fn new(hit_point_m: Vec3<T>, land_xy_m: Vec2<T>, land_speed_xy_mps: T) -> Self {
        Self {
            hit_point_m,
            land_xy_m,
            land_speed_xy_mps,
        }
    }

    /// The landing point p_L = (x_L, y_L, r).
    pub fn land_point(&self, ball_radius_m: T) -> Vec3<T> {
        Vec3::new(self.land_xy_m.x, self.land_xy_m.y, ball_radius_m)
    }

    fn validate(&self, ball_radius_m: T) -> Result<(), StrikeError> {
        check_finite3(&self.hit_point_m, "hit point is NaN or infinite")?;
        check_finite(self.land_xy_m.x, "landing point is NaN or infinite")?;
        check_finite(self.land_xy_m.y, "landing point is NaN or infinite")?;
        check_finite(self.land_speed_xy_mps, "landing speed is NaN or infinite")?;
        if self.land_speed_xy_mps <= T::zero() {
            return Err(StrikeError::InvalidInput("landing speed must be > 0"));
        }
        if self.hit_point_m.z <= ball_radius_m {
            return Err(StrikeError::InvalidInput(
                "hit point must be above the landing height (ball radius)",
            ));
        }
        let d = self.land_xy_m - self.hit_point_m.xy();
        let scale = T::one() + self.hit_point_m.xy().norm() + self.land_xy_m.norm();
        if d.norm() <= T::default_epsilon().sqrt() * scale {
            return Err(StrikeError::InvalidInput(
                "landing point is directly below the hit point",
            ));
        }
        Ok(())
    }
}

/// Whether an iterative solver met its tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolveStatus {
    /// The tolerance was met.
    Converged,
    /// The iteration cap was hit first (only returned with `accept_unconverged`).
    OutOfIterations,
}

// ---------------------------------------------------------------------------------------
// (a) The paper's method.
// ---------------------------------------------------------------------------------------

/// Options of [`outgoing_velocity_paper`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
            let damped = SMatrix::<T, 7, 7>::from_fn(|i, j| {
                let x = jtj.get((i, j)).copied().unwrap_or(T::zero());
                if i == j { x + lambda * (x + eps) } else { x }
            });
            let Some(chol) = damped.cholesky() else {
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
    let t_f = u.get(6).copied().unwrap_or(T::zero());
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
struct PaperSystem<T: Real> {
    /// p_L − p_h, m.
    delta: Vec3<T>,
    /// V_xyd, m/s.
    speed: T,
    /// k_d, 1/m.
    drag: T,
    /// g, m/s².
    g: T,
}

fn split<T: Real>(u: &SVector<T, 7>) -> (Vec3<T>, Vec3<T>) {
    let at = |i: usize| u.get(i).copied().unwrap_or(T::zero());
    (
        Vec3::new(at(0), at(1), at(2)),
        Vec3::new(at(3), at(4), at(5)),
    )
}

fn finite7<T: Real>(u: &SVector<T, 7>) -> bool {
    u.iter().all(|x| x.is_finite())
}

impl<T: Real> PaperSystem<T> {
    fn residual(&self, u: &SVector<T, 7>) -> SVector<T, 7> {
        let (a, b) = split(u);
        let t = u.get(6).copied().unwrap_or(T::zero());
        let two = lit::<T>(2.0);
        let v_l = a * (two * t) + b; // Su, eq. 13 at t_f
        let s = (self.speed * self.speed + v_l.z * v_l.z).sqrt(); // Su, text after eq. 15
        let pos = a * (t * t) + b * t - self.delta; // Su, eq. 14 (c = p_h, eq. 12)
        let acc = a * two + v_l * (self.drag * s) + Vec3::z() * self.g; // Su, eq. 15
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
        let t = u.get(6).copied().unwrap_or(T::zero());
        let two = lit::<T>(2.0);
        let v_l = a * (two * t) + b;
        let s = (self.speed * self.speed + v_l.z * v_l.z).sqrt();
        let mut m = Matrix3::identity() * (self.drag * s);
        if s > T::zero() {
            m += v_l * Vec3::z().transpose() * (self.drag * v_l.z / s);
        }
        let h = Vec3::new(v_l.x, v_l.y, T::zero()) / self.speed;
        let ma = m * a * two;
        let ha = h.dot(&a) * two;
        SMatrix::<T, 7, 7>::from_fn(|i, j| {
            let m_ij = |ii: usize, jj: usize| m.get((ii, jj)).copied().unwrap_or(T::zero());
            let eye = |ii: usize, jj: usize| if ii == jj { T::one() } else { T::zero() };
            let comp = |v: &Vec3<T>, k: usize| v.get(k).copied().unwrap_or(T::zero());
            match (i, j) {
                (0..=2, 0..=2) => eye(i, j) * t * t,
                (0..=2, 3..=5) => eye(i, j - 3) * t,
                (0..=2, _) => comp(&v_l, i),
                (3..=5, 0..=2) => eye(i - 3, j) * two + m_ij(i - 3, j) * two * t,
                (3..=5, 3..=5) => m_ij(i - 3, j - 3),
                (3..=5, _) => comp(&ma, i - 3),
                (_, 0..=2) => comp(&h, j) * two * t,
                (_, 3..=5) => comp(&h, j - 3),
                _ => ha,
            }
        })
    }
}

/// The paper's system reduced to one scalar equation (used to seed the exact solver and to
/// check the Levenberg–Marquardt answer). Eliminating `b = v_L − 2a t_f` from eq 14 and `a`
/// with eq 15 gives `p_L − p_h = v_L τ' + g ẑ t_f²/2` with `τ' = t_f + k_d s t_f²/2`; eq 16
/// makes `τ' = D/V_xyd = τ`, so `v_Lz = (Δz − g t_f²/2)/τ` and
/// `f(t_f) = t_f + k_d s(t_f) t_f²/2 − τ = 0` on `(0, τ]` (f(0) < 0 ≤ f(τ)).
/// Returns `(t_f, b)`.
fn paper_reduced<T: Real>(delta: &Vec3<T>, speed: T, drag: T, g: T) -> Option<(T, Vec3<T>)> {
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
    let b = v_l + (v_l * (drag * s) + Vec3::z() * g) * t;
    if t > T::zero() && crate::math::finite3(&b) {
        Some((t, b))
    } else {
        None
    }
}

// ---------------------------------------------------------------------------------------
// The real flight.
// ---------------------------------------------------------------------------------------

/// Options of the flight integration ([`fly_to_landing`], [`outgoing_velocity_exact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightOptions<T: Real> {
    /// RK4 step, s.
    pub dt_s: T,
    /// Step cap: the ball must land within `max_steps · dt_s`.
    pub max_steps: usize,
    /// Spin of the ball just after the hit, rad/s (matters only with Magnus).
    pub spin_radps: Vec3<T>,
    /// The net to clear; `None`: no net.
    pub net: Option<NetSpec<T>>,
}

impl<T: Real> Default for FlightOptions<T> {
    /// 10 ms steps (RK4 with the event located inside the step: within 2e-8 m and 6e-8 m/s of
    /// a 0.05 ms integration at the landing, full model with spin up to 300 rad/s), at most 500
    /// steps (5 s), no spin, the net of table frame T.
    fn default() -> Self {
        Self {
            dt_s: lit(0.01),
            max_steps: 500,
            spin_radps: Vec3::zeros(),
            net: Some(NetSpec::table_frame()),
        }
    }
}

impl<T: Real> FlightOptions<T> {
    /// Sets the RK4 step, s.
    #[must_use]
    pub fn with_dt(mut self, dt_s: T) -> Self {
        self.dt_s = dt_s;
        self
    }

    /// Sets the step cap.
    #[must_use]
    pub fn with_max_steps(mut self, n: usize) -> Self {
        self.max_steps = n;
        self
    }

    /// Sets the spin after the hit, rad/s.
    #[must_use]
    pub fn with_spin(mut self, spin_radps: Vec3<T>) -> Self {
        self.spin_radps = spin_radps;
        self
    }

    /// Sets the net (`None`: no net).
    #[must_use]
    pub fn with_net(mut self, net: Option<NetSpec<T>>) -> Self {
        self.net = net;
        self
    }

    fn validate(&self) -> Result<(), StrikeError> {
        check_finite(self.dt_s, "dt_s is NaN or infinite")?;
        if !(self.dt_s > T::zero() && self.dt_s <= lit(0.05)) {
            return Err(StrikeError::InvalidInput("dt_s must be in (0, 0.05] s"));
        }
        if self.max_steps == 0 {
            return Err(StrikeError::InvalidInput("max_steps must be >= 1"));
        }
        check_finite3(&self.spin_radps, "spin is NaN or infinite")?;
        if let Some(net) = &self.net {
            net.validate()?;
        }
        Ok(())
    }
}

/// Where and how the ball lands (its centre at z = ball radius, descending).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing<T: Real> {
    /// The ball's centre at touch-down, m (z = ball radius).
    pub point: Vec3<T>,
    /// The velocity at touch-down, m/s.
    pub velocity: Vec3<T>,
    /// The spin at touch-down, rad/s.
    pub spin_radps: Vec3<T>,
    /// Time from the hit to the touch-down, s.
    pub flight_time_s: T,
    /// Height of the ball's centre above `top_z_m + radius + margin_m` where it first crosses
    /// the net plane, m (negative: it hits the net); `None` without a net or a crossing.
    pub net_clearance_m: Option<T>,
}

/// The flight state and, when asked, its sensitivities to the initial velocity.
#[derive(Clone, Copy, Debug)]
struct Flow<T: Real> {
    p: Vec3<T>,
    v: Vec3<T>,
    w: Vec3<T>,
    /// ∂p/∂v0.
    dp: Matrix3<T>,
    /// ∂v/∂v0.
    dv: Matrix3<T>,
}

impl<T: Real> Flow<T> {
    fn start(p: Vec3<T>, v: Vec3<T>, w: Vec3<T>) -> Self {
        Self {
            p,
            v,
            w,
            dp: Matrix3::zeros(),
            dv: Matrix3::identity(),
        }
    }

    /// Time derivative: (v, a, −c_w ω, ∂v/∂v0, (∂a/∂v) ∂v/∂v0); without `SENS` the
    /// sensitivities are neither computed nor carried.
    #[inline]
    fn deriv<const SENS: bool>(&self, phys: &ShotPhysics<T>) -> Self {
        let (dp, dv) = if SENS {
            (self.dv, phys.accel_jacobian(&self.v, &self.w) * self.dv)
        } else {
            (self.dp, self.dv)
        };
        Self {
            p: self.v,
            v: phys.accel(&self.v, &self.w),
            w: spin_rate(&self.w, &phys.law()),
            dp,
            dv,
        }
    }

    #[inline]
    fn offset<const SENS: bool>(&self, k: &Self, h: T) -> Self {
        let (dp, dv) = if SENS {
            (self.dp + k.dp * h, self.dv + k.dv * h)
        } else {
            (self.dp, self.dv)
        };
        Self {
            p: self.p + k.p * h,
            v: self.v + k.v * h,
            w: self.w + k.w * h,
            dp,
            dv,
        }
    }

    /// One classical RK4 step of length `h`.
    fn rk4<const SENS: bool>(&self, h: T, phys: &ShotPhysics<T>) -> Self {
        let half = h * lit::<T>(0.5);
        let k1 = self.deriv::<SENS>(phys);
        let k2 = self.offset::<SENS>(&k1, half).deriv::<SENS>(phys);
        let k3 = self.offset::<SENS>(&k2, half).deriv::<SENS>(phys);
        let k4 = self.offset::<SENS>(&k3, h).deriv::<SENS>(phys);
        let two = lit::<T>(2.0);
        let w6 = h / lit::<T>(6.0);
        let (dp, dv) = if SENS {
            (
                self.dp + (k1.dp + (k2.dp + k3.dp) * two + k4.dp) * w6,
                self.dv + (k1.dv + (k2.dv + k3.dv) * two + k4.dv) * w6,
            )
        } else {
            (self.dp, self.dv)
        };
        Self {
            p: self.p + (k1.p + (k2.p + k3.p) * two + k4.p) * w6,
            v: self.v + (k1.v + (k2.v + k3.v) * two + k4.v) * w6,
            w: self.w + (k1.w + (k2.w + k3.w) * two + k4.w) * w6,
            dp,
            dv,
        }
    }
}

/// Integrates from the hit to the first descending crossing of z = ball radius.
fn fly<T: Real, const SENS: bool>(
    p0: &Vec3<T>,
    v0: &Vec3<T>,
    phys: &ShotPhysics<T>,
    opts: &FlightOptions<T>,
) -> Result<(Landing<T>, Flow<T>), StrikeError> {
    let r = phys.ball_radius_m;
    let dt = opts.dt_s;
    let mut s = Flow::start(*p0, *v0, opts.spin_radps);
    let mut t = T::zero();
    let mut net_clearance = None;
    for _ in 0..opts.max_steps {
        let next = s.rk4::<SENS>(dt, phys);
        if !(crate::math::finite3(&next.p) && crate::math::finite3(&next.v)) {
            return Err(StrikeError::Infeasible(
                "the flight diverges (non-finite state)",
            ));
        }
        let lands = s.p.z > r && next.p.z <= r;
        let theta_land = if lands {
            let (dz0, dz1) = (s.v.z * dt, next.v.z * dt);
            hermite_root(s.p.z, next.p.z, dz0, dz1, r, HERMITE_ITERATIONS)
        } else {
            T::one()
        };
        if let (Some(net), None) = (&opts.net, net_clearance) {
            let (a, b) = (s.p.y - net.plane_y_m, next.p.y - net.plane_y_m);
            if (a < T::zero()) != (b < T::zero()) || b == T::zero() {
                let (dy0, dy1) = (s.v.y * dt, next.v.y * dt);
                let th = hermite_root(a, b, dy0, dy1, T::zero(), HERMITE_ITERATIONS);
                if th <= theta_land {
                    let at = s.rk4::<false>(th * dt, phys);
                    net_clearance = Some(at.p.z - (net.top_z_m + r + net.margin_m));
                }
            }
        }
        if lands {
            // Step exactly to the crossing, then polish θ with the RK4 state itself.
            let mut th = theta_land;
            let mut end = s.rk4::<SENS>(th * dt, phys);
            for _ in 0..3 {
                if end.v.z >= T::zero() {
                    break;
                }
                let err = end.p.z - r;
                if err.abs() <= T::default_epsilon() * (T::one() + r.abs()) {
                    break;
                }
                th -= err / (end.v.z * dt);
                end = s.rk4::<SENS>(th * dt, phys);
            }
            let landing = Landing {
                point: Vec3::new(end.p.x, end.p.y, r),
                velocity: end.v,
                spin_radps: end.w,
                flight_time_s: t + th * dt,
                net_clearance_m: net_clearance,
            };
            return Ok((landing, end));
        }
        s = next;
        t += dt;
    }
    Err(StrikeError::Infeasible(
        "the ball does not land within max_steps * dt_s",
    ))
}

/// Flies the outgoing velocity `v0` from `hit_point` through the real flight (RK4 with
/// `opts.dt_s`) to its first descending crossing of z = ball radius.
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs or a hit point at or below the
/// landing height; [`StrikeError::Infeasible`] when the ball does not land within the step cap.
pub fn fly_to_landing<T: Real>(
    hit_point: &Vec3<T>,
    v0: &Vec3<T>,
    physics: &ShotPhysics<T>,
    opts: &FlightOptions<T>,
) -> Result<Landing<T>, StrikeError> {
    physics.validate()?;
    opts.validate()?;
    check_finite3(hit_point, "hit point is NaN or infinite")?;
    check_finite3(v0, "outgoing velocity is NaN or infinite")?;
    if hit_point.z <= physics.ball_radius_m {
        return Err(StrikeError::InvalidInput(
            "hit point must be above the landing height (ball radius)",
        ));
    }
    fly::<T, false>(hit_point, v0, physics, opts).map(|(landing, _)| landing)
}

// ---------------------------------------------------------------------------------------
// (b) The exact solver.
// ---------------------------------------------------------------------------------------

/// Options of [`outgoing_velocity_exact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactOptions<T: Real> {
    /// The flight integration: step, step cap, spin after the hit, net.
    pub flight: FlightOptions<T>,
    /// Newton iteration cap.
    pub max_iterations: usize,
    /// Converged when the landing point is within this of the target (each of x, y), m.
    pub position_tol_m: T,
    /// Converged when the landing speed is within this fraction of V_xyd.
    pub speed_tol_rel: T,
    /// The fastest outgoing ball the paddle can produce, m/s.
    pub max_speed_mps: T,
    /// Return the last iterate with [`SolveStatus::OutOfIterations`] instead of
    /// [`StrikeError::NotConverged`] when the cap is hit.
    pub accept_unconverged: bool,
    /// Newton's start; `None` (default): the paper's solution (its reduced form). A close
    /// guess (e.g. extrapolated from the solutions at neighbouring hit points) saves flights.
    pub initial_velocity: Option<Vec3<T>>,
}

impl<T: Real> Default for ExactOptions<T> {
    /// Default flight, 30 iterations, 0.1 mm and 1e-4 relative, 20 m/s outgoing at most,
    /// started from the paper's solution.
    fn default() -> Self {
        Self {
            flight: FlightOptions::default(),
            max_iterations: 30,
            position_tol_m: lit(1e-4),
            speed_tol_rel: lit(1e-4),
            max_speed_mps: lit(20.0),
            accept_unconverged: false,
            initial_velocity: None,
        }
    }
}

impl<T: Real> ExactOptions<T> {
    /// Sets the flight options.
    #[must_use]
    pub fn with_flight(mut self, flight: FlightOptions<T>) -> Self {
        self.flight = flight;
        self
    }

    /// Sets the spin after the hit, rad/s.
    #[must_use]
    pub fn with_spin(mut self, spin_radps: Vec3<T>) -> Self {
        self.flight.spin_radps = spin_radps;
        self
    }

    /// Sets the net (`None`: no net).
    #[must_use]
    pub fn with_net(mut self, net: Option<NetSpec<T>>) -> Self {
        self.flight.net = net;
        self
    }

    /// Sets the largest outgoing speed, m/s.
    #[must_use]
    pub fn with_max_speed(mut self, max_speed_mps: T) -> Self {
        self.max_speed_mps = max_speed_mps;
        self
    }

    /// Sets the tolerances: landing position, m, and landing speed, relative.
    #[must_use]
    pub fn with_tolerances(mut self, position_tol_m: T, speed_tol_rel: T) -> Self {
        self.position_tol_m = position_tol_m;
        self.speed_tol_rel = speed_tol_rel;
        self
    }

    /// Sets the Newton iteration cap.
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

    /// Sets Newton's start (`None`: the paper's solution).
    #[must_use]
    pub fn with_initial_velocity(mut self, v0: Option<Vec3<T>>) -> Self {
        self.initial_velocity = v0;
        self
    }

    fn validate(&self) -> Result<(), StrikeError> {
        self.flight.validate()?;
        if let Some(v) = &self.initial_velocity {
            check_finite3(v, "initial velocity is NaN or infinite")?;
        }
        check_positive(self.position_tol_m, "position_tol_m must be finite and > 0")?;
        check_positive(self.speed_tol_rel, "speed_tol_rel must be finite and > 0")?;
        check_positive(self.max_speed_mps, "max_speed_mps must be finite and > 0")
    }
}

/// The answer of the exact solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactShot<T: Real> {
    /// The outgoing velocity at the hit point, m/s.
    pub velocity: Vec3<T>,
    /// Where and how that velocity lands (its `flight_time_s` is the flight time).
    pub landing: Landing<T>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Whether the tolerances were met.
    pub status: SolveStatus,
}

/// The exact desired outgoing velocity: shoots through the real flight.
///
/// Unknowns: `v0 = (v0x, v0y, v0z)`. Residuals, with the landing the first descending
/// crossing of z = r of the RK4 flight from the hit point:
///
/// ```text
/// F(v0) = (x_land − x_L,  y_land − y_L,  |v_xy,land| − V_xyd)
/// ```
///
/// Newton on F with the exact sensitivity Jacobian: the variational equations
/// `d(∂p/∂v0)/dt = ∂v/∂v0`, `d(∂v/∂v0)/dt = (∂a/∂v)(∂v/∂v0)` are integrated with the flight,
/// and the landing time moves with v0 (`∂t_L/∂v0 = −e_zᵀ(∂p/∂v0)/v_z`), so
/// `∂p_L/∂v0 = ∂p/∂v0 − v_L e_zᵀ(∂p/∂v0)/v_z` and `∂v_L/∂v0 = ∂v/∂v0 − a_L e_zᵀ(∂p/∂v0)/v_z`.
/// Steps are damped by backtracking on `|Δx|² + |Δy|² + (t_f Δv)²` and capped at 5 m/s.
/// The start is the paper's solution (its reduced form), which lands within a few cm, or
/// `opts.initial_velocity` when given.
///
/// After convergence: the outgoing speed must be within `max_speed_mps`, and with a net the
/// ball must cross its plane at least `ball radius + margin` above its top.
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs, and with a net, a hit point and a
/// landing point on the same side of it; [`StrikeError::Infeasible`] for "net in the way",
/// "required outgoing speed exceeds max_speed_mps" or a ball that never lands;
/// [`StrikeError::NotConverged`] for the iteration cap (unless `accept_unconverged`), a
/// singular Jacobian or a failed line search.
pub fn outgoing_velocity_exact<T: Real>(
    req: &ShotRequest<T>,
    physics: &ShotPhysics<T>,
    opts: ExactOptions<T>,
) -> Result<ExactShot<T>, StrikeError> {
    physics.validate()?;
    opts.validate()?;
    req.validate(physics.ball_radius_m)?;
    if let Some(net) = &opts.flight.net {
        let a = req.hit_point_m.y - net.plane_y_m;
        let b = req.land_xy_m.y - net.plane_y_m;
        if (a * b).partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Less) {
            return Err(StrikeError::InvalidInput(
                "hit point and landing point must be on opposite sides of the net",
            ));
        }
    }
    let p0 = req.hit_point_m;
    let speed = req.land_speed_xy_mps;
    let delta = req.land_point(physics.ball_radius_m) - p0;
    let v0 = match opts.initial_velocity {
        Some(v) => v,
        None => match paper_reduced(&delta, speed, physics.drag_per_m, physics.gravity_m_s2) {
            Some((_, b)) => b,
            None => {
                let t = delta.xy().norm() / speed;
                Vec3::new(
                    delta.x / t,
                    delta.y / t,
                    (delta.z + physics.gravity_m_s2 * t * t * lit::<T>(0.5)) / t,
                )
            }
        },
    };
    let speed_error = StrikeError::Infeasible("required outgoing speed exceeds max_speed_mps");
    let eval = |v0: Vec3<T>| -> Result<Iterate<T>, StrikeError> {
        let (landing, end) = fly::<T, true>(&p0, &v0, physics, &opts.flight)?;
        let f = residual(&landing, &req.land_xy_m, speed);
        let tf = landing.flight_time_s;
        let merit = f.x * f.x + f.y * f.y + f.z * f.z * tf * tf;
        Ok(Iterate {
            v0,
            landing,
            end,
            f,
            merit,
        })
    };
    let mut cur = eval(v0)?;
    let mut iterations = 0;
    let max_step = lit::<T>(5.0);
    let converged = |f: &Vec3<T>| {
        f.x.abs() <= opts.position_tol_m
            && f.y.abs() <= opts.position_tol_m
            && f.z.abs() <= opts.speed_tol_rel * speed
    };
    let mut status = SolveStatus::OutOfIterations;
    loop {
        if converged(&cur.f) {
            status = SolveStatus::Converged;
            break;
        }
        if iterations >= opts.max_iterations {
            break;
        }
        iterations += 1;
        let jac = landing_jacobian(&cur.landing, &cur.end, physics);
        let Some(step) = jac.lu().solve(&(-cur.f)) else {
            return Err(StrikeError::NotConverged(
                "exact method: singular landing Jacobian",
            ));
        };
        let n = step.norm();
        let mut step = if n > max_step {
            step * (max_step / n)
        } else {
            step
        };
        // Backtracking: halve the Newton step until the merit drops (bounded).
        let mut accepted = None;
        for _ in 0..12 {
            match eval(cur.v0 + step) {
                Ok(trial) if trial.merit < cur.merit => {
                    accepted = Some(trial);
                    break;
                }
                _ => step *= lit::<T>(0.5),
            }
        }
        let Some(next) = accepted else {
            if cur.v0.norm() > opts.max_speed_mps {
                return Err(speed_error);
            }
            return Err(StrikeError::NotConverged(
                "exact method: line search failed",
            ));
        };
        cur = next;
        if cur.v0.norm() > opts.max_speed_mps * lit::<T>(2.0) {
            return Err(speed_error);
        }
    }
    if status != SolveStatus::Converged && !opts.accept_unconverged {
        if cur.v0.norm() > opts.max_speed_mps {
            return Err(speed_error);
        }
        return Err(StrikeError::NotConverged(
            "exact method: Newton iteration cap",
        ));
    }
    if cur.v0.norm() > opts.max_speed_mps {
        return Err(speed_error);
    }
    if opts.flight.net.is_some() {
        match cur.landing.net_clearance_m {
            Some(c) if c >= T::zero() => {}
            _ => return Err(StrikeError::Infeasible("net in the way")),
        }
    }
    let (v0, landing) = (cur.v0, cur.landing);
    Ok(ExactShot {
        velocity: v0,
        landing,
        iterations,
        status,
    })
}

/// One Newton iterate of the exact solver.
struct Iterate<T: Real> {
    v0: Vec3<T>,
    landing: Landing<T>,
    end: Flow<T>,
    /// F(v0).
    f: Vec3<T>,
    /// |F_x|² + |F_y|² + (t_f F_v)², m².
    merit: T,
}

/// F = (x − x_L, y − y_L, |v_xy| − V).
fn residual<T: Real>(landing: &Landing<T>, target: &Vec2<T>, speed: T) -> Vec3<T> {
    Vec3::new(
        landing.point.x - target.x,
        landing.point.y - target.y,
        landing.velocity.xy().norm() - speed,
    )
}

/// ∂F/∂v0 at the landing (see [`outgoing_velocity_exact`]).
fn landing_jacobian<T: Real>(
    landing: &Landing<T>,
    end: &Flow<T>,
    phys: &ShotPhysics<T>,
) -> Matrix3<T> {
    let v = end.v;
    let a = phys.accel(&end.v, &end.w);
    let dz = end.dp.transpose() * Vec3::z(); // ∂z/∂v0
    let shift = if v.z != T::zero() {
        dz / v.z
    } else {
        Vec3::zeros()
    };
    let dp = end.dp - v * shift.transpose();
    let dv = end.dv - a * shift.transpose();
    let jx = dp.transpose() * Vec3::x();
    let jy = dp.transpose() * Vec3::y();
    let h = landing.velocity.xy().norm();
    let dir = if h > T::zero() {
        Vec3::new(landing.velocity.x / h, landing.velocity.y / h, T::zero())
    } else {
        Vec3::zeros()
    };
    let jv = dv.transpose() * dir;
    Matrix3::new(jx.x, jx.y, jx.z, jy.x, jy.y, jy.z, jv.x, jv.y, jv.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::println;
    use std::vec::Vec;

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

    /// A return from the robot's half (table frame T, robot at −y) to the opponent's half.
    fn random_request(rng: &mut Rng) -> ShotRequest<f64> {
        ShotRequest::new(
            Vec3::new(
                rng.range(-0.6, 0.6),
                rng.range(-1.7, -0.9),
                rng.range(0.15, 0.45),
            ),
            Vec2::new(rng.range(-0.6, 0.6), rng.range(0.35, 1.2)),
            rng.range(2.5, 7.0),
        )
    }

    fn req(h: (f64, f64, f64), l: (f64, f64), v: f64) -> ShotRequest<f64> {
        ShotRequest::new(Vec3::new(h.0, h.1, h.2), Vec2::new(l.0, l.1), v)
    }

    fn drag_free_closed_form(r: &ShotRequest<f64>, g: f64, radius: f64) -> (Vec3<f64>, f64) {
        let d = r.land_point(radius) - r.hit_point_m;
        let t = d.xy().norm() / r.land_speed_xy_mps;
        (Vec3::new(d.x / t, d.y / t, (d.z + 0.5 * g * t * t) / t), t)
    }

    #[test]
    fn drag_free_closed_form_is_reproduced_by_both_methods() {
        let phys = ShotPhysics::paper(0.0, 9.81, 0.02);
        let mut rng = Rng(7);
        for _ in 0..50 {
            let r = random_request(&mut rng);
            let (v, t) = drag_free_closed_form(&r, 9.81, 0.02);
            let paper = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
            assert_eq!(paper.status, SolveStatus::Converged);
            assert!(
                (paper.velocity - v).norm() < 1e-12,
                "{:?} vs {v:?}",
                paper.velocity
            );
            assert!((paper.flight_time_s - t).abs() < 1e-12);
            let opts = ExactOptions::default()
                .with_net(None)
                .with_tolerances(1e-9, 1e-10);
            let exact = outgoing_velocity_exact(&r, &phys, opts).unwrap();
            // RK4 integrates the drag-free parabola exactly: only rounding remains.
            assert!(
                (exact.velocity - v).norm() < 1e-9,
                "{:?} vs {v:?}",
                exact.velocity
            );
            assert!((exact.landing.flight_time_s - t).abs() < 1e-9);
        }
        // One hand case: from (0, −1, 0.3) to (0, 1, r) at 3 m/s: t = 2/3 s,
        // b = (0, 3, (−0.28 + 9.81·(2/3)²/2)/(2/3)) = (0, 3, 2.85).
        let r = req((0.0, -1.0, 0.3), (0.0, 1.0), 3.0);
        let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
        assert!((p.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-12);
        assert!((p.flight_time_s - 2.0 / 3.0).abs() < 1e-14);
        let r32 = ShotRequest::new(Vec3::new(0.0f32, -1.0, 0.3), Vec2::new(0.0, 1.0), 3.0);
        let phys32 = ShotPhysics::<f32>::paper(0.0, 9.81, 0.02);
        let p32 = outgoing_velocity_paper(&r32, &phys32, PaperOptions::default()).unwrap();
        assert!((p32.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-5);
        let e32 = outgoing_velocity_exact(&r32, &phys32, ExactOptions::default()).unwrap();
        assert!((e32.velocity - Vec3::new(0.0, 3.0, 2.85)).norm() < 1e-4);
    }

    #[test]
    fn paper_method_hand_worked_cases() {
        // References from an independent script (the reduced scalar equation by bisection,
        // all seven equations checked to 1e-14).
        let phys = ShotPhysics::paper(0.13398, 9.81, 0.02);
        let cases = [
            (
                req((0.1, -1.2, 0.3), (-0.3, 0.9), 4.0),
                0.465771266831061,
                [-0.969132829823766, 5.08794735657477, 1.3126759257643],
            ),
            (
                req((-0.4, -1.5, 0.25), (0.5, 1.1), 6.0),
                0.392709403494096,
                [2.62087850285057, 7.57142678601276, 0.979843775647459],
            ),
        ];
        for (r, t_ref, b_ref) in cases {
            let b_ref = Vec3::new(b_ref[0], b_ref[1], b_ref[2]);
            let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
            assert_eq!(p.status, SolveStatus::Converged);
            assert!(p.iterations > 1, "LM did real work");
            assert!((p.velocity - b_ref).norm() < 1e-12, "{:?}", p.velocity);
            assert!((p.flight_time_s - t_ref).abs() < 1e-12);
            // Eq 15 and 16 hold at the answer.
            let v_l = p.landing_velocity;
            let s = (r.land_speed_xy_mps.powi(2) + v_l.z * v_l.z).sqrt();
            let a = -v_l * (0.13398 * s) - Vec3::z() * 9.81;
            assert!((p.acceleration_m_s2 - a).norm() < 1e-12);
            assert!((v_l.xy().norm() - r.land_speed_xy_mps).abs() < 1e-12);
            // The reduced form agrees.
            let d = r.land_point(0.02) - r.hit_point_m;
            let (t, b) = paper_reduced(&d, r.land_speed_xy_mps, 0.13398, 9.81).unwrap();
            assert!((b - b_ref).norm() < 1e-12 && (t - t_ref).abs() < 1e-13);
            // f32.
            let r32 = ShotRequest::new(
                r.hit_point_m.cast::<f32>(),
                r.land_xy_m.cast::<f32>(),
                r.land_speed_xy_mps as f32,
            );
            let p32 = outgoing_velocity_paper(
                &r32,
                &ShotPhysics::<f32>::default(),
                PaperOptions::default(),
            )
            .unwrap();
            assert!(
                (p32.velocity.cast::<f64>() - b_ref).norm() < 1e-4,
                "{:?}",
                p32.velocity
            );
        }
    }

    #[test]
    fn paper_method_converges_on_random_targets() {
        let phys = ShotPhysics::<f64>::default();
        let mut rng = Rng(11);
        let mut max_iter = 0;
        for _ in 0..500 {
            let r = random_request(&mut rng);
            let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
            let d = r.land_point(0.02) - r.hit_point_m;
            let (t, b) = paper_reduced(&d, r.land_speed_xy_mps, 0.13398, 9.81).unwrap();
            assert!((p.velocity - b).norm() < 1e-10 && (p.flight_time_s - t).abs() < 1e-11);
            max_iter = max_iter.max(p.iterations);
        }
        assert!(max_iter < 20, "{max_iter}");
        // An iteration cap of one is reported, or accepted with its status.
        let r = req((0.1, -1.2, 0.3), (-0.3, 0.9), 4.0);
        let one = PaperOptions::default().with_max_iterations(1);
        assert!(matches!(
            outgoing_velocity_paper(&r, &phys, one),
            Err(StrikeError::NotConverged(_))
        ));
        let p = outgoing_velocity_paper(&r, &phys, one.with_accept_unconverged(true)).unwrap();
        assert_eq!((p.status, p.iterations), (SolveStatus::OutOfIterations, 1));
    }

    #[test]
    fn default_step_is_accurate() {
        // Full model with spin, the default 10 ms step against 0.05 ms.
        let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
        let p0 = Vec3::new(0.2, -1.4, 0.3);
        for (v0, w) in [
            (Vec3::new(-0.5, 6.5, 1.5), Vec3::new(-150.0, 20.0, 30.0)),
            (Vec3::new(0.3, 3.0, 3.5), Vec3::zeros()),
            (Vec3::new(0.0, 11.0, 1.0), Vec3::new(-300.0, 0.0, 100.0)),
            (Vec3::new(0.5, 4.0, 4.5), Vec3::new(200.0, 0.0, 0.0)),
        ] {
            let coarse = FlightOptions::default().with_spin(w);
            let fine = coarse.with_dt(5e-5).with_max_steps(100_000);
            let a = fly_to_landing(&p0, &v0, &phys, &fine).unwrap();
            let b = fly_to_landing(&p0, &v0, &phys, &coarse).unwrap();
            assert!(
                (a.point - b.point).norm() < 1e-7,
                "{:?} {:?}",
                a.point,
                b.point
            );
            assert!((a.velocity - b.velocity).norm() < 2e-7);
            assert!((a.flight_time_s - b.flight_time_s).abs() < 1e-8);
            match (a.net_clearance_m, b.net_clearance_m) {
                (Some(x), Some(y)) => assert!((x - y).abs() < 1e-7),
                other => panic!("net crossing differs: {other:?}"),
            }
            assert!((b.point.z - 0.02).abs() < 1e-15 && b.velocity.z < 0.0);
        }
    }

    #[test]
    fn exact_solver_lands_on_random_targets() {
        let phys = ShotPhysics::<f64>::default();
        let fine = FlightOptions::default()
            .with_dt(2.5e-4)
            .with_max_steps(40_000);
        let mut rng = Rng(0x1234_5678);
        let (mut ok, mut net, mut worst_iter) = (0, 0, 0);
        for case in 0..400 {
            let r = random_request(&mut rng);
            match outgoing_velocity_exact(&r, &phys, ExactOptions::default()) {
                Ok(shot) => {
                    // Re-fly with a step 8 times finer: the answer lands within 1 mm and 1 %.
                    let l = fly_to_landing(&r.hit_point_m, &shot.velocity, &phys, &fine).unwrap();
                    let miss = (l.point.xy() - r.land_xy_m).norm();
                    let speed_err = (l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs();
                    assert!(
                        miss < 1e-3 && speed_err < 1e-2,
                        "case {case}: miss {miss} speed {speed_err}"
                    );
                    assert!(
                        miss < 2e-4 && speed_err < 2e-4,
                        "case {case}: tolerance {miss} {speed_err}"
                    );
                    assert!(l.net_clearance_m.unwrap() >= 0.0);
                    assert!((l.flight_time_s - shot.landing.flight_time_s).abs() < 1e-6);
                    worst_iter = worst_iter.max(shot.iterations);
                    ok += 1;
                }
                Err(StrikeError::Infeasible("net in the way")) => {
                    // The same return without a net lands, but below the net's top.
                    let free =
                        outgoing_velocity_exact(&r, &phys, ExactOptions::default().with_net(None))
                            .unwrap();
                    assert!(free.landing.net_clearance_m.is_none());
                    let with = fly_to_landing(
                        &r.hit_point_m,
                        &free.velocity,
                        &phys,
                        &FlightOptions::default(),
                    )
                    .unwrap();
                    assert!(with.net_clearance_m.unwrap() < 0.0);
                    net += 1;
                }
                Err(e) => panic!("case {case}: {e} for {r:?}"),
            }
        }
        println!(
            "exact solver: {ok} landed, {net} blocked by the net, worst {worst_iter} iterations"
        );
        assert!(ok >= 300, "{ok}");
        assert!(worst_iter <= 8, "{worst_iter}");
    }

    #[test]
    fn exact_solver_with_spin_and_stokes() {
        // The full model of docs/physics.md, topspin and sidespin: still within 1 mm and 1 %.
        let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
        let mut rng = Rng(99);
        let mut ok = 0;
        for _ in 0..100 {
            let r = random_request(&mut rng);
            let spin = Vec3::new(
                rng.range(-150.0, 150.0),
                rng.range(-50.0, 50.0),
                rng.range(-80.0, 80.0),
            );
            let opts = ExactOptions::default().with_spin(spin);
            if let Ok(shot) = outgoing_velocity_exact(&r, &phys, opts) {
                let l =
                    fly_to_landing(&r.hit_point_m, &shot.velocity, &phys, &opts.flight).unwrap();
                assert!((l.point.xy() - r.land_xy_m).norm() < 1e-3);
                assert!((l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs() < 1e-2);
                ok += 1;
            }
        }
        assert!(ok >= 70, "{ok}");
    }

    #[test]
    fn exact_solver_f32() {
        let phys = ShotPhysics::<f32>::default();
        let mut rng = Rng(5);
        let mut ok = 0;
        for _ in 0..50 {
            let r = random_request(&mut rng);
            let r32 = ShotRequest::new(
                r.hit_point_m.cast::<f32>(),
                r.land_xy_m.cast::<f32>(),
                r.land_speed_xy_mps as f32,
            );
            if let Ok(shot) = outgoing_velocity_exact(&r32, &phys, ExactOptions::default()) {
                // Check in f64.
                let l = fly_to_landing(
                    &r.hit_point_m,
                    &shot.velocity.cast::<f64>(),
                    &ShotPhysics::default(),
                    &FlightOptions::default(),
                )
                .unwrap();
                assert!((l.point.xy() - r.land_xy_m).norm() < 1e-3);
                assert!((l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0).abs() < 1e-2);
                ok += 1;
            }
        }
        assert!(ok >= 35, "{ok}");
    }

    #[test]
    fn infeasible_and_invalid_requests_are_typed() {
        let phys = ShotPhysics::<f64>::default();
        let o = ExactOptions::default();
        // A flat, fast drive from low down: into the net.
        let low = req((0.0, -1.2, 0.1), (0.0, 0.4), 9.0);
        assert_eq!(
            outgoing_velocity_exact(&low, &phys, o),
            Err(StrikeError::Infeasible("net in the way"))
        );
        // A landing speed the paddle cannot give.
        let fast = req((0.0, -1.2, 0.3), (0.0, 1.2), 19.0);
        assert_eq!(
            outgoing_velocity_exact(&fast, &phys, o),
            Err(StrikeError::Infeasible(
                "required outgoing speed exceeds max_speed_mps"
            ))
        );
        // A lob so slow that it needs a huge vertical speed.
        let slow = req((0.0, -1.2, 0.3), (0.0, 1.2), 0.3);
        assert_eq!(
            outgoing_velocity_exact(&slow, &phys, o),
            Err(StrikeError::Infeasible(
                "required outgoing speed exceeds max_speed_mps"
            ))
        );
        // Same side of the net.
        let same = req((0.0, -1.2, 0.3), (0.0, -0.5), 3.0);
        assert!(matches!(
            outgoing_velocity_exact(&same, &phys, o),
            Err(StrikeError::InvalidInput(_))
        ));
        // Robot frame M: the net at y = 1.37 — the same shot shifted is fine there.
        let m = req((0.0, 0.2, 0.3), (0.0, 2.2), 4.0);
        assert!(
            outgoing_velocity_exact(&m, &phys, o.with_net(Some(NetSpec::robot_frame()))).is_ok()
        );
        assert!(outgoing_velocity_exact(&m, &phys, o).is_err());
        // Bad inputs, both methods.
        let bad = [
            req((f64::NAN, -1.2, 0.3), (0.0, 1.0), 3.0),
            req((0.0, -1.2, 0.3), (0.0, f64::INFINITY), 3.0),
            req((0.0, -1.2, 0.3), (0.0, 1.0), 0.0),
            req((0.0, -1.2, 0.3), (0.0, 1.0), -2.0),
            req((0.0, -1.2, 0.01), (0.0, 1.0), 3.0),
            req((0.3, -1.2, 0.3), (0.3, -1.2), 3.0),
        ];
        for r in bad {
            assert!(matches!(
                outgoing_velocity_paper(&r, &phys, PaperOptions::default()),
                Err(StrikeError::InvalidInput(_))
            ));
            assert!(matches!(
                outgoing_velocity_exact(&r, &phys, o),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        let ok = req((0.0, -1.2, 0.3), (0.0, 1.0), 3.0);
        for p in [
            ShotPhysics::paper(-0.1, 9.81, 0.02),
            ShotPhysics::paper(0.1, 0.0, 0.02),
            ShotPhysics::paper(0.1, 9.81, f64::NAN),
        ] {
            assert!(matches!(
                outgoing_velocity_paper(&ok, &p, PaperOptions::default()),
                Err(StrikeError::InvalidInput(_))
            ));
            assert!(matches!(
                outgoing_velocity_exact(&ok, &p, o),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        for bad_o in [
            o.with_flight(FlightOptions::default().with_dt(0.0)),
            o.with_flight(FlightOptions::default().with_max_steps(0)),
            o.with_max_speed(-1.0),
            o.with_tolerances(0.0, 1e-3),
        ] {
            assert!(matches!(
                outgoing_velocity_exact(&ok, &phys, bad_o),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        // A step cap too short for the flight.
        let short = o.with_flight(FlightOptions::default().with_max_steps(10));
        assert_eq!(
            outgoing_velocity_exact(&ok, &phys, short),
            Err(StrikeError::Infeasible(
                "the ball does not land within max_steps * dt_s"
            ))
        );
        // An iteration cap of zero with a start that misses.
        let capped = o.with_max_iterations(0);
        assert!(matches!(
            outgoing_velocity_exact(&ok, &phys, capped),
            Err(StrikeError::NotConverged(_))
        ));
        let s = outgoing_velocity_exact(&ok, &phys, capped.with_accept_unconverged(true)).unwrap();
        assert_eq!(s.status, SolveStatus::OutOfIterations);
    }

    /// The real flight from `p0` at `v0` for `t_s` seconds (through z = r if it gets there).
    fn position_after(
        p0: &Vec3<f64>,
        v0: &Vec3<f64>,
        phys: &ShotPhysics<f64>,
        t_s: f64,
    ) -> Vec3<f64> {
        let dt = 1e-3;
        let mut s = Flow::start(*p0, *v0, Vec3::zeros());
        let n = (t_s / dt).floor() as usize;
        for _ in 0..n {
            s = s.rk4::<false>(dt, phys);
        }
        s.rk4::<false>(t_s - n as f64 * dt, phys).p
    }

    /// How far the paper's answer lands from the target when flown through the real flight.
    /// `cargo test -p pingpong-core paper_method_miss -- --nocapture` prints the numbers.
    #[test]
    fn paper_method_miss_distance_through_the_real_flight() {
        let phys = ShotPhysics::<f64>::default();
        let flight = FlightOptions::default().with_net(None);
        let mut rng = Rng(0xdead_beef);
        let (mut miss, mut along, mut speed_err, mut early, mut at_tf) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut bins: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..1000 {
            let r = random_request(&mut rng);
            let p = outgoing_velocity_paper(&r, &phys, PaperOptions::default()).unwrap();
            let l = fly_to_landing(&r.hit_point_m, &p.velocity, &phys, &flight).unwrap();
            let err = l.point.xy() - r.land_xy_m;
            let dir = (r.land_xy_m - r.hit_point_m.xy()).normalize();
            miss.push(err.norm());
            along.push(err.dot(&dir));
            speed_err.push(l.velocity.xy().norm() / r.land_speed_xy_mps - 1.0);
            early.push(p.flight_time_s - l.flight_time_s);
            // Where the real ball is, horizontally, at the model's own flight time.
            let q = position_after(&r.hit_point_m, &p.velocity, &phys, p.flight_time_s);
            at_tf.push((q.xy() - r.land_xy_m).norm());
            let bin = if r.land_speed_xy_mps < 4.0 {
                0
            } else if r.land_speed_xy_mps < 5.5 {
                1
            } else {
                2
            };
            bins[bin].push(err.norm());
        }
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v
        };
        let pct = |v: &Vec<f64>, q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        let (miss, along, speed_err, early, at_tf) = (
            sorted(miss),
            sorted(along),
            sorted(speed_err),
            sorted(early),
            sorted(at_tf),
        );
        let bins = bins.map(sorted);
        println!(
            "paper method flown through the real flight, 1000 random returns (hit x ±0.6, y -1.7..-0.9, \
             z 0.15..0.45 m; land x ±0.6, y 0.35..1.2 m; V_xyd 2.5..7 m/s):\n  \
             miss median {:.1} mm, p95 {:.1} mm, max {:.1} mm, min {:.1} mm; along-track median {:.1} mm \
             (negative: short); landing speed error median {:+.2} %\n  \
             lands early by median {:.1} ms (max {:.1} ms); horizontal error at the model's t_f: \
             median {:.1} mm, max {:.1} mm\n  \
             miss median by V_xyd: 2.5-4 m/s {:.1} mm, 4-5.5 m/s {:.1} mm, 5.5-7 m/s {:.1} mm",
            1e3 * pct(&miss, 0.5),
            1e3 * pct(&miss, 0.95),
            1e3 * pct(&miss, 1.0),
            1e3 * pct(&miss, 0.0),
            1e3 * pct(&along, 0.5),
            100.0 * pct(&speed_err, 0.5),
            1e3 * pct(&early, 0.5),
            1e3 * pct(&early, 1.0),
            1e3 * pct(&at_tf, 0.5),
            1e3 * pct(&at_tf, 1.0),
            1e3 * pct(&bins[0], 0.5),
            1e3 * pct(&bins[1], 0.5),
            1e3 * pct(&bins[2], 0.5),
        );
        // The paper's model under-estimates drag: every ball falls short, by centimetres to
        // decimetres, and lands early (the model's vertical drag pushes up all flight long).
        assert!(pct(&along, 1.0) < 0.0);
        assert!(pct(&early, 0.0) > 0.0);
        assert!(pct(&miss, 0.0) > 0.01 && pct(&miss, 0.5) > 0.05 && pct(&miss, 1.0) < 1.0);
        // Slower returns fly longer and miss more.
        assert!(pct(&bins[0], 0.5) > pct(&bins[2], 0.5));
    }

    #[test]
    fn a_warm_start_saves_iterations() {
        // Started from its own answer the solver only checks it; a neighbour's answer (hit
        // point 3 cm away) takes at most as many iterations as the paper's start; a NaN start
        // is refused.
        let phys = ShotPhysics::<f64>::from_ball(&crate::ball::BallParams::default());
        let req = ShotRequest::new(Vec3::new(0.1, -1.1, 0.25), Vec2::new(0.0, 0.9), 5.0);
        let cold = outgoing_velocity_exact(&req, &phys, ExactOptions::default()).expect("cold");
        let same = ExactOptions::default().with_initial_velocity(Some(cold.velocity));
        let again = outgoing_velocity_exact(&req, &phys, same).expect("warm");
        assert_eq!(again.iterations, 0);
        assert_eq!(again.velocity, cold.velocity);
        let near = ShotRequest::new(Vec3::new(0.1, -1.13, 0.26), Vec2::new(0.0, 0.9), 5.0);
        let c2 = outgoing_velocity_exact(&near, &phys, ExactOptions::default()).expect("cold");
        let w2 = outgoing_velocity_exact(&near, &phys, same).expect("warm");
        assert!(w2.iterations <= c2.iterations);
        assert!((w2.velocity - c2.velocity).norm() < 1e-3);
        let nan =
            ExactOptions::default().with_initial_velocity(Some(Vec3::new(f64::NAN, 0.0, 0.0)));
        assert!(matches!(
            outgoing_velocity_exact(&req, &phys, nan),
            Err(StrikeError::InvalidInput(_))
        ));
    }
}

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

use super::error::{StrikeError, check_finite, check_finite3};
use crate::ball::{BallParams, acceleration};
use crate::math::{Real, Vec2, Vec3, lit};
use nalgebra::Matrix3;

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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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

pub mod exact;
pub mod paper;

pub use exact::{
    ExactOptions, ExactShot, FlightOptions, Landing, fly_to_landing, outgoing_velocity_exact,
};
pub use paper::{PaperOptions, PaperShot, outgoing_velocity_paper};

#[cfg(test)]
#[path = "outgoing_tests.rs"]
mod tests;

//! The real flight (RK4 with the sensitivities to the outgoing velocity, the landing and the
//! net crossing) and the exact solver shooting through it (Newton on the three components
//! of the outgoing velocity).

use super::super::error::{StrikeError, check_finite, check_finite3, check_positive};
use super::paper::paper_reduced;
use super::{NetSpec, ShotPhysics, ShotRequest, SolveStatus};
use crate::ball::spin_rate;
use crate::math::{Real, Vec2, Vec3, hermite_root, lit};
use nalgebra::Matrix3;

/// Iteration cap of the Hermite start of a landing or net crossing inside a step.
const HERMITE_ITERATIONS: u32 = 8;

/// Options of the flight integration ([`fly_to_landing`], [`outgoing_velocity_exact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
pub(crate) struct Flow<T: Real> {
    pub(crate) p: Vec3<T>,
    pub(crate) v: Vec3<T>,
    pub(crate) w: Vec3<T>,
    /// ∂p/∂v0.
    pub(crate) dp: Matrix3<T>,
    /// ∂v/∂v0.
    pub(crate) dv: Matrix3<T>,
}

impl<T: Real> Flow<T> {
    pub(crate) fn start(p: Vec3<T>, v: Vec3<T>, w: Vec3<T>) -> Self {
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
    pub(crate) fn rk4<const SENS: bool>(&self, h: T, phys: &ShotPhysics<T>) -> Self {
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
pub(crate) fn fly<T: Real, const SENS: bool>(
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

/// The landing of `v0` from `hit_point` and its sensitivities ∂(x_L, y_L, |v_xy,L|)/∂v0 (as
/// [`ExactShot::landing_jacobian`]), for a velocity that did not come from the exact solver.
#[cfg_attr(not(feature = "margin"), allow(dead_code))]
pub(crate) fn landing_with_jacobian<T: Real>(
    hit_point: &Vec3<T>,
    v0: &Vec3<T>,
    physics: &ShotPhysics<T>,
    opts: &FlightOptions<T>,
) -> Result<(Landing<T>, Matrix3<T>), StrikeError> {
    let (landing, end) = fly::<T, true>(hit_point, v0, physics, opts)?;
    let jac = landing_jacobian(&landing, &end, physics);
    Ok((landing, jac))
}

/// Options of [`outgoing_velocity_exact`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
    /// Return [`ExactShot::landing_jacobian`] (default `true`). Without it, a trial step
    /// that converges is flown without the sensitivities (about a third of the cost of a
    /// flight with them); the velocity found is the same, bit for bit.
    pub landing_jacobian: bool,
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
            landing_jacobian: true,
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

    /// Asks for [`ExactShot::landing_jacobian`] or not.
    #[must_use]
    pub fn with_landing_jacobian(mut self, yes: bool) -> Self {
        self.landing_jacobian = yes;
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
    /// The sensitivities of the landing to the outgoing velocity at `velocity`, rows
    /// ∂(x_L, y_L, |v_xy,L|)/∂v0 (the Newton Jacobian, landing time moving with v0), s and
    /// dimensionless; `None` unless [`ExactOptions::landing_jacobian`].
    pub landing_jacobian: Option<Matrix3<T>>,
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
    // The flight's state does not depend on the sensitivities carried with it: an iterate
    // flown without them and again with them has the same landing, bit for bit. They are
    // flown for the start and for an iterate that a Newton step starts from.
    let eval = |v0: Vec3<T>, sens: bool| -> Result<Iterate<T>, StrikeError> {
        let (landing, end) = if sens {
            fly::<T, true>(&p0, &v0, physics, &opts.flight)?
        } else {
            fly::<T, false>(&p0, &v0, physics, &opts.flight)?
        };
        let f = residual(&landing, &req.land_xy_m, speed);
        let tf = landing.flight_time_s;
        let merit = f.x * f.x + f.y * f.y + f.z * f.z * tf * tf;
        Ok(Iterate {
            v0,
            landing,
            end,
            sens,
            f,
            merit,
        })
    };
    let mut cur = eval(v0, true)?;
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
        if !cur.sens {
            cur = eval(cur.v0, true)?;
        }
        let jac = landing_jacobian(&cur.landing, &cur.end, physics);
        let Some(step) = crate::linalg::lu_solve(&jac, &(-cur.f)) else {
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
            match eval(cur.v0 + step, false) {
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
    let jacobian = if opts.landing_jacobian {
        if !cur.sens {
            cur = eval(cur.v0, true)?;
        }
        Some(landing_jacobian(&cur.landing, &cur.end, physics))
    } else {
        None
    };
    Ok(ExactShot {
        velocity: cur.v0,
        landing: cur.landing,
        iterations,
        status,
        landing_jacobian: jacobian,
    })
}

/// One Newton iterate of the exact solver.
pub(crate) struct Iterate<T: Real> {
    v0: Vec3<T>,
    landing: Landing<T>,
    /// The flow at the landing; its sensitivities only when `sens`.
    end: Flow<T>,
    sens: bool,
    /// F(v0).
    f: Vec3<T>,
    /// |F_x|² + |F_y|² + (t_f F_v)², m².
    merit: T,
}

/// F = (x − x_L, y − y_L, |v_xy| − V).
pub(crate) fn residual<T: Real>(landing: &Landing<T>, target: &Vec2<T>, speed: T) -> Vec3<T> {
    Vec3::new(
        landing.point.x - target.x,
        landing.point.y - target.y,
        landing.velocity.xy().norm() - speed,
    )
}

/// ∂F/∂v0 at the landing (see [`outgoing_velocity_exact`]).
pub(crate) fn landing_jacobian<T: Real>(
    landing: &Landing<T>,
    end: &Flow<T>,
    phys: &ShotPhysics<T>,
) -> Matrix3<T> {
    let v = end.v;
    let a = phys.accel(&end.v, &end.w);
    let dz = end.dp.transpose() * crate::math::ez(); // ∂z/∂v0
    let shift = if v.z != T::zero() {
        dz / v.z
    } else {
        Vec3::zeros()
    };
    let dp = end.dp - v * shift.transpose();
    let dv = end.dv - a * shift.transpose();
    let jx = dp.transpose() * crate::math::ex();
    let jy = dp.transpose() * crate::math::ey();
    let h = landing.velocity.xy().norm();
    let dir = if h > T::zero() {
        Vec3::new(landing.velocity.x / h, landing.velocity.y / h, T::zero())
    } else {
        Vec3::zeros()
    };
    let jv = dv.transpose() * dir;
    Matrix3::new(jx.x, jx.y, jx.z, jy.x, jy.y, jy.z, jv.x, jv.y, jv.z)
}

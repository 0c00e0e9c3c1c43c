//! "Can the robot get there in time within its limits": the checks a strike point goes
//! through (time left, travel box, per-axis time bound, outgoing velocity, paddle state,
//! joint limits, the reach check) and the refusal that got furthest.

use super::candidates::Candidate;
use super::error::{StrikeError, check_finite, check_finite3};
use super::outgoing::{ShotPhysics, ShotRequest, outgoing_velocity_exact, outgoing_velocity_paper};
use super::racket::{PaddleState, racket_for};
use super::region::{RegionPenalty, RegionScore};
use super::request::{LandingTarget, OutgoingMethod, ReachCheck, Robot, SelectParams};
use super::tables::{Strike, StrikeSource};

use crate::ball::BallModel;
use crate::math::{Mat3, Real, Vec3, lit};
use crate::robot::{Axis, GantryLimits};

/// The least time to move an axis by `d` starting with velocity `v0`, with `|v| ≤ v_max`,
/// `|a| ≤ a_max`, arriving with any velocity: full acceleration toward the target (from
/// `u`, the start velocity along the move, clamped to ±`v_max`) until `v_max`, then
/// cruising. With `x_acc = (v_max² − u²)/(2 a_max)` the distance of the acceleration phase:
///
/// ```text
/// t = (−u + sqrt(u² + 2 a_max |d|)) / a_max          |d| ≤ x_acc
/// t = (v_max − u)/a_max + (|d| − x_acc)/v_max         otherwise
/// ```
///
/// The set of positions reachable at time t is the interval between the full-deceleration
/// and the full-acceleration paths, so the first time the full-acceleration path reaches
/// `d` is the least time. A necessary condition (a lower bound on any move from this state:
/// the jerk limit and the start acceleration only add time). From rest (`v0 = 0`) it is
/// `sqrt(2|d|/a)` while `|d| ≤ v²/(2a)`, else `|d|/v + v/(2a)`.
pub fn min_time_from_state<T: Real>(d: T, v0: T, v_max: T, a_max: T) -> T {
    let two = lit::<T>(2.0);
    // Along the move: the target at +|d|.
    let u = if d < T::zero() { -v0 } else { v0 };
    let d = d.abs();
    if d == T::zero() {
        return T::zero();
    }
    let u = u.max(-v_max).min(v_max);
    let x_acc = (v_max * v_max - u * u) / (two * a_max);
    if d <= x_acc {
        let root = (u * u + two * a_max * d).sqrt();
        if u >= T::zero() {
            // The same root without the cancellation of −u + sqrt(…).
            let den = u + root;
            if den > T::zero() {
                two * d / den
            } else {
                T::zero()
            }
        } else {
            (root - u) / a_max
        }
    } else {
        (v_max - u) / a_max + (d - x_acc) / v_max
    }
}

/// The paddle state within the gantry's limits: the wrist angles S and P within their
/// travel, the paddle's velocity within each rail's speed limit. The one paddle check, for
/// the selection and for the controller's refined paddle.
pub fn check_paddle_limits<T: Real>(
    paddle: &PaddleState<T>,
    lim: &GantryLimits<T>,
) -> Result<(), StrikeError> {
    if !lim.s().contains(paddle.yaw_rad, T::zero()) {
        return Err(StrikeError::Infeasible("paddle yaw beyond the S travel"));
    }
    if !lim.p().contains(paddle.pitch_rad, T::zero()) {
        return Err(StrikeError::Infeasible("paddle pitch beyond the P travel"));
    }
    let v = &paddle.velocity;
    if v.x.abs() > lim.x().vel_max || v.y.abs() > lim.y().vel_max || v.z.abs() > lim.z().vel_max {
        return Err(StrikeError::Infeasible(
            "paddle velocity beyond a rail's speed limit",
        ));
    }
    Ok(())
}

/// A refused point and how far it got through the checks: 0 its time has passed, 1 travel
/// box or time bound, 2 outgoing velocity, paddle state or joint limits, 3 the planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Refusal {
    depth: u8,
    pub(crate) err: StrikeError,
}

impl Refusal {
    pub(crate) fn at(depth: u8) -> impl Fn(StrikeError) -> Refusal {
        move |err| Refusal { depth, err }
    }
}

/// The refusal reported when no point is feasible: the one that got furthest through the
/// checks, the first of equals (the points are tried best first).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Deepest(pub(crate) Option<Refusal>);

impl Deepest {
    pub(crate) fn note(&mut self, r: Refusal) {
        if self.0.is_none_or(|d| r.depth > d.depth) {
            self.0 = Some(r);
        }
    }

    pub(crate) fn err_or(self, default: StrikeError) -> StrikeError {
        self.0.map_or(default, |r| r.err)
    }
}

/// The outgoing solver's answer at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shot<T: Real> {
    pub(crate) velocity: Vec3<T>,
    pub(crate) flight_time_s: T,
    pub(crate) method: OutgoingMethod,
    /// The exact solver's landing velocity and ∂(x_L, y_L, |v_xy,L|)/∂v0 (`None` from the
    /// paper's method, and unless [`Ctx::landing_jacobian`]).
    #[cfg_attr(not(feature = "margin"), allow(dead_code))]
    pub(crate) landing_jacobian: Option<(Vec3<T>, Mat3<T>)>,
}

/// The shared inputs of the checks.
pub(crate) struct Ctx<'a, T: Real> {
    pub(crate) t_now: T,
    pub(crate) model: &'a BallModel<T>,
    pub(crate) robot: &'a Robot<T>,
    pub(crate) target: &'a LandingTarget<T>,
    pub(crate) params: &'a SelectParams<T>,
    pub(crate) physics: ShotPhysics<T>,
    pub(crate) penalty: RegionPenalty,
    pub(crate) reach: &'a dyn Reach<T>,
    /// Ask the exact solver for its landing sensitivities ([`Shot::landing_jacobian`]; the
    /// margin strategy's).
    pub(crate) landing_jacobian: bool,
}

impl<T: Real> Ctx<'_, T> {
    pub(crate) fn score(&self, c: &Candidate<T>) -> RegionScore<T> {
        self.params
            .region
            .score(&c.pos_robot_m(), &c.state.vel, self.penalty)
    }

    /// Time left, travel box and the per-axis time bound of X, Y, Z: (time left, bound).
    pub(crate) fn check_position(&self, c: &Candidate<T>) -> Result<(T, T), Refusal> {
        let left = c.t_s - self.t_now;
        if !left.is_finite() || left <= T::zero() {
            return Err(Refusal::at(0)(StrikeError::Infeasible(
                "the strike time has passed",
            )));
        }
        self.check_box_and_time(c, left).map_err(Refusal::at(1))
    }

    pub(crate) fn check_box_and_time(
        &self,
        c: &Candidate<T>,
        left: T,
    ) -> Result<(T, T), StrikeError> {
        let p = c.pos_robot_m();
        let lim = &self.robot.limits;
        if !(lim.x().contains(p.x, T::zero())
            && lim.y().contains(p.y, T::zero())
            && lim.z().contains(p.z, T::zero()))
        {
            return Err(StrikeError::Infeasible(
                "strike point outside the travel box",
            ));
        }
        let t = self.bound(&[(Axis::X, p.x), (Axis::Y, p.y), (Axis::Z, p.z)]);
        if t > left {
            return Err(StrikeError::Infeasible(
                "the paddle cannot reach the strike point in time",
            ));
        }
        Ok((left, t))
    }

    /// The largest per-axis [`min_time_from_state`] from the robot's current state.
    pub(crate) fn bound(&self, targets: &[(Axis, T)]) -> T {
        targets.iter().fold(T::zero(), |acc, (axis, to)| {
            let lim = self.robot.limits.axis(*axis);
            let now = axis.of(&self.robot.current);
            let d = *to - now.pos;
            acc.max(min_time_from_state(d, now.vel, lim.vel_max, lim.acc_max))
        })
    }

    /// The desired outgoing velocity at `c`.
    pub(crate) fn outgoing(
        &self,
        c: &Candidate<T>,
        guess: Option<Vec3<T>>,
    ) -> Result<Shot<T>, StrikeError> {
        let req = ShotRequest::new(
            c.state.pos,
            self.target.point_xy_m,
            self.target.speed_xy_mps,
        );
        let paper = || {
            outgoing_velocity_paper(&req, &self.physics, self.params.paper).map(|s| Shot {
                velocity: s.velocity,
                flight_time_s: s.flight_time_s,
                method: OutgoingMethod::Paper,
                landing_jacobian: None,
            })
        };
        match self.params.outgoing {
            OutgoingMethod::Paper => paper(),
            OutgoingMethod::Exact => {
                let opts = match guess {
                    Some(v) => self.params.exact.with_initial_velocity(Some(v)),
                    None => self.params.exact,
                }
                .with_landing_jacobian(self.landing_jacobian);
                match outgoing_velocity_exact(&req, &self.physics, opts) {
                    Ok(s) => Ok(Shot {
                        velocity: s.velocity,
                        flight_time_s: s.landing.flight_time_s,
                        method: OutgoingMethod::Exact,
                        landing_jacobian: s.landing_jacobian.map(|j| (s.landing.velocity, j)),
                    }),
                    Err(StrikeError::NotConverged(_)) if self.params.fallback_to_paper => paper(),
                    Err(e) => Err(e),
                }
            }
        }
    }

    /// Everything but the planner: position checks, outgoing velocity (exact solver started
    /// from `guess` when given), paddle state, joint limits, the time bound with the wrist
    /// axes.
    pub(crate) fn check_full(
        &self,
        c: &Candidate<T>,
        source: StrikeSource,
        guess: Option<Vec3<T>>,
    ) -> Result<Strike<T>, Refusal> {
        self.check_full_shot(c, source, guess).map(|(s, _)| s)
    }

    /// [`Ctx::check_full`] with the outgoing solver's answer.
    #[cfg_attr(not(feature = "margin"), allow(dead_code))]
    pub(crate) fn check_full_shot(
        &self,
        c: &Candidate<T>,
        source: StrikeSource,
        guess: Option<Vec3<T>>,
    ) -> Result<(Strike<T>, Shot<T>), Refusal> {
        let (left, t_xyz) = self.check_position(c)?;
        self.check_paddle(c, source, guess, left, t_xyz)
            .map_err(Refusal::at(2))
    }

    pub(crate) fn check_paddle(
        &self,
        c: &Candidate<T>,
        source: StrikeSource,
        guess: Option<Vec3<T>>,
        left: T,
        t_xyz: T,
    ) -> Result<(Strike<T>, Shot<T>), StrikeError> {
        let shot = self.outgoing(c, guess)?;
        let v_out = shot.velocity;
        let paddle = racket_for(&c.state.vel, &v_out, &self.params.racket)?;
        check_paddle_limits(&paddle, &self.robot.limits)?;
        let t_sp = self.bound(&[(Axis::S, paddle.yaw_rad), (Axis::P, paddle.pitch_rad)]);
        let min_time = t_xyz.max(t_sp);
        if min_time > left {
            return Err(StrikeError::Infeasible(
                "the paddle cannot reach the strike posture in time",
            ));
        }
        let strike = Strike {
            source,
            t_s: c.t_s,
            time_left_s: left,
            along_m: c.along_m,
            ball: c.state,
            outgoing_velocity: v_out,
            flight_time_s: shot.flight_time_s,
            outgoing_method: shot.method,
            paddle,
            min_time_s: min_time,
            region: self.score(c),
        };
        Ok((strike, shot))
    }

    /// The reach check on the whole request (when enabled): [`Reach::reach`].
    pub(crate) fn check_planner(&self, s: &Strike<T>) -> Result<(), Refusal> {
        if self.params.reach == ReachCheck::Bound {
            return Ok(());
        }
        self.reach.reach(s, self.robot).map_err(Refusal::at(3))
    }
}

/// The reach check of a point that passed the selection's own checks: can the robot execute
/// this strike from `robot.current` at `strike.time_left_s`? The strike stage does not plan:
/// `control`, the one stage that combines the strike and the planner, implements it with the
/// planner (`control::reach`), on the pose the controller will execute.
pub trait Reach<T: Real> {
    /// `Ok(())` when `strike` can be planned from `robot`; the planner's refusal as a
    /// [`StrikeError`] otherwise.
    fn reach(&self, strike: &Strike<T>, robot: &Robot<T>) -> Result<(), StrikeError>;
}

/// No check beyond the selection's own bound (travel box, per-axis time from rest, joint
/// limits): every point that passed them is reachable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BoundOnly;

impl<T: Real> Reach<T> for BoundOnly {
    fn reach(&self, _: &Strike<T>, _: &Robot<T>) -> Result<(), StrikeError> {
        Ok(())
    }
}

/// One strike point checked as every strategy checks its points ([`Ctx`]): the time left,
/// the travel box and the per-axis time bound from the robot's current state, the desired
/// outgoing velocity (the exact solver falls back to the paper's method only when it does not
/// converge and `params.fallback_to_paper` is set), the racket inverse and the paddle's
/// limits, the wrist's time bound, and `reach` last (unless `params.reach` is
/// [`ReachCheck::Bound`]). For a caller that knows the ball at the strike: the simulator's
/// reachability oracle, on the truth ball, with the controller's reach check.
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs (as [`super::evaluate_strike`]), else
/// the point's refusal.
// The point, the robot, the target, the parameters and the reach check are independent
// inputs, as for `select_strike`.
#[allow(clippy::too_many_arguments)]
pub fn check_strike_point<T: Real>(
    point: &Candidate<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
    reach: &dyn Reach<T>,
) -> Result<Strike<T>, StrikeError> {
    params.validate()?;
    robot.validate()?;
    target.validate(&model.table)?;
    check_finite(t_now, "t_now is NaN or infinite")?;
    check_finite(point.t_s, "strike time is NaN or infinite")?;
    check_finite3(&point.state.pos, "ball position is NaN or infinite")?;
    check_finite3(&point.state.vel, "ball velocity is NaN or infinite")?;
    check_finite3(&point.state.spin, "ball spin is NaN or infinite")?;
    let ctx = Ctx {
        t_now,
        model,
        robot,
        target,
        params,
        physics: ShotPhysics::from_ball(&model.ball),
        penalty: RegionPenalty::default(),
        reach,
        landing_jacobian: false,
    };
    let s = ctx
        .check_full(point, StrikeSource::Crossing, None)
        .map_err(|r| r.err)?;
    ctx.check_planner(&s).map_err(|r| r.err)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallState;
    use crate::control::PoseReach;
    use crate::math::Vec2;
    use crate::strike::{Strategy, evaluate_strike};

    /// The point a strategy chose passes [`check_strike_point`] with the same strike (but
    /// its source); the same point is refused once its time has passed, with the robot's
    /// travel too narrow for it, and for bad input.
    #[test]
    fn a_chosen_point_checks_as_the_strategy_checked_it() {
        let model = BallModel::<f64>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let target = LandingTarget::new(Vec2::new(0.0, 0.9), 5.0);
        let params = SelectParams::default();
        let ball = BallState::new(
            Vec3::new(0.1, 1.3, 0.3),
            Vec3::new(-0.2, -4.0, 2.0),
            Vec3::new(-30.0, 4.0, 8.0),
        );
        let chosen = evaluate_strike(
            &Strategy::fixed_height(),
            &ball,
            0.0,
            &model,
            &robot,
            &target,
            &params,
            &PoseReach,
        )
        .expect("evaluable")
        .strike
        .expect("a strike");
        let point = Candidate {
            t_s: chosen.t_s,
            along_m: chosen.along_m,
            state: chosen.ball,
            dwell_left_s: 0.0,
        };
        let check = |p: &Candidate<f64>, t_now: f64, robot: &Robot<f64>| {
            check_strike_point(p, t_now, &model, robot, &target, &params, &PoseReach)
        };
        let s = check(&point, 0.0, &robot).expect("feasible");
        assert_eq!(s.source, StrikeSource::Crossing);
        assert_eq!(
            s,
            Strike {
                source: s.source,
                ..chosen
            }
        );
        assert_eq!(
            check(&point, chosen.t_s, &robot),
            Err(StrikeError::Infeasible("the strike time has passed"))
        );
        let mut narrow = robot;
        narrow.limits.axes[2].max = 0.21;
        narrow.current[2].pos = 0.205;
        narrow.home[2] = 0.205;
        assert_eq!(
            check(&point, 0.0, &narrow),
            Err(StrikeError::Infeasible(
                "strike point outside the travel box"
            ))
        );
        let mut bad = point;
        bad.state.vel.x = f64::NAN;
        assert!(matches!(
            check(&bad, 0.0, &robot),
            Err(StrikeError::InvalidInput(_))
        ));
    }
}

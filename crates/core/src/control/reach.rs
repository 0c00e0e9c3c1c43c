//! The strategies' reach check, answered by the planner: the one place where the strike
//! selection and the planner meet (the strike stage asks through [`Reach`], it does not
//! plan).
//!
//! - [`PoseReach`]: the planner's check ([`check_strike`]) on the selection's own strike
//!   pose — the paddle centre on the ball centre, the spin-free wrist angles — from the
//!   robot's current state, home the robot's home. For callers without a controller (the
//!   bindings, the benches).
//! - [`ExecutedReach`]: the planner's check on the pose the controller executes: the strike
//!   refined ([`refine_strike`]: the ball's spin, the paddle centre `paddle_offset_m` behind
//!   the ball along the normal), home and follow-through of the controller's plan. It keeps
//!   the refinement of the last strike it accepted ([`ExecutedReach::refined`]), so the
//!   controller plans the selected strike without refining it a second time.
//! - [`plan_refusal`]: the planner's refusal as a [`StrikeError`], the one mapping (the
//!   reach check and the controller's own plan).

use core::cell::Cell;

use super::config::ControllerConfig;
use super::refine::{RefinedStrike, refine_strike};
use crate::math::Real;
use crate::plan::{PlanError, StrikeInput, check_strike};
use crate::strike::{Reach, Robot, Strike, StrikeError};

/// The planner's refusal as a strike error: an infeasible request (at its time, or at any)
/// keeps the planner's reason; any other refusal is an invalid request.
pub fn plan_refusal(e: PlanError) -> StrikeError {
    match e {
        PlanError::TimeInfeasible { reason, .. } | PlanError::Infeasible(reason) => {
            StrikeError::Infeasible(reason)
        }
        _ => StrikeError::InvalidInput("the strike planner refused the request"),
    }
}

/// The planner's check on the selection's own strike pose (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PoseReach;

impl<T: Real> Reach<T> for PoseReach {
    fn reach(&self, s: &Strike<T>, robot: &Robot<T>) -> Result<(), StrikeError> {
        let v = s.paddle.velocity;
        let input = StrikeInput::new(
            robot.current,
            s.pose(),
            [v.x, v.y, v.z, T::zero(), T::zero()],
            s.time_left_s,
        )
        .with_home(robot.home);
        check_strike(&input, &robot.limits).map_err(plan_refusal)
    }
}

/// The planner's check on the pose the controller executes (see the module docs).
#[derive(Clone, Debug)]
pub struct ExecutedReach<'a, T: Real> {
    /// The controller's configuration: racket, model, target, offset, home,
    /// follow-through, limits.
    cfg: &'a ControllerConfig<T>,
    /// The last strike that passed the check and its refinement.
    accepted: Cell<Option<(Strike<T>, RefinedStrike<T>)>>,
}

impl<'a, T: Real> ExecutedReach<'a, T> {
    /// The check with the controller's configuration `cfg`.
    pub fn new(cfg: &'a ControllerConfig<T>) -> Self {
        Self {
            cfg,
            accepted: Cell::new(None),
        }
    }

    /// The refinement of `s` ([`refine_strike`] with this configuration) when `s` is the
    /// last strike this check accepted (bit for bit the same strike), else `None`.
    pub fn refined(&self, s: &Strike<T>) -> Option<RefinedStrike<T>> {
        self.accepted
            .get()
            .and_then(|(a, r)| (a == *s).then_some(r))
    }
}

impl<T: Real> Reach<T> for ExecutedReach<'_, T> {
    fn reach(&self, s: &Strike<T>, robot: &Robot<T>) -> Result<(), StrikeError> {
        let refined = refine_strike(self.cfg, s)?;
        let v = refined.paddle.velocity;
        let input = StrikeInput::new(
            robot.current,
            refined.pose,
            [v.x, v.y, v.z, T::zero(), T::zero()],
            s.time_left_s,
        )
        .with_home(self.cfg.home)
        .with_follow_through_s(self.cfg.follow_through_s);
        check_strike(&input, &self.cfg.limits).map_err(plan_refusal)?;
        self.accepted.set(Some((*s, refined)));
        Ok(())
    }
}

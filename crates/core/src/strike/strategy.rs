//! Strike-point strategies over the predicted post-bounce path, switchable at run time:
//! the fixed-height plane, a virtual hitting plane, and Su's two-stage multi-objective fuzzy
//! decision (Su, sections 4-5, eqs 8-10 and 17-21; `seed-notes.md` for our readings).
//!
//! One entry point, [`select_strike`]: from a predicted ball state (any time before or after
//! the robot-half bounce), the robot (limits, current state, home), a landing target and the
//! parameters, it returns the strike point, its time and the time left, the incoming ball
//! there, the desired outgoing velocity, the paddle state that produces it, and — for plots —
//! the per-candidate criteria (fixed capacity). [`evaluate_strike`] returns the same tables
//! even when no point is feasible.
//!
//! Every strategy answers "can the robot get there in time within its limits": the point must
//! lie in the travel box (frame M), the per-axis minimum time from the current state
//! ([`min_time_from_state`](super::min_time_from_state)) must fit in the time left, the paddle state must be within the
//! joint limits, and (by default) the product strike planner's check
//! [`check_strike`](crate::plan::check_strike) must accept the whole request. A refused point carries [`StrikeError::Infeasible`] with the reason; the
//! fuzzy strategy then moves on to the next point, the plane strategies report it.

use super::candidates::scan_path;
use super::error::{StrikeError, check_finite, check_finite3};
use super::feasibility::{Ctx, Reach};
use super::margin::MarginParams;
#[cfg(feature = "margin")]
use super::margin::margin_select;
use super::outgoing::ShotPhysics;
use super::region::RegionPenalty;
use super::request::{LandingTarget, Robot, SelectParams};
use super::su_select::{FuzzyParams, fuzzy_select};
use super::tables::{
    CandidateRow, CandidateTable, Stage2Table, Strike, StrikeSource, StrikeTables,
};
use crate::ball::{BallModel, BallState};
use crate::math::{Real, lit};
use crate::predict::{BounceSelector, Direction, Plane};

/// The fixed-height plane of Su's comparison (refs 8-9): z = 0.22 m.
pub const DEFAULT_STRIKE_HEIGHT_M: f64 = 0.22;

/// Which strategy a result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrategyKind {
    /// [`Strategy::FixedHeight`].
    FixedHeight,
    /// [`Strategy::VirtualPlane`].
    VirtualPlane,
    /// [`Strategy::Fuzzy`].
    Fuzzy,
    /// [`Strategy::Margin`].
    Margin,
}

impl StrategyKind {
    /// Every strategy, in the order of the summary tables.
    pub const ALL: [StrategyKind; 4] = [
        StrategyKind::Fuzzy,
        StrategyKind::Margin,
        StrategyKind::FixedHeight,
        StrategyKind::VirtualPlane,
    ];

    /// A short name (`"fixed-height"`, `"virtual-plane"`, `"fuzzy"`, `"margin"`).
    pub const fn name(self) -> &'static str {
        match self {
            StrategyKind::FixedHeight => "fixed-height",
            StrategyKind::VirtualPlane => "virtual-plane",
            StrategyKind::Fuzzy => "fuzzy",
            StrategyKind::Margin => "margin",
        }
    }
}

/// A strike-point strategy; the controller may switch it at any frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum Strategy<T: Real> {
    /// The first rising crossing of z = `z_m` after the robot-half bounce (Su's baseline,
    /// refs 8-9; default 0.22 m).
    FixedHeight {
        /// Height of the plane, m (> ball radius).
        z_m: T,
    },
    /// The crossing of the plane Y_M = `y_m` (frame M) after the bounce (Mülling's virtual
    /// hitting plane, Su ref 10).
    VirtualPlane {
        /// Y of the plane in frame M, m.
        y_m: T,
    },
    /// Su's two-stage fuzzy decision.
    Fuzzy(FuzzyParams<T>),
    /// The candidate with the largest robustness margin (ours, [`super::margin`]).
    Margin(MarginParams<T>),
}

impl<T: Real> Default for Strategy<T> {
    /// The fuzzy decision with its defaults.
    fn default() -> Self {
        Strategy::Fuzzy(FuzzyParams::default())
    }
}

impl<T: Real> Strategy<T> {
    /// The fixed-height plane at [`DEFAULT_STRIKE_HEIGHT_M`].
    pub fn fixed_height() -> Self {
        Strategy::FixedHeight {
            z_m: lit(DEFAULT_STRIKE_HEIGHT_M),
        }
    }

    /// Which strategy this is.
    pub fn kind(&self) -> StrategyKind {
        match self {
            Strategy::FixedHeight { .. } => StrategyKind::FixedHeight,
            Strategy::VirtualPlane { .. } => StrategyKind::VirtualPlane,
            Strategy::Fuzzy(_) => StrategyKind::Fuzzy,
            Strategy::Margin(_) => StrategyKind::Margin,
        }
    }

    fn validate(&self, ball_radius_m: T) -> Result<(), StrikeError> {
        match self {
            Strategy::FixedHeight { z_m } => {
                check_finite(*z_m, "strike height z_m is NaN or infinite")?;
                if *z_m <= ball_radius_m {
                    return Err(StrikeError::InvalidInput(
                        "strike height must be above the ball radius",
                    ));
                }
                Ok(())
            }
            Strategy::VirtualPlane { y_m } => {
                check_finite(*y_m, "virtual plane y_m is NaN or infinite")
            }
            Strategy::Fuzzy(p) => p.validate(),
            Strategy::Margin(p) => p.validate(),
        }
    }
}

/// The answer of [`select_strike`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeChoice<T: Real> {
    /// The strategy.
    pub kind: StrategyKind,
    /// The chosen strike.
    pub strike: Strike<T>,
    /// The tables.
    pub tables: StrikeTables<T>,
}

/// The answer of [`evaluate_strike`]: the tables, and the strike or why there is none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeEvaluation<T: Real> {
    /// The strategy.
    pub kind: StrategyKind,
    /// The chosen strike, or why none is feasible.
    pub strike: Result<Strike<T>, StrikeError>,
    /// The tables.
    pub tables: StrikeTables<T>,
}

/// Selects the strike point with `strategy` from the predicted ball `state` at `t_now`
/// (frame T; before or after the robot-half bounce, see
/// [`CandidateOptions::bounce`](super::CandidateOptions)).
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs (NaN, a target off the opponent's
/// half, a speed ≤ 0, bad parameters or limits); [`StrikeError::Infeasible`] when the ball
/// does not bounce on the robot's half or no point passes the checks (the reason of the
/// best-ranked refused point); [`StrikeError::NotConverged`] from the outgoing solvers when
/// there is no fallback. `reach` is asked last, on a point that passed every other check
/// (unless `params.reach` is [`ReachCheck::Bound`](super::ReachCheck::Bound)): the
/// controller's planner ([`crate::control::ExecutedReach`]), or [`super::BoundOnly`].
// The ball, the robot, the target, the parameters and the reach check are independent
// inputs of one selection.
#[allow(clippy::too_many_arguments)]
pub fn select_strike<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
    reach: &dyn Reach<T>,
) -> Result<StrikeChoice<T>, StrikeError> {
    let e = evaluate_strike(strategy, state, t_now, model, robot, target, params, reach)?;
    e.strike.map(|strike| StrikeChoice {
        kind: e.kind,
        strike,
        tables: e.tables,
    })
}

/// [`select_strike`] without the tables: the strategy and the strike. The tables live in
/// this call's frame only (the controller's selection: no copy of them is returned).
// The ball, the robot, the target, the parameters and the reach check are independent
// inputs of one selection.
#[allow(clippy::too_many_arguments)]
pub fn choose_strike<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
    reach: &dyn Reach<T>,
) -> Result<(StrategyKind, Strike<T>), StrikeError> {
    let args = (strategy, state, t_now, model, robot, target, params, reach);
    evaluate_with(args, |kind, strike, _| strike.map(|s| (kind, s)))?
}

/// [`select_strike`], keeping the tables when no point is feasible. `Err` only for inputs
/// that cannot be evaluated at all (invalid, or no robot-half bounce).
// The ball, the robot, the target, the parameters and the reach check are independent
// inputs of one selection.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_strike<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
    reach: &dyn Reach<T>,
) -> Result<StrikeEvaluation<T>, StrikeError> {
    let args = (strategy, state, t_now, model, robot, target, params, reach);
    evaluate_with(args, |kind, strike, tables| StrikeEvaluation {
        kind,
        strike,
        tables: *tables,
    })
}

/// The inputs of one selection, in the order of [`select_strike`]'s arguments.
type SelectArgs<'a, T> = (
    &'a Strategy<T>,
    &'a BallState<T>,
    T,
    &'a BallModel<T>,
    &'a Robot<T>,
    &'a LandingTarget<T>,
    &'a SelectParams<T>,
    &'a dyn Reach<T>,
);

/// The evaluation behind [`evaluate_strike`] and [`choose_strike`]: `finish` gets the
/// strategy, the strike (or why none) and the tables by reference, so a caller that does not
/// keep the tables does not copy them.
fn evaluate_with<T: Real, R>(
    args: SelectArgs<'_, T>,
    finish: impl FnOnce(StrategyKind, Result<Strike<T>, StrikeError>, &StrikeTables<T>) -> R,
) -> Result<R, StrikeError> {
    let (strategy, state, t_now, model, robot, target, params, reach) = args;
    params.validate()?;
    strategy.validate(model.ball.radius_m)?;
    robot.validate()?;
    target.validate(&model.table)?;
    check_finite(t_now, "t_now is NaN or infinite")?;
    check_finite3(&state.pos, "ball position is NaN or infinite")?;
    let crossing = match strategy {
        Strategy::FixedHeight { z_m } => Some(Plane::height_rising_after_own_bounce(*z_m)),
        // Crossed toward the robot.
        Strategy::VirtualPlane { y_m } => Some(Plane::Y {
            y_m: crate::frames::robot_y_to_table(*y_m),
            direction: Direction::Falling,
            after: Some(BounceSelector::OwnHalf),
        }),
        Strategy::Fuzzy(_) | Strategy::Margin(_) => None,
    };
    let (cands, crossing) = scan_path(state, t_now, model, &params.candidates, crossing)?;
    let penalty = match strategy {
        Strategy::Fuzzy(f) => f.penalty,
        _ => RegionPenalty::default(),
    };
    let ctx = Ctx {
        t_now,
        model,
        robot,
        target,
        params,
        physics: ShotPhysics::from_ball(&model.ball),
        penalty,
        reach,
        landing_jacobian: matches!(strategy, Strategy::Margin(_)),
    };
    let mut tables = StrikeTables {
        bounce: cands.bounce,
        path_end: cands.end,
        stage1: CandidateTable::default(),
        stage1_best: None,
        stage2: Stage2Table::default(),
    };
    for c in cands.list.as_slice() {
        let row = CandidateRow {
            candidate: *c,
            region: ctx.score(c),
            distance: None,
            margin: None,
            status: ctx.check_position(c).map(|_| ()).map_err(|r| r.err),
        };
        // Capacities are equal: the push cannot fail.
        let _ = tables.stage1.push(row);
    }
    let strike = match (strategy, crossing) {
        (Strategy::Fuzzy(f), _) => fuzzy_select(&ctx, f, &cands.list, &cands.bounce, &mut tables),
        #[cfg(feature = "margin")]
        (Strategy::Margin(m), _) => margin_select(&ctx, m, &cands.list, &cands.bounce, &mut tables),
        #[cfg(not(feature = "margin"))]
        (Strategy::Margin(_), _) => Err(StrikeError::InvalidInput(
            "the margin strategy is not in this build (cargo feature margin)",
        )),
        (_, Some(found)) => found.and_then(|c| {
            let s = ctx
                .check_full(&c, StrikeSource::Crossing, None)
                .map_err(|r| r.err)?;
            ctx.check_planner(&s).map_err(|r| r.err)?;
            Ok(s)
        }),
        (_, None) => Err(StrikeError::Infeasible("no crossing on the path")),
    };
    Ok(finish(strategy.kind(), strike, &tables))
}

#[cfg(test)]
#[path = "strategy_tests.rs"]
mod tests;

//! What a strike selection is asked with: the landing target, the robot (limits, state,
//! home) and the selection parameters.

use super::candidates::CandidateOptions;
use super::error::{StrikeError, check_finite};
use super::outgoing::{ExactOptions, FlightOptions, PaperOptions};
use super::racket::RacketParams;
use super::region::OptimalRegion;
use crate::ball::Table;
use crate::math::{Real, Vec2, lit};
use crate::motion::AxisState;
use crate::plan::DEFAULT_HOME;
use crate::robot::{AXES, GantryLimits};

/// Where the return must land: a point on the opponent's half (frame T, y > 0) and the
/// horizontal speed there (Su's p_L and V_xyd, eqs 14-16).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LandingTarget<T: Real> {
    /// (x_L, y_L), frame T, m.
    pub point_xy_m: Vec2<T>,
    /// V_xyd, m/s (> 0).
    pub speed_xy_mps: T,
}

impl<T: Real> LandingTarget<T> {
    /// A target from its parts.
    pub fn new(point_xy_m: Vec2<T>, speed_xy_mps: T) -> Self {
        Self {
            point_xy_m,
            speed_xy_mps,
        }
    }

    /// Refuses NaN, a speed ≤ 0, and a point off the opponent's half of `table`.
    pub fn validate(&self, table: &Table<T>) -> Result<(), StrikeError> {
        check_finite(self.point_xy_m.x, "landing target is NaN or infinite")?;
        check_finite(self.point_xy_m.y, "landing target is NaN or infinite")?;
        check_finite(self.speed_xy_mps, "landing speed is NaN or infinite")?;
        if self.speed_xy_mps <= T::zero() {
            return Err(StrikeError::InvalidInput("landing speed must be > 0"));
        }
        if self.point_xy_m.y <= T::zero() {
            return Err(StrikeError::InvalidInput(
                "landing target must be on the opponent's half (y > 0, frame T)",
            ));
        }
        if !table.over_top(self.point_xy_m.x, self.point_xy_m.y) {
            return Err(StrikeError::InvalidInput(
                "landing target must be on the table",
            ));
        }
        Ok(())
    }
}

/// The robot: its limits, its state now, and home (arrays `[X, Y, Z, S, P]`, frame M).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot<T: Real> {
    /// Travel, speed and acceleration of each axis.
    pub limits: GantryLimits<T>,
    /// State of each axis now. The reach bound uses the positions and velocities; the
    /// strike planner uses the whole state.
    pub current: [AxisState<T>; AXES],
    /// Where the axes return to after the strike.
    pub home: [T; AXES],
}

impl<T: Real> Robot<T> {
    /// At rest at [`DEFAULT_HOME`], which is also home.
    pub fn at_home(limits: GantryLimits<T>) -> Self {
        Self::at_rest(DEFAULT_HOME.map(lit), limits)
    }

    /// At rest at `pose`; home is [`DEFAULT_HOME`].
    pub fn at_rest(pose: [T; AXES], limits: GantryLimits<T>) -> Self {
        Self {
            limits,
            current: pose.map(|pos| AxisState {
                pos,
                vel: T::zero(),
                acc: T::zero(),
            }),
            home: DEFAULT_HOME.map(lit),
        }
    }

    /// Refuses bad limits and non-finite or out-of-travel states.
    pub fn validate(&self) -> Result<(), StrikeError> {
        self.limits
            .validate()
            .map_err(|_| StrikeError::InvalidInput("robot limits refused"))?;
        for ((c, h), a) in self
            .current
            .iter()
            .zip(self.home.iter())
            .zip(self.limits.axes.iter())
        {
            check_finite(c.pos, "robot state is NaN or infinite")?;
            check_finite(c.vel, "robot state is NaN or infinite")?;
            check_finite(c.acc, "robot state is NaN or infinite")?;
            check_finite(*h, "robot home is NaN or infinite")?;
            if !a.contains(c.pos, T::zero()) {
                return Err(StrikeError::InvalidInput(
                    "robot position outside its travel",
                ));
            }
        }
        Ok(())
    }
}

/// How the desired outgoing velocity is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum OutgoingMethod {
    /// [`outgoing_velocity_exact`] through the full flight model (default).
    #[default]
    Exact,
    /// [`outgoing_velocity_paper`] (Su, eqs 11-16).
    Paper,
}

/// How "can the robot get there in time" is answered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum ReachCheck {
    /// Travel box, joint limits and the per-axis bound [`min_time_from_state`](super::min_time_from_state) only.
    Bound,
    /// The bound on every point, then [`check_strike`](crate::plan::check_strike) on the point chosen (default).
    #[default]
    BoundThenPlanner,
}

/// Everything [`select_strike`] needs besides the strategy, the state, the robot and the
/// target.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SelectParams<T: Real> {
    /// The candidates U1 and the path search.
    pub candidates: CandidateOptions<T>,
    /// The robot's optimal region (Su, section 4.1; default: [`OptimalRegion::derived`] for
    /// this gantry, [`OptimalRegion::su_paper`] the paper's mapped into M). Stage 1 of the
    /// fuzzy decision uses it, and every strategy's point is scored by it.
    pub region: OptimalRegion<T>,
    /// The racket model (its restitution is k_η of eqs 17-19) and the paddle limits.
    pub racket: RacketParams<T>,
    /// The outgoing-velocity method.
    pub outgoing: OutgoingMethod,
    /// With [`OutgoingMethod::Exact`]: use the paper's method when the exact solver does
    /// not converge (never when it says infeasible: net, speed).
    pub fallback_to_paper: bool,
    /// Options of the exact solver (frame T: the default net at y = 0; spin after the hit).
    pub exact: ExactOptions<T>,
    /// Options of the paper's solver.
    pub paper: PaperOptions,
    /// The reachability check.
    pub reach: ReachCheck,
}

impl<T: Real> Default for SelectParams<T> {
    /// Default candidates and region, MPI's racket restitution 0.78 (a stand-in: ours is not
    /// identified) with the default paddle limits, the exact solver with 25 ms RK4 steps
    /// (within 0.03 mm of a 0.5 ms re-flight) converged to 0.5 mm and 0.05 % of the landing
    /// speed (`docs/strike.md`), with fallback, the bound and the strike planner.
    fn default() -> Self {
        Self {
            candidates: CandidateOptions::default(),
            region: OptimalRegion::derived(),
            racket: RacketParams::mpi(),
            outgoing: OutgoingMethod::Exact,
            fallback_to_paper: true,
            exact: ExactOptions::default()
                .with_flight(FlightOptions::default().with_dt(lit(0.025)))
                .with_tolerances(lit(5e-4), lit(5e-4)),
            paper: PaperOptions::default(),
            reach: ReachCheck::BoundThenPlanner,
        }
    }
}

impl<T: Real> SelectParams<T> {
    /// Sets the candidate options.
    #[must_use]
    pub fn with_candidates(mut self, candidates: CandidateOptions<T>) -> Self {
        self.candidates = candidates;
        self
    }

    /// Sets the outgoing-velocity method.
    #[must_use]
    pub fn with_outgoing(mut self, outgoing: OutgoingMethod) -> Self {
        self.outgoing = outgoing;
        self
    }

    /// Sets the reachability check.
    #[must_use]
    pub fn with_reach(mut self, reach: ReachCheck) -> Self {
        self.reach = reach;
        self
    }

    /// Sets the racket model.
    #[must_use]
    pub fn with_racket(mut self, racket: RacketParams<T>) -> Self {
        self.racket = racket;
        self
    }

    pub(crate) fn validate(&self) -> Result<(), StrikeError> {
        self.candidates.validate()?;
        self.region.validate()?;
        self.racket.validate()
    }
}

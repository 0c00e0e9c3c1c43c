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
//! lie in the travel box (frame M), the per-axis minimum time from the current pose
//! ([`min_time_from_rest`]) must fit in the time left, the paddle state must be within the
//! joint limits, and (by default) the product strike planner's check
//! [`check_strike`](crate::plan::check_strike) must accept the whole request. A refused point carries [`StrikeError::Infeasible`] with the reason; the
//! fuzzy strategy then moves on to the next point, the plane strategies report it.

use super::candidates::{
    Candidate, CandidateList, CandidateOptions, MAX_CANDIDATES, points_along, scan_path,
};
use super::error::{StrikeError, check_finite, check_finite3};
use super::fuzzy::fuzzy_decide;
use super::outgoing::{
    ExactOptions, FlightOptions, PaperOptions, ShotPhysics, ShotRequest, outgoing_velocity_exact,
    outgoing_velocity_paper,
};
use super::racket::{PaddleState, RacketParams, racket_for};
use crate::ball::{BallModel, BallState, Table};
use crate::math::{Real, Vec2, Vec3, lit};
use crate::motion::AxisState;
use crate::plan::{DEFAULT_HOME, PlanError, StrikeInput, check_strike};
use crate::predict::{BounceSelector, Direction, PathEnd, Plane, RobotBounce};
use crate::robot::{AXES, Axis, GantryLimits};

/// The fixed-height plane of Su's comparison (refs 8-9): z = 0.22 m.
pub const DEFAULT_STRIKE_HEIGHT_M: f64 = 0.22;

/// Capacity of the stage-2 universe U2.
pub const MAX_STAGE2: usize = MAX_CANDIDATES;

/// Length of the table, m: the {V} → M mapping `Y_M = 2.74 − X_V` (`seed-notes.md`).
pub const TABLE_LENGTH_M: f64 = 2.74;

/// Largest deviation fed to the exponential of eq 9, in the component's units: keeps
/// `exp` finite in `f32` (a deviation of 60 m or 60 m/s is far outside anything real).
const MAX_DEVIATION: f64 = 60.0;

// ---------------------------------------------------------------------------------------
// Strategies and their parameters.
// ---------------------------------------------------------------------------------------

/// Which strategy a result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrategyKind {
    /// [`Strategy::FixedHeight`].
    FixedHeight,
    /// [`Strategy::VirtualPlane`].
    VirtualPlane,
    /// [`Strategy::Fuzzy`].
    Fuzzy,
}

impl StrategyKind {
    /// A short name (`"fixed-height"`, `"virtual-plane"`, `"fuzzy"`).
    pub const fn name(self) -> &'static str {
        match self {
            StrategyKind::FixedHeight => "fixed-height",
            StrategyKind::VirtualPlane => "virtual-plane",
            StrategyKind::Fuzzy => "fuzzy",
        }
    }
}

/// A strike-point strategy; the controller may switch it at any frame.
#[derive(Clone, Copy, Debug, PartialEq)]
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
        }
    }
}

/// The form of eq 9 outside the optimal region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RegionPenalty {
    /// `exp(|Δ|) − 1`: 0 at the border, continuous (our reading, default).
    #[default]
    ExpMinusOne,
    /// `exp(|Δ|)` as printed: jumps from 0 inside to ≥ 1 just outside.
    Printed,
}

/// The reading of the direction terms F2, F3 (eqs 18-19).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EnergyReading {
    /// Compare V_b with the incoming velocity reflected by a paddle at rest (along-table
    /// component reversed and scaled by √k_η): minimising F prefers the least change from
    /// the passive reflection (our corrected reading, default).
    #[default]
    Mirror,
    /// The printed sign: V_b against the unreflected, scaled incoming velocity, so that
    /// minimising F prefers the largest change of direction.
    PaperLiteral,
}

/// The robot's optimal strike region and incoming-velocity ranges (Su, section 4.1), frame M.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimalRegion<T: Real> {
    /// (P_x, P_y, P_z) minimum, frame M, m.
    pub pos_min_m: Vec3<T>,
    /// (P_x, P_y, P_z) maximum, frame M, m.
    pub pos_max_m: Vec3<T>,
    /// (V_x, V_y, V_z) minimum of the incoming ball, m/s.
    pub vel_min_mps: Vec3<T>,
    /// (V_x, V_y, V_z) maximum of the incoming ball, m/s.
    pub vel_max_mps: Vec3<T>,
}

impl<T: Real> Default for OptimalRegion<T> {
    fn default() -> Self {
        Self::su_paper()
    }
}

impl<T: Real> OptimalRegion<T> {
    /// Su, section 6.2, mapped from {V} into frame M with the lateral centre of the region
    /// (Y_V = 0.2975 m) on X_M = 0 (the paper does not say where {V}'s lateral origin is):
    ///
    /// | | {V} | frame M |
    /// |---|---|---|
    /// | lateral | P_y 0.110 … 0.485 | X_M −0.1875 … 0.1875 |
    /// | along | P_x 1.850 … 2.100 | Y_M 0.64 … 0.89 |
    /// | height | P_z 0.220 … 0.265 | Z 0.220 … 0.265 |
    /// | V lateral | V_y −0.14 … 0.30 | V_x −0.14 … 0.30 |
    /// | V along | V_x 1.90 … 2.30 | V_y −2.30 … −1.90 |
    /// | V up | V_z 0.30 … 1.70 | V_z 0.30 … 1.70 |
    pub fn su_paper() -> Self {
        let v = |x: f64, y: f64, z: f64| Vec3::new(lit::<T>(x), lit(y), lit(z));
        Self::from_vision_frame(
            v(1.850, 0.110, 0.220),
            v(2.100, 0.485, 0.265),
            v(1.90, -0.14, 0.30),
            v(2.30, 0.30, 1.70),
            lit(0.2975),
        )
    }

    /// Maps a region given in Su's vision frame {V} (origin on the human's side, X_V along
    /// the table toward the robot, Z up; right-handed, so Y_V runs along +X_M) into frame M:
    /// `X_M = Y_V − y_v_at_x_m0`, `Y_M = 2.74 − X_V`, `Z_M = Z_V`; velocities
    /// `V_x,M = V_y,V`, `V_y,M = −V_x,V`, `V_z,M = V_z,V`.
    pub fn from_vision_frame(
        pos_min_v: Vec3<T>,
        pos_max_v: Vec3<T>,
        vel_min_v: Vec3<T>,
        vel_max_v: Vec3<T>,
        y_v_at_x_m0: T,
    ) -> Self {
        let len = lit::<T>(TABLE_LENGTH_M);
        Self {
            pos_min_m: Vec3::new(pos_min_v.y - y_v_at_x_m0, len - pos_max_v.x, pos_min_v.z),
            pos_max_m: Vec3::new(pos_max_v.y - y_v_at_x_m0, len - pos_min_v.x, pos_max_v.z),
            vel_min_mps: Vec3::new(vel_min_v.y, -vel_max_v.x, vel_min_v.z),
            vel_max_mps: Vec3::new(vel_max_v.y, -vel_min_v.x, vel_max_v.z),
        }
    }

    /// The six lower bounds D_min (P_x, P_y, P_z, V_x, V_y, V_z).
    pub fn lower(&self) -> [T; 6] {
        let (p, v) = (&self.pos_min_m, &self.vel_min_mps);
        [p.x, p.y, p.z, v.x, v.y, v.z]
    }

    /// The six upper bounds D_max.
    pub fn upper(&self) -> [T; 6] {
        let (p, v) = (&self.pos_max_m, &self.vel_max_mps);
        [p.x, p.y, p.z, v.x, v.y, v.z]
    }

    /// Refuses NaN and empty or inverted ranges.
    pub fn validate(&self) -> Result<(), StrikeError> {
        for (lo, hi) in self.lower().into_iter().zip(self.upper()) {
            check_finite(lo, "optimal region bound is NaN or infinite")?;
            check_finite(hi, "optimal region bound is NaN or infinite")?;
            if lo >= hi {
                return Err(StrikeError::InvalidInput(
                    "optimal region: every minimum must be below its maximum",
                ));
            }
        }
        Ok(())
    }

    /// The six stage-1 criteria d_1 … d_6 of a point (Su, eqs 8-9): position (frame M) and
    /// incoming velocity against the region, 0 inside.
    pub fn criteria(&self, pos_m: &Vec3<T>, vel: &Vec3<T>, penalty: RegionPenalty) -> [T; 6] {
        // Su, eq. 8: the six criteria d_1 … d_6; eq. 9 each.
        let x = [pos_m.x, pos_m.y, pos_m.z, vel.x, vel.y, vel.z];
        let mut out = [T::zero(); 6];
        let bounds = self.lower().into_iter().zip(self.upper());
        for ((o, xi), (lo, hi)) in out.iter_mut().zip(x).zip(bounds) {
            *o = region_penalty(xi, lo, hi, penalty);
        }
        out
    }

    /// The stage-1 weights a_i = k_i / (D_i,max − D_i,min) (Su, eq. 10).
    pub fn weights(&self, k: &[T; 6]) -> [T; 6] {
        let mut a = [T::zero(); 6];
        let bounds = self.lower().into_iter().zip(self.upper());
        for ((ai, ki), (lo, hi)) in a.iter_mut().zip(k.iter()).zip(bounds) {
            // Su, eq. 10.
            *ai = *ki / (hi - lo);
        }
        a
    }

    /// Euclidean distance of a position (frame M) from the position box, m (0 inside).
    pub fn position_distance_m(&self, pos_m: &Vec3<T>) -> T {
        box_distance(pos_m, &self.pos_min_m, &self.pos_max_m)
    }

    /// Euclidean distance of an incoming velocity from the velocity box, m/s (0 inside).
    pub fn velocity_distance_mps(&self, vel: &Vec3<T>) -> T {
        box_distance(vel, &self.vel_min_mps, &self.vel_max_mps)
    }

    /// Distance of the six components (position, frame M, and incoming velocity) from the
    /// region in units of its widths: `sqrt(Σ_i (Δ_i / (D_i,max − D_i,min))²)`, Δ_i the
    /// component's distance outside `[D_i,min, D_i,max]` — the deviations weighted by eq 10's
    /// a_i with k_i = 1 (dimensionless; 0 inside).
    pub fn normalized_distance(&self, pos_m: &Vec3<T>, vel: &Vec3<T>) -> T {
        let x = [pos_m.x, pos_m.y, pos_m.z, vel.x, vel.y, vel.z];
        let bounds = self.lower().into_iter().zip(self.upper());
        let sum = x.iter().zip(bounds).fold(T::zero(), |acc, (xi, (lo, hi))| {
            let dev = if *xi < lo {
                lo - *xi
            } else if *xi > hi {
                *xi - hi
            } else {
                T::zero()
            };
            let u = dev / (hi - lo);
            acc + u * u
        });
        sum.sqrt()
    }

    /// The region criteria and distances of a point.
    pub fn score(&self, pos_m: &Vec3<T>, vel: &Vec3<T>, penalty: RegionPenalty) -> RegionScore<T> {
        RegionScore {
            criteria: self.criteria(pos_m, vel, penalty),
            position_distance_m: self.position_distance_m(pos_m),
            velocity_distance_mps: self.velocity_distance_mps(vel),
            normalized_distance: self.normalized_distance(pos_m, vel),
        }
    }
}

fn box_distance<T: Real>(x: &Vec3<T>, lo: &Vec3<T>, hi: &Vec3<T>) -> T {
    let out = |v: T, a: T, b: T| {
        if v < a {
            a - v
        } else if v > b {
            v - b
        } else {
            T::zero()
        }
    };
    Vec3::new(
        out(x.x, lo.x, hi.x),
        out(x.y, lo.y, hi.y),
        out(x.z, lo.z, hi.z),
    )
    .norm()
}

/// One stage-1 criterion (Su, eq. 9, with "d_i" in the condition read as the candidate's
/// i-th state component p_i): 0 in `[lo, hi]`, `exp(|p_i − D|) − 1` outside
/// ([`RegionPenalty::ExpMinusOne`]) or `exp(|p_i − D|)` as printed. The deviation is capped
/// at 60 so that the value stays finite in `f32`.
pub fn region_penalty<T: Real>(x: T, lo: T, hi: T, penalty: RegionPenalty) -> T {
    let dev = if x < lo {
        lo - x
    } else if x > hi {
        x - hi
    } else {
        return T::zero();
    };
    let dev = dev.min(lit(MAX_DEVIATION));
    match penalty {
        // Su, eq. 9 (continuous reading).
        RegionPenalty::ExpMinusOne => dev.exp_m1(),
        // Su, eq. 9 (as printed).
        RegionPenalty::Printed => dev.exp(),
    }
}

/// The stage-2 criteria (F1, F2, F3) of a point (Su, eqs 17-19), V_c = `v_in` the incoming
/// and V_b = `v_out` the desired outgoing velocity (frame M or T: same axes), `mass_kg` the
/// ball's mass m_s and `k_eta` the racket restitution k_η:
///
/// ```text
/// F1 = exp(½ m_s V_bᵀV_b − ½ k_η m_s V_cᵀV_c)                     (eq 17)
/// F2 = exp(−cos∠((σ√k_η V_cy, V_cz), (V_by, V_bz)))                (eq 18, Y-Z plane of M)
/// F3 = exp(−cos∠((σ√k_η V_cy, V_cx), (V_by, V_bx)))                (eq 19, Y-X plane of M)
/// ```
///
/// {V}'s x–z and x–y planes are M's Y–Z and Y–X planes (X_V = −Y_M, so the product
/// V_cx V_bx of {V} is V_cy V_by in M). σ = −1 for [`EnergyReading::Mirror`] (the incoming
/// velocity reflected by the paddle at rest), +1 for [`EnergyReading::PaperLiteral`]. The
/// printed eq 18 has V_cy·V_by in its x–z numerator: both readings use V_cz·V_bz
/// (`seed-notes.md`). A zero-length vector gives cos = 0.
pub fn energy_criteria<T: Real>(
    v_in: &Vec3<T>,
    v_out: &Vec3<T>,
    mass_kg: T,
    k_eta: T,
    reading: EnergyReading,
) -> [T; 3] {
    let half = lit::<T>(0.5);
    // Su, eq. 17.
    let f1 = (half * mass_kg * v_out.norm_squared() - half * k_eta * mass_kg * v_in.norm_squared())
        .exp();
    let sigma = match reading {
        EnergyReading::Mirror => -T::one(),
        EnergyReading::PaperLiteral => T::one(),
    };
    let cy = sigma * k_eta.max(T::zero()).sqrt() * v_in.y;
    // Su, eq. 18 (x–z plane of {V}).
    let f2 = (-cos2(cy, v_in.z, v_out.y, v_out.z)).exp();
    // Su, eq. 19 (x–y plane of {V}).
    let f3 = (-cos2(cy, v_in.x, v_out.y, v_out.x)).exp();
    [f1, f2, f3]
}

fn cos2<T: Real>(a1: T, a2: T, b1: T, b2: T) -> T {
    let na = (a1 * a1 + a2 * a2).sqrt();
    let nb = (b1 * b1 + b2 * b2).sqrt();
    let den = na * nb;
    if !den.is_finite() || den <= T::default_epsilon() {
        return T::zero();
    }
    ((a1 * b1 + a2 * b2) / den).clamp(-T::one(), T::one())
}

/// The stage-2 weights from the joint ranges (Su, eq. 21):
/// `(k7/(V_y,max − V_y,min), k8/(θ_p,max − θ_p,min), k9/(θ_s,max − θ_s,min))`, with the Y
/// rail's speed range `2·vel_max` and the P and S travels.
pub fn stage2_weights<T: Real>(limits: &GantryLimits<T>, k: &[T; 3]) -> [T; 3] {
    let [k7, k8, k9] = *k;
    let (y, p, s) = (limits.y(), limits.p(), limits.s());
    // Su, eq. 21.
    [
        k7 / (y.vel_max + y.vel_max),
        k8 / (p.max - p.min),
        k9 / (s.max - s.min),
    ]
}

/// The parameters of Su's two-stage fuzzy decision (the optimal region is
/// [`SelectParams::region`], shared with the scoring of every strategy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyParams<T: Real> {
    /// The form of eq 9.
    pub penalty: RegionPenalty,
    /// k_1 … k_6 of eq 10 (default 1).
    pub k_stage1: [T; 6],
    /// n, the number of points of U2, evenly spaced in [p_{j−1}, p_{j+1}] (default 5;
    /// 1 … [`MAX_STAGE2`]).
    pub stage2_points: usize,
    /// k_7 … k_9 of eq 21 (default 1).
    pub k_stage2: [T; 3],
    /// The reading of eqs 18-19.
    pub reading: EnergyReading,
}

impl<T: Real> Default for FuzzyParams<T> {
    fn default() -> Self {
        Self {
            penalty: RegionPenalty::ExpMinusOne,
            k_stage1: [T::one(); 6],
            stage2_points: 5,
            k_stage2: [T::one(); 3],
            reading: EnergyReading::Mirror,
        }
    }
}

impl<T: Real> FuzzyParams<T> {
    /// Sets the reading of eqs 18-19.
    #[must_use]
    pub fn with_reading(mut self, reading: EnergyReading) -> Self {
        self.reading = reading;
        self
    }

    /// Sets the form of eq 9.
    #[must_use]
    pub fn with_penalty(mut self, penalty: RegionPenalty) -> Self {
        self.penalty = penalty;
        self
    }

    /// Sets the number of stage-2 points.
    #[must_use]
    pub fn with_stage2_points(mut self, n: usize) -> Self {
        self.stage2_points = n;
        self
    }

    fn validate(&self) -> Result<(), StrikeError> {
        if self.stage2_points == 0 || self.stage2_points > MAX_STAGE2 {
            return Err(StrikeError::InvalidInput(
                "stage2_points must be in 1 ..= MAX_STAGE2 (16)",
            ));
        }
        let ks = self.k_stage1.iter().chain(self.k_stage2.iter());
        for k in ks {
            check_finite(*k, "fuzzy weight k_i is NaN or infinite")?;
            if *k < T::zero() {
                return Err(StrikeError::InvalidInput("fuzzy weight k_i is negative"));
            }
        }
        if self.k_stage1.iter().all(|k| *k == T::zero())
            || self.k_stage2.iter().all(|k| *k == T::zero())
        {
            return Err(StrikeError::InvalidInput(
                "fuzzy weights k_i of a stage are all zero",
            ));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// The robot, the target, the options.
// ---------------------------------------------------------------------------------------

/// Where the return must land: a point on the opponent's half (frame T, y > 0) and the
/// horizontal speed there (Su's p_L and V_xyd, eqs 14-16).
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// State of each axis now. The reach bound uses the positions (from rest); the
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

    fn pos(&self, axis: Axis) -> T {
        let [x, y, z, s, p] = &self.current;
        match axis {
            Axis::X => x.pos,
            Axis::Y => y.pos,
            Axis::Z => z.pos,
            Axis::S => s.pos,
            Axis::P => p.pos,
        }
    }
}

/// The least time to move an axis by `d` from rest with `|v| ≤ v_max`, `|a| ≤ a_max`,
/// arriving with any velocity: `sqrt(2|d|/a)` while `|d| ≤ v²/(2a)`, else
/// `|d|/v + v/(2a)`. A necessary condition (a lower bound on any real move from rest).
pub fn min_time_from_rest<T: Real>(d: T, v_max: T, a_max: T) -> T {
    let d = d.abs();
    let two = lit::<T>(2.0);
    let d_acc = v_max * v_max / (two * a_max);
    if d <= d_acc {
        (two * d / a_max).sqrt()
    } else {
        d / v_max + v_max / (two * a_max)
    }
}

/// How the desired outgoing velocity is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutgoingMethod {
    /// [`outgoing_velocity_exact`] through the full flight model (default).
    #[default]
    Exact,
    /// [`outgoing_velocity_paper`] (Su, eqs 11-16).
    Paper,
}

/// How "can the robot get there in time" is answered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ReachCheck {
    /// Travel box, joint limits and the per-axis bound [`min_time_from_rest`] only.
    Bound,
    /// The bound on every point, then [`check_strike`](crate::plan::check_strike) on the point chosen (default).
    #[default]
    BoundThenPlanner,
}

/// Everything [`select_strike`] needs besides the strategy, the state, the robot and the
/// target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectParams<T: Real> {
    /// The candidates U1 and the path search.
    pub candidates: CandidateOptions<T>,
    /// The robot's optimal region (Su, section 4.1; default: the paper's, mapped into M).
    /// Stage 1 of the fuzzy decision uses it, and every strategy's point is scored by it.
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
            region: OptimalRegion::su_paper(),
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

    fn validate(&self) -> Result<(), StrikeError> {
        self.candidates.validate()?;
        self.region.validate()?;
        self.racket.validate()
    }
}

// ---------------------------------------------------------------------------------------
// Results.
// ---------------------------------------------------------------------------------------

/// A point's standing against the optimal region.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RegionScore<T: Real> {
    /// d_1 … d_6 (Su, eq. 9) with the strategy's penalty form (fuzzy) or the default.
    pub criteria: [T; 6],
    /// Distance of the position from the region's box, m.
    pub position_distance_m: T,
    /// Distance of the incoming velocity from the velocity box, m/s.
    pub velocity_distance_mps: T,
    /// The six components' distance in region widths ([`OptimalRegion::normalized_distance`]).
    pub normalized_distance: T,
}

/// Where the chosen point came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrikeSource {
    /// The plane crossing of [`Strategy::FixedHeight`] / [`Strategy::VirtualPlane`].
    Crossing,
    /// Stage-1 candidate `i` (the fuzzy fallback when no stage-2 point is feasible).
    Stage1(usize),
    /// Stage-2 point `i`.
    Stage2(usize),
}

/// The chosen strike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strike<T: Real> {
    /// Where it came from.
    pub source: StrikeSource,
    /// Strike time, s (the clock of `t_now`).
    pub t_s: T,
    /// `t_s − t_now`, s.
    pub time_left_s: T,
    /// Distance travelled in −y from the bounce's touch point, m.
    pub along_m: T,
    /// The incoming ball at the strike point (frame T).
    pub ball: BallState<T>,
    /// The desired outgoing velocity, m/s.
    pub outgoing_velocity: Vec3<T>,
    /// Flight time of the return to the landing target, s.
    pub flight_time_s: T,
    /// The method that produced `outgoing_velocity` (after a fallback: `Paper`).
    pub outgoing_method: OutgoingMethod,
    /// The paddle state needed ([`racket_for`]).
    pub paddle: PaddleState<T>,
    /// The per-axis minimum time from the current pose (from rest), s.
    pub min_time_s: T,
    /// The point against the optimal region.
    pub region: RegionScore<T>,
}

impl<T: Real> Strike<T> {
    /// The strike point in frame M, m.
    pub fn pos_robot_m(&self) -> Vec3<T> {
        crate::frames::table_to_robot(&self.ball.pos)
    }

    /// The strike pose `[X, Y, Z, S, P]` (frame M).
    pub fn pose(&self) -> [T; AXES] {
        let p = self.pos_robot_m();
        [p.x, p.y, p.z, self.paddle.yaw_rad, self.paddle.pitch_rad]
    }
}

/// A stage-1 candidate with its criteria, for plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateRow<T: Real> {
    /// The candidate.
    pub candidate: Candidate<T>,
    /// d_1 … d_6 and the distances.
    pub region: RegionScore<T>,
    /// d_j of eq 6 among the feasible candidates (fuzzy only).
    pub distance: Option<T>,
    /// `Ok` when the point passed the checks it was put through (stage 1: travel box and
    /// time; after a full check: everything), else why not.
    pub status: Result<(), StrikeError>,
}

impl<T: Real> Default for CandidateRow<T> {
    fn default() -> Self {
        Self {
            candidate: Candidate::default(),
            region: RegionScore::default(),
            distance: None,
            status: Ok(()),
        }
    }
}

/// A stage-2 point with its energy criteria, for plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage2Row<T: Real> {
    /// The point.
    pub candidate: Candidate<T>,
    /// (F1, F2, F3) of eqs 17-19, when the full check passed.
    pub energy: Option<[T; 3]>,
    /// d_j of eq 6 among the feasible points.
    pub distance: Option<T>,
    /// `Ok` or why the point was refused.
    pub status: Result<(), StrikeError>,
}

impl<T: Real> Default for Stage2Row<T> {
    fn default() -> Self {
        Self {
            candidate: Candidate::default(),
            energy: None,
            distance: None,
            status: Ok(()),
        }
    }
}

/// A fixed-capacity table of rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rows<R: Copy, const N: usize> {
    rows: [R; N],
    len: usize,
}

impl<R: Copy + Default, const N: usize> Default for Rows<R, N> {
    fn default() -> Self {
        Self {
            rows: [R::default(); N],
            len: 0,
        }
    }
}

impl<R: Copy, const N: usize> Rows<R, N> {
    /// Appends; returns the row back when full.
    pub fn push(&mut self, r: R) -> Result<(), R> {
        match self.rows.get_mut(self.len) {
            Some(slot) => {
                *slot = r;
                self.len += 1;
                Ok(())
            }
            None => Err(r),
        }
    }

    /// The rows.
    pub fn as_slice(&self) -> &[R] {
        self.rows.get(..self.len).unwrap_or(&[])
    }

    fn as_mut_slice(&mut self) -> &mut [R] {
        self.rows.get_mut(..self.len).unwrap_or(&mut [])
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Row `i`.
    pub fn get(&self, i: usize) -> Option<&R> {
        self.as_slice().get(i)
    }
}

/// The stage-1 table.
pub type CandidateTable<T> = Rows<CandidateRow<T>, MAX_CANDIDATES>;
/// The stage-2 table.
pub type Stage2Table<T> = Rows<Stage2Row<T>, MAX_STAGE2>;

/// Everything computed on the way, for plots and comparisons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeTables<T: Real> {
    /// The robot-half bounce.
    pub bounce: RobotBounce<T>,
    /// Why the followed path ended.
    pub path_end: PathEnd,
    /// The stage-1 candidates U1 with their criteria (every strategy).
    pub stage1: CandidateTable<T>,
    /// The stage-1 winner j (fuzzy).
    pub stage1_best: Option<usize>,
    /// The stage-2 points U2 with their criteria (fuzzy).
    pub stage2: Stage2Table<T>,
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

// ---------------------------------------------------------------------------------------
// The entry points.
// ---------------------------------------------------------------------------------------

/// Selects the strike point with `strategy` from the predicted ball `state` at `t_now`
/// (frame T; before or after the robot-half bounce, see
/// [`CandidateOptions::bounce`](super::CandidateOptions)).
///
/// Errors: [`StrikeError::InvalidInput`] for bad inputs (NaN, a target off the opponent's
/// half, a speed ≤ 0, bad parameters or limits); [`StrikeError::Infeasible`] when the ball
/// does not bounce on the robot's half or no point passes the checks (the reason of the
/// best-ranked refused point); [`StrikeError::NotConverged`] from the outgoing solvers when
/// there is no fallback.
pub fn select_strike<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
) -> Result<StrikeChoice<T>, StrikeError> {
    let e = evaluate_strike(strategy, state, t_now, model, robot, target, params)?;
    e.strike.map(|strike| StrikeChoice {
        kind: e.kind,
        strike,
        tables: e.tables,
    })
}

/// [`select_strike`], keeping the tables when no point is feasible. `Err` only for inputs
/// that cannot be evaluated at all (invalid, or no robot-half bounce).
pub fn evaluate_strike<T: Real>(
    strategy: &Strategy<T>,
    state: &BallState<T>,
    t_now: T,
    model: &BallModel<T>,
    robot: &Robot<T>,
    target: &LandingTarget<T>,
    params: &SelectParams<T>,
) -> Result<StrikeEvaluation<T>, StrikeError> {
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
        Strategy::Fuzzy(_) => None,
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
            status: ctx.check_position(c).map(|_| ()).map_err(|r| r.err),
        };
        // Capacities are equal: the push cannot fail.
        let _ = tables.stage1.push(row);
    }
    let strike = match (strategy, crossing) {
        (Strategy::Fuzzy(f), _) => fuzzy_select(&ctx, f, &cands.list, &cands.bounce, &mut tables),
        (_, Some(found)) => found.and_then(|c| {
            let s = ctx
                .check_full(&c, StrikeSource::Crossing, None)
                .map_err(|r| r.err)?;
            ctx.check_planner(&s).map_err(|r| r.err)?;
            Ok(s)
        }),
        (_, None) => Err(StrikeError::Infeasible("no crossing on the path")),
    };
    Ok(StrikeEvaluation {
        kind: strategy.kind(),
        strike,
        tables,
    })
}

/// A refused point and how far it got through the checks: 0 its time has passed, 1 travel
/// box or time bound, 2 outgoing velocity, paddle state or joint limits, 3 the planner.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Refusal {
    depth: u8,
    err: StrikeError,
}

impl Refusal {
    fn at(depth: u8) -> impl Fn(StrikeError) -> Refusal {
        move |err| Refusal { depth, err }
    }
}

/// The refusal reported when no point is feasible: the one that got furthest through the
/// checks, the first of equals (the points are tried best first).
#[derive(Clone, Copy, Debug, Default)]
struct Deepest(Option<Refusal>);

impl Deepest {
    fn note(&mut self, r: Refusal) {
        if self.0.is_none_or(|d| r.depth > d.depth) {
            self.0 = Some(r);
        }
    }

    fn err_or(self, default: StrikeError) -> StrikeError {
        self.0.map_or(default, |r| r.err)
    }
}

/// The shared inputs of the checks.
struct Ctx<'a, T: Real> {
    t_now: T,
    model: &'a BallModel<T>,
    robot: &'a Robot<T>,
    target: &'a LandingTarget<T>,
    params: &'a SelectParams<T>,
    physics: ShotPhysics<T>,
    penalty: RegionPenalty,
}

impl<T: Real> Ctx<'_, T> {
    fn score(&self, c: &Candidate<T>) -> RegionScore<T> {
        self.params
            .region
            .score(&c.pos_robot_m(), &c.state.vel, self.penalty)
    }

    /// Time left, travel box and the per-axis time bound of X, Y, Z: (time left, bound).
    fn check_position(&self, c: &Candidate<T>) -> Result<(T, T), Refusal> {
        let left = c.t_s - self.t_now;
        if !left.is_finite() || left <= T::zero() {
            return Err(Refusal::at(0)(StrikeError::Infeasible(
                "the strike time has passed",
            )));
        }
        self.check_box_and_time(c, left).map_err(Refusal::at(1))
    }

    fn check_box_and_time(&self, c: &Candidate<T>, left: T) -> Result<(T, T), StrikeError> {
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

    fn bound(&self, targets: &[(Axis, T)]) -> T {
        targets.iter().fold(T::zero(), |acc, (axis, to)| {
            let lim = self.robot.limits.axis(*axis);
            let d = *to - self.robot.pos(*axis);
            acc.max(min_time_from_rest(d, lim.vel_max, lim.acc_max))
        })
    }

    /// The desired outgoing velocity at `c`: (velocity, flight time, method used).
    fn outgoing(
        &self,
        c: &Candidate<T>,
        guess: Option<Vec3<T>>,
    ) -> Result<(Vec3<T>, T, OutgoingMethod), StrikeError> {
        let req = ShotRequest::new(
            c.state.pos,
            self.target.point_xy_m,
            self.target.speed_xy_mps,
        );
        let paper = || {
            outgoing_velocity_paper(&req, &self.physics, self.params.paper)
                .map(|s| (s.velocity, s.flight_time_s, OutgoingMethod::Paper))
        };
        match self.params.outgoing {
            OutgoingMethod::Paper => paper(),
            OutgoingMethod::Exact => {
                let opts = match guess {
                    Some(v) => self.params.exact.with_initial_velocity(Some(v)),
                    None => self.params.exact,
                };
                match outgoing_velocity_exact(&req, &self.physics, opts) {
                    Ok(s) => Ok((s.velocity, s.landing.flight_time_s, OutgoingMethod::Exact)),
                    Err(StrikeError::NotConverged(_)) if self.params.fallback_to_paper => paper(),
                    Err(e) => Err(e),
                }
            }
        }
    }

    /// Everything but the planner: position checks, outgoing velocity (exact solver started
    /// from `guess` when given), paddle state, joint limits, the time bound with the wrist
    /// axes.
    fn check_full(
        &self,
        c: &Candidate<T>,
        source: StrikeSource,
        guess: Option<Vec3<T>>,
    ) -> Result<Strike<T>, Refusal> {
        let (left, t_xyz) = self.check_position(c)?;
        self.check_paddle(c, source, guess, left, t_xyz)
            .map_err(Refusal::at(2))
    }

    fn check_paddle(
        &self,
        c: &Candidate<T>,
        source: StrikeSource,
        guess: Option<Vec3<T>>,
        left: T,
        t_xyz: T,
    ) -> Result<Strike<T>, StrikeError> {
        let (v_out, flight, method) = self.outgoing(c, guess)?;
        let paddle = racket_for(&c.state.vel, &v_out, &self.params.racket)?;
        let lim = &self.robot.limits;
        if !lim.s().contains(paddle.yaw_rad, T::zero()) {
            return Err(StrikeError::Infeasible("paddle yaw beyond the S travel"));
        }
        if !lim.p().contains(paddle.pitch_rad, T::zero()) {
            return Err(StrikeError::Infeasible("paddle pitch beyond the P travel"));
        }
        let v = &paddle.velocity;
        if v.x.abs() > lim.x().vel_max || v.y.abs() > lim.y().vel_max || v.z.abs() > lim.z().vel_max
        {
            return Err(StrikeError::Infeasible(
                "paddle velocity beyond a rail's speed limit",
            ));
        }
        let t_sp = self.bound(&[(Axis::S, paddle.yaw_rad), (Axis::P, paddle.pitch_rad)]);
        let min_time = t_xyz.max(t_sp);
        if min_time > left {
            return Err(StrikeError::Infeasible(
                "the paddle cannot reach the strike posture in time",
            ));
        }
        Ok(Strike {
            source,
            t_s: c.t_s,
            time_left_s: left,
            along_m: c.along_m,
            ball: c.state,
            outgoing_velocity: v_out,
            flight_time_s: flight,
            outgoing_method: method,
            paddle,
            min_time_s: min_time,
            region: self.score(c),
        })
    }

    /// The product strike planner's check on the whole request (when enabled).
    fn check_planner(&self, s: &Strike<T>) -> Result<(), Refusal> {
        if self.params.reach == ReachCheck::Bound {
            return Ok(());
        }
        let v = s.paddle.velocity;
        let input = StrikeInput::new(
            self.robot.current,
            s.pose(),
            [v.x, v.y, v.z, T::zero(), T::zero()],
            s.time_left_s,
        )
        .with_home(self.robot.home);
        check_strike(&input, &self.robot.limits).map_err(|e| Refusal::at(3)(plan_error(e)))
    }
}

fn plan_error(e: PlanError) -> StrikeError {
    match e {
        PlanError::TimeInfeasible { .. } => {
            StrikeError::Infeasible("the strike planner cannot meet the strike time")
        }
        PlanError::Infeasible(reason) => StrikeError::Infeasible(reason),
        _ => StrikeError::InvalidInput("the strike planner refused the request"),
    }
}

/// Su's two-stage decision (sections 4.2 and 5; eqs 8-10, 17-21), with the checks.
fn fuzzy_select<T: Real>(
    ctx: &Ctx<'_, T>,
    f: &FuzzyParams<T>,
    cands: &CandidateList<T>,
    bounce: &RobotBounce<T>,
    tables: &mut StrikeTables<T>,
) -> Result<Strike<T>, StrikeError> {
    // ---- Stage 1 (Su, eqs 8-10): the feasible candidates against the optimal region.
    let mut feasible = [0usize; MAX_CANDIDATES];
    let mut m = 0;
    let mut deepest = Deepest::default();
    for (j, row) in tables.stage1.as_slice().iter().enumerate() {
        match row.status {
            Ok(()) => {
                if let Some(slot) = feasible.get_mut(m) {
                    *slot = j;
                    m += 1;
                }
            }
            Err(e) => {
                let passed = e == StrikeError::Infeasible("the strike time has passed");
                deepest.note(Refusal::at(if passed { 0 } else { 1 })(e));
            }
        }
    }
    let feasible = feasible.get(..m).unwrap_or(&[]);
    if feasible.is_empty() {
        return Err(deepest.err_or(StrikeError::Infeasible(
            "no candidate on the post-bounce path",
        )));
    }
    // F (eq 2), row-major: criterion i of feasible candidate k at [i·m + k].
    let mut crit = [T::zero(); 6 * MAX_CANDIDATES];
    for (k, &j) in feasible.iter().enumerate() {
        if let Some(row) = tables.stage1.get(j) {
            for (i, d) in row.region.criteria.iter().enumerate() {
                if let Some(slot) = crit.get_mut(i * m + k) {
                    *slot = *d;
                }
            }
        }
    }
    // Su, eq. 10.
    let weights = ctx.params.region.weights(&f.k_stage1);
    let mut dist = [T::zero(); MAX_CANDIDATES];
    let crit_used = crit.get(..6 * m).unwrap_or(&[]);
    let dist_used = dist.get_mut(..m).unwrap_or(&mut []);
    // Su, eqs 3-7.
    let best_k = fuzzy_decide(crit_used, 6, m, &weights, dist_used)?;
    let rows = tables.stage1.as_mut_slice();
    for (&j, d) in feasible.iter().zip(dist_used.iter()) {
        if let Some(row) = rows.get_mut(j) {
            row.distance = Some(*d);
        }
    }
    let j = feasible.get(best_k).copied().unwrap_or(0);
    tables.stage1_best = Some(j);

    // ---- Stage 2 (Su, section 4.2: the search interval [p_{j−1}, p_{j+1}]; section 5.2:
    // U2, n points evenly spaced in it).
    let list = cands.as_slice();
    let lo = list.get(j.saturating_sub(1)).or(list.get(j));
    let hi = list.get(j + 1).or(list.get(j));
    let mut stage2_err = Deepest::default();
    if let (Some(lo), Some(hi)) = (lo, hi) {
        let n = f.stage2_points;
        let mut alongs = [T::zero(); MAX_STAGE2];
        let span = hi.along_m - lo.along_m;
        for (i, a) in alongs.iter_mut().take(n).enumerate() {
            *a = if n > 1 {
                lo.along_m + span * lit::<T>(i as f64) / lit::<T>((n - 1) as f64)
            } else {
                list.get(j).map_or(lo.along_m, |c| c.along_m)
            };
        }
        let dt = ctx.params.candidates.rollout.dt_s;
        let steps = steps_between(lo.t_s, hi.t_s, dt, ctx.params.candidates.rollout.max_steps);
        let mut pts = CandidateList::new();
        let alongs = alongs.get(..n).unwrap_or(&[]);
        points_along(
            &lo.point(),
            bounce.touch.y,
            alongs,
            ctx.model,
            dt,
            steps,
            &mut pts,
        );
        match stage2(ctx, f, &pts, tables) {
            Ok(s) => return Ok(s),
            Err(r) => stage2_err = r,
        }
    }

    // ---- Fallback: the stage-1 candidates by increasing d_j, fully checked.
    let mut order = [(T::zero(), 0usize); MAX_CANDIDATES];
    for (o, (&j, d)) in order.iter_mut().zip(feasible.iter().zip(dist_used.iter())) {
        *o = (*d, j);
    }
    let order = order.get_mut(..m).unwrap_or(&mut []);
    order.sort_unstable_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(core::cmp::Ordering::Equal));
    for &(_, j) in order.iter() {
        let Some(c) = cands.get(j).copied() else {
            continue;
        };
        let result = ctx
            .check_full(&c, StrikeSource::Stage1(j), None)
            .and_then(|s| {
                ctx.check_planner(&s)?;
                Ok(s)
            });
        if let Some(row) = tables.stage1.as_mut_slice().get_mut(j) {
            row.status = result.map(|_| ()).map_err(|r| r.err);
        }
        match result {
            Ok(s) => return Ok(s),
            Err(r) => stage2_err.note(r),
        }
    }
    Err(stage2_err.err_or(StrikeError::Infeasible(
        "no candidate passes the reachability checks",
    )))
}

/// Steps of `dt` from `t0` to `t1` and a little more, capped.
fn steps_between<T: Real>(t0: T, t1: T, dt: T, cap: u32) -> usize {
    let n = ((t1 - t0) / dt).ceil() + lit::<T>(4.0);
    let cap_t = lit::<T>(f64::from(cap));
    let n = n.max(T::zero()).min(cap_t);
    // n is a small non-negative integer-valued scalar: the conversion is exact.
    crate::math::to_f64(n) as usize
}

/// Stage 2 on the points `pts`: the full check, (F1, F2, F3), the decision with the
/// weights of eq 21; the planner on the winner, the next best when it refuses.
fn stage2<T: Real>(
    ctx: &Ctx<'_, T>,
    f: &FuzzyParams<T>,
    pts: &CandidateList<T>,
    tables: &mut StrikeTables<T>,
) -> Result<Strike<T>, Deepest> {
    let mut strikes: [Option<Strike<T>>; MAX_STAGE2] = [None; MAX_STAGE2];
    let mut deepest = Deepest::default();
    // Exact solutions at the last three points (equally spaced along the path): the next
    // point's solver starts from their extrapolation (quadratic, linear, or the last one),
    // which saves about a third of the flights (`docs/strike.md`).
    let mut last: [Option<Vec3<T>>; 3] = [None, None, None];
    let three = lit::<T>(3.0);
    for (i, (c, slot)) in pts.as_slice().iter().zip(strikes.iter_mut()).enumerate() {
        let guess = match last {
            [Some(a), Some(b), Some(c)] => Some((a - b) * three + c),
            [Some(a), Some(b), None] => Some(a + (a - b)),
            [Some(a), None, _] => Some(a),
            _ => None,
        };
        let result = ctx.check_full(c, StrikeSource::Stage2(i), guess);
        let exact = result
            .as_ref()
            .ok()
            .filter(|s| s.outgoing_method == OutgoingMethod::Exact)
            .map(|s| s.outgoing_velocity);
        let [a, b, _] = last;
        last = match exact {
            Some(v) => [Some(v), a, b],
            None => [None, None, None],
        };
        let energy = result.as_ref().ok().map(|s| {
            energy_criteria(
                &s.ball.vel,
                &s.outgoing_velocity,
                ctx.model.ball.mass_kg,
                ctx.params.racket.restitution,
                f.reading,
            )
        });
        if let Err(r) = result {
            deepest.note(r);
        }
        let _ = tables.stage2.push(Stage2Row {
            candidate: *c,
            energy,
            distance: None,
            status: result.map(|_| ()).map_err(|r| r.err),
        });
        *slot = result.ok();
    }
    // Su, eq. 21.
    let weights = stage2_weights(&ctx.robot.limits, &f.k_stage2);
    // Decide, check the winner with the planner, drop it if refused (bounded by n).
    for _ in 0..MAX_STAGE2 {
        let mut idx = [0usize; MAX_STAGE2];
        let mut m = 0;
        for (i, s) in strikes.iter().enumerate() {
            if s.is_some()
                && let Some(slot) = idx.get_mut(m)
            {
                *slot = i;
                m += 1;
            }
        }
        if m == 0 {
            break;
        }
        // F of eq 20, row-major.
        let mut crit = [T::zero(); 3 * MAX_STAGE2];
        for (k, &i) in idx.iter().take(m).enumerate() {
            let e = tables
                .stage2
                .get(i)
                .and_then(|r| r.energy)
                .unwrap_or([T::zero(); 3]);
            for (r, v) in e.iter().enumerate() {
                if let Some(slot) = crit.get_mut(r * m + k) {
                    *slot = *v;
                }
            }
        }
        let mut dist = [T::zero(); MAX_STAGE2];
        let dist_used = dist.get_mut(..m).unwrap_or(&mut []);
        // Su, eqs 3-7 on V2 (eq 20).
        let best = fuzzy_decide(crit.get(..3 * m).unwrap_or(&[]), 3, m, &weights, dist_used)
            .map_err(|e| Deepest(Some(Refusal::at(2)(e))))?;
        let rows = tables.stage2.as_mut_slice();
        for (&i, d) in idx.iter().zip(dist_used.iter()) {
            if let Some(row) = rows.get_mut(i) {
                row.distance = Some(*d);
            }
        }
        let i = idx.get(best).copied().unwrap_or(0);
        let Some(s) = strikes.get(i).copied().flatten() else {
            break;
        };
        match ctx.check_planner(&s) {
            Ok(()) => return Ok(s),
            Err(r) => {
                deepest.note(r);
                if let Some(row) = tables.stage2.as_mut_slice().get_mut(i) {
                    row.status = Err(r.err);
                }
                if let Some(slot) = strikes.get_mut(i) {
                    *slot = None;
                }
            }
        }
    }
    if deepest.0.is_none() {
        deepest.note(Refusal::at(0)(StrikeError::Infeasible(
            "no stage-2 point on the path",
        )));
    }
    Err(deepest)
}

#[cfg(test)]
mod tests {
    use super::super::candidates::post_bounce_candidates;
    use super::*;
    use crate::math::to_f64;
    use crate::robot::AxisLimits;

    fn v3<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
        Vec3::new(lit(x), lit(y), lit(z))
    }

    /// A rally-like ball just after the opponent's hit (frame T).
    fn rally<T: Real>() -> BallState<T> {
        BallState::new(v3(0.1, 1.3, 0.3), v3(-0.2, -4.0, 2.0), v3(-30.0, 4.0, 8.0))
    }

    fn target<T: Real>() -> LandingTarget<T> {
        LandingTarget::new(Vec2::new(T::zero(), lit(0.9)), lit(5.0))
    }

    fn vacuum<T: Real>() -> BallModel<T> {
        let mut m = BallModel::<T>::default();
        m.ball = m.ball.with_drag_per_m(T::zero()).with_magnus(T::zero());
        m.ball.stokes_per_s = T::zero();
        m.ball.spin_decay_per_s = T::zero();
        m
    }

    /// Limits that never bind on position, speed or time.
    fn wide<T: Real>() -> GantryLimits<T> {
        let big = |lo: f64, hi: f64| AxisLimits::new(lit(lo), lit(hi), lit(100.0), lit(1e4));
        GantryLimits {
            axes: [
                big(-5.0, 5.0),
                big(-5.0, 5.0),
                big(0.0, 5.0),
                big(-3.0, 3.0),
                big(-3.0, 3.0),
            ],
        }
    }

    fn evaluate<T: Real>(
        strategy: &Strategy<T>,
        state: &BallState<T>,
        model: &BallModel<T>,
        robot: &Robot<T>,
        params: &SelectParams<T>,
    ) -> StrikeEvaluation<T> {
        evaluate_strike(strategy, state, T::zero(), model, robot, &target(), params)
            .expect("evaluable")
    }

    #[test]
    fn su_region_maps_into_frame_m() {
        let r = OptimalRegion::<f64>::su_paper();
        let close = |a: Vec3<f64>, b: [f64; 3]| (a - Vec3::from(b)).norm() < 1e-12;
        assert!(close(r.pos_min_m, [-0.1875, 0.64, 0.22]));
        assert!(close(r.pos_max_m, [0.1875, 0.89, 0.265]));
        assert!(close(r.vel_min_mps, [-0.14, -2.30, 0.30]));
        assert!(close(r.vel_max_mps, [0.30, -1.90, 1.70]));
        assert!(r.validate().is_ok());
        // Su, eq. 10: a_i = k_i / range_i.
        let a = r.weights(&[1.0, 2.0, 1.0, 1.0, 1.0, 1.0]);
        let want = [
            1.0 / 0.375,
            2.0 / 0.25,
            1.0 / 0.045,
            1.0 / 0.44,
            1.0 / 0.40,
            1.0 / 1.40,
        ];
        for (x, y) in a.iter().zip(want) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
        let mut bad = r;
        bad.pos_min_m.z = 0.3;
        assert!(bad.validate().is_err());
    }

    #[test]
    fn region_penalty_forms() {
        // Su, eq. 9: 0 inside, exp(|Δ|) − 1 (continuous) or exp(|Δ|) (printed) outside.
        for p in [RegionPenalty::ExpMinusOne, RegionPenalty::Printed] {
            assert_eq!(region_penalty(0.5f64, 0.0, 1.0, p), 0.0);
            assert_eq!(region_penalty(1.0f64, 0.0, 1.0, p), 0.0);
        }
        let d = region_penalty(1.3f64, 0.0, 1.0, RegionPenalty::ExpMinusOne);
        assert!((d - (0.3f64.exp() - 1.0)).abs() < 1e-15);
        let d = region_penalty(-0.2f64, 0.0, 1.0, RegionPenalty::Printed);
        assert!((d - 0.2f64.exp()).abs() < 1e-15);
        // Continuous at the border vs the printed jump.
        assert!(region_penalty(1.0 + 1e-9, 0.0, 1.0, RegionPenalty::ExpMinusOne) < 1e-8);
        assert!(region_penalty(1.0 + 1e-9, 0.0, 1.0, RegionPenalty::Printed) >= 1.0);
        // Capped: finite in f32 far outside.
        assert!(region_penalty(1e6f32, 0.0, 1.0, RegionPenalty::Printed).is_finite());
        let r = OptimalRegion::<f64>::su_paper();
        let inside = r.criteria(
            &v3(0.0, 0.7, 0.24),
            &v3(0.0, -2.0, 1.0),
            RegionPenalty::default(),
        );
        assert_eq!(inside, [0.0; 6]);
        let s = r.score(
            &v3(0.0, 0.5, 0.24),
            &v3(0.0, -3.0, 1.0),
            RegionPenalty::default(),
        );
        assert!((s.position_distance_m - 0.14).abs() < 1e-12);
        assert!((s.velocity_distance_mps - 0.7).abs() < 1e-12);
        assert!((s.criteria[1] - (0.14f64.exp() - 1.0)).abs() < 1e-12);
    }

    fn energy_hand_case<T: Real>(tol: f64) {
        // V_c = (0, −3, 1), V_b = (0, 5, 1), k_η = 0.81 (√ = 0.9), m = 2.7 g.
        let (vc, vb) = (v3::<T>(0.0, -3.0, 1.0), v3::<T>(0.0, 5.0, 1.0));
        let (m, k) = (lit::<T>(0.0027), lit::<T>(0.81));
        let f1 = (0.5 * 0.0027 * 26.0 - 0.5 * 0.81 * 0.0027 * 10.0f64).exp();
        // Mirror: (−0.9·(−3), 1) = (2.7, 1) against (5, 1); literal: (−2.7, 1).
        let n = (2.7f64 * 2.7 + 1.0).sqrt() * 26f64.sqrt();
        let m2 = (-(2.7 * 5.0 + 1.0) / n).exp();
        let l2 = (-(-2.7 * 5.0 + 1.0) / n).exp();
        // F3 in the Y–X plane: (±2.7, 0) against (5, 0): cos = ±1.
        let m3 = (-1.0f64).exp();
        let l3 = 1.0f64.exp();
        let mirror = energy_criteria(&vc, &vb, m, k, EnergyReading::Mirror);
        let literal = energy_criteria(&vc, &vb, m, k, EnergyReading::PaperLiteral);
        for (got, want) in mirror
            .iter()
            .zip([f1, m2, m3])
            .chain(literal.iter().zip([f1, l2, l3]))
        {
            assert!(
                (to_f64(*got) - want).abs() < tol,
                "{} vs {want}",
                to_f64(*got)
            );
        }
        // The mirror reading prefers (smaller F) the return closest to the passive
        // reflection; the literal one prefers the opposite.
        let steep = v3::<T>(0.0, 5.0, 3.0);
        let m_steep = energy_criteria(&vc, &steep, m, k, EnergyReading::Mirror);
        let l_steep = energy_criteria(&vc, &steep, m, k, EnergyReading::PaperLiteral);
        assert!(mirror[1] < m_steep[1]);
        assert!(literal[1] > l_steep[1]);
        // Degenerate vectors give cos = 0.
        let zero = energy_criteria(&Vec3::zeros(), &vb, m, k, EnergyReading::Mirror);
        assert!((to_f64(zero[1]) - 1.0).abs() < tol);
    }

    #[test]
    fn energy_functions_hand_worked_f64_f32() {
        energy_hand_case::<f64>(1e-12);
        energy_hand_case::<f32>(1e-5);
    }

    #[test]
    fn stage2_weights_from_joint_ranges() {
        // Su, eq. 21 with the default limits: V_y ±4 m/s, P and S ±60°.
        let a = stage2_weights(&GantryLimits::<f64>::default(), &[1.0, 1.0, 2.0]);
        let deg120 = 120f64.to_radians();
        assert!((a[0] - 1.0 / 8.0).abs() < 1e-12);
        assert!((a[1] - 1.0 / deg120).abs() < 1e-12);
        assert!((a[2] - 2.0 / deg120).abs() < 1e-12);
    }

    #[test]
    fn min_time_bound_closed_forms() {
        // Acceleration-limited: sqrt(2d/a); cruising: d/v + v/(2a).
        assert!((min_time_from_rest(0.1f64, 4.0, 20.0) - (0.2f64 / 20.0).sqrt()).abs() < 1e-15);
        assert!((min_time_from_rest(-1.0f64, 4.0, 20.0) - (0.25 + 0.1)).abs() < 1e-15);
        assert_eq!(min_time_from_rest(0.0f64, 4.0, 20.0), 0.0);
        // Continuous at the switch d = v²/(2a) = 0.4.
        let a = min_time_from_rest(0.4 - 1e-12, 4.0f64, 20.0);
        let b = min_time_from_rest(0.4 + 1e-12, 4.0f64, 20.0);
        assert!((a - b).abs() < 1e-9);
    }

    fn fixed_height_is_the_first_rising_crossing<T: Real>(tol_m: f64, tol_s: f64) {
        // Vacuum: after the touch the ball slides for the dwell, then flies a parabola;
        // the first rising crossing of z = h is at τ = (v − sqrt(v² − 2g(h − r)))/g.
        let model = vacuum::<T>();
        let robot = Robot::at_home(wide::<T>());
        let racket =
            RacketParams::mpi().with_limits(super::super::racket::PaddleLimits::unlimited());
        let params = SelectParams::<T>::default()
            .with_reach(ReachCheck::Bound)
            .with_racket(racket);
        let s = BallState::new(v3(0.1, 0.9, 0.40), v3(0.2, -5.0, 0.5), Vec3::zeros());
        let h = 0.22;
        let e = evaluate(
            &Strategy::FixedHeight { z_m: lit(h) },
            &s,
            &model,
            &robot,
            &params,
        );
        let strike = e.strike.expect("a strike");
        assert_eq!(strike.source, StrikeSource::Crossing);
        let b = e.tables.bounce;
        let (vz, g, r) = (to_f64(b.after.vel.z), 9.81, 0.02);
        let tau = (vz - (vz * vz - 2.0 * g * (h - r)).sqrt()) / g;
        let t = to_f64(b.t_s) + to_f64(model.bounce.dwell_s) + tau;
        assert!(
            (to_f64(strike.t_s) - t).abs() < tol_s,
            "{} vs {t}",
            to_f64(strike.t_s)
        );
        assert!((to_f64(strike.ball.pos.z) - h).abs() < tol_m);
        assert!(strike.ball.vel.z > T::zero(), "rising");
        // The time left is counted from t_now = 0.
        assert!((to_f64(strike.time_left_s) - t).abs() < tol_s);
        // It is the first crossing: no candidate before it is above h.
        for row in e.tables.stage1.as_slice() {
            if row.candidate.t_s < strike.t_s {
                assert!(to_f64(row.candidate.state.pos.z) < h);
            }
        }
    }

    #[test]
    fn fixed_height_exact_f64() {
        fixed_height_is_the_first_rising_crossing::<f64>(1e-10, 1e-10);
    }

    #[test]
    fn fixed_height_exact_f32() {
        fixed_height_is_the_first_rising_crossing::<f32>(1e-5, 1e-5);
    }

    fn virtual_plane_crossing<T: Real>(tol: f64) {
        let model = BallModel::<T>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let params = SelectParams::<T>::default();
        let plane = Strategy::VirtualPlane { y_m: lit(0.45) };
        let e = evaluate(&plane, &rally(), &model, &robot, &params);
        let s = e.strike.expect("a strike");
        assert!((to_f64(s.pos_robot_m().y) - 0.45).abs() < tol);
        assert!(s.time_left_s > T::zero());
        // A plane before the bounce is refused with its reason.
        let before = Strategy::VirtualPlane { y_m: lit(1.3) };
        let e = evaluate(&before, &rally(), &model, &robot, &params);
        assert_eq!(
            e.strike.err(),
            Some(StrikeError::Infeasible(
                "the virtual plane lies before the bounce"
            ))
        );
    }

    #[test]
    fn virtual_plane_f64_f32() {
        virtual_plane_crossing::<f64>(1e-9);
        virtual_plane_crossing::<f32>(1e-4);
    }

    fn each_strategy_returns_a_checked_strike<T: Real>() {
        let model = BallModel::<T>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let params = SelectParams::<T>::default();
        let fixed = Strategy::fixed_height();
        let plane = Strategy::VirtualPlane { y_m: lit(0.45) };
        for strategy in [fixed, plane, Strategy::default()] {
            let c = select_strike(
                &strategy,
                &rally(),
                T::zero(),
                &model,
                &robot,
                &target(),
                &params,
            )
            .unwrap_or_else(|e| panic!("{:?}: {e}", strategy.kind()));
            assert_eq!(c.kind, strategy.kind());
            let s = c.strike;
            let p = s.pos_robot_m();
            let lim = &robot.limits;
            assert!(lim.x().contains(p.x, T::zero()));
            assert!(lim.y().contains(p.y, T::zero()));
            assert!(lim.z().contains(p.z, T::zero()));
            assert!(s.min_time_s <= s.time_left_s);
            // The paddle turns the incoming ball into the outgoing one (mirror law).
            let n = nalgebra::Unit::new_normalize(s.paddle.normal);
            let out = super::super::racket::racket_hit(
                &s.ball.vel,
                &n,
                &s.paddle.velocity,
                &params.racket,
            );
            assert!((out - s.outgoing_velocity).norm() < lit(1e-3));
            // The outgoing ball lands on the target (exact solver, full model).
            let land = super::super::outgoing::fly_to_landing(
                &s.ball.pos,
                &s.outgoing_velocity,
                &ShotPhysics::from_ball(&model.ball),
                &FlightOptions::default(),
            )
            .expect("lands");
            assert!((land.point.xy() - target::<T>().point_xy_m).norm() < lit(2e-3));
            assert_eq!(s.outgoing_method, OutgoingMethod::Exact);
            assert!(!c.tables.stage1.is_empty());
        }
    }

    #[test]
    fn each_strategy_f64() {
        each_strategy_returns_a_checked_strike::<f64>();
    }

    #[test]
    fn each_strategy_f32() {
        each_strategy_returns_a_checked_strike::<f32>();
    }

    #[test]
    fn fuzzy_prefers_candidates_inside_the_optimal_region() {
        let model = BallModel::<f64>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let base = SelectParams::<f64>::default();
        let c = post_bounce_candidates(&rally(), 0.0, &model, &base.candidates).expect("path");
        let fuzzy = Strategy::default();
        // Put the optimal region around each reachable candidate in turn: stage 1 picks it
        // (its six criteria are 0, every other candidate's are not), and the strike lies
        // within its stage-2 interval [p_{k−1}, p_{k+1}].
        let mut tried = 0;
        for (k, cand) in c.list.as_slice().iter().enumerate() {
            let (p, v) = (cand.pos_robot_m(), cand.state.vel);
            let d = Vec3::new(0.01, 0.01, 0.01);
            let region = OptimalRegion {
                pos_min_m: p - d,
                pos_max_m: p + d,
                vel_min_mps: v - d,
                vel_max_mps: v + d,
            };
            let params = SelectParams { region, ..base };
            let e = evaluate(&fuzzy, &rally(), &model, &robot, &params);
            if e.tables.stage1.get(k).is_none_or(|r| r.status.is_err()) {
                continue;
            }
            tried += 1;
            assert_eq!(e.tables.stage1_best, Some(k));
            let row = e.tables.stage1.get(k).expect("row");
            assert_eq!(row.region.criteria, [0.0; 6]);
            assert_eq!(row.distance, Some(0.0));
            let s = e.strike.expect("strike");
            let lo = c.list.get(k.saturating_sub(1)).map_or(0.0, |x| x.along_m);
            let hi = c.list.get(k + 1).map_or(cand.along_m, |x| x.along_m);
            assert!(s.along_m >= lo - 1e-9 && s.along_m <= hi + 1e-9);
            assert!(matches!(s.source, StrikeSource::Stage2(_)));
        }
        assert!(tried >= 3, "only {tried} reachable candidates");
    }

    #[test]
    fn unreachable_points_are_refused_with_a_reason() {
        let model = BallModel::<f64>::default();
        let params = SelectParams::<f64>::default();
        let strategy = Strategy::<f64>::fixed_height();
        let home = Robot::at_home(GantryLimits::default());
        let ok = evaluate(&strategy, &rally(), &model, &home, &params)
            .strike
            .expect("ok");
        let c = post_bounce_candidates(&rally(), 0.0, &model, &params.candidates).expect("path");
        // No time: the ball seen ~30 ms before the crossing, the paddle far away.
        let soon = c.list.get(1).expect("c1");
        assert!(soon.t_s < ok.t_s && soon.t_s > ok.t_s - 0.05);
        let far = Robot::at_rest([-0.8, 1.5, 0.4, 0.0, 0.0], GantryLimits::default());
        let late = evaluate_strike(
            &strategy,
            &soon.state,
            soon.t_s,
            &model,
            &far,
            &target(),
            &params,
        )
        .expect("evaluable");
        assert_eq!(
            late.strike.err(),
            Some(StrikeError::Infeasible(
                "the paddle cannot reach the strike point in time"
            ))
        );
        // Past: the ball seen after its crossing (the bounce is found behind it).
        let after = c.list.get(5).expect("c5");
        assert!(after.t_s > ok.t_s);
        let past = evaluate_strike(
            &strategy,
            &after.state,
            after.t_s,
            &model,
            &home,
            &target(),
            &params,
        )
        .expect("evaluable");
        assert_eq!(
            past.strike.err(),
            Some(StrikeError::Infeasible("the strike time has passed"))
        );
        // Outside the travel box: a plane above the robot's Z travel.
        let high = Strategy::FixedHeight { z_m: 0.45 };
        let lob = BallState::new(v3(0.1, 1.3, 0.35), v3(-0.2, -3.5, 2.5), v3(-20.0, 4.0, 8.0));
        let e = evaluate(&high, &lob, &model, &home, &params);
        assert_eq!(
            e.strike.err(),
            Some(StrikeError::Infeasible(
                "strike point outside the travel box"
            ))
        );
        // A plane the ball never rises to.
        let e = evaluate(
            &Strategy::FixedHeight { z_m: 0.6 },
            &lob,
            &model,
            &home,
            &params,
        );
        assert_eq!(
            e.strike.err(),
            Some(StrikeError::Infeasible(
                "the ball does not rise to the strike height"
            ))
        );
        // Joint limits: a yaw range too small for a lateral return.
        let mut limits = GantryLimits::<f64>::default();
        *limits.axis_mut(Axis::S) = AxisLimits::new(-0.001, 0.001, 12.0, 200.0);
        let stiff = Robot::at_home(limits);
        let lateral = LandingTarget::new(Vec2::new(0.5, 0.9), 5.0);
        let e = evaluate_strike(&strategy, &rally(), 0.0, &model, &stiff, &lateral, &params)
            .expect("evaluable");
        assert_eq!(
            e.strike.err(),
            Some(StrikeError::Infeasible("paddle yaw beyond the S travel"))
        );
        // The fuzzy strategy tries every stage-2 point, then the stage-1 candidates, and
        // reports why none will do.
        let fuzzy = evaluate_strike(
            &Strategy::default(),
            &rally(),
            0.0,
            &model,
            &stiff,
            &lateral,
            &params,
        )
        .expect("evaluable");
        assert_eq!(
            fuzzy.strike.err(),
            Some(StrikeError::Infeasible("paddle yaw beyond the S travel"))
        );
        assert!(!fuzzy.tables.stage2.is_empty());
        assert!(
            fuzzy
                .tables
                .stage2
                .as_slice()
                .iter()
                .all(|r| r.status.is_err())
        );
        assert!(
            fuzzy
                .tables
                .stage1
                .as_slice()
                .iter()
                .all(|r| r.status.is_err())
        );
    }

    #[test]
    fn the_stage2_reading_switch_changes_the_choice() {
        // A crafted case: the stage-2 decision on the direction terms only (k7 = 0), a
        // lateral return. The mirror reading takes the point whose return is closest to the
        // passive reflection, the literal reading the opposite end of the interval.
        let model = BallModel::<f64>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let params = SelectParams::<f64>::default();
        let lateral = LandingTarget::new(Vec2::new(-0.6, 1.1), 4.0);
        let mk = |reading| {
            Strategy::Fuzzy(FuzzyParams {
                k_stage2: [0.0, 1.0, 1.0],
                ..FuzzyParams::default().with_reading(reading)
            })
        };
        let run = |reading| {
            select_strike(
                &mk(reading),
                &rally(),
                0.0,
                &model,
                &robot,
                &lateral,
                &params,
            )
            .expect("strike")
        };
        let (m, l) = (run(EnergyReading::Mirror), run(EnergyReading::PaperLiteral));
        assert_eq!(m.tables.stage1_best, l.tables.stage1_best);
        assert_ne!(m.strike.source, l.strike.source, "{:?}", m.strike.source);
        // Each choice is the argmin of its own F2/F3.
        for c in [&m, &l] {
            let StrikeSource::Stage2(i) = c.strike.source else {
                panic!("not a stage-2 point");
            };
            let d = c.tables.stage2.get(i).and_then(|r| r.distance).expect("d");
            for r in c.tables.stage2.as_slice() {
                if let Some(x) = r.distance {
                    assert!(d <= x);
                }
            }
        }
    }

    #[test]
    fn post_bounce_state_gives_the_same_strike() {
        let model = BallModel::<f64>::default();
        // Axes fast enough that the time left never binds: the same candidates are
        // feasible from both states (but those already past).
        let robot = Robot::at_rest([0.0, 0.3, 0.3, 0.0, 0.0], wide());
        let params = SelectParams::<f64>::default().with_reach(ReachCheck::Bound);
        let strategy = Strategy::<f64>::default();
        let a = select_strike(&strategy, &rally(), 0.0, &model, &robot, &target(), &params)
            .expect("pre-bounce");
        // The same ball 20 ms after its touch on the robot's half.
        let c = post_bounce_candidates(&rally(), 0.0, &model, &params.candidates).expect("path");
        let after = c.list.get(0).expect("c0").point().advance(0.012, &model);
        let b = select_strike(
            &strategy,
            &after.state,
            after.t_s,
            &model,
            &robot,
            &target(),
            &params,
        )
        .expect("post-bounce");
        assert!((a.strike.t_s - b.strike.t_s).abs() < 1e-6);
        assert!((a.strike.ball.pos - b.strike.ball.pos).norm() < 1e-5);
        assert!((a.strike.time_left_s - b.strike.time_left_s - after.t_s).abs() < 1e-6);
        // Candidates before "now" are refused as past.
        assert_eq!(
            b.tables.stage1.get(0).map(|r| r.status),
            Some(Err(StrikeError::Infeasible("the strike time has passed")))
        );
    }

    #[test]
    fn invalid_inputs_are_typed() {
        let model = BallModel::<f64>::default();
        let robot = Robot::at_home(GantryLimits::default());
        let params = SelectParams::<f64>::default();
        let s = Strategy::<f64>::default();
        let run =
            |st: &Strategy<f64>,
             state: &BallState<f64>,
             t: &LandingTarget<f64>,
             p: &SelectParams<f64>,
             r: &Robot<f64>| { select_strike(st, state, 0.0, &model, r, t, p) };
        let bad_targets = [
            LandingTarget::new(Vec2::new(0.0, -0.5), 5.0),
            LandingTarget::new(Vec2::new(0.0, 2.0), 5.0),
            LandingTarget::new(Vec2::new(0.0, 0.9), 0.0),
            LandingTarget::new(Vec2::new(f64::NAN, 0.9), 5.0),
        ];
        for t in &bad_targets {
            assert!(matches!(
                run(&s, &rally(), t, &params, &robot),
                Err(StrikeError::InvalidInput(_))
            ));
        }
        let bad_strategies = [
            Strategy::FixedHeight { z_m: 0.01 },
            Strategy::FixedHeight { z_m: f64::NAN },
            Strategy::VirtualPlane { y_m: f64::INFINITY },
            Strategy::Fuzzy(FuzzyParams::default().with_stage2_points(0)),
            Strategy::Fuzzy(FuzzyParams {
                k_stage1: [0.0; 6],
                ..FuzzyParams::default()
            }),
            Strategy::Fuzzy(FuzzyParams {
                k_stage2: [1.0, -1.0, 1.0],
                ..FuzzyParams::default()
            }),
        ];
        for st in &bad_strategies {
            assert!(
                matches!(
                    run(st, &rally(), &target(), &params, &robot),
                    Err(StrikeError::InvalidInput(_))
                ),
                "{st:?}"
            );
        }
        let mut nan = rally::<f64>();
        nan.spin.z = f64::NAN;
        assert!(matches!(
            run(&s, &nan, &target(), &params, &robot),
            Err(StrikeError::InvalidInput(_))
        ));
        let mut off = Robot::at_home(GantryLimits::default());
        off.current[0].pos = 2.0;
        assert!(matches!(
            run(&s, &rally(), &target(), &params, &off),
            Err(StrikeError::InvalidInput(_))
        ));
        let bad_racket = params.with_racket(RacketParams::new(1.5));
        assert!(matches!(
            run(&s, &rally(), &target(), &bad_racket, &robot),
            Err(StrikeError::InvalidInput(_))
        ));
    }

    /// xorshift64*.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    fn finite_strike<T: Real>(s: &Strike<T>) -> bool {
        let f3 = crate::math::finite3::<T>;
        f3(&s.ball.pos)
            && f3(&s.ball.vel)
            && f3(&s.outgoing_velocity)
            && f3(&s.paddle.normal)
            && f3(&s.paddle.velocity)
            && [
                s.t_s,
                s.time_left_s,
                s.along_m,
                s.flight_time_s,
                s.min_time_s,
            ]
            .iter()
            .chain(s.region.criteria.iter())
            .all(|x| x.is_finite())
            && s.paddle.yaw_rad.is_finite()
            && s.paddle.pitch_rad.is_finite()
    }

    fn no_nan_on_random_inputs<T: Real>(n: usize) {
        let model = BallModel::<T>::default();
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let params = SelectParams::<T>::default();
        let (mut ok, mut refused) = (0, 0);
        for i in 0..n {
            // Three in four are returns from the opponent's half, the rest anything.
            let state = if i % 4 != 0 {
                BallState::new(
                    v3(
                        rng.range(-0.5, 0.5),
                        rng.range(0.9, 1.4),
                        rng.range(0.2, 0.4),
                    ),
                    v3(
                        rng.range(-0.6, 0.6),
                        rng.range(-6.0, -3.5),
                        rng.range(0.5, 2.5),
                    ),
                    v3(
                        rng.range(-60.0, 60.0),
                        rng.range(-60.0, 60.0),
                        rng.range(-60.0, 60.0),
                    ),
                )
            } else {
                BallState::new(
                    v3(
                        rng.range(-0.8, 0.8),
                        rng.range(-1.5, 1.6),
                        rng.range(0.0, 0.8),
                    ),
                    v3(
                        rng.range(-2.0, 2.0),
                        rng.range(-12.0, 3.0),
                        rng.range(-4.0, 4.0),
                    ),
                    v3(
                        rng.range(-300.0, 300.0),
                        rng.range(-300.0, 300.0),
                        rng.range(-300.0, 300.0),
                    ),
                )
            };
            let pose = [
                rng.range(-0.8, 0.8),
                rng.range(0.0, 1.5),
                rng.range(0.2, 0.4),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            let robot = Robot::at_rest(pose.map(lit), GantryLimits::default());
            let target = LandingTarget::new(
                Vec2::new(lit(rng.range(-0.7, 0.7)), lit(rng.range(0.05, 1.35))),
                lit(rng.range(0.5, 12.0)),
            );
            let strategy = match i % 3 {
                0 => Strategy::FixedHeight {
                    z_m: lit(rng.range(0.05, 0.6)),
                },
                1 => Strategy::VirtualPlane {
                    y_m: lit(rng.range(-0.5, 1.6)),
                },
                _ => Strategy::Fuzzy(FuzzyParams::default().with_reading(if rng.next() < 0.5 {
                    EnergyReading::Mirror
                } else {
                    EnergyReading::PaperLiteral
                })),
            };
            let t_now = lit(rng.range(-1.0, 1.0));
            match evaluate_strike(&strategy, &state, t_now, &model, &robot, &target, &params) {
                Ok(e) => {
                    for r in e.tables.stage1.as_slice() {
                        assert!(r.region.criteria.iter().all(|x| x.is_finite()));
                        assert!(r.distance.is_none_or(|d| d.is_finite()));
                        assert!(crate::math::finite3(&r.candidate.state.pos));
                    }
                    for r in e.tables.stage2.as_slice() {
                        assert!(r.energy.is_none_or(|f| f.iter().all(|x| x.is_finite())));
                        assert!(r.distance.is_none_or(|d| d.is_finite()));
                    }
                    match e.strike {
                        Ok(s) => {
                            assert!(finite_strike(&s), "{s:?}");
                            ok += 1;
                        }
                        Err(StrikeError::InvalidInput(why)) => panic!("invalid: {why}"),
                        Err(_) => refused += 1,
                    }
                }
                Err(StrikeError::InvalidInput(why)) => panic!("invalid: {why}"),
                Err(_) => refused += 1,
            }
        }
        // Random robots, targets and balls: most are refused; enough are struck to check.
        assert!(ok >= n / 40, "only {ok} strikes, {refused} refused");
    }

    #[test]
    fn no_nan_on_random_inputs_f64() {
        no_nan_on_random_inputs::<f64>(600);
    }

    #[test]
    fn no_nan_on_random_inputs_f32() {
        no_nan_on_random_inputs::<f32>(300);
    }
}

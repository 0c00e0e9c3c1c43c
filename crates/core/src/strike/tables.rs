//! The per-candidate tables of a selection (stage 1 and stage 2), for plots and
//! comparisons, in fixed capacity.

use super::candidates::{Candidate, MAX_CANDIDATES};
use super::error::StrikeError;
use super::margin::MarginScore;
use super::racket::PaddleState;
use super::region::RegionScore;
use super::request::OutgoingMethod;
use crate::ball::BallState;
use crate::math::{Real, Vec3};
use crate::predict::{PathEnd, RobotBounce};
use crate::robot::AXES;

/// Capacity of the stage-2 universe U2.
pub const MAX_STAGE2: usize = MAX_CANDIDATES;

/// A stage-1 candidate with its criteria, for plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateRow<T: Real> {
    /// The candidate.
    pub candidate: Candidate<T>,
    /// d_1 … d_6 and the distances.
    pub region: RegionScore<T>,
    /// d_j of eq 6 among the feasible candidates (fuzzy only).
    pub distance: Option<T>,
    /// The robustness margin, when the point was fully checked (margin strategy only).
    pub margin: Option<MarginScore<T>>,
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
            margin: None,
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
    /// The margin terms (the margin strategy's stage 2, when the full check passed).
    pub margin: Option<MarginScore<T>>,
    /// `Ok` or why the point was refused.
    pub status: Result<(), StrikeError>,
}

impl<T: Real> Default for Stage2Row<T> {
    fn default() -> Self {
        Self {
            candidate: Candidate::default(),
            energy: None,
            distance: None,
            margin: None,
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

    pub(crate) fn as_mut_slice(&mut self) -> &mut [R] {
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

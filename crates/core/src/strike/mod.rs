//! Strike: what the paddle must do to return the ball (Su et al., `seed-notes.md`).
//!
//! - [`fuzzy`]: the generic multi-objective fuzzy decision (Su, eqs 1-7);
//! - [`outgoing`]: the desired outgoing velocity for a hit point, a landing target and a
//!   landing speed — the paper's quadratic model (Su, eqs 11-16, Levenberg–Marquardt) and an
//!   exact solver shooting through the real flight with a net check;
//! - [`racket`]: the paddle impact map (mirror law with restitution and a grip term), its
//!   inverse and the wrist angles S, P;
//! - [`candidates`]: the predicted post-bounce path as candidate strike points (Su, 4.2, 6.2);
//! - [`strategy`]: the strike-point strategies (fixed height, virtual plane, Su's two-stage
//!   fuzzy decision, eqs 8-10, 17-21) behind one entry point [`select_strike`];
//! - [`error`]: the error type [`StrikeError`].
//!
//! Everything is `no_std`, allocation-free, bounded and generic over [`crate::math::Real`].
//! See `docs/strike.md` for the methods, our readings and the measured numbers.

pub mod candidates;
pub mod error;
pub mod feasibility;
pub mod fuzzy;
pub mod margin;
pub mod outgoing;
pub mod racket;
pub mod region;
pub mod request;
pub mod strategy;
pub mod su_select;
pub mod tables;

pub use candidates::{
    Candidate, CandidateList, CandidateOptions, Candidates, MAX_CANDIDATES, post_bounce_candidates,
};
// The path's bounce and ends come from `predict`; re-exported where the strike options
// name them.
pub use crate::predict::{BounceFound, BounceSearch, PathEnd, RobotBounce};
pub use error::StrikeError;
pub use feasibility::{
    BoundOnly, Reach, check_paddle_limits, check_strike_point, min_time_from_state,
};
pub use fuzzy::{fuzzy_decide, fuzzy_decide_fixed};
pub use margin::{MarginParams, MarginScore};
pub use outgoing::{
    ExactOptions, ExactShot, FlightOptions, Landing, NetSpec, PaperOptions, PaperShot, ShotPhysics,
    ShotRequest, SolveStatus, fly_to_landing, outgoing_velocity_exact, outgoing_velocity_paper,
};
pub use racket::{
    MPI_RACKET_RESTITUTION, PaddleLimits, PaddleMotion, PaddleState, RacketParams, SPIN_ITERATIONS,
    hit_with_spin, racket_for, racket_for_spin, racket_hit,
};
pub use region::{
    EnergyReading, OptimalRegion, RegionPenalty, RegionScore, TABLE_LENGTH_M, energy_criteria,
    region_penalty,
};
pub use request::{LandingTarget, OutgoingMethod, ReachCheck, Robot, SelectParams};
pub use strategy::{
    DEFAULT_STRIKE_HEIGHT_M, Strategy, StrategyKind, StrikeChoice, StrikeEvaluation, choose_strike,
    evaluate_strike, select_strike,
};
pub use su_select::{FuzzyParams, stage2_weights};
pub use tables::{
    CandidateRow, CandidateTable, MAX_STAGE2, Rows, Stage2Row, Stage2Table, Strike, StrikeSource,
    StrikeTables,
};

//! Strike: what the paddle must do to return the ball (Su et al., `seed-notes.md`).
//!
//! - [`fuzzy`]: the generic multi-objective fuzzy decision (Su, eqs 1-7);
//! - [`outgoing`]: the desired outgoing velocity for a hit point, a landing target and a
//!   landing speed — the paper's quadratic model (Su, eqs 11-16, Levenberg–Marquardt) and an
//!   exact solver shooting through the real flight with a net check;
//! - [`racket`]: the paddle impact map (mirror law with restitution and a grip term), its
//!   inverse and the wrist angles S, P;
//! - [`error`]: the error type [`StrikeError`].
//!
//! Everything is `no_std`, allocation-free, bounded and generic over [`crate::math::Real`].
//! See `docs/strike.md` for the methods, our readings and the measured numbers.

pub mod error;
pub mod fuzzy;
pub mod outgoing;
pub mod racket;

pub use error::StrikeError;
pub use fuzzy::{fuzzy_decide, fuzzy_decide_fixed};
pub use outgoing::{
    ExactOptions, ExactShot, FlightOptions, Landing, NetSpec, PaperOptions, PaperShot, ShotPhysics,
    ShotRequest, SolveStatus, fly_to_landing, outgoing_velocity_exact, outgoing_velocity_paper,
};
pub use racket::{
    MPI_RACKET_RESTITUTION, PaddleLimits, PaddleMotion, PaddleState, RacketParams, racket_for,
    racket_hit,
};

//! Options shared by the prediction queries.

use super::error::PredictError;
use crate::ball::{BallModel, BallState, Rollout, RolloutOptions};
use crate::math::{Real, lit};

/// Largest [`PredictOptions::max_refine_iterations`].
pub const MAX_REFINE_ITERATIONS: u32 = 1000;

/// Step, horizon and refinement of a prediction. `Default`: 1 ms steps, at most 3000
/// steps (a 3 s horizon), crossings refined to 1 µs in at most 40 iterations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictOptions<T: Real> {
    /// The rollout: integration step and step cap (the horizon is `dt_s · max_steps`).
    pub rollout: RolloutOptions<T>,
    /// Table contact left at the start, s (an estimate taken while the ball still slides
    /// on the top after a bounce: `Estimate::contact_left_s`); `0` for a ball in flight.
    pub contact_left_s: T,
    /// Crossing times are refined until the bracket is shorter than this, s.
    pub time_tol_s: T,
    /// Cap on the refinement iterations of one crossing.
    pub max_refine_iterations: u32,
}

impl<T: Real> Default for PredictOptions<T> {
    fn default() -> Self {
        Self {
            rollout: RolloutOptions::default().with_max_steps(3000),
            contact_left_s: T::zero(),
            time_tol_s: lit(1e-6),
            max_refine_iterations: 40,
        }
    }
}

impl<T: Real> PredictOptions<T> {
    /// Sets the integration step, s.
    #[must_use]
    pub fn with_dt_s(mut self, dt_s: T) -> Self {
        self.rollout.dt_s = dt_s;
        self
    }

    /// Sets the step cap.
    #[must_use]
    pub fn with_max_steps(mut self, n: u32) -> Self {
        self.rollout.max_steps = n;
        self
    }

    /// Sets the table contact left at the start, s.
    #[must_use]
    pub fn with_contact_left_s(mut self, s: T) -> Self {
        self.contact_left_s = s;
        self
    }

    /// Sets the crossing-time tolerance, s.
    #[must_use]
    pub fn with_time_tol_s(mut self, s: T) -> Self {
        self.time_tol_s = s;
        self
    }

    /// Sets the refinement iteration cap.
    #[must_use]
    pub fn with_max_refine_iterations(mut self, n: u32) -> Self {
        self.max_refine_iterations = n;
        self
    }

    /// Refuses a bad rollout step, a contact time outside `[0, dwell]`, a non-positive
    /// tolerance, more than [`MAX_REFINE_ITERATIONS`] refinement iterations.
    pub fn validate(&self, model: &BallModel<T>) -> Result<(), PredictError> {
        self.rollout.validate()?;
        if !self.contact_left_s.is_finite() {
            return Err(PredictError::NonFinite("contact_left_s"));
        }
        if self.contact_left_s < T::zero() || self.contact_left_s > model.bounce.dwell_s {
            return Err(PredictError::InvalidInput("contact_left_s (0..=dwell_s)"));
        }
        if !self.time_tol_s.is_finite() {
            return Err(PredictError::NonFinite("time_tol_s"));
        }
        if self.time_tol_s <= T::zero() {
            return Err(PredictError::InvalidInput("time_tol_s (> 0)"));
        }
        if self.max_refine_iterations > MAX_REFINE_ITERATIONS {
            return Err(PredictError::InvalidInput(
                "max_refine_iterations (at most 1000)",
            ));
        }
        Ok(())
    }
}

/// A validated rollout for a query: every input checked once here.
pub(crate) fn start<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    opts: &PredictOptions<T>,
) -> Result<Rollout<T>, PredictError> {
    if !t_s.is_finite() {
        return Err(PredictError::NonFinite("t_s"));
    }
    state.validate()?;
    model.validate()?;
    opts.validate(model)?;
    Ok(Rollout::new_unchecked(*state, t_s, model, opts.rollout)
        .with_dwell_left_s(opts.contact_left_s))
}

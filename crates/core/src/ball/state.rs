//! The ball's state.

use super::error::ModelError;
use crate::math::{Real, Vec3, finite3};

/// Position (m), velocity (m/s) and angular velocity (rad/s) of the ball, table frame T.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BallState<T: Real> {
    /// Centre of the ball, m.
    pub pos: Vec3<T>,
    /// Velocity of the centre, m/s.
    pub vel: Vec3<T>,
    /// Angular velocity, rad/s.
    pub spin: Vec3<T>,
}

impl<T: Real> BallState<T> {
    /// A state from its three vectors.
    pub fn new(pos: Vec3<T>, vel: Vec3<T>, spin: Vec3<T>) -> Self {
        Self { pos, vel, spin }
    }

    /// Refuses NaN and infinite components.
    pub fn validate(&self) -> Result<(), ModelError> {
        if !finite3(&self.pos) {
            return Err(ModelError::NonFinite("ball position"));
        }
        if !finite3(&self.vel) {
            return Err(ModelError::NonFinite("ball velocity"));
        }
        if !finite3(&self.spin) {
            return Err(ModelError::NonFinite("ball spin"));
        }
        Ok(())
    }
}

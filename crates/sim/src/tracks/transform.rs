//! Rigid frame changes of recorded tracks: `p' = R p + offset`.

use nalgebra::{Matrix3, Rotation3, Unit};
use pingpong_core::math::Vec3;

use super::{Track, TrackError};

/// A rigid transform `p' = R p + offset` (R a proper rotation). Spins are rotated only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    rotation: Matrix3<f64>,
    offset: Vec3<f64>,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::identity()
    }
}

/// Tolerance on `RᵀR = I` and `det R = 1` for a rotation given as a matrix.
pub const ROTATION_TOL: f64 = 1e-6;

impl RigidTransform {
    /// No change.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            offset: Vec3::zeros(),
        }
    }

    /// `p' = R p + offset`.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] (track "transform") when `R` is not a proper rotation within
    /// [`ROTATION_TOL`] or a value is not finite.
    pub fn new(rotation: Matrix3<f64>, offset: Vec3<f64>) -> Result<Self, TrackError> {
        let bad = |reason: &str| TrackError::Invalid {
            track: "transform".into(),
            frame: None,
            reason: reason.into(),
        };
        if !rotation.iter().chain(offset.iter()).all(|v| v.is_finite()) {
            return Err(bad("non-finite rotation or offset"));
        }
        let orth = (rotation.transpose() * rotation - Matrix3::identity())
            .abs()
            .max();
        if orth > ROTATION_TOL || (rotation.determinant() - 1.0).abs() > ROTATION_TOL {
            return Err(bad(
                "the rotation matrix is not orthonormal with determinant +1",
            ));
        }
        Ok(Self { rotation, offset })
    }

    /// A shift only.
    pub fn from_offset(offset: Vec3<f64>) -> Self {
        Self {
            rotation: Matrix3::identity(),
            offset,
        }
    }

    /// A rotation by `angle_rad` about the unit `axis` through the origin, then `offset`.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for a zero or non-finite axis or angle.
    pub fn from_axis_angle(
        axis: Vec3<f64>,
        angle_rad: f64,
        offset: Vec3<f64>,
    ) -> Result<Self, TrackError> {
        if !(angle_rad.is_finite() && axis.iter().all(|v| v.is_finite())) || axis.norm() < 1e-12 {
            return Err(TrackError::Invalid {
                track: "transform".into(),
                frame: None,
                reason: "the rotation axis must be finite and non-zero, the angle finite".into(),
            });
        }
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle_rad);
        Self::new(*r.matrix(), offset)
    }

    /// The 180° turn about z: `(x, y, z) → (−x, −y, z)`.
    pub fn turn_z_180() -> Self {
        Self {
            rotation: Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0),
            offset: Vec3::zeros(),
        }
    }

    /// The rotation matrix R.
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }
    /// The offset.
    pub fn offset(&self) -> &Vec3<f64> {
        &self.offset
    }

    /// `R p + offset`.
    pub fn apply(&self, p: &Vec3<f64>) -> Vec3<f64> {
        self.rotation * p + self.offset
    }
    /// `R v` (velocities, spins).
    pub fn rotate(&self, v: &Vec3<f64>) -> Vec3<f64> {
        self.rotation * v
    }

    /// `self` first, then `next`.
    pub fn then(&self, next: &RigidTransform) -> RigidTransform {
        RigidTransform {
            rotation: next.rotation * self.rotation,
            offset: next.rotation * self.offset + next.offset,
        }
    }
}

/// When to turn a flight by 180° about z so that it travels toward the robot (−y).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Turn {
    /// Never.
    #[default]
    Never,
    /// Every flight.
    Always,
    /// Each flight that travels toward +y (its last frame has a larger y than its first).
    Auto,
}

impl Turn {
    /// `true` when `track` is to be turned.
    pub fn applies_to(&self, track: &Track) -> bool {
        match self {
            Turn::Never => false,
            Turn::Always => true,
            Turn::Auto => match (track.pos_m().first(), track.pos_m().last()) {
                (Some(a), Some(b)) => b.y > a.y,
                _ => false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composes_and_validates() {
        let p = Vec3::new(0.3, -1.0, 0.2);
        let turn = RigidTransform::turn_z_180();
        assert_eq!(turn.apply(&p), Vec3::new(-0.3, 1.0, 0.2));
        let r = RigidTransform::from_axis_angle(Vec3::z(), std::f64::consts::PI, Vec3::zeros())
            .unwrap();
        assert!((r.apply(&p) - turn.apply(&p)).norm() < 1e-12);
        let shift = RigidTransform::from_offset(Vec3::new(0.0, 0.0, -0.05));
        let both = turn.then(&shift);
        assert!((both.apply(&p) - shift.apply(&turn.apply(&p))).norm() < 1e-15);
        assert_eq!(both.rotate(&Vec3::x()), -Vec3::x());
        let scaled = Matrix3::identity() * 1.01;
        assert!(RigidTransform::new(scaled, Vec3::zeros()).is_err());
        let mirror = Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(RigidTransform::new(mirror, Vec3::zeros()).is_err());
        assert!(RigidTransform::from_axis_angle(Vec3::zeros(), 1.0, Vec3::zeros()).is_err());
        assert!(RigidTransform::new(Matrix3::identity(), Vec3::new(f64::NAN, 0.0, 0.0)).is_err());
    }

    #[test]
    fn auto_turn_follows_the_direction() {
        let a = Vec3::new(0.0, -1.0, 0.3);
        let b = Vec3::new(0.0, 1.0, 0.3);
        let toward_plus = Track::new("p", vec![0.0, 0.1], vec![a, b], None).unwrap();
        let toward_minus = Track::new("m", vec![0.0, 0.1], vec![b, a], None).unwrap();
        assert!(Turn::Auto.applies_to(&toward_plus));
        assert!(!Turn::Auto.applies_to(&toward_minus));
        assert!(Turn::Always.applies_to(&toward_minus));
        assert!(!Turn::Never.applies_to(&toward_plus));
    }
}

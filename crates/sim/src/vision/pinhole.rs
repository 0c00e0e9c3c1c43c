//! A pinhole camera: projection of frame-T points to pixels, its Jacobian, and the ray of a
//! pixel (Hartley & Zisserman, *Multiple View Geometry*, 2nd ed., §6.1).
//!
//! Camera frame: origin at the optical centre `c`, z along the optical axis (toward the
//! configured look-at point), x to the right in the image (horizontal: no roll), y down.
//! With `p_c = R (p − c)`, the pixel is `u = f x_c / z_c + w/2`, `v = f y_c / z_c + h/2`
//! (square pixels, principal point at the image's centre, no distortion).

use nalgebra::{Matrix2x3, Matrix3, Vector2};
use pingpong_core::math::Vec3;

use crate::config::CameraConfig;

/// Points closer than this in front of the camera are not imaged, m.
const NEAR_M: f64 = 0.05;

/// A calibrated pinhole camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Pinhole {
    centre: Vec3<f64>,
    /// Rows: the camera's x (right), y (down) and z (forward) axes in frame T.
    rot: Matrix3<f64>,
    focal_px: f64,
    size_px: Vector2<f64>,
}

impl Pinhole {
    /// The camera of a validated configuration (the optical axis is not vertical).
    pub fn new(cfg: &CameraConfig) -> Self {
        let centre = Vec3::from(cfg.position_m);
        let forward = (Vec3::from(cfg.look_at_m) - centre).normalize();
        let right = forward.cross(&Vec3::z()).normalize();
        let down = forward.cross(&right);
        Self {
            centre,
            rot: Matrix3::from_rows(&[right.transpose(), down.transpose(), forward.transpose()]),
            focal_px: cfg.focal_px,
            size_px: Vector2::new(
                f64::from(cfg.resolution_px[0]),
                f64::from(cfg.resolution_px[1]),
            ),
        }
    }

    /// The optical centre, frame T, m.
    pub fn centre(&self) -> Vec3<f64> {
        self.centre
    }

    /// The point in the camera frame, m.
    pub fn to_camera(&self, p: &Vec3<f64>) -> Vec3<f64> {
        self.rot * (p - self.centre)
    }

    /// The pixel of a point of frame T; `None` behind (or within 5 cm of) the camera.
    pub fn project(&self, p: &Vec3<f64>) -> Option<Vector2<f64>> {
        let q = self.to_camera(p);
        (q.z > NEAR_M).then(|| {
            Vector2::new(
                self.focal_px * q.x / q.z + self.size_px.x / 2.0,
                self.focal_px * q.y / q.z + self.size_px.y / 2.0,
            )
        })
    }

    /// `true` when the pixel is on the image.
    pub fn in_image(&self, uv: &Vector2<f64>) -> bool {
        (0.0..=self.size_px.x).contains(&uv.x) && (0.0..=self.size_px.y).contains(&uv.y)
    }

    /// `∂(u, v)/∂p` at a point in front of the camera, px/m.
    pub fn jacobian(&self, p: &Vec3<f64>) -> Matrix2x3<f64> {
        let q = self.to_camera(p);
        let s = self.focal_px / q.z;
        // d(x/z)/dq = (1/z, 0, −x/z²), then the chain rule through q = R (p − c).
        let dq = Matrix2x3::new(s, 0.0, -s * q.x / q.z, 0.0, s, -s * q.y / q.z);
        dq * self.rot
    }

    /// The unit direction, frame T, of the ray through a pixel.
    pub fn ray(&self, uv: &Vector2<f64>) -> Vec3<f64> {
        let d = Vec3::new(
            (uv.x - self.size_px.x / 2.0) / self.focal_px,
            (uv.y - self.size_px.y / 2.0) / self.focal_px,
            1.0,
        );
        (self.rot.transpose() * d).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Pinhole {
        Pinhole::new(&CameraConfig {
            position_m: [0.9, -2.57, 2.2],
            look_at_m: [0.0, -0.3, 0.2],
            ..CameraConfig::default()
        })
    }

    #[test]
    fn the_look_at_point_is_the_image_centre_and_rays_invert_projections() {
        let c = cam();
        let uv = c.project(&Vec3::new(0.0, -0.3, 0.2)).expect("in front");
        assert!((uv - Vector2::new(640.0, 512.0)).norm() < 1e-9, "{uv}");
        let p = Vec3::new(0.3, 0.5, 0.4);
        let uv = c.project(&p).expect("in front");
        let d = c.ray(&uv);
        let back = (p - c.centre()).normalize();
        assert!((d - back).norm() < 1e-12);
        // No roll: a horizontal offset across the optical axis moves u only.
        let q = Vec3::new(0.0, -0.3, 0.2);
        let right = c.rot.row(0).transpose();
        let a = c.project(&(q + right * 0.1)).expect("in front");
        assert!(a.x > 640.0 && (a.y - 512.0).abs() < 1e-9, "{a}");
        assert!(right.z.abs() < 1e-12);
        // Behind the camera: not imaged.
        assert_eq!(c.project(&Vec3::new(0.9, -4.0, 3.0)), None);
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        let c = cam();
        let p = Vec3::new(-0.2, 0.1, 0.3);
        let j = c.jacobian(&p);
        let h = 1e-6;
        for k in 0..3 {
            let mut dp = Vec3::zeros();
            dp[k] = h;
            let num =
                (c.project(&(p + dp)).expect("") - c.project(&(p - dp)).expect("")) / (2.0 * h);
            for r in 0..2 {
                assert!(
                    (j[(r, k)] - num[r]).abs() < 1e-4 * (1.0 + num[r].abs()),
                    "{j} {num}"
                );
            }
        }
    }
}

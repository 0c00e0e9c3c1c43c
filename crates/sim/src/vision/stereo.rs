//! The stereo rig: two or more pinhole cameras whose pixel measurements of the ball's
//! centroid are triangulated into a frame-T position with its first-order covariance.
//!
//! # Triangulation
//! 1. **Midpoint** (the N-view generalisation of the midpoint method, Hartley & Zisserman
//!    §12.3): the point nearest, in the least-squares sense, to every camera's ray
//!    `c_i + s d_i` through its measured pixel: `Σ (I − d_i d_iᵀ) X = Σ (I − d_i d_iᵀ) c_i`.
//! 2. **One Gauss–Newton step** on the reprojection error weighted by `1/σ_i²`
//!    (`H = Σ J_iᵀ J_i / σ_i²`, `X ← X + H⁻¹ Σ J_iᵀ (m_i − π_i(X)) / σ_i²`, `J_i = ∂π_i/∂X`):
//!    the midpoint minimises distances in space, this step moves it to the (weighted)
//!    maximum-likelihood point; one step from the midpoint is within a small fraction of σ
//!    of convergence at these distances.
//! 3. **Covariance** (first-order propagation of the pixel noise through the estimate,
//!    H&Z §5.2.3): `Σ_X = H⁻¹`, with `H` evaluated at the refined point.
//!
//! The error is therefore anisotropic: small across the lines of sight (σ_px · distance /
//! f), large along them (≈ distance² σ_px / (f · baseline)), and it grows with the
//! distance from the cameras (`docs/simulator.md`, "The camera").
//!
//! # A frame ([`StereoCamera::measure`])
//! Camera `i` exposes from `t + o_i − e_i/2` to `t + o_i + e_i/2` (`t` the frame's
//! exposure instant, `o_i` its clock offset, `e_i` its exposure time). The measured
//! centroid is the mean of the ball centre's image over the exposure — taken as the mean
//! of the projections at the midpoints of five equal slices of it (one projection for a
//! zero exposure) — plus Gaussian noise of σ_px on each coordinate. A camera does not see
//! the ball when the ball is not in play during its whole exposure, when the centroid is
//! off its image or the ball is behind it, or when its line of sight to the ball's centre
//! at mid-exposure is blocked ([`super::occlusion`]). With fewer than two cameras seeing
//! it the frame is lost; otherwise the views are triangulated. A moving ball and offset
//! clocks make the views disagree: that error is part of the measurement, as on a rig.
//! The frame's truth is the ball's centre at `t`.

use nalgebra::{Matrix3, Vector2};
use pingpong_core::math::Vec3;

use super::Measured;
use super::pinhole::Pinhole;
use crate::config::{StereoConfig, VisionConfig};
use crate::rng::Rng;

/// Slices of an exposure averaged for the centroid.
const EXPOSURE_SAMPLES: usize = 5;
/// Cameras of a rig at most (`StereoConfig` validates it).
const MAX_CAMERAS: usize = 8;

/// Weights use at least this σ, px (a noiseless camera would have an infinite weight).
const MIN_SIGMA_PX: f64 = 1e-3;

/// One camera's measurement: its index in the rig and the measured centroid, px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The camera's index in [`StereoConfig::cameras`].
    pub camera: usize,
    /// The measured centroid, px.
    pub uv: Vector2<f64>,
}

/// The rig of a validated [`StereoConfig`].
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    cameras: Vec<Pinhole>,
    sigma_px: Vec<f64>,
}

impl Rig {
    /// The rig's cameras.
    pub fn new(cfg: &StereoConfig) -> Self {
        Self {
            cameras: cfg.cameras.iter().map(Pinhole::new).collect(),
            sigma_px: cfg.cameras.iter().map(|c| c.pixel_noise_px).collect(),
        }
    }

    /// The cameras, in configuration order.
    pub fn cameras(&self) -> &[Pinhole] {
        &self.cameras
    }

    fn weight(&self, camera: usize) -> f64 {
        let s = self.sigma_px.get(camera).copied().unwrap_or(1.0);
        1.0 / s.max(MIN_SIGMA_PX).powi(2)
    }

    /// `Σ J_iᵀ J_i / σ_i²` of the given cameras at `p` (`None` when `p` is not in front
    /// of all of them).
    fn information(
        &self,
        p: &Vec3<f64>,
        cams: impl Iterator<Item = usize>,
    ) -> Option<Matrix3<f64>> {
        let mut h = Matrix3::zeros();
        for i in cams {
            let c = self.cameras.get(i)?;
            c.project(p)?;
            let j = c.jacobian(p);
            h += j.transpose() * j * self.weight(i);
        }
        Some(h)
    }

    /// The triangulated point and its covariance, frame T (module docs); `None` with fewer
    /// than two views or a degenerate geometry.
    pub fn triangulate(&self, views: &[View]) -> Option<(Vec3<f64>, Matrix3<f64>)> {
        if views.len() < 2 {
            return None;
        }
        // 1. The midpoint of the rays.
        let (mut a, mut b) = (Matrix3::zeros(), Vec3::zeros());
        for v in views {
            let c = self.cameras.get(v.camera)?;
            let d = c.ray(&v.uv);
            let m = Matrix3::identity() - d * d.transpose();
            a += m;
            b += m * c.centre();
        }
        let x0 = a.try_inverse()? * b;
        // 2. One Gauss–Newton step on the weighted reprojection error.
        let (mut h, mut g) = (Matrix3::zeros(), Vec3::zeros());
        for v in views {
            let c = self.cameras.get(v.camera)?;
            let r = v.uv - c.project(&x0)?;
            let j = c.jacobian(&x0);
            let w = self.weight(v.camera);
            h += j.transpose() * j * w;
            g += j.transpose() * r * w;
        }
        let x = x0 + h.try_inverse()? * g;
        // 3. The covariance at the refined point.
        let cov = self
            .information(&x, views.iter().map(|v| v.camera))?
            .try_inverse()?;
        let cov = (cov + cov.transpose()) * 0.5;
        (x.iter().all(|c| c.is_finite()) && cov.iter().all(|c| c.is_finite())).then_some((x, cov))
    }

    /// The first-order covariance of a point triangulated from every camera, frame T
    /// (`None` behind a camera or degenerate): the error model without measuring.
    pub fn covariance_at(&self, p: &Vec3<f64>) -> Option<Matrix3<f64>> {
        let cov = self.information(p, 0..self.cameras.len())?.try_inverse()?;
        Some((cov + cov.transpose()) * 0.5)
    }
}

/// The stereo camera model: the rig, its cameras' timing, and whether frames carry the
/// covariance.
#[derive(Clone, Debug, PartialEq)]
pub struct StereoCamera {
    rig: Rig,
    /// Per camera: clock offset and exposure time, s.
    timing: Vec<(f64, f64)>,
    provides_covariance: bool,
}

impl StereoCamera {
    /// The model of a validated configuration.
    pub fn new(cfg: &VisionConfig) -> Self {
        Self {
            rig: Rig::new(&cfg.stereo),
            timing: cfg
                .stereo
                .cameras
                .iter()
                .map(|c| (c.clock_offset_us * 1e-6, c.exposure_us * 1e-6))
                .collect(),
            provides_covariance: cfg.provides_covariance,
        }
    }

    /// The rig.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// How long after a frame's exposure instant its last camera stops exposing, µs (≥ 0):
    /// the frame is measured once the world has simulated that far.
    pub fn lookahead_us(&self) -> f64 {
        self.timing
            .iter()
            .map(|&(o, e)| (o + e / 2.0) * 1e6)
            .fold(0.0, f64::max)
    }

    /// One frame exposed at `t_s` (module docs): two noise draws per camera (always, in
    /// camera order), then the measurement; `outlier` replaces the triangulated position by
    /// the truth plus this offset (a wrong blob; its covariance is the rig's there).
    pub fn measure(
        &self,
        rng: &mut Rng,
        t_s: f64,
        outlier: Option<Vec3<f64>>,
        ball_at: &impl Fn(f64) -> Option<Vec3<f64>>,
        clear: &impl Fn(&Vec3<f64>, &Vec3<f64>) -> bool,
    ) -> Measured {
        let mut noise = [Vector2::zeros(); MAX_CAMERAS];
        for (slot, &s) in noise.iter_mut().zip(&self.rig.sigma_px) {
            *slot = Vector2::new(rng.gauss(s), rng.gauss(s));
        }
        let Some(p) = ball_at(t_s) else {
            return Measured::NoBall;
        };
        let mut views = [View {
            camera: 0,
            uv: Vector2::zeros(),
        }; MAX_CAMERAS];
        let mut n = 0;
        let mut occluded = false;
        for (i, (cam, &(offset, exposure))) in self.rig.cameras.iter().zip(&self.timing).enumerate()
        {
            let Some(uv) = centroid(cam, t_s + offset, exposure, ball_at) else {
                continue;
            };
            if !cam.in_image(&uv) {
                continue;
            }
            let Some(mid) = ball_at(t_s + offset) else {
                continue;
            };
            if !clear(&cam.centre(), &mid) {
                occluded = true;
                continue;
            }
            if let (Some(v), Some(e)) = (views.get_mut(n), noise.get(i)) {
                *v = View {
                    camera: i,
                    uv: uv + e,
                };
                n += 1;
            }
        }
        let seen = &views[..n];
        let Some((x, cov)) = self.rig.triangulate(seen) else {
            return Measured::Lost { occluded };
        };
        let (pos, cov) = match outlier {
            None => (x, Some(cov)),
            Some(off) => {
                let q = p + off;
                let c = self.rig.information(&q, seen.iter().map(|v| v.camera));
                (
                    q,
                    c.and_then(|h| h.try_inverse())
                        .map(|c| (c + c.transpose()) * 0.5),
                )
            }
        };
        Measured::Seen {
            true_pos: p,
            pos,
            cov: cov.filter(|_| self.provides_covariance),
        }
    }
}

/// The mean image of the ball over an exposure centred at `t_s` (module docs); `None`
/// when the ball is not in play or behind the camera at one of the samples.
fn centroid(
    cam: &Pinhole,
    t_s: f64,
    exposure_s: f64,
    ball_at: &impl Fn(f64) -> Option<Vec3<f64>>,
) -> Option<Vector2<f64>> {
    if exposure_s <= 0.0 {
        return cam.project(&ball_at(t_s)?);
    }
    let mut sum = Vector2::zeros();
    for k in 0..EXPOSURE_SAMPLES {
        let f = (k as f64 + 0.5) / EXPOSURE_SAMPLES as f64 - 0.5;
        sum += cam.project(&ball_at(t_s + f * exposure_s)?)?;
    }
    Some(sum / EXPOSURE_SAMPLES as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn rig() -> Rig {
        Rig::new(&StereoConfig::default())
    }

    fn views(r: &Rig, p: &Vec3<f64>) -> Vec<View> {
        r.cameras()
            .iter()
            .enumerate()
            .map(|(i, c)| View {
                camera: i,
                uv: c.project(p).expect("in front"),
            })
            .collect()
    }

    /// Both default cameras image the table, 0.6 m above it and the workspace (X ±0.8 m).
    #[test]
    fn the_default_rig_sees_the_table() {
        let r = rig();
        for i in 0..=8 {
            for j in 0..=14 {
                for z in [0.03, 0.3, 0.6] {
                    let p = Vec3::new(
                        -0.8 + 0.2 * f64::from(i),
                        -1.37 + 2.74 * f64::from(j) / 14.0,
                        z,
                    );
                    for c in r.cameras() {
                        let uv = c.project(&p).expect("in front");
                        assert!(c.in_image(&uv), "{p} at {uv}");
                    }
                }
            }
        }
    }

    /// The table of `docs/simulator.md` ("The camera"): σ per axis of frame T at 0.5 px
    /// along the ball's path (x = 0, z = 0.3 m), mm.
    #[test]
    fn the_documented_sigmas_along_the_path() {
        let r = rig();
        for (y, want) in [
            (1.2, [1.67, 6.72, 4.33]),
            (0.6, [1.52, 5.14, 3.91]),
            (0.0, [1.37, 3.77, 3.50]),
            (-0.6, [1.22, 2.61, 3.08]),
            (-1.0, [1.12, 1.95, 2.81]),
        ] {
            let c = r.covariance_at(&Vec3::new(0.0, y, 0.3)).expect("in front");
            for (k, w) in want.iter().enumerate() {
                let got = c[(k, k)].sqrt() * 1e3;
                assert!((got - w).abs() < 0.006, "y {y} axis {k}: {got:.3} mm");
            }
        }
    }

    #[test]
    fn exact_pixels_give_the_point() {
        let r = rig();
        for p in [
            Vec3::new(0.0, -1.0, 0.3),
            Vec3::new(0.5, 0.4, 0.25),
            Vec3::new(-0.6, 1.3, 0.1),
        ] {
            let (x, cov) = r.triangulate(&views(&r, &p)).expect("two views");
            assert!((x - p).norm() < 1e-9, "{x} vs {p}");
            assert!(cov.cholesky().is_some(), "SPD");
        }
        assert_eq!(
            r.triangulate(&views(&r, &Vec3::new(0.0, 0.0, 0.3))[..1]),
            None
        );
    }

    /// Monte Carlo: the triangulated error's covariance matches the first-order one, is
    /// largest along the cameras' depth, and grows with the distance.
    #[test]
    fn the_error_is_anisotropic_grows_with_distance_and_matches_the_covariance() {
        let r = rig();
        let mut rng = Rng::new(3);
        let sigma = 0.5;
        let mut largest = Vec::new();
        for y in [-1.0, 0.0, 1.2] {
            let p = Vec3::new(0.0, y, 0.3);
            let clean = views(&r, &p);
            let n = 4000;
            let mut s = Matrix3::zeros();
            for _ in 0..n {
                let noisy: Vec<View> = clean
                    .iter()
                    .map(|v| View {
                        camera: v.camera,
                        uv: v.uv + Vector2::new(rng.gauss(sigma), rng.gauss(sigma)),
                    })
                    .collect();
                let (x, _) = r.triangulate(&noisy).expect("two views");
                let e = x - p;
                s += e * e.transpose();
            }
            let s = s / f64::from(n);
            let model = r.covariance_at(&p).expect("in front");
            for k in 0..3 {
                let ratio = (s[(k, k)] / model[(k, k)]).sqrt();
                assert!(
                    (ratio - 1.0).abs() < 0.08,
                    "y {y}, axis {k}: σ ratio {ratio}"
                );
            }
            let eig = model.symmetric_eigen();
            let (lo, hi) = (eig.eigenvalues.min().sqrt(), eig.eigenvalues.max().sqrt());
            assert!(hi > 2.0 * lo, "anisotropic: {lo} … {hi}");
            // The worst direction is the depth: close to the line from the rig to the point.
            let k = eig.eigenvalues.imax();
            let axis = eig.eigenvectors.column(k).into_owned();
            let mid = (r.cameras()[0].centre() + r.cameras()[1].centre()) / 2.0;
            let depth = (p - mid).normalize();
            assert!(axis.dot(&depth).abs() > 0.9, "{axis} vs {depth}");
            largest.push(hi);
        }
        assert!(
            largest[0] < largest[1] && largest[1] < largest[2],
            "{largest:?}"
        );
    }
}

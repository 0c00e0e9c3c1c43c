//! The camera system: the frame schedule, faults and latency, and the model
//! ([`VisionConfig`]: isotropic, or the stereo rig of [`StereoConfig`]).

use serde::{Deserialize, Serialize};

use super::{ConfigError, check, check3};

/// Which camera model turns the true ball into measured positions ([`crate::vision`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VisionModel {
    /// Gaussian noise of σ `noise_sigma_m` per axis of frame T on the true centre.
    #[default]
    Isotropic,
    /// Pinhole cameras ([`StereoConfig`]): pixel noise, exposure, per-camera clock
    /// offsets, field of view and occlusion; the position is triangulated.
    Stereo,
}

impl VisionModel {
    /// The name as written in configurations.
    pub const fn as_str(self) -> &'static str {
        match self {
            VisionModel::Isotropic => "isotropic",
            VisionModel::Stereo => "stereo",
        }
    }
}

/// The camera system: the frame schedule, faults and latency shared by both models, and
/// the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionConfig {
    /// The camera model.
    pub model: VisionModel,
    /// Frame period, µs (10 000 = 100 Hz).
    pub period_us: u32,
    /// Time of the first frame after the world's start, µs.
    pub phase_us: u32,
    /// Capture-to-delivery latency, µs.
    pub latency_us: u32,
    /// Isotropic model: Gaussian position noise per axis of frame T, m.
    pub noise_sigma_m: [f64; 3],
    /// Probability that a frame is lost.
    pub drop_probability: f64,
    /// Probability that a delivered frame is an outlier (a wrong blob).
    pub outlier_probability: f64,
    /// An outlier is off the truth by a random direction times U(min, max), m.
    pub outlier_min_m: f64,
    /// See `outlier_min_m`.
    pub outlier_max_m: f64,
    /// Gaussian jitter of the true capture instant about the frame's timestamp, µs
    /// (clipped at ±3σ and at a quarter period).
    pub jitter_sigma_us: f64,
    /// Added to every timestamp: the camera clock's epoch, µs.
    pub clock_offset_us: u64,
    /// Isotropic model: the ball is seen only inside this box of frame T: `[min, max]`, m
    /// (the stereo model sees what its cameras see).
    pub field_of_view_m: [[f64; 3]; 2],
    /// Every delivered frame carries its measurement covariance (stereo: the
    /// triangulation's, first order; isotropic: `diag(σ²)` when every σ > 0).
    pub provides_covariance: bool,
    /// The stereo model's cameras.
    pub stereo: StereoConfig,
}

impl Default for VisionConfig {
    fn default() -> Self {
        Self {
            model: VisionModel::Isotropic,
            period_us: 10_000,
            phase_us: 0,
            latency_us: 20_000,
            noise_sigma_m: [0.002; 3],
            drop_probability: 0.01,
            outlier_probability: 0.005,
            outlier_min_m: 0.05,
            outlier_max_m: 0.5,
            jitter_sigma_us: 50.0,
            clock_offset_us: 0,
            field_of_view_m: [[-1.5, -2.6, -0.1], [1.5, 2.6, 2.5]],
            provides_covariance: false,
            stereo: StereoConfig::default(),
        }
    }
}

impl VisionConfig {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        if !(1000..=1_000_000).contains(&self.period_us) {
            return Err(ConfigError::OutOfRange("vision.period_us (1000…1000000)"));
        }
        if self.phase_us >= self.period_us {
            return Err(ConfigError::Inconsistent("vision.phase_us >= period_us"));
        }
        if self.latency_us > 1_000_000 {
            return Err(ConfigError::OutOfRange("vision.latency_us (≤ 1 s)"));
        }
        check3(&self.noise_sigma_m, 0.0, 0.5, "vision.noise_sigma_m")?;
        check(self.drop_probability, 0.0, 1.0, "vision.drop_probability")?;
        check(
            self.outlier_probability,
            0.0,
            1.0,
            "vision.outlier_probability",
        )?;
        check(self.outlier_min_m, 0.0, 10.0, "vision.outlier_min_m")?;
        check(self.outlier_max_m, 0.0, 10.0, "vision.outlier_max_m")?;
        if self.outlier_min_m > self.outlier_max_m {
            return Err(ConfigError::Inconsistent(
                "vision.outlier_min_m > outlier_max_m",
            ));
        }
        check(
            self.jitter_sigma_us,
            0.0,
            10_000.0,
            "vision.jitter_sigma_us",
        )?;
        let [lo, hi] = &self.field_of_view_m;
        check3(lo, -100.0, 100.0, "vision.field_of_view_m")?;
        check3(hi, -100.0, 100.0, "vision.field_of_view_m")?;
        if (0..3).any(|i| lo[i] >= hi[i]) {
            return Err(ConfigError::Inconsistent(
                "vision.field_of_view_m min >= max",
            ));
        }
        self.stereo.validate()
    }
}

/// The stereo model's rig (`docs/simulator.md`, "The camera").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StereoConfig {
    /// Two or more pinhole cameras.
    pub cameras: Vec<CameraConfig>,
    /// A camera whose line of sight to the ball's centre crosses the table top, a gantry
    /// link's box or the paddle does not see the ball (parry ray casts).
    pub occlusion: bool,
}

/// How much of the ball's path the world keeps for the stereo cameras' exposures, µs:
/// more than the longest reach of an exposure from its frame's exposure instant (clock
/// offset ≤ 5 ms plus half an exposure ≤ 2.5 ms) and a world step.
pub const PATH_HISTORY_US: u64 = 20_000;

impl Default for StereoConfig {
    /// Two cameras 1.03 m behind the robot's end line, 2.5 m above the table, 1.8 m
    /// apart, both aimed at (0, −0.2, 0.2) of frame T: 2.8 m from the strike region, 3.4 m
    /// from the table's centre, 4.5 m from the far end. 1280 × 1024 px, f = 900 px
    /// (71° × 59°: the table, 0.6 m above it and 4 cm beyond its sides are on both images),
    /// σ 0.5 px, exposure 1 ms, in sync.
    fn default() -> Self {
        let cam = |x: f64| CameraConfig {
            position_m: [x, -2.4, 2.5],
            look_at_m: [0.0, -0.2, 0.2],
            focal_px: 900.0,
            resolution_px: [1280, 1024],
            pixel_noise_px: 0.5,
            clock_offset_us: 0.0,
            exposure_us: 1000.0,
        };
        Self {
            cameras: vec![cam(-0.9), cam(0.9)],
            occlusion: true,
        }
    }
}

impl StereoConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        if !(2..=8).contains(&self.cameras.len()) {
            return Err(ConfigError::OutOfRange("vision.stereo.cameras (2…8)"));
        }
        self.cameras.iter().try_for_each(CameraConfig::validate)
    }
}

/// One pinhole camera: no distortion, square pixels, the principal point at the image's
/// centre, no roll (its image x axis is horizontal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Optical centre, frame T, m.
    pub position_m: [f64; 3],
    /// The point on the optical axis at the image's centre, frame T, m.
    pub look_at_m: [f64; 3],
    /// Focal length, px.
    pub focal_px: f64,
    /// Image width and height, px.
    pub resolution_px: [u32; 2],
    /// Gaussian noise σ of each coordinate of the ball's measured centroid, px.
    pub pixel_noise_px: f64,
    /// This camera exposes this long after the frame's exposure instant, µs (a sync
    /// error between the cameras; the frame keeps the shared timestamp).
    pub clock_offset_us: f64,
    /// Exposure time, µs: the measured centroid is the mean of the ball's image over it.
    pub exposure_us: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        StereoConfig::default().cameras[0]
    }
}

impl CameraConfig {
    /// Checks the camera (the error names `vision.stereo.cameras.<field>`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check3(
            &self.position_m,
            -50.0,
            50.0,
            "vision.stereo.cameras.position_m",
        )?;
        check3(
            &self.look_at_m,
            -50.0,
            50.0,
            "vision.stereo.cameras.look_at_m",
        )?;
        let d: f64 = (0..3)
            .map(|i| (self.look_at_m[i] - self.position_m[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let horizontal =
            (self.look_at_m[0] - self.position_m[0]).hypot(self.look_at_m[1] - self.position_m[1]);
        // The image's x axis is horizontal: the optical axis may not be vertical.
        if d < 0.1 || horizontal < 1e-3 * d {
            return Err(ConfigError::Inconsistent("vision.stereo.cameras.look_at_m"));
        }
        check(self.focal_px, 10.0, 1e5, "vision.stereo.cameras.focal_px")?;
        if self
            .resolution_px
            .iter()
            .any(|&r| !(16..=100_000).contains(&r))
        {
            return Err(ConfigError::OutOfRange(
                "vision.stereo.cameras.resolution_px (16…100000)",
            ));
        }
        check(
            self.pixel_noise_px,
            0.0,
            50.0,
            "vision.stereo.cameras.pixel_noise_px",
        )?;
        check(
            self.clock_offset_us,
            -5000.0,
            5000.0,
            "vision.stereo.cameras.clock_offset_us",
        )?;
        check(
            self.exposure_us,
            0.0,
            5000.0,
            "vision.stereo.cameras.exposure_us",
        )?;
        Ok(())
    }
}

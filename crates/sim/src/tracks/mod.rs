//! Recorded ball tracks: real camera frames (time, ball centre, optional spin) read from a
//! file, moved into the table frame T, split into single flights, and measured
//! (`docs/real-flights.md`).
//!
//! - [`Track`]: one recorded track (an id, strictly increasing times in s, positions in m,
//!   optional spin in rad/s); its invariants hold by construction;
//! - [`load_tracks`] / [`parse_csv`] / [`parse_json`] and [`write_csv`] / [`write_json`]:
//!   the CSV (header with units in the column names) and the project's JSON format. A bad
//!   file is refused whole, with an error naming its line; nothing is half-loaded;
//! - [`RigidTransform`] and [`Turn`]: the frame change into T (offset, rotation) and the
//!   180° turn about z that makes a flight travel toward the robot (−y);
//! - [`split_flights`]: rally recordings cut at paddle contacts (reversals of vy), with the
//!   table bounces (z minima) of each [`Flight`] and their sub-frame [`MeasuredBounce`];
//! - [`track_stats`]: frame rate, gaps and the measurement noise from local quadratic fits;
//! - [`SmoothPath`]: the smooth path a flight's noisy frames measure (a smoothing spline per
//!   segment between bounces, its weight from the noise);
//! - [`fit_table`]: the table plane (height and tilt) from the recorded bounces, and the
//!   transform that puts the table top at z = 0 (the ball centre at a bounce at z = r).
//!
//! ```no_run
//! use pingpong_sim::tracks::{self, SplitOptions, Turn};
//! let set = tracks::load_tracks("data/real-flights-125hz/trajectories.csv")?;
//! let split = tracks::split_flights(&set.tracks, &SplitOptions::default());
//! let fit = tracks::fit_table(&split.flights, 0.02)?;
//! let flights = tracks::apply_to_flights(&split.flights, &fit.transform, Turn::Auto);
//! for f in &flights {
//!     let (t, p) = (f.track.t_s(), f.track.pos_m());
//!     println!("{}: {} frames from {:.3} s, first at {:?}", f.track.id(), t.len(), t[0], p[0]);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod csv_format;
mod error;
mod fit;
mod json_format;
mod smooth;
mod split;
mod stats;
mod table_fit;
mod transform;

use std::path::Path;

use pingpong_core::math::Vec3;

pub use csv_format::{parse_csv, write_csv};
pub use error::TrackError;
pub use json_format::{JSON_FORMAT, JSON_VERSION, parse_json, write_json};
pub use smooth::{MIN_SMOOTH_FRAMES, SmoothPath};
pub use split::{
    Flight, MeasuredBounce, SplitOptions, SplitResult, apply_to_flights, crossing_z,
    measured_bounce, split_flights,
};
pub use stats::{StatsOptions, TrackStats, track_stats};
pub use table_fit::{TableFit, fit_table};
pub use transform::{RigidTransform, Turn};

/// Largest |coordinate| accepted, m: a recording of a table-tennis ball that puts it 100 m
/// from the origin has a unit or a column wrong.
pub const MAX_ABS_POS_M: f64 = 100.0;
/// Largest |spin component| accepted, rad/s (real balls stay under ~1000 rad/s).
pub const MAX_ABS_SPIN_RAD_S: f64 = 5000.0;
/// Largest time accepted, s (the predictor's time base ends at 1e9 s).
pub const MAX_T_S: f64 = 1.0e9;

/// One recorded track: frames at strictly increasing times, ball centre positions, and
/// optionally the spin measured with them. Frame and units: SI (s, m, rad/s); the frame is
/// the recording's until a [`RigidTransform`] is applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    id: String,
    t_s: Vec<f64>,
    pos_m: Vec<Vec3<f64>>,
    spin_rad_s: Option<Vec<Vec3<f64>>>,
}

impl Track {
    /// A track from its parts.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for an empty id or track, lengths that differ, a non-finite
    /// or out-of-range value, or times that do not strictly increase.
    pub fn new(
        id: impl Into<String>,
        t_s: Vec<f64>,
        pos_m: Vec<Vec3<f64>>,
        spin_rad_s: Option<Vec<Vec3<f64>>>,
    ) -> Result<Self, TrackError> {
        let id = id.into();
        let bad = |frame: Option<usize>, reason: String| TrackError::Invalid {
            track: id.clone(),
            frame,
            reason,
        };
        if id.is_empty() {
            return Err(bad(None, "empty track id".into()));
        }
        if t_s.is_empty() {
            return Err(bad(None, "no frame".into()));
        }
        if pos_m.len() != t_s.len() || spin_rad_s.as_ref().is_some_and(|s| s.len() != t_s.len()) {
            return Err(bad(
                None,
                "times, positions and spins differ in length".into(),
            ));
        }
        for (i, (t, p)) in t_s.iter().zip(&pos_m).enumerate() {
            check_frame(*t, p, spin_rad_s.as_ref().and_then(|s| s.get(i)))
                .map_err(|r| bad(Some(i), r))?;
            if i > 0 && t_s.get(i - 1).is_some_and(|prev| *t <= *prev) {
                return Err(bad(
                    Some(i),
                    format!(
                        "time {t} s does not increase (frame before at {} s)",
                        t_s[i - 1]
                    ),
                ));
            }
        }
        Ok(Self {
            id,
            t_s,
            pos_m,
            spin_rad_s,
        })
    }

    /// The track's id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// Frame times, s, strictly increasing.
    pub fn t_s(&self) -> &[f64] {
        &self.t_s
    }
    /// Ball centres, m.
    pub fn pos_m(&self) -> &[Vec3<f64>] {
        &self.pos_m
    }
    /// Measured spins, rad/s, when the recording has them.
    pub fn spin_rad_s(&self) -> Option<&[Vec3<f64>]> {
        self.spin_rad_s.as_deref()
    }
    /// Number of frames (at least 1).
    pub fn len(&self) -> usize {
        self.t_s.len()
    }
    /// Always false: a track has at least one frame.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// The frames `range` as a new track named `id`.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for an empty or out-of-bounds range.
    pub fn slice(
        &self,
        id: impl Into<String>,
        range: std::ops::Range<usize>,
    ) -> Result<Self, TrackError> {
        let id = id.into();
        let (Some(t), Some(p)) = (self.t_s.get(range.clone()), self.pos_m.get(range.clone()))
        else {
            return Err(TrackError::Invalid {
                track: id,
                frame: None,
                reason: format!("frames {range:?} out of 0..{}", self.len()),
            });
        };
        let spin = self
            .spin_rad_s
            .as_ref()
            .and_then(|s| s.get(range.clone()))
            .map(<[_]>::to_vec);
        Self::new(id, t.to_vec(), p.to_vec(), spin)
    }

    /// The same frames under `transform` (positions and spins rotated, positions offset).
    pub fn transformed(&self, transform: &RigidTransform) -> Self {
        Self {
            id: self.id.clone(),
            t_s: self.t_s.clone(),
            pos_m: self.pos_m.iter().map(|p| transform.apply(p)).collect(),
            spin_rad_s: self
                .spin_rad_s
                .as_ref()
                .map(|s| s.iter().map(|w| transform.rotate(w)).collect()),
        }
    }

    /// The same track under a new id.
    pub fn renamed(mut self, id: impl Into<String>) -> Self {
        self.id = id.into();
        self
    }
}

fn check_frame(t: f64, p: &Vec3<f64>, spin: Option<&Vec3<f64>>) -> Result<(), String> {
    if !(t.is_finite() && (0.0..=MAX_T_S).contains(&t)) {
        return Err(format!("time {t} s is not finite in [0, {MAX_T_S}]"));
    }
    if !p.iter().all(|c| c.is_finite() && c.abs() <= MAX_ABS_POS_M) {
        return Err(format!(
            "position ({}, {}, {}) m is not finite within ±{MAX_ABS_POS_M} m",
            p.x, p.y, p.z
        ));
    }
    if let Some(w) = spin
        && !w
            .iter()
            .all(|c| c.is_finite() && c.abs() <= MAX_ABS_SPIN_RAD_S)
    {
        return Err(format!(
            "spin ({}, {}, {}) rad/s is not finite within ±{MAX_ABS_SPIN_RAD_S}",
            w.x, w.y, w.z
        ));
    }
    Ok(())
}

/// The tracks of one file, in the order of their first frame in it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSet {
    /// The tracks, at least one.
    pub tracks: Vec<Track>,
    /// CSV columns that were present but not used (none for JSON).
    pub ignored_columns: Vec<String>,
}

/// Reads a track file: `.csv` ([`parse_csv`]) or `.json` ([`parse_json`]), by extension.
///
/// # Errors
/// [`TrackError::Io`] when unreadable, [`TrackError::UnknownFormat`] for another extension,
/// or the parser's error.
pub fn load_tracks(path: impl AsRef<Path>) -> Result<TrackSet, TrackError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let text = |p: &Path| {
        crate::files::read_input(p).map_err(|e| TrackError::Io(std::io::Error::from(e).to_string()))
    };
    match ext.as_deref() {
        Some("csv") => parse_csv(&text(path)?),
        Some("json") => parse_json(&text(path)?),
        _ => Err(TrackError::UnknownFormat(path.display().to_string())),
    }
}

/// Writes tracks to `path`: `.csv` (metres, spin columns when every track has spin) or
/// `.json`, by extension.
///
/// # Errors
/// [`TrackError::UnknownFormat`] for another extension, [`TrackError::Io`] when the file
/// cannot be written.
pub fn save_tracks(path: impl AsRef<Path>, tracks: &[Track]) -> Result<(), TrackError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let text = match ext.as_deref() {
        Some("csv") => write_csv(tracks)?,
        Some("json") => write_json(tracks),
        _ => return Err(TrackError::UnknownFormat(path.display().to_string())),
    };
    std::fs::write(path, text).map_err(|e| TrackError::Io(e.to_string()))
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;

    /// A drag-free parabola from `p0` with `v0`, bouncing on z = `z_table` + 0.02 with
    /// restitution 0.9 (vz) and 0.85 (horizontal), sampled at `dt`.
    pub fn bouncing_track(id: &str, p0: Vec3<f64>, v0: Vec3<f64>, n: usize, dt: f64) -> Track {
        let g = 9.81;
        let (mut p, mut v) = (p0, v0);
        let mut t = Vec::new();
        let mut pos = Vec::new();
        let h = 1e-4;
        let steps = (dt / h).round() as usize;
        for i in 0..n {
            t.push(1.0 + i as f64 * dt);
            pos.push(p);
            for _ in 0..steps {
                v.z -= g * h;
                p += v * h;
                if p.z < 0.02 && v.z < 0.0 {
                    p.z = 0.04 - p.z;
                    v.z *= -0.9;
                    v.x *= 0.85;
                    v.y *= 0.85;
                }
            }
        }
        Track::new(id, t, pos, None).expect("valid track")
    }

    #[test]
    fn track_invariants() {
        let p = Vec3::new(0.0, 1.0, 0.3);
        assert!(Track::new("a", vec![0.0, 0.01], vec![p, p], None).is_ok());
        let e = Track::new("a", vec![0.0, 0.0], vec![p, p], None).unwrap_err();
        assert!(
            matches!(e, TrackError::Invalid { frame: Some(1), .. }),
            "{e}"
        );
        assert!(Track::new("", vec![0.0], vec![p], None).is_err());
        assert!(Track::new("a", vec![], vec![], None).is_err());
        assert!(Track::new("a", vec![0.0], vec![p, p], None).is_err());
        let far = Vec3::new(0.0, 1e3, 0.0);
        assert!(Track::new("a", vec![0.0], vec![far], None).is_err());
        let nan = Vec3::new(f64::NAN, 0.0, 0.0);
        assert!(Track::new("a", vec![0.0], vec![nan], None).is_err());
        assert!(Track::new("a", vec![0.0], vec![p], Some(vec![nan])).is_err());
        let tr = Track::new("a", vec![0.0, 0.1, 0.2], vec![p; 3], None).unwrap();
        assert_eq!(tr.slice("b", 1..3).unwrap().t_s(), &[0.1, 0.2]);
        assert!(tr.slice("b", 2..5).is_err());
        assert!(tr.slice("b", 1..1).is_err());
    }

    #[test]
    fn load_dispatches_by_extension() {
        let dir = std::env::temp_dir().join(format!("pp-tracks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tr = bouncing_track(
            "s1",
            Vec3::new(0.1, 1.2, 0.3),
            Vec3::new(0.0, -5.0, 1.0),
            30,
            0.008,
        );
        for name in ["a.csv", "a.json"] {
            let path = dir.join(name);
            save_tracks(&path, std::slice::from_ref(&tr)).unwrap();
            let back = load_tracks(&path).unwrap();
            assert_eq!(back.tracks.len(), 1);
            assert_eq!(back.tracks[0].id(), "s1");
            for (a, b) in back.tracks[0].pos_m().iter().zip(tr.pos_m()) {
                assert!((a - b).norm() < 1e-12, "{name}: {a} vs {b}");
            }
        }
        assert!(matches!(
            load_tracks(dir.join("a.txt")),
            Err(TrackError::UnknownFormat(_))
        ));
        assert!(matches!(
            load_tracks(dir.join("missing.csv")),
            Err(TrackError::Io(_))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn loads_the_committed_real_flights() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/real-flights-125hz/trajectories.csv"
        );
        let set = load_tracks(path).expect("the committed real flights load");
        assert_eq!(set.tracks.len(), 100);
        assert!(set.ignored_columns.is_empty());
        let n: usize = set.tracks.iter().map(Track::len).sum();
        assert_eq!(n, 8305);
        // Millimetres in the file, metres here.
        let first = set.tracks[0].pos_m()[0];
        assert!((first - Vec3::new(0.13349, 1.23757, 0.3697)).norm() < 1e-9);
    }
}

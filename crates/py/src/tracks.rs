//! Recorded ball tracks (`pingpong.tracks`): the loader, the frame transform, the split into
//! flights, the statistics and the table fit of `pingpong_sim::tracks`
//! (`docs/real-flights.md`).

use nalgebra::Matrix3;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, ndarray::Array2};
use pingpong_core::math::Vec3;
use pingpong_sim::tracks::{
    self, Flight, MeasuredBounce, RigidTransform, SplitOptions, StatsOptions, TableFit, Track,
    TrackError, Turn,
};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::value_error;

/// A track from Python: `(id, t_s (n,), pos_m (n, 3), spin_rad_s (n, 3) or None)`.
type PyTrack<'py> = (
    String,
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    Option<PyReadonlyArray2<'py, f64>>,
);

fn track_error(e: TrackError) -> PyErr {
    match e {
        TrackError::Io(m) => PyOSError::new_err(m),
        other => value_error(other.to_string()),
    }
}

fn rows3(a: &PyReadonlyArray2<'_, f64>, name: &str, n: usize) -> PyResult<Vec<Vec3<f64>>> {
    let a = a.as_array();
    if a.dim() != (n, 3) {
        return Err(value_error(format!(
            "{name} must have shape ({n}, 3), got {:?}",
            a.dim()
        )));
    }
    Ok(a.outer_iter()
        .map(|r| Vec3::new(r[0], r[1], r[2]))
        .collect())
}

fn track_of(t: &PyTrack<'_>) -> PyResult<Track> {
    let (id, ts, pos, spin) = t;
    let ts: Vec<f64> = ts.as_array().to_vec();
    let n = ts.len();
    let pos = rows3(pos, "pos_m", n)?;
    let spin = spin
        .as_ref()
        .map(|s| rows3(s, "spin_rad_s", n))
        .transpose()?;
    Track::new(id.clone(), ts, pos, spin).map_err(track_error)
}

fn array3<'py>(py: Python<'py>, v: &[Vec3<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let a = Array2::from_shape_vec((v.len(), 3), flat).map_err(|e| value_error(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, a))
}

fn track_dict<'py>(py: Python<'py>, t: &Track) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("id", t.id())?;
    d.set_item("t_s", PyArray1::from_slice(py, t.t_s()))?;
    d.set_item("pos_m", array3(py, t.pos_m())?)?;
    match t.spin_rad_s() {
        Some(s) => d.set_item("spin_rad_s", array3(py, s)?)?,
        None => d.set_item("spin_rad_s", py.None())?,
    }
    Ok(d)
}

fn arr(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn bounce_dict<'py>(py: Python<'py>, b: &MeasuredBounce) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("frame", b.frame)?;
    d.set_item("t_s", b.t_s)?;
    d.set_item("pos_m", arr(&b.pos_m))?;
    d.set_item("vel_before_m_s", arr(&b.vel_before_m_s))?;
    d.set_item("vel_after_m_s", arr(&b.vel_after_m_s))?;
    d.set_item("refined", b.refined)?;
    Ok(d)
}

fn rows_of(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

fn table_dict<'py>(py: Python<'py>, f: &TableFit) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("height_m", f.height_m)?;
    d.set_item("slope_x", f.slope_x)?;
    d.set_item("slope_y", f.slope_y)?;
    d.set_item("tilt_deg", f.tilt_deg)?;
    d.set_item("tilt_fitted", f.tilt_fitted)?;
    d.set_item("bounces_used", f.bounces_used)?;
    d.set_item("bounces_dropped", f.bounces_dropped)?;
    d.set_item("rms_residual_m", f.rms_residual_m)?;
    d.set_item("rotation", rows_of(f.transform.rotation()))?;
    d.set_item("offset_m", arr(f.transform.offset()))?;
    Ok(d)
}

fn flight_dict<'py>(py: Python<'py>, f: &Flight, window: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("track", track_dict(py, &f.track)?)?;
    d.set_item("source_id", &f.source_id)?;
    d.set_item("first_frame", f.first_frame)?;
    let bounces = PyList::empty(py);
    for b in &f.bounces {
        bounces.append(bounce_dict(py, b)?)?;
    }
    d.set_item("bounces", bounces)?;
    d.set_item("turned", f.turned)?;
    let s = tracks::track_stats(
        f,
        &StatsOptions {
            window,
            ..StatsOptions::default()
        },
    );
    let st = PyDict::new(py);
    st.set_item("frames", s.frames)?;
    st.set_item("duration_s", s.duration_s)?;
    st.set_item("rate_hz", s.rate_hz)?;
    st.set_item("gaps", s.gaps)?;
    st.set_item("missing_frames", s.missing_frames)?;
    st.set_item("max_gap_s", s.max_gap_s)?;
    st.set_item("noise_m", arr(&s.noise_m))?;
    st.set_item("noise_windows", s.noise_windows)?;
    st.set_item("bounces", s.bounces)?;
    d.set_item("stats", st)?;
    Ok(d)
}

/// Reads a track file (`.csv` or `.json`): `(tracks, ignored_columns)`, each track a dict
/// `{id, t_s, pos_m, spin_rad_s}` (SI, the file's frame).
#[pyfunction]
pub fn load_tracks<'py>(
    py: Python<'py>,
    path: &str,
) -> PyResult<(Bound<'py, PyList>, Vec<String>)> {
    let set = py
        .detach(|| tracks::load_tracks(path))
        .map_err(track_error)?;
    let out = PyList::empty(py);
    for t in &set.tracks {
        out.append(track_dict(py, t)?)?;
    }
    Ok((out, set.ignored_columns))
}

/// Writes tracks `(id, t_s, pos_m, spin_rad_s or None)` to `path` (`.csv` or `.json`).
#[pyfunction]
pub fn save_tracks(path: &str, tracks: Vec<PyTrack<'_>>) -> PyResult<()> {
    if tracks.is_empty() {
        return Err(value_error("tracks is empty"));
    }
    let ts = tracks.iter().map(track_of).collect::<PyResult<Vec<_>>>()?;
    let mut ids = std::collections::HashSet::new();
    if let Some(dup) = ts.iter().find(|t| !ids.insert(t.id())) {
        return Err(value_error(format!("track id {:?} given twice", dup.id())));
    }
    tracks::save_tracks(path, &ts).map_err(track_error)
}

fn turn_of(name: &str) -> PyResult<Turn> {
    match name {
        "never" => Ok(Turn::Never),
        "always" => Ok(Turn::Always),
        "auto" => Ok(Turn::Auto),
        other => Err(value_error(format!(
            "turn must be 'never', 'always' or 'auto', got {other:?}"
        ))),
    }
}

fn check_range(x: f64, lo: f64, hi: f64, name: &str) -> PyResult<f64> {
    if !(x.is_finite() && (lo..=hi).contains(&x)) {
        return Err(value_error(format!(
            "{name} must be in [{lo}, {hi}], got {x}"
        )));
    }
    Ok(x)
}

/// The recording's tracks as flights in frame T: `p → R p + offset`, cut into flights,
/// the table fitted to their bounces and applied (`fit_table`), then each flight turned by
/// 180° about z per `turn`. Returns `{flights, table_fit, contacts, gap_splits,
/// dropped_short, dropped_frames}`; each flight `{track, source_id, first_frame, bounces,
/// turned, stats}`.
#[pyfunction]
#[pyo3(signature = (tracks, rotation, offset_m, turn = "auto", fit_table = false, radius_m = 0.02,
    max_gap_s = 0.1, min_speed_m_s = 0.5, min_flight_frames = 8, window = 7))]
#[allow(clippy::too_many_arguments)]
pub fn prepare_flights<'py>(
    py: Python<'py>,
    tracks: Vec<PyTrack<'py>>,
    rotation: [[f64; 3]; 3],
    offset_m: [f64; 3],
    turn: &str,
    fit_table: bool,
    radius_m: f64,
    max_gap_s: f64,
    min_speed_m_s: f64,
    min_flight_frames: usize,
    window: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if tracks.is_empty() {
        return Err(value_error("tracks is empty"));
    }
    let turn = turn_of(turn)?;
    let opts = SplitOptions {
        max_gap_s: check_range(max_gap_s, 1e-4, 10.0, "max_gap_s")?,
        min_speed_m_s: check_range(min_speed_m_s, 0.0, 20.0, "min_speed_m_s")?,
        min_flight_frames: min_flight_frames.max(1),
        ..SplitOptions::default()
    };
    if !(5..=15).contains(&window) || window.is_multiple_of(2) {
        return Err(value_error(format!(
            "window must be odd in [5, 15], got {window}"
        )));
    }
    let r = Matrix3::from_fn(|i, j| rotation[i][j]);
    let transform = RigidTransform::new(r, Vec3::new(offset_m[0], offset_m[1], offset_m[2]))
        .map_err(track_error)?;
    let ts = tracks
        .iter()
        .map(|t| track_of(t).map(|t| t.transformed(&transform)))
        .collect::<PyResult<Vec<_>>>()?;
    let (split, fit, flights) = py
        .detach(|| {
            let split = tracks::split_flights(&ts, &opts);
            let fit = if fit_table {
                Some(tracks::fit_table(&split.flights, radius_m))
            } else {
                None
            }
            .transpose();
            let fit = match fit {
                Ok(f) => f,
                Err(e) => return Err(e),
            };
            let t = fit.map_or_else(RigidTransform::identity, |f| f.transform);
            let flights = tracks::apply_to_flights(&split.flights, &t, turn);
            Ok((split, fit, flights))
        })
        .map_err(track_error)?;
    let d = PyDict::new(py);
    let list = PyList::empty(py);
    for f in &flights {
        list.append(flight_dict(py, f, window)?)?;
    }
    d.set_item("flights", list)?;
    match fit {
        Some(f) => d.set_item("table_fit", table_dict(py, &f)?)?,
        None => d.set_item("table_fit", py.None())?,
    }
    d.set_item("contacts", split.contacts)?;
    d.set_item("gap_splits", split.gap_splits)?;
    d.set_item("dropped_short", split.dropped_short)?;
    d.set_item("dropped_frames", split.dropped_frames)?;
    Ok(d)
}

/// The measured track's first crossing of `z = z_m` after `after_t_s` (`rising` or
/// falling), linearly interpolated between frames: `(t_s, position)` or None.
#[pyfunction]
#[pyo3(signature = (t_s, pos_m, z_m, after_t_s, rising = true))]
pub fn track_crossing_z(
    t_s: PyReadonlyArray1<'_, f64>,
    pos_m: PyReadonlyArray2<'_, f64>,
    z_m: f64,
    after_t_s: f64,
    rising: bool,
) -> PyResult<Option<(f64, [f64; 3])>> {
    let z_m = check_range(z_m, -100.0, 100.0, "z_m")?;
    if after_t_s.is_nan() {
        return Err(value_error("after_t_s must not be NaN"));
    }
    let tr = track_of(&("track".to_string(), t_s, pos_m, None))?;
    Ok(tracks::crossing_z(&tr, z_m, after_t_s, rising).map(|(t, p)| (t, arr(&p))))
}

//! The CSV track format: a header line, then one frame per line.
//!
//! Columns (names are case-insensitive, any order; other columns are ignored and listed in
//! [`TrackSet::ignored_columns`]):
//! - the track id: `id`, `track_id`, `shot_id` or `flight_id` (any text, not empty);
//! - the time in seconds: `t_s` or `time_s`;
//! - the ball centre with its unit in the name: `x_m` or `x_mm`, and the same for y and z;
//! - optionally the spin: `wx_rad_s`, `wy_rad_s`, `wz_rad_s` (all three or none).
//!
//! The frames of one id need not be contiguous in the file but their times must strictly
//! increase. Every value must be finite and in range ([`super::MAX_ABS_POS_M`],
//! [`super::MAX_ABS_SPIN_RAD_S`], [`super::MAX_T_S`]).

use std::collections::HashMap;

use pingpong_core::math::Vec3;

use super::{Track, TrackError, TrackSet, check_frame};

const ID_NAMES: [&str; 4] = ["id", "track_id", "shot_id", "flight_id"];
const TIME_NAMES: [&str; 2] = ["t_s", "time_s"];
const SPIN_NAMES: [&str; 3] = ["wx_rad_s", "wy_rad_s", "wz_rad_s"];

struct Columns {
    id: usize,
    t: usize,
    /// Column and scale to metres of x, y, z.
    pos: [(usize, f64); 3],
    spin: Option<[usize; 3]>,
    ignored: Vec<String>,
}

fn header(names: &[String]) -> Result<Columns, TrackError> {
    let mut id = None;
    let mut t = None;
    let mut pos: [Option<(usize, f64)>; 3] = [None; 3];
    let mut spin: [Option<usize>; 3] = [None; 3];
    let mut ignored = Vec::new();
    let dup = |n: &str| TrackError::Header(format!("column {n:?} given twice (or in two units)"));
    for (i, raw) in names.iter().enumerate() {
        let n = raw.trim().to_ascii_lowercase();
        if ID_NAMES.contains(&n.as_str()) {
            if id.replace(i).is_some() {
                return Err(dup(&n));
            }
        } else if TIME_NAMES.contains(&n.as_str()) {
            if t.replace(i).is_some() {
                return Err(dup(&n));
            }
        } else if let Some(k) = SPIN_NAMES.iter().position(|s| *s == n) {
            if spin[k].replace(i).is_some() {
                return Err(dup(&n));
            }
        } else if let Some((axis, unit)) = n.split_once('_')
            && let Some(k) = ["x", "y", "z"].iter().position(|a| *a == axis)
        {
            let scale = match unit {
                "m" => 1.0,
                "mm" => 1e-3,
                other => {
                    return Err(TrackError::Header(format!(
                        "column {n:?}: unit {other:?} is neither m nor mm"
                    )));
                }
            };
            if pos[k].replace((i, scale)).is_some() {
                return Err(dup(&n));
            }
        } else {
            ignored.push(raw.trim().to_string());
        }
    }
    let need = |c: Option<usize>, what: &str| {
        c.ok_or_else(|| TrackError::Header(format!("no {what} column")))
    };
    let id = need(id, "id (id, track_id, shot_id or flight_id)")?;
    let t = need(t, "time (t_s or time_s)")?;
    let mut p = [(0, 1.0); 3];
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        p[k] = pos[k].ok_or_else(|| {
            TrackError::Header(format!("no {axis} column ({axis}_m or {axis}_mm)"))
        })?;
    }
    let spin = match spin {
        [Some(a), Some(b), Some(c)] => Some([a, b, c]),
        [None, None, None] => None,
        _ => {
            return Err(TrackError::Header(
                "spin needs all three of wx_rad_s, wy_rad_s, wz_rad_s".into(),
            ));
        }
    };
    Ok(Columns {
        id,
        t,
        pos: p,
        spin,
        ignored,
    })
}

#[derive(Default)]
struct Building {
    t: Vec<f64>,
    pos: Vec<Vec3<f64>>,
    spin: Vec<Vec3<f64>>,
    last_line: u64,
}

fn field(rec: &csv::StringRecord, col: usize, line: u64) -> Result<&str, TrackError> {
    rec.get(col).map(str::trim).ok_or(TrackError::Line {
        line,
        reason: "missing field".into(),
    })
}

fn number(rec: &csv::StringRecord, col: usize, line: u64, what: &str) -> Result<f64, TrackError> {
    let s = field(rec, col, line)?;
    s.parse::<f64>().map_err(|_| TrackError::Line {
        line,
        reason: format!("{what}: {s:?} is not a number"),
    })
}

fn csv_error(e: &csv::Error) -> TrackError {
    match e.position() {
        Some(p) => TrackError::Line {
            line: p.line(),
            reason: e.to_string(),
        },
        None => TrackError::Io(e.to_string()),
    }
}

/// Parses CSV text (see the module docs). All or nothing: the first bad line refuses the file.
///
/// # Errors
/// [`TrackError::Header`], [`TrackError::Line`] (with the 1-based line) or
/// [`TrackError::Empty`].
pub fn parse_csv(text: &str) -> Result<TrackSet, TrackError> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let names: Vec<String> = rd
        .headers()
        .map_err(|e| csv_error(&e))?
        .iter()
        .map(str::to_string)
        .collect();
    if names.iter().all(|n| n.trim().is_empty()) {
        return Err(TrackError::Empty);
    }
    let cols = header(&names)?;
    let mut order: Vec<String> = Vec::new();
    let mut by_id: HashMap<String, Building> = HashMap::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| csv_error(&e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let id = field(&rec, cols.id, line)?;
        if id.is_empty() {
            return Err(TrackError::Line {
                line,
                reason: "empty track id".into(),
            });
        }
        let t = number(&rec, cols.t, line, "time")?;
        let mut p = Vec3::zeros();
        for (k, (c, scale)) in cols.pos.iter().enumerate() {
            p[k] = number(&rec, *c, line, ["x", "y", "z"][k])? * scale;
        }
        let spin = match cols.spin {
            Some(c) => {
                let mut w = Vec3::zeros();
                for (k, col) in c.iter().enumerate() {
                    w[k] = number(&rec, *col, line, SPIN_NAMES[k])?;
                }
                Some(w)
            }
            None => None,
        };
        check_frame(t, &p, spin.as_ref()).map_err(|reason| TrackError::Line { line, reason })?;
        let b = by_id.entry(id.to_string()).or_insert_with(|| {
            order.push(id.to_string());
            Building::default()
        });
        if let Some(prev) = b.t.last()
            && t <= *prev
        {
            return Err(TrackError::Line {
                line,
                reason: format!(
                    "time {t} s of track {id:?} does not increase (line {} has {prev} s)",
                    b.last_line
                ),
            });
        }
        b.t.push(t);
        b.pos.push(p);
        if let Some(w) = spin {
            b.spin.push(w);
        }
        b.last_line = line;
    }
    if order.is_empty() {
        return Err(TrackError::Empty);
    }
    let mut tracks = Vec::with_capacity(order.len());
    for id in order {
        let Some(b) = by_id.remove(&id) else { continue };
        let spin = cols.spin.map(|_| b.spin);
        tracks.push(Track::new(id, b.t, b.pos, spin)?);
    }
    Ok(TrackSet {
        tracks,
        ignored_columns: cols.ignored,
    })
}

/// Writes tracks as CSV: `id,t_s,x_m,y_m,z_m`, plus `wx_rad_s,wy_rad_s,wz_rad_s` when the
/// tracks have spin. Values are written in Rust's shortest round-trip form, so
/// [`parse_csv`] gives the same tracks back.
///
/// # Errors
/// [`TrackError::Invalid`] when some tracks have spin and others not (one header cannot
/// hold both).
pub fn write_csv(tracks: &[Track]) -> Result<String, TrackError> {
    let with_spin = tracks.iter().any(|t| t.spin_rad_s().is_some());
    if let Some(t) = tracks
        .iter()
        .find(|t| with_spin && t.spin_rad_s().is_none())
    {
        return Err(TrackError::Invalid {
            track: t.id().to_string(),
            frame: None,
            reason: "has no spin while other tracks have: one CSV header cannot hold both".into(),
        });
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = vec!["id", "t_s", "x_m", "y_m", "z_m"];
    if with_spin {
        head.extend(SPIN_NAMES);
    }
    let io = |e: csv::Error| TrackError::Io(e.to_string());
    w.write_record(&head).map_err(io)?;
    for tr in tracks {
        for (i, (t, p)) in tr.t_s().iter().zip(tr.pos_m()).enumerate() {
            let mut row = vec![tr.id().to_string(), t.to_string()];
            row.extend(p.iter().map(f64::to_string));
            if let Some(w) = tr.spin_rad_s().and_then(|s| s.get(i)) {
                row.extend(w.iter().map(f64::to_string));
            }
            w.write_record(&row).map_err(io)?;
        }
    }
    let bytes = w.into_inner().map_err(|e| TrackError::Io(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| TrackError::Io(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracks::test_util::bouncing_track;

    const GOOD: &str = "shot_id,t_s,x_mm,y_mm,z_mm\n\
                        a,1.000,10,1000,300\n\
                        a,1.008,11,960,310\n\
                        b,2.000,0,-1000,300\n\
                        a,1.016,12,920,325\n";

    #[test]
    fn reads_units_ids_and_order() {
        let set = parse_csv(GOOD).unwrap();
        assert_eq!(set.tracks.len(), 2);
        assert_eq!(set.tracks[0].id(), "a");
        assert_eq!(set.tracks[0].len(), 3);
        assert!((set.tracks[0].pos_m()[2] - Vec3::new(0.012, 0.92, 0.325)).norm() < 1e-12);
        assert_eq!(set.tracks[1].id(), "b");
        let m = "ID, T_S, z_m, y_m, x_m, note\nq,0.5,0.3,1.0,0.1,hello\n";
        let set = parse_csv(m).unwrap();
        assert_eq!(set.tracks[0].pos_m()[0], Vec3::new(0.1, 1.0, 0.3));
        assert_eq!(set.ignored_columns, vec!["note".to_string()]);
    }

    #[test]
    fn round_trips_with_and_without_spin() {
        let a = bouncing_track(
            "r1",
            Vec3::new(0.1, 1.2, 0.3),
            Vec3::new(0.3, -5.0, 1.0),
            80,
            0.008,
        );
        let b = bouncing_track(
            "r,2",
            Vec3::new(-0.2, 1.1, 0.25),
            Vec3::new(-0.1, -6.0, 0.5),
            60,
            0.008,
        );
        let text = write_csv(&[a.clone(), b.clone()]).unwrap();
        let back = parse_csv(&text).unwrap();
        assert_eq!(back.tracks, vec![a.clone(), b.clone()]);
        let spin: Vec<_> = (0..a.len())
            .map(|i| Vec3::new(1.0, -2.5 * i as f64, 1e-3))
            .collect();
        let s = Track::new("s", a.t_s().to_vec(), a.pos_m().to_vec(), Some(spin)).unwrap();
        let back = parse_csv(&write_csv(std::slice::from_ref(&s)).unwrap()).unwrap();
        assert_eq!(back.tracks, vec![s.clone()]);
        assert!(matches!(
            write_csv(&[s, a]),
            Err(TrackError::Invalid { .. })
        ));
    }

    fn line_of(text: &str) -> u64 {
        match parse_csv(text) {
            Err(TrackError::Line { line, .. }) => line,
            other => panic!("expected a line error, got {other:?}"),
        }
    }

    #[test]
    fn bad_lines_are_named() {
        let bad_number = GOOD.replace("11,960", "11,nine");
        assert_eq!(line_of(&bad_number), 3);
        let backwards = GOOD.replace("a,1.016", "a,1.004");
        assert_eq!(line_of(&backwards), 5);
        let nan = GOOD.replace("0,-1000", "0,NaN");
        assert_eq!(line_of(&nan), 4);
        let far = GOOD.replace("0,-1000", "0,-1000000");
        assert_eq!(line_of(&far), 4);
        let short = GOOD.replace("11,960,310", "11,960");
        assert_eq!(line_of(&short), 3);
        let no_id = GOOD.replace("b,2.000", ",2.000");
        assert_eq!(line_of(&no_id), 4);
        let neg_time = GOOD.replace("b,2.000", "b,-2.0");
        assert_eq!(line_of(&neg_time), 4);
        let spin = "id,t_s,x_m,y_m,z_m,wx_rad_s,wy_rad_s,wz_rad_s\na,0,0,1,0.3,1,2,3\na,0.01,0,1,0.3,1,2,1e9\n";
        assert_eq!(line_of(spin), 3);
    }

    #[test]
    fn bad_headers_and_empty_files() {
        for (text, what) in [
            ("shot_id,x_mm,y_mm,z_mm\n", "time"),
            ("t_s,x_mm,y_mm,z_mm\n", "id"),
            ("id,t_s,x_mm,y_mm\n", "z"),
            ("id,t_s,x_cm,y_mm,z_mm\n", "unit"),
            ("id,t_s,x_m,x_mm,y_mm,z_mm\n", "twice"),
            ("id,t_s,x_m,y_m,z_m,wx_rad_s\n", "spin"),
        ] {
            match parse_csv(text) {
                Err(TrackError::Header(e)) => assert!(e.contains(what), "{text}: {e}"),
                other => panic!("{text}: expected a header error, got {other:?}"),
            }
        }
        assert_eq!(parse_csv(""), Err(TrackError::Empty));
        assert_eq!(parse_csv("id,t_s,x_m,y_m,z_m\n"), Err(TrackError::Empty));
    }
}

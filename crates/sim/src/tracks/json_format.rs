//! The project's JSON track format (`docs/real-flights.md`):
//!
//! ```json
//! {
//!  "format": "pingpong-tracks",
//!  "version": 1,
//!  "tracks": [
//!   {"id": "shot_0001", "frames": [
//!    [1378.651, 0.13349, 1.23757, 0.3697],
//!    [1378.659, 0.13348, 1.20297, 0.3794]
//!   ]}
//!  ]
//! }
//! ```
//!
//! Each frame is `[t_s, x_m, y_m, z_m]`, or `[t_s, x_m, y_m, z_m, wx_rad_s, wy_rad_s,
//! wz_rad_s]` with spin (the same length throughout a track). SI units, times strictly
//! increasing within a track, ids unique. Every check runs while the file is read, so an
//! error names the line where it is found; [`write_json`] puts one frame per line.

use std::collections::HashSet;
use std::fmt;

use pingpong_core::math::Vec3;
use serde::Deserialize;
use serde::de::{self, SeqAccess, Visitor};

use super::{Track, TrackError, TrackSet, check_frame};

/// The `format` field of a JSON track file.
pub const JSON_FORMAT: &str = "pingpong-tracks";
/// The `version` field this loader reads.
pub const JSON_VERSION: u32 = 1;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: Format,
    version: Version,
    tracks: Tracks,
}

struct Format;
impl<'de> Deserialize<'de> for Format {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s == JSON_FORMAT {
            Ok(Format)
        } else {
            Err(de::Error::custom(format!(
                "format must be {JSON_FORMAT:?}, got {s:?}"
            )))
        }
    }
}

struct Version;
impl<'de> Deserialize<'de> for Version {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = u32::deserialize(d)?;
        if v == JSON_VERSION {
            Ok(Version)
        } else {
            Err(de::Error::custom(format!(
                "version {v} is not supported (this loader reads {JSON_VERSION})"
            )))
        }
    }
}

struct Frames {
    t: Vec<f64>,
    pos: Vec<Vec3<f64>>,
    spin: Option<Vec<Vec3<f64>>>,
}

/// One frame, checked against the frame before while it is read (so that serde_json's
/// position, hence the error's line, is the frame's own).
struct Row {
    prev_t: Option<f64>,
    width: Option<usize>,
    index: usize,
}

impl<'de> de::DeserializeSeed<'de> for Row {
    type Value = (f64, Vec3<f64>, Option<Vec3<f64>>);
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Row {
    type Value = (f64, Vec3<f64>, Option<Vec3<f64>>);
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a frame [t_s, x_m, y_m, z_m] or [t_s, x_m, y_m, z_m, wx, wy, wz]")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut v = [0.0f64; 7];
        let mut n = 0;
        while let Some(x) = seq.next_element::<f64>()? {
            if n == 7 {
                return Err(de::Error::custom(format!(
                    "frame {} has more than 7 values",
                    self.index
                )));
            }
            v[n] = x;
            n += 1;
            if n == 1
                && let Some(prev) = self.prev_t
                && x <= prev
            {
                return Err(de::Error::custom(format!(
                    "frame {}: time {x} s does not increase (frame before at {prev} s)",
                    self.index
                )));
            }
        }
        if !(n == 4 || n == 7) || self.width.is_some_and(|w| w != n) {
            return Err(de::Error::custom(format!(
                "frame {} has {n} values; frames have 4 (t, x, y, z) or 7 (with spin), \
                 the same in the whole track",
                self.index
            )));
        }
        let (t, p) = (v[0], Vec3::new(v[1], v[2], v[3]));
        let spin = (n == 7).then(|| Vec3::new(v[4], v[5], v[6]));
        check_frame(t, &p, spin.as_ref())
            .map_err(|e| de::Error::custom(format!("frame {}: {e}", self.index)))?;
        Ok((t, p, spin))
    }
}

impl<'de> Deserialize<'de> for Frames {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Frames;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a list of frames [t_s, x_m, y_m, z_m(, wx, wy, wz)]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Frames, A::Error> {
                let mut out = Frames {
                    t: Vec::new(),
                    pos: Vec::new(),
                    spin: None,
                };
                let mut width = None;
                loop {
                    let row = Row {
                        prev_t: out.t.last().copied(),
                        width,
                        index: out.t.len(),
                    };
                    let Some((t, p, spin)) = seq.next_element_seed(row)? else {
                        break;
                    };
                    width = Some(if spin.is_some() { 7 } else { 4 });
                    out.t.push(t);
                    out.pos.push(p);
                    if let Some(s) = spin {
                        out.spin.get_or_insert_with(Vec::new).push(s);
                    }
                }
                if out.t.is_empty() {
                    return Err(de::Error::custom("a track needs at least one frame"));
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V)
    }
}

struct Tracks(Vec<Track>);

/// One track `{"id": ..., "frames": [...]}`, its id checked against the ids before it as
/// soon as it is read.
struct TrackSeed<'a> {
    ids: &'a mut HashSet<String>,
}

impl<'de> de::DeserializeSeed<'de> for TrackSeed<'_> {
    type Value = Track;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Track, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for TrackSeed<'_> {
    type Value = Track;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a track {\"id\": ..., \"frames\": [...]}")
    }
    fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<Track, A::Error> {
        let mut id: Option<String> = None;
        let mut frames: Option<Frames> = None;
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "id" if id.is_none() => {
                    let v: String = map.next_value()?;
                    if !self.ids.insert(v.clone()) {
                        return Err(de::Error::custom(format!("track id {v:?} given twice")));
                    }
                    id = Some(v);
                }
                "frames" if frames.is_none() => frames = Some(map.next_value()?),
                "id" | "frames" => {
                    return Err(de::Error::custom(format!("duplicate field `{key}`")));
                }
                other => return Err(de::Error::unknown_field(other, &["id", "frames"])),
            }
        }
        let id = id.ok_or_else(|| de::Error::missing_field("id"))?;
        let f = frames.ok_or_else(|| de::Error::missing_field("frames"))?;
        Track::new(id, f.t, f.pos, f.spin).map_err(de::Error::custom)
    }
}

impl<'de> Deserialize<'de> for Tracks {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Tracks;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a list of tracks {\"id\": ..., \"frames\": [...]}")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Tracks, A::Error> {
                let mut out = Vec::new();
                let mut ids = HashSet::new();
                while let Some(t) = seq.next_element_seed(TrackSeed { ids: &mut ids })? {
                    out.push(t);
                }
                Ok(Tracks(out))
            }
        }
        d.deserialize_seq(V)
    }
}

/// Parses the JSON track format (see the module docs). All or nothing.
///
/// # Errors
/// [`TrackError::Line`] (serde_json's line of the fault) or [`TrackError::Empty`].
pub fn parse_json(text: &str) -> Result<TrackSet, TrackError> {
    let raw: RawFile = serde_json::from_str(text).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; the line goes into the error's field.
        let reason = match msg.rfind(" at line ") {
            Some(i) => format!("{} (column {})", &msg[..i], e.column()),
            None => msg,
        };
        TrackError::Line {
            line: e.line() as u64,
            reason,
        }
    })?;
    let (_, _) = (raw.format, raw.version);
    if raw.tracks.0.is_empty() {
        return Err(TrackError::Empty);
    }
    Ok(TrackSet {
        tracks: raw.tracks.0,
        ignored_columns: Vec::new(),
    })
}

/// Writes tracks in the JSON format, one frame per line, values in Rust's shortest
/// round-trip form ([`parse_json`] gives the same tracks back).
pub fn write_json(tracks: &[Track]) -> String {
    let mut s = format!(
        "{{\n \"format\": \"{JSON_FORMAT}\",\n \"version\": {JSON_VERSION},\n \"tracks\": ["
    );
    for (k, tr) in tracks.iter().enumerate() {
        let id = serde_json::to_string(tr.id()).unwrap_or_else(|_| "\"?\"".into());
        s.push_str(if k == 0 { "\n" } else { ",\n" });
        s.push_str(&format!("  {{\"id\": {id}, \"frames\": ["));
        for (i, (t, p)) in tr.t_s().iter().zip(tr.pos_m()).enumerate() {
            s.push_str(if i == 0 { "\n   [" } else { ",\n   [" });
            s.push_str(&format!("{t}, {}, {}, {}", p.x, p.y, p.z));
            if let Some(w) = tr.spin_rad_s().and_then(|w| w.get(i)) {
                s.push_str(&format!(", {}, {}, {}", w.x, w.y, w.z));
            }
            s.push(']');
        }
        s.push_str("\n  ]}");
    }
    s.push_str("\n ]\n}\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracks::test_util::bouncing_track;

    #[test]
    fn round_trips() {
        let a = bouncing_track(
            "a\"1",
            Vec3::new(0.1, 1.2, 0.3),
            Vec3::new(0.3, -5.0, 1.0),
            50,
            0.008,
        );
        let spin: Vec<_> = (0..a.len())
            .map(|i| Vec3::new(-30.0, 1e-9 * i as f64, 150.5))
            .collect();
        let b = Track::new("b", a.t_s().to_vec(), a.pos_m().to_vec(), Some(spin)).unwrap();
        let text = write_json(&[a.clone(), b.clone()]);
        assert_eq!(parse_json(&text).unwrap().tracks, vec![a, b]);
    }

    fn line_of(text: &str) -> (u64, String) {
        match parse_json(text) {
            Err(TrackError::Line { line, reason }) => (line, reason),
            other => panic!("expected a line error, got {other:?}"),
        }
    }

    const GOOD: &str = "{\n \"format\": \"pingpong-tracks\",\n \"version\": 1,\n \"tracks\": [\n  \
                        {\"id\": \"a\", \"frames\": [\n   [1.0, 0, 1, 0.3],\n   [1.01, 0, 0.95, 0.31]\n  ]},\n  \
                        {\"id\": \"b\", \"frames\": [\n   [2.0, 0, 1, 0.3],\n   [2.01, 0, 0.95, 0.31]\n  ]}\n ]\n}\n";

    #[test]
    fn bad_files_name_the_line() {
        assert_eq!(parse_json(GOOD).unwrap().tracks.len(), 2);
        let (l, r) = line_of(&GOOD.replace("[2.01, 0, 0.95", "[1.99, 0, 0.95"));
        assert_eq!(l, 11, "{r}");
        assert!(r.contains("frame 1"), "{r}");
        assert!(r.contains("does not increase"), "{r}");
        let (l, r) = line_of(&GOOD.replace("[1.01, 0, 0.95, 0.31]", "[1.01, 0, 0.95]"));
        assert_eq!(l, 7, "{r}");
        let (l, _) = line_of(&GOOD.replace("[1.01, 0, 0.95", "[1.01, 0, 950"));
        assert_eq!(l, 7);
        let (l, r) = line_of(&GOOD.replace("\"b\"", "\"a\""));
        assert_eq!(l, 9, "{r}");
        assert!(r.contains("twice"), "{r}");
        let (l, _) = line_of(&GOOD.replace("\"version\": 1", "\"version\": 2"));
        assert_eq!(l, 3);
        let (l, _) = line_of(&GOOD.replace("pingpong-tracks", "other"));
        assert_eq!(l, 2);
        let (l, _) = line_of(&GOOD.replace("\"frames\": [\n   [2.0", "\"frame\": [\n   [2.0"));
        assert_eq!(l, 9);
        let (l, _) = line_of(&GOOD.replace("0.95, 0.31]\n  ]}\n ]", "0.95, 0.31]\n  ]}\n "));
        assert!(l >= 13);
        let (l, _) = line_of(&GOOD.replace("[1.0, 0, 1, 0.3]", "[1.0, 0, 1, 1e999]"));
        assert_eq!(l, 6);
        let (l, r) = line_of(&GOOD.replace(
            "\"frames\": [\n   [2.0, 0, 1, 0.3],\n   [2.01, 0, 0.95, 0.31]\n  ]",
            "\"frames\": []",
        ));
        assert_eq!(l, 9, "{r}");
        let empty = "{\"format\": \"pingpong-tracks\", \"version\": 1, \"tracks\": []}";
        assert_eq!(parse_json(empty), Err(TrackError::Empty));
    }
}

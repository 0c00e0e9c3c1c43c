//! Why a track file or a track operation was refused.

/// Why a track file or a track operation was refused. File errors name the line (1-based,
/// the header is line 1 of a CSV file).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum TrackError {
    /// The file could not be read or written (the system's message).
    Io(String),
    /// Neither `.csv` nor `.json`.
    UnknownFormat(String),
    /// The CSV header lacks a column, repeats one, or names a unit that is not `_m`/`_mm`
    /// (or `_rad_s` for spin).
    Header(String),
    /// A line of the file is malformed or holds a bad value.
    Line {
        /// 1-based line number in the file.
        line: u64,
        /// What is wrong.
        reason: String,
    },
    /// The file holds no frame.
    Empty,
    /// A track violates an invariant (see [`super::Track::new`]).
    Invalid {
        /// The track's id.
        track: String,
        /// The frame (0-based within the track), when one is at fault.
        frame: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// Fewer usable bounces than the table fit needs, or a degenerate layout of them.
    TableFit(String),
}

impl core::fmt::Display for TrackError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TrackError::Io(e) => write!(f, "cannot access the track file: {e}"),
            TrackError::UnknownFormat(p) => {
                write!(f, "{p}: unknown track format (expected .csv or .json)")
            }
            TrackError::Header(e) => write!(f, "line 1 (header): {e}"),
            TrackError::Line { line, reason } => write!(f, "line {line}: {reason}"),
            TrackError::Empty => write!(f, "the file holds no frame"),
            TrackError::Invalid {
                track,
                frame: Some(i),
                reason,
            } => write!(f, "track {track:?}, frame {i}: {reason}"),
            TrackError::Invalid {
                track,
                frame: None,
                reason,
            } => write!(f, "track {track:?}: {reason}"),
            TrackError::TableFit(e) => write!(f, "cannot fit the table: {e}"),
        }
    }
}

impl std::error::Error for TrackError {}

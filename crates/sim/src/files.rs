//! The rules for the files a command reads and writes (`docs/simulator.md`, "Files").
//!
//! - **Inputs** are regular files of at most [`MAX_INPUT_BYTES`]: a device (`/dev/zero`), a
//!   FIFO or a directory is refused before anything is read, and nothing is read past the cap.
//! - **Outputs** are checked before any work is done ([`check_outputs`]): each is a regular
//!   file or a new file in an existing directory (not a directory, device or `''`), none is
//!   one of the inputs (also through another spelling or a link), and no two are the same.
//! - **Writing** goes to a temporary file in the output's own directory that is renamed into
//!   place when it is complete ([`AtomicFile`]): a failed or interrupted run leaves the old file
//!   (or none), never half a file.

use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files of the [`AtomicFile`]s alive now, for [`remove_temporaries`].
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes the temporary files of the outputs being written (an interrupt handler calls it
/// before the process exits, so that a Ctrl-C leaves no `.pingpong-*.tmp` behind).
pub fn remove_temporaries() {
    for p in live().drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

/// Largest input file, bytes (256 MiB: the 1000-state set is 0.4 MB, the 100 real flights
/// 0.3 MB).
pub const MAX_INPUT_BYTES: u64 = 256 * 1024 * 1024;

/// Why a file could not be used.
#[derive(Debug)]
pub enum FileError {
    /// Not a regular file (a directory, a device, a FIFO).
    NotRegular(PathBuf),
    /// Larger than [`MAX_INPUT_BYTES`].
    TooLarge(PathBuf, u64),
    /// An output is an input of the same run.
    SameAsInput {
        /// The output path as given.
        output: PathBuf,
        /// The input it is.
        input: PathBuf,
    },
    /// Two outputs of the run are the same file.
    SameOutput(PathBuf),
    /// An output path that cannot be a new or regular file (empty, no directory).
    BadOutput(PathBuf, &'static str),
    /// The operating system's error.
    Io(PathBuf, std::io::Error),
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::NotRegular(p) => write!(f, "{}: not a regular file", p.display()),
            FileError::TooLarge(p, n) => write!(
                f,
                "{}: {n} bytes, more than the {MAX_INPUT_BYTES} an input may have",
                p.display()
            ),
            FileError::SameAsInput { output, input } => write!(
                f,
                "{}: the output would overwrite the input {}",
                output.display(),
                input.display()
            ),
            FileError::SameOutput(p) => {
                write!(f, "{}: given as two outputs of the run", p.display())
            }
            FileError::BadOutput(p, why) => write!(f, "{:?}: {why}", p.display().to_string()),
            FileError::Io(p, e) => write!(f, "{}: {e}", p.display()),
        }
    }
}

impl std::error::Error for FileError {}

impl From<FileError> for std::io::Error {
    /// The OS error as it is; a broken rule as an `Other` error with its message (for the
    /// loaders whose error type carries an `io::Error`).
    fn from(e: FileError) -> Self {
        match e {
            FileError::Io(_, e) => e,
            other => std::io::Error::other(other.to_string()),
        }
    }
}

/// The text of an input file, checked as the module docs say.
///
/// # Errors
/// [`FileError::NotRegular`], [`FileError::TooLarge`], or [`FileError::Io`] (missing,
/// unreadable, not UTF-8).
pub fn read_input(path: &Path) -> Result<String, FileError> {
    let io = |e| FileError::Io(path.to_path_buf(), e);
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(FileError::NotRegular(path.to_path_buf()));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(FileError::TooLarge(path.to_path_buf(), meta.len()));
    }
    let f = File::open(path).map_err(io)?;
    let mut text = String::new();
    // The file may grow between the check and the read: never past the cap.
    f.take(MAX_INPUT_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(FileError::TooLarge(path.to_path_buf(), text.len() as u64));
    }
    Ok(text)
}

/// The file an output path names, resolved: the canonical path of an existing file, or the
/// canonical directory joined with the new file's name.
fn resolve_output(path: &Path) -> Result<PathBuf, FileError> {
    let bad = |why| FileError::BadOutput(path.to_path_buf(), why);
    if path.as_os_str().is_empty() {
        return Err(bad("an empty output path"));
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {
            std::fs::canonicalize(path).map_err(|e| FileError::Io(path.into(), e))
        }
        Ok(_) => Err(FileError::NotRegular(path.to_path_buf())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let name = path.file_name().ok_or_else(|| bad("not a file name"))?;
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            if !dir.is_dir() {
                return Err(bad("its directory does not exist"));
            }
            let dir = std::fs::canonicalize(dir).map_err(|e| FileError::Io(dir.into(), e))?;
            Ok(dir.join(name))
        }
        Err(e) => Err(FileError::Io(path.to_path_buf(), e)),
    }
}

/// Checks the outputs of a run against its inputs, before any work (module docs).
///
/// # Errors
/// The first output that breaks a rule.
pub fn check_outputs(inputs: &[&Path], outputs: &[&Path]) -> Result<(), FileError> {
    let ins: Vec<(PathBuf, &Path)> = inputs
        .iter()
        .filter_map(|p| std::fs::canonicalize(p).ok().map(|c| (c, *p)))
        .collect();
    let mut seen: Vec<PathBuf> = Vec::new();
    for out in outputs {
        let r = resolve_output(out)?;
        if let Some((_, input)) = ins.iter().find(|(c, _)| *c == r) {
            return Err(FileError::SameAsInput {
                output: out.to_path_buf(),
                input: input.to_path_buf(),
            });
        }
        if seen.contains(&r) {
            return Err(FileError::SameOutput(out.to_path_buf()));
        }
        seen.push(r);
    }
    Ok(())
}

/// An output written to a temporary file beside it and renamed into place by
/// [`commit`](Self::commit); dropped without a commit, the temporary file is removed.
pub struct AtomicFile {
    dest: PathBuf,
    /// `None` only after [`commit`](Self::commit) took it.
    tmp: Option<BufWriter<tempfile::NamedTempFile>>,
}

impl AtomicFile {
    /// A temporary file in `dest`'s directory.
    ///
    /// # Errors
    /// [`FileError::Io`] when the directory is not writable.
    pub fn create(dest: &Path) -> Result<Self, FileError> {
        let dir = match dest.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut b = tempfile::Builder::new();
        b.prefix(".pingpong-").suffix(".tmp");
        // A normal file's mode (0666 less the umask), not a temporary file's 0600.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            b.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let tmp = b
            .tempfile_in(dir)
            .map_err(|e| FileError::Io(dest.to_path_buf(), e))?;
        live().push(tmp.path().to_path_buf());
        Ok(Self {
            dest: dest.to_path_buf(),
            tmp: Some(BufWriter::new(tmp)),
        })
    }

    /// The output's path.
    pub fn path(&self) -> &Path {
        &self.dest
    }

    /// Flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// [`FileError::Io`] on a failed write or rename (the temporary file is removed).
    pub fn commit(mut self) -> Result<(), FileError> {
        let dest = self.dest.clone();
        let io = |e| FileError::Io(dest.clone(), e);
        let Some(w) = self.tmp.take() else {
            return Err(io(std::io::Error::other("already committed")));
        };
        let tmp_path = w.get_ref().path().to_path_buf();
        live().retain(|p| *p != tmp_path);
        let tmp = w.into_inner().map_err(|e| io(e.into_error()))?;
        tmp.as_file().sync_all().map_err(io)?;
        tmp.persist(&self.dest)
            .map_err(|e| FileError::Io(self.dest.clone(), e.error))?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    /// Without a commit the temporary file goes (tempfile removes it); forget it here.
    fn drop(&mut self) {
        if let Some(w) = &self.tmp {
            let tmp = w.get_ref().path().to_path_buf();
            live().retain(|p| *p != tmp);
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.tmp {
            Some(w) => w.write(buf),
            None => Err(std::io::Error::other("already committed")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.tmp {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> tempfile::TempDir {
        tempfile::tempdir().expect("temp dir")
    }

    #[test]
    fn inputs_must_be_regular_files() {
        assert!(matches!(
            read_input(Path::new("/dev/zero")),
            Err(FileError::NotRegular(_))
        ));
        let d = dir();
        assert!(matches!(
            read_input(d.path()),
            Err(FileError::NotRegular(_))
        ));
        assert!(matches!(
            read_input(&d.path().join("missing.json")),
            Err(FileError::Io(..))
        ));
        let f = d.path().join("a.json");
        std::fs::write(&f, "{}").expect("write");
        assert_eq!(read_input(&f).expect("read"), "{}");
    }

    #[test]
    fn an_output_may_not_be_an_input_or_a_device_or_nowhere() {
        let d = dir();
        let input = d.path().join("states.json");
        std::fs::write(&input, "[]").expect("write");
        let same = check_outputs(&[&input], &[&input]);
        assert!(
            matches!(same, Err(FileError::SameAsInput { .. })),
            "{same:?}"
        );
        // Another spelling of the same file.
        let other = d.path().join(".").join("states.json");
        assert!(matches!(
            check_outputs(&[&input], &[&other]),
            Err(FileError::SameAsInput { .. })
        ));
        assert!(matches!(
            check_outputs(&[], &[Path::new("/dev/null")]),
            Err(FileError::NotRegular(_))
        ));
        assert!(matches!(
            check_outputs(&[], &[d.path()]),
            Err(FileError::NotRegular(_))
        ));
        assert!(matches!(
            check_outputs(&[], &[Path::new("")]),
            Err(FileError::BadOutput(..))
        ));
        assert!(matches!(
            check_outputs(&[], &[&d.path().join("no/such/dir/out.json")]),
            Err(FileError::BadOutput(..))
        ));
        let out = d.path().join("out.json");
        assert!(matches!(
            check_outputs(&[], &[&out, &out]),
            Err(FileError::SameOutput(_))
        ));
        assert!(check_outputs(&[&input], &[&out]).is_ok());
    }

    #[test]
    fn an_output_appears_whole_or_not_at_all() {
        let d = dir();
        let out = d.path().join("out.json");
        std::fs::write(&out, "old").expect("write");
        {
            let mut f = AtomicFile::create(&out).expect("create");
            f.write_all(b"half").expect("write");
            // Dropped without a commit: the old file stays, no temporary file is left.
        }
        assert_eq!(std::fs::read_to_string(&out).expect("read"), "old");
        assert_eq!(std::fs::read_dir(d.path()).expect("dir").count(), 1);
        let mut f = AtomicFile::create(&out).expect("create");
        f.write_all(b"new").expect("write");
        f.commit().expect("commit");
        assert_eq!(std::fs::read_to_string(&out).expect("read"), "new");
        assert_eq!(std::fs::read_dir(d.path()).expect("dir").count(), 1);
    }
}

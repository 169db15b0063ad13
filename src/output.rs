//! Output files written atomically: a temporary file beside the target, then a rename, so a
//! reader never sees half a file and a failed run leaves the old file (or none).

use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file that cannot be written — or, from [`check_writable`], cannot be created —
/// naming the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write `{}`: {error}", path.display())]
pub struct OutputError {
    /// The file to be written, as the caller named it.
    pub path: PathBuf,
    /// What failed: creating, writing, syncing or renaming the temporary file (or creating the
    /// probe of [`check_writable`]); `InvalidInput` for a path without a file name,
    /// `IsADirectory` for a path that names a folder.
    pub error: std::io::Error,
}

/// Writes `bytes` to `path` atomically: into `.<name>.<pid>.tmp` in the same folder, synced to
/// disk, then renamed over `path`. On failure the temporary file is removed and `path` keeps its
/// old contents (or stays absent). A path without a file name (`/`, `..`) is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let fail = |error| OutputError {
        path: path.to_path_buf(),
        error,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| {
        fail(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(fail)
}

/// Fails early, before any work, if `path` cannot be created: its folder is missing or not
/// writable, or it names a folder.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let fail = |error| OutputError {
        path: path.to_path_buf(),
        error,
    };
    if path.is_dir() {
        return Err(fail(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a folder",
        )));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let probe = dir.join(format!(".comply-probe.{}.tmp", std::process::id()));
    std::fs::File::create(&probe).map_err(fail)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

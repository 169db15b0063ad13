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

/// How an output path is written.
enum Target {
    /// A regular file, or none yet: replaced atomically, at this path (a symbolic link's target,
    /// so the link stays a link).
    Replace(PathBuf),
    /// Something else that exists — a device such as `/dev/null`, a FIFO: written in place, since
    /// a rename would put a regular file where it was.
    InPlace,
}

/// Where writing `path` goes. A folder is refused.
fn target(path: &Path) -> std::io::Result<Target> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a folder",
        )),
        Ok(m) if m.is_file() => Ok(Target::Replace(std::fs::canonicalize(path)?)),
        Ok(_) => Ok(Target::InPlace),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // A dangling link is written as its target, relative to the link's folder.
            match std::fs::read_link(path) {
                Ok(to) => Ok(Target::Replace(folder_of(path).join(to))),
                Err(_) => Ok(Target::Replace(path.to_path_buf())),
            }
        }
        Err(e) => Err(e),
    }
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The longest file name (bytes) Linux and macOS file systems take.
const NAME_MAX: usize = 255;

/// A temporary name in `dir` whose length does not depend on the target's (a legal 250-byte file
/// name must not fail for its temporary's sake), unique in this process.
fn temporary_in(dir: &Path) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    dir.join(format!(".comply-{}-{n}.tmp", std::process::id()))
}

/// Writes `bytes` to `path`. A regular file (or a new one) is written atomically: into a
/// temporary file in the same folder, synced to disk, then renamed over `path` — through a
/// symbolic link to its target. On failure the temporary file is removed and `path` keeps its
/// old contents (or stays absent). A device or FIFO is written in place. A path without a file
/// name (`/`, `..`) or naming a folder is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes `content` over the device or FIFO at `path`, in place.
fn write_in_place(path: &Path, content: &Content) -> Result<(), OutputError> {
    std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .and_then(|mut f| content.write_to(&mut f).and_then(|()| f.flush()))
        .map_err(|error| OutputError {
            path: path.to_path_buf(),
            error,
        })
}

/// Writes several outputs of one command all or none: every regular file's bytes go into its
/// temporary first, devices (written in place, they cannot be staged) next, and only when all
/// that succeeded are the temporaries renamed into place. On failure no regular output is
/// changed.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), OutputError> {
    let contents: Vec<(&Path, Content)> = files
        .iter()
        .map(|&(path, bytes)| (path, Content::Bytes(bytes)))
        .collect();
    write_all_atomic_with(&contents)
}

/// What one output holds: bytes, or what a function writes (a large report serialised straight
/// into its temporary file rather than into memory first).
pub enum Content<'a> {
    /// These bytes.
    Bytes(&'a [u8]),
    /// What this writes into a buffered writer.
    Writer(&'a dyn Fn(&mut dyn Write) -> std::io::Result<()>),
}

impl Content<'_> {
    fn write_to(&self, f: &mut std::fs::File) -> std::io::Result<()> {
        match self {
            Content::Bytes(bytes) => f.write_all(bytes),
            Content::Writer(write) => {
                let mut buffered = std::io::BufWriter::with_capacity(1 << 20, &mut *f);
                write(&mut buffered)?;
                buffered.flush()
            }
        }
    }
}

/// [`write_all_atomic`] for contents given as bytes or as writers.
pub fn write_all_atomic_with(files: &[(&Path, Content)]) -> Result<(), OutputError> {
    let mut staged: Vec<(PathBuf, PathBuf, &Path)> = Vec::new();
    let mut in_place: Vec<(&Path, &Content)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, PathBuf, &Path)]| {
        for (tmp, _, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (path, content) in files {
        let path: &Path = path;
        let fail = |error| OutputError {
            path: path.to_path_buf(),
            error,
        };
        if path.file_name().is_none() {
            cleanup(&staged);
            return Err(fail(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a file name",
            )));
        }
        let dest = match target(path) {
            Ok(Target::Replace(dest)) => dest,
            Ok(Target::InPlace) => {
                in_place.push((path, content));
                continue;
            }
            Err(e) => {
                cleanup(&staged);
                return Err(fail(e));
            }
        };
        let tmp = temporary_in(folder_of(&dest));
        let written = std::fs::File::create(&tmp).and_then(|mut f| {
            content.write_to(&mut f)?;
            f.sync_all()
        });
        staged.push((tmp, dest, path));
        if let Err(e) = written {
            cleanup(&staged);
            return Err(fail(e));
        }
    }
    // Devices cannot be staged: written before any rename, so a full one changes no file.
    if let Err(e) = in_place
        .into_iter()
        .try_for_each(|(path, content)| write_in_place(path, content))
    {
        cleanup(&staged);
        return Err(e);
    }
    for (k, (tmp, dest, path)) in staged.iter().enumerate() {
        if let Err(error) = std::fs::rename(tmp, dest) {
            cleanup(&staged[k..]);
            return Err(OutputError {
                path: path.to_path_buf(),
                error,
            });
        }
    }
    Ok(())
}

/// Fails early, before any work, if `path` cannot be written: it names a folder, or its folder
/// (a link's target's folder) is missing or not writable. A device or FIFO is taken as it is.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let fail = |error| OutputError {
        path: path.to_path_buf(),
        error,
    };
    let Target::Replace(dest) = target(path).map_err(fail)? else {
        return Ok(());
    };
    if dest.file_name().is_some_and(|n| n.len() > NAME_MAX) {
        return Err(fail(std::io::Error::new(
            std::io::ErrorKind::InvalidFilename,
            format!("its file name is longer than {NAME_MAX} bytes"),
        )));
    }
    let probe = temporary_in(folder_of(&dest));
    std::fs::File::create(&probe).map_err(fail)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

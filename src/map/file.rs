//! The `.cmap` file (docs/design.md §8):
//!
//! ```text
//! offset  size  content
//!      0     4  magic `CMAP`
//!      4     4  format version, u32 little-endian (this build writes and reads 3; version 2 added the
//!                task fingerprint, version 3 the rollout command and each state's wrench cone)
//!      8     8  body length in bytes, u64 little-endian
//!     16     n  body: the `MapBody`, postcard
//!   16+n     4  CRC-32 (IEEE) of bytes 0 … 16+n, u32 little-endian
//! ```
//!
//! The checksum is CRC-32 from `crc32fast` (the implementation flate2 and zip use): it detects
//! every error burst up to 32 bits — any corrupted byte — and accidental damage beyond that with
//! probability 1 − 2⁻³²; a map file needs no protection against a malicious writer. The stored
//! length tells truncation from corruption. After a good checksum the body is decoded and every
//! index checked ([`MapBody::check`]), so no file can make a query panic. Writes are atomic
//! (temporary file + rename), so a reader never sees half a map.

use super::table::{ComplianceMap, MapBody};
use crate::output::{OutputError, write_atomic};
use std::path::{Path, PathBuf};

/// The first four bytes of every `.cmap` file.
pub const MAGIC: [u8; 4] = *b"CMAP";
/// The format version this build writes and reads. Bump it when [`MapBody`] changes.
pub const FORMAT_VERSION: u32 = 3;
const HEADER: usize = 16;
const TRAILER: usize = 4;

/// What is wrong with a map file's bytes.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum MapProblem {
    /// The bytes are empty or do not start with [`MAGIC`].
    #[error("it is not a compliance map (it does not start with `CMAP`)")]
    NotAMap,
    /// A format version above [`FORMAT_VERSION`]: written by a later comply.
    #[error(
        "it has format version {found}, newer than this comply reads (version {supported}); update comply or rebuild the map"
    )]
    FutureVersion {
        /// The version in the file.
        found: u32,
        /// [`FORMAT_VERSION`], the one this build reads.
        supported: u32,
    },
    /// A format version below [`FORMAT_VERSION`], which this build no longer reads.
    #[error(
        "it has format version {found}, which no comply writes (this one reads version {supported})"
    )]
    UnknownVersion {
        /// The version in the file.
        found: u32,
        /// [`FORMAT_VERSION`], the one this build reads.
        supported: u32,
    },
    /// The file ends before its header does, or before the end its header announces.
    #[error("it is truncated: {found} bytes of the {expected} written")]
    Truncated {
        /// The file's length (bytes).
        found: u64,
        /// The length the header announces (header, body and checksum), or the smallest map
        /// file, 20 bytes, when the header itself is cut short.
        expected: u64,
    },
    /// The file runs on past the end its header announces.
    #[error("it has {extra} unexpected bytes after the end of the map")]
    TrailingBytes {
        /// The bytes beyond that end.
        extra: u64,
    },
    /// The stored CRC-32 does not match the header and body: the file is damaged.
    #[error(
        "it is corrupt: its checksum {stored:08x} does not match its contents ({computed:08x})"
    )]
    Checksum {
        /// The CRC-32 in the file's last four bytes.
        stored: u32,
        /// The CRC-32 of the header and body as read.
        computed: u32,
    },
    /// The checksum matches but the body does not decode as a [`MapBody`] or fails
    /// [`MapBody::check`]; the reason.
    #[error("it is corrupt: {0}")]
    Malformed(String),
}

/// A map file that cannot be read, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum MapFileError {
    /// The file cannot be read.
    #[error("cannot read the map `{}`: {error}", path.display())]
    Io {
        /// The map file, as the caller named it.
        path: PathBuf,
        /// Why reading it failed.
        error: std::io::Error,
    },
    /// The file was read, but its bytes are no map this build can use.
    #[error("`{}`: {problem}", path.display())]
    Bad {
        /// The map file, as the caller named it.
        path: PathBuf,
        /// What is wrong with its bytes.
        problem: MapProblem,
    },
}

/// `N` bytes as an array, for `from_le_bytes`; `bytes` is exactly `N` long (its slice is cut so).
fn le<const N: usize>(bytes: &[u8]) -> [u8; N] {
    let mut a = [0; N];
    a.copy_from_slice(bytes);
    a
}

/// The bytes of a `.cmap` file for `body`.
#[allow(
    clippy::expect_used,
    reason = "postcard fails only on types it cannot express (maps with non-string keys, unsized sequences); a map body has none"
)]
pub fn encode(body: &MapBody) -> Vec<u8> {
    let payload = postcard::to_allocvec(body).expect("postcard serialises every map body");
    let mut out = Vec::with_capacity(HEADER + payload.len() + TRAILER);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// The map body in a `.cmap` file's bytes, checked.
pub fn decode(bytes: &[u8]) -> Result<MapBody, MapProblem> {
    let len = bytes.len() as u64;
    if bytes.len() < MAGIC.len() {
        return Err(if MAGIC.starts_with(bytes) && !bytes.is_empty() {
            MapProblem::Truncated {
                found: len,
                expected: (HEADER + TRAILER) as u64,
            }
        } else {
            MapProblem::NotAMap
        });
    }
    if bytes[..4] != MAGIC {
        return Err(MapProblem::NotAMap);
    }
    if bytes.len() < HEADER {
        return Err(MapProblem::Truncated {
            found: len,
            expected: (HEADER + TRAILER) as u64,
        });
    }
    let version = u32::from_le_bytes(le(&bytes[4..8]));
    if version > FORMAT_VERSION {
        return Err(MapProblem::FutureVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    if version != FORMAT_VERSION {
        return Err(MapProblem::UnknownVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let body_len = u64::from_le_bytes(le(&bytes[8..16]));
    let expected = body_len.saturating_add((HEADER + TRAILER) as u64);
    if len < expected {
        return Err(MapProblem::Truncated {
            found: len,
            expected,
        });
    }
    if len > expected {
        return Err(MapProblem::TrailingBytes {
            extra: len - expected,
        });
    }
    let end = HEADER + body_len as usize;
    let stored = u32::from_le_bytes(le(&bytes[end..]));
    let computed = crc32fast::hash(&bytes[..end]);
    if stored != computed {
        return Err(MapProblem::Checksum { stored, computed });
    }
    let body: MapBody = postcard::from_bytes(&bytes[HEADER..end])
        .map_err(|e| MapProblem::Malformed(format!("the body does not decode ({e})")))?;
    body.check().map_err(MapProblem::Malformed)?;
    Ok(body)
}

/// Reads and indexes the map at `path`.
pub fn read_map(path: &Path) -> Result<ComplianceMap, MapFileError> {
    let bytes = crate::input::read_bounded(path, crate::input::MAX_MAP_BYTES, "a map").map_err(
        |error| MapFileError::Io {
            path: path.to_path_buf(),
            error,
        },
    )?;
    let body = decode(&bytes).map_err(|problem| MapFileError::Bad {
        path: path.to_path_buf(),
        problem,
    })?;
    Ok(ComplianceMap::new(body))
}

/// Writes `map` to `path` atomically.
pub fn write_map(path: &Path, map: &ComplianceMap) -> Result<(), OutputError> {
    write_atomic(path, &encode(map.body()))
}

impl ComplianceMap {
    /// Reads, checks and indexes the `.cmap` file at `path`.
    pub fn read(path: impl AsRef<Path>) -> crate::Result<ComplianceMap> {
        Ok(read_map(path.as_ref())?)
    }

    /// Writes the map to `path` atomically (a temporary file beside it, then a rename).
    pub fn write(&self, path: impl AsRef<Path>) -> crate::Result<()> {
        Ok(write_map(path.as_ref(), self)?)
    }
}

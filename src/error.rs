//! The one error type of the library: every fallible façade call returns [`Error`].
//!
//! Messages are one sentence that names what is wrong and where — the task file's key and line,
//! the map or report file — and never a command-line flag: the same words serve the binary, a
//! Python notebook and a C controller. [`Error::is_bad_input`] tells the caller's fault (exit
//! code 2 in the binary) from comply's own (exit code 1).

use crate::gpu::GpuError;
use crate::map::MapFileError;
use crate::merge::MergeError;
use crate::output::OutputError;
use crate::task::TaskError;

/// Why a library call failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The task file (or text) is invalid, or sampling showed it cannot work (nothing touched,
    /// an unreachable goal): the message names the file, line and key.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A `.cmap` file cannot be read or is damaged.
    #[error(transparent)]
    MapFile(#[from] MapFileError),
    /// Reports that do not merge into one run.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// The GPU path could not run. Not its error's `source`: the message holds it already, and
    /// a chain printed whole (`{:#}`) would repeat it.
    #[error("sampling on the GPU: {0}")]
    Gpu(GpuError),
    /// Any other input that cannot be used: a report, a map that does not fit the task, an
    /// option out of range.
    #[error("{0}")]
    BadInput(String),
    /// Something that should not happen whatever the input (a serialiser failing, a solver
    /// broken): comply's fault.
    #[error("{0}")]
    Internal(String),
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl From<GpuError> for Error {
    fn from(e: GpuError) -> Self {
        Error::Gpu(e)
    }
}

impl Error {
    /// An [`Error::BadInput`] with this sentence.
    pub fn bad_input(message: impl Into<String>) -> Self {
        Error::BadInput(message.into())
    }

    /// Whether the caller can fix it by changing the input (a task key, a file, an option);
    /// `false` for comply's own failures and for a GPU device that breaks while running.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Error::Task(_)
            | Error::Output(_)
            | Error::MapFile(_)
            | Error::Merge(_)
            | Error::BadInput(_) => true,
            Error::Gpu(e) => matches!(
                e,
                GpuError::NoAdapter(_) | GpuError::Unsupported(_) | GpuError::TableFull { .. }
            ),
            Error::Internal(_) => false,
        }
    }
}

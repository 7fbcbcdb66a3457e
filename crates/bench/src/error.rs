//! The one error type of the bench crate, naming the folder, file, option or program concerned.

/// Why a benchmark could not run or report.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A suite folder that cannot be listed or holds no problem, or a problem without a domain.
    #[error("{path}: {message}")]
    Suite { path: String, message: String },
    /// An option out of its range (a zero size, a negative time, no threads).
    #[error("{option}: {message}")]
    Option {
        option: &'static str,
        message: String,
    },
    /// A file or folder the benchmark needs could not be created, read or resolved.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    /// A child process could not be started or measured.
    #[error("{program}: {message}")]
    Process { program: String, message: String },
    /// A CPU clock could not be read.
    #[error("{clock}: {message}")]
    Clock {
        clock: &'static str,
        message: String,
    },
    /// The report could not be written (a closed or full output).
    #[error("writing the report: {0}")]
    Output(String),
    /// The learning benchmark's own scripted demonstration failed: a bug, never the user's.
    #[error("the learning benchmark's demonstration: {0}")]
    Demonstration(String),
    /// The study refused its configuration or failed.
    #[error("study: {0}")]
    Study(String),
    /// The one-thread and the parallel study wrote different files.
    #[error("the 1-thread and {threads}-thread studies wrote different files: parallelism broke determinism")]
    Nondeterministic { threads: usize },
    /// A benchmark that needs APIs this platform does not have.
    #[error("{0}")]
    Unsupported(&'static str),
}

impl Error {
    /// An error of the report's output.
    pub(crate) fn output(error: std::io::Error) -> Error {
        Error::Output(error.to_string())
    }

    /// An error of reading, creating or resolving `path`.
    pub(crate) fn io(path: impl std::fmt::Display, error: impl std::fmt::Display) -> Error {
        Error::Io {
            path: path.to_string(),
            message: error.to_string(),
        }
    }
}

//! The crate's error type: every fallible operation returns [`Result`].
//!
//! Variants carry enough context (file, line, frame, expected and found) for a
//! user to fix the input without reading the code.

use std::path::PathBuf;

/// Everything that can go wrong in primtrack's library code.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A BVH text could not be parsed.
    #[error("{source_name}:{line}:{column}: {message}")]
    BvhParse {
        /// File path, or a name such as `<input>` for text without a file.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// 1-based column (in bytes).
        column: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// A file could not be read or written.
    // The message says the I/O error too, for whoever prints only it; a
    // reporter that prints the chain should skip a cause already said (as
    // `primtrack`'s does).
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A value a user supplied is out of range or inconsistent.
    #[error("{0}")]
    Invalid(String),
    /// A data file exists but its contents are not what was expected.
    #[error("{path}: {message}")]
    Format {
        /// The file involved.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An image file could not be decoded or encoded.
    #[error("{path}: {message}")]
    Image {
        /// The file involved.
        path: PathBuf,
        /// What the decoder or encoder said.
        message: String,
    },
    /// One frame of a sequence failed; `source` says how.
    // The message says the cause too, as for `Io`.
    #[error("frame {index}: {source}")]
    Frame {
        /// The frame's index (from 0).
        index: usize,
        /// What went wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// A numerical decomposition did not converge.
    #[error("decomposition of a {rows}x{cols} matrix did not converge")]
    NoConvergence {
        /// Rows of the matrix.
        rows: usize,
        /// Columns of the matrix.
        cols: usize,
    },
}

/// Shorthand for results in this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// An [`Error::Invalid`] from anything printable.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// An [`Error::Format`] for a file.
    pub fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Format {
            path: path.into(),
            message: message.into(),
        }
    }
}

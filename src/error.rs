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
    /// An image size the crate does not handle, typed so that a caller can
    /// tell it from other bad input (and, say, offer a smaller size).
    #[error("image size {width}x{height} {limit}")]
    ImageSize {
        /// Width asked for (pixels).
        width: usize,
        /// Height asked for (pixels).
        height: usize,
        /// The bound it breaks.
        limit: SizeLimit,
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

/// The bound an [`Error::ImageSize`] breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SizeLimit {
    /// Each side must be 1 to this many pixels.
    Side(usize),
    /// The image may have at most this many pixels.
    Pixels(usize),
}

impl std::fmt::Display for SizeLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SizeLimit::Side(n) => write!(f, "is out of range (1..={n} per side)"),
            SizeLimit::Pixels(n) => write!(f, "has more than {n} pixels (8K video)"),
        }
    }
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

    /// Whether this is a file that does not exist (an [`Error::Io`] of kind
    /// `NotFound`, or a frame that failed so), as opposed to one that could
    /// not be read.
    pub fn is_not_found(&self) -> bool {
        match self {
            Error::Io { source, .. } => source.kind() == std::io::ErrorKind::NotFound,
            Error::Frame { source, .. } => source.is_not_found(),
            _ => false,
        }
    }

    /// An [`Error::Format`] for a file.
    pub fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Format {
            path: path.into(),
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_is_told_from_an_unreadable_one() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("absent.png");
        let e = crate::imgproc::Mask::read(&missing).unwrap_err();
        assert!(e.is_not_found(), "{e:?}");
        let framed = Error::Frame {
            index: 3,
            source: Box::new(e),
        };
        assert!(framed.is_not_found());
        assert!(std::error::Error::source(&framed).is_some());
        let junk = dir.path().join("junk.png");
        std::fs::write(&junk, b"not a png").unwrap();
        assert!(
            !crate::imgproc::Mask::read(&junk)
                .unwrap_err()
                .is_not_found()
        );
    }
}

//! Errors of the UFF reader and writer: every read error names the file, the
//! dataset number and the 1-based line where the problem was found.

use thiserror::Error;

/// What can go wrong reading or writing a Universal File Format file.
#[derive(Debug, Error)]
pub enum UffError {
    /// The file could not be opened or read.
    #[error("cannot read uff file `{path}`")]
    Io {
        /// Path of the file.
        path: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A record of a dataset could not be parsed.
    #[error("dataset {dataset} at line {line}: {message}, in `{file}`")]
    Parse {
        /// Name of the file (or the name given to `read_bytes`).
        file: String,
        /// Dataset number (0 when the dataset number itself is unreadable).
        dataset: u32,
        /// 1-based line number of the offending record.
        line: usize,
        /// What was wrong, lowercase.
        message: String,
    },
    /// The file ended inside a dataset: no closing `-1` delimiter, or a 58b
    /// binary block shorter than its header announces.
    #[error("dataset {dataset} starting at line {line} is not terminated (file truncated?), in `{file}`")]
    Truncated {
        /// Name of the file.
        file: String,
        /// Dataset number.
        dataset: u32,
        /// 1-based line of the dataset's opening `-1`.
        line: usize,
    },
    /// The input holds no `-1` delimited dataset at all.
    #[error("no uff dataset found in `{file}`")]
    NoDatasets {
        /// Name of the file.
        file: String,
    },
    /// The data to write is inconsistent (e.g. a mode with the wrong number of values).
    #[error("cannot write uff: {0}")]
    Invalid(String),
    /// Writing to the output failed.
    #[error("cannot write uff output")]
    Write(#[source] std::io::Error),
}

impl UffError {
    /// Builds a [`UffError::Parse`].
    pub(crate) fn parse(file: &str, dataset: u32, line: usize, message: impl Into<String>) -> Self {
        UffError::Parse {
            file: file.to_string(),
            dataset,
            line,
            message: message.into(),
        }
    }
}

//! Errors of the project's JSON data files, in one type shared by every
//! reader: each names the file, and where it can the JSON path
//! (`connections[3].stiffness.series[1]`) and what is wrong. Problems are
//! collected before failing, so one message lists them all.

use std::fmt;
use std::path::PathBuf;

/// One thing wrong with a model file, at a JSON path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// JSON path of the offending value, e.g. `bodies[2].inertia`.
    pub path: String,
    /// What is wrong, lowercase.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

/// Why a data file (a model, measured modes, a node map) could not be
/// read, checked or written: the file, the JSON path where known, and what
/// is wrong. Each area's error uses it as its file errors.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read or written.
    #[error("cannot access `{path}`")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The text is not JSON, or a value has the wrong JSON type.
    #[error("`{file}`: {path}{message} (line {line}, column {column})")]
    Syntax {
        /// File name as given by the user.
        file: String,
        /// JSON path reached when the error happened, with a trailing ": "
        /// (empty at the top).
        path: String,
        /// serde's description.
        message: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// The file parsed but breaks rules of the format; all problems listed.
    #[error("`{file}`: {} problem{} found:\n{}", problems.len(), if problems.len() == 1 { "" } else { "s" }, list(problems))]
    Invalid {
        /// File name as given by the user.
        file: String,
        /// Every problem found, in file order.
        problems: Vec<Problem>,
    },
}

fn list(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

impl FileError {
    /// The `Io` error of `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        FileError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The `Syntax` error of `file` at what [`parse_json_at_path`] found.
    pub fn syntax(file: &str, s: JsonSyntax) -> Self {
        FileError::Syntax {
            file: file.to_string(),
            path: s.path,
            message: s.message,
            line: s.line,
            column: s.column,
        }
    }

    /// The `Invalid` error of `file` listing `problems`.
    pub fn invalid(file: &str, problems: Vec<Problem>) -> Self {
        FileError::Invalid {
            file: file.to_string(),
            problems,
        }
    }

    /// The problems of an `Invalid` error (empty for other kinds).
    pub fn problems(&self) -> &[Problem] {
        match self {
            FileError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}

/// Where and why a JSON text did not parse into the expected shape: the
/// JSON path reached (with a trailing `": "`, empty at the top), serde's
/// description without its position, and the 1-based line and column.
/// [`FileError::syntax`] turns it into the `Syntax` error of a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JsonSyntax {
    /// JSON path reached, e.g. `bodies[2].mass: `.
    pub path: String,
    /// What serde found wrong.
    pub message: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

/// Parses JSON text into `T`, reporting a failure with the JSON path it
/// reached (serde_path_to_error) as well as its line and column.
pub fn parse_json_at_path<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, JsonSyntax> {
    // Tracking the path costs about as much as the parse itself (an 11 MB
    // model of 10 000 bodies), and is only needed to explain a failure: a
    // text that parses is parsed once, plainly.
    if let Ok(value) = serde_json::from_str(text) {
        return Ok(value);
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        JsonSyntax {
            path: if path == "." || path.is_empty() {
                String::new()
            } else {
                format!("{path}: ")
            },
            message: inner
                .to_string()
                .split(" at line ")
                .next()
                .unwrap_or_default()
                .to_string(),
            line: inner.line(),
            column: inner.column(),
        }
    })
}

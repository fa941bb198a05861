//! Reading and writing model files. Saving is atomic (a temporary file in
//! the same folder, then a rename), so a crash never leaves half a file.

use std::io::Write;
use std::path::Path;

use super::error::ModelError;
use super::raw::RawModel;
use super::types::{Floor, Model};
use super::validate::validate;

/// A model as loaded: the checked model, the file as written (kept for
/// lossless saving and editing), and the warnings of validation.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The checked model the solver uses.
    pub model: Model,
    /// The file as written; edits apply here and are checked again.
    pub raw: RawModel,
    /// What is legal but probably unintended (a body nothing holds, …).
    pub warnings: Vec<String>,
}

/// Reads and checks a model file.
pub fn load(path: &Path) -> Result<Loaded, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, &path.display().to_string())
}

/// Parses and checks model text; `file` names it in messages.
pub fn parse(text: &str, file: &str) -> Result<Loaded, ModelError> {
    let raw = parse_raw(text, file)?;
    let (model, warnings) = validate(&raw, file)?;
    Ok(Loaded {
        model,
        raw,
        warnings,
    })
}

/// Parses model text into the file as written, without the format's
/// checks (JSON syntax and field types only).
pub fn parse_raw(text: &str, file: &str) -> Result<RawModel, ModelError> {
    super::error::parse_json_at_path(text).map_err(|s| ModelError::Syntax {
        file: file.to_string(),
        path: s.path,
        message: s.message,
        line: s.line,
        column: s.column,
    })
}

/// The file text of a raw model: pretty JSON with a final newline.
pub fn to_json(raw: &RawModel) -> String {
    let mut s = serde_json::to_string_pretty(raw).unwrap_or_default();
    s.push('\n');
    s
}

/// Writes a model file atomically: the old file stays whole until the new
/// one is complete on disk.
pub fn save(raw: &RawModel, path: &Path) -> Result<(), ModelError> {
    write_atomic(path, to_json(raw).as_bytes())
}

/// Writes bytes to `path` through a temporary file in the same folder and a
/// rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelError> {
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// The floor condition named on a command line (`free`, `as_modeled`,
/// `bolted`, `compliant`); `compliant` uses the model file's own floor
/// stiffness and fails when it has none.
pub fn parse_floor_override(name: &str, model: &Model) -> Result<Floor, ModelError> {
    let problem = |m: String| ModelError::Invalid {
        file: "--floor".into(),
        problems: vec![super::Problem {
            path: String::new(),
            message: m,
        }],
    };
    match name {
        "as_modeled" => Ok(Floor::AsModeled),
        "free" => Ok(Floor::Free),
        "bolted" => Ok(Floor::Bolted),
        "compliant" => match &model.floor {
            Floor::Compliant(f) => Ok(Floor::Compliant(f.clone())),
            _ => Err(problem(format!(
                "`compliant` needs the floor's stiffness, and model `{}` has none (add \"floor\": {{\"condition\": \"compliant\", \"stiffness\": {{\"diagonal\": [kx, ky, kz]}}}})",
                model.name
            ))),
        },
        other => Err(problem(format!("unknown floor condition `{other}` (expected free, as_modeled, bolted or compliant)"))),
    }
}

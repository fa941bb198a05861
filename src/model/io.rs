//! Reading and writing model files. Saving is atomic (a temporary file in
//! the same folder, then a rename), so a crash never leaves half a file.

use std::path::Path;

use super::error::ModelError;
use super::raw::RawModel;
use super::types::{Floor, Model};
use super::validate::validate;
use super::vocab::FloorCondition;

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
    // A large file's records are read on every core; a failure is read
    // again below, on one thread, to name where it is.
    if text.len() >= PARALLEL_PARSE_BYTES {
        if let Some(raw) = super::raw_de::parse_parallel(text) {
            return Ok(raw);
        }
    }
    super::error::parse_json_at_path(text).map_err(|s| {
        // Where the text is JSON, name the body or connection by its name
        // and a misspelt key by what it was probably meant to be.
        let doc = serde_json::from_str::<serde_json::Value>(text).ok();
        let at = s.path.trim_end_matches(": ");
        let mut message = doc
            .as_ref()
            .and_then(|d| super::names::explain_missing_field(d, at, &s.message))
            .unwrap_or(s.message);
        if let Some(who) = doc
            .as_ref()
            .and_then(|d| super::names::subject_in_value(d, at))
        {
            message = format!("{who}: {message}");
        }
        ModelError::Syntax {
            file: file.to_string(),
            path: s.path,
            message,
            line: s.line,
            column: s.column,
        }
    })
}

/// Text length from which a model file is parsed on every core (about
/// 250 bodies and connections).
const PARALLEL_PARSE_BYTES: usize = 64 * 1024;

/// The file text of a raw model: pretty JSON with a final newline. An
/// error is returned, never an empty text that a save would write.
pub fn to_json(raw: &RawModel) -> Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(raw)?;
    s.push('\n');
    Ok(s)
}

/// Writes a model file atomically ([`crate::files::write_atomic`]): the old
/// file stays whole until the new one is complete on disk.
pub fn save(raw: &RawModel, path: &Path) -> Result<(), ModelError> {
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    let text = to_json(raw).map_err(|e| io(std::io::Error::other(e)))?;
    crate::files::write_atomic(path, text.as_bytes()).map_err(io)
}

/// Loads a model file and, when a floor condition is given (the commands'
/// `--floor`), puts the model under it; every command that takes a model
/// and `--floor` loads it through here.
pub fn load_with_floor(path: &Path, floor: Option<FloorCondition>) -> Result<Loaded, ModelError> {
    let mut loaded = load(path)?;
    if let Some(f) = floor {
        let floor = parse_floor_override(f, &loaded.model)?;
        loaded.model = loaded.model.with_floor(floor);
    }
    Ok(loaded)
}

/// The floor of a condition named on a command line; `compliant` uses the
/// model file's own floor stiffness and fails when it has none.
pub fn parse_floor_override(condition: FloorCondition, model: &Model) -> Result<Floor, ModelError> {
    let problem = |m: String| ModelError::Invalid {
        file: "--floor".into(),
        problems: vec![super::Problem {
            path: String::new(),
            message: m,
        }],
    };
    match condition {
        FloorCondition::AsModeled => Ok(Floor::AsModeled),
        FloorCondition::Free => Ok(Floor::Free),
        FloorCondition::Bolted => Ok(Floor::Bolted),
        FloorCondition::Compliant => match &model.floor {
            Floor::Compliant(f) => Ok(Floor::Compliant(f.clone())),
            _ => Err(problem(format!(
                "`compliant` needs the floor's stiffness, and model `{}` has none (add \"floor\": {{\"condition\": \"compliant\", \"stiffness\": {{\"diagonal\": [kx, ky, kz]}}}})",
                model.name
            ))),
        },
    }
}

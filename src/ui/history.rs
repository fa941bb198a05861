//! Undo and redo over edits of the model file as written. Each step keeps
//! the whole [`RawModel`] from before the edit (models are small); the
//! frames of one slider drag are one step: edits with the same key in a row
//! merge until [`History::seal`] is called (at the start of each drag).

use crate::model::RawModel;

/// One undoable state with the words of the edit that left it.
#[derive(Debug, Clone)]
struct Step {
    raw: RawModel,
    label: String,
}

/// The undo and redo stacks.
#[derive(Debug, Clone, Default)]
pub struct History {
    undo: Vec<Step>,
    redo: Vec<Step>,
    /// Key of the edit that may still merge with the next one.
    open_key: Option<String>,
}

/// How many steps are kept.
const MAX_STEPS: usize = 500;

impl History {
    /// Records that `before` is being replaced by an edit named `label`;
    /// consecutive edits with the same `key` merge into one step.
    pub fn record(&mut self, before: &RawModel, label: &str, key: Option<&str>) {
        self.redo.clear();
        if key.is_some() && key == self.open_key.as_deref() && !self.undo.is_empty() {
            return;
        }
        self.undo.push(Step {
            raw: before.clone(),
            label: label.to_string(),
        });
        if self.undo.len() > MAX_STEPS {
            self.undo.remove(0);
        }
        self.open_key = key.map(str::to_string);
    }

    /// Ends merging: the next edit starts a new step.
    pub fn seal(&mut self) {
        self.open_key = None;
    }

    /// Steps back: returns the earlier state, keeping `current` for redo.
    pub fn undo(&mut self, current: &RawModel) -> Option<RawModel> {
        let step = self.undo.pop()?;
        self.redo.push(Step {
            raw: current.clone(),
            label: step.label,
        });
        self.open_key = None;
        Some(step.raw)
    }

    /// Steps forward again.
    pub fn redo(&mut self, current: &RawModel) -> Option<RawModel> {
        let step = self.redo.pop()?;
        self.undo.push(Step {
            raw: current.clone(),
            label: step.label,
        });
        self.open_key = None;
        Some(step.raw)
    }

    /// The label of the step undo would revert.
    pub fn undo_label(&self) -> Option<&str> {
        self.undo.last().map(|s| s.label.as_str())
    }

    /// The label of the step redo would re-apply.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }

    /// Forgets everything (a new file was opened).
    pub fn clear(&mut self) {
        *self = History::default();
    }
}

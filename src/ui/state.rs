//! The app's state without any window: the document being edited (the
//! model file as written, its path, undo history), the solver (the worker
//! thread, or inline for tests), the last good solution, the view settings
//! and the sweep trace of the last slider. The panels read and change it;
//! the window loop only drives it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::model::{self, Loaded, RawModel};
use crate::render::{Camera, Layers, Scene, ViewPreset};
use crate::worker::{run_solve, Outcome, Request, SolveRequest, Solved, Waker, Worker};

use super::edit::Param;
use super::history::History;
use super::measurement::Measurement;

/// The built-in example model, shown when the app starts without a file.
pub const EXAMPLE_JSON: &str = include_str!("../../models/dmm.json");

/// Where solves run.
pub enum Solver {
    /// On the `"solver"` thread (the app).
    Thread(Worker),
    /// On the calling thread, at once (tests: results are there as soon as
    /// the edit returns).
    Inline,
}

/// The file being edited.
#[derive(Debug, Clone)]
pub struct Document {
    /// The model as edited.
    pub raw: RawModel,
    /// The model as in the file (loaded or last saved): the reference for
    /// reset, ranges and "unsaved edits".
    pub file: RawModel,
    /// Where it lives; `None` for the built-in example.
    pub path: Option<PathBuf>,
    /// Name for messages (`dmm.json`, `built-in example`).
    pub file_name: String,
}

impl Document {
    /// Whether the model differs from the file.
    pub fn dirty(&self) -> bool {
        self.raw != self.file
    }

    /// Where edits are autosaved: `FILE.autosave.json` beside the file, or
    /// in the temporary folder for the built-in example.
    pub fn autosave_path(&self) -> PathBuf {
        match &self.path {
            Some(p) => {
                let stem = p
                    .file_stem()
                    .map_or("model".into(), |s| s.to_string_lossy().into_owned());
                p.with_file_name(format!("{stem}.autosave.json"))
            }
            None => std::env::temp_dir().join("modescope-example.autosave.json"),
        }
    }
}

/// How the 3D view is drawn and animated.
#[derive(Debug, Clone)]
pub struct ViewSettings {
    /// The orbit camera.
    pub camera: Camera,
    /// Largest displacement as a fraction of the model size.
    pub amplitude: f64,
    /// Animation speed, cycles per second of the display (not the mode's
    /// frequency, which is far too fast to watch).
    pub speed_hz: f64,
    /// Whether the mode animates.
    pub playing: bool,
    /// Phase in [0, 1): the displacement is `shape · cos 2π phase`.
    pub phase: f64,
    /// Colour connections by the strain-energy fraction of the shown mode.
    pub color_by_energy: bool,
    /// What is drawn.
    pub layers: Layers,
    /// Refit the camera on the next frame (new model, Fit button).
    pub fit_requested: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            camera: Camera::default(),
            amplitude: 0.08,
            speed_hz: 0.5,
            playing: true,
            phase: 0.0,
            color_by_energy: true,
            layers: Layers::default(),
            fit_requested: true,
        }
    }
}

/// Frequencies seen while one slider was dragged: a root-locus-like trace.
#[derive(Debug, Clone, Default)]
pub struct Sweep {
    /// The slider's label.
    pub label: String,
    /// Whether the x axis is a factor (else N/m).
    pub is_factor: bool,
    /// (slider value, every mode's frequency in Hz) per solved position.
    pub points: Vec<(f64, Vec<f64>)>,
}

/// Settings of the PNG and GIF export.
#[derive(Debug, Clone)]
pub struct ExportSettings {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Draw the caption band (model, mode, frequency, floor).
    pub caption: bool,
    /// Folder the pictures go to.
    pub folder: String,
    /// GIF frames per cycle.
    pub gif_frames: u32,
}

impl Default for ExportSettings {
    fn default() -> Self {
        ExportSettings {
            width: 1600,
            height: 1000,
            caption: true,
            folder: ".".into(),
            gif_frames: 24,
        }
    }
}

/// Everything the panels show and change.
pub struct AppState {
    /// The document.
    pub doc: Document,
    /// Undo and redo.
    pub history: History,
    pub(super) solver: Solver,
    /// The last good solution (kept on screen while an edit is invalid).
    pub solution: Option<Arc<Solved>>,
    /// Why the current edit cannot be solved, if it cannot.
    pub error: Option<String>,
    /// The shown mode, index into the mode list.
    pub selected_mode: usize,
    /// View settings.
    pub view: ViewSettings,
    /// The drawing of the solved model.
    pub scene: Option<Arc<Scene>>,
    /// The last slider's trace.
    pub sweep: Sweep,
    /// One line of news (saved, opened, failed).
    pub status: String,
    /// The path typed in the Open field.
    pub open_text: String,
    /// The path typed in the Save-as field.
    pub save_as_text: String,
    /// Export settings.
    pub export: ExportSettings,
    /// Set when the user asked to quit with unsaved edits.
    pub confirm_quit: bool,
    /// Set when the app may close.
    pub quit_now: bool,
    /// Generation of the newest posted solve.
    pub posted: u64,
    post_times: HashMap<u64, Instant>,
    /// When the request behind the solution just received was posted
    /// (taken by the window loop after the frame that shows it).
    pub shown_post_time: Option<Instant>,
    /// Time from the last edit to its modes on screen (set by the window loop).
    pub last_latency: Option<Duration>,
    /// Time of the last solve itself.
    pub last_solve_time: Option<Duration>,
    /// Measured modal data open beside the model, if any.
    pub measurement: Option<Measurement>,
    /// The path typed in the measured-data field.
    pub measured_text: String,
    last_edit: Option<Instant>,
    last_autosave: Option<Instant>,
}

impl AppState {
    /// A state on a loaded model. `waker` is called when a result arrives
    /// (pass `None` to solve inline, for tests).
    pub fn new(loaded: Loaded, path: Option<PathBuf>, waker: Option<Waker>) -> AppState {
        let solver = match waker.map(Worker::spawn) {
            Some(Ok(w)) => Solver::Thread(w),
            _ => Solver::Inline,
        };
        let file_name = path
            .as_ref()
            .map_or("built-in example".into(), |p| p.display().to_string());
        let doc = Document {
            raw: loaded.raw.clone(),
            file: loaded.raw,
            path,
            file_name,
        };
        let mut s = AppState {
            doc,
            history: History::default(),
            solver,
            solution: None,
            error: None,
            selected_mode: 0,
            view: ViewSettings::default(),
            scene: None,
            sweep: Sweep::default(),
            status: String::new(),
            open_text: String::new(),
            save_as_text: String::new(),
            export: ExportSettings::default(),
            confirm_quit: false,
            quit_now: false,
            posted: 0,
            post_times: HashMap::new(),
            shown_post_time: None,
            last_latency: None,
            last_solve_time: None,
            measurement: None,
            measured_text: String::new(),
            last_edit: None,
            last_autosave: None,
        };
        s.status = if loaded.warnings.is_empty() {
            format!("opened {}", s.doc.file_name)
        } else {
            format!("opened {}; {}", s.doc.file_name, loaded.warnings.join("; "))
        };
        s.post_solve();
        s
    }

    /// A state on the built-in example.
    pub fn example(waker: Option<Waker>) -> anyhow::Result<AppState> {
        let loaded = model::parse(EXAMPLE_JSON, "built-in example")?;
        Ok(AppState::new(loaded, None, waker))
    }

    /// Whether solves run inline.
    pub fn is_inline(&self) -> bool {
        matches!(self.solver, Solver::Inline)
    }

    /// Sends the current model to the solver.
    pub fn post_solve(&mut self) {
        let req = SolveRequest {
            raw: Arc::new(self.doc.raw.clone()),
            file: self.doc.file_name.clone(),
            with_static: true,
            measured: self
                .measurement
                .as_ref()
                .map(|m| (Arc::clone(&m.raw), m.file_name.clone())),
        };
        let now = Instant::now();
        match &self.solver {
            Solver::Thread(w) => {
                // A new request supersedes a diagnosis under way.
                if let Some(run) = self.measurement.as_mut().and_then(|m| m.running.take()) {
                    self.status = format!(
                        "diagnosis stopped by the edit at {:.0} %: press Diagnose again",
                        100.0 * run.fraction
                    );
                }
                self.posted = w.post(Request::Solve(req));
                self.post_times.insert(self.posted, now);
            }
            Solver::Inline => {
                self.posted += 1;
                self.post_times.insert(self.posted, now);
                if let Some(outcome) = run_solve(&req, &|| false) {
                    self.apply(self.posted, outcome);
                }
            }
        }
    }

    /// Takes every waiting result, showing the newest solve and every
    /// task message; call once a frame.
    pub fn poll(&mut self) {
        let mut replies = Vec::new();
        if let Solver::Thread(w) = &self.solver {
            while let Some(r) = w.try_recv() {
                replies.push(r);
            }
        }
        let is_solve = |o: &Outcome| !matches!(o, Outcome::Progress { .. } | Outcome::TaskDone(_));
        let last_solve = replies.iter().rposition(|r| is_solve(&r.outcome));
        for (i, r) in replies.into_iter().enumerate() {
            if !is_solve(&r.outcome) || Some(i) == last_solve {
                self.apply(r.generation, r.outcome);
            }
        }
        self.autosave_if_due();
    }

    /// Waits for the newest posted solve to come back (tests and
    /// measurements); true when it did within `timeout`.
    pub fn wait_for_solution(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            let Solver::Thread(w) = &self.solver else {
                return true;
            };
            let Some(r) = w.recv_timeout(deadline.saturating_duration_since(Instant::now())) else {
                return false;
            };
            let g = r.generation;
            self.apply(g, r.outcome);
            if g >= self.posted {
                return true;
            }
        }
    }

    pub(super) fn apply(&mut self, generation: u64, outcome: Outcome) {
        let posted_at = self.post_times.remove(&generation);
        self.post_times.retain(|g, _| *g > generation);
        match outcome {
            Outcome::Solved(s) => {
                self.error = None;
                self.last_solve_time = Some(s.elapsed);
                self.shown_post_time = posted_at;
                let geometry_changed = self.solution.as_ref().is_none_or(|old| {
                    old.model.bodies != s.model.bodies
                        || old.model.connections.len() != s.model.connections.len()
                });
                if geometry_changed || self.scene.is_none() {
                    self.scene = Some(Arc::new(Scene::from_model(&s.model)));
                }
                self.record_sweep(&s);
                let n = s.modes.modes.len();
                if self.solution.is_none() {
                    self.selected_mode = s
                        .modes
                        .modes
                        .iter()
                        .position(|m| !m.rigid_body)
                        .unwrap_or(0);
                }
                self.selected_mode = self.selected_mode.min(n.saturating_sub(1));
                let s = Arc::new(*s);
                self.solution = Some(Arc::clone(&s));
                self.note_correlation(&s);
            }
            Outcome::Invalid(e) => self.error = Some(format!("{e:#}")),
            Outcome::Failed(e) => self.error = Some(format!("the model cannot be solved: {e}")),
            Outcome::Progress {
                fraction,
                message,
                detail,
            } => self.diagnose_progress(generation, fraction, message, detail),
            Outcome::TaskDone(out) => self.diagnose_done(generation, out),
        }
    }

    fn record_sweep(&mut self, s: &Solved) {
        if self.sweep.label.is_empty() {
            return;
        }
        let Some(v) = self
            .sweep_param()
            .and_then(|p| p.value(&s.raw, &self.doc.file))
        else {
            return;
        };
        let freqs: Vec<f64> = s.modes.modes.iter().map(|m| m.frequency_hz).collect();
        self.sweep
            .points
            .retain(|(x, _)| (x - v).abs() > 1e-12 * v.abs().max(1e-300));
        self.sweep.points.push((v, freqs));
        self.sweep.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    fn sweep_param(&self) -> Option<Param> {
        let model = &self.solution.as_ref()?.model;
        if self.sweep.label.starts_with("floor ") {
            return super::edit::floor_params(&self.doc.raw)
                .into_iter()
                .find(|p| p.label == self.sweep.label);
        }
        model
            .connections
            .iter()
            .enumerate()
            .flat_map(|(i, c)| super::edit::connection_params(i, c, &self.doc.file))
            .find(|p| p.label == self.sweep.label)
    }

    /// Replaces the model with an edited one (undoable; edits with the same
    /// `key` in a row are one undo step) and solves it.
    pub fn edit(&mut self, raw: RawModel, label: &str, key: Option<&str>) {
        if raw == self.doc.raw {
            return;
        }
        self.history.record(&self.doc.raw, label, key);
        self.doc.raw = raw;
        self.last_edit = Some(Instant::now());
        self.post_solve();
    }

    /// Sets one parameter to a value (a slider moved), tracing the sweep.
    pub fn set_param(&mut self, param: &Param, value: f64) {
        if self.sweep.label != param.label {
            self.sweep = Sweep {
                label: param.label.clone(),
                is_factor: param.is_factor(),
                points: Vec::new(),
            };
            if let (Some(s), Some(v)) = (
                self.solution.clone(),
                param.value(&self.doc.raw, &self.doc.file),
            ) {
                self.sweep
                    .points
                    .push((v, s.modes.modes.iter().map(|m| m.frequency_hz).collect()));
            }
        }
        let mut raw = self.doc.raw.clone();
        let model = self.solution.as_ref().map(|s| Arc::clone(&s.model));
        param.set(&mut raw, &self.doc.file, model.as_deref(), value);
        self.edit(raw, &format!("set {}", param.label), Some(&param.label));
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if let Some(raw) = self.history.undo(&self.doc.raw) {
            self.doc.raw = raw;
            if let Some(m) = &mut self.measurement {
                m.follow_model(&self.doc.raw);
            }
            self.post_solve();
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if let Some(raw) = self.history.redo(&self.doc.raw) {
            self.doc.raw = raw;
            self.post_solve();
        }
    }

    /// Saves to the document's path, or to `path` (save as). Atomic.
    pub fn save(&mut self, path: Option<&Path>) -> bool {
        let Some(target) = path
            .map(Path::to_path_buf)
            .or_else(|| self.doc.path.clone())
        else {
            self.status = "the built-in example has no file: type a path and press Save as".into();
            return false;
        };
        match model::save(&self.doc.raw, &target) {
            Ok(()) => {
                let _ = std::fs::remove_file(self.doc.autosave_path());
                self.doc.file = self.doc.raw.clone();
                self.doc.file_name = target.display().to_string();
                self.doc.path = Some(target);
                self.status = format!("saved {}", self.doc.file_name);
                true
            }
            Err(e) => {
                self.status = format!("not saved: {e:#}");
                false
            }
        }
    }

    /// Opens another model file (the old document's edits must have been
    /// saved or discarded by the caller). A file that fails to load leaves
    /// the current one open and says why.
    pub fn open(&mut self, path: &Path) -> bool {
        if super::measurement::is_measured_file(path) {
            return self.open_measured(path);
        }
        match model::load(path) {
            Ok(loaded) => {
                if self.doc.dirty() {
                    self.write_autosave();
                }
                let warnings = loaded.warnings.clone();
                self.doc = Document {
                    raw: loaded.raw.clone(),
                    file: loaded.raw,
                    path: Some(path.to_path_buf()),
                    file_name: path.display().to_string(),
                };
                self.history.clear();
                self.solution = None;
                self.scene = None;
                self.error = None;
                self.sweep = Sweep::default();
                self.view.fit_requested = true;
                self.status = format!("opened {}", self.doc.file_name);
                if !warnings.is_empty() {
                    self.status += &format!("; {}", warnings.join("; "));
                }
                self.measurement_follows_new_model(&loaded.model);
                self.post_solve();
                true
            }
            Err(e) => {
                self.status = format!("cannot open: {e:#}");
                false
            }
        }
    }

    /// Writes unsaved edits to the autosave file.
    pub fn write_autosave(&mut self) {
        let path = self.doc.autosave_path();
        match model::save(&self.doc.raw, &path) {
            Ok(()) => self.last_autosave = Some(Instant::now()),
            Err(e) => self.status = format!("autosave failed: {e:#}"),
        }
    }

    /// Autosaves two seconds after the last edit (never inline: tests
    /// write no files behind the user's back).
    fn autosave_if_due(&mut self) {
        let (Some(edit), false) = (self.last_edit, self.is_inline()) else {
            return;
        };
        let due =
            edit.elapsed() > Duration::from_secs(2) && self.last_autosave.is_none_or(|a| a < edit);
        if due && self.doc.dirty() {
            self.write_autosave();
        }
    }

    /// Asks to quit: at once when nothing is unsaved, else after the user
    /// confirms (the edits are autosaved meanwhile).
    pub fn request_quit(&mut self) {
        if self.doc.dirty() {
            self.write_autosave();
            self.confirm_quit = true;
        } else {
            self.quit_now = true;
        }
    }

    /// The shown mode, if there is a solution: the mode list's pick, or,
    /// when a measured mode is shown at its sensors, its paired model mode
    /// (under the test's floor).
    pub fn shown_mode(&self) -> Option<&crate::solve::Mode> {
        if let Some((set, i)) = self.paired_shown() {
            return set.modes.get(i);
        }
        self.solution.as_ref()?.modes.modes.get(self.selected_mode)
    }

    /// The mode set and index the view animates (see [`Self::shown_mode`]).
    pub fn shown_mode_set(&self) -> Option<(Arc<crate::solve::ModeSet>, usize)> {
        if let Some((set, i)) = self.paired_shown() {
            return Some((Arc::clone(set), i));
        }
        let s = self.solution.as_ref()?;
        Some((Arc::clone(&s.modes), self.selected_mode))
    }

    /// The tested mode set and 0-based index of the model mode paired with
    /// the shown measured mode, when one is shown.
    fn paired_shown(&self) -> Option<(&Arc<crate::solve::ModeSet>, usize)> {
        let m = self.measurement.as_ref().filter(|m| m.show_measured)?;
        let c = self
            .solution
            .as_ref()?
            .correlation
            .as_ref()?
            .as_ref()
            .ok()?;
        let pair = c
            .correlation
            .pairs
            .iter()
            .find(|p| p.measured == m.selected)?;
        Some((&c.tested, pair.model_mode.checked_sub(1)?))
    }

    /// Turns the camera to a preset and refits.
    pub fn set_view(&mut self, preset: ViewPreset) {
        self.view.camera.set_preset(preset);
        self.view.fit_requested = true;
    }
}

//! The solver thread: the latest request wins.
//!
//! One named thread (`"solver"`) takes requests from a one-slot mailbox: a
//! request posted while another is still waiting replaces it, so the slider
//! positions a user drags past are never solved. Every request gets a
//! generation number from one [`AtomicU64`] counter; the thread checks the
//! counter between stages (validate → assemble and solve → static solution)
//! and a request that a newer one has superseded is dropped quietly. Results
//! come back over a channel tagged with their generation, in increasing
//! generation order, and after each one the waker is called (the UI passes
//! `ctx.request_repaint()`).
//!
//! Two kinds of work share the thread. [`Request::Solve`] checks a model as
//! written ([`RawModel`]) and solves it. [`Request::Task`] runs any long job
//! (the model-updating "diagnose") with a [`TaskContext`] through which it
//! reports progress and learns that it was cancelled; its answer comes back
//! typed, as a [`TaskResult`] or a [`WorkerError`], and its progress detail
//! as a [`TaskDetail`]. A new kind of long job is a variant of each. Any new
//! request, of either kind, supersedes the running one: the generation is
//! global.
//!
//! This module uses only `std` and the core: it is part of the core.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::correlate::{self, CorrelateError, Correlation, Measured, RawMeasured};
use crate::model::{validate, Model, ModelError, RawModel};
use crate::solve::partial::DENSE_MAX_DOF;
use crate::solve::{
    solve_warm, sparse_static_solution, static_solution, ModeSet, Selection, SolveError,
    SolverChoice, StaticSolution, WarmStart,
};
use crate::update::{IterateReport, Progress, UpdateError};

/// Called after each result (and progress message) is sent; the UI passes
/// a closure that calls `ctx.request_repaint()`.
pub type Waker = Box<dyn Fn() + Send>;

/// What a long task hands back when it finishes.
#[derive(Debug)]
pub enum TaskResult {
    /// A diagnosis of the model against measured data (`diagnose
    /// --iterate`): every effect the test shows, fitted together.
    Diagnosis(Box<IterateReport>),
}

/// What a long task reports beside its progress message.
#[derive(Debug, Clone)]
pub enum TaskDetail {
    /// Where a diagnosis is, with the provisional ranking of its
    /// candidates.
    Diagnosis(Progress),
}

/// Why work on the solver thread gave no result. Shown with its causes by
/// [`error_chain`].
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// A diagnosis failed.
    #[error("diagnosis failed")]
    Diagnose(#[source] UpdateError),
    /// The static solution under gravity failed (a model that can move
    /// freely, e.g. under the floor `free`).
    #[error("the static solution under gravity")]
    Statics(#[source] SolveError),
    /// The model has exact constraints, whose loads need the dense static
    /// solution, and is too large for it (without exact constraints a
    /// large model is solved on the sparse `K`).
    #[error("the static solution of a model with exact constraints is not computed above {limit} coordinates ({dof} here)")]
    StaticsTooLarge {
        /// Coordinates of the model (6 per body).
        dof: usize,
        /// The largest model that gets one.
        limit: usize,
    },
    /// Measured data do not fit the model, or the model cannot be solved
    /// under the test's floor condition.
    #[error("measured data `{file}`")]
    Correlate {
        /// The measured-data file as named by the user.
        file: String,
        /// The cause.
        #[source]
        source: CorrelateError,
    },
    /// The task saw that it was superseded and stopped.
    #[error("cancelled")]
    Cancelled,
}

/// An error with its causes, `: `-separated (`measured data `t.json`:
/// `t.json`: 2 problems found: …`), as the app's status lines show it.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s += &format!(": {c}");
        cause = c.source();
    }
    s
}

/// What a long task returns.
pub type TaskOutput = Result<TaskResult, WorkerError>;

/// A long job run on the solver thread (see [`Request::Task`]).
pub type TaskFn = Box<dyn FnOnce(&TaskContext) -> TaskOutput + Send>;

/// Work for the solver thread.
pub enum Request {
    /// Check a model file as written and solve it.
    Solve(SolveRequest),
    /// A long job with progress and cancellation (model updating).
    Task {
        /// Words for progress displays, e.g. `"diagnose"`.
        label: String,
        /// The job itself.
        run: TaskFn,
    },
}

impl std::fmt::Debug for Request {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Request::Solve(r) => f.debug_tuple("Solve").field(&r.file).finish(),
            Request::Task { label, .. } => f.debug_struct("Task").field("label", label).finish(),
        }
    }
}

/// A model to check and solve.
#[derive(Debug, Clone)]
pub struct SolveRequest {
    /// The model file as written (after the user's edits).
    pub raw: Arc<RawModel>,
    /// The file's name for messages.
    pub file: String,
    /// Also compute the static solution under gravity.
    pub with_static: bool,
    /// Measured modal data to correlate the solved model with, if loaded:
    /// the data as written (checked against each solved model, since an
    /// edit may change what the sensors sit on) and its file name.
    pub measured: Option<(Arc<RawMeasured>, String)>,
}

/// The model compared with measured data (spec §3), under the test's floor.
#[derive(Debug, Clone)]
pub struct Correlated {
    /// The measured data checked against the solved model.
    pub measured: Arc<Measured>,
    /// MAC matrix, pairing and gap.
    pub correlation: Correlation,
    /// The model's modes under the test's floor condition (the same as
    /// [`Solved::modes`] when the test kept the model's floor); pair model
    /// indices point into this set.
    pub tested: Arc<ModeSet>,
    /// The warning when measured modes look alike at the sensors
    /// ([`correlate::mac::alike_warning_for`]), computed here once rather
    /// than by the panel every frame.
    pub alike_modes: Option<String>,
}

/// A checked and solved model.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The file as written that was solved.
    pub raw: Arc<RawModel>,
    /// The checked model.
    pub model: Arc<Model>,
    /// Validation warnings.
    pub warnings: Vec<String>,
    /// Every mode, ascending frequency.
    pub modes: Arc<ModeSet>,
    /// The static solution under gravity, when asked for (an error for a
    /// model that can move freely, e.g. with the floor `free`).
    pub statics: Option<Result<StaticSolution, Arc<WorkerError>>>,
    /// The comparison with measured data, when the request carried some
    /// (an error message when the data do not fit the model or the model
    /// cannot be solved under the test's floor).
    pub correlation: Option<Result<Correlated, Arc<WorkerError>>>,
    /// Time from the start of validation to the end of the last stage.
    pub elapsed: Duration,
}

/// What came of a request.
#[derive(Debug)]
pub enum Outcome {
    /// The model was checked and solved.
    Solved(Box<Solved>),
    /// The model as edited is not valid: every problem is listed.
    Invalid(ModelError),
    /// The model is valid but could not be solved.
    Failed(SolveError),
    /// A task is under way: fraction done (0..1) and what it is doing.
    Progress {
        /// Fraction done, 0..1.
        fraction: f64,
        /// What it is doing now.
        message: String,
        /// Anything more the task reports, e.g. the provisional ranking
        /// of a diagnosis.
        detail: Option<TaskDetail>,
    },
    /// A task finished.
    TaskDone(TaskOutput),
}

/// One message from the solver thread.
#[derive(Debug)]
pub struct Reply {
    /// The generation of the request this answers.
    pub generation: u64,
    /// What came of it.
    pub outcome: Outcome,
}

/// The cancellation check and progress channel handed to a task.
pub struct TaskContext {
    generation: u64,
    latest: Arc<AtomicU64>,
    tx: Sender<Reply>,
    waker: Arc<Mutex<Waker>>,
}

impl TaskContext {
    /// Whether a newer request (or [`Worker::cancel`]) superseded this task;
    /// a task checks this between iterations and returns early when true.
    pub fn is_cancelled(&self) -> bool {
        self.latest.load(Ordering::SeqCst) != self.generation
    }

    /// Reports progress (fraction 0..1 and what is being done); dropped when
    /// the task is cancelled.
    pub fn progress(&self, fraction: f64, message: impl Into<String>) {
        self.send_progress(fraction, message.into(), None);
    }

    /// Reports progress with a detail (e.g. the provisional ranking of a
    /// diagnosis).
    pub fn progress_with(&self, fraction: f64, message: impl Into<String>, detail: TaskDetail) {
        self.send_progress(fraction, message.into(), Some(detail));
    }

    fn send_progress(&self, fraction: f64, message: String, detail: Option<TaskDetail>) {
        if self.is_cancelled() {
            return;
        }
        let reply = Reply {
            generation: self.generation,
            outcome: Outcome::Progress {
                fraction,
                message,
                detail,
            },
        };
        if self.tx.send(reply).is_ok() {
            wake(&self.waker);
        }
    }

    /// The generation of this task.
    pub fn generation(&self) -> u64 {
        self.generation
    }
}

/// State shared by the poster and the thread.
struct Shared {
    /// The one-slot mailbox: the waiting request and its generation.
    slot: Mutex<Option<(u64, Request)>>,
    /// Signals a new request or shutdown.
    bell: Condvar,
    /// The newest generation handed out; work of any older one is stale.
    latest: Arc<AtomicU64>,
    /// Set when the worker is dropped.
    shutdown: AtomicBool,
    /// Requests the thread actually started (for tests and statistics).
    started: AtomicUsize,
}

/// Handle of the solver thread; dropping it stops the thread.
pub struct Worker {
    shared: Arc<Shared>,
    rx: Receiver<Reply>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for Worker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Worker")
            .field("latest", &self.latest_generation())
            .finish()
    }
}

impl Worker {
    /// Starts the thread named `"solver"`; `waker` is called after every
    /// reply is sent.
    pub fn spawn(waker: Waker) -> std::io::Result<Worker> {
        let shared = Arc::new(Shared {
            slot: Mutex::new(None),
            bell: Condvar::new(),
            latest: Arc::new(AtomicU64::new(0)),
            shutdown: AtomicBool::new(false),
            started: AtomicUsize::new(0),
        });
        let (tx, rx) = mpsc::channel();
        let thread_shared = Arc::clone(&shared);
        let waker = Arc::new(Mutex::new(waker));
        let thread = std::thread::Builder::new()
            .name("solver".into())
            .spawn(move || run_loop(&thread_shared, &tx, &waker))?;
        Ok(Worker {
            shared,
            rx,
            thread: Some(thread),
        })
    }

    /// Posts a request, replacing one still waiting; returns its generation
    /// (which also cancels work in progress at its next check).
    pub fn post(&self, request: Request) -> u64 {
        let mut slot = self.shared.slot.lock().unwrap_or_else(|e| e.into_inner());
        let generation = self.shared.latest.fetch_add(1, Ordering::SeqCst) + 1;
        *slot = Some((generation, request));
        drop(slot);
        self.shared.bell.notify_one();
        generation
    }

    /// Cancels the waiting request and the running one without posting a
    /// new one; returns the generation that superseded them.
    pub fn cancel(&self) -> u64 {
        let mut slot = self.shared.slot.lock().unwrap_or_else(|e| e.into_inner());
        *slot = None;
        self.shared.latest.fetch_add(1, Ordering::SeqCst) + 1
    }

    /// The newest generation handed out.
    pub fn latest_generation(&self) -> u64 {
        self.shared.latest.load(Ordering::SeqCst)
    }

    /// How many requests the thread has started on (superseded ones that
    /// waited in the mailbox are never started).
    pub fn started(&self) -> usize {
        self.shared.started.load(Ordering::SeqCst)
    }

    /// The next reply, if one is waiting.
    pub fn try_recv(&self) -> Option<Reply> {
        self.rx.try_recv().ok()
    }

    /// Waits up to `timeout` for the next reply.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<Reply> {
        self.rx.recv_timeout(timeout).ok()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::SeqCst);
        self.shared.latest.fetch_add(1, Ordering::SeqCst);
        self.shared.bell.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn wake(waker: &Mutex<Waker>) {
    let w = waker.lock().unwrap_or_else(|e| e.into_inner());
    w();
}

fn run_loop(shared: &Shared, tx: &Sender<Reply>, waker: &Arc<Mutex<Waker>>) {
    // What the last solve leaves for the next (a slider's next value).
    let mut warm = WarmStart::default();
    loop {
        let (generation, request) = {
            let mut slot = shared.slot.lock().unwrap_or_else(|e| e.into_inner());
            loop {
                if shared.shutdown.load(Ordering::SeqCst) {
                    return;
                }
                if let Some(job) = slot.take() {
                    break job;
                }
                slot = shared.bell.wait(slot).unwrap_or_else(|e| e.into_inner());
            }
        };
        shared.started.fetch_add(1, Ordering::SeqCst);
        let is_stale = || shared.latest.load(Ordering::SeqCst) != generation;
        let outcome = match request {
            Request::Solve(req) => run_solve_warm(&req, &is_stale, &mut warm),
            Request::Task { run, .. } => {
                let ctx = TaskContext {
                    generation,
                    latest: Arc::clone(&shared.latest),
                    tx: tx.clone(),
                    waker: Arc::clone(waker),
                };
                let out = run(&ctx);
                (!ctx.is_cancelled()).then_some(Outcome::TaskDone(out))
            }
        };
        // A result superseded while it was computed is dropped quietly.
        if let Some(outcome) = outcome.filter(|_| !is_stale()) {
            if tx
                .send(Reply {
                    generation,
                    outcome,
                })
                .is_err()
            {
                return;
            }
            wake(waker);
        }
    }
}

/// Runs the stages of a solve request, checking `is_stale` between them;
/// `None` when it was superseded. The UI's inline mode (tests) calls this
/// directly with a check that never fires.
pub fn run_solve(req: &SolveRequest, is_stale: &dyn Fn() -> bool) -> Option<Outcome> {
    run_solve_warm(req, is_stale, &mut WarmStart::default())
}

/// The lowest modes the app solves for a large model (more than
/// [`DENSE_MAX_DOF`] coordinates); a small model gets every mode.
pub const APP_LOWEST_MODES: usize = 20;

/// As [`run_solve`], reusing the previous solve's symbolic factorisation
/// and eigenvectors when the model is large (a warm re-solve: a slider
/// edit changes values, not the sparsity pattern).
pub fn run_solve_warm(
    req: &SolveRequest,
    is_stale: &dyn Fn() -> bool,
    warm: &mut WarmStart,
) -> Option<Outcome> {
    let t0 = Instant::now();
    let (model, warnings) = match validate(&req.raw, &req.file) {
        Ok(v) => v,
        Err(e) => return Some(Outcome::Invalid(e)),
    };
    if is_stale() {
        return None;
    }
    let large = model.dof_count() > DENSE_MAX_DOF;
    let selection = if large {
        Selection::Lowest(APP_LOWEST_MODES)
    } else {
        Selection::All
    };
    let modes = match solve_warm(&model, selection, SolverChoice::Auto, warm) {
        Ok(m) => m,
        Err(e) => return Some(Outcome::Failed(e)),
    };
    if is_stale() {
        return None;
    }
    // A large model's statics on the sparse K; with exact constraints
    // only the dense path gives their loads, too costly at that size.
    let statics = req.with_static.then(|| {
        if model.dof_count() > 2 * DENSE_MAX_DOF {
            match sparse_static_solution(&model) {
                Ok(Some(s)) => Ok(s),
                Ok(None) => Err(Arc::new(WorkerError::StaticsTooLarge {
                    dof: model.dof_count(),
                    limit: 2 * DENSE_MAX_DOF,
                })),
                Err(e) => Err(Arc::new(WorkerError::Statics(e))),
            }
        } else {
            static_solution(&model).map_err(|e| Arc::new(WorkerError::Statics(e)))
        }
    });
    let modes = Arc::new(modes);
    let correlation = req
        .measured
        .as_ref()
        .map(|(raw, file)| correlate_with(&model, &modes, raw, file).map_err(Arc::new));
    Some(Outcome::Solved(Box::new(Solved {
        raw: Arc::clone(&req.raw),
        model: Arc::new(model),
        warnings,
        modes,
        statics,
        correlation,
        elapsed: t0.elapsed(),
    })))
}

/// Checks measured data against a solved model and correlates them,
/// solving again only when the test's floor differs from the model's.
pub fn correlate_with(
    model: &Model,
    modes: &Arc<ModeSet>,
    raw: &RawMeasured,
    file: &str,
) -> Result<Correlated, WorkerError> {
    let fits = |source| WorkerError::Correlate {
        file: file.to_string(),
        source,
    };
    let measured = correlate::measured::check(raw, model, file).map_err(fits)?;
    let tested_floor = measured.floor.resolve(&model.floor);
    let (correlation, tested) = if tested_floor == model.floor {
        (
            correlate::correlate_modes(model, modes, &measured),
            Arc::clone(modes),
        )
    } else {
        let (c, m) = correlate::correlate(model, &measured).map_err(fits)?;
        (c, Arc::new(m))
    };
    Ok(Correlated {
        alike_modes: correlate::mac::alike_warning_for(&measured),
        measured: Arc::new(measured),
        correlation,
        tested,
    })
}

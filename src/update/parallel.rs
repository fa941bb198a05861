//! Fitting many candidates at once, one thread per core.
//!
//! The candidates of a diagnosis are independent fits of the same problem,
//! so they share the cores without any coordination but a counter of the
//! next candidate. Results come back to the calling thread as each fit
//! ends; that thread reports progress and polls the caller's cancellation
//! (which need not be thread-safe) and stops the fits when it fires. The
//! results are returned in candidate order, so a diagnosis does not depend
//! on the number of cores or on which fit ends first.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use super::candidates::Candidate;
use super::fit::{self, Fit, FitSettings};
use super::sensitivity::Problem;
use super::UpdateError;

/// How often the calling thread polls for cancellation while fits run.
const POLL: Duration = Duration::from_millis(20);

/// Fits every candidate with `settings`; `done(i, result)` is called on the
/// calling thread as candidate `i` finishes (in the order they finish).
/// Returns one result per candidate, in candidate order, or
/// [`UpdateError::Cancelled`] once `cancel` returns true.
pub fn fit_each(
    problem: &Problem<'_>,
    cands: &[&Candidate],
    settings: &FitSettings,
    done: &mut dyn FnMut(usize, &Result<Fit, UpdateError>),
    cancel: &dyn Fn() -> bool,
) -> Result<Vec<Result<Fit, UpdateError>>, UpdateError> {
    let n = cands.len();
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let mut out: Vec<Option<Result<Fit, UpdateError>>> = (0..n).map(|_| None).collect();
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, stop) = (&next, &stop);
            s.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n || stop.load(Ordering::SeqCst) {
                    break;
                }
                let r = fit::fit(problem, cands[i], settings, &|| stop.load(Ordering::SeqCst));
                if tx.send((i, r)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut finished = 0;
        while finished < n {
            if cancel() {
                stop.store(true, Ordering::SeqCst);
                break;
            }
            match rx.recv_timeout(POLL) {
                Ok((i, r)) => {
                    done(i, &r);
                    out[i] = Some(r);
                    finished += 1;
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
    });
    if stop.load(Ordering::SeqCst) {
        return Err(UpdateError::Cancelled);
    }
    out.into_iter()
        .enumerate()
        .map(|(i, r)| {
            r.ok_or_else(|| UpdateError::Candidate {
                label: cands[i].label.clone(),
                message: "the fit did not finish".into(),
            })
        })
        .map(|r| r.or_else(|e| Ok(Err(e))))
        .collect()
}

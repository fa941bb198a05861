//! The solver thread: the latest request wins, stale work is dropped,
//! results arrive in generation order, tasks report progress and stop when
//! cancelled.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use modescope::correlate::Gap;
use modescope::model::{parse_raw, RawModel};
use modescope::update::IterateReport;
use modescope::worker::{Outcome, Request, SolveRequest, TaskResult, Worker, WorkerError};

/// A vertical chain of `n` bodies on springs of `k` N/m (6×6 diagonal), the
/// first one to ground.
fn chain(n: usize, k: f64) -> RawModel {
    let bodies: Vec<String> = (0..n)
        .map(|i| format!(r#"{{"name": "b{i}", "mass": 10.0, "com": [0, 0, {}], "inertia": [1.0, 1.2, 1.4]}}"#, i as f64 * 0.3))
        .collect();
    let conns: Vec<String> = (0..n)
        .map(|i| {
            let a = if i == 0 { "ground".to_string() } else { format!("b{}", i - 1) };
            format!(
                r#"{{"name": "s{i}", "bodies": ["{a}", "b{i}"], "point": [0.1, 0.05, {}], "stiffness": {{"diagonal": [{k}, {k}, {k}, 1e4, 1e4, 1e4]}}}}"#,
                i as f64 * 0.3 - 0.15
            )
        })
        .collect();
    let text = format!(
        r#"{{"format": "modescope-model/1", "name": "chain", "bodies": [{}], "connections": [{}]}}"#,
        bodies.join(","),
        conns.join(",")
    );
    parse_raw(&text, "chain.json").expect("chain parses")
}

fn solve_request(raw: RawModel) -> Request {
    Request::Solve(SolveRequest {
        raw: Arc::new(raw),
        file: "chain.json".into(),
        with_static: true,
        measured: None,
    })
}

fn spawn_counting() -> (Worker, Arc<AtomicUsize>) {
    let wakes = Arc::new(AtomicUsize::new(0));
    let w = Arc::clone(&wakes);
    let worker = Worker::spawn(Box::new(move || {
        w.fetch_add(1, Ordering::SeqCst);
    }))
    .expect("thread starts");
    (worker, wakes)
}

#[test]
fn stale_requests_are_dropped_and_results_arrive_in_order() {
    let (worker, wakes) = spawn_counting();
    // Built first, so that posting is a tight loop much faster than a solve
    // even on a loaded machine.
    let requests: Vec<Request> = (0..100)
        .map(|i| solve_request(chain(40, 1e6 * (1.0 + i as f64 / 100.0))))
        .collect();
    let mut last = 0;
    for r in requests {
        last = worker.post(r);
    }
    let mut seen = Vec::new();
    let mut last_solved = None;
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        let Some(reply) = worker.recv_timeout(Duration::from_millis(200)) else {
            continue;
        };
        seen.push(reply.generation);
        if reply.generation == last {
            last_solved = Some(reply);
            break;
        }
    }
    let reply = last_solved.expect("the last request's result arrives");
    assert!(
        seen.windows(2).all(|w| w[0] < w[1]),
        "generations strictly increase: {seen:?}"
    );
    assert!(
        worker.started() < 20,
        "{} of 100 requests were started",
        worker.started()
    );
    assert!(seen.len() <= worker.started());
    // The waker is called just after each send, so the last wake may still
    // be on its way when the reply is read here.
    let woken_by = Instant::now() + Duration::from_secs(10);
    while wakes.load(Ordering::SeqCst) < seen.len() && Instant::now() < woken_by {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        wakes.load(Ordering::SeqCst) >= seen.len(),
        "{} wakes for {} replies",
        wakes.load(Ordering::SeqCst),
        seen.len()
    );
    let Outcome::Solved(s) = reply.outcome else {
        panic!("expected modes, got {:?}", reply.outcome)
    };
    // The last posted stiffness is the one solved.
    let k = s.raw.connections[0].stiffness.diagonal().unwrap()[0];
    assert!((k - 1e6 * 1.99).abs() < 1e-3, "solved k = {k}");
    assert_eq!(s.modes.modes.len(), 6 * 40);
    assert!(matches!(s.statics, Some(Ok(_))));
}

#[test]
fn invalid_models_come_back_as_problems() {
    let (worker, _) = spawn_counting();
    let mut raw = chain(2, 1e6);
    raw.bodies[1].mass = -1.0;
    let g = worker.post(solve_request(raw));
    let reply = worker
        .recv_timeout(Duration::from_secs(20))
        .expect("a reply");
    assert_eq!(reply.generation, g);
    let Outcome::Invalid(e) = reply.outcome else {
        panic!("expected problems, got {:?}", reply.outcome)
    };
    assert!(
        e.problems().iter().any(|p| p.path.contains("bodies[1]")),
        "{e}"
    );
}

#[test]
fn tasks_report_progress_and_stop_when_superseded() {
    let (worker, _) = spawn_counting();
    let iterations = Arc::new(AtomicUsize::new(0));
    let it = Arc::clone(&iterations);
    let g_task = worker.post(Request::Task {
        label: "long".into(),
        run: Box::new(move |ctx| {
            for i in 0..10_000 {
                if ctx.is_cancelled() {
                    return Err(WorkerError::Cancelled);
                }
                it.fetch_add(1, Ordering::SeqCst);
                ctx.progress(i as f64 / 10_000.0, format!("step {i}"));
                std::thread::sleep(Duration::from_millis(1));
            }
            Err(WorkerError::Cancelled)
        }),
    });
    // Wait for the first progress message, then supersede the task.
    let first = worker
        .recv_timeout(Duration::from_secs(20))
        .expect("progress");
    assert_eq!(first.generation, g_task);
    assert!(matches!(first.outcome, Outcome::Progress { .. }));
    let g_solve = worker.post(solve_request(chain(3, 1e6)));
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut got_solve = false;
    while Instant::now() < deadline && !got_solve {
        if let Some(r) = worker.recv_timeout(Duration::from_millis(100)) {
            assert!(
                !matches!(r.outcome, Outcome::TaskDone(_)),
                "a superseded task never reports done"
            );
            got_solve = r.generation == g_solve;
        }
    }
    assert!(got_solve, "the solve after the task arrives");
    assert!(
        iterations.load(Ordering::SeqCst) < 10_000,
        "the task stopped early"
    );

    // A task left alone finishes, and its result comes back typed.
    let updated = chain(2, 3e6);
    let gap = Gap {
        freq_rel_rms: Some(0.01),
        mac_mean: Some(0.99),
        unpaired: 0,
    };
    let report = IterateReport {
        steps: Vec::new(),
        effects: Vec::new(),
        gap_before: gap,
        gap_after: gap,
        stopped_at_step_limit: false,
        inseparable: Vec::new(),
        updated: updated.clone(),
    };
    let g = worker.post(Request::Task {
        label: "short".into(),
        run: Box::new(move |_| Ok(TaskResult::Diagnosis(Box::new(report)))),
    });
    let r = worker.recv_timeout(Duration::from_secs(20)).expect("done");
    assert_eq!(r.generation, g);
    let Outcome::TaskDone(Ok(TaskResult::Diagnosis(it))) = r.outcome else {
        panic!("expected a diagnosis, got {:?}", r.outcome)
    };
    assert_eq!(it.updated, updated);
    assert_eq!(it.gap_after.mac_mean, Some(0.99));
}

#[test]
fn cancel_drops_the_waiting_request() {
    let (worker, _) = spawn_counting();
    // Keep the thread busy (deaf to cancellation for a while), queue a
    // solve behind it, cancel both.
    worker.post(Request::Task {
        label: "busy".into(),
        run: Box::new(|_| {
            std::thread::sleep(Duration::from_millis(300));
            Err(WorkerError::Cancelled)
        }),
    });
    std::thread::sleep(Duration::from_millis(50));
    worker.post(solve_request(chain(2, 1e6)));
    worker.cancel();
    assert!(
        worker.recv_timeout(Duration::from_millis(300)).is_none(),
        "nothing comes back after cancel"
    );
}

#[test]
fn data_that_do_not_fit_come_back_as_a_typed_error_with_its_causes() {
    // A sensor on a body the model does not have: the model still solves,
    // the correlation is the error, naming the data file and the field.
    let text = r#"{"format": "modescope-measured/1", "sensors": [
        {"name": "1Z", "body": "b7", "point": [0, 0, 0], "direction": [0, 0, 1]}],
      "modes": [{"frequency_hz": 20.0, "shape": [1.0]}]}"#;
    let measured = modescope::correlate::measured::parse_raw(text, "test.json").expect("JSON");
    let (worker, _) = spawn_counting();
    worker.post(Request::Solve(SolveRequest {
        raw: Arc::new(chain(2, 1e6)),
        file: "chain.json".into(),
        with_static: false,
        measured: Some((Arc::new(measured), "test.json".into())),
    }));
    let reply = worker
        .recv_timeout(Duration::from_secs(20))
        .expect("a reply");
    let Outcome::Solved(s) = reply.outcome else {
        panic!("the model solves, got {:?}", reply.outcome)
    };
    assert!(s.statics.is_none(), "not asked for");
    let Some(Err(e)) = &s.correlation else {
        panic!("expected the data not to fit")
    };
    let WorkerError::Correlate { file, source } = e.as_ref() else {
        panic!("expected a correlation error, got {e:?}")
    };
    assert_eq!(file, "test.json");
    assert!(
        source
            .problems()
            .iter()
            .any(|p| p.path.starts_with("sensors[0]")),
        "{source}"
    );
    let words = modescope::worker::error_chain(e.as_ref());
    assert!(
        words.starts_with("measured data `test.json`: `test.json`: ") && words.contains("b7"),
        "{words}"
    );
}

/// A model above the dense limit with no exact constraint gets its static
/// solution (on the sparse K), and it carries the chain's whole weight.
#[test]
fn a_large_model_gets_its_statics_on_the_sparse_stiffness() {
    let (worker, _) = spawn_counting();
    let n = 250;
    let generation = worker.post(solve_request(chain(n, 1e7)));
    let deadline = Instant::now() + Duration::from_secs(120);
    let reply = loop {
        assert!(Instant::now() < deadline, "no reply");
        if let Some(r) = worker.recv_timeout(Duration::from_millis(200)) {
            if r.generation == generation {
                break r;
            }
        }
    };
    let Outcome::Solved(s) = reply.outcome else {
        panic!("expected modes, got {:?}", reply.outcome)
    };
    let statics = s
        .statics
        .as_ref()
        .expect("statics were asked for")
        .as_ref()
        .expect("a large unconstrained model gets statics");
    // The first spring holds every body: 250 × 10 kg × g.
    let first = statics
        .loads
        .iter()
        .find(|l| l.connection == 0)
        .expect("the ground spring carries load");
    let weight = n as f64 * 10.0 * 9.80665;
    assert!(
        (first.force_n.z.abs() - weight).abs() < 1e-6 * weight,
        "ground spring carries {} N of {weight} N",
        first.force_n.z
    );
}

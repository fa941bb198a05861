//! Solve time (assembly, eigen, energies) for 4, 50 and 500 bodies (dense,
//! every mode); the lowest 20 modes of lattices of 200, 1 000 and 10 000
//! bodies (sparse); many modes in slices (the lowest 200 of 1 000 tiles,
//! and a band above modes it leaves out); and a warm re-solve of a 200-body
//! lattice after a one-connection edit (a slider step). `scripts/eigh_compare.py` and
//! `scripts/sparse_compare.py` solve the same matrices with scipy. Measured
//! figures (and the targets not yet reached): docs/models.md, "Measured
//! figures".
// A benchmark or example stops on a broken assumption: that is its test.
#![allow(clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use modescope::model::synthetic::{lattice, plate_row};
use modescope::model::StiffnessForm;
use modescope::solve::{solve, solve_selected, solve_warm, Selection, SolverChoice, WarmStart};

/// True under `cargo bench` (which passes `--bench`); the test runner runs
/// each bench once as a smoke test, where the large cases would cost minutes
/// of CI and measure nothing.
fn measuring() -> bool {
    std::env::args().any(|a| a == "--bench")
}

fn dense(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    let sizes: &[usize] = if measuring() { &[4, 50, 500] } else { &[4, 50] };
    for &n in sizes {
        let model = plate_row(n);
        group.sample_size(if n >= 500 { 10 } else { 30 });
        group.bench_function(format!("{n}_bodies"), |b| {
            b.iter(|| solve(&model).map(|s| s.modes.len()))
        });
    }
    group.finish();
}

fn sparse(c: &mut Criterion) {
    let mut group = c.benchmark_group("lowest20");
    group.sample_size(10);
    let sizes: &[(usize, usize)] = if measuring() {
        &[(20, 10), (40, 25), (100, 100)]
    } else {
        &[(20, 10)]
    };
    for &(nx, ny) in sizes {
        let model = lattice(nx, ny, true);
        group.bench_function(format!("{}_bodies", nx * ny), |b| {
            b.iter(|| {
                solve_selected(&model, Selection::Lowest(20), SolverChoice::Sparse)
                    .map(|s| s.modes.len())
            })
        });
    }
    group.finish();
}

/// The lowest 200 modes of a 1 000-tile lattice, and its modes 151 to 170
/// as a band, both in slices (the test runner's smoke test: 200 tiles).
fn sliced(c: &mut Criterion) {
    let mut group = c.benchmark_group("sliced");
    group.sample_size(10);
    let (nx, ny) = if measuring() { (40, 25) } else { (20, 10) };
    let model = lattice(nx, ny, true);
    let lowest = |k| solve_selected(&model, Selection::Lowest(k), SolverChoice::Sparse);
    let modes = lowest(200).expect("the lowest 200 modes");
    let between = |i: usize| 0.5 * (modes.modes[i - 1].frequency_hz + modes.modes[i].frequency_hz);
    let band = Selection::Band {
        fmin_hz: between(150),
        fmax_hz: between(170),
    };
    group.bench_function(format!("lowest200_{}_bodies", nx * ny), |b| {
        b.iter(|| lowest(200).map(|s| s.modes.len()))
    });
    group.bench_function(format!("band_above_150_{}_bodies", nx * ny), |b| {
        b.iter(|| solve_selected(&model, band, SolverChoice::Sparse).map(|s| s.modes.len()))
    });
    group.finish();
}

fn warm(c: &mut Criterion) {
    let mut group = c.benchmark_group("warm_resolve");
    group.sample_size(30);
    let base = lattice(20, 10, true);
    let mut warm = WarmStart::default();
    let _ = solve_warm(
        &base,
        Selection::Lowest(20),
        SolverChoice::Sparse,
        &mut warm,
    );
    // The slider: one link's axial stiffness moves by a few per cent a step.
    let link = base
        .connections
        .iter()
        .position(|c| c.name.starts_with("linkx"))
        .unwrap_or(0);
    let mut step = 0u32;
    group.bench_function("200_bodies_one_connection", |b| {
        b.iter(|| {
            step += 1;
            let mut model = base.clone();
            if let StiffnessForm::Diagonal { k, .. } = &mut model.connections[link].stiffness {
                k[0] *= 1.0 + 0.02 * f64::from(step % 7);
            }
            solve_warm(
                &model,
                Selection::Lowest(20),
                SolverChoice::Sparse,
                &mut warm,
            )
            .map(|s| s.modes.len())
        })
    });
    group.finish();
}

criterion_group!(benches, dense, sparse, sliced, warm);
criterion_main!(benches);

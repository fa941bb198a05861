//! Solve time (assembly, eigen, energies) for 4, 50 and 500 bodies.
//! `scripts/eigh_compare.py` solves the same matrices with
//! `scipy.linalg.eigh`; `cargo run --release --example export_matrices`
//! writes them.

use criterion::{criterion_group, criterion_main, Criterion};
use modescope::model::synthetic::plate_row;
use modescope::solve::solve;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    for n in [4, 50, 500] {
        let model = plate_row(n);
        group.sample_size(if n >= 500 { 10 } else { 30 });
        group.bench_function(format!("{n}_bodies"), |b| {
            b.iter(|| solve(&model).map(|s| s.modes.len()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

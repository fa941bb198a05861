//! Products of tall, narrow matrices (a Krylov space of tens of columns
//! over tens of thousands of coordinates) shared between threads by rows.
//!
//! These products are bound by reading the tall operand, and one thread
//! cannot draw the memory bandwidth two can. faer's own parallel product
//! splits them in ways that leave much of it on one thread: on two cores,
//! for a 60 000 × 60 space and a block of six, `Vᵀ W` took 2.6–2.8 ms with
//! faer's two threads and 1.4 ms split by rows here, `W − V H` 3.6–3.9 ms
//! against 2.4–2.8 ms (one thread: 2.9 and 5.7–6.2 ms).

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Below this many entries of the tall operand a product stays on the
/// calling thread (the hand-off costs more than it gains on two cores).
const SHARED_FROM: usize = 1 << 18;

/// Rows a share of a product holds at least.
const ROWS_MIN: usize = 2048;

/// How many shares a product over `rows × cols` entries is cut into.
fn shares(rows: usize, cols: usize) -> usize {
    if rows * cols < SHARED_FROM {
        1
    } else {
        rayon::current_num_threads().min(rows / ROWS_MIN).max(1)
    }
}

/// `dst ← dst + alpha · lhs · rhs` (or `dst ← alpha · lhs · rhs` with
/// [`Accum::Replace`]), `lhs` tall: the rows of `dst` and `lhs` shared.
pub fn tall_times(
    dst: MatMut<'_, f64>,
    accum: Accum,
    lhs: MatRef<'_, f64>,
    rhs: MatRef<'_, f64>,
    alpha: f64,
) {
    let pieces = shares(lhs.nrows(), lhs.ncols());
    split_times(dst, accum, lhs, rhs, alpha, pieces);
}

fn split_times(
    dst: MatMut<'_, f64>,
    accum: Accum,
    lhs: MatRef<'_, f64>,
    rhs: MatRef<'_, f64>,
    alpha: f64,
    pieces: usize,
) {
    if pieces <= 1 {
        matmul(dst, accum, lhs, rhs, alpha, Par::Seq);
        return;
    }
    let half = pieces / 2;
    let mid = dst.nrows() * half / pieces;
    let (d0, d1) = dst.split_at_row_mut(mid);
    let (l0, l1) = lhs.split_at_row(mid);
    rayon::join(
        || split_times(d0, accum, l0, rhs, alpha, half),
        || split_times(d1, accum, l1, rhs, alpha, pieces - half),
    );
}

/// `aᵀ b` for tall `a` and `b` with the same rows: each share's rows
/// summed on its own thread, the shares' sums added.
pub fn tall_transpose_times(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let pieces = shares(a.nrows(), a.ncols().max(b.ncols()));
    split_transpose_times(a, b, pieces)
}

fn split_transpose_times(a: MatRef<'_, f64>, b: MatRef<'_, f64>, pieces: usize) -> Mat<f64> {
    if pieces <= 1 {
        let mut h = Mat::<f64>::zeros(a.ncols(), b.ncols());
        matmul(h.as_mut(), Accum::Replace, a.transpose(), b, 1.0, Par::Seq);
        return h;
    }
    let half = pieces / 2;
    let mid = a.nrows() * half / pieces;
    let (a0, a1) = a.split_at_row(mid);
    let (b0, b1) = b.split_at_row(mid);
    let (h0, h1) = rayon::join(
        || split_transpose_times(a0, b0, half),
        || split_transpose_times(a1, b1, pieces - half),
    );
    h0 + h1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tall(rows: usize, cols: usize, seed: usize) -> Mat<f64> {
        Mat::from_fn(rows, cols, |i, j| {
            ((i * 7 + j * 13 + seed) % 17) as f64 - 8.0
        })
    }

    #[test]
    fn shared_products_equal_the_products_on_one_thread() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        // Large enough to be shared three ways, and small enough not to be.
        for rows in [40_000, 500] {
            let (v, w, h) = (tall(rows, 30, 1), tall(rows, 6, 2), tall(30, 6, 3));
            let mut expected = Mat::<f64>::zeros(30, 6);
            matmul(
                expected.as_mut(),
                Accum::Replace,
                v.transpose(),
                w.as_ref(),
                1.0,
                Par::Seq,
            );
            let got = pool.install(|| tall_transpose_times(v.as_ref(), w.as_ref()));
            assert!((&got - &expected).norm_max() <= 1e-12 * expected.norm_max());

            let mut expected = w.clone();
            matmul(
                expected.as_mut(),
                Accum::Add,
                v.as_ref(),
                h.as_ref(),
                -0.5,
                Par::Seq,
            );
            let mut got = w.clone();
            pool.install(|| tall_times(got.as_mut(), Accum::Add, v.as_ref(), h.as_ref(), -0.5));
            assert!((&got - &expected).norm_max() <= 1e-12 * expected.norm_max());
        }
    }
}

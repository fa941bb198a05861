//! Building the reduced `K` and `M` from 6×6 body-pair blocks in time
//! and memory proportional to their entries.
//!
//! Every connection adds `Gₛᵀ K Gₜ` to the block of each pair of its
//! sides; those are summed per body pair first (a lattice of 10 000 tiles
//! has 50 000 connections but 30 000 body pairs), then pushed through the
//! expansion `q = T y` as lower-triangle entries, summed per column
//! without sorting the whole list, and mirrored. Only the lower triangle
//! is ever summed, so the result is symmetric bit for bit.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use nalgebra::Matrix6;

/// 6×6 blocks of a symmetric matrix on model coordinates, keyed by body
/// pair `(a, b)` with `a ≤ b`; the block `(b, a)` is the transpose.
#[derive(Debug, Default)]
pub struct BodyBlocks {
    index: HashMap<(usize, usize), usize, BuildHasherDefault<PairHasher>>,
    blocks: Vec<((usize, usize), Matrix6<f64>)>,
}

impl BodyBlocks {
    /// Adds the block coupling body `a`'s rows to body `b`'s columns.
    /// A pair with `a > b` is skipped: its caller adds the transpose as
    /// `(b, a)` too (every side pair of a connection is visited).
    pub fn add(&mut self, a: usize, b: usize, block: &Matrix6<f64>) {
        if a > b {
            return;
        }
        let next = self.blocks.len();
        let slot = *self.index.entry((a, b)).or_insert(next);
        if slot == next {
            self.blocks.push(((a, b), Matrix6::zeros()));
        }
        self.blocks[slot].1 += block;
    }

    /// The matrix on the reduced coordinates `Tᵀ A T`, where row `i` of
    /// `T` is `expansion[i]` (pairs of reduced index and coefficient).
    pub fn reduce(&self, n: usize, expansion: &[Vec<(usize, f64)>]) -> SparseColMat<usize, f64> {
        // A body-pair block holds at most 36 entries, each spread over its
        // coordinates' expansions (one term each where nothing is tied):
        // reserved once, not grown by copies.
        let mut lower = LowerEntries::with_capacity(36 * self.blocks.len());
        for &((a, b), block) in &self.blocks {
            // (A + Aᵀ)/2 on the diagonal blocks guards the rounding of the
            // block products; an off-diagonal block stands for itself and
            // its transpose.
            let (block, diagonal) = if a == b {
                (0.5 * (block + block.transpose()), true)
            } else {
                (block, false)
            };
            for i in 0..6 {
                for j in 0..6 {
                    let v = block[(i, j)];
                    if v == 0.0 {
                        continue;
                    }
                    for &(p, x) in &expansion[6 * a + i] {
                        for &(q, y) in &expansion[6 * b + j] {
                            // x·y first: the same product either way round.
                            let w = (x * y) * v;
                            let w = match (diagonal, p == q) {
                                (true, true) | (false, false) => w,
                                (true, false) => 0.5 * w,
                                (false, true) => 2.0 * w,
                            };
                            lower.push(p.max(q), p.min(q), w);
                        }
                    }
                }
            }
        }
        lower.into_full(n)
    }
}

/// A multiply-and-rotate hash (the Firefox one) for body-pair keys: the
/// keys are our own indices, not input an attacker picks, and the default
/// SipHash cost more than the block sums themselves on a lattice of
/// 50 000 connections. The blocks keep their insertion order, so the
/// result does not depend on the hash.
#[derive(Debug, Default)]
struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.add(u64::from(b));
        }
    }

    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
}

impl PairHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

/// Unsorted lower-triangle entries `(row ≥ col)`, duplicates summed later.
#[derive(Debug, Default)]
struct LowerEntries {
    rows: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl LowerEntries {
    fn with_capacity(entries: usize) -> LowerEntries {
        LowerEntries {
            rows: Vec::with_capacity(entries),
            cols: Vec::with_capacity(entries),
            vals: Vec::with_capacity(entries),
        }
    }

    fn push(&mut self, row: usize, col: usize, val: f64) {
        // Coordinates of a model beyond 4·10⁹ would not fit in memory anyway.
        self.rows.push(row as u32);
        self.cols.push(col as u32);
        self.vals.push(val);
    }

    /// Sums duplicates per column and mirrors into full symmetric
    /// storage with sorted rows.
    fn into_full(self, n: usize) -> SparseColMat<usize, f64> {
        // Bucket by column (a counting sort).
        let mut start = vec![0usize; n + 1];
        for &c in &self.cols {
            start[c as usize + 1] += 1;
        }
        for j in 0..n {
            start[j + 1] += start[j];
        }
        let mut fill = start.clone();
        let mut bucket = vec![(0u32, 0.0f64); self.vals.len()];
        for ((&r, &c), &v) in self.rows.iter().zip(&self.cols).zip(&self.vals) {
            let slot = &mut fill[c as usize];
            bucket[*slot] = (r, v);
            *slot += 1;
        }
        drop(self);
        // Sum each column's duplicates (a marker per row), rows sorted.
        let mut marker = vec![usize::MAX; n];
        let mut lower_ptr = vec![0usize; n + 1];
        let mut lower_rows: Vec<usize> = Vec::with_capacity(bucket.len());
        let mut lower_vals: Vec<f64> = Vec::with_capacity(bucket.len());
        let mut col: Vec<(usize, f64)> = Vec::new();
        for j in 0..n {
            let begin = lower_rows.len();
            for &(r, v) in &bucket[start[j]..start[j + 1]] {
                let r = r as usize;
                if marker[r] != usize::MAX && marker[r] >= begin {
                    lower_vals[marker[r]] += v;
                } else {
                    marker[r] = lower_rows.len();
                    lower_rows.push(r);
                    lower_vals.push(v);
                }
            }
            col.clear();
            col.extend(
                lower_rows[begin..]
                    .iter()
                    .copied()
                    .zip(lower_vals[begin..].iter().copied()),
            );
            col.sort_unstable_by_key(|e| e.0);
            for (k, &(r, v)) in col.iter().enumerate() {
                lower_rows[begin + k] = r;
                lower_vals[begin + k] = v;
            }
            lower_ptr[j + 1] = lower_rows.len();
        }
        // Full column j: the strict lower part of row j (entries (j, c),
        // c < j, met in increasing c), then column j's lower part.
        let mut count = vec![0usize; n];
        for j in 0..n {
            count[j] += lower_ptr[j + 1] - lower_ptr[j];
            for &r in &lower_rows[lower_ptr[j]..lower_ptr[j + 1]] {
                if r != j {
                    count[r] += 1;
                }
            }
        }
        let mut col_ptr = vec![0usize; n + 1];
        for j in 0..n {
            col_ptr[j + 1] = col_ptr[j] + count[j];
        }
        let nnz = col_ptr[n];
        let mut row_idx = vec![0usize; nnz];
        let mut val = vec![0.0; nnz];
        let mut next = col_ptr[..n].to_vec();
        for j in 0..n {
            for p in lower_ptr[j]..lower_ptr[j + 1] {
                let r = lower_rows[p];
                if r != j {
                    row_idx[next[r]] = j;
                    val[next[r]] = lower_vals[p];
                    next[r] += 1;
                }
            }
            for p in lower_ptr[j]..lower_ptr[j + 1] {
                row_idx[next[j]] = lower_rows[p];
                val[next[j]] = lower_vals[p];
                next[j] += 1;
            }
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        SparseColMat::new(symbolic, val)
    }
}

//! A supernodal `LDLᵀ` of our own on faer's symbolic analysis and in its
//! storage (the substitutions and the pivot count read it as they read
//! faer's), with the two sides of the elimination tree factored side by
//! side.
//!
//! faer 0.24 factors the supernodes one after another on one thread; its
//! parallel mode shares only the dense kernels, which on the many small
//! supernodes of a large assembly costs more than it gains (the 10 000-tile
//! lattice: 236–291 ms against 201–243 ms on one thread). The supernodes of
//! two disjoint subtrees read and write only their own subtree's values,
//! so they can be factored at the same time; the supernodes above both
//! (the top) follow, each gathering its updates on two threads.
//!
//! The algorithm is faer's left-looking one: a supernode sums the entries
//! of `K − σ M` and the updates of the supernodes below it that reach its
//! columns, its diagonal block is factored `L D Lᵀ` without pivoting (a
//! zero pivot fails, as faer's does) and the rows below are solved
//! against it.

use std::ops::Range;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LdltRegularization,
};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::{Accum, MatMut, MatRef, Par};

use super::tree_split::{supernode_of_column, TreeSplit};

/// `K − σ M` on a pattern holding both triangles (exactly symmetric), in
/// the coordinates' own order, with the factor's ordering.
pub struct ShiftedPencil<'a> {
    /// Column starts of the pattern (both triangles).
    pub col_ptr: &'a [usize],
    /// Row of each entry, ascending in each column.
    pub row_idx: &'a [usize],
    /// `K` on the pattern, N/m (and N·m/rad, N/rad).
    pub k: &'a [f64],
    /// `M` on the pattern, kg (and kg·m, kg·m²).
    pub m: &'a [f64],
    /// The shift σ, rad²/s².
    pub sigma: f64,
    /// The factor's coordinate at each place: `forward[new] = old`.
    pub forward: &'a [usize],
    /// `inverse[old] = new`.
    pub inverse: &'a [usize],
}

/// Which supernodes update which: for each supernode, the lower-numbered
/// supernodes whose rows reach its columns (faer keeps its own map
/// private), and the arithmetic each supernode's factorisation costs.
#[derive(Debug, Clone)]
pub struct Updates {
    ptr: Vec<usize>,
    from: Vec<usize>,
    /// Multiply-adds of each supernode's gather and dense factorisation.
    pub work: Vec<f64>,
}

/// Below this many multiply-adds an update is summed by plain loops: a
/// call into faer's product costs more than the arithmetic.
const SMALL_UPDATE: usize = 4096;

/// A top supernode gathers on two threads from this many multiply-adds on.
const SHARED_GATHER: f64 = 2e6;

/// Dense kernels of a top supernode run on two threads from this many
/// columns on.
const SHARED_DENSE_COLS: usize = 96;

impl Updates {
    /// The map of a supernodal structure.
    pub fn of(sn: &SymbolicSupernodalCholesky<usize>) -> Updates {
        let ns = sn.n_supernodes();
        let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
        let of_col = supernode_of_column(sn);
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut work: Vec<f64> = (0..ns)
            .map(|s| {
                let c = (end[s] - begin[s]) as f64;
                let p = sn.supernode(s).pattern().len() as f64;
                c * c * c / 3.0 + c * c * p
            })
            .collect();
        for d in 0..ns {
            let pattern = sn.supernode(d).pattern();
            let d_cols = (end[d] - begin[d]) as f64;
            let mut i = 0;
            while i < pattern.len() {
                let s = of_col[pattern[i]];
                let mid = pattern[i..].partition_point(|&r| r < end[s]);
                let rows = (pattern.len() - i) as f64;
                work[s] += rows * mid as f64 * d_cols;
                pairs.push((s, d));
                i += mid;
            }
        }
        let mut ptr = vec![0usize; ns + 1];
        for &(s, _) in &pairs {
            ptr[s + 1] += 1;
        }
        for s in 0..ns {
            ptr[s + 1] += ptr[s];
        }
        let mut next = ptr.clone();
        let mut from = vec![0usize; pairs.len()];
        for &(s, d) in &pairs {
            from[next[s]] = d;
            next[s] += 1;
        }
        Updates { ptr, from, work }
    }

    /// Whether a top supernode `s` gathers its updates on two threads
    /// (where there are two).
    pub fn gathered_on_two_threads(
        &self,
        sn: &SymbolicSupernodalCholesky<usize>,
        s: usize,
    ) -> bool {
        sn.supernode_end()[s] - sn.supernode_begin()[s] >= SHARED_DENSE_COLS
            && self.work[s] >= SHARED_GATHER
            && self.of_supernode(s).len() > 1
    }

    fn of_supernode(&self, s: usize) -> &[usize] {
        &self.from[self.ptr[s]..self.ptr[s + 1]]
    }
}

/// The factor's values, in faer's supernodal storage, of `a`: the two
/// sides of `split` on two threads, then its top; or every supernode in
/// order on this thread. `None` at a zero pivot.
pub fn factor_ldlt(
    sn: &SymbolicSupernodalCholesky<usize>,
    updates: &Updates,
    a: &ShiftedPencil<'_>,
    split: Option<&TreeSplit>,
) -> Option<Vec<f64>> {
    let len = sn.len_val();
    let mut l: Vec<f64> = Vec::new();
    // Written on every core: the first touch of a large factor's fresh
    // pages is a good part of its cost.
    {
        use rayon::prelude::*;
        l.par_extend(rayon::iter::repeat_n(0.0, len));
    }
    let Some(split) = split else {
        let mut worker = Worker::new(sn);
        for s in 0..sn.n_supernodes() {
            worker.supernode(sn, updates, a, s, 0, &mut l, Par::Seq)?;
        }
        return Some(l);
    };
    let ptr = sn.col_ptr_for_val();
    let [first, second] = sides_of(&mut l, ptr, split);
    let side = |pieces: Vec<(Range<usize>, &mut [f64])>| -> Option<()> {
        let mut worker = Worker::new(sn);
        for (range, piece) in pieces {
            let base = ptr[range.start];
            for s in range {
                worker.supernode(sn, updates, a, s, base, piece, Par::Seq)?;
            }
        }
        Some(())
    };
    let (one, two) = rayon::join(|| side(first), || side(second));
    one.and(two)?;
    let mut worker = Worker::new(sn);
    let threads = rayon::current_num_threads();
    for &s in &split.top {
        let par = match threads > 1
            && sn.supernode_end()[s] - sn.supernode_begin()[s] >= SHARED_DENSE_COLS
        {
            true => Par::rayon(threads),
            false => Par::Seq,
        };
        worker.supernode(sn, updates, a, s, 0, &mut l, par)?;
    }
    Some(l)
}

/// The factor's values cut into each side's subtrees (the top's are left
/// out): each piece with its supernodes.
fn sides_of<'l>(
    l: &'l mut [f64],
    ptr: &[usize],
    split: &TreeSplit,
) -> [Vec<(Range<usize>, &'l mut [f64])>; 2] {
    let mut ranges: Vec<(Range<usize>, usize)> = split
        .sides
        .iter()
        .enumerate()
        .flat_map(|(i, side)| side.iter().map(move |r| (r.clone(), i)))
        .collect();
    ranges.sort_by_key(|(r, _)| r.start);
    let mut sides: [Vec<(Range<usize>, &mut [f64])>; 2] = [Vec::new(), Vec::new()];
    let mut rest = l;
    let mut at = 0;
    for (range, i) in ranges {
        let (start, end) = (ptr[range.start], ptr[range.end]);
        let (_, tail) = rest.split_at_mut(start - at);
        let (piece, tail) = tail.split_at_mut(end - start);
        sides[i].push((range, piece));
        rest = tail;
        at = end;
    }
    sides
}

/// One thread's scratch: where each row of the current supernode sits,
/// room for the updates' products (and a helper's, with its sum, for a
/// top supernode gathered on two threads), and the dense kernels' stack.
struct Worker {
    local: Vec<usize>,
    scratch: Scratch,
    helper: Scratch,
    extra: Vec<f64>,
    stack: MemBuffer,
}

impl Worker {
    fn new(sn: &SymbolicSupernodalCholesky<usize>) -> Worker {
        let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
        let widest = (0..sn.n_supernodes())
            .map(|s| end[s] - begin[s])
            .max()
            .unwrap_or(0);
        Worker {
            local: vec![usize::MAX; sn.nrows()],
            scratch: Scratch::default(),
            helper: Scratch::default(),
            extra: Vec::new(),
            stack: MemBuffer::new(cholesky_in_place_scratch::<f64>(
                widest,
                Par::rayon(rayon::current_num_threads()),
                Default::default(),
            )),
        }
    }

    /// Factors supernode `s`, whose values and its descendants' lie in
    /// `l` from value `base` on.
    #[allow(clippy::too_many_arguments)]
    fn supernode(
        &mut self,
        sn: &SymbolicSupernodalCholesky<usize>,
        updates: &Updates,
        a: &ShiftedPencil<'_>,
        s: usize,
        base: usize,
        l: &mut [f64],
        par: Par,
    ) -> Option<()> {
        let ptr = sn.col_ptr_for_val();
        let (start, end) = (sn.supernode_begin()[s], sn.supernode_end()[s]);
        let pattern = sn.supernode(s).pattern();
        let cols = end - start;
        let nrows = cols + pattern.len();
        for (i, &r) in pattern.iter().enumerate() {
            self.local[r] = cols + i;
        }
        let (head, tail) = l.split_at_mut(ptr[s] - base);
        let ls = &mut tail[..ptr[s + 1] - ptr[s]];
        for j in start..end {
            let c = a.forward[j];
            let col = &mut ls[(j - start) * nrows..(j - start + 1) * nrows];
            for p in a.col_ptr[c]..a.col_ptr[c + 1] {
                let i = a.inverse[a.row_idx[p]];
                if i < j {
                    continue;
                }
                let at = if i >= end { self.local[i] } else { i - start };
                col[at] += a.k[p] - a.sigma * a.m[p];
            }
        }
        let from = updates.of_supernode(s);
        let view = View {
            sn,
            head,
            base,
            local: &self.local,
            start,
            end,
            nrows,
        };
        if par != Par::Seq && updates.gathered_on_two_threads(sn, s) {
            // Two halves of the updates' work, the second summed apart and
            // added.
            let (mine, theirs) = from.split_at(view.half_of(from));
            let (scratch, helper, extra) = (&mut self.scratch, &mut self.helper, &mut self.extra);
            extra.clear();
            extra.resize(ls.len(), 0.0);
            rayon::join(
                || mine.iter().for_each(|&d| view.gather(d, ls, scratch)),
                || theirs.iter().for_each(|&d| view.gather(d, extra, helper)),
            );
            for (x, y) in ls.iter_mut().zip(extra.iter()) {
                *x += y;
            }
        } else {
            for &d in from {
                view.gather(d, ls, &mut self.scratch);
            }
        }
        let ls = MatMut::from_column_major_slice_mut(ls, nrows, cols);
        let (mut top, mut bottom) = ls.split_at_row_mut(cols);
        cholesky_in_place(
            top.as_mut(),
            LdltRegularization::default(),
            par,
            MemStack::new(&mut self.stack),
            Default::default(),
        )
        .ok()?;
        for j in 1..cols {
            for i in 0..j {
                top[(i, j)] = 0.0;
            }
        }
        solve_unit_lower_triangular_in_place(top.as_ref(), bottom.as_mut().transpose_mut(), par);
        for j in 0..cols {
            let inv = top[(j, j)].recip();
            for i in 0..pattern.len() {
                bottom[(i, j)] *= inv;
            }
        }
        for &r in pattern {
            self.local[r] = usize::MAX;
        }
        Some(())
    }
}

/// What a supernode's updates read: its place among the columns and rows,
/// and the finished values of the supernodes below it.
#[derive(Clone, Copy)]
struct View<'v> {
    sn: &'v SymbolicSupernodalCholesky<usize>,
    head: &'v [f64],
    base: usize,
    local: &'v [usize],
    start: usize,
    end: usize,
    nrows: usize,
}

#[derive(Default)]
struct Scratch {
    rows: Vec<usize>,
    product: Vec<f64>,
    scaled: Vec<f64>,
}

impl View<'_> {
    /// Where the updates `from` are cut in two of about equal work.
    fn half_of(&self, from: &[usize]) -> usize {
        let sn = self.sn;
        let work: Vec<f64> = from
            .iter()
            .map(|&d| {
                let d_cols = sn.supernode_end()[d] - sn.supernode_begin()[d];
                let pattern = sn.supernode(d).pattern();
                let first = pattern.partition_point(|&r| r < self.start);
                let mid = pattern[first..].partition_point(|&r| r < self.end);
                ((pattern.len() - first) * mid * d_cols) as f64
            })
            .collect();
        let total: f64 = work.iter().sum();
        let mut sum = 0.0;
        work.iter()
            .position(|&w| {
                sum += w;
                sum >= 0.5 * total
            })
            .map_or(from.len(), |i| i + 1)
            .min(from.len() - 1)
    }

    /// `Ls ← Ls − L_d D_d L_dᵀ` on the rows and columns of supernode `d`'s
    /// pattern that fall in this supernode (lower triangle only).
    fn gather(&self, d: usize, ls: &mut [f64], scratch: &mut Scratch) {
        let sn = self.sn;
        let ptr = sn.col_ptr_for_val();
        let d_cols = sn.supernode_end()[d] - sn.supernode_begin()[d];
        let d_pattern = sn.supernode(d).pattern();
        let d_rows = d_cols + d_pattern.len();
        let ld = &self.head[ptr[d] - self.base..ptr[d + 1] - self.base];
        let first = d_pattern.partition_point(|&r| r < self.start);
        let mid = d_pattern[first..].partition_point(|&r| r < self.end);
        let m = d_pattern.len() - first;
        let rows = &mut scratch.rows;
        rows.clear();
        rows.extend(
            d_pattern[first..first + mid]
                .iter()
                .map(|&r| r - self.start),
        );
        rows.extend(d_pattern[first + mid..].iter().map(|&r| self.local[r]));
        let row0 = d_cols + first;
        let nrows = self.nrows;
        if m * mid * d_cols < SMALL_UPDATE {
            for j in 0..mid {
                let target = &mut ls[rows[j] * nrows..(rows[j] + 1) * nrows];
                for k in 0..d_cols {
                    let column = &ld[k * d_rows..(k + 1) * d_rows];
                    let w = column[row0 + j] * column[k];
                    for (&r, &x) in rows[j..].iter().zip(&column[row0 + j..row0 + m]) {
                        target[r] -= x * w;
                    }
                }
            }
            return;
        }
        let scaled = &mut scratch.scaled;
        scaled.clear();
        for k in 0..d_cols {
            let column = &ld[k * d_rows..(k + 1) * d_rows];
            scaled.extend(column[row0..row0 + mid].iter().map(|&x| x * column[k]));
        }
        let product = &mut scratch.product;
        product.clear();
        product.resize(m * mid, 0.0);
        let below = MatRef::from_column_major_slice(ld, d_rows, d_cols).subrows(row0, m);
        let w = MatRef::from_column_major_slice(scaled, mid, d_cols);
        matmul(
            MatMut::from_column_major_slice_mut(product, m, mid),
            Accum::Replace,
            below,
            w.transpose(),
            1.0,
            Par::Seq,
        );
        for j in 0..mid {
            let target = &mut ls[rows[j] * nrows..(rows[j] + 1) * nrows];
            for (&r, &x) in rows[j..].iter().zip(&product[j * m + j..(j + 1) * m]) {
                target[r] -= x;
            }
        }
    }
}

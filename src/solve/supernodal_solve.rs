//! The forward and backward substitutions of a supernodal `LLᵀ` or
//! `LDLᵀ` factor for a narrow block of right-hand sides.
//!
//! The shift-invert Krylov solve spends most of its time here: a block
//! of 3 to 12 columns against a factor of millions of values. The
//! library's solve multiplies each supernode's off-diagonal panel by the
//! block through a general matrix product, which copies ("packs") the
//! panel before every product: for so few columns the copy costs about
//! as much as the arithmetic (11 % and 13 % of the whole process on the
//! 10 000-tile lattice), and the factor is read three times per pass.
//! Here the block is kept row-major (a coordinate's columns side by
//! side, so the scatter into a supernode's pattern touches contiguous
//! values) and each panel is streamed once, four of its columns at a
//! time, with the block's width a compile-time constant so that the
//! inner products unroll, compiled for AVX2 and FMA where the processor
//! has them (pulp's dispatch, as faer's own kernels; every product is
//! added by a fused multiply-add, so the compiler need not keep products
//! and sums apart). The diagonal block is solved four columns at a time
//! too: each group's own triangle, then the group against the rows below
//! it, so a row of the block is loaded and stored once per group, not
//! once per column. A supernode of a body or two (up to [`FUSED_MAX`]
//! columns) updates the rows below it straight in the block instead of
//! through a gathered copy.
//!
//! Each entry is the same sum of the same products as in the library's
//! solve, in another order: the two agree to rounding. On the 10 000-tile
//! lattice a 6-column solve (two halves side by side) took 34–36 ms
//! against the library's 42–45. Two threads now share one solve by
//! subtrees of the elimination tree ([`TreeSplit`]), each reading its
//! part of the factor once.

use std::ops::Range;

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::MatMut;

use super::tree_split::TreeSplit;

/// A supernodal factor's values with the structure they lie on:
/// `values` as the factorisation wrote them (column-major panels, one
/// per supernode, the diagonal block on top), `unit` for an `LDLᵀ`
/// (unit lower `L`, `D` on the panel diagonals) rather than an `LLᵀ`.
pub struct Supernodal<'a> {
    /// The supernodes and their row patterns.
    pub symbolic: &'a SymbolicSupernodalCholesky<usize>,
    /// The factor's values, `symbolic.len_val()` of them.
    pub values: &'a [f64],
    /// `LDLᵀ` (`true`) or `LLᵀ` (`false`).
    pub unit: bool,
    /// The fill-reducing permutation `(forward, inverse)`:
    /// `forward[new] = old` coordinate; `None` for the identity.
    pub perm: Option<(&'a [usize], &'a [usize])>,
    /// Subtrees for two threads to substitute side by side
    /// ([`TreeSplit`]); `None` for one thread.
    pub split: Option<&'a TreeSplit>,
}

impl Supernodal<'_> {
    /// Overwrites `rhs` (`n × k`) with `A⁻¹ rhs`, `A` the factored matrix
    /// (a block wider than eight columns in slices of eight).
    pub fn solve_in_place(&self, mut rhs: MatMut<'_, f64>) {
        let mut from = 0;
        while from < rhs.ncols() {
            let w = (rhs.ncols() - from).min(8);
            let part = rhs.as_mut().subcols_mut(from, w);
            match w {
                1 => self.solve_narrow::<1>(part),
                2 => self.solve_narrow::<2>(part),
                3 => self.solve_narrow::<3>(part),
                4 => self.solve_narrow::<4>(part),
                5 => self.solve_narrow::<5>(part),
                6 => self.solve_narrow::<6>(part),
                7 => self.solve_narrow::<7>(part),
                _ => self.solve_narrow::<8>(part),
            }
            from += w;
        }
    }

    /// [`Supernodal::solve_in_place`] for exactly `K` columns: permuted
    /// into rows of `K`, substituted, permuted back.
    fn solve_narrow<const K: usize>(&self, mut rhs: MatMut<'_, f64>) {
        let n = rhs.nrows();
        let mut x = vec![[0.0; K]; n];
        for (i, row) in x.iter_mut().enumerate() {
            let from = self.perm.map_or(i, |(fwd, _)| fwd[i]);
            for (c, v) in row.iter_mut().enumerate() {
                *v = rhs[(from, c)];
            }
        }
        match self.split {
            Some(split) => self.substitute_split(split, &mut x),
            None => self.sweep(&mut x, Pass::Whole),
        }
        for i in 0..n {
            let at = self.perm.map_or(i, |(_, inv)| inv[i]);
            for c in 0..K {
                rhs[(i, c)] = x[at][c];
            }
        }
    }

    /// `pass` on `x`, compiled for the processor's vector instructions.
    fn sweep<const K: usize>(&self, x: &mut [[f64; K]], pass: Pass<'_>) {
        pulp::Arch::new().dispatch(Sweep {
            factor: self,
            x,
            pass,
        });
    }

    /// The whole substitution with the two sides of `split` side by side:
    /// the second side works on a copy of the block whose top rows start
    /// at zero (they gather its updates, added afterwards), then the top
    /// on its own, then both sides' backward sweeps (the copy given the
    /// top's finished rows), each side's own rows copied back.
    fn substitute_split<const K: usize>(&self, split: &TreeSplit, x: &mut [[f64; K]]) {
        let sn = self.symbolic;
        let top_columns = || {
            split
                .top
                .iter()
                .map(|&s| sn.supernode_begin()[s]..sn.supernode_end()[s])
        };
        let mut other = x.to_vec();
        for cols in top_columns() {
            other[cols].fill([0.0; K]);
        }
        let [first, second] = &split.sides;
        rayon::join(
            || self.sweep(x, Pass::Forward(first)),
            || self.sweep(&mut other, Pass::Forward(second)),
        );
        for cols in TreeSplit::columns(sn, second) {
            x[cols.clone()].copy_from_slice(&other[cols]);
        }
        for cols in top_columns() {
            for r in cols {
                for c in 0..K {
                    x[r][c] += other[r][c];
                }
            }
        }
        self.sweep(x, Pass::Top(&split.top));
        for cols in top_columns() {
            other[cols.clone()].copy_from_slice(&x[cols]);
        }
        rayon::join(
            || self.sweep(x, Pass::Backward(first)),
            || self.sweep(&mut other, Pass::Backward(second)),
        );
        for cols in TreeSplit::columns(sn, second) {
            x[cols.clone()].copy_from_slice(&other[cols]);
        }
    }

    /// Supernode `s` of the forward sweep `x ← D⁻¹ L⁻¹ x` (or `L⁻¹ x`):
    /// its own rows solved, its updates subtracted from its ancestors'
    /// rows, then (`LDLᵀ`) its rows divided by their pivots.
    #[inline(always)]
    fn forward_at<const K: usize>(&self, s: usize, x: &mut [[f64; K]], tmp: &mut Vec<[f64; K]>) {
        let p = self.panel(s);
        let top = &mut x[p.begin..p.begin + p.size];
        // The diagonal block four columns at a time: each group's own
        // triangle, then its product with the rows below it in the block
        // (each row loaded and stored once per group, not once a column).
        let mut j = 0;
        while j < p.size {
            let end = (j + 4).min(p.size);
            for q in j..end {
                let col = p.column(q);
                if !self.unit {
                    let d = col[q];
                    for v in top[q].iter_mut() {
                        *v /= d;
                    }
                }
                let xq = top[q];
                for (row, l) in top[q + 1..end].iter_mut().zip(&col[q + 1..end]) {
                    for c in 0..K {
                        row[c] -= l * xq[c];
                    }
                }
            }
            if end - j == 4 {
                let (done, below) = top.split_at_mut(end);
                let cols: [&[f64]; 4] = std::array::from_fn(|q| &p.column(j + q)[end..p.size]);
                subtract_times4(
                    cols,
                    [done[j], done[j + 1], done[j + 2], done[j + 3]],
                    below,
                );
            } else {
                for q in j..end {
                    let xq = top[q];
                    subtract_times1(&p.column(q)[end..p.size], xq, &mut top[end..]);
                }
            }
            j = end;
        }
        if p.size <= FUSED_MAX {
            p.rows_below_in_block::<K, true>(x);
        } else {
            tmp.clear();
            tmp.resize(p.pattern.len(), [0.0; K]);
            p.subtract_times_top(top, tmp);
            for (t, &r) in tmp.iter().zip(p.pattern) {
                for c in 0..K {
                    x[r][c] += t[c];
                }
            }
        }
        if self.unit {
            for j in 0..p.size {
                let d = p.column(j)[j];
                for v in x[p.begin + j].iter_mut() {
                    *v /= d;
                }
            }
        }
    }

    /// Supernode `s` of the backward sweep `x ← L⁻ᵀ x`: its rows less the
    /// products with its ancestors' (finished) rows, then solved.
    #[inline(always)]
    fn backward_at<const K: usize>(&self, s: usize, x: &mut [[f64; K]], tmp: &mut Vec<[f64; K]>) {
        let p = self.panel(s);
        if p.size <= FUSED_MAX {
            p.rows_below_in_block::<K, false>(x);
        } else {
            tmp.clear();
            for &r in p.pattern {
                tmp.push(x[r]);
            }
            let top = &mut x[p.begin..p.begin + p.size];
            p.transpose_times_below(tmp, top);
        }
        let top = &mut x[p.begin..p.begin + p.size];
        // The diagonal block four columns at a time from the last: each
        // group less its products with the finished rows below it, then
        // its own triangle.
        let mut end = p.size;
        while end > 0 {
            let j = end.saturating_sub(4);
            if end - j == 4 {
                let (group, below) = top.split_at_mut(end);
                let cols: [&[f64]; 4] = std::array::from_fn(|q| &p.column(j + q)[end..p.size]);
                let acc = transpose_times4(cols, below);
                for (q, a) in acc.iter().enumerate() {
                    for c in 0..K {
                        group[j + q][c] -= a[c];
                    }
                }
            } else {
                for q in j..end {
                    let acc = transpose_times1(&p.column(q)[end..p.size], &top[end..]);
                    for c in 0..K {
                        top[q][c] -= acc[c];
                    }
                }
            }
            for q in (j..end).rev() {
                let col = p.column(q);
                let mut acc = [0.0; K];
                for (row, l) in top[q + 1..end].iter().zip(&col[q + 1..end]) {
                    for c in 0..K {
                        acc[c] += l * row[c];
                    }
                }
                for c in 0..K {
                    top[q][c] -= acc[c];
                }
                if !self.unit {
                    let d = col[q];
                    for v in top[q].iter_mut() {
                        *v /= d;
                    }
                }
            }
            end = j;
        }
    }

    #[inline(always)]
    fn panel(&self, s: usize) -> Panel<'_> {
        let sn = self.symbolic;
        let begin = sn.supernode_begin()[s];
        let size = sn.supernode_end()[s] - begin;
        let pattern = sn.supernode(s).pattern();
        let base = sn.col_ptr_for_val()[s];
        let nrows = size + pattern.len();
        Panel {
            begin,
            size,
            nrows,
            pattern,
            values: &self.values[base..base + size * nrows],
        }
    }
}

/// The widest supernode whose rows below are updated straight in the
/// block, in passes of six columns (a body's); a wider one through a
/// gathered copy. Two thirds of the 10 000-tile lattice's supernodes have
/// six columns, a quarter twelve; for them the copy (zeroed, added to
/// once per four columns, scattered) cost as much as the products. Six
/// columns of a block of six are twelve vector registers, so a pass keeps
/// them all. Measured (six-column solves, eight interleaved runs): median
/// 14.5 ms against 16.2, the fastest 12.0 against 13.0; passes up to six
/// columns only, 14.7 ms.
const FUSED_MAX: usize = 12;

/// Which supernodes a sweep substitutes, in which direction.
#[derive(Clone, Copy)]
enum Pass<'s> {
    /// Forward then backward over every supernode.
    Whole,
    /// Forward over whole subtrees.
    Forward(&'s [Range<usize>]),
    /// Backward over whole subtrees.
    Backward(&'s [Range<usize>]),
    /// Forward then backward over these supernodes (ascending), whose
    /// descendants outside the list are done.
    Top(&'s [usize]),
}

/// A [`Pass`] as an operation pulp compiles for the processor's vector
/// instructions (a closure would be called, not inlined, and stay on the
/// baseline's).
struct Sweep<'f, 'x, 's, const K: usize> {
    factor: &'f Supernodal<'f>,
    x: &'x mut [[f64; K]],
    pass: Pass<'s>,
}

impl<const K: usize> pulp::WithSimd for Sweep<'_, '_, '_, K> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let (f, x) = (self.factor, self.x);
        let mut tmp: Vec<[f64; K]> = Vec::new();
        match self.pass {
            // Plain loops, not closures: a closure the inliner declines
            // is compiled without the processor's vector instructions.
            Pass::Whole => {
                let ns = f.symbolic.n_supernodes();
                for s in 0..ns {
                    f.forward_at(s, x, &mut tmp);
                }
                for s in (0..ns).rev() {
                    f.backward_at(s, x, &mut tmp);
                }
            }
            Pass::Forward(ranges) => {
                for s in ranges.iter().flat_map(Range::clone) {
                    f.forward_at(s, x, &mut tmp);
                }
            }
            Pass::Backward(ranges) => {
                for s in ranges.iter().flat_map(|r| r.clone().rev()) {
                    f.backward_at(s, x, &mut tmp);
                }
            }
            Pass::Top(top) => {
                for &s in top {
                    f.forward_at(s, x, &mut tmp);
                }
                for &s in top.iter().rev() {
                    f.backward_at(s, x, &mut tmp);
                }
            }
        }
    }
}

/// One supernode: its first column `begin`, its `size` columns, the row
/// pattern below its diagonal block and its values (column-major,
/// `nrows` per column, the diagonal block on top).
struct Panel<'a> {
    begin: usize,
    size: usize,
    nrows: usize,
    pattern: &'a [usize],
    values: &'a [f64],
}

impl Panel<'_> {
    /// Column `j`, the diagonal block's part first.
    #[inline(always)]
    fn column(&self, j: usize) -> &[f64] {
        &self.values[j * self.nrows..(j + 1) * self.nrows]
    }

    /// Column `j` below the diagonal block.
    #[inline(always)]
    fn lower(&self, j: usize) -> &[f64] {
        &self.column(j)[self.size..]
    }

    /// Columns `j` to `j + 3` below the diagonal block.
    #[inline(always)]
    fn lower4(&self, j: usize) -> [&[f64]; 4] {
        std::array::from_fn(|q| self.lower(j + q))
    }

    /// The rows below a supernode of up to [`FUSED_MAX`] columns, straight
    /// in the block, six columns a pass: the forward sweep's update
    /// ([`Panel::subtract_into_rows`]) or the backward sweep's products
    /// ([`Panel::products_with_rows`]).
    #[inline(always)]
    fn rows_below_in_block<const K: usize, const FORWARD: bool>(&self, x: &mut [[f64; K]]) {
        let mut from = 0;
        while from < self.size {
            let cols = (self.size - from).min(6);
            match cols {
                1 => self.pass::<K, 1, FORWARD>(x, from),
                2 => self.pass::<K, 2, FORWARD>(x, from),
                3 => self.pass::<K, 3, FORWARD>(x, from),
                4 => self.pass::<K, 4, FORWARD>(x, from),
                5 => self.pass::<K, 5, FORWARD>(x, from),
                _ => self.pass::<K, 6, FORWARD>(x, from),
            }
            from += cols;
        }
    }

    /// One pass of [`Panel::rows_below_in_block`] over columns `from` to
    /// `from + S`.
    #[inline(always)]
    fn pass<const K: usize, const S: usize, const FORWARD: bool>(
        &self,
        x: &mut [[f64; K]],
        from: usize,
    ) {
        if FORWARD {
            self.subtract_into_rows::<K, S>(x, from);
        } else {
            self.products_with_rows::<K, S>(x, from);
        }
    }

    /// `x[pattern] −= L_bot · x[top]` for a supernode of `S` columns,
    /// straight into the rows of `x`: each row of the pattern loaded and
    /// stored once, with all `S` products (no gathered copy, which for a
    /// body-sized supernode costs as much as the products).
    #[inline(always)]
    fn subtract_into_rows<const K: usize, const S: usize>(&self, x: &mut [[f64; K]], from: usize) {
        let top: [[f64; K]; S] = std::array::from_fn(|q| x[self.begin + from + q]);
        let cols: [&[f64]; S] = std::array::from_fn(|q| self.lower(from + q));
        let rows = self.pattern.len();
        assert!(cols.iter().all(|c| c.len() == rows));
        for (i, &r) in self.pattern.iter().enumerate() {
            let row = &mut x[r];
            for q in 0..S {
                let a = cols[q][i];
                for c in 0..K {
                    row[c] = (-a).mul_add(top[q][c], row[c]);
                }
            }
        }
    }

    /// `x[top] −= L_botᵀ · x[pattern]` for a supernode of `S` columns,
    /// read straight from the rows of `x`.
    #[inline(always)]
    fn products_with_rows<const K: usize, const S: usize>(&self, x: &mut [[f64; K]], from: usize) {
        let cols: [&[f64]; S] = std::array::from_fn(|q| self.lower(from + q));
        let rows = self.pattern.len();
        assert!(cols.iter().all(|c| c.len() == rows));
        let mut acc = [[0.0; K]; S];
        for (i, &r) in self.pattern.iter().enumerate() {
            let row = x[r];
            for q in 0..S {
                let a = cols[q][i];
                for c in 0..K {
                    acc[q][c] = a.mul_add(row[c], acc[q][c]);
                }
            }
        }
        for (q, a) in acc.iter().enumerate() {
            for c in 0..K {
                x[self.begin + from + q][c] -= a[c];
            }
        }
    }

    /// `tmp −= L_bot · top`, four panel columns per sweep (each `tmp` row is
    /// loaded and stored once per four columns, the panel read once).
    #[inline(always)]
    fn subtract_times_top<const K: usize>(&self, top: &[[f64; K]], tmp: &mut [[f64; K]]) {
        let mut j = 0;
        while j + 4 <= self.size {
            let x = [top[j], top[j + 1], top[j + 2], top[j + 3]];
            subtract_times4(self.lower4(j), x, tmp);
            j += 4;
        }
        while j < self.size {
            subtract_times1(self.lower(j), top[j], tmp);
            j += 1;
        }
    }

    /// `top −= L_botᵀ · tmp`, four panel columns per sweep.
    #[inline(always)]
    fn transpose_times_below<const K: usize>(&self, tmp: &[[f64; K]], top: &mut [[f64; K]]) {
        let mut j = 0;
        while j + 4 <= self.size {
            let acc = transpose_times4(self.lower4(j), tmp);
            for (q, a) in acc.iter().enumerate() {
                for c in 0..K {
                    top[j + q][c] -= a[c];
                }
            }
            j += 4;
        }
        while j < self.size {
            let acc = transpose_times1(self.lower(j), tmp);
            for c in 0..K {
                top[j][c] -= acc[c];
            }
            j += 1;
        }
    }
}

/// `rows −= [c₀ c₁ c₂ c₃] · [x₀ x₁ x₂ x₃]ᵀ`: four columns of a panel (each
/// as long as `rows`) times their four finished rows, each row of
/// `rows` loaded and stored once.
#[inline(always)]
fn subtract_times4<const K: usize>(cols: [&[f64]; 4], x: [[f64; K]; 4], rows: &mut [[f64; K]]) {
    let [c0, c1, c2, c3] = cols;
    let [x0, x1, x2, x3] = x;
    for ((((t, a0), a1), a2), a3) in rows.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
        for c in 0..K {
            t[c] = (-a3).mul_add(
                x3[c],
                (-a2).mul_add(x2[c], (-a1).mul_add(x1[c], (-a0).mul_add(x0[c], t[c]))),
            );
        }
    }
}

/// `[c₀ c₁ c₂ c₃]ᵀ · rows`: four columns of a panel (each as long as
/// `rows`) against the finished rows they multiply, each row read once.
#[inline(always)]
fn transpose_times4<const K: usize>(cols: [&[f64]; 4], rows: &[[f64; K]]) -> [[f64; K]; 4] {
    let [c0, c1, c2, c3] = cols;
    let mut acc = [[0.0; K]; 4];
    for ((((t, a0), a1), a2), a3) in rows.iter().zip(c0).zip(c1).zip(c2).zip(c3) {
        for c in 0..K {
            acc[0][c] = a0.mul_add(t[c], acc[0][c]);
            acc[1][c] = a1.mul_add(t[c], acc[1][c]);
            acc[2][c] = a2.mul_add(t[c], acc[2][c]);
            acc[3][c] = a3.mul_add(t[c], acc[3][c]);
        }
    }
    acc
}

/// `rows −= c · x`: one column of a panel (as long as `rows`) times its
/// finished row.
#[inline(always)]
fn subtract_times1<const K: usize>(col: &[f64], x: [f64; K], rows: &mut [[f64; K]]) {
    for (t, a) in rows.iter_mut().zip(col) {
        for c in 0..K {
            t[c] = (-a).mul_add(x[c], t[c]);
        }
    }
}

/// `cᵀ · rows`: one column of a panel (as long as `rows`) against the
/// finished rows it multiplies.
#[inline(always)]
fn transpose_times1<const K: usize>(col: &[f64], rows: &[[f64; K]]) -> [f64; K] {
    let mut acc = [0.0; K];
    for (t, a) in rows.iter().zip(col) {
        for c in 0..K {
            acc[c] = a.mul_add(t[c], acc[c]);
        }
    }
    acc
}

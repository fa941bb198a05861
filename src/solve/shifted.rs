//! Factorisations of the shifted stiffness `K − σ M` on one sparsity
//! pattern: an `LLᵀ` for a shift below the spectrum (the shift-invert
//! operator) and an `LDLᵀ` whose negative pivots count the eigenvalues
//! below a shift (Sylvester's law of inertia: the Sturm count that proves
//! no mode of a band was missed). The symbolic analysis (fill-reducing
//! ordering, supernodes) depends only on the pattern and is shared, so a
//! slider edit re-factors numerically only.

use std::sync::{Arc, OnceLock};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Side};

use rayon::prelude::*;

use super::ordering::grouped_amd;
use super::sparse_assembly::SparseSystem;
use super::supernodal_ldlt::{factor_ldlt, ShiftedPencil, Updates};
use super::supernodal_solve::Supernodal;
use super::tree_split::{TopPace, TreeSplit};
use super::SolveError;
use faer::perm::PermRef;

/// `K` and `M` on the union of their patterns (full symmetric storage).
#[derive(Debug, Clone)]
pub struct Pencil {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    k: Vec<f64>,
    m: Vec<f64>,
    /// The body of each coordinate and the body count, when known: the
    /// ordering then keeps a body's coordinates together.
    groups: Option<(Vec<usize>, usize)>,
}

impl Pencil {
    /// Merges the patterns of `K` and `M` (rows sorted in each column).
    pub fn new(k: &SparseColMat<usize, f64>, m: &SparseColMat<usize, f64>) -> Pencil {
        let n = k.ncols();
        let (k, m) = (k.as_ref(), m.as_ref());
        // At most the two patterns' sum: allocated once (the pages of an
        // unused rest are never touched).
        let most = k.col_ptr()[n] + m.col_ptr()[n];
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(most);
        let (mut kv, mut mv) = (Vec::with_capacity(most), Vec::with_capacity(most));
        col_ptr.push(0);
        for j in 0..n {
            let (kr, kx) = column(k, j);
            let (mr, mx) = column(m, j);
            let (mut a, mut b) = (0, 0);
            while a < kr.len() || b < mr.len() {
                let ra = kr.get(a).copied().unwrap_or(usize::MAX);
                let rb = mr.get(b).copied().unwrap_or(usize::MAX);
                let r = ra.min(rb);
                row_idx.push(r);
                kv.push(if ra == r { kx[a] } else { 0.0 });
                mv.push(if rb == r { mx[b] } else { 0.0 });
                if ra == r {
                    a += 1;
                }
                if rb == r {
                    b += 1;
                }
            }
            col_ptr.push(row_idx.len());
        }
        Pencil {
            n,
            col_ptr,
            row_idx,
            k: kv,
            m: mv,
            groups: None,
        }
    }

    /// The pencil of an assembled system, ordered body by body, on a
    /// pattern of whole body blocks.
    pub fn of_system(sys: &SparseSystem) -> Pencil {
        let group_of: Vec<usize> = sys.reduced_to_full.iter().map(|&i| i / 6).collect();
        let mut pencil = Pencil::widened_to_groups(
            sys.stiffness.as_ref(),
            sys.mass.as_ref(),
            &group_of,
            sys.full_dof / 6,
        );
        pencil.groups = Some((group_of, sys.full_dof / 6));
        pencil
    }

    /// The pencil of `K` and `M` on a pattern of whole group blocks: a coordinate
    /// coupled to any coordinate of a body is coupled to all of them,
    /// with explicit zeros. A diagonal spring at an offset point leaves
    /// zeros inside its body blocks; then the columns of a body differ in
    /// pattern, the factor's supernodes break into one to three columns
    /// and their overhead dominates (a free 100 × 100 plate of tiles: 40 000
    /// supernodes, an `LLᵀ` in 0.9 s, a block solve of 12 columns in
    /// 85 ms; on whole blocks 5 900 supernodes, 0.25 s and 25 ms, though
    /// the factor holds 8.7 million values instead of 3.6). Whole blocks
    /// keep a body's columns in one supernode. Built straight from `K` and
    /// `M`, with no merged pattern in between (on the 10 000-tile lattice
    /// that would be tens of MB written once and dropped).
    fn widened_to_groups(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        group_of: &[usize],
        groups: usize,
    ) -> Pencil {
        let n = k.ncols();
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); groups];
        for (i, &g) in group_of.iter().enumerate() {
            members[g].push(i);
        }
        // Every column of a body gets the union of its columns' bodies'
        // rows; counted first, so that the arrays are allocated once. A
        // large model's bodies and columns are shared by the threads (each
        // column is written where the counts place it, so the result is
        // the same).
        let large = k.compute_nnz() >= WIDEN_SHARED_FROM && rayon::current_num_threads() > 1;
        let rows_of = |seen: &mut Vec<usize>, g: usize| -> Vec<usize> {
            let mut coupled: Vec<usize> = Vec::new();
            for &c in &members[g] {
                for &r in column(k, c).0.iter().chain(column(m, c).0) {
                    let h = group_of[r];
                    if seen[h] != g {
                        seen[h] = g;
                        coupled.push(h);
                    }
                }
            }
            let mut rows: Vec<usize> = coupled
                .iter()
                .flat_map(|&h| members[h].iter().copied())
                .collect();
            rows.sort_unstable();
            rows
        };
        let body_rows: Vec<Vec<usize>> = if large {
            (0..groups)
                .into_par_iter()
                .map_init(|| vec![usize::MAX; groups], |seen, g| rows_of(seen, g))
                .collect()
        } else {
            let mut seen = vec![usize::MAX; groups];
            (0..groups).map(|g| rows_of(&mut seen, g)).collect()
        };
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        for j in 0..n {
            col_ptr.push(col_ptr[j] + body_rows[group_of[j]].len());
        }
        let len = col_ptr[n];
        let (mut row_idx, mut kv, mut mv) = (vec![0usize; len], vec![0.0; len], vec![0.0; len]);
        // Columns `j0..` into their slices of the three arrays.
        let fill = |j0: usize, rows_out: &mut [usize], k_out: &mut [f64], m_out: &mut [f64]| {
            let mut at = 0;
            let mut j = j0;
            while at < rows_out.len() {
                let rows = &body_rows[group_of[j]];
                let ((kr, kx), (mr, mx)) = (column(k, j), column(m, j));
                let (mut a, mut b) = (0, 0);
                for &r in rows {
                    rows_out[at] = r;
                    if kr.get(a) == Some(&r) {
                        k_out[at] = kx[a];
                        a += 1;
                    }
                    if mr.get(b) == Some(&r) {
                        m_out[at] = mx[b];
                        b += 1;
                    }
                    at += 1;
                }
                debug_assert_eq!((a, b), (kr.len(), mr.len()), "every entry kept");
                j += 1;
            }
        };
        if large {
            let mut pieces = Vec::new();
            let (mut rows_rest, mut k_rest, mut m_rest) =
                (&mut row_idx[..], &mut kv[..], &mut mv[..]);
            for j0 in (0..n).step_by(WIDEN_COLUMNS_AT_ONCE) {
                let j1 = (j0 + WIDEN_COLUMNS_AT_ONCE).min(n);
                let cut = col_ptr[j1] - col_ptr[j0];
                let (r, rr) = std::mem::take(&mut rows_rest).split_at_mut(cut);
                let (kk, kr) = std::mem::take(&mut k_rest).split_at_mut(cut);
                let (mm, mr) = std::mem::take(&mut m_rest).split_at_mut(cut);
                pieces.push((j0, r, kk, mm));
                (rows_rest, k_rest, m_rest) = (rr, kr, mr);
            }
            pieces
                .into_par_iter()
                .for_each(|(j0, r, kk, mm)| fill(j0, r, kk, mm));
        } else {
            fill(0, &mut row_idx, &mut kv, &mut mv);
        }
        Pencil {
            n,
            col_ptr,
            row_idx,
            k: kv,
            m: mv,
            groups: None,
        }
    }

    /// Order of the matrices.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Whether another pencil has exactly this sparsity pattern (then the
    /// symbolic factorisation can be reused).
    pub fn same_pattern(&self, other: &Pencil) -> bool {
        self.col_ptr == other.col_ptr && self.row_idx == other.row_idx
    }

    /// Values of `K − σ M` on the pattern.
    fn shifted(&self, sigma: f64) -> Vec<f64> {
        self.k
            .iter()
            .zip(&self.m)
            .map(|(k, m)| k - sigma * m)
            .collect()
    }

    /// The pattern as a view (each factorisation reads it; a copy would
    /// be tens of MB of a large model's memory written for nothing).
    fn symbolic_pattern(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }

    /// Fill-reducing ordering and supernodes of the pattern (supernodal
    /// forced, so that the `LDLᵀ` pivots can be read for the Sturm count).
    /// Minimum degree on the bodies when they are known, else on the
    /// coordinates.
    pub fn analyse(&self) -> Result<Arc<SymbolicCholesky<usize>>, SolveError> {
        let pattern = self.symbolic_pattern();
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let grouped = self
            .groups
            .as_ref()
            .and_then(|(of, count)| grouped_amd(pattern, of, *count));
        let ordering = match &grouped {
            Some((forward, inverse)) => {
                SymmetricOrdering::Custom(PermRef::new_checked(forward, inverse, self.n))
            }
            None => SymmetricOrdering::Amd,
        };
        factorize_symbolic_cholesky(pattern, Side::Lower, ordering, params)
            .map(Arc::new)
            .map_err(|_| SolveError::Eigen)
    }

    /// `LLᵀ` of `K − σ M`; fails when the shifted matrix is not positive
    /// definite (σ not below the spectrum).
    pub fn factor_llt(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        sigma: f64,
    ) -> Result<ShiftedFactor, SolveError> {
        let par = factor_parallelism(symbolic);
        let pattern = self.symbolic_pattern();
        let values = self.shifted(sigma);
        let a = SparseColMatRef::new(pattern, &values);
        let mut l = vec![0.0; symbolic.len_val()];
        let mut buf = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|_| SolveError::Eigen)?;
        symbolic
            .factorize_numeric_llt(
                &mut l,
                a,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(|_| SolveError::MassNotPositive)?;
        Ok(ShiftedFactor {
            symbolic: Arc::clone(symbolic),
            values: l,
            sigma,
            indefinite: false,
            split: OnceLock::new(),
        })
    }

    /// The number of eigenvalues of `K φ = λ M φ` below `shift` (negative
    /// pivots of `LDLᵀ` of `K − shift·M`); `None` when the factorisation
    /// meets a zero pivot (the shift is an eigenvalue to rounding).
    pub fn count_below(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        shift: f64,
    ) -> Option<usize> {
        let l = self.ldlt_values(symbolic, shift, factor_parallelism(symbolic), true)?;
        negative_pivots(symbolic, &l)
    }

    /// As [`Pencil::count_below`], factoring with `par` (one thread when
    /// the count runs beside a solve that keeps the other busy).
    pub fn count_below_with(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        shift: f64,
        par: faer::Par,
    ) -> Option<usize> {
        let l = self.ldlt_values(symbolic, shift, par, par != faer::Par::Seq)?;
        negative_pivots(symbolic, &l)
    }

    /// The values of an `LDLᵀ` of `K − σ M` by the code named (for
    /// benchmarks and comparisons; the solver picks its own). `None` at a
    /// zero pivot, or where that code does not apply (ours needs a
    /// supernodal analysis with its ordering).
    pub fn ldlt_by(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        sigma: f64,
        code: LdltCode,
    ) -> Option<Vec<f64>> {
        match code {
            LdltCode::Faer => self.faer_ldlt(symbolic, sigma, faer::Par::Seq),
            LdltCode::FaerShared => self.faer_ldlt(symbolic, sigma, faer::get_global_parallelism()),
            LdltCode::Ours => self.own_ldlt(symbolic, sigma, false, true)?,
            LdltCode::OursSideBySide => self.own_ldlt(symbolic, sigma, true, true)?,
        }
    }

    /// `LDLᵀ` of `K − σ M` for a shift above a few eigenvalues, and how
    /// many lie below it (its negative pivots): the shift-invert operator
    /// between local modes and the rest. `None` when a pivot is zero.
    pub fn factor_ldlt(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        sigma: f64,
    ) -> Option<(ShiftedFactor, usize)> {
        let l = self.ldlt_values(symbolic, sigma, factor_parallelism(symbolic), true)?;
        let below = negative_pivots(symbolic, &l)?;
        let factor = ShiftedFactor {
            symbolic: Arc::clone(symbolic),
            values: l,
            sigma,
            indefinite: true,
            split: OnceLock::new(),
        };
        Some((factor, below))
    }

    /// `shared`: the factorisation may use every thread (not when it runs
    /// beside a solve that keeps the others busy).
    fn ldlt_values(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        shift: f64,
        par: faer::Par,
        shared: bool,
    ) -> Option<Vec<f64>> {
        if let Some(values) = self.own_ldlt(symbolic, shift, shared, false) {
            return values;
        }
        self.faer_ldlt(symbolic, shift, par)
    }

    /// Our supernodal `LDLᵀ` (`supernodal_ldlt.rs`), for a large factor
    /// whose tree splits in two sides unless `any_size`: `shared` lets the
    /// two sides run on two threads. `None` where faer's is kept (a small
    /// or simplicial factor, no ordering, or a tree whose top holds most of
    /// the work); `Some(None)` at a zero pivot.
    ///
    /// A solid block of bodies (a 16³ block of cubes) does not split, its
    /// top separators holding too much of the work, and there faer's code
    /// is faster, on one thread (568 against 679 ms) and on two (417 ms, its
    /// dense kernels shared; ours 678); a plate-like assembly splits, and
    /// ours wins (the 10 000-tile lattice: 178 ms on one thread, 119 on
    /// two, faer 196 and 220).
    fn own_ldlt(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        shift: f64,
        shared: bool,
        any_size: bool,
    ) -> Option<Option<Vec<f64>>> {
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            return None;
        };
        if !any_size && sn.len_val() < OWN_LDLT_FROM {
            return None;
        }
        let (forward, inverse) = symbolic.perm()?.arrays();
        let updates = Updates::of(sn);
        let split = TreeSplit::by(sn, &updates.work, TopPace::TwoThreads);
        if split.is_none() && !any_size {
            return None;
        }
        let split = split.filter(|_| shared && rayon::current_num_threads() > 1);
        let pencil = ShiftedPencil {
            col_ptr: &self.col_ptr,
            row_idx: &self.row_idx,
            k: &self.k,
            m: &self.m,
            sigma: shift,
            forward,
            inverse,
        };
        Some(factor_ldlt(sn, &updates, &pencil, split.as_ref()))
    }

    /// faer's supernodal `LDLᵀ`.
    fn faer_ldlt(
        &self,
        symbolic: &Arc<SymbolicCholesky<usize>>,
        shift: f64,
        par: faer::Par,
    ) -> Option<Vec<f64>> {
        let pattern = self.symbolic_pattern();
        let values = self.shifted(shift);
        let a = SparseColMatRef::new(pattern, &values);
        let mut l = vec![0.0; symbolic.len_val()];
        let mut buf = MemBuffer::try_new(
            symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()),
        )
        .ok()?;
        symbolic
            .factorize_numeric_ldlt(
                &mut l,
                a,
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .ok()?;
        Some(l)
    }
}

/// The negative pivots of a supernodal `LDLᵀ` of `K − σ M` (the values
/// from [`Pencil::ldlt_by`]): how many eigenvalues lie below σ, by
/// Sylvester's inertia. `None` at a zero or non-finite pivot (σ is an
/// eigenvalue to rounding) or for a simplicial analysis.
pub fn negative_pivots(symbolic: &SymbolicCholesky<usize>, l: &[f64]) -> Option<usize> {
    let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
        return None;
    };
    let mut negative = 0;
    for s in 0..sn.n_supernodes() {
        let begin = sn.supernode_begin()[s];
        let ncols = sn.supernode_end()[s] - begin;
        let nrows = ncols + sn.supernode(s).pattern().len();
        let base = sn.col_ptr_for_val()[s];
        for j in 0..ncols {
            let d = l[base + j * nrows + j];
            if !d.is_finite() || d == 0.0 {
                return None;
            }
            if d < 0.0 {
                negative += 1;
            }
        }
    }
    Some(negative)
}

fn column(a: SparseColMatRef<'_, usize, f64>, j: usize) -> (&[usize], &[f64]) {
    let cp = a.col_ptr();
    (&a.row_idx()[cp[j]..cp[j + 1]], &a.val()[cp[j]..cp[j + 1]])
}

/// Stiffness entries from which the pencil is widened on every thread.
const WIDEN_SHARED_FROM: usize = 1 << 18;

/// Columns a thread widens at a time.
const WIDEN_COLUMNS_AT_ONCE: usize = 2048;

/// Which code computes an `LDLᵀ` ([`Pencil::ldlt_by`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LdltCode {
    /// faer's supernodal factorisation, on one thread.
    Faer,
    /// faer's, its dense kernels on every thread.
    FaerShared,
    /// Ours (`supernodal_ldlt.rs`), every supernode in order on one thread.
    Ours,
    /// Ours, the two sides of the elimination tree on two threads.
    OursSideBySide,
}

/// `LLᵀ = K − σ M` (or `LDLᵀ`, for a shift above a few eigenvalues) with
/// its shift.
#[derive(Debug, Clone)]
pub struct ShiftedFactor {
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    /// The shift σ, rad²/s².
    pub sigma: f64,
    indefinite: bool,
    /// How two threads share a solve, found at the first that asks.
    split: OnceLock<Option<TreeSplit>>,
}

impl ShiftedFactor {
    /// Overwrites `rhs` with `(K − σ M)⁻¹ rhs`, all columns at once.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        // The substitutions of a large factor are bound by reading it, so
        // two threads share one solve by subtrees of the elimination tree
        // (each reads its part of the factor once); where the tree gives
        // no such split, a block of four or more columns is solved in two
        // halves side by side. A small factor's solve is too short for
        // the hand-offs to pay.
        if self.values.len() >= 1 << 20 && rayon::current_num_threads() > 1 {
            if let Some(split) = self.split() {
                return self.substitute(rhs, Some(split));
            }
            let b = rhs.ncols();
            if b >= 4 {
                let (left, right) = rhs.split_at_col_mut(b / 2);
                let (l, r) = rayon::join(
                    || self.substitute(left, None),
                    || self.substitute(right, None),
                );
                return l.and(r);
            }
        }
        self.substitute(rhs, None)
    }

    /// The two-thread split of a supernodal factor's tree, if it has one.
    fn split(&self) -> Option<&TreeSplit> {
        self.split
            .get_or_init(|| match self.symbolic.raw() {
                SymbolicCholeskyRaw::Supernodal(sn) => TreeSplit::of(sn),
                SymbolicCholeskyRaw::Simplicial(_) => None,
            })
            .as_ref()
    }

    /// Our substitutions for a supernodal factor (`split` between two
    /// threads, or on this one), faer's for a simplicial one.
    fn substitute(
        &self,
        rhs: MatMut<'_, f64>,
        split: Option<&TreeSplit>,
    ) -> Result<(), SolveError> {
        if let SymbolicCholeskyRaw::Supernodal(symbolic) = self.symbolic.raw() {
            Supernodal {
                symbolic,
                values: &self.values,
                unit: self.indefinite,
                perm: self.symbolic.perm().map(|p| p.arrays()),
                split,
            }
            .solve_in_place(rhs);
            return Ok(());
        }
        self.library_solve(rhs)
    }

    /// faer's own solve: for a simplicial factor, and the reference our
    /// substitutions are tested against.
    fn library_solve(&self, rhs: MatMut<'_, f64>) -> Result<(), SolveError> {
        let par = faer::Par::Seq;
        let mut buf = MemBuffer::try_new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), par),
        )
        .map_err(|_| SolveError::Eigen)?;
        let stack = MemStack::new(&mut buf);
        if self.indefinite {
            LdltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
                Conj::No,
                rhs,
                par,
                stack,
            );
        } else {
            LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
                Conj::No,
                rhs,
                par,
                stack,
            );
        }
        Ok(())
    }
}

/// Threads for a factorisation whose dense work pays for them. Measured
/// on two cores, faer's parallel supernodal factorisation loses below
/// about 10¹⁰ of [`dense_work`]: a 10 000-tile lattice (3.6·10⁹) takes
/// 0.22 s in parallel against 0.12 s on one thread, a 50 × 50 lattice
/// (3.2·10⁸) 33 against 16 ms, a 14³ cube of bodies (8.7·10⁹) the same
/// either way, an 18³ cube (4.7·10¹⁰) 0.57 against 0.69 s and a 22³ cube
/// (2.2·10¹¹) 1.87 against 2.63 s.
fn factor_parallelism(symbolic: &SymbolicCholesky<usize>) -> faer::Par {
    if factor_shares_threads(symbolic) {
        faer::get_global_parallelism()
    } else {
        faer::Par::Seq
    }
}

/// Whether a factorisation on `symbolic` has the dense work (10¹⁰ of
/// [`dense_work`]) that pays for sharing its kernels between threads.
pub(crate) fn factor_shares_threads(symbolic: &SymbolicCholesky<usize>) -> bool {
    dense_work(symbolic) >= 1e10
}

/// From this many factor values on, `LDLᵀ` is ours (`supernodal_ldlt.rs`):
/// the same as the substitutions' split, below which a factorisation is
/// too short for the hand-offs to pay.
const OWN_LDLT_FROM: usize = 1 << 20;

/// `Σ columns × rows²` over the supernodes: the scale of a numeric
/// factorisation's floating-point work (0 for a simplicial one).
fn dense_work(symbolic: &SymbolicCholesky<usize>) -> f64 {
    let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
        return 0.0;
    };
    (0..sn.n_supernodes())
        .map(|s| {
            let cols = (sn.supernode_end()[s] - sn.supernode_begin()[s]) as f64;
            let rows = cols + sn.supernode(s).pattern().len() as f64;
            cols * rows * rows
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::{block, lattice};
    use crate::model::Floor;
    use crate::solve::sparse_assembly::assemble_sparse;
    use faer::Mat;

    #[test]
    fn the_pattern_holds_whole_body_blocks_and_no_body_spans_two_supernodes() {
        // Set free, the lattice's links are diagonal springs at offset
        // points: its assembled body blocks have zeros inside.
        let model = lattice(6, 5, true).with_floor(Floor::Free);
        let sys = assemble_sparse(&model).unwrap();
        let k = sys.stiffness.as_ref();
        let assembled = k.col_ptr()[k.ncols()];
        let pencil = Pencil::of_system(&sys);
        assert!(
            pencil.row_idx.len() > assembled,
            "the premise: zeros inside blocks"
        );
        let mut nonzero = 0;
        for j in 0..pencil.n {
            let rows = &pencil.row_idx[pencil.col_ptr[j]..pencil.col_ptr[j + 1]];
            // Whole bodies: six consecutive coordinates per body met.
            assert_eq!(rows.len() % 6, 0);
            for body in rows.chunks(6) {
                assert_eq!(body[0] % 6, 0);
                assert!(body.iter().enumerate().all(|(i, &r)| r == body[0] + i));
            }
            // Every assembled entry kept with its value, zeros added only.
            let (kr, kx) = column(k, j);
            for (r, v) in kr.iter().zip(kx) {
                let p = pencil.col_ptr[j] + rows.binary_search(r).unwrap();
                assert_eq!(pencil.k[p], *v);
            }
            nonzero += pencil.k[pencil.col_ptr[j]..pencil.col_ptr[j + 1]]
                .iter()
                .filter(|v| **v != 0.0)
                .count();
        }
        let k_nonzero = kx_nonzero(k);
        assert_eq!(nonzero, k_nonzero);
        let symbolic = pencil.analyse().unwrap();
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            panic!("supernodal");
        };
        assert!(sn.n_supernodes() <= model.bodies.len());
        for s in 0..sn.n_supernodes() {
            assert_eq!(sn.supernode_begin()[s] % 6, 0, "supernode {s}");
        }
    }

    #[test]
    fn the_supernodal_substitutions_agree_with_the_library_solve() {
        // An LLᵀ below the spectrum and an LDLᵀ above its lowest modes, on
        // blocks narrower, as wide as and wider than the widest kernel, on
        // one thread and shared between two by subtrees.
        let model = lattice(7, 6, true);
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let llt = pencil.factor_llt(&symbolic, -1.0).unwrap();
        let (ldlt, below) = pencil.factor_ldlt(&symbolic, 4e5).unwrap();
        assert!(below > 0, "the premise: an indefinite shift");
        let n = pencil.n;
        // The factor is too small for `solve_in_place` to share it between
        // threads, so both ways are called here.
        let split = llt.split().expect("the lattice's tree splits in two");
        for (factor, split) in [
            (&llt, None),
            (&ldlt, None),
            (&llt, Some(split)),
            (&ldlt, Some(split)),
        ] {
            for k in [1, 3, 6, 8, 13] {
                let rhs = Mat::<f64>::from_fn(n, k, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
                let mut ours = rhs.clone();
                factor.substitute(ours.as_mut(), split).unwrap();
                let mut library = rhs.clone();
                factor.library_solve(library.as_mut()).unwrap();
                let scale = library.norm_max();
                let diff = (&ours - &library).norm_max();
                assert!(diff <= 1e-12 * scale, "k = {k}: {diff:e} of {scale:e}");
                // And it is a solve: (K − σM) x = rhs.
                let mut back = Mat::<f64>::zeros(n, k);
                let shifted = pencil.shifted(factor.sigma);
                for j in 0..n {
                    for p in pencil.col_ptr[j]..pencil.col_ptr[j + 1] {
                        for c in 0..k {
                            back[(pencil.row_idx[p], c)] += shifted[p] * ours[(j, c)];
                        }
                    }
                }
                assert!((&back - &rhs).norm_max() <= 1e-9 * rhs.norm_max());
            }
        }
    }

    #[test]
    fn a_solid_block_goes_to_the_librarys_ldlt_with_the_same_inertia_as_ours() {
        // A block of cubes holds most of its factorisation's work in its
        // top separators: its tree does not split in two, so its factor,
        // large enough for ours otherwise, is faer's; both count the same
        // eigenvalues below a shift, none below the lowest.
        let model = block(10, 10, 10);
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            panic!("the pencil's factor is supernodal");
        };
        assert!(
            sn.len_val() >= OWN_LDLT_FROM,
            "the premise: a large factor ({})",
            sn.len_val()
        );
        let updates = Updates::of(sn);
        assert!(TreeSplit::by(sn, &updates.work, TopPace::TwoThreads).is_none());
        for shared in [true, false] {
            assert!(pencil.own_ldlt(&symbolic, 1.0, shared, false).is_none());
        }
        let lowest = pencil.factor_llt(&symbolic, -1.0);
        assert!(lowest.is_ok(), "positive definite below the spectrum");
        let mut counts = Vec::new();
        for shift in [1e2, 2e3, 2e4] {
            let library = pencil.count_below(&symbolic, shift).unwrap();
            let beside = pencil
                .count_below_with(&symbolic, shift, faer::Par::Seq)
                .unwrap();
            let ours = pencil.ldlt_by(&symbolic, shift, LdltCode::Ours).unwrap();
            assert_eq!(negative_pivots(&symbolic, &ours), Some(library));
            assert_eq!(beside, library);
            counts.push(library);
        }
        assert!(counts.windows(2).all(|w| w[0] <= w[1]), "{counts:?}");
        assert!(
            counts[2] > 0,
            "{counts:?}: the premise: modes below the last shift"
        );
    }

    #[test]
    fn our_ldlt_equals_the_librarys_on_one_thread_and_side_by_side() {
        // Below the spectrum and above its lowest modes (negative pivots),
        // on a lattice whose tree splits with a top wide enough to be
        // shared by two threads, and on a floating one (its pencil at a
        // negative shift). The indefinite factors' entries grow: they
        // agree to rounding of their largest.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for (model, shifts, shared) in [
            (lattice(30, 20, true), [-1.0, 4e5], true),
            (
                lattice(12, 9, true).with_floor(Floor::Free),
                [-1e3, 2e5],
                false,
            ),
        ] {
            let sys = assemble_sparse(&model).unwrap();
            let pencil = Pencil::of_system(&sys);
            let symbolic = pencil.analyse().unwrap();
            let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
                panic!("the pencil's factor is supernodal");
            };
            let updates = Updates::of(sn);
            let split = TreeSplit::by(sn, &updates.work, TopPace::TwoThreads)
                .expect("the lattice's tree splits in two");
            let shared_top = split
                .top
                .iter()
                .any(|&s| updates.gathered_on_two_threads(sn, s));
            assert_eq!(
                shared_top, shared,
                "the premise: a top supernode shared by two threads"
            );
            for shift in shifts {
                let library = pencil.ldlt_by(&symbolic, shift, LdltCode::Faer).unwrap();
                let scale = library.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for code in [LdltCode::Ours, LdltCode::OursSideBySide] {
                    let ours = pool
                        .install(|| pencil.ldlt_by(&symbolic, shift, code))
                        .unwrap();
                    let diff = ours
                        .iter()
                        .zip(&library)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    assert!(
                        diff <= 1e-10 * scale,
                        "{code:?} at {shift}: {diff:e} of {scale:e}"
                    );
                    assert_eq!(
                        negative_pivots(&symbolic, &ours),
                        negative_pivots(&symbolic, &library)
                    );
                }
            }
            let below = negative_pivots(
                &symbolic,
                &pencil
                    .ldlt_by(&symbolic, shifts[1], LdltCode::Ours)
                    .unwrap(),
            );
            assert!(
                below.is_some_and(|b| b > 0),
                "the premise: an indefinite shift"
            );
        }
    }

    #[test]
    fn the_pencil_widened_on_two_threads_equals_the_one_widened_on_one() {
        let sys = assemble_sparse(&lattice(80, 80, true)).unwrap();
        assert!(
            sys.stiffness.compute_nnz() >= WIDEN_SHARED_FROM,
            "the premise: a pencil widened on every thread"
        );
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| Pencil::of_system(&sys))
        };
        let (one, two) = (on(1), on(2));
        assert_eq!(one.col_ptr, two.col_ptr);
        assert_eq!(one.row_idx, two.row_idx);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one.k), bits(&two.k));
        assert_eq!(bits(&one.m), bits(&two.m));
    }

    #[test]
    fn our_ldlt_fails_on_a_zero_pivot_as_the_librarys_does() {
        // The lowest eigenvalue of a single tile's pencil is a shift with
        // a zero pivot to rounding only, so a structurally zero one is
        // made: K − σM with the rows and columns of one body zero. The
        // corner tile is a leaf of the elimination tree, so the side-by-side
        // code meets it on one side of the split.
        let sys = assemble_sparse(&lattice(30, 20, true)).unwrap();
        let mut pencil = Pencil::of_system(&sys);
        for j in 0..pencil.n {
            for p in pencil.col_ptr[j]..pencil.col_ptr[j + 1] {
                if j < 6 || pencil.row_idx[p] < 6 {
                    pencil.k[p] = 0.0;
                    pencil.m[p] = 0.0;
                }
            }
        }
        let symbolic = pencil.analyse().unwrap();
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            panic!("the pencil's factor is supernodal");
        };
        let updates = Updates::of(sn);
        assert!(
            TreeSplit::by(sn, &updates.work, TopPace::TwoThreads).is_some(),
            "the premise: the tree splits in two"
        );
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for code in [LdltCode::Faer, LdltCode::Ours, LdltCode::OursSideBySide] {
            let factor = pool.install(|| pencil.ldlt_by(&symbolic, 0.0, code));
            assert!(factor.is_none(), "{code:?} factored a zero pivot");
        }
    }

    fn kx_nonzero(k: SparseColMatRef<'_, usize, f64>) -> usize {
        k.val().iter().filter(|v| **v != 0.0).count()
    }
}

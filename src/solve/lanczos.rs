//! The lowest eigenpairs of `K φ = λ M φ` by shift-invert block Lanczos.
//!
//! With `K − σ M = L Lᵀ` for a shift σ below the spectrum, the operator
//! `A = (K − σ M)⁻¹ M` is self-adjoint in the `M` inner product and its
//! largest eigenvalues `θ = 1/(λ − σ)` are the lowest modes, well
//! separated. A block Krylov space (several start vectors, so that
//! repeated frequencies of symmetric structures come out together) is
//! built with full `M`-reorthogonalisation (the recurrence's own
//! coefficients on the newest blocks first, then a pass over the whole
//! space that removes what rounding left) and reduced by Rayleigh–Ritz
//! after every block of at least four columns (else every four columns).
//! Each Ritz pair's residual in the operator is read off the next block
//! before it is normalised (only the newest block's images leave the
//! space), so the build stops as soon as the wanted pairs look converged;
//! those are then checked against the original pencil:
//! the normwise backward error `‖Kφ − λMφ‖ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖)` is the
//! certified residual kept with the mode. A full space is thick-restarted:
//! the best Ritz vectors (the wanted and a few more) stay, with their
//! images, and the build goes on from the pending block, so a restart
//! loses nothing that was learnt about the wanted modes.
//!
//! faer 0.24 ships a Krylov–Schur solver for the standard problem
//! (`partial_self_adjoint_eigen`), but its single start vector finds a
//! repeated eigenvalue only through rounding, and the generalised
//! problem would need `L⁻¹` and `L⁻ᵀ` separately, which the sparse
//! Cholesky does not expose; this block form with the `M` inner product
//! needs only the full solve.

use faer::{Accum, Mat, Side};

use super::shifted::ShiftedFactor;
use super::sparse_assembly::{sparse_matvec, sparse_times};
use super::tall::{tall_times, tall_transpose_times};
use super::SolveError;
use faer::sparse::SparseColMat;

/// One converged eigenpair.
#[derive(Debug, Clone)]
pub struct EigenPair {
    /// ω², rad²/s² (Rayleigh quotient on the original pencil).
    pub value: f64,
    /// `M`-normalised vector on the reduced coordinates.
    pub vector: Vec<f64>,
    /// Normwise backward error of the pair (dimensionless).
    pub residual: f64,
}

/// The pencil, its shifted factor and the norms the residual is measured
/// against.
pub struct LanczosProblem<'a> {
    /// Stiffness on the reduced coordinates.
    pub k: &'a SparseColMat<usize, f64>,
    /// Mass on the reduced coordinates.
    pub m: &'a SparseColMat<usize, f64>,
    /// `K − σ M = L Lᵀ`.
    pub factor: &'a ShiftedFactor,
    /// `‖K‖₁`.
    pub k_norm: f64,
    /// `‖M‖₁`.
    pub m_norm: f64,
}

#[cfg(test)]
impl<'a> LanczosProblem<'a> {
    /// The problem of an assembled system on `factor`, with its norms.
    pub(crate) fn of_system(
        sys: &'a super::sparse_assembly::SparseSystem,
        factor: &'a ShiftedFactor,
    ) -> LanczosProblem<'a> {
        LanczosProblem {
            k: &sys.stiffness,
            m: &sys.mass,
            factor,
            k_norm: super::sparse_assembly::norm_one(&sys.stiffness),
            m_norm: super::sparse_assembly::norm_one(&sys.mass),
        }
    }
}

/// Backward error below which a pair is accepted.
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// The residual estimate (in the operator, relative to `θ`) at which the
/// wanted pairs are first certified on the pencil. On the tile lattices the
/// backward error is about 1e-2 of the estimate: a first check at the
/// tolerance itself came two or three blocks later than needed.
const FIRST_SCREEN: f64 = 100.0 * RESIDUAL_TOLERANCE;

/// Entries of the Ritz vectors (coordinates × pairs) from which their
/// certification is shared between threads.
const CERTIFY_SHARED_FROM: usize = 1 << 20;

/// Cycles (spaces of one span, then restarts of one span each) before
/// giving up (the caller's Sturm check then looks for what is missing).
pub const MAX_CYCLES: usize = 40;

/// Finds `wanted` eigenpairs M-orthogonal to `deflated` (which must be
/// `M`-orthonormal), starting from `start` (previous eigenvectors of a
/// nearby model, or empty). Returns the converged ones in ascending `λ`;
/// fewer only when the space is exhausted or the restarts run out.
pub fn lowest_pairs(
    p: &LanczosProblem<'_>,
    wanted: usize,
    deflated: &[Vec<f64>],
    start: &[Vec<f64>],
) -> Result<Vec<EigenPair>, SolveError> {
    lowest_pairs_watched(p, wanted, deflated, start, MAX_CYCLES, &mut |_, _| {})
}

/// What a running solve shows after each Rayleigh–Ritz step: the Ritz
/// values of the wanted pairs (`λ`, rad²/s², ascending; each at least the
/// eigenvalue of its rank and never rising as the space grows) and the
/// largest of their residual estimates (relative to `θ`). A caller can
/// start work that needs the converged values early from it.
pub type Watch<'w> = &'w mut dyn FnMut(&[f64], f64);

/// As [`lowest_pairs`], with at most `max_cycles` cycles' worth of block
/// solves (a first space of one span, then restarts of one span), showing
/// `watch` each Rayleigh–Ritz step.
pub fn lowest_pairs_watched(
    p: &LanczosProblem<'_>,
    wanted: usize,
    deflated: &[Vec<f64>],
    start: &[Vec<f64>],
    max_cycles: usize,
    watch: Watch<'_>,
) -> Result<Vec<EigenPair>, SolveError> {
    let mut pairs = cycles(p, wanted, deflated, start, max_cycles, watch)?;
    pairs.retain(|pair| pair.residual <= RESIDUAL_TOLERANCE);
    pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
    Ok(pairs)
}

/// One Krylov space from `start` (or random), reduced by Rayleigh–Ritz:
/// the Ritz pairs of the `wanted` lowest `λ` (ascending), converged or not.
/// Each Ritz value is at least the eigenvalue of its rank (Cauchy
/// interlacing), so the first is an upper bound of the lowest eigenvalue:
/// a cheap look at where the wanted modes lie before the shift is chosen.
pub fn probe(
    p: &LanczosProblem<'_>,
    wanted: usize,
    deflated: &[Vec<f64>],
    start: &[Vec<f64>],
) -> Result<Vec<EigenPair>, SolveError> {
    let mut pairs = cycles(p, wanted, deflated, start, 1, &mut |_, _| {})?;
    pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
    Ok(pairs)
}

/// Sizes of the space for `need` wanted pairs: the block width, the
/// Ritz vectors kept at a restart, the columns one cycle stands for and
/// the largest space.
#[derive(Debug, Clone, Copy)]
struct Sizes {
    block: usize,
    keep: usize,
    /// The columns of a first space; each later cycle `span − keep` more.
    /// A build's limit is counted in these cycles, whatever the space holds.
    span: usize,
    max_dim: usize,
}

/// Columns the space of a large model may hold beyond one cycle's span.
/// Measured on the 10 000-tile lattice (20 modes, blocks of six, eight
/// interleaved runs): a space of 140 columns converges without a restart
/// in 19 block solves, in a Krylov phase of 814 ms (median) against
/// 941 ms for a space of 80 (20 solves, two restarts and a certification
/// that failed), 852 ms for 100; the kept space costs 57 MB more.
const BEYOND_SPAN: usize = 60;

/// Coordinates from which a space holds more than one span. Each
/// Rayleigh–Ritz step is a dense eigenproblem of the space's order: at
/// 140 columns it costs more than a small model's restart (the 200-tile
/// lattice took 58 against 51 ms), while a large model's block solves
/// and restarts dwarf it.
const BEYOND_SPAN_MIN_DOF: usize = 30_000;

impl Sizes {
    fn new(need: usize, start: usize, room: usize) -> Sizes {
        // Measured on a 10 000-tile lattice whose lowest 20 modes lie
        // within 2 %: keeping twice the wanted pairs at a restart needs a
        // third of the block solves of keeping one and a half times, and
        // blocks of 12 took less solve time in all (2.1 s) than blocks of
        // 24 (2.5 s): wider blocks cost less per column but reach lower
        // Krylov degrees.
        let block = if start == 0 { need.clamp(2, 12) } else { start }.min(room);
        let keep = (2 * need).max(need + 4).min(room);
        // Room for the kept vectors, a whole pending block (the residual
        // of the kept ones lies in it) and a few more blocks.
        let span = (keep + block + 3 * block.min(12)).max(need + 60).min(room);
        Sizes {
            block,
            keep: keep.min(span.saturating_sub(block)),
            span,
            max_dim: match room >= BEYOND_SPAN_MIN_DOF {
                true => (span + BEYOND_SPAN).min(room),
                false => span,
            },
        }
    }

    /// The columns a build of `cycles` cycles may append: a first space's
    /// span, then what each restart of a space of that span adds.
    fn budget(&self, cycles: usize) -> usize {
        let per_restart = self.span.saturating_sub(self.keep).max(self.block).max(1);
        self.span + cycles.saturating_sub(1) * per_restart
    }
}

/// The thick-restarted build: at most `max_cycles` cycles' worth of
/// columns ([`Sizes::budget`]: a space larger than one cycle's span holds
/// what would otherwise have been restarted, and a probe of one cycle
/// builds no more than it did). Returns
/// the `need` Ritz pairs of the last space, certified, converged or not.
fn cycles(
    p: &LanczosProblem<'_>,
    wanted: usize,
    deflated: &[Vec<f64>],
    start: &[Vec<f64>],
    max_cycles: usize,
    watch: Watch<'_>,
) -> Result<Vec<EigenPair>, SolveError> {
    let n = p.k.ncols();
    let room = n.saturating_sub(deflated.len());
    let need = wanted.min(room);
    if need == 0 {
        return Ok(Vec::new());
    }
    let sizes = Sizes::new(need, start.len(), room);
    let locked = Locked::new(p, deflated);
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut space = Space::new(n, sizes.max_dim);
    let mut pending = Pending::new(start_block(p, sizes.block, start, &mut seed)?);
    pending.project(p, &locked, &space);
    // The operator residual a pair must show before it is certified. The
    // backward error on the pencil is mostly far below it, so the first
    // check comes early; one that fails tightens the screen by the factor
    // it missed by (or rounding in the kept images after many restarts
    // keeps the estimates from telling).
    let mut screen = FIRST_SCREEN;
    let budget = sizes.budget(max_cycles);
    let mut built = 0;
    let mut retried = false;
    let mut since_check = 0;
    let mut trust_estimates = true;
    loop {
        let offered = pending.cols();
        let added = space.append(&pending)?;
        built += added;
        // A pending block cut short by the space's size (not by its rank)
        // leaves residual directions outside the space: from then on the
        // estimates can be low, so every check certifies.
        if added < offered && space.len == sizes.max_dim {
            trust_estimates = false;
        }
        if added == 0 {
            // An invariant subspace: go on from a fresh random block once
            // (a small model still gets its full space), else stop here.
            if retried || space.len >= room {
                return space.certified_ritz(p, need);
            }
            retried = true;
            let cols = (room - space.len).min(sizes.block);
            pending = Pending::new(random_in_range(p, cols, &mut seed)?);
            pending.project(p, &locked, &space);
            continue;
        }
        let (images, coupling) = space.add_images(p, added)?;
        pending = Pending::images(images);
        pending.project_known(p, &locked, &space, Some(coupling));
        let exhausted = space.len >= room;
        let full = space.len + pending.cols() > sizes.max_dim;
        let spent = built + pending.cols() > budget;
        // Rayleigh–Ritz after every few columns: a narrow block (the
        // rank-one residual of a one-spring edit) grows a column at a time.
        since_check += added;
        if !(exhausted || full || spent || since_check >= 4) {
            continue;
        }
        since_check = 0;
        let ritz = space.ritz()?;
        let estimates = pending.residual_estimates(&ritz, added, need);
        let lambdas: Vec<f64> = ritz.theta[..need.min(ritz.theta.len())]
            .iter()
            .map(|&t| p.factor.sigma + 1.0 / t)
            .collect();
        watch(&lambdas, estimates.iter().copied().fold(0.0, f64::max));
        if exhausted || !trust_estimates || estimates.iter().all(|&e| e <= screen) {
            let pairs = space.certified_ritz_from(p, &ritz, need);
            if exhausted || pairs.iter().all(|q| q.residual <= RESIDUAL_TOLERANCE) {
                return Ok(pairs);
            }
            let worst = pairs.iter().map(|q| q.residual).fold(0.0, f64::max);
            screen *= (0.5 * RESIDUAL_TOLERANCE / worst).clamp(1e-4, 0.5);
        }
        if spent {
            return Ok(space.certified_ritz_from(p, &ritz, need));
        }
        if full {
            space.compress(&ritz, sizes.keep);
        }
    }
}

/// The block a Krylov space starts from: the start vectors, or `block`
/// random ones in the operator's range.
fn start_block(
    p: &LanczosProblem<'_>,
    block: usize,
    start: &[Vec<f64>],
    seed: &mut u64,
) -> Result<Mat<f64>, SolveError> {
    if start.is_empty() {
        return random_in_range(p, block, seed);
    }
    let mut x = Mat::<f64>::zeros(p.k.ncols(), start.len());
    for (j, v) in start.iter().enumerate() {
        x.col_as_slice_mut(j).copy_from_slice(v);
    }
    Ok(x)
}

/// `A r` for `cols` random `r`. With a singular mass matrix (coordinates
/// without mass or inertia) a random vector has a part in its null space
/// that no eigenvector of a finite eigenvalue has, and that `A` never
/// removes from a space that holds it: every Ritz vector would keep it and
/// fail its residual on the pencil. The images of `A` lie where those
/// eigenvectors do (the spectral transformation's purification,
/// Ericsson & Ruhe 1980); for a regular `M` it costs one block solve.
fn random_in_range(
    p: &LanczosProblem<'_>,
    cols: usize,
    seed: &mut u64,
) -> Result<Mat<f64>, SolveError> {
    let r = random_block(p.k.ncols(), cols, seed);
    let mut x = Mat::<f64>::zeros(r.nrows(), cols);
    for j in 0..cols {
        sparse_matvec(p.m, r.col_as_slice(j), x.col_as_slice_mut(j));
    }
    p.factor.solve_in_place(x.as_mut())?;
    Ok(x)
}

fn random_block(n: usize, cols: usize, seed: &mut u64) -> Mat<f64> {
    let mut x = Mat::<f64>::zeros(n, cols);
    for j in 0..cols {
        x.col_as_slice_mut(j)
            .iter_mut()
            .for_each(|x| *x = random(seed));
    }
    x
}

/// Vectors the Krylov space is kept `M`-orthogonal to (locked pairs and
/// deflated rigid modes) as columns, with their `M` images.
struct Locked {
    v: Mat<f64>,
    mv: Mat<f64>,
}

impl Locked {
    fn new(p: &LanczosProblem<'_>, vectors: &[Vec<f64>]) -> Locked {
        let n = p.k.ncols();
        let mut v = Mat::<f64>::zeros(n, vectors.len());
        let mut mv = Mat::<f64>::zeros(n, vectors.len());
        for (j, x) in vectors.iter().enumerate() {
            v.col_as_slice_mut(j).copy_from_slice(x);
            sparse_matvec(p.m, x, mv.col_as_slice_mut(j));
        }
        Locked { v, mv }
    }
}

/// The next block before it joins the space: projected off the locked
/// vectors and the space, not yet normalised (its Gram matrix is what
/// the Ritz residuals are read from).
struct Pending {
    w: Mat<f64>,
    /// `M w`, after projection.
    mw: Mat<f64>,
    /// `wᵀ M w`, after projection.
    gram: Mat<f64>,
    /// The largest `M`-norm of a column before projection (what is left
    /// of a column is noise below `1e-10` of it: it lies in the space).
    norm0: f64,
    /// Whether `w` holds the images of the space's newest block (so that,
    /// once appended, its own images couple only to it and that block).
    from_images: bool,
}

impl Pending {
    fn new(w: Mat<f64>) -> Pending {
        Pending {
            mw: Mat::zeros(0, 0),
            gram: Mat::zeros(0, 0),
            w,
            norm0: 0.0,
            from_images: false,
        }
    }

    /// The images `A Q` of the space's newest block `Q`.
    fn images(w: Mat<f64>) -> Pending {
        Pending {
            from_images: true,
            ..Pending::new(w)
        }
    }

    fn cols(&self) -> usize {
        self.w.ncols()
    }

    /// Off the locked vectors and the space by block classical
    /// Gram–Schmidt, twice, and a third time where the second pass cut a
    /// column's norm below `1/√2` of what it was (Daniel, Gragg, Kaufman &
    /// Stewart 1976); then `M w`, the Gram matrix, and the norm before projection
    /// (the projected part and the removed coefficients are
    /// `M`-orthogonal, so no product with `M` is needed for it).
    fn project(&mut self, p: &LanczosProblem<'_>, locked: &Locked, space: &Space) {
        self.project_known(p, locked, space, None);
    }

    /// As [`Pending::project`], with the first pass's coefficients on the
    /// space already known: for the images of the newest block they are
    /// its columns of `T`, nonzero (but for rounding, which the second
    /// pass removes) only on the rows the block couples to, so the first
    /// pass reads only those columns of the space.
    ///
    /// A pass over the whole space takes its coefficients as `Vᵀ (M w)`:
    /// the space keeps no `M V` (half its memory), and `M w`, a product
    /// with the block-diagonal mass of a few columns, is kept up to date
    /// from pass to pass.
    ///
    /// A second pass that finds only rounding is not subtracted
    /// ([`ROUNDING_LEFT_MAX`]): the subtraction reads the whole space again,
    /// and the block then joins it orthogonal to that level, measured.
    fn project_known(
        &mut self,
        p: &LanczosProblem<'_>,
        locked: &Locked,
        space: &Space,
        known: Option<Coupling>,
    ) {
        let b = self.w.ncols();
        let k = space.len;
        let v = space.v.get(.., 0..k);
        let mut on_locked = Mat::<f64>::zeros(locked.v.ncols(), b);
        let mut on_space = Mat::<f64>::zeros(k, b);
        on_locked += project_out(&mut self.w, locked.v.as_ref(), locked.mv.as_ref());
        // Passes over the space made so far, the known coefficients' the
        // first: with none known, two full passes come before the check.
        let mut passes = 1;
        match known.filter(|c| c.from + c.t.nrows() == k && c.t.ncols() == b) {
            // The locked vectors are M-orthogonal to the space, so taking
            // them out first leaves these coefficients as they were.
            Some(c) => {
                subtract_combination(&mut self.w, v.subcols(c.from, k - c.from), c.t.as_ref());
                let mut rows = on_space.as_mut().subrows_mut(c.from, k - c.from);
                rows += c.t.as_ref();
            }
            None => passes = 0,
        }
        let sq = |h: &Mat<f64>, j: usize| (0..h.nrows()).map(|i| h[(i, j)].powi(2)).sum::<f64>();
        self.mw = sparse_times(p.m, &self.w);
        loop {
            let again_locked = project_out(&mut self.w, locked.v.as_ref(), locked.mv.as_ref());
            subtract_combination(&mut self.mw, locked.mv.as_ref(), again_locked.as_ref());
            let again_space = match k {
                0 => Mat::<f64>::zeros(0, b),
                _ => tall_transpose_times(v, self.mw.as_ref()),
            };
            if passes == 1 && k > 0 {
                let g = gram(self.w.as_ref(), self.mw.as_ref());
                if only_rounding(&again_space, &g) {
                    on_locked += &again_locked;
                    self.gram = g;
                    break;
                }
            }
            subtract_combination(&mut self.w, v, again_space.as_ref());
            on_locked += &again_locked;
            on_space += &again_space;
            passes += 1;
            self.mw = sparse_times(p.m, &self.w);
            if passes < 2 {
                continue;
            }
            self.gram = gram(self.w.as_ref(), self.mw.as_ref());
            // Once more where this pass removed more than it left (the
            // column's norm fell below 1/√2 of what it was).
            let lost = (0..b)
                .any(|j| self.gram[(j, j)].max(0.0) < sq(&again_locked, j) + sq(&again_space, j));
            if !lost || passes >= 3 {
                break;
            }
        }
        self.norm0 = (0..b)
            .map(|j| (self.gram[(j, j)].max(0.0) + sq(&on_locked, j) + sq(&on_space, j)).sqrt())
            .fold(0.0, f64::max);
    }

    /// The block `M`-orthonormalised (two passes through the eigenvectors
    /// of its Gram matrix), directions that lost their norm dropped, at
    /// most `room` columns: `(Q, M Q)`.
    fn orthonormal(&self, room: usize) -> Result<(Mat<f64>, Mat<f64>), SolveError> {
        let floor = (1e-10 * self.norm0).powi(2);
        let (q, mq) = whiten(self.w.as_ref(), self.mw.as_ref(), &self.gram, floor, room)?;
        let g = gram(q.as_ref(), mq.as_ref());
        whiten(q.as_ref(), mq.as_ref(), &g, 0.0, room)
    }

    /// `‖A y − θ y‖_M / |θ|` for the `need` pairs of largest `θ`: the
    /// residual of a Ritz vector `y = V z` is the projected images of the
    /// newest block (`added` columns, this block) times the last `added`
    /// entries of `z`, so its `M`-norm comes from the block's Gram matrix.
    fn residual_estimates(&self, ritz: &Ritz, added: usize, need: usize) -> Vec<f64> {
        let b = self.w.ncols();
        let gram = &self.gram;
        let k = ritz.z.nrows();
        let take = need.min(ritz.theta.len());
        (0..take)
            .map(|c| {
                let z = |i: usize| ritz.z[(k - added + i, c)];
                let mut sq = 0.0;
                for i in 0..b {
                    for j in 0..b {
                        sq += z(i) * gram[(i, j)] * z(j);
                    }
                }
                let theta = ritz.theta[c].abs().max(f64::MIN_POSITIVE);
                sq.max(0.0).sqrt() / theta
            })
            .collect()
    }
}

/// The most a block may keep of the space, relative to its own norm, and
/// join it without the second pass's subtraction. The block's directions
/// are `w U Λ^(-1/2)` from the eigenpairs `(Λ, U)` of its Gram matrix, so
/// each keeps of the space at most `‖H‖ / √λ_min` (`H = Vᵀ M w`, what
/// the pass found), and that is what is compared. Four orders above the
/// rounding of a pass, five below `√ε ≈ 1.5·10⁻⁸`, where Lanczos starts to
/// repeat converged pairs (Parlett & Scott 1979); an unsubtracted block
/// makes the next one's known pass leave more, so the two alternate.
/// Measured on the 10 000-tile lattice (20 modes): the bound lies at
/// 10⁻¹⁴–10⁻¹¹ and 11 of 19 blocks join unsubtracted; in a quick minute
/// of the machine, over 12 interleaved runs, the whole process took 1.31 s
/// of processor time against 1.35 s and 40 ms less wall time (median of
/// the pairs), in a slow one 1.68 s against 1.72 s. The free optical table
/// with its nine mechanisms leaves 10⁻⁸–10⁻⁵ and keeps every subtraction.
const ROUNDING_LEFT_MAX: f64 = 1e-12;

/// Whether the coefficients `h` of a block on the space hold only rounding
/// for every direction of the block, whose Gram matrix is `g`
/// ([`ROUNDING_LEFT_MAX`]).
fn only_rounding(h: &Mat<f64>, g: &Mat<f64>) -> bool {
    let Ok(evd) = g.self_adjoint_eigen(Side::Lower) else {
        return false;
    };
    let least = evd.S()[0];
    let h_norm = h.norm_l2();
    least > 0.0 && h_norm <= ROUNDING_LEFT_MAX * least.sqrt()
}

/// `w ← w − V (Wᵀ w)`: removes from the columns of `w` their components
/// along the columns of `v`, measured with `mv` (`M V`, or `V` itself);
/// returns the components removed, `Wᵀ w`.
fn project_out(w: &mut Mat<f64>, v: faer::MatRef<'_, f64>, mv: faer::MatRef<'_, f64>) -> Mat<f64> {
    if v.ncols() == 0 || w.ncols() == 0 {
        return Mat::<f64>::zeros(v.ncols(), w.ncols());
    }
    let h = tall_transpose_times(mv, w.as_ref());
    subtract_combination(w, v, h.as_ref());
    h
}

/// `w ← w − V h`.
fn subtract_combination(w: &mut Mat<f64>, v: faer::MatRef<'_, f64>, h: faer::MatRef<'_, f64>) {
    if v.ncols() == 0 || w.ncols() == 0 {
        return;
    }
    tall_times(w.as_mut(), Accum::Add, v, h, -1.0);
}

/// An `M`-orthonormal basis `V` and the Rayleigh quotient
/// `T = (M V)ᵀ A V` (the images `A V` are needed only once, as the next
/// block, so they are not kept). Of `M V` only the newest two blocks are
/// kept, for the next block solve and the coefficients of its images: a
/// pass over the whole space forms `Vᵀ (M w)` instead, so the space
/// holds half the memory (67 MB for 140 columns of the 10 000-tile
/// lattice, every page written once).
struct Space {
    v: Mat<f64>,
    t: Mat<f64>,
    len: usize,
    /// The first column of the newest block.
    newest: usize,
    /// `M` times the newest block.
    newest_mv: Mat<f64>,
    /// `M` times the block before the newest (since the last restart),
    /// and its first column.
    previous_mv: Option<(usize, Mat<f64>)>,
    /// The first row of `T` the newest block's images couple to.
    coupled_from: usize,
    /// Blocks appended since the start or the last restart.
    blocks: usize,
}

/// A block's columns of `T` from row `from` on (the rows above are zero
/// in exact arithmetic). The images `A Q_j` of a Krylov block lie in the
/// span of the blocks `j − 1`, `j` and `j + 1`; after a thick restart the
/// first new block's images also reach every kept Ritz vector (their
/// residuals lie in that block), and a block not made of images (a start
/// or a fresh random block) may reach all of the space.
struct Coupling {
    from: usize,
    t: Mat<f64>,
}

/// Ritz values `θ` (descending: the lowest `λ` first) and the
/// coordinates `z` of their vectors in the space.
struct Ritz {
    theta: Vec<f64>,
    z: Mat<f64>,
}

impl Space {
    /// Room for `max_dim` columns of `n` coordinates, reserved but not
    /// yet written: a space that converges early never touches the rest.
    fn new(n: usize, max_dim: usize) -> Space {
        Space {
            v: Mat::with_capacity(n, max_dim),
            t: Mat::zeros(max_dim, max_dim),
            len: 0,
            newest: 0,
            newest_mv: Mat::zeros(n, 0),
            previous_mv: None,
            coupled_from: 0,
            blocks: 0,
        }
    }

    /// Appends the pending block, `M`-orthonormalised among itself (it is
    /// off the space already); returns how many columns joined.
    fn append(&mut self, pending: &Pending) -> Result<usize, SolveError> {
        // `T` is square on the most columns the space may hold.
        let room = self.t.nrows() - self.len;
        let (q, mq) = pending.orthonormal(room)?;
        let (first, added) = (self.len, q.ncols());
        let n = q.nrows();
        if self.v.ncols() < first + added {
            self.v.resize_with(n, first + added, |_, _| 0.0);
        }
        self.coupled_from = if pending.from_images && self.blocks > 0 {
            self.newest
        } else {
            0
        };
        let before = std::mem::replace(&mut self.newest_mv, mq);
        self.previous_mv = (self.blocks > 0).then_some((self.newest, before));
        self.newest = first;
        self.blocks += 1;
        self.v
            .get_mut(.., first..first + added)
            .copy_from(q.as_ref());
        self.len += added;
        Ok(added)
    }

    /// `A V` for the newest `added` columns (one block solve) and their
    /// rows and columns of `T`; returns the images and their columns of
    /// `T` (`(M V)ᵀ A V_new`, the images' coordinates on the space) from
    /// the first row they couple to.
    fn add_images(
        &mut self,
        p: &LanczosProblem<'_>,
        added: usize,
    ) -> Result<(Mat<f64>, Coupling), SolveError> {
        let (first, len) = (self.len - added, self.len);
        let from = self.coupled_from.min(first);
        let mut block = self.newest_mv.to_owned();
        p.factor.solve_in_place(block.as_mut())?;
        let cols = self.coefficients(p, from, block.as_ref());
        for j in 0..added {
            for i in 0..len {
                self.t[(i, first + j)] = if i < from { 0.0 } else { cols[(i - from, j)] };
            }
        }
        // Symmetric: the new diagonal block averaged with its transpose,
        // the new rows the new columns' transpose.
        for a in first..len {
            for b in first..a {
                let avg = 0.5 * (self.t[(a, b)] + self.t[(b, a)]);
                self.t[(a, b)] = avg;
                self.t[(b, a)] = avg;
            }
            for i in 0..first {
                self.t[(a, i)] = self.t[(i, a)];
            }
        }
        Ok((block, Coupling { from, t: cols }))
    }

    /// `(M V)ᵀ x` on the columns from `from` on: from the kept `M` of the
    /// newest blocks where they cover them, else as `Vᵀ (M x)`.
    fn coefficients(
        &self,
        p: &LanczosProblem<'_>,
        from: usize,
        x: faer::MatRef<'_, f64>,
    ) -> Mat<f64> {
        let len = self.len;
        let newest = || tall_transpose_times(self.newest_mv.as_ref(), x);
        match &self.previous_mv {
            _ if from == self.newest => newest(),
            Some((start, mv)) if from == *start && start + mv.ncols() == self.newest => {
                let (older, newest) = (tall_transpose_times(mv.as_ref(), x), newest());
                let mut cols = Mat::<f64>::zeros(len - from, x.ncols());
                cols.as_mut()
                    .subrows_mut(0, older.nrows())
                    .copy_from(older.as_ref());
                cols.as_mut()
                    .subrows_mut(older.nrows(), newest.nrows())
                    .copy_from(newest.as_ref());
                cols
            }
            _ => {
                let mx = sparse_times(p.m, &x.to_owned());
                tall_transpose_times(self.v.get(.., from..len), mx.as_ref())
            }
        }
    }

    /// Rayleigh–Ritz on the space.
    fn ritz(&self) -> Result<Ritz, SolveError> {
        let k = self.len;
        let t = self.t.get(0..k, 0..k).to_owned();
        let evd = t
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| SolveError::Eigen)?;
        let (u, s) = (evd.U(), evd.S());
        let theta: Vec<f64> = (0..k).rev().map(|c| s[c]).collect();
        let z = Mat::from_fn(k, k, |r, c| u[(r, k - 1 - c)]);
        Ok(Ritz { theta, z })
    }

    /// The `need` Ritz pairs of largest `θ`, certified on the pencil.
    fn certified_ritz_from(
        &self,
        p: &LanczosProblem<'_>,
        ritz: &Ritz,
        need: usize,
    ) -> Vec<EigenPair> {
        let k = self.len;
        let take = need.min(k);
        let mut phi = Mat::<f64>::zeros(self.v.nrows(), take);
        tall_times(
            phi.as_mut(),
            Accum::Replace,
            self.v.get(.., 0..k),
            ritz.z.get(.., 0..take),
            1.0,
        );
        // The products with K and M a few pairs per pass over each matrix
        // (20 pairs of the 10 000-tile lattice read K 20 times one by one).
        let (kphi, mphi) = (sparse_times(p.k, &phi), sparse_times(p.m, &phi));
        let one = |c: usize| {
            certify_with(
                p,
                phi.col_as_slice(c).to_vec(),
                kphi.col_as_slice(c),
                mphi.col_as_slice(c),
            )
        };
        if phi.nrows() * take >= CERTIFY_SHARED_FROM {
            use rayon::prelude::*;
            (0..take).into_par_iter().map(one).collect()
        } else {
            (0..take).map(one).collect()
        }
    }

    fn certified_ritz(
        &self,
        p: &LanczosProblem<'_>,
        need: usize,
    ) -> Result<Vec<EigenPair>, SolveError> {
        if self.len == 0 {
            return Ok(Vec::new());
        }
        let ritz = self.ritz()?;
        Ok(self.certified_ritz_from(p, &ritz, need))
    }

    /// Thick restart: the space becomes its `keep` best Ritz vectors and
    /// `T` their Ritz values.
    fn compress(&mut self, ritz: &Ritz, keep: usize) {
        let k = self.len;
        let keep = keep.min(k);
        let z = ritz.z.get(.., 0..keep);
        let mut kept = Mat::<f64>::zeros(self.v.nrows(), keep);
        tall_times(kept.as_mut(), Accum::Replace, self.v.get(.., 0..k), z, 1.0);
        self.v.get_mut(.., 0..keep).copy_from(kept.as_ref());
        // The kept `M` blocks belong to the space before the restart.
        self.newest_mv = Mat::zeros(self.v.nrows(), 0);
        self.previous_mv = None;
        for j in 0..keep {
            for i in 0..keep {
                self.t[(i, j)] = if i == j { ritz.theta[j] } else { 0.0 };
            }
        }
        self.len = keep;
        self.blocks = 0;
    }
}

/// `wᵀ (M w)`, symmetrised.
fn gram(w: faer::MatRef<'_, f64>, mw: faer::MatRef<'_, f64>) -> Mat<f64> {
    let b = w.ncols();
    let g = tall_transpose_times(w, mw);
    Mat::from_fn(b, b, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]))
}

/// `W U Λ^(-1/2)` and the same of `M W` for the eigenpairs `(Λ, U)` of
/// the Gram matrix above `floor` and above `1e-14` of the largest (the
/// Gram matrix squares the condition: below that its eigenvalues are
/// rounding), largest first, at most `room`.
fn whiten(
    w: faer::MatRef<'_, f64>,
    mw: faer::MatRef<'_, f64>,
    gram: &Mat<f64>,
    floor: f64,
    room: usize,
) -> Result<(Mat<f64>, Mat<f64>), SolveError> {
    let b = w.ncols();
    if b == 0 {
        return Ok((Mat::zeros(w.nrows(), 0), Mat::zeros(w.nrows(), 0)));
    }
    let evd = gram
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| SolveError::Eigen)?;
    let (u, s) = (evd.U(), evd.S());
    let top = s[b - 1];
    let cut = floor.max(1e-14 * top).max(f64::MIN_POSITIVE);
    let kept: Vec<usize> = (0..b).rev().filter(|&c| s[c] > cut).take(room).collect();
    let scale = Mat::from_fn(b, kept.len(), |r, c| u[(r, kept[c])] / s[kept[c]].sqrt());
    let mut q = Mat::<f64>::zeros(w.nrows(), kept.len());
    let mut mq = Mat::<f64>::zeros(w.nrows(), kept.len());
    tall_times(q.as_mut(), Accum::Replace, w, scale.as_ref(), 1.0);
    tall_times(mq.as_mut(), Accum::Replace, mw, scale.as_ref(), 1.0);
    Ok((q, mq))
}

/// The Rayleigh quotient of a vector on the pencil, the vector
/// `M`-normalised, and its normwise backward error.
pub fn certify(p: &LanczosProblem<'_>, v: Vec<f64>) -> EigenPair {
    let kv = mul(p.k, &v);
    let mv = mul(p.m, &v);
    certify_with(p, v, &kv, &mv)
}

/// [`certify`] with `K v` and `M v` given.
fn certify_with(p: &LanczosProblem<'_>, mut v: Vec<f64>, kv: &[f64], mv: &[f64]) -> EigenPair {
    let vkv: f64 = v.iter().zip(kv).map(|(a, b)| a * b).sum();
    let vmv: f64 = v.iter().zip(mv).map(|(a, b)| a * b).sum();
    let lambda = vkv / vmv;
    let r: f64 = kv
        .iter()
        .zip(mv)
        .map(|(k, m)| (k - lambda * m).powi(2))
        .sum::<f64>()
        .sqrt();
    let vnorm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scale = (p.k_norm + lambda.abs() * p.m_norm) * vnorm;
    let residual = if scale > 0.0 { r / scale } else { 0.0 };
    let f = 1.0 / vmv.max(f64::MIN_POSITIVE).sqrt();
    v.iter_mut().for_each(|x| *x *= f);
    EigenPair {
        value: lambda,
        vector: v,
        residual,
    }
}

fn mul(a: &SparseColMat<usize, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    sparse_matvec(a, x, &mut y);
    y
}

/// Deterministic pseudo-random numbers in (−1, 1) for start blocks.
fn random(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;
    use crate::solve::shifted::Pencil;
    use crate::solve::shifts::guessed_shift;
    use crate::solve::sparse_assembly::assemble_sparse;

    #[test]
    fn a_block_left_unsubtracted_keeps_of_the_space_only_rounding_and_the_space_stays_orthonormal()
    {
        let model = lattice(20, 20, true);
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let (factor, start, _) = guessed_shift(&model, &sys, &pencil, &symbolic)
            .near()
            .unwrap();
        let p = LanczosProblem::of_system(&sys, &factor);
        let locked = Locked::new(&p, &[]);
        let mut space = Space::new(p.k.ncols(), 120);
        let mut pending = Pending::new(start_block(&p, 6, &start, &mut 1).unwrap());
        pending.project(&p, &locked, &space);
        let mut unsubtracted = 0;
        for _ in 0..18 {
            let added = space.append(&pending).unwrap();
            let (images, coupling) = space.add_images(&p, added).unwrap();
            pending = Pending::images(images);
            pending.project_known(&p, &locked, &space, Some(coupling));
            // What the block keeps of the space, by its own product.
            let v = space.v.get(.., 0..space.len);
            let h = tall_transpose_times(v, sparse_times(p.m, &pending.w).as_ref());
            let least = pending.gram.self_adjoint_eigen(Side::Lower).unwrap().S()[0];
            let kept = h.norm_l2() / least.sqrt();
            assert!(kept <= 1.01 * ROUNDING_LEFT_MAX, "{kept:e}");
            if kept > 1e-14 {
                unsubtracted += 1;
            }
        }
        // The saving is taken on this lattice, as on the large one.
        assert!(unsubtracted >= 4, "{unsubtracted}");
        let v = space.v.get(.., 0..space.len);
        let mv = sparse_times(p.m, &v.to_owned());
        let g = tall_transpose_times(v, mv.as_ref());
        let off = (0..g.nrows())
            .flat_map(|i| (0..g.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| (g[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs())
            .fold(0.0, f64::max);
        assert!(off < 1e-11, "{off:e}");
    }

    #[test]
    fn a_space_holds_more_than_a_cycle_and_the_budget_counts_cycles_of_one_span() {
        // 20 modes from the six rigid motions of a large model.
        let s = Sizes::new(20, 6, 60_000);
        assert_eq!((s.block, s.keep, s.span, s.max_dim), (6, 40, 80, 140));
        // A probe (one cycle) builds no more than one span; each restart of
        // a span adds what lies beyond the kept vectors.
        assert_eq!(s.budget(1), 80);
        assert_eq!(s.budget(3), 80 + 2 * 40);
        // A small model: the space is the whole room, never more.
        let small = Sizes::new(20, 0, 90);
        assert!(small.max_dim <= 90 && small.span <= small.max_dim);
        assert!(small.keep + small.block <= small.span);
        // A model of thousands of coordinates keeps one span: its
        // Rayleigh–Ritz steps would cost more than its restarts.
        let middle = Sizes::new(20, 6, 6_000);
        assert_eq!((middle.span, middle.max_dim), (80, 80));
    }
}

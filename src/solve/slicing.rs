//! Every mode of a wide band of a large model, one slice at a time.
//!
//! Block Lanczos grows faster than linearly in the modes asked of one
//! space (the space, its orthogonalisation and its Rayleigh–Ritz all grow
//! with them), so a band holding hundreds of modes is cut into slices of
//! about [`SLICE_MODES`]. A slice `[a, b)` is solved by shift-invert at its
//! lower edge `a`: the `LDLᵀ` of `K − a M` is the operator, its negative
//! pivots count the eigenvalues below `a` (Sylvester's inertia), and the
//! wanted ones are the largest `θ = 1/(λ − a)`, the lowest above `a`.
//! The slice ends between two found eigenvalues at the widest gap among
//! the upper half of them; the `LDLᵀ` there counts the slice (every mode in
//! it must have been found, else the missing ones are looked for with the
//! found ones deflated) and is the next slice's operator. A free-floating
//! model's rigid-body modes lie below every slice and are kept out of
//! each slice's Krylov space (deflated).

use std::sync::Arc;

use faer::sparse::linalg::cholesky::SymbolicCholesky;

use super::lanczos::{lowest_pairs, EigenPair, LanczosProblem};
use super::shifted::{Pencil, ShiftedFactor};
use super::shifts::count;
use super::sparse_assembly::SparseSystem;
use super::SolveError;

/// Modes solved for in one slice.
pub const SLICE_MODES: usize = 40;

/// A band of a grounded model with more modes than this is solved in
/// slices. Below it one Krylov space is faster, if larger in memory: a
/// 30 × 30 tile lattice (5 400 coordinates) took 0.85 s for 100 modes in
/// one space against 1.5 s in slices, 200 modes 6.5 against 3.7 s; the
/// 100 × 100 lattice (60 000) 110 modes 7.9 against 15.2 s, 164 modes
/// 15.2 against 24.9 s (894 against 540 MB), 241 modes 27.6 against
/// 41.7 s (1.18 GB against 650 MB); 1 000 tiles, 1 037 modes: 17–21 s in
/// slices, more than 200 s in one space.
pub const SLICED_ABOVE: usize = 4 * SLICE_MODES;

/// The same for a free-floating model. Seen from a shift at zero, its
/// elastic modes spread over decades and one Krylov space resolves them
/// quickly; the slices pay off only for many more (a free 30 × 30 tile
/// lattice, 5 400 coordinates: 274 modes 1.8 s in one space against 4.1 s
/// in slices, 544 modes 9.5 against 8.9 s, 1 066 modes 26.9 against
/// 15.5 s).
pub const SLICED_ABOVE_FLOATING: usize = 500;

/// A model's pencil and what slicing its spectrum needs.
pub struct Slicer<'a> {
    /// The assembled system (its `K` and `M` for the residuals).
    pub sys: &'a SparseSystem,
    /// The pencil the factors are taken of.
    pub pencil: &'a Pencil,
    /// Its symbolic factorisation.
    pub symbolic: &'a Arc<SymbolicCholesky<usize>>,
    /// `(‖K‖₁, ‖M‖₁)`.
    pub norms: (f64, f64),
    /// `M`-orthonormal vectors kept out of every slice (the rigid-body
    /// modes of a floating model, all below the band).
    pub deflated: &'a [Vec<f64>],
}

impl Slicer<'_> {
    /// Every eigenpair with `lo ≤ λ < hi` (rad²/s²), ascending, given the
    /// factor at `lo` with the number of eigenvalues below it (`lower`: an
    /// `LDLᵀ` from [`factor_at`], or an `LLᵀ` with none below) and that
    /// `count_hi` lie below `hi`; with the number
    /// below `lo` (the first pair's index is that plus one). Every
    /// eigenvalue below `lo` that is not deflated must be unwanted: `lo`
    /// lies above the rigid-body modes. `start` (may be empty) starts the
    /// first slice's Krylov space.
    pub fn band(
        &self,
        lower: (ShiftedFactor, usize),
        hi: f64,
        start: &[Vec<f64>],
        count_hi: usize,
    ) -> Result<(Vec<EigenPair>, usize), SolveError> {
        let (pencil, symbolic) = (self.pencil, self.symbolic);
        let (mut factor, below_lo) = lower;
        let mut start = start.to_vec();
        let mut below_a = below_lo;
        let mut found: Vec<EigenPair> = Vec::new();
        while below_a < count_hi {
            let take = std::mem::take(&mut start);
            let outcome = match self.slice(&factor, below_a, hi, count_hi, &take) {
                // A cluster too tight to tell apart from this edge (the
                // segmented primary's lowest 177 lie within 0.25 %, and the
                // first slice from under its rigid motions' guess found
                // none of them): from just below its lowest member they
                // stand apart, as a lowest-modes solve moves its shift.
                Err(SolveError::Unconverged { .. }) => {
                    factor = edge_below_next(pencil, symbolic, factor.sigma, below_a, hi)?;
                    self.slice(&factor, below_a, hi, count_hi, &[])
                }
                other => other,
            };
            match outcome {
                Ok(Slice::Last(last)) => {
                    found.extend(last);
                    break;
                }
                Ok(Slice::Cut(slice, (next, below_b))) => {
                    found.extend(slice);
                    (factor, below_a) = (next, below_b);
                }
                Err(SolveError::Unconverged { found: more, .. }) => {
                    return Err(SolveError::Unconverged {
                        found: found.len() + more,
                        wanted: count_hi - below_lo,
                    })
                }
                Err(e) => return Err(e),
            }
        }
        found.sort_by(|x, y| x.value.total_cmp(&y.value));
        Ok((found, below_lo))
    }

    /// One slice from the factor at its lower edge `a` (`below_a`
    /// eigenvalues under it, `count_hi` under the band's top `hi`): the
    /// rest of the band when few enough remain, else the pairs up to a cut
    /// at the widest gap, with the factor there and its count.
    fn slice(
        &self,
        factor: &ShiftedFactor,
        below_a: usize,
        hi: f64,
        count_hi: usize,
        start: &[Vec<f64>],
    ) -> Result<Slice, SolveError> {
        let (pencil, symbolic) = (self.pencil, self.symbolic);
        let a = factor.sigma;
        let remaining = count_hi - below_a;
        let problem = LanczosProblem {
            k: &self.sys.stiffness,
            m: &self.sys.mass,
            factor,
            k_norm: self.norms.0,
            m_norm: self.norms.1,
        };
        if remaining <= SLICE_MODES + SLICE_MODES / 2 {
            let mut last = lowest_pairs(&problem, remaining, self.deflated, start)?;
            self.complete(&problem, &mut last, a, hi, remaining)?;
            return Ok(Slice::Last(last));
        }
        let mut pairs = lowest_pairs(&problem, SLICE_MODES, self.deflated, start)?;
        // One on the edge to rounding belongs to the slice below.
        pairs.retain(|p| p.value >= a);
        let Some(cut) = widest_gap(&pairs) else {
            return Err(SolveError::Unconverged {
                found: pairs.len(),
                wanted: remaining,
            });
        };
        let b = 0.5 * (pairs[cut].value + pairs[cut + 1].value);
        let (next, below_b) = factor_at(pencil, symbolic, b)?;
        let b = next.sigma;
        let mut slice: Vec<EigenPair> = pairs.into_iter().filter(|p| p.value < b).collect();
        let expected = below_b.checked_sub(below_a).ok_or(SolveError::Eigen)?;
        self.complete(&problem, &mut slice, a, b, expected)?;
        Ok(Slice::Cut(slice, (next, below_b)))
    }

    /// Makes `have` hold exactly the `expected` eigenpairs in `[a, b)` (the
    /// Sturm count): the ones outside are dropped, and missing ones are
    /// looked for from `problem`'s shift with the found ones deflated too
    /// (they are then the lowest left above `a`), up to four times.
    fn complete(
        &self,
        problem: &LanczosProblem<'_>,
        have: &mut Vec<EigenPair>,
        a: f64,
        b: f64,
        expected: usize,
    ) -> Result<(), SolveError> {
        have.retain(|p| p.value >= a && p.value < b);
        for _ in 0..4 {
            if have.len() == expected {
                return Ok(());
            }
            if have.len() > expected {
                return Err(SolveError::Eigen);
            }
            let deflated: Vec<Vec<f64>> = self
                .deflated
                .iter()
                .cloned()
                .chain(have.iter().map(|p| p.vector.clone()))
                .collect();
            let more = lowest_pairs(problem, expected - have.len(), &deflated, &[])?;
            let before = have.len();
            have.extend(more.into_iter().filter(|p| p.value >= a && p.value < b));
            if have.len() == before {
                break;
            }
        }
        if have.len() == expected {
            Ok(())
        } else {
            Err(SolveError::Unconverged {
                found: have.len(),
                wanted: expected,
            })
        }
    }
}

/// Counts the search for a slice's edge may take: from a shift below
/// zero to within `10⁻⁷` of an eigenvalue twelve decades under the band's
/// top takes about seventy.
const EDGE_BISECTIONS: usize = 100;

/// What one slice found.
enum Slice {
    /// Every pair left in the band.
    Last(Vec<EigenPair>),
    /// The pairs below a cut, and the `LDLᵀ` at the cut with its count.
    Cut(Vec<EigenPair>, (ShiftedFactor, usize)),
}

/// The `LDLᵀ` at a shift in `[a, hi)` just below the lowest eigenvalue
/// above `a` (within `10⁻⁷` of it, relative), with the `below_a`
/// eigenvalues under `a` still the only ones under it: bisection on
/// Sturm counts, geometric once the lower end is positive, in at most
/// [`EDGE_BISECTIONS`] counts (an eigenvalue at zero to rounding, a
/// mechanism, would draw both ends to it for ever).
fn edge_below_next(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    a: f64,
    below_a: usize,
    hi: f64,
) -> Result<ShiftedFactor, SolveError> {
    let (mut lo, mut up) = (a, hi);
    for _ in 0..EDGE_BISECTIONS {
        if up - lo <= 1e-7 * up.abs() {
            break;
        }
        let mid = if lo > 0.0 {
            (lo * up).sqrt()
        } else {
            0.5 * (lo + up)
        };
        if count(pencil, symbolic, mid)? == below_a {
            lo = mid;
        } else {
            up = mid;
        }
    }
    match factor_at(pencil, symbolic, lo)? {
        (factor, below) if below == below_a => Ok(factor),
        _ => Err(SolveError::Eigen),
    }
}

/// The `LDLᵀ` of `K − σ M` at `sigma` (nudged off an eigenvalue it sits on
/// to rounding) and the number of eigenvalues below its shift.
pub fn factor_at(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    sigma: f64,
) -> Result<(ShiftedFactor, usize), SolveError> {
    for nudge in [0.0, -1e-9, 1e-9, -1e-7] {
        if let Some(f) = pencil.factor_ldlt(symbolic, sigma + nudge * sigma.abs()) {
            return Ok(f);
        }
    }
    Err(SolveError::Eigen)
}

/// Where a slice ends: the index `j` with the widest relative gap from
/// pair `j` to `j + 1` (ascending pairs), so that the next shift lies well
/// clear of both; looked for in the upper half first (long slices), then
/// anywhere. `None` when every pair is the same eigenvalue to rounding.
fn widest_gap(pairs: &[EigenPair]) -> Option<usize> {
    let widest = |from: usize| {
        (from..pairs.len().saturating_sub(1))
            .map(|j| {
                let (lo, hi) = (pairs[j].value, pairs[j + 1].value);
                (j, (hi - lo) / hi.abs().max(f64::MIN_POSITIVE))
            })
            .filter(|&(_, gap)| gap > 1e-9)
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(j, _)| j)
    };
    widest(pairs.len() / 2).or_else(|| widest(0))
}

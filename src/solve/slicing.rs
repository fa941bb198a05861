//! Every mode of a wide band of a large model, or its many lowest modes,
//! one slice at a time.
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
//! each slice's Krylov space (deflated), and so are the modes of the slice
//! just below (the primary's 1 022 modes up to 39.2 Hz took 13.0 s instead
//! of 16.1 s with them deflated). The last slice of the lowest `N` ends
//! just above the `N`-th eigenvalue, checked by a count there as a
//! one-space solve checks its lowest modes.

use std::sync::Arc;

use faer::sparse::linalg::cholesky::SymbolicCholesky;

use super::lanczos::{lowest_pairs, EigenPair, LanczosProblem, MAX_CYCLES};
use super::shifted::{Pencil, ShiftedFactor};
use super::shifts::count;
use super::sparse_assembly::SparseSystem;
use super::sturm::SturmCheck;
use super::SolveError;

/// Modes solved for in one slice.
pub const SLICE_MODES: usize = 40;

/// A grounded model's lowest modes (its lowest `N`, or a band from 0 Hz)
/// are solved in slices above this many (a band above modes it leaves out
/// always is). Below it one Krylov space is faster, if larger in memory: a
/// 30 × 30 tile lattice (5 400 coordinates) took 0.85 s for 100 modes in
/// one space against 1.5 s in slices, 200 modes 6.5 against 3.7 s; 1 000
/// tiles, 1 037 modes: 17–21 s in slices, more than 200 s in one space.
/// A model of [`ONE_SPACE_DOF`] coordinates or more keeps one space
/// longer ([`SLICED_ABOVE_LARGE`]).
pub const SLICED_ABOVE: usize = 4 * SLICE_MODES;

/// A grounded model of at least [`ONE_SPACE_DOF`] coordinates is sliced
/// only above this many modes from the lowest (its lowest `N`, or a band
/// from 0 Hz). There each block solve costs more than the larger space's
/// upkeep, and one space wants fewer of them: the 100 × 100 tile lattice's
/// lowest 200, 300 and 400 took 7.9, 15.8 and 25.5 s in one space against
/// 12.2, 20.7 and 29.3 s in slices, and its band 0–49.47 Hz (250 modes)
/// 10.5 against 15.7 s, though in 1.4 to 1.6 times the memory (0.90, 1.19,
/// 1.54 and 1.06 GB). Smaller models gain from the slices: the 1 000-tile
/// lattice's lowest 200 took 2.3 s in one space against 1.6 s, 400 modes
/// 15.9 against 3.5 s; the segmented primary's lowest 200 (a cluster
/// 0.25 % wide) 9.2 against 3.6 s.
pub const SLICED_ABOVE_LARGE: usize = 500;

/// See [`SLICED_ABOVE_LARGE`]; the 30 × 30 tile lattices of the table
/// above lie below this order, the 100 × 100 lattice above.
pub const ONE_SPACE_DOF: usize = 30_000;

/// The same for a free-floating model. Seen from a shift at zero, its
/// elastic modes spread over decades and one Krylov space resolves them
/// quickly; the slices pay off only for many more (a free 30 × 30 tile
/// lattice, 5 400 coordinates: 274 modes 1.8 s in one space against 4.1 s
/// in slices, 544 modes 9.5 against 8.9 s, 1 066 modes 26.9 against
/// 15.5 s).
pub const SLICED_ABOVE_FLOATING: usize = 500;

/// What the slices found.
pub struct Sliced {
    /// The eigenpairs, ascending.
    pub pairs: Vec<EigenPair>,
    /// Eigenvalues below the first slice's edge (the first pair's index is
    /// this plus one).
    pub below_lo: usize,
    /// The point below which the Sturm counts proved none missing,
    /// rad²/s²: a band's top, else just above the last mode wanted.
    pub checked_below: f64,
    /// How many slices it took (each one `LDLᵀ` at its edge and one
    /// Krylov space).
    pub slices: usize,
}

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
    /// `count_hi` lie below `hi` (the checked point). Every
    /// eigenvalue below `lo` that is not deflated must be unwanted: `lo`
    /// lies above the rigid-body modes. `start` (may be empty) starts the
    /// first slice's Krylov space.
    pub fn band(
        &self,
        lower: (ShiftedFactor, usize),
        hi: f64,
        start: &[Vec<f64>],
        count_hi: usize,
    ) -> Result<Sliced, SolveError> {
        let sliced = self.walk(lower, Top::Edge { hi, count_hi }, start)?;
        Ok(Sliced {
            checked_below: hi,
            ..sliced
        })
    }

    /// The eigenpairs of index `below_lo + 1` to `wanted` (at least; a
    /// slice may hold some above), ascending, from the factor at `lo` with
    /// the `below_lo` eigenvalues below it (`lower`, as for
    /// [`Slicer::band`]); the point below which a Sturm count proved none
    /// missing lies just above the last wanted (or just below its copies
    /// where identical parts repeat it). Each slice's shift lies just
    /// below the modes it finds, where one space from the first edge sees
    /// hundreds of them crowd together: the segmented primary's lowest 200
    /// (within 0.25 %) took 9.2 s in one space, 3.6 s in six slices.
    pub fn lowest(
        &self,
        lower: (ShiftedFactor, usize),
        wanted: usize,
        lambda_scale: f64,
        start: &[Vec<f64>],
    ) -> Result<Sliced, SolveError> {
        self.walk(
            lower,
            Top::Lowest {
                wanted,
                lambda_scale,
            },
            start,
        )
    }

    /// Slice after slice from the factor at the lower edge up to `top`.
    fn walk(
        &self,
        lower: (ShiftedFactor, usize),
        top: Top,
        start: &[Vec<f64>],
    ) -> Result<Sliced, SolveError> {
        let (pencil, symbolic) = (self.pencil, self.symbolic);
        let (mut factor, below_lo) = lower;
        let mut start = start.to_vec();
        let mut below_a = below_lo;
        let mut found: Vec<EigenPair> = Vec::new();
        let mut checked = factor.sigma;
        let mut slices = 0;
        // The slice below's modes: seen from the next edge their θ are the
        // largest negative ones, and left in they would take most of its
        // Krylov space.
        let mut below: Vec<Vec<f64>> = self.deflated.to_vec();
        while below_a < top.count() {
            let take = std::mem::take(&mut start);
            let outcome = match self.slice(&factor, below_a, top, &below, &take) {
                // A cluster too tight to tell apart from this edge (the
                // segmented primary's lowest 177 lie within 0.25 %, and the
                // first slice from under its rigid motions' guess found
                // none of them): from just below its lowest member they
                // stand apart, as a lowest-modes solve moves its shift.
                Err(SolveError::Unconverged { .. }) => {
                    factor =
                        edge_below_next(pencil, symbolic, factor.sigma, below_a, top.bisect_to())?;
                    self.slice(&factor, below_a, top, &below, &[])
                }
                other => other,
            };
            slices += 1;
            match outcome {
                Ok(Slice::Last(last, point)) => {
                    found.extend(last);
                    checked = point;
                    break;
                }
                Ok(Slice::Cut(slice, (next, below_b))) => {
                    below.truncate(self.deflated.len());
                    below.extend(slice.iter().map(|p| p.vector.clone()));
                    found.extend(slice);
                    checked = next.sigma;
                    (factor, below_a) = (next, below_b);
                }
                Err(SolveError::Unconverged { found: more, .. }) => {
                    return Err(SolveError::Unconverged {
                        found: found.len() + more,
                        wanted: top.count() - below_lo,
                    })
                }
                Err(e) => return Err(e),
            }
        }
        found.sort_by(|x, y| x.value.total_cmp(&y.value));
        Ok(Sliced {
            pairs: found,
            below_lo,
            checked_below: checked,
            slices,
        })
    }

    /// One slice from the factor at its lower edge `a` (`below_a`
    /// eigenvalues under it): the rest up to `top` when few enough remain,
    /// with the point below which the count proved them, else the pairs up
    /// to a cut at the widest gap, with the factor there and its count.
    fn slice(
        &self,
        factor: &ShiftedFactor,
        below_a: usize,
        top: Top,
        deflated: &[Vec<f64>],
        start: &[Vec<f64>],
    ) -> Result<Slice, SolveError> {
        let (pencil, symbolic) = (self.pencil, self.symbolic);
        let a = factor.sigma;
        let remaining = top.count() - below_a;
        let problem = LanczosProblem {
            k: &self.sys.stiffness,
            m: &self.sys.mass,
            factor,
            k_norm: self.norms.0,
            m_norm: self.norms.1,
        };
        if remaining <= SLICE_MODES + SLICE_MODES / 2 {
            return match top {
                Top::Edge { hi, .. } => {
                    let mut last = lowest_pairs(&problem, remaining, deflated, start)?;
                    self.complete(&problem, deflated, &mut last, a, hi, remaining)?;
                    Ok(Slice::Last(last, hi))
                }
                Top::Lowest { lambda_scale, .. } => {
                    self.last_lowest(&problem, deflated, below_a, remaining, lambda_scale, start)
                }
            };
        }
        let mut pairs = lowest_pairs(&problem, SLICE_MODES, deflated, start)?;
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
        self.complete(&problem, deflated, &mut slice, a, b, expected)?;
        Ok(Slice::Cut(slice, (next, below_b)))
    }

    /// The last slice of the lowest modes: the `remaining` lowest above the
    /// shift of `problem` (`below_a` eigenvalues under it), checked as a
    /// one-space solve checks its lowest modes, by a count just above the
    /// last (taken beside the solve on a large model).
    fn last_lowest(
        &self,
        problem: &LanczosProblem<'_>,
        deflated: &[Vec<f64>],
        below_a: usize,
        remaining: usize,
        lambda_scale: f64,
        start: &[Vec<f64>],
    ) -> Result<Slice, SolveError> {
        let check = SturmCheck {
            pencil: self.pencil,
            symbolic: self.symbolic,
            lambda_max: None,
            band_count: None,
            lambda_scale,
            max_cycles: MAX_CYCLES,
            below_edge: below_a,
        };
        let (mut pairs, checked) = check.find(problem, &[], deflated, remaining, start)?;
        let a = problem.factor.sigma;
        pairs.retain(|p| p.value >= a);
        match checked {
            Some(point) if pairs.len() >= remaining => Ok(Slice::Last(pairs, point)),
            _ => Err(SolveError::Unconverged {
                found: pairs.len().min(remaining),
                wanted: remaining,
            }),
        }
    }

    /// Makes `have` hold exactly the `expected` eigenpairs in `[a, b)` (the
    /// Sturm count): the ones outside are dropped, and missing ones are
    /// looked for from `problem`'s shift with the found ones deflated too
    /// (they are then the lowest left above `a`), up to four times.
    fn complete(
        &self,
        problem: &LanczosProblem<'_>,
        deflated: &[Vec<f64>],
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
            let deflated: Vec<Vec<f64>> = deflated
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

/// Where the slices end.
#[derive(Clone, Copy)]
enum Top {
    /// At the band's top `hi` (rad²/s²), with `count_hi` eigenvalues
    /// below it.
    Edge { hi: f64, count_hi: usize },
    /// Just above the eigenvalue of index `wanted`; `lambda_scale` is the
    /// pencil's largest diagonal ratio (rad²/s²).
    Lowest { wanted: usize, lambda_scale: f64 },
}

impl Top {
    /// The index of the last eigenvalue wanted.
    fn count(self) -> usize {
        match self {
            Top::Edge { count_hi, .. } => count_hi,
            Top::Lowest { wanted, .. } => wanted,
        }
    }

    /// Where a search for the lowest eigenvalue above an edge may stop,
    /// rad²/s² (one of the lowest modes' lies below a Rayleigh quotient).
    fn bisect_to(self) -> f64 {
        match self {
            Top::Edge { hi, .. } => hi,
            Top::Lowest { lambda_scale, .. } => lambda_scale,
        }
    }
}

/// What one slice found.
enum Slice {
    /// Every pair left up to the top, and the point (rad²/s²) below which
    /// the count proved none missing.
    Last(Vec<EigenPair>, f64),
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

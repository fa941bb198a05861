//! Which modes to compute and how: every mode by the dense solver for a
//! small model, or the lowest N / every mode of a band by shift-invert
//! block Lanczos on the sparse pencil, with a Sturm count proving none is
//! missing.
//!
//! The shift. The lowest modes converge fastest from a shift just below
//! them: a cold solve of a grounded model tries one below the Rayleigh–Ritz
//! value of the whole model's rigid motions (`guessed_shift`), else probes
//! one Krylov space from far below and places the shift from its Ritz
//! values (`near_shift`); a warm re-solve keeps the last shift. A
//! floating model's shift stays below its rigid modes at 0, but near them
//! (`floating_far_factor`).
//!
//! Rigid-body modes. A model with no acting ground connection floats: its
//! six rigid motions (translations, and rotations about the centre of
//! mass) are exact null vectors of `K`, so they are taken as exact modes
//! of eigenvalue 0 and deflated before the Krylov solve, never found by a
//! threshold. Any other zero-frequency motion (a body held by nothing, a
//! pin) comes out of the solve and is called rigid by the spec's rule
//! `f < 1e-3 Hz × max(1, f_max / 1000 Hz)` with `f_max` estimated without
//! the full spectrum as `√(max_i K_ii / M_ii) / 2π` (a Rayleigh quotient,
//! so never above the true highest frequency).

use std::sync::Arc;

use faer::sparse::linalg::cholesky::SymbolicCholesky;

use super::lanczos::{
    lowest_pairs, lowest_pairs_watched, probe, EigenPair, LanczosProblem, MAX_CYCLES,
    RESIDUAL_TOLERANCE,
};
use super::modes::{describe_modes, rigid_influence, ModeEntry, SolverReport};
use super::shifted::{Pencil, ShiftedFactor};
use super::slicing::{factor_at, Slicer, SLICED_ABOVE, SLICED_ABOVE_FLOATING};
use super::sparse_assembly::{
    assemble_sparse, norm_one, sparse_matvec, SparseAssemblyError, SparseSystem,
};
use super::{frequency_from_eigenvalue, rigid_threshold_hz, solve, ModeSet, SolveError};
use crate::model::Model;

/// Models up to this many coordinates take the dense solver when every
/// mode is wanted or when the sparse path is not asked for.
pub const DENSE_MAX_DOF: usize = 600;

/// Which modes are wanted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// Every mode.
    All,
    /// The lowest N (rigid-body modes included).
    Lowest(usize),
    /// Every mode with `fmin ≤ f ≤ fmax`, Hz.
    Band {
        /// Lower edge, Hz.
        fmin_hz: f64,
        /// Upper edge, Hz.
        fmax_hz: f64,
    },
}

/// Which solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SolverChoice {
    /// Dense for small models, sparse for large ones (reported).
    #[default]
    Auto,
    /// Always the dense solver (every mode, then selected).
    Dense,
    /// Always the sparse solver.
    Sparse,
}

/// What a warm re-solve keeps from the previous one: the symbolic
/// factorisation of the pencil's pattern and the previous eigenvectors.
#[derive(Debug, Clone, Default)]
pub struct WarmStart {
    pencil: Option<Pencil>,
    symbolic: Option<Arc<SymbolicCholesky<usize>>>,
    vectors: Vec<Vec<f64>>,
    dof: usize,
    /// The shift near the lowest modes the last solve used, rad²/s².
    shift: Option<f64>,
}

impl WarmStart {
    /// Whether the last solve left something to reuse.
    pub fn is_warm(&self) -> bool {
        self.symbolic.is_some()
    }
}

/// Solves for the selected modes with the chosen solver.
pub fn solve_selected(
    model: &Model,
    selection: Selection,
    choice: SolverChoice,
) -> Result<ModeSet, SolveError> {
    solve_warm(model, selection, choice, &mut WarmStart::default())
}

/// As [`solve_selected`], reusing and updating `warm`.
pub fn solve_warm(
    model: &Model,
    selection: Selection,
    choice: SolverChoice,
    warm: &mut WarmStart,
) -> Result<ModeSet, SolveError> {
    let dof = model.dof_count();
    let sparse = match choice {
        SolverChoice::Dense => false,
        SolverChoice::Sparse => true,
        SolverChoice::Auto => dof > DENSE_MAX_DOF,
    };
    if !sparse || selection == Selection::All {
        return dense_selected(
            model,
            selection,
            "small model: every mode by the dense solver",
        );
    }
    let sys = match assemble_sparse(model) {
        Ok(s) => s,
        Err(SparseAssemblyError::Stiffness(e)) => return Err(e),
        Err(SparseAssemblyError::Redundant(i)) => {
            let why = format!(
                "redundant exact constraints at `{}`: dense null-space solver",
                model.connections[i].name
            );
            return dense_selected(model, selection, &why);
        }
    };
    // Auto: a model the dense solver still takes in seconds gets it when
    // the sparse one asks too much (see `DENSE_MANY_DOF`).
    let dense_ok = choice == SolverChoice::Auto && dof <= DENSE_MANY_DOF;
    match sparse_selected(model, &sys, selection, warm, dense_ok) {
        Ok(Picked::Sparse(set)) => Ok(set),
        Ok(Picked::Dense(why)) => dense_selected(model, selection, &why),
        Err(SolveError::Unconverged { found, wanted }) if dense_ok => {
            let why = format!(
                "the sparse solver resolved {found} of the {wanted} modes asked: every mode by the dense solver"
            );
            dense_selected(model, selection, &why)
        }
        Err(e) => Err(e),
    }
}

/// Up to this many coordinates the automatic choice takes the dense
/// solver when many modes are asked (more than one in
/// [`DENSE_MANY_FRACTION`] of all) or the sparse one does not converge.
/// Block Lanczos grows faster than linearly in the modes asked (1 200
/// coordinates: 50 modes 0.14 s, 200 modes 1.4 s, 400 modes 6.2 s,
/// against 0.7 s for every mode densely); the dense solve of 3 000
/// coordinates takes about ten seconds.
pub const DENSE_MANY_DOF: usize = 3000;

/// See [`DENSE_MANY_DOF`].
pub const DENSE_MANY_FRACTION: usize = 10;

/// What the sparse path did: solved, or handed a model back to the
/// dense solver (why, for the report).
enum Picked {
    Sparse(ModeSet),
    Dense(String),
}

fn dense_selected(model: &Model, selection: Selection, why: &str) -> Result<ModeSet, SolveError> {
    let mut set = solve(model)?;
    let total = set.modes.len();
    match selection {
        Selection::All => {}
        Selection::Lowest(n) => set.modes.truncate(n),
        Selection::Band { fmin_hz, fmax_hz } => set
            .modes
            .retain(|m| m.frequency_hz >= fmin_hz && m.frequency_hz <= fmax_hz),
    }
    set.solver = SolverReport::dense(total, why);
    set.solver.complete = set.modes.len() == total;
    Ok(set)
}

fn sparse_selected(
    model: &Model,
    sys: &SparseSystem,
    selection: Selection,
    warm: &mut WarmStart,
    dense_ok: bool,
) -> Result<Picked, SolveError> {
    let n = sys.dof();
    if n == 0 {
        return Err(SolveError::NoFreedom);
    }
    let pencil = Pencil::of_system(sys);
    let reuse = match (&warm.pencil, &warm.symbolic) {
        (Some(p), Some(s)) if p.same_pattern(&pencil) => Some(Arc::clone(s)),
        _ => None,
    };
    // A cold solve of a grounded model guesses its first shift from the
    // rigid motions on the mounts: for a large model, found on the other
    // core while the pattern is analysed, which is serial (a small one's
    // analysis is too short to pay for waking the pool).
    let cold_grounded = !sys.floating && warm.vectors.is_empty() && n >= EARLY_COUNT_MIN_DOF;
    let (symbolic, early_guess) = match reuse {
        Some(s) => (s, None),
        None if cold_grounded && !matches!(selection, Selection::Band { .. }) => {
            let (symbolic, guess) = rayon::join(|| pencil.analyse(), || rigid_guess(model, sys));
            (symbolic?, Some(guess))
        }
        None => (pencil.analyse()?, None),
    };
    let lambda_scale = diagonal_ratio_max(sys);
    let f_max_estimate = frequency_from_eigenvalue(lambda_scale);
    let threshold_hz = rigid_threshold_hz(f_max_estimate);
    let sigma = -1e-6 * lambda_scale.max(f64::MIN_POSITIVE);
    let rigid = if sys.floating {
        exact_rigid_modes(model, sys)
    } else {
        Vec::new()
    };
    let (wanted, first_index, lambda_max) = match selection {
        Selection::Lowest(k) => (k.min(n), 0, None),
        Selection::Band { fmin_hz, fmax_hz } => {
            let lmax = (2.0 * std::f64::consts::PI * fmax_hz).powi(2);
            let lmin = (2.0 * std::f64::consts::PI * fmin_hz).powi(2);
            let above = count(&pencil, &symbolic, lmax)?;
            let below = if fmin_hz > 0.0 {
                count(&pencil, &symbolic, lmin)?
            } else {
                0
            };
            (above, below, Some(lmax))
        }
        Selection::All => (n, 0, None),
    };
    if dense_ok && wanted * DENSE_MANY_FRACTION > n {
        return Ok(Picked::Dense(format!(
            "{wanted} of {n} modes asked: every mode by the dense solver"
        )));
    }
    let (k_norm, m_norm) = (norm_one(&sys.stiffness), norm_one(&sys.mass));
    // A wide band: slice by slice (`slicing.rs`).
    let rigid_vectors: Vec<Vec<f64>> = rigid.iter().map(|p| p.vector.clone()).collect();
    let slicer = Slicer {
        sys,
        pencil: &pencil,
        symbolic: &symbolic,
        norms: (k_norm, m_norm),
        deflated: &rigid_vectors,
    };
    let sliced = match (selection, lambda_max) {
        (Selection::Band { fmin_hz, .. }, Some(lmax))
            if wanted.saturating_sub(first_index) > sliced_above(&rigid) =>
        {
            let edge = if fmin_hz > 0.0 {
                let lmin = (2.0 * std::f64::consts::PI * fmin_hz).powi(2);
                Some((factor_at(&pencil, &symbolic, lmin)?, Vec::new()))
            } else if rigid.is_empty() {
                Some(grounded_band_edge(model, sys, &pencil, &symbolic, sigma)?)
            } else {
                floating_band_edge(&pencil, &symbolic, threshold_hz, rigid.len())?
            };
            match edge {
                Some((lower, start)) => Some(slicer.band(lower, lmax, &start, wanted)?),
                None => None,
            }
        }
        _ => None,
    };
    let is_sliced = sliced.is_some();
    // The rigid-body modes heading `pairs` (a sliced band holds them only
    // when it starts at 0 Hz).
    let mut rigid_count = rigid.len();
    let (pairs, checked_below, shift, offset) = if let Some((pairs, below)) = sliced {
        if first_index == 0 && !rigid.is_empty() {
            let all: Vec<EigenPair> = rigid.iter().cloned().chain(pairs).collect();
            (all, lambda_max, None, below - rigid.len())
        } else {
            rigid_count = 0;
            (pairs, lambda_max, None, below)
        }
    } else {
        let one = OneSpace {
            model,
            sys,
            pencil: &pencil,
            symbolic: &symbolic,
            norms: (k_norm, m_norm),
            rigid: &rigid,
            rigid_vectors: &rigid_vectors,
            sigma,
            lambda_scale,
            lambda_max,
            wanted,
            early_guess: std::cell::RefCell::new(early_guess),
        };
        let found = one.solve(warm)?;
        (found.pairs, found.checked_below, found.shift, 0)
    };
    let mut entries = Vec::new();
    for (j, p) in pairs.iter().enumerate() {
        let index = offset + j + 1;
        let eigenvalue = if j < rigid_count { 0.0 } else { p.value };
        // By frequency, as the dense path selects: a mechanism's eigenvalue
        // is zero to rounding, either sign, and its frequency 0 Hz.
        let f = frequency_from_eigenvalue(eigenvalue);
        let keep = match selection {
            Selection::Lowest(k) => index <= k,
            Selection::Band { fmin_hz, fmax_hz } => {
                index > first_index && f >= fmin_hz && f <= fmax_hz
            }
            Selection::All => true,
        };
        if !keep {
            continue;
        }
        let rigid_body = j < rigid_count || f < threshold_hz;
        entries.push(ModeEntry {
            index,
            eigenvalue,
            shape: sys.expand(&p.vector),
            rigid_body,
            residual: Some(p.residual),
        });
    }
    // A sliced band's hundreds of modes are no start for a slider's step.
    warm.vectors = if is_sliced {
        Vec::new()
    } else {
        pairs
            .iter()
            .skip(rigid_count)
            .map(|p| p.vector.clone())
            .collect()
    };
    warm.dof = n;
    warm.shift = shift;
    warm.pencil = Some(pencil);
    warm.symbolic = Some(symbolic);
    let modes = describe_modes(model, &sys.connections, entries);
    let complete = modes.len() == n;
    Ok(Picked::Sparse(ModeSet {
        modes,
        floor: model.floor.name().to_string(),
        solver: SolverReport {
            method: "sparse",
            complete,
            total_modes: n,
            sturm_checked_below: checked_below,
            reason: format!(
                "{} coordinates: shift-invert block Lanczos on the sparse pencil",
                model.dof_count()
            ),
        },
    }))
}

/// A solve in one Krylov space (not sliced): the model, its pencil and
/// what the shifts and the Sturm check need.
struct OneSpace<'a> {
    model: &'a Model,
    sys: &'a SparseSystem,
    pencil: &'a Pencil,
    symbolic: &'a Arc<SymbolicCholesky<usize>>,
    /// `(‖K‖₁, ‖M‖₁)`.
    norms: (f64, f64),
    /// The exact rigid-body modes of a floating model (empty if grounded).
    rigid: &'a [EigenPair],
    rigid_vectors: &'a [Vec<f64>],
    /// The far shift below the spectrum, rad²/s².
    sigma: f64,
    /// The pencil's largest diagonal ratio, rad²/s².
    lambda_scale: f64,
    /// A band's upper edge, rad²/s².
    lambda_max: Option<f64>,
    /// How many modes are wanted, rigid ones included.
    wanted: usize,
    /// The rigid motions' guess, when it was found beside the analysis
    /// (taken by the first operator that asks).
    early_guess: std::cell::RefCell<Option<RigidGuess>>,
}

/// What one space found: the lowest pairs (the rigid ones heading them),
/// the point below which the Sturm count confirmed them, rad²/s², and the
/// shift near the lowest modes if one was taken (for the next warm
/// solve), rad²/s².
struct Solved {
    pairs: Vec<EigenPair>,
    checked_below: Option<f64>,
    shift: Option<f64>,
}

/// The shift-invert operator a solve runs on.
struct Operator {
    factor: ShiftedFactor,
    /// The vectors the Krylov space starts from (none: random).
    start: Vec<Vec<f64>>,
    /// The shift near the lowest modes, when one was taken, rad²/s².
    shift: Option<f64>,
    /// Modes found apart below the shift (a split shift's local modes),
    /// kept out of the Krylov space like the rigid ones.
    below_shift: Vec<EigenPair>,
}

impl OneSpace<'_> {
    fn problem<'f>(&'f self, factor: &'f ShiftedFactor) -> LanczosProblem<'f> {
        LanczosProblem {
            k: &self.sys.stiffness,
            m: &self.sys.mass,
            factor,
            k_norm: self.norms.0,
            m_norm: self.norms.1,
        }
    }

    /// The lowest `wanted` pairs, Sturm-checked, on the operator chosen.
    fn solve(&self, warm: &WarmStart) -> Result<Solved, SolveError> {
        let (pencil, symbolic, wanted) = (self.pencil, self.symbolic, self.wanted);
        let op = self.operator(warm)?;
        let known: Vec<EigenPair> = self.rigid.iter().chain(&op.below_shift).cloned().collect();
        let known_vecs: Vec<Vec<f64>> = known.iter().map(|p| p.vector.clone()).collect();
        let problem = self.problem(&op.factor);
        let check = SturmCheck {
            pencil,
            symbolic,
            lambda_max: self.lambda_max,
            band_count: self.lambda_max.map(|_| wanted),
            lambda_scale: self.lambda_scale,
            max_cycles: MAX_CYCLES,
        };
        // A grounded model has a way on when the first operator does not
        // resolve the modes (the shift just below the lowest, below), so
        // its first try stops early: a cluster too tight to tell apart
        // from there does not come apart with more restarts (the primary's
        // lowest 20 lie within 0.014 %: 40 restarts took 1.5 s and found 6).
        let first = SturmCheck {
            max_cycles: if self.rigid.is_empty() {
                first_try_cycles(wanted)
            } else {
                MAX_CYCLES
            },
            ..check
        };
        let (mut pairs, mut checked_below) =
            first.find(&problem, &known, &known_vecs, wanted, &op.start)?;
        let short = |pairs: &[EigenPair], checked: Option<f64>| {
            pairs.len() < wanted || (wanted > 0 && checked.is_none())
        };
        if short(&pairs, checked_below) && !self.rigid.is_empty() && op.factor.sigma != self.sigma {
            // The near-zero shift of a floating model against mechanisms
            // (motions of zero energy besides the rigid ones, not deflated):
            // their θ = 1/(λ − σ) stand orders above the elastic modes', and
            // rounding swamps those (the optical table set free: nine
            // mechanisms, two elastic modes lost). The far shift, as before.
            let far_factor = pencil.factor_llt(symbolic, self.sigma)?;
            (pairs, checked_below) =
                check.find(&self.problem(&far_factor), &known, &known_vecs, wanted, &[])?;
        }
        if short(&pairs, checked_below) && self.rigid.is_empty() {
            // A tight cluster (many identical, weakly coupled sub-assemblies)
            // is too flat seen from a shift far below it: move the shift to
            // just below the lowest eigenvalue, found by Sturm bisection, so
            // that the cluster's lowest members stand apart.
            // The first shift lies below the spectrum when nothing was found
            // under it; the lowest pair found is above the lowest eigenvalue.
            let bracket = match (op.below_shift.is_empty(), pairs.first()) {
                (true, Some(lowest)) => Some((op.factor.sigma, lowest.value)),
                _ => None,
            };
            if let Some(near) = just_below_lowest(pencil, symbolic, self.lambda_scale, bracket)? {
                let factor = pencil.factor_llt(symbolic, near)?;
                (pairs, checked_below) = check.find(
                    &self.problem(&factor),
                    self.rigid,
                    self.rigid_vectors,
                    wanted,
                    &[],
                )?;
            }
        }
        if short(&pairs, checked_below) {
            return Err(SolveError::Unconverged {
                found: pairs.len(),
                wanted,
            });
        }
        Ok(Solved {
            pairs,
            checked_below,
            shift: op.shift,
        })
    }

    /// The operator: a slider's last shift with its last modes, a shift
    /// guessed from the rigid motions on the mounts, a near or split
    /// shift probed from the far one, or the far one.
    fn operator(&self, warm: &WarmStart) -> Result<Operator, SolveError> {
        let (model, sys, pencil, symbolic) = (self.model, self.sys, self.pencil, self.symbolic);
        let (rigid, wanted) = (self.rigid, self.wanted);
        let warm_start: Vec<Vec<f64>> = if warm.dof == sys.dof() {
            warm.vectors.clone()
        } else {
            Vec::new()
        };
        // A slider's next value: the last shift, if it is still below the
        // spectrum (its LLᵀ exists), with the last modes as the start.
        let reused = match warm.shift {
            Some(s) if rigid.is_empty() && !warm_start.is_empty() => {
                pencil.factor_llt(symbolic, s).ok().map(|f| (f, s))
            }
            _ => None,
        };
        if let Some((factor, s)) = reused {
            return Ok(Operator {
                factor,
                start: warm_start,
                shift: Some(s),
                below_shift: Vec::new(),
            });
        }
        // A cold solve of a grounded model first tries a shift just below the
        // Rayleigh–Ritz value of the whole model's rigid motions on its mounts.
        let cold = rigid.is_empty() && warm_start.is_empty();
        let above = match cold && wanted > 0 {
            true => match guessed_shift_from(
                self.early_guess
                    .take()
                    .unwrap_or_else(|| rigid_guess(model, sys)),
                pencil,
                symbolic,
            ) {
                Guess::Near((factor, start, s)) => {
                    return Ok(Operator {
                        factor,
                        start,
                        shift: Some(s),
                        below_shift: Vec::new(),
                    })
                }
                Guess::Above(at, below) => Some((at, below)),
                Guess::Nothing => None,
            },
            false => None,
        };
        let far_factor = if rigid.is_empty() {
            pencil.factor_llt(symbolic, self.sigma)?
        } else {
            floating_far_factor(pencil, symbolic, self.lambda_scale, self.sigma)?
        };
        // Seen from far below, the lowest modes of a large assembly of
        // alike parts crowd together (θ = 1/(λ − σ) nearly equal) and
        // Lanczos needs many restarts to tell them apart; from just
        // below the lowest they spread out. A floating model keeps the
        // far shift: its rigid modes at 0 must stay above it.
        // A warm start (the last modes) converges fast from the far
        // shift as well: the probe is for a cold solve.
        let far = self.problem(&far_factor);
        let mut below_shift = Vec::new();
        let near = if !cold {
            None
        } else {
            match above.and_then(|(at, below)| split_shift(at, below, &far, wanted)) {
                Some((near, local)) => {
                    below_shift = local;
                    Some(near)
                }
                None => near_shift(pencil, symbolic, &far, wanted, &[])?,
            }
        };
        Ok(match near {
            Some((factor, start, s)) => Operator {
                factor,
                start,
                shift: Some(s),
                below_shift,
            },
            None => Operator {
                factor: far_factor,
                start: warm_start,
                shift: None,
                below_shift,
            },
        })
    }
}

/// The Sturm check around a Krylov solve: finds the lowest `wanted`
/// modes (the rigid ones given), then makes sure that as many
/// eigenvalues lie below the last as were found, looking for the missing
/// ones (deflating the found) up to six times.
struct SturmCheck<'a> {
    pencil: &'a Pencil,
    symbolic: &'a Arc<SymbolicCholesky<usize>>,
    /// The band's upper edge, rad²/s², if a band was asked.
    lambda_max: Option<f64>,
    /// The Sturm count at the band's upper edge, when already taken.
    band_count: Option<usize>,
    /// `max_i K_ii / M_ii`, rad²/s².
    lambda_scale: f64,
    /// Full Krylov spaces the solve may build before it gives up.
    max_cycles: usize,
}

impl SturmCheck<'_> {
    /// The pairs found (ascending) and the point below which the Sturm
    /// count agreed with them, rad²/s² (`None`: it never did).
    fn find(
        &self,
        problem: &LanczosProblem<'_>,
        rigid: &[EigenPair],
        rigid_vecs: &[Vec<f64>],
        wanted: usize,
        warm_start: &[Vec<f64>],
    ) -> Result<(Vec<EigenPair>, Option<f64>), SolveError> {
        let mut pairs: Vec<EigenPair> = rigid.to_vec();
        let elastic_wanted = wanted.saturating_sub(rigid.len());
        let (found, early) =
            self.lowest_with_early_count(problem, elastic_wanted, rigid_vecs, warm_start)?;
        pairs.extend(found);
        pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
        if let Some((point, Some(expected))) = early {
            let below = pairs.iter().filter(|p| p.value < point).count();
            if below == expected && below >= wanted {
                return Ok((pairs, Some(point)));
            }
        }
        let mut checked_below = None;
        for _ in 0..6 {
            pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
            let Some(last) = pairs.get(wanted.saturating_sub(1)).map(|p| p.value) else {
                break;
            };
            let point = self
                .lambda_max
                .unwrap_or(last + self.margin(last))
                .max(last + self.margin(last));
            // A band's edge was counted before the solve (it set `wanted`).
            let expected = match (self.lambda_max, self.band_count) {
                (Some(edge), Some(c)) if point == edge => c,
                _ => count(self.pencil, self.symbolic, point)?,
            };
            let found = pairs.iter().filter(|p| p.value < point).count();
            if expected <= found {
                checked_below = Some(point);
                break;
            }
            let deflate: Vec<Vec<f64>> = pairs.iter().map(|p| p.vector.clone()).collect();
            let more = lowest_pairs(problem, expected - found, &deflate, &[])?;
            if more.is_empty() {
                break;
            }
            pairs.extend(more);
        }
        pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
        Ok((pairs, checked_below))
    }

    /// How far above the last wanted eigenvalue the count is taken,
    /// rad²/s² (the count must not land on it).
    fn margin(&self, last: f64) -> f64 {
        1e-7 * last.abs() + 1e-12 * self.lambda_scale
    }

    /// The lowest `wanted` pairs off `deflated`, and, for the lowest modes
    /// of a large model, a Sturm count taken while the solve finishes:
    /// once the Ritz values have settled (residual estimates below
    /// [`EARLY_COUNT_ESTIMATE`]), the `LDLᵀ` at just above the last wanted
    /// one runs on a thread of its own. Ritz values only fall as the space
    /// grows, so that point stays above the converged eigenvalue; the
    /// caller still checks that the count matches what was found below it.
    /// Returns the point (rad²/s²) and its count, if one was started.
    fn lowest_with_early_count(
        &self,
        problem: &LanczosProblem<'_>,
        wanted: usize,
        deflated: &[Vec<f64>],
        start: &[Vec<f64>],
    ) -> Result<(Vec<EigenPair>, EarlyCount), SolveError> {
        let beside = self.lambda_max.is_none()
            && wanted > 0
            && self.pencil.dim() >= EARLY_COUNT_MIN_DOF
            && rayon::current_num_threads() > 1;
        if !beside {
            let found = lowest_pairs_watched(
                problem,
                wanted,
                deflated,
                start,
                self.max_cycles,
                &mut |_, _| {},
            )?;
            return Ok((found, None));
        }
        let (pencil, symbolic) = (self.pencil, self.symbolic);
        let counted = std::sync::OnceLock::new();
        let mut point = None;
        // Inside the pool, the count is a task of its own: one worker
        // factors while the other carries the solve's parallel parts
        // (a thread outside the pool would make three on two cores, and
        // each split of the solve would wait on a descheduled half).
        let found = rayon::scope(|scope| {
            let counted = &counted;
            let mut watch = |lambdas: &[f64], estimate: f64| {
                let Some(&last) = lambdas.get(wanted - 1) else {
                    return;
                };
                if point.is_some() || estimate > EARLY_COUNT_ESTIMATE || !last.is_finite() {
                    return;
                }
                let at = last + self.margin(last);
                point = Some(at);
                scope.spawn(move |_| {
                    let _ =
                        counted.set(count_with(pencil, symbolic, at, Some(faer::Par::Seq)).ok());
                });
            };
            lowest_pairs_watched(
                problem,
                wanted,
                deflated,
                start,
                self.max_cycles,
                &mut watch,
            )
        })?;
        let early = point.map(|at| (at, counted.into_inner().flatten()));
        Ok((found, early))
    }
}

/// Restarts a grounded model's first operator may take before the shift
/// moves just below the lowest eigenvalue, for `wanted` modes. Measured:
/// the lowest 20 of the tile lattices (200, 1 000 and 10 000 tiles), the
/// optical bench, the lattice with the soft sensor and the primary's
/// second try converge within 2 restarts; more modes take more (30 × 30
/// tiles: 100 modes 5, 150 modes 8; 10 000 tiles, 53 modes: 4).
fn first_try_cycles(wanted: usize) -> usize {
    (8 + wanted / 10).min(MAX_CYCLES)
}

/// A Sturm count taken beside the solve: the point, rad²/s², and the
/// count (`None`: it failed, and the caller counts again).
type EarlyCount = Option<(f64, Option<usize>)>;

/// The largest residual estimate at which the Ritz values are trusted to
/// place the early Sturm count. The point is above the last wanted
/// eigenvalue whenever it is taken (Ritz values are upper bounds of the
/// eigenvalues of their rank); the Ritz value's error, of the order of the
/// estimate's square times the wanted modes' spread, must stay below the
/// gap to the next eigenvalue, else the count sees that one too and the
/// caller counts again at the converged value (one factorisation more).
/// At `1e-2` instead of `1e-4` the count starts three to four blocks
/// sooner: measured on the 10 000-tile lattice (its 20th and 21st modes
/// 0.23 % apart), its Krylov phase 0.92 s against 1.03 s (medians of five
/// interleaved runs), with the soft sensor 2.4 s against 3.2 s whole, the
/// same single count and the same modes on both and on the primary, the
/// 1 000-tile lattice and the optical bench.
const EARLY_COUNT_ESTIMATE: f64 = 1e-2;

/// Below this order a count costs less than the thread it would run on.
const EARLY_COUNT_MIN_DOF: usize = 6000;

/// A factor at a shift near the wanted modes, the vectors to start from
/// there, and the shift, rad²/s².
type NearShift = (ShiftedFactor, Vec<Vec<f64>>, f64);

/// The factor at a shift just below the wanted modes, and the vectors to
/// start from there, or `None` when the far shift should stay (the wanted
/// modes are not crowded, or no shift near them is positive definite).
///
/// One Krylov space at the far shift gives Ritz values `l₁ ≤ … ≤ l_w`,
/// each at least the eigenvalue of its rank. The shift tried first lies
/// 3 % of the spread `l_w − l₁` or 5 % of `l₁` below `l₁`, whichever is
/// further; an `LLᵀ` exists only for a
/// shift below the lowest eigenvalue, so a failed factorisation moves the
/// shift four times as far down, up to three times. Returns the shift too.
fn near_shift(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    far: &LanczosProblem<'_>,
    wanted: usize,
    start: &[Vec<f64>],
) -> Result<Option<NearShift>, SolveError> {
    if wanted == 0 {
        return Ok(None);
    }
    let ritz = probe(far, wanted, &[], start)?;
    let (Some(first), Some(last)) = (ritz.first(), ritz.last()) else {
        return Ok(None);
    };
    if ritz.iter().all(|p| p.residual <= RESIDUAL_TOLERANCE) || first.value <= 0.0 {
        // Everything converged already, or a mechanism sits at zero.
        return Ok(None);
    }
    let (l1, lw) = (first.value, last.value);
    // Well separated seen from the far shift (the spread is most of the
    // lowest value's distance to it): it sees the modes apart already.
    if lw - l1 > 2.0 * (l1 - far.factor.sigma) {
        return Ok(None);
    }
    let spread = (lw - l1).max(1e-3 * l1);
    let start: Vec<Vec<f64>> = ritz.iter().take(12).map(|p| p.vector.clone()).collect();
    // The probe's lowest Ritz value is a few per cent above the lowest
    // eigenvalue when the modes crowd (2.5 % on the 10 000-tile lattice),
    // and a shift anywhere within the lowest tenth converges about as
    // fast (measured from 0.1 % to 10 % below): start 5 % below it, so
    // that the first `LLᵀ` is not a failed one.
    let mut below = (0.03 * spread).max(0.05 * l1);
    for _ in 0..4 {
        let sigma = l1 - below;
        if sigma <= 0.0 {
            break;
        }
        if let Ok(f) = pencil.factor_llt(symbolic, sigma) {
            return Ok(Some((f, start, sigma)));
        }
        below *= 4.0;
    }
    Ok(None)
}

/// The far shift of a free-floating model: `−10⁻¹⁰ max Kᵢᵢ/Mᵢᵢ`, much
/// nearer zero than a grounded model's `−10⁻⁶` (else `sigma`, that one,
/// if its `LLᵀ` fails). The rigid modes at 0 keep every shift with an
/// `LLᵀ` below zero, and they are deflated exactly; a soft free structure's
/// elastic modes can lie far below `10⁻⁶ max Kᵢᵢ/Mᵢᵢ` (a free 100 × 100
/// plate of tiles: from 0.01 Hz, while that shift is at −(0.36 Hz)²), and
/// seen from there their `θ = 1/(λ − σ)` crowd as a grounded lattice's do
/// from far below: 40 block solves instead of 8. At `10⁻¹⁰` the factor's
/// smallest pivots (the rigid motions') still stand four orders above its
/// rounding.
fn floating_far_factor(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    lambda_scale: f64,
    sigma: f64,
) -> Result<ShiftedFactor, SolveError> {
    let near_zero = -1e-10 * lambda_scale.max(f64::MIN_POSITIVE);
    pencil
        .factor_llt(symbolic, near_zero)
        .or_else(|_| pencil.factor_llt(symbolic, sigma))
}

/// Above how many modes a band is sliced, for a model with these exact
/// rigid-body modes (none: grounded).
fn sliced_above(rigid: &[EigenPair]) -> usize {
    if rigid.is_empty() {
        SLICED_ABOVE
    } else {
        SLICED_ABOVE_FLOATING
    }
}

/// Where a band from 0 Hz of a grounded model starts its slices: where a
/// cold lowest-modes solve would, at a guessed shift under the lowest mode
/// (`guessed_shift`: a factor with no eigenvalue below, the rigid motions as the start), else
/// at the far shift `sigma` (rad²/s², below zero).
fn grounded_band_edge(
    model: &Model,
    sys: &SparseSystem,
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    sigma: f64,
) -> Result<BandEdge, SolveError> {
    match guessed_shift(model, sys, pencil, symbolic) {
        Guess::Near((factor, basis, _)) => Ok(((factor, 0), basis)),
        Guess::Above(..) | Guess::Nothing => Ok((factor_at(pencil, symbolic, sigma)?, Vec::new())),
    }
}

/// Where a band from 0 Hz of a floating model starts its slices: at the
/// rigid-body threshold (Hz), above the exact rigid modes (deflated from
/// every slice) and below every elastic one, which the count there proves
/// (`None` when more than the `rigid` modes lie below it: a mechanism or a
/// mode under the threshold, left to the single space).
fn floating_band_edge(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    threshold_hz: f64,
    rigid: usize,
) -> Result<Option<BandEdge>, SolveError> {
    let lo = (2.0 * std::f64::consts::PI * threshold_hz).powi(2);
    let (factor, below) = factor_at(pencil, symbolic, lo)?;
    Ok((below == rigid).then(|| ((factor, below), Vec::new())))
}

/// The `LDLᵀ` at a band's lower edge with the count below it, and the
/// vectors its first slice starts from.
type BandEdge = ((ShiftedFactor, usize), Vec<Vec<f64>>);

/// Fractions of the rigid motions' Rayleigh–Ritz value tried as shifts,
/// in turn. The lowest eigenvalue of the irregular tile lattices lies at
/// 0.88 (63 tiles), 0.89 (200), 0.92 (1 000) and 0.92 (10 000) of it, and a
/// shift up to 15 % below the lowest mode converges about as fast as one
/// just below; a failed `LLᵀ` costs a third of a successful one or less
/// (0.11 s against 0.28 s at 10 000 tiles).
const GUESS_FRACTIONS: [f64; 2] = [0.9, 0.75];

/// What the guessed shifts found.
enum Guess {
    /// A shift with no eigenvalue below it: its factor, the rigid motions
    /// to start from, and the shift.
    Near(NearShift),
    /// No guess lies below the lowest mode: the `LDLᵀ` at the first one,
    /// with the rigid motions and the shift, and how many eigenvalues lie
    /// below it (the operator of a split shift).
    Above(NearShift, usize),
    /// No rigid motion to guess from, or no factor at the guesses.
    Nothing,
}

/// A near shift found without a Krylov probe, with its factor and the
/// vectors to start from.
///
/// The lowest mode of an assembly on its mounts (an optical table on its
/// isolators, a bench of tiles on their legs) is close to a rigid motion
/// of the whole on them. The lowest Rayleigh–Ritz value `u` of the pencil
/// on the span of the six rigid motions is at least the lowest eigenvalue
/// `λ₁`; the first of `0.9 u` and `0.75 u` at which `K − σ M` is positive
/// definite lies in `[0.75 λ₁, λ₁)`, about as near as the probe would
/// place it, and the rigid motions are the start. The first guess is an
/// `LDLᵀ`: with no negative pivot it is the operator, with some it counts
/// the modes below for a split shift, so it is never factored twice. A
/// structure whose lowest mode is local (a light part on a soft flexure)
/// has `λ₁` far below `u`: both guesses fail, and the caller probes from
/// the far shift or splits.
fn guessed_shift(
    model: &Model,
    sys: &SparseSystem,
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
) -> Guess {
    guessed_shift_from(rigid_guess(model, sys), pencil, symbolic)
}

/// [`guessed_shift`] from the rigid motions and their Rayleigh–Ritz value
/// already found ([`rigid_guess`]).
fn guessed_shift_from(
    guess: RigidGuess,
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
) -> Guess {
    let Some((basis, u)) = guess else {
        return Guess::Nothing;
    };
    let first = GUESS_FRACTIONS[0] * u;
    let above = match pencil.factor_ldlt(symbolic, first) {
        Some((factor, 0)) => return Guess::Near((factor, basis, first)),
        Some((factor, below)) => Some((factor, below)),
        None => None,
    };
    for fraction in &GUESS_FRACTIONS[1..] {
        let sigma = fraction * u;
        if let Ok(factor) = pencil.factor_llt(symbolic, sigma) {
            return Guess::Near((factor, basis, sigma));
        }
    }
    match above {
        Some((factor, below)) => Guess::Above((factor, basis, first), below),
        None => Guess::Nothing,
    }
}

impl Guess {
    /// The near shift, if a guess lies below the lowest mode.
    #[cfg(test)]
    fn near(self) -> Option<NearShift> {
        match self {
            Guess::Near(near) => Some(near),
            _ => None,
        }
    }
}

/// The rigid motions of the whole model on the reduced coordinates
/// (`M`-orthonormal) and the lowest Rayleigh–Ritz value of the pencil on
/// them, rad²/s² (an upper bound of `λ₁`); `None` without rigid motions.
type RigidGuess = Option<(Vec<Vec<f64>>, f64)>;

/// The model's [`RigidGuess`].
fn rigid_guess(model: &Model, sys: &SparseSystem) -> RigidGuess {
    let basis = rigid_basis(model, sys);
    if basis.is_empty() {
        return None;
    }
    let kv: Vec<Vec<f64>> = basis
        .iter()
        .map(|v| {
            let mut y = vec![0.0; v.len()];
            sparse_matvec(&sys.stiffness, v, &mut y);
            y
        })
        .collect();
    let k = basis.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let reduced = faer::Mat::<f64>::from_fn(k, k, |i, j| {
        0.5 * (dot(&basis[i], &kv[j]) + dot(&basis[j], &kv[i]))
    });
    let evd = reduced.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let u = evd.S()[0];
    (u.is_finite() && u > 0.0).then_some((basis, u))
}

/// The most modes a split shift leaves below it, found apart first.
const SPLIT_MAX_BELOW: usize = 8;

/// When no guessed shift lies below the lowest mode, a few modes lie far
/// below the assembly's (a light part on a soft mount: a sensor, a cable
/// clamp). The `LDLᵀ` at the first guess (`at`) has counted them: `below`.
/// If there are at most [`SPLIT_MAX_BELOW`], and fewer than wanted, they
/// are found first from the far shift `far` (alone at the bottom of the
/// spectrum, they converge in a few blocks), and the indefinite factor is
/// the operator for the rest, with them deflated: from just under the
/// assembly's crowded modes instead of from far below them. Returns the
/// factor, the start vectors and the shift, and the modes below it.
fn split_shift(
    at: NearShift,
    below: usize,
    far: &LanczosProblem<'_>,
    wanted: usize,
) -> Option<(NearShift, Vec<EigenPair>)> {
    let sigma = at.2;
    if below == 0 || below > SPLIT_MAX_BELOW || below >= wanted {
        return None;
    }
    let local = lowest_pairs(far, below, &[], &[]).ok()?;
    if local.len() != below || local.iter().any(|p| p.value >= sigma) {
        return None;
    }
    Some((at, local))
}

/// A shift just below the lowest eigenvalue, rad²/s² (within 1e-7
/// relative, by bisection on Sturm counts from `1e-12 · scale` up, or
/// inside `bracket`, a shift thought below the lowest eigenvalue and a
/// value thought above it, when the counts there agree), or `None` when an
/// eigenvalue lies below `1e-12 · scale` (a mechanism).
fn just_below_lowest(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    lambda_scale: f64,
    bracket: Option<(f64, f64)>,
) -> Result<Option<f64>, SolveError> {
    let floor = 1e-12 * lambda_scale;
    if floor <= 0.0 {
        return Ok(None);
    }
    let (mut lo, mut hi) = (floor, floor);
    let mut bracketed = false;
    if let Some((below, above)) = bracket.filter(|&(b, a)| b > floor && a > b) {
        let above = above * (1.0 + 1e-9);
        if count(pencil, symbolic, below)? == 0 && count(pencil, symbolic, above)? > 0 {
            (lo, hi, bracketed) = (below, above, true);
        }
    }
    // Nothing below a bracket's lower end means nothing below the floor.
    if !bracketed && count(pencil, symbolic, floor)? > 0 {
        return Ok(None);
    }
    while !bracketed && count(pencil, symbolic, hi)? == 0 {
        lo = hi;
        hi *= 10.0;
        if hi > 10.0 * lambda_scale {
            return Ok(None);
        }
    }
    while hi > lo * (1.0 + 1e-7) {
        let mid = (lo * hi).sqrt();
        if count(pencil, symbolic, mid)? == 0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}

fn count(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    shift: f64,
) -> Result<usize, SolveError> {
    count_with(pencil, symbolic, shift, None)
}

/// As [`count`], factoring with `par` (`None`: as many threads as the
/// factor's size pays for).
fn count_with(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    shift: f64,
    par: Option<faer::Par>,
) -> Result<usize, SolveError> {
    // A shift on an eigenvalue to rounding has a zero pivot: nudge it.
    for nudge in [0.0, 1e-9, -1e-9, 1e-7] {
        let shift = shift * (1.0 + nudge);
        let counted = match par {
            Some(par) => pencil.count_below_with(symbolic, shift, par),
            None => pencil.count_below(symbolic, shift),
        };
        if let Some(c) = counted {
            return Ok(c);
        }
    }
    Err(SolveError::Eigen)
}

/// `max_i K_ii / M_ii`, rad²/s²: a Rayleigh quotient, so at most the
/// highest eigenvalue; it sets the shift's scale and the rigid threshold.
pub(crate) fn diagonal_ratio_max(sys: &SparseSystem) -> f64 {
    let diag = |a: &faer::sparse::SparseColMat<usize, f64>| -> Vec<f64> {
        let a = a.as_ref();
        let cp = a.col_ptr();
        (0..a.ncols())
            .map(|j| {
                (cp[j]..cp[j + 1])
                    .find(|&p| a.row_idx()[p] == j)
                    .map_or(0.0, |p| a.val()[p])
            })
            .collect()
    };
    let (k, m) = (diag(&sys.stiffness), diag(&sys.mass));
    k.iter()
        .zip(&m)
        .filter(|(_, m)| **m > 0.0)
        .map(|(k, m)| k / m)
        .fold(0.0, f64::max)
}

/// The six rigid motions of a floating model, `M`-orthonormalised, as
/// exact modes of eigenvalue 0 (their residual is `‖K r‖`, rounding).
fn exact_rigid_modes(model: &Model, sys: &SparseSystem) -> Vec<EigenPair> {
    let k_norm = norm_one(&sys.stiffness).max(f64::MIN_POSITIVE);
    rigid_basis(model, sys)
        .into_iter()
        .map(|v| {
            let mut kv = vec![0.0; v.len()];
            sparse_matvec(&sys.stiffness, &v, &mut kv);
            let r = kv.iter().map(|x| x * x).sum::<f64>().sqrt();
            let vn = v
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE);
            EigenPair {
                value: 0.0,
                vector: v,
                residual: r / (k_norm * vn),
            }
        })
        .collect()
}

/// The whole model's six rigid motions on the reduced coordinates,
/// `M`-orthonormalised (those that the reduction leaves without mass
/// dropped).
fn rigid_basis(model: &Model, sys: &SparseSystem) -> Vec<Vec<f64>> {
    let mut out: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for r in rigid_influence(model) {
        let mut v = sys.restrict(&r);
        for _ in 0..2 {
            for (u, mu) in &out {
                let c: f64 = mu.iter().zip(&v).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(x, y)| *x -= c * y);
            }
        }
        let mut mv = vec![0.0; v.len()];
        sparse_matvec(&sys.mass, &v, &mut mv);
        let norm = v
            .iter()
            .zip(&mv)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            .max(0.0)
            .sqrt();
        if norm > 1e-8 {
            v.iter_mut().for_each(|x| *x /= norm);
            mv.iter_mut().for_each(|x| *x /= norm);
            out.push((v, mv));
        }
    }
    out.into_iter().map(|(v, _)| v).collect()
}

/// The shifted factor is rebuilt for every solve; exposed for benchmarks
/// of the kernel alone.
pub fn kernel_factor(sys: &SparseSystem, sigma: f64) -> Result<ShiftedFactor, SolveError> {
    let pencil = Pencil::of_system(sys);
    let symbolic = pencil.analyse()?;
    pencil.factor_llt(&symbolic, sigma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;

    fn guess_and_lowest(model: &Model) -> (Option<f64>, f64) {
        let sys = assemble_sparse(model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let guess = guessed_shift(model, &sys, &pencil, &symbolic)
            .near()
            .map(|(_, _, s)| s);
        (guess, solve(model).unwrap().modes[0].eigenvalue)
    }

    #[test]
    fn the_shift_just_below_the_lowest_mode_is_the_same_from_a_bracket() {
        let model = lattice(9, 7, true);
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let scale = diagonal_ratio_max(&sys);
        let lambda1 = solve(&model).unwrap().modes[0].eigenvalue;
        let searched = just_below_lowest(&pencil, &symbolic, scale, None)
            .unwrap()
            .unwrap();
        // A shift below the spectrum and a value above its lowest point,
        // as a first try leaves them; and a bracket that is not one.
        for bracket in [
            (0.8 * lambda1, 1.02 * lambda1),
            (1.1 * lambda1, 1.2 * lambda1),
        ] {
            let s = just_below_lowest(&pencil, &symbolic, scale, Some(bracket))
                .unwrap()
                .unwrap();
            assert_eq!(count(&pencil, &symbolic, s).unwrap(), 0, "{bracket:?}");
            assert!(s >= lambda1 * (1.0 - 2e-7), "{s} {lambda1}");
            assert!((s / searched - 1.0).abs() < 2e-7, "{s} {searched}");
        }
    }

    #[test]
    fn the_guessed_shift_of_a_bench_on_legs_lies_within_a_quarter_below_the_lowest_mode() {
        for (nx, ny) in [(20, 10), (9, 7)] {
            let (guess, lambda1) = guess_and_lowest(&lattice(nx, ny, true));
            let sigma = guess.expect("a lattice on its legs gets a guessed shift");
            assert!(
                sigma < lambda1 && sigma >= 0.75 * lambda1,
                "{nx}×{ny}: σ {sigma} λ₁ {lambda1}"
            );
        }
    }

    #[test]
    fn a_guessed_shift_is_exact_for_one_tile_and_never_above_the_lowest_mode() {
        // A single tile: the rigid motions span every mode, so the guess
        // is 0.9 λ₁ exactly.
        let (guess, lambda1) = guess_and_lowest(&lattice(1, 1, true));
        let sigma = guess.unwrap();
        assert!(
            (sigma / lambda1 - 0.9).abs() < 1e-9,
            "σ {sigma} λ₁ {lambda1}"
        );
        // Soft legs and links, one stiff leg: whatever is guessed, a shift
        // with an `LLᵀ` lies below the lowest mode.
        let mut model = lattice(5, 4, true);
        for c in &mut model.connections {
            if let crate::model::StiffnessForm::Diagonal { k, .. } = &mut c.stiffness {
                k.iter_mut().for_each(|x| *x *= 1e-6);
            }
        }
        let tile = &mut model.connections[0];
        tile.stiffness = crate::model::StiffnessForm::Diagonal {
            k: vec![1e9, 1e9, 1e9],
            axes: None,
        };
        let (guess, lambda1) = guess_and_lowest(&model);
        assert!(
            guess.is_none_or(|s| s < lambda1),
            "σ {guess:?} λ₁ {lambda1}"
        );
    }

    #[test]
    fn the_early_sturm_count_matches_the_lowest_modes_and_a_band_solve() {
        if rayon::current_num_threads() < 2 {
            return;
        }
        // 1 024 tiles: above the order where the count runs beside.
        let model = lattice(32, 32, true);
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        assert!(pencil.dim() >= EARLY_COUNT_MIN_DOF);
        let symbolic = pencil.analyse().unwrap();
        let (factor, start, _) = guessed_shift(&model, &sys, &pencil, &symbolic)
            .near()
            .unwrap();
        let problem = LanczosProblem {
            k: &sys.stiffness,
            m: &sys.mass,
            factor: &factor,
            k_norm: norm_one(&sys.stiffness),
            m_norm: norm_one(&sys.mass),
        };
        let check = SturmCheck {
            pencil: &pencil,
            symbolic: &symbolic,
            lambda_max: None,
            band_count: None,
            lambda_scale: diagonal_ratio_max(&sys),
            max_cycles: MAX_CYCLES,
        };
        let wanted = 12;
        let (pairs, early) = check
            .lowest_with_early_count(&problem, wanted, &[], &start)
            .unwrap();
        let (point, counted) = early.expect("a large solve counts beside");
        let last = pairs[wanted - 1].value;
        // The point was placed from Ritz values not yet converged: above
        // the converged last value (Ritz values are upper bounds), by about
        // the square of the residual estimate at which it was taken, and
        // below the next mode (the count holds the wanted ones only).
        let settled = EARLY_COUNT_ESTIMATE.powi(2);
        assert!(
            point > last && point < last * (1.0 + settled),
            "{point} {last}"
        );
        assert_eq!(counted, Some(wanted));
        // The same modes from the band path, which counts at the band's
        // edge itself.
        let f = |l: f64| l.sqrt() / (2.0 * std::f64::consts::PI);
        let band = Selection::Band {
            fmin_hz: 0.0,
            fmax_hz: f(point),
        };
        let by_band = solve_selected(&model, band, SolverChoice::Sparse).unwrap();
        assert_eq!(by_band.modes.len(), wanted);
        for (p, m) in pairs.iter().zip(&by_band.modes) {
            assert!((f(p.value) / m.frequency_hz - 1.0).abs() < 1e-10);
        }
    }

    #[test]
    fn a_split_shift_finds_the_local_modes_under_it_apart() {
        // A 50 g sensor on a soft mount on one tile: six local modes (5 and
        // 16 Hz) under the lattice's 37 Hz.
        let model = crate::model::synthetic::with_soft_sensor(lattice(6, 5, true));
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let Guess::Above(at, below) = guessed_shift(&model, &sys, &pencil, &symbolic) else {
            panic!("the guesses lie above the sensor's modes");
        };
        let scale = diagonal_ratio_max(&sys);
        let far_factor = pencil.factor_llt(&symbolic, -1e-6 * scale).unwrap();
        let far = LanczosProblem {
            k: &sys.stiffness,
            m: &sys.mass,
            factor: &far_factor,
            k_norm: norm_one(&sys.stiffness),
            m_norm: norm_one(&sys.mass),
        };
        let ((_, _, sigma), local) =
            split_shift(at.clone(), below, &far, 20).expect("a split shift");
        // Every mode under the shift, and only those: the six local ones
        // (and on so small a lattice its lowest mode, under 0.9 u too).
        let dense = solve(&model).unwrap();
        let under = dense.modes.iter().filter(|m| m.eigenvalue < sigma).count();
        assert!(
            under >= 6 && local.len() == under,
            "{under} {}",
            local.len()
        );
        for (p, d) in local.iter().zip(&dense.modes) {
            assert!((p.value / d.eigenvalue - 1.0).abs() < 1e-10);
        }
        // Asked for no more than the modes under it, the split is not taken.
        assert!(split_shift(at, below, &far, under).is_none());
    }
}

//! Which modes to compute and how: every mode by the dense solver for a
//! small model, or the lowest N / every mode of a band by shift-invert
//! block Lanczos on the sparse pencil, with a Sturm count proving none is
//! missing (`sturm.rs`), from a shift placed just below the wanted modes
//! (`shifts.rs`).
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

use super::eigen::generalized_eigen;
use super::lanczos::{EigenPair, LanczosProblem, MAX_CYCLES};
use super::modes::{describe_modes, ModeEntry, SolverReport};
use super::shifted::{Pencil, ShiftedFactor};
use super::shifts::{
    count, exact_rigid_modes, guessed_shift, guessed_shift_from, just_below_lowest, near_shift,
    near_zero_factor, rigid_guess, split_shift, Guess, Probed, RigidGuess,
};
use super::slicing::{
    factor_at, Sliced, Slicer, ONE_SPACE_DOF, SLICED_ABOVE, SLICED_ABOVE_FLOATING,
    SLICED_ABOVE_LARGE,
};
use super::sparse_assembly::{assemble_sparse, norm_one, SparseAssemblyError, SparseSystem};
use super::sturm::{first_try_cycles, SturmCheck, EARLY_COUNT_MIN_DOF};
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
    };
    // Exact constraints can leave few coordinates of a large model (an
    // assembly welded into a few rigid parts): every mode of what is left.
    if choice == SolverChoice::Auto && sys.dof() <= DENSE_MAX_DOF {
        return reduced_dense(model, &sys, selection);
    }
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

/// Every mode of the reduced pencil by the dense solver, those selected
/// described: for a model whose exact constraints leave few coordinates.
fn reduced_dense(
    model: &Model,
    sys: &SparseSystem,
    selection: Selection,
) -> Result<ModeSet, SolveError> {
    let n = sys.dof();
    let (values, vectors) = generalized_eigen(&sys.stiffness.to_dense(), &sys.mass.to_dense())?;
    let f_max = values
        .iter()
        .map(|&l| frequency_from_eigenvalue(l))
        .fold(0.0, f64::max);
    let threshold = rigid_threshold_hz(f_max);
    let entries: Vec<ModeEntry> = values
        .iter()
        .enumerate()
        .filter(|&(j, &l)| {
            let f = frequency_from_eigenvalue(l);
            match selection {
                Selection::All => true,
                Selection::Lowest(k) => j < k,
                Selection::Band { fmin_hz, fmax_hz } => f >= fmin_hz && f <= fmax_hz,
            }
        })
        .map(|(j, &l)| {
            let y: Vec<f64> = (0..n).map(|i| vectors[(i, j)]).collect();
            ModeEntry {
                index: j + 1,
                eigenvalue: l,
                shape: sys.expand(&y),
                rigid_body: frequency_from_eigenvalue(l) < threshold,
                residual: None,
            }
        })
        .collect();
    let modes = describe_modes(model, &sys.connections, entries);
    let reason = format!(
        "{n} of {} coordinates left by the exact constraints: every mode by the dense solver",
        model.dof_count()
    );
    let mut solver = SolverReport::dense(n, &reason);
    solver.complete = modes.len() == n;
    Ok(ModeSet {
        modes,
        floor: model.floor.name().to_string(),
        solver,
    })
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
    // From 0 Hz, the slices start where a cold lowest-modes solve would.
    let zero_edge = || -> Result<Option<BandEdge>, SolveError> {
        if rigid.is_empty() {
            grounded_band_edge(model, sys, &pencil, &symbolic, sigma).map(Some)
        } else {
            floating_band_edge(&pencil, &symbolic, threshold_hz, rigid.len())
        }
    };
    let sliced = match (selection, lambda_max) {
        // A band above modes it leaves out starts at its lower edge: one
        // space would find every mode below the band too (the lattice's 9
        // modes in 49–49.47 Hz, above 241: 9.9 s and 1.1 GB in one space).
        (Selection::Band { fmin_hz, .. }, Some(lmax))
            if first_index > 0 || wanted > sliced_above(&rigid, n) =>
        {
            let edge = if fmin_hz > 0.0 {
                let lmin = (2.0 * std::f64::consts::PI * fmin_hz).powi(2);
                Some((factor_at(&pencil, &symbolic, lmin)?, Vec::new()))
            } else {
                zero_edge()?
            };
            match edge {
                Some((lower, start)) => or_one_space(slicer.band(lower, lmax, &start, wanted))?,
                None => None,
            }
        }
        // Many lowest modes as a band of as many would be: in slices. Where
        // no gap parts them (copies of one value from identical parts, more
        // than a slice holds) one space finds them, as before (a band too).
        (Selection::Lowest(_), _) if wanted > sliced_above(&rigid, n) => match zero_edge()? {
            Some((lower, start)) => {
                or_one_space(slicer.lowest(lower, wanted, lambda_scale, &start))?
            }
            None => None,
        },
        _ => None,
    };
    let slices = sliced.as_ref().map(|s| s.slices);
    // The rigid-body modes heading `pairs` (a sliced band holds them only
    // when it starts at 0 Hz).
    let mut rigid_count = rigid.len();
    let (pairs, checked_below, shift, offset) = if let Some(sliced) = sliced {
        let (checked, below) = (Some(sliced.checked_below), sliced.below_lo);
        if first_index == 0 && !rigid.is_empty() {
            let all: Vec<EigenPair> = rigid.iter().cloned().chain(sliced.pairs).collect();
            (all, checked, None, below - rigid.len())
        } else {
            rigid_count = 0;
            (sliced.pairs, checked, None, below)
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
    warm.vectors = if slices.is_some() {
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
            reason: sparse_reason(n, model.dof_count(), slices),
        },
    }))
}

/// The sparse solver's reason: the coordinates it solved on, and how many
/// of the model's the exact constraints held (a bolted floor's ball
/// joints, welds), which the total of modes leaves out too; and in how many
/// slices of the spectrum a wide band or many lowest modes were solved.
fn sparse_reason(solved: usize, model_dof: usize, slices: Option<usize>) -> String {
    let held = match model_dof.saturating_sub(solved) {
        0 => String::new(),
        h => format!(" ({model_dof} less {h} held by rigid connections)"),
    };
    let sliced = match slices {
        Some(1) => ", in one slice of the spectrum".to_string(),
        Some(s) => format!(", in {s} slices of the spectrum"),
        None => String::new(),
    };
    format!("{solved} coordinates{held}: shift-invert block Lanczos on the sparse pencil{sliced}")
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
            below_edge: 0,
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
        if short(&pairs, checked_below) && op.shift.is_none() && op.factor.sigma != self.sigma {
            // The near-zero shift against mechanisms (motions of zero
            // energy, besides a floating model's rigid ones, not deflated):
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
        let far_factor = near_zero_factor(pencil, symbolic, self.lambda_scale, self.sigma)?;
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
            Probed::Far(warm_start)
        } else {
            match above.and_then(|(at, below)| split_shift(at, below, &far, wanted)) {
                Some((near, local)) => {
                    below_shift = local;
                    Probed::Near(near)
                }
                None => near_shift(pencil, symbolic, &far, wanted, &[])?,
            }
        };
        Ok(match near {
            Probed::Near((factor, start, s)) => Operator {
                factor,
                start,
                shift: Some(s),
                below_shift,
            },
            Probed::Far(start) => Operator {
                factor: far_factor,
                start,
                shift: None,
                below_shift,
            },
        })
    }
}

/// Above how many modes from the lowest (a band from 0 Hz, or the lowest
/// `N`) a model of `n` coordinates with these exact rigid-body modes (none:
/// grounded) is solved in slices.
fn sliced_above(rigid: &[EigenPair], n: usize) -> usize {
    match (rigid.is_empty(), n >= ONE_SPACE_DOF) {
        (false, _) => SLICED_ABOVE_FLOATING,
        (true, true) => SLICED_ABOVE_LARGE,
        (true, false) => SLICED_ABOVE,
    }
}

/// The slices' result, or `None` (one space instead) where they could not
/// cut or complete a slice.
fn or_one_space(sliced: Result<Sliced, SolveError>) -> Result<Option<Sliced>, SolveError> {
    match sliced {
        Ok(sliced) => Ok(Some(sliced)),
        Err(SolveError::Unconverged { .. }) => Ok(None),
        Err(e) => Err(e),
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

/// The shifted factor is rebuilt for every solve; exposed for benchmarks
/// of the kernel alone.
pub fn kernel_factor(sys: &SparseSystem, sigma: f64) -> Result<ShiftedFactor, SolveError> {
    let pencil = Pencil::of_system(sys);
    let symbolic = pencil.analyse()?;
    pencil.factor_llt(&symbolic, sigma)
}

//! Where the shift of a shift-invert solve goes, and the Sturm counts
//! that place it.
//!
//! The lowest modes converge fastest from a shift just below them: a cold
//! solve of a grounded model tries one below the Rayleigh–Ritz value of the
//! whole model's rigid motions (`guessed_shift`), else probes one Krylov
//! space from far below and places the shift from its Ritz values
//! (`near_shift`); a warm re-solve keeps the last shift. A floating
//! model's shift stays below its rigid modes at 0, but near them
//! (`near_zero_factor`), and those modes are exact (`exact_rigid_modes`).

use std::sync::Arc;

use faer::sparse::linalg::cholesky::SymbolicCholesky;

use super::lanczos::{lowest_pairs, probe, EigenPair, LanczosProblem, RESIDUAL_TOLERANCE};
use super::modes::rigid_influence;
use super::shifted::{Pencil, ShiftedFactor};
use super::sparse_assembly::{norm_one, sparse_matvec, SparseSystem};
use super::SolveError;
use crate::model::Model;

/// A factor at a shift near the wanted modes, the vectors to start from
/// there, and the shift, rad²/s².
pub(super) type NearShift = (ShiftedFactor, Vec<Vec<f64>>, f64);

/// Where a probe from the far shift leaves a cold solve.
pub(super) enum Probed {
    /// A shift just below the wanted modes: its factor, the vectors to
    /// start from there, and the shift.
    Near(NearShift),
    /// The far shift stays (the wanted modes are not crowded, a mechanism
    /// sits at zero, or no shift near them is positive definite), and the
    /// probe's Ritz vectors are the start: a second space from random
    /// vectors would build the probe's columns again (on a plate held at
    /// its edges, seven block solves of twelve).
    Far(Vec<Vec<f64>>),
}

/// The factor at a shift just below the wanted modes, and the vectors to
/// start from there, or the far shift with the probe's vectors
/// ([`Probed`]).
///
/// One Krylov space at the far shift gives Ritz values `l₁ ≤ … ≤ l_w`,
/// each at least the eigenvalue of its rank. The shift tried first lies
/// 3 % of the spread `l_w − l₁` or 5 % of `l₁` below `l₁`, whichever is
/// further; an `LLᵀ` exists only for a
/// shift below the lowest eigenvalue, so a failed factorisation moves the
/// shift four times as far down, up to three times. Returns the shift too.
pub(super) fn near_shift(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    far: &LanczosProblem<'_>,
    wanted: usize,
    start: &[Vec<f64>],
) -> Result<Probed, SolveError> {
    if wanted == 0 {
        return Ok(Probed::Far(Vec::new()));
    }
    let ritz = probe(far, wanted, &[], start)?;
    let (Some(first), Some(last)) = (ritz.first(), ritz.last()) else {
        return Ok(Probed::Far(Vec::new()));
    };
    let stay = || Ok(Probed::Far(ritz.iter().map(|p| p.vector.clone()).collect()));
    if ritz.iter().all(|p| p.residual <= RESIDUAL_TOLERANCE) || first.value <= 0.0 {
        // Everything converged already, or a mechanism sits at zero.
        return stay();
    }
    let (l1, lw) = (first.value, last.value);
    // Well separated seen from the far shift (the spread is most of the
    // lowest value's distance to it): it sees the modes apart already.
    if lw - l1 > 2.0 * (l1 - far.factor.sigma) {
        return stay();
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
            return Ok(Probed::Near((f, start, sigma)));
        }
        below *= 4.0;
    }
    stay()
}

/// The far shift of a solve that has no near one: `−10⁻¹⁰ max
/// Kᵢᵢ/Mᵢᵢ`, much nearer zero than `sigma` (`−10⁻⁶` of it; that one if its
/// `LLᵀ` fails). A soft structure's lowest modes can lie far below `10⁻⁶
/// max Kᵢᵢ/Mᵢᵢ`, and seen from there their `θ = 1/(λ − σ)` crowd as a
/// lattice's do from far below:
/// - a free 100 × 100 plate of tiles has its lowest elastic mode at
///   0.01 Hz, while that shift is at −(0.36 Hz)²: 40 block solves instead
///   of 8 (the rigid modes at 0 keep every shift with an `LLᵀ` below zero,
///   and they are deflated exactly);
/// - a 100 × 100 plate held at its edge bodies has its lowest 20 within
///   0.05–0.55 Hz, that shift at −(0.5 Hz)²: 19 block solves instead of 14.
///
/// At `10⁻¹⁰` the factor's smallest pivots (rigid motions, or a grounded
/// model's mechanisms) still stand four orders above its rounding; a solve
/// that comes short from here is tried again from `sigma`.
pub(super) fn near_zero_factor(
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

/// Fractions of the rigid motions' Rayleigh–Ritz value tried as shifts,
/// in turn. The lowest eigenvalue of the irregular tile lattices lies at
/// 0.88 (63 tiles), 0.89 (200), 0.92 (1 000) and 0.92 (10 000) of it, and a
/// shift up to 15 % below the lowest mode converges about as fast as one
/// just below; a failed `LLᵀ` costs a third of a successful one or less
/// (0.11 s against 0.28 s at 10 000 tiles).
pub(super) const GUESS_FRACTIONS: [f64; 2] = [0.9, 0.75];

/// What the guessed shifts found.
pub(super) enum Guess {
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
pub(super) fn guessed_shift(
    model: &Model,
    sys: &SparseSystem,
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
) -> Guess {
    guessed_shift_from(rigid_guess(model, sys), pencil, symbolic)
}

/// [`guessed_shift`] from the rigid motions and their Rayleigh–Ritz value
/// already found ([`rigid_guess`]).
pub(super) fn guessed_shift_from(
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
    pub(super) fn near(self) -> Option<NearShift> {
        match self {
            Guess::Near(near) => Some(near),
            _ => None,
        }
    }
}

/// The rigid motions of the whole model on the reduced coordinates
/// (`M`-orthonormal) and the lowest Rayleigh–Ritz value of the pencil on
/// them, rad²/s² (an upper bound of `λ₁`); `None` without rigid motions.
pub(super) type RigidGuess = Option<(Vec<Vec<f64>>, f64)>;

/// The model's [`RigidGuess`].
pub(super) fn rigid_guess(model: &Model, sys: &SparseSystem) -> RigidGuess {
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
pub(super) const SPLIT_MAX_BELOW: usize = 8;

/// When no guessed shift lies below the lowest mode, a few modes lie far
/// below the assembly's (a light part on a soft mount: a sensor, a cable
/// clamp). The `LDLᵀ` at the first guess (`at`) has counted them: `below`.
/// If there are at most [`SPLIT_MAX_BELOW`], and fewer than wanted, they
/// are found first from the far shift `far` (alone at the bottom of the
/// spectrum, they converge in a few blocks), and the indefinite factor is
/// the operator for the rest, with them deflated: from just under the
/// assembly's crowded modes instead of from far below them. Returns the
/// factor, the start vectors and the shift, and the modes below it.
pub(super) fn split_shift(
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
pub(super) fn just_below_lowest(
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

pub(super) fn count(
    pencil: &Pencil,
    symbolic: &Arc<SymbolicCholesky<usize>>,
    shift: f64,
) -> Result<usize, SolveError> {
    count_with(pencil, symbolic, shift, None)
}

/// As [`count`], factoring with `par` (`None`: as many threads as the
/// factor's size pays for).
pub(super) fn count_with(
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

/// The six rigid motions of a floating model, `M`-orthonormalised, as
/// exact modes of eigenvalue 0 (their residual is `‖K r‖`, rounding).
pub(super) fn exact_rigid_modes(model: &Model, sys: &SparseSystem) -> Vec<EigenPair> {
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
pub(super) fn rigid_basis(model: &Model, sys: &SparseSystem) -> Vec<Vec<f64>> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;
    use crate::solve::partial::diagonal_ratio_max;
    use crate::solve::solve;
    use crate::solve::sparse_assembly::assemble_sparse;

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
    fn a_probe_that_keeps_the_far_shift_hands_on_its_ritz_vectors() {
        // A plate of tiles held at its edges only: its lowest modes are
        // the plate's drum modes, far below the rigid motions' guess and
        // well apart seen from the far shift, so the far shift stays.
        let (nx, ny) = (12, 10);
        let mut model = lattice(nx, ny, true);
        let inner = |name: &str| {
            let Some(rest) = name.strip_prefix("leg") else {
                return false;
            };
            let mut it = rest.split('_').map(|v| v.parse::<usize>().unwrap());
            let (ix, iy) = (it.next().unwrap(), it.next().unwrap());
            ix > 0 && iy > 0 && ix + 1 < nx && iy + 1 < ny
        };
        model.connections.retain(|c| !inner(&c.name));
        let sys = assemble_sparse(&model).unwrap();
        let pencil = Pencil::of_system(&sys);
        let symbolic = pencil.analyse().unwrap();
        let scale = diagonal_ratio_max(&sys);
        let far_factor = pencil.factor_llt(&symbolic, -1e-6 * scale).unwrap();
        let far = LanczosProblem::of_system(&sys, &far_factor);
        let Probed::Far(start) = near_shift(&pencil, &symbolic, &far, 20, &[]).unwrap() else {
            panic!("the drum modes are apart seen from the far shift");
        };
        // The probe's vectors are nearly the lowest modes already: their
        // Rayleigh quotients lie within 1e-6 of the eigenvalues, and a
        // solve from them finds the dense solve's lowest 20.
        let dense = solve(&model).unwrap();
        assert_eq!(start.len(), 20);
        for (v, d) in start.iter().zip(&dense.modes) {
            let (mut kv, mut mv) = (vec![0.0; v.len()], vec![0.0; v.len()]);
            sparse_matvec(&sys.stiffness, v, &mut kv);
            sparse_matvec(&sys.mass, v, &mut mv);
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
            let rayleigh = dot(v, &kv) / dot(v, &mv);
            assert!(
                (rayleigh / d.eigenvalue - 1.0).abs() < 1e-6,
                "{rayleigh} {}",
                d.eigenvalue
            );
        }
        let pairs = lowest_pairs(&far, 20, &[], &start).unwrap();
        assert_eq!(pairs.len(), 20);
        for (p, d) in pairs.iter().zip(&dense.modes) {
            assert!(
                (p.value / d.eigenvalue - 1.0).abs() < 1e-9,
                "{} {}",
                p.value,
                d.eigenvalue
            );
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
        let far = LanczosProblem::of_system(&sys, &far_factor);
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

//! The Sturm check around a Krylov solve: as many eigenvalues below the
//! last mode found as were found, by the inertia of `K − σ M` there, with
//! the count taken on the other core while a large solve finishes.

use std::sync::Arc;

use faer::sparse::linalg::cholesky::SymbolicCholesky;

use super::lanczos::{lowest_pairs, lowest_pairs_watched, EigenPair, LanczosProblem, MAX_CYCLES};
use super::shifted::{factor_shares_threads, Pencil};
use super::shifts::{count, count_with};
use super::SolveError;

/// The Sturm check around a Krylov solve: finds the lowest `wanted`
/// modes (the rigid ones given), then makes sure that as many
/// eigenvalues lie below the last as were found, looking for the missing
/// ones (deflating the found) up to six times.
pub(super) struct SturmCheck<'a> {
    pub(super) pencil: &'a Pencil,
    pub(super) symbolic: &'a Arc<SymbolicCholesky<usize>>,
    /// The band's upper edge, rad²/s², if a band was asked.
    pub(super) lambda_max: Option<f64>,
    /// The Sturm count at the band's upper edge, when already taken.
    pub(super) band_count: Option<usize>,
    /// `max_i K_ii / M_ii`, rad²/s².
    pub(super) lambda_scale: f64,
    /// Full Krylov spaces the solve may build before it gives up.
    pub(super) max_cycles: usize,
    /// Eigenvalues below the operator's shift that the set leaves out (a
    /// slice's lower edge above the modes of the slices before): every
    /// count is taken less these.
    pub(super) below_edge: usize,
}

impl SturmCheck<'_> {
    /// The pairs found (ascending) and the point below which the Sturm
    /// count agreed with them, rad²/s² (`None`: it never did).
    pub(super) fn find(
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
        if let Some((point, Some(counted))) = early {
            let below = pairs.iter().filter(|p| p.value < point).count();
            if Some(below) == counted.checked_sub(self.below_edge) && below >= wanted {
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
                _ => self.count_above_edge(point)?,
            };
            let found = pairs.iter().filter(|p| p.value < point).count();
            if expected <= found {
                checked_below = Some(point);
                break;
            }
            // A few missing are found (a symmetric structure's partner of
            // the last pair); more than were wanted, counted below them.
            if self.lambda_max.is_none() && expected - found > wanted {
                if let Some(below) = self.below_repeated(&pairs, wanted)? {
                    checked_below = Some(below);
                    break;
                }
            }
            // At most `wanted` are missing from the lowest `wanted`, however
            // many the count found beside them (a value repeated hundreds
            // of times, above the last found).
            let missing = (expected - found).min(wanted);
            let deflate: Vec<Vec<f64>> = pairs.iter().map(|p| p.vector.clone()).collect();
            let more = lowest_pairs(problem, missing, &deflate, &[])?;
            if more.is_empty() {
                break;
            }
            pairs.extend(more);
        }
        pairs.sort_by(|a, b| a.value.total_cmp(&b.value));
        Ok((pairs, checked_below))
    }

    /// The point just below the last wanted eigenvalue's repeated value,
    /// rad²/s², when every eigenvalue below it was found (`pairs`
    /// ascending), else `None`.
    ///
    /// Identical parts that nothing couples (stands bolted to a rigid
    /// floor, each with the same mirror) repeat one eigenvalue as many
    /// times as there are parts, and a Krylov space finds no more copies
    /// of it than it has start vectors. The count above the last wanted
    /// pair then holds every copy: finding them all (200 stands: 17 s,
    /// 1 000 stands: more than 5 minutes) would prove no more than that
    /// the pairs found are among the lowest, up to ties. That is proved by
    /// a count just below the copies (within twice [`SturmCheck::margin`]
    /// of the last) that matches the pairs found below it.
    fn below_repeated(
        &self,
        pairs: &[EigenPair],
        wanted: usize,
    ) -> Result<Option<f64>, SolveError> {
        let Some(last) = pairs.get(wanted.wrapping_sub(1)).map(|p| p.value) else {
            return Ok(None);
        };
        let tie = last - 2.0 * self.margin(last);
        let Some(lowest_copy) = pairs.iter().map(|p| p.value).find(|&v| v >= tie) else {
            return Ok(None);
        };
        let point = lowest_copy - self.margin(lowest_copy);
        let found = pairs.iter().filter(|p| p.value < point).count();
        let expected = self.count_above_edge(point)?;
        Ok((expected <= found).then_some(point))
    }

    /// The eigenvalues below `point` (rad²/s²) and above the edge
    /// ([`SturmCheck::below_edge`] less than the whole count).
    fn count_above_edge(&self, point: f64) -> Result<usize, SolveError> {
        count(self.pencil, self.symbolic, point)?
            .checked_sub(self.below_edge)
            .ok_or(SolveError::Eigen)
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
    pub(super) fn lowest_with_early_count(
        &self,
        problem: &LanczosProblem<'_>,
        wanted: usize,
        deflated: &[Vec<f64>],
        start: &[Vec<f64>],
    ) -> Result<(Vec<EigenPair>, EarlyCount), SolveError> {
        // A factorisation heavy enough to share its kernels (a solid block
        // of bodies) would take one core for longer than the solve has
        // left: after the solve it runs on all of them.
        let beside = self.lambda_max.is_none()
            && wanted > 0
            && self.pencil.dim() >= EARLY_COUNT_MIN_DOF
            && rayon::current_num_threads() > 1
            && !factor_shares_threads(self.symbolic);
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
pub(super) fn first_try_cycles(wanted: usize) -> usize {
    (8 + wanted / 10).min(MAX_CYCLES)
}

/// A Sturm count taken beside the solve: the point, rad²/s², and the
/// count (`None`: it failed, and the caller counts again).
pub(super) type EarlyCount = Option<(f64, Option<usize>)>;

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
pub(super) const EARLY_COUNT_ESTIMATE: f64 = 1e-2;

/// Below this order a count costs less than the thread it would run on.
pub(super) const EARLY_COUNT_MIN_DOF: usize = 6000;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;
    use crate::solve::partial::{diagonal_ratio_max, solve_selected, Selection, SolverChoice};
    use crate::solve::shifts::guessed_shift;
    use crate::solve::sparse_assembly::assemble_sparse;

    /// `copies` identical tiles on their legs and nothing between them:
    /// each of a tile's eigenvalues `copies` times or more; with the tile.
    fn identical_tiles(copies: usize) -> (crate::model::Model, crate::model::Model) {
        let tile = lattice(1, 1, false);
        let mut model = tile.clone();
        model.bodies.clear();
        model.connections.clear();
        for c in 0..copies {
            let shift = nalgebra::Vector3::new(0.0, c as f64, 0.0);
            let mut body = tile.bodies[0].clone();
            body.name = format!("tile{c}");
            body.com += shift;
            body.surfaces.iter_mut().for_each(|s| s.center += shift);
            model.bodies.push(body);
            for leg in &tile.connections {
                let mut leg = leg.clone();
                leg.name = format!("{}_{c}", leg.name);
                leg.body_a = Some(c);
                leg.point += shift;
                model.connections.push(leg);
            }
        }
        (model, tile)
    }

    /// The lowest `wanted` of `copies` identical tiles, each a copy of one
    /// tile's lowest eigenvalue: that eigenvalue and the checked point, rad²/s².
    fn lowest_copies(copies: usize, wanted: usize) -> (f64, f64) {
        let (model, tile) = identical_tiles(copies);
        let lowest = crate::solve::modes::solve(&tile).unwrap().modes[0].eigenvalue;
        let set = solve_selected(&model, Selection::Lowest(wanted), SolverChoice::Sparse).unwrap();
        assert_eq!(set.modes.len(), wanted);
        for m in &set.modes {
            assert!((m.eigenvalue / lowest - 1.0).abs() < 1e-10, "{m:?}");
        }
        (lowest, set.solver.sturm_checked_below.expect("certified"))
    }

    #[test]
    fn a_value_repeated_by_identical_parts_is_certified_below_its_copies() {
        // The lowest twelve of forty identical tiles are copies of one
        // tile's lowest, and the count just below them proves it without
        // every copy being found.
        let (lowest, below) = lowest_copies(40, 12);
        assert!(
            below < lowest && below > lowest * (1.0 - 1e-6),
            "{below} {lowest}"
        );
    }

    #[test]
    fn more_lowest_copies_of_one_value_than_one_space_is_asked_are_certified_below_them() {
        // 200 lowest of 240 identical tiles: all copies of one value, more
        // than one space is asked for, and no gap to cut a slice at.
        let (lowest, below) = lowest_copies(240, 200);
        assert!(below < lowest * (1.0 + 1e-6), "{below} {lowest}");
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
        let problem = LanczosProblem::of_system(&sys, &factor);
        let check = SturmCheck {
            pencil: &pencil,
            symbolic: &symbolic,
            lambda_max: None,
            band_count: None,
            lambda_scale: diagonal_ratio_max(&sys),
            max_cycles: MAX_CYCLES,
            below_edge: 0,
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
}

//! How one triangular solve of a supernodal factor is shared by two
//! threads: disjoint subtrees of the supernodal elimination tree for each,
//! the supernodes nearest the root (every subtree's ancestors) after them.
//!
//! The substitutions of a narrow block are bound by reading the factor
//! (tens of MB on the large lattices), not by arithmetic: solving two
//! halves of the block side by side reads the whole factor twice. Here
//! each thread reads its own part of it once. A supernode's update in the
//! forward sweep reaches only its ancestors' rows, so the two sides write
//! disjoint rows but for the top's; in the backward sweep they read the
//! top's finished rows and write only their own.

use std::ops::Range;

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

/// The supernodes of each side (ranges of consecutive supernodes, each a
/// whole subtree) and the rest, `top`, ascending.
#[derive(Debug, Clone)]
pub struct TreeSplit {
    /// Subtrees of each side, as ranges of supernode indices.
    pub sides: [Vec<Range<usize>>; 2],
    /// The supernodes of neither side (ancestors of both), ascending.
    pub top: Vec<usize>,
}

/// The top may hold at most this share of the factor's values: beyond it
/// the sequential part eats what the split gains.
const TOP_SHARE_MAX: f64 = 0.3;

/// The same for a top that is itself shared by two threads (each of its
/// supernodes gathers its updates in two halves).
const TOP_SHARE_MAX_SHARED: f64 = 0.6;

/// The top's work as a share of its time on one thread, when it is
/// shared: the lattice's top gathered on two threads took about 1.5 times
/// less (weights from 0.5 to 1 gave splits within 10 % of one another).
const TOP_WEIGHT_SHARED: f64 = 0.7;

/// How the top's work is done once both sides are finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopPace {
    /// On one thread: the substitutions' top.
    OneThread,
    /// On two: the factorisation's top.
    TwoThreads,
}

/// Subtrees looked at before settling for the best split seen.
const EXPANSIONS_MAX: usize = 256;

/// A split is kept when its slower side plus the top read less than this
/// share of the factor (a margin for the copies of the block and the
/// hand-offs; chosen, not tuned: the 10 000-tile lattice's lies at 0.58).
const WORTH_BELOW: f64 = 0.8;

impl TreeSplit {
    /// The split that least delays the slower side plus the top, counted
    /// in factor values read; `None` when the supernodes are not in a
    /// postorder (a subtree is then not a range) or no split leaves the
    /// top small enough.
    pub fn of(sn: &SymbolicSupernodalCholesky<usize>) -> Option<TreeSplit> {
        let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
        let values: Vec<f64> = (0..sn.n_supernodes())
            .map(|s| {
                let size = end[s] - begin[s];
                (size * (size + sn.supernode(s).pattern().len())) as f64
            })
            .collect();
        TreeSplit::by(sn, &values, TopPace::OneThread)
    }

    /// As [`TreeSplit::of`], with the work counted as `work[s]` for each
    /// supernode `s` (a factorisation's arithmetic instead of the values a
    /// substitution reads), and the top's done at `pace`.
    pub fn by(
        sn: &SymbolicSupernodalCholesky<usize>,
        work: &[f64],
        pace: TopPace,
    ) -> Option<TreeSplit> {
        let (top_share_max, top_weight) = match pace {
            TopPace::OneThread => (TOP_SHARE_MAX, 1.0),
            TopPace::TwoThreads => (TOP_SHARE_MAX_SHARED, TOP_WEIGHT_SHARED),
        };
        let ns = sn.n_supernodes();
        let of_col = supernode_of_column(sn);
        let parent: Vec<Option<usize>> = (0..ns)
            .map(|s| sn.supernode(s).pattern().first().map(|&r| of_col[r]))
            .collect();
        let mut subtree = work.to_vec();
        let mut first = (0..ns).collect::<Vec<_>>();
        let mut count = vec![1usize; ns];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); ns];
        for s in 0..ns {
            if let Some(p) = parent[s] {
                if p <= s {
                    return None;
                }
                subtree[p] += subtree[s];
                first[p] = first[p].min(first[s]);
                count[p] += count[s];
                children[p].push(s);
            }
        }
        if (0..ns).any(|s| count[s] != s + 1 - first[s]) {
            return None;
        }
        let total: f64 = work.iter().sum();
        let mut frontier: Vec<usize> = (0..ns).filter(|&s| parent[s].is_none()).collect();
        let mut top = Vec::new();
        let mut top_work = 0.0;
        let mut best: Option<(f64, TreeSplit)> = None;
        for _ in 0..EXPANSIONS_MAX {
            if top_work > top_share_max * total || frontier.is_empty() {
                break;
            }
            let (sides, slower) = balanced(&frontier, &subtree);
            let cost = slower + top_weight * top_work;
            if best.as_ref().is_none_or(|(c, _)| cost < *c)
                && !sides[0].is_empty()
                && !sides[1].is_empty()
            {
                let ranges = sides.map(|side| side.iter().map(|&s| first[s]..s + 1).collect());
                let mut top_sorted = top.clone();
                top_sorted.sort_unstable();
                best = Some((
                    cost,
                    TreeSplit {
                        sides: ranges,
                        top: top_sorted,
                    },
                ));
            }
            // Open the heaviest subtree: its root joins the top.
            let (at, _) = frontier
                .iter()
                .enumerate()
                .max_by(|a, b| subtree[*a.1].total_cmp(&subtree[*b.1]))?;
            let root = frontier.swap_remove(at);
            top.push(root);
            top_work += work[root];
            frontier.extend_from_slice(&children[root]);
        }
        best.filter(|(cost, _)| *cost < WORTH_BELOW * total)
            .map(|(_, split)| split)
    }

    /// The columns (coordinates in the factor's order) of a side's
    /// supernodes, one range per subtree.
    pub fn columns<'a>(
        sn: &'a SymbolicSupernodalCholesky<usize>,
        side: &'a [Range<usize>],
    ) -> impl Iterator<Item = Range<usize>> + 'a {
        side.iter()
            .map(|r| sn.supernode_begin()[r.start]..sn.supernode_end()[r.end - 1])
    }
}

/// The supernode each column (coordinate in the factor's order) lies in.
pub fn supernode_of_column(sn: &SymbolicSupernodalCholesky<usize>) -> Vec<usize> {
    let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
    let mut of_col = vec![0usize; end.last().copied().unwrap_or(0)];
    for s in 0..sn.n_supernodes() {
        of_col[begin[s]..end[s]].fill(s);
    }
    of_col
}

/// Subtrees dealt to two sides, heaviest first to the lighter side
/// (longest processing time first); returns the sides and the heavier
/// side's work.
fn balanced(frontier: &[usize], subtree: &[f64]) -> ([Vec<usize>; 2], f64) {
    let mut order = frontier.to_vec();
    order.sort_by(|a, b| subtree[*b].total_cmp(&subtree[*a]));
    let mut sides: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    let mut load = [0.0f64; 2];
    for s in order {
        let i = usize::from(load[1] < load[0]);
        sides[i].push(s);
        load[i] += subtree[s];
    }
    (sides, load[0].max(load[1]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;
    use crate::solve::shifted::Pencil;
    use crate::solve::sparse_assembly::assemble_sparse;
    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;

    /// Where each supernode went: side 0, side 1, or the top (2).
    fn owners(sn: &SymbolicSupernodalCholesky<usize>, split: &TreeSplit) -> Vec<usize> {
        let mut owner = vec![usize::MAX; sn.n_supernodes()];
        let placed = split
            .sides
            .iter()
            .enumerate()
            .flat_map(|(i, side)| {
                side.iter()
                    .flat_map(move |r| r.clone().map(move |s| (s, i)))
            })
            .chain(split.top.iter().map(|&s| (s, 2)));
        for (s, i) in placed {
            assert_eq!(owner[s], usize::MAX, "supernode {s} placed twice");
            owner[s] = i;
        }
        owner
    }

    #[test]
    fn the_sides_write_only_their_own_rows_and_the_tops() {
        for (nx, ny) in [(7, 6), (30, 20)] {
            let sys = assemble_sparse(&lattice(nx, ny, true)).unwrap();
            let symbolic = Pencil::of_system(&sys).analyse().unwrap();
            let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
                panic!("the pencil's factor is supernodal");
            };
            let split = TreeSplit::of(sn).expect("a lattice's tree splits in two");
            let owner = owners(sn, &split);
            assert!(owner.iter().all(|&o| o <= 2), "every supernode is placed");
            let of_row = |r: usize| sn.supernode_end().partition_point(|&e| e <= r);
            for s in 0..sn.n_supernodes() {
                for &r in sn.supernode(s).pattern() {
                    // The forward sweep's updates and the backward sweep's
                    // reads of supernode `s` reach these rows.
                    let o = owner[of_row(r)];
                    assert!(
                        o == owner[s] || o == 2,
                        "{nx}x{ny}: supernode {s} (side {}) reaches row {r} of side {o}",
                        owner[s]
                    );
                }
            }
            let values = |side: &[Range<usize>]| -> usize {
                TreeSplit::columns(sn, side).map(|c| c.len()).sum()
            };
            let (a, b) = (values(&split.sides[0]), values(&split.sides[1]));
            assert!(
                a > 0 && b > 0,
                "{nx}x{ny}: both sides hold columns ({a}, {b})"
            );
        }
    }
}

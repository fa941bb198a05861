//! The exact constraints of rigid connections that close loops (a frame of
//! welded members, a ring of ball joints, two welds between one pair of
//! bodies), eliminated sparsely with pivoting.
//!
//! The master–slave substitution of `sparse_assembly.rs` ties a slave
//! body's coordinates to the raw coordinates of the other side. Where the
//! rigid connections close a loop, the last one's slave coordinates are
//! already among those the other side is tied to, and the substitution
//! turns circular. Here each rigid connection is written instead in the
//! coordinates still free after the connections before it,
//! `C y = 0`, and eliminated by Gauss–Jordan with complete pivoting on that
//! small dense block: each pivot is a free coordinate that becomes a tie
//! on the others, substituted at once into the ties already made, so
//! that every tie always reads free coordinates only and none is
//! circular. The rows left without a pivot are the loop's redundant
//! equations (already implied by the others), and are dropped.

use std::collections::BTreeMap;

use nalgebra::DMatrix;

use super::assembly::ActiveConnection;
use crate::model::RigidKind;

/// One exact tie: a tied coordinate as `Σ c · q_j` over model coordinates
/// (free ones only, once every tie is resolved).
pub(super) type Tie = Vec<(usize, f64)>;

/// A pivot below this share of the largest entry of a connection's
/// equations marks the rest as redundant: a closed loop's last equations
/// come out at rounding (10⁻¹⁶ of the lever arms), an independent one at
/// the order of the entries.
const REDUNDANT_BELOW: f64 = 1e-9;

/// The smallest share of the largest entry at which a coordinate of the
/// connection's own bodies is taken as the pivot.
const OWN_PIVOT_SHARE: f64 = 0.1;

/// The ties of every rigid connection of `connections`, for `full_dof`
/// model coordinates: `Some(tie)` for an eliminated coordinate (reading
/// free coordinates only), `None` for a free one.
pub(super) fn closed_loop_ties(
    connections: &[ActiveConnection],
    full_dof: usize,
) -> Vec<Option<Tie>> {
    let mut ties: Vec<Option<Tie>> = vec![None; full_dof];
    // For each free coordinate, the ties that read it.
    let mut readers: Vec<Vec<usize>> = vec![Vec::new(); full_dof];
    for conn in connections {
        let Some(kind) = conn.stiffness.rigid else {
            continue;
        };
        let count = if kind == RigidKind::All { 6 } else { 3 };
        let rows = equations(conn, count, &ties);
        let own = |q: usize| conn.sides.iter().any(|side| q / 6 == side.body);
        for (pivot, tie) in eliminate(rows, own) {
            let mut list = std::mem::take(&mut readers[pivot]);
            list.sort_unstable();
            list.dedup();
            for reader in list {
                let Some(old) = ties[reader].take() else {
                    continue;
                };
                let mut terms = Vec::with_capacity(old.len() + tie.len());
                for (j, c) in old {
                    if j == pivot {
                        terms.extend(tie.iter().map(|&(k, v)| (k, c * v)));
                    } else {
                        terms.push((j, c));
                    }
                }
                let merged = merge(terms);
                for &(k, _) in &merged {
                    readers[k].push(reader);
                }
                ties[reader] = Some(merged);
            }
            for &(k, _) in &tie {
                readers[k].push(pivot);
            }
            ties[pivot] = Some(tie);
        }
    }
    ties
}

/// The connection's `count` equations `Σ sign · G q = 0` on the
/// coordinates free so far (each tied coordinate replaced by its tie).
fn equations(conn: &ActiveConnection, count: usize, ties: &[Option<Tie>]) -> Vec<Tie> {
    (0..count)
        .map(|r| {
            let mut terms = Vec::new();
            for (body, sign, g) in conn.maps() {
                for c in 0..6 {
                    let coefficient = sign * g[(r, c)];
                    if coefficient == 0.0 {
                        continue;
                    }
                    let q = 6 * body + c;
                    match &ties[q] {
                        None => terms.push((q, coefficient)),
                        Some(tie) => terms.extend(tie.iter().map(|&(j, v)| (j, coefficient * v))),
                    }
                }
            }
            merge(terms)
        })
        .collect()
}

/// Gauss–Jordan with complete pivoting on equations over free
/// coordinates: each independent equation's pivot coordinate with its tie
/// on the coordinates that are not pivots. A coordinate of the
/// connection's `own` bodies is preferred where its entry is at least
/// [`OWN_PIVOT_SHARE`] of the largest: a tie on a body far up a chain
/// would be substituted into every tie that reads it.
fn eliminate(rows: Vec<Tie>, own: impl Fn(usize) -> bool) -> Vec<(usize, Tie)> {
    let columns: Vec<usize> = {
        let mut all: Vec<usize> = rows.iter().flat_map(|r| r.iter().map(|e| e.0)).collect();
        all.sort_unstable();
        all.dedup();
        all
    };
    let place: BTreeMap<usize, usize> = columns.iter().enumerate().map(|(i, &c)| (c, i)).collect();
    let mut a = DMatrix::<f64>::zeros(rows.len(), columns.len());
    for (i, row) in rows.iter().enumerate() {
        for &(j, v) in row {
            a[(i, place[&j])] += v;
        }
    }
    let scale = a.amax();
    let mut row_done = vec![false; a.nrows()];
    let mut col_pivot = vec![false; a.ncols()];
    let mut pivots: Vec<(usize, usize)> = Vec::new();
    loop {
        let mut best: Option<(usize, usize, f64)> = None;
        let mut best_own: Option<(usize, usize, f64)> = None;
        for i in (0..a.nrows()).filter(|&i| !row_done[i]) {
            for j in (0..a.ncols()).filter(|&j| !col_pivot[j]) {
                let v = a[(i, j)].abs();
                if best.is_none_or(|b| v > b.2) {
                    best = Some((i, j, v));
                }
                if own(columns[j]) && best_own.is_none_or(|b| v > b.2) {
                    best_own = Some((i, j, v));
                }
            }
        }
        let Some(largest) = best.filter(|b| b.2 > REDUNDANT_BELOW * scale) else {
            break;
        };
        let (i, j, _) = best_own
            .filter(|b| b.2 >= OWN_PIVOT_SHARE * largest.2)
            .unwrap_or(largest);
        let inv = a[(i, j)].recip();
        for k in 0..a.ncols() {
            a[(i, k)] *= inv;
        }
        for r in (0..a.nrows()).filter(|&r| r != i) {
            let f = a[(r, j)];
            if f != 0.0 {
                for k in 0..a.ncols() {
                    a[(r, k)] -= f * a[(i, k)];
                }
                a[(r, j)] = 0.0;
            }
        }
        row_done[i] = true;
        col_pivot[j] = true;
        pivots.push((i, j));
    }
    pivots
        .into_iter()
        .map(|(i, j)| {
            let tie: Tie = (0..a.ncols())
                .filter(|&k| !col_pivot[k] && a[(i, k)] != 0.0)
                .map(|k| (columns[k], -a[(i, k)]))
                .collect();
            (columns[j], tie)
        })
        .collect()
}

/// Terms summed by coordinate, ascending, zeros dropped.
pub(super) fn merge(mut terms: Vec<(usize, f64)>) -> Tie {
    terms.sort_by_key(|e| e.0);
    let mut merged: Tie = Vec::with_capacity(terms.len());
    for (j, v) in terms {
        match merged.last_mut() {
            Some(last) if last.0 == j => last.1 += v,
            _ => merged.push((j, v)),
        }
    }
    merged.retain(|&(_, v)| v != 0.0);
    merged
}

//! Sparse assembly of `K` and `M` with the exact constraints eliminated
//! by substitution (master–slave), never by a dense null space.
//!
//! A rigid connection ties the first `count` coordinates of one side (its
//! translations for a ball joint, all six for a weld) to the motion of the
//! other side: with `d = Σ sign·G q = 0` and `G[rows, 0..count]`
//! invertible, those coordinates are a linear combination of the others.
//! Substituting every such tie gives `q = T y`, `T` sparse with at most a
//! few entries per row, and `K_r = Tᵀ K T`, `M_r = Tᵀ M T` keep the
//! body-pair block pattern. Rigid connections that close a loop (two
//! welds between the same bodies, a welded frame) leave no slave side to
//! tie; those are eliminated with pivoting instead (`closed_ties.rs`).

use faer::sparse::SparseColMat;
use nalgebra::{DMatrix, Matrix6};
use rayon::prelude::*;

use super::assembly::{active_connections, body_mass, ActiveConnection, PARALLEL_CONNECTIONS};
use super::closed_ties::{closed_loop_ties, merge, Tie};
use super::symmetric_build::BodyBlocks;
use crate::model::{Model, RigidKind};

/// Why the sparse path cannot take a model.
#[derive(Debug, Clone, PartialEq)]
pub enum SparseAssemblyError {
    /// A connection's stiffness could not be formed (the error names it).
    Stiffness(super::SolveError),
}

/// The master–slave substitution met rigid connections that close a loop.
#[derive(Debug)]
struct Circular;

/// `K_r` and `M_r` on the coordinates left after elimination, and the map
/// back to the six coordinates per body.
#[derive(Debug, Clone)]
pub struct SparseSystem {
    /// Coordinates of the model, `6 × bodies`.
    pub full_dof: usize,
    /// Stiffness on the reduced coordinates (full symmetric storage, N/m,
    /// N·m/rad and mixed).
    pub stiffness: SparseColMat<usize, f64>,
    /// Mass on the reduced coordinates (kg, kg·m², kg·m).
    pub mass: SparseColMat<usize, f64>,
    /// Row `i` of `T`: coordinate `i` of the model as `Σ c · y_j`.
    pub expansion: Vec<Vec<(usize, f64)>>,
    /// For each reduced coordinate, the model coordinate it is.
    pub reduced_to_full: Vec<usize>,
    /// The connections that act under the floor condition.
    pub connections: Vec<ActiveConnection>,
    /// Whether no acting connection touches the ground (the model floats:
    /// its six rigid motions are exact zero-frequency modes).
    pub floating: bool,
}

impl SparseSystem {
    /// Reduced coordinate count.
    pub fn dof(&self) -> usize {
        self.reduced_to_full.len()
    }

    /// Model coordinates `q = T y` from reduced coordinates `y`.
    pub fn expand(&self, y: &[f64]) -> Vec<f64> {
        self.expansion
            .iter()
            .map(|row| row.iter().map(|&(j, c)| c * y[j]).sum())
            .collect()
    }

    /// Reduced coordinates of a model motion that satisfies the
    /// constraints (the free coordinates are read off directly).
    pub fn restrict(&self, q: &[f64]) -> Vec<f64> {
        self.reduced_to_full.iter().map(|&i| q[i]).collect()
    }
}

/// Connections whose stiffness blocks are multiplied before they are
/// summed (about 1 MB of products).
const PRODUCTS_AT_ONCE: usize = 2048;

/// Assembles the reduced sparse system of a model under its floor.
pub fn assemble_sparse(model: &Model) -> Result<SparseSystem, SparseAssemblyError> {
    let full_dof = model.dof_count();
    let connections = active_connections(model).map_err(SparseAssemblyError::Stiffness)?;
    let floating = connections.iter().all(|c| c.sides.len() == 2);
    // Rigid connections that close a loop turn the master–slave
    // substitution circular: those take the pivoted elimination.
    let (ties, expansion) = master_slave(&connections, full_dof).unwrap_or_else(|Circular| {
        let ties = closed_loop_ties(&connections, full_dof);
        let expansion = expansion_of(&ties);
        (ties, expansion)
    });
    let reduced_to_full: Vec<usize> = (0..full_dof).filter(|&i| ties[i].is_none()).collect();
    let n = reduced_to_full.len();

    // The blocks `Gₐᵀ K G_b` of each connection are multiplied on every
    // core for a large model, then summed in connection order on one
    // thread, so the sums are the same bit for bit either way.
    let blocks_of = |conn: &ActiveConnection| {
        let mut out = Vec::with_capacity(3);
        for (ba, sa, ga) in conn.maps() {
            let left = ga.transpose() * conn.stiffness.k * sa;
            for (bb, sb, gb) in conn.maps() {
                // `BodyBlocks` keeps the pairs a ≤ b (the other is its transpose).
                if ba <= bb {
                    out.push((ba, bb, left * gb * sb));
                }
            }
        }
        out
    };
    // A slice of connections at a time, so that the products' memory is
    // reused instead of written fresh (a large model's would be tens of
    // MB, and a first touch of memory is slow here).
    let mut k_blocks = BodyBlocks::default();
    let mut products: Vec<(usize, usize, Matrix6<f64>)> = Vec::new();
    for slice in connections.chunks(PRODUCTS_AT_ONCE) {
        products.clear();
        if connections.len() >= PARALLEL_CONNECTIONS {
            products.par_extend(slice.par_iter().flat_map_iter(blocks_of));
        } else {
            products.extend(slice.iter().flat_map(blocks_of));
        }
        for (a, b, block) in &products {
            k_blocks.add(*a, *b, block);
        }
    }
    drop(products);
    let mut m_blocks = BodyBlocks::default();
    for (b, body) in model.bodies.iter().enumerate() {
        m_blocks.add(b, b, &body_mass(body.mass_kg, &body.inertia));
    }
    let stiffness = k_blocks.reduce(n, &expansion);
    let mass = m_blocks.reduce(n, &expansion);
    Ok(SparseSystem {
        full_dof,
        stiffness,
        mass,
        expansion,
        reduced_to_full,
        connections,
        floating,
    })
}

/// The ties of the rigid connections by master–slave substitution, and
/// every model coordinate in terms of the free ones; `Circular` where
/// they close a loop.
#[allow(clippy::type_complexity)]
fn master_slave(
    connections: &[ActiveConnection],
    full_dof: usize,
) -> Result<(Vec<Option<Tie>>, Vec<Vec<(usize, f64)>>), Circular> {
    let mut ties: Vec<Option<Tie>> = vec![None; full_dof];
    for conn in connections {
        let Some(kind) = conn.stiffness.rigid else {
            continue;
        };
        let count = if kind == RigidKind::All { 6 } else { 3 };
        add_tie(&mut ties, conn, count)?;
    }
    let expansion = resolve(&ties)?;
    Ok((ties, expansion))
}

/// Every model coordinate in terms of the free ones, from ties that read
/// free coordinates only.
fn expansion_of(ties: &[Option<Tie>]) -> Vec<Vec<(usize, f64)>> {
    let reduced_index = reduced_indices(ties);
    ties.iter()
        .enumerate()
        .map(|(i, tie)| match tie {
            None => vec![(reduced_index[i], 1.0)],
            Some(tie) => tie.iter().map(|&(j, c)| (reduced_index[j], c)).collect(),
        })
        .collect()
}

/// Each free coordinate's place among the reduced ones (`usize::MAX` for
/// a tied one).
fn reduced_indices(ties: &[Option<Tie>]) -> Vec<usize> {
    let mut next = 0;
    ties.iter()
        .map(|tie| match tie {
            None => {
                next += 1;
                next - 1
            }
            Some(_) => usize::MAX,
        })
        .collect()
}

/// Records the ties of one rigid connection on the first side whose tied
/// coordinates are all still free.
fn add_tie(
    ties: &mut [Option<Tie>],
    conn: &ActiveConnection,
    count: usize,
) -> Result<(), Circular> {
    let slave_side = conn
        .sides
        .iter()
        .enumerate()
        .rev()
        .find(|(_, side)| (0..count).all(|k| ties[6 * side.body + k].is_none()))
        .map(|(s, _)| s)
        .ok_or(Circular)?;
    let side = &conn.sides[slave_side];
    let (slave, s_sign, gs) = (side.body, side.sign, side.map());
    // P x_s = −(rest of the slave side + the other side) / sign_s.
    let p = DMatrix::from_fn(count, count, |i, j| gs[(i, j)]);
    let p_inv = p.try_inverse().ok_or(Circular)?;
    // rhs[r] = Σ coefficient · q_j of −(...) before P⁻¹.
    let mut rhs: Vec<Tie> = vec![Vec::new(); count];
    for (r, row) in rhs.iter_mut().enumerate() {
        for c in count..6 {
            row.push((6 * slave + c, -gs[(r, c)]));
        }
        for (s, (body, sign, g)) in conn.maps().enumerate() {
            if s == slave_side {
                continue;
            }
            for c in 0..6 {
                row.push((6 * body + c, -g[(r, c)] * sign / s_sign));
            }
        }
    }
    for k in 0..count {
        let mut tie = Vec::new();
        for (r, row) in rhs.iter().enumerate() {
            let f = p_inv[(k, r)];
            if f != 0.0 {
                tie.extend(row.iter().map(|&(j, c)| (j, f * c)));
            }
        }
        tie.retain(|&(_, c)| c != 0.0);
        ties[6 * slave + k] = Some(tie);
    }
    Ok(())
}

/// Every model coordinate in terms of the free ones (substitution, depth
/// first; a cycle means ties that close a loop). The depth is kept on a
/// list of our own, not the call stack: a chain of welds listed from its
/// free end is as deep as it is long, and a solver thread's stack is 2 MiB.
fn resolve(ties: &[Option<Tie>]) -> Result<Vec<Vec<(usize, f64)>>, Circular> {
    let n = ties.len();
    let reduced_index = reduced_indices(ties);
    // 0 = not visited, 1 = on the path, 2 = done.
    let mut state = vec![0u8; n];
    let mut out: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    let mut path: Vec<usize> = Vec::new();
    for root in 0..n {
        if state[root] == 2 {
            continue;
        }
        path.push(root);
        while let Some(&i) = path.last() {
            let Some(tie) = &ties[i] else {
                out[i] = vec![(reduced_index[i], 1.0)];
                state[i] = 2;
                path.pop();
                continue;
            };
            state[i] = 1;
            let mut waiting = None;
            for &(j, _) in tie {
                match state[j] {
                    2 => {}
                    1 => return Err(Circular),
                    _ => {
                        waiting = Some(j);
                        break;
                    }
                }
            }
            if let Some(j) = waiting {
                path.push(j);
                continue;
            }
            let mut acc: Vec<(usize, f64)> = Vec::new();
            for &(j, c) in tie {
                acc.extend(out[j].iter().map(|&(r, v)| (r, c * v)));
            }
            out[i] = merge(acc);
            state[i] = 2;
            path.pop();
        }
    }
    Ok(out)
}

/// `y = A x` for a sparse matrix in full storage.
pub fn sparse_matvec(a: &SparseColMat<usize, f64>, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    let a = a.as_ref();
    let col_ptr = a.col_ptr();
    let row_idx = a.row_idx();
    let val = a.val();
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        for p in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[p]] += val[p] * xj;
        }
    }
}

/// The most columns a [`sparse_times`] task multiplies in one pass over `A`.
const COLUMNS_AT_ONCE: usize = 4;

/// `A X` for a sparse matrix in full storage and a few dense columns
/// (mode shapes, a Krylov block), on every core from 2¹⁸ entries of `X`.
/// Each pass over `A` serves up to four columns, so a block of twenty
/// reads `A` five times instead of twenty; every entry of the result is
/// summed in the order [`sparse_matvec`] sums it, so the two agree bit
/// for bit.
pub fn sparse_times(a: &SparseColMat<usize, f64>, x: &faer::Mat<f64>) -> faer::Mat<f64> {
    let (n, cols) = (a.nrows(), x.ncols());
    let mut y = faer::Mat::<f64>::zeros(n, cols);
    if cols == 0 {
        return y;
    }
    // Groups of equal width (six columns: two of three, not four and two).
    let width = cols.div_ceil(cols.div_ceil(COLUMNS_AT_ONCE));
    let mut outs: Vec<&mut [f64]> = y
        .as_mut()
        .col_iter_mut()
        .map(|c| match c.try_as_col_major_mut() {
            Some(c) => c.as_slice_mut(),
            None => unreachable!("a fresh matrix is column-major"),
        })
        .collect();
    let mut groups: Vec<(usize, Vec<&mut [f64]>)> = Vec::new();
    let mut first = 0;
    while !outs.is_empty() {
        let rest = outs.split_off(outs.len().min(width));
        let group = std::mem::replace(&mut outs, rest);
        let next = first + group.len();
        groups.push((first, group));
        first = next;
    }
    let one = |(first, out): (usize, Vec<&mut [f64]>)| {
        let xs: Vec<&[f64]> = (first..first + out.len())
            .map(|c| x.col_as_slice(c))
            .collect();
        match out.len() {
            4 => times::<4>(a, &xs, out),
            3 => times::<3>(a, &xs, out),
            2 => times::<2>(a, &xs, out),
            _ => times::<1>(a, &xs, out),
        }
    };
    if n * cols >= 1 << 18 && groups.len() > 1 {
        groups.into_par_iter().for_each(one);
    } else {
        groups.into_iter().for_each(one);
    }
    y
}

/// `W` columns of `A X` in one pass over `A` (`y` zero on entry). A
/// column's term is added only where its entry of `X` is nonzero, as in
/// [`sparse_matvec`].
fn times<const W: usize>(a: &SparseColMat<usize, f64>, x: &[&[f64]], y: Vec<&mut [f64]>) {
    let (Ok(x), Ok(y)) = (<[&[f64]; W]>::try_from(x), <[&mut [f64]; W]>::try_from(y)) else {
        unreachable!("a group holds W columns");
    };
    let a = a.as_ref();
    let (col_ptr, row_idx, val) = (a.col_ptr(), a.row_idx(), a.val());
    for j in 0..a.ncols() {
        let xj: [f64; W] = std::array::from_fn(|c| x[c][j]);
        let range = col_ptr[j]..col_ptr[j + 1];
        for (&i, &v) in row_idx[range.clone()].iter().zip(&val[range]) {
            for c in 0..W {
                if xj[c] != 0.0 {
                    y[c][i] += v * xj[c];
                }
            }
        }
    }
}

/// `‖A‖₁` (largest column sum of magnitudes; bounds the 2-norm of a
/// symmetric matrix).
pub fn norm_one(a: &SparseColMat<usize, f64>) -> f64 {
    let a = a.as_ref();
    let col_ptr = a.col_ptr();
    let val = a.val();
    (0..a.ncols())
        .map(|j| {
            val[col_ptr[j]..col_ptr[j + 1]]
                .iter()
                .map(|v| v.abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::synthetic::lattice;

    #[test]
    fn a_long_chain_of_welds_resolves_on_a_small_stack() {
        // 20 000 plates welded into one body, each weld listed with the
        // next plate first: every plate's tie reads the next one's, so
        // the substitution is 20 000 deep from the first plate.
        use crate::model::{RigidKind, StiffnessForm};
        let mut model = crate::model::synthetic::plate_row(20_000);
        for c in model.connections.iter_mut().filter(|c| c.body_b.is_some()) {
            std::mem::swap(&mut c.body_a, &mut c.body_b);
            c.stiffness = StiffnessForm::Rigid(RigidKind::All);
        }
        let sys = std::thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(move || assemble_sparse(&model).map(|s| (s.dof(), s.expansion)))
            .unwrap()
            .join()
            .expect("no stack overflow")
            .unwrap();
        let (dof, expansion) = sys;
        assert_eq!(dof, 6);
        // The first plate moves with the last (the one left free) as one
        // rigid body: its translation along y reads the last plate's y and
        // its rotation about z times the 10 km between them.
        let y_first = &expansion[1];
        assert!(y_first
            .iter()
            .any(|&(j, c)| j == 1 && (c - 1.0).abs() < 1e-12));
        let lever = 0.5 * 19_999.0;
        assert!(
            y_first
                .iter()
                .any(|&(j, c)| j == 5 && (c.abs() - lever).abs() < 1e-6 * lever),
            "{y_first:?}"
        );
    }

    #[test]
    fn a_block_product_equals_the_products_column_by_column_bit_for_bit() {
        // Widths that split into groups of one to four, with zero entries
        // (skipped by both) and on one thread and several (a 60 × 60
        // lattice's block of six is above the sharing threshold).
        for (nx, ny) in [(3, 2), (60, 60)] {
            let sys = assemble_sparse(&lattice(nx, ny, true)).unwrap();
            let n = sys.stiffness.ncols();
            for cols in [1, 2, 3, 5, 6, 9, 20] {
                let x = faer::Mat::<f64>::from_fn(n, cols, |i, j| match (i + 3 * j) % 7 {
                    0 => 0.0,
                    k => (k as f64 - 3.5) * (1.0 + i as f64).sqrt(),
                });
                for a in [&sys.stiffness, &sys.mass] {
                    let y = sparse_times(a, &x);
                    for j in 0..cols {
                        let mut one = vec![0.0; n];
                        sparse_matvec(a, x.col_as_slice(j), &mut one);
                        assert!(
                            one.iter()
                                .zip(y.col_as_slice(j))
                                .all(|(p, q)| p.to_bits() == q.to_bits()),
                            "{nx} × {ny}, {cols} columns, column {j}"
                        );
                    }
                }
            }
        }
    }
}

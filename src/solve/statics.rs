//! The static solution under gravity: `K q = F` on the free coordinates,
//! with `F` = `m g` at each centre of mass. The force a connection carries
//! is the one body `a` exerts on body `b` through it (spec §1): `K d` for a
//! spring, and for an exact constraint its multiplier `f` from
//! `Cᵀ f = F − K q` (least squares, so redundant constraints share
//! load by the minimum-norm rule).

use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::{Mat, Side};
use nalgebra::Vector3;

use super::assembly::assemble;
use super::partial::{diagonal_ratio_max, DENSE_MAX_DOF};
use super::reduce::{null_space, project};
use super::shifted::{Pencil, ShiftedFactor};
use super::sparse_assembly::{assemble_sparse, sparse_matvec, SparseAssemblyError};
use super::SolveError;
use crate::model::Model;

/// What one connection carries under gravity.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionLoad {
    /// Index into `model.connections`.
    pub connection: usize,
    /// Force body `a` exerts on body `b`, N, global axes.
    pub force_n: Vector3<f64>,
    /// Moment about the connection point that `a` exerts on `b`, N·m.
    pub moment_n_m: Vector3<f64>,
}

/// The deflection of every body and the load of every connection.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticSolution {
    /// Per body `[ux, uy, uz (m), rx, ry, rz (rad)]`.
    pub deflection: Vec<[f64; 6]>,
    /// Per active connection (removed ones are absent).
    pub loads: Vec<ConnectionLoad>,
}

impl StaticSolution {
    /// The load of a connection by model index.
    pub fn load_of(&self, connection: usize) -> Option<&ConnectionLoad> {
        self.loads.iter().find(|l| l.connection == connection)
    }
}

/// Solves `K q = F` under gravity. A model with a free body or a
/// mechanism gets [`SolveError::Mechanism`], never garbage. A large model
/// without exact constraints is solved on the sparse `K` (its factor costs
/// what a mode solve's does, not the dense `n³`).
pub fn static_solution(model: &Model) -> Result<StaticSolution, SolveError> {
    if model.dof_count() > DENSE_MAX_DOF {
        if let Some(s) = sparse_static_solution(model)? {
            return Ok(s);
        }
    }
    dense_static_solution(model)
}

/// [`static_solution`] on the dense `K` for any model, exact constraints
/// included (their loads from the least-squares multipliers).
pub fn dense_static_solution(model: &Model) -> Result<StaticSolution, SolveError> {
    let asm = assemble(model)?;
    let n = model.dof_count();
    let t = null_space(&asm.constraints, n).ok_or(SolveError::Eigen)?;
    let mut f = Mat::<f64>::zeros(n, 1);
    for (i, b) in model.bodies.iter().enumerate() {
        for k in 0..3 {
            f[(6 * i + k, 0)] = b.mass_kg * model.gravity[k];
        }
    }
    let q = if t.ncols() == 0 {
        Mat::<f64>::zeros(n, 1)
    } else {
        let kr = project(&asm.stiffness, &t);
        let fr = t.transpose() * &f;
        let llt = kr.llt(Side::Lower).map_err(|_| mechanism(model, &kr))?;
        let l = llt.L();
        let diag: Vec<f64> = (0..l.nrows()).map(|i| l[(i, i)] * l[(i, i)]).collect();
        let (lo, hi) = diag.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
        if lo < 1e-13 * hi {
            return Err(mechanism(model, &kr));
        }
        let y = llt.solve(&fr);
        &t * &y
    };
    let qv: Vec<f64> = (0..n).map(|i| q[(i, 0)]).collect();
    // Residual generalised force taken by the constraints: Cᵀ λ = F − K q.
    let residual = &f - &asm.stiffness * &q;
    let multipliers = constraint_multipliers(&asm.constraints, &residual);
    let mut loads = Vec::new();
    for (ci, c) in asm.connections.iter().enumerate() {
        let d = c.relative_motion(&qv);
        let kd = c.stiffness.k * d;
        let mut force = Vector3::new(kd[0], kd[1], kd[2]);
        let mut moment = Vector3::new(kd[3], kd[4], kd[5]);
        for &(block, first, count) in &asm.constraint_blocks {
            if block == ci {
                for r in 0..count {
                    if r < 3 {
                        force[r] += multipliers[first + r];
                    } else {
                        moment[r - 3] += multipliers[first + r];
                    }
                }
            }
        }
        loads.push(ConnectionLoad {
            connection: c.index,
            force_n: force,
            moment_n_m: moment,
        });
    }
    let deflection = (0..model.bodies.len())
        .map(|i| {
            let mut d = [0.0; 6];
            d.copy_from_slice(&qv[6 * i..6 * i + 6]);
            d
        })
        .collect();
    Ok(StaticSolution { deflection, loads })
}

/// The static solution on the sparse `K`, or `None` when the model has
/// exact constraints (their loads are the multipliers of the dense path).
pub fn sparse_static_solution(model: &Model) -> Result<Option<StaticSolution>, SolveError> {
    let sys = match assemble_sparse(model) {
        Ok(s) => s,
        Err(SparseAssemblyError::Stiffness(e)) => return Err(e),
    };
    if sys.dof() != sys.full_dof {
        return Ok(None);
    }
    if sys.floating {
        return Err(mechanism(model, &Mat::zeros(0, 0)));
    }
    let pencil = Pencil::of_system(&sys);
    let symbolic = pencil.analyse()?;
    // A motion with (next to) no stiffness is an eigenvalue below a tiny
    // shift, where no LLᵀ exists: the dense path's pivot test, sparsely.
    let tiny = 1e-13 * diagonal_ratio_max(&sys);
    let Ok(factor) = pencil.factor_llt(&symbolic, tiny) else {
        return Err(mechanism(model, &Mat::zeros(0, 0)));
    };
    let n = sys.full_dof;
    let mut weight = vec![0.0; n];
    for (i, b) in model.bodies.iter().enumerate() {
        for k in 0..3 {
            weight[6 * i + k] = b.mass_kg * model.gravity[k];
        }
    }
    let qv = refined_solve(&factor, &sys.stiffness, &weight)?;
    let loads = sys
        .connections
        .iter()
        .map(|c| {
            let kd = c.stiffness.k * c.relative_motion(&qv);
            ConnectionLoad {
                connection: c.index,
                force_n: Vector3::new(kd[0], kd[1], kd[2]),
                moment_n_m: Vector3::new(kd[3], kd[4], kd[5]),
            }
        })
        .collect();
    let deflection = qv
        .chunks_exact(6)
        .map(|d| {
            let mut out = [0.0; 6];
            out.copy_from_slice(d);
            out
        })
        .collect();
    Ok(Some(StaticSolution { deflection, loads }))
}

/// `K q = f` from the factor of `K − σ M` at the mechanism test's tiny
/// shift, by iterative refinement on `K` itself: each step removes all
/// but `σ / λ₁` of the error (below 1e-10 for any model that passed the
/// test with room), so the answer is `K⁻¹ f` to rounding without a second
/// factorisation of `K` alone.
fn refined_solve(
    factor: &ShiftedFactor,
    k: &SparseColMat<usize, f64>,
    f: &[f64],
) -> Result<Vec<f64>, SolveError> {
    let n = f.len();
    let solve = |rhs: &[f64]| -> Result<Vec<f64>, SolveError> {
        let mut x = Mat::<f64>::from_fn(n, 1, |i, _| rhs[i]);
        factor.solve_in_place(x.as_mut())?;
        Ok((0..n).map(|i| x[(i, 0)]).collect())
    };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut q = solve(f)?;
    let mut kq = vec![0.0; n];
    for _ in 0..4 {
        sparse_matvec(k, &q, &mut kq);
        let r: Vec<f64> = f.iter().zip(&kq).map(|(f, kq)| f - kq).collect();
        let dq = solve(&r)?;
        q.iter_mut().zip(&dq).for_each(|(q, d)| *q += d);
        if norm(&dq) <= 1e-12 * norm(&q) {
            break;
        }
    }
    Ok(q)
}

/// Minimum-norm `λ` with `Cᵀ λ = r`.
fn constraint_multipliers(c: &Mat<f64>, r: &Mat<f64>) -> Vec<f64> {
    let m = c.nrows();
    if m == 0 {
        return Vec::new();
    }
    let Ok(svd) = c.transpose().to_owned().thin_svd() else {
        return vec![0.0; m];
    };
    // Cᵀ = U S Vᵀ ⇒ λ = V S⁺ Uᵀ r.
    let s = svd.S().column_vector();
    let smax = (0..s.nrows()).map(|i| s[i]).fold(0.0_f64, f64::max);
    let utr = svd.U().transpose() * r;
    let mut scaled = Mat::<f64>::zeros(s.nrows(), 1);
    for i in 0..s.nrows() {
        if s[i] > 1e-10 * smax {
            scaled[(i, 0)] = utr[(i, 0)] / s[i];
        }
    }
    let lambda = svd.V() * &scaled;
    (0..m).map(|i| lambda[(i, 0)]).collect()
}

fn mechanism(model: &Model, _kr: &Mat<f64>) -> SolveError {
    let n = model.bodies.len();
    let mut held = vec![false; n];
    // Bodies reachable from the ground through active connections.
    let mut changed = true;
    while changed {
        changed = false;
        for c in &model.connections {
            if crate::solve::assembly::stiffness_under_floor(c, &model.floor)
                .ok()
                .flatten()
                .is_none()
            {
                continue;
            }
            let a = c.body_a.is_none_or(|i| held[i]);
            let b = c.body_b.is_none_or(|i| held[i]);
            for (side, other_held) in [(c.body_a, b), (c.body_b, a)] {
                if let Some(i) = side {
                    if other_held && !held[i] {
                        held[i] = true;
                        changed = true;
                    }
                }
            }
        }
    }
    let free: Vec<&str> = (0..n)
        .filter(|&i| !held[i])
        .map(|i| model.bodies[i].name.as_str())
        .collect();
    let what = if free.is_empty() {
        "the connections leave a motion with no stiffness (a mechanism): check that each body is held in all six directions".to_string()
    } else {
        // A free-floating assembly of thousands of bodies is one line,
        // not thousands of names.
        const NAMED: usize = 6;
        let mut names = free
            .iter()
            .take(NAMED)
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ");
        if free.len() > NAMED {
            names += &format!(" and {} more bodies", free.len() - NAMED);
        }
        format!(
            "nothing connects {names} to the ground (floor `{}`)",
            model.floor.name()
        )
    };
    SolveError::Mechanism { what }
}

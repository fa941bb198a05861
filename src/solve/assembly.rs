//! Global mass and stiffness matrices (spec §1, "Kinematics").
//!
//! Body `i` owns coordinates `6i..6i+6` = `[ux, uy, uz, rx, ry, rz]`: the
//! translation of its centre of mass (m) and a small rotation vector about
//! the global axes (rad). A point `p` of the body moves by `u + r × (p − c)`,
//! so the relative motion of a connection at `p` is `d = B q` with, per side,
//! `Δu = u − [s]× r` (s = p − c) and `Δr = r`; side `b` enters with a minus.
//! `K = Σ Bᵀ K_c B`, `M = diag(m, m, m, J)` per body, and exact constraints
//! give rows of `C q = 0`.

use faer::Mat;
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};
use rayon::prelude::*;

use super::SolveError;
use crate::model::{Connection, EffectiveStiffness, Floor, Model, RigidKind, StiffnessForm};

/// The 6×6 map from one body's coordinates to the relative motion at a
/// point: `[I, −[s]×; 0, I]` with `s = point − com`.
pub fn point_map(point: &Vector3<f64>, com: &Vector3<f64>) -> Matrix6<f64> {
    let s = point - com;
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-s.cross_matrix()));
    g
}

/// One connection as the solver sees it after the floor condition.
#[derive(Debug, Clone)]
pub struct ActiveConnection {
    /// Index into `model.connections`.
    pub index: usize,
    /// The stiffness in global axes at the point (after the floor rule).
    pub stiffness: EffectiveStiffness,
    /// The bodies it acts on (one for a connection to the ground).
    pub sides: Vec<Side>,
}

/// One body a connection acts on. The lever arm is kept, not its 6×6 map
/// (40 bytes instead of 300: a model of 50 000 connections holds them
/// through the whole solve, and its memory is written fresh).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// The body's index.
    pub body: usize,
    /// +1 for the connection's body `a`, −1 for `b`.
    pub sign: f64,
    /// The connection's point less the body's centre of mass, m.
    pub arm: Vector3<f64>,
}

impl Side {
    /// The side of `body` (centre of mass `com`, m) for a connection at
    /// `point` (m).
    pub fn new(body: usize, sign: f64, point: &Vector3<f64>, com: &Vector3<f64>) -> Side {
        Side {
            body,
            sign,
            arm: point - com,
        }
    }

    /// [`point_map`] of the side: `[I, −[s]×; 0, I]`, s the arm.
    pub fn map(&self) -> Matrix6<f64> {
        let mut g = Matrix6::identity();
        g.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.lever());
        g
    }

    /// The map's upper right block `−[s]×` (m): the translation at the
    /// point per radian of the body's rotation.
    fn lever(&self) -> Matrix3<f64> {
        -self.arm.cross_matrix()
    }
}

impl ActiveConnection {
    /// Each side's body, sign and 6×6 map ([`Side::map`]).
    pub fn maps(&self) -> impl Iterator<Item = (usize, f64, Matrix6<f64>)> + '_ {
        self.sides.iter().map(|s| (s.body, s.sign, s.map()))
    }

    /// Relative motion `d = [Δu; Δr]` of this connection for coordinates `q`.
    pub fn relative_motion(&self, q: &[f64]) -> SMatrix<f64, 6, 1> {
        // Every map is `[I, −[s]×; 0, I]`: only its upper right block
        // multiplies (9 products a side instead of 36; the mode
        // descriptions call this for every connection and mode).
        let (mut du, mut dr) = (Vector3::zeros(), Vector3::zeros());
        for side in &self.sides {
            let qb = &q[6 * side.body..6 * side.body + 6];
            let (u, r) = (
                Vector3::new(qb[0], qb[1], qb[2]),
                Vector3::new(qb[3], qb[4], qb[5]),
            );
            du += (u + side.lever() * r) * side.sign;
            dr += r * side.sign;
        }
        SMatrix::<f64, 6, 1>::new(du.x, du.y, du.z, dr.x, dr.y, dr.z)
    }
}

/// The stiffness of a connection under a floor condition, `None` when the
/// floor condition removes it (`free` removes every ground connection).
pub fn stiffness_under_floor(
    c: &Connection,
    floor: &Floor,
) -> Result<Option<EffectiveStiffness>, String> {
    match floor {
        Floor::Free if c.is_grounded() => Ok(None),
        Floor::Bolted if c.is_isolator() => Ok(Some(
            StiffnessForm::Rigid(RigidKind::Translation).effective()?,
        )),
        Floor::Compliant(f) if c.is_grounded() => {
            let chain = StiffnessForm::Series {
                members: vec![c.stiffness.clone(), f.clone()],
                axes: None,
            };
            chain.effective().map(Some)
        }
        _ => c.stiffness.effective().map(Some),
    }
}

/// The connections that act under the model's floor condition; a form
/// that has no stiffness (a singular series, …) is a
/// [`SolveError::Stiffness`] naming its connection.
pub fn active_connections(model: &Model) -> Result<Vec<ActiveConnection>, SolveError> {
    let one = |(index, c): (usize, &Connection)| -> Result<Option<ActiveConnection>, SolveError> {
        let stiffness =
            stiffness_under_floor(c, &model.floor).map_err(|message| SolveError::Stiffness {
                connection: c.name.clone(),
                message,
            })?;
        Ok(stiffness.map(|stiffness| {
            let mut sides = Vec::with_capacity(2);
            for (body, sign) in [(c.body_a, 1.0), (c.body_b, -1.0)] {
                if let Some(i) = body {
                    sides.push(Side::new(i, sign, &c.point, &model.bodies[i].com));
                }
            }
            ActiveConnection {
                index,
                stiffness,
                sides,
            }
        }))
    };
    // Each connection on its own: a large model's share out over the
    // cores; the first failing connection in model order is reported.
    let each: Vec<Result<Option<ActiveConnection>, SolveError>> =
        if model.connections.len() >= PARALLEL_CONNECTIONS {
            model.connections.par_iter().enumerate().map(one).collect()
        } else {
            model.connections.iter().enumerate().map(one).collect()
        };
    let mut out = Vec::with_capacity(each.len());
    for c in each {
        out.extend(c?);
    }
    Ok(out)
}

/// Connections from which a model's are formed (and its stiffness blocks
/// multiplied, `sparse_assembly.rs`) on every core.
pub const PARALLEL_CONNECTIONS: usize = 2000;

/// The assembled system.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// Global mass matrix, 6n×6n (kg, kg·m²).
    pub mass: Mat<f64>,
    /// Global stiffness matrix of the springs, 6n×6n.
    pub stiffness: Mat<f64>,
    /// Constraint rows `C q = 0` of the exact connections (m×6n).
    pub constraints: Mat<f64>,
    /// For each constraint row block: (active connection index, first row,
    /// row count).
    pub constraint_blocks: Vec<(usize, usize, usize)>,
    /// The connections that act.
    pub connections: Vec<ActiveConnection>,
}

/// The body mass matrix `diag(m, m, m, J)`.
pub fn body_mass(mass_kg: f64, inertia: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for i in 0..3 {
        m[(i, i)] = mass_kg;
    }
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia);
    m
}

/// Adds `Gaᵀ K Gb` blocks of one connection into a global matrix.
pub fn add_connection(target: &mut Mat<f64>, conn: &ActiveConnection, k: &Matrix6<f64>) {
    for (ba, sa, ga) in conn.maps() {
        let left = ga.transpose() * k * sa;
        for (bb, sb, gb) in conn.maps() {
            let block = left * gb * sb;
            for i in 0..6 {
                for j in 0..6 {
                    target[(6 * ba + i, 6 * bb + j)] += block[(i, j)];
                }
            }
        }
    }
}

/// Assembles M, K and the constraint rows of a model under its floor
/// condition.
pub fn assemble(model: &Model) -> Result<Assembly, SolveError> {
    let n = model.dof_count();
    let connections = active_connections(model)?;
    let mut mass = Mat::<f64>::zeros(n, n);
    for (i, b) in model.bodies.iter().enumerate() {
        let mb = body_mass(b.mass_kg, &b.inertia);
        for r in 0..6 {
            for c in 0..6 {
                mass[(6 * i + r, 6 * i + c)] = mb[(r, c)];
            }
        }
    }
    let mut stiffness = Mat::<f64>::zeros(n, n);
    let mut blocks = Vec::new();
    let mut m_rows = 0;
    for (ci, conn) in connections.iter().enumerate() {
        add_connection(&mut stiffness, conn, &conn.stiffness.k);
        if let Some(kind) = conn.stiffness.rigid {
            let count = if kind == RigidKind::All { 6 } else { 3 };
            blocks.push((ci, m_rows, count));
            m_rows += count;
        }
    }
    let mut constraints = Mat::<f64>::zeros(m_rows, n);
    for &(ci, first, count) in &blocks {
        for (body, sign, g) in connections[ci].maps() {
            for r in 0..count {
                for c in 0..6 {
                    constraints[(first + r, 6 * body + c)] += g[(r, c)] * sign;
                }
            }
        }
    }
    // Symmetrise against rounding in the block products.
    let kt = stiffness.transpose().to_owned();
    let stiffness = (&stiffness + &kt) * faer::Scale(0.5);
    Ok(Assembly {
        mass,
        stiffness,
        constraints,
        constraint_blocks: blocks,
        connections,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_motion_is_the_point_maps_product_and_vanishes_for_a_common_rigid_motion() {
        let mut model = crate::model::synthetic::lattice(2, 1, true);
        // A connection between two bodies, off both centres of mass.
        let c = model
            .connections
            .iter_mut()
            .find(|c| c.body_a.is_some() && c.body_b.is_some())
            .expect("a body-to-body link");
        c.point += Vector3::new(0.03, -0.07, 0.11);
        let active = active_connections(&model).unwrap();
        let link = active.iter().find(|a| a.sides.len() == 2).unwrap();
        let q: Vec<f64> = (0..model.dof_count())
            .map(|i| ((i * 7919) % 13) as f64 * 0.1 - 0.6)
            .collect();
        let mut general = SMatrix::<f64, 6, 1>::zeros();
        for (body, sign, g) in link.maps() {
            general +=
                g * SMatrix::<f64, 6, 1>::from_column_slice(&q[6 * body..6 * body + 6]) * sign;
        }
        assert!((link.relative_motion(&q) - general).norm() < 1e-15 * general.norm().max(1.0));
        // A small rigid motion of both bodies together strains nothing.
        for rigid in crate::solve::modes::rigid_influence(&model) {
            assert!(link.relative_motion(&rigid).norm() < 1e-14);
        }
    }
}

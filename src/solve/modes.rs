//! Natural frequencies and mode shapes with what a designer reads from
//! them: the dominant motion of each body in words, the modal effective
//! mass fraction per global direction, and the share of strain energy each
//! connection stores.

use faer::Mat;
use nalgebra::Vector3;
use rayon::prelude::*;

use super::assembly::{assemble, ActiveConnection, Assembly};
use super::eigen::generalized_eigen;
use super::reduce::{null_space, project};
use super::SolveError;
use crate::model::{Body, Model};

/// The six global directions of effective mass: translations along x, y, z
/// and rotations about axes through the model's centre of mass.
pub const DIRECTIONS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// What one body does in one mode.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMotion {
    /// Body index.
    pub body: usize,
    /// Share of the mode's kinetic energy in this body (0..1).
    pub kinetic_fraction: f64,
    /// Which of `[ux, uy, uz, rx, ry, rz]` carries most of it.
    pub component: usize,
    /// Share of the mode's kinetic energy in that component (0..1).
    pub component_fraction: f64,
}

/// One natural mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// 1-based, in ascending frequency.
    pub index: usize,
    /// Natural frequency, Hz (0 for rigid-body modes that came out slightly
    /// negative).
    pub frequency_hz: f64,
    /// Eigenvalue ω², rad²/s², as computed (may be tiny negative).
    pub eigenvalue: f64,
    /// Whether this is a rigid-body mode (spec: `f < 1e-3 Hz × max(1, f_max/1000 Hz)`).
    pub rigid_body: bool,
    /// Mass-normalised shape (`φᵀMφ = 1`), six entries per body
    /// `[ux, uy, uz (m), rx, ry, rz (rad)]` per unit modal coordinate.
    pub shape: Vec<f64>,
    /// Strain energy stored in each connection (model order) over the total
    /// (0..1; zeros for rigid-body modes and removed connections).
    pub strain_energy_fraction: Vec<f64>,
    /// Kinetic energy of each body over the total (0..1).
    pub kinetic_energy_fraction: Vec<f64>,
    /// Modal effective mass over the total rigid-body mass in each of
    /// [`DIRECTIONS`].
    pub effective_mass_fraction: [f64; 6],
    /// Every body, ordered by the share of kinetic energy in its largest
    /// component, largest first (the first is the mode's dominant motion).
    pub motions: Vec<BodyMotion>,
    /// The largest motion in words, e.g. `breadboard: rotation about y, 71 %`.
    pub dominant: String,
    /// Certified normwise backward error `‖Kφ − λMφ‖ / ((‖K‖ + |λ|‖M‖)‖φ‖)`
    /// of the pair (dimensionless), where the sparse solver measured it;
    /// `None` from the dense solver (every mode at working precision).
    pub residual: Option<f64>,
}

/// All modes of a model under its floor condition.
#[derive(Debug, Clone)]
pub struct ModeSet {
    /// Modes in ascending frequency.
    pub modes: Vec<Mode>,
    /// The floor condition solved (`as_modeled`, `free`, …).
    pub floor: String,
    /// Which solver ran and whether every mode is present.
    pub solver: SolverReport,
}

/// How a mode set was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverReport {
    /// `dense` (every mode, LAPACK-style) or `sparse` (shift-invert block
    /// Lanczos on the sparse pencil, the lowest modes only).
    pub method: &'static str,
    /// Whether the set holds every mode of the model; `false` when it is
    /// the lowest N or a band.
    pub complete: bool,
    /// How many modes the model has (free coordinates after the exact
    /// constraints).
    pub total_modes: usize,
    /// Where a Sturm (inertia) count proved that no mode below this
    /// eigenvalue ω² (rad²/s²) is missing: just above the last mode of the
    /// set, or just below it where identical parts repeat its eigenvalue
    /// and more copies lie unfound than the set holds modes (the set then
    /// holds some of the copies, and any of them are among the lowest).
    pub sturm_checked_below: Option<f64>,
    /// Why this solver was chosen, in words.
    pub reason: String,
}

impl SolverReport {
    /// The report of a complete dense solve.
    pub fn dense(total_modes: usize, reason: &str) -> SolverReport {
        SolverReport {
            method: "dense",
            complete: true,
            total_modes,
            sturm_checked_below: None,
            reason: reason.to_string(),
        }
    }
}

impl ModeSet {
    /// The elastic (non-rigid) modes.
    pub fn elastic(&self) -> impl Iterator<Item = &Mode> {
        self.modes.iter().filter(|m| !m.rigid_body)
    }
}

/// Words for one coordinate of a body.
pub fn component_words(c: usize) -> &'static str {
    [
        "translation along x",
        "translation along y",
        "translation along z",
        "rotation about x",
        "rotation about y",
        "rotation about z",
    ][c]
}

/// Frequency in Hz from ω² (negative round-off clamps to zero).
pub fn frequency_from_eigenvalue(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// The spec's rigid-body threshold for a model whose highest frequency is
/// `f_max_hz`.
pub fn rigid_threshold_hz(f_max_hz: f64) -> f64 {
    1e-3 * (f_max_hz / 1000.0).max(1.0)
}

/// Eigenvalues and full-coordinate mass-normalised shapes (columns), and
/// the assembly they came from.
pub fn eigen_full(model: &Model) -> Result<(Vec<f64>, Mat<f64>, Assembly), SolveError> {
    let asm = assemble(model)?;
    let n = model.dof_count();
    let t = null_space(&asm.constraints, n).ok_or(SolveError::Eigen)?;
    if t.ncols() == 0 {
        return Err(SolveError::NoFreedom);
    }
    let (values, vectors) = if t.ncols() == n && asm.constraints.nrows() == 0 {
        generalized_eigen(&asm.stiffness, &asm.mass)?
    } else {
        let (v, y) = generalized_eigen(&project(&asm.stiffness, &t), &project(&asm.mass, &t))?;
        (v, &t * &y)
    };
    Ok((values, vectors, asm))
}

/// Solves the model: every mode with its energies and words (dense).
pub fn solve(model: &Model) -> Result<ModeSet, SolveError> {
    let (values, vectors, asm) = eigen_full(model)?;
    let f_max = values
        .iter()
        .copied()
        .map(frequency_from_eigenvalue)
        .fold(0.0, f64::max);
    let threshold = rigid_threshold_hz(f_max);
    let entries = values
        .iter()
        .enumerate()
        .map(|(j, &lambda)| {
            let shape: Vec<f64> = (0..vectors.nrows()).map(|i| vectors[(i, j)]).collect();
            let rigid = frequency_from_eigenvalue(lambda) < threshold;
            ModeEntry {
                index: j + 1,
                eigenvalue: lambda,
                shape,
                rigid_body: rigid,
                residual: None,
            }
        })
        .collect();
    let total = values.len();
    Ok(ModeSet {
        modes: describe_modes(model, &asm.connections, entries),
        floor: model.floor.name().to_string(),
        solver: SolverReport::dense(total, "every mode"),
    })
}

/// One eigenpair before it is described in words and energies.
pub(crate) struct ModeEntry {
    pub index: usize,
    pub eigenvalue: f64,
    pub shape: Vec<f64>,
    pub rigid_body: bool,
    pub residual: Option<f64>,
}

/// Energies, effective masses and words for each eigenpair.
pub(crate) fn describe_modes(
    model: &Model,
    connections: &[ActiveConnection],
    entries: Vec<ModeEntry>,
) -> Vec<Mode> {
    let rigid_vectors = rigid_influence(model);
    let rigid_mass: Vec<f64> = rigid_vectors.iter().map(|r| quad(model, r, r)).collect();
    let parallel =
        entries.len() * (connections.len() + model.bodies.len()) >= PARALLEL_DESCRIBE_WORK;
    let strain = strain_energies(model, connections, &entries, parallel);
    let one = |(e, strain)| describe_one(model, &rigid_vectors, &rigid_mass, e, strain);
    // Each mode is described on its own, so the modes of a large model
    // share out over the cores; a small one's (0.15 ms a mode at 200
    // bodies) stay on this thread, where waking the pool would cost more
    // than it saves.
    let work = entries.into_iter().zip(strain);
    if parallel {
        work.collect::<Vec<_>>().into_par_iter().map(one).collect()
    } else {
        work.map(one).collect()
    }
}

/// Modes × (connections + bodies) above which the descriptions run in
/// parallel.
const PARALLEL_DESCRIBE_WORK: usize = 200_000;

/// One mode's frequency, energy fractions, effective masses and motions.
fn describe_one(
    model: &Model,
    rigid_vectors: &[Vec<f64>],
    rigid_mass: &[f64],
    e: ModeEntry,
    strain_energy_fraction: Vec<f64>,
) -> Mode {
    let shape = e.shape;
    let lambda = e.eigenvalue;
    let frequency_hz = frequency_from_eigenvalue(lambda);
    let rigid_body = e.rigid_body;
    // One product `Mφ` serves the effective masses and every body's share.
    let m_shape = mass_times(model, &shape);
    let mut effective_mass_fraction = [0.0; 6];
    for d in 0..6 {
        let gamma = dot(&rigid_vectors[d], &m_shape);
        if rigid_mass[d] > 0.0 {
            effective_mass_fraction[d] = gamma * gamma / rigid_mass[d];
        }
    }
    let (kinetic_energy_fraction, motions) = motions(&shape, &m_shape);
    let dominant = motions
        .first()
        .map(|m| {
            format!(
                "{}: {}, {:.0} %",
                model.bodies[m.body].name,
                component_words(m.component),
                100.0 * m.component_fraction
            )
        })
        .unwrap_or_default();
    Mode {
        index: e.index,
        frequency_hz,
        eigenvalue: lambda,
        rigid_body,
        shape,
        strain_energy_fraction,
        kinetic_energy_fraction,
        effective_mass_fraction,
        motions,
        dominant,
        residual: e.residual,
    }
}

/// `aᵀ M b` with the block-diagonal body mass matrices, without forming
/// `M b` whole (the mode tracking calls this for every pair of modes).
pub(crate) fn quad(model: &Model, a: &[f64], b: &[f64]) -> f64 {
    model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, body)| {
            let mut mb = [0.0; 6];
            body_times(body, &b[6 * i..6 * i + 6], &mut mb);
            dot(&a[6 * i..6 * i + 6], &mb)
        })
        .sum()
}

/// `M v` with the block-diagonal body mass matrices `[m I, 0; 0, J]`
/// (N·s² per metre of translation, N·m·s² per radian of rotation).
pub(crate) fn mass_times(model: &Model, v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for (i, body) in model.bodies.iter().enumerate() {
        body_times(body, &v[6 * i..6 * i + 6], &mut out[6 * i..6 * i + 6]);
    }
    out
}

/// One body's `[m u; J r]` for its six coordinates `q`.
fn body_times(body: &Body, q: &[f64], mq: &mut [f64]) {
    for k in 0..3 {
        mq[k] = body.mass_kg * q[k];
    }
    let jr = body.inertia * Vector3::new(q[3], q[4], q[5]);
    mq[3..].copy_from_slice(jr.as_slice());
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Rigid motions of the whole model: unit translation along each axis and
/// unit rotation about each axis through the model's centre of mass.
pub(crate) fn rigid_influence(model: &Model) -> Vec<Vec<f64>> {
    let c0 = model.center_of_mass();
    (0..6)
        .map(|d| {
            let mut v = vec![0.0; model.dof_count()];
            for (i, b) in model.bodies.iter().enumerate() {
                if d < 3 {
                    v[6 * i + d] = 1.0;
                } else {
                    let mut e = Vector3::zeros();
                    e[d - 3] = 1.0;
                    let u = e.cross(&(b.com - c0));
                    v[6 * i..6 * i + 3].copy_from_slice(u.as_slice());
                    v[6 * i + d] = 1.0;
                }
            }
            v
        })
        .collect()
}

/// Each mode's strain energy per connection (model order) over its total;
/// zeros for a rigid-body mode. The connections are the outer loop: each
/// one's maps and stiffness (about 0.9 kB) are read once for every mode,
/// not once a mode (at 50 000 connections and 20 modes the mode-by-mode
/// order read 0.9 GB).
fn strain_energies(
    model: &Model,
    connections: &[ActiveConnection],
    entries: &[ModeEntry],
    parallel: bool,
) -> Vec<Vec<f64>> {
    let modes = entries.len();
    let mut energy = vec![0.0; connections.len() * modes];
    let fill = |(chunk, out): (&[ActiveConnection], &mut [f64])| {
        for (c, row) in chunk.iter().zip(out.chunks_mut(modes)) {
            for (e, x) in entries.iter().zip(row) {
                if !e.rigid_body {
                    let d = c.relative_motion(&e.shape);
                    *x = 0.5 * (d.transpose() * c.stiffness.k * d)[(0, 0)];
                }
            }
        }
    };
    if parallel && modes > 0 {
        connections
            .par_chunks(STRAIN_CHUNK)
            .zip(energy.par_chunks_mut(STRAIN_CHUNK * modes))
            .for_each(fill);
    } else if modes > 0 {
        fill((connections, &mut energy));
    }
    (0..modes)
        .map(|j| {
            let mut e = vec![0.0; model.connections.len()];
            for (i, c) in connections.iter().enumerate() {
                e[c.index] = energy[i * modes + j];
            }
            let total: f64 = e.iter().sum();
            if total > 0.0 {
                e.iter_mut().for_each(|x| *x /= total);
            }
            e
        })
        .collect()
}

/// Connections a task of [`strain_energies`] takes.
const STRAIN_CHUNK: usize = 1024;

/// Each body's share of the kinetic energy of `shape` (`m_shape` = `Mφ`)
/// and the bodies ordered by the share of their largest component.
fn motions(shape: &[f64], m_shape: &[f64]) -> (Vec<f64>, Vec<BodyMotion>) {
    let bodies = shape.len() / 6;
    let mut fractions = Vec::with_capacity(bodies);
    let mut motions = Vec::with_capacity(bodies);
    let total = dot(shape, m_shape).max(f64::MIN_POSITIVE);
    for i in 0..bodies {
        let mut parts = [0.0; 6];
        for (k, p) in parts.iter_mut().enumerate() {
            *p = shape[6 * i + k] * m_shape[6 * i + k] / total;
        }
        let body_total: f64 = parts.iter().sum();
        let (component, component_fraction) = parts
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        fractions.push(body_total);
        motions.push(BodyMotion {
            body: i,
            kinetic_fraction: body_total,
            component,
            component_fraction,
        });
    }
    motions.sort_by(|a, b| b.component_fraction.total_cmp(&a.component_fraction));
    (fractions, motions)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::assembly::active_connections;

    #[test]
    fn strain_energies_connection_by_connection_are_the_shares_of_half_omega_squared() {
        let model = crate::model::synthetic::lattice(4, 3, true);
        let set = solve(&model).unwrap();
        let connections = active_connections(&model).unwrap();
        let entries: Vec<ModeEntry> = set
            .modes
            .iter()
            .map(|m| ModeEntry {
                index: m.index,
                eigenvalue: m.eigenvalue,
                shape: m.shape.clone(),
                rigid_body: m.rigid_body,
                residual: None,
            })
            .collect();
        let serial = strain_energies(&model, &connections, &entries, false);
        assert_eq!(
            strain_energies(&model, &connections, &entries, true),
            serial
        );
        for (mode, fractions) in set.modes.iter().zip(&serial) {
            assert_eq!(&mode.strain_energy_fraction, fractions);
            // Mass-normalised: the springs hold ½ω² in all, shared out by
            // the fractions; the bodies' kinetic shares add up to one.
            let total: f64 = connections
                .iter()
                .map(|c| {
                    let d = c.relative_motion(&mode.shape);
                    0.5 * (d.transpose() * c.stiffness.k * d)[(0, 0)]
                })
                .sum();
            assert!((total - 0.5 * mode.eigenvalue).abs() < 1e-9 * mode.eigenvalue);
            assert!((fractions.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            let kinetic: f64 = mode.kinetic_energy_fraction.iter().sum();
            assert!((kinetic - 1.0).abs() < 1e-12);
        }
        // Every mode of a grounded model together carries all of its mass
        // in each direction.
        for d in 0..6 {
            let sum: f64 = set.modes.iter().map(|m| m.effective_mass_fraction[d]).sum();
            assert!((sum - 1.0).abs() < 1e-9, "direction {d}: {sum}");
        }
    }
}

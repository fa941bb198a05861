//! The one place where the f64 core meets the f32 renderer: what of a
//! [`Model`] is drawn, and where each body is for a given mode, display
//! amplitude and phase.
//!
//! Kinematics (spec §1): body `i` has `q = [ux, uy, uz, rx, ry, rz]`, the
//! translation of its centre of mass and a small rotation vector in global
//! axes; linearised, a point `p` moves by `u + r × (p − com)`. For display
//! the shape is scaled by `s = amplitude · D / max|u + r × (p − com)|` (D the
//! model's bounding-box diagonal, the max over every drawn point) and by
//! `cos 2πP`, and each body is then moved *exactly*: `p' = com + u +
//! exp([r]×)(p − com)` (Rodrigues), so large display amplitudes rotate the
//! plates instead of shearing them.

use std::sync::Mutex;

use glam::{Mat3, Vec3};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::model::Model;

use super::RenderError;

/// The role category a connection is coloured by: the model's
/// [`crate::model::RoleKind`], one enum for files, commands and drawing.
pub use crate::model::RoleKind as Role;

/// A drawn rectangle, corners `center ± half_u ± half_v`, m, rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plate {
    /// Centre, global, m.
    pub center: Vec3,
    /// Half of one edge, m.
    pub half_u: Vec3,
    /// Half of the other edge, m.
    pub half_v: Vec3,
}

impl Plate {
    /// The four corners in order around the edge.
    pub fn corners(&self) -> [Vec3; 4] {
        let (c, u, v) = (self.center, self.half_u, self.half_v);
        [c - u - v, c + u - v, c + u + v, c - u + v]
    }
}

/// One rigid body as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneBody {
    /// Name, for labels.
    pub name: String,
    /// Centre of mass, global, m: the centre of the display rotation.
    pub com: Vec3,
    /// The surfaces from the file, or the six faces of the box with the
    /// body's mass and principal moments when it has none.
    pub plates: Vec<Plate>,
    /// Whether `plates` is the inertia-equivalent box (no surfaces given).
    pub from_inertia: bool,
}

/// One connection as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneConnection {
    /// Name, for labels.
    pub name: String,
    /// Body `a` (`None` = ground).
    pub body_a: Option<usize>,
    /// Body `b` (`None` = ground).
    pub body_b: Option<usize>,
    /// Where it acts, global, m (rest position, the same on both sides).
    pub point: Vec3,
    /// Its role, for colour.
    pub role: Role,
}

/// A body's display placement: `p' = com + translation + rotation (p − com)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// Centre of the rotation (the rest centre of mass), m.
    pub com: Vec3,
    /// Displacement of the centre of mass, m.
    pub translation: Vec3,
    /// Exact rotation `exp([r]×)`.
    pub rotation: Mat3,
}

impl BodyPose {
    /// The pose that leaves the body where it is.
    pub fn rest(com: Vec3) -> BodyPose {
        BodyPose {
            com,
            translation: Vec3::ZERO,
            rotation: Mat3::IDENTITY,
        }
    }

    /// Where the body's rest point `p` is drawn.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.com + self.translation + self.rotation * (p - self.com)
    }

    /// Where a rest direction is drawn (a normal or an edge vector).
    pub fn rotate(&self, v: Vec3) -> Vec3 {
        self.rotation * v
    }
}

/// A mode shape animated for display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion<'a> {
    /// Six entries per body, `[ux, uy, uz, rx, ry, rz]` (m, rad; any scale).
    pub shape: &'a [f64],
    /// Largest point displacement as a fraction of the model's bounding-box
    /// diagonal (0.05–0.15 reads well).
    pub amplitude: f64,
    /// Phase P in [0, 1): the displacement is `shape · s · cos 2πP`.
    pub phase: f64,
}

/// How connections are coloured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ConnectionColoring<'a> {
    /// By role (isolator, mount, stage, bearing, guide, other).
    #[default]
    Role,
    /// By a scalar per connection in [0, 1], e.g. the strain-energy fraction
    /// of the shown mode; also widens the line. Missing entries read as 0.
    Scalar(&'a [f64]),
}

/// What of a model is drawn, at rest, in f32.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Model name, for captions.
    pub name: String,
    /// Bodies in model order.
    pub bodies: Vec<SceneBody>,
    /// Connections in model order.
    pub connections: Vec<SceneConnection>,
    /// Lower corner of the bounding box of every drawn point, m.
    pub bounds_min: Vec3,
    /// Upper corner of that box, m.
    pub bounds_max: Vec3,
    /// Height of the ground grid, m: a little under the lowest point.
    pub ground_z: f32,
    /// The last shape's largest point displacement, so that the poses of
    /// every frame of one mode need not rescan every drawn point.
    pub displacement_cache: DisplacementCache,
}

/// The largest point displacement of the shape last asked for, keyed by
/// a hash of the shape's values: the animation asks for the same shape
/// every frame, and the scan over every plate corner and connection point
/// is the costliest part of a large model's poses. Not part of what a
/// scene is: clones start empty and every two caches compare equal.
#[derive(Debug, Default)]
pub struct DisplacementCache(Mutex<Option<(u64, f64)>>);

impl Clone for DisplacementCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PartialEq for DisplacementCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// FNV-1a over the bits of the values and their count.
fn shape_hash(shape: &[f64]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325_u64 ^ shape.len() as u64;
    for x in shape {
        h ^= x.to_bits();
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn v3(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The six faces of the uniform box with this mass and inertia tensor
/// (principal moments `J1 = m/12 (b² + c²)` etc., so `a² = 6 (J2 + J3 − J1) / m`).
fn inertia_box(mass_kg: f64, com: &Vector3<f64>, inertia: &Matrix3<f64>) -> Vec<Plate> {
    let eig = SymmetricEigen::new(*inertia);
    let j = eig.eigenvalues;
    let m = mass_kg.max(1e-12);
    let total = j.sum();
    // Half edge along principal axis k; a tiny floor keeps degenerate (thin)
    // bodies visible.
    let mut half: Vec<f64> = (0..3)
        .map(|k| 0.5 * (6.0 * (total - 2.0 * j[k]) / m).max(0.0).sqrt())
        .collect();
    let largest = half.iter().cloned().fold(0.0, f64::max).max(1e-3);
    for h in &mut half {
        *h = h.max(0.02 * largest);
    }
    let axis = |k: usize| v3(&(eig.eigenvectors.column(k).into_owned() * half[k]));
    let (ax, ay, az) = (axis(0), axis(1), axis(2));
    let c = v3(com);
    vec![
        Plate {
            center: c + az,
            half_u: ax,
            half_v: ay,
        },
        Plate {
            center: c - az,
            half_u: ax,
            half_v: ay,
        },
        Plate {
            center: c + ay,
            half_u: ax,
            half_v: az,
        },
        Plate {
            center: c - ay,
            half_u: ax,
            half_v: az,
        },
        Plate {
            center: c + ax,
            half_u: ay,
            half_v: az,
        },
        Plate {
            center: c - ax,
            half_u: ay,
            half_v: az,
        },
    ]
}

impl Scene {
    /// The drawing of a model at rest.
    pub fn from_model(model: &Model) -> Scene {
        let bodies: Vec<SceneBody> = model
            .bodies
            .iter()
            .map(|b| {
                let from_inertia = b.surfaces.is_empty();
                let plates = if from_inertia {
                    inertia_box(b.mass_kg, &b.com, &b.inertia)
                } else {
                    b.surfaces
                        .iter()
                        .map(|s| Plate {
                            center: v3(&s.center),
                            half_u: v3(&s.half_u),
                            half_v: v3(&s.half_v),
                        })
                        .collect()
                };
                SceneBody {
                    name: b.name.clone(),
                    com: v3(&b.com),
                    plates,
                    from_inertia,
                }
            })
            .collect();
        let connections: Vec<SceneConnection> = model
            .connections
            .iter()
            .map(|c| SceneConnection {
                name: c.name.clone(),
                body_a: c.body_a,
                body_b: c.body_b,
                point: v3(&c.point),
                role: Role::of(c.role.as_ref()),
            })
            .collect();
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let points = bodies
            .iter()
            .flat_map(|b| {
                b.plates
                    .iter()
                    .flat_map(|p| p.corners())
                    .chain(std::iter::once(b.com))
            })
            .chain(connections.iter().map(|c| c.point));
        for p in points {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if !lo.is_finite() || !hi.is_finite() {
            lo = Vec3::splat(-0.5);
            hi = Vec3::splat(0.5);
        }
        let diag = (hi - lo).length().max(1e-3);
        let ground_z = lo.z - 0.12 * diag;
        Scene {
            name: model.name.clone(),
            bodies,
            connections,
            bounds_min: lo,
            bounds_max: hi,
            ground_z,
            displacement_cache: DisplacementCache::default(),
        }
    }

    /// The bounding-box diagonal D, m (at least 1 mm).
    pub fn diagonal(&self) -> f32 {
        (self.bounds_max - self.bounds_min).length().max(1e-3)
    }

    /// The bounding-box centre, m.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.bounds_min + self.bounds_max)
    }

    /// Radius of a sphere about [`Scene::center`] that holds the model, m.
    pub fn radius(&self) -> f32 {
        0.5 * self.diagonal()
    }

    /// The largest linearised point displacement `|u + r × (p − com)|` of a
    /// shape over every drawn point (each body's plate corners, centre of
    /// mass and the connection points on it), in the shape's units. One pass
    /// over bodies and one over connections, so that a 10 000-body model
    /// costs a frame milliseconds, not a body-by-connection scan.
    pub fn max_point_displacement(&self, shape: &[f64]) -> f64 {
        let key = shape_hash(shape);
        let mut cache = self
            .displacement_cache
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some((k, max)) = *cache {
            if k == key {
                return max;
            }
        }
        let max = self.scan_point_displacement(shape);
        *cache = Some((key, max));
        max
    }

    fn scan_point_displacement(&self, shape: &[f64]) -> f64 {
        let n = self.bodies.len().min(shape.len() / 6);
        let motion = |i: usize| {
            let q = &shape[6 * i..6 * i + 6];
            let com = self.bodies[i].com;
            (
                Vector3::new(q[0], q[1], q[2]),
                Vector3::new(q[3], q[4], q[5]),
                Vector3::new(com.x as f64, com.y as f64, com.z as f64),
            )
        };
        let moved = |(u, r, com): &(Vector3<f64>, Vector3<f64>, Vector3<f64>), p: Vec3| {
            let p = Vector3::new(p.x as f64, p.y as f64, p.z as f64);
            (u + r.cross(&(p - com))).norm()
        };
        let mut best = 0.0f64;
        for i in 0..n {
            let m = motion(i);
            let b = &self.bodies[i];
            for p in b
                .plates
                .iter()
                .flat_map(|p| p.corners())
                .chain(std::iter::once(b.com))
            {
                best = best.max(moved(&m, p));
            }
        }
        for c in &self.connections {
            for i in [c.body_a, c.body_b].into_iter().flatten() {
                if i < n {
                    best = best.max(moved(&motion(i), c.point));
                }
            }
        }
        best
    }

    /// Metres of display displacement per unit of `shape` at phase 0 for an
    /// amplitude (fraction of the diagonal), as [`Self::poses`] uses it;
    /// 0 for a shape that does not move any drawn point.
    pub fn display_scale(&self, shape: &[f64], amplitude: f64) -> f64 {
        let max = self.max_point_displacement(shape);
        if max.is_finite() && max > 0.0 && amplitude.is_finite() {
            amplitude * self.diagonal() as f64 / max
        } else {
            0.0
        }
    }

    /// The display pose of every body; `None` = at rest.
    pub fn poses(&self, motion: Option<&Motion<'_>>) -> Result<Vec<BodyPose>, RenderError> {
        let rest = || self.bodies.iter().map(|b| BodyPose::rest(b.com)).collect();
        let Some(m) = motion else { return Ok(rest()) };
        let expected = 6 * self.bodies.len();
        if m.shape.len() != expected {
            return Err(RenderError::ShapeLength {
                got: m.shape.len(),
                expected,
            });
        }
        let max = self.max_point_displacement(m.shape);
        if !(max.is_finite() && max > 0.0 && m.amplitude.is_finite()) {
            return Ok(rest());
        }
        let scale =
            m.amplitude * self.diagonal() as f64 / max * (std::f64::consts::TAU * m.phase).cos();
        Ok(self
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let q = &m.shape[6 * i..6 * i + 6];
                let u = Vector3::new(q[0], q[1], q[2]) * scale;
                let r = Vector3::new(q[3], q[4], q[5]) * scale;
                let rot = nalgebra::Rotation3::from_scaled_axis(r);
                let m3 = rot.matrix();
                let rotation = Mat3::from_cols(
                    Vec3::new(m3[(0, 0)] as f32, m3[(1, 0)] as f32, m3[(2, 0)] as f32),
                    Vec3::new(m3[(0, 1)] as f32, m3[(1, 1)] as f32, m3[(2, 1)] as f32),
                    Vec3::new(m3[(0, 2)] as f32, m3[(1, 2)] as f32, m3[(2, 2)] as f32),
                );
                BodyPose {
                    com: b.com,
                    translation: v3(&u),
                    rotation,
                }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cached_largest_displacement_follows_the_shape() {
        let model = crate::model::synthetic::lattice(4, 3, true);
        let scene = Scene::from_model(&model);
        let n = 6 * model.bodies.len();
        let a: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37).sin()).collect();
        let mut b = a.clone();
        b[7] += 3.0;
        for shape in [&a, &a, &b, &a] {
            let cached = scene.max_point_displacement(shape);
            assert_eq!(cached, scene.scan_point_displacement(shape));
        }
        assert!(scene.max_point_displacement(&b) > scene.max_point_displacement(&a));
        // A copy of the scene is the same scene, whatever its cache holds.
        assert_eq!(scene.clone(), scene);
    }

    #[test]
    fn inertia_box_recovers_the_box() {
        // A 2 × 1 × 0.5 m box of 12 kg: J = m/12 (b² + c²) etc.
        let (a, b, c, m) = (2.0f64, 1.0, 0.5, 12.0);
        let j = Matrix3::from_diagonal(&Vector3::new(
            m / 12.0 * (b * b + c * c),
            m / 12.0 * (a * a + c * c),
            m / 12.0 * (a * a + b * b),
        ));
        let plates = inertia_box(m, &Vector3::zeros(), &j);
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in plates.iter().flat_map(|p| p.corners()) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let size = hi - lo;
        assert!(
            (size - Vec3::new(2.0, 1.0, 0.5)).abs().max_element() < 1e-4,
            "{size}"
        );
    }

    #[test]
    fn rodrigues_pose_is_a_rotation_about_the_com() {
        let pose = BodyPose {
            com: Vec3::new(1.0, 0.0, 0.0),
            translation: Vec3::ZERO,
            rotation: {
                let r = nalgebra::Rotation3::from_scaled_axis(Vector3::new(
                    0.0,
                    0.0,
                    std::f64::consts::FRAC_PI_2,
                ));
                let m = r.matrix();
                Mat3::from_cols_array(&[
                    m[(0, 0)] as f32,
                    m[(1, 0)] as f32,
                    m[(2, 0)] as f32,
                    m[(0, 1)] as f32,
                    m[(1, 1)] as f32,
                    m[(2, 1)] as f32,
                    m[(0, 2)] as f32,
                    m[(1, 2)] as f32,
                    m[(2, 2)] as f32,
                ])
            },
        };
        let p = pose.apply(Vec3::new(2.0, 0.0, 0.0));
        assert!((p - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
    }
}

//! Coordinate systems (datasets 18 and 2420) and the transform of node
//! positions and displacement directions into the global frame.
//!
//! Dataset 18 defines a system by three points given in a reference system:
//! its origin, a point on its +x axis and a point in its +xz plane, so
//! `x = normalise(p1 − p0)`, `z = normalise(q − (q·x) x)` with `q = p2 − p0`,
//! `y = z × x`. Dataset 2420 gives a 4×3 matrix whose rows 1–3 are the local
//! x, y, z axes in the global frame and row 4 the origin. Cylindrical local
//! coordinates are (r, θ in degrees, z); spherical ones (r, θ polar from +z,
//! φ azimuth from +x, degrees).

use super::model::{to_global, Node, IDENTITY};
use super::units::Units;

/// Kind of a coordinate system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsKind {
    /// x, y, z.
    Cartesian,
    /// r, θ (degrees), z.
    Cylindrical,
    /// r, θ (polar, degrees), φ (azimuth, degrees).
    Spherical,
}

impl CsKind {
    /// From the UFF type code (0, 1, 2); unknown codes read as Cartesian.
    pub fn from_code(code: i64) -> Self {
        match code {
            1 => CsKind::Cylindrical,
            2 => CsKind::Spherical,
            _ => CsKind::Cartesian,
        }
    }

    /// The UFF type code.
    pub fn code(self) -> i64 {
        match self {
            CsKind::Cartesian => 0,
            CsKind::Cylindrical => 1,
            CsKind::Spherical => 2,
        }
    }

    /// Which of the three local coordinates are lengths (the others are angles).
    fn length_mask(self) -> [bool; 3] {
        match self {
            CsKind::Cartesian => [true; 3],
            CsKind::Cylindrical => [true, false, true],
            CsKind::Spherical => [true, false, false],
        }
    }
}

/// A coordinate system resolved to the global frame.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateSystem {
    /// Coordinate system label.
    pub id: i64,
    /// Cartesian, cylindrical or spherical.
    pub kind: CsKind,
    /// Name as written.
    pub name: String,
    /// Colour number.
    pub color: i64,
    /// Origin in the global frame, m.
    pub origin_m: [f64; 3],
    /// Unit vectors of the local x, y, z axes in the global frame (rows).
    pub axes: [[f64; 3]; 3],
    /// The dataset it came from (18 or 2420).
    pub dataset: u32,
}

impl CoordinateSystem {
    /// A Cartesian system from its global origin (m) and axes (rows).
    pub fn cartesian(id: i64, name: &str, origin_m: [f64; 3], axes: [[f64; 3]; 3]) -> Self {
        CoordinateSystem {
            id,
            kind: CsKind::Cartesian,
            name: name.to_string(),
            color: 0,
            origin_m,
            axes,
            dataset: 18,
        }
    }

    /// Global position of local coordinates (m, degrees for angles).
    pub fn to_global_point(&self, local: [f64; 3]) -> [f64; 3] {
        let cart = local_to_cartesian(self.kind, local);
        let g = to_global(&self.axes, cart);
        [0, 1, 2].map(|k| self.origin_m[k] + g[k])
    }

    /// Unit vectors (rows, global frame) of the local DOF directions at the
    /// global point `p`: the axes for Cartesian systems, (e_r, e_θ, e_z) for
    /// cylindrical and (e_r, e_θ, e_φ) for spherical ones.
    pub fn basis_at(&self, p: [f64; 3]) -> [[f64; 3]; 3] {
        if self.kind == CsKind::Cartesian {
            return self.axes;
        }
        let d = [0, 1, 2].map(|k| p[k] - self.origin_m[k]);
        let l = self.axes.map(|a| a[0] * d[0] + a[1] * d[1] + a[2] * d[2]);
        let phi = l[1].atan2(l[0]);
        let (sp, cp) = phi.sin_cos();
        let local: [[f64; 3]; 3] = match self.kind {
            CsKind::Cylindrical => [[cp, sp, 0.0], [-sp, cp, 0.0], [0.0, 0.0, 1.0]],
            _ => {
                let rho = (l[0] * l[0] + l[1] * l[1]).sqrt();
                let th = rho.atan2(l[2]);
                let (st, ct) = th.sin_cos();
                [
                    [st * cp, st * sp, ct],
                    [ct * cp, ct * sp, -st],
                    [-sp, cp, 0.0],
                ]
            }
        };
        local.map(|v| to_global(&self.axes, v))
    }
}

fn local_to_cartesian(kind: CsKind, l: [f64; 3]) -> [f64; 3] {
    match kind {
        CsKind::Cartesian => l,
        CsKind::Cylindrical => {
            let (s, c) = l[1].to_radians().sin_cos();
            [l[0] * c, l[0] * s, l[2]]
        }
        CsKind::Spherical => {
            let (st, ct) = l[1].to_radians().sin_cos();
            let (sp, cp) = l[2].to_radians().sin_cos();
            [l[0] * st * cp, l[0] * st * sp, l[0] * ct]
        }
    }
}

/// A coordinate system as read, before resolution (file units).
#[derive(Debug, Clone)]
pub(crate) enum RawCs {
    /// Dataset 18: points (origin, +x point, +xz point) in system `reference`.
    Points {
        id: i64,
        kind: CsKind,
        reference: i64,
        color: i64,
        method: i64,
        name: String,
        points: [[f64; 3]; 3],
    },
    /// Dataset 2420: axes rows and origin row.
    Matrix {
        id: i64,
        kind: CsKind,
        color: i64,
        name: String,
        matrix: [[f64; 3]; 4],
    },
}

impl RawCs {
    fn id(&self) -> i64 {
        match self {
            RawCs::Points { id, .. } | RawCs::Matrix { id, .. } => *id,
        }
    }
}

/// A node as read (file units, coordinates in its definition system).
#[derive(Debug, Clone)]
pub(crate) struct RawNode {
    pub id: i64,
    pub def_cs: i64,
    pub disp_cs: i64,
    pub color: i64,
    pub coords: [f64; 3],
}

fn normalise(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 0.0 && n.is_finite()).then(|| v.map(|c| c / n))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Axes from three points: origin, a point on +x, a point in the +xz plane.
fn axes_from_points(p: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let x = normalise([0, 1, 2].map(|k| p[1][k] - p[0][k]))?;
    let q = [0, 1, 2].map(|k| p[2][k] - p[0][k]);
    let qx = q[0] * x[0] + q[1] * x[1] + q[2] * x[2];
    let z = normalise([0, 1, 2].map(|k| q[k] - qx * x[k]))?;
    Some([x, cross(z, x), z])
}

struct Resolver<'a> {
    raw: &'a [RawCs],
    len: f64,
    done: Vec<Option<CoordinateSystem>>,
    notes: Vec<String>,
}

impl Resolver<'_> {
    fn index(&self, id: i64) -> Option<usize> {
        self.raw.iter().rposition(|c| c.id() == id)
    }

    fn kind_of(&self, id: i64) -> CsKind {
        match self.index(id).map(|i| &self.raw[i]) {
            Some(RawCs::Points { kind, .. }) | Some(RawCs::Matrix { kind, .. }) => *kind,
            None => CsKind::Cartesian,
        }
    }

    /// Resolved system `id`; `None` for the global system (0) and unknown ones.
    fn get(&mut self, id: i64, depth: usize) -> Option<CoordinateSystem> {
        let i = self.index(id)?;
        if let Some(cs) = &self.done[i] {
            return Some(cs.clone());
        }
        if depth > 32 {
            self.notes.push(format!(
                "coordinate system {id}: reference chain too deep or circular, taken as global"
            ));
            return None;
        }
        let cs = match &self.raw[i] {
            RawCs::Matrix {
                id,
                kind,
                color,
                name,
                matrix,
            } => CoordinateSystem {
                id: *id,
                kind: *kind,
                name: name.clone(),
                color: *color,
                origin_m: matrix[3].map(|v| v / self.len),
                axes: [matrix[0], matrix[1], matrix[2]],
                dataset: 2420,
            },
            RawCs::Points {
                id,
                kind,
                reference,
                color,
                method,
                name,
                points,
            } => {
                let (id, kind, reference, color, method) =
                    (*id, *kind, *reference, *color, *method);
                let (name, points) = (name.clone(), *points);
                if method != 1 {
                    self.notes.push(format!(
                        "coordinate system {id}: definition method {method} read as method 1 (origin, +x, +xz)"
                    ));
                }
                let ref_kind = self.kind_of(reference);
                let mask = ref_kind.length_mask();
                let si =
                    points.map(|p| [0, 1, 2].map(|k| if mask[k] { p[k] / self.len } else { p[k] }));
                let refcs = if reference == 0 {
                    None
                } else {
                    self.get(reference, depth + 1)
                };
                if reference != 0 && refcs.is_none() && self.index(reference).is_none() {
                    self.notes.push(format!(
                        "coordinate system {id}: reference system {reference} not defined, taken as global"
                    ));
                }
                let g = si.map(|p| refcs.as_ref().map_or(p, |r| r.to_global_point(p)));
                let axes = axes_from_points(&g).unwrap_or_else(|| {
                    self.notes.push(format!(
                        "coordinate system {id}: degenerate definition points, axes taken as global"
                    ));
                    IDENTITY
                });
                CoordinateSystem {
                    id,
                    kind,
                    name,
                    color,
                    origin_m: g[0],
                    axes,
                    dataset: 18,
                }
            }
        };
        self.done[i] = Some(cs.clone());
        Some(cs)
    }
}

/// Resolves coordinate systems and nodes to SI and the global frame.
pub(crate) fn resolve(
    raw_cs: &[RawCs],
    raw_nodes: &[RawNode],
    units: Option<&Units>,
    notes: &mut Vec<String>,
) -> (Vec<CoordinateSystem>, Vec<Node>) {
    let mut r = Resolver {
        raw: raw_cs,
        len: units.map_or(1.0, |u| u.length_factor),
        done: vec![None; raw_cs.len()],
        notes: Vec::new(),
    };
    let ids: Vec<i64> = raw_cs
        .iter()
        .enumerate()
        .filter(|(i, c)| r.index(c.id()) == Some(*i))
        .map(|(_, c)| c.id())
        .collect();
    let systems: Vec<CoordinateSystem> = ids.iter().filter_map(|&id| r.get(id, 0)).collect();
    let mut missing: Vec<i64> = Vec::new();
    let mut nodes = Vec::with_capacity(raw_nodes.len());
    for n in raw_nodes {
        let def = if n.def_cs == 0 {
            None
        } else {
            r.get(n.def_cs, 0)
        };
        let disp = if n.disp_cs == 0 {
            None
        } else {
            r.get(n.disp_cs, 0)
        };
        for (cs, found) in [(n.def_cs, &def), (n.disp_cs, &disp)] {
            if cs != 0 && found.is_none() && !missing.contains(&cs) {
                missing.push(cs);
            }
        }
        let mask = def.as_ref().map_or([true; 3], |c| c.kind.length_mask());
        let local = [0, 1, 2].map(|k| {
            if mask[k] {
                n.coords[k] / r.len
            } else {
                n.coords[k]
            }
        });
        let position_m = def.as_ref().map_or(local, |c| c.to_global_point(local));
        let displacement_axes = disp.as_ref().map_or(IDENTITY, |c| c.basis_at(position_m));
        nodes.push(Node {
            id: n.id,
            coord_system: n.def_cs,
            displacement_cs: n.disp_cs,
            color: n.color,
            position_m,
            displacement_axes,
        });
    }
    for cs in missing {
        notes.push(format!(
            "coordinate system {cs} used by nodes is not defined in the file: taken as global"
        ));
    }
    notes.append(&mut r.notes);
    (systems, nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_point_definition() {
        // TestLab SYS1: origin (-2.4,-0.95,0), x towards -X, xz plane below.
        let raw = vec![RawCs::Points {
            id: 1,
            kind: CsKind::Cartesian,
            reference: 0,
            color: 8,
            method: 1,
            name: "SYS1".into(),
            points: [[-2.4, -0.95, 0.0], [-3.4, -0.95, 0.0], [-3.4, -0.95, -1.0]],
        }];
        let nodes = vec![RawNode {
            id: 1,
            def_cs: 1,
            disp_cs: 1,
            color: 0,
            coords: [1.0, 2.0, 3.0],
        }];
        let mut notes = Vec::new();
        let (cs, n) = resolve(&raw, &nodes, None, &mut notes);
        assert_eq!(
            cs[0].axes,
            [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]
        );
        let p = n[0].position_m;
        assert!(
            (p[0] - -3.4).abs() < 1e-12
                && (p[1] - 1.05).abs() < 1e-12
                && (p[2] + 3.0).abs() < 1e-12
        );
        assert!(notes.is_empty());
    }

    #[test]
    fn cylindrical_node_and_basis() {
        let cs = CoordinateSystem {
            kind: CsKind::Cylindrical,
            ..CoordinateSystem::cartesian(2, "cyl", [0.0; 3], IDENTITY)
        };
        let p = cs.to_global_point([2.0, 90.0, 1.0]);
        assert!((p[0]).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12 && p[2] == 1.0);
        let b = cs.basis_at(p);
        assert!((b[0][1] - 1.0).abs() < 1e-12 && (b[1][0] + 1.0).abs() < 1e-12);
    }
}

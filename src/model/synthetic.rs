//! Synthetic models of any size for benchmarks and frame-time
//! measurements: `n` plates in a row, each on three springs to the ground
//! and joined to its neighbour by a 6×6 spring, lattices of tiles, solid
//! blocks of cubes and a segmented primary mirror, with deterministic,
//! mildly irregular numbers so that no frequencies coincide.

use nalgebra::{Matrix3, Vector3};

use super::stiffness::StiffnessForm;
use super::types::{Body, Connection, Floor, Model, Surface};

/// A row of `n` plates (0.4 m × 0.3 m, 8–12 kg) 0.5 m apart along x.
pub fn plate_row(n: usize) -> Model {
    let mut bodies = Vec::with_capacity(n);
    let mut connections = Vec::new();
    for i in 0..n {
        let wobble = 1.0 + 0.2 * ((i as f64) * 0.7).sin();
        let m = 10.0 * wobble;
        let (a, b, c) = (0.4, 0.3, 0.05);
        let inertia =
            Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b))
                * (m / 12.0);
        let com = Vector3::new(0.5 * i as f64, 0.0, 0.3);
        bodies.push(Body {
            name: format!("plate{i}"),
            mass_kg: m,
            com,
            inertia,
            surfaces: vec![Surface {
                center: com,
                half_u: Vector3::new(a / 2.0, 0.0, 0.0),
                half_v: Vector3::new(0.0, b / 2.0, 0.0),
            }],
        });
        for (k, (dx, dy)) in [(-0.15, -0.1), (0.15, -0.1), (0.0, 0.12)]
            .iter()
            .enumerate()
        {
            connections.push(Connection {
                name: format!("leg{i}_{k}"),
                body_a: Some(i),
                body_b: None,
                point: com + Vector3::new(*dx, *dy, -0.3),
                role: Some(crate::model::Role::Mount),
                stiffness: StiffnessForm::Diagonal {
                    k: vec![2e5 * wobble, 3e5, 1e6 / wobble],
                    axes: None,
                },
                loss_factor: None,
            });
        }
        if i > 0 {
            connections.push(Connection {
                name: format!("link{i}"),
                body_a: Some(i - 1),
                body_b: Some(i),
                point: com - Vector3::new(0.25, 0.0, 0.0),
                role: Some(crate::model::Role::Stage),
                stiffness: StiffnessForm::Diagonal {
                    k: vec![5e6, 2e6 * wobble, 3e6, 2e3, 3e3, 1e3 * wobble],
                    axes: None,
                },
                loss_factor: None,
            });
        }
    }
    Model {
        name: format!("row of {n} plates"),
        gravity: Vector3::new(0.0, 0.0, -9.80665),
        bodies,
        connections,
        floor: Floor::AsModeled,
        damping: Default::default(),
    }
}

/// An `nx × ny` lattice of plates 0.5 m apart in x and y, each on three
/// springs to the ground and joined to its neighbours in x and y by 6×6
/// springs: the pattern of a large breadboard of tiles or a segmented
/// mirror's support grid, with `nx · ny` bodies. With `irregular` the
/// masses and stiffnesses vary mildly (no repeated frequencies); without,
/// the square lattice has the repeated frequencies of its symmetry.
pub fn lattice(nx: usize, ny: usize, irregular: bool) -> Model {
    let mut bodies = Vec::with_capacity(nx * ny);
    let mut connections = Vec::new();
    let id = |ix: usize, iy: usize| iy * nx + ix;
    for iy in 0..ny {
        for ix in 0..nx {
            let i = id(ix, iy);
            let wobble = if irregular {
                1.0 + 0.2 * ((i as f64) * 0.7).sin()
            } else {
                1.0
            };
            let m = 10.0 * wobble;
            let (a, b, c) = (0.4, 0.4, 0.05);
            let inertia =
                Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b))
                    * (m / 12.0);
            let com = Vector3::new(0.5 * ix as f64, 0.5 * iy as f64, 0.3);
            bodies.push(Body {
                name: format!("tile{ix}_{iy}"),
                mass_kg: m,
                com,
                inertia,
                surfaces: vec![Surface {
                    center: com,
                    half_u: Vector3::new(a / 2.0, 0.0, 0.0),
                    half_v: Vector3::new(0.0, b / 2.0, 0.0),
                }],
            });
            // Irregular tiles stand on three legs, symmetric ones on four.
            let legs: &[(f64, f64)] = if irregular {
                &[(-0.15, -0.1), (0.15, -0.1), (0.0, 0.12)]
            } else {
                &[(-0.15, -0.15), (0.15, -0.15), (0.15, 0.15), (-0.15, 0.15)]
            };
            for (k, (dx, dy)) in legs.iter().enumerate() {
                let point = com + Vector3::new(*dx, *dy, -0.3);
                connections.push(tile_leg(format!("leg{ix}_{iy}_{k}"), i, point, wobble));
            }
            let point = |dir: Vector3<f64>| com - dir * 0.25;
            if ix > 0 {
                let name = format!("linkx{ix}_{iy}");
                let other = id(ix - 1, iy);
                connections.push(tile_link(name, other, i, point(Vector3::x()), wobble));
            }
            if iy > 0 {
                let name = format!("linky{ix}_{iy}");
                let other = id(ix, iy - 1);
                connections.push(tile_link(name, other, i, point(Vector3::y()), wobble));
            }
        }
    }
    Model {
        name: format!("{nx} x {ny} lattice of tiles"),
        gravity: Vector3::new(0.0, 0.0, -9.80665),
        bodies,
        connections,
        floor: Floor::AsModeled,
        damping: Default::default(),
    }
}

/// A tile's leg: a spring from body `body` to the ground at `point`, m
/// (2·10⁵ N/m across, 10⁶ N/m along z, both scaled by `wobble`).
fn tile_leg(name: String, body: usize, point: Vector3<f64>, wobble: f64) -> Connection {
    Connection {
        name,
        body_a: Some(body),
        body_b: None,
        point,
        role: Some("mount".into()),
        stiffness: StiffnessForm::Diagonal {
            k: vec![2e5 * wobble, 2e5, 1e6 / wobble],
            axes: None,
        },
        loss_factor: None,
    }
}

/// The 6×6 spring between neighbouring tiles `a` and `b` at `point`, m
/// (5·10⁶ and 3·10⁶ N/m, 10³–2·10³ N·m/rad, scaled by `wobble`).
fn tile_link(name: String, a: usize, b: usize, point: Vector3<f64>, wobble: f64) -> Connection {
    Connection {
        name,
        body_a: Some(a),
        body_b: Some(b),
        point,
        role: Some("stage".into()),
        stiffness: StiffnessForm::Diagonal {
            k: vec![5e6, 5e6 * wobble, 3e6, 2e3, 2e3, 1e3 * wobble],
            axes: None,
        },
        loss_factor: None,
    }
}

/// An `nx × ny × nz` solid block of cubes 0.5 m apart, the lowest layer
/// each on three springs to the ground, every cube joined to its
/// neighbours in x, y and z by the lattice's 6×6 springs, with its mildly
/// irregular masses and stiffnesses: a stack of parts bolted into one
/// solid (a granite base of blocks, a truss of nodes), whose elimination
/// tree, unlike a plate's, holds most of its factorisation's work in its
/// top separators.
pub fn block(nx: usize, ny: usize, nz: usize) -> Model {
    let mut bodies = Vec::with_capacity(nx * ny * nz);
    let mut connections = Vec::new();
    let id = |ix: usize, iy: usize, iz: usize| (iz * ny + iy) * nx + ix;
    for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                let i = id(ix, iy, iz);
                let wobble = 1.0 + 0.2 * ((i as f64) * 0.7).sin();
                let m = 10.0 * wobble;
                let side = 0.4;
                let inertia = Matrix3::identity() * (m * side * side / 6.0);
                let com = Vector3::new(0.5 * ix as f64, 0.5 * iy as f64, 0.3 + 0.5 * iz as f64);
                bodies.push(Body {
                    name: format!("cube{ix}_{iy}_{iz}"),
                    mass_kg: m,
                    com,
                    inertia,
                    surfaces: vec![Surface {
                        center: com + Vector3::new(0.0, 0.0, side / 2.0),
                        half_u: Vector3::new(side / 2.0, 0.0, 0.0),
                        half_v: Vector3::new(0.0, side / 2.0, 0.0),
                    }],
                });
                if iz == 0 {
                    for (k, (dx, dy)) in [(-0.15, -0.1), (0.15, -0.1), (0.0, 0.12)]
                        .iter()
                        .enumerate()
                    {
                        let point = com + Vector3::new(*dx, *dy, -0.3);
                        connections.push(tile_leg(format!("leg{ix}_{iy}_{k}"), i, point, wobble));
                    }
                }
                let neighbours = [
                    (ix > 0, Vector3::x(), "x"),
                    (iy > 0, Vector3::y(), "y"),
                    (iz > 0, Vector3::z(), "z"),
                ];
                for (axis, (present, dir, word)) in neighbours.into_iter().enumerate() {
                    if !present {
                        continue;
                    }
                    let other = match axis {
                        0 => id(ix - 1, iy, iz),
                        1 => id(ix, iy - 1, iz),
                        _ => id(ix, iy, iz - 1),
                    };
                    let name = format!("link{word}{ix}_{iy}_{iz}");
                    connections.push(tile_link(name, other, i, com - dir * 0.25, wobble));
                }
            }
        }
    }
    Model {
        name: format!("{nx} x {ny} x {nz} block of cubes"),
        gravity: Vector3::new(0.0, 0.0, -9.80665),
        bodies,
        connections,
        floor: Floor::AsModeled,
        damping: Default::default(),
    }
}

/// Segment glass of [`segmented_mirror`]: a hexagon 1.45 m across corners
/// (ELT M1 class), 50 mm of Zerodur at 2530 kg/m³; its mass, kg.
pub fn mirror_segment_mass_kg() -> f64 {
    let side = MIRROR_SEGMENT_CORNER_M / 2.0;
    1.5 * 3f64.sqrt() * side * side * 0.05 * 2530.0
}

/// Across-corners width of a mirror segment, m.
pub const MIRROR_SEGMENT_CORNER_M: f64 = 1.45;
/// The axial (piston) eigenfrequency the segment's three actuators are
/// sized for, Hz (specified for the E-ELT segment support).
pub const MIRROR_AXIAL_HZ: f64 = 60.0;
/// The lateral eigenfrequency the segment's central flexure is sized for,
/// Hz (specified for the E-ELT segment support).
pub const MIRROR_LATERAL_HZ: f64 = 40.0;

/// A segmented primary mirror: every hexagonal segment (1.45 m across
/// corners, [`mirror_segment_mass_kg`]) whose centre lies between
/// `inner_m` and `outer_m − 0.725 m` from the axis, on a sphere of 68.7 m
/// radius (the ELT M1's). Each segment stands on three axial actuators
/// (z only, at 0.45 m from its centre, sized so that piston on them is
/// [`MIRROR_AXIAL_HZ`]) and a central lateral flexure (x, y, sized for
/// [`MIRROR_LATERAL_HZ`]) with a clocking restraint (a tangential
/// flexure at 0.6 m, twice the lateral stiffness: about 73 Hz) on its
/// subcell (60 kg); each subcell stands on three mounts to the mirror cell
/// (the ground, 20 × an actuator in x, y, z) and is tied to its
/// neighbours (2 × an actuator). Subcell, mount, tie and clocking figures
/// are assumptions. Bodies `seg{n}` and `sub{n}`, in that order.
pub fn segmented_mirror(outer_m: f64, inner_m: f64) -> Model {
    use std::f64::consts::PI;
    let side = MIRROR_SEGMENT_CORNER_M / 2.0;
    let area = 1.5 * 3f64.sqrt() * side * side;
    let glass_kg = mirror_segment_mass_kg();
    let subcell_kg = 60.0;
    let k_act = glass_kg * (2.0 * PI * MIRROR_AXIAL_HZ).powi(2) / 3.0;
    let k_lat = glass_kg * (2.0 * PI * MIRROR_LATERAL_HZ).powi(2);
    let k_clock = 2.0 * k_lat * 0.6 * 0.6;
    let k_mount = 20.0 * k_act;
    let k_tie = 2.0 * k_act;
    let roc = 68.7;
    let pitch = 3f64.sqrt() * side;
    let sag = |x: f64, y: f64| (x * x + y * y) / (2.0 * roc);
    let rings = (outer_m / pitch).ceil() as i64 + 1;
    let mut centres = Vec::new();
    for r in -rings..=rings {
        for q in -rings..=rings {
            let x = pitch * (q as f64 + r as f64 / 2.0);
            let y = pitch * (r as f64) * 3f64.sqrt() / 2.0;
            let rho = x.hypot(y);
            if rho <= outer_m - side && rho >= inner_m {
                centres.push((q, r, x, y));
            }
        }
    }
    // Polar moment of a disc of the segment's area (m r²/2, r² = A/π);
    // half of it about each in-plane axis.
    let j_z = glass_kg * area / (2.0 * PI);
    let mut bodies = Vec::with_capacity(2 * centres.len());
    let mut connections = Vec::new();
    let mut index = std::collections::HashMap::new();
    let diag = |k: Vec<f64>| StiffnessForm::Diagonal { k, axes: None };
    let role = |r: &str| Some(crate::model::Role::parse(r));
    for (n, &(q, r, x, y)) in centres.iter().enumerate() {
        index.insert((q, r), n);
        let z = sag(x, y);
        let (seg, sub) = (2 * n, 2 * n + 1);
        let com = Vector3::new(x, y, z + 0.1);
        bodies.push(Body {
            name: format!("seg{n}"),
            mass_kg: glass_kg,
            com,
            inertia: Matrix3::from_diagonal(&Vector3::new(j_z / 2.0, j_z / 2.0, j_z)),
            surfaces: vec![Surface {
                center: com + Vector3::new(0.0, 0.0, 0.025),
                half_u: Vector3::new(side * 0.9, 0.0, 0.0),
                half_v: Vector3::new(0.0, side * 0.78, 0.0),
            }],
        });
        let sub_com = Vector3::new(x, y, z - 0.2);
        bodies.push(Body {
            name: format!("sub{n}"),
            mass_kg: subcell_kg,
            com: sub_com,
            inertia: Matrix3::from_diagonal(&Vector3::new(8.0, 8.0, 15.0)),
            surfaces: vec![Surface {
                center: sub_com,
                half_u: Vector3::new(0.4, 0.0, 0.0),
                half_v: Vector3::new(0.0, 0.4, 0.0),
            }],
        });
        for k in 0..3 {
            let a = 2.0 * PI * k as f64 / 3.0;
            let (px, py) = (x + 0.45 * a.cos(), y + 0.45 * a.sin());
            connections.push(Connection {
                name: format!("act{n}_{k}"),
                body_a: Some(seg),
                body_b: Some(sub),
                point: Vector3::new(px, py, z),
                role: role("actuator"),
                stiffness: diag(vec![0.0, 0.0, k_act]),
                loss_factor: None,
            });
            connections.push(Connection {
                name: format!("mount{n}_{k}"),
                body_a: Some(sub),
                body_b: None,
                point: Vector3::new(px, py, z - 0.3),
                role: role("mount"),
                stiffness: diag(vec![k_mount; 3]),
                loss_factor: None,
            });
        }
        connections.push(Connection {
            name: format!("lateral{n}"),
            body_a: Some(seg),
            body_b: Some(sub),
            point: com,
            role: role("flexure"),
            stiffness: diag(vec![k_lat, k_lat, 0.0, 0.0, 0.0, k_clock]),
            loss_factor: None,
        });
    }
    for (n, &(q, r, x, y)) in centres.iter().enumerate() {
        for (dq, dr) in [(1, 0), (0, 1), (-1, 1)] {
            if let Some(&m) = index.get(&(q + dq, r + dr)) {
                let (mx, my) = ((x + centres[m].2) / 2.0, (y + centres[m].3) / 2.0);
                connections.push(Connection {
                    name: format!("tie{n}_{m}"),
                    body_a: Some(2 * n + 1),
                    body_b: Some(2 * m + 1),
                    point: Vector3::new(mx, my, sag(mx, my) - 0.2),
                    role: role("cell"),
                    stiffness: diag(vec![k_tie, k_tie, k_tie, 1e4, 1e4, 1e4]),
                    loss_factor: None,
                });
            }
        }
    }
    Model {
        name: format!("segmented primary mirror, {} segments", centres.len()),
        gravity: Vector3::new(0.0, 0.0, -9.80665),
        bodies,
        connections,
        floor: Floor::AsModeled,
        damping: Default::default(),
    }
}

/// `model` with a 50 g sensor (10 mm square plate, inertia 1e-5 kg·m²)
/// on a soft mount (50 N/m, 0.1 N·m/rad) 0.4 m above the origin, on the
/// first body: six local modes (5 and 16 Hz on a tile lattice) far below
/// the rigid motions of the whole on its mounts.
pub fn with_soft_sensor(mut model: Model) -> Model {
    let com = Vector3::new(0.0, 0.0, 0.4);
    model.bodies.push(Body {
        name: "sensor".into(),
        mass_kg: 0.05,
        com,
        inertia: Matrix3::identity() * 1e-5,
        surfaces: vec![Surface {
            center: com,
            half_u: Vector3::new(0.01, 0.0, 0.0),
            half_v: Vector3::new(0.0, 0.01, 0.0),
        }],
    });
    model.connections.push(Connection {
        name: "sensor_mount".into(),
        body_a: Some(0),
        body_b: Some(model.bodies.len() - 1),
        point: com,
        role: None,
        stiffness: StiffnessForm::Diagonal {
            k: vec![50.0, 50.0, 50.0, 0.1, 0.1, 0.1],
            axes: None,
        },
        loss_factor: None,
    });
    model
}

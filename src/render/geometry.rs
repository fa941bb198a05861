//! Geometry of the 3D view, built once per scene (and again when the
//! colouring or the drawn layers change), posed on the GPU.
//!
//! Every point that moves with a body is stored in that body's frame,
//! `local = p − com` (m, global axes, rest position), with the body's pose
//! slot; the vertex shader places it at `origin + R · local`, where the
//! slot's [`GpuPose`] holds `origin = com + translation` and the exact
//! rotation `R` of [`BodyPose`], the same arithmetic as [`BodyPose::apply`].
//! Slot 0 is the world (identity, origin 0) for what does not move: grid,
//! ghost outlines, ground ends, drop lines. So a frame uploads one pose per
//! body and the camera, nothing else; plates, outlines, connections and
//! markers are each one instanced or plain draw for the whole model.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::colors::{self, Rgba};
use super::renderer::Layers;
use super::scene::{BodyPose, ConnectionColoring, Scene};

/// A plate vertex: position in its body's frame (m, `p − com`; world for
/// slot 0), the body's depth layer (a tiny pull towards the eye that settles
/// coplanar plates of two bodies), the rest normal (rotated by the pose in
/// the shader), the pose slot, colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct MeshVertex {
    pub pos: [f32; 3],
    pub layer: f32,
    pub normal: [f32; 3],
    pub slot: u32,
    pub color: [f32; 4],
}

/// Kind of a line instance: a segment in the world.
pub(crate) const KIND_WORLD: f32 = 0.0;
/// Kind of a line instance: a gizmo axis (direction vectors, drawn in a corner).
pub(crate) const KIND_GIZMO: f32 = 1.0;

/// A line segment expanded to a quad in the vertex shader: `p0`, `p1` (m,
/// each in the frame of its pose slot `slot0`, `slot1`), width in logical
/// pixels (× pixels-per-point), kind, colour, depth layer. A zero-length
/// segment is a square marker `width` wide.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct LineInstance {
    pub p0: [f32; 3],
    pub width_px: f32,
    pub p1: [f32; 3],
    pub kind: f32,
    pub color: [f32; 4],
    pub layer: f32,
    pub slot0: u32,
    pub slot1: u32,
    pub _pad: f32,
}

/// One body's pose as the shader reads it (std430: four `vec4<f32>`):
/// the columns of the rotation `R` and `origin = com + translation` (m),
/// so that a point is drawn at `origin + R · local`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub(crate) struct GpuPose {
    pub rot: [[f32; 4]; 3],
    pub origin: [f32; 4],
}

impl GpuPose {
    /// Slot 0: the world frame.
    pub const WORLD: GpuPose = GpuPose {
        rot: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
        origin: [0.0; 4],
    };

    /// The pose of one body; `origin` is summed here in the order
    /// [`BodyPose::apply`] sums it.
    pub fn of(pose: &BodyPose) -> GpuPose {
        let r = pose.rotation;
        let o = pose.com + pose.translation;
        GpuPose {
            rot: [r.x_axis, r.y_axis, r.z_axis].map(|c| c.extend(0.0).to_array()),
            origin: o.extend(1.0).to_array(),
        }
    }

    /// The pose slots of a frame: the world, then one per body in order.
    pub fn slots(poses: &[BodyPose]) -> Vec<GpuPose> {
        std::iter::once(GpuPose::WORLD)
            .chain(poses.iter().map(GpuPose::of))
            .collect()
    }

    /// Where the shader draws `local` (its arithmetic, on the CPU).
    #[cfg(test)]
    pub fn place(&self, local: Vec3) -> Vec3 {
        let c = |k: usize| Vec3::from_slice(&self.rot[k][..3]);
        Vec3::from_slice(&self.origin[..3]) + (c(0) * local.x + c(1) * local.y + c(2) * local.z)
    }
}

/// The scene's geometry, in body frames: see the module docs.
#[derive(Debug, Default)]
pub(crate) struct SceneGeometry {
    pub triangles: Vec<MeshVertex>,
    pub lines: Vec<LineInstance>,
    /// The instances of connection lines and markers (drawn again as x-ray).
    pub connection_lines: std::ops::Range<usize>,
}

/// A point of the scene in a pose slot's frame: `(slot, local)`.
#[derive(Debug, Clone, Copy)]
struct Anchored {
    slot: u32,
    local: Vec3,
}

impl Anchored {
    fn world(p: Vec3) -> Anchored {
        Anchored { slot: 0, local: p }
    }

    /// Rest point `p` moving with body `body` (`None` or an unknown index:
    /// it stays in the world, as [`Scene::poses`] has no pose for it).
    fn on(scene: &Scene, body: Option<usize>, p: Vec3) -> Anchored {
        match body.and_then(|i| scene.bodies.get(i).map(|b| (i, b))) {
            Some((i, b)) => Anchored {
                slot: i as u32 + 1,
                local: p - b.com,
            },
            None => Anchored::world(p),
        }
    }
}

/// Line widths, logical px.
const OUTLINE_PX: f32 = 1.6;
const GHOST_PX: f32 = 1.0;
const GRID_PX: f32 = 1.0;
const CONNECTION_PX: f32 = 2.5;
const MARKER_PX: f32 = 7.0;
const MARKER_EDGE_PX: f32 = 9.5;
const GIZMO_PX: f32 = 2.5;

/// Connections up to which each end gets a round marker. Above it (a
/// segmented mirror, a lattice of thousands of tiles) the markers would
/// cover the plates they sit on and make four of every five line
/// instances, which a software renderer cannot draw at a frame rate: only
/// the connection lines are drawn, coloured as usual.
pub(crate) const MARKERS_UP_TO: usize = 4000;

impl SceneGeometry {
    fn line(&mut self, p0: Vec3, p1: Vec3, width_px: f32, color: Rgba, layer: f32, kind: f32) {
        self.line_on(
            Anchored::world(p0),
            Anchored::world(p1),
            width_px,
            color,
            layer,
            kind,
        );
    }

    fn line_on(
        &mut self,
        p0: Anchored,
        p1: Anchored,
        width_px: f32,
        color: Rgba,
        layer: f32,
        kind: f32,
    ) {
        self.lines.push(LineInstance {
            p0: p0.local.to_array(),
            width_px,
            p1: p1.local.to_array(),
            kind,
            color,
            layer,
            slot0: p0.slot,
            slot1: p1.slot,
            _pad: 0.0,
        });
    }

    /// Builds the geometry in body frames, colours already in the target's
    /// space (`srgb` = convert to linear). It depends on the scene, the
    /// colouring and the layers only, never on a pose.
    pub fn build(
        scene: &Scene,
        coloring: ConnectionColoring<'_>,
        layers: &Layers,
        srgb: bool,
    ) -> Self {
        let c = |x: Rgba| colors::for_target(x, srgb);
        let mut g = SceneGeometry::default();
        let grid_layer = 0.0;
        if layers.grid {
            g.grid(scene, c(colors::GRID), c(colors::GRID_AXIS), grid_layer);
        }
        if layers.ghost {
            for (i, b) in scene.bodies.iter().enumerate() {
                for p in &b.plates {
                    let k = p.corners();
                    for e in 0..4 {
                        g.line(
                            k[e],
                            k[(e + 1) % 4],
                            GHOST_PX,
                            c(colors::GHOST),
                            1.0 + i as f32,
                            KIND_WORLD,
                        );
                    }
                }
            }
        }
        for (i, b) in scene.bodies.iter().enumerate() {
            let layer = 1.0 + i as f32;
            let slot = i as u32 + 1;
            let fill = c(colors::body_fill(i));
            let edge = c(colors::body_edge(i));
            for p in &b.plates {
                let k = p.corners().map(|x| Anchored::on(scene, Some(i), x));
                let n = p.half_u.cross(p.half_v).normalize_or_zero();
                for idx in [0, 1, 2, 0, 2, 3] {
                    g.triangles.push(MeshVertex {
                        pos: k[idx].local.to_array(),
                        layer,
                        normal: n.to_array(),
                        slot,
                        color: fill,
                    });
                }
                for e in 0..4 {
                    g.line_on(k[e], k[(e + 1) % 4], OUTLINE_PX, edge, layer, KIND_WORLD);
                }
            }
        }
        if layers.connections {
            g.connections(scene, coloring, layers.ground_links, srgb);
        }
        if layers.gizmo {
            for (k, axis) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
                g.line(
                    Vec3::ZERO,
                    axis,
                    GIZMO_PX,
                    c(colors::AXES[k]),
                    0.0,
                    KIND_GIZMO,
                );
            }
        }
        g
    }

    fn grid(&mut self, scene: &Scene, minor: Rgba, axis: Rgba, layer: f32) {
        let d = scene.diagonal();
        let step = nice_step(d / 8.0);
        let margin = 0.3 * d;
        let lo = scene.bounds_min - Vec3::splat(margin);
        let hi = scene.bounds_max + Vec3::splat(margin);
        let (x0, x1) = ((lo.x / step).floor() as i64, (hi.x / step).ceil() as i64);
        let (y0, y1) = ((lo.y / step).floor() as i64, (hi.y / step).ceil() as i64);
        let z = scene.ground_z;
        let (xa, xb, ya, yb) = (
            x0 as f32 * step,
            x1 as f32 * step,
            y0 as f32 * step,
            y1 as f32 * step,
        );
        for i in x0..=x1 {
            let x = i as f32 * step;
            let col = if i == 0 { axis } else { minor };
            self.line(
                Vec3::new(x, ya, z),
                Vec3::new(x, yb, z),
                GRID_PX,
                col,
                layer,
                KIND_WORLD,
            );
        }
        for j in y0..=y1 {
            let y = j as f32 * step;
            let col = if j == 0 { axis } else { minor };
            self.line(
                Vec3::new(xa, y, z),
                Vec3::new(xb, y, z),
                GRID_PX,
                col,
                layer,
                KIND_WORLD,
            );
        }
    }

    fn connections(
        &mut self,
        scene: &Scene,
        coloring: ConnectionColoring<'_>,
        ground_links: bool,
        srgb: bool,
    ) {
        let c = |x: Rgba| colors::for_target(x, srgb);
        let top = 2.0 + scene.bodies.len() as f32;
        if ground_links {
            for conn in scene
                .connections
                .iter()
                .filter(|c| c.body_a.is_none() != c.body_b.is_none())
            {
                let foot = Vec3::new(conn.point.x, conn.point.y, scene.ground_z);
                self.line(
                    conn.point,
                    foot,
                    GRID_PX,
                    c(colors::GROUND_LINK),
                    0.0,
                    KIND_WORLD,
                );
            }
        }
        let start = self.lines.len();
        let markers = scene.connections.len() <= MARKERS_UP_TO;
        for (k, conn) in scene.connections.iter().enumerate() {
            let (color, width) = match coloring {
                ConnectionColoring::Role => (colors::role_color(conn.role), CONNECTION_PX),
                ConnectionColoring::Scalar(s) => {
                    let s = s.get(k).copied().unwrap_or(0.0);
                    (
                        colors::scalar_color(s),
                        CONNECTION_PX + 4.0 * s.clamp(0.0, 1.0) as f32,
                    )
                }
            };
            let color = c(color);
            let end = |side: Option<usize>| Anchored::on(scene, side, conn.point);
            let (a, b) = (end(conn.body_a), end(conn.body_b));
            self.line_on(a, b, width, color, top, KIND_WORLD);
            if !markers {
                continue;
            }
            // The ground end first, so that at rest the body's marker is on top.
            let ends = if conn.body_a.is_none() {
                [(a, conn.body_a), (b, conn.body_b)]
            } else {
                [(b, conn.body_b), (a, conn.body_a)]
            };
            for (p, side) in ends {
                let edge_px = MARKER_EDGE_PX + (width - CONNECTION_PX);
                let fill_px = MARKER_PX + (width - CONNECTION_PX);
                self.line_on(p, p, edge_px, c(colors::MARKER_EDGE), top, KIND_WORLD);
                let fill = if side.is_none() {
                    c(colors::GROUND_END)
                } else {
                    color
                };
                self.line_on(
                    p,
                    p,
                    fill_px - if side.is_none() { 2.0 } else { 0.0 },
                    fill,
                    top,
                    KIND_WORLD,
                );
            }
        }
        self.connection_lines = start..self.lines.len();
    }
}

/// 1, 2 or 5 × 10ᵏ nearest above `x`: a grid spacing people read at a glance.
pub(crate) fn nice_step(x: f32) -> f32 {
    let x = x.max(1e-6);
    let p = 10f32.powf(x.log10().floor());
    let m = x / p;
    let f = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    f * p
}

#[cfg(test)]
mod tests {
    use super::nice_step;

    #[test]
    fn grid_steps_are_round() {
        assert_eq!(nice_step(0.3), 0.5);
        assert!((nice_step(0.012) - 0.02).abs() < 1e-7);
        assert_eq!(nice_step(1.0), 1.0);
    }
}

#[cfg(test)]
mod posing_tests {
    use glam::{Mat3, Vec3};
    use nalgebra::Vector3;

    use super::{GpuPose, SceneGeometry};
    use crate::render::renderer::Layers;
    use crate::render::scene::{
        BodyPose, ConnectionColoring, Plate, Role, Scene, SceneBody, SceneConnection,
    };

    fn rotation(r: [f64; 3]) -> Mat3 {
        let m = nalgebra::Rotation3::from_scaled_axis(Vector3::from(r));
        let m = m.matrix();
        Mat3::from_cols_array(&std::array::from_fn(|k| m[(k % 3, k / 3)] as f32))
    }

    /// Two bodies and the ground: a body-to-body link, a grounded leg, and
    /// a connection naming a body that does not exist (it stays put).
    fn scene() -> Scene {
        let body = |name: &str, com: Vec3| SceneBody {
            name: name.into(),
            com,
            plates: vec![
                Plate {
                    center: com + Vec3::new(0.0, 0.0, 0.05),
                    half_u: Vec3::new(0.3, 0.0, 0.0),
                    half_v: Vec3::new(0.0, 0.2, 0.0),
                },
                Plate {
                    center: com + Vec3::new(0.3, 0.0, 0.0),
                    half_u: Vec3::new(0.0, 0.2, 0.0),
                    half_v: Vec3::new(0.0, 0.0, 0.05),
                },
            ],
            from_inertia: false,
        };
        let conn = |a: Option<usize>, b: Option<usize>, p: Vec3| SceneConnection {
            name: "c".into(),
            body_a: a,
            body_b: b,
            point: p,
            role: Role::Mount,
        };
        Scene {
            name: "posed".into(),
            bodies: vec![
                body("a", Vec3::new(0.1, -0.2, 0.3)),
                body("b", Vec3::new(1.0, 0.5, 0.8)),
            ],
            connections: vec![
                conn(Some(0), Some(1), Vec3::new(0.6, 0.1, 0.55)),
                conn(Some(1), None, Vec3::new(1.2, 0.6, 0.7)),
                conn(Some(7), Some(0), Vec3::new(0.0, 0.0, 0.2)),
            ],
            bounds_min: Vec3::new(-0.5, -0.5, 0.0),
            bounds_max: Vec3::new(1.5, 1.0, 1.0),
            ground_z: -0.2,
            displacement_cache: Default::default(),
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 2e-6
    }

    /// The shader's `origin + R · local` on the uploaded data puts every
    /// plate corner, normal, outline and connection end where
    /// [`BodyPose::apply`] (the CPU path it replaced) puts it, for large
    /// rotations.
    #[test]
    fn pose_slots_place_points_where_body_pose_applies() {
        let scene = scene();
        let poses = vec![
            BodyPose {
                com: scene.bodies[0].com,
                translation: Vec3::new(0.05, -0.02, 0.1),
                rotation: rotation([0.4, -0.9, 0.3]),
            },
            BodyPose {
                com: scene.bodies[1].com,
                translation: Vec3::new(-0.1, 0.0, 0.03),
                rotation: rotation([-1.2, 0.2, 0.7]),
            },
        ];
        let slots = GpuPose::slots(&poses);
        assert_eq!(slots.len(), 3);
        let layers = Layers {
            grid: false,
            ghost: false,
            gizmo: false,
            ground_links: false,
            ..Layers::default()
        };
        let g = SceneGeometry::build(&scene, ConnectionColoring::Role, &layers, true);
        let place = |slot: u32, p: [f32; 3]| slots[slot as usize].place(Vec3::from(p));
        let mut tri = g.triangles.iter();
        let mut outline = g.lines.iter();
        for (b, pose) in scene.bodies.iter().zip(&poses) {
            for p in &b.plates {
                let k = p.corners();
                let n = pose.rotate(p.half_u.cross(p.half_v)).normalize_or_zero();
                for idx in [0, 1, 2, 0, 2, 3] {
                    let v = tri.next().expect("a vertex per corner");
                    assert!(close(place(v.slot, v.pos), pose.apply(k[idx])));
                    let got = slots[v.slot as usize].place(Vec3::from(v.normal))
                        - slots[v.slot as usize].place(Vec3::ZERO);
                    assert!(close(got, n), "{got} vs {n}");
                }
                for e in 0..4 {
                    let l = outline.next().expect("four edges per plate");
                    assert!(close(place(l.slot0, l.p0), pose.apply(k[e])));
                    assert!(close(place(l.slot1, l.p1), pose.apply(k[(e + 1) % 4])));
                }
            }
        }
        assert!(tri.next().is_none());
        let conns = &g.lines[g.connection_lines.clone()];
        assert_eq!(conns.len(), 5 * scene.connections.len());
        for (c, inst) in scene.connections.iter().zip(conns.chunks(5)) {
            let end = |side: Option<usize>| match side.and_then(|i| poses.get(i)) {
                Some(pose) => pose.apply(c.point),
                None => c.point,
            };
            let (a, b) = (end(c.body_a), end(c.body_b));
            assert!(close(place(inst[0].slot0, inst[0].p0), a));
            assert!(close(place(inst[0].slot1, inst[0].p1), b));
            for m in &inst[1..] {
                let p = place(m.slot0, m.p0);
                assert!(close(p, place(m.slot1, m.p1)), "a marker is a point");
                assert!(close(p, a) || close(p, b));
            }
        }
    }
}

#[cfg(test)]
mod scale_tests {
    use super::{SceneGeometry, MARKERS_UP_TO};
    use crate::render::renderer::Layers;
    use crate::render::scene::{ConnectionColoring, Role, Scene, SceneConnection};
    use glam::Vec3;

    fn with_connections(count: usize) -> Scene {
        let c = SceneConnection {
            name: "c".into(),
            body_a: None,
            body_b: None,
            point: Vec3::ZERO,
            role: Role::Mount,
        };
        Scene {
            name: "many".into(),
            bodies: Vec::new(),
            connections: vec![c; count],
            bounds_min: Vec3::splat(-1.0),
            bounds_max: Vec3::splat(1.0),
            ground_z: -1.0,
            displacement_cache: Default::default(),
        }
    }

    /// Up to the limit each connection is a line and four marker dots;
    /// above it, the line alone.
    #[test]
    fn markers_are_left_out_above_the_limit() {
        let layers = Layers {
            ground_links: false,
            ..Layers::default()
        };
        for (count, per) in [(MARKERS_UP_TO, 5), (MARKERS_UP_TO + 1, 1)] {
            let g = SceneGeometry::build(
                &with_connections(count),
                ConnectionColoring::Role,
                &layers,
                true,
            );
            assert_eq!(g.connection_lines.len(), per * count);
        }
    }
}

#[cfg(test)]
mod layout_tests {
    use super::{GpuPose, LineInstance, MeshVertex};

    /// The vertex layouts in `renderer.rs` read these structs with tightly
    /// packed attributes: no hidden padding allowed.
    #[test]
    fn vertex_structs_are_tightly_packed() {
        assert_eq!(std::mem::size_of::<MeshVertex>(), 4 * (3 + 1 + 3 + 1 + 4));
        assert_eq!(
            std::mem::size_of::<LineInstance>(),
            4 * (3 + 1 + 3 + 1 + 4 + 1 + 1 + 1 + 1)
        );
        // std430 `struct Pose { c0, c1, c2, origin: vec4<f32> }`.
        assert_eq!(std::mem::size_of::<GpuPose>(), 4 * 16);
    }
}

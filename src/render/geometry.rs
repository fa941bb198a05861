//! CPU-side geometry of one frame: plate triangles, and every line (outlines,
//! ghost, grid, connections, markers, gizmo) as screen-space-wide segments.
//! Models have tens of bodies, so the whole frame is rebuilt each `prepare`.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::colors::{self, Rgba};
use super::renderer::Layers;
use super::scene::{BodyPose, ConnectionColoring, Scene};

/// A plate vertex: position (m), normal, colour, and the body's depth layer
/// (a tiny pull towards the eye that settles coplanar plates of two bodies).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct MeshVertex {
    pub pos: [f32; 3],
    pub layer: f32,
    pub normal: [f32; 3],
    pub color: [f32; 4],
}

/// Kind of a line instance: a segment in the world.
pub(crate) const KIND_WORLD: f32 = 0.0;
/// Kind of a line instance: a gizmo axis (direction vectors, drawn in a corner).
pub(crate) const KIND_GIZMO: f32 = 1.0;

/// A line segment expanded to a quad in the vertex shader: `p0`, `p1` (m),
/// width in logical pixels (× pixels-per-point), kind, colour, depth layer.
/// A zero-length segment is a square marker `width` wide.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct LineInstance {
    pub p0: [f32; 3],
    pub width_px: f32,
    pub p1: [f32; 3],
    pub kind: f32,
    pub color: [f32; 4],
    pub layer: f32,
    pub _pad: [f32; 3],
}

/// The frame's geometry.
#[derive(Debug, Default)]
pub(crate) struct FrameGeometry {
    pub triangles: Vec<MeshVertex>,
    pub lines: Vec<LineInstance>,
    /// The instances of connection lines and markers (drawn again as x-ray).
    pub connection_lines: std::ops::Range<usize>,
}

/// Line widths, logical px.
const OUTLINE_PX: f32 = 1.6;
const GHOST_PX: f32 = 1.0;
const GRID_PX: f32 = 1.0;
const CONNECTION_PX: f32 = 2.5;
const MARKER_PX: f32 = 7.0;
const MARKER_EDGE_PX: f32 = 9.5;
const GIZMO_PX: f32 = 2.5;

impl FrameGeometry {
    fn line(&mut self, p0: Vec3, p1: Vec3, width_px: f32, color: Rgba, layer: f32, kind: f32) {
        self.lines.push(LineInstance {
            p0: p0.to_array(),
            width_px,
            p1: p1.to_array(),
            kind,
            color,
            layer,
            _pad: [0.0; 3],
        });
    }

    /// Builds the frame: `poses` from [`Scene::poses`], colours already in
    /// the target's space (`srgb` = convert to linear).
    pub fn build(
        scene: &Scene,
        poses: &[BodyPose],
        coloring: ConnectionColoring<'_>,
        layers: &Layers,
        srgb: bool,
    ) -> Self {
        let c = |x: Rgba| colors::for_target(x, srgb);
        let mut g = FrameGeometry::default();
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
        for (i, (b, pose)) in scene.bodies.iter().zip(poses).enumerate() {
            let layer = 1.0 + i as f32;
            let fill = c(colors::body_fill(i));
            let edge = c(colors::body_edge(i));
            for p in &b.plates {
                let k = p.corners().map(|x| pose.apply(x));
                let n = pose.rotate(p.half_u.cross(p.half_v)).normalize_or_zero();
                for idx in [0, 1, 2, 0, 2, 3] {
                    g.triangles.push(MeshVertex {
                        pos: k[idx].to_array(),
                        layer,
                        normal: n.to_array(),
                        color: fill,
                    });
                }
                for e in 0..4 {
                    g.line(k[e], k[(e + 1) % 4], OUTLINE_PX, edge, layer, KIND_WORLD);
                }
            }
        }
        if layers.connections {
            g.connections(scene, poses, coloring, layers.ground_links, srgb);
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
        poses: &[BodyPose],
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
            let end = |side: Option<usize>| match side.and_then(|i| poses.get(i)) {
                Some(pose) => pose.apply(conn.point),
                None => conn.point,
            };
            let (a, b) = (end(conn.body_a), end(conn.body_b));
            self.line(a, b, width, color, top, KIND_WORLD);
            // The ground end first, so that at rest the body's marker is on top.
            let ends = if conn.body_a.is_none() {
                [(a, conn.body_a), (b, conn.body_b)]
            } else {
                [(b, conn.body_b), (a, conn.body_a)]
            };
            for (p, side) in ends {
                let edge_px = MARKER_EDGE_PX + (width - CONNECTION_PX);
                let fill_px = MARKER_PX + (width - CONNECTION_PX);
                self.line(p, p, edge_px, c(colors::MARKER_EDGE), top, KIND_WORLD);
                let fill = if side.is_none() {
                    c(colors::GROUND_END)
                } else {
                    color
                };
                self.line(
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
mod layout_tests {
    use super::{LineInstance, MeshVertex};

    /// The vertex layouts in `renderer.rs` read these structs with tightly
    /// packed attributes: no hidden padding allowed.
    #[test]
    fn vertex_structs_are_tightly_packed() {
        assert_eq!(std::mem::size_of::<MeshVertex>(), 4 * (3 + 1 + 3 + 4));
        assert_eq!(
            std::mem::size_of::<LineInstance>(),
            4 * (3 + 1 + 3 + 1 + 4 + 1 + 3)
        );
    }
}

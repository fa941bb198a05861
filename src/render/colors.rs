//! The colours of the 3D view, as sRGB 8-bit triples, and the colour map for
//! a per-connection scalar (strain-energy fraction).
//!
//! Colours are written in sRGB because that is how people pick them; the
//! renderer converts to linear when its target format is an sRGB one, so a
//! picture looks the same in a `*Srgb` swap chain, an egui viewport and the
//! offscreen PNG.

use super::scene::Role;

/// An sRGB colour with straight alpha, each channel 0..=1.
pub type Rgba = [f32; 4];

/// sRGB bytes to an [`Rgba`] with this alpha.
pub const fn rgb(r: u8, g: u8, b: u8, a: f32) -> Rgba {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, a]
}

/// Clear colour behind everything: a light grey that prints well.
pub const BACKGROUND: Rgba = rgb(244, 245, 247, 1.0);
/// Ground grid, minor lines.
pub const GRID: Rgba = rgb(200, 205, 212, 1.0);
/// Ground grid, the lines through x = 0 and y = 0.
pub const GRID_AXIS: Rgba = rgb(160, 167, 177, 1.0);
/// Undeformed outlines (the ghost).
pub const GHOST: Rgba = rgb(120, 128, 140, 0.45);
/// Outline of a marker, and the dark part of a ground anchor.
pub const MARKER_EDGE: Rgba = rgb(40, 44, 52, 1.0);
/// Fill of the fixed-ground end of a connection.
pub const GROUND_END: Rgba = rgb(235, 236, 238, 1.0);
/// The drop line from a grounded connection down to the grid.
pub const GROUND_LINK: Rgba = rgb(120, 128, 140, 0.55);
/// Gizmo axes x, y, z.
pub const AXES: [Rgba; 3] = [
    rgb(214, 39, 40, 1.0),
    rgb(44, 160, 44, 1.0),
    rgb(31, 119, 180, 1.0),
];

/// Body fills, cycled by body index: muted so that connections stand out.
pub const BODY_FILLS: [Rgba; 6] = [
    rgb(140, 170, 204, 1.0),
    rgb(204, 180, 133, 1.0),
    rgb(153, 191, 153, 1.0),
    rgb(199, 153, 166, 1.0),
    rgb(173, 163, 209, 1.0),
    rgb(158, 196, 199, 1.0),
];

/// The fill of body `i`.
pub fn body_fill(i: usize) -> Rgba {
    BODY_FILLS[i % BODY_FILLS.len()]
}

/// The outline of a body: its fill darkened to 40 %.
pub fn body_edge(i: usize) -> Rgba {
    let c = body_fill(i);
    [c[0] * 0.4, c[1] * 0.4, c[2] * 0.4, 1.0]
}

/// The colour of a connection role.
pub fn role_color(role: Role) -> Rgba {
    match role {
        Role::Isolator => rgb(42, 157, 143, 1.0),
        Role::Mount => rgb(231, 111, 81, 1.0),
        Role::Stage => rgb(123, 97, 255, 1.0),
        Role::Bearing => rgb(29, 112, 184, 1.0),
        Role::Guide => rgb(194, 24, 91, 1.0),
        Role::Other => rgb(85, 85, 85, 1.0),
    }
}

/// Stops of the scalar colour map (0 = cool grey, 1 = deep red), sRGB.
const SCALAR_STOPS: [Rgba; 4] = [
    rgb(150, 160, 175, 1.0),
    rgb(253, 204, 92, 1.0),
    rgb(240, 110, 40, 1.0),
    rgb(190, 10, 30, 1.0),
];

/// The colour of a scalar in [0, 1] (clamped; NaN reads as 0).
pub fn scalar_color(s: f64) -> Rgba {
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0) as f32
    } else {
        0.0
    };
    let n = (SCALAR_STOPS.len() - 1) as f32;
    let x = s * n;
    let i = (x.floor() as usize).min(SCALAR_STOPS.len() - 2);
    let t = x - i as f32;
    let (a, b) = (SCALAR_STOPS[i], SCALAR_STOPS[i + 1]);
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
        1.0,
    ]
}

/// An [`Rgba`] as sRGB bytes.
pub fn to_bytes(c: Rgba) -> [u8; 4] {
    c.map(|x| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

/// sRGB → linear for one channel (IEC 61966-2-1).
pub fn srgb_to_linear(x: f32) -> f32 {
    if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// The colour as the target wants it: linear channels for an sRGB target.
pub fn for_target(c: Rgba, srgb_target: bool) -> Rgba {
    if srgb_target {
        [
            srgb_to_linear(c[0]),
            srgb_to_linear(c[1]),
            srgb_to_linear(c[2]),
            c[3],
        ]
    } else {
        c
    }
}

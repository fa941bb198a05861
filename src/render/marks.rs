//! Marks drawn onto a rendered image after readback: thick anti-aliased
//! segments, discs and rings, in image pixels (y down). Used for the
//! measured motion at the sensors in exported pictures, where the 3D
//! renderer has no notion of a test.

use image::RgbaImage;

/// Blends `color` into the pixel at (x, y) with coverage `a` in [0, 1].
fn blend(img: &mut RgbaImage, x: i64, y: i64, color: [u8; 4], a: f32) {
    if x < 0 || y < 0 || x >= img.width() as i64 || y >= img.height() as i64 || a <= 0.0 {
        return;
    }
    let a = a.min(1.0) * color[3] as f32 / 255.0;
    let p = img.get_pixel_mut(x as u32, y as u32);
    for (dst, src) in p.0.iter_mut().zip(color).take(3) {
        *dst = (src as f32 * a + *dst as f32 * (1.0 - a)).round() as u8;
    }
}

/// Paints every pixel whose centre is within the box around the mark with
/// the coverage `cover(distance field)` gives it.
fn paint(
    img: &mut RgbaImage,
    lo: [f32; 2],
    hi: [f32; 2],
    color: [u8; 4],
    dist: impl Fn(f32, f32) -> f32,
) {
    let (x0, y0) = (lo[0].floor() as i64 - 1, lo[1].floor() as i64 - 1);
    let (x1, y1) = (hi[0].ceil() as i64 + 1, hi[1].ceil() as i64 + 1);
    let w = img.width() as i64;
    let h = img.height() as i64;
    for y in y0.max(0)..=y1.min(h - 1) {
        for x in x0.max(0)..=x1.min(w - 1) {
            let d = dist(x as f32 + 0.5, y as f32 + 0.5);
            blend(img, x, y, color, 0.5 - d);
        }
    }
}

/// A segment from `a` to `b`, `width` px wide.
pub fn segment(img: &mut RgbaImage, a: [f32; 2], b: [f32; 2], width: f32, color: [u8; 4]) {
    let r = 0.5 * width;
    let lo = [a[0].min(b[0]) - r, a[1].min(b[1]) - r];
    let hi = [a[0].max(b[0]) + r, a[1].max(b[1]) + r];
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = (dx * dx + dy * dy).max(1e-12);
    paint(img, lo, hi, color, |x, y| {
        let t = (((x - a[0]) * dx + (y - a[1]) * dy) / len2).clamp(0.0, 1.0);
        let (px, py) = (a[0] + t * dx - x, a[1] + t * dy - y);
        (px * px + py * py).sqrt() - r
    });
}

/// A filled disc of radius `r` px.
pub fn disc(img: &mut RgbaImage, c: [f32; 2], r: f32, color: [u8; 4]) {
    paint(
        img,
        [c[0] - r, c[1] - r],
        [c[0] + r, c[1] + r],
        color,
        |x, y| ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() - r,
    );
}

/// A ring of radius `r` px and line `width` px.
pub fn ring(img: &mut RgbaImage, c: [f32; 2], r: f32, width: f32, color: [u8; 4]) {
    let o = r + width;
    paint(
        img,
        [c[0] - o, c[1] - o],
        [c[0] + o, c[1] + o],
        color,
        |x, y| (((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() - r).abs() - 0.5 * width,
    );
}

/// An arrow from `a` to `b` with a head of `head` px.
pub fn arrow(img: &mut RgbaImage, a: [f32; 2], b: [f32; 2], width: f32, head: f32, color: [u8; 4]) {
    segment(img, a, b, width, color);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return;
    }
    let (ux, uy) = (dx / len, dy / len);
    let h = head.min(0.5 * len);
    for s in [-1.0f32, 1.0] {
        // Back along the shaft and out to either side.
        let tip = [
            b[0] - h * ux - s * 0.5 * h * uy,
            b[1] - h * uy + s * 0.5 * h * ux,
        ];
        segment(img, b, tip, width, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_covers_its_pixels_and_nothing_far() {
        let mut img = RgbaImage::from_pixel(40, 20, image::Rgba([255, 255, 255, 255]));
        segment(&mut img, [5.0, 10.0], [35.0, 10.0], 3.0, [0, 0, 0, 255]);
        assert_eq!(img.get_pixel(20, 10).0[0], 0);
        assert_eq!(img.get_pixel(20, 2).0[0], 255);
        disc(&mut img, [10.0, 5.0], 2.0, [255, 0, 0, 255]);
        assert_eq!(img.get_pixel(10, 5).0, [255, 0, 0, 255]);
        ring(&mut img, [30.0, 5.0], 3.0, 1.0, [0, 0, 255, 255]);
        assert_eq!(
            img.get_pixel(30, 5).0,
            [255, 255, 255, 255],
            "a ring is hollow"
        );
    }
}

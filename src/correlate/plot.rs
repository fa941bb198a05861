//! The correlation as a picture (PNG, `gui` feature): the MAC matrix as a
//! heat map (rows = measured modes, columns = the model's elastic modes up
//! to a little past the measured band; white 0 → dark blue 1, counted
//! pairs outlined in red) beside a scatter of measured against model
//! frequency of the pairs (filled = counted) with the diagonal `f_model =
//! f_measured` and ±5 % lines. Text is a tiny embedded 3×5 bitmap font.

use std::path::Path;

use image::{Rgb, RgbImage};

use super::{CorrelateError, Correlation};

const W: u32 = 960;
const H: u32 = 480;
const BG: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([30, 30, 30]);
const GRID: Rgb<u8> = Rgb([200, 200, 200]);
const RED: Rgb<u8> = Rgb([210, 40, 40]);

/// 3×5 glyphs, rows top to bottom, bits left to right.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        'M' => [5, 7, 7, 5, 5],
        'A' => [2, 5, 7, 5, 5],
        'C' => [7, 4, 4, 4, 7],
        'H' => [5, 5, 7, 5, 5],
        'Z' => [7, 1, 2, 4, 7],
        'E' => [7, 4, 6, 4, 7],
        'S' => [7, 4, 7, 1, 7],
        'O' => [7, 5, 5, 5, 7],
        'D' => [6, 5, 5, 5, 6],
        'L' => [4, 4, 4, 4, 7],
        _ => [0; 5],
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

fn text(img: &mut RgbImage, x: i64, y: i64, s: &str, scale: i64) {
    for (i, ch) in s.chars().enumerate() {
        let g = glyph(ch.to_ascii_uppercase());
        for (r, bits) in g.iter().enumerate() {
            for b in 0..3 {
                if bits & (4 >> b) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            put(
                                img,
                                x + (i as i64 * 4 + b) * scale + dx,
                                y + r as i64 * scale + dy,
                                INK,
                            );
                        }
                    }
                }
            }
        }
    }
}

fn rect(img: &mut RgbImage, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb<u8>) {
    for y in y0..y1 {
        for x in x0..x1 {
            put(img, x, y, c);
        }
    }
}

fn frame(img: &mut RgbImage, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb<u8>, t: i64) {
    rect(img, x0, y0, x1, y0 + t, c);
    rect(img, x0, y1 - t, x1, y1, c);
    rect(img, x0, y0, x0 + t, y1, c);
    rect(img, x1 - t, y0, x1, y1, c);
}

fn line(img: &mut RgbImage, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: Rgb<u8>) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for i in 0..=n {
        let t = i as f64 / n as f64;
        put(
            img,
            (x0 + t * (x1 - x0)).round() as i64,
            (y0 + t * (y1 - y0)).round() as i64,
            c,
        );
    }
}

fn heat(v: f64) -> Rgb<u8> {
    let v = v.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * v).round() as u8;
    Rgb([lerp(255.0, 8.0), lerp(255.0, 48.0), lerp(255.0, 107.0)])
}

/// Draws the picture.
pub fn render(corr: &Correlation) -> RgbImage {
    let mut img = RgbImage::from_pixel(W, H, BG);
    // Heat map: columns up to the last paired model mode, or a little past the band.
    let f_hi = corr.measured_hz.iter().copied().fold(0.0, f64::max) * 1.3;
    let last_pair = corr.pairs.iter().map(|p| p.model_mode).max().unwrap_or(0);
    let cols: Vec<usize> = (0..corr.model_modes.len())
        .filter(|&j| {
            corr.model_modes[j].frequency_hz <= f_hi || corr.model_modes[j].index <= last_pair
        })
        .collect();
    let (x0, y0, side) = (40i64, 50i64, 400i64);
    text(&mut img, x0, 20, "MAC", 3);
    let nr = corr.mac.len().max(1) as i64;
    let nc = cols.len().max(1) as i64;
    let (cw, ch) = (side / nc, side / nr);
    for (i, row) in corr.mac.iter().enumerate() {
        for (k, &j) in cols.iter().enumerate() {
            let (x, y) = (x0 + k as i64 * cw, y0 + i as i64 * ch);
            rect(&mut img, x, y, x + cw, y + ch, heat(row[j]));
        }
    }
    for p in corr.counted() {
        if let Some(k) = cols
            .iter()
            .position(|&j| corr.model_modes[j].index == p.model_mode)
        {
            let (x, y) = (x0 + k as i64 * cw, y0 + p.measured as i64 * ch);
            frame(&mut img, x, y, x + cw, y + ch, RED, 2);
        }
    }
    frame(
        &mut img,
        x0 - 1,
        y0 - 1,
        x0 + nc * cw + 1,
        y0 + nr * ch + 1,
        INK,
        1,
    );
    // Colour bar.
    for y in 0..side {
        let v = 1.0 - y as f64 / side as f64;
        rect(
            &mut img,
            x0 + side + 12,
            y0 + y,
            x0 + side + 24,
            y0 + y + 1,
            heat(v),
        );
    }
    text(&mut img, x0 + side + 28, y0, "1", 2);
    text(&mut img, x0 + side + 28, y0 + side - 10, "0", 2);
    // Scatter.
    let (sx0, sy0, sw) = (530i64, 50i64, 400i64);
    text(&mut img, sx0, 20, "HZ", 3);
    let mut lo = f64::INFINITY;
    let mut hi: f64 = 0.0;
    for p in &corr.pairs {
        lo = lo.min(p.measured_hz.min(p.model_hz));
        hi = hi.max(p.measured_hz.max(p.model_hz));
    }
    if !lo.is_finite() || hi <= 0.0 {
        lo = 1.0;
        hi = 10.0;
    }
    let (llo, lhi) = ((lo * 0.8).ln(), (hi * 1.25).ln());
    let map = |f: f64| (f.ln() - llo) / (lhi - llo);
    let px = |f: f64| sx0 as f64 + map(f) * sw as f64;
    let py = |f: f64| (sy0 + sw) as f64 - map(f) * sw as f64;
    frame(&mut img, sx0, sy0, sx0 + sw, sy0 + sw, INK, 1);
    let (a, b) = (lo * 0.8, hi * 1.25);
    for k in [0.95, 1.05] {
        line(&mut img, (px(a), py(a * k)), (px(b / k), py(b)), GRID);
    }
    line(&mut img, (px(a), py(a)), (px(b), py(b)), INK);
    for p in &corr.pairs {
        let (x, y) = (
            px(p.measured_hz).round() as i64,
            py(p.model_hz).round() as i64,
        );
        if p.counted {
            rect(&mut img, x - 4, y - 4, x + 5, y + 5, heat(p.mac.max(0.5)));
            frame(&mut img, x - 5, y - 5, x + 6, y + 6, INK, 1);
        } else {
            frame(&mut img, x - 5, y - 5, x + 6, y + 6, RED, 2);
        }
    }
    text(&mut img, sx0, sy0 + sw + 8, &format!("{lo:.1}"), 2);
    text(
        &mut img,
        sx0 + sw - 60,
        sy0 + sw + 8,
        &format!("{hi:.1}"),
        2,
    );
    if let (Some(f), Some(m)) = (corr.gap.freq_rel_rms, corr.gap.mac_mean) {
        text(
            &mut img,
            x0,
            H as i64 - 20,
            &format!("{:.2} {:.3}", 100.0 * f, m),
            2,
        );
    }
    img
}

/// Draws the picture and writes it as PNG.
pub fn write_png(corr: &Correlation, path: &Path) -> Result<(), CorrelateError> {
    let img = render(corr);
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| CorrelateError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    crate::model::write_atomic(path, &bytes).map_err(|e| CorrelateError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

//! ASCII writer for datasets 151, 164, 2420 (coordinate systems, when nodes
//! use any), 15 (or 2411), 82, 55 and 58, in the column layouts pyuff and
//! the I-DEAS format description use. Values are converted back to the units
//! of the file's dataset 164 (SI when there is none). Dataset 58 keeps its
//! precision: single precision is written `E13.5` when that is lossless for
//! every value (as for data read from an ASCII file), otherwise the function
//! is promoted to double precision (`E20.12`, 13 significant digits).

use std::fmt::Write as _;
use std::io::Write;

use super::error::UffError;
use super::lexer;
use super::model::{Function, ModeShape, Precision, Spacing, UffFile};
use super::units::{self, Units};

/// Which dataset carries the nodes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum NodeDataset {
    /// Dataset 15 when `E13.5` (6 significant digits) reproduces every
    /// coordinate, else dataset 2411.
    #[default]
    Auto,
    /// Dataset 15 (`4I10,1P3E13.5`): 6 significant digits.
    Dataset15,
    /// Dataset 2411 (`4I10` + `1P3D25.16`): 17 significant digits.
    Dataset2411,
}

/// Options of [`write_with`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// Dataset used for the nodes.
    pub nodes: NodeDataset,
}

/// Fortran `1PEw.d`: one digit before the point, `d` after, two-digit (or
/// three-digit) signed exponent, right-justified in `width` columns.
pub(crate) fn fmt_e(v: f64, decimals: usize, width: usize, exp_char: char) -> String {
    let s = if v.is_finite() {
        let raw = format!("{v:.decimals$e}");
        let (mant, exp) = raw.split_once('e').unwrap_or((raw.as_str(), "0"));
        let e: i32 = exp.parse().unwrap_or(0);
        let sign = if e < 0 { '-' } else { '+' };
        let full = format!("{mant}{exp_char}{sign}{:02}", e.unsigned_abs());
        if e.unsigned_abs() >= 100 && full.len() >= width {
            format!("{mant}{sign}{:02}", e.unsigned_abs())
        } else {
            full
        }
    } else if v.is_nan() {
        "NaN".to_string()
    } else if v > 0.0 {
        "Infinity".to_string()
    } else {
        "-Infinity".to_string()
    };
    format!("{s:>width$}")
}

/// Text in exactly `width` bytes: truncated at a character boundary, padded.
fn fixed_text(s: &str, width: usize) -> String {
    let mut end = s.len().min(width);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    let t = &s[..end];
    format!("{t}{}", " ".repeat(width - t.len()))
}

fn or_none(s: &str) -> &str {
    if s.trim().is_empty() {
        "NONE"
    } else {
        s
    }
}

fn open(out: &mut String, n: u32) {
    let _ = writeln!(out, "{:>6}\n{:>6}{:74}", -1, n, "");
}

fn close(out: &mut String) {
    let _ = writeln!(out, "{:>6}", -1);
}

/// `E13.5` when it reproduces `v`, else `1PE13.6` (7 digits, still 13
/// columns; negative values then touch their left neighbour, as some test
/// systems write them: fixed-column readers such as pyuff read them).
fn fmt_13(v: f64) -> String {
    let s = fmt_e(v, 5, 13, 'E');
    if single_is_lossless(&[v]) {
        s
    } else {
        fmt_e(v, 6, 13, 'E')
    }
}

/// Writes `E13` values six to a line (datasets 55).
fn rows_13(out: &mut String, vals: &[f64]) {
    for chunk in vals.chunks(6) {
        for v in chunk {
            out.push_str(&fmt_13(*v));
        }
        out.push('\n');
    }
}

/// Writes reals `per_line` to a line with the given column formats (cycled).
fn rows(out: &mut String, vals: &[f64], fmts: &[(usize, usize)]) {
    for chunk in vals.chunks(fmts.len().max(1)) {
        for (v, &(w, d)) in chunk.iter().zip(fmts) {
            out.push_str(&fmt_e(*v, d, w, 'E'));
        }
        out.push('\n');
    }
}

fn write_151(out: &mut String, f: &UffFile) {
    let Some(h) = &f.header else { return };
    open(out, 151);
    for l in [
        &h.model_name,
        &h.description,
        &h.db_program,
        &h.db_created,
        &h.db_saved,
        &h.uff_program,
        &h.uff_written,
    ] {
        let _ = writeln!(out, "{}", if l.is_empty() { " " } else { l.as_str() });
    }
    close(out);
}

fn write_164(out: &mut String, u: &Units) {
    open(out, 164);
    let _ = writeln!(
        out,
        "{:>10}{}{:>10}",
        u.code,
        fixed_text(&u.description, 20),
        u.temperature_mode
    );
    for (i, v) in [
        u.length_factor,
        u.force_factor,
        u.temperature_factor,
        u.temperature_offset,
    ]
    .iter()
    .enumerate()
    {
        out.push_str(&fmt_e(*v, 16, 25, 'D'));
        if i == 2 || i == 3 {
            out.push('\n');
        }
    }
    close(out);
}

fn write_2420(out: &mut String, f: &UffFile, len: f64) {
    let used: Vec<i64> = f
        .nodes
        .iter()
        .map(|n| n.displacement_cs)
        .filter(|&c| c != 0)
        .collect();
    let systems: Vec<_> = f
        .coordinate_systems
        .iter()
        .filter(|c| used.contains(&c.id))
        .collect();
    if systems.is_empty() {
        return;
    }
    open(out, 2420);
    let _ = writeln!(
        out,
        "{:>10}\n{}",
        1,
        or_none(f.header.as_ref().map_or("", |h| &h.model_name))
    );
    for cs in systems {
        let _ = writeln!(
            out,
            "{:>10}{:>10}{:>10}\n{}",
            cs.id,
            cs.kind.code(),
            cs.color,
            or_none(&cs.name)
        );
        let origin = cs.origin_m.map(|v| v * len);
        for row in [cs.axes[0], cs.axes[1], cs.axes[2], origin] {
            for v in row {
                out.push_str(&fmt_e(v, 16, 25, 'D'));
            }
            out.push('\n');
        }
    }
    close(out);
}

fn write_nodes(out: &mut String, f: &UffFile, len: f64, opts: &WriteOptions) {
    if f.nodes.is_empty() {
        return;
    }
    let as_2411 = match opts.nodes {
        NodeDataset::Dataset15 => false,
        NodeDataset::Dataset2411 => true,
        NodeDataset::Auto => !f
            .nodes
            .iter()
            .all(|n| single_is_lossless(&n.position_m.map(|v| v * len))),
    };
    open(out, if as_2411 { 2411 } else { 15 });
    for n in &f.nodes {
        let p = n.position_m.map(|v| v * len);
        if as_2411 {
            let _ = writeln!(
                out,
                "{:>10}{:>10}{:>10}{:>10}",
                n.id, 0, n.displacement_cs, n.color
            );
            rows(out, &p, &[(25, 16); 3]);
        } else {
            let _ = write!(
                out,
                "{:>10}{:>10}{:>10}{:>10}",
                n.id, 0, n.displacement_cs, n.color
            );
            rows(out, &p, &[(13, 5); 3]);
        }
    }
    close(out);
}

fn write_82(out: &mut String, f: &UffFile) {
    for t in &f.trace_lines {
        open(out, 82);
        let _ = writeln!(
            out,
            "{:>10}{:>10}{:>10}\n{}",
            t.id,
            t.nodes.len(),
            t.color,
            or_none(&t.description)
        );
        for chunk in t.nodes.chunks(8) {
            for n in chunk {
                let _ = write!(out, "{n:>10}");
            }
            out.push('\n');
        }
        close(out);
    }
}

fn write_55(out: &mut String, m: &ModeShape, index: usize) -> Result<(), UffError> {
    let complex = m.is_complex();
    for v in &m.values {
        let ok_im = v.im.as_ref().map_or(!complex, |im| im.len() == v.re.len());
        if v.re.len() != m.dof_per_node || !ok_im {
            return Err(UffError::Invalid(format!(
                "mode shape {} node {}: {} values for {} DOFs per node",
                index + 1,
                v.node,
                v.re.len(),
                m.dof_per_node
            )));
        }
    }
    open(out, 55);
    for l in &m.id_lines {
        let _ = writeln!(out, "{}", or_none(l));
    }
    let data_type = if complex { 5 } else { 2 };
    let _ = writeln!(
        out,
        "{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}",
        m.model_type,
        m.analysis_type,
        m.data_characteristic,
        m.specific_data_type,
        data_type,
        m.dof_per_node
    );
    let (ints, reals): (Vec<i64>, Vec<f64>) = match m.analysis_type {
        2 => (
            vec![m.load_case, m.mode_number],
            vec![
                m.frequency_hz,
                m.modal_mass.unwrap_or(0.0),
                m.damping_ratio,
                m.hysteretic_damping,
            ],
        ),
        3 | 7 => {
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let z = m.damping_ratio;
            let lam = m.eigenvalue.unwrap_or_else(|| {
                nalgebra::Complex::new(-z * w, w * (1.0 - z * z).max(0.0).sqrt())
            });
            let a = m.modal_a.unwrap_or_default();
            let b = m.modal_b.unwrap_or_default();
            (
                vec![m.load_case, m.mode_number],
                vec![lam.re, lam.im, a.re, a.im, b.re, b.im],
            )
        }
        5 => (vec![m.load_case, m.mode_number], vec![m.frequency_hz]),
        1 | 6 => (vec![m.load_case], m.other_reals.clone()),
        _ => (vec![m.load_case, m.mode_number], m.other_reals.clone()),
    };
    let _ = write!(out, "{:>10}{:>10}", ints.len(), reals.len());
    for i in &ints {
        let _ = write!(out, "{i:>10}");
    }
    out.push('\n');
    rows_13(out, &reals);
    for v in &m.values {
        let _ = writeln!(out, "{:>10}", v.node);
        let vals: Vec<f64> = match &v.im {
            Some(im) => v.re.iter().zip(im).flat_map(|(r, i)| [*r, *i]).collect(),
            None => v.re.clone(),
        };
        rows_13(out, &vals);
    }
    close(out);
    Ok(())
}

/// True when `E13.5` reproduces every value (to 1e-13, allowing for a units round trip).
fn single_is_lossless(vals: &[f64]) -> bool {
    vals.iter().all(|&v| {
        let back = lexer::parse_f64(fmt_e(v, 5, 13, 'E').as_bytes()).unwrap_or(f64::NAN);
        back == v || (back - v).abs() <= 1e-13 * v.abs()
    })
}

fn write_58(out: &mut String, f: &Function, index: usize) -> Result<(), UffError> {
    let n = f.re.len();
    let bad_im = f.im.as_ref().is_some_and(|im| im.len() != n);
    let uneven = f.spacing == Spacing::Uneven;
    if bad_im || (uneven && f.x.len() != n) {
        return Err(UffError::Invalid(format!(
            "function {}: abscissa, real and imaginary parts differ in length",
            index + 1
        )));
    }
    let complex = f.im.is_some();
    let empty: Vec<f64> = Vec::new();
    let im = f.im.as_ref().unwrap_or(&empty);
    let single = f.precision == Precision::Single
        && single_is_lossless(&f.re)
        && single_is_lossless(im)
        && (!uneven || single_is_lossless(&f.x));
    let ord_type = match (complex, single) {
        (false, true) => 2,
        (false, false) => 4,
        (true, true) => 5,
        (true, false) => 6,
    };
    open(out, 58);
    for l in &f.id_lines {
        let _ = writeln!(out, "{}", or_none(l));
    }
    let _ = writeln!(
        out,
        "{:>5}{:>10}{:>5}{:>10} {}{:>10}{:>4} {}{:>10}{:>4}",
        f.function_type,
        f.function_id,
        f.version,
        f.load_case,
        fixed_text(or_none(&f.response.entity), 10),
        f.response.node,
        f.response.direction,
        fixed_text(or_none(&f.reference.entity), 10),
        f.reference.node,
        f.reference.direction
    );
    let (even, min, inc) = match f.spacing {
        Spacing::Even { min, increment } => (1, min, increment),
        Spacing::Uneven => (0, 0.0, 0.0),
    };
    let _ = writeln!(
        out,
        "{:>10}{:>10}{:>10}{}{}{}",
        ord_type,
        n,
        even,
        fmt_e(min, 5, 13, 'E'),
        fmt_e(inc, 5, 13, 'E'),
        fmt_e(f.z_axis_value, 5, 13, 'E')
    );
    for a in [
        &f.abscissa_axis,
        &f.ordinate_axis,
        &f.denominator_axis,
        &f.z_axis,
    ] {
        let _ = writeln!(
            out,
            "{:>10}{:>5}{:>5}{:>5} {} {}",
            a.specific_data_type,
            a.length_exp,
            a.force_exp,
            a.temperature_exp,
            fixed_text(or_none(&a.label), 20),
            fixed_text(or_none(&a.units_label), 20)
        );
    }
    let mut vals = Vec::with_capacity(n * 3);
    for (i, re) in f.re.iter().enumerate() {
        if uneven {
            vals.push(f.x[i]);
        }
        vals.push(*re);
        if let Some(v) = im.get(i) {
            vals.push(*v);
        }
    }
    let fmts: Vec<(usize, usize)> = match (single, uneven, complex) {
        (true, _, _) => vec![(13, 5); 6],
        (false, false, _) => vec![(20, 12); 4],
        (false, true, false) => vec![(13, 5), (20, 12), (13, 5), (20, 12)],
        (false, true, true) => vec![(13, 5), (20, 12), (20, 12)],
    };
    rows(out, &vals, &fmts);
    close(out);
    Ok(())
}

/// Writes `file` as ASCII UFF with default [`WriteOptions`].
pub fn write<W: Write>(file: &UffFile, w: W) -> Result<(), UffError> {
    write_with(file, w, &WriteOptions::default())
}

/// Writes `file` as ASCII UFF: 151, 164, 2420, 15 (or 2411), 82, 55, 58 in that order.
pub fn write_with<W: Write>(file: &UffFile, mut w: W, opts: &WriteOptions) -> Result<(), UffError> {
    let mut data = file.clone();
    let mut notes = Vec::new();
    let len = match &file.units {
        Some(u) => {
            units::scale_data(&mut data, u, false, &mut notes);
            u.length_factor
        }
        None => 1.0,
    };
    let mut out = String::new();
    write_151(&mut out, &data);
    if let Some(u) = &data.units {
        write_164(&mut out, u);
    }
    write_2420(&mut out, &data, len);
    write_nodes(&mut out, &data, len, opts);
    write_82(&mut out, &data);
    for (i, m) in data.mode_shapes.iter().enumerate() {
        write_55(&mut out, m, i)?;
    }
    for (i, f) in data.functions.iter().enumerate() {
        write_58(&mut out, f, i)?;
    }
    w.write_all(out.as_bytes()).map_err(UffError::Write)?;
    w.flush().map_err(UffError::Write)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_e_format() {
        assert_eq!(fmt_e(1.52588e-5, 5, 13, 'E'), "  1.52588E-05");
        assert_eq!(fmt_e(-273.15, 16, 25, 'D'), "  -2.7314999999999998D+02");
        assert_eq!(fmt_e(0.0, 12, 20, 'E'), "  0.000000000000E+00");
        assert_eq!(fmt_e(-1.5e-100, 5, 13, 'E'), " -1.50000-100");
        assert_eq!(
            lexer::parse_f64(fmt_e(-1.5e-100, 5, 13, 'E').as_bytes()),
            Some(-1.5e-100)
        );
        assert_eq!(fixed_text("g²/Hz", 3), "g²");
        assert_eq!(fixed_text("ab", 4), "ab  ");
    }
}

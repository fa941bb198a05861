//! Datasets 58 and 58b: functions at nodal DOFs. Records 1–5 ID lines, 6 the
//! DOF identification (`2(I5,I10),2(1X,10A1,I10,I4)`), 7 the data form
//! (`3I10,3E13.5`), 8–11 the axes (`I10,3I5,2(1X,20A1)`), 12 the data: ASCII
//! in one of eight layouts (`6E13.5` single precision, `4E20.12` double,
//! `2(E13.5,E20.12)` and `E13.5,2E20.12` for uneven double), or for 58b a
//! binary block of 4- or 8-byte IEEE reals in the byte order of its header.

use super::error::UffError;
use super::lexer;
use super::model::{AxisInfo, DofRef, Function, Precision, Spacing};
use super::reader::Block;

fn is_int(t: &[u8]) -> bool {
    lexer::parse_i64(t).is_some()
}

/// Record 6, by columns; by tokens when the columns do not hold integers.
fn record_6(b: &Block<'_>) -> Result<([i64; 4], DofRef, DofRef), UffError> {
    let l = b.line(5, "DOF identification (record 6)")?;
    let s = l.bytes;
    let col = |a: usize, w: usize| lexer::parse_i64(lexer::field(s, a, w));
    let blank_zero = |a: usize, w: usize| {
        if lexer::is_blank(lexer::field(s, a, w)) {
            Some(0)
        } else {
            col(a, w)
        }
    };
    if let (Some(ft), Some(id), Some(ver), Some(lc), Some(rn), Some(rd), Some(fn_), Some(fd)) = (
        col(0, 5),
        blank_zero(5, 10),
        blank_zero(15, 5),
        blank_zero(20, 10),
        blank_zero(41, 10),
        blank_zero(51, 4),
        blank_zero(66, 10),
        blank_zero(76, 4),
    ) {
        let rsp = DofRef {
            entity: lexer::field_text(s, 31, 10),
            node: rn,
            direction: rd,
        };
        let refr = DofRef {
            entity: lexer::field_text(s, 56, 10),
            node: fn_,
            direction: fd,
        };
        return Ok(([ft, id, ver, lc], rsp, refr));
    }
    // Token fallback: 4 integers, then name tokens and a node/direction pair, twice.
    let toks: Vec<&[u8]> = s
        .split(|c| c.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
        .collect();
    let bad = || b.err(l.number, "unreadable DOF identification (record 6)");
    if toks.len() < 4 || !toks[..4].iter().all(|t| is_int(t)) {
        return Err(bad());
    }
    let head = [0, 1, 2, 3].map(|k| lexer::parse_i64(toks[k]).unwrap_or(0));
    let mut k = 4;
    let mut dofs = Vec::new();
    for _ in 0..2 {
        let mut name = Vec::new();
        while k < toks.len() && !(k + 1 < toks.len() && is_int(toks[k]) && is_int(toks[k + 1])) {
            name.push(lexer::text(toks[k]));
            k += 1;
        }
        if k + 1 >= toks.len() {
            return Err(bad());
        }
        dofs.push(DofRef {
            entity: name.join(" "),
            node: lexer::parse_i64(toks[k]).unwrap_or(0),
            direction: lexer::parse_i64(toks[k + 1]).unwrap_or(0),
        });
        k += 2;
    }
    let refr = dofs.pop().ok_or_else(bad)?;
    let rsp = dofs.pop().ok_or_else(bad)?;
    Ok((head, rsp, refr))
}

/// Records 8 to 11.
fn axis(b: &Block<'_>, i: usize, what: &str) -> Result<AxisInfo, UffError> {
    let l = b.line(i, what)?;
    let s = l.bytes;
    let v = lexer::ints(lexer::field(s, 0, 25), &[10, 5, 5, 5])
        .filter(|v| v.len() == 4)
        .or_else(|| {
            let t: Vec<i64> = s
                .split(|c| c.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .take(4)
                .map_while(lexer::parse_i64)
                .collect();
            (t.len() == 4).then_some(t)
        })
        .ok_or_else(|| b.err(l.number, format!("unreadable {what}")))?;
    Ok(AxisInfo {
        specific_data_type: v[0],
        length_exp: v[1],
        force_exp: v[2],
        temperature_exp: v[3],
        label: lexer::field_text(s, 26, 20),
        units_label: lexer::field_text(s, 47, 20),
    })
}

fn int_of(b: &Block<'_>, line: usize, v: f64, what: &str) -> Result<i64, UffError> {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        Ok(v as i64)
    } else {
        Err(b.err(line, format!("{what} `{v}` is not an integer")))
    }
}

/// Parses one dataset 58 (ASCII) or 58b (binary).
pub(crate) fn parse_58(b: &Block<'_>, notes: &mut Vec<String>) -> Result<Function, UffError> {
    let id_lines = [0, 1, 2, 3, 4].map(|i| b.text(i));
    let ([function_type, function_id, version, load_case], response, reference) = record_6(b)?;
    let r7 = b.floats(6, &[10, 10, 10, 13, 13, 13], 5, "data form (record 7)")?;
    let l7 = b.line_no(6);
    let ord_type = int_of(b, l7, r7[0], "ordinate data type")?;
    let declared = int_of(b, l7, r7[1], "number of points")?;
    let even = int_of(b, l7, r7[2], "abscissa spacing")? == 1;
    let (x_min, x_inc, z_axis_value) = (r7[3], r7[4], r7.get(5).copied().unwrap_or(0.0));
    let (complex, precision) = match ord_type {
        2 => (false, Precision::Single),
        4 => (false, Precision::Double),
        5 => (true, Precision::Single),
        6 => (true, Precision::Double),
        t => return Err(b.err(l7, format!("ordinate data type {t} is not 2, 4, 5 or 6"))),
    };
    let abscissa_axis = axis(b, 7, "abscissa characteristics (record 8)")?;
    let ordinate_axis = axis(b, 8, "ordinate characteristics (record 9)")?;
    let denominator_axis = axis(b, 9, "denominator characteristics (record 10)")?;
    let z_axis = axis(b, 10, "z-axis characteristics (record 11)")?;
    let per_point = match (even, complex) {
        (true, false) => 1,
        (true, true) | (false, false) => 2,
        (false, true) => 3,
    };
    let mut binary_little_endian = None;
    let values: Vec<f64> = match b.binary {
        Some((layout, bytes)) => {
            if !matches!(layout.fp_format, 0 | 2) {
                return Err(b.err(
                    b.start_line + 1,
                    format!(
                        "58b floating-point format {} is not IEEE 754 (2)",
                        layout.fp_format
                    ),
                ));
            }
            let little = match layout.byte_order {
                1 => true,
                2 => false,
                o => {
                    return Err(b.err(
                        b.start_line + 1,
                        format!("58b byte order {o} is neither 1 nor 2"),
                    ))
                }
            };
            binary_little_endian = Some(little);
            let size = if precision == Precision::Single { 4 } else { 8 };
            let spare = bytes.len() % size;
            if spare > 0 {
                notes.push(format!(
                    "dataset 58b at line {}: {spare} trailing byte(s) ignored",
                    b.start_line
                ));
            }
            bytes
                .chunks_exact(size)
                .map(|c| match (size, little) {
                    (4, true) => f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
                    (4, false) => f64::from(f32::from_be_bytes([c[0], c[1], c[2], c[3]])),
                    (_, true) => {
                        f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
                    }
                    (_, false) => {
                        f64::from_be_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
                    }
                })
                .collect()
        }
        None => {
            let widths: &[usize] = match (precision, even, complex) {
                (Precision::Single, _, _) => &[13],
                (Precision::Double, true, _) => &[20],
                (Precision::Double, false, false) => &[13, 20],
                (Precision::Double, false, true) => &[13, 20, 20],
            };
            let mut v = Vec::new();
            for l in b.lines.iter().skip(11) {
                v.extend(lexer::floats(l.bytes, widths).ok_or_else(|| {
                    b.err(
                        l.number,
                        format!("unreadable data values `{}`", lexer::text_line(l.bytes)),
                    )
                })?);
            }
            v
        }
    };
    let n_found = values.len() / per_point;
    let n_declared = usize::try_from(declared).unwrap_or(0);
    let n = n_found.min(n_declared);
    if n_found != n_declared || values.len() % per_point != 0 {
        notes.push(format!(
            "dataset 58 at line {}: {n_declared} points announced, {} values found ({per_point} per point): {n} points read",
            b.start_line,
            values.len()
        ));
    }
    let vals = &values[..n * per_point];
    let (x, re, im): (Vec<f64>, Vec<f64>, Option<Vec<f64>>) = match (even, complex) {
        (true, false) => (
            (0..n).map(|i| x_min + i as f64 * x_inc).collect(),
            vals.to_vec(),
            None,
        ),
        (true, true) => (
            (0..n).map(|i| x_min + i as f64 * x_inc).collect(),
            vals.iter().step_by(2).copied().collect(),
            Some(vals.iter().skip(1).step_by(2).copied().collect()),
        ),
        (false, false) => (
            vals.iter().step_by(2).copied().collect(),
            vals.iter().skip(1).step_by(2).copied().collect(),
            None,
        ),
        (false, true) => (
            vals.iter().step_by(3).copied().collect(),
            vals.iter().skip(1).step_by(3).copied().collect(),
            Some(vals.iter().skip(2).step_by(3).copied().collect()),
        ),
    };
    Ok(Function {
        id_lines,
        function_type,
        function_id,
        version,
        load_case,
        response,
        reference,
        precision,
        spacing: if even {
            Spacing::Even {
                min: x_min,
                increment: x_inc,
            }
        } else {
            Spacing::Uneven
        },
        z_axis_value,
        abscissa_axis,
        ordinate_axis,
        denominator_axis,
        z_axis,
        x,
        re,
        im,
        binary_little_endian,
    })
}

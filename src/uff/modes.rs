//! Dataset 55: data at nodes (mode shapes). Records 1–5 ID lines, 6 the data
//! description (`6I10`), 7 integer parameters (`8I10`), 8 real parameters
//! (`6E13.5`), then per node its label (`I10`) and its values (`6E13.5`,
//! real and imaginary parts interleaved for complex data).
//!
//! Normal modes (analysis type 2) give frequency (Hz), modal mass, viscous and
//! hysteretic damping ratios. Complex modes (3, 7) give the eigenvalue λ
//! (rad/s), from which f = |λ| / 2π and ζ = −Re λ / |λ|.

use nalgebra::Complex;

use super::error::UffError;
use super::lexer;
use super::model::{ModeShape, NodeValues};
use super::reader::Block;

/// Parses one dataset 55.
pub(crate) fn parse_55(b: &Block<'_>, notes: &mut Vec<String>) -> Result<ModeShape, UffError> {
    let id_lines = [0, 1, 2, 3, 4].map(|i| b.text(i));
    let d = b.ints(5, &[10], 6, "data description (record 6)")?;
    let (model_type, analysis_type, data_characteristic, specific_data_type, data_type, ndv) =
        (d[0], d[1], d[2], d[3], d[4], d[5]);
    let complex = match data_type {
        2 | 4 => false,
        5 | 6 => true,
        t => {
            return Err(b.err(
                b.line_no(5),
                format!("data type {t} is neither real (2) nor complex (5)"),
            ))
        }
    };
    let dof_per_node = usize::try_from(ndv)
        .ok()
        .filter(|n| (1..=9).contains(n))
        .ok_or_else(|| {
            b.err(
                b.line_no(5),
                format!("number of values per node {ndv} out of range"),
            )
        })?;
    let r7 = b.ints(6, &[10], 2, "integer parameters (record 7)")?;
    let n_real = usize::try_from(r7[1])
        .ok()
        .filter(|&n| n <= 60)
        .ok_or_else(|| {
            b.err(
                b.line_no(6),
                format!("number of real parameters {} out of range", r7[1]),
            )
        })?;
    let ints = &r7[2..];
    let load_case = ints.first().copied().unwrap_or(0);
    let mode_number = ints.get(1).copied().unwrap_or(0);
    let mut i = 7;
    let mut reals = Vec::new();
    while reals.len() < n_real {
        reals.extend(b.floats(i, &[13], 0, "real parameters (record 8)")?);
        i += 1;
    }
    if n_real == 0 {
        // Some writers still write the record.
        if let Some(l) = b.lines.get(i) {
            if lexer::trim(l.bytes).len() > 10 || lexer::parse_i64(l.bytes).is_none() {
                reals.extend(b.floats(i, &[13], 0, "real parameters (record 8)")?);
                i += 1;
            }
        }
    }
    let r = |k: usize| reals.get(k).copied().unwrap_or(0.0);
    let mut m = ModeShape {
        id_lines,
        model_type,
        analysis_type,
        data_characteristic,
        specific_data_type,
        load_case,
        mode_number,
        frequency_hz: 0.0,
        damping_ratio: 0.0,
        hysteretic_damping: 0.0,
        modal_mass: None,
        eigenvalue: None,
        modal_a: None,
        modal_b: None,
        other_reals: Vec::new(),
        dof_per_node,
        values: Vec::new(),
    };
    match analysis_type {
        2 => {
            m.frequency_hz = r(0);
            m.modal_mass = Some(r(1)).filter(|&v| v != 0.0);
            m.damping_ratio = r(2);
            m.hysteretic_damping = r(3);
        }
        3 | 7 => {
            let lam = Complex::new(r(0), r(1));
            let w = lam.norm();
            m.frequency_hz = w / (2.0 * std::f64::consts::PI);
            m.damping_ratio = if w > 0.0 { -lam.re / w } else { 0.0 };
            m.eigenvalue = Some(lam);
            m.modal_a = Some(Complex::new(r(2), r(3)));
            m.modal_b = Some(Complex::new(r(4), r(5)));
        }
        5 => m.frequency_hz = r(0),
        _ => m.other_reals = reals.clone(),
    }
    let per_node = dof_per_node * if complex { 2 } else { 1 };
    while i < b.lines.len() {
        let l = b.lines[i];
        if lexer::is_blank(l.bytes) {
            i += 1;
            continue;
        }
        let node = lexer::ints(l.bytes, &[10])
            .filter(|v| v.len() == 1)
            .map(|v| v[0])
            .ok_or_else(|| {
                b.err(
                    l.number,
                    format!(
                        "expected a node label, found `{}`",
                        lexer::text_line(l.bytes)
                    ),
                )
            })?;
        i += 1;
        let mut vals = Vec::with_capacity(per_node);
        while vals.len() < per_node {
            if i >= b.lines.len() {
                return Err(b.err(
                    b.line_no(i) + 1,
                    format!(
                        "node {node}: expected {per_node} values, found {}",
                        vals.len()
                    ),
                ));
            }
            vals.extend(b.floats(i, &[13], 0, "node values")?);
            i += 1;
        }
        if vals.len() > per_node {
            return Err(b.err(
                b.line_no(i - 1),
                format!(
                    "node {node}: expected {per_node} values, found {}",
                    vals.len()
                ),
            ));
        }
        let nv = if complex {
            NodeValues {
                node,
                re: vals.iter().step_by(2).copied().collect(),
                im: Some(vals.iter().skip(1).step_by(2).copied().collect()),
            }
        } else {
            NodeValues {
                node,
                re: vals,
                im: None,
            }
        };
        m.values.push(nv);
    }
    if m.values.is_empty() {
        notes.push(format!(
            "dataset 55 at line {}: no node values",
            b.start_line
        ));
    }
    Ok(m)
}

//! Geometry datasets: nodes (15, 2411), coordinate systems (18, 2420) and
//! trace lines (82). Values stay in file units here; `coords::resolve`
//! converts them to SI and the global frame.

use super::coords::{CsKind, RawCs, RawNode};
use super::error::UffError;
use super::lexer;
use super::model::TraceLine;
use super::reader::Block;

fn as_int(b: &Block<'_>, line: usize, v: f64, what: &str) -> Result<i64, UffError> {
    if v.fract() == 0.0 && v.abs() < 9.0e15 {
        Ok(v as i64)
    } else {
        Err(b.err(line, format!("{what} `{v}` is not an integer")))
    }
}

/// Dataset 15: `4I10, 1P3E13.5` per node (label, definition system,
/// displacement system, colour, x, y, z). Values may wrap onto a second line.
pub(crate) fn parse_15(b: &Block<'_>) -> Result<Vec<RawNode>, UffError> {
    let mut nodes = Vec::new();
    let mut acc: Vec<f64> = Vec::new();
    let mut acc_line = 0;
    for l in &b.lines {
        if lexer::is_blank(l.bytes) {
            continue;
        }
        let v = lexer::floats(l.bytes, &[10, 10, 10, 10, 13, 13, 13])
            .ok_or_else(|| b.err(l.number, "unreadable node record"))?;
        if acc.is_empty() {
            acc_line = l.number;
        }
        acc.extend(v);
        while acc.len() >= 7 {
            let r: Vec<f64> = acc.drain(..7).collect();
            nodes.push(RawNode {
                id: as_int(b, acc_line, r[0], "node label")?,
                def_cs: as_int(b, acc_line, r[1], "coordinate system")?,
                disp_cs: as_int(b, acc_line, r[2], "displacement coordinate system")?,
                color: as_int(b, acc_line, r[3], "colour")?,
                coords: [r[4], r[5], r[6]],
            });
            acc_line = l.number;
        }
    }
    if !acc.is_empty() {
        return Err(b.err(
            acc_line,
            format!("incomplete node record ({} of 7 values)", acc.len()),
        ));
    }
    Ok(nodes)
}

/// Dataset 2411: `4I10` (label, export system, displacement system, colour)
/// then `1P3D25.16` coordinates, per node.
pub(crate) fn parse_2411(b: &Block<'_>) -> Result<Vec<RawNode>, UffError> {
    let mut nodes = Vec::new();
    let mut i = 0;
    while i < b.lines.len() {
        if lexer::is_blank(b.lines[i].bytes) {
            i += 1;
            continue;
        }
        let h = b.ints(i, &[10], 4, "node record 1")?;
        let x = b.floats(i + 1, &[25], 3, "node coordinates")?;
        nodes.push(RawNode {
            id: h[0],
            def_cs: h[1],
            disp_cs: h[2],
            color: h[3],
            coords: [x[0], x[1], x[2]],
        });
        i += 2;
    }
    Ok(nodes)
}

/// Reals from consecutive lines starting at `i` until `n` are read.
fn floats_from(
    b: &Block<'_>,
    i: &mut usize,
    n: usize,
    widths: &[usize],
    what: &str,
) -> Result<Vec<f64>, UffError> {
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        out.extend(b.floats(*i, widths, 0, what)?);
        *i += 1;
    }
    if out.len() > n {
        return Err(b.err(
            b.line_no(*i - 1),
            format!("{what}: expected {n} numbers, found {}", out.len()),
        ));
    }
    Ok(out)
}

/// Dataset 18: per system `5I10` (label, type, reference system, colour,
/// method), a name, then origin, +x point and +xz point (`1P6E13.5`, `1P3E13.5`).
pub(crate) fn parse_18(b: &Block<'_>) -> Result<Vec<RawCs>, UffError> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.lines.len() {
        if lexer::is_blank(b.lines[i].bytes) {
            i += 1;
            continue;
        }
        let h = b.ints(i, &[10], 5, "coordinate system record 1")?;
        let name = b.text(i + 1);
        b.line(i + 1, "coordinate system name")?;
        i += 2;
        let p = floats_from(b, &mut i, 9, &[13], "coordinate system points")?;
        out.push(RawCs::Points {
            id: h[0],
            kind: CsKind::from_code(h[1]),
            reference: h[2],
            color: h[3],
            method: h[4],
            name: name.trim().to_string(),
            points: [[p[0], p[1], p[2]], [p[3], p[4], p[5]], [p[6], p[7], p[8]]],
        });
    }
    Ok(out)
}

/// Dataset 2420: part UID, part name, then per system `3I10` (label, type,
/// colour), a name and four `1P3D25.16` rows (x, y, z axes, origin).
pub(crate) fn parse_2420(b: &Block<'_>) -> Result<Vec<RawCs>, UffError> {
    b.ints(0, &[10], 1, "part UID")?;
    let mut out = Vec::new();
    let mut i = 2;
    while i < b.lines.len() {
        if lexer::is_blank(b.lines[i].bytes) {
            i += 1;
            continue;
        }
        let h = b.ints(i, &[10], 3, "coordinate system record 3")?;
        b.line(i + 1, "coordinate system name")?;
        let name = b.text(i + 1);
        i += 2;
        let m = floats_from(b, &mut i, 12, &[25], "transformation matrix")?;
        out.push(RawCs::Matrix {
            id: h[0],
            kind: CsKind::from_code(h[1]),
            color: h[2],
            name: name.trim().to_string(),
            matrix: [
                [m[0], m[1], m[2]],
                [m[3], m[4], m[5]],
                [m[6], m[7], m[8]],
                [m[9], m[10], m[11]],
            ],
        });
    }
    Ok(out)
}

/// Dataset 82: `3I10` (number, node count, colour), an ID line, `8I10` node
/// labels (0 lifts the pen). Padding after the announced count is dropped.
pub(crate) fn parse_82(b: &Block<'_>, notes: &mut Vec<String>) -> Result<TraceLine, UffError> {
    let h = b.ints(0, &[10], 2, "trace line record 1")?;
    b.line(1, "trace line id")?;
    let mut nodes = Vec::new();
    for i in 2..b.lines.len() {
        nodes.extend(b.ints(i, &[10], 0, "trace line nodes")?);
    }
    let n = usize::try_from(h[1]).unwrap_or(0);
    if nodes.len() < n {
        notes.push(format!(
            "dataset 82 at line {}: trace line {} announces {n} nodes, holds {}",
            b.start_line,
            h[0],
            nodes.len()
        ));
    } else {
        nodes.truncate(n);
    }
    Ok(TraceLine {
        id: h[0],
        color: h.get(2).copied().unwrap_or(0),
        description: b.text(1).trim().to_string(),
        nodes,
    })
}

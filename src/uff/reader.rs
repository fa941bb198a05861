//! Splitting a file into `-1` delimited datasets (ASCII, and 58b with its
//! binary block measured by the byte count in its header), dispatching each
//! to its parser, and the final pass: units to SI, coordinate systems resolved.

use super::coords::{self, RawCs, RawNode};
use super::error::UffError;
use super::lexer::{self, Cursor, Line};
use super::model::{DatasetInfo, UffFile};
use super::units;
use super::{functions, geometry, header, modes};

/// Layout of a 58b binary block, from its dataset-number line.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BinaryLayout {
    /// 1 little endian, 2 big endian.
    pub byte_order: i64,
    /// 1 VAX, 2 IEEE 754, 3 IBM.
    pub fp_format: i64,
}

/// One dataset: its number, its ASCII lines (between the number line and the
/// closing `-1`, or the announced ASCII lines of a 58b) and binary bytes.
#[derive(Debug)]
pub(crate) struct Block<'a> {
    pub file: &'a str,
    pub number: u32,
    pub start_line: usize,
    pub lines: Vec<Line<'a>>,
    pub binary: Option<(BinaryLayout, &'a [u8])>,
}

impl<'a> Block<'a> {
    /// A parse error at `line`.
    pub fn err(&self, line: usize, msg: impl Into<String>) -> UffError {
        UffError::parse(self.file, self.number, line, msg)
    }

    /// Line number to blame for record `i` (the last line if it is missing).
    pub fn line_no(&self, i: usize) -> usize {
        self.lines
            .get(i)
            .or(self.lines.last())
            .map_or(self.start_line + 1, |l| l.number)
    }

    /// Record `i` (0-based after the dataset-number line).
    pub fn line(&self, i: usize, what: &str) -> Result<Line<'a>, UffError> {
        self.lines
            .get(i)
            .copied()
            .ok_or_else(|| self.err(self.line_no(i) + 1, format!("missing record: {what}")))
    }

    /// At least `min` integers of record `i`, fixed widths `widths`.
    pub fn ints(
        &self,
        i: usize,
        widths: &[usize],
        min: usize,
        what: &str,
    ) -> Result<Vec<i64>, UffError> {
        let l = self.line(i, what)?;
        let v = lexer::ints(l.bytes, widths)
            .ok_or_else(|| self.err(l.number, format!("unreadable integers in {what}")))?;
        if v.len() < min {
            return Err(self.err(
                l.number,
                format!("{what}: expected {min} integers, found {}", v.len()),
            ));
        }
        Ok(v)
    }

    /// At least `min` reals of record `i`, fixed widths `widths`.
    pub fn floats(
        &self,
        i: usize,
        widths: &[usize],
        min: usize,
        what: &str,
    ) -> Result<Vec<f64>, UffError> {
        let l = self.line(i, what)?;
        let v = lexer::floats(l.bytes, widths)
            .ok_or_else(|| self.err(l.number, format!("unreadable numbers in {what}")))?;
        if v.len() < min {
            return Err(self.err(
                l.number,
                format!("{what}: expected {min} numbers, found {}", v.len()),
            ));
        }
        Ok(v)
    }

    /// Decoded, right-trimmed text of record `i` ("" when missing).
    pub fn text(&self, i: usize) -> String {
        self.lines
            .get(i)
            .map_or_else(String::new, |l| lexer::text_line(l.bytes))
    }
}

/// A 58b header: layout, number of ASCII lines, number of binary bytes.
type BinaryHeader = (BinaryLayout, usize, usize);

/// Parses the dataset-number line: number, binary flag, 58b layout fields.
fn dataset_number(l: &Line<'_>, file: &str) -> Result<(u32, Option<BinaryHeader>), UffError> {
    let b = l.bytes;
    let bad = || {
        UffError::parse(
            file,
            0,
            l.number,
            format!("unreadable dataset number `{}`", lexer::text_line(b)),
        )
    };
    let first = lexer::trim(lexer::field(b, 0, 6));
    let (num, binary) = match lexer::parse_i64(first) {
        Some(n) => (n, matches!(b.get(6), Some(b'b' | b'B'))),
        None => {
            let tok = lexer::trim(b)
                .split(|c| c.is_ascii_whitespace())
                .next()
                .unwrap_or(b"");
            let (digits, bin) = match tok.last() {
                Some(b'b' | b'B') => (&tok[..tok.len() - 1], true),
                _ => (tok, false),
            };
            (lexer::parse_i64(digits).ok_or_else(bad)?, bin)
        }
    };
    let num = u32::try_from(num).map_err(|_| bad())?;
    if !binary {
        return Ok((num, None));
    }
    let rest = lexer::field(b, 7, b.len());
    let f = lexer::ints(rest, &[6, 6, 12, 12, 6, 6, 12, 12])
        .filter(|f| f.len() >= 4)
        .ok_or_else(|| {
            UffError::parse(file, num, l.number, "unreadable 58b binary header fields")
        })?;
    let n_ascii = usize::try_from(f[2])
        .map_err(|_| UffError::parse(file, num, l.number, "negative 58b line count"))?;
    let n_bytes = usize::try_from(f[3])
        .map_err(|_| UffError::parse(file, num, l.number, "negative 58b byte count"))?;
    let layout = BinaryLayout {
        byte_order: f[0],
        fp_format: f[1],
    };
    Ok((num, Some((layout, n_ascii, n_bytes))))
}

/// Reads a whole UFF file from bytes; `name` is used in errors and notes.
pub(crate) fn read(data: &[u8], name: &str) -> Result<UffFile, UffError> {
    let mut cur = Cursor::new(data);
    let mut file = UffFile {
        source: name.to_string(),
        ..UffFile::default()
    };
    let mut notes = Vec::new();
    let mut raw_cs: Vec<RawCs> = Vec::new();
    let mut raw_nodes: Vec<RawNode> = Vec::new();
    let mut stray = 0usize;
    let mut pending: Option<Line<'_>> = None;
    while let Some(line) = pending.take().or_else(|| cur.next_line()) {
        if !lexer::is_delimiter(line.bytes) {
            if !lexer::is_blank(line.bytes) {
                stray += 1;
            }
            continue;
        }
        let start = line.number;
        let num_line = loop {
            match cur.next_line() {
                Some(l) if lexer::is_blank(l.bytes) => continue,
                other => break other,
            }
        };
        let Some(num_line) = num_line else {
            return Err(UffError::Truncated {
                file: name.to_string(),
                dataset: 0,
                line: start,
            });
        };
        if lexer::is_delimiter(num_line.bytes) {
            notes.push(format!(
                "line {start}: empty dataset (two `-1` lines in a row)"
            ));
            pending = Some(num_line);
            continue;
        }
        let (number, bin) = dataset_number(&num_line, name)?;
        let truncated = || UffError::Truncated {
            file: name.to_string(),
            dataset: number,
            line: start,
        };
        let mut lines = Vec::new();
        let mut binary = None;
        if let Some((layout, n_ascii, n_bytes)) = bin {
            for _ in 0..n_ascii {
                let l = cur.next_line().ok_or_else(truncated)?;
                if lexer::is_delimiter(l.bytes) {
                    return Err(UffError::parse(
                        name,
                        number,
                        l.number,
                        "58b header ends before its announced ASCII lines",
                    ));
                }
                lines.push(l);
            }
            let bytes = cur.take_bytes(n_bytes).ok_or_else(truncated)?;
            binary = Some((layout, bytes));
            let mut junk = 0usize;
            loop {
                let l = cur.next_line().ok_or_else(truncated)?;
                if lexer::is_delimiter(l.bytes) {
                    break;
                }
                if !lexer::is_blank(l.bytes) {
                    junk += 1;
                }
            }
            if junk > 0 {
                notes.push(format!("dataset 58b at line {start}: {junk} unexpected line(s) after the binary block ignored"));
            }
        } else {
            loop {
                let l = cur.next_line().ok_or_else(truncated)?;
                if lexer::is_delimiter(l.bytes) {
                    break;
                }
                lines.push(l);
            }
        }
        file.datasets.push(DatasetInfo {
            number,
            binary: binary.is_some(),
            line: start,
        });
        let block = Block {
            file: name,
            number,
            start_line: start,
            lines,
            binary,
        };
        match number {
            151 => {
                let h = header::parse_151(&block);
                if file.header.is_none() {
                    file.header = Some(h);
                } else {
                    notes.push(format!(
                        "dataset 151 at line {start}: second header ignored"
                    ));
                }
            }
            164 => {
                let u = header::parse_164(&block)?;
                if file.units.is_none() {
                    file.units = Some(u);
                } else {
                    notes.push(format!(
                        "dataset 164 at line {start}: second units dataset ignored"
                    ));
                }
            }
            15 => raw_nodes.extend(geometry::parse_15(&block)?),
            2411 => raw_nodes.extend(geometry::parse_2411(&block)?),
            18 => raw_cs.extend(geometry::parse_18(&block)?),
            2420 => raw_cs.extend(geometry::parse_2420(&block)?),
            82 => file
                .trace_lines
                .push(geometry::parse_82(&block, &mut notes)?),
            55 => file.mode_shapes.push(modes::parse_55(&block, &mut notes)?),
            58 => file
                .functions
                .push(functions::parse_58(&block, &mut notes)?),
            n => notes.push(format!(
                "dataset {n} at line {start} skipped (not read by modescope)"
            )),
        }
    }
    if file.datasets.is_empty() {
        return Err(UffError::NoDatasets {
            file: name.to_string(),
        });
    }
    if stray > 0 {
        notes.push(format!("{stray} line(s) outside any dataset ignored"));
    }
    let mut seen = std::collections::HashSet::new();
    let dups = raw_nodes.iter().filter(|n| !seen.insert(n.id)).count();
    if dups > 0 {
        notes.push(format!(
            "{dups} node label(s) defined more than once: the last definition wins"
        ));
    }
    let (systems, nodes) = coords::resolve(&raw_cs, &raw_nodes, file.units.as_ref(), &mut notes);
    file.coordinate_systems = systems;
    file.nodes = nodes;
    match file.units.clone() {
        Some(u) => units::scale_data(&mut file, &u, true, &mut notes),
        None => notes.push("no dataset 164: values taken as SI".to_string()),
    }
    file.notes = notes;
    Ok(file)
}

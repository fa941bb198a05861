//! Lexing of UFF text: lines of bytes (LF or CRLF, last line may lack its
//! end), fixed-width Fortran fields (`I10`, `E13.5`, `D25.16`, ...), and the
//! fallbacks real files need: `D` exponents, numbers run together without a
//! space, writers that ignore the column widths, and header text that is
//! UTF-8, Latin-1 or anything else (decoded without failing).

/// One line of the input, without its line terminator.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Line<'a> {
    /// The bytes of the line, `\r\n` / `\n` removed.
    pub bytes: &'a [u8],
    /// 1-based line number in the file.
    pub number: usize,
}

/// A forward cursor over the bytes of a file that hands out lines or raw
/// byte blocks (for 58b binary data) and keeps count of line numbers.
#[derive(Debug)]
pub(crate) struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Cursor {
            data,
            pos: 0,
            line: 1,
        }
    }

    /// True when every byte has been consumed.
    pub fn at_end(&self) -> bool {
        self.pos >= self.data.len()
    }

    /// The next line, or `None` at the end of the data.
    pub fn next_line(&mut self) -> Option<Line<'a>> {
        if self.at_end() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let (mut bytes, consumed) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        if let Some(stripped) = bytes.strip_suffix(b"\r") {
            bytes = stripped;
        }
        let line = Line {
            bytes,
            number: self.line,
        };
        self.pos += consumed;
        self.line += 1;
        Some(line)
    }

    /// The next `n` raw bytes, or `None` if fewer remain (nothing consumed then).
    pub fn take_bytes(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        if end > self.data.len() {
            return None;
        }
        let block = &self.data[self.pos..end];
        self.pos = end;
        self.line += block.iter().filter(|&&b| b == b'\n').count();
        Some(block)
    }
}

/// Trims ASCII whitespace (and NUL padding) at both ends.
pub(crate) fn trim(bytes: &[u8]) -> &[u8] {
    let is_ws = |b: &u8| b.is_ascii_whitespace() || *b == 0;
    let start = bytes.iter().position(|b| !is_ws(b)).unwrap_or(bytes.len());
    let end = bytes
        .iter()
        .rposition(|b| !is_ws(b))
        .map_or(start, |i| i + 1);
    &bytes[start..end]
}

/// True for a dataset delimiter line: `-1` with any spaces around it.
pub(crate) fn is_delimiter(bytes: &[u8]) -> bool {
    trim(bytes) == b"-1"
}

/// True for a line holding only whitespace.
pub(crate) fn is_blank(bytes: &[u8]) -> bool {
    trim(bytes).is_empty()
}

/// Decodes header text: UTF-8 when valid, otherwise Latin-1 (every byte is a
/// character), so `g²/Hz` reads right in both encodings and nothing fails.
pub(crate) fn text(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| b as char).collect(),
    }
}

/// Decoded, right-trimmed text of a whole line.
pub(crate) fn text_line(bytes: &[u8]) -> String {
    text(bytes).trim_end().to_string()
}

/// Column slice `[start, start + width)` of a line, clamped to its length.
pub(crate) fn field(bytes: &[u8], start: usize, width: usize) -> &[u8] {
    let s = start.min(bytes.len());
    let e = start.saturating_add(width).min(bytes.len());
    &bytes[s..e]
}

/// Trimmed text of a column slice.
pub(crate) fn field_text(bytes: &[u8], start: usize, width: usize) -> String {
    text(trim(field(bytes, start, width))).trim().to_string()
}

/// Parses a Fortran real: `D`/`d` exponents, a missing `E` before a
/// three-digit exponent (`1.0-100`), surrounding blanks.
pub(crate) fn parse_f64(bytes: &[u8]) -> Option<f64> {
    let t = trim(bytes);
    if t.is_empty() || t.len() > 64 {
        return None;
    }
    let mut s: String = t
        .iter()
        .map(|&b| match b {
            b'D' | b'd' => 'E',
            _ => b as char,
        })
        .collect();
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    // `1.234-100`: Fortran drops the E for three-digit exponents.
    let pos = s
        .char_indices()
        .skip(1)
        .filter(|&(_, c)| c == '+' || c == '-')
        .map(|(i, _)| i)
        .last()?;
    let prev = s.as_bytes()[pos - 1];
    if prev.is_ascii_digit() || prev == b'.' {
        s.insert(pos, 'E');
        return s.parse::<f64>().ok();
    }
    None
}

/// Parses a Fortran integer field (surrounding blanks allowed).
pub(crate) fn parse_i64(bytes: &[u8]) -> Option<i64> {
    let t = trim(bytes);
    if t.is_empty() || t.len() > 20 {
        return None;
    }
    std::str::from_utf8(t).ok()?.parse::<i64>().ok()
}

/// Slices a line into fields of the given widths (cycled until the end of the
/// line), skipping blank fields. `None` when a field holds an inner blank
/// or does not parse.
fn fixed<T>(bytes: &[u8], widths: &[usize], parse: fn(&[u8]) -> Option<T>) -> Option<Vec<T>> {
    let mut out = Vec::new();
    let mut pos = 0;
    let mut k = 0;
    if widths.is_empty() || widths.contains(&0) {
        return None;
    }
    while pos < bytes.len() {
        let w = widths[k % widths.len()];
        let f = trim(field(bytes, pos, w));
        if !f.is_empty() {
            if f.iter().any(|b| b.is_ascii_whitespace()) {
                return None;
            }
            out.push(parse(f)?);
        }
        pos += w;
        k += 1;
    }
    Some(out)
}

/// Splits on blanks, then splits tokens where a sign follows a digit or a
/// point (numbers run together), and parses every piece.
fn split<T>(bytes: &[u8], parse: fn(&[u8]) -> Option<T>) -> Option<Vec<T>> {
    let mut out = Vec::new();
    for tok in bytes
        .split(|b| b.is_ascii_whitespace() || *b == 0 || *b == b',')
        .filter(|t| !t.is_empty())
    {
        let mut start = 0;
        for i in 1..tok.len() {
            let prev = tok[i - 1];
            if (tok[i] == b'-' || tok[i] == b'+') && (prev.is_ascii_digit() || prev == b'.') {
                out.push(parse(&tok[start..i])?);
                start = i;
            }
        }
        out.push(parse(&tok[start..])?);
    }
    Some(out)
}

/// Reals of one data line: fixed-width fields first; where they fail or
/// disagree with a blank/sign split, the split wins.
pub(crate) fn floats(bytes: &[u8], widths: &[usize]) -> Option<Vec<f64>> {
    let fixed_vals = fixed(bytes, widths, parse_f64);
    let split_vals = split(bytes, parse_f64);
    match (fixed_vals, split_vals) {
        (Some(f), Some(s)) => Some(if f.len() == s.len() { f } else { s }),
        (Some(f), None) => Some(f),
        (None, s) => s,
    }
}

/// Integers of one line: fixed-width fields first (they survive numbers that
/// fill their whole field), the blank/sign split as fallback.
/// When both readings succeed but disagree, the split wins if every token
/// fits a field (a writer that shifted its columns), else the columns win.
pub(crate) fn ints(bytes: &[u8], widths: &[usize]) -> Option<Vec<i64>> {
    let fixed_vals = fixed(bytes, widths, parse_i64);
    let split_vals = split(bytes, parse_i64);
    match (fixed_vals, split_vals) {
        (Some(f), Some(s)) if f.len() != s.len() => {
            let widest = widths.iter().copied().max().unwrap_or(0);
            let fits = bytes
                .split(|b| b.is_ascii_whitespace())
                .all(|t| t.len() <= widest);
            Some(if fits { s } else { f })
        }
        (Some(f), _) => Some(f),
        (None, s) => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_reals() {
        assert_eq!(parse_f64(b" 1.0D+03"), Some(1000.0));
        assert_eq!(parse_f64(b"-2.73149999999999960D+02"), Some(-273.15));
        assert_eq!(parse_f64(b"1.5-100"), Some(1.5e-100));
        assert_eq!(parse_f64(b"0.00000E+000"), Some(0.0));
        assert_eq!(parse_f64(b"abc"), None);
        assert_eq!(parse_f64(b""), None);
    }

    #[test]
    fn run_together_and_misaligned() {
        let l = b"-1.111111E-01 4.111111E+01 4.111111E+03-3.111111E+03";
        assert_eq!(
            floats(l, &[13]),
            Some(vec![-0.1111111, 41.11111, 4111.111, -3111.111])
        );
        // 14-wide numbers in a 13-wide format: the split wins.
        let l = b"   1.23456e+01   2.00000e+01";
        assert_eq!(floats(l, &[13]), Some(vec![12.3456, 20.0]));
        assert_eq!(floats(b"1.0 x", &[13]), None);
        assert_eq!(
            ints(b"         1         2        -1", &[10]),
            Some(vec![1, 2, -1])
        );
    }

    #[test]
    fn cursor_lines_and_bytes() {
        let mut c = Cursor::new(b"a\r\nb\nxyz\nlast");
        assert_eq!(c.next_line().map(|l| l.bytes), Some(&b"a"[..]));
        assert_eq!(c.next_line().map(|l| l.number), Some(2));
        assert_eq!(c.take_bytes(4), Some(&b"xyz\n"[..]));
        let l = c.next_line().map(|l| (l.bytes, l.number));
        assert_eq!(l, Some((&b"last"[..], 4)));
        assert!(c.next_line().is_none());
        assert_eq!(text(b"g\xb2/Hz"), "g²/Hz");
    }
}

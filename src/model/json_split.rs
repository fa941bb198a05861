//! Where the records of a large model text lie, found by a scan that
//! follows only strings and nesting, so that they can be read on every
//! core.
//!
//! serde_json finds a record's end only by reading it through (checking
//! every number and string on the way): on the 11 MB text of the
//! 10 000-tile lattice that serial pass took 33–37 ms of the read's
//! 85–90. This scan takes the bytes as they come. It checks nothing the
//! reader does not check again: each record is then read from its span by
//! serde_json, which fails on anything that is not one whole JSON value,
//! and the rest of the top level is read as before.

/// The top level of a model text with its `bodies` and `connections`
/// lists taken out: `rest` is the object with both lists left empty (the
/// keys kept where they were, so that a repeated key is still found), and
/// each list's records as spans of the text. `None` when the text is not
/// shaped so (the caller reads it as a whole).
pub struct Split<'t> {
    /// The top-level object with the two lists written `[]`.
    pub rest: String,
    /// The records of `bodies`, if the text has that key written plainly.
    pub bodies: Option<Vec<&'t str>>,
    /// The records of `connections`, likewise.
    pub connections: Option<Vec<&'t str>>,
}

/// Splits `text` (see [`Split`]).
pub fn split(text: &str) -> Option<Split<'_>> {
    let b = text.as_bytes();
    let mut at = skip_space(b, 0);
    if b.get(at) != Some(&b'{') {
        return None;
    }
    at += 1;
    let mut rest = String::from("{");
    let (mut bodies, mut connections) = (None, None);
    // After the first member a comma must come before the next key.
    let mut after_member = false;
    loop {
        at = skip_space(b, at);
        match b.get(at)? {
            b'}' => break,
            b',' if after_member => {
                rest.push(',');
                at = skip_space(b, at + 1);
            }
            _ if after_member => return None,
            _ => {}
        }
        after_member = true;
        let key_start = at;
        at = string_end(b, at)?;
        let key = &text[key_start..at];
        at = skip_space(b, at);
        if b.get(at) != Some(&b':') {
            return None;
        }
        at = skip_space(b, at + 1);
        let list = match key {
            "\"bodies\"" => Some(&mut bodies),
            "\"connections\"" => Some(&mut connections),
            _ => None,
        };
        rest.push_str(key);
        rest.push(':');
        match list {
            Some(slot) if slot.is_none() && b.get(at) == Some(&b'[') => {
                let (records, end) = elements(text, at)?;
                *slot = Some(records);
                rest.push_str("[]");
                at = end;
            }
            _ => {
                let end = value_end(b, at)?;
                rest.push_str(&text[at..end]);
                at = end;
            }
        }
    }
    if skip_space(b, at + 1) != b.len() {
        return None;
    }
    rest.push('}');
    Some(Split {
        rest,
        bodies,
        connections,
    })
}

/// The elements of the array opening at `at`, and where it closes.
fn elements(text: &str, mut at: usize) -> Option<(Vec<&str>, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    at = skip_space(b, at + 1);
    if b.get(at) == Some(&b']') {
        return Some((out, at + 1));
    }
    loop {
        let end = value_end(b, at)?;
        out.push(&text[at..end]);
        at = skip_space(b, end);
        match b.get(at)? {
            b',' => at = skip_space(b, at + 1),
            b']' => return Some((out, at + 1)),
            _ => return None,
        }
    }
}

/// Where the value starting at `at` ends: a string, an object or array
/// (to its matching close), or a scalar (to the next delimiter).
fn value_end(b: &[u8], at: usize) -> Option<usize> {
    match b.get(at)? {
        b'"' => string_end(b, at),
        b'{' | b'[' => {
            let mut depth = 0usize;
            let mut i = at;
            while i < b.len() {
                match b[i] {
                    b'"' => {
                        i = string_end(b, i)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(i + 1);
                        }
                    }
                    _ => {}
                }
                i += 1;
            }
            None
        }
        _ => {
            let len = b[at..]
                .iter()
                .position(|&c| matches!(c, b',' | b']' | b'}') || is_space(c))
                .unwrap_or(b.len() - at);
            (len > 0).then_some(at + len)
        }
    }
}

/// Where the string opening at `at` ends (after its closing quote).
fn string_end(b: &[u8], at: usize) -> Option<usize> {
    if b.get(at) != Some(&b'"') {
        return None;
    }
    let mut i = at + 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return Some(i + 1),
            _ => i += 1,
        }
    }
    None
}

fn skip_space(b: &[u8], mut at: usize) -> usize {
    while at < b.len() && is_space(b[at]) {
        at += 1;
    }
    at
}

/// JSON's whitespace (not a form feed, which `is_ascii_whitespace` takes).
fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_with_nesting_escapes_and_brackets_in_strings_are_split_whole() {
        let text = r#" {"format": "f", "bodies": [ {"name": "a]\"}", "x": [[1], {"y": "}"}]},
            {"name": "b\\"} ], "note": "[", "connections": [], "x_top": {"bodies": [1]} } "#;
        let s = split(text).expect("shaped as a model");
        assert_eq!(
            s.bodies.unwrap(),
            [
                r#"{"name": "a]\"}", "x": [[1], {"y": "}"}]}"#,
                r#"{"name": "b\\"}"#
            ]
        );
        assert_eq!(s.connections.unwrap(), Vec::<&str>::new());
        let rest: serde_json::Value = serde_json::from_str(&s.rest).unwrap();
        assert_eq!(
            rest,
            serde_json::json!({"format": "f", "bodies": [], "note": "[", "connections": [],
                "x_top": {"bodies": [1]}})
        );
    }

    #[test]
    fn texts_not_shaped_as_a_model_are_left_to_the_reader() {
        for text in [
            r#"[1, 2]"#,
            r#"{"bodies": [{"name": "a"} {"name": "b"}]}"#,
            r#"{"bodies": [{"name": "a"}"#,
            r#"{"format": "f" "bodies": []}"#,
            r#"{"format": "f"} {}"#,
            r#"{"format": "unterminated}"#,
        ] {
            assert!(split(text).is_none(), "{text}");
        }
        // A repeated list keeps its key in the rest, where the reader finds
        // it repeated.
        let s = split(r#"{"bodies": [], "bodies": [{"name": "a"}]}"#).unwrap();
        assert_eq!(s.rest, r#"{"bodies":[],"bodies":[{"name": "a"}]}"#);
    }
}

//! Messages that name things: the body or connection a problem is in (by
//! its name, not only its index), the known word a misspelt one was meant
//! to be ("did you mean", by edit distance from `strsim`), and keys of a
//! model file that look like typos of known ones.
//!
//! Unknown keys: the spec allows optional extra fields, and files written
//! by other tools carry their own (`x_vendor`), so an unknown key is kept
//! and loads silently, unless it lies within a small edit distance of a
//! known key that the same object lacks (`stiffnes`, `gravty`, `rol`):
//! that is almost surely a typo whose value would otherwise be ignored, and
//! it is an error naming the key and the suggestion.

use serde_json::{Map, Value};

use super::error::Problem;
use super::json_read::Problems;
use super::raw::RawModel;

/// Keys of a model file's top level (spec §1 and the optional extensions).
pub const MODEL_KEYS: [&str; 8] = [
    "format",
    "name",
    "gravity",
    "bodies",
    "connections",
    "floor",
    "note",
    "damping",
];
/// Keys of a body.
pub const BODY_KEYS: [&str; 6] = ["name", "mass", "com", "inertia", "surfaces", "note"];
/// Keys of a drawing surface.
pub const SURFACE_KEYS: [&str; 3] = ["center", "half_u", "half_v"];
/// Keys of a connection (`loss_factor`: spec §5, damping).
pub const CONNECTION_KEYS: [&str; 7] = [
    "name",
    "bodies",
    "point",
    "stiffness",
    "role",
    "note",
    "loss_factor",
];
/// Keys of the floor.
pub const FLOOR_KEYS: [&str; 2] = ["condition", "stiffness"];

/// The known word nearest to a misspelt one, when it is close enough to be
/// a slip of the keyboard (Levenshtein ≤ max(2, len/4), and not more than
/// half the word's length).
pub fn closest<'a>(word: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    known
        .into_iter()
        .filter(|k| *k != word)
        .map(|k| {
            (
                strsim::levenshtein(&word.to_lowercase(), &k.to_lowercase()),
                k,
            )
        })
        .filter(|(d, k)| *d <= 2.max(k.len() / 4) && 2 * *d <= k.len().max(word.len()))
        .min()
        .map(|(_, k)| k)
}

/// An unknown key of one object that is close to a known key the object
/// lacks, as (unknown, meant).
fn typos<'a>(obj: &Map<String, Value>, known: &[&'a str]) -> Vec<(String, &'a str)> {
    obj.keys()
        .filter(|k| !known.contains(&k.as_str()))
        .filter_map(|k| {
            let missing = known.iter().copied().filter(|m| !obj.contains_key(*m));
            closest(k, missing).map(|m| (k.clone(), m))
        })
        .collect()
}

/// `path` is built only for a record with unknown keys (a 10 000-body
/// file would otherwise format a path per record).
fn push_typos(
    extra: &Map<String, Value>,
    known: &[&str],
    path: impl FnOnce() -> String,
    out: &mut Problems,
) {
    if extra.is_empty() {
        return;
    }
    let path = path();
    for (key, meant) in typos(extra, known) {
        let at = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        out.push(
            &at,
            format!("unknown key `{key}`: did you mean `{meant}`? (its value would be ignored)"),
        );
    }
}

/// Records the keys of `raw` that look like typos of known keys.
pub fn check_unknown_keys(raw: &RawModel, out: &mut Problems) {
    push_typos(&raw.extra, &MODEL_KEYS, String::new, out);
    for (i, b) in raw.bodies.iter().enumerate() {
        push_typos(&b.extra, &BODY_KEYS, || format!("bodies[{i}]"), out);
        for (j, s) in b.surfaces.iter().enumerate() {
            push_typos(
                &s.extra,
                &SURFACE_KEYS,
                || format!("bodies[{i}].surfaces[{j}]"),
                out,
            );
        }
    }
    for (i, c) in raw.connections.iter().enumerate() {
        push_typos(
            &c.extra,
            &CONNECTION_KEYS,
            || format!("connections[{i}]"),
            out,
        );
    }
    if let Some(f) = &raw.floor {
        push_typos(&f.extra, &FLOOR_KEYS, || "floor".to_string(), out);
    }
}

/// `bodies[3]` / `connections[12]` at the start of a path: which list and
/// which index.
fn list_index(path: &str) -> Option<(&str, usize)> {
    for list in ["bodies", "connections"] {
        if let Some(rest) = path.strip_prefix(list).and_then(|r| r.strip_prefix('[')) {
            let end = rest.find(']')?;
            return Some((list, rest[..end].parse().ok()?));
        }
    }
    None
}

/// The name of the body or connection a path starts in, looked up in the
/// file as a JSON value (so that it works also when serde failed).
pub fn subject_in_value(doc: &Value, path: &str) -> Option<String> {
    let (list, i) = list_index(path)?;
    let name = doc.get(list)?.get(i)?.get("name")?.as_str()?;
    (!name.trim().is_empty()).then(|| subject(list, name))
}

fn subject(list: &str, name: &str) -> String {
    let what = if list == "bodies" {
        "body"
    } else {
        "connection"
    };
    format!("in {what} `{name}`")
}

/// Prefixes each problem's message with the body or connection it is in,
/// by name (`connections[12].stiffness.matrix: in connection `lift_jack_1`:
/// …`), so that a long file need not be counted through.
pub fn name_subjects(raw: &RawModel, problems: &mut [Problem]) {
    for p in problems {
        let Some((list, i)) = list_index(&p.path) else {
            continue;
        };
        let name = match list {
            "bodies" => raw.bodies.get(i).map(|b| b.name.as_str()),
            _ => raw.connections.get(i).map(|c| c.name.as_str()),
        };
        if let Some(name) = name.filter(|n| !n.trim().is_empty()) {
            if !p.path.ends_with(".name") {
                p.message = format!("{}: {}", subject(list, name), p.message);
            }
        }
    }
}

/// A serde "missing field `x`" message, extended with the unknown key of
/// the same object that was probably meant as `x`.
pub fn explain_missing_field(doc: &Value, path: &str, message: &str) -> Option<String> {
    let field = message.strip_prefix("missing field `")?.split('`').next()?;
    let obj = value_at(doc, path)?.as_object()?;
    let typo = obj
        .keys()
        .find(|k| closest(k, std::iter::once(field)).is_some())?;
    Some(format!(
        "{message}; the object has an unknown key `{typo}`: did you mean `{field}`?"
    ))
}

/// The value at a serde_path_to_error path (`connections[3]`, `floor`).
fn value_at<'a>(doc: &'a Value, path: &str) -> Option<&'a Value> {
    let mut v = doc;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, indices) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            v = v.get(key)?;
        }
        for idx in indices.split('[').filter(|s| !s.is_empty()) {
            v = v.get(idx.trim_end_matches(']').parse::<usize>().ok()?)?;
        }
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_words_are_suggested_far_ones_not() {
        assert_eq!(
            closest("stiffnes", ["stiffness", "name"]),
            Some("stiffness")
        );
        assert_eq!(closest("gravty", MODEL_KEYS), Some("gravity"));
        assert_eq!(closest("x_vendor", MODEL_KEYS), None);
        assert_eq!(closest("ab", ["cd"]), None);
    }

    #[test]
    fn values_are_found_at_serde_paths() {
        let doc = serde_json::json!({"connections": [{"name": "a"}, {"name": "lift_jack_1", "stiffnes": {}}]});
        assert_eq!(
            value_at(&doc, "connections[1]").unwrap()["name"],
            "lift_jack_1"
        );
        assert_eq!(
            subject_in_value(&doc, "connections[1].point").as_deref(),
            Some("in connection `lift_jack_1`")
        );
        let m = explain_missing_field(&doc, "connections[1]", "missing field `stiffness`").unwrap();
        assert!(
            m.contains("`stiffnes`") && m.contains("did you mean `stiffness`"),
            "{m}"
        );
    }
}

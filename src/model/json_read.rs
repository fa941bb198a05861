//! Reading JSON values that serde keeps untyped (inertia tensors, stiffness
//! forms) with every problem recorded at its JSON path, so one check lists
//! all of a file's problems at once.

use nalgebra::DMatrix;
use serde_json::Value;

use super::error::Problem;

/// Collects problems while a file is checked.
#[derive(Debug, Default)]
pub struct Problems(pub Vec<Problem>);

impl Problems {
    /// Records one problem.
    pub fn push(&mut self, path: &str, message: impl Into<String>) {
        self.0.push(Problem {
            path: path.to_string(),
            message: message.into(),
        });
    }
}

/// The value of `check`, run with paths relative to a field (`""`, `[1]`,
/// `diagonal[0]`), its problems recorded under the field's own path, which
/// is written only if there is one: a large model checks hundreds of
/// thousands of fields, nearly all of them good.
pub fn checked_at<T>(
    path: impl FnOnce() -> String,
    out: &mut Problems,
    check: impl FnOnce(&mut Problems) -> T,
) -> T {
    let mut own = Problems::default();
    let value = check(&mut own);
    if !own.0.is_empty() {
        let path = path();
        for p in own.0 {
            out.push(&under(&path, &p.path), p.message);
        }
    }
    value
}

/// A path relative to a field (`""`, `[1]`, `diagonal[0]`) under the
/// field's own path.
pub fn under(path: &str, relative: &str) -> String {
    if relative.is_empty() {
        path.to_string()
    } else if relative.starts_with('[') {
        format!("{path}{relative}")
    } else {
        at(path, relative)
    }
}

/// The path of field `key` of the object at `path` (`""`: the top).
pub fn at(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A square array of arrays of finite numbers of one of the given sizes.
pub fn parse_square(
    v: &Value,
    path: &str,
    out: &mut Problems,
    sizes: &[usize],
) -> Option<DMatrix<f64>> {
    let Some(rows) = v.as_array() else {
        out.push(
            path,
            format!("expected an array of rows, found {}", kind_of(v)),
        );
        return None;
    };
    let n = rows.len();
    if !sizes.contains(&n) {
        out.push(
            path,
            format!(
                "expected {} rows, found {n}",
                sizes
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(" or ")
            ),
        );
        return None;
    }
    let mut m = DMatrix::zeros(n, n);
    let mut ok = true;
    for (i, row) in rows.iter().enumerate() {
        let rp = format!("{path}[{i}]");
        let Some(r) = numbers(row, &rp, out) else {
            ok = false;
            continue;
        };
        if r.len() != n {
            out.push(&rp, format!("row has {} entries, expected {n}", r.len()));
            ok = false;
            continue;
        }
        for (j, x) in r.into_iter().enumerate() {
            m[(i, j)] = x;
        }
    }
    ok.then_some(m)
}

/// A JSON array of finite numbers.
pub fn numbers(v: &Value, path: &str, out: &mut Problems) -> Option<Vec<f64>> {
    let Some(arr) = v.as_array() else {
        out.push(
            path,
            format!("expected an array of numbers, found {}", kind_of(v)),
        );
        return None;
    };
    // The element's path is written only for a problem: a large model
    // holds hundreds of thousands of numbers, nearly all of them good.
    let mut ok = true;
    let mut xs = Vec::with_capacity(arr.len());
    for (i, x) in arr.iter().enumerate() {
        match x.as_f64() {
            Some(x) if x.is_finite() => xs.push(x),
            _ => {
                ok = false;
                number(x, &format!("{path}[{i}]"), out);
            }
        }
    }
    ok.then_some(xs)
}

/// One finite JSON number.
pub fn number(v: &Value, path: &str, out: &mut Problems) -> Option<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Some(x),
        Some(x) => {
            out.push(path, format!("value must be finite, found {x}"));
            None
        }
        None => {
            out.push(path, format!("expected a number, found {}", kind_of(v)));
            None
        }
    }
}

/// A short description of a JSON value's type for messages.
pub fn kind_of(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("boolean {b}"),
        Value::Number(n) => format!("number {n}"),
        Value::String(s) => format!("string \"{s}\""),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

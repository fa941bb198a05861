//! The stiffness forms as file text, in one place: the words of each form,
//! the typed form as written ([`WrittenForm`], kept in the shape the user
//! chose), its reader (JSON → [`WrittenForm`], every problem at its JSON
//! path), its check (→ the [`StiffnessForm`] the solver uses), its writer
//! (serde, and a parsed form back to file text) and its scalers, which
//! change a form's springs *in the form the user wrote* — a `diagonal`
//! stays a `diagonal`, a form with `axes` keeps them, a strut stays a
//! strut. A new form is a new [`FormKind`] variant and its arms here.
//!
//! Units: translational entries N/m, rotational entries N·m/rad.

use std::fmt;

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

use super::error::Problem;
use super::json_read::{at, kind_of, number, numbers, under, Problems};
use super::stiffness::{RigidKind, StiffnessForm};

/// The spec's form words (§1, "Stiffness forms").
pub const FORM_KEYS: [&str; 6] = ["diagonal", "matrix", "axial", "rigid", "series", "parallel"];
/// The project's extension forms (`docs/model-extensions.md`).
pub const EXTENSION_KEYS: [&str; 1] = ["component"];
/// Keys that may stand beside a form word.
pub const MODIFIER_KEYS: [&str; 3] = ["axes", "direction", "note"];

/// What a form says, by its form word.
#[derive(Debug, Clone, PartialEq)]
pub enum FormKind {
    /// `"diagonal": [...]`: 3 entries (N/m) or 6 (rotations N·m/rad), in
    /// the form's axes.
    Diagonal(Vec<f64>),
    /// `"matrix": [[...]]`: rows of a symmetric positive semi-definite
    /// 3×3 (N/m) or 6×6 (N/m, N/rad, N·m/rad) matrix, in the form's axes.
    Matrix(Vec<Vec<f64>>),
    /// `"axial": k, "direction": n`: a strut of `k` N/m along `n` (global,
    /// any length but zero).
    Axial {
        /// Axial stiffness, N/m.
        k: f64,
        /// The strut's line, global coordinates (normalised by the check).
        direction: [f64; 3],
    },
    /// `"rigid": "translation" | "all"`: an exact constraint.
    Rigid(RigidKind),
    /// `"series": [...]`: compliances add.
    Series(Vec<WrittenForm>),
    /// `"parallel": [...]`: stiffnesses add.
    Parallel(Vec<WrittenForm>),
    /// `"component": {"type": …}`: a stiffness computed from hardware
    /// (`docs/components.md`), kept as written; the check evaluates it to a
    /// matrix in N/m and N·m/rad.
    Component(Value),
}

impl FormKind {
    /// The form word as the file spells it.
    pub fn word(&self) -> &'static str {
        match self {
            FormKind::Diagonal(_) => "diagonal",
            FormKind::Matrix(_) => "matrix",
            FormKind::Axial { .. } => "axial",
            FormKind::Rigid(_) => "rigid",
            FormKind::Series(_) => "series",
            FormKind::Parallel(_) => "parallel",
            FormKind::Component(_) => "component",
        }
    }
}

/// One stiffness form as written: its kind with its numbers (N/m,
/// N·m/rad), the optional local `axes` and the optional `note`.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenForm {
    /// The form word and what follows it.
    pub kind: FormKind,
    /// Three rows, the local x, y, z axes in global coordinates
    /// (orthonormal, checked by [`WrittenForm::check`]).
    pub axes: Option<[[f64; 3]; 3]>,
    /// Free text: where the numbers come from.
    pub note: Option<String>,
}

/// A connection's or the floor's `stiffness` as the file holds it: a
/// readable form, or text that is not one, kept as written with what is
/// wrong in it so that the model's check lists it with every other
/// problem of the file.
#[derive(Debug, Clone, PartialEq)]
pub enum FormText {
    /// A form of the spec or of the extensions.
    Form(WrittenForm),
    /// JSON that is no stiffness form.
    Unreadable {
        /// The value as written.
        text: Value,
        /// What is wrong, at paths relative to the form (`""` = the form
        /// itself, `diagonal[1]`, `series[0].rigid`).
        problems: Vec<Problem>,
    },
}

fn vec3(v: &Value, path: &str, out: &mut Problems) -> Option<[f64; 3]> {
    let xs = numbers(v, path, out)?;
    match xs.as_slice() {
        [x, y, z] => Some([*x, *y, *z]),
        _ => {
            out.push(path, format!("expected 3 numbers, found {}", xs.len()));
            None
        }
    }
}

fn rows(v: &Value, path: &str, out: &mut Problems) -> Option<Vec<Vec<f64>>> {
    let Some(list) = v.as_array() else {
        out.push(
            path,
            format!("expected an array of rows, found {}", kind_of(v)),
        );
        return None;
    };
    let read: Vec<Option<Vec<f64>>> = list
        .iter()
        .enumerate()
        .map(|(i, r)| numbers(r, &format!("{path}[{i}]"), out))
        .collect();
    read.into_iter().collect()
}

/// Checks that `rows` is square with one of `sizes` rows; the matrix.
fn square(
    rows: &[Vec<f64>],
    path: &str,
    out: &mut Problems,
    sizes: &[usize],
) -> Option<DMatrix<f64>> {
    let n = rows.len();
    if !sizes.contains(&n) {
        let sizes: Vec<String> = sizes.iter().map(ToString::to_string).collect();
        out.push(
            path,
            format!("expected {} rows, found {n}", sizes.join(" or ")),
        );
        return None;
    }
    let mut ok = true;
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            out.push(
                &format!("{path}[{i}]"),
                format!("row has {} entries, expected {n}", r.len()),
            );
            ok = false;
        }
        for (j, x) in r.iter().enumerate() {
            if !x.is_finite() {
                out.push(
                    &format!("{path}[{i}][{j}]"),
                    format!("value must be finite, found {x}"),
                );
                ok = false;
            }
        }
    }
    ok.then(|| DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

fn finite(x: f64, path: &str, out: &mut Problems) -> bool {
    if x.is_finite() {
        return true;
    }
    out.push(path, format!("value must be finite, found {x}"));
    false
}

fn check_axes(r: &[[f64; 3]; 3], path: &str, out: &mut Problems) -> Option<Matrix3<f64>> {
    let r = Matrix3::from_fn(|i, j| r[i][j]);
    if r.iter().any(|x| !x.is_finite()) {
        out.push(path, "axes must be finite");
        return None;
    }
    let err = (r * r.transpose() - Matrix3::identity()).abs().max();
    if err > 1e-6 {
        out.push(path, format!("axes must be three orthonormal rows (R Rᵀ deviates from the identity by {err:.2e})"));
        return None;
    }
    Some(r)
}

fn check_matrix(m: DMatrix<f64>, path: &str, out: &mut Problems) -> Option<DMatrix<f64>> {
    let scale = m.abs().max().max(f64::MIN_POSITIVE);
    let asym = (&m - m.transpose()).abs().max();
    if asym > 1e-9 * scale {
        let (i, j) = (0..m.nrows())
            .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
            .max_by(|a, b| {
                let da = (m[*a] - m[(a.1, a.0)]).abs();
                let db = (m[*b] - m[(b.1, b.0)]).abs();
                da.total_cmp(&db)
            })
            .unwrap_or((0, 0));
        out.push(
            path,
            format!(
                "stiffness matrix is not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                m[(i, j)],
                m[(j, i)]
            ),
        );
        return None;
    }
    let sym = (&m + m.transpose()) * 0.5;
    let min = sym.clone().symmetric_eigenvalues().min();
    if min < -1e-9 * scale {
        out.push(path, format!("stiffness matrix is indefinite: its smallest eigenvalue is {min:.4e} (a stiffness must be positive semi-definite)"));
        return None;
    }
    Some(sym)
}

fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn axes_of(r: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]])
}

impl WrittenForm {
    /// A form of `kind` without axes or note.
    pub fn new(kind: FormKind) -> Self {
        Self {
            kind,
            axes: None,
            note: None,
        }
    }

    /// `{"diagonal": k}`, k in N/m (and N·m/rad for entries 4–6).
    pub fn diagonal(k: Vec<f64>) -> Self {
        Self::new(FormKind::Diagonal(k))
    }

    /// `{"matrix": K}` (with `"axes"` when given), K in N/m and N·m/rad.
    pub fn matrix(k: &DMatrix<f64>, axes: Option<&Matrix3<f64>>) -> Self {
        Self {
            axes: axes.map(axes_of),
            ..Self::new(FormKind::Matrix(rows_of(k)))
        }
    }

    /// `{"axial": k, "direction": n}`: a strut of `k` N/m along `n`.
    pub fn axial(k: f64, direction: [f64; 3]) -> Self {
        Self::new(FormKind::Axial { k, direction })
    }

    /// `{"series": members}`.
    pub fn series(members: Vec<WrittenForm>) -> Self {
        Self::new(FormKind::Series(members))
    }

    /// `{"parallel": members}`.
    pub fn parallel(members: Vec<WrittenForm>) -> Self {
        Self::new(FormKind::Parallel(members))
    }

    /// Reads a form from JSON found at `path`, recording every problem of
    /// its shape (not an object, unknown or missing form word, a value of
    /// the wrong JSON type); `None` when it cannot be read. The values
    /// themselves (signs, symmetry, orthonormal axes) are judged by
    /// [`WrittenForm::check`].
    pub fn read(v: &Value, path: &str, out: &mut Problems) -> Option<WrittenForm> {
        let Some(obj) = v.as_object() else {
            out.push(path, format!("a stiffness form must be an object such as {{\"diagonal\": [kx, ky, kz]}}, found {}", kind_of(v)));
            return None;
        };
        let is_word = |k: &str| FORM_KEYS.contains(&k) || EXTENSION_KEYS.contains(&k);
        let words: Vec<&str> = obj
            .keys()
            .map(String::as_str)
            .filter(|k| is_word(k))
            .collect();
        for key in obj
            .keys()
            .filter(|k| !is_word(k) && !MODIFIER_KEYS.contains(&k.as_str()))
        {
            let all = FORM_KEYS
                .iter()
                .chain(&EXTENSION_KEYS)
                .chain(&MODIFIER_KEYS)
                .copied();
            let hint = super::names::closest(key, all)
                .map(|m| format!(": did you mean `{m}`?"))
                .unwrap_or_default();
            out.push(
                &at(path, key),
                format!(
                    "unknown field `{key}` in a stiffness form (expected one of {}){hint}",
                    FORM_KEYS.join(", ")
                ),
            );
        }
        let word = match words.as_slice() {
            [one] => *one,
            [] => {
                out.push(
                    path,
                    format!(
                        "stiffness form names none of {} or component",
                        FORM_KEYS.join(", ")
                    ),
                );
                return None;
            }
            many => {
                out.push(
                    path,
                    format!(
                        "stiffness form names several kinds at once: {}",
                        many.join(", ")
                    ),
                );
                return None;
            }
        };
        if obj.contains_key("direction") && word != "axial" {
            out.push(
                &at(path, "direction"),
                "`direction` belongs only to an axial form",
            );
        }
        let axes = match obj.get("axes") {
            Some(_) if word == "axial" || word == "rigid" => {
                out.push(
                    &at(path, "axes"),
                    format!("a `{word}` form cannot carry `axes`"),
                );
                None
            }
            Some(a) => {
                let ap = at(path, "axes");
                let r = rows(a, &ap, out)?;
                let n = r.len();
                if n != 3 {
                    out.push(&ap, format!("expected 3 rows, found {n}"));
                    return None;
                }
                let mut m = [[0.0; 3]; 3];
                for (i, row) in r.iter().enumerate() {
                    let [x, y, z] = row.as_slice() else {
                        out.push(
                            &format!("{ap}[{i}]"),
                            format!("row has {} entries, expected 3", row.len()),
                        );
                        return None;
                    };
                    m[i] = [*x, *y, *z];
                }
                Some(m)
            }
            None => None,
        };
        let note = match obj.get("note") {
            None => None,
            Some(Value::String(s)) => Some(s.clone()),
            Some(other) => {
                out.push(
                    &at(path, "note"),
                    format!("a note is free text, found {}", kind_of(other)),
                );
                None
            }
        };
        let sub = at(path, word);
        let body = &obj[word];
        let kind = match word {
            "diagonal" => FormKind::Diagonal(numbers(body, &sub, out)?),
            "matrix" => FormKind::Matrix(rows(body, &sub, out)?),
            "axial" => {
                let k = number(body, &sub, out);
                let direction = match obj.get("direction") {
                    Some(d) => vec3(d, &at(path, "direction"), out),
                    None => {
                        out.push(path, "an axial form needs a `direction` [nx, ny, nz]");
                        None
                    }
                };
                FormKind::Axial {
                    k: k?,
                    direction: direction?,
                }
            }
            "rigid" => match body.as_str() {
                Some("translation") => FormKind::Rigid(RigidKind::Translation),
                Some("all") => FormKind::Rigid(RigidKind::All),
                _ => {
                    out.push(
                        &sub,
                        format!("`rigid` must be \"translation\" or \"all\", found {body}"),
                    );
                    return None;
                }
            },
            "series" | "parallel" => {
                let Some(list) = body.as_array() else {
                    out.push(
                        &sub,
                        format!(
                            "`{word}` must be an array of stiffness forms, found {}",
                            kind_of(body)
                        ),
                    );
                    return None;
                };
                let members: Vec<Option<WrittenForm>> = list
                    .iter()
                    .enumerate()
                    .map(|(i, m)| WrittenForm::read(m, &format!("{sub}[{i}]"), out))
                    .collect();
                let members = members.into_iter().collect::<Option<Vec<_>>>()?;
                if word == "series" {
                    FormKind::Series(members)
                } else {
                    FormKind::Parallel(members)
                }
            }
            _ => FormKind::Component(body.clone()),
        };
        Some(WrittenForm { kind, axes, note })
    }

    /// Checks the form's values at `path` (entries 3 or 6 and not
    /// negative, matrices square, symmetric and positive semi-definite,
    /// axes orthonormal, a strut's direction not zero, a component
    /// computable) and gives the form the solver uses; `None` when it has
    /// problems (all recorded).
    pub fn check(&self, path: &str, out: &mut Problems) -> Option<StiffnessForm> {
        let axes = match &self.axes {
            Some(r) => Some(check_axes(r, &at(path, "axes"), out)?),
            None => None,
        };
        let sub = at(path, self.kind.word());
        match &self.kind {
            FormKind::Diagonal(k) => {
                if k.len() != 3 && k.len() != 6 {
                    out.push(
                        &sub,
                        format!("a diagonal stiffness has 3 or 6 entries, found {}", k.len()),
                    );
                    return None;
                }
                let mut ok = true;
                // Paths only for a problem: a large model has tens of
                // thousands of these.
                for (i, x) in k.iter().enumerate() {
                    if x.is_finite() && *x >= 0.0 {
                        continue;
                    }
                    let p = format!("{sub}[{i}]");
                    if finite(*x, &p, out) {
                        out.push(&p, format!("stiffness must not be negative, found {x}"));
                    }
                    ok = false;
                }
                ok.then(|| StiffnessForm::Diagonal { k: k.clone(), axes })
            }
            FormKind::Matrix(rows) => {
                let m = square(rows, &sub, out, &[3, 6])?;
                check_matrix(m, &sub, out).map(|k| StiffnessForm::Matrix { k, axes })
            }
            FormKind::Axial { k, direction } => {
                if !finite(*k, &sub, out) {
                    return None;
                }
                if *k < 0.0 {
                    out.push(&sub, format!("stiffness must not be negative, found {k}"));
                    return None;
                }
                let dpath = at(path, "direction");
                let d = Vector3::from(*direction);
                let n = d.norm();
                if !n.is_finite() {
                    out.push(&dpath, "direction must be finite");
                    return None;
                }
                if n < 1e-12 {
                    out.push(&dpath, "direction has zero length");
                    return None;
                }
                Some(StiffnessForm::Axial {
                    k: *k,
                    direction: d / n,
                })
            }
            FormKind::Rigid(r) => Some(StiffnessForm::Rigid(*r)),
            FormKind::Series(members) | FormKind::Parallel(members) => {
                if members.is_empty() {
                    out.push(
                        &sub,
                        format!("`{}` needs at least one member", self.kind.word()),
                    );
                    return None;
                }
                let checked: Vec<Option<StiffnessForm>> = members
                    .iter()
                    .enumerate()
                    .map(|(i, m)| m.check(&format!("{sub}[{i}]"), out))
                    .collect();
                let members = checked.into_iter().collect::<Option<Vec<_>>>()?;
                Some(if matches!(self.kind, FormKind::Series(_)) {
                    StiffnessForm::Series { members, axes }
                } else {
                    StiffnessForm::Parallel { members, axes }
                })
            }
            FormKind::Component(body) => {
                let spec: crate::components::ComponentSpec =
                    match serde_json::from_value(body.clone()) {
                        Ok(s) => s,
                        Err(e) => {
                            out.push(&sub, format!("component: {e}"));
                            return None;
                        }
                    };
                match spec.stiffness() {
                    Ok(k) => Some(StiffnessForm::Matrix { k, axes }),
                    Err(e) => {
                        out.push(&sub, format!("component: {e}"));
                        None
                    }
                }
            }
        }
    }

    /// The form's file text (keys in the order form word, `direction`,
    /// `axes`, `note`).
    pub fn to_value(&self) -> Value {
        let mut m = Map::new();
        let word = self.kind.word().to_string();
        match &self.kind {
            FormKind::Diagonal(k) => {
                m.insert(word, serde_json::json!(k));
            }
            FormKind::Matrix(rows) => {
                m.insert(word, serde_json::json!(rows));
            }
            FormKind::Axial { k, direction } => {
                m.insert(word, serde_json::json!(k));
                m.insert("direction".into(), serde_json::json!(direction));
            }
            FormKind::Rigid(r) => {
                m.insert(word, Value::String(r.name().into()));
            }
            FormKind::Series(members) | FormKind::Parallel(members) => {
                m.insert(
                    word,
                    Value::Array(members.iter().map(WrittenForm::to_value).collect()),
                );
            }
            FormKind::Component(body) => {
                m.insert(word, body.clone());
            }
        }
        if let Some(r) = &self.axes {
            m.insert("axes".into(), serde_json::json!(r));
        }
        if let Some(n) = &self.note {
            m.insert("note".into(), Value::String(n.clone()));
        }
        Value::Object(m)
    }

    /// The form with every spring number × `factor`: axes, directions,
    /// notes, exact constraints and the form's shape kept. `None` for a
    /// form whose numbers are not written in it (a `component`).
    pub fn scaled(&self, factor: f64) -> Option<WrittenForm> {
        let kind = match &self.kind {
            FormKind::Diagonal(k) => FormKind::Diagonal(k.iter().map(|x| x * factor).collect()),
            FormKind::Matrix(rows) => FormKind::Matrix(
                rows.iter()
                    .map(|r| r.iter().map(|x| x * factor).collect())
                    .collect(),
            ),
            FormKind::Axial { k, direction } => FormKind::Axial {
                k: k * factor,
                direction: *direction,
            },
            FormKind::Rigid(r) => FormKind::Rigid(*r),
            FormKind::Series(members) => FormKind::Series(
                members
                    .iter()
                    .map(|m| m.scaled(factor))
                    .collect::<Option<_>>()?,
            ),
            FormKind::Parallel(members) => FormKind::Parallel(
                members
                    .iter()
                    .map(|m| m.scaled(factor))
                    .collect::<Option<_>>()?,
            ),
            FormKind::Component(_) => return None,
        };
        Some(WrittenForm {
            kind,
            axes: self.axes,
            note: self.note.clone(),
        })
    }

    /// The first non-zero spring number of the form, depth first (the
    /// editor's reference for a factor), N/m or N·m/rad.
    pub fn first_number(&self) -> Option<f64> {
        let nonzero = |x: &&f64| **x != 0.0;
        match &self.kind {
            FormKind::Diagonal(k) => k.iter().find(nonzero).copied(),
            FormKind::Matrix(rows) => rows.iter().flatten().find(nonzero).copied(),
            FormKind::Axial { k, .. } => Some(*k).filter(|x| *x != 0.0),
            FormKind::Series(m) | FormKind::Parallel(m) => {
                m.iter().find_map(WrittenForm::first_number)
            }
            FormKind::Rigid(_) | FormKind::Component(_) => None,
        }
    }

    /// The factor between two forms of the same shape (`None` when the
    /// shapes differ or there is no non-zero number).
    pub fn ratio(&self, file: &WrittenForm) -> Option<f64> {
        let same_shape = std::mem::discriminant(&self.kind) == std::mem::discriminant(&file.kind)
            && self.axes.is_some() == file.axes.is_some()
            && self.note.is_some() == file.note.is_some();
        if !same_shape {
            return None;
        }
        Some(self.first_number()? / file.first_number()?)
    }
}

impl From<&StiffnessForm> for WrittenForm {
    /// The file text of a parsed form, `axes` included (a `component` was
    /// parsed to its matrix and is written as that matrix).
    fn from(form: &StiffnessForm) -> Self {
        let with_axes = |kind, axes: &Option<Matrix3<f64>>| WrittenForm {
            axes: axes.as_ref().map(axes_of),
            ..WrittenForm::new(kind)
        };
        match form {
            StiffnessForm::Diagonal { k, axes } => with_axes(FormKind::Diagonal(k.clone()), axes),
            StiffnessForm::Matrix { k, axes } => WrittenForm::matrix(k, axes.as_ref()),
            StiffnessForm::Series { members, axes } => with_axes(
                FormKind::Series(members.iter().map(WrittenForm::from).collect()),
                axes,
            ),
            StiffnessForm::Parallel { members, axes } => with_axes(
                FormKind::Parallel(members.iter().map(WrittenForm::from).collect()),
                axes,
            ),
            StiffnessForm::Axial { k, direction } => {
                WrittenForm::axial(*k, [direction.x, direction.y, direction.z])
            }
            StiffnessForm::Rigid(r) => WrittenForm::new(FormKind::Rigid(*r)),
        }
    }
}

impl FormText {
    /// Reads a form from the JSON of a file (see [`WrittenForm::read`]);
    /// what cannot be read is kept as written with its problems.
    pub fn read(text: Value) -> FormText {
        let mut problems = Problems::default();
        match WrittenForm::read(&text, "", &mut problems) {
            Some(form) if problems.0.is_empty() => FormText::Form(form),
            _ => FormText::Unreadable {
                text,
                problems: problems.0,
            },
        }
    }

    /// Checks the form found at `path` ([`WrittenForm::check`]); an
    /// unreadable text records its problems there.
    pub fn check(&self, path: &str, out: &mut Problems) -> Option<StiffnessForm> {
        match self {
            FormText::Form(f) => f.check(path, out),
            FormText::Unreadable { problems, .. } => {
                for p in problems {
                    out.push(&under(path, &p.path), p.message.clone());
                }
                None
            }
        }
    }

    /// The readable form, if it is one.
    pub fn form(&self) -> Option<&WrittenForm> {
        match self {
            FormText::Form(f) => Some(f),
            FormText::Unreadable { .. } => None,
        }
    }

    /// The form word of a readable form.
    pub fn word(&self) -> Option<&'static str> {
        self.form().map(|f| f.kind.word())
    }

    /// The entries of a top-level `diagonal` form, N/m and N·m/rad.
    pub fn diagonal(&self) -> Option<&[f64]> {
        match self.form()?.kind {
            FormKind::Diagonal(ref k) => Some(k.as_slice()),
            _ => None,
        }
    }

    /// The entries of a top-level `diagonal` form, to change them.
    pub fn diagonal_mut(&mut self) -> Option<&mut Vec<f64>> {
        match self {
            FormText::Form(WrittenForm {
                kind: FormKind::Diagonal(k),
                ..
            }) => Some(k),
            _ => None,
        }
    }

    /// The factor between this form and the file's form of the same shape
    /// ([`WrittenForm::ratio`]).
    pub fn ratio(&self, file: &FormText) -> Option<f64> {
        self.form()?.ratio(file.form()?)
    }

    /// The file text.
    pub fn to_value(&self) -> Value {
        match self {
            FormText::Form(f) => f.to_value(),
            FormText::Unreadable { text, .. } => text.clone(),
        }
    }
}

impl From<WrittenForm> for FormText {
    fn from(form: WrittenForm) -> Self {
        FormText::Form(form)
    }
}

impl From<&StiffnessForm> for FormText {
    fn from(form: &StiffnessForm) -> Self {
        FormText::Form(form.into())
    }
}

impl fmt::Display for FormText {
    /// The compact JSON text, as a note quotes a former form.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_value())
    }
}

impl Serialize for WrittenForm {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_value().serialize(s)
    }
}

impl Serialize for FormText {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_value().serialize(s)
    }
}

impl<'de> Deserialize<'de> for FormText {
    /// Any JSON value: a form, or text kept with its problems (so that the
    /// model's check lists them with the file's other problems, at their
    /// full paths).
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Value::deserialize(d).map(FormText::read)
    }
}

/// The form after a series spring of stiffness `k` (N/m) along each of
/// `along` (generalised unit directions, global), written in the form the
/// user chose: the spring is added in the form's own axes (`axes`, or
/// global), a `diagonal` stays a `diagonal` when the directions are its
/// axes, a `matrix` keeps its `axes`. `None` when the form has no such
/// writing (series, parallel, component, rigid): the caller then writes the
/// softened matrix.
pub fn with_series_spring(
    form: &StiffnessForm,
    along: &[Vector6<f64>],
    k: f64,
) -> Option<StiffnessForm> {
    let (base, axes, diagonal) = match form {
        StiffnessForm::Diagonal { k, axes } => (
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(k.clone())),
            *axes,
            true,
        ),
        StiffnessForm::Matrix { k, axes } => (k.clone(), *axes, false),
        _ => return None,
    };
    let n = base.nrows();
    let r = axes.unwrap_or_else(Matrix3::identity);
    // Local coordinates = R · global, for translations and rotations alike.
    let local: Vec<DMatrix<f64>> = along
        .iter()
        .map(|v| {
            let t = r * v.fixed_rows::<3>(0);
            let w = r * v.fixed_rows::<3>(3);
            DMatrix::from_fn(n, 1, |i, _| if i < 3 { t[i] } else { w[i - 3] })
        })
        .collect();
    // A direction with a part the form does not carry (a rotation of a 3×3
    // form) cannot be written in it.
    for (v, l) in along.iter().zip(&local) {
        if (l.norm() - v.norm()).abs() > 1e-9 {
            return None;
        }
    }
    let e = DMatrix::from_fn(n, local.len(), |i, c| local[c][(i, 0)]);
    // Woodbury: K = K₀ − K₀E (k I + EᵀK₀E)⁻¹ EᵀK₀ (exact also for singular K₀).
    let k0e = &base * &e;
    let s = e.transpose() * &k0e + DMatrix::identity(local.len(), local.len()) * k;
    let s_inv = s.try_inverse()?;
    let soft = &base - &k0e * s_inv * k0e.transpose();
    let soft = (&soft + soft.transpose()) * 0.5;
    let scale = soft.abs().max().max(f64::MIN_POSITIVE);
    let off_diagonal = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|(i, j)| i != j)
        .map(|ij| soft[ij].abs())
        .fold(0.0, f64::max);
    if diagonal && off_diagonal <= 1e-12 * scale {
        return Some(StiffnessForm::Diagonal {
            k: (0..n).map(|i| soft[(i, i)]).collect(),
            axes,
        });
    }
    Some(StiffnessForm::Matrix { k: soft, axes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn read(v: &Value) -> WrittenForm {
        let mut problems = Problems::default();
        let f = WrittenForm::read(v, "s", &mut problems);
        assert!(problems.0.is_empty(), "{:?}", problems.0);
        f.unwrap()
    }

    #[test]
    fn scaling_touches_stiffness_only() {
        let v = json!({"series": [{"diagonal": [1.0, 2.0, 3.0]}, {"axial": 4.0, "direction": [0, 0, 1]}], "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "note": "n"});
        let form = read(&v);
        let s = form.scaled(10.0).unwrap().to_value();
        assert_eq!(s["series"][0]["diagonal"][2], json!(30.0));
        assert_eq!(s["series"][1]["axial"], json!(40.0));
        assert_eq!(s["series"][1]["direction"], json!([0.0, 0.0, 1.0]));
        assert_eq!(
            s["axes"],
            json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        );
        assert_eq!(s["note"], v["note"]);
        assert!((read(&s).ratio(&form).unwrap() - 10.0).abs() < 1e-12);
        assert!(read(&json!({"component": {}})).scaled(2.0).is_none());
    }

    #[test]
    fn text_that_is_no_form_is_kept_with_its_problems_at_their_paths() {
        let v = json!({"series": [{"diagonal": [1.0, "x", 3.0]}, {"rigid": "welded"}], "axess": 1});
        let FormText::Unreadable { text, problems } = FormText::read(v.clone()) else {
            panic!("read as a form")
        };
        assert_eq!(text, v, "kept as written");
        let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(paths, ["axess", "series[0].diagonal[1]", "series[1].rigid"]);
        assert!(
            problems[0].message.contains("did you mean `axes`?"),
            "{problems:?}"
        );
        let mut out = Problems::default();
        assert!(FormText::read(v)
            .check("connections[2].stiffness", &mut out)
            .is_none());
        assert_eq!(
            out.0[1].path,
            "connections[2].stiffness.series[0].diagonal[1]"
        );
        assert!(
            out.0[1].message.contains("expected a number"),
            "{:?}",
            out.0
        );
    }

    #[test]
    fn values_are_judged_by_the_check_with_full_paths() {
        let mut out = Problems::default();
        let f = read(&json!({"diagonal": [1.0, -2.0, 3.0]}));
        assert!(f.check("c", &mut out).is_none());
        assert_eq!(out.0[0].path, "c.diagonal[1]");
        assert!(out.0[0].message.contains("negative"));
        let strut = read(&json!({"axial": 2e6, "direction": [0, 3, 4]}));
        let Some(StiffnessForm::Axial { k, direction }) = strut.check("c", &mut out) else {
            panic!("{:?}", out.0)
        };
        assert_eq!(k, 2e6);
        assert!((direction - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
    }

    fn unit(i: usize) -> Vector6<f64> {
        let mut v = Vector6::zeros();
        v[i] = 1.0;
        v
    }

    #[test]
    fn series_spring_on_a_diagonal_stays_a_diagonal() {
        // k_x = 1e6 in series with 1e6: half (compliances add); y, z untouched.
        let form = StiffnessForm::Diagonal {
            k: vec![1e6, 2e6, 3e6],
            axes: None,
        };
        let out = with_series_spring(&form, &[unit(0)], 1e6).unwrap();
        let StiffnessForm::Diagonal { k, axes: None } = out else {
            panic!("{out:?}")
        };
        assert!(
            (k[0] - 5e5).abs() < 1e-6 && k[1] == 2e6 && k[2] == 3e6,
            "{k:?}"
        );
    }

    #[test]
    fn series_spring_keeps_the_forms_axes() {
        // Local x is global y: a spring along global y softens local x.
        let r = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let form = StiffnessForm::Diagonal {
            k: vec![4e6, 1e6, 1e6],
            axes: Some(r),
        };
        let out = with_series_spring(&form, &[unit(1)], 4e6).unwrap();
        let StiffnessForm::Diagonal { k, axes: Some(a) } = &out else {
            panic!("{out:?}")
        };
        assert_eq!(*a, r);
        assert!(
            (k[0] - 2e6).abs() < 1e-6 && (k[1] - 1e6).abs() < 1e-6,
            "{k:?}"
        );
        // The same global stiffness as the Woodbury matrix in global axes.
        let before = form.effective().unwrap().k;
        let after = out.effective().unwrap().k;
        let kyy = before[(1, 1)] * 4e6 / (before[(1, 1)] + 4e6);
        assert!((after[(1, 1)] - kyy).abs() < 1e-6 * kyy);
    }

    #[test]
    fn a_slanted_spring_on_a_diagonal_becomes_a_matrix_in_its_axes() {
        let d = (unit(0) + unit(1)).normalize();
        let form = StiffnessForm::Diagonal {
            k: vec![1e6, 2e6, 3e6],
            axes: None,
        };
        let out = with_series_spring(&form, &[d], 1e6).unwrap();
        assert!(
            matches!(out, StiffnessForm::Matrix { axes: None, .. }),
            "{out:?}"
        );
    }

    #[test]
    fn writer_round_trips_through_the_parser() {
        let r = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let form = StiffnessForm::Series {
            members: vec![
                StiffnessForm::Diagonal {
                    k: vec![1e6, 2e6, 3e6],
                    axes: Some(r),
                },
                StiffnessForm::Matrix {
                    k: DMatrix::identity(3, 3) * 5e6,
                    axes: Some(r),
                },
            ],
            axes: None,
        };
        let text = WrittenForm::from(&form).to_value();
        let mut problems = Problems::default();
        let back = read(&text).check("s", &mut problems);
        assert!(problems.0.is_empty(), "{:?}", problems.0);
        assert_eq!(back, Some(form));
    }
}

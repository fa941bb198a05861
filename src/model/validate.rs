//! From the file as written ([`RawModel`]) to a checked [`Model`]: every
//! problem is collected with its JSON path before failing, and warnings are
//! returned for what is legal but probably unintended.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

use super::error::ModelError;
use super::json_read::{checked_at, kind_of, numbers, parse_square, Problems};
use super::names::{check_unknown_keys, closest, name_subjects};
use super::raw::{RawBody, RawConnection, RawModel, MODEL_FORMAT};
use super::stiffness::StiffnessForm;
use super::types::{Body, Connection, Damping, Floor, Model, Surface, STANDARD_GRAVITY};
use super::vocab::FloorCondition;
use rayon::prelude::*;

/// Checks a raw model. `file` names the file in messages.
pub fn validate(raw: &RawModel, file: &str) -> Result<(Model, Vec<String>), ModelError> {
    let mut out = Problems::default();
    if raw.format != MODEL_FORMAT {
        out.push(
            "format",
            format!("expected \"{MODEL_FORMAT}\", found \"{}\"", raw.format),
        );
    }
    let gravity = raw.gravity.unwrap_or(STANDARD_GRAVITY);
    if gravity.iter().any(|g| !g.is_finite()) {
        out.push("gravity", "gravity must be finite");
    }
    let bodies = check_bodies(raw, &mut out);
    let names: HashMap<&str, usize> = raw
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| (b.name.as_str(), i))
        .collect();
    let connections = check_connections(raw, &names, &mut out);
    let floor = check_floor(raw, &mut out);
    check_unknown_keys(raw, &mut out);
    let damping = check_damping(raw, &mut out);
    if let (Some(Floor::Compliant(f)), Some(conns)) = (&floor, &connections) {
        for (i, c) in conns.iter().enumerate().filter(|(_, c)| c.is_grounded()) {
            let chain = StiffnessForm::Series {
                members: vec![c.stiffness.clone(), f.clone()],
                axes: None,
            };
            if let Err(e) = chain.effective() {
                out.push(
                    &format!("connections[{i}].stiffness"),
                    format!("in series with the compliant floor: {e}"),
                );
            }
        }
    }
    if !out.0.is_empty() {
        name_subjects(raw, &mut out.0);
        return Err(ModelError::Invalid {
            file: file.to_string(),
            problems: out.0,
        });
    }
    let model = Model {
        name: raw.name.clone().unwrap_or_else(|| file.to_string()),
        gravity: Vector3::from(gravity),
        bodies: bodies.unwrap_or_default(),
        connections: connections.unwrap_or_default(),
        floor: floor.unwrap_or(Floor::AsModeled),
        damping,
    };
    let mut warnings = warnings(&model);
    warnings.extend(super::plausible::warnings(&model));
    Ok((model, warnings))
}

/// Whether all three coordinates are finite; `path` is built only for a
/// problem (a 10 000-body file would otherwise format a path per field).
fn finite3(v: &[f64; 3], path: impl FnOnce() -> String, out: &mut Problems) -> bool {
    let ok = v.iter().all(|x| x.is_finite());
    if !ok {
        out.push(&path(), "coordinates must be finite");
    }
    ok
}

/// Checks each record on its own (on every core for a large file), with
/// the problems gathered in file order; the values of the records that
/// passed.
fn each_checked<R: Sync, T: Send>(
    records: &[R],
    check: impl Fn(usize, &R, &mut Problems) -> Option<T> + Sync,
    out: &mut Problems,
) -> Vec<T> {
    let one = |(i, r): (usize, &R)| {
        let mut problems = Problems::default();
        let value = check(i, r, &mut problems);
        (value, problems)
    };
    let checked: Vec<(Option<T>, Problems)> = if records.len() >= PARALLEL_CHECKS {
        records.par_iter().enumerate().map(one).collect()
    } else {
        records.iter().enumerate().map(one).collect()
    };
    let mut values = Vec::with_capacity(checked.len());
    for (value, problems) in checked {
        out.0.extend(problems.0);
        values.extend(value);
    }
    values
}

/// Records from which a file's bodies and connections are checked on
/// every core.
const PARALLEL_CHECKS: usize = 2000;

/// For each record, the earlier record of the same name, if any (names
/// `skip` leaves out are not compared).
fn earlier_of_name<'a>(
    names: impl Iterator<Item = &'a str>,
    skip: impl Fn(&str) -> bool,
) -> Vec<Option<usize>> {
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(names.size_hint().0);
    names
        .enumerate()
        .map(|(i, name)| {
            if skip(name) {
                None
            } else {
                seen.insert(name, i)
            }
        })
        .collect()
}

fn check_bodies(raw: &RawModel, out: &mut Problems) -> Option<Vec<Body>> {
    let before = out.0.len();
    if raw.bodies.is_empty() {
        out.push("bodies", "a model needs at least one body");
    }
    let earlier = earlier_of_name(raw.bodies.iter().map(|b| b.name.as_str()), |name| {
        name.trim().is_empty() || name == "ground"
    });
    let check = |i: usize, b: &RawBody, out: &mut Problems| {
        // Paths are written only for a problem.
        let p = || format!("bodies[{i}]");
        if b.name.trim().is_empty() {
            out.push(&format!("{}.name", p()), "name must not be empty");
        } else if b.name == "ground" {
            out.push(
                &format!("{}.name", p()),
                "`ground` is reserved for the fixed floor",
            );
        } else if let Some(j) = earlier[i] {
            out.push(
                &format!("{}.name", p()),
                format!("duplicate body name `{}` (also bodies[{j}])", b.name),
            );
        }
        if !(b.mass.is_finite() && b.mass > 0.0) {
            out.push(
                &format!("{}.mass", p()),
                format!("mass must be positive and finite, found {}", b.mass),
            );
        }
        finite3(&b.com, || format!("{}.com", p()), out);
        let inertia = checked_at(
            || format!("{}.inertia", p()),
            out,
            |own| check_inertia(&b.inertia, "", own),
        );
        let mut surfaces = Vec::new();
        for (s_i, s) in b.surfaces.iter().enumerate() {
            let sp = |field: &str| format!("{}.surfaces[{s_i}].{field}", p());
            let ok = finite3(&s.center, || sp("center"), out)
                & finite3(&s.half_u, || sp("half_u"), out)
                & finite3(&s.half_v, || sp("half_v"), out);
            if ok {
                surfaces.push(Surface {
                    center: Vector3::from(s.center),
                    half_u: Vector3::from(s.half_u),
                    half_v: Vector3::from(s.half_v),
                });
            }
        }
        inertia.map(|inertia| Body {
            name: b.name.clone(),
            mass_kg: b.mass,
            com: Vector3::from(b.com),
            inertia,
            surfaces,
        })
    };
    let bodies = each_checked(&raw.bodies, check, out);
    (out.0.len() == before).then_some(bodies)
}

/// The inertia tensor from `[Jxx, Jyy, Jzz]` or a full 3×3, checked to be
/// symmetric, positive definite and to obey the triangle inequality of its
/// principal moments (J1 + J2 ≥ J3 for every ordering).
fn check_inertia(v: &Value, path: &str, out: &mut Problems) -> Option<Matrix3<f64>> {
    let j = match v {
        Value::Array(a) if a.iter().all(Value::is_number) || a.iter().all(|x| !x.is_array()) => {
            let xs = numbers(v, path, out)?;
            if xs.len() != 3 {
                out.push(
                    path,
                    format!(
                        "principal inertia has 3 entries [Jxx, Jyy, Jzz], found {}",
                        xs.len()
                    ),
                );
                return None;
            }
            Matrix3::from_diagonal(&Vector3::new(xs[0], xs[1], xs[2]))
        }
        Value::Array(_) => {
            let m = parse_square(v, path, out, &[3])?;
            Matrix3::from_fn(|i, k| m[(i, k)])
        }
        other => {
            out.push(
                path,
                format!(
                    "inertia must be [Jxx, Jyy, Jzz] or a 3×3 tensor, found {}",
                    kind_of(other)
                ),
            );
            return None;
        }
    };
    let scale = j.abs().max().max(f64::MIN_POSITIVE);
    if (j - j.transpose()).abs().max() > 1e-9 * scale {
        out.push(path, "inertia tensor is not symmetric");
        return None;
    }
    let mut p: Vec<f64> = j.symmetric_eigenvalues().iter().copied().collect();
    p.sort_by(f64::total_cmp);
    if p[0] <= 0.0 {
        out.push(
            path,
            format!(
                "inertia must be positive definite, its smallest principal moment is {:.6e} kg·m²",
                p[0]
            ),
        );
        return None;
    }
    if p[0] + p[1] < p[2] * (1.0 - 1e-9) {
        out.push(path, format!(
            "principal moments {:.6e}, {:.6e}, {:.6e} kg·m² break the triangle inequality ({:.6e} + {:.6e} < {:.6e}): no real body has them",
            p[0], p[1], p[2], p[0], p[1], p[2]
        ));
        return None;
    }
    Some(j)
}

fn check_connections(
    raw: &RawModel,
    names: &HashMap<&str, usize>,
    out: &mut Problems,
) -> Option<Vec<Connection>> {
    let before = out.0.len();
    let earlier = earlier_of_name(raw.connections.iter().map(|c| c.name.as_str()), |name| {
        name.trim().is_empty()
    });
    let check = |i: usize, c: &RawConnection, out: &mut Problems| {
        // Paths are written only for a problem.
        let p = || format!("connections[{i}]");
        if c.name.trim().is_empty() {
            out.push(&format!("{}.name", p()), "name must not be empty");
        } else if let Some(j) = earlier[i] {
            out.push(
                &format!("{}.name", p()),
                format!(
                    "duplicate connection name `{}` (also connections[{j}])",
                    c.name
                ),
            );
        }
        let mut ends = [None, None];
        let mut ends_ok = true;
        for (k, name) in c.bodies.iter().enumerate() {
            if name == "ground" {
                continue;
            }
            match names.get(name.as_str()) {
                Some(&b) => ends[k] = Some(b),
                None => {
                    ends_ok = false;
                    let hint = closest(name, names.keys().copied())
                        .map(|n| format!(" (did you mean `{n}`?)"))
                        .unwrap_or_default();
                    out.push(
                        &format!("{}.bodies[{k}]", p()),
                        format!(
                            "connection `{}` refers to unknown body `{name}`{hint}",
                            c.name
                        ),
                    );
                }
            }
        }
        if ends_ok && c.bodies[0] == c.bodies[1] {
            out.push(
                &format!("{}.bodies", p()),
                format!("connection `{}` joins `{}` to itself", c.name, c.bodies[0]),
            );
        }
        let point_ok = finite3(&c.point, || format!("{}.point", p()), out);
        if let Some(eta) = c.loss_factor {
            if !(eta.is_finite() && eta >= 0.0) {
                out.push(
                    &format!("{}.loss_factor", p()),
                    format!("a loss factor must be finite and ≥ 0 (elastomers 0.1–0.3, bolted steel 0.001–0.01), found {eta}"),
                );
            }
        }
        let sp = || format!("{}.stiffness", p());
        let form = checked_at(sp, out, |own| c.stiffness.check("", own));
        if let Some(f) = &form {
            if let Err(e) = f.effective() {
                out.push(&sp(), e);
            }
        }
        match (form, ends_ok, point_ok) {
            (Some(stiffness), true, true) => Some(Connection {
                name: c.name.clone(),
                body_a: ends[0],
                body_b: ends[1],
                point: Vector3::from(c.point),
                role: c.role.clone(),
                stiffness,
                loss_factor: c.loss_factor,
            }),
            _ => None,
        }
    };
    let conns = each_checked(&raw.connections, check, out);
    (out.0.len() == before).then_some(conns)
}

fn check_floor(raw: &RawModel, out: &mut Problems) -> Option<Floor> {
    let Some(f) = &raw.floor else {
        return Some(Floor::AsModeled);
    };
    let floor = match f.condition {
        FloorCondition::AsModeled => Floor::AsModeled,
        FloorCondition::Free => Floor::Free,
        FloorCondition::Bolted => Floor::Bolted,
        FloorCondition::Compliant => match &f.stiffness {
            Some(s) => Floor::Compliant(s.check("floor.stiffness", out)?),
            None => {
                out.push(
                    "floor.stiffness",
                    "a compliant floor needs a `stiffness` form",
                );
                return None;
            }
        },
    };
    Some(floor)
}

/// The model's damping (spec §5): ζ finite in [0, 1), default 0.02.
fn check_damping(raw: &RawModel, out: &mut Problems) -> Damping {
    let mut damping = Damping::default();
    if let Some(zeta) = raw.damping.as_ref().and_then(|d| d.modal_ratio) {
        if zeta.is_finite() && (0.0..1.0).contains(&zeta) {
            damping.modal_ratio = zeta;
        } else {
            out.push(
                "damping.modal_ratio",
                format!("a modal damping ratio must be finite, ≥ 0 and < 1 (fraction of critical; 0.02 is typical), found {zeta}"),
            );
        }
    }
    damping
}

fn warnings(model: &Model) -> Vec<String> {
    let mut w = Vec::new();
    let n = model.bodies.len();
    // Union-find over bodies; index n stands for the ground.
    let mut parent: Vec<usize> = (0..=n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut touched = vec![false; n];
    for c in &model.connections {
        let a = c.body_a.unwrap_or(n);
        let b = c.body_b.unwrap_or(n);
        for i in [a, b].into_iter().filter(|&i| i < n) {
            touched[i] = true;
        }
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        parent[ra] = rb;
    }
    if !matches!(model.floor, Floor::Free) {
        let ground = find(&mut parent, n);
        for (i, b) in model.bodies.iter().enumerate() {
            if !touched[i] {
                w.push(format!("body `{}` has no connection: nothing holds it, so it will have six rigid-body modes", b.name));
            } else if find(&mut parent, i) != ground {
                w.push(format!("body `{}` is not connected to the ground through any chain of connections: expect rigid-body modes", b.name));
            }
        }
    }
    // The smallest and largest positive diagonal stiffness, translational
    // and rotational, in one pass over the connections.
    let mut span = [(f64::INFINITY, 0.0f64); 2];
    for c in &model.connections {
        if let Ok(e) = c.stiffness.effective() {
            for i in 0..6 {
                let k = e.k[(i, i)];
                if k > 0.0 {
                    let (lo, hi) = &mut span[i / 3];
                    *lo = lo.min(k);
                    *hi = hi.max(k);
                }
            }
        }
    }
    for (label, (lo, hi)) in ["translational", "rotational"].into_iter().zip(span) {
        if hi > 0.0 && hi / lo > 1e10 {
            w.push(format!(
                "{label} stiffnesses span {:.1} decades ({lo:.3e} to {hi:.3e}): the eigenproblem may lose accuracy; use a rigid form for connections meant to be rigid",
                (hi / lo).log10()
            ));
        }
    }
    w
}

#[cfg(test)]
mod tests {
    /// `n` bodies in a row, each on a mount to the ground and a stage to
    /// the one before.
    fn row(n: usize) -> serde_json::Value {
        let mut bodies = Vec::new();
        let mut connections = Vec::new();
        for i in 0..n {
            bodies.push(serde_json::json!({"name": format!("b{i}"), "mass": 2.0,
                "com": [i, 0, 0], "inertia": [0.1, 0.1, 0.1]}));
            connections.push(serde_json::json!({"name": format!("m{i}"),
                "bodies": [format!("b{i}"), "ground"], "point": [i, 0, 0],
                "stiffness": {"diagonal": [1e6, 1e6, 1e6]}}));
            if i > 0 {
                connections.push(serde_json::json!({"name": format!("s{i}"),
                    "bodies": [format!("b{i}"), format!("b{}", i - 1)], "point": [i, 0, 0],
                    "stiffness": {"diagonal": [1e6, 1e6, 1e6, 10, 10, 10]}}));
            }
        }
        serde_json::json!({"format": "modescope-model/1", "bodies": bodies,
            "connections": connections})
    }

    /// A large file's records are checked on every core; its problems
    /// still come in file order, each duplicate naming the record before.
    #[test]
    fn problems_of_a_large_file_come_in_file_order() {
        let mut raw = row(2100);
        assert!(raw["bodies"].as_array().unwrap().len() >= super::PARALLEL_CHECKS);
        assert!(crate::model::parse(&raw.to_string(), "big.json").is_ok());
        let conns = raw["connections"].as_array_mut().unwrap();
        conns[2400]["bodies"][0] = "nowhere".into();
        conns[1700]["name"] = conns[10]["name"].clone();
        conns[5]["stiffness"]["diagonal"][0] = (-1.0).into();
        // Paths inside a field, written only once a problem is found.
        conns[7]["stiffness"] = serde_json::json!({"series": [{"diagonal": [1, 2, 3]}, {"axial": -4, "direction": [0, 0, 1]}]});
        let bodies = raw["bodies"].as_array_mut().unwrap();
        bodies[1450]["mass"] = (-1.0).into();
        bodies[300]["name"] = bodies[2]["name"].clone();
        bodies[1460]["inertia"][1] = "heavy".into();
        bodies[1470]["inertia"] = serde_json::json!([[1, 0, 0], [0, 1], [0, 0, 1]]);
        let err = crate::model::parse(&raw.to_string(), "big.json").unwrap_err();
        let crate::model::ModelError::Invalid { problems, .. } = err else {
            panic!("{err}")
        };
        let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(
            paths,
            [
                "bodies[300].name",
                "bodies[1450].mass",
                "bodies[1460].inertia[1]",
                "bodies[1470].inertia[1]",
                "connections[5].stiffness.diagonal[0]",
                "connections[7].stiffness.series[1].axial",
                // The connections of the renamed body 300.
                "connections[599].bodies[0]",
                "connections[600].bodies[0]",
                "connections[602].bodies[1]",
                "connections[1700].name",
                "connections[2400].bodies[0]",
            ]
        );
        assert!(
            problems[0].message.contains("also bodies[2]"),
            "{}",
            problems[0].message
        );
        assert!(problems[9].message.contains("also connections[10]"));
    }
}

//! Reading a model file and its per-item records (bodies, their surfaces,
//! connections) field by field.
//!
//! Derived with `#[serde(flatten)]` (to keep unknown keys), each object
//! would be buffered whole before its fields are matched (the top level:
//! the whole file); a 10 000-body file then spends most of its parse in
//! the buffering. These visitors
//! read each known key straight into its field and only the unknown ones
//! into `extra`, with the derive's messages (`missing field`, `duplicate
//! field`) so that errors read as before.

use std::borrow::Cow;
use std::fmt;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use serde_json::value::RawValue;
use serde_json::{Map, Value};

use super::form::FormText;
use super::raw::{RawBody, RawConnection, RawDamping, RawFloor, RawModel, RawSurface};
use super::vocab::Role;

/// Sets `slot` from the map's next value, or fails on a second `key`.
fn once<'de, T: Deserialize<'de>, A: MapAccess<'de>>(
    slot: &mut Option<T>,
    key: &'static str,
    map: &mut A,
) -> Result<(), A::Error> {
    if slot.is_some() {
        return Err(de::Error::duplicate_field(key));
    }
    *slot = Some(map.next_value()?);
    Ok(())
}

/// The value of a required field, or the derive's `missing field` error.
fn required<T, E: de::Error>(slot: Option<T>, key: &'static str) -> Result<T, E> {
    slot.ok_or_else(|| de::Error::missing_field(key))
}

/// An unknown key's value, kept for the round trip (a repeated unknown
/// key keeps its last value, as a JSON object does).
fn keep<'de, A: MapAccess<'de>>(
    extra: &mut Map<String, Value>,
    key: Key<'de>,
    map: &mut A,
) -> Result<(), A::Error> {
    let value: Value = map.next_value()?;
    extra.insert(key.0.into_owned(), value);
    Ok(())
}

/// A record's key as the text holds it: borrowed where it is written
/// without escapes, so that a known key is matched without a copy (five
/// to seven per record, 300 000 on a 10 000-body file); only an unknown
/// one is kept, in `extra`.
struct Key<'de>(Cow<'de, str>);

impl<'de> Deserialize<'de> for Key<'de> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_str(KeyVisitor)
    }
}

struct KeyVisitor;

impl<'de> Visitor<'de> for KeyVisitor {
    type Value = Key<'de>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a key")
    }

    fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Key<'de>, E> {
        Ok(Key(Cow::Borrowed(v)))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Key<'de>, E> {
        Ok(Key(Cow::Owned(v.to_owned())))
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<Key<'de>, E> {
        Ok(Key(Cow::Owned(v)))
    }
}

struct BodyVisitor;

impl<'de> Visitor<'de> for BodyVisitor {
    type Value = RawBody;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a body object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawBody, A::Error> {
        let (mut name, mut mass, mut com, mut inertia) = (None, None, None, None);
        let (mut surfaces, mut note) = (None, None::<Option<String>>);
        let mut extra = Map::new();
        while let Some(key) = map.next_key::<Key<'de>>()? {
            match key.0.as_ref() {
                "name" => once(&mut name, "name", &mut map)?,
                "mass" => once(&mut mass, "mass", &mut map)?,
                "com" => once(&mut com, "com", &mut map)?,
                "inertia" => once(&mut inertia, "inertia", &mut map)?,
                "surfaces" => once(&mut surfaces, "surfaces", &mut map)?,
                "note" => once(&mut note, "note", &mut map)?,
                _ => keep(&mut extra, key, &mut map)?,
            }
        }
        Ok(RawBody {
            name: required(name, "name")?,
            mass: required(mass, "mass")?,
            com: required(com, "com")?,
            inertia: required(inertia, "inertia")?,
            surfaces: surfaces.unwrap_or_default(),
            note: note.flatten(),
            extra,
        })
    }
}

impl<'de> Deserialize<'de> for RawBody {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(BodyVisitor)
    }
}

struct SurfaceVisitor;

impl<'de> Visitor<'de> for SurfaceVisitor {
    type Value = RawSurface;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a surface object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawSurface, A::Error> {
        let (mut center, mut half_u, mut half_v) = (None, None, None);
        let mut extra = Map::new();
        while let Some(key) = map.next_key::<Key<'de>>()? {
            match key.0.as_ref() {
                "center" => once(&mut center, "center", &mut map)?,
                "half_u" => once(&mut half_u, "half_u", &mut map)?,
                "half_v" => once(&mut half_v, "half_v", &mut map)?,
                _ => keep(&mut extra, key, &mut map)?,
            }
        }
        Ok(RawSurface {
            center: required(center, "center")?,
            half_u: required(half_u, "half_u")?,
            half_v: required(half_v, "half_v")?,
            extra,
        })
    }
}

impl<'de> Deserialize<'de> for RawSurface {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(SurfaceVisitor)
    }
}

struct ConnectionVisitor;

impl<'de> Visitor<'de> for ConnectionVisitor {
    type Value = RawConnection;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a connection object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawConnection, A::Error> {
        let (mut name, mut bodies, mut point) = (None, None, None);
        let mut stiffness = None::<FormText>;
        let mut role = None::<Option<Role>>;
        let mut loss_factor = None::<Option<f64>>;
        let mut note = None::<Option<String>>;
        let mut extra = Map::new();
        while let Some(key) = map.next_key::<Key<'de>>()? {
            match key.0.as_ref() {
                "name" => once(&mut name, "name", &mut map)?,
                "bodies" => once(&mut bodies, "bodies", &mut map)?,
                "point" => once(&mut point, "point", &mut map)?,
                "stiffness" => once(&mut stiffness, "stiffness", &mut map)?,
                "role" => once(&mut role, "role", &mut map)?,
                "loss_factor" => once(&mut loss_factor, "loss_factor", &mut map)?,
                "note" => once(&mut note, "note", &mut map)?,
                _ => keep(&mut extra, key, &mut map)?,
            }
        }
        Ok(RawConnection {
            name: required(name, "name")?,
            bodies: required(bodies, "bodies")?,
            point: required(point, "point")?,
            stiffness: required(stiffness, "stiffness")?,
            role: role.flatten(),
            loss_factor: loss_factor.flatten(),
            note: note.flatten(),
            extra,
        })
    }
}

impl<'de> Deserialize<'de> for RawConnection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(ConnectionVisitor)
    }
}

/// A model file's top level with its bodies read as `B` and its
/// connections as `C`: the records themselves, or their raw text for a
/// parallel parse ([`parse_parallel`]).
struct Top<B, C> {
    format: String,
    name: Option<String>,
    gravity: Option<[f64; 3]>,
    bodies: Vec<B>,
    connections: Vec<C>,
    floor: Option<RawFloor>,
    damping: Option<RawDamping>,
    note: Option<String>,
    extra: Map<String, Value>,
}

impl<B, C> Top<B, C> {
    fn into_raw(self, bodies: Vec<RawBody>, connections: Vec<RawConnection>) -> RawModel {
        RawModel {
            format: self.format,
            name: self.name,
            gravity: self.gravity,
            bodies,
            connections,
            floor: self.floor,
            damping: self.damping,
            note: self.note,
            extra: self.extra,
        }
    }
}

struct ModelVisitor<B, C>(PhantomData<(B, C)>);

impl<'de, B: Deserialize<'de>, C: Deserialize<'de>> Visitor<'de> for ModelVisitor<B, C> {
    type Value = Top<B, C>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a model object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Top<B, C>, A::Error> {
        let mut format = None;
        let mut name = None::<Option<String>>;
        let mut gravity = None::<Option<[f64; 3]>>;
        let (mut bodies, mut connections) = (None, None);
        let mut floor = None::<Option<RawFloor>>;
        let mut damping = None::<Option<RawDamping>>;
        let mut note = None::<Option<String>>;
        let mut extra = Map::new();
        while let Some(key) = map.next_key::<Key<'de>>()? {
            match key.0.as_ref() {
                "format" => once(&mut format, "format", &mut map)?,
                "name" => once(&mut name, "name", &mut map)?,
                "gravity" => once(&mut gravity, "gravity", &mut map)?,
                "bodies" => once(&mut bodies, "bodies", &mut map)?,
                "connections" => once(&mut connections, "connections", &mut map)?,
                "floor" => once(&mut floor, "floor", &mut map)?,
                "damping" => once(&mut damping, "damping", &mut map)?,
                "note" => once(&mut note, "note", &mut map)?,
                _ => keep(&mut extra, key, &mut map)?,
            }
        }
        Ok(Top {
            format: required(format, "format")?,
            name: name.flatten(),
            gravity: gravity.flatten(),
            bodies: bodies.unwrap_or_default(),
            connections: connections.unwrap_or_default(),
            floor: floor.flatten(),
            damping: damping.flatten(),
            note: note.flatten(),
            extra,
        })
    }
}

impl<'de> Deserialize<'de> for RawModel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut top = d.deserialize_map(ModelVisitor::<RawBody, RawConnection>(PhantomData))?;
        let (bodies, connections) = (
            std::mem::take(&mut top.bodies),
            std::mem::take(&mut top.connections),
        );
        Ok(top.into_raw(bodies, connections))
    }
}

/// Parses a model text with its bodies and connections read on every
/// core: the top level is read with each record kept as its raw text
/// (checked as JSON, not yet read), then the records are read side by
/// side. `None` when anything fails; the caller then reads the text on
/// one thread, which names the failure at its path.
pub fn parse_parallel(text: &str) -> Option<RawModel> {
    // The two long lists are cut into records by a quick scan first
    // (`json_split.rs`); a list written otherwise (its key escaped) is
    // kept as raw values by the reader instead.
    let split = super::json_split::split(text)?;
    let mut de = serde_json::Deserializer::from_str(&split.rest);
    let top = de
        .deserialize_map(ModelVisitor::<&RawValue, &RawValue>(PhantomData))
        .ok()?;
    de.end().ok()?;
    let bodies = records(&spans(split.bodies, &top.bodies))?;
    let connections = records(&spans(split.connections, &top.connections))?;
    Some(top.into_raw(bodies, connections))
}

/// A list's records: as cut by the scan, or else from the reader's raw
/// values.
fn spans<'a>(cut: Option<Vec<&'a str>>, raw: &[&'a RawValue]) -> Vec<&'a str> {
    cut.unwrap_or_else(|| raw.iter().map(|r| r.get()).collect())
}

/// Each record of a list read from its text, side by side.
fn records<T: serde::de::DeserializeOwned + Send + Placeholder>(texts: &[&str]) -> Option<Vec<T>> {
    use rayon::prelude::*;
    // Each record is written in its place in the final list (a collect
    // into `Result` would gather pieces and copy them into a growing list,
    // a list of `Option`s would be copied once more: each about a tenth of
    // the read of a 10 000-body file); one that fails leaves a placeholder
    // and the list is dropped.
    let failed = AtomicBool::new(false);
    let mut records = Vec::new();
    texts
        .par_iter()
        .with_min_len(PARALLEL_RECORDS)
        .map(|r| {
            serde_json::from_str::<T>(r).unwrap_or_else(|_| {
                failed.store(true, Ordering::Relaxed);
                T::placeholder()
            })
        })
        .collect_into_vec(&mut records);
    (!failed.into_inner()).then_some(records)
}

/// What stands in a list for a record that failed to read, until the
/// list is dropped.
trait Placeholder {
    fn placeholder() -> Self;
}

impl Placeholder for RawBody {
    fn placeholder() -> RawBody {
        RawBody {
            name: String::new(),
            mass: 0.0,
            com: [0.0; 3],
            inertia: Value::Null,
            surfaces: Vec::new(),
            note: None,
            extra: Map::new(),
        }
    }
}

impl Placeholder for RawConnection {
    fn placeholder() -> RawConnection {
        RawConnection {
            name: String::new(),
            bodies: [String::new(), String::new()],
            point: [0.0; 3],
            stiffness: FormText::Unreadable {
                text: Value::Null,
                problems: Vec::new(),
            },
            role: None,
            loss_factor: None,
            note: None,
            extra: Map::new(),
        }
    }
}

/// Records a task of [`parse_parallel`] reads.
const PARALLEL_RECORDS: usize = 256;

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = r#"{"format": "modescope-model/1", "x_top": 1,
        "bodies": [{"name": "a", "mass": 2.0, "com": [0, 0, 0], "inertia": [1, 1, 1],
                    "x_body": [true],
                    "surfaces": [{"center": [0, 0, 0], "half_u": [1, 0, 0],
                                  "half_v": [0, 1, 0], "x_surface": "s"}]}],
        "connections": [{"name": "c", "bodies": ["a", "ground"], "point": [0, 0, 0],
                         "stiffness": {"diagonal": [1, 2, 3]}, "note": null,
                         "x_connection": {"k": 1}}],
        "floor": {"condition": "free", "x_floor": 0}, "damping": {"modal_ratio": 0.01}}"#;

    #[test]
    fn unknown_keys_at_every_level_are_kept_and_known_ones_read() {
        let raw: RawModel = serde_json::from_str(MODEL).unwrap();
        assert_eq!(raw.extra["x_top"], 1);
        let body = &raw.bodies[0];
        assert_eq!((body.name.as_str(), body.mass), ("a", 2.0));
        assert_eq!(body.extra["x_body"], serde_json::json!([true]));
        assert_eq!(body.surfaces[0].extra["x_surface"], "s");
        assert_eq!(body.surfaces[0].half_v, [0.0, 1.0, 0.0]);
        let c = &raw.connections[0];
        assert_eq!(c.bodies, ["a".to_string(), "ground".to_string()]);
        assert_eq!(c.note, None);
        assert_eq!(c.extra["x_connection"]["k"], 1);
        assert_eq!(c.stiffness.diagonal(), Some(&[1.0, 2.0, 3.0][..]));
        assert_eq!(raw.floor.as_ref().unwrap().extra["x_floor"], 0);
        assert_eq!(raw.damping.as_ref().unwrap().modal_ratio, Some(0.01));
        // Written back and read again, nothing changes.
        let again: RawModel = serde_json::from_str(&serde_json::to_string(&raw).unwrap()).unwrap();
        assert_eq!(again, raw);
    }

    /// A model text of `n` bodies in a row, each tied to the next, with
    /// unknown keys on every kind of record.
    fn row_text(n: usize) -> String {
        let mut model = serde_json::json!({"format": "modescope-model/1", "x_top": [1, 2],
            "name": "row", "floor": {"condition": "as_modeled"}, "bodies": [], "connections": []});
        for i in 0..n {
            model["bodies"].as_array_mut().unwrap().push(serde_json::json!({
                "name": format!("b{i}"), "mass": 1.0 + i as f64 * 0.1, "com": [i, 0, 0],
                "inertia": [1, 1, 1], "x_body": i,
                "surfaces": [{"center": [i, 0, 0], "half_u": [0.4, 0, 0], "half_v": [0, 0.4, 0]}]}));
            let other = if i == 0 {
                "ground".to_string()
            } else {
                format!("b{}", i - 1)
            };
            model["connections"]
                .as_array_mut()
                .unwrap()
                .push(serde_json::json!({
                "name": format!("c{i}"), "bodies": [format!("b{i}"), other], "point": [i, 0, 0],
                "stiffness": {"diagonal": [1e6, 2e6, 3e6, 10, 20, 30]}, "role": "stage",
                "x_connection": {"k": i}}));
        }
        serde_json::to_string_pretty(&model).unwrap()
    }

    #[test]
    fn the_parallel_parse_reads_what_the_serial_one_does() {
        let text = row_text(700);
        let serial: RawModel = serde_json::from_str(&text).unwrap();
        let parallel = parse_parallel(&text).expect("a valid text parses");
        assert_eq!(parallel, serial);
        assert_eq!(parallel.connections[699].extra["x_connection"]["k"], 699);
        assert_eq!(parallel.extra["x_top"], serde_json::json!([1, 2]));
    }

    #[test]
    fn a_bad_record_found_by_the_parallel_parse_is_named_at_its_path() {
        let text = row_text(700).replacen("\"c650\"", "650", 1);
        assert!(parse_parallel(&text).is_none());
        let err = crate::model::parse(&text, "row.json")
            .unwrap_err()
            .to_string();
        assert!(err.contains("connections[650]"), "{err}");
        let trailing = format!("{} {{}}", row_text(700));
        assert!(parse_parallel(&trailing).is_none());
        assert!(serde_json::from_str::<RawModel>(&trailing).is_err());
    }

    #[test]
    fn keys_written_with_escapes_are_the_same_keys() {
        // `\u006d` is `m`: the key is read into a copy, not borrowed.
        let escaped = MODEL
            .replace(r#""mass": 2.0"#, r#""\u006dass": 2.0"#)
            .replace(r#""x_body""#, r#""x_\u0062ody""#);
        let raw: RawModel = serde_json::from_str(&escaped).unwrap();
        let plain: RawModel = serde_json::from_str(MODEL).unwrap();
        assert_eq!(raw, plain);
        assert_eq!(raw.bodies[0].extra["x_body"], serde_json::json!([true]));
    }

    #[test]
    fn missing_and_repeated_fields_fail_with_the_field_named() {
        let err = |text: &str| {
            serde_json::from_str::<RawModel>(text)
                .unwrap_err()
                .to_string()
        };
        let no_mass = MODEL.replace(r#""mass": 2.0,"#, "");
        assert!(
            err(&no_mass).starts_with("missing field `mass`"),
            "{}",
            err(&no_mass)
        );
        let twice = MODEL.replace(r#""mass": 2.0,"#, r#""mass": 2.0, "mass": 3.0,"#);
        assert!(
            err(&twice).starts_with("duplicate field `mass`"),
            "{}",
            err(&twice)
        );
        let no_point = MODEL.replace(r#""point": [0, 0, 0],"#, "");
        assert!(err(&no_point).starts_with("missing field `point`"));
        let no_format = MODEL.replace(r#""format": "modescope-model/1","#, "");
        assert!(err(&no_format).starts_with("missing field `format`"));
    }
}

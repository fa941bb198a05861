//! The `modescope-model/1` file exactly as written (serde), before any check.
//!
//! Every field keeps what the user wrote, and fields this version does not
//! know are kept in `extra`, so a load → save round trip loses nothing.
//! Stiffness forms are typed ([`FormText`], read by [`super::form`]); one
//! that cannot be read is kept as written with its problems, which
//! [`super::validate`] lists with the file's others at their JSON paths.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::form::FormText;
use super::vocab::{FloorCondition, Role};

/// The format tag of a system model file.
pub const MODEL_FORMAT: &str = "modescope-model/1";

/// A whole model file as written.
/// (Read by a hand-written visitor in `raw_de.rs`.)
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RawModel {
    /// Must be `"modescope-model/1"`.
    pub format: String,
    /// Free text shown in titles and captions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Gravity acceleration vector, m/s²; default `[0, 0, -9.80665]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// The rigid bodies.
    #[serde(default)]
    pub bodies: Vec<RawBody>,
    /// The elastic connections between bodies and to `"ground"`.
    #[serde(default)]
    pub connections: Vec<RawConnection>,
    /// How the model stands on the floor; default `as_modeled`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<RawFloor>,
    /// Optional damping (spec §5): the modal ratio of every mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<RawDamping>,
    /// Optional free text (an extension: what this file models, where its
    /// numbers come from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Fields this version does not interpret, kept for the round trip.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// The model's `damping` object as written (spec §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(expecting = "an object such as {\"modal_ratio\": 0.02}")]
pub struct RawDamping {
    /// Viscous damping ratio ζ of every mode (fraction of critical, 0 ≤ ζ < 1);
    /// default 0.02.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modal_ratio: Option<f64>,
    /// Fields this version does not interpret.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// One rigid body as written.
/// (Read by a hand-written visitor in `raw_de.rs`.)
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RawBody {
    /// Unique name; `"ground"` is reserved.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, global coordinates, m.
    pub com: [f64; 3],
    /// Inertia about the centre of mass in global axes, kg·m²: principal
    /// `[Jxx, Jyy, Jzz]` or the full symmetric tensor.
    pub inertia: Value,
    /// Rectangles for drawing only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub surfaces: Vec<RawSurface>,
    /// Optional free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Fields this version does not interpret.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// A drawing rectangle with corners `center ± half_u ± half_v`, m.
/// (Read by a hand-written visitor in `raw_de.rs`.)
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RawSurface {
    /// Centre of the rectangle, global, m.
    pub center: [f64; 3],
    /// Half of one edge, m.
    pub half_u: [f64; 3],
    /// Half of the other edge, m.
    pub half_v: [f64; 3],
    /// Fields this version does not interpret.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// One connection as written.
/// (Read by a hand-written visitor in `raw_de.rs`.)
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RawConnection {
    /// Unique name.
    pub name: String,
    /// `[a, b]`: body names, either (not both) may be `"ground"`.
    pub bodies: [String; 2],
    /// Global point where the connection acts on both bodies, m.
    pub point: [f64; 3],
    /// A stiffness form (see the spec and `docs/model-extensions.md`), in
    /// the shape the user wrote it.
    pub stiffness: FormText,
    /// Optional tag: an isolator is bolted by the floor condition `bolted`;
    /// any case on input, other tags kept as written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<Role>,
    /// Optional hysteretic loss factor η ≥ 0 (spec §5): the stiffness acts
    /// as `K (1 + iη)` in the forced response.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_factor: Option<f64>,
    /// Optional free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Fields this version does not interpret.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// The floor condition as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(expecting = "an object such as {\"condition\": \"free\"}")]
pub struct RawFloor {
    /// `"as_modeled"` (the default), `"free"`, `"bolted"` or `"compliant"`.
    #[serde(default)]
    pub condition: FloorCondition,
    /// The floor's stiffness form, for `compliant`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<FormText>,
    /// Fields this version does not interpret.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

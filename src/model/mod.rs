//! The system model: the `modescope-model/1` file format (spec §1), its
//! checks, and the checked model the solver works on.

mod error;
pub mod form;
mod io;
mod json_read;
mod json_split;
mod names;
mod plausible;
mod raw;
mod raw_de;
mod stiffness;
pub mod synthetic;
mod types;
mod validate;
mod vocab;

pub use error::{parse_json_at_path, FileError, JsonSyntax, ModelError, Problem};
pub use form::{FormKind, FormText, WrittenForm};
pub use io::{
    load, load_with_floor, parse, parse_floor_override, parse_raw, save, to_json, Loaded,
};
pub use raw::{RawBody, RawConnection, RawDamping, RawFloor, RawModel, RawSurface, MODEL_FORMAT};
pub use stiffness::{EffectiveStiffness, RigidKind, StiffnessForm};
pub use types::{
    Body, BodyRef, Connection, Damping, Floor, Model, Surface, DEFAULT_MODAL_RATIO,
    STANDARD_GRAVITY,
};
pub use validate::validate;
pub use vocab::{FloorCondition, Role, RoleKind};

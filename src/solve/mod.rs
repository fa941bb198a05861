//! Assembly of `M q̈ + K q = 0`, exact constraints by null-space reduction
//! (dense) or substitution (sparse), the generalised symmetric eigenproblem
//! (faer dense, or shift-invert block Lanczos for the lowest modes of a
//! large model), energies per mode, and the static solution under gravity.

pub mod assembly;
mod closed_ties;
pub mod eigen;
mod error;
pub mod lanczos;
mod modes;
mod ordering;
pub mod partial;
pub mod reduce;
pub mod shifted;
mod shifts;
mod slicing;
pub mod sparse_assembly;
mod statics;
mod sturm;
mod supernodal_ldlt;
mod supernodal_solve;
mod symmetric_build;
mod tall;
pub mod track;
mod tree_split;

pub use error::SolveError;
pub use modes::{
    component_words, eigen_full, frequency_from_eigenvalue, rigid_threshold_hz, solve, BodyMotion,
    Mode, ModeSet, SolverReport, DIRECTIONS,
};
pub use partial::{solve_selected, solve_warm, Selection, SolverChoice, WarmStart};
pub use statics::{
    dense_static_solution, sparse_static_solution, static_solution, ConnectionLoad, StaticSolution,
};
pub use track::{shape_mac, track_modes, Tracking};

//! Stiffness from hardware: the component studies of Basdogan & Royston
//! (J. Vib. Control, §3.1–3.3) turned into functions that return the linear
//! spring a connection of the model stands for.
//!
//! Each submodule is one component with a plain Rust API:
//! [`bearing`] (self-aligning double-row ball bearing, Harris / Royston &
//! Basdogan 1998), [`line_contact`] (cylindrical roller between two planes),
//! [`point_contact`] (Hertz sphere on a plane, Slocum 1991), [`screw`]
//! (lifting screw `E A / L`), [`combine`] (springs in series and parallel),
//! [`flexibility`] (a 6×6 stiffness from an FEM flexibility matrix) and
//! [`fit`] (least-squares stiffness from measured force–displacement data).
//! [`ComponentSpec`] is the model-file form `{"component": {"type": …}}`
//! (see `docs/components.md`); its [`ComponentSpec::stiffness`] returns the
//! symmetric positive semi-definite 3×3 (N/m) or 6×6 matrix in global axes.
//! Units are SI throughout.

pub mod bearing;
pub mod bearing_solve;
pub mod combine;
pub mod fit;
pub mod flexibility;
pub mod line_contact;
pub mod point_contact;
pub mod screw;
pub mod spec;
#[cfg(test)]
mod spec_tests;

use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

pub use bearing::{combined_kn, BallState, SelfAligningBallBearing};
pub use bearing_solve::{BearingSolution, NewtonOptions};
pub use combine::{
    parallel_matrix, parallel_scalar, series_matrix, series_scalar, series_three_by_three,
};
pub use fit::{fit_line, fit_repeated, LineFit, RepeatedFit};
pub use flexibility::{
    flexibility_from_load_cases, stiffness_from_flexibility, FlexibilityStiffness, LoadCase,
};
pub use line_contact::{LineContactModel, RollerLineContact};
pub use point_contact::{equivalent_modulus, equivalent_radius, PointContact};
pub use screw::LiftingScrew;
pub use spec::{
    BallBearingSpec, FemLoadCaseSpec, FemLoadCasesSpec, FitTestSpec, FlexibilitySpec,
    ForceDisplacementFitSpec, LiftingScrewSpec, LiftingStageSpec, PointContactSpec,
    RollerLineContactSpec,
};

/// Why a component could not give a stiffness. Messages are lowercase,
/// name the field in backticks and end with the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComponentError {
    /// A scalar parameter outside its physical range.
    #[error("`{field}` {requirement}, got {value}")]
    InvalidParameter {
        /// The parameter's name (a JSON field or a Rust argument).
        field: String,
        /// What it must be, e.g. "must be positive and finite".
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// A vector or matrix of the wrong size.
    #[error("`{field}` must be {expected}, got {got}")]
    InvalidShape {
        /// The field's name.
        field: String,
        /// The size it must have, e.g. "3×3 or 6×6".
        expected: &'static str,
        /// The size given, e.g. "5×6".
        got: String,
    },
    /// A flexibility or stiffness matrix that is not nearly symmetric.
    #[error(
        "`{field}` is not symmetric: relative asymmetry {asymmetry:.3e} at ({row}, {col}) exceeds {tolerance:.1e}"
    )]
    NotSymmetric {
        /// The field's name.
        field: String,
        /// `|a_ij − a_ji| / √(|a_ii a_jj|)`, the worst pair.
        asymmetry: f64,
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
        /// The tolerance it was held to.
        tolerance: f64,
    },
    /// A matrix that must be positive definite (so invertible) is not.
    #[error("`{field}` is not positive definite: smallest scaled eigenvalue {min_eigenvalue:.3e}")]
    NotPositiveDefinite {
        /// The field's name.
        field: String,
        /// Smallest eigenvalue of `D^-1/2 A D^-1/2` (D its diagonal), dimensionless.
        min_eigenvalue: f64,
    },
    /// A series member or a total compliance that cannot be inverted.
    #[error("`{field}` is singular, so it cannot be inverted")]
    Singular {
        /// Which member or matrix.
        field: String,
    },
    /// Newton–Raphson did not reach the load.
    #[error(
        "bearing displacement did not converge for `preload` [{fx}, {fy}, {fz}] N after {iterations} iterations: residual {residual_n:.3e} N"
    )]
    NotConverged {
        /// Load asked for, x, N (bearing axes).
        fx: f64,
        /// Load asked for, y, N.
        fy: f64,
        /// Load asked for, z (axial), N.
        fz: f64,
        /// Iterations made.
        iterations: usize,
        /// Norm of the force residual left, N.
        residual_n: f64,
    },
    /// The load points where the rolling elements cannot push.
    #[error("bearing cannot carry `preload` [{fx}, {fy}, {fz}] N: {reason}")]
    LoadNotCarried {
        /// Load asked for, x, N (bearing axes).
        fx: f64,
        /// Load asked for, y, N.
        fy: f64,
        /// Load asked for, z (axial), N.
        fz: f64,
        /// Why, in words.
        reason: &'static str,
    },
    /// A field that the chosen variant needs is absent.
    #[error("missing `{field}`: {reason}")]
    Missing {
        /// The field's name.
        field: String,
        /// Who needs it.
        reason: &'static str,
    },
    /// Measured data that does not define a fit.
    #[error("`{field}` cannot be fitted: {reason}, got {value}")]
    BadData {
        /// Which test or array, e.g. `tests[1].force`.
        field: String,
        /// Why, in words.
        reason: &'static str,
        /// The count or value at fault.
        value: f64,
    },
}

/// A component usable as a stiffness form `{"component": {"type": …}}` of
/// the model file. Every variant is documented field by field, with units,
/// in `docs/components.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ComponentSpec {
    /// Self-aligning double-row ball bearing at a preload: 3×3, N/m.
    BallBearing(BallBearingSpec),
    /// Hertz point contact (sphere on plane) at a load: axial 3×3, N/m.
    PointContact(PointContactSpec),
    /// Cylindrical roller line contact at a load: axial 3×3, N/m.
    RollerLineContact(RollerLineContactSpec),
    /// Lifting screw `E A / L`: axial 3×3, N/m.
    LiftingScrew(LiftingScrewSpec),
    /// Vertical stage: point contact and lifting screw in series: axial 3×3.
    LiftingStage(LiftingStageSpec),
    /// The inverse of a 3×3 or 6×6 flexibility matrix.
    Flexibility(FlexibilitySpec),
    /// The inverse of the flexibility built from FEM unit-load runs: 6×6.
    FemLoadCases(FemLoadCasesSpec),
    /// The mean slope of measured force–displacement tests: axial 3×3.
    ForceDisplacementFit(ForceDisplacementFitSpec),
}

impl ComponentSpec {
    /// The component's stiffness in global axes at the connection's point:
    /// a symmetric positive semi-definite 3×3 (N/m) or 6×6 matrix (order
    /// `[ux, uy, uz, rx, ry, rz]`; N/m, N/rad, N·m/rad).
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        match self {
            ComponentSpec::BallBearing(s) => s.stiffness(),
            ComponentSpec::PointContact(s) => s.stiffness(),
            ComponentSpec::RollerLineContact(s) => s.stiffness(),
            ComponentSpec::LiftingScrew(s) => s.stiffness(),
            ComponentSpec::LiftingStage(s) => s.stiffness(),
            ComponentSpec::Flexibility(s) => s.stiffness(),
            ComponentSpec::FemLoadCases(s) => s.stiffness(),
            ComponentSpec::ForceDisplacementFit(s) => s.stiffness(),
        }
    }

    /// The `type` word of this component, as written in a model file.
    pub fn type_name(&self) -> &'static str {
        match self {
            ComponentSpec::BallBearing(_) => "ball_bearing",
            ComponentSpec::PointContact(_) => "point_contact",
            ComponentSpec::RollerLineContact(_) => "roller_line_contact",
            ComponentSpec::LiftingScrew(_) => "lifting_screw",
            ComponentSpec::LiftingStage(_) => "lifting_stage",
            ComponentSpec::Flexibility(_) => "flexibility",
            ComponentSpec::FemLoadCases(_) => "fem_load_cases",
            ComponentSpec::ForceDisplacementFit(_) => "force_displacement_fit",
        }
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, ComponentError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ComponentError::InvalidParameter {
            field: field.to_string(),
            requirement: "must be positive and finite",
            value,
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64, ComponentError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ComponentError::InvalidParameter {
            field: field.to_string(),
            requirement: "must be finite",
            value,
        })
    }
}

/// The unit vector along `v`; fails for a zero or non-finite vector.
pub(crate) fn unit(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ComponentError> {
    let v = Vector3::from(v);
    let norm = v.norm();
    if norm.is_finite() && norm > 0.0 {
        Ok(v / norm)
    } else {
        Err(ComponentError::InvalidParameter {
            field: field.to_string(),
            requirement: "must be a non-zero finite vector (its length is shown)",
            value: norm,
        })
    }
}

/// A right-handed frame whose third row is the unit vector `axis`: rows are
/// the local x, y, z axes in global coordinates (the spec's `axes`), so a
/// global vector `v` has local components `R v` and a local stiffness `K_l`
/// is `Rᵀ K_l R` globally. The local x axis is the global axis least aligned
/// with `axis`, made orthogonal to it.
pub fn frame_from_axis(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = axis.normalize();
    let pick = if z.x.abs() <= z.y.abs() && z.x.abs() <= z.z.abs() {
        Vector3::x()
    } else if z.y.abs() <= z.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let x = (pick - z * z.dot(&pick)).normalize();
    let y = z.cross(&x);
    Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()])
}

/// The axial 3×3 stiffness `k n nᵀ` (N/m) of a spring of stiffness `k` along
/// the unit direction `n`.
pub fn axial_matrix(k_n_per_m: f64, n: &Vector3<f64>) -> DMatrix<f64> {
    let m = n * n.transpose() * k_n_per_m;
    DMatrix::from_fn(3, 3, |i, j| m[(i, j)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_right_handed() {
        for axis in [[0.0, 0.0, 1.0], [1.0, 2.0, -0.5], [0.0, -1.0, 0.0]] {
            let r = frame_from_axis(&Vector3::from(axis));
            let e = r * r.transpose() - Matrix3::identity();
            assert!(e.norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
            let z = Vector3::from(axis).normalize();
            assert!((r.row(2).transpose() - z).norm() < 1e-14);
        }
    }

    #[test]
    fn axial_matrix_is_k_n_nt() {
        let n = Vector3::new(3.0, 0.0, 4.0) / 5.0;
        let k = axial_matrix(2.0e6, &n);
        let d = Vector3::new(1.0, 1.0, 1.0);
        let f = DMatrix::from_column_slice(3, 1, d.as_slice());
        let force = &k * f;
        // A displacement d gives the force k (n·d) n.
        let expected = n * (2.0e6 * n.dot(&d));
        for i in 0..3 {
            assert!((force[i] - expected[i]).abs() < 1e-6);
        }
    }

    #[test]
    fn error_messages_are_lowercase_and_name_the_field() {
        let e = positive("radius", -1.0).unwrap_err().to_string();
        assert_eq!(e, "`radius` must be positive and finite, got -1");
    }
}

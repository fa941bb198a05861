//! The model-file side of the components: one serde struct per
//! `{"component": {"type": …}}` variant of [`super::ComponentSpec`], each
//! with the `stiffness()` that turns it into a global-axes matrix. Field
//! names carry no units; every unit is SI and is stated on the field and in
//! `docs/components.md`.

use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::bearing::SelfAligningBallBearing;
use super::bearing_solve::NewtonOptions;
use super::flexibility::{
    flexibility_from_load_cases, stiffness_from_flexibility, LoadCase, DEFAULT_SYMMETRY_TOLERANCE,
};
use super::line_contact::{LineContactModel, RollerLineContact};
use super::{axial_matrix, fit, frame_from_axis, point_contact::PointContact, screw::LiftingScrew};
use super::{combine::series_scalar, unit, ComponentError};

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn default_exponent() -> f64 {
    1.5
}

fn is_ball_exponent(v: &f64) -> bool {
    *v == 1.5
}

fn default_true() -> bool {
    true
}

fn is_true(v: &bool) -> bool {
    *v
}

/// The unit direction `direction`, or global z when absent.
fn direction_or_z(d: &Option<[f64; 3]>) -> Result<Vector3<f64>, ComponentError> {
    d.map_or(Ok(Vector3::z()), |d| unit("direction", d))
}

/// `K = Rᵀ K_l R` (block-diagonal R for 6×6) for local axes given as rows.
fn rotate(k: DMatrix<f64>, axes: &Option<[[f64; 3]; 3]>) -> Result<DMatrix<f64>, ComponentError> {
    let Some(rows) = axes else { return Ok(k) };
    let r = Matrix3::from_fn(|i, j| rows[i][j]);
    let err = (r * r.transpose() - Matrix3::identity()).abs().max();
    if err.is_nan() || err > 1e-6 {
        return Err(ComponentError::InvalidParameter {
            field: "axes".into(),
            requirement: "must be three orthonormal rows (largest error of R Rᵀ − I shown)",
            value: err,
        });
    }
    let n = k.nrows();
    let big = DMatrix::from_fn(n, n, |i, j| {
        if i / 3 == j / 3 {
            r[(i % 3, j % 3)]
        } else {
            0.0
        }
    });
    let out = big.transpose() * k * &big;
    Ok((&out + out.transpose()) * 0.5)
}

/// `{"type": "ball_bearing", …}`: a self-aligning double-row ball bearing
/// linearised at its preload; 3×3, N/m, global axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallBearingSpec {
    /// Balls in each of the two rows, z.
    pub balls_per_row: usize,
    /// Nominal contact angle α0, rad (rows at ±α0).
    pub contact_angle: f64,
    /// Distance A0 from the outer raceway's spherical centre to each inner
    /// groove curvature centre, m.
    pub a0: f64,
    /// Hertz load–deflection constant Kn, N/m^n.
    pub kn: f64,
    /// Load–deflection exponent n; default 1.5 (balls).
    #[serde(default = "default_exponent", skip_serializing_if = "is_ball_exponent")]
    pub exponent: f64,
    /// Free play along each contact line, m; default 0; < 0 an interference.
    #[serde(default, skip_serializing_if = "is_default")]
    pub clearance: f64,
    /// Angle of the first ball from the bearing's local x axis, rad; default 0.
    #[serde(default, skip_serializing_if = "is_default")]
    pub phase: f64,
    /// The bearing (shaft) axis in global coordinates; default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// The mean load the bearing carries, `[Fx, Fy, Fz]`, N, global axes.
    pub preload: [f64; 3],
}

impl BallBearingSpec {
    /// The plain-API bearing.
    pub fn bearing(&self) -> SelfAligningBallBearing {
        SelfAligningBallBearing {
            balls_per_row: self.balls_per_row,
            contact_angle_rad: self.contact_angle,
            a0_m: self.a0,
            kn: self.kn,
            exponent: self.exponent,
            clearance_m: self.clearance,
            phase_rad: self.phase,
        }
    }

    /// Newton–Raphson to the preload, then `K = Rᵀ K_l R`, N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let axis = self.axis.map_or(Ok(Vector3::z()), |a| unit("axis", a))?;
        let r = frame_from_axis(&axis);
        let load = r * Vector3::from(self.preload);
        let b = self.bearing();
        let sol = b.solve_displacement(&load, &NewtonOptions::default())?;
        if sol.stiffness.trace() <= 0.0 {
            return Err(ComponentError::InvalidParameter {
                field: "preload".into(),
                requirement: "must load the balls: with `clearance` ≥ 0 a zero preload leaves zero stiffness (its length is shown)",
                value: load.norm(),
            });
        }
        let k = r.transpose() * sol.stiffness * r;
        Ok(DMatrix::from_fn(3, 3, |i, j| 0.5 * (k[(i, j)] + k[(j, i)])))
    }
}

/// `{"type": "point_contact", …}`: Hertz sphere-on-plane contact at a
/// load, `k n nᵀ`; 3×3, N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointContactSpec {
    /// Equivalent radius Re, m.
    pub radius: f64,
    /// Equivalent modulus Ee, Pa.
    pub modulus: f64,
    /// The contact force F, N (> 0).
    pub load: f64,
    /// Line of the contact force (unit after normalising); default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

impl PointContactSpec {
    /// `k n nᵀ` with `k = (6 F Re Ee²)^(1/3)`, N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let n = direction_or_z(&self.direction)?;
        let c = PointContact {
            radius_m: self.radius,
            modulus_pa: self.modulus,
        };
        Ok(axial_matrix(c.stiffness(self.load)?, &n))
    }
}

/// The line-contact law's name in a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineLaw {
    /// Roark's elastic formula (needs `radius`, `modulus`).
    #[default]
    Roark,
    /// Palmgren's empirical formula for steel rollers.
    Palmgren,
}

/// `{"type": "roller_line_contact", …}`: cylindrical rollers between two
/// planes at a load, `k n nᵀ`; 3×3, N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollerLineContactSpec {
    /// `"roark"` (default) or `"palmgren"`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub model: LineLaw,
    /// Roller radius Re, m (Roark only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Contact modulus Ee, Pa (Roark only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modulus: Option<f64>,
    /// Effective roller length l, m.
    pub length: f64,
    /// Total force F on the rollers, N (> 0).
    pub load: f64,
    /// Rollers sharing the load equally; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rollers: Option<usize>,
    /// Line of the force; default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

impl RollerLineContactSpec {
    /// The plain-API contact.
    pub fn contact(&self) -> Result<RollerLineContact, ComponentError> {
        let need = "model `roark` needs it";
        let model = match self.model {
            LineLaw::Roark => LineContactModel::Roark {
                radius_m: self.radius.ok_or(ComponentError::Missing {
                    field: "radius".into(),
                    reason: need,
                })?,
                modulus_pa: self.modulus.ok_or(ComponentError::Missing {
                    field: "modulus".into(),
                    reason: need,
                })?,
            },
            LineLaw::Palmgren => LineContactModel::Palmgren,
        };
        Ok(RollerLineContact {
            model,
            length_m: self.length,
            rollers: self.rollers.unwrap_or(1),
        })
    }

    /// `k n nᵀ` with `k = dF/dδ` at the load, N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let n = direction_or_z(&self.direction)?;
        Ok(axial_matrix(self.contact()?.stiffness(self.load)?, &n))
    }
}

/// `{"type": "lifting_screw", …}`: `k = E A / L` along `direction`; 3×3, N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftingScrewSpec {
    /// Young's modulus E, Pa.
    pub modulus: f64,
    /// Cross-section area A, m².
    pub area: f64,
    /// Free length L, m.
    pub length: f64,
    /// Screw axis; default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

impl LiftingScrewSpec {
    /// `k n nᵀ`, N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let n = direction_or_z(&self.direction)?;
        let s = LiftingScrew {
            modulus_pa: self.modulus,
            area_m2: self.area,
            length_m: self.length,
        };
        Ok(axial_matrix(s.stiffness()?, &n))
    }
}

/// `{"type": "lifting_stage", …}`: the vertical stage's lifting mechanism,
/// the tip's point contact and the screw in series (§3.2.2, Fig. 5b):
/// `k = 1 / (1/k_contact + 1/k_screw)` along `direction`; 3×3, N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftingStageSpec {
    /// Equivalent radius Re of the screw–top-plate contact, m.
    pub contact_radius: f64,
    /// Equivalent modulus Ee of that contact, Pa.
    pub contact_modulus: f64,
    /// The force the actuator carries, N (> 0).
    pub load: f64,
    /// Screw Young's modulus E, Pa.
    pub screw_modulus: f64,
    /// Screw cross-section area A, m².
    pub screw_area: f64,
    /// Screw free length L, m.
    pub screw_length: f64,
    /// The stage's lifting axis; default `[0, 0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

impl LiftingStageSpec {
    /// The series stiffness of contact and screw, N/m.
    pub fn axial_stiffness(&self) -> Result<f64, ComponentError> {
        let contact = PointContact {
            radius_m: self.contact_radius,
            modulus_pa: self.contact_modulus,
        };
        let screw = LiftingScrew {
            modulus_pa: self.screw_modulus,
            area_m2: self.screw_area,
            length_m: self.screw_length,
        };
        let kc = contact
            .stiffness(self.load)
            .map_err(|e| rename(e, "contact_"))?;
        let ks = screw.stiffness().map_err(|e| rename(e, "screw_"))?;
        series_scalar(&[kc, ks])
    }

    /// `k n nᵀ`, N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let n = direction_or_z(&self.direction)?;
        Ok(axial_matrix(self.axial_stiffness()?, &n))
    }
}

/// Prefixes the field of a parameter error with the stage's JSON prefix.
fn rename(e: ComponentError, prefix: &str) -> ComponentError {
    match e {
        ComponentError::InvalidParameter {
            field,
            requirement,
            value,
        } if field != "load" => ComponentError::InvalidParameter {
            field: format!("{prefix}{field}"),
            requirement,
            value,
        },
        other => other,
    }
}

/// `{"type": "flexibility", …}`: the inverse of a measured or computed
/// flexibility matrix; 3×3 or 6×6.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexibilitySpec {
    /// Flexibility a (`u = a f`), 3×3 (m/N) or 6×6 in the order
    /// `[ux, uy, uz, rx, ry, rz]` (m/N, m/(N·m), rad/N, rad/(N·m)).
    pub matrix: Vec<Vec<f64>>,
    /// Largest allowed `|a_ij − a_ji| / √(a_ii a_jj)`; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry_tolerance: Option<f64>,
    /// Local axes (rows, global coordinates) the matrix is written in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<[[f64; 3]; 3]>,
}

fn to_matrix(field: &str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>, ComponentError> {
    let n = rows.len();
    if let Some(bad) = rows.iter().find(|r| r.len() != n) {
        return Err(ComponentError::InvalidShape {
            field: field.into(),
            expected: "square, 3×3 or 6×6",
            got: format!("{n} rows, one of {} entries", bad.len()),
        });
    }
    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

impl FlexibilitySpec {
    /// `K = a_s⁻¹` in global axes.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let a = to_matrix("matrix", &self.matrix)?;
        let tol = self
            .symmetry_tolerance
            .unwrap_or(DEFAULT_SYMMETRY_TOLERANCE);
        rotate(
            stiffness_from_flexibility("matrix", &a, tol)?.stiffness,
            &self.axes,
        )
    }
}

/// A degree of freedom of a load case, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    /// Force along x, N.
    Fx,
    /// Force along y, N.
    Fy,
    /// Force along z, N.
    Fz,
    /// Moment about x, N·m.
    Mx,
    /// Moment about y, N·m.
    My,
    /// Moment about z, N·m.
    Mz,
}

/// One FEM run in a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FemLoadCaseSpec {
    /// The loaded degree of freedom: `"fx"`, `"fy"`, `"fz"`, `"mx"`, `"my"`, `"mz"`.
    pub dof: Dof,
    /// Its size, N or N·m; default 1 (a unit load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<f64>,
    /// The node's displacements `[ux, uy, uz, rx, ry, rz]`, m and rad
    /// (three entries for a 3-case translational set).
    pub displacement: Vec<f64>,
}

/// `{"type": "fem_load_cases", …}`: six (or three) single-load FEM runs,
/// their displacements forming the flexibility's columns; 6×6 (or 3×3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FemLoadCasesSpec {
    /// One run per degree of freedom, any order.
    pub cases: Vec<FemLoadCaseSpec>,
    /// Largest allowed relative asymmetry; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry_tolerance: Option<f64>,
    /// Local axes (rows, global coordinates) of the FEM model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<[[f64; 3]; 3]>,
}

impl FemLoadCasesSpec {
    /// `K = a_s⁻¹` in global axes.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let cases: Vec<LoadCase> = self
            .cases
            .iter()
            .map(|c| LoadCase {
                dof: c.dof as usize,
                load: c.load.unwrap_or(1.0),
                displacement: c.displacement.clone(),
            })
            .collect();
        let a = flexibility_from_load_cases(&cases)?;
        let tol = self
            .symmetry_tolerance
            .unwrap_or(DEFAULT_SYMMETRY_TOLERANCE);
        rotate(
            stiffness_from_flexibility("cases", &a, tol)?.stiffness,
            &self.axes,
        )
    }
}

/// One measured test: matching displacements (m) and forces (N).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitTestSpec {
    /// Displacement readings along `direction`, m.
    pub displacement: Vec<f64>,
    /// Force readings along `direction`, N.
    pub force: Vec<f64>,
}

/// `{"type": "force_displacement_fit", …}`: the mean least-squares slope
/// k of repeated tests along `direction`, `k n nᵀ`; 3×3, N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceDisplacementFitSpec {
    /// Direction of loading and measurement (normalised).
    pub direction: [f64; 3],
    /// The repeated tests, each fitted alone.
    pub tests: Vec<FitTestSpec>,
    /// Fit `F = k x + c` (true, default) or `F = k x` (false).
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub intercept: bool,
}

impl ForceDisplacementFitSpec {
    /// The repeated fit (each test's slope, the mean and spread).
    pub fn fit(&self) -> Result<fit::RepeatedFit, ComponentError> {
        let tests: Vec<(Vec<f64>, Vec<f64>)> = self
            .tests
            .iter()
            .map(|t| (t.displacement.clone(), t.force.clone()))
            .collect();
        fit::fit_repeated(&tests, self.intercept)
    }

    /// `k n nᵀ` with k the mean slope (must be > 0), N/m.
    pub fn stiffness(&self) -> Result<DMatrix<f64>, ComponentError> {
        let n = unit("direction", self.direction)?;
        let r = self.fit()?;
        if r.mean_slope_n_per_m.is_nan() || r.mean_slope_n_per_m <= 0.0 {
            return Err(ComponentError::BadData {
                field: "tests".into(),
                reason: "the mean slope must be positive to be a stiffness",
                value: r.mean_slope_n_per_m,
            });
        }
        Ok(axial_matrix(r.mean_slope_n_per_m, &n))
    }
}

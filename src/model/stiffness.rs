//! Stiffness forms (spec §1, "Stiffness forms") and the one matrix each
//! stands for.
//!
//! A connection's relative motion at its point is `d = [Δu; Δr]` (m, rad);
//! its strain energy is `½ dᵀ K d` with `K` the 6×6 matrix returned here in
//! global axes (N/m, N/rad, N·m/rad). A 3×3 form fills only the translational
//! block and transmits no moment. Exact constraints are kept as constraints
//! ([`RigidKind`]), never turned into a large number.

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};

/// An exact constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RigidKind {
    /// A ball joint: `Δu = 0`.
    Translation,
    /// A weld: `Δu = 0` and `Δr = 0`.
    All,
}

impl RigidKind {
    /// The spec's word for it.
    pub fn name(self) -> &'static str {
        match self {
            RigidKind::Translation => "translation",
            RigidKind::All => "all",
        }
    }
}

/// A parsed stiffness form, kept in the shape the user wrote because the
/// series rules depend on it.
#[derive(Debug, Clone, PartialEq)]
pub enum StiffnessForm {
    /// `{"diagonal": [...]}` with 3 (N/m) or 6 entries (rotations N·m/rad).
    Diagonal {
        /// The diagonal entries in local axes.
        k: Vec<f64>,
        /// Rows = local x, y, z axes in global coordinates.
        axes: Option<Matrix3<f64>>,
    },
    /// `{"matrix": [[...]]}`: symmetric PSD 3×3 or 6×6, and also any
    /// component (`{"component": …}`) once evaluated.
    Matrix {
        /// The matrix in local axes.
        k: DMatrix<f64>,
        /// Rows = local x, y, z axes in global coordinates.
        axes: Option<Matrix3<f64>>,
    },
    /// `{"axial": k, "direction": n}`: `k n nᵀ`, N/m.
    Axial {
        /// Axial stiffness, N/m.
        k: f64,
        /// Unit direction of the spring's line.
        direction: Vector3<f64>,
    },
    /// `{"rigid": "translation" | "all"}`.
    Rigid(RigidKind),
    /// `{"series": [...]}`: compliances add.
    Series {
        /// The members.
        members: Vec<StiffnessForm>,
        /// Rows = local axes of the whole chain.
        axes: Option<Matrix3<f64>>,
    },
    /// `{"parallel": [...]}`: stiffnesses add.
    Parallel {
        /// The members.
        members: Vec<StiffnessForm>,
        /// Rows = local axes of the whole group.
        axes: Option<Matrix3<f64>>,
    },
}

/// The matrix a form stands for, in global axes at the connection's point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffectiveStiffness {
    /// 6×6 stiffness on `[Δu; Δr]`; a 3×3 form leaves the rotational rows
    /// and columns zero.
    pub k: Matrix6<f64>,
    /// Whether the form is 6×6 (transmits moments) rather than 3×3.
    pub transmits_moment: bool,
    /// An exact constraint that also acts, if any.
    pub rigid: Option<RigidKind>,
}

impl EffectiveStiffness {
    fn spring(k: Matrix6<f64>, transmits_moment: bool) -> Self {
        Self {
            k,
            transmits_moment,
            rigid: None,
        }
    }

    fn constraint(kind: RigidKind) -> Self {
        Self {
            k: Matrix6::zeros(),
            transmits_moment: kind == RigidKind::All,
            rigid: Some(kind),
        }
    }

    /// The translational 3×3 block, N/m.
    pub fn translational(&self) -> Matrix3<f64> {
        self.k.fixed_view::<3, 3>(0, 0).into_owned()
    }
}

fn rotate(eff: EffectiveStiffness, axes: &Option<Matrix3<f64>>) -> EffectiveStiffness {
    let Some(r) = axes else { return eff };
    let mut big = Matrix6::zeros();
    big.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    big.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    EffectiveStiffness {
        k: big.transpose() * eff.k * big,
        ..eff
    }
}

fn pad(k: &DMatrix<f64>) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    let n = k.nrows().min(6);
    for i in 0..n {
        for j in 0..n {
            out[(i, j)] = k[(i, j)];
        }
    }
    out
}

impl StiffnessForm {
    /// The effective stiffness in global axes. Fails with a message (no
    /// path) when a series chain needs to invert a singular member.
    pub fn effective(&self) -> Result<EffectiveStiffness, String> {
        match self {
            StiffnessForm::Diagonal { k, axes } => {
                let mut m = Matrix6::zeros();
                for (i, &x) in k.iter().take(6).enumerate() {
                    m[(i, i)] = x;
                }
                Ok(rotate(EffectiveStiffness::spring(m, k.len() == 6), axes))
            }
            StiffnessForm::Matrix { k, axes } => Ok(rotate(
                EffectiveStiffness::spring(pad(k), k.nrows() == 6),
                axes,
            )),
            StiffnessForm::Axial { k, direction } => {
                let mut m = Matrix6::zeros();
                m.fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&(direction * direction.transpose() * *k));
                Ok(EffectiveStiffness::spring(m, false))
            }
            StiffnessForm::Rigid(kind) => Ok(EffectiveStiffness::constraint(*kind)),
            StiffnessForm::Parallel { members, axes } => {
                let mut sum = EffectiveStiffness::spring(Matrix6::zeros(), false);
                for m in members {
                    let e = m.effective()?;
                    sum.k += e.k;
                    sum.transmits_moment |= e.transmits_moment;
                    sum.rigid = sum.rigid.max(e.rigid);
                }
                if sum.rigid == Some(RigidKind::All) {
                    sum.transmits_moment = true;
                }
                Ok(rotate(sum, axes))
            }
            StiffnessForm::Series { members, axes } => Ok(rotate(series(members)?, axes)),
        }
    }

    /// Whether this form is an exact constraint with no spring part.
    pub fn is_rigid(&self) -> bool {
        matches!(self, StiffnessForm::Rigid(_))
    }
}

/// The series rules of the spec, in their order: `rigid: all` members drop
/// out; all diagonal of one length without axes → per entry; all axial on
/// one line → scalar; otherwise compliance matrices add.
fn series(members: &[StiffnessForm]) -> Result<EffectiveStiffness, String> {
    let active: Vec<&StiffnessForm> = members
        .iter()
        .filter(|m| **m != StiffnessForm::Rigid(RigidKind::All))
        .collect();
    if active.is_empty() {
        return Ok(EffectiveStiffness::constraint(RigidKind::All));
    }
    if let Some(e) = series_diagonal(&active) {
        return Ok(e);
    }
    if let Some(e) = series_axial(&active) {
        return Ok(e);
    }
    series_general(&active)
}

fn series_diagonal(active: &[&StiffnessForm]) -> Option<EffectiveStiffness> {
    let mut len = None;
    for m in active {
        match m {
            StiffnessForm::Diagonal { k, axes: None } if len.is_none_or(|l| l == k.len()) => {
                len = Some(k.len())
            }
            _ => return None,
        }
    }
    let len = len?;
    let mut out = vec![0.0; len];
    for (i, o) in out.iter_mut().enumerate() {
        let mut compliance = 0.0;
        let mut zero = false;
        for m in active {
            if let StiffnessForm::Diagonal { k, .. } = m {
                if k[i] == 0.0 {
                    zero = true;
                } else {
                    compliance += 1.0 / k[i];
                }
            }
        }
        *o = if zero { 0.0 } else { 1.0 / compliance };
    }
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(out));
    Some(EffectiveStiffness::spring(pad(&m), len == 6))
}

fn series_axial(active: &[&StiffnessForm]) -> Option<EffectiveStiffness> {
    let mut line: Option<Vector3<f64>> = None;
    let mut compliance = 0.0;
    for m in active {
        let StiffnessForm::Axial { k, direction } = m else {
            return None;
        };
        match line {
            None => line = Some(*direction),
            Some(n) if (n.dot(direction).abs() - 1.0).abs() < 1e-9 => {}
            Some(_) => return None,
        }
        compliance += 1.0 / k;
    }
    let n = line?;
    let k = if compliance.is_finite() {
        1.0 / compliance
    } else {
        0.0
    };
    Some(
        StiffnessForm::Axial { k, direction: n }
            .effective()
            .unwrap_or_else(|_| EffectiveStiffness::spring(Matrix6::zeros(), false)),
    )
}

fn series_general(active: &[&StiffnessForm]) -> Result<EffectiveStiffness, String> {
    let effs: Vec<EffectiveStiffness> = active
        .iter()
        .map(|m| m.effective())
        .collect::<Result<_, _>>()?;
    // A 3×3 member (or a ball joint) cannot pass a moment down the chain.
    let three = effs
        .iter()
        .any(|e| !e.transmits_moment || e.rigid == Some(RigidKind::Translation));
    let n = if three { 3 } else { 6 };
    let mut compliance = DMatrix::<f64>::zeros(n, n);
    let mut any_spring = false;
    for (i, e) in effs.iter().enumerate() {
        match e.rigid {
            Some(RigidKind::All) => continue,
            // Zero translational compliance; its rotational part is moot in
            // a chain that already transmits no moment.
            Some(RigidKind::Translation) => continue,
            None => {}
        }
        let size = if e.transmits_moment { 6 } else { 3 };
        let c = member_compliance(active[i], e, size, n).ok_or_else(|| {
            format!("series member {i} is singular, so its compliance is undefined")
        })?;
        compliance += c;
        any_spring = true;
    }
    if !any_spring {
        return Ok(EffectiveStiffness::constraint(RigidKind::Translation));
    }
    let k = compliance
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| "series chain has a singular total compliance".to_string())?;
    let k = (&k + k.transpose()) * 0.5;
    Ok(EffectiveStiffness::spring(pad(&k), n == 6))
}

/// The `n×n` compliance block of one member (its own `size`); for an
/// unrotated diagonal member the entries are inverted one by one, so a zero
/// rotational entry does not stop a 3×3 chain.
fn member_compliance(
    form: &StiffnessForm,
    e: &EffectiveStiffness,
    size: usize,
    n: usize,
) -> Option<DMatrix<f64>> {
    if let StiffnessForm::Diagonal { k, axes: None } = form {
        let mut c = DMatrix::zeros(n, n);
        for i in 0..n {
            if k[i] <= 0.0 {
                return None;
            }
            c[(i, i)] = 1.0 / k[i];
        }
        return Some(c);
    }
    let k = e.k.view((0, 0), (size, size)).into_owned();
    let c = k.cholesky()?.inverse();
    Some(c.view((0, 0), (n, n)).into_owned())
}

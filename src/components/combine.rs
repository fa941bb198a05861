//! Springs in series and in parallel, with the rules of the spec's
//! `series` and `parallel` stiffness forms (formats.md §1).
//!
//! Parallel: stiffnesses add, `K = Σ Kᵢ`; a 3×3 member is padded to 6×6
//! with zeros where sizes mix. Series: compliances add, `K = (Σ Kᵢ⁻¹)⁻¹`;
//! for scalars a zero member makes the chain zero; for matrices every member
//! must be invertible, and where one member is 3×3 the chain transmits no
//! moment, so the result is 3×3, built from the translational 3×3 blocks of
//! the members' compliances.

use nalgebra::DMatrix;

use super::ComponentError;

fn check_scalar(i: usize, k: f64) -> Result<f64, ComponentError> {
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(ComponentError::InvalidParameter {
            field: format!("members[{i}]"),
            requirement: "must be a finite stiffness ≥ 0 N/m",
            value: k,
        })
    }
}

/// Springs in series, N/m: `1 / Σ (1/kᵢ)`; a zero member gives zero, an
/// empty chain is an error.
pub fn series_scalar(k: &[f64]) -> Result<f64, ComponentError> {
    if k.is_empty() {
        return Err(empty());
    }
    let mut compliance = 0.0;
    for (i, &ki) in k.iter().enumerate() {
        if check_scalar(i, ki)? == 0.0 {
            return Ok(0.0);
        }
        compliance += 1.0 / ki;
    }
    Ok(1.0 / compliance)
}

/// Springs in parallel, N/m: `Σ kᵢ`.
pub fn parallel_scalar(k: &[f64]) -> Result<f64, ComponentError> {
    k.iter()
        .enumerate()
        .map(|(i, &ki)| check_scalar(i, ki))
        .sum()
}

fn empty() -> ComponentError {
    ComponentError::InvalidShape {
        field: "members".into(),
        expected: "at least one member",
        got: "none".into(),
    }
}

fn check_matrix(i: usize, k: &DMatrix<f64>) -> Result<usize, ComponentError> {
    let n = k.nrows();
    if !(k.ncols() == n && (n == 3 || n == 6)) {
        return Err(ComponentError::InvalidShape {
            field: format!("members[{i}]"),
            expected: "3×3 or 6×6",
            got: format!("{}×{}", k.nrows(), k.ncols()),
        });
    }
    if let Some(v) = k.iter().find(|v| !v.is_finite()) {
        return Err(ComponentError::InvalidParameter {
            field: format!("members[{i}]"),
            requirement: "must have finite entries",
            value: *v,
        });
    }
    Ok(n)
}

/// Stiffness matrices in parallel: `Σ Kᵢ`, 6×6 if any member is 6×6
/// (3×3 members padded with zeros), else 3×3.
pub fn parallel_matrix(k: &[DMatrix<f64>]) -> Result<DMatrix<f64>, ComponentError> {
    if k.is_empty() {
        return Err(empty());
    }
    let mut n = 3;
    for (i, m) in k.iter().enumerate() {
        n = n.max(check_matrix(i, m)?);
    }
    let mut sum = DMatrix::zeros(n, n);
    for m in k {
        let s = m.nrows();
        let mut view = sum.view_mut((0, 0), (s, s));
        view += m;
    }
    Ok(sum)
}

/// Stiffness matrices in series: `(Σ Kᵢ⁻¹)⁻¹`. Every member must be
/// positive definite; if any member is 3×3 the result is 3×3, from the
/// translational blocks of the compliances.
pub fn series_matrix(k: &[DMatrix<f64>]) -> Result<DMatrix<f64>, ComponentError> {
    if k.is_empty() {
        return Err(empty());
    }
    let mut n = 6;
    for (i, m) in k.iter().enumerate() {
        n = n.min(check_matrix(i, m)?);
    }
    let mut compliance = DMatrix::zeros(n, n);
    for (i, m) in k.iter().enumerate() {
        let sym = (m + m.transpose()) * 0.5;
        let c = sym
            .cholesky()
            .ok_or_else(|| ComponentError::Singular {
                field: format!("members[{i}]"),
            })?
            .inverse();
        compliance += c.view((0, 0), (n, n));
    }
    let total = compliance
        .cholesky()
        .ok_or_else(|| ComponentError::Singular {
            field: "total compliance".into(),
        })?
        .inverse();
    Ok((&total + total.transpose()) * 0.5)
}

/// [`series_matrix`] for 3×3 stiffnesses held as `nalgebra::Matrix3`.
pub fn series_three_by_three(
    k: &[nalgebra::Matrix3<f64>],
) -> Result<nalgebra::Matrix3<f64>, ComponentError> {
    let dyn_k: Vec<DMatrix<f64>> = k
        .iter()
        .map(|m| DMatrix::from_fn(3, 3, |i, j| m[(i, j)]))
        .collect();
    let out = series_matrix(&dyn_k)?;
    Ok(nalgebra::Matrix3::from_fn(|i, j| out[(i, j)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_series_and_parallel() {
        assert!((series_scalar(&[2.0e6, 2.0e6]).unwrap() - 1.0e6).abs() < 1e-6);
        assert!((series_scalar(&[1.0, 2.0, 3.0]).unwrap() - 6.0 / 11.0).abs() < 1e-15);
        assert_eq!(series_scalar(&[1.0e6, 0.0]).unwrap(), 0.0);
        assert_eq!(parallel_scalar(&[1.0, 2.0, 3.0]).unwrap(), 6.0);
        assert!(series_scalar(&[]).is_err());
        assert!(series_scalar(&[-1.0]).is_err());
    }

    #[test]
    fn two_springs_in_series_share_the_force() {
        // The same force through both: δ = F/k1 + F/k2 = F/k.
        let (k1, k2, f) = (3.0e7, 5.0e6, 100.0);
        let k = series_scalar(&[k1, k2]).unwrap();
        assert!((f / k - (f / k1 + f / k2)).abs() < 1e-18);
    }

    #[test]
    fn diagonal_matrices_follow_the_scalar_rule() {
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0, 4.0]));
        let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0, 4.0]));
        let s = series_matrix(&[a.clone(), b.clone()]).unwrap();
        let p = parallel_matrix(&[a.clone(), b]).unwrap();
        for i in 0..3 {
            assert!((s[(i, i)] - a[(i, i)] / 2.0).abs() < 1e-14);
            assert!((p[(i, i)] - a[(i, i)] * 2.0).abs() < 1e-14);
        }
    }

    #[test]
    fn full_matrices_in_series_add_compliances() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0]);
        let b = DMatrix::from_row_slice(3, 3, &[2.0, -0.3, 0.1, -0.3, 5.0, 0.0, 0.1, 0.0, 1.0]);
        let s = series_matrix(&[a.clone(), b.clone()]).unwrap();
        let f = nalgebra::DVector::from_vec(vec![1.0, -2.0, 0.5]);
        // The same force through both members: displacements add.
        let d_chain = s.clone().lu().solve(&f).unwrap();
        let d_sum = a.lu().solve(&f).unwrap() + b.lu().solve(&f).unwrap();
        assert!((d_chain - d_sum).norm() < 1e-12);
        assert!((&s - s.transpose()).norm() < 1e-14);
    }

    #[test]
    fn mixed_sizes() {
        let k6 = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            2.0, 2.0, 2.0, 5.0, 5.0, 5.0,
        ]));
        let k3 = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 2.0, 2.0]));
        let s = series_matrix(&[k6.clone(), k3.clone()]).unwrap();
        assert_eq!(s.nrows(), 3);
        assert!((s[(0, 0)] - 1.0).abs() < 1e-14);
        let p = parallel_matrix(&[k6, k3]).unwrap();
        assert_eq!(p.nrows(), 6);
        assert_eq!(p[(0, 0)], 4.0);
        assert_eq!(p[(4, 4)], 5.0);
        let m3 = nalgebra::Matrix3::identity() * 4.0;
        let s3 = series_three_by_three(&[m3, m3]).unwrap();
        assert!((s3 - nalgebra::Matrix3::identity() * 2.0).norm() < 1e-14);
    }

    #[test]
    fn singular_member_is_an_error() {
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0, 1.0]));
        let b = DMatrix::<f64>::identity(3, 3);
        let e = series_matrix(&[b, a]).unwrap_err().to_string();
        assert_eq!(e, "`members[1]` is singular, so it cannot be inverted");
        assert!(parallel_matrix(&[DMatrix::zeros(4, 4)]).is_err());
    }
}

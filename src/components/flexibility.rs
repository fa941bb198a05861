//! A stiffness matrix from a flexibility matrix (Basdogan & Royston
//! §3.2.3, after Thomson 1981): the FEM of the vertical stage is loaded by
//! a unit force or moment along one degree of freedom at a time, the six
//! displacements `[ux, uy, uz, rx, ry, rz]` at the node give that column
//! of the flexibility `a` (`u = a f`; m/N, m/(N·m), rad/N, rad/(N·m)), and
//! the reduced stiffness is `K = a⁻¹`.
//!
//! FEM output is never exactly symmetric, so the matrix is symmetrised,
//! `a_s = (a + aᵀ)/2`, after checking that the worst pair asymmetry
//! `|a_ij − a_ji| / √(a_ii a_jj)` (dimensionless even where units mix) is
//! within a tolerance. It must then be positive definite: the smallest
//! eigenvalue of `D^-½ a_s D^-½` (D = diag a_s, so the scaled matrix has a
//! unit diagonal) must exceed 1e-12; `K` comes from its Cholesky factor.

use nalgebra::DMatrix;

use super::ComponentError;

/// Default tolerance on the relative asymmetry of a flexibility matrix.
pub const DEFAULT_SYMMETRY_TOLERANCE: f64 = 0.05;

/// A stiffness derived from a flexibility, with the checks' results.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibilityStiffness {
    /// `K = a_s⁻¹`, symmetric positive definite (N/m, N/rad, N·m/rad).
    pub stiffness: DMatrix<f64>,
    /// The symmetrised flexibility `a_s`.
    pub flexibility: DMatrix<f64>,
    /// The worst relative asymmetry `|a_ij − a_ji| / √(a_ii a_jj)` found.
    pub asymmetry: f64,
    /// Where it was, (row, column).
    pub asymmetry_at: (usize, usize),
    /// Smallest eigenvalue of the unit-diagonal scaled flexibility.
    pub min_scaled_eigenvalue: f64,
}

/// `K = a⁻¹` from a 3×3 or 6×6 flexibility `a`, after the symmetry
/// (`tolerance`, see [`DEFAULT_SYMMETRY_TOLERANCE`]) and definiteness
/// checks; `field` names the matrix in errors.
pub fn stiffness_from_flexibility(
    field: &str,
    a: &DMatrix<f64>,
    tolerance: f64,
) -> Result<FlexibilityStiffness, ComponentError> {
    let n = a.nrows();
    if !(a.ncols() == n && (n == 3 || n == 6)) {
        return Err(ComponentError::InvalidShape {
            field: field.into(),
            expected: "3×3 or 6×6",
            got: format!("{}×{}", a.nrows(), a.ncols()),
        });
    }
    for i in 0..n {
        for j in 0..n {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(ComponentError::InvalidParameter {
                    field: format!("{field}[{i}][{j}]"),
                    requirement: "must be finite",
                    value: v,
                });
            }
        }
        if a[(i, i)] <= 0.0 {
            return Err(ComponentError::InvalidParameter {
                field: format!("{field}[{i}][{i}]"),
                requirement: "must be positive (a load moves its own point its own way)",
                value: a[(i, i)],
            });
        }
    }
    let mut asymmetry = 0.0;
    let mut asymmetry_at = (0, 0);
    for i in 0..n {
        for j in (i + 1)..n {
            let r = (a[(i, j)] - a[(j, i)]).abs() / (a[(i, i)] * a[(j, j)]).sqrt();
            if r > asymmetry {
                asymmetry = r;
                asymmetry_at = (i, j);
            }
        }
    }
    if asymmetry > tolerance {
        return Err(ComponentError::NotSymmetric {
            field: field.into(),
            asymmetry,
            row: asymmetry_at.0,
            col: asymmetry_at.1,
            tolerance,
        });
    }
    let sym = (a + a.transpose()) * 0.5;
    let d = DMatrix::from_diagonal(&sym.diagonal().map(|v| 1.0 / v.sqrt()));
    let scaled = &d * &sym * &d;
    let min_scaled_eigenvalue = scaled.symmetric_eigenvalues().min();
    let not_pd = || ComponentError::NotPositiveDefinite {
        field: field.into(),
        min_eigenvalue: min_scaled_eigenvalue,
    };
    if min_scaled_eigenvalue.is_nan() || min_scaled_eigenvalue <= 1e-12 {
        return Err(not_pd());
    }
    let k_scaled = scaled.cholesky().ok_or_else(not_pd)?.inverse();
    let k = &d * k_scaled * &d;
    let stiffness = (&k + k.transpose()) * 0.5;
    Ok(FlexibilityStiffness {
        stiffness,
        flexibility: sym,
        asymmetry,
        asymmetry_at,
        min_scaled_eigenvalue,
    })
}

/// One FEM run: a single load along one degree of freedom at the node and
/// the node's displacements it caused.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCase {
    /// Loaded degree of freedom: 0..3 force along x, y, z; 3..6 moment
    /// about x, y, z.
    pub dof: usize,
    /// The load's size, N or N·m (1 for a unit load; non-zero).
    pub load: f64,
    /// Displacements at the node, `[ux, uy, uz, rx, ry, rz]` (m, rad);
    /// three entries for a translation-only 3×3 set.
    pub displacement: Vec<f64>,
}

/// The flexibility matrix from n = 3 or 6 load cases, one per degree of
/// freedom in any order: column `dof` is `displacement / load`.
pub fn flexibility_from_load_cases(cases: &[LoadCase]) -> Result<DMatrix<f64>, ComponentError> {
    let n = cases.len();
    if n != 3 && n != 6 {
        return Err(ComponentError::InvalidShape {
            field: "cases".into(),
            expected: "3 or 6 load cases, one per degree of freedom",
            got: n.to_string(),
        });
    }
    let mut a = DMatrix::zeros(n, n);
    let mut seen = vec![false; n];
    for (c, case) in cases.iter().enumerate() {
        if case.dof >= n || seen[case.dof] {
            return Err(ComponentError::InvalidParameter {
                field: format!("cases[{c}].dof"),
                requirement: "must name each degree of freedom once",
                value: case.dof as f64,
            });
        }
        seen[case.dof] = true;
        if !(case.load.is_finite() && case.load != 0.0) {
            return Err(ComponentError::InvalidParameter {
                field: format!("cases[{c}].load"),
                requirement: "must be finite and non-zero",
                value: case.load,
            });
        }
        if case.displacement.len() != n {
            return Err(ComponentError::InvalidShape {
                field: format!("cases[{c}].displacement"),
                expected: "one entry per load case",
                got: case.displacement.len().to_string(),
            });
        }
        for (i, u) in case.displacement.iter().enumerate() {
            a[(i, case.dof)] = u / case.load;
        }
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd6() -> DMatrix<f64> {
        // A stage-like stiffness: N/m, N/rad, N·m/rad, with coupling.
        let mut k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            2.0e7, 3.0e7, 8.0e7, 4.0e5, 5.0e5, 3.0e5,
        ]));
        k[(0, 4)] = 1.0e6;
        k[(4, 0)] = 1.0e6;
        k[(1, 3)] = -1.5e6;
        k[(3, 1)] = -1.5e6;
        k
    }

    #[test]
    fn inverse_of_inverse_is_the_original() {
        let k = spd6();
        let a = k.clone().cholesky().unwrap().inverse();
        let out = stiffness_from_flexibility("matrix", &a, DEFAULT_SYMMETRY_TOLERANCE).unwrap();
        assert!((&out.stiffness - &k).norm() < 1e-8 * k.norm());
        assert!(out.asymmetry < 1e-12);
    }

    #[test]
    fn diagonal_flexibility_gives_reciprocal_stiffness() {
        let c = [1e-7, 2e-7, 5e-8, 1e-5, 2e-5, 4e-6];
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&c));
        let out = stiffness_from_flexibility("matrix", &a, DEFAULT_SYMMETRY_TOLERANCE).unwrap();
        for (i, ci) in c.iter().enumerate() {
            assert!((out.stiffness[(i, i)] * ci - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn slight_asymmetry_is_reported_and_averaged() {
        let k = spd6();
        let mut a = k.clone().cholesky().unwrap().inverse();
        let bump = 0.01 * (a[(0, 0)] * a[(4, 4)]).sqrt();
        a[(0, 4)] += bump;
        let out = stiffness_from_flexibility("matrix", &a, DEFAULT_SYMMETRY_TOLERANCE).unwrap();
        assert!((out.asymmetry - 0.01).abs() < 1e-9);
        assert_eq!(out.asymmetry_at, (0, 4));
        assert!((out.flexibility[(0, 4)] - out.flexibility[(4, 0)]).abs() == 0.0);
    }

    #[test]
    fn non_symmetric_is_an_error() {
        let mut a = DMatrix::<f64>::identity(3, 3);
        a[(0, 1)] = 0.5;
        let e = stiffness_from_flexibility("matrix", &a, 0.05).unwrap_err();
        assert!(
            matches!(e, ComponentError::NotSymmetric { row: 0, col: 1, .. }),
            "{e:?}"
        );
        assert!(e
            .to_string()
            .starts_with("`matrix` is not symmetric: relative asymmetry 5.000e-1"));
    }

    #[test]
    fn singular_or_indefinite_is_an_error() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let e = stiffness_from_flexibility("matrix", &a, 0.05).unwrap_err();
        assert!(
            matches!(e, ComponentError::NotPositiveDefinite { .. }),
            "{e:?}"
        );
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert!(stiffness_from_flexibility("matrix", &a, 0.05).is_err());
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let e = stiffness_from_flexibility("matrix", &a, 0.05)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("`matrix[1][1]` must be positive"), "{e}");
        assert!(stiffness_from_flexibility("matrix", &DMatrix::zeros(4, 4), 0.05).is_err());
    }

    #[test]
    fn load_cases_build_the_flexibility_columns() {
        let k = spd6();
        let a = k.clone().cholesky().unwrap().inverse();
        // Non-unit loads, in shuffled order, as FEM runs often are.
        let loads = [1000.0, 500.0, 2000.0, 10.0, 20.0, 5.0];
        let order = [3, 0, 5, 1, 4, 2];
        let cases: Vec<LoadCase> = order
            .iter()
            .map(|&j| LoadCase {
                dof: j,
                load: loads[j],
                displacement: (0..6).map(|i| a[(i, j)] * loads[j]).collect(),
            })
            .collect();
        let built = flexibility_from_load_cases(&cases).unwrap();
        assert!((&built - &a).norm() < 1e-14 * a.norm());
        let out = stiffness_from_flexibility("cases", &built, 0.05).unwrap();
        assert!((&out.stiffness - &k).norm() < 1e-8 * k.norm());
        let mut twice = cases.clone();
        twice[1].dof = 3;
        assert!(flexibility_from_load_cases(&twice).is_err());
        assert!(flexibility_from_load_cases(&cases[..5]).is_err());
    }
}

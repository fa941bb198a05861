//! The generalised symmetric eigenproblem `K φ = ω² M φ` by Cholesky of
//! `M = L Lᵀ` and the standard problem `L⁻¹ K L⁻ᵀ y = ω² y`, `φ = L⁻ᵀ y`,
//! so that `φᵀ M φ = yᵀ y = 1` (mass-normalised).

use faer::{Mat, Side};

use super::SolveError;

/// Eigenvalues ω² (rad²/s², ascending) and mass-normalised vectors
/// (columns).
pub fn generalized_eigen(k: &Mat<f64>, m: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let n = k.nrows();
    if n == 0 {
        return Ok((Vec::new(), Mat::zeros(0, 0)));
    }
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| SolveError::MassNotPositive)?;
    let l = llt.L();
    // X = L⁻¹ K, then A = L⁻¹ Xᵀ = L⁻¹ K L⁻ᵀ.
    let mut x = k.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let at = a.transpose().to_owned();
    let a = (&a + &at) * faer::Scale(0.5);
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| SolveError::Eigen)?;
    let s = evd.S().column_vector();
    let values: Vec<f64> = (0..n).map(|i| s[i]).collect();
    let mut vectors = evd.U().to_owned();
    l.transpose()
        .solve_upper_triangular_in_place(vectors.as_mut());
    Ok((values, vectors))
}

//! Exact constraints eliminated by a null-space basis: `q = T y` with the
//! columns of `T` an orthonormal basis of `{q : C q = 0}`, from the SVD of
//! `C`. No penalty stiffness is ever added.

use faer::Mat;

/// The null-space basis of `C` (n×r, orthonormal columns). With no rows
/// it is the identity. Singular values below `1e-10 σ_max` count as zero,
/// so redundant constraints (two ball joints on one line) are harmless.
pub fn null_space(c: &Mat<f64>, n: usize) -> Option<Mat<f64>> {
    if c.nrows() == 0 {
        return Some(Mat::identity(n, n));
    }
    let svd = c.svd().ok()?;
    let s = svd.S().column_vector();
    let smax = (0..s.nrows()).map(|i| s[i]).fold(0.0_f64, f64::max);
    let rank = (0..s.nrows())
        .filter(|&i| s[i] > 1e-10 * smax.max(f64::MIN_POSITIVE))
        .count();
    let v = svd.V();
    Some(v.subcols(rank, n - rank).to_owned())
}

/// `Tᵀ A T`, symmetrised.
pub fn project(a: &Mat<f64>, t: &Mat<f64>) -> Mat<f64> {
    let r = t.transpose() * (a * t);
    let rt = r.transpose().to_owned();
    (&r + &rt) * faer::Scale(0.5)
}

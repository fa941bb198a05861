//! The modal assurance criterion (spec §3):
//! `MAC(a, b) = |aᴴb|² / ((aᴴa)(bᴴb))`, 0 (orthogonal) to 1 (same shape up
//! to a complex scale). Measured shapes may be complex; model shapes are
//! real.

use nalgebra::Complex;

/// MAC of a complex measured shape and a real model shape (same length).
/// Zero when either is zero.
pub fn mac(measured: &[Complex<f64>], model: &[f64]) -> f64 {
    let mut cross = Complex::new(0.0, 0.0);
    let mut aa = 0.0;
    let mut bb = 0.0;
    for (a, &b) in measured.iter().zip(model) {
        cross += a.conj() * b;
        aa += a.norm_sqr();
        bb += b * b;
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (aa * bb)
}

/// MAC of two complex shapes.
pub fn mac_complex(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut cross = Complex::new(0.0, 0.0);
    let mut aa = 0.0;
    let mut bb = 0.0;
    for (x, y) in a.iter().zip(b) {
        cross += x.conj() * y;
        aa += x.norm_sqr();
        bb += y.norm_sqr();
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (aa * bb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_and_phase_do_not_matter() {
        let a = [1.0, -2.0, 0.5];
        let c: Vec<Complex<f64>> = a.iter().map(|&x| Complex::new(0.0, -3.0) * x).collect();
        assert!((mac(&c, &a) - 1.0).abs() < 1e-14);
        assert!(mac(&c, &[2.0, 1.0, 0.0]).abs() < 1e-14);
        assert!((mac_complex(&c, &c) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn complex_shape_against_real_is_below_one() {
        let c = [Complex::new(1.0, 0.0), Complex::new(0.0, 1.0)];
        assert!((mac(&c, &[1.0, 0.0]) - 0.5).abs() < 1e-14);
    }
}

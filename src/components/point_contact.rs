//! Hertz point contact: the coupling between the lifting screw and the
//! stage's top plate (Basdogan & Royston §3.2.2, after Slocum, *Precision
//! Machine Design*, 1991).
//!
//! A sphere of equivalent radius Re pressed on a plane (or two convex
//! bodies, `1/Re = 1/R1 + 1/R2`) by a force F approaches it by
//!
//! `δ = (9 F² / (16 Re Ee²))^(1/3)`,
//!
//! with the equivalent modulus `1/Ee = (1 − ν1²)/E1 + (1 − ν2²)/E2`. Solving
//! for `F = (4/3) Ee √Re δ^(3/2)`, the linearised stiffness at the preload is
//!
//! `k = dF/dδ = (3/2) F / δ = (6 F Re Ee²)^(1/3)`,
//!
//! so `k ∝ F^(1/3)` (the exponent β = 1/3 of the spec's
//! `load_dependent_stiffness`).

use super::{positive, ComponentError};

/// The equivalent modulus `Ee = [(1 − ν1²)/E1 + (1 − ν2²)/E2]⁻¹`, Pa, of two
/// bodies with Young's moduli `e1_pa`, `e2_pa` and Poisson ratios `nu1`, `nu2`.
pub fn equivalent_modulus(e1_pa: f64, nu1: f64, e2_pa: f64, nu2: f64) -> f64 {
    1.0 / ((1.0 - nu1 * nu1) / e1_pa + (1.0 - nu2 * nu2) / e2_pa)
}

/// The equivalent radius `Re = (1/R1 + 1/R2)⁻¹`, m, of two convex surfaces;
/// pass `f64::INFINITY` for a plane.
pub fn equivalent_radius(r1_m: f64, r2_m: f64) -> f64 {
    1.0 / (1.0 / r1_m + 1.0 / r2_m)
}

/// A Hertz point contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointContact {
    /// Equivalent radius Re, m.
    pub radius_m: f64,
    /// Equivalent modulus Ee, Pa.
    pub modulus_pa: f64,
}

impl PointContact {
    /// Checks Re and Ee.
    pub fn validate(&self) -> Result<(), ComponentError> {
        positive("radius", self.radius_m)?;
        positive("modulus", self.modulus_pa)?;
        Ok(())
    }

    /// The approach δ (m) under the force `load_n` (N, ≥ 0).
    pub fn deflection(&self, load_n: f64) -> f64 {
        let f = load_n.max(0.0);
        (9.0 * f * f / (16.0 * self.radius_m * self.modulus_pa.powi(2))).cbrt()
    }

    /// The force (N) that gives the approach `deflection_m` (m, ≥ 0),
    /// `F = (4/3) Ee √Re δ^(3/2)`.
    pub fn load(&self, deflection_m: f64) -> f64 {
        4.0 / 3.0 * self.modulus_pa * self.radius_m.sqrt() * deflection_m.max(0.0).powf(1.5)
    }

    /// The linearised stiffness `k = (6 F Re Ee²)^(1/3)` (N/m) at the
    /// preload `load_n` (N, > 0).
    pub fn stiffness(&self, load_n: f64) -> Result<f64, ComponentError> {
        self.validate()?;
        let f = positive("load", load_n)?;
        Ok((6.0 * f * self.radius_m * self.modulus_pa.powi(2)).cbrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 mm steel ball on a steel plate.
    fn contact() -> PointContact {
        PointContact {
            radius_m: 5.0e-3,
            modulus_pa: equivalent_modulus(210e9, 0.3, 210e9, 0.3),
        }
    }

    #[test]
    fn stiffness_is_derivative_of_load() {
        let c = contact();
        for f in [10.0, 500.0, 2.0e4] {
            let d = c.deflection(f);
            let h = d * 1e-5;
            let numeric = (c.load(d + h) - c.load(d - h)) / (2.0 * h);
            let k = c.stiffness(f).unwrap();
            assert!((numeric / k - 1.0).abs() < 1e-8, "{numeric} vs {k}");
            assert!((k - 1.5 * f / d).abs() < 1e-9 * k);
        }
    }

    #[test]
    fn load_inverts_deflection() {
        let c = contact();
        let f = 1234.0;
        assert!((c.load(c.deflection(f)) / f - 1.0).abs() < 1e-12);
    }

    #[test]
    fn stiffness_grows_as_load_to_one_third() {
        let c = contact();
        let ratio = c.stiffness(8000.0).unwrap() / c.stiffness(1000.0).unwrap();
        assert!((ratio - 2.0).abs() < 1e-12);
    }

    #[test]
    fn known_values() {
        // Equal steel bodies: Ee = E / (2 (1 − ν²)).
        let e = equivalent_modulus(210e9, 0.3, 210e9, 0.3);
        assert!((e - 210e9 / (2.0 * 0.91)).abs() < 1.0);
        assert_eq!(equivalent_radius(5e-3, f64::INFINITY), 5e-3);
        assert!((equivalent_radius(2.0, 2.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn zero_or_negative_load_is_an_error() {
        let e = contact().stiffness(0.0).unwrap_err().to_string();
        assert_eq!(e, "`load` must be positive and finite, got 0");
    }
}

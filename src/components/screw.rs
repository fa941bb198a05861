//! Lifting screw: a bar in tension or compression (Basdogan & Royston
//! §3.2.2), `k = E A / L` along its axis, N/m. In the vertical stage it acts
//! in series with the point contact at its tip ([`super::spec::LiftingStageSpec`]).

use super::{positive, ComponentError};

/// A screw (or any prismatic bar) loaded along its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftingScrew {
    /// Young's modulus E, Pa.
    pub modulus_pa: f64,
    /// Cross-section area A (the root or tensile-stress area for a thread), m².
    pub area_m2: f64,
    /// Free length L between the nut and the contact, m.
    pub length_m: f64,
}

impl LiftingScrew {
    /// A solid round section of diameter `diameter_m` (m): `A = π d² / 4`.
    pub fn round(modulus_pa: f64, diameter_m: f64, length_m: f64) -> Self {
        Self {
            modulus_pa,
            area_m2: std::f64::consts::PI * diameter_m * diameter_m / 4.0,
            length_m,
        }
    }

    /// The axial stiffness `k = E A / L`, N/m.
    pub fn stiffness(&self) -> Result<f64, ComponentError> {
        let e = positive("modulus", self.modulus_pa)?;
        let a = positive("area", self.area_m2)?;
        let l = positive("length", self.length_m)?;
        Ok(e * a / l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_is_ea_over_l() {
        let s = LiftingScrew {
            modulus_pa: 200e9,
            area_m2: 1.0e-4,
            length_m: 0.25,
        };
        assert!((s.stiffness().unwrap() - 8.0e7).abs() < 1e-6);
    }

    #[test]
    fn stiffness_matches_hooke_on_a_stretched_bar() {
        // σ = F/A, ε = σ/E, ΔL = ε L: k = F / ΔL.
        let s = LiftingScrew::round(210e9, 0.02, 0.3);
        let f = 1.0e4;
        let dl = f / s.area_m2 / s.modulus_pa * s.length_m;
        assert!((s.stiffness().unwrap() / (f / dl) - 1.0).abs() < 1e-12);
        // Doubling the length halves the stiffness.
        let long = LiftingScrew { length_m: 0.6, ..s };
        assert!((s.stiffness().unwrap() / long.stiffness().unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn bad_length_is_named() {
        let s = LiftingScrew {
            modulus_pa: 200e9,
            area_m2: 1.0e-4,
            length_m: -1.0,
        };
        assert_eq!(
            s.stiffness().unwrap_err().to_string(),
            "`length` must be positive and finite, got -1"
        );
    }
}

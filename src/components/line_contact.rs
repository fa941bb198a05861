//! Cylindrical roller between two planes: the linear roller bearings of
//! the vertical stage (Basdogan & Royston §3.2.1, after Flügge 1962).
//!
//! Two deflection laws are offered; both give the approach δ of the two
//! planes (both contacts of the roller) under the force F.
//!
//! **Roark** (Young & Budynas, *Roark's Formulas for Stress and Strain*,
//! table "formulas for stress and strain due to pressure on or between
//! elastic bodies", case *cylinder between two flat plates*; the classical
//! Föppl/Flügge line-contact result). For a roller of radius Re and length l,
//! with `p = F/l` and the contact modulus `1/Ee = (1 − ν1²)/E1 + (1 − ν2²)/E2`:
//!
//! `b = 4 √(p Re / (π Ee))` (full Hertz contact width),
//! `δ = (2 p / (π Ee)) (1/3 + ln(4 Re / b))`,
//!
//! which is Roark's `ΔD = 4p(1 − ν²)/(πE) (1/3 + ln(2D/b))` for roller and
//! plates of one material (`Ee = E / (2(1 − ν²))`, D = 2Re); for unlike
//! materials using Ee is an approximation. Since `b ∝ √F`,
//!
//! `dδ/dF = (2 / (π Ee l)) (ln(4 Re / b) − 1/6)`, `k = dF/dδ = π Ee l / (2 (ln(4Re/b) − 1/6))`.
//!
//! The law holds while the contact is narrow; `b < Re` is required.
//!
//! **Palmgren** (empirical, steel rollers; Harris, *Rolling Bearing
//! Analysis*): one roller–raceway contact deflects `δ₁ = 3.84·10⁻⁵ Q^0.9 / l^0.8`
//! (δ₁ in mm, Q in N, l in mm); the roller between two planes has two such
//! contacts, `δ = 2 δ₁`, and `k = dF/dδ = F / (0.9 δ)`.
//!
//! With `rollers` = N equal rollers side by side sharing the load, each
//! carries F/N and the stiffness is `N k(F/N)`.

use std::f64::consts::PI;

use super::{positive, ComponentError};

/// The line-contact deflection law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineContactModel {
    /// Roark's elastic law with equivalent radius Re (m) and contact
    /// modulus Ee (Pa).
    Roark {
        /// Roller radius Re, m (the planes are flat).
        radius_m: f64,
        /// Contact modulus Ee, Pa.
        modulus_pa: f64,
    },
    /// Palmgren's empirical law for steel rollers (no radius or modulus).
    Palmgren,
}

/// A set of equal cylindrical rollers between two planes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollerLineContact {
    /// The deflection law.
    pub model: LineContactModel,
    /// Effective roller length l in contact, m.
    pub length_m: f64,
    /// Number of rollers sharing the load equally (≥ 1).
    pub rollers: usize,
}

impl RollerLineContact {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ComponentError> {
        positive("length", self.length_m)?;
        if self.rollers == 0 {
            return Err(ComponentError::InvalidParameter {
                field: "rollers".into(),
                requirement: "must be at least 1",
                value: 0.0,
            });
        }
        if let LineContactModel::Roark {
            radius_m,
            modulus_pa,
        } = self.model
        {
            positive("radius", radius_m)?;
            positive("modulus", modulus_pa)?;
        }
        Ok(())
    }

    /// The approach of the planes δ (m) and dδ/dF (m/N) of one roller
    /// under `f` (N, > 0).
    fn one_roller(&self, f: f64) -> Result<(f64, f64), ComponentError> {
        let l = self.length_m;
        match self.model {
            LineContactModel::Roark {
                radius_m,
                modulus_pa,
            } => {
                let p = f / l;
                let b = 4.0 * (p * radius_m / (PI * modulus_pa)).sqrt();
                if b >= radius_m {
                    return Err(ComponentError::InvalidParameter {
                        field: "load".into(),
                        requirement: "is too large for the line-contact law: the contact width reaches the roller radius",
                        value: f * self.rollers as f64,
                    });
                }
                let log = (4.0 * radius_m / b).ln();
                let c = 2.0 / (PI * modulus_pa * l);
                Ok((c * f * (1.0 / 3.0 + log), c * (log - 1.0 / 6.0)))
            }
            LineContactModel::Palmgren => {
                let delta = 2.0 * 1e-3 * 3.84e-5 * f.powf(0.9) / (l * 1e3).powf(0.8);
                Ok((delta, 0.9 * delta / f))
            }
        }
    }

    /// The approach of the two planes δ (m) under the total load `load_n` (N, > 0).
    pub fn deflection(&self, load_n: f64) -> Result<f64, ComponentError> {
        self.validate()?;
        let f = positive("load", load_n)?;
        Ok(self.one_roller(f / self.rollers as f64)?.0)
    }

    /// The linearised stiffness `k = dF/dδ` (N/m) at the preload `load_n` (N, > 0).
    pub fn stiffness(&self, load_n: f64) -> Result<f64, ComponentError> {
        self.validate()?;
        let f = positive("load", load_n)?;
        let n = self.rollers as f64;
        Ok(n / self.one_roller(f / n)?.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::point_contact::equivalent_modulus;

    fn roark() -> RollerLineContact {
        RollerLineContact {
            model: LineContactModel::Roark {
                radius_m: 2.5e-3,
                modulus_pa: equivalent_modulus(210e9, 0.3, 210e9, 0.3),
            },
            length_m: 8.0e-3,
            rollers: 1,
        }
    }

    fn numeric_stiffness(c: &RollerLineContact, f: f64) -> f64 {
        let h = f * 1e-5;
        2.0 * h / (c.deflection(f + h).unwrap() - c.deflection(f - h).unwrap())
    }

    #[test]
    fn roark_stiffness_is_derivative_of_deflection() {
        let c = roark();
        for f in [50.0, 1000.0, 5000.0] {
            let k = c.stiffness(f).unwrap();
            let numeric = numeric_stiffness(&c, f);
            assert!((numeric / k - 1.0).abs() < 1e-8, "{numeric} vs {k}");
        }
    }

    #[test]
    fn roark_matches_its_one_material_form() {
        // ΔD = 4p(1 − ν²)/(πE) (1/3 + ln(2D/b)), b = 1.60 √(p D C_E).
        let (e, nu, r, l, f): (f64, f64, f64, f64, f64) = (210e9, 0.3, 2.5e-3, 8.0e-3, 1000.0);
        let p = f / l;
        let d = 2.0 * r;
        let ce = 2.0 * (1.0 - nu * nu) / e;
        let b = (16.0 / PI).sqrt() * (p * d * ce / 2.0).sqrt();
        assert!((b / (1.60 * (p * d * ce).sqrt()) - 1.0).abs() < 3e-3);
        let expected = 4.0 * p * (1.0 - nu * nu) / (PI * e) * (1.0 / 3.0 + (2.0 * d / b).ln());
        let got = roark().deflection(f).unwrap();
        assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");
    }

    #[test]
    fn palmgren_stiffness_and_known_value() {
        let c = RollerLineContact {
            model: LineContactModel::Palmgren,
            length_m: 10e-3,
            rollers: 1,
        };
        let f = 1000.0;
        // 3.84e-5 · 1000^0.9 / 10^0.8 mm per contact, two contacts.
        let expected_mm = 2.0 * 3.84e-5 * 1000f64.powf(0.9) / 10f64.powf(0.8);
        assert!((c.deflection(f).unwrap() * 1e3 / expected_mm - 1.0).abs() < 1e-12);
        let k = c.stiffness(f).unwrap();
        assert!((numeric_stiffness(&c, f) / k - 1.0).abs() < 1e-8);
    }

    #[test]
    fn rollers_share_the_load() {
        let one = roark();
        let four = RollerLineContact { rollers: 4, ..one };
        let k4 = four.stiffness(2000.0).unwrap();
        assert!((k4 / (4.0 * one.stiffness(500.0).unwrap()) - 1.0).abs() < 1e-12);
        assert!((numeric_stiffness(&four, 2000.0) / k4 - 1.0).abs() < 1e-8);
    }

    #[test]
    fn overload_and_bad_input_are_errors() {
        let c = roark();
        assert!(c
            .stiffness(1e9)
            .unwrap_err()
            .to_string()
            .starts_with("`load` is too large"));
        assert!(c.stiffness(-1.0).is_err());
        let bad = RollerLineContact { length_m: 0.0, ..c };
        assert_eq!(
            bad.stiffness(1.0).unwrap_err().to_string(),
            "`length` must be positive and finite, got 0"
        );
    }
}

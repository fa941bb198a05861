//! Self-aligning double-row ball bearing (Basdogan & Royston §3.1; Royston
//! & Basdogan 1998; Harris, *Rolling Bearing Analysis*, 1984).
//!
//! Bearing axes: z along the shaft, x and y radial; the outer ring is fixed
//! and its raceway is a sphere centred at the origin O (the bearing's
//! geometric centre, so the bearing carries no moment: a 3×3 stiffness). The
//! inner-raceway groove curvature centre of ball j of row i sits, unloaded
//! and centred, at `cᵢⱼ = A0 [cos αᵢ cos ψⱼ, cos αᵢ sin ψⱼ, sin αᵢ]`, with
//! `α₁ = +α0`, `α₂ = −α0` and `ψⱼ = ψ₀ + 2πj/z`. A mean inner-ring
//! displacement `q` moves it to `rᵢⱼ = cᵢⱼ + q`, so (the paper's eq. 1)
//!
//! `A(ψ) = |cᵢⱼ + q|`, `δ(ψ) = A(ψ) − A0 − s` (s: clearance, < 0 an interference),
//!
//! and (eq. 2) only positive deformations carry load, `Q = Kn δⁿ` (n = 3/2
//! for balls) along the contact line `e = r/A` at the loaded contact angle
//! `αᵢⱼ = asin(r_z / A)`. The bearing load (eq. 3) is the vector sum
//! `F(q) = Σ Q e` over both rows and the stiffness (eq. 4–5), by the chain
//! rule with `∂A/∂q = eᵀ` and `∂e/∂q = (I − e eᵀ)/A`, is
//!
//! `K = ∂F/∂q = Σ_loaded [ n Kn δⁿ⁻¹ e eᵀ + (Q / A)(I − e eᵀ) ]`,
//!
//! symmetric and positive semi-definite. The pitch radius does not enter
//! `F(q)`: it enters only through `Kn`, which the user supplies (or builds
//! with [`combined_kn`]). The solve from a known load to q is in
//! [`super::bearing_solve`].

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::{finite, positive, ComponentError};

/// The bearing's geometry and contact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfAligningBallBearing {
    /// Number of balls in each of the two rows, z (≥ 1).
    pub balls_per_row: usize,
    /// Nominal contact angle α0 of the rows, rad, in [0, π/2); row 1 at
    /// +α0 (inner groove centres at +z), row 2 at −α0.
    pub contact_angle_rad: f64,
    /// A0: distance from the outer raceway's spherical centre to each inner
    /// groove curvature centre, unloaded and centred, m (the paper's
    /// `A0 = rᵢ`; `A0 = R_o + r_i − D` with R_o the outer sphere radius,
    /// r_i the inner groove radius and D the ball diameter, so A0 is close
    /// to the pitch radius / cos α0).
    pub a0_m: f64,
    /// Effective load–deflection constant Kn of the inner race–ball–outer
    /// race contact pair, N/mⁿ (N/m^1.5 for balls).
    pub kn: f64,
    /// Load–deflection exponent n (3/2 for balls, 10/9 for rollers).
    pub exponent: f64,
    /// Free play s along each contact line, m: a ball carries load once
    /// `A > A0 + s`; negative for an interference (a built-in preload).
    pub clearance_m: f64,
    /// Angle ψ₀ of the first ball of each row from the x axis, rad.
    pub phase_rad: f64,
}

/// One rolling element at a displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallState {
    /// Row: 0 (contact angle +α0) or 1 (−α0).
    pub row: usize,
    /// Angular position ψ from the x axis, rad.
    pub psi_rad: f64,
    /// Elastic deformation δ, m (negative: not in contact).
    pub deformation_m: f64,
    /// Normal load Q = Kn δⁿ, N (zero when δ ≤ 0).
    pub load_n: f64,
    /// Loaded contact angle α = asin(r_z/A), rad.
    pub contact_angle_rad: f64,
}

/// Harris's combined constant of the inner and outer contacts in series,
/// `Kn = [(1/K_i)^(1/n) + (1/K_o)^(1/n)]^(−n)`, N/mⁿ.
pub fn combined_kn(k_inner: f64, k_outer: f64, exponent: f64) -> f64 {
    let e = 1.0 / exponent;
    ((1.0 / k_inner).powf(e) + (1.0 / k_outer).powf(e)).powf(-exponent)
}

impl SelfAligningBallBearing {
    /// A ball bearing (n = 3/2) with no clearance and ψ₀ = 0.
    pub fn new(balls_per_row: usize, contact_angle_rad: f64, a0_m: f64, kn: f64) -> Self {
        Self {
            balls_per_row,
            contact_angle_rad,
            a0_m,
            kn,
            exponent: 1.5,
            clearance_m: 0.0,
            phase_rad: 0.0,
        }
    }

    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<(), ComponentError> {
        if self.balls_per_row == 0 {
            return Err(ComponentError::InvalidParameter {
                field: "balls_per_row".into(),
                requirement: "must be at least 1",
                value: 0.0,
            });
        }
        let a = finite("contact_angle", self.contact_angle_rad)?;
        if !(0.0..PI / 2.0).contains(&a) {
            return Err(ComponentError::InvalidParameter {
                field: "contact_angle".into(),
                requirement: "must lie in [0, π/2) rad",
                value: a,
            });
        }
        positive("a0", self.a0_m)?;
        positive("kn", self.kn)?;
        if !(self.exponent.is_finite() && self.exponent >= 1.0) {
            return Err(ComponentError::InvalidParameter {
                field: "exponent".into(),
                requirement: "must be finite and at least 1",
                value: self.exponent,
            });
        }
        let s = finite("clearance", self.clearance_m)?;
        if s <= -self.a0_m {
            return Err(ComponentError::InvalidParameter {
                field: "clearance".into(),
                requirement: "must exceed −a0",
                value: s,
            });
        }
        finite("phase", self.phase_rad)?;
        Ok(())
    }

    /// Unit directions `ĉ = c / A0` of the unloaded inner groove centres,
    /// with their row and ψ.
    fn centres(&self) -> impl Iterator<Item = (usize, f64, Vector3<f64>)> + '_ {
        let z = self.balls_per_row;
        (0..2).flat_map(move |row| {
            let alpha = if row == 0 {
                self.contact_angle_rad
            } else {
                -self.contact_angle_rad
            };
            (0..z).map(move |j| {
                let psi = self.phase_rad + 2.0 * PI * j as f64 / z as f64;
                let c = Vector3::new(
                    alpha.cos() * psi.cos(),
                    alpha.cos() * psi.sin(),
                    alpha.sin(),
                );
                (row, psi, c.normalize())
            })
        })
    }

    /// The loaded centre `r = A0 ĉ + q`, its length A and δ = A − A0 − s,
    /// with `A − A0 = (2 A0 ĉ·q + q·q) / (A + A0)` so that δ keeps its
    /// relative precision when q ≪ A0.
    fn geometry(&self, c_hat: &Vector3<f64>, q: &Vector3<f64>) -> (Vector3<f64>, f64, f64) {
        let r = c_hat * self.a0_m + q;
        let a = r.norm();
        let stretch = (2.0 * self.a0_m * c_hat.dot(q) + q.dot(q)) / (a + self.a0_m);
        (r, a, stretch - self.clearance_m)
    }

    /// Every ball's deformation, load and loaded contact angle at the mean
    /// displacement `q` (m, bearing axes).
    pub fn balls(&self, q: &Vector3<f64>) -> Vec<BallState> {
        self.centres()
            .map(|(row, psi, c)| {
                let (r, a, delta) = self.geometry(&c, q);
                let load = if delta > 0.0 {
                    self.kn * delta.powf(self.exponent)
                } else {
                    0.0
                };
                let angle = if a > 0.0 {
                    (r.z / a).clamp(-1.0, 1.0).asin()
                } else {
                    0.0
                };
                BallState {
                    row,
                    psi_rad: psi,
                    deformation_m: delta,
                    load_n: load,
                    contact_angle_rad: angle,
                }
            })
            .collect()
    }

    /// The bearing load F(q) = Σ Q e (N) and its Jacobian K = ∂F/∂q (N/m),
    /// analytic, at the mean displacement `q` (m, bearing axes).
    pub fn force_and_stiffness(&self, q: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let n = self.exponent;
        let mut f = Vector3::zeros();
        let mut k = Matrix3::zeros();
        for (_, _, c) in self.centres() {
            let (r, a, delta) = self.geometry(&c, q);
            if delta <= 0.0 || a == 0.0 {
                continue;
            }
            let e = r / a;
            let load = self.kn * delta.powf(n);
            let dload = n * self.kn * delta.powf(n - 1.0);
            let eet = e * e.transpose();
            f += e * load;
            k += eet * dload + (Matrix3::identity() - eet) * (load / a);
        }
        (f, (k + k.transpose()) * 0.5)
    }

    /// The bearing load F(q), N.
    pub fn force(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.force_and_stiffness(q).0
    }

    /// The stiffness K(q) = ∂F/∂q, N/m.
    pub fn stiffness(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        self.force_and_stiffness(q).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bearing of roughly the size of a 1208 self-aligning bearing.
    fn bearing() -> SelfAligningBallBearing {
        SelfAligningBallBearing {
            balls_per_row: 13,
            contact_angle_rad: 12f64.to_radians(),
            a0_m: 0.04,
            kn: 8.0e9,
            exponent: 1.5,
            clearance_m: 0.0,
            phase_rad: 0.0,
        }
    }

    fn fd_jacobian(b: &SelfAligningBallBearing, q: &Vector3<f64>, h: f64) -> Matrix3<f64> {
        let mut j = Matrix3::zeros();
        for c in 0..3 {
            let mut dq = Vector3::zeros();
            dq[c] = h;
            let col = (b.force(&(q + dq)) - b.force(&(q - dq))) / (2.0 * h);
            j.set_column(c, &col);
        }
        j
    }

    #[test]
    fn stiffness_equals_central_difference_jacobian() {
        let mut b = bearing();
        for (clearance, q) in [
            (0.0, Vector3::new(3.0e-6, -1.0e-6, 4.0e-6)),
            (-2.0e-6, Vector3::new(1.0e-6, 2.0e-6, -0.5e-6)),
            (1.0e-6, Vector3::new(-6.0e-6, 2.5e-6, 5.0e-6)),
        ] {
            b.clearance_m = clearance;
            let k = b.stiffness(&q);
            let fd = fd_jacobian(&b, &q, 1e-10);
            let rel = (k - fd).norm() / k.norm();
            assert!(rel < 1e-6, "clearance {clearance}: relative error {rel:e}");
            assert!((k - k.transpose()).norm() <= 1e-12 * k.norm());
            assert!(k.symmetric_eigenvalues().min() >= 0.0);
        }
    }

    #[test]
    fn combined_kn_of_equal_contacts() {
        // Two equal contacts in series: δ doubles, so Kn falls by 2^n.
        let k = combined_kn(1.0e10, 1.0e10, 1.5);
        assert!((k - 1.0e10 / 2f64.powf(1.5)).abs() < 1e-3);
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let mut b = bearing();
        b.contact_angle_rad = 2.0;
        let e = b.validate().unwrap_err().to_string();
        assert!(e.starts_with("`contact_angle` must lie in"), "{e}");
        let mut b = bearing();
        b.kn = 0.0;
        assert!(b.validate().is_err());
    }
}

//! Newton–Raphson for the self-aligning ball bearing: from a known mean
//! load F (N) to the mean displacement q (m) with `F(q) = F` (Basdogan &
//! Royston §3.1: "usually it is the preload vector that is known, not the
//! resulting mean displacement vector"), then K(q).
//!
//! The start matters because with no clearance `K(0) = 0` (every ball just
//! touches, `dQ/dδ = n Kn δⁿ⁻¹ = 0`): a closed-form guess (one row carrying
//! the axial load, Stribeck's rule for the radial load) is scaled along its
//! ray by bisection until the load's component of F matches |F|. Newton
//! steps `K Δ = F − F(q)` are then capped, damped (Levenberg) where K is
//! singular, and halved until the residual falls (Armijo).

use nalgebra::{Matrix3, Vector3};

use super::bearing::SelfAligningBallBearing;
use super::ComponentError;

/// Settings of the Newton–Raphson solve from a load to a displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Most iterations before [`ComponentError::NotConverged`].
    pub max_iterations: usize,
    /// Converged when `|F(q) − F| ≤ rel_tol |F|`.
    pub rel_tol: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            rel_tol: 1e-11,
        }
    }
}

/// The bearing's state at a known load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingSolution {
    /// Mean inner-ring displacement q, m (bearing axes).
    pub displacement_m: Vector3<f64>,
    /// The force F(q) reached, N.
    pub force_n: Vector3<f64>,
    /// K = ∂F/∂q at q, N/m.
    pub stiffness: Matrix3<f64>,
    /// Newton iterations used.
    pub iterations: usize,
}

impl SelfAligningBallBearing {
    /// A first displacement for a load: the axial part from one row
    /// carrying `F_z` at the loaded angle, the radial part from Stribeck's
    /// rule `F_r = 2 z Q_max cos α0 / 4.37` for the two rows.
    fn initial_guess(&self, load: &Vector3<f64>) -> Vector3<f64> {
        let z = self.balls_per_row as f64;
        let inv_n = 1.0 / self.exponent;
        let s = self.clearance_m.max(0.0);
        let a0 = self.a0_m;
        let (sa, ca) = self.contact_angle_rad.sin_cos();
        let mut qz = 0.0;
        if load.z != 0.0 {
            let mut sin_alpha = sa.max(0.05);
            for _ in 0..20 {
                let delta = (load.z.abs() / (z * self.kn * sin_alpha)).powf(inv_n);
                let reach = a0 + delta + s;
                qz = ((reach * reach - a0 * a0 * ca * ca).max(0.0)).sqrt() - a0 * sa;
                sin_alpha = ((a0 * sa + qz) / reach).clamp(0.05, 1.0);
            }
            qz *= load.z.signum();
        }
        let fr = load.x.hypot(load.y);
        let mut radial = Vector3::zeros();
        if fr > 0.0 {
            let c = ca.max(0.05);
            let q_max = 4.37 * fr / (2.0 * z * c);
            let qr = ((q_max / self.kn).powf(inv_n) + s) / c;
            radial = Vector3::new(load.x, load.y, 0.0) * (qr / fr);
        }
        radial + Vector3::new(0.0, 0.0, qz)
    }

    /// Scales the direction of `guess` so that the load's component of
    /// F(t ĝ) matches |F| (bisection on t; that component grows with t for
    /// a direction near the load's); `guess` itself when that fails.
    fn ray_start(&self, load: &Vector3<f64>, guess: &Vector3<f64>) -> Vector3<f64> {
        let norm = guess.norm();
        if norm == 0.0 {
            return *guess;
        }
        let dir = guess / norm;
        let target = load.norm();
        let unit_load = load / target;
        let g = |t: f64| self.force(&(dir * t)).dot(&unit_load) - target;
        let (mut lo, mut hi) = (0.0, norm);
        while g(hi) < 0.0 {
            lo = hi;
            hi *= 2.0;
            if hi > self.a0_m {
                return *guess;
            }
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if g(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        dir * hi
    }

    /// Newton–Raphson from a known load `F` (N, bearing axes) to the mean
    /// displacement q with `F(q) = F`: a start from a closed-form guess
    /// scaled along its ray to carry the load (or q = 0 when that is
    /// closer), steps `K Δ = F − F(q)` capped at `min(|q|, 0.1 A0)` and
    /// halved until `|F − F(q)|` falls (Armijo), Levenberg damping where K
    /// is singular, and a walk along F while no ball touches. Fails with
    /// [`ComponentError::LoadNotCarried`] once |q| exceeds A0, and with
    /// [`ComponentError::NotConverged`] when the residual stops falling above
    /// the rounding floor or the iterations run out.
    pub fn solve_displacement(
        &self,
        load: &Vector3<f64>,
        options: &NewtonOptions,
    ) -> Result<BearingSolution, ComponentError> {
        self.validate()?;
        let (fx, fy, fz) = (load.x, load.y, load.z);
        if !(fx.is_finite() && fy.is_finite() && fz.is_finite()) {
            return Err(ComponentError::InvalidParameter {
                field: "preload".into(),
                requirement: "must be finite (its length is shown)",
                value: load.norm(),
            });
        }
        let target = load.norm();
        if target == 0.0 {
            let (f, k) = self.force_and_stiffness(&Vector3::zeros());
            return Ok(BearingSolution {
                displacement_m: Vector3::zeros(),
                force_n: f,
                stiffness: k,
                iterations: 0,
            });
        }
        let tol = options.rel_tol * target;
        let residual = |q: &Vector3<f64>| (load - self.force(q)).norm();
        let guess = self.ray_start(load, &self.initial_guess(load));
        let mut q = if residual(&guess) < residual(&Vector3::zeros()) {
            guess
        } else {
            Vector3::zeros()
        };
        let max_step = 0.1 * self.a0_m;
        let mut walk = max_step * 1e-3;
        let mut mu_rel = 1e-15;
        let mut rejected = 0;
        for iteration in 0..options.max_iterations {
            let (f, k) = self.force_and_stiffness(&q);
            let r = load - f;
            let rn = r.norm();
            if rn <= tol {
                return Ok(BearingSolution {
                    displacement_m: q,
                    force_n: f,
                    stiffness: k,
                    iterations: iteration,
                });
            }
            if q.norm() > self.a0_m {
                return Err(ComponentError::LoadNotCarried {
                    fx,
                    fy,
                    fz,
                    reason: "the displacement needed exceeds a0: no set of balls can push that way",
                });
            }
            let trace = k.trace();
            if trace <= 0.0 {
                // No ball touches: move along the load until one does.
                q += r / rn * walk;
                walk = (walk * 2.0).min(max_step);
                continue;
            }
            // Levenberg–Marquardt on |F − F(q)|²: (K² + μ I) Δ = K r, which
            // is Newton's K Δ = r at μ = 0 and a short step down the
            // gradient K r for large μ.
            let scale = (trace / 3.0).powi(2);
            let mut mu = mu_rel * scale;
            let k2 = k * k;
            let kr = k * r;
            let mut dq = None;
            for _ in 0..40 {
                if let Some(ch) = (k2 + Matrix3::identity() * mu).cholesky() {
                    dq = Some(ch.solve(&kr));
                    break;
                }
                mu = mu.max(1e-16 * scale) * 10.0;
            }
            let Some(mut dq) = dq else { break };
            let len = dq.norm();
            if len > max_step {
                dq *= max_step / len;
            }
            let trial = q + dq;
            if residual(&trial) < rn {
                q = trial;
                mu_rel = (mu / scale / 3.0).max(1e-15);
                rejected = 0;
                continue;
            }
            mu_rel = (mu / scale).max(1e-12) * 4.0;
            rejected += 1;
            if rejected > 40 {
                if rn <= 1e3 * f64::EPSILON * target.max(f.norm()) * self.balls_per_row as f64 {
                    // At the floor set by rounding: as converged as it gets.
                    return Ok(BearingSolution {
                        displacement_m: q,
                        force_n: f,
                        stiffness: k,
                        iterations: iteration,
                    });
                }
                return Err(ComponentError::NotConverged {
                    fx,
                    fy,
                    fz,
                    iterations: iteration + 1,
                    residual_n: rn,
                });
            }
        }
        Err(ComponentError::NotConverged {
            fx,
            fy,
            fz,
            iterations: options.max_iterations,
            residual_n: residual(&q),
        })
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

    #[test]
    fn newton_reproduces_the_load() {
        let mut b = bearing();
        for clearance in [0.0, 3.0e-6, -2.0e-6] {
            b.clearance_m = clearance;
            for load in [
                Vector3::new(0.0, 0.0, 500.0),
                Vector3::new(800.0, 0.0, 0.0),
                Vector3::new(300.0, -400.0, 150.0),
                Vector3::new(-20.0, 5.0, -3000.0),
            ] {
                let sol = b
                    .solve_displacement(&load, &NewtonOptions::default())
                    .unwrap();
                let back = b.force(&sol.displacement_m);
                assert!(
                    (back - load).norm() <= 1e-9 * load.norm(),
                    "{load:?}: {back:?}"
                );
                assert!(sol.iterations < 60, "{} iterations", sol.iterations);
            }
        }
    }

    #[test]
    fn newton_is_robust_over_directions_and_magnitudes() {
        let opts = NewtonOptions::default();
        for clearance in [0.0, 5.0e-6, -3.0e-6] {
            let b = SelfAligningBallBearing {
                clearance_m: clearance,
                ..bearing()
            };
            for i in 0..24 {
                // Directions spread over the sphere (a Fibonacci lattice).
                let zc = 1.0 - 2.0 * (i as f64 + 0.5) / 24.0;
                let phi = i as f64 * 2.399_963;
                let dir = Vector3::new(
                    (1.0 - zc * zc).sqrt() * phi.cos(),
                    (1.0 - zc * zc).sqrt() * phi.sin(),
                    zc,
                );
                for mag in [1.0, 1.0e2, 1.0e4] {
                    let load = dir * mag;
                    let sol = b.solve_displacement(&load, &opts).unwrap();
                    assert!((b.force(&sol.displacement_m) - load).norm() <= 1e-9 * mag);
                }
            }
        }
    }

    #[test]
    fn symmetric_load_gives_symmetric_response() {
        // ψ₀ = 0 puts the balls symmetric about the x–z plane.
        let b = bearing();
        let opts = NewtonOptions::default();
        let up = b
            .solve_displacement(&Vector3::new(600.0, 0.0, 400.0), &opts)
            .unwrap();
        let down = b
            .solve_displacement(&Vector3::new(600.0, 0.0, -400.0), &opts)
            .unwrap();
        let scale = up.displacement_m.norm();
        assert!(up.displacement_m.y.abs() < 1e-9 * scale);
        // Mirroring z swaps the rows: q_z changes sign, q_x stays.
        assert!((up.displacement_m.x - down.displacement_m.x).abs() < 1e-9 * scale);
        assert!((up.displacement_m.z + down.displacement_m.z).abs() < 1e-9 * scale);
        let k = up.stiffness;
        let kn = k.norm();
        assert!(k[(0, 1)].abs() < 1e-9 * kn && k[(1, 2)].abs() < 1e-9 * kn);
        assert!((k[(0, 2)] + down.stiffness[(0, 2)]).abs() < 1e-9 * kn);
        // A pure radial load with an interference: no axial motion.
        let mut pre = bearing();
        pre.clearance_m = -1.0e-6;
        let r = pre
            .solve_displacement(&Vector3::new(0.0, 700.0, 0.0), &opts)
            .unwrap();
        assert!(r.displacement_m.z.abs() < 1e-9 * r.displacement_m.norm());
    }

    #[test]
    fn single_row_axial_stiffness_grows_as_load_to_one_third() {
        // Pure axial load on a zero-clearance bearing: row 2 lifts off, one
        // row of z balls carries F = z Kn δ^1.5 sin α, so k_zz ∝ F^(1/3).
        let b = bearing();
        let opts = NewtonOptions::default();
        let f1 = 5.0;
        let f2 = 40.0;
        let s1 = b
            .solve_displacement(&Vector3::new(0.0, 0.0, f1), &opts)
            .unwrap();
        let s2 = b
            .solve_displacement(&Vector3::new(0.0, 0.0, f2), &opts)
            .unwrap();
        assert!(b
            .balls(&s1.displacement_m)
            .iter()
            .all(|x| (x.row == 0) == (x.load_n > 0.0)));
        let ratio = s2.stiffness[(2, 2)] / s1.stiffness[(2, 2)];
        let expected = (f2 / f1).powf(1.0 / 3.0);
        // The loaded contact angle grows with q_z and the balls' transverse
        // term Q (I − e eᵀ)/A adds to k_zz: both O(δ / (A0 sin² α0)), ~1e-3 here.
        assert!(
            (ratio / expected - 1.0).abs() < 3e-3,
            "ratio {ratio}, expected {expected}"
        );
        // Exact single-row closed form at the solved displacement.
        let ball = b.balls(&s1.displacement_m)[0];
        let fz = 13.0 * ball.load_n * ball.contact_angle_rad.sin();
        assert!((fz - f1).abs() < 1e-9 * f1);
    }

    #[test]
    fn unloadable_direction_is_an_error() {
        // One ball per row in the x–z plane at ψ = 0 cannot push along −x.
        let mut b = bearing();
        b.balls_per_row = 1;
        b.contact_angle_rad = 0.0;
        let e = b.solve_displacement(&Vector3::new(-100.0, 0.0, 0.0), &NewtonOptions::default());
        assert!(
            matches!(
                e,
                Err(ComponentError::LoadNotCarried { .. } | ComponentError::NotConverged { .. })
            ),
            "{e:?}"
        );
    }
}

//! Closed forms, invariances and the energy balance of the forced response.

use faer::c64;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde_json::{json, Value};

use super::*;
use crate::model::{self, Model};
use crate::solve::assembly::active_connections;

fn model(v: Value) -> Model {
    model::parse(&v.to_string(), "test.json").unwrap().model
}

fn exc(v: Value, m: &Model) -> Excitation {
    excitation::parse(&v.to_string(), "exc.json", m).unwrap()
}

/// One 10 kg body on a spring at its centre of mass, the same in every
/// direction, so that z is a one-degree-of-freedom oscillator.
fn oscillator(k: f64, zeta: f64, eta: Option<f64>) -> Model {
    let mut c = json!({"name": "spring", "bodies": ["mass", "ground"], "point": [0, 0, 0],
        "stiffness": {"diagonal": [k, k, k, 10.0, 10.0, 10.0]}});
    if let Some(e) = eta {
        c["loss_factor"] = json!(e);
    }
    model(
        json!({"format": "modescope-model/1", "damping": {"modal_ratio": zeta},
        "bodies": [{"name": "mass", "mass": 10.0, "com": [0, 0, 0], "inertia": [1, 1, 1]}],
        "connections": [c]}),
    )
}

/// ∫ (n2 ω² + n0) / (ω⁴ + a2 ω² + a0) dω from `wa` to `wb`, by partial
/// fractions over the four complex poles (no pole on the real axis).
fn quartic_integral(a2: f64, a0: f64, n2: f64, n0: f64, wa: f64, wb: f64) -> f64 {
    let disc = c64::new(a2 * a2 - 4.0 * a0, 0.0).sqrt();
    let s = [
        (c64::new(-a2, 0.0) + disc) * 0.5,
        (c64::new(-a2, 0.0) - disc) * 0.5,
    ];
    let mut total = c64::new(0.0, 0.0);
    for si in s {
        for rho in [si.sqrt(), -si.sqrt()] {
            let dq = rho * rho * rho * 4.0 + rho * (2.0 * a2);
            let num = rho * rho * n2 + n0;
            total += num / dq * ((c64::new(wb, 0.0) - rho).ln() - (c64::new(wa, 0.0) - rho).ln());
        }
    }
    total.re
}

fn flat_floor_z(m: &Model, s0: f64, a: f64, b: f64) -> Excitation {
    exc(
        json!({"format": "modescope-excitation/1",
        "floor": {"quantity": "displacement", "psd": {"z": [[a, s0], [b, s0]]}}}),
        m,
    )
}

fn body_targets(m: &Model) -> (Vec<Target>, Vec<Vector3<f64>>) {
    let t = m
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| Target {
            label: b.name.clone(),
            kind: TargetKind::Body(i),
        })
        .collect();
    (t, m.bodies.iter().map(|b| b.com).collect())
}

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

#[test]
fn base_excited_oscillator_transmissibility_and_rms_viscous() {
    let (k, zeta) = (4.0e5, 0.01);
    let m = oscillator(k, zeta, None);
    let wn = (k / 10.0_f64).sqrt();
    let fn_ = wn / TWO_PI;
    for method in [Method::Modal, Method::Direct] {
        let sys = ResponseSystem::new(&m, &[], method).unwrap();
        for f in [0.1 * fn_, 0.9 * fn_, fn_, 1.07 * fn_, 5.0 * fn_] {
            let w = TWO_PI * f;
            let h = sys.absolute(&sys.evaluate(f), 2)[2];
            let exact = c64::new(wn * wn, 2.0 * zeta * wn * w)
                / c64::new(wn * wn - w * w, 2.0 * zeta * wn * w);
            assert!(
                (h - exact).norm() < 1e-9 * exact.norm(),
                "{method:?} {f}: {h} vs {exact}"
            );
        }
        // White over four decades, and band-limited around the resonance.
        for (a, b) in [(0.01 * fn_, 100.0 * fn_), (0.7 * fn_, 1.3 * fn_)] {
            let s0 = 1e-14;
            let e = flat_floor_z(&m, s0, a, b);
            let (t, c) = body_targets(&m);
            let r = respond(&sys, &e, &t, &c, (a, b));
            let ms = s0 / TWO_PI
                * quartic_integral(
                    -2.0 * wn * wn + 4.0 * zeta * zeta * wn * wn,
                    wn.powi(4),
                    4.0 * zeta * zeta * wn * wn,
                    wn.powi(4),
                    TWO_PI * a,
                    TWO_PI * b,
                );
            assert!(r.converged);
            let rel = r.rms[0][2] / ms.sqrt() - 1.0;
            assert!(
                rel.abs() < 1e-6,
                "{method:?} band {a}–{b}: {} vs {}",
                r.rms[0][2],
                ms.sqrt()
            );
            // The mode carries all of it but the floor's own ride.
            assert!(r.rms[0][0] == 0.0 && r.rms[0][3] == 0.0);
        }
    }
}

#[test]
fn base_excited_oscillator_transmissibility_and_rms_hysteretic() {
    let (k, eta) = (4.0e5, 0.02);
    let m = oscillator(k, 0.05, Some(eta));
    let wn = (k / 10.0_f64).sqrt();
    let fn_ = wn / TWO_PI;
    let sys = ResponseSystem::new(&m, &[], Method::Auto).unwrap();
    assert_eq!(sys.method, Method::Direct);
    for f in [0.1 * fn_, fn_, 1.03 * fn_, 7.0 * fn_] {
        let w = TWO_PI * f;
        let h = sys.absolute(&sys.evaluate(f), 2)[2];
        let exact = c64::new(wn * wn, wn * wn * eta) / c64::new(wn * wn - w * w, wn * wn * eta);
        assert!(
            (h - exact).norm() < 1e-9 * exact.norm(),
            "{f}: {h} vs {exact}"
        );
    }
    for (a, b) in [(0.01 * fn_, 100.0 * fn_), (0.8 * fn_, 1.25 * fn_)] {
        let s0 = 3e-15;
        let e = flat_floor_z(&m, s0, a, b);
        let (t, c) = body_targets(&m);
        let r = respond(&sys, &e, &t, &c, (a, b));
        let n0 = wn.powi(4) * (1.0 + eta * eta);
        let ms =
            s0 / TWO_PI * quartic_integral(-2.0 * wn * wn, n0, 0.0, n0, TWO_PI * a, TWO_PI * b);
        let rel = r.rms[0][2] / ms.sqrt() - 1.0;
        assert!(
            rel.abs() < 1e-6,
            "band {a}–{b}: {} vs {}",
            r.rms[0][2],
            ms.sqrt()
        );
    }
}

#[test]
fn white_force_on_an_oscillator_gives_s0_over_4kc() {
    // σ² = S0 / (4 k c) over 0…∞; the band here leaves out < 1e-7 of it.
    let (k, zeta) = (1.0e6, 0.005);
    let m = oscillator(k, zeta, None);
    let wn = (k / 10.0_f64).sqrt();
    let fn_ = wn / TWO_PI;
    let e = exc(
        json!({"format": "modescope-excitation/1", "forces": [{"body": "mass",
        "point": [0, 0, 0], "direction": [0, 0, 2], "psd": [[1e-6 * fn_, 4.0], [1e3 * fn_, 4.0]]}]}),
        &m,
    );
    let sys = ResponseSystem::new(&m, &e.forces, Method::Modal).unwrap();
    let (t, c) = body_targets(&m);
    let r = respond(&sys, &e, &t, &c, e.band_hz().unwrap());
    let cdamp = 2.0 * zeta * (k * 10.0).sqrt();
    let exact = (4.0 / (4.0 * k * cdamp)).sqrt();
    assert!(
        (r.rms[0][2] / exact - 1.0).abs() < 1e-6,
        "{} vs {exact}",
        r.rms[0][2]
    );
}

/// Two bodies stacked on the z axis: ground – k1 – m1 – k2 – m2, springs on
/// the axis through both centres of mass, so that z is a two-mass chain.
fn chain(k1: f64, k2: f64, eta1: f64, eta2: f64) -> Model {
    let d = |k: f64| json!({"diagonal": [k, k, k, 50.0, 50.0, 50.0]});
    model(json!({"format": "modescope-model/1",
        "bodies": [{"name": "m1", "mass": 20.0, "com": [0, 0, 0], "inertia": [1, 1, 1]},
                   {"name": "m2", "mass": 5.0, "com": [0, 0, 1], "inertia": [0.3, 0.3, 0.3]}],
        "connections": [
            {"name": "k1", "bodies": ["m1", "ground"], "point": [0, 0, 0], "stiffness": d(k1), "loss_factor": eta1},
            {"name": "k2", "bodies": ["m2", "m1"], "point": [0, 0, 0.5], "stiffness": d(k2), "loss_factor": eta2}]}))
}

#[test]
fn two_body_chain_matches_the_direct_two_by_two_complex_solve() {
    let (k1, k2, e1, e2) = (2e6, 5e5, 0.1, 0.004);
    let m = chain(k1, k2, e1, e2);
    let e = exc(
        json!({"format": "modescope-excitation/1", "forces": [{"body": "m2",
        "point": [0, 0, 1], "direction": [0, 0, 1], "psd": [[1, 1], [100, 1]]}]}),
        &m,
    );
    let sys = ResponseSystem::new(&m, &e.forces, Method::Auto).unwrap();
    for f in [2.0, 20.0, 35.0, 36.5, 60.0, 90.0, 200.0] {
        let w2 = (TWO_PI * f).powi(2);
        let (a1, a2) = (c64::new(k1, k1 * e1), c64::new(k2, k2 * e2));
        // [a1 + a2 − m1ω², −a2; −a2, a2 − m2ω²] x = rhs.
        let (p, q, s) = (a1 + a2 - 20.0 * w2, -a2, a2 - 5.0 * w2);
        let det = p * s - q * q;
        let solve = |r1: c64, r2: c64| ((s * r1 - q * r2) / det, (p * r2 - q * r1) / det);
        let point = sys.evaluate(f);
        let floor = sys.absolute(&point, 2);
        let (x1, x2) = solve(a1, c64::new(0.0, 0.0));
        let force = sys.absolute(&point, 3);
        let (y1, y2) = solve(c64::new(0.0, 0.0), c64::new(1.0, 0.0));
        for (got, want) in [
            (floor[2], x1),
            (floor[8], x2),
            (force[2], y1),
            (force[8], y2),
        ] {
            assert!(
                (got - want).norm() < 1e-9 * want.norm(),
                "{f} Hz: {got} vs {want}"
            );
        }
    }
}

fn example(name: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(name);
    model::load(&path).unwrap().model
}

fn hall(m: &Model) -> Excitation {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/floor_quiet_hall.json");
    excitation::load(&path, m).unwrap()
}

#[test]
fn modal_superposition_matches_the_direct_solve_on_the_examples() {
    for name in [
        "dmm.json",
        "mirror_support.json",
        "optical_table.json",
        "two_body.json",
    ] {
        for floor in [model::Floor::AsModeled, model::Floor::Bolted] {
            let m = example(name).with_floor(floor);
            let e = hall(&m);
            let (t, c) = body_targets(&m);
            let band = e.band_hz().unwrap();
            let modal = ResponseSystem::new(&m, &[], Method::Modal).unwrap();
            let direct = ResponseSystem::new(&m, &[], Method::Direct).unwrap();
            let rm = respond(&modal, &e, &t, &c, band);
            let rd = respond(&direct, &e, &t, &c, band);
            for kind in [0..3, 3..6] {
                let scale = rm
                    .rms
                    .iter()
                    .flat_map(|r| r[kind.clone()].to_vec())
                    .fold(0.0, f64::max);
                for (a, b) in rm.rms.iter().zip(&rd.rms) {
                    for i in kind.clone() {
                        assert!(
                            (a[i] - b[i]).abs() <= 1e-6 * scale,
                            "{name}: {a:?} vs {b:?}"
                        );
                    }
                }
            }
            // Shares of the mean square add up to one.
            for (ch, s) in rm.shares.iter().enumerate() {
                let sum: f64 = s.iter().map(|x| x.1).sum();
                let ms = rm.rms[ch / 6][ch % 6];
                assert!(
                    ms == 0.0 || (sum - 1.0).abs() < 1e-6,
                    "{name} channel {ch}: {sum}"
                );
            }
        }
    }
}

#[test]
fn left_out_modes_enter_as_a_static_residual() {
    let m = example("dmm.json").with_floor(model::Floor::Bolted);
    let full = ResponseSystem::new(&m, &[], Method::Modal).unwrap();
    let mut all = full.clone();
    all.keep_lowest_modes(usize::MAX);
    let mut few = full.clone();
    few.keep_lowest_modes(6);
    let mut none = full.clone();
    none.keep_lowest_modes(0);
    // Every mode kept: the residual is zero; below the first mode the
    // residual of the left-out modes is nearly exact.
    for f in [2.0, 5.0, 20.0] {
        let a = full.absolute(&full.evaluate(f), 0);
        let b = all.absolute(&all.evaluate(f), 0);
        let c = few.absolute(&few.evaluate(f), 0);
        let d = none.absolute(&none.evaluate(f), 0);
        let norm = |v: &[c64], w: &[c64]| {
            v.iter()
                .zip(w)
                .map(|(x, y)| (x - y).norm_sqr())
                .sum::<f64>()
                .sqrt()
        };
        let size = a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        assert!(norm(&a, &b) < 1e-9 * size);
        if f < 10.0 {
            assert!(norm(&a, &c) < 1e-3 * size, "{f}: {}", norm(&a, &c) / size);
            assert!(norm(&a, &d) < 1e-2 * size, "{f}: {}", norm(&a, &d) / size);
        }
    }
}

/// Two bodies held by 6×6 springs off their centres of mass, rotated
/// rigidly by `r` (bodies, points, inertia tensors and stiffness matrices).
fn rotated_pair(r: &Rotation3<f64>, loss: bool) -> Model {
    let rm = r.matrix();
    let p = |v: [f64; 3]| {
        let w = rm * Vector3::from(v);
        json!([w.x, w.y, w.z])
    };
    let tensor = |j: Matrix3<f64>| {
        let t = rm * j * rm.transpose();
        json!([
            [t[(0, 0)], t[(0, 1)], t[(0, 2)]],
            [t[(1, 0)], t[(1, 1)], t[(1, 2)]],
            [t[(2, 0)], t[(2, 1)], t[(2, 2)]]
        ])
    };
    let spring = |d: [f64; 6]| {
        let mut r6 = nalgebra::Matrix6::<f64>::zeros();
        r6.fixed_view_mut::<3, 3>(0, 0).copy_from(rm);
        r6.fixed_view_mut::<3, 3>(3, 3).copy_from(rm);
        let k = r6 * nalgebra::Matrix6::from_diagonal(&nalgebra::Vector6::from(d)) * r6.transpose();
        let rows: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..6).map(|j| 0.5 * (k[(i, j)] + k[(j, i)])).collect())
            .collect();
        json!({"matrix": rows})
    };
    let eta = |e: f64| if loss { json!(e) } else { Value::Null };
    let mut v = json!({"format": "modescope-model/1", "damping": {"modal_ratio": 0.015},
        "bodies": [
            {"name": "base", "mass": 40.0, "com": p([0.1, 0.0, 0.2]),
             "inertia": tensor(Matrix3::new(2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 4.0))},
            {"name": "optic", "mass": 6.0, "com": p([0.0, 0.1, 0.5]),
             "inertia": tensor(Matrix3::new(0.2, 0.0, 0.01, 0.0, 0.3, 0.0, 0.01, 0.0, 0.25))}],
        "connections": [
            {"name": "leg_a", "bodies": ["base", "ground"], "point": p([0.4, 0.2, 0.0]),
             "stiffness": spring([1e6, 2e6, 3e6, 1e3, 2e3, 1e3]), "loss_factor": eta(0.2)},
            {"name": "leg_b", "bodies": ["base", "ground"], "point": p([-0.3, -0.2, 0.0]),
             "stiffness": spring([2e6, 1e6, 4e6, 0.0, 0.0, 0.0]), "loss_factor": eta(0.05)},
            {"name": "mount", "bodies": ["optic", "base"], "point": p([0.05, 0.05, 0.4]),
             "stiffness": spring([3e5, 5e5, 8e5, 400.0, 600.0, 300.0])}]});
    for c in v["connections"].as_array_mut().unwrap() {
        if c["loss_factor"].is_null() {
            c.as_object_mut().unwrap().remove("loss_factor");
        }
    }
    model(v)
}

#[test]
fn the_same_isotropic_floor_motion_rotated_with_the_model_gives_the_same_rms() {
    let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let floor = json!({"format": "modescope-excitation/1", "floor": {"quantity": "velocity", "psd": {
        "x": [[1, 1e-12], [40, 1e-13], [100, 1e-14]], "y": [[1, 1e-12], [40, 1e-13], [100, 1e-14]],
        "z": [[1, 1e-12], [40, 1e-13], [100, 1e-14]]}}});
    for loss in [false, true] {
        let a = rotated_pair(&Rotation3::identity(), loss);
        let b = rotated_pair(&r, loss);
        let mut res = Vec::new();
        for m in [&a, &b] {
            let e = exc(floor.clone(), m);
            let sys = ResponseSystem::new(m, &[], Method::Auto).unwrap();
            let (mut t, c) = body_targets(m);
            t.push(Target {
                label: "optic:base".into(),
                kind: TargetKind::Pair(1, 0),
            });
            res.push(respond(&sys, &e, &t, &c, (1.0, 100.0)));
        }
        for (x, y) in res[0].rms.iter().zip(&res[1].rms) {
            let norm = |v: &[f64]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
            for range in [0..3, 3..6] {
                let (nx, ny) = (norm(&x[range.clone()]), norm(&y[range]));
                assert!((nx / ny - 1.0).abs() < 1e-6, "loss {loss}: {nx} vs {ny}");
            }
        }
    }
}

#[test]
fn a_free_model_rides_with_the_floor_and_a_welded_body_moves_with_it() {
    let m = rotated_pair(&Rotation3::identity(), false).with_floor(model::Floor::Free);
    let e = flat_floor_z(&m, 1e-16, 1.0, 50.0);
    let sys = ResponseSystem::new(&m, &[], Method::Auto).unwrap();
    let (t, c) = body_targets(&m);
    let r = respond(&sys, &e, &t, &c, (1.0, 50.0));
    let floor_rms = (1e-16_f64 * 49.0).sqrt();
    for rms in &r.rms {
        assert!((rms[2] / floor_rms - 1.0).abs() < 1e-9, "{rms:?}");
        assert!(rms[0].abs() + rms[3].abs() + rms[4].abs() < 1e-9 * floor_rms);
    }
    // Welded to the ground, the base moves with the floor; the optic on a
    // spring above it is a base-excited oscillator.
    let k = 4e5;
    let welded = model(
        json!({"format": "modescope-model/1", "damping": {"modal_ratio": 0.03},
        "bodies": [{"name": "base", "mass": 50.0, "com": [0, 0, 0], "inertia": [1, 1, 1]},
                   {"name": "optic", "mass": 10.0, "com": [0, 0, 1], "inertia": [1, 1, 1]}],
        "connections": [{"name": "weld", "bodies": ["base", "ground"], "point": [0.3, 0.2, 0], "stiffness": {"rigid": "all"}},
            {"name": "spring", "bodies": ["optic", "base"], "point": [0, 0, 1], "stiffness": {"diagonal": [k, k, k, 10, 10, 10]}}]}),
    );
    let sys = ResponseSystem::new(&welded, &[], Method::Auto).unwrap();
    let wn = (k / 10.0_f64).sqrt();
    for f in [3.0, 30.0, wn / TWO_PI] {
        let w = TWO_PI * f;
        let q = sys.absolute(&sys.evaluate(f), 2);
        let exact = c64::new(wn * wn, 0.06 * wn * w) / c64::new(wn * wn - w * w, 0.06 * wn * w);
        assert!((q[2] - c64::new(1.0, 0.0)).norm() < 1e-9 && q[3].norm() < 1e-9);
        assert!(
            (q[8] - exact).norm() < 1e-9 * exact.norm(),
            "{f}: {} vs {exact}",
            q[8]
        );
    }
}

/// Time-averaged power dissipated in the hysteretic connections,
/// `½ ω Σ η_c dᴴ K_c d`, and delivered by the floor through the ground
/// connections and by the forces.
#[test]
fn input_power_equals_dissipated_power_at_every_frequency() {
    let m = rotated_pair(&Rotation3::from_euler_angles(0.2, 0.1, -0.4), true);
    let e = exc(
        json!({"format": "modescope-excitation/1", "forces": [{"body": "optic",
        "point": [0.1, 0.0, 0.6], "direction": [1, 1, 1], "psd": [[1, 1], [100, 1]]}]}),
        &m,
    );
    let sys = ResponseSystem::new(&m, &e.forces, Method::Auto).unwrap();
    let conns = active_connections(&m).unwrap();
    for f in [1.5, 9.0, 17.0, 30.0, 55.0, 120.0] {
        let w = TWO_PI * f;
        let point = sys.evaluate(f);
        for input in 0..sys.input_count() {
            let q = sys.absolute(&point, input);
            let mut ug = [0.0; 3];
            if input < 3 {
                ug[input] = 1.0;
            }
            let (mut p_in, mut p_diss) = (0.0, 0.0);
            for conn in &conns {
                let c = &m.connections[conn.index];
                let mut d = [c64::new(0.0, 0.0); 6];
                for (body, sign, g) in conn.maps() {
                    for (i, di) in d.iter_mut().enumerate() {
                        for k in 0..6 {
                            *di += q[6 * body + k] * g[(i, k)] * sign;
                        }
                    }
                }
                // The ground side moves with the floor: +u_g as side a, −u_g as side b.
                let ground_sign = if c.body_a.is_none() {
                    1.0
                } else if c.body_b.is_none() {
                    -1.0
                } else {
                    0.0
                };
                for i in 0..3 {
                    d[i] += c64::new(ground_sign * ug[i], 0.0);
                }
                let k = conn.stiffness.k;
                let eta = c.loss_factor.unwrap_or(2.0 * m.damping.modal_ratio);
                let kd: Vec<c64> = (0..6)
                    .map(|i| (0..6).map(|j| d[j] * k[(i, j)]).sum::<c64>() * c64::new(1.0, eta))
                    .collect();
                let dkd: f64 = (0..6)
                    .map(|i| (d[i].conj() * (0..6).map(|j| d[j] * k[(i, j)]).sum::<c64>()).re)
                    .sum();
                p_diss += 0.5 * w * eta * dkd;
                if ground_sign != 0.0 {
                    // The floor pushes the spring's ground end with ground_sign·K*d.
                    for i in 0..3 {
                        let v = c64::new(0.0, w * ug[i]);
                        p_in += 0.5 * (v.conj() * kd[i] * ground_sign).re;
                    }
                }
            }
            if input >= 3 {
                let fo = &e.forces[input - 3];
                let body = fo.body;
                let s = fo.point - m.bodies[body].com;
                let mut xp = c64::new(0.0, 0.0);
                for i in 0..3 {
                    let rot =
                        Vector3::new(q[6 * body + 3].re, q[6 * body + 4].re, q[6 * body + 5].re)
                            .cross(&s)[i];
                    let rot_im =
                        Vector3::new(q[6 * body + 3].im, q[6 * body + 4].im, q[6 * body + 5].im)
                            .cross(&s)[i];
                    xp += (q[6 * body + i] + c64::new(rot, rot_im)) * fo.direction[i];
                }
                p_in += 0.5 * (c64::new(0.0, w) * xp).conj().re;
            }
            assert!(p_diss > 0.0);
            assert!(
                (p_in / p_diss - 1.0).abs() < 1e-9,
                "{f} Hz input {input}: {p_in} vs {p_diss}"
            );
        }
    }
}

//! Tests of the model-file form `{"component": {"type": …}}`: parsing,
//! unknown fields, round trips, and each variant's matrix against the
//! plain API or a closed form.

use nalgebra::{DMatrix, Vector3};
use serde_json::json;

use super::*;

fn parse(v: serde_json::Value) -> ComponentSpec {
    serde_json::from_value(v).unwrap()
}

fn is_symmetric_psd(k: &DMatrix<f64>) -> bool {
    let sym = (k - k.transpose()).norm() <= 1e-12 * k.norm();
    let min = k.clone().symmetric_eigenvalues().min();
    sym && min >= -1e-9 * k.norm()
}

#[test]
fn point_contact_json_is_axial_hertz() {
    let c =
        parse(json!({"type": "point_contact", "radius": 0.005, "modulus": 1.15e11, "load": 800.0}));
    assert_eq!(c.type_name(), "point_contact");
    let k = c.stiffness().unwrap();
    let expected = (6.0 * 800.0 * 0.005 * 1.15e11f64.powi(2)).cbrt();
    assert!((k[(2, 2)] / expected - 1.0).abs() < 1e-12);
    assert_eq!(k[(0, 0)], 0.0);
    assert!(is_symmetric_psd(&k));
}

#[test]
fn unknown_field_is_rejected() {
    let r: Result<ComponentSpec, _> = serde_json::from_value(
        json!({"type": "lifting_screw", "modulus": 2e11, "area": 1e-4, "length": 0.3, "lenght": 1}),
    );
    assert!(r.unwrap_err().to_string().contains("lenght"));
    let r: Result<ComponentSpec, _> = serde_json::from_value(json!({"type": "spring", "k": 1}));
    assert!(r.is_err());
}

#[test]
fn round_trip_keeps_every_variant() {
    let all = [
        json!({"type": "ball_bearing", "balls_per_row": 13, "contact_angle": 0.2, "a0": 0.04,
               "kn": 8e9, "clearance": -1e-6, "axis": [1.0, 0.0, 0.0], "preload": [0.0, 100.0, 300.0]}),
        json!({"type": "point_contact", "radius": 0.005, "modulus": 1.15e11, "load": 800.0,
               "direction": [0.0, 1.0, 0.0]}),
        json!({"type": "roller_line_contact", "radius": 0.0025, "modulus": 1.15e11, "length": 0.008,
               "load": 500.0, "rollers": 6}),
        json!({"type": "roller_line_contact", "model": "palmgren", "length": 0.008, "load": 500.0}),
        json!({"type": "lifting_screw", "modulus": 2e11, "area": 1e-4, "length": 0.3}),
        json!({"type": "lifting_stage", "contact_radius": 0.01, "contact_modulus": 1.15e11,
               "load": 1200.0, "screw_modulus": 2e11, "screw_area": 2e-4, "screw_length": 0.2}),
        json!({"type": "flexibility", "matrix": [[1e-7, 0.0, 0.0], [0.0, 2e-7, 0.0], [0.0, 0.0, 5e-8]]}),
        json!({"type": "force_displacement_fit", "direction": [1.0, 0.0, 0.0], "intercept": false,
               "tests": [{"displacement": [0.0, 1e-6, 2e-6], "force": [0.0, 20.0, 40.0]}]}),
    ];
    for v in all {
        let c = parse(v.clone());
        assert_eq!(serde_json::to_value(&c).unwrap(), v);
        let k = c.stiffness().unwrap();
        assert!(k.nrows() == 3 || k.nrows() == 6);
        assert!(is_symmetric_psd(&k), "{}: {k}", c.type_name());
    }
}

#[test]
fn ball_bearing_json_matches_plain_api_and_rotates() {
    let v = json!({"type": "ball_bearing", "balls_per_row": 13, "contact_angle": 0.2, "a0": 0.04,
                   "kn": 8e9, "preload": [50.0, 0.0, 400.0]});
    let k_z = parse(v.clone()).stiffness().unwrap();
    let b = SelfAligningBallBearing::new(13, 0.2, 0.04, 8e9);
    let sol = b
        .solve_displacement(&Vector3::new(50.0, 0.0, 400.0), &NewtonOptions::default())
        .unwrap();
    let r = frame_from_axis(&Vector3::z());
    let expected = r.transpose() * sol.stiffness * r;
    for i in 0..3 {
        for j in 0..3 {
            assert!((k_z[(i, j)] - expected[(i, j)]).abs() < 1e-9 * expected.norm());
        }
    }
    // The same bearing along global x with the load turned with it: the
    // axial stiffness moves from zz to xx.
    let mut turned = v;
    turned["axis"] = json!([1.0, 0.0, 0.0]);
    turned["preload"] = json!([400.0, 0.0, 0.0]);
    let k_x = parse(turned).stiffness().unwrap();
    let k_ax = parse(v_axial_only()).stiffness().unwrap();
    assert!((k_x[(0, 0)] / k_ax[(2, 2)] - 1.0).abs() < 1e-9);
    assert!((k_x.trace() / k_ax.trace() - 1.0).abs() < 1e-9);
}

fn v_axial_only() -> serde_json::Value {
    json!({"type": "ball_bearing", "balls_per_row": 13, "contact_angle": 0.2, "a0": 0.04,
           "kn": 8e9, "preload": [0.0, 0.0, 400.0]})
}

#[test]
fn unloaded_bearing_with_clearance_is_an_error() {
    let c = parse(
        json!({"type": "ball_bearing", "balls_per_row": 9, "contact_angle": 0.2,
                         "a0": 0.04, "kn": 8e9, "preload": [0.0, 0.0, 0.0]}),
    );
    let e = c.stiffness().unwrap_err().to_string();
    assert!(e.starts_with("`preload` must load the balls"), "{e}");
}

#[test]
fn stage_is_contact_and_screw_in_series() {
    let c = parse(
        json!({"type": "lifting_stage", "contact_radius": 0.01, "contact_modulus": 1.15e11,
                         "load": 1200.0, "screw_modulus": 2e11, "screw_area": 2e-4,
                         "screw_length": 0.2, "direction": [0.0, 0.0, -2.0]}),
    );
    let kc = PointContact {
        radius_m: 0.01,
        modulus_pa: 1.15e11,
    }
    .stiffness(1200.0)
    .unwrap();
    let ks = LiftingScrew {
        modulus_pa: 2e11,
        area_m2: 2e-4,
        length_m: 0.2,
    }
    .stiffness()
    .unwrap();
    let k = c.stiffness().unwrap();
    assert!((k[(2, 2)] - kc * ks / (kc + ks)).abs() < 1e-6 * k[(2, 2)]);
    let bad = parse(
        json!({"type": "lifting_stage", "contact_radius": 0.01, "contact_modulus": 1.15e11,
                           "load": 1200.0, "screw_modulus": 2e11, "screw_area": 0.0,
                           "screw_length": 0.2}),
    );
    let e = bad.stiffness().unwrap_err().to_string();
    assert_eq!(e, "`screw_area` must be positive and finite, got 0");
}

#[test]
fn fem_load_cases_json_inverts_to_the_stiffness() {
    let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        2.0e7, 3.0e7, 8.0e7, 4.0e5, 5.0e5, 3.0e5,
    ]));
    let names = ["fx", "fy", "fz", "mx", "my", "mz"];
    let cases: Vec<serde_json::Value> = (0..6)
        .map(|j| {
            let mut d = vec![0.0; 6];
            d[j] = 100.0 / k[(j, j)];
            json!({"dof": names[j], "load": 100.0, "displacement": d})
        })
        .collect();
    let c = parse(json!({"type": "fem_load_cases", "cases": cases}));
    let out = c.stiffness().unwrap();
    assert!((&out - &k).norm() < 1e-8 * k.norm());
    // Rotated by a quarter turn about z: kxx and kyy swap.
    let c = parse(json!({"type": "fem_load_cases", "cases": cases,
                         "axes": [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]}));
    let out = c.stiffness().unwrap();
    assert!((out[(0, 0)] - 3.0e7).abs() < 1e-3 && (out[(1, 1)] - 2.0e7).abs() < 1e-3);
    assert!((out[(3, 3)] - 5.0e5).abs() < 1e-5 && (out[(4, 4)] - 4.0e5).abs() < 1e-5);
}

#[test]
fn flexibility_json_errors_name_the_field() {
    let c = parse(json!({"type": "flexibility", "matrix": [[1.0, 0.5], [0.5, 1.0]]}));
    let e = c.stiffness().unwrap_err().to_string();
    assert_eq!(e, "`matrix` must be 3×3 or 6×6, got 2×2");
    let c = parse(
        json!({"type": "flexibility", "matrix": [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}),
    );
    assert!(c
        .stiffness()
        .unwrap_err()
        .to_string()
        .starts_with("`matrix` is not symmetric"));
}

#[test]
fn fit_json_gives_mean_slope_along_direction() {
    let c = parse(
        json!({"type": "force_displacement_fit", "direction": [0.0, 3.0, 4.0], "tests": [
        {"displacement": [0.0, 1e-6, 2e-6, 3e-6], "force": [5.0, 25.0, 45.0, 65.0]},
        {"displacement": [0.0, 1e-6, 2e-6, 3e-6], "force": [5.0, 27.0, 49.0, 71.0]}]}),
    );
    let k = c.stiffness().unwrap();
    let mean = 2.1e7;
    assert!((k[(1, 1)] - mean * 0.36).abs() < 1e-3 * mean);
    assert!((k[(1, 2)] - mean * 0.48).abs() < 1e-3 * mean);
    let neg = parse(
        json!({"type": "force_displacement_fit", "direction": [1.0, 0.0, 0.0], "tests": [
        {"displacement": [0.0, 1e-6], "force": [0.0, -1.0]}]}),
    );
    assert!(neg.stiffness().is_err());
}

#[test]
fn roark_needs_radius_and_modulus() {
    let c = parse(json!({"type": "roller_line_contact", "length": 0.008, "load": 500.0}));
    assert_eq!(
        c.stiffness().unwrap_err().to_string(),
        "missing `radius`: model `roark` needs it"
    );
}

#[test]
fn every_example_in_the_docs_gives_a_symmetric_psd_matrix() {
    let doc = include_str!("../../docs/components.md");
    let mut count = 0;
    for block in doc.split("```json").skip(1) {
        let text = block.split("```").next().unwrap_or_default();
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        let c: ComponentSpec = serde_json::from_value(v["component"].clone()).unwrap();
        let k = c
            .stiffness()
            .unwrap_or_else(|e| panic!("{}: {e}", c.type_name()));
        assert!(is_symmetric_psd(&k), "{}", c.type_name());
        count += 1;
    }
    assert_eq!(count, 9);
}

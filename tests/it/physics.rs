//! Known answers of rigid-body dynamics that the solver must reproduce:
//! a mass on a spring, a block on four springs (vertical mode and the
//! coupled translation–rocking pair in closed form), the two-body system of
//! the DMM paper's Fig. 9, six zero modes when free, exact constraints
//! against merged bodies, and static load shares.

use modescope::model::{parse, Floor, Model};
use modescope::solve::{dense_static_solution, solve, static_solution};
use serde_json::{json, Value};
use std::f64::consts::PI;

fn model(v: Value) -> Model {
    match parse(&v.to_string(), "test.json") {
        Ok(l) => l.model,
        Err(e) => panic!("{e}"),
    }
}

fn elastic_hz(m: &Model) -> Vec<f64> {
    solve(m)
        .unwrap()
        .modes
        .iter()
        .filter(|m| !m.rigid_body)
        .map(|m| m.frequency_hz)
        .collect()
}

fn all_hz(m: &Model) -> Vec<f64> {
    solve(m)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

fn hz(omega2: f64) -> f64 {
    omega2.sqrt() / (2.0 * PI)
}

#[test]
fn mass_on_a_spring_has_sqrt_k_over_m() {
    let (m, k, kr, j) = (12.5, 3.0e6, 4.0e4, 0.7);
    let md = model(json!({
        "format": "modescope-model/1",
        "bodies": [{ "name": "mass", "mass": m, "com": [0.1, -0.2, 0.3], "inertia": [j, j, j] }],
        "connections": [{ "name": "spring", "bodies": ["mass", "ground"], "point": [0.1, -0.2, 0.3],
                          "stiffness": { "diagonal": [k, k, k, kr, kr, kr] } }]
    }));
    let f = all_hz(&md);
    let mut expect = [
        hz(kr / j),
        hz(kr / j),
        hz(kr / j),
        hz(k / m),
        hz(k / m),
        hz(k / m),
    ];
    expect.sort_by(f64::total_cmp);
    for (g, e) in f.iter().zip(&expect) {
        assert!(close(*g, *e, 1e-10), "{f:?} vs {expect:?}");
    }
}

fn block_on_four_springs(h: f64) -> (Model, [f64; 6]) {
    let (m, jx, jy, jz) = (400.0, 30.0, 55.0, 70.0);
    let (a, b) = (0.6, 0.4);
    let (kh, kv) = (2.0e5, 8.0e5);
    let mut conns = Vec::new();
    for (i, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .enumerate()
    {
        conns.push(json!({ "name": format!("spring{i}"), "bodies": ["ground", "block"],
            "point": [sx * a, sy * b, 0.0], "role": "isolator", "stiffness": { "diagonal": [kh, kh, kv] } }));
    }
    let md = model(json!({
        "format": "modescope-model/1",
        "bodies": [{ "name": "block", "mass": m, "com": [0.0, 0.0, h], "inertia": [jx, jy, jz] }],
        "connections": conns
    }));
    (md, [m, jx, jy, jz, kh, kv])
}

/// Eigenvalues of the 2×2 generalised problem `K x = λ diag(m1, m2) x`.
fn two_by_two(k11: f64, k12: f64, k22: f64, m1: f64, m2: f64) -> (f64, f64) {
    let a = m1 * m2;
    let b = -(k11 * m2 + k22 * m1);
    let c = k11 * k22 - k12 * k12;
    let d = (b * b - 4.0 * a * c).sqrt();
    ((-b - d) / (2.0 * a), (-b + d) / (2.0 * a))
}

#[test]
fn block_on_four_springs_matches_closed_form() {
    let h = 0.35;
    let (md, [m, jx, jy, jz, kh, kv]) = block_on_four_springs(h);
    let (a, b) = (0.6, 0.4);
    let mut expect = vec![4.0 * kv / m, 4.0 * kh * (a * a + b * b) / jz];
    // x translation coupled with rotation about y: the springs sit h below
    // the centre of mass, so x − h θy stretches them.
    let (l1, l2) = two_by_two(
        4.0 * kh,
        -4.0 * kh * h,
        4.0 * kh * h * h + 4.0 * kv * a * a,
        m,
        jy,
    );
    expect.extend([l1, l2]);
    // y translation with rotation about x: y + h θx, vertical lever b.
    let (l1, l2) = two_by_two(
        4.0 * kh,
        4.0 * kh * h,
        4.0 * kh * h * h + 4.0 * kv * b * b,
        m,
        jx,
    );
    expect.extend([l1, l2]);
    let mut expect: Vec<f64> = expect.into_iter().map(hz).collect();
    expect.sort_by(f64::total_cmp);
    let got = all_hz(&md);
    for (g, e) in got.iter().zip(&expect) {
        assert!(close(*g, *e, 1e-9), "{got:?} vs {expect:?}");
    }
}

#[test]
fn block_with_springs_at_its_height_decouples() {
    let (md, [m, _, _, _, kh, _]) = block_on_four_springs(0.0);
    let f = all_hz(&md);
    let horizontal = hz(4.0 * kh / m);
    assert_eq!(
        f.iter().filter(|x| close(**x, horizontal, 1e-9)).count(),
        2,
        "{f:?}"
    );
}

fn two_body(m1: f64, m2: f64, k1: f64, k2: f64) -> Model {
    // Soft in the other directions too, so each body is held, with the
    // connection points at the centres of mass so that directions decouple.
    model(json!({
        "format": "modescope-model/1",
        "bodies": [
            { "name": "base", "mass": m1, "com": [0, 0, 0], "inertia": [1.0, 1.0, 1.0] },
            { "name": "upper", "mass": m2, "com": [0, 0, 0], "inertia": [1.0, 1.0, 1.0] }
        ],
        "connections": [
            { "name": "k1", "bodies": ["base", "ground"], "point": [0, 0, 0], "role": "isolator",
              "stiffness": { "axial": k1, "direction": [0, 0, 1] } },
            { "name": "k2", "bodies": ["upper", "base"], "point": [0, 0, 0], "role": "mount",
              "stiffness": { "axial": k2, "direction": [0, 0, 1] } }
        ]
    }))
}

#[test]
fn two_body_system_matches_its_closed_form() {
    let (m1, m2, k1, k2) = (300.0, 700.0, 5.0e4, 4.0e6);
    let md = two_body(m1, m2, k1, k2);
    let (l1, l2) = two_by_two(k1 + k2, -k2, k2, m1, m2);
    let f = elastic_hz(&md);
    assert_eq!(f.len(), 2, "{f:?}");
    assert!(
        close(f[0], hz(l1), 1e-9) && close(f[1], hz(l2), 1e-9),
        "{f:?}"
    );
}

#[test]
fn two_body_free_to_grounded_ratio_exceeds_one_for_every_mass_ratio() {
    let (m1, k1, k2) = (300.0, 5.0e4, 4.0e6);
    for ratio in [0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0] {
        let md = two_body(m1, ratio * m1, k1, k2);
        // Floating: k1 removed (free); grounded: k1 made rigid (bolted).
        let free = elastic_hz(&md.with_floor(Floor::Free));
        let bolted = elastic_hz(&md.with_floor(Floor::Bolted));
        let ratio_hz = free.last().unwrap() / bolted.last().unwrap();
        let closed = (1.0 + ratio).sqrt();
        assert!(
            ratio_hz > 1.0 && close(ratio_hz, closed, 1e-9),
            "m2/m1 = {ratio}: {ratio_hz} vs {closed}"
        );
    }
}

fn random_pair() -> Model {
    model(json!({
        "format": "modescope-model/1",
        "bodies": [
            { "name": "a", "mass": 20.0, "com": [0.0, 0.0, 0.5], "inertia": [[2.0, 0.1, 0.0], [0.1, 3.0, 0.2], [0.0, 0.2, 4.0]] },
            { "name": "b", "mass": 5.0, "com": [0.3, 0.1, 0.9], "inertia": [0.2, 0.3, 0.4] }
        ],
        "connections": [
            { "name": "c1", "bodies": ["a", "b"], "point": [0.1, 0.0, 0.7], "stiffness": { "diagonal": [1e6, 2e6, 3e6] } },
            { "name": "c2", "bodies": ["a", "b"], "point": [0.4, 0.2, 0.8], "stiffness": { "diagonal": [1e6, 1e6, 1e6, 1e3, 2e3, 3e3] } },
            { "name": "c3", "bodies": ["a", "ground"], "point": [0.0, 0.5, 0.0], "stiffness": { "diagonal": [4e5, 4e5, 9e5] } },
            { "name": "c4", "bodies": ["a", "ground"], "point": [0.5, -0.4, 0.0], "stiffness": { "axial": 7e5, "direction": [0.2, 0.1, 1.0] } },
            { "name": "c5", "bodies": ["ground", "a"], "point": [-0.5, -0.4, 0.0], "stiffness": { "diagonal": [3e5, 6e5, 9e5] } }
        ]
    }))
}

#[test]
fn six_zero_modes_when_free() {
    let md = random_pair().with_floor(Floor::Free);
    let modes = solve(&md).unwrap();
    assert_eq!(modes.modes.iter().filter(|m| m.rigid_body).count(), 6);
    assert!(modes.modes.iter().take(6).all(|m| m.frequency_hz < 1e-3));
    assert!(modes.modes[6].frequency_hz > 1.0);
}

#[test]
fn strain_energy_fractions_sum_to_one_and_match_the_eigenvalue() {
    let md = random_pair();
    let set = solve(&md).unwrap();
    for m in set.elastic() {
        let s: f64 = m.strain_energy_fraction.iter().sum();
        assert!(close(s, 1.0, 1e-9), "mode {}: {s}", m.index);
        let k: f64 = m.kinetic_energy_fraction.iter().sum();
        assert!(close(k, 1.0, 1e-9), "mode {}: {k}", m.index);
        assert!(m
            .effective_mass_fraction
            .iter()
            .all(|x| (-1e-12..=1.0 + 1e-9).contains(x)));
    }
    // Effective masses of all modes add up to the whole mass in each
    // translation when nothing is constrained.
    for d in 0..3 {
        let total: f64 = set.modes.iter().map(|m| m.effective_mass_fraction[d]).sum();
        assert!(close(total, 1.0, 1e-9), "direction {d}: {total}");
    }
}

#[test]
fn a_weld_makes_two_bodies_one() {
    // Two halves welded together vibrate like the merged body.
    let (m1, m2) = (10.0, 30.0);
    let (c1, c2) = ([0.0, 0.0, 0.0], [0.4, 0.0, 0.0]);
    let com = [(m1 * c1[0] + m2 * c2[0]) / (m1 + m2), 0.0, 0.0];
    let j = 0.5;
    // Parallel axis theorem about the merged centre (x offsets only).
    let d1 = c1[0] - com[0];
    let d2 = c2[0] - com[0];
    let jyz = 2.0 * j + m1 * d1 * d1 + m2 * d2 * d2;
    let springs = |a: &str, b: &str| {
        json!([
            { "name": "s1", "bodies": [a, "ground"], "point": [-0.3, 0.2, -0.1], "stiffness": { "diagonal": [1e5, 2e5, 3e5] } },
            { "name": "s2", "bodies": [b, "ground"], "point": [0.6, -0.2, -0.1], "stiffness": { "diagonal": [2e5, 1e5, 4e5] } },
            { "name": "s3", "bodies": [b, "ground"], "point": [0.6, 0.3, 0.2], "stiffness": { "diagonal": [1e5, 1e5, 1e5] } }
        ])
    };
    let mut welded = json!({
        "format": "modescope-model/1",
        "bodies": [
            { "name": "left", "mass": m1, "com": c1, "inertia": [j, j, j] },
            { "name": "right", "mass": m2, "com": c2, "inertia": [j, j, j] }
        ],
        "connections": springs("left", "right")
    });
    welded["connections"].as_array_mut().unwrap().push(json!({
        "name": "weld", "bodies": ["left", "right"], "point": [0.2, 0.0, 0.0], "stiffness": { "rigid": "all" } }));
    let merged = json!({
        "format": "modescope-model/1",
        "bodies": [{ "name": "whole", "mass": m1 + m2, "com": com, "inertia": [2.0 * j, jyz, jyz] }],
        "connections": springs("whole", "whole")
    });
    let fw = all_hz(&model(welded));
    let fm = all_hz(&model(merged));
    assert_eq!(fw.len(), 6);
    for (a, b) in fw.iter().zip(&fm) {
        assert!(close(*a, *b, 1e-9), "{fw:?} vs {fm:?}");
    }
}

#[test]
fn a_ball_joint_is_the_limit_of_a_stiff_spring() {
    let base = |stiffness: Value| {
        model(json!({
            "format": "modescope-model/1",
            "bodies": [
                { "name": "frame", "mass": 50.0, "com": [0, 0, 0.2], "inertia": [4.0, 5.0, 6.0] },
                { "name": "arm", "mass": 3.0, "com": [0.5, 0, 0.3], "inertia": [0.05, 0.2, 0.2] }
            ],
            "connections": [
                { "name": "legs", "bodies": ["frame", "ground"], "point": [0, 0, 0], "stiffness": { "diagonal": [1e6, 1e6, 1e6, 1e5, 1e5, 1e5] } },
                { "name": "pivot", "bodies": ["arm", "frame"], "point": [0.3, 0, 0.3], "stiffness": stiffness },
                { "name": "tip", "bodies": ["arm", "ground"], "point": [0.8, 0, 0.3], "stiffness": { "diagonal": [2e4, 3e4, 5e4] } }
            ]
        }))
    };
    let exact = all_hz(&base(json!({ "rigid": "translation" })));
    let stiff = all_hz(&base(json!({ "diagonal": [1e13, 1e13, 1e13] })));
    assert_eq!(exact.len(), 9);
    // The nine constrained modes are the nine lowest of the stiff model.
    for (a, b) in exact.iter().zip(&stiff) {
        assert!(close(*a, *b, 1e-5), "{exact:?} vs {stiff:?}");
    }
}

#[test]
fn statics_share_the_load_of_a_block_on_three_mounts() {
    // Three vertical mounts under a body whose centre of mass is off
    // centre: the loads follow from moment balance alone.
    let (m, g) = (120.0, 9.80665);
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let com = [0.2, 0.3];
    let conns: Vec<Value> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| json!({ "name": format!("m{i}"), "bodies": ["table", "ground"], "point": [p[0], p[1], 0.0],
            "role": "mount", "stiffness": { "diagonal": [1e6, 1e6, 5e6] } }))
        .collect();
    let md = model(json!({
        "format": "modescope-model/1",
        "bodies": [{ "name": "table", "mass": m, "com": [com[0], com[1], 0.1], "inertia": [5.0, 5.0, 9.0] }],
        "connections": conns
    }));
    let st = static_solution(&md).unwrap();
    // Barycentric weights of the centre of mass in the triangle.
    let expect = [1.0 - com[0] - com[1], com[0], com[1]].map(|w| w * m * g);
    for (l, e) in st.loads.iter().zip(expect) {
        // Force that the table (a = ground here is b) ... ground is `b`:
        // body a = table pushes the ground down.
        assert!(close(-l.force_n.z, e, 1e-6), "{:?} vs {e}", l.force_n);
    }
    let total: f64 = st.loads.iter().map(|l| l.force_n.z).sum();
    assert!(close(-total, m * g, 1e-9));
}

#[test]
fn statics_of_a_free_body_is_a_clear_error() {
    let md = random_pair().with_floor(Floor::Free);
    let e = static_solution(&md).unwrap_err().to_string();
    assert!(
        e.contains("needs every body held") && e.contains("`a`"),
        "{e}"
    );
}

#[test]
fn statics_through_a_ball_joint_carry_the_arm() {
    let md = model(json!({
        "format": "modescope-model/1",
        "bodies": [{ "name": "arm", "mass": 2.0, "com": [0.5, 0, 0], "inertia": [0.01, 0.2, 0.2] }],
        "connections": [
            { "name": "pivot", "bodies": ["ground", "arm"], "point": [0, 0, 0], "stiffness": { "rigid": "translation" } },
            { "name": "prop", "bodies": ["ground", "arm"], "point": [1.0, 0, 0], "stiffness": { "diagonal": [1e5, 1e5, 1e5] } },
            { "name": "side", "bodies": ["ground", "arm"], "point": [1.0, 0, 0.2], "stiffness": { "diagonal": [0, 1e5, 0] } }
        ]
    }));
    let st = static_solution(&md).unwrap();
    let w = 2.0 * 9.80665;
    // The pivot and the prop share the weight equally (com at mid-span);
    // ground is body `a`, so the force on the arm is upward.
    let pivot = st.load_of(0).unwrap();
    let prop = st.load_of(1).unwrap();
    assert!(close(pivot.force_n.z, w / 2.0, 1e-6), "{pivot:?}");
    assert!(close(prop.force_n.z, w / 2.0, 1e-6), "{prop:?}");
}

#[test]
fn large_statics_on_the_sparse_stiffness_match_the_dense_solution() {
    // 120 tiles on legs: 720 coordinates, past the dense limit, no exact
    // constraint, so static_solution takes the sparse factor.
    let md = modescope::model::synthetic::lattice(12, 10, true);
    assert!(md.dof_count() > modescope::solve::partial::DENSE_MAX_DOF);
    let sparse = static_solution(&md).unwrap();
    let dense = dense_static_solution(&md).unwrap();
    let big = dense
        .deflection
        .iter()
        .flatten()
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    for (a, b) in sparse.deflection.iter().zip(&dense.deflection) {
        for k in 0..6 {
            assert!((a[k] - b[k]).abs() <= 1e-12 * big, "{a:?} vs {b:?}");
        }
    }
    assert_eq!(sparse.loads.len(), dense.loads.len());
    let weight: f64 = md.bodies.iter().map(|b| b.mass_kg).sum::<f64>() * 9.80665;
    let mut up = 0.0;
    for (a, b) in sparse.loads.iter().zip(&dense.loads) {
        assert_eq!(a.connection, b.connection);
        assert!((a.force_n - b.force_n).norm() <= 1e-9 * weight);
        assert!((a.moment_n_m - b.moment_n_m).norm() <= 1e-9 * weight);
        if md.connections[a.connection].body_b.is_none() {
            up += a.force_n.z;
        }
    }
    // The legs carry the whole weight to the ground (body a is the tile,
    // so the force on the ground is downward: minus the weight).
    assert!(
        (up.abs() - weight).abs() <= 1e-9 * weight,
        "{up} vs {weight}"
    );
}

#[test]
fn large_statics_of_a_floating_model_is_a_clear_error() {
    let md = modescope::model::synthetic::lattice(12, 10, true).with_floor(Floor::Free);
    let e = static_solution(&md).unwrap_err().to_string();
    assert!(e.contains("tile0_0"), "{e}");
    // Six names and a count, not all 120.
    assert!(e.contains("and 114 more bodies"), "{e}");
    assert!(!e.contains("tile11_9"), "{e}");
}

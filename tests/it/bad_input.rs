//! Every file of the bad-input corpus (`tests/bad/`) gets its own specific
//! message naming the file, the JSON path and what is wrong, and the binary
//! exits with status 2 without panicking.

use std::process::Command;

/// (file, substrings the message must contain).
const CORPUS: &[(&str, &[&str])] = &[
    ("syntax", &["line 1, column", "trailing comma"]),
    ("wrong_type", &["bodies[0].mass", "expected f64"]),
    (
        "wrong_format",
        &["format", "modescope-model/1", "modescope-model/2"],
    ),
    (
        "unknown_body",
        &[
            "connections[0].bodies[0]",
            "unknown body `tabel`",
            "did you mean `table`",
        ],
    ),
    (
        "duplicate_body",
        &["bodies[1].name", "duplicate body name `table`"],
    ),
    (
        "duplicate_connection",
        &["connections[1].name", "duplicate connection name `leg`"],
    ),
    ("negative_mass", &["bodies[0].mass", "positive"]),
    (
        "negative_stiffness",
        &["connections[0].stiffness.diagonal[1]", "negative"],
    ),
    ("nan_literal", &["line 1", "column"]),
    (
        "nonsymmetric_matrix",
        &[
            "connections[0].stiffness.matrix",
            "in connection `leg`",
            "not symmetric",
        ],
    ),
    (
        "indefinite_matrix",
        &["connections[0].stiffness.matrix", "indefinite"],
    ),
    (
        "triangle_inertia",
        &["bodies[0].inertia", "triangle inequality"],
    ),
    (
        "zero_axial",
        &["connections[0].stiffness.direction", "zero length"],
    ),
    (
        "series_nested",
        &[
            "connections[3].stiffness.series[1].diagonal[1]",
            "expected a number",
        ],
    ),
    (
        "both_ground",
        &["connections[1].bodies", "joins `ground` to itself"],
    ),
    (
        "bad_floor",
        &["floor.condition", "unknown floor condition `floating`"],
    ),
    (
        "floor_as_word",
        &["floor", "an object such as {\"condition\": \"free\"}"],
    ),
    (
        "compliant_no_stiffness",
        &["floor.stiffness", "needs a `stiffness`"],
    ),
    (
        "bad_rigid",
        &[
            "connections[0].stiffness.rigid",
            "\"translation\" or \"all\"",
        ],
    ),
    (
        "bad_axes",
        &["connections[0].stiffness.axes", "orthonormal"],
    ),
    (
        "misspelt_key",
        &[
            "connections[0]",
            "in connection `lift_jack_1`",
            "missing field `stiffness`",
            "unknown key `stiffnes`: did you mean `stiffness`?",
        ],
    ),
    (
        "typo_key",
        &["gravty", "unknown key `gravty`: did you mean `gravity`?"],
    ),
    ("singular_series", &["connections[0].stiffness", "singular"]),
    (
        "many_problems",
        &[
            "3 problems",
            "bodies[0].mass",
            "connections[0].bodies[0]",
            "connections[0].stiffness.diagonal",
        ],
    ),
];

#[test]
fn every_bad_file_gets_its_specific_message_and_exit_2() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let listed: Vec<&str> = CORPUS.iter().map(|(f, _)| *f).collect();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry
            .unwrap()
            .file_name()
            .to_string_lossy()
            .trim_end_matches(".json")
            .to_string();
        assert!(
            listed.contains(&name.as_str()),
            "tests/bad/{name}.json has no expected message"
        );
    }
    for (file, needles) in CORPUS {
        let path = dir.join(format!("{file}.json"));
        let out = Command::new(env!("CARGO_BIN_EXE_modescope"))
            .arg("solve")
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(!stderr.contains("panicked"), "{file}: {stderr}");
        assert!(
            stderr.contains(&format!("{file}.json")),
            "{file}: message does not name the file: {stderr}"
        );
        for n in *needles {
            assert!(stderr.contains(n), "{file}: expected `{n}` in: {stderr}");
        }
    }
}

#[test]
fn a_missing_file_is_named() {
    let out = Command::new(env!("CARGO_BIN_EXE_modescope"))
        .args(["solve", "no/such/model.json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr.contains("no/such/model.json"), "{stderr}");
}

//! Proof on data where the effect is hidden: random assemblies (not the
//! examples), a TRUE model with one effect of each kind of spec §4, its
//! modes measured as a shaker test would give them, and `diagnose` asked to
//! name the effect and its location. The seeds asserted on are disjoint
//! from the tuning seeds (`tune_report`, ignored by default).

mod common;

use common::{case_from, case_on, Case, Hidden, Rng};
use modescope::correlate::{self, measured};
use modescope::model;
use modescope::update::{self, DiagnoseOptions, DiagnoseReport};

const KINDS: [Hidden; 6] = [
    Hidden::None,
    Hidden::Floor,
    Hidden::Joint,
    Hidden::Rotational,
    Hidden::Mass,
    Hidden::Load,
];

/// Seeds asserted on (per kind, the first seed at or after each start
/// that can hide the kind).
const ASSERT_STARTS: [u64; 3] = [101, 211, 307];
/// Seeds tuned on.
const TUNE_STARTS: [u64; 4] = [5001, 6007, 7013, 8017];

fn run(case: &Case) -> DiagnoseReport {
    let nominal = model::validate(&case.nominal, "nominal").unwrap().0;
    let meas = measured::check(&case.measured, &nominal, "measured").unwrap();
    update::diagnose(
        &case.nominal,
        &meas,
        &DiagnoseOptions::default(),
        &mut |_| {},
        &|| false,
    )
    .unwrap()
}

fn named_right(case: &Case, r: &DiagnoseReport) -> bool {
    r.effect.kind.name() == case.kind.name()
        && (case.locations.is_empty()
            || r.effect
                .location
                .as_ref()
                .is_some_and(|l| case.locations.contains(l)))
}

fn line(case: &Case, r: &DiagnoseReport) -> String {
    let f = |g: &correlate::Gap| {
        g.freq_rel_rms
            .map_or("null".into(), |x| format!("{:.3} %", 100.0 * x))
    };
    let second = r
        .candidates
        .get(1)
        .map(|c| format!("{} (+{:.1})", c.label, c.behind))
        .unwrap_or_default();
    format!(
        "{:<26} {:<5} named {:<26} @ {:<12} gap {:>9} -> {:>9}  mac {:.3}  next {}  [{}] {:.1}s",
        case.kind.name(),
        if named_right(case, r) { "ok" } else { "WRONG" },
        r.effect.kind.name(),
        r.effect.location.clone().unwrap_or_default(),
        f(&r.gap_before),
        f(&r.gap_after),
        r.gap_after.mac_mean.unwrap_or(0.0),
        second,
        case.what,
        r.seconds
    )
}

fn sweep(starts: &[u64]) -> Vec<(bool, bool, String)> {
    let mut out = Vec::new();
    for kind in KINDS {
        for &s in starts {
            let case = case_from(s, kind);
            let r = run(&case);
            let right = named_right(&case, &r);
            let after = r.gap_after.freq_rel_rms.unwrap_or(1.0);
            let gap_ok = after < 0.008
                && r.gap_after.mac_mean.unwrap_or(0.0) > 0.95
                && r.gap_after.unpaired <= r.gap_before.unpaired;
            out.push((right, gap_ok, line(&case, &r)));
        }
    }
    out
}

#[test]
fn diagnose_names_every_hidden_kind_and_closes_the_gap() {
    let results = sweep(&ASSERT_STARTS);
    for (_, _, l) in &results {
        eprintln!("{l}");
    }
    let wrong: Vec<&String> = results.iter().filter(|r| !r.0).map(|r| &r.2).collect();
    let gaps: Vec<&String> = results.iter().filter(|r| !r.1).map(|r| &r.2).collect();
    assert!(
        wrong.is_empty(),
        "named wrong:\n{}",
        wrong
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(
        gaps.is_empty(),
        "gap not closed to the noise:\n{}",
        gaps.iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
#[ignore = "tuning sweep on seeds kept apart from the asserted ones; run with --ignored --nocapture"]
fn tune_report() {
    for (_, _, l) in sweep(&TUNE_STARTS) {
        eprintln!("{l}");
    }
}

#[test]
#[ignore = "a wider sweep on fresh seeds: MODESCOPE_SWEEP_STARTS=9001,9101,... cargo test --test diagnose_hidden wide_sweep -- --ignored --nocapture"]
fn wide_sweep() {
    let starts: Vec<u64> = std::env::var("MODESCOPE_SWEEP_STARTS")
        .unwrap_or_else(|_| "9001,9103,9209".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let results = sweep(&starts);
    for (_, _, l) in &results {
        eprintln!("{l}");
    }
    let right = results.iter().filter(|r| r.0).count();
    let closed = results.iter().filter(|r| r.1).count();
    eprintln!(
        "named right {right} of {n}, gap closed {closed} of {n}",
        n = results.len()
    );
}

#[test]
fn a_mirror_image_location_is_named_as_equivalent() {
    // In this assembly two isolators sit symmetrically: a compliance in the
    // true one or in its mirror image gives the same modes at the sensors.
    let case = case_from(9623, Hidden::Joint);
    let r = run(&case);
    assert_eq!(r.effect.kind.name(), "joint_compliance");
    let mut named: Vec<String> = r.effect.equivalent.clone();
    named.extend(r.effect.location.clone());
    assert!(
        case.locations.iter().any(|l| named.contains(l)),
        "{:?} among {named:?}",
        case.locations
    );
    assert!(named.len() >= 2, "the tie is reported: {named:?}");
    assert!(r.effect.why.contains("cannot tell"), "{}", r.effect.why);
}

#[test]
#[ignore = "the example models with hidden effects (they are tuned on nothing here, but they are examples): cargo test --test diagnose_hidden example_sweep -- --ignored --nocapture"]
fn example_sweep() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let (mut right, mut n) = (0, 0);
    for file in [
        "dmm.json",
        "mirror_support.json",
        "optical_table.json",
        "two_body.json",
    ] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        let nominal: serde_json::Value = serde_json::from_str(&text).unwrap();
        for kind in KINDS {
            for seed in [1u64, 2, 3] {
                let Some(case) = case_on(&nominal, file, Rng::new(seed), kind) else {
                    continue;
                };
                let r = run(&case);
                n += 1;
                right += usize::from(named_right(&case, &r));
                eprintln!("{}", line(&case, &r));
            }
        }
    }
    eprintln!("named right {right} of {n}");
}

//! Writes large synthetic models as model files, and the reduced sparse
//! K and M of a model in Matrix Market form for `scripts/sparse_compare.py`.
//!
//! ```sh
//! cargo run --release --example large_models -- lattice 100 100 target/lattice_10000.json
//! cargo run --release --example large_models -- sensor 100 100 target/lattice_sensor.json
//! cargo run --release --example large_models -- block 22 22 21 target/block_10164.json
//! cargo run --release --example large_models -- mirror models/segmented_primary.json
//! cargo run --release --example large_models -- bench 40 25 models/optical_bench_lattice.json
//! cargo run --release --example large_models -- matrices MODEL.json target/sparse-matrices
//! cargo run --release --example large_models -- warm 20 10
//! cargo run --release --example large_models -- solves MODEL.json [COLUMNS]
//! cargo run --release --example large_models -- factor MODEL.json [RUNS]
//! ```
//! `sensor` is the lattice with a 50 g sensor on a soft mount on its first
//! tile: six local modes (5 and 16 Hz) far below the lattice's (37 Hz).
//! `block` is a solid block of cubes on legs under its lowest layer.
//! `warm` times re-solves of the lowest 20 modes of an `NX × NY` lattice
//! after one-connection edits (a slider's steps), cold against warm.
//! `solves` times the shift-invert operator's block solves alone.
//! `factor` times an `LDLᵀ` of the pencil by faer's code (on one thread and
//! on all) and by ours.
//! `matrices` also prints modescope's kernel time (assembly, factorisation,
//! lowest 20 modes) so that both appear in one run.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use modescope::model::synthetic::{
    block, lattice, mirror_segment_mass_kg, segmented_mirror as mirror, with_soft_sensor,
};
use modescope::model::{Model, StiffnessForm};
use modescope::solve::sparse_assembly::assemble_sparse;
use modescope::solve::{solve_selected, solve_warm, Selection, SolverChoice, WarmStart};
use serde_json::{json, Value};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("lattice") if args.len() == 4 => {
            let (nx, ny): (usize, usize) = (args[1].parse()?, args[2].parse()?);
            let model = lattice(nx, ny, true);
            std::fs::write(&args[3], serde_json::to_string(&to_file(&model)?)?)?;
        }
        Some("sensor") if args.len() == 4 => {
            let (nx, ny): (usize, usize) = (args[1].parse()?, args[2].parse()?);
            let model = with_soft_sensor(lattice(nx, ny, true));
            std::fs::write(&args[3], serde_json::to_string(&to_file(&model)?)?)?;
        }
        Some("block") if args.len() == 5 => {
            let (nx, ny, nz): (usize, usize, usize) =
                (args[1].parse()?, args[2].parse()?, args[3].parse()?);
            let model = block(nx, ny, nz);
            std::fs::write(&args[4], serde_json::to_string(&to_file(&model)?)?)?;
        }
        Some("mirror") if args.len() == 2 => {
            std::fs::write(&args[1], serde_json::to_string(&segmented_mirror()?)?)?;
        }
        Some("bench") if args.len() == 4 => {
            let (nx, ny): (usize, usize) = (args[1].parse()?, args[2].parse()?);
            std::fs::write(&args[3], serde_json::to_string(&optical_bench(nx, ny)?)?)?;
        }
        Some("matrices") if args.len() == 3 => {
            let loaded = modescope::model::load(Path::new(&args[1]))?;
            export(&loaded.model, Path::new(&args[2]))?;
        }
        Some("solves") if (2..=3).contains(&args.len()) => {
            let loaded = modescope::model::load(Path::new(&args[1]))?;
            let widths = match args.get(2) {
                Some(w) => vec![w.parse()?],
                None => vec![1, 4, 6, 8, 12, 16],
            };
            block_solves(&loaded.model, &widths)?;
        }
        Some("factor") if (2..=3).contains(&args.len()) => {
            let loaded = modescope::model::load(Path::new(&args[1]))?;
            let runs = args.get(2).map(|r| r.parse()).transpose()?.unwrap_or(9);
            factorisations(&loaded.model, runs)?;
        }
        Some("warm") if args.len() == 3 => {
            let (nx, ny): (usize, usize) = (args[1].parse()?, args[2].parse()?);
            warm_resolves(nx, ny)?;
        }
        _ => {
            eprintln!("usage: large_models lattice NX NY OUT.json | sensor NX NY OUT.json | block NX NY NZ OUT.json | bench NX NY OUT.json | mirror OUT.json | matrices MODEL.json DIR | warm NX NY | solves MODEL.json [COLUMNS] | factor MODEL.json [RUNS]");
            std::process::exit(2);
        }
    }
    Ok(())
}

/// Times the shift-invert operator's block solves on `model`'s pencil
/// factored at σ = 0 (a grounded model's `LLᵀ`): the median and the
/// fastest of 25 solves of each width (1 to 16 columns unless given), in
/// ms, and the median per column.
fn block_solves(model: &Model, widths: &[usize]) -> Result<(), Box<dyn std::error::Error>> {
    let sys = assemble_sparse(model).map_err(|e| format!("{e:?}"))?;
    let factor = modescope::solve::partial::kernel_factor(&sys, 0.0)?;
    let n = sys.dof();
    for &cols in widths {
        let rhs = faer::Mat::<f64>::from_fn(n, cols, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
        let mut times = Vec::new();
        for _ in 0..25 {
            let mut x = rhs.clone();
            let t = Instant::now();
            factor.solve_in_place(x.as_mut())?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        println!(
            "{cols:2} columns: median {median:7.2} ms, fastest {:7.2} ms, {:6.2} ms a column",
            times[0],
            median / cols as f64
        );
    }
    Ok(())
}

/// Times an `LDLᵀ` of `K − σ M` at σ = 0 by faer's code on one thread and
/// on every thread, by ours on one and by ours with the tree's two sides
/// side by side: the median and fastest of `runs` of each, interleaved, in
/// ms, and the largest difference from faer's values (relative to the
/// largest value).
fn factorisations(model: &Model, runs: usize) -> Result<(), Box<dyn std::error::Error>> {
    use modescope::solve::shifted::{LdltCode, Pencil};
    let sys = assemble_sparse(model).map_err(|e| format!("{e:?}"))?;
    let pencil = Pencil::of_system(&sys);
    let symbolic = pencil.analyse()?;
    let codes = [
        LdltCode::Faer,
        LdltCode::FaerShared,
        LdltCode::Ours,
        LdltCode::OursSideBySide,
    ];
    let mut times = vec![Vec::new(); codes.len()];
    let mut values = vec![Vec::new(); codes.len()];
    for _ in 0..runs.max(1) {
        for (i, &code) in codes.iter().enumerate() {
            let t = Instant::now();
            let l = pencil.ldlt_by(&symbolic, 0.0, code).ok_or("no factor")?;
            times[i].push(t.elapsed().as_secs_f64() * 1e3);
            values[i] = l;
        }
    }
    let scale = values[0].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, code) in codes.iter().enumerate() {
        times[i].sort_by(f64::total_cmp);
        let diff = values[i]
            .iter()
            .zip(&values[0])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!(
            "{code:?}: median {:7.1} ms, fastest {:7.1} ms, largest difference {:.1e}",
            times[i][times[i].len() / 2],
            times[i][0],
            diff / scale
        );
    }
    Ok(())
}

/// Cold solve, then 50 slider steps (one link's axial stiffness moving by
/// up to 12 %) solved warm; prints the cold time and the warm times
/// (minimum, median, maximum) in ms.
fn warm_resolves(nx: usize, ny: usize) -> Result<(), Box<dyn std::error::Error>> {
    let base = lattice(nx, ny, true);
    let link = base
        .connections
        .iter()
        .position(|c| c.name.starts_with("linkx"))
        .ok_or("the lattice has no x link")?;
    let mut warm = WarmStart::default();
    let t = Instant::now();
    solve_warm(
        &base,
        Selection::Lowest(20),
        SolverChoice::Sparse,
        &mut warm,
    )?;
    let cold_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut times = Vec::new();
    for step in 0..50u32 {
        let mut model = base.clone();
        if let StiffnessForm::Diagonal { k, .. } = &mut model.connections[link].stiffness {
            k[0] *= 1.0 + 0.02 * f64::from(step % 7);
        }
        let t = Instant::now();
        let set = solve_warm(
            &model,
            Selection::Lowest(20),
            SolverChoice::Sparse,
            &mut warm,
        )?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        if set.modes.len() != 20 {
            return Err("a warm re-solve lost modes".into());
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "warm bodies={} cold_ms={cold_ms:.2} warm_min_ms={:.2} warm_median_ms={:.2} warm_max_ms={:.2}",
        nx * ny,
        times[0],
        times[times.len() / 2],
        times[times.len() - 1]
    );
    Ok(())
}

/// A synthetic model (diagonal springs only) as a model file.
fn to_file(model: &Model) -> Result<Value, String> {
    let name = |b: Option<usize>| b.map_or("ground".to_string(), |i| model.bodies[i].name.clone());
    let bodies: Vec<Value> = model
        .bodies
        .iter()
        .map(|b| {
            json!({
                "name": b.name, "mass": b.mass_kg, "com": [b.com.x, b.com.y, b.com.z],
                "inertia": [b.inertia[(0, 0)], b.inertia[(1, 1)], b.inertia[(2, 2)]],
                "surfaces": b.surfaces.iter().map(|s| json!({
                    "center": [s.center.x, s.center.y, s.center.z],
                    "half_u": [s.half_u.x, s.half_u.y, s.half_u.z],
                    "half_v": [s.half_v.x, s.half_v.y, s.half_v.z]})).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut connections = Vec::new();
    for c in &model.connections {
        let StiffnessForm::Diagonal { k, axes: None } = &c.stiffness else {
            return Err(format!("{}: only diagonal springs are written", c.name));
        };
        connections.push(json!({
            "name": c.name, "bodies": [name(c.body_a), name(c.body_b)],
            "point": [c.point.x, c.point.y, c.point.z],
            "role": c.role, "stiffness": {"diagonal": k},
        }));
    }
    Ok(json!({
        "format": "modescope-model/1", "name": model.name,
        "bodies": bodies, "connections": connections,
    }))
}

fn export(model: &Model, dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let t = Instant::now();
    let sys = assemble_sparse(model).map_err(|e| format!("{e:?}"))?;
    let assembly_ms = t.elapsed().as_secs_f64() * 1e3;
    for (name, a) in [("K", &sys.stiffness), ("M", &sys.mass)] {
        let a = a.as_ref();
        let mut f =
            std::io::BufWriter::new(std::fs::File::create(dir.join(format!("{name}.mtx")))?);
        writeln!(f, "%%MatrixMarket matrix coordinate real general")?;
        writeln!(f, "{} {} {}", a.nrows(), a.ncols(), a.val().len())?;
        let cp = a.col_ptr();
        for j in 0..a.ncols() {
            for p in cp[j]..cp[j + 1] {
                writeln!(f, "{} {} {:.17e}", a.row_idx()[p] + 1, j + 1, a.val()[p])?;
            }
        }
    }
    let t = Instant::now();
    let set = solve_selected(model, Selection::Lowest(20), SolverChoice::Sparse)?;
    let kernel_ms = t.elapsed().as_secs_f64() * 1e3;
    let freqs: Vec<String> = set
        .modes
        .iter()
        .map(|m| format!("{:.12}", m.frequency_hz))
        .collect();
    println!(
        "modescope bodies={} dof={} assembly_ms={assembly_ms:.1} lowest20_ms={kernel_ms:.1} max_residual={:.2e}",
        model.bodies.len(),
        sys.dof(),
        set.modes.iter().filter_map(|m| m.residual).fold(0.0, f64::max)
    );
    println!("modescope_freqs {}", freqs.join(" "));
    Ok(())
}

/// Rounds every non-integer number of a model file to seven significant
/// digits, so the file stays small (positions to better than 0.01 mm,
/// stiffness to 1e-7 relative).
fn compact(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64() {
                let short: f64 = format!("{x:.6e}").parse().unwrap_or(x);
                *v = json!(short);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(compact),
        Value::Object(o) => o.values_mut().for_each(compact),
        _ => {}
    }
}

/// A primary mirror of the ELT's size (39 m aperture, 5 m central hole)
/// as a model file, with the sources of its figures in the model's note.
fn segmented_mirror() -> Result<Value, String> {
    let model = mirror(19.5, 5.0);
    let segments = model.bodies.len() / 2;
    let mut file = to_file(&model)?;
    file["note"] = json!(format!(
        "A primary mirror of the ELT's size: {segments} hexagonal segments 1.45 m across corners \
         (ELT M1: 798 segments about 1.4 m wide, each on three position actuators; ESO), 50 mm Zerodur \
         (2530 kg/m3): {:.0} kg a segment, on a 39 m aperture with a central hole, curved to a 68.7 m \
         radius. Each segment (seg N) stands on its subcell (sub N) on three axial actuators (z only, \
         0.45 m from its centre) and a central lateral flexure (x, y). Actuator and flexure stiffness \
         follow from the eigenfrequencies specified for the E-ELT segment support, 60 Hz axial and \
         40 Hz lateral (Cavaller et al., SPIE 7012, 70121F, 2008; TNO's design asked 50 Hz or more, \
         SPIE 7733, 77332H, 2010): an actuator is m (2 pi 60 Hz)^2 / 3, the flexure m (2 pi 40 Hz)^2. \
         Assumptions, not published figures: the clocking restraint (a tangential flexure at 0.6 m, \
         twice the lateral stiffness, about 73 Hz), the subcell (60 kg), its three mounts on the mirror \
         cell (20 times an actuator) and the ties between neighbouring subcells (2 times an actuator). \
         Written by examples/large_models.rs (mirror).",
        mirror_segment_mass_kg()
    ));
    compact(&mut file);
    Ok(file)
}

/// A large optical bench: an `nx × ny` breadboard of tiles on legs, tied
/// to their neighbours (the irregular lattice), as a model file.
fn optical_bench(nx: usize, ny: usize) -> Result<Value, String> {
    let mut model = lattice(nx, ny, true);
    model.name = format!("optical bench of {nx} x {ny} breadboard tiles");
    let mut file = to_file(&model)?;
    file["note"] = json!(format!(
        "A large optical bench: {} breadboard tiles (0.4 m square, 10 kg +- 20 %) 0.5 m apart, \
         each on three legs to the floor (2e5, 2e5, 1e6 N/m, +- 20 %) and tied to its x and y \
         neighbours by 6x6 springs (5e6, 5e6, 3e6 N/m; 2e3, 2e3, 1e3 N m/rad). Its lowest modes are \
         the long-wave bounce and rocking of the whole bench on its legs. Written by \
         examples/large_models.rs (bench {nx} {ny}).",
        nx * ny
    ));
    compact(&mut file);
    Ok(file)
}

//! `modescope solve MODEL.json`: the modes as a table, or as JSON.
//!
//! Small models get every mode from the dense solver; large ones (more
//! than [`DENSE_MAX_DOF`] coordinates) the lowest 30 from the sparse
//! solver unless `--modes N` or `--band FMIN:FMAX` says otherwise. The
//! JSON is streamed mode by mode, and a large model's per-connection
//! strain-energy fractions are listed only above a threshold.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use rayon::prelude::*;
use serde_json::{json, Map, Value};

use crate::model::Model;
use crate::solve::partial::DENSE_MAX_DOF;
use crate::solve::{self, Mode, ModeSet, Selection, SolverChoice, StaticSolution, DIRECTIONS};

/// The lowest modes a large model gets when no selection is given.
pub const DEFAULT_LOWEST: usize = 30;

/// Models with more connections than this list only the strain-energy
/// fractions at or above [`DEFAULT_STRAIN_THRESHOLD`] unless asked.
pub const STRAIN_LIST_ALL_MAX: usize = 200;

/// The default share of strain energy below which a large model's
/// connection is left out of a mode's list (1 %).
pub const DEFAULT_STRAIN_THRESHOLD: f64 = 0.01;

/// Arguments of `modescope solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// The model file (`modescope-model/1`).
    pub model: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Override the floor condition (any case).
    #[arg(long, value_enum, ignore_case = true)]
    pub floor: Option<crate::model::FloorCondition>,
    /// Only the lowest N modes (rigid-body modes included).
    #[arg(long, value_name = "N", conflicts_with = "band")]
    pub modes: Option<usize>,
    /// Every mode between FMIN and FMAX Hz, counted by a Sturm check so
    /// that none is missed, e.g. `--band 10:200`.
    #[arg(long, value_name = "FMIN:FMAX")]
    pub band: Option<String>,
    /// Strain-energy fractions in the JSON: `all`, or a threshold (0..1)
    /// below which a connection is left out. Default: all for models of up
    /// to 200 connections, 0.01 above.
    #[arg(long, value_name = "all|FRACTION")]
    pub strain_energy: Option<String>,
    /// The eigen solver: auto (dense for small models, sparse above 600
    /// coordinates, dense again up to 3 000 when more than a tenth of the
    /// modes are asked), dense or sparse.
    #[arg(long, default_value = "auto", value_parser = ["auto", "dense", "sparse"])]
    pub solver: String,
}

/// The `--band` argument as `(fmin, fmax)` Hz.
pub fn parse_band(text: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || {
        anyhow::anyhow!(
            "--band `{text}`: expected FMIN:FMAX in Hz with 0 <= FMIN < FMAX, e.g. 10:200"
        )
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let fmin: f64 = a.trim().parse().map_err(|_| bad())?;
    let fmax: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(fmin.is_finite() && fmax.is_finite() && fmin >= 0.0 && fmax > fmin) {
        return Err(bad());
    }
    Ok((fmin, fmax))
}

/// The strain-energy threshold: `None` lists every connection.
pub fn strain_threshold(arg: Option<&str>, connections: usize) -> anyhow::Result<Option<f64>> {
    match arg {
        None if connections <= STRAIN_LIST_ALL_MAX => Ok(None),
        None => Ok(Some(DEFAULT_STRAIN_THRESHOLD)),
        Some("all") => Ok(None),
        Some(t) => {
            let v: f64 = t.parse().map_err(|_| {
                anyhow::anyhow!("--strain-energy `{t}`: expected `all` or a fraction 0..1")
            })?;
            if !(0.0..=1.0).contains(&v) {
                anyhow::bail!("--strain-energy `{t}`: expected `all` or a fraction 0..1");
            }
            Ok(Some(v))
        }
    }
}

/// Runs the command.
pub fn run(args: &SolveArgs) -> anyhow::Result<()> {
    let m = super::load_model(&args.model, args.floor)?;
    let large = m.dof_count() > DENSE_MAX_DOF;
    let selection = match (&args.modes, &args.band) {
        (Some(n), _) => Selection::Lowest(*n),
        (None, Some(b)) => {
            let (fmin_hz, fmax_hz) = parse_band(b)?;
            Selection::Band { fmin_hz, fmax_hz }
        }
        (None, None) if large => Selection::Lowest(DEFAULT_LOWEST),
        (None, None) => Selection::All,
    };
    let choice = match args.solver.as_str() {
        "dense" => SolverChoice::Dense,
        "sparse" => SolverChoice::Sparse,
        _ => SolverChoice::Auto,
    };
    let threshold = strain_threshold(args.strain_energy.as_deref(), m.connections.len())?;
    let modes = solve::solve_selected(&m, selection, choice)
        .with_context(|| format!("solving `{}`", args.model.display()))?;
    if !modes.solver.complete {
        eprintln!(
            "note: {} of {} modes ({} solver: {})",
            describe_selection(&modes, selection),
            modes.solver.total_modes,
            modes.solver.method,
            modes.solver.reason
        );
    }
    // The static solution is dense; a large model skips it.
    // A model whose static solution fails (a body nothing holds against
    // gravity, …) still has modes: say why the static table is missing
    // instead of dropping it silently.
    let statics = if m.dof_count() <= 2 * DENSE_MAX_DOF {
        match solve::static_solution(&m) {
            Ok(s) => Some(s),
            Err(e) => {
                eprintln!(
                    "warning: {}: no static solution under gravity: {e}",
                    args.model.display()
                );
                None
            }
        }
    } else {
        None
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    if args.json {
        write_json(&mut out, &m, &modes, statics.as_ref(), threshold)?;
    } else {
        write!(out, "{}", table(&m, &modes, statics.as_ref()))?;
    }
    out.flush()?;
    Ok(())
}

fn describe_selection(modes: &ModeSet, selection: Selection) -> String {
    match selection {
        Selection::Band { fmin_hz, fmax_hz } => {
            format!("{} modes in {fmin_hz}..{fmax_hz} Hz", modes.modes.len())
        }
        _ => format!("the lowest {}", modes.modes.len()),
    }
}

/// Streams the `--json` document (the same keys as [`to_json`], plus
/// `solver`): one mode at a time, so that memory and time stay linear in
/// the output.
pub fn write_json(
    out: &mut impl Write,
    m: &Model,
    modes: &ModeSet,
    statics: Option<&StaticSolution>,
    strain_threshold: Option<f64>,
) -> anyhow::Result<()> {
    let s = &modes.solver;
    let solver = json!({
        "method": s.method,
        "complete": s.complete,
        "modes": modes.modes.len(),
        "total_modes": s.total_modes,
        "sturm_checked_below_hz": s.sturm_checked_below.map(solve::frequency_from_eigenvalue),
        "strain_energy_threshold": strain_threshold,
        "reason": s.reason,
    });
    write!(out, "{{\n  \"model\": ")?;
    serde_json::to_writer(&mut *out, &m.name)?;
    write!(out, ",\n  \"floor\": ")?;
    serde_json::to_writer(&mut *out, &modes.floor)?;
    write!(out, ",\n  \"solver\": ")?;
    serde_json::to_writer(&mut *out, &solver)?;
    write!(out, ",\n  \"modes\": [")?;
    let parallel = m.bodies.len() + m.connections.len() >= PARALLEL_WRITE_ITEMS;
    write_modes(out, m, &modes.modes, strain_threshold, parallel)?;
    write!(out, "\n  ]")?;
    if let Some(st) = statics {
        write!(out, ",\n  \"static\": ")?;
        serde_json::to_writer(&mut *out, &static_json(m, st))?;
    }
    writeln!(out, "\n}}")?;
    Ok(())
}

/// Bodies plus connections from which the modes are written in parallel.
const PARALLEL_WRITE_ITEMS: usize = 5000;

/// The modes of the `--json` document, comma-separated. With `parallel`,
/// a batch of modes at a time is written to text on every core (at 10 000
/// bodies a mode is about 1.9 MB of text and 5 ms), then streamed in
/// order, so memory stays bounded by one batch.
fn write_modes(
    out: &mut impl Write,
    m: &Model,
    modes: &[Mode],
    strain_threshold: Option<f64>,
    parallel: bool,
) -> anyhow::Result<()> {
    let batch = if parallel {
        2 * rayon::current_num_threads()
    } else {
        1
    };
    let text = |mode: &Mode| -> anyhow::Result<Vec<u8>> {
        let mut t = Vec::new();
        write_mode(&mut t, m, mode, strain_threshold)?;
        Ok(t)
    };
    for (b, chunk) in modes.chunks(batch).enumerate() {
        let texts: Vec<anyhow::Result<Vec<u8>>> = if parallel {
            chunk.par_iter().map(text).collect()
        } else {
            chunk.iter().map(text).collect()
        };
        for (k, t) in texts.into_iter().enumerate() {
            if b + k > 0 {
                write!(out, ",")?;
            }
            write!(out, "\n    ")?;
            out.write_all(&t?)?;
        }
    }
    Ok(())
}

fn write_mode(
    out: &mut impl Write,
    m: &Model,
    mode: &Mode,
    strain_threshold: Option<f64>,
) -> anyhow::Result<()> {
    write!(out, "{{\"index\": {}, \"frequency_hz\": ", mode.index)?;
    serde_json::to_writer(&mut *out, &mode.frequency_hz)?;
    write!(
        out,
        ", \"rigid_body\": {}, \"dominant_motion\": ",
        mode.rigid_body
    )?;
    serde_json::to_writer(&mut *out, &mode.dominant)?;
    if let Some(r) = mode.residual {
        write!(out, ", \"residual\": ")?;
        serde_json::to_writer(&mut *out, &r)?;
    }
    write!(out, ", \"shape\": {{")?;
    for (i, b) in m.bodies.iter().enumerate() {
        if i > 0 {
            write!(out, ", ")?;
        }
        serde_json::to_writer(&mut *out, &b.name)?;
        write!(out, ": ")?;
        serde_json::to_writer(&mut *out, &mode.shape[6 * i..6 * i + 6])?;
    }
    write!(out, "}}, \"effective_mass_fraction\": {{")?;
    for (d, name) in DIRECTIONS.iter().enumerate() {
        if d > 0 {
            write!(out, ", ")?;
        }
        write!(out, "\"{name}\": ")?;
        serde_json::to_writer(&mut *out, &mode.effective_mass_fraction[d])?;
    }
    write!(out, "}}, \"strain_energy_fraction\": {{")?;
    let mut first = true;
    for (c, conn) in m.connections.iter().enumerate() {
        let f = mode.strain_energy_fraction[c];
        if strain_threshold.is_some_and(|t| f < t) {
            continue;
        }
        if !first {
            write!(out, ", ")?;
        }
        first = false;
        serde_json::to_writer(&mut *out, &conn.name)?;
        write!(out, ": ")?;
        serde_json::to_writer(&mut *out, &f)?;
    }
    write!(out, "}}, \"kinetic_energy_fraction\": {{")?;
    for (i, b) in m.bodies.iter().enumerate() {
        if i > 0 {
            write!(out, ", ")?;
        }
        serde_json::to_writer(&mut *out, &b.name)?;
        write!(out, ": ")?;
        serde_json::to_writer(&mut *out, &mode.kinetic_energy_fraction[i])?;
    }
    write!(out, "}}}}")?;
    Ok(())
}

fn static_json(m: &Model, s: &StaticSolution) -> Value {
    let mut defl = Map::new();
    for (i, b) in m.bodies.iter().enumerate() {
        defl.insert(b.name.clone(), json!(s.deflection[i]));
    }
    let mut loads = Map::new();
    for l in &s.loads {
        loads.insert(
            m.connections[l.connection].name.clone(),
            json!({ "force": [l.force_n.x, l.force_n.y, l.force_n.z], "moment": [l.moment_n_m.x, l.moment_n_m.y, l.moment_n_m.z] }),
        );
    }
    json!({ "deflection": defl, "connection_loads": loads })
}

/// The `--json` document: `{"modes": [...], "static": {...}}`.
pub fn to_json(m: &Model, modes: &ModeSet, statics: Option<&StaticSolution>) -> Value {
    let list: Vec<Value> = modes
        .modes
        .iter()
        .map(|mode| {
            let mut shape = Map::new();
            for (i, b) in m.bodies.iter().enumerate() {
                shape.insert(b.name.clone(), json!(mode.shape[6 * i..6 * i + 6]));
            }
            let mut emf = Map::new();
            for (d, name) in DIRECTIONS.iter().enumerate() {
                emf.insert(name.to_string(), json!(mode.effective_mass_fraction[d]));
            }
            let mut sef = Map::new();
            for (c, conn) in m.connections.iter().enumerate() {
                sef.insert(conn.name.clone(), json!(mode.strain_energy_fraction[c]));
            }
            let mut kef = Map::new();
            for (i, b) in m.bodies.iter().enumerate() {
                kef.insert(b.name.clone(), json!(mode.kinetic_energy_fraction[i]));
            }
            json!({
                "index": mode.index,
                "frequency_hz": mode.frequency_hz,
                "rigid_body": mode.rigid_body,
                "dominant_motion": mode.dominant,
                "shape": shape,
                "effective_mass_fraction": emf,
                "strain_energy_fraction": sef,
                "kinetic_energy_fraction": kef,
            })
        })
        .collect();
    let mut doc = json!({ "model": m.name, "floor": modes.floor, "modes": list });
    if let Some(s) = statics {
        doc["static"] = static_json(m, s);
    }
    doc
}

/// The readable table.
pub fn table(m: &Model, modes: &ModeSet, statics: Option<&StaticSolution>) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} — floor {}, {} bodies, {} connections",
        m.name,
        crate::model::FloorCondition::words_of(&modes.floor),
        m.bodies.len(),
        m.connections.len()
    );
    if !modes.solver.complete {
        let _ = writeln!(
            s,
            "the lowest {} of {} modes ({} solver)",
            modes.modes.len(),
            modes.solver.total_modes,
            modes.solver.method
        );
    }
    let _ = writeln!(
        s,
        "{:>4}  {:>12}  {:<5}  {:<44}  most strain energy",
        "mode", "Hz", "", "dominant motion"
    );
    for mode in &modes.modes {
        let strain = if mode.rigid_body {
            String::new()
        } else {
            mode.strain_energy_fraction
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(c, f)| format!("{} {:.0} %", m.connections[c].name, 100.0 * f))
                .unwrap_or_default()
        };
        let _ = writeln!(
            s,
            "{:>4}  {:>12.4}  {:<5}  {:<44}  {}",
            mode.index,
            mode.frequency_hz,
            if mode.rigid_body { "rigid" } else { "" },
            mode.dominant,
            strain
        );
    }
    if let Some(st) = statics {
        let _ = writeln!(
            s,
            "\nstatic load under gravity (force body a exerts on body b, N):"
        );
        s.push_str(&static_table(m, st));
    }
    s
}

/// A force component in N with two decimals; a value that rounds to zero
/// prints as `0.00`, never `-0.00`.
fn newtons(f: f64) -> String {
    let text = format!("{f:.2}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The static connection loads, one line a connection, with columns as wide
/// as their longest entry so that long connection and body names stay
/// aligned.
fn static_table(m: &Model, st: &StaticSolution) -> String {
    use std::fmt::Write;
    let rows: Vec<[String; 7]> = st
        .loads
        .iter()
        .map(|l| {
            let c = &m.connections[l.connection];
            [
                c.name.clone(),
                m.body_name(c.body_a).to_string(),
                m.body_name(c.body_b).to_string(),
                newtons(l.force_n.x),
                newtons(l.force_n.y),
                newtons(l.force_n.z),
                newtons(l.force_n.norm()),
            ]
        })
        .collect();
    let width = |k: usize| rows.iter().map(|r| r[k].chars().count()).max().unwrap_or(0);
    let w: Vec<usize> = (0..7).map(width).collect();
    let force_w = w[3].max(w[4]).max(w[5]);
    let mut s = String::new();
    for r in &rows {
        let _ = writeln!(
            s,
            "  {:<w0$}  {:>w1$} → {:<w2$}  [{:>fw$}, {:>fw$}, {:>fw$}]  |F| = {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            r[6],
            w0 = w[0],
            w1 = w[1],
            w2 = w[2],
            fw = force_w
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::newtons;

    #[test]
    fn the_modes_written_on_every_core_are_the_text_written_on_one() {
        let m = crate::model::synthetic::lattice(6, 5, true);
        let modes = crate::solve::solve(&m).unwrap();
        assert!(modes.modes.len() > 20, "several batches");
        let text = |parallel| {
            let mut out = Vec::new();
            super::write_modes(&mut out, &m, &modes.modes, Some(0.01), parallel).unwrap();
            String::from_utf8(out).unwrap()
        };
        let one = text(false);
        assert_eq!(text(true), one);
        // Comma-separated objects: a JSON array once bracketed.
        let read: serde_json::Value = serde_json::from_str(&format!("[{one}]")).unwrap();
        assert_eq!(read.as_array().unwrap().len(), modes.modes.len());
        assert_eq!(read[3]["index"], 4);
    }

    #[test]
    fn a_force_that_rounds_to_zero_has_no_sign() {
        assert_eq!(newtons(-0.001), "0.00");
        assert_eq!(newtons(-0.0), "0.00");
        assert_eq!(newtons(0.004), "0.00");
        assert_eq!(newtons(-0.006), "-0.01");
        assert_eq!(newtons(-12.5), "-12.50");
    }
}

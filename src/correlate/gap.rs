//! The correlation of one model with one measured set (spec §3): the MAC
//! matrix against the model's elastic modes, the pairing, the pairs with
//! their frequency errors, the gap, and the modes left without a partner.

use serde_json::{json, Value};

use super::mac::mac;
use super::measured::Measured;
use super::pairing::max_assignment;
use super::sensors::{at_sensors, sensor_rows, SensorRow};
use crate::model::Model;
use crate::solve::ModeSet;

/// A pair counts in the gap when its MAC reaches this (spec §3).
pub const MAC_COUNTED: f64 = 0.5;

/// One measured mode and the model mode the pairing gave it.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// Measured mode, 0-based in file order.
    pub measured: usize,
    /// Model mode, 1-based index in the model's mode set (all modes,
    /// rigid included, ascending).
    pub model_mode: usize,
    /// Measured frequency, Hz.
    pub measured_hz: f64,
    /// Model frequency, Hz.
    pub model_hz: f64,
    /// `100 (f_model − f_measured) / f_measured`, %.
    pub error_percent: f64,
    /// MAC of the two shapes at the sensors (0..1).
    pub mac: f64,
    /// Whether the pair counts (MAC ≥ 0.5).
    pub counted: bool,
}

/// The gap between model and test (spec §3). Both measures are `None`
/// when no pair counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Root mean square of `(f_model − f_measured)/f_measured` over
    /// counted pairs (a fraction, not %).
    pub freq_rel_rms: Option<f64>,
    /// Mean MAC over counted pairs.
    pub mac_mean: Option<f64>,
    /// Measured modes without a counted pair.
    pub unpaired: usize,
}

impl Gap {
    /// The spec's JSON object `{freq_rel_rms, mac_mean, unpaired}`.
    pub fn to_json(&self) -> Value {
        json!({ "freq_rel_rms": self.freq_rel_rms, "mac_mean": self.mac_mean, "unpaired": self.unpaired })
    }

    /// One line for people: `rms frequency error 4.21 %, mean MAC 0.973, 0 unpaired`.
    pub fn words(&self) -> String {
        match (self.freq_rel_rms, self.mac_mean) {
            (Some(f), Some(m)) => {
                format!(
                    "rms frequency error {:.2} %, mean MAC {m:.3}, {} unpaired",
                    100.0 * f,
                    self.unpaired
                )
            }
            _ => format!("no counted pair, {} unpaired", self.unpaired),
        }
    }
}

/// A model mode as the correlation lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelModeRef {
    /// 1-based index in the mode set.
    pub index: usize,
    /// Frequency, Hz.
    pub frequency_hz: f64,
}

/// Everything the comparison of one model with one test gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Correlation {
    /// The floor condition the model was solved under.
    pub floor: String,
    /// Measured frequencies, Hz, in file order.
    pub measured_hz: Vec<f64>,
    /// The model's elastic modes (the MAC matrix's columns).
    pub model_modes: Vec<ModelModeRef>,
    /// `mac[i][j]`: measured mode `i` against elastic model mode `j`.
    pub mac: Vec<Vec<f64>>,
    /// One entry per measured mode that the assignment gave a partner,
    /// in measured order (counted or not).
    pub pairs: Vec<Pair>,
    /// The gap over the counted pairs.
    pub gap: Gap,
    /// Measured modes (0-based) without a counted pair.
    pub unpaired_measured: Vec<usize>,
    /// Model modes (1-based) within the measured band `[f_min, f_max]`
    /// without a counted pair.
    pub unpaired_model: Vec<usize>,
}

impl Correlation {
    /// The counted pairs.
    pub fn counted(&self) -> impl Iterator<Item = &Pair> {
        self.pairs.iter().filter(|p| p.counted)
    }

    /// The JSON document of `modescope correlate --json`.
    pub fn to_json(&self, measured: &Measured) -> Value {
        let pairs: Vec<Value> = self
            .pairs
            .iter()
            .map(|p| {
                json!({
                    "measured": p.measured + 1,
                    "model_mode": p.model_mode,
                    "measured_hz": p.measured_hz,
                    "model_hz": p.model_hz,
                    "error_percent": p.error_percent,
                    "mac": p.mac,
                    "counted": p.counted,
                })
            })
            .collect();
        json!({
            "measured_name": measured.name,
            "floor": self.floor,
            "pairs": pairs,
            "gap": self.gap.to_json(),
            "unpaired_measured": self.unpaired_measured.iter().map(|&i| json!({
                "measured": i + 1, "frequency_hz": self.measured_hz[i], "name": measured_name(i, self.measured_hz[i]),
            })).collect::<Vec<_>>(),
            "unpaired_model": self.unpaired_model.iter().map(|&m| {
                let f = self.model_modes.iter().find(|r| r.index == m).map_or(0.0, |r| r.frequency_hz);
                json!({ "model_mode": m, "frequency_hz": f, "name": model_name(m, f) })
            }).collect::<Vec<_>>(),
            "model_elastic_hz": self.model_modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>(),
            "mac": self.mac,
        })
    }
}

/// How a measured mode is named in words: `measured mode 2 (23.3 Hz)`.
pub fn measured_name(i: usize, f_hz: f64) -> String {
    format!("measured mode {} ({f_hz:.4} Hz)", i + 1)
}

/// How a model mode is named in words: `model mode 7 (25.1 Hz)`.
pub fn model_name(index: usize, f_hz: f64) -> String {
    format!("model mode {index} ({f_hz:.4} Hz)")
}

/// Correlates a solved mode set of `model` (solved under the test's floor)
/// with a measured set.
pub fn correlate_modes(model: &Model, modes: &ModeSet, measured: &Measured) -> Correlation {
    let rows = sensor_rows(model, &measured.sensors);
    let elastic: Vec<(ModelModeRef, Vec<f64>)> = modes
        .elastic()
        .map(|m| {
            (
                ModelModeRef {
                    index: m.index,
                    frequency_hz: m.frequency_hz,
                },
                at_sensors(&rows, &m.shape),
            )
        })
        .collect();
    correlate_at_sensors(modes.floor.clone(), &elastic, measured)
}

/// Correlation from model shapes already read at the sensors.
pub fn correlate_at_sensors(
    floor: String,
    elastic: &[(ModelModeRef, Vec<f64>)],
    measured: &Measured,
) -> Correlation {
    let mac_m: Vec<Vec<f64>> = measured
        .modes
        .iter()
        .map(|mm| elastic.iter().map(|(_, s)| mac(&mm.shape, s)).collect())
        .collect();
    let assignment = max_assignment(&mac_m);
    let mut pairs = Vec::new();
    let mut unpaired_measured = Vec::new();
    let mut taken = vec![false; elastic.len()];
    for (i, a) in assignment.iter().enumerate() {
        let f_meas = measured.modes[i].frequency_hz;
        let Some(j) = *a else {
            unpaired_measured.push(i);
            continue;
        };
        let r = elastic[j].0;
        let mac = mac_m[i][j];
        let counted = mac >= MAC_COUNTED;
        if counted {
            taken[j] = true;
        } else {
            unpaired_measured.push(i);
        }
        pairs.push(Pair {
            measured: i,
            model_mode: r.index,
            measured_hz: f_meas,
            model_hz: r.frequency_hz,
            error_percent: 100.0 * (r.frequency_hz - f_meas) / f_meas,
            mac,
            counted,
        });
    }
    let gap = gap_of(&pairs, unpaired_measured.len());
    let (lo, hi) = measured
        .modes
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
            (lo.min(m.frequency_hz), hi.max(m.frequency_hz))
        });
    let unpaired_model = elastic
        .iter()
        .enumerate()
        .filter(|(j, (r, _))| !taken[*j] && r.frequency_hz >= lo && r.frequency_hz <= hi)
        .map(|(_, (r, _))| r.index)
        .collect();
    Correlation {
        floor,
        measured_hz: measured.modes.iter().map(|m| m.frequency_hz).collect(),
        model_modes: elastic.iter().map(|(r, _)| *r).collect(),
        mac: mac_m,
        pairs,
        gap,
        unpaired_measured,
        unpaired_model,
    }
}

/// The gap of a list of pairs; `unpaired` is passed through.
pub fn gap_of(pairs: &[Pair], unpaired: usize) -> Gap {
    let counted: Vec<&Pair> = pairs.iter().filter(|p| p.counted).collect();
    if counted.is_empty() {
        return Gap {
            freq_rel_rms: None,
            mac_mean: None,
            unpaired,
        };
    }
    let n = counted.len() as f64;
    let ms = counted
        .iter()
        .map(|p| ((p.model_hz - p.measured_hz) / p.measured_hz).powi(2))
        .sum::<f64>()
        / n;
    let mac_mean = counted.iter().map(|p| p.mac).sum::<f64>() / n;
    Gap {
        freq_rel_rms: Some(ms.sqrt()),
        mac_mean: Some(mac_mean),
        unpaired,
    }
}

/// Rows of the sensor map for a model (re-exported for callers that
/// correlate many variants of one model).
pub fn rows_for(model: &Model, measured: &Measured) -> Vec<SensorRow> {
    sensor_rows(model, &measured.sensors)
}

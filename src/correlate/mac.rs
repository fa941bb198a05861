//! The modal assurance criterion (spec §3):
//! `MAC(a, b) = |aᴴb|² / ((aᴴa)(bᴴb))`, 0 (orthogonal) to 1 (same shape up
//! to a complex scale). Measured shapes may be complex; model shapes are
//! real.

use nalgebra::Complex;

/// MAC of a complex measured shape and a real model shape (same length).
/// Zero when either is zero.
pub fn mac(measured: &[Complex<f64>], model: &[f64]) -> f64 {
    let mut cross = Complex::new(0.0, 0.0);
    let mut aa = 0.0;
    let mut bb = 0.0;
    for (a, &b) in measured.iter().zip(model) {
        cross += a.conj() * b;
        aa += a.norm_sqr();
        bb += b * b;
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (aa * bb)
}

/// MAC of two complex shapes.
pub fn mac_complex(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut cross = Complex::new(0.0, 0.0);
    let mut aa = 0.0;
    let mut bb = 0.0;
    for (x, y) in a.iter().zip(b) {
        cross += x.conj() * y;
        aa += x.norm_sqr();
        bb += y.norm_sqr();
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (aa * bb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_and_phase_do_not_matter() {
        let a = [1.0, -2.0, 0.5];
        let c: Vec<Complex<f64>> = a.iter().map(|&x| Complex::new(0.0, -3.0) * x).collect();
        assert!((mac(&c, &a) - 1.0).abs() < 1e-14);
        assert!(mac(&c, &[2.0, 1.0, 0.0]).abs() < 1e-14);
        assert!((mac_complex(&c, &c) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn complex_shape_against_real_is_below_one() {
        let c = [Complex::new(1.0, 0.0), Complex::new(0.0, 1.0)];
        assert!((mac(&c, &[1.0, 0.0]) - 0.5).abs() < 1e-14);
    }
}

/// Two measured modes whose shapes look alike at the test's sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlikeModes {
    /// First measured mode, 1-based.
    pub a: usize,
    /// Second measured mode, 1-based.
    pub b: usize,
    /// Their MAC with each other (auto-MAC), 0–1.
    pub mac: f64,
}

/// MAC above which two measured modes count as alike: the sensors cannot
/// tell them apart, so pairing by MAC between them is a guess.
pub const ALIKE_MAC: f64 = 0.9;

/// Pairs of measured modes whose auto-MAC reaches [`ALIKE_MAC`]: a test
/// whose sensors see several modes the same way (too few sensors, or all
/// along one direction) pairs them with the model's by chance.
pub fn alike_measured_modes(measured: &super::Measured) -> Vec<AlikeModes> {
    let m = &measured.modes;
    let mut out = Vec::new();
    for i in 0..m.len() {
        for j in i + 1..m.len() {
            let v = mac_complex(&m[i].shape, &m[j].shape);
            if v >= ALIKE_MAC {
                out.push(AlikeModes {
                    a: i + 1,
                    b: j + 1,
                    mac: v,
                });
            }
        }
    }
    out
}

/// The warning for the alike modes of `measured`, or `None` when its
/// sensors tell every pair of modes apart.
pub fn alike_warning_for(measured: &super::Measured) -> Option<String> {
    alike_warning(&alike_measured_modes(measured))
}

/// The warning printed for alike modes, or `None` when there are none.
pub fn alike_warning(alike: &[AlikeModes]) -> Option<String> {
    if alike.is_empty() {
        return None;
    }
    let list: Vec<String> = alike
        .iter()
        .take(6)
        .map(|p| format!("{} and {} (MAC {:.2})", p.a, p.b, p.mac))
        .collect();
    let more = alike.len().saturating_sub(6);
    Some(format!(
        "measured modes {}{} look alike at these sensors: pairing them with the model's modes by MAC is a guess, and so is the gap; sensors that move differently in them (other directions, other bodies) would tell them apart",
        list.join(", "),
        if more > 0 { format!(" and {more} more pairs") } else { String::new() }
    ))
}

#[cfg(test)]
mod alike_tests {
    use super::*;
    use crate::correlate::{Measured, MeasuredFloor, MeasuredMode};

    fn mode(f: f64, shape: &[f64]) -> MeasuredMode {
        MeasuredMode {
            frequency_hz: f,
            damping_ratio: None,
            shape: shape.iter().map(|&x| Complex::new(x, 0.0)).collect(),
        }
    }

    #[test]
    fn modes_seen_alike_are_named_and_distinct_ones_are_not() {
        let measured = Measured {
            name: "t".into(),
            floor: MeasuredFloor::AsModeled,
            sensors: Vec::new(),
            modes: vec![
                mode(10.0, &[1.0, 0.0, 0.0]),
                mode(12.0, &[0.0, 1.0, 0.0]),
                mode(15.0, &[-2.0, 0.1, 0.0]),
            ],
        };
        let alike = alike_measured_modes(&measured);
        assert_eq!(alike.len(), 1);
        assert_eq!((alike[0].a, alike[0].b), (1, 3));
        assert!(alike[0].mac > 0.99);
        let w = alike_warning(&alike).unwrap();
        assert!(w.contains("1 and 3"), "{w}");
        assert!(alike_warning(&[]).is_none());
    }
}

//! Model shapes at the sensors (spec §3): sensor `k` on body `b` reads
//! `φ_k = d_k · (u_b + r_b × (p_k − c_b))` = `d_k · u_b + (s_k × d_k) · r_b`
//! with `s_k = p_k − c_b`, so each sensor is one row of a sparse map from
//! the model's generalised coordinates to the measured degrees of freedom.

use nalgebra::Vector3;

use super::measured::Sensor;
use crate::model::Model;

/// One sensor as a row of the map `φ_sensors = S q`: the body it reads and
/// its six coefficients on `[ux, uy, uz (m), rx, ry, rz (rad)]` of that
/// body (dimensionless and m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRow {
    /// Body index.
    pub body: usize,
    /// Coefficients on the body's six coordinates.
    pub coefficients: [f64; 6],
}

/// The rows of all sensors for a model (centres of mass from that model).
pub fn sensor_rows(model: &Model, sensors: &[Sensor]) -> Vec<SensorRow> {
    sensors
        .iter()
        .map(|s| {
            let com = model.bodies.get(s.body).map_or(Vector3::zeros(), |b| b.com);
            let arm = s.point - com;
            let rot = arm.cross(&s.direction);
            let d = s.direction;
            SensorRow {
                body: s.body,
                coefficients: [d.x, d.y, d.z, rot.x, rot.y, rot.z],
            }
        })
        .collect()
}

/// A model shape (six coordinates per body) read at the sensors.
pub fn at_sensors(rows: &[SensorRow], shape: &[f64]) -> Vec<f64> {
    rows.iter()
        .map(|r| {
            let q = &shape[6 * r.body..6 * r.body + 6];
            r.coefficients.iter().zip(q).map(|(c, x)| c * x).sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model;

    #[test]
    fn rotation_about_z_is_read_by_a_sensor_off_the_axis() {
        let text = r#"{"format":"modescope-model/1","bodies":[{"name":"t","mass":1,"com":[0,0,0],"inertia":[1,1,1]}]}"#;
        let m = model::parse(text, "m").unwrap().model;
        let s = Sensor {
            name: "y".into(),
            body: 0,
            point: Vector3::new(2.0, 0.0, 0.0),
            direction: Vector3::y(),
        };
        let rows = sensor_rows(&m, &[s]);
        // r = rz: point (2, 0, 0) moves by r × s = (0, 2, 0) per unit rz.
        let v = at_sensors(&rows, &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        assert!((v[0] - 2.0).abs() < 1e-15);
        let v = at_sensors(&rows, &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((v[0] - 1.0).abs() < 1e-15);
    }
}

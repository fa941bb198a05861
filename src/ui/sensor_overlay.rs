//! A measured mode drawn at its sensors over the model's paired mode: at
//! every measured point an arrow from its rest position to where the test
//! says it moves (orange), and a ring where the model says the same point
//! moves (blue). Where the two agree the arrow ends in the ring.
//!
//! The measured shape has an arbitrary scale and sign (spec §2), so it is
//! first scaled onto the model's shape at the sensors by the complex factor
//! that fits it best, `α = φₘᴴ φₐ / φₘᴴ φₘ`; then both are drawn with the
//! display scale of the animated bodies. Sensors at one point (a triaxial
//! accelerometer) give that point's 3D motion by least squares over their
//! directions; a lone uniaxial sensor gives the motion along its direction.

use egui::{Color32, Painter, Pos2, Rect, Stroke};
use nalgebra::{Complex, DMatrix, DVector, Vector3};

use crate::correlate::sensors::{at_sensors, sensor_rows};
use crate::correlate::Measured;
use crate::model::Model;
use crate::render::renderer::project_point;
use crate::render::{Camera, Scene};

/// One measured point: where it is and how test and model move it.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorPoint {
    /// Position at rest, m (global).
    pub rest: Vector3<f64>,
    /// Measured motion, scaled onto the model mode (complex: its phase
    /// shows a mode that is not real), in the units of the model shape.
    pub measured: Vector3<Complex<f64>>,
    /// The model mode's motion of the same point, same units.
    pub model: Vector3<f64>,
}

/// The points of measured mode `mode` (0-based) beside the model shape
/// `shape` (six entries per body of `model`).
pub fn sensor_points(
    model: &Model,
    measured: &Measured,
    mode: usize,
    shape: &[f64],
) -> Vec<SensorPoint> {
    let Some(mm) = measured.modes.get(mode) else {
        return Vec::new();
    };
    if shape.len() != 6 * model.bodies.len() {
        return Vec::new();
    }
    let rows = sensor_rows(model, &measured.sensors);
    let analytic = at_sensors(&rows, shape);
    let num: Complex<f64> = mm
        .shape
        .iter()
        .zip(&analytic)
        .map(|(m, a)| m.conj() * *a)
        .sum();
    let den: f64 = mm.shape.iter().map(|m| m.norm_sqr()).sum();
    let alpha = if den > 0.0 {
        num / den
    } else {
        Complex::new(0.0, 0.0)
    };
    let mut groups: Vec<(usize, Vector3<f64>, Vec<usize>)> = Vec::new();
    for (i, s) in measured.sensors.iter().enumerate() {
        let key = |p: &Vector3<f64>| (p - s.point).norm() < 1e-6;
        match groups.iter_mut().find(|(b, p, _)| *b == s.body && key(p)) {
            Some(g) => g.2.push(i),
            None => groups.push((s.body, s.point, vec![i])),
        }
    }
    groups
        .into_iter()
        .map(|(body, rest, members)| {
            let d = DMatrix::from_fn(members.len(), 3, |r, c| {
                let dir = measured.sensors[members[r]].direction;
                dir[c]
            });
            let v = |part: fn(&Complex<f64>) -> f64| {
                DVector::from_iterator(
                    members.len(),
                    members.iter().map(|&i| part(&(alpha * mm.shape[i]))),
                )
            };
            let solve = |rhs: DVector<f64>| -> Vector3<f64> {
                d.clone()
                    .pseudo_inverse(1e-9)
                    .map(|p| p * rhs)
                    .map_or(Vector3::zeros(), |u| Vector3::new(u[0], u[1], u[2]))
            };
            let re = solve(v(|c| c.re));
            let im = solve(v(|c| c.im));
            let q = &shape[6 * body..6 * body + 6];
            let u = Vector3::new(q[0], q[1], q[2]);
            let r = Vector3::new(q[3], q[4], q[5]);
            let model_motion = u + r.cross(&(rest - model.bodies[body].com));
            SensorPoint {
                rest,
                measured: re.zip_map(&im, Complex::new),
                model: model_motion,
            }
        })
        .collect()
}

/// The measured and model displacement of a point at display phase
/// `phase` (0..1) with `scale` metres per shape unit.
pub fn displaced(p: &SensorPoint, scale: f64, phase: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (s, c) = (std::f64::consts::TAU * phase).sin_cos();
    let meas = p.measured.map(|z| z.re * c - z.im * s) * scale;
    (p.rest + meas, p.rest + p.model * (scale * c))
}

/// Draws the points into the view rectangle.
pub fn draw(
    painter: &Painter,
    rect: Rect,
    scene: &Scene,
    camera: &Camera,
    points: &[SensorPoint],
    scale: f64,
    phase: f64,
) {
    let size = [rect.width(), rect.height()];
    let to_screen = |p: Vector3<f64>| {
        project_point(
            scene,
            camera,
            size,
            glam::Vec3::new(p.x as f32, p.y as f32, p.z as f32),
        )
        .map(|[x, y]| Pos2::new(rect.left() + x, rect.top() + y))
    };
    let orange = Color32::from_rgb(235, 110, 0);
    let blue = Color32::from_rgb(20, 90, 200);
    for p in points {
        let (meas, model) = displaced(p, scale, phase);
        let (Some(r), Some(m), Some(a)) = (to_screen(p.rest), to_screen(meas), to_screen(model))
        else {
            continue;
        };
        painter.circle_filled(r, 2.0, Color32::from_gray(90));
        painter.circle_stroke(a, 5.0, Stroke::new(1.5, blue));
        painter.arrow(r, m - r, Stroke::new(2.0, orange));
        painter.circle_filled(m, 3.0, orange);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::correlate::{MeasuredFloor, MeasuredMode, Sensor};

    fn one_body() -> Model {
        let text = r#"{"format":"modescope-model/1","bodies":[
            {"name":"b","mass":10,"com":[0,0,0],"inertia":[1,1,1]}],
          "connections":[{"name":"c","bodies":["b","ground"],"point":[0,0,0],
            "stiffness":{"diagonal":[1e5,1e5,1e5,1e3,1e3,1e3]}}]}"#;
        crate::model::parse(text, "m").unwrap().model
    }

    #[test]
    fn a_triaxial_sensor_recovers_the_model_motion_at_any_scale_and_sign() {
        let model = one_body();
        // Translation x plus rotation about z: a point at (0, 1, 0) moves in −x too.
        let shape = [1.0, 0.0, 0.0, 0.0, 0.0, 0.5];
        let p = Vector3::new(0.0, 1.0, 0.0);
        let dirs = [Vector3::x(), Vector3::new(0.6, 0.8, 0.0), Vector3::z()];
        let sensors: Vec<Sensor> = dirs
            .iter()
            .enumerate()
            .map(|(i, d)| Sensor {
                name: format!("s{i}"),
                body: 0,
                point: p,
                direction: *d,
            })
            .collect();
        // The motion of p is (1 − 0.5, 0, 0) = (0.5, 0, 0); the sensors read it
        // times −3i (any scale and phase).
        let reading = |d: &Vector3<f64>| Complex::new(0.0, -3.0) * (0.5 * d.x);
        let measured = Measured {
            name: "t".into(),
            floor: MeasuredFloor::AsModeled,
            modes: vec![MeasuredMode {
                frequency_hz: 10.0,
                damping_ratio: None,
                shape: dirs.iter().map(reading).collect(),
            }],
            sensors,
        };
        let pts = sensor_points(&model, &measured, 0, &shape);
        assert_eq!(pts.len(), 1);
        let m = &pts[0];
        assert!((m.model - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-12);
        for k in 0..3 {
            assert!((m.measured[k] - Complex::new(m.model[k], 0.0)).norm() < 1e-9);
        }
        let (a, b) = displaced(m, 0.1, 0.3);
        assert!((a - b).norm() < 1e-9);
    }
}

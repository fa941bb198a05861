//! Building a [`UffFile`] from plain data (nodes, trace lines, mode shapes,
//! functions), for export. Built files are SI with global DOFs.

use nalgebra::Complex;

use super::error::UffError;
use super::model::{
    AxisInfo, DofRef, Function, Header, ModeShape, Node, NodeValues, Precision, Spacing, TraceLine,
    UffFile, IDENTITY,
};
use super::units::Units;

impl UffFile {
    /// An empty file with a 151 header naming `model_name` and SI units (164).
    pub fn new(model_name: &str) -> Self {
        UffFile {
            source: model_name.to_string(),
            header: Some(Header {
                model_name: model_name.to_string(),
                description: "NONE".to_string(),
                db_program: "modescope".to_string(),
                db_created: String::new(),
                db_saved: String::new(),
                uff_program: "modescope".to_string(),
                uff_written: String::new(),
            }),
            units: Some(Units::si()),
            ..UffFile::default()
        }
    }

    /// Adds a node at a global position (m) with global DOF directions.
    pub fn add_node(&mut self, id: i64, position_m: [f64; 3]) -> &mut Self {
        self.nodes.push(Node {
            id,
            coord_system: 0,
            displacement_cs: 0,
            color: 0,
            position_m,
            displacement_axes: IDENTITY,
        });
        self
    }

    /// Adds a trace line through node labels (0 lifts the pen).
    pub fn add_trace_line(&mut self, id: i64, description: &str, nodes: &[i64]) -> &mut Self {
        self.trace_lines.push(TraceLine {
            id,
            color: 0,
            description: description.to_string(),
            nodes: nodes.to_vec(),
        });
        self
    }

    fn check(values_len: &[(i64, usize)], dof_per_node: usize) -> Result<(), UffError> {
        if dof_per_node != 3 && dof_per_node != 6 {
            return Err(UffError::Invalid(format!(
                "{dof_per_node} DOFs per node: expected 3 or 6"
            )));
        }
        for &(node, n) in values_len {
            if n != dof_per_node {
                return Err(UffError::Invalid(format!(
                    "node {node}: {n} values for {dof_per_node} DOFs per node"
                )));
            }
        }
        Ok(())
    }

    fn mode_template(&self, analysis_type: i64, dof_per_node: usize) -> ModeShape {
        let mode_number = self.mode_shapes.len() as i64 + 1;
        ModeShape {
            id_lines: [
                format!("mode {mode_number}"),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
            ],
            model_type: 1,
            analysis_type,
            data_characteristic: if dof_per_node == 6 { 3 } else { 2 },
            specific_data_type: 8,
            load_case: 1,
            mode_number,
            frequency_hz: 0.0,
            damping_ratio: 0.0,
            hysteretic_damping: 0.0,
            modal_mass: None,
            eigenvalue: None,
            modal_a: None,
            modal_b: None,
            other_reals: Vec::new(),
            dof_per_node,
            values: Vec::new(),
        }
    }

    /// Adds a real normal mode (dataset 55, analysis type 2): frequency in Hz,
    /// viscous damping ratio, optional modal mass in kg, and per node its
    /// `dof_per_node` (3 or 6) global displacement values (m, rad).
    pub fn add_real_mode(
        &mut self,
        frequency_hz: f64,
        damping_ratio: f64,
        modal_mass_kg: Option<f64>,
        dof_per_node: usize,
        values: &[(i64, Vec<f64>)],
    ) -> Result<&mut Self, UffError> {
        let lens: Vec<(i64, usize)> = values.iter().map(|(n, v)| (*n, v.len())).collect();
        Self::check(&lens, dof_per_node)?;
        let mut m = self.mode_template(2, dof_per_node);
        m.frequency_hz = frequency_hz;
        m.damping_ratio = damping_ratio;
        m.modal_mass = modal_mass_kg;
        m.values = values
            .iter()
            .map(|(node, v)| NodeValues {
                node: *node,
                re: v.clone(),
                im: None,
            })
            .collect();
        self.mode_shapes.push(m);
        Ok(self)
    }

    /// Adds a complex mode (dataset 55, analysis type 3) with eigenvalue
    /// λ = −ζω + iω√(1−ζ²), ω = 2π·`frequency_hz`, and complex global values per node.
    pub fn add_complex_mode(
        &mut self,
        frequency_hz: f64,
        damping_ratio: f64,
        dof_per_node: usize,
        values: &[(i64, Vec<Complex<f64>>)],
    ) -> Result<&mut Self, UffError> {
        let lens: Vec<(i64, usize)> = values.iter().map(|(n, v)| (*n, v.len())).collect();
        Self::check(&lens, dof_per_node)?;
        let mut m = self.mode_template(3, dof_per_node);
        let w = 2.0 * std::f64::consts::PI * frequency_hz;
        let z = damping_ratio;
        m.frequency_hz = frequency_hz;
        m.damping_ratio = damping_ratio;
        m.eigenvalue = Some(Complex::new(-z * w, w * (1.0 - z * z).max(0.0).sqrt()));
        m.modal_a = Some(Complex::new(0.0, 0.0));
        m.modal_b = Some(Complex::new(0.0, 0.0));
        m.values = values
            .iter()
            .map(|(node, v)| NodeValues {
                node: *node,
                re: v.iter().map(|c| c.re).collect(),
                im: Some(v.iter().map(|c| c.im).collect()),
            })
            .collect();
        self.mode_shapes.push(m);
        Ok(self)
    }

    /// Adds a function (dataset 58).
    pub fn add_function(&mut self, f: Function) -> &mut Self {
        self.functions.push(f);
        self
    }
}

fn axis(specific_data_type: i64, label: &str, units_label: &str) -> AxisInfo {
    AxisInfo {
        specific_data_type,
        label: label.to_string(),
        units_label: units_label.to_string(),
        ..AxisInfo::default()
    }
}

impl Function {
    /// A frequency response function (type 4), double precision, evenly
    /// spaced from `f_min_hz` by `df_hz`: response (node, direction) over
    /// reference (node, direction); `ordinate` and `denominator` give the
    /// specific data types (e.g. 12 acceleration over 13 force).
    #[expect(
        clippy::too_many_arguments,
        reason = "plain-data constructor mirroring record 6 and 7"
    )]
    pub fn frf(
        response: (i64, i64),
        reference: (i64, i64),
        f_min_hz: f64,
        df_hz: f64,
        values: &[Complex<f64>],
        ordinate: i64,
        denominator: i64,
        units_label: &str,
    ) -> Function {
        let n = values.len();
        Function {
            id_lines: [
                "FRF".into(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
            ],
            function_type: 4,
            function_id: 0,
            version: 0,
            load_case: 0,
            response: DofRef {
                entity: "NONE".into(),
                node: response.0,
                direction: response.1,
            },
            reference: DofRef {
                entity: "NONE".into(),
                node: reference.0,
                direction: reference.1,
            },
            precision: Precision::Double,
            spacing: Spacing::Even {
                min: f_min_hz,
                increment: df_hz,
            },
            z_axis_value: 0.0,
            abscissa_axis: axis(18, "Frequency", "Hz"),
            ordinate_axis: axis(ordinate, "Response", units_label),
            denominator_axis: axis(denominator, "Reference", "NONE"),
            z_axis: axis(0, "NONE", "NONE"),
            x: (0..n).map(|i| f_min_hz + i as f64 * df_hz).collect(),
            re: values.iter().map(|c| c.re).collect(),
            im: Some(values.iter().map(|c| c.im).collect()),
            binary_little_endian: None,
        }
    }

    /// A real function at one DOF with explicit (uneven) abscissa values,
    /// double precision: `function_type` (1 time response, 6 coherence, 9
    /// PSD, ...), abscissa and ordinate specific data types and labels.
    pub fn real_uneven(
        function_type: i64,
        response: (i64, i64),
        x: Vec<f64>,
        y: Vec<f64>,
        abscissa: (i64, &str),
        ordinate: (i64, &str),
    ) -> Function {
        let mut f = Function::frf(response, (0, 0), 0.0, 0.0, &[], ordinate.0, 0, ordinate.1);
        f.id_lines[0] = super::model::function_type_name(function_type).to_string();
        f.function_type = function_type;
        f.spacing = Spacing::Uneven;
        f.abscissa_axis = axis(abscissa.0, "NONE", abscissa.1);
        f.denominator_axis = axis(0, "NONE", "NONE");
        f.x = x;
        f.re = y;
        f.im = None;
        f
    }
}

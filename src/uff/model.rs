//! The data model of a read (or built) UFF file. Everything is in SI units
//! (m, N, kg, s, Hz, rad) and positions are in the global frame; the unit
//! factors of the file's dataset 164 are kept in [`Units`] so that a file can
//! be written back in its own units.

use nalgebra::Complex;

use super::coords::CoordinateSystem;
use super::units::Units;

/// A whole UFF file, read by [`super::read_file`] or built with
/// [`UffFile::new`] and the `add_*` methods.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UffFile {
    /// Name the file was read from (or the name given to `read_bytes`).
    pub source: String,
    /// Dataset 151, if present.
    pub header: Option<Header>,
    /// Dataset 164, if present. Values in this struct are already SI; these
    /// are the factors the file used (SI = file value / factor).
    pub units: Option<Units>,
    /// Coordinate systems from datasets 18 and 2420, resolved to the global frame.
    pub coordinate_systems: Vec<CoordinateSystem>,
    /// Nodes from datasets 15 and 2411, positions global, in m.
    pub nodes: Vec<Node>,
    /// Trace lines (dataset 82).
    pub trace_lines: Vec<TraceLine>,
    /// Mode shapes and other data at nodes (dataset 55).
    pub mode_shapes: Vec<ModeShape>,
    /// Functions at nodal DOFs (datasets 58 and 58b).
    pub functions: Vec<Function>,
    /// Every dataset met in the file, in order, skipped ones included.
    pub datasets: Vec<DatasetInfo>,
    /// Things the reader skipped or repaired, one sentence each.
    pub notes: Vec<String>,
}

/// Where one dataset was found in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DatasetInfo {
    /// Dataset number (15, 55, 58, 2412, ...).
    pub number: u32,
    /// True for the binary 58b variant.
    pub binary: bool,
    /// 1-based line of the dataset's opening `-1`.
    pub line: usize,
}

/// Dataset 151: the file header, record by record (text kept as written).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Header {
    /// Record 1: model file name.
    pub model_name: String,
    /// Record 2: model file description.
    pub description: String,
    /// Record 3: program which created the database.
    pub db_program: String,
    /// Record 4: date/time the database was created, version fields, file type.
    pub db_created: String,
    /// Record 5: date/time the database was last saved.
    pub db_saved: String,
    /// Record 6: program which wrote the universal file.
    pub uff_program: String,
    /// Record 7: date/time the universal file was written.
    pub uff_written: String,
}

/// A node (datasets 15 and 2411).
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node label.
    pub id: i64,
    /// Coordinate system the file defined the position in (0 = global). The
    /// writer writes global positions with definition system 0.
    pub coord_system: i64,
    /// Coordinate system of the node's displacement DOFs (0 = global):
    /// mode-shape values and function directions at this node refer to it.
    pub displacement_cs: i64,
    /// Display colour number.
    pub color: i64,
    /// Position in the global frame, m.
    pub position_m: [f64; 3],
    /// Unit vectors of the displacement system's local x, y, z axes at this
    /// node, in the global frame (rows). Identity for global DOFs.
    pub displacement_axes: [[f64; 3]; 3],
}

/// The identity 3×3 matrix (global axes).
pub const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A trace line (dataset 82): a polyline through nodes for display.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceLine {
    /// Trace line number.
    pub id: i64,
    /// Colour number.
    pub color: i64,
    /// Identification text.
    pub description: String,
    /// Node labels in drawing order; 0 lifts the pen (starts a new polyline).
    pub nodes: Vec<i64>,
}

/// The values of one node in a [`ModeShape`].
#[derive(Debug, Clone, PartialEq)]
pub struct NodeValues {
    /// Node label.
    pub node: i64,
    /// Real parts, one per DOF (x, y, z translations then x, y, z rotations),
    /// in the node's displacement system; translations in m (for
    /// displacement shapes; m/s and m/s² for velocity/acceleration), rotations in rad.
    pub re: Vec<f64>,
    /// Imaginary parts, for complex shapes.
    pub im: Option<Vec<f64>>,
}

/// One dataset 55: a mode shape (normal or complex) or other data at nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    /// ID lines 1 to 5.
    pub id_lines: [String; 5],
    /// Model type (0 unknown, 1 structural, 2 heat transfer, 3 fluid flow).
    pub model_type: i64,
    /// Analysis type: 1 static, 2 normal mode, 3 complex eigenvalue 1st
    /// order, 4 transient, 5 frequency response, 6 buckling, 7 complex 2nd order.
    pub analysis_type: i64,
    /// Data characteristic: 1 scalar, 2 3-DOF translation, 3 6-DOF translation
    /// and rotation, 4/5 tensors.
    pub data_characteristic: i64,
    /// Specific data type (8 displacement, 11 velocity, 12 acceleration, ...).
    pub specific_data_type: i64,
    /// Load case number.
    pub load_case: i64,
    /// Mode number (frequency / time step number for types 4 and 5).
    pub mode_number: i64,
    /// Natural frequency, Hz (for complex modes |λ|/2π; for type 5 the
    /// excitation frequency; 0 when the analysis type has none).
    pub frequency_hz: f64,
    /// Viscous damping ratio ζ (for complex modes −Re λ / |λ|), dimensionless.
    pub damping_ratio: f64,
    /// Hysteretic (structural) damping ratio of a normal mode, dimensionless.
    pub hysteretic_damping: f64,
    /// Modal mass, kg (normal modes; `None` when the file gives 0).
    pub modal_mass: Option<f64>,
    /// Complex eigenvalue λ, rad/s (analysis types 3 and 7).
    pub eigenvalue: Option<Complex<f64>>,
    /// Modal A (complex modes), as in the file.
    pub modal_a: Option<Complex<f64>>,
    /// Modal B (complex modes), as in the file.
    pub modal_b: Option<Complex<f64>>,
    /// Record 8 of analysis types without a named meaning (1 static, 4
    /// transient time in s, 6 buckling eigenvalue), as in the file.
    pub other_reals: Vec<f64>,
    /// DOFs per node (3 or 6; 1 for scalar data).
    pub dof_per_node: usize,
    /// Values node by node.
    pub values: Vec<NodeValues>,
}

/// A response or reference DOF of a function (dataset 58 record 6).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DofRef {
    /// Entity name ("NONE" if unused).
    pub entity: String,
    /// Node label.
    pub node: i64,
    /// Direction: 0 scalar, ±1..±3 X/Y/Z translation, ±4..±6 X/Y/Z rotation,
    /// in the node's displacement system.
    pub direction: i64,
}

/// Axis description of a function (dataset 58 records 8 to 11).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisInfo {
    /// Specific data type (17 time, 18 frequency, 8 displacement, 12
    /// acceleration, 13 excitation force, ...).
    pub specific_data_type: i64,
    /// Length units exponent.
    pub length_exp: i64,
    /// Force units exponent.
    pub force_exp: i64,
    /// Temperature units exponent.
    pub temperature_exp: i64,
    /// Axis label.
    pub label: String,
    /// Axis units label, as written (the values are SI, the label is not changed).
    pub units_label: String,
}

/// Abscissa spacing of a function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spacing {
    /// Evenly spaced: x = min + i · increment (s, Hz, ...).
    Even {
        /// First abscissa value.
        min: f64,
        /// Step between values.
        increment: f64,
    },
    /// Abscissa values stored with every point.
    Uneven,
}

/// Precision of the ordinate as stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// 4-byte reals (ASCII `E13.5`).
    Single,
    /// 8-byte reals (ASCII `E20.12`).
    Double,
}

/// One dataset 58 / 58b: a function at nodal DOFs (FRF, coherence, time
/// data, PSD, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// ID lines 1 to 5 (1: description, 3: date and time).
    pub id_lines: [String; 5],
    /// Function type: 0 general, 1 time response, 2 auto spectrum, 3 cross
    /// spectrum, 4 FRF, 5 transmissibility, 6 coherence, 9 PSD, ... (see
    /// [`function_type_name`]).
    pub function_type: i64,
    /// Function identification number.
    pub function_id: i64,
    /// Version or sequence number.
    pub version: i64,
    /// Load case identification number (0: single point excitation).
    pub load_case: i64,
    /// Response DOF.
    pub response: DofRef,
    /// Reference (excitation) DOF.
    pub reference: DofRef,
    /// Precision the ordinate was stored with.
    pub precision: Precision,
    /// Abscissa spacing.
    pub spacing: Spacing,
    /// Z-axis value (0 if unused).
    pub z_axis_value: f64,
    /// Abscissa characteristics (record 8).
    pub abscissa_axis: AxisInfo,
    /// Ordinate (numerator) characteristics (record 9).
    pub ordinate_axis: AxisInfo,
    /// Ordinate denominator characteristics (record 10).
    pub denominator_axis: AxisInfo,
    /// Z-axis characteristics (record 11).
    pub z_axis: AxisInfo,
    /// Abscissa values, one per point, SI (s, Hz, ...).
    pub x: Vec<f64>,
    /// Ordinate real parts, SI.
    pub re: Vec<f64>,
    /// Ordinate imaginary parts, for complex data.
    pub im: Option<Vec<f64>>,
    /// Byte order of the 58b binary block it was read from (`Some(true)`
    /// little endian), `None` for ASCII.
    pub binary_little_endian: Option<bool>,
}

/// Name of a dataset 58 function type number.
pub fn function_type_name(t: i64) -> &'static str {
    const NAMES: [&str; 28] = [
        "general",
        "time response",
        "auto spectrum",
        "cross spectrum",
        "frequency response function",
        "transmissibility",
        "coherence",
        "auto correlation",
        "cross correlation",
        "power spectral density",
        "energy spectral density",
        "probability density function",
        "spectrum",
        "cumulative frequency distribution",
        "peaks valley",
        "stress/cycles",
        "strain/cycles",
        "orbit",
        "mode indicator function",
        "force pattern",
        "partial power",
        "partial coherence",
        "eigenvalue",
        "eigenvector",
        "shock response spectrum",
        "finite impulse response filter",
        "multiple coherence",
        "order function",
    ];
    usize::try_from(t)
        .ok()
        .and_then(|i| NAMES.get(i))
        .copied()
        .unwrap_or("unknown")
}

impl ModeShape {
    /// True when the shape carries imaginary parts.
    pub fn is_complex(&self) -> bool {
        self.values.iter().any(|v| v.im.is_some())
    }

    /// The values at `node`, if the shape has that node.
    pub fn node_values(&self, node: i64) -> Option<&NodeValues> {
        self.values.iter().find(|v| v.node == node)
    }

    /// Value of local DOF `dof` (1..=dof_per_node) at `node`, in the node's
    /// displacement system, without any transform.
    pub fn local_value(&self, node: i64, dof: usize) -> Option<Complex<f64>> {
        let v = self.node_values(node)?;
        let i = dof.checked_sub(1)?;
        let re = *v.re.get(i)?;
        let im =
            v.im.as_ref()
                .and_then(|im| im.get(i).copied())
                .unwrap_or(0.0);
        Some(Complex::new(re, im))
    }
}

impl Function {
    /// True for complex ordinates.
    pub fn is_complex(&self) -> bool {
        self.im.is_some()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.re.len()
    }

    /// True when the function holds no point.
    pub fn is_empty(&self) -> bool {
        self.re.is_empty()
    }

    /// Ordinate at point `i` as a complex number (imaginary part 0 for real data).
    pub fn value(&self, i: usize) -> Option<Complex<f64>> {
        let re = *self.re.get(i)?;
        let im = self
            .im
            .as_ref()
            .map_or(Some(0.0), |im| im.get(i).copied())?;
        Some(Complex::new(re, im))
    }
}

/// Rotates a local vector into the global frame: `Σ local_i · axes[i]`.
pub(crate) fn to_global(axes: &[[f64; 3]; 3], local: [f64; 3]) -> [f64; 3] {
    let mut g = [0.0; 3];
    for (i, axis) in axes.iter().enumerate() {
        for k in 0..3 {
            g[k] += local[i] * axis[k];
        }
    }
    g
}

impl UffFile {
    /// The node with label `id` (the last one, if the file repeats it).
    pub fn node(&self, id: i64) -> Option<&Node> {
        self.nodes.iter().rev().find(|n| n.id == id)
    }

    /// Unit vector, global frame, of a UFF direction (±1..±3 translations,
    /// ±4..±6 rotations about X, Y, Z; negative: opposite sense) at `node`.
    /// Rotations give the rotation axis. `None` for direction 0 or |d| > 6
    /// or an unknown node.
    pub fn direction_vector(&self, node: i64, direction: i64) -> Option<[f64; 3]> {
        let n = self.node(node)?;
        let k = direction.unsigned_abs();
        if !(1..=6).contains(&k) {
            return None;
        }
        let axis = n.displacement_axes[((k - 1) % 3) as usize];
        let s = direction.signum() as f64;
        Some([s * axis[0], s * axis[1], s * axis[2]])
    }

    /// Global translation (`rotation == false`, DOFs 1–3) or rotation
    /// (DOFs 4–6) vector of `mode` at `node`: the local DOFs rotated out of
    /// the node's displacement system. Missing rotations give `None`.
    pub fn mode_vector_global(
        &self,
        mode: &ModeShape,
        node: i64,
        rotation: bool,
    ) -> Option<[Complex<f64>; 3]> {
        let off = if rotation { 3 } else { 0 };
        let v = mode.node_values(node)?;
        if v.re.len() < off + 3 {
            return None;
        }
        let axes = self.node(node).map_or(IDENTITY, |n| n.displacement_axes);
        let re: [f64; 3] = [v.re[off], v.re[off + 1], v.re[off + 2]];
        let im: [f64; 3] = match &v.im {
            Some(im) if im.len() >= off + 3 => [im[off], im[off + 1], im[off + 2]],
            _ => [0.0; 3],
        };
        let gr = to_global(&axes, re);
        let gi = to_global(&axes, im);
        Some([0, 1, 2].map(|k| Complex::new(gr[k], gi[k])))
    }

    /// Value of `mode` at `node` along a global direction (1..3 translations
    /// X, Y, Z; 4..6 rotations; negative for the opposite sense), after the
    /// node's displacement-system transform. SI units.
    pub fn mode_value_global(
        &self,
        mode: &ModeShape,
        node: i64,
        direction: i64,
    ) -> Option<Complex<f64>> {
        let k = direction.unsigned_abs();
        if !(1..=6).contains(&k) {
            return None;
        }
        let vec = self.mode_vector_global(mode, node, k > 3)?;
        let c = vec[((k - 1) % 3) as usize];
        Some(if direction < 0 { -c } else { c })
    }
}

//! Dataset 164 (units) and the conversion of a whole file between its own
//! units and SI. UFF gives factors such that SI = file value / factor; a
//! quantity with length exponent `l`, force exponent `f` and temperature
//! exponent `t` converts with `len^l · force^f · temp^t`. Temperature
//! offsets are not applied (no absolute temperatures are read).

use super::model::{AxisInfo, Function, UffFile};

/// Dataset 164: the unit system of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    /// Units code (1 SI m/N, 2 BG ft/lbf, 3 MG m/kgf, 4 BA ft/poundal, 5 MM
    /// mm/mN, 6 CM cm/cN, 7 IN in/lbf, 8 GM mm/kgf, 9 user defined, 10 MN mm/N).
    pub code: i64,
    /// Units description as written.
    pub description: String,
    /// Temperature mode (1 absolute, 2 relative; 0 when not written).
    pub temperature_mode: i64,
    /// Length factor: SI length = file length / factor (1000 for mm).
    pub length_factor: f64,
    /// Force factor: SI force = file force / factor (1000 for mN).
    pub force_factor: f64,
    /// Temperature factor (SI temperature difference = file / factor).
    pub temperature_factor: f64,
    /// Temperature offset, recorded, not applied.
    pub temperature_offset: f64,
}

impl Units {
    /// The SI system: m, N, K, all factors 1.
    pub fn si() -> Self {
        Units {
            code: 1,
            description: "SI".to_string(),
            temperature_mode: 2,
            length_factor: 1.0,
            force_factor: 1.0,
            temperature_factor: 1.0,
            temperature_offset: 273.15,
        }
    }

    /// True when no conversion is needed.
    pub fn is_si(&self) -> bool {
        self.length_factor == 1.0 && self.force_factor == 1.0 && self.temperature_factor == 1.0
    }

    /// Factor `F` with SI = file / F for a quantity of the given exponents.
    pub fn factor(&self, length_exp: i64, force_exp: i64, temperature_exp: i64) -> f64 {
        let p = |b: f64, e: i64| b.powi(e.clamp(-64, 64) as i32);
        p(self.length_factor, length_exp)
            * p(self.force_factor, force_exp)
            * p(self.temperature_factor, temperature_exp)
    }
}

/// Units exponents (length, force, temperature) of a UFF specific data type,
/// for a translational or rotational direction; `None` for types whose
/// exponents the format does not fix (1 general uses the written ones).
pub fn exponents(specific_data_type: i64, rotational: bool) -> Option<(i64, i64, i64)> {
    let (t, r) = match specific_data_type {
        0 | 3 | 17 | 18 | 19 | 20 => ((0, 0, 0), (0, 0, 0)),
        2 | 15 => ((-2, 1, 0), (-1, 1, 0)),
        5 => ((0, 0, 1), (0, 0, 1)),
        6 => ((1, 1, 0), (1, 1, 0)),
        8 | 11 | 12 => ((1, 0, 0), (0, 0, 0)),
        9 | 13 => ((0, 1, 0), (1, 1, 0)),
        16 => ((-1, 1, 0), (1, 1, 0)),
        _ => return None,
    };
    Some(if rotational { r } else { t })
}

fn axis_exponents(axis: &AxisInfo, direction: i64) -> (i64, i64, i64) {
    let rot = direction.unsigned_abs() > 3;
    if axis.specific_data_type == 1 {
        return (axis.length_exp, axis.force_exp, axis.temperature_exp);
    }
    exponents(axis.specific_data_type, rot).unwrap_or((
        axis.length_exp,
        axis.force_exp,
        axis.temperature_exp,
    ))
}

/// Factor with SI = file / factor for a function's ordinate
/// (numerator over denominator).
fn ordinate_factor(units: &Units, f: &Function) -> f64 {
    let (nl, nf, nt) = axis_exponents(&f.ordinate_axis, f.response.direction);
    let (dl, df, dt) = if f.denominator_axis.specific_data_type == 0 {
        (0, 0, 0)
    } else {
        axis_exponents(&f.denominator_axis, f.reference.direction)
    };
    units.factor(nl - dl, nf - df, nt - dt)
}

/// Divides (`to_si`) or multiplies the values of mode shapes and functions
/// by their units factors. Geometry (nodes, coordinate systems) is converted
/// by the coordinate module on reading and by the writer on writing.
pub(crate) fn scale_data(file: &mut UffFile, units: &Units, to_si: bool, notes: &mut Vec<String>) {
    if units.is_si() {
        return;
    }
    let apply = |v: &mut f64, factor: f64| {
        if to_si {
            *v /= factor;
        } else {
            *v *= factor;
        }
    };
    let mass = units.factor(-1, 1, 0);
    for (m_i, m) in file.mode_shapes.iter_mut().enumerate() {
        if let Some(mm) = &mut m.modal_mass {
            apply(mm, mass);
        }
        let dof = m.dof_per_node.max(1);
        let mut factors = Vec::with_capacity(dof);
        let mut unknown = false;
        for d in 0..dof {
            match exponents(m.specific_data_type, d >= 3) {
                Some((l, f, t)) => factors.push(units.factor(l, f, t)),
                None => {
                    unknown = true;
                    factors.push(1.0);
                }
            }
        }
        if unknown {
            notes.push(format!(
                "mode shape {} has specific data type {}: values left in file units",
                m_i + 1,
                m.specific_data_type
            ));
        }
        for nv in &mut m.values {
            for (i, v) in nv.re.iter_mut().enumerate() {
                apply(v, factors[i % dof]);
            }
            if let Some(im) = &mut nv.im {
                for (i, v) in im.iter_mut().enumerate() {
                    apply(v, factors[i % dof]);
                }
            }
        }
    }
    for f in &mut file.functions {
        let (al, af, at) = axis_exponents(&f.abscissa_axis, 0);
        let fx = units.factor(al, af, at);
        if fx != 1.0 {
            f.x.iter_mut().for_each(|v| apply(v, fx));
            if let super::model::Spacing::Even { min, increment } = &mut f.spacing {
                apply(min, fx);
                apply(increment, fx);
            }
        }
        let fy = ordinate_factor(units, f);
        if fy != 1.0 {
            f.re.iter_mut().for_each(|v| apply(v, fy));
            if let Some(im) = &mut f.im {
                im.iter_mut().for_each(|v| apply(v, fy));
            }
        }
    }
}

//! Datasets 151 (file header) and 164 (units).

use super::error::UffError;
use super::lexer;
use super::model::Header;
use super::reader::Block;
use super::units::Units;

/// Dataset 151: seven text records, kept as written (missing ones empty).
pub(crate) fn parse_151(b: &Block<'_>) -> Header {
    Header {
        model_name: b.text(0),
        description: b.text(1),
        db_program: b.text(2),
        db_created: b.text(3),
        db_saved: b.text(4),
        uff_program: b.text(5),
        uff_written: b.text(6),
    }
}

/// Dataset 164: `I10, 20A1, I10` then the four factors (`3D25.17`, `D25.17`).
pub(crate) fn parse_164(b: &Block<'_>) -> Result<Units, UffError> {
    let l = b.line(0, "units code")?;
    let code = lexer::parse_i64(lexer::field(l.bytes, 0, 10))
        .or_else(|| lexer::ints(l.bytes, &[10]).and_then(|v| v.first().copied()))
        .ok_or_else(|| b.err(l.number, "unreadable units code"))?;
    let description = lexer::field_text(l.bytes, 10, 20);
    let temperature_mode = lexer::parse_i64(lexer::field(l.bytes, 30, 10)).unwrap_or(0);
    let mut factors = Vec::new();
    let mut i = 1;
    while factors.len() < 4 && i < b.lines.len() {
        factors.extend(b.floats(i, &[25], 0, "units factors")?);
        i += 1;
    }
    if factors.len() < 3 {
        return Err(b.err(
            b.line_no(i),
            format!("expected 4 unit factors, found {}", factors.len()),
        ));
    }
    for (k, f) in factors.iter().take(3).enumerate() {
        if !(f.is_finite() && *f > 0.0) {
            return Err(b.err(
                b.line_no(1 + k / 3),
                format!("unit factor {f} is not a positive number"),
            ));
        }
    }
    Ok(Units {
        code,
        description,
        temperature_mode,
        length_factor: factors[0],
        force_factor: factors[1],
        temperature_factor: factors[2],
        temperature_offset: factors.get(3).copied().unwrap_or(0.0),
    })
}

//! What every command's output shares: the JSON document version, the JSON writer, and
//! the display units of the tables.
//!
//! JSON is SI everywhere (metres, radians, seconds, nats) and its names carry no unit
//! suffix; `docs/output.schema.json` describes every document. Tables show lengths in
//! millimetres and angles in milliradians, and their headers say so.

use serde::Serialize;

use super::CliError;

/// Version of the JSON documents the CLI prints (the library's, shared with the Python
/// package).
pub(crate) use nbv_scene::output::OUTPUT_VERSION;

/// Millimetres per metre: tables show lengths in mm.
pub(crate) const MM_PER_M: f64 = 1000.0;

/// Milliradians per radian: tables show angles in mrad.
pub(crate) const MRAD_PER_RAD: f64 = 1000.0;

/// The largest translation and rotation standard deviations of a per-axis
/// `[ρx, ρy, ρz, φx, φy, φz]` vector, in the tables' units (mm, mrad).
pub(crate) fn max_std_mm_mrad(std: &[f64; 6]) -> (f64, f64) {
    let max3 = |s: &[f64]| s.iter().copied().fold(0.0_f64, f64::max);
    (max3(&std[..3]) * MM_PER_M, max3(&std[3..]) * MRAD_PER_RAD)
}

/// Pretty JSON with a trailing newline ([`nbv_scene::output::json_text`]).
pub(crate) fn json_text<T: Serialize>(doc: &T) -> Result<String, CliError> {
    nbv_scene::output::json_text(doc).map_err(|e| CliError::new("<stdout>", e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_units_are_mm_and_mrad() {
        let (t, r) = max_std_mm_mrad(&[0.001, 0.003, 0.002, 0.01, 0.02, 0.005]);
        approx::assert_relative_eq!(t, 3.0);
        approx::assert_relative_eq!(r, 20.0);
    }
}

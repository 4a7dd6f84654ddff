//! Shared checks of the fuzz targets (see `docs/fuzzing.md`).
//!
//! Each target asserts the campaign's properties: no panic, no hang, no NaN or
//! infinity in a successful output, and an error that names a field or a file
//! position. A failed assertion is a crash that libFuzzer saves.
//!
//! Known findings that another change fixes are skipped (each skip names its
//! finding); set `NBV_FUZZ_STRICT=1` to turn them back into crashes.

use std::sync::OnceLock;

/// Whether known findings crash (`NBV_FUZZ_STRICT=1`) instead of being skipped.
pub fn strict() -> bool {
    static STRICT: OnceLock<bool> = OnceLock::new();
    *STRICT.get_or_init(|| std::env::var_os("NBV_FUZZ_STRICT").is_some_and(|v| v == "1"))
}

/// Skips a known finding, or crashes on it under `NBV_FUZZ_STRICT=1`.
pub fn known(finding: &str, detail: impl std::fmt::Display) {
    assert!(!strict(), "known finding ({finding}): {detail}");
}

/// The top-level fields of a scene document, the first segment of every path.
const SCENE_FIELDS: [&str; 8] = [
    "version",
    "viewpoints",
    "camera",
    "object",
    "current_view",
    "candidates",
    "lambda",
    "cost",
];

/// `line N column M` in `msg` (serde_json's position suffix; the last one, so
/// that a key or value quoted in the message cannot fake or hide it).
pub fn has_position(msg: &str) -> bool {
    let Some(at) = msg.rfind("line ") else {
        return false;
    };
    let rest = &msg[at + 5..];
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    digits > 0 && rest[digits..].starts_with(" column ") && {
        let col = &rest[digits + 8..];
        col.bytes().next().is_some_and(|b| b.is_ascii_digit())
    }
}

/// Whether a scene error's text starts with a field path (`camera.near: …`,
/// `candidates[3].pose: …`), or names a file position (`line N column M`: serde's
/// errors, where the path is the unknown key itself or `.`), or, for the document
/// itself (`.: …`), its kind.
pub fn scene_error_names_a_place(msg: &str) -> bool {
    let Some((path, reason)) = msg.split_once(": ") else {
        return false;
    };
    if has_position(reason) {
        return true;
    }
    if path == "." {
        // A missing top-level field is named in the reason, as serde says it.
        let missing = reason
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split('`').next())
            .is_some_and(|name| SCENE_FIELDS.contains(&name));
        return missing
            || reason.contains("expected a scene object")
            || reason.starts_with("cannot read");
    }
    let first = path.split(['.', '[']).next().unwrap_or("");
    SCENE_FIELDS.contains(&first)
}

/// Panics unless every number is finite.
#[track_caller]
pub fn assert_finite(what: &str, values: &[f64]) {
    for (i, v) in values.iter().enumerate() {
        assert!(v.is_finite(), "{what}[{i}] is {v}");
    }
}

/// An accepted stopping rule holds no NaN, and reads back equal from its JSON
/// file form (`parse_stop_json`); its cost budget, if any, is finite.
/// (Infinite box half-widths are the format's "unbounded", written `null`.)
pub fn check_stop_rule(rule: &nbv_active::stopping::StoppingRule) {
    let json = serde_json::to_string(rule).unwrap_or_else(|e| panic!("rule does not write: {e}"));
    let back = nbv_scene::rules::parse_stop_json(&json)
        .unwrap_or_else(|e| panic!("written rule does not read back: {e}\n{json}"));
    // Equality fails on a NaN anywhere, so this also asserts there is none.
    assert_eq!(&back, rule, "rule changed through {json}");
    if let Some(budget) = rule.cost_budget() {
        assert!(budget.is_finite(), "cost budget {budget}");
    }
}

/// Whether an importer's error names where the problem is: a serde position
/// (`line N column M`), or a leading place with no spaces in it: a field path
/// (`frames[2].transform_matrix: …`, `pose.covariance: …`), or a file and line
/// (`images.txt:7: …`). The document itself (`.`) counts only with a serde
/// "missing field" or "expected" reason.
pub fn importer_error_names_a_place(msg: &str) -> bool {
    if has_position(msg) {
        return true;
    }
    // An unknown key is named by serde in the reason; the path before it ends with the
    // key as written, spaces, colons and all.
    if let Some(at) = msg.find(": unknown field `") {
        return at > 0;
    }
    let Some((place, reason)) = msg.split_once(": ") else {
        return false;
    };
    if place.is_empty() || place.contains(char::is_whitespace) {
        return false;
    }
    // The document itself: serde names the missing field, or the shape it expected.
    place != "." || reason.starts_with("missing field `") || reason.contains("expected")
}

/// Panics unless `t` is finite with an orthonormal rotation of determinant 1.
#[track_caller]
pub fn assert_rigid(what: &str, t: &pose_belief::Se3) {
    assert_finite(&format!("{what} translation"), t.translation().as_slice());
    let r = t.rotation_matrix();
    assert_finite(&format!("{what} rotation"), r.as_slice());
    let off = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    assert!(off < 1e-12, "{what}: rotation not orthonormal by {off}");
    let det = r.determinant();
    assert!((det - 1.0).abs() < 1e-12, "{what}: det {det}");
}

/// Panics unless a belief's mean is rigid and its covariance finite with positive
/// standard deviations.
#[track_caller]
pub fn assert_belief(what: &str, belief: &pose_belief::PoseGaussian) {
    assert_rigid(&format!("{what} mean"), belief.mean());
    assert_finite(
        &format!("{what} covariance"),
        belief.covariance().as_slice(),
    );
    let std = belief.std_per_axis();
    assert!(
        std.iter().all(|s| s.is_finite() && *s > 0.0),
        "{what} std {std:?}"
    );
}

/// The UTF-8 text of a fuzz input, or `None` (the parsers take `&str`).
pub fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_paths() {
        assert!(has_position("expected `,` at line 3 column 17"));
        assert!(!has_position("line x column 3"));
        assert!(has_position(
            "unknown field `idline 640, ` at line 1 column 29"
        ));
        assert!(scene_error_names_a_place(
            "camera.near: must be positive, got 0"
        ));
        assert!(scene_error_names_a_place("candidates[2].id: empty id"));
        assert!(scene_error_names_a_place(
            ".: EOF while parsing at line 1 column 0"
        ));
        assert!(!scene_error_names_a_place(".: something"));
        assert!(scene_error_names_a_place(
            "ver: unknown field `ver`, expected one of `version` at line 1 column 6"
        ));
        assert!(!scene_error_names_a_place("pixel sigma is bad"));
        assert!(importer_error_names_a_place(
            "images.txt:7: expected 10 fields"
        ));
        assert!(importer_error_names_a_place(
            "frames[2].fl_x: must be positive"
        ));
        assert!(importer_error_names_a_place(".: missing field `frames`"));
        assert!(importer_error_names_a_place(
            ".: invalid type: sequence, expected a viewpoint-set object"
        ));
        assert!(!importer_error_names_a_place(".: something odd"));
        assert!(!importer_error_names_a_place("bad input: no place"));
        assert!(importer_error_names_a_place(
            "pose.orienta}i aon: unknown field `orienta}i aon`, expected `position`"
        ));
        assert!(importer_error_names_a_place(
            "version : 04 &pose: unknown field `version : 04 &pose`, expected `pose`"
        ));
        assert!(!importer_error_names_a_place("no separator"));
    }
}

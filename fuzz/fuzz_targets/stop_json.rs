//! Stop-rule files (`nbv simulate --stop-file`): `parse_stop_json`.
//!
//! Properties: no panic or hang; an error names the place in the document
//! (`at \`rules[1].cost\``) and either the file position (`line N column M`)
//! or, for a rule constructor's check, the field (`\`max_cost cost\` must be …`);
//! an accepted rule has no NaN and reads back equal from its written form.
//!
//! Finding (fixed in session 6): serde buffers internally tagged values, so an error
//! inside one has no position. `parse_stop_json` names the innermost tagged value
//! that fails and the field inside it (`{"kind":"max_cost","cost":"2"}` reports
//! `cost`); `.` is left only for the document itself (not a rule object, or an
//! unknown or missing `kind`), which the message then says.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv_fuzz::{check_stop_rule, has_position, text};
use nbv_scene::SceneError;
use nbv_scene::rules::parse_stop_json;

/// The document as a whole is not a rule: the message says what a rule (or this kind of
/// rule) looks like, which `kind` is unknown or missing, or that a key is repeated.
fn about_the_document(msg: &str) -> bool {
    msg.contains("expected a stop rule object")
        || msg.contains("unknown variant")
        || msg.contains("missing field `kind`")
        || msg.contains("a key is repeated")
        || msg.contains(" rule {\"kind\"")
}

/// A rule constructor's message names its field in backticks (`\`min_probability\``,
/// `direction group \`x\``) or by name (`half_widths[3]`, the confidence level, an
/// empty `any_of rules`).
fn names_a_rule_field(msg: &str) -> bool {
    let reason = msg.split_once("`: ").map_or(msg, |(_, r)| r);
    reason.contains('`')
        || reason.contains("half_widths[")
        || reason.contains("confidence level")
        || reason.contains("directions")
        || reason.contains("any_of rules")
}

fuzz_target!(|data: &[u8]| {
    let Some(s) = text(data) else { return };
    match parse_stop_json(s) {
        Ok(rule) => check_stop_rule(&rule),
        Err(e) => {
            let msg = e.to_string();
            let SceneError::Field { path, reason } = &e else {
                panic!("unexpected error kind: {e:?}");
            };
            assert!(
                path != "."
                    || has_position(reason)
                    || names_a_rule_field(reason)
                    || about_the_document(reason),
                "neither a path, a line/column nor a field: {msg}"
            );
        }
    }
});

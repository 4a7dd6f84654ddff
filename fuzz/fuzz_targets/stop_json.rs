//! Stop-rule files (`nbv simulate --stop-file`): `parse_stop_json`.
//!
//! Properties: no panic or hang; an error names the place in the document
//! (`at \`rules[1].cost\``) and either the file position (`line N column M`)
//! or, for a rule constructor's check, the field (`\`max_cost cost\` must be …`);
//! an accepted rule has no NaN and reads back equal from its written form.
//!
//! Finding (partly fixed): serde buffers internally tagged values, so an error
//! inside one has no position; `parse_stop_json` names the innermost tagged value
//! that fails (`{"kind":"any_of","rules":[{"kind":"max_cost","cost":-2}]}` reports
//! `rules[0]`), but an error in the top-level rule's own fields still reports `.`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv_fuzz::{check_stop_rule, has_position, known, text};
use nbv_scene::SceneError;
use nbv_scene::rules::parse_stop_json;

/// A rule constructor's message names its field in backticks (`\`min_probability\``,
/// `direction group \`x\``) or by name (`half_widths[3]`, the confidence level).
fn names_a_rule_field(msg: &str) -> bool {
    let reason = msg.split_once("`: ").map_or(msg, |(_, r)| r);
    reason.contains('`')
        || reason.contains("half_widths[")
        || reason.contains("confidence level")
        || reason.contains("directions")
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
            if path == "." && !has_position(reason) && !names_a_rule_field(reason) {
                // Finding of this campaign (reported, not fixed: the rule file types
                // live in nbv-active): inside an internally tagged rule serde buffers
                // the value, so its shape errors lose both the path and the position,
                // e.g. a 7-element `half_widths` gives ".: invalid length 7"; an empty
                // document is "EOF while parsing a value at line 1 column 0".
                return known("stop rule file: shape error without path or position", msg);
            }
            assert!(
                path != "." || has_position(reason) || names_a_rule_field(reason),
                "neither a path, a line/column nor a field: {msg}"
            );
        }
    }
});

//! The command line's rule and option text: `parse_policy`, `parse_stop`,
//! `parse_stop_in_gripper` (with a fixed gripper frame) and
//! `parse_gripper_pose`, all on the same input.
//!
//! Properties: no panic or hang; an error is the parser's own
//! `InvalidParameter` naming its flag, or a rule constructor's error; an
//! accepted stop rule has no NaN and reads back equal through its JSON file
//! form (`parse_stop_json`); an accepted policy's lambda is finite and its ids
//! non-empty; an accepted gripper pose is finite with a rotation matrix.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::{Matrix3, Vector3};
use nbv_active::policy::PolicySpec;
use nbv_fuzz::{assert_finite, check_stop_rule as check_rule, text};
use nbv_scene::SceneError;
use nbv_scene::rules::{parse_gripper_pose, parse_policy, parse_stop, parse_stop_in_gripper};
use pose_belief::Se3;

/// An error of a parser of `flag`: its own `InvalidParameter`, or (for rules)
/// a constructor's error, which names the rule's field.
#[track_caller]
fn check_error(flag: &str, e: &SceneError) {
    let msg = e.to_string();
    match e {
        SceneError::InvalidParameter { parameter, .. } => {
            assert_eq!(*parameter, flag, "{msg}");
        }
        SceneError::Active(_) if flag == "--stop" => {
            // Constructor errors name the field in backticks (`max_cost cost`, …)
            // or the group; an empty message would name nothing.
            assert!(!msg.trim().is_empty(), "empty rule error");
        }
        other => panic!("{flag}: unexpected error kind {other:?}"),
    }
}

fn check_pose(t: &Se3) {
    assert_finite("gripper translation", t.translation().as_slice());
    let r: Matrix3<f64> = t.rotation_matrix();
    assert_finite("gripper rotation", r.as_slice());
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    assert!(off < 1e-12, "rotation not orthonormal by {off}");
    assert!(
        (r.determinant() - 1.0).abs() < 1e-12,
        "det {}",
        r.determinant()
    );
}

fuzz_target!(|data: &[u8]| {
    let Some(s) = text(data) else { return };
    match parse_policy(s) {
        Ok(PolicySpec::GainMinusCost { lambda }) => {
            // A negative lambda is a known finding (issue 17, item 7), not asserted here.
            assert!(lambda.is_finite(), "lambda {lambda}");
        }
        Ok(PolicySpec::FixedSequence { ids }) => {
            assert!(!ids.is_empty());
            for id in &ids {
                assert!(
                    !id.is_empty() && id.trim() == id && !id.contains(','),
                    "{id:?}"
                );
            }
        }
        Ok(_) => {}
        Err(e) => check_error("--policy", &e),
    }
    match parse_stop(s) {
        Ok(rule) => check_rule(&rule),
        Err(e) => check_error("--stop", &e),
    }
    let t_object_gripper = Se3::from_translation(Vector3::new(0.0, 0.01, 0.08));
    match parse_stop_in_gripper(s, Some(&t_object_gripper)) {
        Ok(rule) => check_rule(&rule),
        Err(e) => check_error("--stop", &e),
    }
    match parse_gripper_pose(s) {
        Ok(t) => check_pose(&t),
        Err(e) => check_error("--gripper", &e),
    }
});

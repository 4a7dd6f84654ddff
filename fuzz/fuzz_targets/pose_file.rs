//! Pose and belief files: the JSON form of `Se3` that `nbv simulate` reads for
//! `--true-pose` and `--gripper-file` (pose-belief's `Deserialize`, through
//! `serde_json::from_str` as the CLI calls it), and of `PoseGaussian`.
//!
//! Properties: no panic or hang; an error names the file position
//! (`line N column M`) or, for pose-belief's checks (run by serde's
//! `try_from`, after the position is gone), the member at fault (`quaternion`,
//! `rotation`, `translation`, `covariance`); an accepted pose is finite with an orthonormal
//! rotation of determinant 1 and reads back (to rounding) from its written
//! form; an accepted belief has a finite covariance with positive standard
//! deviations and reads back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::Matrix3;
use nbv_fuzz::{assert_finite, has_position, text};
use pose_belief::{PoseGaussian, Se3};

/// Rotation matrices read back within this of each other (a unit quaternion
/// written and normalised again moves by a few ulps).
const ROUNDTRIP_TOL: f64 = 1e-14;

fn check_pose(what: &str, t: &Se3) {
    assert_finite(&format!("{what} translation"), t.translation().as_slice());
    let r: Matrix3<f64> = t.rotation_matrix();
    assert_finite(&format!("{what} rotation"), r.as_slice());
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    assert!(off < 1e-12, "{what}: rotation not orthonormal by {off}");
    assert!(
        (r.determinant() - 1.0).abs() < 1e-12,
        "{what}: det {}",
        r.determinant()
    );
    let json = serde_json::to_string(t).unwrap_or_else(|e| panic!("{what} does not write: {e}"));
    let back: Se3 = serde_json::from_str(&json)
        .unwrap_or_else(|e| panic!("{what}: written pose does not read back: {e}\n{json}"));
    assert_eq!(back.translation(), t.translation(), "{json}");
    let moved = (back.rotation_matrix() - r).abs().max();
    assert!(
        moved <= ROUNDTRIP_TOL,
        "{what}: rotation moved by {moved} through {json}"
    );
}

fn names_a_place(msg: &str) -> bool {
    has_position(msg)
        || ["quaternion", "rotation", "translation", "covariance"]
            .iter()
            .any(|member| msg.contains(member))
}

fuzz_target!(|data: &[u8]| {
    let Some(s) = text(data) else { return };
    match serde_json::from_str::<Se3>(s) {
        Ok(t) => check_pose("pose", &t),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                names_a_place(&msg),
                "pose error names no position or member: {msg}"
            );
        }
    }
    match serde_json::from_str::<PoseGaussian>(s) {
        Ok(g) => {
            check_pose("belief mean", g.mean());
            assert_finite("belief covariance", g.covariance().as_slice());
            let std = g.std_per_axis();
            assert_finite("belief std", std.as_slice());
            assert!(std.iter().all(|&s| s > 0.0), "std {std:?}");
            let json =
                serde_json::to_string(&g).unwrap_or_else(|e| panic!("belief does not write: {e}"));
            if let Err(e) = serde_json::from_str::<PoseGaussian>(&json) {
                panic!("written belief does not read back: {e}\n{json}");
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                names_a_place(&msg),
                "belief error names no position or member: {msg}"
            );
        }
    }
});

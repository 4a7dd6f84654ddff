//! The JSON importers and interchange files: viewpoint sets (`nbv_scene::viewpoint_set`),
//! belief files (`formats::belief`), nerfstudio `transforms.json`, ROS
//! `PoseWithCovariance(Stamped)` as JSON, and MegaPose `object_data.json`; every
//! parser runs on every input.
//!
//! Properties: no panic or hang; an error names its place (a field path, or
//! `line N column M`; see `importer_error_names_a_place`); an accepted viewpoint
//! set has rigid, finite candidate poses with unique non-empty ids, a finite
//! camera, and reads back equal from its written form; an accepted belief has a
//! rigid mean and a finite covariance with positive standard deviations, and a
//! belief file reads back equal.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv_fuzz::{assert_belief, assert_finite, assert_rigid, importer_error_names_a_place, text};
use nbv_scene::SceneError;
use nbv_scene::formats::ros::PriorStd;
use nbv_scene::formats::{belief, estimators, nerfstudio, ros};
use nbv_scene::viewpoint_set::ViewpointSet;
use pose_belief::Se3;

const PRIOR: PriorStd = PriorStd {
    translation_m: 0.01,
    rotation_rad: 0.05,
};

#[track_caller]
fn check_error(what: &str, e: &SceneError) {
    let msg = e.to_string();
    assert!(
        importer_error_names_a_place(&msg),
        "{what} error names no place: {msg}"
    );
}

fn check_set(what: &str, set: &ViewpointSet) {
    let intrinsics = set.camera.model.intrinsics();
    let k = [
        intrinsics.fx(),
        intrinsics.fy(),
        intrinsics.cx(),
        intrinsics.cy(),
    ];
    assert_finite(&format!("{what} intrinsics"), &k);
    let sigma = set.camera.noise.sigma_px();
    assert!(
        sigma.is_finite() && sigma > 0.0,
        "{what} pixel sigma {sigma}"
    );
    let mut ids = std::collections::BTreeSet::new();
    for c in &set.candidates {
        assert!(!c.id.is_empty(), "{what}: empty id");
        assert!(ids.insert(c.id.as_str()), "{what}: repeated id {:?}", c.id);
        assert_rigid(&format!("{what} candidate {:?}", c.id), &c.t_world_camera);
    }
}

fuzz_target!(|data: &[u8]| {
    let Some(s) = text(data) else { return };
    match ViewpointSet::from_json_str(s) {
        Ok(set) => {
            check_set("viewpoint set", &set);
            let json = set
                .to_json_string()
                .unwrap_or_else(|e| panic!("viewpoint set does not write: {e}"));
            let back = ViewpointSet::from_json_str(&json).unwrap_or_else(|e| {
                panic!("written viewpoint set does not read back: {e}\n{json}")
            });
            assert_eq!(back, set, "viewpoint set changed through {json}");
        }
        Err(e) => check_error("viewpoint set", &e),
    }
    match belief::from_json_str(s) {
        Ok(b) => {
            assert_belief("belief file", &b);
            let json =
                belief::to_json_string(&b).unwrap_or_else(|e| panic!("belief does not write: {e}"));
            let back = belief::from_json_str(&json)
                .unwrap_or_else(|e| panic!("written belief does not read back: {e}\n{json}"));
            assert_eq!(back, b, "belief changed through {json}");
        }
        Err(e) => check_error("belief file", &e),
    }
    match nerfstudio::from_json_str(s, 1.0) {
        Ok(set) => check_set("nerfstudio", &set),
        Err(e) => check_error("nerfstudio", &e),
    }
    for prior in [None, Some(PRIOR)] {
        match ros::from_json_str(s, prior) {
            Ok(r) => assert_belief("ros", &r.belief),
            Err(e) => check_error("ros", &e),
        }
    }
    match estimators::megapose_belief(s, None, &Se3::identity(), PRIOR) {
        Ok(b) => assert_belief("megapose", &b),
        // Which entry to take is a question about the whole list (`.`): an empty
        // list, or several and no label.
        Err(e) if e.to_string().starts_with(".: ") => {}
        Err(e) => check_error("megapose", &e),
    }
});

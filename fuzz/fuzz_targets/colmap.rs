//! COLMAP sparse models (`nbv import colmap`): `cameras.txt`/`images.txt` and
//! `cameras.bin`/`images.bin`, every parser on every input, then the conversion
//! of what parsed (each camera to the camera JSON shape, each image to its
//! `T_world_camera`); and FoundationPose `ob_in_cam` text files
//! (`nbv import foundationpose`), which are plain text too.
//!
//! Properties: no panic or hang; an error starts with the file and line
//! (`images.txt:7: …`), the file (`cameras.bin: …`), or the camera or image it
//! is about (`camera 1: …`, `image 3 (a.png): …`); what converts is finite (and
//! a pose rigid).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv_fuzz::{assert_belief, assert_finite, assert_rigid};
use nbv_scene::SceneError;
use nbv_scene::formats::colmap::{self, Camera, Image};
use nbv_scene::formats::estimators;
use nbv_scene::formats::ros::PriorStd;
use pose_belief::Se3;

const PLACES: [&str; 7] = [
    "cameras.txt",
    "images.txt",
    "cameras.bin",
    "images.bin",
    "camera ",
    "image ",
    "ob_in_cam.txt",
];

#[track_caller]
fn check_error(what: &str, e: &SceneError) {
    let msg = e.to_string();
    assert!(
        PLACES.iter().any(|p| msg.starts_with(p)),
        "{what} error names no file, line, camera or image: {msg}"
    );
}

fn check_cameras<'a>(cameras: impl IntoIterator<Item = (&'a u32, &'a Camera)>) {
    for (id, cam) in cameras {
        if let Ok(json) = cam
            .to_camera_json(1.0, &format!("camera {id}"))
            .inspect_err(|e| check_error("camera conversion", e))
        {
            let k = &json.intrinsics;
            assert_finite("camera intrinsics", &[k.fx, k.fy, k.cx, k.cy]);
            if let Ok((model, _)) = json.to_camera() {
                let k = model.intrinsics();
                assert_finite("camera model", &[k.fx(), k.fy(), k.cx(), k.cy()]);
            }
        }
    }
}

fn check_images(images: &[Image]) {
    for img in images {
        match img.t_world_camera() {
            Ok(t) => assert_rigid(&format!("image {}", img.image_id), &t),
            Err(e) => check_error("image pose", &e),
        }
    }
}

fuzz_target!(|data: &[u8]| {
    match colmap::parse_cameras_bin(data, "cameras.bin") {
        Ok(cams) => check_cameras(&cams),
        Err(e) => check_error("cameras.bin", &e),
    }
    match colmap::parse_images_bin(data, "images.bin") {
        Ok(images) => check_images(&images),
        Err(e) => check_error("images.bin", &e),
    }
    let Ok(s) = std::str::from_utf8(data) else {
        return;
    };
    match colmap::parse_cameras_txt(s, "cameras.txt") {
        Ok(cams) => check_cameras(&cams),
        Err(e) => check_error("cameras.txt", &e),
    }
    match colmap::parse_images_txt(s, "images.txt") {
        Ok(images) => check_images(&images),
        Err(e) => check_error("images.txt", &e),
    }
    let prior = PriorStd {
        translation_m: 0.01,
        rotation_rad: 0.05,
    };
    match estimators::foundationpose_belief(s, "ob_in_cam.txt", &Se3::identity(), prior) {
        Ok(b) => assert_belief("foundationpose", &b),
        Err(e) => check_error("foundationpose", &e),
    }
});

//! Viewpoint-set documents: the candidate half of a scene.
//!
//! ```json
//! {"version": 1,
//!  "camera": {"intrinsics": {...}, "pixel_sigma": 1.0},
//!  "candidates": [{"id": "v000", "pose": {"translation": [...], "quaternion": {...}}}]}
//! ```
//!
//! The camera is the camera crate's one shape
//! ([`camera::json::CameraJson`]); each candidate is an id and its
//! `T_world_camera` in the scene format's conventions (OpenCV camera axes,
//! metres, Hamilton `w x y z` quaternions or a row-major rotation). JSON
//! viewpoint-set benchmarks exchange these files; a version-2 scene references
//! one by file name (`"viewpoints": "views.json"`, resolved against the
//! scene's folder) or inlines it (`"viewpoints": {...}`). The rules and error
//! paths are the scene's own (`candidates[3].pose.quaternion: ...`).
//!
//! ```
//! use nbv_scene::viewpoint_set::ViewpointSet;
//! let json = r#"{"version": 1,
//!   "camera": {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
//!              "pixel_sigma": 1.0},
//!   "candidates": [{"id": "front", "pose": {"translation": [0, 0, -0.5],
//!                                          "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}]}"#;
//! let set = ViewpointSet::from_json_str(json)?;
//! assert_eq!(set.candidates[0].id, "front");
//! assert_eq!(set.candidates[0].t_world_camera.translation().z, -0.5);
//! assert_eq!(ViewpointSet::from_json_str(&set.to_json_string()?)?, set);
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

use std::path::Path;

use camera::json::CameraJson;

use crate::SceneError;
use crate::scene::check;
use crate::scene::file::ViewpointSetFile;
use crate::scene::{candidates_to_file, parse_document, write};

pub use crate::scene::{VIEWPOINT_SET_FORMAT_VERSION, ViewpointSet};

impl ViewpointSet {
    /// Parses and validates a viewpoint-set document.
    ///
    /// ```
    /// let err = nbv_scene::viewpoint_set::ViewpointSet::from_json_str(r#"{"version": 1, "candidates": []}"#)
    ///     .unwrap_err();
    /// assert!(err.to_string().starts_with(".: missing field `camera`"), "{err}");
    /// ```
    pub fn from_json_str(json: &str) -> Result<Self, SceneError> {
        let file: ViewpointSetFile = parse_document(
            json,
            "viewpoint-set",
            |value| {
                match value.get("version") {
                    Some(v) if v.as_u64() == Some(u64::from(VIEWPOINT_SET_FORMAT_VERSION)) => {}
                    Some(v) => {
                        return Err(check::field(
                            "version",
                            format!(
                                "unsupported version {v} (this build reads viewpoint-set format \
                             version {VIEWPOINT_SET_FORMAT_VERSION})"
                            ),
                        ));
                    }
                    None => {
                        return Err(check::field(
                            "version",
                            format!(
                                "missing (this build reads viewpoint-set format version \
                             {VIEWPOINT_SET_FORMAT_VERSION})"
                            ),
                        ));
                    }
                }
                check::viewpoint_set_shapes(value, "")
            },
            |file: &ViewpointSetFile| file.version == VIEWPOINT_SET_FORMAT_VERSION,
        )?;
        check::viewpoint_set(file, "")
    }

    /// Reads and validates the viewpoint-set file at `path`.
    ///
    /// ```
    /// let err = nbv_scene::viewpoint_set::ViewpointSet::from_path("no/views.json".as_ref()).unwrap_err();
    /// assert!(err.to_string().starts_with(".: cannot read no/views.json: "), "{err}");
    /// ```
    pub fn from_path(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| check::field(".", format!("cannot read {}: {e}", path.display())))?;
        Self::from_json_str(&text)
    }

    /// Writes the set as JSON, one candidate per line, poses with quaternions
    /// and every optional camera field explicit; reading it back gives the same
    /// set bit for bit.
    ///
    /// ```
    /// # let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
    /// let set = nbv_scene::viewpoint_set::ViewpointSet { camera: scene.camera, candidates: scene.candidates.clone() };
    /// let text = set.to_json_string()?;
    /// assert!(text.starts_with("{\n  \"version\": 1,\n  \"camera\": {\n"));
    /// assert_eq!(nbv_scene::viewpoint_set::ViewpointSet::from_json_str(&text)?, set);
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_json_string(&self) -> Result<String, SceneError> {
        let file = ViewpointSetFile {
            version: VIEWPOINT_SET_FORMAT_VERSION,
            camera: CameraJson::from_camera(&self.camera.model, self.camera.noise),
            candidates: candidates_to_file(&self.candidates),
        };
        // Check what code may have put in: ids, finite poses.
        check::viewpoint_set(file.clone(), "")?;
        write::viewpoint_set_to_string(&file)
            .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
    }
}

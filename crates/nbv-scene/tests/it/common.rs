//! Helpers shared by the test modules.

use std::path::{Path, PathBuf};

use nbv_scene::scene::Scene;
use serde_json::Value;

/// The error message of reading `doc` as a scene (panics when it reads).
pub(crate) fn scene_error(doc: &Value) -> String {
    Scene::from_json_str(&doc.to_string())
        .unwrap_err()
        .to_string()
}

/// A fresh folder under the system temp dir, removed on drop.
pub(crate) struct TempDir(PathBuf);

impl TempDir {
    /// `nbv-scene-{tag}-{pid}`: tags keep parallel tests apart.
    pub(crate) fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("nbv-scene-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    pub(crate) fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

//! [`EvalError`], the one error enum of the crate. Wrapped errors are boxed: a scene
//! error is large, and a suite result holds one per failed scene.

use std::path::PathBuf;

/// What went wrong reading a suite or evaluating one of its scenes. Every variant names
/// the file, and the field or policy at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// A suite manifest or a folder could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A suite manifest is not valid JSON of the manifest's shape.
    #[error("{}: {field}: {message}", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// The JSON path of the field at fault (`policies[2]`), or `.` for the document.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An [`EvalSpec`](crate::EvalSpec) built in code (not read from a file) is not valid.
    #[error("{field}: {message}")]
    Spec {
        /// The field at fault.
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A suite folder holds no scene files.
    #[error("{}: no scene files (*.json) in the folder", path.display())]
    EmptyFolder {
        /// The folder.
        path: PathBuf,
    },
    /// A scene could not be read or prepared.
    #[error("{}: {source}", path.display())]
    Scene {
        /// The scene file.
        path: PathBuf,
        /// The scene error (it names the field).
        #[source]
        source: Box<nbv_scene::SceneError>,
    },
    /// Set selection failed on a scene.
    #[error("{}: policy {policy}: {source}", path.display())]
    Selection {
        /// The scene file.
        path: PathBuf,
        /// The policy being evaluated.
        policy: &'static str,
        /// The ranking core's error.
        #[source]
        source: Box<nbv::NbvError>,
    },
    /// The simulated loop failed on a scene.
    #[error("{}: policy {policy}: the simulated loop: {source}", path.display())]
    Loop {
        /// The scene file.
        path: PathBuf,
        /// The policy being evaluated.
        policy: &'static str,
        /// The loop's error.
        #[source]
        source: Box<nbv_active::ActiveError>,
    },
    /// `threads` was 0.
    #[error("threads: needs at least 1 thread")]
    ZeroThreads,
    /// The thread pool could not be built.
    #[error("threads: cannot build a pool of {threads} threads: {message}")]
    ThreadPool {
        /// Requested threads.
        threads: usize,
        /// rayon's message.
        message: String,
    },
}

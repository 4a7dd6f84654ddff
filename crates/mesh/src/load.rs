//! The public readers: from a path (format from the extension) or from bytes in memory.

use std::path::Path;

use crate::{LoadedMesh, MeshError, TriangleMesh, Unit, obj, ply};

/// Reads a `.ply` or `.obj` file (by extension, case-insensitive) in `unit`.
///
/// ```
/// # let dir = std::env::temp_dir().join(format!("mesh-doc-{}", std::process::id()));
/// # std::fs::create_dir_all(&dir)?;
/// let path = dir.join("triangle.obj");
/// std::fs::write(&path, "v 0 0 0\nv 1000 0 0\nv 0 1000 0\nf 1 2 3\n")?;
/// let loaded = mesh::load_mesh(&path, mesh::Unit::Millimetre)?;
/// assert_eq!(loaded.mesh.vertices()[1].x, 1.0);
/// let missing = mesh::load_mesh(dir.join("missing.ply"), mesh::Unit::Metre).unwrap_err();
/// assert!(missing.to_string().ends_with("missing.ply: cannot read the file"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load_mesh(path: impl AsRef<Path>, unit: Unit) -> Result<LoadedMesh, MeshError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if extension != "ply" && extension != "obj" {
        return Err(MeshError::UnknownFormat { file, extension });
    }
    let data = std::fs::read(path).map_err(|source| MeshError::Io {
        file: file.clone(),
        source,
    })?;
    if extension == "ply" {
        read_ply(&data, unit, &file)
    } else {
        read_obj(&data, unit, &file)
    }
}

/// Reads a PLY file's bytes in `unit`; `file` names the source in errors.
///
/// ```
/// let data = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
///     property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
///     0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n";
/// let err = mesh::read_ply(data, mesh::Unit::Metre, "tri.ply").unwrap_err();
/// assert_eq!(err.to_string(), "tri.ply: face 0: vertex index 5 out of range (3 vertices)");
/// ```
pub fn read_ply(data: &[u8], unit: Unit, file: &str) -> Result<LoadedMesh, MeshError> {
    TriangleMesh::from_raw(ply::read(data, file)?, unit, file)
}

/// Reads an OBJ file's bytes in `unit`; `file` names the source in errors. Only `v` and
/// `f` are read.
///
/// ```
/// use approx::assert_relative_eq;
/// let data = b"v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1/1 2/2 3/3 4/4\n";
/// let loaded = mesh::read_obj(data, mesh::Unit::Metre, "quad.obj")?;
/// assert_eq!(loaded.report.polygons_triangulated, 1);
/// assert_relative_eq!(loaded.mesh.area_m2(), 4.0);
/// # Ok::<(), mesh::MeshError>(())
/// ```
pub fn read_obj(data: &[u8], unit: Unit, file: &str) -> Result<LoadedMesh, MeshError> {
    // Non-UTF-8 bytes can only sit in comments or names we ignore; replace them.
    let text = String::from_utf8_lossy(data);
    TriangleMesh::from_raw(obj::read(&text, file)?, unit, file)
}

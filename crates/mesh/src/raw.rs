//! What a reader hands to the mesh builder: vertices in the source's unit (already
//! checked finite by the reader, which knows where each came from) and polygons of
//! unchecked indices, each with its location for error messages.

use crate::Location;

/// One polygon: `len` 0-based indices from `start` in [`RawMesh::indices`] (OBJ's 1-based
/// and negative indices already resolved by the reader, which rejects those below range).
#[derive(Debug, Clone)]
pub(crate) struct RawFace {
    pub(crate) start: usize,
    pub(crate) len: usize,
    /// Where the face was written.
    pub(crate) at: Location,
    /// Added to a resolved index to give the index as written, for error messages
    /// (0 for PLY and arrays, 1 for OBJ).
    pub(crate) written_base: i64,
}

/// A mesh as read, before validation, unit conversion and cleaning.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawMesh {
    pub(crate) vertices: Vec<[f64; 3]>,
    pub(crate) normals: Option<Vec<[f64; 3]>>,
    pub(crate) indices: Vec<i64>,
    pub(crate) faces: Vec<RawFace>,
}

impl RawMesh {
    /// Appends one polygon.
    pub(crate) fn push_face(&mut self, indices: &[i64], at: Location, written_base: i64) {
        self.faces.push(RawFace {
            start: self.indices.len(),
            len: indices.len(),
            at,
            written_base,
        });
        self.indices.extend_from_slice(indices);
    }
}

use std::fmt;

use thiserror::Error;

use crate::unit::Unit;

/// Where in a mesh source something was found: an element of a PLY file (`face 17`),
/// a line of an OBJ file (`line 12`), or an entry of in-memory arrays (`triangle 3`).
///
/// ```
/// use mesh::Location;
/// assert_eq!(Location::element("face", 17).to_string(), "face 17");
/// assert_eq!(Location::Line(12).to_string(), "line 12");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// Entry `index` (from 0) of the element or array `element`.
    Element {
        /// The element's name (`"vertex"`, `"face"`, `"triangle"`, ...).
        element: String,
        /// Its index, counted from 0.
        index: usize,
    },
    /// A line of a text file, counted from 1.
    Line(usize),
}

impl Location {
    /// Entry `index` of element `element`.
    ///
    /// ```
    /// use mesh::Location;
    /// assert_eq!(
    ///     Location::element("vertex", 3),
    ///     Location::Element { element: "vertex".into(), index: 3 }
    /// );
    /// ```
    pub fn element(element: &str, index: usize) -> Self {
        Location::Element {
            element: element.to_owned(),
            index,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Element { element, index } => write!(f, "{element} {index}"),
            Location::Line(line) => write!(f, "line {line}"),
        }
    }
}

/// Errors from reading meshes and building occlusion scenes. Every variant that comes from
/// a mesh source names it (`file`: the path, or the label the caller gave in-memory data)
/// and, where there is one, the element and index.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read the file")]
    Io {
        /// The path as given.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file's extension is neither `.ply` nor `.obj`.
    #[error("{file}: unknown mesh format {extension:?}: expected a .ply or .obj file")]
    UnknownFormat {
        /// The path as given.
        file: String,
        /// Its extension (empty when it has none).
        extension: String,
    },
    /// A PLY header line is malformed or unsupported.
    #[error("{file}: header line {line}: {problem}")]
    Header {
        /// The source.
        file: String,
        /// The header line, counted from 1.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// The data ends inside an element (a truncated binary file, or too few ASCII values).
    #[error("{file}: {at}: the data ends early (truncated file?)")]
    Truncated {
        /// The source.
        file: String,
        /// The element being read.
        at: Location,
    },
    /// A value could not be read as the number its property declares.
    #[error("{file}: {at}: {field}: cannot read {token:?} as {expected}")]
    BadNumber {
        /// The source.
        file: String,
        /// The element or line.
        at: Location,
        /// The property or field (`"x"`, `"vertex_indices"`, ...).
        field: String,
        /// The text that was found.
        token: String,
        /// What was expected (`"float"`, `"int"`, ...).
        expected: &'static str,
    },
    /// A line or element has the wrong shape (an OBJ `v` with two coordinates, a negative
    /// list length, ...).
    #[error("{file}: {at}: {problem}")]
    Malformed {
        /// The source.
        file: String,
        /// The element or line.
        at: Location,
        /// What is wrong.
        problem: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{file}: {at}: vertex index {vertex} out of range ({vertices} vertices)")]
    IndexOutOfRange {
        /// The source.
        file: String,
        /// The face (PLY element, OBJ line, or array entry).
        at: Location,
        /// The index as written (OBJ indices as in the file: 1-based or negative).
        vertex: i64,
        /// How many vertices the mesh has (at that point, for OBJ).
        vertices: usize,
    },
    /// A coordinate or normal component is NaN or infinite.
    #[error("{file}: {at}: {field} is not finite ({value})")]
    NonFinite {
        /// The source.
        file: String,
        /// The vertex (PLY element, OBJ line, or array entry).
        at: Location,
        /// `"x"`, `"y"`, `"z"`, `"nx"`, `"ny"` or `"nz"`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A coordinate, in metres after unit conversion, is beyond
    /// [`crate::MAX_COORDINATE_M`] in magnitude.
    ///
    /// ```
    /// use mesh::{TriangleMesh, Unit};
    /// let far = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2e9, 0.0]];
    /// let err = TriangleMesh::try_from_arrays(&far, &[[0, 1, 2]], Unit::Millimetre, "inline")
    ///     .unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "inline: vertex 2: y is 2000000 m after conversion, beyond ±1000000 m \
    ///      (a corrupt file, or a binary layout misread?)"
    /// );
    /// ```
    #[error(
        "{file}: {at}: {field} is {value_m} m after conversion, beyond ±{max} m \
         (a corrupt file, or a binary layout misread?)",
        max = crate::MAX_COORDINATE_M
    )]
    CoordinateTooLarge {
        /// The source.
        file: String,
        /// The vertex (counted from 0 in the file's vertex order).
        at: Location,
        /// `"x"`, `"y"` or `"z"`.
        field: &'static str,
        /// The coordinate, metres.
        value_m: f64,
    },
    /// A face has fewer than three vertices.
    #[error("{file}: {at}: a face needs at least 3 vertices, got {count}")]
    ShortFace {
        /// The source.
        file: String,
        /// The face.
        at: Location,
        /// How many it has.
        count: usize,
    },
    /// The source has no vertices.
    #[error("{file}: the mesh has no vertices")]
    NoVertices {
        /// The source.
        file: String,
    },
    /// No triangle is left (none in the source, or all degenerate).
    #[error("{file}: the mesh has no triangles ({dropped} degenerate ones dropped)")]
    NoTriangles {
        /// The source.
        file: String,
        /// How many degenerate triangles were dropped.
        dropped: usize,
    },
    /// The number of vertex normals differs from the number of vertices.
    #[error("{file}: {normals} vertex normals for {vertices} vertices")]
    NormalCount {
        /// The source.
        file: String,
        /// How many normals were given.
        normals: usize,
        /// How many vertices there are.
        vertices: usize,
    },
    /// A unit name other than `mm` or `m`.
    #[error("unknown length unit {text:?}: expected \"mm\" or \"m\"")]
    UnknownUnit {
        /// The text that was given.
        text: String,
    },
    /// A plane occluder's point or normal is not finite, or its normal is zero.
    #[error("plane occluder: {problem}")]
    InvalidPlane {
        /// What is wrong.
        problem: &'static str,
    },
}

/// Something accepted but worth telling the user; the library never prints it.
///
/// ```
/// use mesh::{MeshWarning, Unit};
/// let w = MeshWarning::SuspiciousSize { diagonal_m: 52.0, unit: Unit::Metre };
/// assert!(w.to_string().contains("52 m"));
/// assert!(w.to_string().contains("unit m"));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MeshWarning {
    /// The bounding-box diagonal after unit conversion is outside
    /// [[`crate::MIN_PLAUSIBLE_DIAGONAL_M`], [`crate::MAX_PLAUSIBLE_DIAGONAL_M`]]:
    /// most likely a mm/m slip.
    SuspiciousSize {
        /// The bounding-box diagonal in metres, after conversion.
        diagonal_m: f64,
        /// The unit the source was read in.
        unit: Unit,
    },
}

impl fmt::Display for MeshWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshWarning::SuspiciousSize { diagonal_m, unit } => write!(
                f,
                "the mesh's bounding-box diagonal is {diagonal_m} m after reading it in unit {}: \
                 is the unit right?",
                unit.symbol()
            ),
        }
    }
}

use nalgebra::{Point3, Vector3};

use crate::orient::{OrientationReport, orient_outward};
use crate::raw::RawMesh;
use crate::{Location, MeshError, MeshWarning, Unit};

/// Above this bounding-box diagonal (after conversion) a mesh is accepted with
/// [`MeshWarning::SuspiciousSize`]: a part read in metres that was written in millimetres.
pub const MAX_PLAUSIBLE_DIAGONAL_M: f64 = 10.0;

/// Below this bounding-box diagonal (after conversion) a mesh is accepted with
/// [`MeshWarning::SuspiciousSize`]: a part read in millimetres that was written in metres.
pub const MIN_PLAUSIBLE_DIAGONAL_M: f64 = 1e-3;

/// A triangle is degenerate, and dropped, when $|(b - a) \times (c - a)|$ is at most this
/// times the square of its longest edge: its height is then below $10^{-12}$ of its
/// longest edge (collinear corners to rounding, or coincident corners). Dropping it opens
/// a gap no wider than that, far below the occlusion tolerance.
pub const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// The largest coordinate magnitude a mesh may have after unit conversion: 1000 km.
/// No object model is that large, so a coordinate beyond it is a corrupt file (or a
/// binary file read with the wrong layout), and refusing it keeps every edge product
/// (at most $(2 \cdot 10^6)^2$) far from overflow, so face normals stay finite.
pub const MAX_COORDINATE_M: f64 = 1e6;

/// An axis-aligned bounding box, metres.
///
/// ```
/// use approx::assert_relative_eq;
/// use mesh::Aabb;
/// use nalgebra::Point3;
/// let b = Aabb::from_points(&[Point3::new(0.0, 0.0, 0.0), Point3::new(3.0, 4.0, 0.0)]).ok_or("empty")?;
/// assert_relative_eq!(b.diagonal(), 5.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Point3<f64>,
    /// The largest corner.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The box of `points`; `None` when there are none.
    ///
    /// ```
    /// assert!(mesh::Aabb::from_points(&[]).is_none());
    /// ```
    pub fn from_points(points: &[Point3<f64>]) -> Option<Aabb> {
        let first = points.first()?;
        let mut b = Aabb {
            min: *first,
            max: *first,
        };
        for p in points {
            b.min = b.min.inf(p);
            b.max = b.max.sup(p);
        }
        Some(b)
    }

    /// The length of the diagonal, $|max - min|$.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// let b = mesh::Aabb { min: Point3::origin(), max: Point3::new(1.0, 2.0, 2.0) };
    /// assert_eq!(b.diagonal(), 3.0);
    /// ```
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).norm()
    }
}

/// A validated triangle mesh in metres.
///
/// Built only through the readers ([`crate::load_mesh`], [`crate::read_ply`],
/// [`crate::read_obj`]) or [`TriangleMesh::try_from_arrays`], which all hold it to the same
/// invariants: at least one triangle; every coordinate finite; every index in range; no
/// degenerate triangle ([`DEGENERATE_RELATIVE_AREA`]); windings oriented outward
/// ([`crate::OrientationReport`]), so that [`TriangleMesh::face_normal`] points out.
/// Vertex normals, when present, are as the source gave them (any sign, any length).
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
    normals: Option<Vec<Vector3<f64>>>,
    bounding_box: Aabb,
}

/// What loading a mesh found: counts and warnings. The library never prints.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadReport {
    /// The unit the source was read in.
    pub unit: Unit,
    /// Vertices read.
    pub vertices: usize,
    /// Faces read (polygons before fan triangulation).
    pub faces: usize,
    /// Faces with more than three vertices, fan-triangulated.
    pub polygons_triangulated: usize,
    /// Triangles dropped as degenerate (repeated index or zero area, see
    /// [`DEGENERATE_RELATIVE_AREA`]).
    pub degenerate_dropped: usize,
    /// Triangles kept.
    pub triangles: usize,
    /// What outward orientation found and did.
    pub orientation: OrientationReport,
    /// Accepted-but-suspicious findings (a likely mm/m slip).
    pub warnings: Vec<MeshWarning>,
}

/// A mesh with the report of its loading.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedMesh {
    /// The mesh, in metres.
    pub mesh: TriangleMesh,
    /// What loading found.
    pub report: LoadReport,
}

impl TriangleMesh {
    /// Builds a mesh from in-memory arrays in `unit`, with the same checks, cleaning and
    /// orientation as the file readers; `label` names the data in errors (a scene file
    /// passes its JSON path).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use mesh::{TriangleMesh, Unit};
    /// let loaded = TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [5.0, 5.0, 0.0]],
    ///     &[[0, 1, 2], [0, 3, 3]], // the second repeats an index
    ///     Unit::Millimetre,
    ///     "inline",
    /// )?;
    /// assert_eq!(loaded.report.degenerate_dropped, 1);
    /// assert_relative_eq!(loaded.mesh.vertices()[1].x, 0.01);
    /// let err = TriangleMesh::try_from_arrays(&[[0.0; 3]], &[[0, 1, 2]], Unit::Metre, "inline")
    ///     .unwrap_err();
    /// assert_eq!(err.to_string(), "inline: triangle 0: vertex index 1 out of range (1 vertices)");
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn try_from_arrays(
        vertices: &[[f64; 3]],
        triangles: &[[u32; 3]],
        unit: Unit,
        label: &str,
    ) -> Result<LoadedMesh, MeshError> {
        for (index, v) in vertices.iter().enumerate() {
            for (value, field) in v.iter().zip(["x", "y", "z"]) {
                if !value.is_finite() {
                    return Err(MeshError::NonFinite {
                        file: label.to_owned(),
                        at: Location::element("vertex", index),
                        field,
                        value: *value,
                    });
                }
            }
        }
        let mut raw = RawMesh {
            vertices: vertices.to_vec(),
            ..RawMesh::default()
        };
        for (index, t) in triangles.iter().enumerate() {
            raw.push_face(&t.map(i64::from), Location::element("triangle", index), 0);
        }
        Self::from_raw(raw, unit, label)
    }

    /// Validates, converts to metres, fan-triangulates, drops degenerate triangles and
    /// orients; the one path every constructor takes.
    pub(crate) fn from_raw(raw: RawMesh, unit: Unit, file: &str) -> Result<LoadedMesh, MeshError> {
        if raw.vertices.is_empty() {
            return Err(MeshError::NoVertices {
                file: file.to_owned(),
            });
        }
        let n = raw.vertices.len();
        if let Some(normals) = raw.normals.as_ref().filter(|ns| ns.len() != n) {
            return Err(MeshError::NormalCount {
                file: file.to_owned(),
                normals: normals.len(),
                vertices: n,
            });
        }
        let scale = unit.metres_per_unit();
        let vertices: Vec<Point3<f64>> = raw
            .vertices
            .iter()
            .map(|v| Point3::new(v[0] * scale, v[1] * scale, v[2] * scale))
            .collect();
        for (index, v) in vertices.iter().enumerate() {
            for (&value_m, field) in v.coords.iter().zip(["x", "y", "z"]) {
                if value_m.abs() > MAX_COORDINATE_M {
                    return Err(MeshError::CoordinateTooLarge {
                        file: file.to_owned(),
                        at: Location::element("vertex", index),
                        field,
                        value_m,
                    });
                }
            }
        }
        let normals = raw.normals.map(|ns| {
            ns.iter()
                .map(|v| Vector3::new(v[0], v[1], v[2]))
                .collect::<Vec<_>>()
        });

        let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(raw.faces.len());
        let mut polygons_triangulated = 0;
        let mut degenerate_dropped = 0;
        for face in &raw.faces {
            let indices = raw
                .indices
                .get(face.start..face.start + face.len)
                .unwrap_or(&[]);
            if indices.len() < 3 {
                return Err(MeshError::ShortFace {
                    file: file.to_owned(),
                    at: face.at.clone(),
                    count: indices.len(),
                });
            }
            let mut resolved = [0u32; 3];
            for &i in indices {
                if i < 0 || i >= n as i64 {
                    return Err(MeshError::IndexOutOfRange {
                        file: file.to_owned(),
                        at: face.at.clone(),
                        vertex: i + face.written_base,
                        vertices: n,
                    });
                }
            }
            if indices.len() > 3 {
                polygons_triangulated += 1;
            }
            // In range of n ≤ usize, and n came from a Vec of points, so i fits u32 only if
            // n does; larger meshes are out of scope for u32 indices.
            resolved[0] = to_u32(indices[0], face, file, n)?;
            for k in 1..indices.len() - 1 {
                resolved[1] = to_u32(indices[k], face, file, n)?;
                resolved[2] = to_u32(indices[k + 1], face, file, n)?;
                if is_degenerate(&vertices, resolved) {
                    degenerate_dropped += 1;
                } else {
                    triangles.push(resolved);
                }
            }
        }
        if triangles.is_empty() {
            return Err(MeshError::NoTriangles {
                file: file.to_owned(),
                dropped: degenerate_dropped,
            });
        }
        let orientation = orient_outward(&vertices, &mut triangles);
        let bounding_box = Aabb::from_points(&vertices).ok_or_else(|| MeshError::NoVertices {
            file: file.to_owned(),
        })?;
        let diagonal_m = bounding_box.diagonal();
        let mut warnings = Vec::new();
        if !(MIN_PLAUSIBLE_DIAGONAL_M..=MAX_PLAUSIBLE_DIAGONAL_M).contains(&diagonal_m) {
            warnings.push(MeshWarning::SuspiciousSize { diagonal_m, unit });
        }
        let report = LoadReport {
            unit,
            vertices: n,
            faces: raw.faces.len(),
            polygons_triangulated,
            degenerate_dropped,
            triangles: triangles.len(),
            orientation,
            warnings,
        };
        Ok(LoadedMesh {
            mesh: TriangleMesh {
                vertices,
                triangles,
                normals,
                bounding_box,
            },
            report,
        })
    }

    /// Vertex positions, metres.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(m.vertices()[2].y, 2.0);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// Triangles as vertex indices, wound so that [`TriangleMesh::face_normal`] points out.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(m.triangles(), &[[0, 1, 2]]);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Vertex normals as the source gave them, if it gave any.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert!(m.vertex_normals().is_none());
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn vertex_normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// The bounding box of all vertices.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(m.bounding_box().max.x, 1.0);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn bounding_box(&self) -> Aabb {
        self.bounding_box
    }

    /// The corners of triangle `index`; `None` past the end.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(m.triangle_corners(0).ok_or("none")?[1].x, 1.0);
    /// assert!(m.triangle_corners(1).is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn triangle_corners(&self, index: usize) -> Option<[Point3<f64>; 3]> {
        let t = self.triangles.get(index)?;
        Some(t.map(|i| self.vertices[i as usize]))
    }

    /// The outward unit normal of triangle `index`, $(b - a) \times (c - a)$ normalised;
    /// `None` past the end.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(m.face_normal(0).ok_or("none")?.z.abs(), 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn face_normal(&self, index: usize) -> Option<Vector3<f64>> {
        let [a, b, c] = self.triangle_corners(index)?;
        Some((b - a).cross(&(c - a)).normalize())
    }

    /// The total surface area, m².
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_relative_eq!(m.area_m2(), 0.5);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn area_m2(&self) -> f64 {
        (0..self.triangles.len())
            .filter_map(|i| self.triangle_corners(i))
            .map(|[a, b, c]| 0.5 * (b - a).cross(&(c - a)).norm())
            .sum()
    }

    /// The signed enclosed volume, m³, $\tfrac16 \sum a \cdot (b \times c)$: positive for
    /// a closed mesh with outward windings (meaningless for an open one).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ///     &[[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    ///     mesh::Unit::Metre,
    ///     "tetrahedron",
    /// )?.mesh;
    /// assert_relative_eq!(m.signed_volume_m3(), 1.0 / 6.0);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn signed_volume_m3(&self) -> f64 {
        (0..self.triangles.len())
            .filter_map(|i| self.triangle_corners(i))
            .map(|[a, b, c]| a.coords.dot(&b.coords.cross(&c.coords)) / 6.0)
            .sum()
    }
}

fn to_u32(i: i64, face: &crate::raw::RawFace, file: &str, n: usize) -> Result<u32, MeshError> {
    u32::try_from(i).map_err(|_| MeshError::IndexOutOfRange {
        file: file.to_owned(),
        at: face.at.clone(),
        vertex: i + face.written_base,
        vertices: n,
    })
}

fn is_degenerate(vertices: &[Point3<f64>], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let [a, b, c] = t.map(|i| vertices[i as usize]);
    let longest_sq = (b - a)
        .norm_squared()
        .max((c - b).norm_squared())
        .max((a - c).norm_squared());
    (b - a).cross(&(c - a)).norm() <= DEGENERATE_RELATIVE_AREA * longest_sq
}

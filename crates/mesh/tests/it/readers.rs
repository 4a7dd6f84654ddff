//! PLY and OBJ readers: fixtures written by another tool, hand-worked values, every error.
//!
//! The PLY fixtures in `tests/fixtures/` were written by Python's `plyfile` 1.1.5 through
//! `scripts/reference/mesh_ply_fixtures.py` (run it to regenerate them): a closed box
//! 40 × 20 × 10 mm with its lowest corner at (10, 20, 30) mm, six quads with mixed
//! windings (two inward) plus one degenerate triangle, inward vertex normals in the
//! little-endian file, extra properties and an extra `material` element.

use approx::assert_relative_eq;
use mesh::{Location, MeshError, MeshWarning, TriangleMesh, Unit, load_mesh, read_obj, read_ply};
use proptest::prelude::*;

use crate::common::fixture;

/// Metres: the box's corners and its volume and area.
const V0_M: [f64; 3] = [0.010, 0.020, 0.030];
const V6_M: [f64; 3] = [0.050, 0.040, 0.040];
const BOX_VOLUME_M3: f64 = 8e-6; // 40 × 20 × 10 mm³
const BOX_AREA_M2: f64 = 2.8e-3; // 2 (40·20 + 20·10 + 40·10) mm²

fn check_box(m: &TriangleMesh) {
    assert_eq!(m.vertices().len(), 8);
    assert_eq!(m.triangles().len(), 12);
    for (axis, expected) in V0_M.iter().enumerate() {
        assert_relative_eq!(m.vertices()[0][axis], *expected, max_relative = 1e-15);
    }
    for (axis, expected) in V6_M.iter().enumerate() {
        assert_relative_eq!(m.vertices()[6][axis], *expected, max_relative = 1e-15);
    }
    assert_relative_eq!(m.signed_volume_m3(), BOX_VOLUME_M3, max_relative = 1e-12);
    assert_relative_eq!(m.area_m2(), BOX_AREA_M2, max_relative = 1e-12);
    // Every face normal points away from the box's centre.
    let centre = nalgebra::Point3::new(0.030, 0.030, 0.035);
    for i in 0..12 {
        let [a, b, c] = m.triangle_corners(i).unwrap();
        let mid = nalgebra::Point3::from((a.coords + b.coords + c.coords) / 3.0);
        assert!(
            m.face_normal(i).unwrap().dot(&(mid - centre)) > 0.0,
            "triangle {i}"
        );
    }
}

#[test]
fn plyfile_binary_little_endian_in_millimetres() {
    let loaded = load_mesh(fixture("box_mm_binary_le.ply"), Unit::Millimetre).unwrap();
    check_box(&loaded.mesh);
    let r = &loaded.report;
    assert_eq!((r.vertices, r.faces, r.polygons_triangulated), (8, 7, 6));
    assert_eq!((r.degenerate_dropped, r.triangles), (1, 12));
    assert_eq!(
        (r.orientation.components, r.orientation.closed_components),
        (1, 1)
    );
    assert_eq!(r.orientation.boundary_edges, 0);
    // Two of the six quads were written inward: four triangles flipped.
    assert_eq!(r.orientation.flipped_triangles, 4);
    assert!(r.warnings.is_empty());
    // The stored normals are kept as written: vertex 0's points inward, (1, 1, 1)/√3.
    let n0 = loaded.mesh.vertex_normals().unwrap()[0];
    assert_relative_eq!(n0.x, 1.0 / 3f64.sqrt(), max_relative = 1e-7);
    assert_relative_eq!(n0.z, 1.0 / 3f64.sqrt(), max_relative = 1e-7);
}

#[test]
fn plyfile_ascii_and_big_endian_agree_with_little_endian() {
    let le = load_mesh(fixture("box_mm_binary_le.ply"), Unit::Millimetre)
        .unwrap()
        .mesh;
    let ascii = load_mesh(fixture("box_mm_ascii.ply"), Unit::Millimetre).unwrap();
    let be = load_mesh(fixture("box_m_binary_be.ply"), Unit::Metre).unwrap();
    check_box(&ascii.mesh);
    check_box(&be.mesh);
    assert!(ascii.mesh.vertex_normals().is_none());
    assert_eq!(ascii.report.degenerate_dropped, 1);
    assert_eq!(le.triangles(), ascii.mesh.triangles());
    assert_eq!(le.triangles(), be.mesh.triangles());
}

#[test]
fn unit_slips_are_accepted_with_a_warning_naming_the_unit() {
    // The millimetre file read as metres: a 45.8 m box.
    let loaded = load_mesh(fixture("box_mm_ascii.ply"), Unit::Metre).unwrap();
    let diagonal = (40f64.powi(2) + 20f64.powi(2) + 10f64.powi(2)).sqrt();
    match loaded.report.warnings.as_slice() {
        [MeshWarning::SuspiciousSize { diagonal_m, unit }] => {
            assert_relative_eq!(*diagonal_m, diagonal, max_relative = 1e-12);
            assert_eq!(*unit, Unit::Metre);
        }
        other => panic!("expected one size warning, got {other:?}"),
    }
    // The metre file read as millimetres: a 46 µm box.
    let loaded = load_mesh(fixture("box_m_binary_be.ply"), Unit::Millimetre).unwrap();
    match loaded.report.warnings.as_slice() {
        [MeshWarning::SuspiciousSize { diagonal_m, unit }] => {
            assert_relative_eq!(*diagonal_m, diagonal * 1e-6, max_relative = 1e-12);
            assert_eq!(*unit, Unit::Millimetre);
        }
        other => panic!("expected one size warning, got {other:?}"),
    }
}

fn body_offset(data: &[u8]) -> usize {
    let marker = b"end_header\n";
    data.windows(marker.len())
        .position(|w| w == marker)
        .unwrap()
        + marker.len()
}

#[test]
fn truncated_binary_names_the_element_and_index() {
    let data = std::fs::read(fixture("box_mm_binary_le.ply")).unwrap();
    let body = body_offset(&data);
    // 25 bytes per vertex (six float32, one uchar); 21 per quad face (uchar count,
    // four int32, int32 flags), 17 for the triangle; 6 per material entry.
    let cases = [
        (100, Location::element("vertex", 4)),
        (203, Location::element("face", 0)),
        (200 + 6 * 21 + 17 + 8, Location::element("material", 1)),
    ];
    for (cut, at) in cases {
        let err = read_ply(&data[..body + cut], Unit::Millimetre, "box.ply").unwrap_err();
        match &err {
            MeshError::Truncated { file, at: found } => {
                assert_eq!(file, "box.ply");
                assert_eq!(found, &at);
            }
            other => panic!("cut {cut}: {other:?}"),
        }
    }
    let err = read_ply(&data[..body + 100], Unit::Millimetre, "box.ply").unwrap_err();
    assert_eq!(
        err.to_string(),
        "box.ply: vertex 4: the data ends early (truncated file?)"
    );
    // The whole file reads.
    assert!(read_ply(&data, Unit::Millimetre, "box.ply").is_ok());
}

fn ascii_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(fixture("box_mm_ascii.ply")).unwrap();
    assert!(text.contains(from), "{from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn bad_input_is_a_typed_error_naming_file_element_and_index() {
    let read =
        |text: &str| read_ply(text.as_bytes(), Unit::Millimetre, "models/obj_01.ply").unwrap_err();
    let err = read(&ascii_with("4 1 2 6 5", "4 1 2 8 5"));
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: face 3: vertex index 8 out of range (8 vertices)"
    );
    let err = read(&ascii_with("4 1 2 6 5", "4 1 2 -1 5"));
    assert!(
        matches!(err, MeshError::IndexOutOfRange { vertex: -1, .. }),
        "{err}"
    );
    let err = read(&ascii_with("50 40 30", "50 nan 30"));
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: vertex 2: y is not finite (NaN)"
    );
    // Finite but absurd (found by fuzzing a binary PLY whose edge cross products
    // overflowed to NaN normals): 2e12 mm is 2e9 m.
    let err = read(&ascii_with("50 40 30", "50 2e12 30"));
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: vertex 2: y is 2000000000 m after conversion, beyond ±1000000 m \
         (a corrupt file, or a binary layout misread?)"
    );
    // The limit is on metres: 9e8 mm (900 km) is accepted, with the size warning.
    let far = read_ply(
        ascii_with("50 40 30", "50 9e8 30").as_bytes(),
        Unit::Millimetre,
        "models/obj_01.ply",
    )
    .unwrap();
    assert_eq!(far.report.warnings.len(), 1);
    let err = read(&ascii_with("50 40 30", "50 forty 30"));
    assert!(
        matches!(&err, MeshError::BadNumber { field, token, .. } if field == "y" && token == "forty")
    );
    let err = read(&ascii_with("format ascii 1.0", "format ascii 2.0"));
    assert!(matches!(err, MeshError::Header { line: 2, .. }), "{err}");
    let err = read(&ascii_with("property double y\n", ""));
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: vertex 0: the vertex element has no y property"
    );
    let err = read(&ascii_with("4 0 1 2 3", "2 0 1"));
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: face 0: a face needs at least 3 vertices, got 2"
    );
    let err = read(&ascii_with("3 0 5 5", "3 0 5"));
    assert!(matches!(err, MeshError::Truncated { .. }), "{err}");
    let err = read(
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
    );
    assert!(matches!(err, MeshError::NoVertices { .. }), "{err}");
    let err = read(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
    );
    assert_eq!(
        err.to_string(),
        "models/obj_01.ply: the mesh has no triangles (0 degenerate ones dropped)"
    );
    let err = read("solid stl\n");
    assert!(matches!(err, MeshError::Header { line: 1, .. }), "{err}");
    let err = load_mesh(fixture("box.stl"), Unit::Metre).unwrap_err();
    assert!(matches!(err, MeshError::UnknownFormat { ref extension, .. } if extension == "stl"));
    let err = load_mesh(fixture("missing.ply"), Unit::Metre).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }));
    assert!(err.to_string().contains("tests/fixtures/missing.ply"));
}

#[test]
fn all_degenerate_is_an_error_that_counts_them() {
    let err = TriangleMesh::try_from_arrays(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        &[[0, 1, 2], [0, 0, 1]],
        Unit::Metre,
        "line",
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "line: the mesh has no triangles (2 degenerate ones dropped)"
    );
}

/// A tetrahedron in millimetres with everything OBJ exporters write around `v` and `f`.
const TETRA_OBJ: &str = "\
# exported by hand
mtllib tetra.mtl
o tetra
v 0 0 0
v 10 0 0
v 0 20 0
vt 0 0
vn 0 0 1
v 0 0 30 1.0
g side
usemtl red
s off
f 1/1/1 3/1/1 2/1/1
f -4//1 -3//1 -1//1
f 1 4 3 # trailing comment
f 2/1 3/1 4/1
l 1 2
";

#[test]
fn obj_hand_worked_tetrahedron() {
    let loaded = read_obj(TETRA_OBJ.as_bytes(), Unit::Millimetre, "tetra.obj").unwrap();
    let m = &loaded.mesh;
    assert_eq!(m.vertices().len(), 4);
    assert_eq!(m.triangles().len(), 4);
    assert_relative_eq!(m.vertices()[3].z, 0.030, max_relative = 1e-15);
    assert_relative_eq!(m.vertices()[2].y, 0.020, max_relative = 1e-15);
    // Volume 10·20·30/6 = 1000 mm³; area 100 + 150 + 300 + 350 = 900 mm².
    assert_relative_eq!(m.signed_volume_m3(), 1e-6, max_relative = 1e-12);
    assert_relative_eq!(m.area_m2(), 9e-4, max_relative = 1e-12);
    // `f -4//1 -3//1 -1//1` after four vertices is (1, 2, 4), 0-based (0, 1, 3).
    let second: std::collections::BTreeSet<u32> = m.triangles()[1].into_iter().collect();
    assert_eq!(second, [0, 1, 3].into_iter().collect());
    assert_eq!(loaded.report.orientation.closed_components, 1);
    assert!(loaded.report.warnings.is_empty());
}

#[test]
fn obj_errors_name_the_line() {
    let err = read_obj(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        Unit::Metre,
        "t.obj",
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "t.obj: line 4: vertex index 9 out of range (3 vertices)"
    );
    let err = read_obj(b"v 0 0 0\nv 1 x 0\n", Unit::Metre, "t.obj").unwrap_err();
    assert!(
        matches!(
            &err,
            MeshError::BadNumber {
                at: Location::Line(2),
                ..
            }
        ),
        "{err}"
    );
    let err = read_obj(b"v 0 0\n", Unit::Metre, "t.obj").unwrap_err();
    assert!(
        matches!(
            &err,
            MeshError::Malformed {
                at: Location::Line(1),
                ..
            }
        ),
        "{err}"
    );
    let err = read_obj(b"v 0 0 inf\n", Unit::Metre, "t.obj").unwrap_err();
    assert!(
        matches!(&err, MeshError::NonFinite { field: "z", .. }),
        "{err}"
    );
    let err = read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", Unit::Metre, "t.obj").unwrap_err();
    assert!(matches!(err, MeshError::NoTriangles { .. }));
    let err = read_obj(b"", Unit::Metre, "t.obj").unwrap_err();
    assert!(matches!(err, MeshError::NoVertices { .. }));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// No input panics: the fixtures cut anywhere and with any byte changed.
    #[test]
    fn corrupted_files_never_panic(
        which in 0usize..3,
        cut in 0.0f64..=1.0,
        flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..4),
    ) {
        let name = ["box_mm_binary_le.ply", "box_mm_ascii.ply", "box_m_binary_be.ply"][which];
        let mut data = std::fs::read(fixture(name)).unwrap();
        for (at, byte) in flips {
            let i = ((at * data.len() as f64) as usize).min(data.len() - 1);
            data[i] = byte;
        }
        data.truncate((cut * data.len() as f64) as usize);
        let _ = read_ply(&data, Unit::Millimetre, name);
        let _ = read_obj(&data, Unit::Millimetre, name);
    }
}

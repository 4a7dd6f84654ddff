//! Mesh files (`object.mesh` and `nbv scene --model`): PLY (ASCII, binary little
//! and big endian) and Wavefront OBJ, both readers on every input, in metres.
//!
//! Properties: no panic or hang; an error names the file (`fuzz.ply: face 3: …`);
//! an accepted mesh has finite vertices, at least one triangle, every index in
//! range, finite face normals, and a load report that adds up (kept + dropped
//! triangles are the triangulated faces' count).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mesh::{LoadedMesh, MeshError, Unit};
use nbv_fuzz::assert_finite;

#[track_caller]
fn check(file: &str, result: Result<LoadedMesh, MeshError>) {
    match result {
        Ok(loaded) => {
            let m = &loaded.mesh;
            for v in m.vertices() {
                assert_finite(&format!("{file} vertex"), v.coords.as_slice());
            }
            assert!(
                !m.triangles().is_empty(),
                "{file}: accepted with no triangles"
            );
            let n = m.vertices().len();
            for (i, t) in m.triangles().iter().enumerate() {
                assert!(
                    t.iter().all(|&k| (k as usize) < n),
                    "{file}: triangle {i} {t:?}"
                );
                let normal = m
                    .face_normal(i)
                    .unwrap_or_else(|| panic!("{file}: no normal {i}"));
                assert_finite(&format!("{file} normal {i}"), normal.as_slice());
            }
            assert_eq!(
                loaded.report.triangles,
                m.triangles().len(),
                "{file} report"
            );
            assert!(m.area_m2().is_finite(), "{file} area");
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with(file), "{file} error names no file: {msg}");
        }
    }
}

fuzz_target!(|data: &[u8]| {
    check("fuzz.ply", mesh::read_ply(data, Unit::Metre, "fuzz.ply"));
    check("fuzz.obj", mesh::read_obj(data, Unit::Metre, "fuzz.obj"));
});

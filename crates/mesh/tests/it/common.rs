//! Meshes built by hand or by formula for the tests.

use mesh::{TriangleMesh, Unit};

/// The fixtures folder.
pub(crate) fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// A UV sphere of radius `r` about the origin: `rings` latitude bands, `segments` around.
pub(crate) fn uv_sphere(r: f64, rings: u32, segments: u32) -> TriangleMesh {
    let mut vertices = vec![[0.0, 0.0, r]];
    for i in 1..rings {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(segments);
            vertices.push([
                r * theta.sin() * phi.cos(),
                r * theta.sin() * phi.sin(),
                r * theta.cos(),
            ]);
        }
    }
    vertices.push([0.0, 0.0, -r]);
    let south = vertices.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * segments + j % segments;
    let mut triangles = Vec::new();
    for j in 0..segments {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        triangles.push([south, ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    TriangleMesh::try_from_arrays(&vertices, &triangles, Unit::Metre, "sphere")
        .unwrap()
        .mesh
}

/// A torus about the z axis: `n` × `m` quads, 2·n·m triangles (50 × 50 → 5000).
pub(crate) fn torus(major_m: f64, minor_m: f64, n: u32, m: u32) -> TriangleMesh {
    let mut vertices = Vec::new();
    for i in 0..n {
        let u = 2.0 * std::f64::consts::PI * f64::from(i) / f64::from(n);
        for j in 0..m {
            let v = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(m);
            let rho = major_m + minor_m * v.cos();
            vertices.push([rho * u.cos(), rho * u.sin(), minor_m * v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + j % m;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriangleMesh::try_from_arrays(&vertices, &triangles, Unit::Metre, "torus")
        .unwrap()
        .mesh
}

/// An L-bracket: the L-shaped profile (x, z) = (0,0) (2,0) (2,1) (1,1) (1,2) (0,2),
/// in units of `s` metres, extruded along y from 0 to `s`. Closed, 20 triangles, volume 3 s³.
/// The inner corner is at (s, ·, s): the top of the foot (z = s, s < x < 2s) faces the
/// inner side of the upright (x = s, s < z < 2s).
pub(crate) fn l_bracket(s: f64) -> TriangleMesh {
    let profile = [
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 2.0),
        (0.0, 2.0),
    ];
    let mut vertices = Vec::new();
    for y in [0.0, s] {
        for (x, z) in profile {
            vertices.push([x * s, y, z * s]);
        }
    }
    // Caps: a fan from the reflex vertex 3, which sees the whole profile.
    let mut triangles = Vec::new();
    for (a, b) in [(4, 5), (5, 0), (0, 1), (1, 2)] {
        triangles.push([3, a, b]);
        triangles.push([9, 6 + b, 6 + a]);
    }
    // Sides: one quad per profile edge.
    for k in 0..6u32 {
        let (a, b) = (k, (k + 1) % 6);
        triangles.push([a, b, b + 6]);
        triangles.push([a, b + 6, a + 6]);
    }
    TriangleMesh::try_from_arrays(&vertices, &triangles, Unit::Metre, "l-bracket")
        .unwrap()
        .mesh
}

//! Surface sampling: area weighting, outward normals, seeds, even spread.

use approx::assert_relative_eq;
use mesh::{SurfacePoint, Unit, load_mesh};
use nalgebra::Point3;

use crate::common::{fixture, l_bracket, uv_sphere};

fn nearest_gaps(points: &[SurfacePoint]) -> Vec<f64> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            points
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| (q.p_object - p.p_object).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[test]
fn area_weighted_counts_follow_face_areas() {
    let m = load_mesh(fixture("box_mm_ascii.ply"), Unit::Millimetre)
        .unwrap()
        .mesh;
    let n = 28_000;
    let points = m.sample_area_weighted(n, 11);
    // Faces: z (top, bottom) 800 mm² each, y 400, x 200, of 2800 in all.
    for (axis, area_mm2) in [(2, 800.0), (1, 400.0), (0, 200.0)] {
        let p = 2.0 * area_mm2 / 2800.0;
        let count = points.iter().filter(|s| s.normal[axis].abs() > 0.5).count() as f64;
        let sigma = (n as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (count - n as f64 * p).abs() < 5.0 * sigma,
            "axis {axis}: {count}"
        );
    }
    // Points lie on the box's surface.
    for s in &points {
        let p = s.p_object;
        assert!((0.010 - 1e-12..=0.050 + 1e-12).contains(&p.x));
        assert!((0.030 - 1e-12..=0.040 + 1e-12).contains(&p.z));
    }
}

#[test]
fn normals_point_outward_even_when_stored_inward() {
    // The little-endian fixture stores inward corner normals (1, 1, 1)/√3-style.
    let m = load_mesh(fixture("box_mm_binary_le.ply"), Unit::Millimetre)
        .unwrap()
        .mesh;
    let centre = Point3::new(0.030, 0.030, 0.035);
    let points = m.sample_area_weighted(2000, 5);
    for s in &points {
        assert_relative_eq!(s.normal.norm(), 1.0, epsilon = 1e-12);
        let face = m.face_normal(s.triangle as usize).unwrap();
        assert!(s.normal.dot(&face) > 0.0);
        assert!(s.normal.dot(&(s.p_object - centre)) > 0.0);
    }
    // Interpolated, not the face normal: some normals are off-axis.
    assert!(
        points
            .iter()
            .any(|s| s.normal.x.abs() > 0.1 && s.normal.z.abs() > 0.1)
    );
    // A sphere: the normal is the radial direction to within the facet's tilt.
    let sphere = uv_sphere(0.1, 24, 48);
    for s in sphere.sample_area_weighted(500, 2) {
        assert!(s.normal.dot(&s.p_object.coords.normalize()) > 0.99);
    }
    // An L-bracket built with its caps wound every which way.
    let bracket = l_bracket(0.05);
    let top_of_foot = bracket
        .sample_area_weighted(4000, 3)
        .into_iter()
        .filter(|s| (s.p_object.z - 0.05).abs() < 1e-12 && s.p_object.x > 0.05 + 1e-9)
        .collect::<Vec<_>>();
    assert!(!top_of_foot.is_empty());
    assert!(
        top_of_foot
            .iter()
            .all(|s| s.normal == nalgebra::Vector3::z())
    );
}

#[test]
fn seeds_repeat_and_differ() {
    let sphere = uv_sphere(0.1, 12, 24);
    assert_eq!(
        sphere.sample_area_weighted(100, 9),
        sphere.sample_area_weighted(100, 9)
    );
    assert_ne!(
        sphere.sample_area_weighted(100, 9),
        sphere.sample_area_weighted(100, 10)
    );
    assert_eq!(sphere.sample_even(50, 9), sphere.sample_even(50, 9));
    assert!(sphere.sample_even(0, 1).is_empty());
    assert_eq!(sphere.sample_even(1, 1).len(), 1);
}

#[test]
fn even_sampling_spreads_evenly_whatever_the_seed() {
    let sphere = uv_sphere(0.1, 32, 64);
    let n = 200;
    // On a sphere of area 4π r², n even points are about √(4π r² / n) ≈ 2.5 cm apart.
    let spacing = (4.0 * std::f64::consts::PI * 0.01 / n as f64).sqrt();
    for seed in 0..3 {
        let even = nearest_gaps(&sphere.sample_even(n, seed));
        let random = nearest_gaps(&sphere.sample_area_weighted(n, seed));
        let (even_min, even_max) = even
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
        let random_min = random.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            even_min > 0.6 * spacing,
            "seed {seed}: {even_min} vs {spacing}"
        );
        assert!(
            even_max < 1.3 * spacing,
            "seed {seed}: {even_max} vs {spacing}"
        );
        assert!(random_min < 0.3 * spacing, "seed {seed}: {random_min}");
    }
}

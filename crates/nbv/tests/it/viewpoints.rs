//! Viewpoint generators: geometry of the sets and of each look-at camera.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use nbv::NbvError;
use nbv::viewpoints::{Coverage, Jitter, ViewSphere, fibonacci_directions, look_at};
use pose_belief::Se3;

/// Pinhole projection for the tests only (fx = fy = 600, cx = 320, cy = 240).
fn project(t_world_camera: &Se3, p_world: &Point3<f64>) -> (f64, f64, f64) {
    let p_camera = t_world_camera.inverse().transform_point(p_world);
    (
        600.0 * p_camera.x / p_camera.z + 320.0,
        600.0 * p_camera.y / p_camera.z + 240.0,
        p_camera.z,
    )
}

fn min_pairwise_distance(dirs: &[Vector3<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..dirs.len() {
        for j in 0..i {
            best = best.min((dirs[i] - dirs[j]).norm());
        }
    }
    best
}

#[test]
fn directions_are_unit_and_evenly_spread() {
    // A Fibonacci lattice's nearest-neighbour distance is about 3.09/sqrt(n)
    // on the unit sphere (n points per 4π); hexagonal packing would give 3.81.
    // 3.0 leaves margin while failing for clumped sets (a random set of 200
    // points has minimum distance ~0.02, i.e. 0.3/sqrt(n)).
    for n in [8, 24, 48, 200] {
        let dirs = fibonacci_directions(n, Coverage::Sphere);
        assert!(dirs.iter().all(|d| (d.norm() - 1.0).abs() < 1e-12));
        let d = min_pairwise_distance(&dirs);
        assert!(d > 3.0 / (n as f64).sqrt(), "n = {n}: min distance {d}");
        let hemi = fibonacci_directions(n, Coverage::Hemisphere);
        assert!(hemi.iter().all(|d| d.z > 0.0));
        let d = min_pairwise_distance(&hemi);
        assert!(
            d > 3.0 / (2.0 * n as f64).sqrt(),
            "hemisphere n = {n}: min distance {d}"
        );
    }
}

#[test]
fn directions_fill_equal_area_bands() {
    // Archimedes: the cap above height h holds a fraction (1 − h)/2 of the
    // sphere's area; the lattice's count there is within one point of that.
    let n = 300;
    let dirs = fibonacci_directions(n, Coverage::Sphere);
    for h in [-0.8, -0.3, 0.0, 0.25, 0.9] {
        let count = dirs.iter().filter(|d| d.z > h).count() as f64;
        let expected = n as f64 * (1.0 - h) / 2.0;
        assert!(
            (count - expected).abs() <= 1.0,
            "h = {h}: {count} vs {expected}"
        );
    }
    let mean: Vector3<f64> = dirs.iter().sum::<Vector3<f64>>() / n as f64;
    assert!(mean.norm() < 0.01, "centroid {mean:?}");
}

#[test]
fn views_lie_on_each_shell_and_look_at_the_target() {
    let target = Point3::new(0.1, -0.2, 0.7);
    let up = Vector3::new(0.0, 0.3, 1.0);
    let views = ViewSphere::new(target, up, vec![0.4, 0.9], 40)
        .generate()
        .expect("valid");
    assert_eq!(views.len(), 80);
    for (i, t_world_camera) in views.iter().enumerate() {
        let radius = if i < 40 { 0.4 } else { 0.9 };
        let eye = Point3::from(*t_world_camera.translation());
        assert_relative_eq!((eye - target).norm(), radius, epsilon = 1e-12);
        // The target projects to the principal point, in front of the camera.
        let (u, v, depth) = project(t_world_camera, &target);
        assert_relative_eq!(u, 320.0, epsilon = 1e-9);
        assert_relative_eq!(v, 240.0, epsilon = 1e-9);
        assert_relative_eq!(depth, radius, epsilon = 1e-12);
        // A proper rotation.
        assert_relative_eq!(
            t_world_camera.rotation_matrix().determinant(),
            1.0,
            epsilon = 1e-12
        );
    }
}

#[test]
fn image_up_is_world_up_and_image_right_is_right() {
    let target = Point3::origin();
    let up = Vector3::z();
    for t_world_camera in ViewSphere::new(target, up, vec![0.5], 30)
        .generate()
        .expect("valid")
    {
        // A point above the target appears above the principal point.
        let (u, v, _) = project(&t_world_camera, &(target + up * 0.05));
        assert!(v < 240.0, "v = {v}");
        assert_relative_eq!(u, 320.0, epsilon = 1e-9);
        // A point to the camera's right (forward × up) appears right of centre.
        let eye = Point3::from(*t_world_camera.translation());
        let forward = (target - eye).normalize();
        let right = forward.cross(&up).normalize();
        let (u, v, _) = project(&t_world_camera, &(target + right * 0.05));
        assert!(u > 320.0, "u = {u}");
        assert_relative_eq!(v, 240.0, epsilon = 1e-9);
    }
}

#[test]
fn hemisphere_stays_on_the_up_side_for_any_up() {
    let target = Point3::new(1.0, 2.0, 3.0);
    let up = Vector3::new(1.0, 1.0, 0.0);
    let views = ViewSphere::new(target, up, vec![0.5], 25)
        .with_coverage(Coverage::Hemisphere)
        .generate()
        .expect("valid");
    for t in &views {
        let offset = t.translation() - target.coords;
        assert!(offset.dot(&up) > 0.0);
    }
}

#[test]
fn look_at_with_up_parallel_to_the_view_is_an_error() {
    let err = look_at(
        &Point3::new(0.0, 0.0, 1.0),
        &Point3::origin(),
        &Vector3::z(),
    );
    match err {
        Err(NbvError::DegenerateLookAt { reason, .. }) => {
            assert!(reason.contains("parallel to up"), "{reason}")
        }
        other => panic!("expected DegenerateLookAt, got {other:?}"),
    }
    assert!(look_at(&Point3::origin(), &Point3::origin(), &Vector3::z()).is_err());
    assert!(
        look_at(
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::origin(),
            &Vector3::zeros()
        )
        .is_err()
    );
    // Slightly off the pole is fine.
    assert!(
        look_at(
            &Point3::new(1e-3, 0.0, 1.0),
            &Point3::origin(),
            &Vector3::z()
        )
        .is_ok()
    );
}

#[test]
fn jitter_is_seeded_and_bounded() {
    let target = Point3::origin();
    let base = ViewSphere::new(target, Vector3::z(), vec![1.0], 50);
    let plain = base.generate().expect("valid");
    let max_angle_rad = 0.1;
    let a = base
        .clone()
        .with_jitter(Jitter {
            max_angle_rad,
            seed: 1,
        })
        .generate()
        .expect("valid");
    let b = base
        .clone()
        .with_jitter(Jitter {
            max_angle_rad,
            seed: 1,
        })
        .generate()
        .expect("valid");
    let c = base
        .clone()
        .with_jitter(Jitter {
            max_angle_rad,
            seed: 2,
        })
        .generate()
        .expect("valid");
    assert_eq!(a, b);
    assert_ne!(a, c);
    let mut max_seen: f64 = 0.0;
    for (p, j) in plain.iter().zip(&a) {
        let (dp, dj) = (p.translation().normalize(), j.translation().normalize());
        let angle = dp.dot(&dj).clamp(-1.0, 1.0).acos();
        assert!(angle <= max_angle_rad + 1e-12, "tilt {angle}");
        max_seen = max_seen.max(angle);
        assert_relative_eq!(j.translation().norm(), 1.0, epsilon = 1e-12);
    }
    // 50 tilts uniform in [0, 0.1]: the largest is below 0.05 with probability 2^-50.
    assert!(max_seen > 0.05, "largest tilt {max_seen}");
}

#[test]
fn invalid_parameters_are_errors() {
    let ok = ViewSphere::new(Point3::origin(), Vector3::z(), vec![1.0], 4);
    let cases = [
        ViewSphere {
            count: 0,
            ..ok.clone()
        },
        ViewSphere {
            radii_m: vec![],
            ..ok.clone()
        },
        ViewSphere {
            radii_m: vec![0.0],
            ..ok.clone()
        },
        ViewSphere {
            radii_m: vec![f64::NAN],
            ..ok.clone()
        },
        ViewSphere {
            up: Vector3::zeros(),
            ..ok.clone()
        },
        ok.clone().with_jitter(Jitter {
            max_angle_rad: -0.1,
            seed: 0,
        }),
    ];
    for case in cases {
        assert!(
            matches!(case.generate(), Err(NbvError::InvalidParameter { .. })),
            "{case:?}"
        );
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn vec3(range: f64) -> impl Strategy<Value = Vector3<f64>> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// For any non-degenerate eye, target and up: a proper rotation, the
        /// target on the optical axis, and "up" above the principal point.
        #[test]
        fn look_at_laws(eye in vec3(2.0), target in vec3(2.0), up in vec3(1.0)) {
            let forward = target - eye;
            prop_assume!(forward.norm() > 1e-3 && up.norm() > 1e-3);
            prop_assume!(forward.normalize().cross(&up.normalize()).norm() > 1e-3);
            let t = look_at(&Point3::from(eye), &Point3::from(target), &up).expect("non-degenerate");
            let r = t.rotation_matrix();
            prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).abs().max() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
            let (u, v, depth) = project(&t, &Point3::from(target));
            prop_assert!((u - 320.0).abs() < 1e-6 && (v - 240.0).abs() < 1e-6);
            prop_assert!((depth - forward.norm()).abs() < 1e-12);
            // A small step along up, seen from the camera, moves up in the image.
            let p_camera = t.inverse().transform_point(&(Point3::from(target) + up.normalize() * 1e-3));
            prop_assert!(p_camera.y < 0.0);
        }
    }
}

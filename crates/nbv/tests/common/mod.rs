//! A synthetic scene built in code: points on a sphere with outward normals,
//! cameras on a larger sphere looking at the object.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)] // Shared by several test binaries.

use camera::{Camera, ObjectPoints, PinholeIntrinsics};
use nalgebra::{Matrix3, Matrix6, Point3, Vector3};
use nbv::problem::{Candidate, ViewProblem};
use pose_belief::{PoseGaussian, Se3, So3};

/// Fibonacci-sphere directions (unit vectors), deterministic.
pub(crate) fn fibonacci(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// OpenCV camera at `eye` looking at `target`, image "down" close to world −z.
pub(crate) fn look_at(eye: Vector3<f64>, target: Vector3<f64>) -> Se3 {
    let z = (target - eye).normalize();
    let mut x = Vector3::new(0.0, 0.0, -1.0).cross(&z);
    if x.norm() < 1e-9 {
        x = Vector3::y().cross(&z);
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let r = Matrix3::from_columns(&[x, y, z]);
    Se3::from_parts(So3::try_from_matrix_normalizing(&r).unwrap(), eye)
}

/// `m` points on a sphere of radius 0.1 m (with normals if asked), `n`
/// cameras at 0.6 m looking at its centre, object at `target`.
pub(crate) fn sphere_scene(m: usize, n: usize, normals: bool) -> ViewProblem {
    let target = Vector3::new(0.1, -0.2, 0.4);
    let dirs = fibonacci(m);
    let points: Vec<Point3<f64>> = dirs.iter().map(|d| Point3::from(d * 0.1)).collect();
    let points = if normals {
        ObjectPoints::try_new(&points, Some(&dirs)).unwrap()
    } else {
        ObjectPoints::try_new(&points, None).unwrap()
    };
    let candidates = fibonacci(n)
        .iter()
        .enumerate()
        .map(|(i, d)| Candidate::new(format!("cam-{i:05}"), look_at(target + d * 0.6, target)))
        .collect();
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480).unwrap(),
        0.05,
    )
    .unwrap();
    let t_world_object = Se3::from_parts(So3::exp(&Vector3::new(0.2, -0.1, 0.3)), target);
    let mut cov =
        Matrix6::from_diagonal(&nalgebra::Vector6::new(4e-4, 4e-4, 9e-4, 0.01, 0.01, 0.02));
    cov[(0, 4)] = 5e-4;
    cov[(4, 0)] = 5e-4;
    let belief = PoseGaussian::try_new(t_world_object, cov).unwrap();
    ViewProblem::try_new(candidates, camera, 1.0, belief, points).unwrap()
}

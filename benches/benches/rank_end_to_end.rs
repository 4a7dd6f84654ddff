//! End-to-end ranking benchmark on a scene built in code: `M` points on a
//! box surface with outward normals, `N` cameras on a sphere looking at it.
//!
//! End-to-end ranking from the `nbv-benches` package: `cargo bench -p nbv-benches --bench rank_end_to_end`.
//! Throughput is in view·points, so
//! criterion's "elem/s" converts to ns per view·point as 1e9 / (elem/s).

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)] // Bench harness.

use std::hint::black_box;

use camera::{Camera, ObjectPoints, PinholeIntrinsics};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix3, Matrix6, Point3, Vector3, Vector6};
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::RankOptions;
use pose_belief::{PoseGaussian, Se3, So3};

fn fibonacci(n: usize) -> Vec<Vector3<f64>> {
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

fn look_at(eye: Vector3<f64>, target: Vector3<f64>) -> Se3 {
    let z = (target - eye).normalize();
    let mut x = Vector3::new(0.0, 0.0, -1.0).cross(&z);
    if x.norm() < 1e-9 {
        x = Vector3::y().cross(&z);
    }
    let x = x.normalize();
    let y = z.cross(&x);
    Se3::from_parts(
        So3::try_from_matrix_normalizing(&Matrix3::from_columns(&[x, y, z])).unwrap(),
        eye,
    )
}

/// About `m` points on the faces of a 0.2 x 0.15 x 0.1 m box, with normals.
fn box_points(m: usize) -> ObjectPoints {
    let half = [0.1, 0.075, 0.05];
    let per_face = m.div_ceil(6);
    let side = (per_face as f64).sqrt().ceil() as usize;
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    'faces: for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            for a in 0..side {
                for b in 0..side {
                    if pts.len() == m {
                        break 'faces;
                    }
                    let (u, v) = (
                        -1.0 + 2.0 * (a as f64 + 0.5) / side as f64,
                        -1.0 + 2.0 * (b as f64 + 0.5) / side as f64,
                    );
                    let others: Vec<usize> = (0..3).filter(|&i| i != axis).collect();
                    let mut p = [0.0; 3];
                    p[axis] = sign * half[axis];
                    p[others[0]] = u * half[others[0]];
                    p[others[1]] = v * half[others[1]];
                    let mut n = Vector3::zeros();
                    n[axis] = sign;
                    pts.push(Point3::from(p));
                    nrm.push(n);
                }
            }
        }
    }
    ObjectPoints::try_new(&pts, Some(&nrm)).unwrap()
}

fn scene(m: usize, n: usize) -> ViewProblem {
    let target = Vector3::new(0.0, 0.0, 0.5);
    let candidates = fibonacci(n)
        .iter()
        .enumerate()
        .map(|(i, d)| Candidate::new(format!("v{i:05}"), look_at(target + d * 0.8, target)))
        .collect();
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480).unwrap(),
        0.05,
    )
    .unwrap();
    let cov = Matrix6::from_diagonal(&Vector6::new(4e-4, 4e-4, 4e-4, 0.01, 0.01, 0.01));
    let belief = PoseGaussian::try_new(Se3::from_translation(target), cov).unwrap();
    ViewProblem::try_new(candidates, camera, 1.0, belief, box_points(m))
        .unwrap()
        .with_current_view(Some(look_at(Vector3::new(0.8, 0.0, 0.5), target)))
        .unwrap()
        .with_lambda(0.1)
        .unwrap()
}

fn bench_rank(c: &mut Criterion) {
    let (m, n) = (1000, 10_000);
    let problem = scene(m, n);
    let mut group = c.benchmark_group("rank_m1000_n10000");
    group.sample_size(10);
    group.throughput(Throughput::Elements((m * n) as u64));
    for threads in [1usize, 2] {
        let options = RankOptions::with_threads(Some(threads));
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| black_box(problem.rank(black_box(&options)).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_rank);
criterion_main!(benches);

//! Ranking and selection benchmarks on a scene built in code: `M` points on a
//! box surface with outward normals, `N` cameras on a sphere looking at it.
//!
//! `cargo bench -p nbv-benches --bench rank_end_to_end`; the `*_cpu_time_*` groups
//! time process CPU instead of wall time, for loaded machines. Throughput is in view·points, so
//! criterion's "elem/s" converts to ns per view·point as 1e9 / (elem/s).

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)] // Bench harness.

use std::hint::black_box;
use std::time::Duration;

use camera::{Camera, ObjectPoints, PinholeIntrinsics};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix3, Matrix6, Point3, Vector3, Vector6};
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::RankOptions;
use nbv::select::{SelectOptions, SelectionAlgorithm};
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

/// CPU time (user + system) of the whole process, from `/proc/self/stat`
/// (Linux; clock ticks of 10 ms). On a machine shared with other jobs, wall
/// time measures the load as much as the code; CPU time measures the code.
fn process_cpu_time() -> Duration {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are 14 and 15.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<u64> = after
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|f| f.parse().ok())
        .collect();
    let ticks: u64 = fields.iter().sum();
    Duration::from_millis(ticks * 10)
}

fn bench_rank_cpu_time(c: &mut Criterion) {
    let (m, n) = (1000, 10_000);
    let problem = scene(m, n);
    let mut group = c.benchmark_group("rank_cpu_time_m1000_n10000");
    group.sample_size(10);
    group.throughput(Throughput::Elements((m * n) as u64));
    for threads in [1usize, 2] {
        let options = RankOptions::with_threads(Some(threads));
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter_custom(|iters| {
                let start = process_cpu_time();
                for _ in 0..iters {
                    black_box(problem.rank(black_box(&options)).unwrap());
                }
                process_cpu_time().saturating_sub(start)
            })
        });
    }
    group.finish();
}

fn bench_view_kernel(c: &mut Criterion) {
    let m = 1000;
    let problem = scene(m, 64);
    let mut group = c.benchmark_group("view_information_m1000");
    group.throughput(Throughput::Elements(m as u64));
    group.bench_function("one_view", |b| {
        b.iter(|| black_box(problem.view_information(black_box(7)).unwrap()))
    });
    group.finish();
}

fn bench_select(c: &mut Criterion) {
    let problem = scene(1000, 10_000).information_problem(None).unwrap();
    let mut group = c.benchmark_group("select_k10_n10000");
    group.sample_size(10);
    for algorithm in [SelectionAlgorithm::LazyGreedy, SelectionAlgorithm::Greedy] {
        let options = SelectOptions::new(10)
            .with_algorithm(algorithm)
            .with_threads(Some(1));
        group.bench_function(format!("{algorithm:?}"), |b| {
            b.iter(|| black_box(problem.select(black_box(&options)).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_rank,
    bench_rank_cpu_time,
    bench_view_kernel,
    bench_select
);
criterion_main!(benches);

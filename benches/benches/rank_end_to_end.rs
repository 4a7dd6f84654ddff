//! Ranking and selection benchmarks on a generated scene, the one
//! `nbv generate --shape box --points 1000 --views 10000 --seed 0 --lambda 0.1`
//! writes: `M` points on an 8 x 6 x 10 cm box with outward normals, `N`
//! look-at cameras on a 0.5 m sphere around it (built through
//! `nbv_scene::generate`, so the bench and `nbv bench` time the same scene).
//!
//! `cargo bench -p nbv-benches --features bench --bench rank_end_to_end`; the `*_cpu_time_*` groups
//! time process CPU instead of wall time, for loaded machines. Throughput is in view·points, so
//! criterion's "elem/s" converts to ns per view·point as 1e9 / (elem/s).

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)] // Bench harness.

use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nbv::problem::ViewProblem;
use nbv::rank::{Progress, RankOptions};
use nbv::select::{SelectOptions, SelectionAlgorithm};
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};

/// Seed and trade-off of the bench scene.
const SCENE_SEED: u64 = 0;
const SCENE_LAMBDA: f64 = 0.1;

fn scene(m: usize, n: usize) -> ViewProblem {
    generate_scene(&GenerateOptions {
        shape: Shape::Box,
        points: m,
        views: n,
        seed: SCENE_SEED,
        lambda: SCENE_LAMBDA,
        ..GenerateOptions::default()
    })
    .unwrap()
    .to_problem()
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
    // The same with a progress callback, to show what the hook costs.
    let options = RankOptions::with_threads(Some(2));
    let done = AtomicUsize::new(0);
    let record = |p: Progress| done.store(p.done, Ordering::Relaxed);
    group.bench_function("threads_2_progress", |b| {
        b.iter_custom(|iters| {
            let start = process_cpu_time();
            for _ in 0..iters {
                black_box(
                    problem
                        .rank_with_progress(black_box(&options), &record)
                        .unwrap(),
                );
            }
            process_cpu_time().saturating_sub(start)
        })
    });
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
    let problem = scene(1000, 10_000)
        .information_problem(Default::default())
        .unwrap();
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

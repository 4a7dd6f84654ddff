//! Criterion benchmarks of the discrete hot paths: myopic selection (mutual
//! information of every candidate) and Bayes' update, at the lesson's size
//! (360 states, 12 views) and on a 10^6-state grid (12 views).
//!
//! Run with `cargo bench -p nbv-benches --features bench --bench discrete`.
//!
//! Each benchmark runs twice: `wall/…` with criterion's wall clock, and
//! `cpu/…` with the benchmark thread's on-CPU time from
//! `/proc/thread-self/schedstat` (Linux), which stays meaningful when other
//! jobs share the cores.

// Benchmark setup on fixed, valid inputs: a failure is a bug in the bench.
#![allow(clippy::unwrap_used)]

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{Criterion, criterion_group, criterion_main};
use discrete_belief::{
    Candidate, DiscreteBelief, FeatureVisibleModel, MyopicPlanner, Observation,
    entropy_reduction_nats, periodic_grid,
};

fn planner(num_states: usize, num_views: usize) -> (MyopicPlanner<f64>, DiscreteBelief) {
    let theta = periodic_grid(-PI, PI, num_states).unwrap();
    let views = periodic_grid(-PI, PI, num_views).unwrap();
    let model = FeatureVisibleModel::try_new(4.0).unwrap();
    let cands = views
        .iter()
        .map(|&a| Candidate::try_from_model(&model, &theta, a, 0.0).unwrap())
        .collect();
    let planner = MyopicPlanner::try_new(cands, 0.0).unwrap();
    // A non-uniform belief: three observations in.
    let mut b = DiscreteBelief::uniform(num_states).unwrap();
    for (i, z) in [(0, 1), (3, 0), (1, 1)] {
        b = planner
            .update(
                &b,
                Observation {
                    action_index: i,
                    outcome: z,
                },
            )
            .unwrap()
            .0;
    }
    (planner, b)
}

/// On-CPU time of the calling thread, ns (first field of
/// `/proc/thread-self/schedstat`).
struct CpuTime {
    wall: WallTime,
}

fn thread_cpu_ns() -> u64 {
    // The kernel folds the running slice into the counter only when the
    // thread passes through the scheduler; yielding first makes the reading
    // current instead of up to one tick stale.
    std::thread::yield_now();
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap();
    s.split_whitespace().next().unwrap().parse().unwrap()
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        self.wall.formatter()
    }
}

fn bench<M: Measurement + 'static>(c: &mut Criterion<M>, clock: &str) {
    for (name, n) in [("lesson_360x12", 360usize), ("grid_1e6x12", 1_000_000)] {
        let (p, b) = planner(n, 12);
        let mut g = c.benchmark_group(format!("{clock}/{name}"));
        if n > 10_000 {
            g.sample_size(20);
        }
        g.bench_function("select_myopic", |bench| {
            bench.iter(|| black_box(p.select(black_box(&b)).unwrap()))
        });
        g.bench_function("bayes_update", |bench| {
            let obs = Observation {
                action_index: 5,
                outcome: 1,
            };
            bench.iter(|| black_box(p.update(black_box(&b), obs).unwrap()))
        });
        g.bench_function("entropy_reduction_reference_1_view", |bench| {
            let t = p.candidates()[5].table();
            bench.iter(|| black_box(entropy_reduction_nats(black_box(&b), t).unwrap()))
        });
        g.finish();
    }
    let mut g = c.benchmark_group(format!("{clock}/grid_1e6x12"));
    g.sample_size(10);
    g.bench_function("build_12_tables", |bench| {
        let theta = periodic_grid(-PI, PI, 1_000_000).unwrap();
        let views = periodic_grid(-PI, PI, 12).unwrap();
        let model = FeatureVisibleModel::try_new(4.0).unwrap();
        bench.iter(|| {
            let n: usize = views
                .iter()
                .map(|&a| {
                    Candidate::try_from_model(&model, black_box(&theta), a, 0.0)
                        .unwrap()
                        .table()
                        .num_states()
                })
                .sum();
            black_box(n)
        })
    });
    g.finish();
}

fn bench_wall(c: &mut Criterion) {
    bench(c, "wall");
}

fn bench_cpu(c: &mut Criterion<CpuTime>) {
    bench(c, "cpu");
}

criterion_group! {
    name = wall;
    config = Criterion::default().sample_size(30);
    targets = bench_wall
}
criterion_group! {
    name = cpu;
    config = Criterion::default()
        .sample_size(30)
        .with_measurement(CpuTime { wall: WallTime });
    targets = bench_cpu
}
criterion_main!(wall, cpu);

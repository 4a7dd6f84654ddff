//! Per-view cost of the gain: 6x6 logdet kernels (hand-written, nalgebra, faer) and the full
//! gain / score / condition calls of the prepared prior.
//!
//! With `NBV_BENCH_CPU_TIME=1` it first prints ns per call measured in thread CPU time, which
//! is what to quote on a machine shared with other jobs (wall-clock figures include time spent
//! waiting for a core).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::{Mat, Par};
use fisher::{GaussianPrior, GaussianPrior6, Information, Information6};
use nalgebra::Matrix6;

fn fixture() -> (Matrix6<f64>, Matrix6<f64>) {
    // Deterministic SPD prior and a rank-6 information (no randomness needed for timing).
    let b = Matrix6::from_fn(|i, j| (((i * 7 + j * 5) % 11) as f64 - 5.0) * 0.02);
    let sigma = b * b.transpose() + Matrix6::from_diagonal_element(1e-3);
    let h = Matrix6::from_fn(|i, j| (((i * 3 + j * 7) % 13) as f64 - 6.0) * 10.0);
    (sigma, h.transpose() * h)
}

/// CPU time of this thread, from Linux's `/proc/thread-self/schedstat` (first field,
/// nanoseconds on the CPU). `None` where the file is unavailable.
fn thread_cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// Calls between two reads of the CPU clock: the calls here take tens of nanoseconds and one
/// read of schedstat a few microseconds, so batches must be large for the read to vanish.
const CPU_TIME_BATCH: u64 = 1 << 14;

/// CPU time spent per configuration by the CPU-time report.
const CPU_TIME_BUDGET: Duration = Duration::from_millis(1000);

/// CPU nanoseconds per call of `f`, over at least [`CPU_TIME_BUDGET`] of CPU time.
fn cpu_ns_per_call<O>(mut f: impl FnMut() -> O) -> Option<f64> {
    let start = thread_cpu_time()?;
    let mut calls = 0u64;
    loop {
        for _ in 0..CPU_TIME_BATCH {
            black_box(f());
        }
        calls += CPU_TIME_BATCH;
        let spent = thread_cpu_time()?.saturating_sub(start);
        if spent >= CPU_TIME_BUDGET {
            return Some(spent.as_nanos() as f64 / calls as f64);
        }
    }
}

fn print_cpu(name: &str, ns: Option<f64>) {
    match ns {
        Some(ns) => println!("cpu time {name:<40} {ns:8.2} ns/call"),
        None => println!("cpu time: /proc/thread-self/schedstat unavailable"),
    }
}

/// Thread-CPU-time figures of the 6x6 kernels and the per-view calls.
fn report_cpu_time() {
    let (sigma, j) = fixture();
    let l = sigma
        .cholesky()
        .map(|c| c.l())
        .unwrap_or_else(Matrix6::identity);
    let k = l.transpose() * j * l;
    let a = Matrix6::identity() + k;
    print_cpu(
        "cholesky6/pose_belief_try_cholesky6",
        cpu_ns_per_call(|| pose_belief::try_cholesky6(black_box(&a), "a", 0.0)),
    );
    print_cpu(
        "cholesky6/nalgebra_matrix6_cholesky",
        cpu_ns_per_call(|| black_box(&a).cholesky().map(|c| c.l())),
    );
    print_cpu(
        "half_logdet_identity_plus6",
        cpu_ns_per_call(|| fisher::fixed6::half_logdet_identity_plus6(black_box(&k))),
    );
    print_cpu(
        "GaussianPrior6::try_new",
        cpu_ns_per_call(|| GaussianPrior6::try_new(black_box(&sigma))),
    );
    print_cpu(
        "Information6::try_new",
        cpu_ns_per_call(|| Information6::try_new(black_box(&j))),
    );
    let (Ok(prior), Ok(info)) = (GaussianPrior6::try_new(&sigma), Information6::try_new(&j)) else {
        return;
    };
    print_cpu(
        "per_view_6x6/gain_nats",
        cpu_ns_per_call(|| black_box(&prior).gain_nats(black_box(&info))),
    );
    print_cpu(
        "per_view_6x6/validate_information_then_gain",
        cpu_ns_per_call(|| {
            Information6::try_new(black_box(&j)).and_then(|i| black_box(&prior).gain_nats(&i))
        }),
    );
    print_cpu(
        "per_view_6x6/score_view",
        cpu_ns_per_call(|| black_box(&prior).score_view(black_box(&info))),
    );
    print_cpu(
        "per_view_6x6/condition_update",
        cpu_ns_per_call(|| {
            let mut p = *black_box(&prior);
            p.condition(black_box(&info)).map(|g| (g, p))
        }),
    );
}

fn bench_logdet(c: &mut Criterion) {
    if std::env::var_os("NBV_BENCH_CPU_TIME").is_some() {
        report_cpu_time();
    }
    let (sigma, j) = fixture();
    let l = sigma
        .cholesky()
        .map(|c| c.l())
        .unwrap_or_else(Matrix6::identity);
    let k = l.transpose() * j * l;
    let mut group = c.benchmark_group("half_logdet_identity_plus_k_6x6");
    group.bench_function("hand_written_ln1p", |b| {
        b.iter(|| fisher::fixed6::half_logdet_identity_plus6(black_box(&k)))
    });
    group.bench_function("nalgebra_matrix6_cholesky", |b| {
        b.iter(|| {
            let m = Matrix6::identity() + black_box(&k);
            m.cholesky()
                .map(|ch| ch.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>())
        })
    });
    group.bench_function("faer_mat_llt", |b| {
        b.iter(|| {
            let kk = black_box(&k);
            let m = Mat::from_fn(6, 6, |r, c| kk[(r, c)] + if r == c { 1.0 } else { 0.0 });
            m.llt(faer::Side::Lower)
                .map(|llt| (0..6).map(|i| llt.L()[(i, i)].ln()).sum::<f64>())
        })
    });
    let mut buffer = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        6,
        Par::Seq,
        Default::default(),
    ));
    let mut work = Mat::<f64>::zeros(6, 6);
    group.bench_function("faer_cholesky_in_place_no_alloc", |b| {
        b.iter(|| {
            let kk = black_box(&k);
            for c in 0..6 {
                for r in 0..6 {
                    work[(r, c)] = kk[(r, c)] + if r == c { 1.0 } else { 0.0 };
                }
            }
            let stack = MemStack::new(&mut buffer);
            cholesky_in_place(
                work.as_mut(),
                Default::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map(|_| (0..6).map(|i| work[(i, i)].ln()).sum::<f64>())
        })
    });
    group.finish();

    // The plain factorisation A = L L^T that prepares priors and checks PSD-ness.
    let a = Matrix6::identity() + k;
    let mut group = c.benchmark_group("cholesky_6x6");
    group.bench_function("pose_belief_try_cholesky6", |b| {
        b.iter(|| pose_belief::try_cholesky6(black_box(&a), "a", 0.0))
    });
    group.bench_function("nalgebra_matrix6_cholesky", |b| {
        b.iter(|| black_box(&a).cholesky().map(|ch| ch.l()))
    });
    group.finish();
}

fn bench_gain(c: &mut Criterion) {
    let (sigma, j) = fixture();
    let prior = GaussianPrior6::try_new(&sigma).ok();
    let info = Information6::try_new(&j).ok();
    let (Some(prior), Some(info)) = (prior, info) else {
        return;
    };
    let mut group = c.benchmark_group("per_view_6x6");
    group.bench_function("gain_nats", |b| {
        b.iter(|| black_box(&prior).gain_nats(black_box(&info)))
    });
    group.bench_function("validate_information_then_gain", |b| {
        b.iter(|| {
            Information6::try_new(black_box(&j)).and_then(|i| black_box(&prior).gain_nats(&i))
        })
    });
    group.bench_function("score_view_gain_and_std", |b| {
        b.iter(|| black_box(&prior).score_view(black_box(&info)))
    });
    group.bench_function("condition_update", |b| {
        b.iter(|| {
            let mut p = *black_box(&prior);
            p.condition(black_box(&info)).map(|g| (g, p))
        })
    });
    let dynamic = prior.to_dynamic();
    let info_dyn: Information = info.into();
    group.bench_function("faer_dynamic_gain_nats_n6", |b| {
        b.iter(|| black_box(&dynamic).gain_nats(black_box(&info_dyn)))
    });
    group.finish();

    let mut group = c.benchmark_group("dynamic_gain");
    for n in [12usize, 30] {
        let sigma = Mat::from_fn(n, n, |r, c| {
            if r == c {
                1.0
            } else {
                0.1 / (1.0 + (r + c) as f64)
            }
        });
        let h = Mat::from_fn(n, n, |r, c| ((r * 3 + c * 7) % 5) as f64 - 2.0);
        let j = h.transpose() * &h;
        let (Ok(prior), Ok(info)) = (
            GaussianPrior::try_new(sigma.as_ref()),
            Information::try_new(j.as_ref()),
        ) else {
            continue;
        };
        group.bench_function(format!("gain_nats_n{n}"), |b| {
            b.iter(|| black_box(&prior).gain_nats(black_box(&info)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_logdet, bench_gain);
criterion_main!(benches);

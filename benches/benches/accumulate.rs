//! Fisher information of one view: fused pinhole kernel vs the per-point path.
//!
//! Reports time per view; divide by M for ns per view·point (criterion's
//! throughput line shows elements/s, i.e. points per second). With
//! `NBV_BENCH_CPU_TIME=1` it first prints ns per view·point measured in thread CPU
//! time, which is what to quote on a machine shared with other jobs.

use std::hint::black_box;
use std::time::Duration;

use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fisher::accumulate::{view_information, view_information_per_point};
use nalgebra::{Point3, Vector3, Vector6};
use pose_belief::{Se3, So3};

/// A deterministic scene: points on a sphere of radius 0.2 m, 1.5 m in front of the
/// camera, outward normals (about half face the camera).
fn scene(m: usize) -> (ViewProjector, ObjectPoints) {
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(525.0, 525.0, 319.5, 239.5, 640, 480)
            .unwrap_or_else(|_| unreachable!()),
        0.1,
    )
    .unwrap_or_else(|_| unreachable!());
    let t_world_camera = Se3::exp(&Vector6::new(0.1, -0.2, 0.3, 0.2, -0.1, 0.3));
    let t_camera_object = Se3::from_parts(
        So3::exp(&Vector3::new(0.4, 0.3, -0.2)),
        Vector3::new(0.05, -0.02, 1.5),
    );
    let t_world_object = t_world_camera.compose(&t_camera_object);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut pts = Vec::with_capacity(m);
    let mut ns = Vec::with_capacity(m);
    for i in 0..m {
        let y = 1.0 - 2.0 * (i as f64 + 0.5) / m as f64;
        let r = (1.0 - y * y).sqrt();
        let n = Vector3::new(
            r * (golden * i as f64).cos(),
            y,
            r * (golden * i as f64).sin(),
        );
        pts.push(Point3::from(n * 0.2));
        ns.push(n);
    }
    let points = ObjectPoints::try_new(&pts, Some(&ns)).unwrap_or_else(|_| unreachable!());
    let view = ViewProjector::try_new(&camera, &t_world_camera, &t_world_object)
        .unwrap_or_else(|_| unreachable!());
    (view, points)
}

/// CPU time of this thread, from Linux's `/proc/thread-self/schedstat` (first field,
/// nanoseconds on the CPU). On a shared machine wall-clock time includes time spent
/// waiting for a core; this does not. `None` where the file is unavailable.
fn thread_cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// CPU nanoseconds per call of `f`, over at least [`CPU_TIME_BUDGET`] of CPU time
/// (schedstat advances in scheduler ticks, so short runs read as zero).
fn cpu_ns_per_call<O>(mut f: impl FnMut() -> O) -> Option<f64> {
    let start = thread_cpu_time()?;
    let mut calls = 0u64;
    loop {
        for _ in 0..64 {
            black_box(f());
        }
        calls += 64;
        let spent = thread_cpu_time()?.saturating_sub(start);
        if spent >= CPU_TIME_BUDGET {
            return Some(spent.as_nanos() as f64 / calls as f64);
        }
    }
}

/// CPU time spent per configuration by the CPU-time report.
const CPU_TIME_BUDGET: Duration = Duration::from_millis(1500);

/// Prints ns per view·point in thread CPU time, which on this shared 2-core
/// machine is far more stable than criterion's wall-clock figures.
fn report_cpu_time(noise: PixelNoise) {
    for m in [0usize, 10, 100, 1000, 10000] {
        let (view, points) = scene(m);
        let fused =
            cpu_ns_per_call(|| view_information(black_box(&view), black_box(&points), noise));
        let slow = cpu_ns_per_call(|| {
            view_information_per_point(black_box(&view), black_box(&points), noise)
        });
        match (fused, slow) {
            (Some(f), Some(s)) => println!(
                "cpu time M={m:>5}: fused {:6.2} ns/view·point ({:8.0} ns/view), per-point path {:6.2} ns/view·point",
                f / m.max(1) as f64,
                f,
                s / m.max(1) as f64
            ),
            _ => println!("cpu time: /proc/thread-self/schedstat unavailable"),
        }
    }
}

fn bench(c: &mut Criterion) {
    let noise = PixelNoise::try_new(1.0).unwrap_or_else(|_| unreachable!());
    if std::env::var_os("NBV_BENCH_CPU_TIME").is_some() {
        report_cpu_time(noise);
    }
    for m in [10usize, 100, 1000, 10000] {
        let (view, points) = scene(m);
        let mut group = c.benchmark_group(format!("view_information/M={m}"));
        group.throughput(Throughput::Elements(m as u64));
        group.bench_function("fused", |b| {
            b.iter(|| view_information(black_box(&view), black_box(&points), black_box(noise)))
        });
        group.bench_function("per_point", |b| {
            b.iter(|| {
                view_information_per_point(black_box(&view), black_box(&points), black_box(noise))
            })
        });
        // Including the per-view setup (relative pose, centre, constants).
        group.bench_function("fused_with_setup", |b| {
            let camera = *view.camera();
            let t_wc = Se3::exp(&Vector6::new(0.1, -0.2, 0.3, 0.2, -0.1, 0.3));
            let t_wo = t_wc.compose(&Se3::from_parts(
                So3::exp(&Vector3::new(0.4, 0.3, -0.2)),
                Vector3::new(0.05, -0.02, 1.5),
            ));
            b.iter(|| {
                let v =
                    ViewProjector::try_new(black_box(&camera), black_box(&t_wc), black_box(&t_wo))
                        .unwrap_or_else(|_| unreachable!());
                view_information(&v, black_box(&points), black_box(noise))
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Pixel + Jacobian per point through `ViewProjector` (nalgebra path) and through
//! the kernel pieces (the fused path's inner loop, without accumulation).
//! With `NBV_BENCH_CPU_TIME=1` it first prints ns per point in thread CPU time
//! (wall time on a shared machine includes waiting for a core).

use std::hint::black_box;
use std::time::Duration;

use camera::{BrownConrady, Camera, Distortion, PinholeIntrinsics, ViewProjector};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Point3, Vector3, Vector6};
use pose_belief::{Se3, So3};

const M: usize = 1000;

fn points() -> Vec<Point3<f64>> {
    (0..M)
        .map(|i| {
            let s = i as f64 * 0.61803;
            Point3::new(0.2 * s.sin(), 0.2 * (1.7 * s).cos(), 0.2 * (2.3 * s).sin())
        })
        .collect()
}

fn view(distortion: Distortion) -> ViewProjector {
    let k = PinholeIntrinsics::try_new(525.0, 525.0, 319.5, 239.5, 640, 480)
        .unwrap_or_else(|_| unreachable!());
    let camera = Camera::try_new(k, distortion, 0.1).unwrap_or_else(|_| unreachable!());
    let t_wc = Se3::exp(&Vector6::new(0.1, -0.2, 0.3, 0.2, -0.1, 0.3));
    let t_wo = t_wc.compose(&Se3::from_parts(
        So3::exp(&Vector3::new(0.4, 0.3, -0.2)),
        Vector3::new(0.05, -0.02, 1.5),
    ));
    ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap_or_else(|_| unreachable!())
}

/// This thread's CPU time (`/proc/thread-self/schedstat`), if available.
fn thread_cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(Duration::from_nanos(
        s.split_whitespace().next()?.parse().ok()?,
    ))
}

/// CPU time spent per configuration (schedstat advances in scheduler ticks).
const CPU_TIME_BUDGET: Duration = Duration::from_millis(1500);

/// CPU nanoseconds per call of `f`.
fn cpu_ns_per_call<O>(mut f: impl FnMut() -> O) -> Option<f64> {
    let start = thread_cpu_time()?;
    let mut calls = 0u64;
    loop {
        for _ in 0..16 {
            black_box(f());
        }
        calls += 16;
        let spent = thread_cpu_time()?.saturating_sub(start);
        if spent >= CPU_TIME_BUDGET {
            return Some(spent.as_nanos() as f64 / calls as f64);
        }
    }
}

fn report_cpu_time(pts: &[Point3<f64>]) {
    let distorted = Distortion::BrownConrady(
        BrownConrady::try_new(-0.28, 0.07, 1e-3, -2e-3, 0.0).unwrap_or_else(|_| unreachable!()),
    );
    for (name, v) in [
        ("pinhole", view(Distortion::None)),
        ("plumb_bob", view(distorted)),
    ] {
        let ns = cpu_ns_per_call(|| {
            let mut acc = 0.0;
            for p in black_box(pts) {
                let pr = v.project(p, None);
                if let Some(h) = v.d_uv_d_xi_object(p) {
                    acc += h[(0, 3)] + pr.depth_m;
                }
            }
            acc
        });
        match ns {
            Some(ns) => println!(
                "cpu time {name}: project + d_uv_d_xi_object {:.2} ns/point",
                ns / pts.len() as f64
            ),
            None => println!("cpu time: /proc/thread-self/schedstat unavailable"),
        }
    }
    let v = view(Distortion::None);
    let kv = *v.pinhole_view().unwrap_or_else(|| unreachable!());
    if let Some(ns) = cpu_ns_per_call(|| {
        let mut acc = 0.0;
        for p in black_box(pts) {
            let pt = kv.point([p.x, p.y, p.z]);
            let w = if pt.in_front && kv.in_image(&pt) {
                1.0
            } else {
                0.0
            };
            let g = kv.reduced_rows(&pt, w);
            acc += g.u[3] + g.v[5];
        }
        acc
    }) {
        println!(
            "cpu time pinhole kernel point + reduced_rows (scalar build): {:.2} ns/point",
            ns / pts.len() as f64
        );
    }
}

fn bench(c: &mut Criterion) {
    let pts = points();
    if std::env::var_os("NBV_BENCH_CPU_TIME").is_some() {
        report_cpu_time(&pts);
    }
    let mut group = c.benchmark_group(format!("projection/M={M}"));
    group.throughput(Throughput::Elements(M as u64));
    let distorted = Distortion::BrownConrady(
        BrownConrady::try_new(-0.28, 0.07, 1e-3, -2e-3, 0.0).unwrap_or_else(|_| unreachable!()),
    );
    for (name, v) in [
        ("pinhole", view(Distortion::None)),
        ("plumb_bob", view(distorted)),
    ] {
        group.bench_function(format!("{name}/project+d_uv_d_xi_object"), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for p in black_box(&pts) {
                    let pr = v.project(p, None);
                    if let Some(h) = v.d_uv_d_xi_object(p) {
                        acc += h[(0, 3)] + pr.depth_m;
                    }
                }
                acc
            })
        });
        group.bench_function(format!("{name}/jacobians(all)"), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for p in black_box(&pts) {
                    if let Some(j) = v.jacobians(p) {
                        acc += j.d_uv_d_xi_object[(0, 3)] + j.d_uv_d_xi_camera[(1, 2)];
                    }
                }
                acc
            })
        });
    }
    let v = view(Distortion::None);
    let kv = *v.pinhole_view().unwrap_or_else(|| unreachable!());
    group.bench_function("pinhole/kernel point+reduced_rows", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for p in black_box(&pts) {
                let pt = kv.point([p.x, p.y, p.z]);
                let w = if pt.in_front && kv.in_image(&pt) {
                    1.0
                } else {
                    0.0
                };
                let g = kv.reduced_rows(&pt, w);
                acc += g.u[3] + g.v[5];
            }
            acc
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

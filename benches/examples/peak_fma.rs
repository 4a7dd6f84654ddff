//! The machine's peak f64 FMA throughput per core, for the kernel's fraction of peak
//! (`docs/performance.md`).
//!
//! `cargo run --release -p nbv-benches --example peak_fma -- [--threads T] [--seconds S]`
//!
//! For every instruction set this CPU has (detected at run time through `pulp`, as the
//! kernel dispatches): AVX-512 (8 lanes), AVX2+FMA (4 lanes) and the portable scalar
//! path, each thread runs [`CHAINS`] independent FMA chains `acc = acc · a + b` on whole
//! registers for about S seconds (default 0.5, best of 3), and the table reports GFLOP/s
//! per core (an FMA counts as 2 flops) as the median over threads, and the total over
//! the T threads (default 1). With `--format json` one JSON object per instruction set.
//!
//! Why [`CHAINS`] chains: an FMA has a latency of 4–5 cycles and a core issues two per
//! cycle, so at least 8–10 independent chains must be in flight to keep both pipes busy;
//! 12 fit in the 16 AVX2 registers next to `a` and `b` without spilling (check with
//! `objdump -d`: the inner loop is 12 `vfmadd` and a counter).

#![allow(missing_docs)] // Bench harness.

use std::hint::black_box;
use std::time::Instant;

/// Independent FMA chains per thread (see the module docs).
const CHAINS: usize = 12;
/// FMAs per chain between two clock reads (the loop's trip count is a multiple of it).
const INNER: u64 = 1 << 16;
/// Timed attempts per instruction set and thread; the best is kept.
const ATTEMPTS: usize = 3;

/// `iterations × INNER` rounds of [`CHAINS`] FMAs on registers of `S::F64_LANES` lanes.
struct FmaChains {
    iterations: u64,
}

impl pulp::WithSimd for FmaChains {
    /// A value that depends on every chain, so the work cannot be removed.
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> f64 {
        // |a| < 1 and a small b keep every chain bounded and normal (no subnormal
        // slow path, no overflow): the fixed point is b / (1 − a) = 1.
        let a = simd.splat_f64s(black_box(0.999_999));
        let b = simd.splat_f64s(black_box(1e-6));
        let mut acc = [simd.splat_f64s(black_box(0.5)); CHAINS];
        for _ in 0..self.iterations {
            for _ in 0..INNER {
                for x in &mut acc {
                    *x = simd.mul_add_e_f64s(*x, a, b);
                }
            }
        }
        acc.iter().map(|&x| simd.reduce_sum_f64s(x)).sum()
    }
}

/// One instruction set's runner: runs [`FmaChains`] and returns (flops, seconds).
type Runner = fn(u64) -> (f64, f64);

fn timed<S: pulp::Simd>(simd: S, iterations: u64) -> (f64, f64) {
    let start = Instant::now();
    let out = simd.vectorize(FmaChains { iterations });
    let seconds = start.elapsed().as_secs_f64();
    black_box(out);
    let flops = 2.0 * (S::F64_LANES * CHAINS) as f64 * (iterations * INNER) as f64;
    (flops, seconds)
}

/// `timed` on AVX-512 (0 flops if the CPU lacks it, which `instruction_sets` rules out).
#[cfg(target_arch = "x86_64")]
fn run_avx512(iterations: u64) -> (f64, f64) {
    pulp::x86::V4::try_new().map_or((0.0, 1.0), |simd| timed(simd, iterations))
}

/// `timed` on AVX2+FMA (0 flops if the CPU lacks it, which `instruction_sets` rules out).
#[cfg(target_arch = "x86_64")]
fn run_avx2(iterations: u64) -> (f64, f64) {
    pulp::x86::V3::try_new().map_or((0.0, 1.0), |simd| timed(simd, iterations))
}

/// `timed` on the portable scalar path.
fn run_scalar(iterations: u64) -> (f64, f64) {
    timed(pulp::Scalar::new(), iterations)
}

/// The instruction sets this CPU runs, widest first: (name, lanes, runner).
fn instruction_sets() -> Vec<(&'static str, usize, Runner)> {
    let mut sets: Vec<(&'static str, usize, Runner)> = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        if pulp::x86::V4::try_new().is_some() {
            sets.push(("avx512", 8, run_avx512));
        }
        if pulp::x86::V3::try_new().is_some() {
            sets.push(("avx2+fma", 4, run_avx2));
        }
    }
    sets.push(("scalar", 1, run_scalar));
    sets
}

/// GFLOP/s of one thread: a short calibration, then the best of [`ATTEMPTS`] runs of
/// about `seconds` each.
fn per_thread(run: Runner, seconds: f64) -> f64 {
    let (_, calib) = run(1);
    let iterations = ((seconds / calib.max(1e-9)).ceil() as u64).max(1);
    (0..ATTEMPTS)
        .map(|_| {
            let (flops, s) = run(iterations);
            flops / s.max(1e-12) / 1e9
        })
        .fold(0.0, f64::max)
}

fn main() {
    let mut threads = 1usize;
    let mut seconds = 0.5f64;
    let mut json = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--threads" => threads = args.next().and_then(|v| v.parse().ok()).unwrap_or(1),
            "--seconds" => seconds = args.next().and_then(|v| v.parse().ok()).unwrap_or(0.5),
            "--format" => json = args.next().is_some_and(|v| v == "json"),
            other => {
                eprintln!(
                    "peak_fma: unknown argument {other:?} (--threads T, --seconds S, --format table|json)"
                );
                std::process::exit(2);
            }
        }
    }
    let threads = threads.max(1);
    if !json {
        println!(
            "peak f64 FMA throughput, {CHAINS} chains, {threads} thread(s), best of {ATTEMPTS} × {seconds} s"
        );
        println!(
            "{:<10} {:>5} {:>18} {:>16}",
            "isa", "lanes", "GFLOP/s per core", "GFLOP/s total"
        );
    }
    for (name, lanes, run) in instruction_sets() {
        let mut per_core: Vec<f64> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|_| scope.spawn(move || per_thread(run, seconds)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or(0.0))
                .collect()
        });
        per_core.sort_by(f64::total_cmp);
        let median = per_core[per_core.len() / 2];
        let total: f64 = per_core.iter().sum();
        if json {
            println!(
                "{{\"isa\": \"{name}\", \"lanes\": {lanes}, \"threads\": {threads}, \"gflops_per_core\": {median:.3}, \"gflops_total\": {total:.3}}}"
            );
        } else {
            println!("{name:<10} {lanes:>5} {median:>18.2} {total:>16.2}");
        }
    }
}

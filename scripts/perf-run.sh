#!/usr/bin/env bash
# One timing run for docs/performance.md: the CPU, the numpy reference, two `nbv`
# binaries interleaved (1 and 2 threads, medians), `nbv rank` end to end, and the
# peak-FMA microbenchmark, printed as one table.
#
#   scripts/perf-run.sh BASELINE_NBV NEW_NBV
#
# BASELINE_NBV is e.g. a release build of main, NEW_NBV one of the branch under test.
# Sizes and repetitions come from the environment (defaults are the issue's figures):
#   PERF_VIEWS=10000 PERF_POINTS=1000   the large scene (nbv generate --shape box)
#   PERF_SMALL_POINTS=6                 the fixed-cost scene (same views)
#   PERF_ROUNDS=3                       interleaved rounds (medians over rounds)
#   PERF_REPEAT=5                       repetitions inside each `nbv bench` (its median)
#   PERF_PEAK_SECONDS=0.5               per attempt of the peak-FMA benchmark
#   PEAK_FMA=path                       a built peak_fma; else it is built with cargo
#   PERF_DIR=dir                        where scenes and outputs go (default: a temp dir)
#   PERF_NUMPY=0                        skip the numpy reference
# A smoke test on tiny sizes:
#   PERF_VIEWS=50 PERF_POINTS=40 PERF_ROUNDS=1 PERF_REPEAT=1 PERF_PEAK_SECONDS=0.01 \
#     scripts/perf-run.sh target/release/nbv target/release/nbv
set -euo pipefail

if [[ $# -ne 2 ]]; then
    sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi
base=$1
new=$2
for bin in "$base" "$new"; do
    [[ -x $bin ]] || { echo "perf-run: $bin is not an executable" >&2; exit 2; }
done

here=$(cd "$(dirname "$0")/.." && pwd)
views=${PERF_VIEWS:-10000}
points=${PERF_POINTS:-1000}
small=${PERF_SMALL_POINTS:-6}
rounds=${PERF_ROUNDS:-3}
repeat=${PERF_REPEAT:-5}
peak_seconds=${PERF_PEAK_SECONDS:-0.5}
dir=${PERF_DIR:-$(mktemp -d -t nbv-perf.XXXXXX)}
mkdir -p "$dir"

# A JSON field of a one-object JSON text on stdin.
field() { python3 -c 'import json,sys; print(json.load(sys.stdin)[sys.argv[1]])' "$1"; }
# The median of the numbers on stdin, one per line.
median() { python3 -c 'import statistics,sys; v=[float(x) for x in sys.stdin.read().split()]; print(statistics.median(v) if v else float("nan"))'; }
# Wall seconds of a command (stdout to a file).
wall() {
    local out=$1; shift
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >"$out"
    t1=$(date +%s.%N)
    python3 -c "print($t1 - $t0)"
}

echo "== CPU"
lscpu | grep -E '^(Model name|CPU family|Model|Thread\(s\) per core|Core\(s\) per socket|CPU\(s\)):' || true
flags=$(lscpu | sed -n 's/^Flags: *//p' | tr ' ' '\n' | grep -E '^(fma|avx2|avx512.*)$' | tr '\n' ' ')
echo "SIMD flags: ${flags:-none}"
echo "versions: base $("$base" --version), new $("$new" --version)"
echo "scenes in $dir"

big=$dir/scene-$points.json
tiny=$dir/scene-$small.json
"$new" generate --shape box --points "$points" --views "$views" --seed 0 --lambda 0.1 --output "$big"
"$new" generate --shape box --points "$small" --views "$views" --seed 0 --lambda 0.1 --output "$tiny"

numpy_ns=nan
if [[ ${PERF_NUMPY:-1} != 0 ]]; then
    echo "== numpy reference"
    line=$(python3 "$here/scripts/reference/numpy_rank_bench.py" --points "$points" --views "$views" --repeat "$rounds")
    echo "$line"
    numpy_ns=$(sed -n 's/.*= \([0-9.]*\) ns per view-point.*/\1/p' <<<"$line")
fi

echo "== nbv bench, $rounds interleaved rounds"
declare -A samples
for ((r = 1; r <= rounds; r++)); do
    for threads in 1 2; do
        for which in base new; do
            bin=$base; [[ $which == new ]] && bin=$new
            for scene in big tiny; do
                file=$big; [[ $scene == tiny ]] && file=$tiny
                json=$("$bin" bench "$file" --threads "$threads" --repeat "$repeat" --format json)
                key=$which.$scene.$threads
                samples[$key.vp]+="$(field time_per_view_point <<<"$json") "
                samples[$key.s]+="$(field median_time <<<"$json") "
            done
            # End to end: parse, rank, write.
            s=$(wall "$dir/rank-$which.json" "$bin" rank "$big" --format json --threads "$threads")
            samples[$which.e2e.$threads]+="$s "
            # The split, from binaries that have `rank --timings` (stderr).
            if "$bin" rank --help | grep -q -- --timings; then
                "$bin" rank "$big" --format json --threads "$threads" --timings 2>>"$dir/timings-$which-$threads.txt" >/dev/null
            fi
        done
    done
done

echo "== peak FMA"
peak=${PEAK_FMA:-}
if [[ -z $peak ]]; then
    (cd "$here" && cargo build --release --quiet -p nbv-benches --example peak_fma)
    peak=${CARGO_TARGET_DIR:-$here/target}/release/examples/peak_fma
fi
"$peak" --threads 1 --seconds "$peak_seconds" | tee "$dir/peak-1.txt"
"$peak" --threads 2 --seconds "$peak_seconds" | tee "$dir/peak-2.txt"

echo "== gains, base vs new (rank JSON of the large scene)"
python3 - "$dir/rank-base.json" "$dir/rank-new.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ga = {v["id"]: v["gain"] for v in a["views"]}
gb = {v["id"]: v["gain"] for v in b["views"]}
worst = max(abs(ga[k] - gb[k]) / max(abs(ga[k]), 1e-300) for k in ga) if ga else 0.0
order = [v["id"] for v in a["views"]] == [v["id"] for v in b["views"]]
print(f"max relative gain difference {worst:.3e}; same order: {order}")
EOF

med() { median <<<"${samples[$1]}"; }
sec() { python3 -c "print(f'{$1:.4f}')"; }
ns() { python3 -c "print(f'{$1 * 1e9:.2f}')"; }
echo
echo "== results (medians of $rounds rounds; numpy: best of $rounds)"
printf '%-52s %12s %12s\n' "figure" "base" "new"
for threads in 1 2; do
    printf '%-52s %12s %12s\n' "ns per view·point, $views × $points, $threads thread(s)" \
        "$(ns "$(med base.big.$threads.vp)")" "$(ns "$(med new.big.$threads.vp)")"
done
for threads in 1 2; do
    printf '%-52s %12s %12s\n' "ns per view, $views × $small, $threads thread(s)" \
        "$(ns "$(med base.tiny.$threads.s) / $views")" "$(ns "$(med new.tiny.$threads.s) / $views")"
done
for threads in 1 2; do
    printf '%-52s %12s %12s\n' "s, nbv rank --format json end to end, $threads thread(s)" \
        "$(sec "$(med base.e2e.$threads)")" "$(sec "$(med new.e2e.$threads)")"
    printf '%-52s %12s %12s\n' "s, of which ranking (nbv bench), $threads thread(s)" \
        "$(sec "$(med base.big.$threads.s)")" "$(sec "$(med new.big.$threads.s)")"
done
for threads in 1 2; do
    b=$(med base.big.$threads.vp)
    n=$(med new.big.$threads.vp)
    printf '%-52s %12s %12s\n' "speed-up over numpy ($numpy_ns ns), $threads thread(s)" \
        "$(python3 -c "print(f'{$numpy_ns / ($b * 1e9):.1f}x')")" \
        "$(python3 -c "print(f'{$numpy_ns / ($n * 1e9):.1f}x')")"
done
for which in base new; do
    for threads in 1 2; do
        f=$dir/timings-$which-$threads.txt
        [[ -s $f ]] && echo "$which, $threads thread(s), nbv rank --timings: $(tail -n 1 "$f")"
    done
done
echo "peak FMA: see above (GFLOP/s per core); outputs kept in $dir"

#!/usr/bin/env bash
# The fuzz campaign (docs/fuzzing.md): cargo-fuzz (libFuzzer) targets in fuzz/,
# built on stable rustc with RUSTC_BOOTSTRAP=1 and without a sanitizer, run one
# at a time, each as one process.
#
#   scripts/fuzz.sh --smoke            every target ~6 s on its committed corpus
#                                      (fuzz/corpus/<target>, not modified); CI runs this
#   scripts/fuzz.sh --minutes N        every target N minutes in turn, new inputs kept in
#                                      fuzz/campaign/<target> (gitignored); a crash is
#                                      counted and the target restarted, at most 5 times
#   scripts/fuzz.sh --cmin             merge fuzz/campaign/<target> into the committed
#                                      corpus, minimised (libFuzzer -merge=1)
#   ... [TARGET...]                    only these targets (default: all)
#
# Prints executions and crashes per target; exits 1 if any target crashed or hung.
# Crashing inputs are saved in fuzz/artifacts/<target>/. Reproduce one with
#   RUSTC_BOOTSTRAP=1 cargo fuzz run --sanitizer none -a <target> <file>
#
# Environment: CARGO_TARGET_DIR (default fuzz/target), NBV_FUZZ_STRICT=1 (crash on
# the known findings that the targets otherwise skip), NBV_FUZZ_SMOKE_S (seconds per
# target for --smoke, default 6).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fuzz="$root/fuzz"
# Stable rustc, nightly-only flags allowed (libFuzzer's coverage instrumentation).
export RUSTC_BOOTSTRAP=1
# No sanitizer: the workspace forbids `unsafe`, the campaign hunts panics, hangs and
# property violations, and ASan would slow both the build and every execution.
# -a keeps debug assertions and overflow checks on.
BUILD_FLAGS=(--sanitizer none -a)
# A single input running this long is a hang.
TIMEOUT_S=10
MAX_RESTARTS=5
# --cmin keeps inputs up to this size (the bundled scenes' trimmed seeds are ~2.5 kB).
CMIN_MAX_BYTES=3000

mode=""
minutes=""
targets=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --smoke) mode=smoke ;;
        --minutes) mode=long; minutes="${2:?--minutes needs N}"; shift ;;
        --cmin) mode=cmin ;;
        -h | --help) sed -n '2,22p' "${BASH_SOURCE[0]}"; exit 0 ;;
        -*) echo "error: unknown option $1" >&2; exit 2 ;;
        *) targets+=("$1") ;;
    esac
    shift
done
[[ -n "$mode" ]] || { echo "error: give --smoke, --minutes N or --cmin" >&2; exit 2; }
if [[ "$mode" == long && ! "$minutes" =~ ^[0-9]+$ ]]; then
    echo "error: --minutes needs a whole number, not '$minutes'" >&2
    exit 2
fi

cd "$fuzz"
if [[ ${#targets[@]} -eq 0 ]]; then
    mapfile -t targets < <(cargo fuzz list)
fi

# fuzz/ has its own committed Cargo.lock; `cargo fuzz build` has no --locked, so
# check it first (it goes stale when a workspace crate changes its dependencies).
if ! cargo metadata --locked --format-version 1 >/dev/null 2>&1; then
    echo "error: fuzz/Cargo.lock is out of date; run" >&2
    echo "  cargo update --manifest-path fuzz/Cargo.toml --workspace  (and commit it)" >&2
    exit 1
fi
echo "+ cargo fuzz build ${BUILD_FLAGS[*]}"
cargo fuzz build "${BUILD_FLAGS[@]}"
host="$(rustc -vV | sed -n 's/^host: //p')"
bin_dir="${CARGO_TARGET_DIR:-$fuzz/target}/$host/release"

# run TARGET SECONDS CORPUS_DIR... : one libFuzzer process; sets $execs, $crashed.
run_once() {
    local target="$1" seconds="$2"
    shift 2
    local log
    log="$(mktemp)"
    mkdir -p "$fuzz/artifacts/$target"
    set +e
    "$bin_dir/$target" "$@" -max_total_time="$seconds" -timeout="$TIMEOUT_S" \
        -print_final_stats=1 -artifact_prefix="$fuzz/artifacts/$target/" >"$log" 2>&1
    local rc=$?
    set -e
    execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
    execs="${execs:-0}"
    crashed=0
    if [[ $rc -ne 0 ]] || grep -q '^SUMMARY: libFuzzer' "$log"; then
        crashed=1
        grep -E "panicked at|^SUMMARY|Test unit written|ALARM" "$log" -A1 | head -8 | sed 's/^/    /'
    fi
    rm -f "$log"
}

total_crashes=0
summary=()
case "$mode" in
    smoke)
        seconds="${NBV_FUZZ_SMOKE_S:-6}"
        for t in "${targets[@]}"; do
            scratch="$(mktemp -d)"
            # New inputs go to the scratch directory (the first one), never the corpus.
            run_once "$t" "$seconds" "$scratch" "$fuzz/corpus/$t"
            rm -rf "$scratch"
            summary+=("$(printf '%-16s %12s execs %3s crashes' "$t" "$execs" "$crashed")")
            total_crashes=$((total_crashes + crashed))
        done
        ;;
    long)
        for t in "${targets[@]}"; do
            work="$fuzz/campaign/$t"
            mkdir -p "$work"
            deadline=$((SECONDS + 60 * minutes))
            t_execs=0
            t_crashes=0
            start=$SECONDS
            while ((SECONDS < deadline && t_crashes <= MAX_RESTARTS)); do
                run_once "$t" "$((deadline - SECONDS))" "$work" "$fuzz/corpus/$t"
                t_execs=$((t_execs + execs))
                t_crashes=$((t_crashes + crashed))
                ((crashed)) || break
            done
            summary+=("$(printf '%-16s %12s execs %3s crashes %6ss' "$t" "$t_execs" "$t_crashes" "$((SECONDS - start))")")
            total_crashes=$((total_crashes + t_crashes))
        done
        ;;
    cmin)
        # Kept small for the repository: inputs up to CMIN_MAX_BYTES only, and a
        # set that covers every edge (-use_counters=0: hit counts add no inputs).
        for t in "${targets[@]}"; do
            mkdir -p "$fuzz/corpus/$t" "$fuzz/campaign/$t"
            merged="$(mktemp -d)"
            small="$(mktemp -d)"
            # One directory at a time: libFuzzer names inputs by their SHA-1, so the
            # same input may be in both.
            for dir in "$fuzz/corpus/$t" "$fuzz/campaign/$t"; do
                find "$dir" -type f -size -"$((CMIN_MAX_BYTES + 1))"c -exec cp -f -t "$small" {} +
            done
            "$bin_dir/$t" -merge=1 -use_counters=0 -timeout="$TIMEOUT_S" "$merged" "$small" \
                >/dev/null 2>&1
            rm -rf "$small"
            rm -rf "$fuzz/corpus/$t"
            mv "$merged" "$fuzz/corpus/$t"
            summary+=("$(printf '%-16s %5s files %8s bytes' "$t" "$(ls "$fuzz/corpus/$t" | wc -l)" \
                "$(cat "$fuzz/corpus/$t"/* 2>/dev/null | wc -c)")")
        done
        ;;
esac

echo
echo "fuzz $mode summary ($(date -u +%Y-%m-%dT%H:%MZ), $(lscpu | sed -n 's/^Model name: *//p' | head -1)):"
printf '  %s\n' "${summary[@]}"
if ((total_crashes > 0)); then
    echo "error: $total_crashes crash(es); inputs in fuzz/artifacts/" >&2
    exit 1
fi

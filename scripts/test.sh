#!/usr/bin/env bash
# Every test: the Rust workspace's (unit, integration and doc tests), then the Python
# package's: build crates/nbv-py into a fresh venv with pip, run its pytest suite.
# README's test command and .ci/run's test step.
#
#   scripts/test.sh              both
#   scripts/test.sh --python     the Python part only (after a `cargo test --workspace`)
#
# The Python part needs only PyPI: pip installs numpy and pytest into the venv, and
# maturin (pinned in crates/nbv-py/pyproject.toml) into pip's isolated build
# environment; pip's cache (~/.cache/pip) makes a repeat install a local copy.
# The extension is built with cargo's dev profile into the workspace's target
# directory, so the dependencies `cargo test` compiled (profile.dev builds them at
# opt-level 3) are reused; only the pyo3 crates and nbv-py itself are compiled again
# (maturin sets PYO3_BUILD_EXTENSION_MODULE, which pyo3's build script watches).
#
# Environment: NBV_PYTHON (interpreter for the venv, default python3), NBV_PY_VENV
# (where to make it, default $target/py-venv; removed and made afresh each run),
# CARGO_TARGET_DIR, NBV_PY_DASK=0 (skip installing Dask; the suite's cluster test
# then skips).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"

run() {
    echo "+ $*"
    "$@"
}

if [[ "${1:-}" != "--python" ]]; then
    run cargo test --workspace --locked
fi

py_start=$SECONDS
python="${NBV_PYTHON:-python3}"
venv="${NBV_PY_VENV:-$target/py-venv}"
rm -rf "$venv"
run "$python" -m venv "$venv"
pip=("$venv/bin/python" -m pip --disable-pip-version-check)
packages=(numpy pytest)
if [[ "${NBV_PY_DASK:-1}" != 0 ]]; then
    packages+=("dask[distributed]")
fi
run "${pip[@]}" install --quiet "${packages[@]}"
# The dev profile reuses the test build's dependencies (see above); --locked as every
# build in CI.
echo "+ MATURIN_PEP517_ARGS=\"--profile dev --locked\" pip install ./crates/nbv-py"
MATURIN_PEP517_ARGS="--profile dev --locked" CARGO_TARGET_DIR="$target" \
    "${pip[@]}" install --quiet ./crates/nbv-py
# The tests compare with the `nbv` binary that `cargo test` built.
nbv_bin="${NBV_BIN:-$target/debug/nbv}"
if [[ ! -x "$nbv_bin" ]]; then
    run cargo build --locked -p nbv-cli
fi
# Run from the tests' folder with the installed package, not the source tree.
(
    cd crates/nbv-py/tests
    echo "+ NBV_BIN=$nbv_bin pytest -q crates/nbv-py/tests"
    NBV_BIN="$nbv_bin" "$venv/bin/python" -m pytest -q -p no:cacheprovider .
)
echo "python step (venv, installs, extension build, pytest): $((SECONDS - py_start)) s"

"""Shared fixtures: the repository's bundled scenes and the `nbv` command to compare with.

The command is ``$NBV_BIN`` (scripts/test.sh sets it to the binary `cargo test` built),
else ``target/debug/nbv`` under ``$CARGO_TARGET_DIR`` or the repository, else ``nbv`` on
the PATH. The comparisons with the command are the point of these tests, so a missing
binary is an error, not a skip.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
SCENES = sorted((REPO / "examples" / "scenes").glob("*.json"))


def _find_nbv():
    candidates = []
    if os.environ.get("NBV_BIN"):
        candidates.append(Path(os.environ["NBV_BIN"]))
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    candidates += [target / "debug" / "nbv", target / "release" / "nbv"]
    on_path = shutil.which("nbv")
    if on_path:
        candidates.append(Path(on_path))
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    return None


@pytest.fixture(scope="session")
def nbv_bin():
    path = _find_nbv()
    if path is None:
        pytest.fail("no nbv binary: build it (cargo build -p nbv-cli) or set NBV_BIN")
    return path


@pytest.fixture(scope="session")
def cli(nbv_bin):
    """Runs `nbv ARGS...` and returns its stdout (fails the test on a non-zero exit)."""

    def run(*args, stdin=None):
        out = subprocess.run(
            [str(nbv_bin), *map(str, args)],
            input=stdin,
            capture_output=True,
            text=True,
            check=False,
        )
        assert out.returncode == 0, out.stderr
        return out.stdout

    return run


@pytest.fixture(scope="session")
def demo_path():
    return REPO / "examples" / "scenes" / "demo.json"

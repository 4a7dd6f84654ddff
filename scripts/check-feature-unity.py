#!/usr/bin/env python3
"""Check that the binaries newcomers run build with the features `cargo test --workspace` uses.

`cargo run -p nbv-cli` (the README's main job), `cargo run -p nbv-examples` and the Python
package's build (maturin builds nbv-py alone) resolve the
features of their own dependencies only; `cargo test --workspace` resolves them for the
whole workspace, dev-dependencies included. Any dependency whose features differ is
compiled twice, with everything above it (crates/workspace-hack/Cargo.toml says why this
matters). This script compares the two feature sets with `cargo tree` (offline, no build)
and exits 1 with what to add to crates/workspace-hack/Cargo.toml when they differ.

    python3 scripts/check-feature-unity.py [PACKAGE...]   (default: nbv-cli nbv-examples nbv-py)
"""

import subprocess
import sys


def features(args):
    """Package -> enabled features, from `cargo tree -f '{p}|{f}'`."""
    out = subprocess.run(
        ["cargo", "tree", "--offline", "--locked", "--prefix", "none", "--no-dedupe",
         "-f", "{p}|{f}"] + args,
        check=True, capture_output=True, text=True,
    ).stdout
    found = {}
    for line in out.splitlines():
        if "|" not in line:
            continue
        package, flags = line.split("|", 1)
        package = package.replace("(*)", "").replace("(proc-macro)", "").strip()
        found.setdefault(package, set()).update(
            f.strip() for f in flags.replace("(*)", "").split(",") if f.strip()
        )
    return found


def main():
    packages = sys.argv[1:] or ["nbv-cli", "nbv-examples", "nbv-py"]
    workspace = features(["--workspace", "-e", "normal,build,dev"])
    drift = 0
    for package in packages:
        alone = features(["-p", package, "-e", "normal,build"])
        for dep in sorted(alone):
            missing = sorted(workspace.get(dep, set()) - alone[dep])
            extra = sorted(alone[dep] - workspace.get(dep, set()))
            if missing or extra:
                drift += 1
                print(f"{package}: {dep}: missing {missing} extra {extra}")
    if drift:
        print(
            "error: these dependencies would be compiled twice; give "
            "crates/workspace-hack/Cargo.toml the missing features",
            file=sys.stderr,
        )
        sys.exit(1)
    print(f"feature sets agree for {', '.join(packages)}")


if __name__ == "__main__":
    main()

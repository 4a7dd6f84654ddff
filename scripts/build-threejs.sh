#!/usr/bin/env bash
# Vendors three.js for the page `nbv view` writes: fetches the pinned npm
# package, checks it against the pinned integrity, and copies the few files the
# page inlines into crates/nbv-cli/assets/three/, unchanged. The Rust side
# embeds them with include_str! (crates/nbv-cli/src/view/page.rs), so the
# page is one HTML file that opens offline.
#
# What is vendored, and why only this: the two minified ES modules of the
# WebGL build (three.core.min.js, three.module.min.js: the core and the WebGL
# renderer) and OrbitControls.js (mouse orbit, pan and zoom; an addon, shipped
# unminified). 0.185.1 is the newest release that ships minified builds
# (0.186 dropped them); nothing else from examples/ is used.
#
# How the page loads them: each file sits in a <script type="text/plain">
# block; the page turns them into blob: URLs, pointing the module's
# `from"./three.core.min.js"` and OrbitControls' `from 'three'` at those
# URLs, and imports them (a file:// page cannot import sibling files). The
# --check mode makes sure those specifiers are still there.
#
# Usage:
#   scripts/build-threejs.sh           # npm pack three@VERSION, check, copy
#   scripts/build-threejs.sh --check   # offline: the vendored files are the
#                                      # pinned ones and the page can inline them
#
# Updating: change VERSION and TARBALL_SHA512 (npm view three@V dist.integrity),
# run this script, then put the new file checksums it prints into
# FILE_SHA256 and the version into crates/nbv-cli/assets/three/README.md.
set -euo pipefail

VERSION=0.185.1
# npm's dist.integrity of three@0.185.1 (base64 SHA-512 of the tarball).
TARBALL_SHA512=5aojFCXKwnjBRZvUnt3WFfEcvUJgkN5LlijRFN95hMy8WVkG4I0QNcJE+OuWvuJ0bOdStrbfXn0pkd6/QyiAlg==
# Package path -> vendored name, and the vendored file's SHA-256.
FILES=(
    "build/three.core.min.js:three.core.min.js"
    "build/three.module.min.js:three.module.min.js"
    "examples/jsm/controls/OrbitControls.js:OrbitControls.js"
    "LICENSE:LICENSE"
)
declare -A FILE_SHA256=(
    [three.core.min.js]=05b2609338c76cd65daf74f3ac515bc9a5045e1b3b33edc07d8c9bd55250fa90
    [three.module.min.js]=86bcee248b64f44bcfc23c331ae74619061957d59cab040171dcb6fb5900beb6
    [OrbitControls.js]=faabb4e8dfd9235ee4a9fd7c9a3d75f90f1689dbd4944bd6fd32117dacec5f93
    [LICENSE]=8b378ebe60e2fe500158cb0ac71cb5e8b7d92953c2abcc63a0eb90499653b5bc
)

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/crates/nbv-cli/assets/three"

mode="write"
case "${1:-}" in
    "") ;;
    --check) mode="check" ;;
    *) echo "usage: $0 [--check]" >&2; exit 2 ;;
esac

# Occurrences of a fixed string in a file (the minified files are one line).
count() {
    { grep -oF -- "$1" "$2" || true; } | wc -l
}

# The checks the page relies on, on the files in directory $1.
check_files() {
    local dir="$1" failed=0 name sum
    for name in "${!FILE_SHA256[@]}"; do
        if [[ ! -f "$dir/$name" ]]; then
            echo "error: $dir/$name is missing" >&2
            failed=1
            continue
        fi
        sum="$(sha256sum "$dir/$name" | cut -d' ' -f1)"
        if [[ "$sum" != "${FILE_SHA256[$name]}" ]]; then
            echo "error: $name: SHA-256 $sum, pinned ${FILE_SHA256[$name]}" >&2
            failed=1
        fi
    done
    for name in three.core.min.js three.module.min.js OrbitControls.js; do
        [[ -f "$dir/$name" ]] || continue
        if grep -qi '</script' "$dir/$name"; then
            echo "error: $name contains '</script', which would end its inline block early" >&2
            failed=1
        fi
    done
    if [[ -f "$dir/three.module.min.js" && $(count 'from"./three.core.min.js"' "$dir/three.module.min.js") -lt 1 ]]; then
        echo "error: three.module.min.js no longer imports from\"./three.core.min.js\"; update view.js's loader" >&2
        failed=1
    fi
    if [[ -f "$dir/OrbitControls.js" && $(count "from 'three'" "$dir/OrbitControls.js") -ne 1 ]]; then
        echo "error: OrbitControls.js must import from 'three' exactly once; update view.js's loader" >&2
        failed=1
    fi
    if ! grep -q "three@$VERSION" "$dir/README.md" 2>/dev/null; then
        echo "error: $dir/README.md does not name three@$VERSION" >&2
        failed=1
    fi
    return $failed
}

if [[ "$mode" == "check" ]]; then
    if check_files "$dest"; then
        total="$(cat "$dest"/three.core.min.js "$dest"/three.module.min.js "$dest"/OrbitControls.js | wc -c)"
        echo "crates/nbv-cli/assets/three is three@$VERSION as pinned ($total bytes of script)"
        exit 0
    fi
    echo "error: the vendored three.js is not the pinned one; run scripts/build-threejs.sh" >&2
    exit 1
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "three@$VERSION" >/dev/null)
tarball="$work/three-$VERSION.tgz"
got="$(openssl dgst -sha512 -binary "$tarball" | base64 -w0)"
if [[ "$got" != "$TARBALL_SHA512" ]]; then
    echo "error: three-$VERSION.tgz has SHA-512 $got, pinned $TARBALL_SHA512" >&2
    exit 1
fi
tar xzf "$tarball" -C "$work"
mkdir -p "$dest"
for pair in "${FILES[@]}"; do
    src="${pair%%:*}"
    name="${pair#*:}"
    cp "$work/package/$src" "$dest/$name"
    echo "$(sha256sum "$dest/$name" | cut -d' ' -f1)  $name"
done
check_files "$dest"
echo "vendored three@$VERSION into $dest"

# Sourced by the headless-Chromium checks (check-rendered-math.sh,
# check-view-page.sh): finds a browser, installing Debian's chromium when asked.
#
#   find_chromium INSTALL   sets $browser to the browser's path; INSTALL=1 runs
#                           apt-get install chromium when none is found (about
#                           35 s here), otherwise a missing browser is an error.
# $CHROMIUM, when set, names the browser to use.

_chromium_lookup() {
    if [[ -n "${CHROMIUM:-}" ]]; then
        command -v "$CHROMIUM"
        return
    fi
    local name
    for name in chromium chromium-browser google-chrome-stable google-chrome; do
        if command -v "$name" >/dev/null 2>&1; then
            command -v "$name"
            return
        fi
    done
    return 1
}

find_chromium() {
    local install="$1"
    if browser="$(_chromium_lookup)"; then
        return 0
    fi
    if [[ "$install" -eq 1 ]]; then
        echo "+ apt-get install chromium (no browser found)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -q
        apt-get install -y -q --no-install-recommends chromium
        browser="$(_chromium_lookup)"
    else
        echo "error: no Chromium found; install Debian's chromium (apt-get install chromium)," >&2
        echo "       set CHROMIUM=/path/to/browser, or pass --install" >&2
        exit 1
    fi
}

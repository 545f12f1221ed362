#!/usr/bin/env bash
# Screenshots of a report (`runner report`) as a browser shows it: headless
# Chromium (Debian's package `chromium`) driven by playwright-core (from the
# npm registry, installed once into the cache).
#
# usage: scripts/screenshot-report.sh REPORT.html OUT_DIR [NAME=SELECTOR ...]
#   NAME=SELECTOR  the element the CSS selector finds, as OUT_DIR/NAME.png;
#                  `top` (or NAME alone) the first screen of the page.
#   Default: top, the curves, and the first cell of maps.
#
# Run as root on a machine without Chromium, it installs it with apt-get.
set -euo pipefail

if [ $# -lt 2 ]; then
    sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
report=$1
out=$2
shift 2
if [ ! -f "$report" ]; then
    echo "error: $report: no such report (make one with runner report)" >&2
    exit 2
fi
if [ $# -eq 0 ]; then
    set -- top curves='#curves' maps='#maps details'
fi

chromium_bin=${CHROMIUM:-$(command -v chromium || true)}
if [ -z "$chromium_bin" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
        chromium_bin=$(command -v chromium)
    else
        echo "error: chromium not found: install Debian's package (apt-get install chromium)" >&2
        exit 2
    fi
fi
if ! command -v node >/dev/null; then
    echo "error: node not found: playwright-core needs Node.js" >&2
    exit 2
fi

cache=${SHREC10_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/shrec10-rs}/screenshot
if [ ! -d "$cache/node_modules/playwright-core" ]; then
    mkdir -p "$cache"
    (cd "$cache" && npm install --silent --no-audit --no-fund playwright-core@1.57 >/dev/null)
fi

mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
# Node resolves packages from the script's own directory: run a copy beside
# the installed module.
cp "$here/screenshot-report.mjs" "$cache/screenshot-report.mjs"
CHROMIUM=$chromium_bin node "$cache/screenshot-report.mjs" "$report" "$out" "$@"

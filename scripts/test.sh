#!/usr/bin/env bash
# The README's second command: set-up, build, then the whole test suite (ctest). The viewer's
# tests need an X server, so ctest runs under xvfb-run when there is no display.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
run=()
[ -n "${DISPLAY:-}" ] || run=(xvfb-run -a -s "-screen 0 1280x1024x24")
"${run[@]}" ctest --test-dir "$build" --output-on-failure -j "${JOBS:-$(nproc)}" "$@"

#!/usr/bin/env bash
# Installs the dependencies (if missing) and builds radbake in Release into build/ (or $BUILD_DIR).
# Arguments are passed on to cmake's configure step (scripts/test.sh --sanitize uses them).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# Two compile jobs per ~4 GB keeps the CGAL unit (about 1.7 GB) from starving the rest.
cmake --build "$build" -j "${JOBS:-$(nproc)}"

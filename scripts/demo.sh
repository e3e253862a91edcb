#!/usr/bin/env bash
# The README's first command: set-up, build, then the main job on the bundled Cornell box
# (bake, Whitted render on the bake, path-traced reference, comparison, view and plots) into out/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
# The VTK view and plots render through X11; without a display, run under a virtual one.
run=()
[ -n "${DISPLAY:-}" ] || run=(xvfb-run -a -s "-screen 0 1280x1024x24")
"${run[@]}" "$build/radbake" demo --scene "$root/data/cornell-box/scene.json" --out "${OUT:-$root/out}" "$@"

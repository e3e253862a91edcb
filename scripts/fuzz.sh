#!/usr/bin/env bash
# scripts/fuzz.sh TARGET SECONDS [libFuzzer options...]: builds the libFuzzer harnesses if needed
# (clang-14, -fsanitize=fuzzer,address,undefined, into build-fuzz/) and runs tests/fuzz/TARGET for
# SECONDS, niced, on a corpus seeded from data/ and tests/fuzz/seeds/. Everything it writes (the
# corpus, crash/timeout/leak inputs, the log) goes under $FUZZ_OUT (default /tmp/radbake-fuzz),
# outside the source tree. docs/fuzzing.md says what to do with a finding.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
targets=(scene obj ply off gltf bake exr png vtp)
usage() {
  echo "usage: scripts/fuzz.sh TARGET SECONDS [libFuzzer options]; TARGET is one of: ${targets[*]}" >&2
  exit 2
}
[ $# -ge 2 ] || usage
target=$1
seconds=$2
shift 2
[[ " ${targets[*]} " == *" $target "* ]] || usage
[[ $seconds =~ ^[0-9]+$ ]] || usage

build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
out=${FUZZ_OUT:-/tmp/radbake-fuzz}/$target
"$root/scripts/install-deps.sh" --fuzz
if [ ! -f "$build/build.ninja" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DRADBAKE_FUZZ=ON -DBUILD_TESTING=OFF -DRADBAKE_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" --target "fuzz_$target" -j "${JOBS:-2}"

# Seeds: the matching files of data/ and the small generated ones of tests/fuzz/seeds/TARGET.
mkdir -p "$out/corpus" "$out/artifacts" "$out/seeds"
case $target in
  scene) patterns=("*.json") ;;
  obj) patterns=("*.obj") ;;
  ply) patterns=("*.ply") ;;
  off) patterns=("*.off") ;;
  gltf) patterns=("*.glb" "*.gltf") ;;
  exr) patterns=("*.exr") ;;
  *) patterns=() ;;
esac
for p in "${patterns[@]}"; do
  find "$root/data" -name "$p" -size -64k -exec cp {} "$out/seeds/" \;
done
if [ "$target" = obj ]; then
  # An OBJ with its MTL after a "#@mtl" line (tests/fuzz/obj_fuzz.cpp).
  for obj in "$root"/data/cornell-box/*.obj "$root"/data/test/*.obj; do
    mtl=$(sed -n 's/^mtllib \(.*\)$/\1/p' "$obj" | head -1)
    if [ -n "$mtl" ] && [ -f "$(dirname "$obj")/$mtl" ]; then
      { sed "s/^mtllib .*/mtllib m.mtl/" "$obj"; echo "#@mtl"; cat "$(dirname "$obj")/$mtl"; } \
        >"$out/seeds/with-mtl-$(basename "$obj")"
    fi
  done
fi
[ -d "$root/tests/fuzz/seeds/$target" ] && cp "$root/tests/fuzz/seeds/$target"/* "$out/seeds/"

case $target in
  exr | png | bake | vtp | gltf) max_len=65536 ;;
  *) max_len=16384 ;;
esac
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Third-party leaks only, each with its evidence (scripts/lsan.supp).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp:print_suppressions=0}
# The harness writes its inputs into a scratch folder under TMPDIR.
export TMPDIR=$out
cd "$out"
nice -n 19 "$build/fuzz_$target" "$out/corpus" "$out/seeds" -max_total_time="$seconds" \
  -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$out/artifacts/" \
  -print_final_stats=1 "$@" 2>&1 | tee "$out/fuzz.log"

#!/usr/bin/env bash
# The README's second command (what CI runs): set-up, build, the whole test suite (ctest), then
# the same sources built with AddressSanitizer and UndefinedBehaviorSanitizer into
# build-sanitize/ and the suite without the slow tests run there (docs/fuzzing.md). The viewer's
# tests need an X server, so ctest runs under xvfb-run when there is no display.
#   scripts/test.sh [ctest args]             both suites, normal first
#   scripts/test.sh --normal [ctest args]    the normal build and whole suite only
#   scripts/test.sh --sanitize [ctest args]  the sanitized build and suite only
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
normal=1
sanitized=1
case "${1:-}" in
  --normal) sanitized=0; shift ;;
  --sanitize) normal=0; shift ;;
esac
run=()
[ -n "${DISPLAY:-}" ] || run=(xvfb-run -a -s "-screen 0 1280x1024x24")

if [ $normal = 1 ]; then
  build=${BUILD_DIR:-$root/build}
  BUILD_DIR=$build "$root/scripts/build.sh"
  "${run[@]}" ctest --test-dir "$build" --output-on-failure -j "${JOBS:-$(nproc)}" "$@"
fi

if [ $sanitized = 1 ]; then
  build=${SANITIZE_BUILD_DIR:-$root/build-sanitize}
  # Every report fails: UBSan is built with -fno-sanitize-recover=all, ASan halts on its first
  # error, LeakSanitizer runs at every exit; scripts/lsan.supp lists third-party leaks only.
  # These hold while building too (gtest_discover_tests runs the test programs).
  # intercept_tls_get_addr=0: GCC 12's runtime takes a dynamic TLS block that happens to start
  # 16 bytes into a page for a pre-2.25 glibc block with a header, reads a bogus range from the
  # two words before it, and LeakSanitizer's tracer then dies at exit ("Tracer caught signal
  # 11"; google/sanitizers#1322, docs/fuzzing.md).
  export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1:intercept_tls_get_addr=0
  export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
  export LSAN_OPTIONS=suppressions=$root/scripts/lsan.supp:print_suppressions=0
  BUILD_DIR=$build "$root/scripts/build.sh" -DRADBAKE_SANITIZE=ON -DRADBAKE_BENCHMARKS=OFF
  "${run[@]}" ctest --test-dir "$build" --output-on-failure -j "${JOBS:-$(nproc)}" -LE slow "$@"
fi

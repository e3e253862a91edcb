#pragma once
// The sanitized build (scripts/test.sh --sanitize, docs/fuzzing.md) runs the suite to find
// memory errors and undefined behaviour. A few tests only measure convergence with millions of
// samples through code that other tests run too; ten times slower there, they skip themselves
// with RADBAKE_SKIP_WHEN_SANITIZED() and run in the normal suite.
#include <gtest/gtest.h>

namespace radbake_test {

#ifdef RADBAKE_SANITIZED_TESTS
inline constexpr bool k_sanitized_build = true;
#else
inline constexpr bool k_sanitized_build = false;
#endif

}  // namespace radbake_test

#define RADBAKE_SKIP_WHEN_SANITIZED()                                                   \
    do {                                                                                \
        if (radbake_test::k_sanitized_build)                                            \
            GTEST_SKIP() << "a convergence measurement: runs in the normal suite only"; \
    } while (0)

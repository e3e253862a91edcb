// FNV-1a 64 against the published test vectors (Fowler, Noll, Vo).
#include "mesh/fnv1a.h"

#include <gtest/gtest.h>

#include <string>

namespace radbake {
namespace {

std::uint64_t of(const std::string& s) { return fnv1a64(s.data(), s.size()); }

TEST(Fnv1a64, MatchesThePublishedVectors) {
    EXPECT_EQ(of(""), 0xcbf29ce484222325ull);  // the offset basis, 14695981039346656037
    EXPECT_EQ(of("a"), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(of("foobar"), 0x85944171f73967e8ull);
}

TEST(Fnv1a64, IncrementalEqualsOneShot) {
    Fnv1a64 h;
    h.bytes("foo", 3);
    h.bytes("bar", 3);
    EXPECT_EQ(h.value, of("foobar"));
}

}  // namespace
}  // namespace radbake

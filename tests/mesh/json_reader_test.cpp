// The scene file's JSON reader: the nesting limit that keeps hostile files from exhausting the
// stack, with the position of the first bracket beyond it.
#include "mesh/json_reader.h"

#include <gtest/gtest.h>

#include <string>

#include "mesh/input_files.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;

std::string nested(std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(JsonReader, NestingUpToTheLimitParses) {
    const Json j = parse_json(nested(k_max_json_depth), "deep.json");
    std::size_t depth = 0;
    const Json* at = &j;
    while (at->is_array()) {
        ++depth;
        if (at->empty()) break;
        at = &(*at)[0];
    }
    EXPECT_EQ(depth, k_max_json_depth);
}

TEST(JsonReader, NestingBeyondTheLimitNamesTheFirstBracketTooDeep) {
    EXPECT_EQ(input_error([] { parse_json(nested(k_max_json_depth + 1), "deep.json"); }),
              "deep.json:1:257: arrays and objects nested deeper than 256 levels");
    // Objects count as arrays do, on any line; the 100,000 levels fail the same way.
    std::string text = "{\n";
    for (int i = 0; i < 100000; ++i) text += "{\"k\": ";
    EXPECT_EQ(input_error([&] { parse_json(text, "objects.json"); }),
              "objects.json:2:1531: arrays and objects nested deeper than 256 levels");
}

TEST(JsonReader, BracketsInsideStringsDoNotCount) {
    const std::string text = "[\"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') +
                             "\", " + nested(k_max_json_depth - 1) + "]";
    const Json j = parse_json(text, "strings.json");
    ASSERT_TRUE(j.is_array());
    EXPECT_EQ(j[0].get<std::string>().size(), 2001u);
}

}  // namespace
}  // namespace radbake::mesh

#pragma once
// Helpers of the input tests: files written into the running test's scratch folder, and the
// one-line message of the InputError a call throws.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "mesh/errors.h"
#include "scratch.h"

namespace radbake_test {

/// Writes `bytes` to scratch_dir()/name and returns the path.
inline std::filesystem::path write_file(const std::string& name, const std::string& bytes) {
    const std::filesystem::path path = scratch_dir() / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

/// The bytes of the file at `path` ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// `message` with every occurrence of the scratch folder's path (and its slash) taken out, so
/// that expectations can name files as the test wrote them.
inline std::string without_dir(const std::string& message) {
    const std::string dir = scratch_dir().string() + "/";
    std::string out = message;
    for (std::size_t at; (at = out.find(dir)) != std::string::npos;) out.erase(at, dir.size());
    return out;
}

/// The message of the InputError that `f` throws, checked to be one line; "" and a test
/// failure if it throws none.
inline std::string input_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const radbake::InputError& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line: " << message;
        return message;
    }
    ADD_FAILURE() << "no InputError thrown";
    return {};
}

}  // namespace radbake_test

// The inputs of every finding of the fuzz harnesses (tests/fuzz, docs/fuzzing.md), kept under
// tests/data/fuzz-regressions/<target>/: each is fed to its reader exactly as its harness feeds it,
// and must be refused with radbake::InputError naming the file (never a crash, a sanitizer report
// or another exception); the .vtp ones go through `radbake view` too (exit 2, one line).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake_file.h"
#include "tools/view/vtp_check.h"

namespace {

namespace fs = std::filesystem;
using radbake_test::scratch_dir;

const fs::path k_regressions =
    fs::path(RADBAKE_DATA_DIR) / ".." / "tests" / "data" / "fuzz-regressions";

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path;
}

std::vector<fs::path> inputs_of(const std::string& target) {
    std::vector<fs::path> files;
    const fs::path dir = k_regressions / target;
    if (fs::is_directory(dir)) {
        for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

// Feeds `input` to the reader of `target` as tests/fuzz/<target>_fuzz.cpp does and returns the
// file it was written to and the InputError's message ("" if the reader accepted it).
std::pair<fs::path, std::string> read_as(const std::string& target, const std::string& input) {
    const fs::path dir = scratch_dir();
    fs::path file;
    try {
        if (target == "scene") {
            radbake_test::write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
            file = write_bytes(dir / "scene.json", input);
            radbake::mesh::load_scene(file);
        } else if (target == "obj") {
            const auto at = input.find("\n#@mtl\n");
            write_bytes(dir / "m.mtl", at == std::string::npos ? "" : input.substr(at + 7));
            file = write_bytes(dir / "m.obj", input.substr(0, at));
            radbake::mesh::load_scene(file);
        } else if (target == "ply" || target == "off") {
            file = write_bytes(dir / ("m." + target), input);
            radbake::mesh::load_scene(file);
        } else if (target == "gltf") {
            file = write_bytes(dir / (input.rfind("glTF", 0) == 0 ? "m.glb" : "m.gltf"), input);
            radbake::mesh::load_scene(file);
        } else if (target == "bake") {
            std::string sealed = input;
            if (sealed.size() >= 8) {
                const std::uint64_t h = radbake::fnv1a64(sealed.data(), sealed.size() - 8);
                for (int i = 0; i < 8; ++i) {
                    sealed[sealed.size() - 8 + i] = static_cast<char>(h >> (8 * i));
                }
            }
            file = write_bytes(dir / "bake.bin", sealed);
            radbake::radiosity::read_bake_file(file);
        } else if (target == "exr") {
            file = write_bytes(dir / "a.exr", input);
            radbake::check_finite(radbake::read_exr(file), file);
        } else if (target == "png") {
            file = write_bytes(dir / "a.png", input);
            radbake::read_png(file);
        } else if (target == "vtp") {
            file = dir / "fuzz.vtp";
            radbake::tools::check_vtp(input, file.string());
        }
    } catch (const radbake::InputError& e) {
        return {file, e.what()};
    }
    return {file, ""};
}

class FuzzRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzRegression, EveryKeptInputIsRefusedWithOneLineNamingTheFile) {
    const std::string target = GetParam();
    for (const fs::path& input : inputs_of(target)) {
        SCOPED_TRACE(input.string());
        const auto [file, what] = read_as(target, read_bytes(input));
        EXPECT_NE(what, "") << "accepted";
        EXPECT_NE(what.find(file.filename().string()), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        for (const char c : what) EXPECT_TRUE(c >= 0x20 && c <= 0x7e) << "byte " << int(c);
    }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegression,
                         ::testing::Values("scene", "obj", "ply", "off", "gltf", "bake", "exr",
                                           "png", "vtp"));

TEST(FuzzRegressionVtp, ViewExitsTwoWithOneLine) {
    const auto inputs = inputs_of("vtp");
    ASSERT_GE(inputs.size(), 2u);  // the two VTK crashes kept from issue 13
    for (const fs::path& input : inputs) {
        SCOPED_TRACE(input.string());
        const fs::path copy = scratch_dir() / input.filename();
        fs::copy_file(input, copy, fs::copy_options::overwrite_existing);
        const auto r =
            radbake_test::run_radbake("view '" + copy.filename().string() + "' -o out.png");
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(copy.filename().string()), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(scratch_dir() / "out.png"));
    }
}

}  // namespace

// The glTF exports of the Cornell box (data/cornell-box/cornell-box.gltf, written by
// scripts/export-gltf.py, and cornell-box-blender.glb, by Blender 3.4) path-traced by the real
// binary against scene.json at equal seed and spp: the issue asks for relMSE <= 1e-4; our export
// gives the loader the same triangles, materials and camera, so its image is the same pixels.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "scratch.h"
#include "whitted/compare.h"
#include "whitted/image.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;

const fs::path k_box = fs::path(RADBAKE_DATA_DIR) / "cornell-box";

// Runs `radbake ARGUMENTS`; returns the exit code, and stdout with stderr in `output`.
int run(const std::string& arguments, std::string& output) {
    const std::string command = std::string(RADBAKE_BINARY) + " " + arguments + " 2>&1";
    std::FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> buffer;
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        output.append(buffer.data(), n);
    const int status = pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

whitted::Image render(const fs::path& scene, const std::string& name) {
    const fs::path exr = radbake_test::scratch_file(name + ".exr");
    std::string output;
    const int code = run("--quiet render " + scene.string() +
                             " --spp 16 --seed 5 --width 64 --height 64 -o " + exr.string(),
                         output);
    EXPECT_EQ(code, 0) << output;
    EXPECT_EQ(output, "");  // --quiet: nothing but errors
    return whitted::read_exr(exr);
}

TEST(GltfRender, CornellBoxExportRendersLikeTheJsonScene) {
    const whitted::Image json = render(k_box / "scene.json", "json");
    const whitted::Image gltf = render(k_box / "cornell-box.gltf", "gltf");
    const whitted::ImageMetrics m = whitted::compare_images(gltf, json);
    EXPECT_LE(m.relmse, 1e-4);
    EXPECT_GT(m.reference_mean[0], 0.0);  // a lit image, not two black ones
    std::size_t differing = 0;
    for (std::size_t i = 0; i < json.pixels.size(); ++i) {
        if ((json.pixels[i] != gltf.pixels[i]).any()) ++differing;
    }
    EXPECT_EQ(differing, 0u) << "relMSE " << m.relmse;
}

TEST(GltfRender, BlendersExportRendersLikeTheJsonScene) {
    // Blender 3.4's export (scripts/blender-export-cornell.py): its own vertex order, float32
    // factors and a camera quaternion whose w is 4e-8 rather than 0; the issue's bound holds.
    const whitted::Image json = render(k_box / "scene.json", "json");
    const whitted::Image blender = render(k_box / "cornell-box-blender.glb", "blender");
    EXPECT_LE(whitted::compare_images(blender, json).relmse, 1e-4);
}

TEST(GltfRender, MalformedGltfExitsTwoWithOneLine) {
    const fs::path bad = radbake_test::scratch_file("bad.gltf");
    {
        std::FILE* f = std::fopen(bad.c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fputs(R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                      "nodes": [{"mesh": 0}],
                      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 1}]}],
                      "accessors": [{"componentType": 5126, "count": 2, "type": "VEC3"}]})",
                   f);
        std::fclose(f);
    }
    std::string output;
    const fs::path exr = radbake_test::scratch_file("bad.exr");
    EXPECT_EQ(run("--quiet render " + bad.string() + " --spp 1 -o " + exr.string(), output), 2);
    EXPECT_FALSE(fs::exists(exr));
    EXPECT_EQ(output, "radbake: error: " + bad.string() +
                          ": meshes[0].primitives[0].mode: primitive mode 1 (LINES) is not "
                          "supported: radbake reads triangles (mode 4)\n");
}

}  // namespace
}  // namespace radbake

// The glTF exports of the Cornell box (data/cornell-box/cornell-box.gltf, written by
// scripts/export-gltf.py, and cornell-box-blender.glb, by Blender 3.4) path-traced by the real
// binary against scene.json at equal seed and spp: the issue asks for relMSE <= 1e-4; our export
// gives the loader the same triangles, materials and camera, so its image is the same pixels.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "cli.h"
#include "mesh/image.h"
#include "whitted/compare.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;

const fs::path k_box = fs::path(RADBAKE_DATA_DIR) / "cornell-box";

// --quiet prints nothing on stdout; warnings still go to stderr, as for every command. A scene
// that `warns` (Blender's export names material extensions radbake drops) prints only warnings;
// any other prints nothing at all.
radbake::Image render(const fs::path& scene, const std::string& name, bool warns = false) {
    const fs::path exr = radbake_test::scratch_file(name + ".exr");
    const auto r =
        radbake_test::run_radbake("--quiet render " + scene.string() +
                                  " --spp 16 --seed 5 --width 64 --height 64 -o " + exr.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    if (!warns) {
        EXPECT_EQ(r.err, "");
    }
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);) {
        EXPECT_EQ(line.rfind("radbake: warning: ", 0), 0u) << line;
    }
    return radbake::read_exr(exr);
}

TEST(GltfRender, CornellBoxExportRendersLikeTheJsonScene) {
    const radbake::Image json = render(k_box / "scene.json", "json");
    const radbake::Image gltf = render(k_box / "cornell-box.gltf", "gltf");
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
    const radbake::Image json = render(k_box / "scene.json", "json");
    const radbake::Image blender = render(k_box / "cornell-box-blender.glb", "blender", true);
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
    const fs::path exr = radbake_test::scratch_file("bad.exr");
    const auto r =
        radbake_test::run_radbake("--quiet render " + bad.string() + " --spp 1 -o " + exr.string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(fs::exists(exr));
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "radbake: error: " + bad.string() +
                         ": meshes[0].primitives[0].mode: primitive mode 1 (LINES) is not "
                         "supported: radbake reads triangles (mode 4)\n");
}

}  // namespace
}  // namespace radbake

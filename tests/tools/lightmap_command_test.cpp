// `radbake bake --lightmap` and `radbake render --gi lightmap` end to end: the files, the
// report, how bad lightmap options are refused, and a render through the lightmap that agrees
// with the render of the bake it was made from.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli.h"
#include "mesh/image.h"

namespace radbake::tools {
namespace {

namespace fs = std::filesystem;
using radbake_test::run_radbake;

const std::string k_scene = RADBAKE_DATA_DIR "/cornell-box/scene.json";
const std::string k_small = " --patches 400 --rays-per-patch 64 ";

TEST(LightmapCommand, WritesPagesPreviewsAndReport) {
    const auto r = run_radbake("bake '" + k_scene + "'" + k_small +
                               "--lightmap --lightmap-size 128 -o lm --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path dir = radbake_test::scratch_dir() / "lm";
    for (const char* f : {"lightmap-0.exr", "lightmap-0.png", "lightmap.json", "baked.glb"})
        EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    const Image page = read_exr(dir / "lightmap-0.exr");
    EXPECT_EQ(page.width, 128);
    std::ifstream in(dir / "bake.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& lm = j.at("lightmap");
    EXPECT_EQ(lm.at("content"), "radiance");
    EXPECT_EQ(lm.at("pages"), 1);
    EXPECT_GT(lm.at("fill_rate").get<double>(), 0.2);
    EXPECT_LE(lm.at("fill_rate").get<double>(), 1.0);
    EXPECT_GT(lm.at("texel_size").get<double>(), 0.0);
}

TEST(LightmapCommand, WithoutLightmapThereIsNoLightmap) {
    const auto r = run_radbake("bake '" + k_scene + "'" + k_small + "-o plain --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path dir = radbake_test::scratch_dir() / "plain";
    EXPECT_FALSE(fs::exists(dir / "lightmap-0.exr"));
    std::ifstream in(dir / "bake.json");
    EXPECT_FALSE(nlohmann::json::parse(in).contains("lightmap"));
    const auto render = run_radbake("render '" + k_scene +
                                    "' --integrator whitted --gi lightmap --bake plain "
                                    "--spp 1 --width 16 --height 16 -o x.exr --quiet");
    EXPECT_EQ(render.exit_code, 2);
    EXPECT_EQ(radbake_test::line_count(render.err), 1) << render.err;
    EXPECT_NE(render.err.find("lightmap.json"), std::string::npos) << render.err;
}

TEST(LightmapCommand, BadOptionsExit2WithOneLineAndWriteNothing) {
    for (const std::string& options :
         {std::string("--lightmap --padding 0"), std::string("--lightmap --lightmap-size 100001"),
          std::string("--lightmap --lightmap-size 99"), std::string("--lightmap --texel-size -1"),
          std::string("--lightmap --lightmap-content albedo"), std::string("--texel-size 2"),
          std::string("--lightmap --texel-size 0.5 --lightmap-size 64"),
          std::string("--lightmap --texel-size 0.05"),  // 7.6e8 texels: more than 2^26
          std::string("--lightmap --lightmap-size 16384")}) {
        const auto r = run_radbake("bake '" + k_scene + "'" + k_small + options + " -o bad");
        EXPECT_EQ(r.exit_code, 2) << options << ": " << r.err;
        EXPECT_EQ(radbake_test::line_count(r.err), 1) << options << ": " << r.err;
        EXPECT_FALSE(fs::exists(radbake_test::scratch_dir() / "bad" / "bake.bin")) << options;
    }
}

TEST(LightmapCommand, RenderThroughTheLightmapMatchesTheBakedRender) {
    ASSERT_EQ(run_radbake("bake '" + k_scene + "'" + k_small +
                          "--lightmap --lightmap-size 256 -o lit --quiet")
                  .exit_code,
              0);
    const std::string render = "render '" + k_scene +
                               "' --integrator whitted --bake lit --spp 4 --width 64 --height "
                               "64 --quiet --gi ";
    ASSERT_EQ(run_radbake(render + "lightmap -o lightmap.exr").exit_code, 0);
    ASSERT_EQ(run_radbake(render + "baked -o baked.exr").exit_code, 0);
    const auto c = run_radbake("compare lightmap.exr baked.exr --json");
    const nlohmann::json j = nlohmann::json::parse(c.out);
    EXPECT_LT(j.at("relmse").get<double>(), 2e-3) << c.out;
    EXPECT_GT(j.at("relmse").get<double>(), 0.0) << c.out;  // they are different lookups

    // lightmap.json edited to another texel size that still makes one page: the atlas made
    // again is not the one the pages hold, and the render refuses it.
    const fs::path json = radbake_test::scratch_dir() / "lit" / "lightmap.json";
    std::ifstream in(json);
    nlohmann::json lm = nlohmann::json::parse(in);
    in.close();
    lm["texel_size"] = lm["texel_size"].get<double>() * 1.5;
    std::ofstream(json) << lm.dump();
    const auto refused = run_radbake(render + "lightmap -o refused.exr");
    EXPECT_EQ(refused.exit_code, 2);
    EXPECT_NE(refused.err.find("atlas_hash"), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(radbake_test::scratch_dir() / "refused.exr"));
}

}  // namespace
}  // namespace radbake::tools

// Round trip: radbake loads its own baked.glb (the patches, the true materials from their
// extras, the camera) and path-traces it like the scene it was baked from. The two renders share
// seed and camera but not triangles (the lamp is cut into patches, so its light samples land
// elsewhere): they differ by noise, about 6e-5 relMSE at 1024 spp.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli.h"

namespace radbake::tools {
namespace {

using radbake_test::run_radbake;

TEST(GltfRoundTrip, BakedGlbPathTracesLikeTheScene) {
    const std::string scene = RADBAKE_DATA_DIR "/cornell-box/scene.json";
    ASSERT_EQ(run_radbake("bake '" + scene +
                          "' --patches 2000 --rays-per-patch 64 --lightmap --lightmap-size 256 "
                          "-o rt --quiet")
                  .exit_code,
              0);
    const std::string render = " --integrator path --spp 1024 --width 32 --height 32 --seed 3 ";
    const auto a = run_radbake("render '" + scene + "'" + render + "-o scene.exr --quiet");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const auto b = run_radbake("render rt/baked.glb" + render + "-o glb.exr --quiet");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(b.err, "");  // no material feature dropped: the extras are read
    const auto c = run_radbake("compare glb.exr scene.exr --json");
    const nlohmann::json j = nlohmann::json::parse(c.out);
    EXPECT_LE(j.at("relmse").get<double>(), 1e-4) << c.out;
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(j.at("test_mean")[k].get<double>(), j.at("reference_mean")[k].get<double>(),
                    2e-3 * j.at("reference_mean")[k].get<double>())
            << c.out;
}

}  // namespace
}  // namespace radbake::tools

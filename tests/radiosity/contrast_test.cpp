#include "radiosity/contrast.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "mesh/patches.h"
#include "mesh/scene.h"

namespace radbake::radiosity {
namespace {

/// A 4 x 1 floor cut into patches of 0.25, radiosity 1 left of x = 2 and `right` beyond.
struct Strip {
    mesh::PatchMesh patches;
    std::vector<Rgb> radiosity;
};

Strip strip(float right) {
    mesh::Scene scene;
    mesh::Material white;
    white.name = "white";
    scene.materials.push_back(white);
    mesh::TriangleMesh floor;
    floor.name = "floor";
    floor.positions = {{0, 0, 0}, {0, 0, 1}, {4, 0, 1}, {4, 0, 0}};
    floor.triangles = {{0, 1, 2}, {0, 2, 3}};
    floor.face_material = {0, 0};
    scene.meshes.push_back(floor);
    mesh::PatchOptions options;
    options.max_edge = 0.25f;
    Strip s;
    s.patches = mesh::make_patches(scene, options);
    for (const mesh::Patch& p : s.patches.patches) {
        const Rgb b = Rgb::Constant(p.centroid.x() < 2.0f ? 1.0f : right);
        s.radiosity.push_back(b);
        s.radiosity.push_back(0.5f * b);
    }
    return s;
}

TEST(Contrast, MarksThePatchesAlongAStepAndNoOthers) {
    const Strip s = strip(0.25f);  // contrast across the step: 0.75 / 0.625 = 1.2
    const ContrastMarks marks = mark_contrast(s.patches, s.radiosity, 0.5f);
    ASSERT_GT(marks.order.size(), 0u);
    const std::vector<float> bounds = marks.bounds(marks.order.size());
    for (std::size_t i = 0; i < s.patches.patches.size(); ++i) {
        const mesh::Patch& p = s.patches.patches[i];
        bool touches = false;
        for (const std::uint32_t v : p.vertices) {
            touches |= std::abs(s.patches.positions[v].x() - 2.0f) < 1e-5f;
        }
        // A patch is marked exactly when it has an edge on the step (a vertex on it and a
        // neighbour across, which every patch touching x = 2 inside the strip has or shares).
        if (bounds[i] > 0) {
            EXPECT_TRUE(touches) << "patch " << i << " marked away from the step";
            EXPECT_LT(bounds[i], 0.25f * 0.75f);
        }
    }
    // Above the step's contrast nothing is marked; a zero threshold turns it off.
    EXPECT_TRUE(mark_contrast(s.patches, s.radiosity, 1.3f).order.empty());
    EXPECT_TRUE(mark_contrast(s.patches, s.radiosity, 0.0f).order.empty());
    // Uniform radiosity: no contrast at all.
    const Strip flat = strip(1.0f);
    EXPECT_TRUE(mark_contrast(flat.patches, flat.radiosity, 1e-3f).order.empty());
}

TEST(Contrast, BoundsMarkTheFirstKAndContactEdgesAreNoContrast) {
    Strip s = strip(0.25f);
    const ContrastMarks all = mark_contrast(s.patches, s.radiosity, 0.5f);
    ASSERT_GE(all.order.size(), 4u);
    const std::vector<float> two = all.bounds(2);
    EXPECT_EQ(std::count_if(two.begin(), two.end(), [](float b) { return b > 0; }), 2);
    EXPECT_GT(two[all.order[0]], 0.0f);
    EXPECT_GT(two[all.order[1]], 0.0f);
    // The step along contact edges (a wall's foot there): resolved already, not marked.
    for (mesh::Patch& p : s.patches.patches) {
        for (int e = 0; e < 3; ++e) {
            const float xa = s.patches.positions[p.vertices[e]].x();
            const float xb = s.patches.positions[p.vertices[(e + 1) % 3]].x();
            if (std::abs(xa - 2.0f) < 1e-5f && std::abs(xb - 2.0f) < 1e-5f) {
                p.contact_edges |= std::uint8_t(1u << e);
            }
        }
    }
    EXPECT_TRUE(mark_contrast(s.patches, s.radiosity, 0.5f).order.empty());
    EXPECT_THROW(mark_contrast(s.patches, {}, 0.5f), std::invalid_argument);
}

}  // namespace
}  // namespace radbake::radiosity

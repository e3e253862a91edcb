// The hierarchical bake of the Cornell box against the flat bake, surface by surface.
#include <gtest/gtest.h>

#include <map>
#include <unordered_map>

#include "mesh/scene_loader.h"
#include "radiosity/bake.h"

namespace radbake::radiosity {
namespace {

/// Area-weighted mean front radiosity per scene object.
std::map<std::uint32_t, Eigen::Array3d> per_object(const Bake& b) {
    std::map<std::uint32_t, Eigen::Array3d> sum;
    std::map<std::uint32_t, double> area;
    for (std::size_t i = 0; i < b.patches.patches.size(); ++i) {
        const mesh::Patch& p = b.patches.patches[i];
        sum.try_emplace(p.object, Eigen::Array3d::Zero());
        sum[p.object] += double(p.area) * b.radiosity[2 * i].cast<double>();
        area[p.object] += p.area;
    }
    for (auto& [o, s] : sum) s /= area[o];
    return sum;
}

// Surface by surface, the hierarchical bake's mean radiosity agrees with the flat bake's (each
// carries about 1% of Monte Carlo error; measured: within 2.4%), and its energy balance closes
// with the escaped power measured by rays independent of the links.
TEST(HierarchicalCornell, EverySurfaceAgreesWithTheFlatBakeAndEnergyCloses) {
    const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    BakeOptions flat;
    flat.method = BakeMethod::flat;
    BakeOptions hier;
    hier.method = BakeMethod::hierarchical;
    const Bake fb = run_bake(scene, flat), hb = run_bake(scene, hier);
    EXPECT_EQ(hb.stats.method, BakeMethod::hierarchical);
    const auto f = per_object(fb);
    const auto h = per_object(hb);
    for (const auto& [o, fv] : f) {
        const Eigen::Array3d hv = h.at(o);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(hv[c], fv[c], 0.03 * fv[c]) << scene.meshes[o].name << " channel " << c;
    }
    const EnergyBalance& e = hb.stats.energy;
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(e.absorbed[c] + e.escaped_rays[c], e.emitted[c], 0.02 * e.emitted[c])
            << "channel " << c;
    }
}

/// Every triangle of every mesh cut into four, `levels` times, with shared edge midpoints (a
/// conforming tessellation, as CAD exports write).
mesh::Scene tessellated(mesh::Scene scene, int levels) {
    for (mesh::TriangleMesh& m : scene.meshes) {
        for (int l = 0; l < levels; ++l) {
            std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
            const auto mid = [&](std::uint32_t a, std::uint32_t b) {
                const std::uint64_t key = edge_key(a, b);
                const auto [it, added] =
                    midpoint.try_emplace(key, static_cast<std::uint32_t>(m.positions.size()));
                if (added) m.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
                return it->second;
            };
            std::vector<std::array<std::uint32_t, 3>> triangles;
            std::vector<std::uint32_t> materials;
            for (std::size_t f = 0; f < m.triangles.size(); ++f) {
                const auto [a, b, c] = m.triangles[f];
                const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
                triangles.insert(triangles.end(),
                                 {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}});
                const std::uint32_t material = m.face_material.empty() ? 0 : m.face_material[f];
                materials.insert(materials.end(), 4, material);
            }
            m.triangles = std::move(triangles);
            m.face_material = std::move(materials);
            m.uvs.clear();
        }
    }
    return scene;
}

// A Cornell box tessellated 16-fold bakes as the box itself: its coplanar faces are triangulated
// again from their outlines (mesh/coplanar.h) into as many roots, and each surface's radiosity
// agrees with the untessellated bake's to within the two bakes' Monte Carlo error.
TEST(HierarchicalCornell, ATessellatedBoxBakesAsTheBoxItself) {
    const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    const mesh::Scene fine = tessellated(scene, 2);
    BakeOptions hier;
    hier.method = BakeMethod::hierarchical;
    const Bake plain = run_bake(scene, hier), split = run_bake(fine, hier);
    EXPECT_GT(split.stats.repair.coplanar_regions, 0u);
    // Each region is its outline again: at most the faces of the input before tessellation.
    EXPECT_GE(split.stats.repair.coplanar_faces_in, 16 * split.stats.repair.coplanar_faces_out);
    const double roots = double(plain.stats.hierarchy.input_faces);
    EXPECT_NEAR(double(split.stats.hierarchy.input_faces), roots, 0.1 * roots);
    const auto a = per_object(plain);
    const auto b = per_object(split);
    for (const auto& [o, av] : a) {
        const Eigen::Array3d bv = b.at(o);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(bv[c], av[c], 0.02 * av[c]) << scene.meshes[o].name << " channel " << c;
    }
}

}  // namespace
}  // namespace radbake::radiosity

#pragma once
// Probes for the bake tests: the path tracer's radiance leaving one surface point (a 1-pixel
// camera just off the surface, looking back at it), and the patch under a point of a bake.
// Shared by bake_probes_slow_test (Cornell box), sky_bake_probes_slow_test (window room) and
// contact_probes_slow_test (contact lines).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mesh/patches.h"
#include "mesh/scene.h"
#include "radiosity/ray_scene.h"
#include "whitted/path_tracer.h"

namespace radbake::probes {

/// Path-traced radiance leaving `p` along its normal `n`: a 1-pixel camera `distance` off the
/// surface, looking back at it, whose pixel covers about `footprint` across on the surface.
inline Rgb path_traced_radiance(const mesh::Scene& base, const Point3& p, const Vec3& n,
                                float distance, float footprint, int spp, std::uint64_t seed) {
    mesh::Scene scene = base;
    scene.camera = mesh::Camera{};
    scene.camera.position = p + distance * n;
    scene.camera.look_at = p;
    scene.camera.up = std::fabs(n.y()) > 0.9f ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
    scene.camera.fov_y_degrees = 2.0f * std::atan(0.5f * footprint / distance) * 180.0f / k_pi;
    whitted::RenderOptions options;
    options.samples_per_pixel = spp;
    options.width = options.height = 1;
    options.seed = seed;
    return whitted::path_trace(scene, options).at(0, 0);
}

struct SurfacePoint {
    Point3 position;
    Vec3 normal;  ///< the patch's front normal
    std::size_t patch;
    float b1, b2;  ///< barycentrics in the patch
};

/// Finds the patch a ray meets first.
class PatchLocator {
public:
    explicit PatchLocator(const mesh::PatchMesh& mesh) : m_mesh(mesh), m_scene(make(mesh)) {}

    std::optional<SurfacePoint> locate(const Point3& origin, const Vec3& direction) const {
        const radiosity::Hit hit =
            m_scene.intersect(radiosity::Ray{origin, direction.normalized()});
        if (!hit.valid()) return std::nullopt;
        const mesh::Patch& p = m_mesh.patches[hit.prim_id];
        return SurfacePoint{origin + hit.t * direction.normalized(), p.normal, hit.prim_id, hit.u,
                            hit.v};
    }

private:
    static radiosity::RayScene make(const mesh::PatchMesh& mesh) {
        std::vector<std::array<std::uint32_t, 3>> triangles;
        for (const mesh::Patch& p : mesh.patches) triangles.push_back(p.vertices);
        const std::vector<radiosity::TriangleSet> sets = {{mesh.positions, triangles}};
        return radiosity::RayScene(sets, {});
    }
    const mesh::PatchMesh& m_mesh;
    radiosity::RayScene m_scene;
};

/// A probe: a ray from inside the scene to the surface point it measures.
struct Probe {
    std::string where;
    Point3 origin;
    Vec3 direction;
};

/// The surface point each probe's ray meets first. A probe that meets nothing, or meets a back
/// side, is a test failure, and then fewer points than probes come back.
inline std::vector<SurfacePoint> locate_all(const PatchLocator& locator,
                                            const std::vector<Probe>& list) {
    std::vector<SurfacePoint> points;
    for (const Probe& p : list) {
        const auto s = locator.locate(p.origin, p.direction);
        if (!s) {
            ADD_FAILURE() << p.where << ": the probe meets no patch";
            return points;
        }
        if (!(s->normal.dot(p.direction) < 0.0f)) {
            ADD_FAILURE() << p.where << ": not a front side";
            return points;
        }
        points.push_back(*s);
    }
    return points;
}

}  // namespace radbake::probes

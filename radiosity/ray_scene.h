#pragma once
// Ray queries over a set of triangle meshes and analytic spheres, through Embree 3.
// Embree's types live in ray_scene.cpp only.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "mesh/math.h"

namespace radbake::radiosity {

inline constexpr std::uint32_t k_no_hit = std::numeric_limits<std::uint32_t>::max();
inline constexpr float k_infinity = std::numeric_limits<float>::infinity();

struct Ray {
    Point3 origin = Point3::Zero();
    Vec3 direction = Vec3(0, 0, 1);  ///< need not be normalised; t is in units of its length
    float t_near = 0.0f;
    float t_far = k_infinity;
};

/// Closest hit. For triangles, (u, v) are Embree's barycentrics: p = (1-u-v) v0 + u v1 + v v2.
/// `normal` is the unit geometric normal pointing to the front side: (v1-v0) x (v2-v0) for a
/// triangle, outward for a sphere.
struct Hit {
    float t = k_infinity;
    float u = 0.0f, v = 0.0f;
    Vec3 normal = Vec3::Zero();
    std::uint32_t geom_id = k_no_hit;  ///< mesh index, or RayScene::sphere_geom_id() for spheres
    std::uint32_t prim_id = k_no_hit;  ///< triangle index in the mesh, or sphere index

    bool valid() const { return geom_id != k_no_hit; }
};

/// A view of triangle geometry to build from; the arrays must outlive only the constructor.
struct TriangleSet {
    std::span<const Point3> positions;
    std::span<const std::array<std::uint32_t, 3>> triangles;
};

struct SphereShape {
    Point3 center;
    float radius;
};

/// Embree device and BVH over frozen geometry, built once in the constructor. All queries are
/// const and thread-safe. Geometry ids: mesh i has id i; all spheres share id meshes.size() and
/// are told apart by prim_id. A mesh goes to Embree as quads, each of two neighbouring triangles
/// where they pair up (faster to trace; docs/path-tracer.md), but hits name the mesh's triangles.
class RayScene {
public:
    RayScene(std::span<const TriangleSet> meshes, std::span<const SphereShape> spheres);
    ~RayScene();
    RayScene(RayScene&&) noexcept;
    RayScene& operator=(RayScene&&) noexcept;
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    std::uint32_t sphere_geom_id() const;

    /// Closest hit with t in [t_near, t_far], or an invalid Hit.
    Hit intersect(const Ray& ray) const;
    /// True when something lies on the ray with t in [t_near, t_far].
    bool occluded(const Ray& ray) const;

    /// Width of the Embree packets that batched queries use. `native` is the widest that
    /// Embree traverses natively on this CPU: 16 with AVX-512, else 8. Wider packets than that
    /// go through Embree's stream filter, which splits them (3.9% more instructions in a path
    /// traced Cornell box with 16-wide packets on AVX2; docs/benchmarks.md).
    enum class PacketWidth { native = 0, eight = 8, sixteen = 16 };
    /// The width `native` stands for here.
    PacketWidth native_packet_width() const;

    /// Batched queries through Embree's packet interface (`coherent` hints primary rays); the
    /// answers equal the single-ray queries' up to rounding. hits.size() and occluded.size()
    /// must equal rays.size().
    void intersect(std::span<const Ray> rays, std::span<Hit> hits, bool coherent = false,
                   PacketWidth width = PacketWidth::native) const;
    void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                  bool coherent = false, PacketWidth width = PacketWidth::native) const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Where a shadow ray between two offset points ends, in units of their distance: just short of
/// the far point, so that the surface it lies on (an emitter's own patch) does not block it.
inline constexpr float k_shadow_t_far = 1.0f - 1e-4f;

/// A point just off the surface at `p` (geometric normal `n`, pointing to the side the new ray
/// leaves from), far enough that a ray from it does not hit the surface it starts on.
/// Integer-ULP offset of Waechter and Binder, Ray Tracing Gems ch. 6.
/// Inline: every bounce of every path calls it.
inline Point3 offset_ray_origin(const Point3& p, const Vec3& n) {
    // Near the origin a float's ULP is tiny, so there a fixed offset along n is used instead.
    constexpr float k_origin = 1.0f / 32.0f;
    constexpr float k_float_scale = 1.0f / 65536.0f;
    constexpr float k_int_scale = 256.0f;
    Point3 out;
    for (int a = 0; a < 3; ++a) {
        const auto ulps = static_cast<std::int32_t>(k_int_scale * n[a]);
        const std::int32_t bits = std::bit_cast<std::int32_t>(p[a]);
        const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -ulps : ulps));
        // A select rather than a branch, so that loops over many points vectorise.
        out[a] = select_branch_free(std::fabs(p[a]) < k_origin, p[a] + k_float_scale * n[a], moved);
    }
    return out;
}

/// Sets the calling thread's flush-to-zero and denormals-are-zero modes, as Embree asks of every
/// thread that traces rays. Cheap; call at the start of each parallel task.
void prepare_thread_for_rays();

}  // namespace radbake::radiosity

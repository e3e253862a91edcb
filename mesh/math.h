#pragma once
// Vector and colour vocabulary shared by every layer. Geometry is single precision (Embree's);
// sums that need more (form-factor rows, image means) use double where they happen.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <bit>
#include <cmath>
#include <cstdint>

namespace radbake {

using Vec3 = Eigen::Vector3f;
using Point3 = Eigen::Vector3f;
using Vec2 = Eigen::Vector2f;
/// Linear RGB triple (Rec.709 primaries) of a physical quantity; the name of the variable says
/// which (radiance, radiosity, reflectance, throughput).
using Rgb = Eigen::Array3f;
/// Affine transform in scene units.
using Transform = Eigen::Affine3f;

inline constexpr float k_pi = 3.14159265358979323846f;
inline constexpr float k_inv_pi = 0.31830988618379067154f;

/// v / |v| with one division where Eigen's normalized() takes three: for the renderers' inner
/// loops. `v` must not be zero.
inline Vec3 unit_vector(const Vec3& v) { return v * (1.0f / std::sqrt(v.squaredNorm())); }

/// `first ? a : b` without a branch: for choices no processor predicts, and in loops that
/// should vectorise (GCC compiles the plain conditional on floats to a branch).
inline float select_branch_free(bool first, float a, float b) {
    const std::uint32_t mask = 0u - static_cast<std::uint32_t>(first);
    return std::bit_cast<float>((std::bit_cast<std::uint32_t>(a) & mask) |
                                (std::bit_cast<std::uint32_t>(b) & ~mask));
}

/// Key of the undirected edge between vertices a and b: the smaller index in the high 32 bits,
/// so both directions give the same key (edge tables of meshes and patch meshes).
inline std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
    return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}

/// Rec.709 luminance of a linear RGB value.
inline float luminance(const Rgb& c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

}  // namespace radbake

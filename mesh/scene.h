#pragma once
// The frozen scene: what load_scene() returns and every later stage reads by const&.
// Conventions (units, sidedness, radiometry) are those of docs/design.md.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh/math.h"
#include "mesh/sky.h"
#include "mesh/texture.h"

namespace radbake::mesh {

/// Largest |coordinate| (scene units) of any point of a scene: vertices after their transform,
/// sphere bounds, the camera's position, look_at and up, and its lengths (aperture_radius,
/// focus_distance, view_height). Geometry is single precision and Embree refuses (asserts on)
/// rays and vertices beyond about 1.8e18; a squared distance overflows float beyond
/// sqrt(FLT_MAX) = 1.8e19. 1e15 keeps three decades of headroom below Embree's bound for the sums
/// and ray offsets the renderers form. The loader rejects anything larger, naming it.
inline constexpr double k_max_coordinate = 1e15;

enum class MaterialType { diffuse, mirror, dielectric };

struct Material {
    std::string name;
    MaterialType type = MaterialType::diffuse;
    /// Diffuse: Lambertian reflectance rho in [0, 1). Mirror: specular reflectance in [0, 1].
    Rgb reflectance = Rgb::Constant(0.5f);
    /// Emitted radiance L_e (W sr^-1 m^-2), from the front side only (diffuse materials only).
    Rgb emission = Rgb::Zero();
    /// Dielectric: interior index of refraction (exterior is 1).
    float ior = 1.5f;
    /// Diffuse only, optional (docs/textures.md): rho(u, v) and L_e(u, v) from textures. When a
    /// map is set, `reflectance` / `emission` above hold its scale * the texture's mean, the value
    /// every untextured code path (and the patch of a face without a known source) sees.
    TextureMap reflectance_map;
    TextureMap emission_map;

    bool is_emissive() const { return (emission > 0.0f).any(); }
    bool is_textured() const { return reflectance_map || emission_map; }
};

/// For each map a material has, sets `reflectance` (`emission`) to scale * the texture's mean.
/// Returns "" when the maps keep the ranges of docs/design.md (a diffuse reflectance map's
/// scale * largest texel below 1 in every channel, scales not negative, maps on diffuse
/// materials only), else the problem in one sentence naming the key ("reflectance" or
/// "emission") first, "reflectance: ...".
std::string settle_texture_maps(Material& m);

/// A triangle mesh in world space. Front faces are counter-clockwise: the geometric normal
/// (v1 - v0) x (v2 - v0) points to the front side.
struct TriangleMesh {
    std::string name;  ///< where it came from: "floor.obj", "sphere #2"
    std::vector<Point3> positions;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<std::uint32_t> face_material;  ///< per triangle, index into Scene::materials
    /// Texture coordinates per triangle corner (docs/textures.md: v = 0 at the image's bottom
    /// row); empty when the mesh has none. Faces of textured materials always have them.
    std::vector<std::array<Vec2, 3>> uvs;

    /// (u, v) at barycentric (b1, b2) of triangle t (weights 1 - b1 - b2, b1, b2); uvs not empty.
    Vec2 uv_at(std::size_t t, float b1, float b2) const {
        const auto& c = uvs[t];
        return (1.0f - b1 - b2) * c[0] + b1 * c[1] + b2 * c[2];
    }
};

struct Sphere {
    std::string name;
    Point3 center = Point3::Zero();
    float radius = 1.0f;
    std::uint32_t material = 0;
};

enum class CameraType { pinhole, thin_lens, orthographic };

/// The view (docs/scene-format.md). forward = normalize(look_at - position),
/// right = normalize(forward x up), true up = right x forward; pixel (0, 0) is top left.
/// pinhole and thin_lens are perspective through fov_y; thin_lens adds a lens disc of
/// aperture_radius about position, spanned by right and up, focused on the plane at
/// focus_distance along forward; orthographic rays are parallel to forward, starting on the film
/// plane through position, which is view_height tall (and view_height * width / height wide).
/// Lengths are in scene units.
struct Camera {
    CameraType type = CameraType::pinhole;
    Point3 position = Point3(0, 0, 0);
    Point3 look_at = Point3(0, 0, 1);
    Vec3 up = Vec3(0, 1, 0);
    float fov_y_degrees = 40.0f;   ///< pinhole and thin_lens
    float aperture_radius = 0.0f;  ///< thin_lens: radius of the lens disc, >= 0
    float focus_distance = 1.0f;   ///< thin_lens: distance of the focal plane along forward, > 0
    float view_height = 1.0f;      ///< orthographic: the film's vertical extent, > 0
    int width = 256;
    int height = 256;
};

struct Scene {
    std::filesystem::path source;  ///< the scene file (or model file) it was loaded from
    Camera camera;
    std::vector<Material> materials;
    std::vector<TriangleMesh> meshes;
    std::vector<Sphere> spheres;
    Sky sky;                            ///< what rays leaving the scene see (none by default)
    std::vector<std::string> warnings;  ///< one line each: dropped faces, no emitter, ...

    /// Hash of geometry, materials and sky (not the camera): a bake belongs to a scene with the
    /// same hash.
    std::uint64_t content_hash() const;
    std::size_t triangle_count() const;
    /// Whether any material has a texture: without one, ray footprints serve no lookup.
    bool has_textures() const {
        for (const Material& m : materials) {
            if (m.is_textured()) return true;
        }
        return false;
    }
};

}  // namespace radbake::mesh

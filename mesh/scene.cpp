#include "mesh/scene.h"

#include <cstring>
#include <sstream>

#include "mesh/fnv1a.h"

namespace radbake::mesh {
namespace {

// FNV-1a, 64 bit: stable across runs and machines, enough to tell scenes apart.
struct Hasher {
    Fnv1a64 fnv;
    void bytes(const void* data, std::size_t n) { fnv.bytes(data, n); }
    template <class T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
};

std::string rgb_text(const Rgb& c) {
    std::ostringstream s;
    s << "[" << c[0] << ", " << c[1] << ", " << c[2] << "]";
    return s.str();
}

}  // namespace

std::string settle_texture_maps(Material& m) {
    if (m.is_textured() && m.type != MaterialType::diffuse) {
        return std::string(m.reflectance_map ? "reflectance" : "emission") +
               ": textures are only supported on diffuse materials";
    }
    if (m.reflectance_map) {
        const TextureMap& map = m.reflectance_map;
        if ((map.scale < 0.0f).any()) return "reflectance: scale is negative";
        const Rgb top = map.scale * map.texture->max();
        if ((top >= 1.0f).any()) {
            return "reflectance: texture " + map.file.filename().string() + " times its scale " +
                   "reaches " + rgb_text(top) +
                   ", outside [0, 1) (give a \"scale\" that keeps it below 1)";
        }
        m.reflectance = map.scale * map.texture->mean();
    }
    if (m.emission_map) {
        if ((m.emission_map.scale < 0.0f).any()) return "emission: scale is negative";
        m.emission = m.emission_map.scale * m.emission_map.texture->mean();
    }
    return "";
}

std::uint64_t Scene::content_hash() const {
    Hasher hash;
    hash.value(materials.size());
    for (const Material& m : materials) {
        hash.value(m.type);
        for (int c = 0; c < 3; ++c) {
            hash.value(m.reflectance[c]);
            hash.value(m.emission[c]);
        }
        hash.value(m.ior);
        for (const TextureMap* map : {&m.reflectance_map, &m.emission_map}) {
            if (!*map) continue;
            hash.value(map->texture->content_hash());
            hash.value(map->wrap);
            for (int c = 0; c < 3; ++c) hash.value(map->scale[c]);
        }
    }
    hash.value(meshes.size());
    for (const TriangleMesh& m : meshes) {
        hash.value(m.positions.size());
        for (const Point3& p : m.positions) {
            for (int a = 0; a < 3; ++a) hash.value(p[a]);
        }
        hash.value(m.triangles.size());
        if (!m.triangles.empty()) hash.bytes(m.triangles.data(), m.triangles.size() * 12);
        if (!m.face_material.empty())
            hash.bytes(m.face_material.data(), m.face_material.size() * 4);
        if (!m.uvs.empty()) hash.bytes(m.uvs.data(), m.uvs.size() * sizeof(m.uvs[0]));
    }
    hash.value(spheres.size());
    for (const Sphere& s : spheres) {
        for (int a = 0; a < 3; ++a) hash.value(s.center[a]);
        hash.value(s.radius);
        hash.value(s.material);
    }
    // The sky lights the bake; a scene without one hashes as it did before skies existed.
    if (sky.present()) {
        hash.value(sky.kind);
        for (int c = 0; c < 3; ++c) hash.value(sky.radiance[c]);
        hash.value(sky.rotate_y_degrees);
        hash.value(sky.scale);
        hash.value(sky.map.width);
        hash.value(sky.map.height);
        if (!sky.map.pixels.empty())
            hash.bytes(sky.map.pixels.data(), sky.map.pixels.size() * sizeof(Rgb));
    }
    return hash.fnv.value;
}

std::size_t Scene::triangle_count() const {
    std::size_t n = 0;
    for (const TriangleMesh& m : meshes) n += m.triangles.size();
    return n;
}

}  // namespace radbake::mesh

#include "mesh/scene.h"

#include <cstring>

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

}  // namespace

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

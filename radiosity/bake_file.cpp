#include "radiosity/bake_file.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "radiosity/bake_folder.h"

namespace radbake::radiosity {
namespace {

/// Appends values in little-endian byte order whatever the host's.
class Writer {
public:
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) m_bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) m_bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void f32(float v) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        u32(bits);
    }
    void vec3(const Eigen::Vector3f& v) {
        for (int a = 0; a < 3; ++a) f32(v[a]);
    }
    void rgb(const Rgb& v) {
        for (int a = 0; a < 3; ++a) f32(v[a]);
    }
    void bytes(const char* p, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) m_bytes.push_back(static_cast<std::uint8_t>(p[i]));
    }
    std::vector<std::uint8_t>& data() { return m_bytes; }

private:
    std::vector<std::uint8_t> m_bytes;
};

class Reader {
public:
    Reader(const std::vector<std::uint8_t>& bytes, std::size_t end, std::string file)
        : m_bytes(bytes), m_end(end), m_file(std::move(file)) {}

    void need(std::size_t n) {
        if (m_end - m_pos < n) {
            throw InputError(m_file + ": truncated bake file (ends at byte " +
                             std::to_string(m_end) + ")");
        }
    }
    std::uint32_t u32() {
        need(4);
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= std::uint32_t(m_bytes[m_pos++]) << (8 * i);
        return v;
    }
    std::uint64_t u64() {
        need(8);
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= std::uint64_t(m_bytes[m_pos++]) << (8 * i);
        return v;
    }
    float f32() {
        const std::uint32_t bits = u32();
        float v;
        std::memcpy(&v, &bits, 4);
        return v;
    }
    /// A number that must be finite: a NaN or infinity would reach every pixel that reads it.
    float finite(const char* what) {
        const std::size_t at = m_pos;
        const float v = f32();
        if (!std::isfinite(v)) {
            throw InputError(m_file + ": corrupt bake file (" + what + " at byte " +
                             std::to_string(at) + " is not finite)");
        }
        return v;
    }
    Eigen::Vector3f vec3(const char* what) {
        const float x = finite(what), y = finite(what), z = finite(what);
        return {x, y, z};
    }
    Rgb rgb(const char* what) {
        const float r = finite(what), g = finite(what), b = finite(what);
        return {r, g, b};
    }
    /// A count whose elements take at least `bytes_each` bytes: checked against what is left.
    std::size_t count(std::size_t bytes_each, const char* what) {
        const std::uint64_t n = u64();
        if (bytes_each > 0 && n > (m_end - m_pos) / bytes_each) {
            throw InputError(m_file + ": corrupt bake file (" + what + " count " +
                             std::to_string(n) + " does not fit)");
        }
        return static_cast<std::size_t>(n);
    }
    std::size_t position() const { return m_pos; }

private:
    const std::vector<std::uint8_t>& m_bytes;
    std::size_t m_end;
    std::size_t m_pos = 0;
    std::string m_file;
};

constexpr std::size_t k_patch_bytes = 6 * 4 + 13 * 4;

}  // namespace

void write_bake_file(const Bake& bake, const std::filesystem::path& file) {
    const mesh::PatchMesh& mesh = bake.patches;
    const VertexRadiance& v = bake.vertices;
    Writer w;
    w.bytes(k_bake_magic, sizeof k_bake_magic);
    w.u32(k_bake_version);
    w.u32(0);  // flags, none defined
    w.u64(bake.scene_hash);
    w.f32(mesh.max_edge);
    w.u64(mesh.repair.degenerate_faces_removed);
    w.u64(mesh.repair.duplicate_vertices_merged);
    w.u64(mesh.repair.self_intersections);
    w.u64(mesh.repair.remeshed_objects);

    w.u64(mesh.positions.size());
    for (const Point3& p : mesh.positions) w.vec3(p);
    w.u64(mesh.patches.size());
    for (const mesh::Patch& p : mesh.patches) {
        for (const std::uint32_t i : p.vertices) w.u32(i);
        w.u32(p.object);
        w.u32(p.source_face);
        w.u32(p.material);
        w.f32(p.area);
        w.vec3(p.centroid);
        w.vec3(p.normal);
        w.rgb(p.reflectance);
        w.rgb(p.emittance);
    }
    w.u64(bake.radiosity.size());
    for (const Rgb& b : bake.radiosity) w.rgb(b);
    w.u64(bake.indirect.size());
    for (const Rgb& b : bake.indirect) w.rgb(b);

    w.u64(v.positions.size());
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        w.vec3(v.positions[i]);
        w.u32(i < v.source_vertex.size() ? v.source_vertex[i] : 0xffffffffu);
        w.rgb(v.radiance_front[i]);
        w.rgb(v.radiance_back[i]);
        w.rgb(v.indirect_front[i]);
        w.rgb(v.indirect_back[i]);
    }
    w.u64(v.corners.size());
    for (const auto& c : v.corners) {
        for (const std::uint32_t i : c) w.u32(i);
    }
    w.u64(fnv1a64(w.data().data(), w.data().size()));

    const std::vector<std::uint8_t>& bytes = w.data();
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        write_file_bytes(
            temporary, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
            file);
    });
}

Bake read_bake_file(const std::filesystem::path& file) {
    const std::string name = file.string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(name + ": cannot open bake file (run `radbake bake` first)");
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    if (bytes.size() < sizeof k_bake_magic + 8 ||
        std::memcmp(bytes.data(), k_bake_magic, sizeof k_bake_magic) != 0) {
        throw InputError(name + ": not a radbake bake file (bad magic)");
    }
    Reader r(bytes, bytes.size() - 8, name);  // the last 8 bytes are the checksum
    r.u64();                                  // the magic, checked above
    const std::uint32_t version = r.u32();
    if (version != k_bake_version) {
        throw InputError(name + ": bake file version " + std::to_string(version) +
                         ", this radbake reads version " + std::to_string(k_bake_version) +
                         " (bake again)");
    }
    std::uint64_t stored = 0;
    for (int i = 0; i < 8; ++i) stored |= std::uint64_t(bytes[bytes.size() - 8 + i]) << (8 * i);
    if (stored != fnv1a64(bytes.data(), bytes.size() - 8)) {
        throw InputError(name + ": corrupt bake file (checksum mismatch)");
    }
    r.u32();  // flags

    Bake bake;
    bake.scene_hash = r.u64();
    mesh::PatchMesh& mesh = bake.patches;
    mesh.max_edge = r.finite("patch size");
    mesh.repair.degenerate_faces_removed = r.u64();
    mesh.repair.duplicate_vertices_merged = r.u64();
    mesh.repair.self_intersections = r.u64();
    mesh.repair.remeshed_objects = r.u64();

    mesh.positions.resize(r.count(12, "vertex"));
    for (Point3& p : mesh.positions) p = r.vec3("vertex position");
    mesh.patches.resize(r.count(k_patch_bytes, "patch"));
    for (mesh::Patch& p : mesh.patches) {
        for (std::uint32_t& i : p.vertices) {
            i = r.u32();
            if (i >= mesh.positions.size()) {
                throw InputError(name + ": corrupt bake file (patch vertex out of range)");
            }
        }
        p.object = r.u32();
        p.source_face = r.u32();
        p.material = r.u32();
        p.area = r.finite("patch area");
        p.centroid = r.vec3("patch centroid");
        p.normal = r.vec3("patch normal");
        p.reflectance = r.rgb("reflectance");
        p.emittance = r.rgb("emittance");
    }
    const std::size_t unknowns = 2 * mesh.patches.size();
    bake.radiosity.resize(r.count(12, "radiosity"));
    for (Rgb& b : bake.radiosity) b = r.rgb("radiosity");
    bake.indirect.resize(r.count(12, "indirect"));
    for (Rgb& b : bake.indirect) b = r.rgb("indirect radiosity");
    if (bake.radiosity.size() != unknowns || bake.indirect.size() != unknowns) {
        throw InputError(name + ": corrupt bake file (radiosity values do not match " +
                         std::to_string(mesh.patches.size()) + " patches)");
    }

    VertexRadiance& v = bake.vertices;
    const std::size_t m = r.count(64, "shading vertex");
    v.positions.resize(m);
    v.source_vertex.resize(m);
    v.radiance_front.resize(m);
    v.radiance_back.resize(m);
    v.indirect_front.resize(m);
    v.indirect_back.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
        v.positions[i] = r.vec3("shading vertex position");
        v.source_vertex[i] = r.u32();
        v.radiance_front[i] = r.rgb("radiance");
        v.radiance_back[i] = r.rgb("radiance");
        v.indirect_front[i] = r.rgb("indirect radiance");
        v.indirect_back[i] = r.rgb("indirect radiance");
    }
    v.corners.resize(r.count(12, "corner"));
    if (v.corners.size() != mesh.patches.size()) {
        throw InputError(name + ": corrupt bake file (shading corners do not match patches)");
    }
    for (auto& c : v.corners) {
        for (std::uint32_t& i : c) {
            i = r.u32();
            if (i >= m) throw InputError(name + ": corrupt bake file (corner out of range)");
        }
    }
    if (r.position() != bytes.size() - 8) {
        throw InputError(name + ": corrupt bake file (trailing bytes)");
    }

    bake.stats.patches = mesh.patches.size();
    bake.stats.unknowns = unknowns;
    bake.stats.shading_vertices = m;
    bake.stats.max_edge = mesh.max_edge;
    bake.stats.diffuse_area = mesh.total_area();
    bake.stats.repair = mesh.repair;
    return bake;
}

Bake read_bake(const std::filesystem::path& dir) {
    try {
        return read_bake_file(resolve_bake_file(dir, "bake.bin"));
    } catch (const InputError&) {
        // A commit may have moved the staged file into place between resolving and opening it.
        if (resolve_bake_file(dir, "bake.bin") == dir / "bake.bin" &&
            std::filesystem::exists(dir / "bake.bin"))
            return read_bake_file(dir / "bake.bin");
        throw;
    }
}

}  // namespace radbake::radiosity

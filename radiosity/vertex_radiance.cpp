#include "radiosity/vertex_radiance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include "mesh/errors.h"

namespace radbake::radiosity {
namespace {

/// Union-find over patch corners (3 * patch + corner), with the smaller index as root so the
/// result does not depend on the order of unions.
class Corners {
public:
    explicit Corners(std::size_t n) : m_parent(n) {
        std::iota(m_parent.begin(), m_parent.end(), 0u);
    }
    std::uint32_t find(std::uint32_t x) {
        while (m_parent[x] != x) {
            m_parent[x] = m_parent[m_parent[x]];
            x = m_parent[x];
        }
        return x;
    }
    void join(std::uint32_t a, std::uint32_t b) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) std::swap(a, b);
        m_parent[a] = b;
    }

private:
    std::vector<std::uint32_t> m_parent;
};

struct EdgeUse {
    std::uint64_t key;  ///< (smaller vertex << 32) | larger vertex
    std::uint32_t patch;
    std::uint8_t corner_a, corner_b;  ///< corners of the patch at the smaller / larger vertex
    bool contact;                     ///< the patch marks this edge as on a contact line
};

}  // namespace

VertexRadiance make_shading_vertices(const mesh::PatchMesh& mesh, float crease_angle_degrees) {
    if (!(crease_angle_degrees >= 0.0f && crease_angle_degrees <= 180.0f)) {
        throw InputError("crease angle must be in [0, 180] degrees, got " +
                         std::to_string(crease_angle_degrees));
    }
    const std::size_t n = mesh.patches.size();
    const double cos_crease = std::cos(double(crease_angle_degrees) * std::numbers::pi / 180.0);

    std::vector<EdgeUse> uses;
    uses.reserve(3 * n);
    for (std::size_t p = 0; p < n; ++p) {
        const auto& v = mesh.patches[p].vertices;
        for (std::uint8_t c = 0; c < 3; ++c) {
            const std::uint8_t d = (c + 1) % 3;
            const bool ordered = v[c] < v[d];
            const std::uint64_t lo = ordered ? v[c] : v[d], hi = ordered ? v[d] : v[c];
            uses.push_back({(lo << 32) | hi, static_cast<std::uint32_t>(p), ordered ? c : d,
                            ordered ? d : c, ((mesh.patches[p].contact_edges >> c) & 1) != 0});
        }
    }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& a, const EdgeUse& b) {
        return a.key != b.key ? a.key < b.key : a.patch < b.patch;
    });

    // Join the corners of two patches across each edge they share, unless material, crease or
    // a contact line (mesh/contacts.h) separates them. An edge used by more than two patches
    // (non-manifold) joins nothing.
    Corners corners(3 * n);
    for (std::size_t i = 0; i < uses.size();) {
        std::size_t j = i;
        while (j < uses.size() && uses[j].key == uses[i].key) ++j;
        if (j - i == 2) {
            const EdgeUse& a = uses[i];
            const EdgeUse& b = uses[i + 1];
            const mesh::Patch& pa = mesh.patches[a.patch];
            const mesh::Patch& pb = mesh.patches[b.patch];
            const double cos_angle = double(pa.normal.dot(pb.normal));
            if (pa.material == pb.material && cos_angle >= cos_crease - 1e-6 && !a.contact &&
                !b.contact) {
                corners.join(3 * a.patch + a.corner_a, 3 * b.patch + b.corner_a);
                corners.join(3 * a.patch + a.corner_b, 3 * b.patch + b.corner_b);
            }
        }
        i = j;
    }

    VertexRadiance out;
    out.corners.resize(n);
    std::vector<std::uint32_t> vertex_of_root(3 * n, 0xffffffffu);
    for (std::size_t p = 0; p < n; ++p) {
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t root = corners.find(static_cast<std::uint32_t>(3 * p + c));
            if (vertex_of_root[root] == 0xffffffffu) {
                vertex_of_root[root] = static_cast<std::uint32_t>(out.positions.size());
                const std::uint32_t source = mesh.patches[p].vertices[c];
                out.positions.push_back(mesh.positions[source]);
                out.source_vertex.push_back(source);
            }
            out.corners[p][c] = vertex_of_root[root];
        }
    }
    return out;
}

void average_to_vertices(const mesh::PatchMesh& mesh, std::span<const Rgb> radiosity,
                         std::span<const Rgb> indirect, VertexRadiance& out) {
    const std::size_t n = mesh.patches.size();
    if (radiosity.size() != 2 * n || indirect.size() != 2 * n || out.corners.size() != n) {
        throw InputError("vertex radiance: " + std::to_string(radiosity.size()) +
                         " radiosity values for " + std::to_string(n) + " patches (want 2 each)");
    }
    const std::size_t m = out.positions.size();
    // Sums in double, patches in index order: the same bytes for any thread count.
    std::vector<Eigen::Array3d> sum(4 * m, Eigen::Array3d::Zero());
    std::vector<double> weight(m, 0.0);
    for (std::size_t p = 0; p < n; ++p) {
        const double a = mesh.patches[p].area;
        for (const std::uint32_t v : out.corners[p]) {
            sum[4 * v + 0] += a * radiosity[2 * p].cast<double>();
            sum[4 * v + 1] += a * radiosity[2 * p + 1].cast<double>();
            sum[4 * v + 2] += a * indirect[2 * p].cast<double>();
            sum[4 * v + 3] += a * indirect[2 * p + 1].cast<double>();
            weight[v] += a;
        }
    }
    out.radiance_front.assign(m, Rgb::Zero());
    out.radiance_back.assign(m, Rgb::Zero());
    out.indirect_front.assign(m, Rgb::Zero());
    out.indirect_back.assign(m, Rgb::Zero());
    for (std::size_t v = 0; v < m; ++v) {
        if (!(weight[v] > 0)) continue;
        const double scale = 1.0 / (weight[v] * std::numbers::pi);  // L = B / pi
        out.radiance_front[v] = (sum[4 * v + 0] * scale).cast<float>();
        out.radiance_back[v] = (sum[4 * v + 1] * scale).cast<float>();
        out.indirect_front[v] = (sum[4 * v + 2] * scale).cast<float>();
        out.indirect_back[v] = (sum[4 * v + 3] * scale).cast<float>();
    }
}

VertexRadiance compute_vertex_radiance(const mesh::PatchMesh& mesh, std::span<const Rgb> radiosity,
                                       std::span<const Rgb> indirect, float crease_angle_degrees) {
    VertexRadiance out = make_shading_vertices(mesh, crease_angle_degrees);
    average_to_vertices(mesh, radiosity, indirect, out);
    return out;
}

Rgb interpolate_radiance(const VertexRadiance& vertices, std::size_t patch, int side, float b1,
                         float b2, bool indirect_only) {
    const auto& values = indirect_only
                             ? (side == 0 ? vertices.indirect_front : vertices.indirect_back)
                             : (side == 0 ? vertices.radiance_front : vertices.radiance_back);
    const auto& c = vertices.corners[patch];
    return (1.0f - b1 - b2) * values[c[0]] + b1 * values[c[1]] + b2 * values[c[2]];
}

}  // namespace radbake::radiosity

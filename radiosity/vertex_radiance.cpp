#include "radiosity/vertex_radiance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>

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

/// One corner's use of an edge leaving it: (vertex, canonical far end), so that two patches
/// meet at a vertex when they leave it along the same line, even when one side of that line is
/// split more finely (a T-junction of an adaptive mesh).
struct DirectedUse {
    std::uint64_t key;  ///< (vertex << 32) | canonical far end
    std::uint32_t patch;
    std::uint8_t corner;
    bool contact;  ///< the patch marks this edge as on a contact line
};

/// The far end of the coarsest edge from `v` through `w`: while w is the midpoint of an edge
/// (v, x), w becomes x. Plain meshes (no midpoints) return w.
std::uint32_t canonical_end(const mesh::PatchMesh& mesh, std::uint32_t v, std::uint32_t w) {
    if (mesh.midpoint_of.empty()) return w;
    for (;;) {
        const auto& e = mesh.midpoint_of[w];
        if (e[0] == v) {
            w = e[1];
        } else if (e[1] == v) {
            w = e[0];
        } else {
            return w;
        }
    }
}

/// Finds the T-vertices of an adaptive mesh: midpoints that lie on an edge of a coarser patch
/// (the patch on the other side of the edge was not split). Smooth shading stays continuous
/// there only if the value at the T-vertex is the coarse edge's linear interpolation, so each
/// shading vertex at a T-vertex that is joined to the coarse patch (same material, no crease,
/// not across a contact line) is anchored to the shading vertices of that patch's edge ends.
void anchor_t_vertices(const mesh::PatchMesh& mesh, double cos_crease, VertexRadiance& out) {
    struct EdgeOwner {
        std::uint64_t key;
        std::uint32_t patch;
        std::uint8_t corner_lo, corner_hi;
    };
    const std::size_t n = mesh.patches.size();
    std::vector<EdgeOwner> edges;
    edges.reserve(3 * n);
    std::vector<std::uint32_t> first(mesh.positions.size() + 1, 0);
    for (std::size_t p = 0; p < n; ++p) {
        const auto& v = mesh.patches[p].vertices;
        for (std::uint8_t c = 0; c < 3; ++c) {
            const std::uint8_t d = (c + 1) % 3;
            const bool ordered = v[c] < v[d];
            edges.push_back({edge_key(v[c], v[d]), static_cast<std::uint32_t>(p), ordered ? c : d,
                             ordered ? d : c});
            ++first[v[c] + 1];
        }
    }
    std::sort(edges.begin(), edges.end(),
              [](const EdgeOwner& a, const EdgeOwner& b) { return a.key < b.key; });
    // Patches around each vertex (compressed rows), for the corners at a T-vertex.
    for (std::size_t i = 1; i < first.size(); ++i) first[i] += first[i - 1];
    std::vector<std::uint32_t> around(first.back());
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t p = 0; p < n; ++p) {
        for (const std::uint32_t v : mesh.patches[p].vertices)
            around[fill[v]++] = static_cast<std::uint32_t>(p);
    }

    // A covered edge lies along an edge of a coarse patch: the patch, its corners at the coarse
    // edge's two ends, and the parameters of this edge's ends along it (0 to 1).
    struct Cover {
        std::uint32_t patch;
        std::uint8_t corner0, corner1;
        float t_lo, t_hi;  ///< at the smaller and the larger vertex of the edge
    };
    std::unordered_map<std::uint64_t, Cover> covered;
    for (std::uint32_t m = 0; m < mesh.midpoint_of.size(); ++m) {
        const std::uint32_t p = mesh.midpoint_of[m][0], q = mesh.midpoint_of[m][1];
        if (p == mesh::k_not_a_midpoint) continue;
        const std::uint64_t key = edge_key(p, q);
        Cover c;
        const auto range =
            std::equal_range(edges.begin(), edges.end(), EdgeOwner{key, 0, 0, 0},
                             [](const EdgeOwner& a, const EdgeOwner& b) { return a.key < b.key; });
        if (range.second - range.first == 1) {
            c = {range.first->patch, range.first->corner_lo, range.first->corner_hi, 0.0f, 1.0f};
        } else if (const auto it = covered.find(key); it != covered.end()) {
            c = it->second;
        } else {
            continue;
        }
        const float t = 0.5f * (c.t_lo + c.t_hi);
        const std::uint32_t lo = std::min(p, q), hi = std::max(p, q);
        covered[edge_key(lo, m)] = m > lo ? Cover{c.patch, c.corner0, c.corner1, c.t_lo, t}
                                          : Cover{c.patch, c.corner0, c.corner1, t, c.t_lo};
        covered[edge_key(m, hi)] = m < hi ? Cover{c.patch, c.corner0, c.corner1, t, c.t_hi}
                                          : Cover{c.patch, c.corner0, c.corner1, c.t_hi, t};
        const mesh::Patch& coarse = mesh.patches[c.patch];
        // Across a contact line shading is not joined (make_shading_vertices), so the patches
        // on the far side have nothing to stay continuous with.
        const int coarse_edge = (c.corner0 + 1) % 3 == c.corner1 ? c.corner0 : c.corner1;
        if ((coarse.contact_edges >> coarse_edge) & 1) continue;
        const std::uint32_t end0 = out.corners[c.patch][c.corner0];
        const std::uint32_t end1 = out.corners[c.patch][c.corner1];
        for (std::uint32_t k = first[m]; k < first[m + 1]; ++k) {
            const std::uint32_t f = around[k];
            const mesh::Patch& fine = mesh.patches[f];
            if (fine.material != coarse.material ||
                double(fine.normal.dot(coarse.normal)) < cos_crease - 1e-6)
                continue;
            for (int corner = 0; corner < 3; ++corner) {
                if (fine.vertices[corner] != m) continue;
                const std::uint32_t sv = out.corners[f][corner];
                if (out.anchors.empty() || out.anchors.back().vertex != sv)
                    out.anchors.push_back({sv, end0, end1, t});
            }
        }
    }
}

}  // namespace

VertexRadiance make_shading_vertices(const mesh::PatchMesh& mesh, float crease_angle_degrees) {
    if (!(crease_angle_degrees >= 0.0f && crease_angle_degrees <= 180.0f)) {
        throw InputError("crease angle must be in [0, 180] degrees, got " +
                         std::to_string(crease_angle_degrees));
    }
    const std::size_t n = mesh.patches.size();
    const double cos_crease = std::cos(double(crease_angle_degrees) * std::numbers::pi / 180.0);

    std::vector<DirectedUse> uses;
    uses.reserve(6 * n);
    for (std::size_t p = 0; p < n; ++p) {
        const auto& v = mesh.patches[p].vertices;
        for (std::uint8_t c = 0; c < 3; ++c) {
            // Edge c is (v[c], v[c + 1]); the edge to v[c + 2] is edge c + 2.
            const std::uint8_t next = (c + 1) % 3, prev = (c + 2) % 3;
            for (const auto& [w, edge] : {std::pair{v[next], c}, std::pair{v[prev], prev}}) {
                const std::uint64_t far = canonical_end(mesh, v[c], w);
                uses.push_back({(std::uint64_t(v[c]) << 32) | far, static_cast<std::uint32_t>(p), c,
                                ((mesh.patches[p].contact_edges >> edge) & 1) != 0});
            }
        }
    }
    std::sort(uses.begin(), uses.end(), [](const DirectedUse& a, const DirectedUse& b) {
        return a.key != b.key ? a.key < b.key : a.patch < b.patch;
    });

    // Join the corners of two patches that leave a vertex along the same edge, unless material,
    // crease or a contact line (mesh/contacts.h) separates them. An edge used by more than two
    // patches (non-manifold) joins nothing.
    Corners corners(3 * n);
    for (std::size_t i = 0; i < uses.size();) {
        std::size_t j = i;
        while (j < uses.size() && uses[j].key == uses[i].key) ++j;
        if (j - i == 2) {
            const DirectedUse& a = uses[i];
            const DirectedUse& b = uses[i + 1];
            const mesh::Patch& pa = mesh.patches[a.patch];
            const mesh::Patch& pb = mesh.patches[b.patch];
            const double cos_angle = double(pa.normal.dot(pb.normal));
            if (pa.material == pb.material && cos_angle >= cos_crease - 1e-6 && !a.contact &&
                !b.contact) {
                corners.join(3 * a.patch + a.corner, 3 * b.patch + b.corner);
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
    if (!mesh.midpoint_of.empty()) anchor_t_vertices(mesh, cos_crease, out);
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
    apply_anchors(out);
}

void apply_anchors(VertexRadiance& out) {
    // T-vertices take the coarse edge's value, coarse before fine (anchors are in that order).
    for (const TAnchor& a : out.anchors) {
        for (auto* values :
             {&out.radiance_front, &out.radiance_back, &out.indirect_front, &out.indirect_back}) {
            auto& x = *values;
            x[a.vertex] = (1.0f - a.t) * x[a.end0] + a.t * x[a.end1];
        }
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

#include "radiosity/hierarchy.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

#include "mesh/errors.h"
#include "mesh/sampling.h"

namespace radbake::radiosity {
namespace {

/// Axis of the largest extent of a box (the first of equal ones).
int longest_axis(const Eigen::AlignedBox3f& box) {
    int axis = 0;
    box.diagonal().maxCoeff(&axis);
    return axis;
}

float longest_edge(const Point3& a, const Point3& b, const Point3& c) {
    return std::sqrt(
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
}

}  // namespace

Hierarchy::Hierarchy(const mesh::PatchMesh& faces) : m_faces(faces) {
    const std::size_t n = faces.patches.size();
    if (n == 0) throw InputError("hierarchy: no faces");
    if (n >= k_no_node / 4) throw InputError("hierarchy: too many faces");
    m_positions = faces.positions;
    m_midpoint_of.assign(m_positions.size(), {k_no_node, k_no_node});
    Eigen::AlignedBox3f scene;
    for (const Point3& p : m_positions) scene.extend(p);

    // Surface groups: connected parts of one object's surface whose faces turn less than
    // k_group_cone from the group's first face, joined across edges that are not contact edges
    // (so the dark strip behind a near occluder, the ceiling above the Cornell lamp, is a group
    // of its own and does not share the lit ceiling's links). A plane is one group per side
    // and connected part; a tessellated curved surface is a few groups, not one per face, so
    // the first links (every pair of groups) stay few. A group is flat when its faces' planes
    // agree to within a quantum of normal and offset; the parts of a curved one may see each
    // other (its inside), which the first links cover too (hierarchical.cpp).
    const float size = std::max(scene.diagonal().norm(), 1e-30f);
    const double offset_quantum = 1e-5 * size;
    const double normal_quantum = 1e-3;
    const auto plane_key = [&](std::uint32_t f) {
        const mesh::Patch& p = faces.patches[f];
        const Vec3& nn = p.normal;
        const double d = double(nn.dot(p.centroid));
        return std::make_tuple(
            std::llround(nn.x() / normal_quantum), std::llround(nn.y() / normal_quantum),
            std::llround(nn.z() / normal_quantum), std::llround(d / offset_quantum));
    };
    const std::vector<std::array<std::uint32_t, 3>> neighbours = mesh::edge_neighbours(faces);
    std::vector<PlanarGroup> groups;
    std::vector<std::uint32_t> group_of(n, k_no_node), queue;
    for (std::uint32_t seed = 0; seed < n; ++seed) {
        if (group_of[seed] != k_no_node) continue;
        const auto g = static_cast<std::uint32_t>(groups.size());
        groups.emplace_back();
        PlanarGroup& group = groups.back();
        const Vec3 axis = faces.patches[seed].normal;
        const auto key = plane_key(seed);
        group_of[seed] = g;
        queue.assign(1, seed);
        // Breadth first from the seed, neighbours in edge order: the same groups every time.
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const std::uint32_t f = queue[q];
            group.faces.push_back(f);
            if (group.flat && plane_key(f) != key) group.flat = false;
            for (const std::uint32_t h : neighbours[f]) {
                if (h == mesh::k_no_neighbour || group_of[h] != k_no_node) continue;
                if (!(faces.patches[h].normal.dot(axis) >= k_group_cone)) continue;
                group_of[h] = g;
                queue.push_back(h);
            }
        }
        // Faces in index order, as the clusters below partition them.
        std::sort(group.faces.begin(), group.faces.end());
    }
    for (PlanarGroup& g : groups) {
        double a = 0;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const std::uint32_t f : g.faces) {
            a += faces.patches[f].area;
            c += double(faces.patches[f].area) * faces.patches[f].centroid.cast<double>();
        }
        g.center = a > 0 ? Point3((c / a).cast<float>()) : faces.patches[g.faces[0]].centroid;
    }

    // Top-down, so that the two children of every node sit in consecutive slots.
    m_nodes.reserve(2 * n + 2 * groups.size());
    m_face_node.assign(n, k_no_node);
    m_face_order.reserve(n);
    m_root = 0;
    m_nodes.emplace_back();
    build_volume(groups, 0, groups.size(), m_root);

    m_area_prefix.resize(n + 1);
    m_area_prefix[0] = 0;
    for (std::size_t i = 0; i < n; ++i) {
        m_area_prefix[i + 1] = m_area_prefix[i] + faces.patches[m_face_order[i]].area;
    }
}

std::uint32_t Hierarchy::allocate_children(std::uint32_t parent) {
    const auto first = static_cast<std::uint32_t>(m_nodes.size());
    m_nodes.emplace_back();
    m_nodes.emplace_back();
    m_nodes[first].parent = m_nodes[first + 1].parent = parent;
    m_nodes[parent].first_child = first;
    return first;
}

void Hierarchy::combine(std::uint32_t id, NodeKind kind) {
    Node& c = m_nodes[id];
    const Node &na = m_nodes[c.first_child], &nb = m_nodes[c.first_child + 1];
    c.kind = kind;
    c.area = na.area + nb.area;
    c.face_begin = std::min(na.face_begin, nb.face_begin);
    c.face_end = std::max(na.face_end, nb.face_end);
    const float wa = c.area > 0 ? na.area / c.area : 0.5f, wb = 1.0f - wa;
    c.reflectance = wa * na.reflectance + wb * nb.reflectance;
    if (kind == NodeKind::planar_cluster) {
        c.normal = na.normal;
        c.emittance = wa * na.emittance + wb * nb.emittance;
        ++m_planar_clusters;
    } else {
        // Mean over both sides: planar children emit from their fronts only.
        const Rgb ea = na.planar() ? Rgb(0.5f * na.emittance) : na.emittance;
        const Rgb eb = nb.planar() ? Rgb(0.5f * nb.emittance) : nb.emittance;
        c.emittance = wa * ea + wb * eb;
    }
    ++m_clusters;
    Eigen::AlignedBox3f extent;
    for (std::uint32_t i = c.face_begin; i < c.face_end; ++i) {
        for (const std::uint32_t v : m_faces.patches[m_face_order[i]].vertices)
            extent.extend(m_positions[v]);
    }
    c.longest_edge = extent.diagonal().norm();
    c.center = extent.center();
    c.half_extent = 0.5f * extent.diagonal();
}

void Hierarchy::build_planar(std::size_t begin, std::size_t end, std::uint32_t slot, bool curved) {
    if (end - begin == 1) {
        const std::uint32_t f = m_face_order[begin];
        const mesh::Patch& p = m_faces.patches[f];
        Node& e = m_nodes[slot];
        e.kind = NodeKind::element;
        e.vertices = p.vertices;
        e.root_face = f;
        e.area = p.area;
        e.longest_edge = longest_edge(m_positions[p.vertices[0]], m_positions[p.vertices[1]],
                                      m_positions[p.vertices[2]]);
        e.normal = p.normal;
        e.center = p.centroid;
        e.reflectance = p.reflectance;
        e.emittance = p.emittance;
        e.face_begin = static_cast<std::uint32_t>(begin);
        e.face_end = static_cast<std::uint32_t>(end);
        m_face_node[f] = slot;
        return;
    }
    Eigen::AlignedBox3f b;
    for (std::size_t i = begin; i < end; ++i) b.extend(m_faces.patches[m_face_order[i]].centroid);
    const int axis = longest_axis(b);
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(m_face_order.begin() + long(begin), m_face_order.begin() + long(mid),
                     m_face_order.begin() + long(end), [&](std::uint32_t x, std::uint32_t y) {
                         const float cx = m_faces.patches[x].centroid[axis];
                         const float cy = m_faces.patches[y].centroid[axis];
                         return cx != cy ? cx < cy : x < y;
                     });
    const std::uint32_t first = allocate_children(slot);
    build_planar(begin, mid, first, curved);
    build_planar(mid, end, first + 1, curved);
    combine(slot, NodeKind::planar_cluster);
    m_nodes[slot].curved = curved;
    m_curved_clusters += curved;
}

void Hierarchy::build_volume(std::vector<PlanarGroup>& groups, std::size_t begin, std::size_t end,
                             std::uint32_t slot) {
    if (end - begin == 1) {
        const std::size_t first = m_face_order.size();
        m_face_order.insert(m_face_order.end(), groups[begin].faces.begin(),
                            groups[begin].faces.end());
        build_planar(first, m_face_order.size(), slot, !groups[begin].flat);
        return;
    }
    Eigen::AlignedBox3f b;
    for (std::size_t i = begin; i < end; ++i) b.extend(groups[i].center);
    const int axis = longest_axis(b);
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(groups.begin() + long(begin), groups.begin() + long(mid),
                     groups.begin() + long(end), [&](const PlanarGroup& x, const PlanarGroup& y) {
                         const float cx = x.center[axis], cy = y.center[axis];
                         return cx != cy ? cx < cy : x.faces[0] < y.faces[0];
                     });
    const std::uint32_t first = allocate_children(slot);
    build_volume(groups, begin, mid, first);
    build_volume(groups, mid, end, first + 1);
    combine(slot, NodeKind::volume_cluster);
}

bool Hierarchy::can_split(std::uint32_t id, float min_edge) const {
    const Node& n = m_nodes[id];
    if (!n.is_leaf()) return true;
    return n.kind == NodeKind::element && n.longest_edge > min_edge && n.level < 60;
}

std::uint32_t Hierarchy::midpoint(std::uint32_t a, std::uint32_t b) {
    const auto [it, inserted] =
        m_midpoints.try_emplace(edge_key(a, b), static_cast<std::uint32_t>(m_positions.size()));
    if (inserted) {
        m_positions.push_back(0.5f * (m_positions[a] + m_positions[b]));
        m_midpoint_of.push_back({std::min(a, b), std::max(a, b)});
    }
    return it->second;
}

void Hierarchy::split(std::uint32_t id) {
    if (!m_nodes[id].is_leaf() || m_nodes[id].kind != NodeKind::element) return;
    const Node parent = m_nodes[id];
    // Longest edge (v[k], v[k+1]); the first of equal lengths, so the choice is reproducible.
    int k = 0;
    float best = -1;
    for (int e = 0; e < 3; ++e) {
        const float l =
            (m_positions[parent.vertices[(e + 1) % 3]] - m_positions[parent.vertices[e]])
                .squaredNorm();
        if (l > best) {
            best = l;
            k = e;
        }
    }
    const std::uint32_t a = parent.vertices[k], b = parent.vertices[(k + 1) % 3],
                        c = parent.vertices[(k + 2) % 3];
    const std::uint32_t m = midpoint(a, b);
    const auto first = static_cast<std::uint32_t>(m_nodes.size());
    for (int i = 0; i < 2; ++i) {
        Node child = parent;
        child.first_child = k_no_node;
        child.parent = id;
        child.level = static_cast<std::uint8_t>(parent.level + 1);
        child.vertices =
            i == 0 ? std::array<std::uint32_t, 3>{a, m, c} : std::array<std::uint32_t, 3>{m, b, c};
        child.area = 0.5f * parent.area;
        child.center = (m_positions[child.vertices[0]] + m_positions[child.vertices[1]] +
                        m_positions[child.vertices[2]]) /
                       3.0f;
        child.longest_edge =
            longest_edge(m_positions[child.vertices[0]], m_positions[child.vertices[1]],
                         m_positions[child.vertices[2]]);
        m_nodes.push_back(child);
    }
    m_nodes[id].first_child = first;
}

SurfacePoint Hierarchy::sample(std::uint32_t id, float u0, float u1, float u2) const {
    const Node& n = m_nodes[id];
    std::array<std::uint32_t, 3> v;
    Vec3 normal;
    if (n.kind == NodeKind::element) {
        v = n.vertices;
        normal = n.normal;
    } else {
        const double lo = m_area_prefix[n.face_begin], hi = m_area_prefix[n.face_end];
        const double target = lo + double(u0) * (hi - lo);
        auto it = std::upper_bound(m_area_prefix.begin() + n.face_begin + 1,
                                   m_area_prefix.begin() + n.face_end + 1, target);
        std::size_t i = static_cast<std::size_t>(it - m_area_prefix.begin()) - 1;
        i = std::min<std::size_t>(std::max<std::size_t>(i, n.face_begin), n.face_end - 1);
        const mesh::Patch& f = m_faces.patches[m_face_order[i]];
        v = f.vertices;
        normal = f.normal;
    }
    const std::array<float, 3> b = sample_triangle(Vec2(u1, u2));
    return {b[0] * m_positions[v[0]] + b[1] * m_positions[v[1]] + b[2] * m_positions[v[2]], normal};
}

std::size_t Hierarchy::bytes() const {
    return m_nodes.capacity() * sizeof(Node) + m_positions.capacity() * sizeof(Point3) +
           m_midpoint_of.capacity() * sizeof(m_midpoint_of[0]) +
           m_face_order.capacity() * sizeof(std::uint32_t) +
           m_area_prefix.capacity() * sizeof(double) +
           m_face_node.capacity() * sizeof(std::uint32_t) +
           m_midpoints.size() * (sizeof(std::uint64_t) + sizeof(std::uint32_t) + 16);
}

}  // namespace radbake::radiosity

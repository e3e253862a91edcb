// Coplanar regions triangulated again from their outlines (mesh/coplanar.h). CGAL's constrained
// Delaunay triangulation does the triangulation; the regions, outlines and the choice of the
// vertices to keep are plain index work.
#include "mesh/coplanar.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "mesh/patches.h"

namespace radbake::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using FaceBase =
    CGAL::Triangulation_face_base_with_info_2<int, Kernel,
                                              CGAL::Constrained_triangulation_face_base_2<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;

using Vec3d = Eigen::Vector3d;
constexpr std::uint32_t k_none = std::numeric_limits<std::uint32_t>::max();
/// Normals of faces joined into one region differ by at most this angle (radians).
constexpr double k_normal_angle = 1e-3;

struct Region {
    std::vector<std::uint32_t> faces;  ///< in face order
    Vec3d normal = Vec3d::Zero();      ///< unit, the faces' common front
    Vec3d point = Vec3d::Zero();       ///< on the plane (area-weighted centroid)
    double area = 0;
    std::vector<std::array<std::uint32_t, 2>> outline;  ///< boundary half-edges (from, to)
    bool accepted = true;
    std::vector<std::array<std::uint32_t, 3>> triangles;  ///< the new faces
};

class Merger {
public:
    Merger(ContactSurface& s, const std::vector<std::uint8_t>& mergeable, double tolerance)
        : m_s(s), m_mergeable(mergeable), m_tol(tolerance) {}

    CoplanarReport run() {
        const std::size_t n = m_s.triangles.size();
        face_geometry();
        std::vector<std::uint32_t> region_of = join_faces();
        build_regions(region_of);
        CoplanarReport report;
        if (m_regions.empty()) return report;
        // Triangulate; a region that fails keeps its faces and every outline vertex, which
        // can change its neighbours' outlines, so they are triangulated again.
        for (bool again = true; again;) {
            again = false;
            choose_kept_vertices(region_of);
            for (Region& r : m_regions) {
                if (r.accepted && !triangulate(r)) {
                    r.accepted = false;
                    again = true;
                }
            }
        }
        if (std::none_of(m_regions.begin(), m_regions.end(),
                         [](const Region& r) { return r.accepted; }))
            return report;
        std::vector<std::array<std::uint32_t, 3>> triangles;
        std::vector<std::uint32_t> material, source;
        for (std::uint32_t f = 0; f < n; ++f) {
            const std::uint32_t r = region_of[f];
            if (r != k_none && m_regions[r].accepted) {
                const Region& region = m_regions[r];
                if (region.faces.front() != f) continue;
                ++report.regions;
                report.faces_in += region.faces.size();
                report.faces_out += region.triangles.size();
                for (const auto& t : region.triangles) {
                    triangles.push_back(t);
                    material.push_back(m_s.face_material[f]);
                    source.push_back(k_unknown_source_face);
                }
                continue;
            }
            triangles.push_back(m_s.triangles[f]);
            material.push_back(m_s.face_material[f]);
            source.push_back(m_s.source_face[f]);
        }
        m_s.triangles = std::move(triangles);
        m_s.face_material = std::move(material);
        m_s.source_face = std::move(source);
        m_s.contact_edges.clear();
        drop_unused_positions();
        return report;
    }

private:
    Vec3d position(std::uint32_t v) const { return m_s.positions[v].cast<double>(); }

    void face_geometry() {
        const std::size_t n = m_s.triangles.size();
        m_normal.resize(n);
        m_area.resize(n);
        for (std::size_t f = 0; f < n; ++f) {
            const auto& t = m_s.triangles[f];
            const Vec3d c =
                (position(t[1]) - position(t[0])).cross(position(t[2]) - position(t[0]));
            m_area[f] = 0.5 * c.norm();
            m_normal[f] = m_area[f] > 0 ? Vec3d(c.normalized()) : Vec3d::Zero();
        }
    }

    bool can_join(std::uint32_t f) const {
        return f < m_mergeable.size() && m_mergeable[f] && m_area[f] > 0;
    }

    /// Union of faces across edges shared by exactly two faces that agree in material, wind
    /// the edge in opposite directions and have nearly equal normals. Regions of fewer than
    /// three faces get k_none.
    std::vector<std::uint32_t> join_faces() {
        const std::size_t n = m_s.triangles.size();
        // Half-edges sorted by undirected edge: (key, face * 3 + corner).
        m_half.clear();
        m_half.reserve(3 * n);
        for (std::uint32_t f = 0; f < n; ++f) {
            const auto& t = m_s.triangles[f];
            for (std::uint32_t c = 0; c < 3; ++c)
                m_half.emplace_back(edge_key(t[c], t[(c + 1) % 3]), 3 * f + c);
        }
        std::sort(m_half.begin(), m_half.end());
        std::vector<std::uint32_t> parent(n);
        for (std::uint32_t f = 0; f < n; ++f) parent[f] = f;
        const auto find = [&](std::uint32_t f) {
            while (parent[f] != f) f = parent[f] = parent[parent[f]];
            return f;
        };
        const double min_cos = std::cos(k_normal_angle);
        m_twin.assign(3 * n, k_none);
        for (std::size_t i = 0; i < m_half.size();) {
            std::size_t j = i + 1;
            while (j < m_half.size() && m_half[j].first == m_half[i].first) ++j;
            if (j - i == 2) {
                const std::uint32_t h0 = m_half[i].second, h1 = m_half[i + 1].second;
                const std::uint32_t f = h0 / 3, g = h1 / 3;
                const auto& tf = m_s.triangles[f];
                const auto& tg = m_s.triangles[g];
                const bool opposite = tf[h0 % 3] == tg[(h1 % 3 + 1) % 3];
                if (f != g && opposite && can_join(f) && can_join(g) &&
                    m_s.face_material[f] == m_s.face_material[g] &&
                    m_normal[f].dot(m_normal[g]) >= min_cos) {
                    m_twin[h0] = h1;
                    m_twin[h1] = h0;
                    const std::uint32_t a = find(f), b = find(g);
                    if (a != b) parent[std::max(a, b)] = std::min(a, b);
                }
            }
            i = j;
        }
        std::vector<std::uint32_t> size(n, 0);
        for (std::uint32_t f = 0; f < n; ++f) ++size[find(f)];
        std::vector<std::uint32_t> region_of(n, k_none), index(n, k_none);
        for (std::uint32_t f = 0; f < n; ++f) {
            const std::uint32_t root = find(f);
            if (size[root] < 3) continue;
            if (index[root] == k_none) {
                index[root] = static_cast<std::uint32_t>(m_regions.size());
                m_regions.emplace_back();
            }
            region_of[f] = index[root];
            m_regions[index[root]].faces.push_back(f);
        }
        return region_of;
    }

    /// Each region's plane, the planarity check and its outline.
    void build_regions(std::vector<std::uint32_t>& region_of) {
        for (std::uint32_t r = 0; r < m_regions.size(); ++r) {
            Region& region = m_regions[r];
            for (const std::uint32_t f : region.faces) {
                const auto& t = m_s.triangles[f];
                region.normal += m_area[f] * m_normal[f];
                region.point +=
                    m_area[f] * (position(t[0]) + position(t[1]) + position(t[2])) / 3.0;
                region.area += m_area[f];
            }
            region.normal.normalize();
            region.point /= region.area;
            for (const std::uint32_t f : region.faces) {
                const auto& t = m_s.triangles[f];
                for (std::uint32_t c = 0; c < 3 && region.accepted; ++c) {
                    if (std::abs((position(t[c]) - region.point).dot(region.normal)) > m_tol)
                        region.accepted = false;
                    // Within one region a twin is always a face of the same region.
                    if (m_twin[3 * f + c] == k_none)
                        region.outline.push_back({t[c], t[(c + 1) % 3]});
                }
            }
            if (!region.accepted) {
                for (const std::uint32_t f : region.faces) region_of[f] = k_none;
                region.outline.clear();
            }
        }
    }

    /// m_keep[v]: v is a corner of the new faces. An outline vertex is dropped when, in every
    /// region it bounds, the outline passes through it once and runs straight on, and no face
    /// kept as it is uses it.
    void choose_kept_vertices(const std::vector<std::uint32_t>& region_of) {
        m_keep.assign(m_s.positions.size(), 0);
        for (std::uint32_t f = 0; f < m_s.triangles.size(); ++f) {
            const std::uint32_t r = region_of[f];
            if (r != k_none && m_regions[r].accepted) continue;
            for (const std::uint32_t v : m_s.triangles[f]) m_keep[v] = 1;
        }
        for (Region& r : m_regions) {
            if (!r.accepted) continue;
            // Outgoing and incoming outline edges per vertex, in this region.
            std::vector<std::array<std::uint32_t, 2>> out = r.outline, in = r.outline;
            std::sort(out.begin(), out.end());
            for (auto& e : in) std::swap(e[0], e[1]);
            std::sort(in.begin(), in.end());
            for (std::size_t i = 0; i < out.size(); ++i) {
                const std::uint32_t v = out[i][0];
                const bool single_out =
                    (i == 0 || out[i - 1][0] != v) && (i + 1 == out.size() || out[i + 1][0] != v);
                const auto lo =
                    std::lower_bound(in.begin(), in.end(), std::array<std::uint32_t, 2>{v, 0});
                const bool single_in =
                    lo != in.end() && (*lo)[0] == v && (lo + 1 == in.end() || (*(lo + 1))[0] != v);
                if (!single_out || !single_in || !straight((*lo)[1], v, out[i][1])) m_keep[v] = 1;
            }
        }
    }

    /// Whether b lies on the segment from a to c, within the tolerance.
    bool straight(std::uint32_t a, std::uint32_t b, std::uint32_t c) const {
        const Vec3d pa = position(a), pb = position(b), pc = position(c);
        const Vec3d d = pc - pa;
        const double len = d.norm();
        if (!(len > 0)) return false;
        if ((pb - pa).dot(d) <= 0 || (pc - pb).dot(d) <= 0) return false;
        return (pb - pa).cross(d).norm() / len <= m_tol;
    }

    /// The region's new faces from its outline (the kept vertices, joined by straight runs);
    /// false when the triangulation does not cover the region's area.
    bool triangulate(Region& r) {
        r.triangles.clear();
        std::vector<std::array<std::uint32_t, 2>> out = r.outline;
        std::sort(out.begin(), out.end());
        const auto next = [&](std::uint32_t v) {
            const auto it =
                std::lower_bound(out.begin(), out.end(), std::array<std::uint32_t, 2>{v, 0});
            return it != out.end() && (*it)[0] == v ? (*it)[1] : k_none;
        };
        // Frame of the plane with u x v = normal, so counter-clockwise in 2D is the front's.
        const Vec3d& n = r.normal;
        int least = 0;
        n.cwiseAbs().minCoeff(&least);
        const Vec3d u = n.cross(Vec3d::Unit(least)).normalized();
        const Vec3d v = n.cross(u);
        const auto to2 = [&](std::uint32_t i) {
            const Vec3d d = position(i) - r.point;
            return Kernel::Point_2(d.dot(u), d.dot(v));
        };
        Cdt cdt;
        std::vector<std::pair<Cdt::Vertex_handle, Cdt::Vertex_handle>> constraints;
        std::unordered_map<std::uint32_t, Cdt::Vertex_handle> handles;
        const auto handle = [&](std::uint32_t v) -> Cdt::Vertex_handle {
            const auto it = handles.find(v);
            if (it != handles.end()) return it->second;
            const std::size_t before = cdt.number_of_vertices();
            const Cdt::Vertex_handle vh = cdt.insert(to2(v));
            if (cdt.number_of_vertices() == before) return {};  // two vertices at one point
            vh->info() = v;
            handles.emplace(v, vh);
            return vh;
        };
        try {
            for (const auto& e : r.outline) {
                if (!m_keep[e[0]]) continue;
                std::uint32_t b = e[1];
                for (std::size_t steps = 0; !m_keep[b]; ++steps) {
                    b = next(b);
                    if (b == k_none || steps > out.size()) return false;
                }
                if (b == e[0]) return false;
                const Cdt::Vertex_handle ha = handle(e[0]), hb = handle(b);
                if (ha == Cdt::Vertex_handle() || hb == Cdt::Vertex_handle()) return false;
                constraints.emplace_back(ha, hb);
            }
            for (const auto& [a, b] : constraints) cdt.insert_constraint(a, b);
        } catch (const std::exception&) {
            return false;  // crossing outlines (CGAL's Intersection_of_constraints_exception)
        }
        if (cdt.number_of_vertices() < 3) return false;
        mark_nesting(cdt);
        double area = 0;
        for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
            if (f->info() % 2 != 1) continue;
            const std::array<std::uint32_t, 3> t{f->vertex(0)->info(), f->vertex(1)->info(),
                                                 f->vertex(2)->info()};
            const Vec3d c =
                (position(t[1]) - position(t[0])).cross(position(t[2]) - position(t[0]));
            if (!(c.dot(n) > 0)) continue;  // a sliver along a straight run: no area to lose
            area += 0.5 * c.norm();
            r.triangles.push_back(t);
        }
        // Canonical order, so the result does not depend on CGAL's face order.
        std::sort(r.triangles.begin(), r.triangles.end());
        return !r.triangles.empty() && std::abs(area - r.area) <= 1e-4 * r.area;
    }

    /// Nesting depth of every face: 0 outside, crossing an outline adds one (CGAL's
    /// polygon-with-holes triangulation example). Odd depths are inside the region.
    static void mark_nesting(Cdt& cdt) {
        for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
        std::deque<std::pair<Cdt::Face_handle, int>> border{{cdt.infinite_face(), 0}};
        while (!border.empty()) {
            const auto [start, depth] = border.front();
            border.pop_front();
            if (start->info() != -1) continue;
            std::deque<Cdt::Face_handle> queue{start};
            start->info() = depth;
            while (!queue.empty()) {
                const Cdt::Face_handle f = queue.front();
                queue.pop_front();
                for (int i = 0; i < 3; ++i) {
                    const Cdt::Face_handle g = f->neighbor(i);
                    if (g->info() != -1) continue;
                    if (cdt.is_constrained({f, i})) {
                        border.emplace_back(g, depth + 1);
                    } else {
                        g->info() = depth;
                        queue.push_back(g);
                    }
                }
            }
        }
    }

    void drop_unused_positions() {
        std::vector<std::uint32_t> index(m_s.positions.size(), k_none);
        std::vector<Point3> kept;
        for (auto& t : m_s.triangles) {
            for (std::uint32_t& v : t) {
                if (index[v] == k_none) {
                    index[v] = static_cast<std::uint32_t>(kept.size());
                    kept.push_back(m_s.positions[v]);
                }
                v = index[v];
            }
        }
        m_s.positions = std::move(kept);
    }

    ContactSurface& m_s;
    const std::vector<std::uint8_t>& m_mergeable;
    double m_tol;
    std::vector<Vec3d> m_normal;
    std::vector<double> m_area;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> m_half;
    std::vector<std::uint32_t> m_twin;
    std::vector<Region> m_regions;
    std::vector<std::uint8_t> m_keep;
};

}  // namespace

CoplanarReport merge_coplanar(ContactSurface& surface, const std::vector<std::uint8_t>& mergeable,
                              double tolerance) {
    if (surface.face_material.size() != surface.triangles.size() ||
        surface.source_face.size() != surface.triangles.size() ||
        mergeable.size() != surface.triangles.size()) {
        throw std::invalid_argument(
            "merge_coplanar: face_material, source_face and mergeable need one entry per "
            "triangle");
    }
    if (surface.triangles.empty() || !(tolerance > 0)) return {};
    return Merger(surface, mergeable, tolerance).run();
}

}  // namespace radbake::mesh

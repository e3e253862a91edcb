// Contact lines and hidden parts (mesh/contacts.h). CGAL does three things here: the candidate
// pairs (box_intersection_d over boxes grown by the tolerance), the split of each cut triangle
// (a constrained Delaunay triangulation in the triangle's plane, exact predicates, crossing cuts
// intersected by CGAL) and the inside test (ray parity on an AABB tree). The pair geometry
// (plane side, segment of a triangle on another's plane, clipping in 2D) is plain doubles with
// the tolerance, which is what makes touching surfaces meet.
#include "mesh/contacts.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/box_intersection_d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace radbake::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vec2 = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Points this many tolerances from a corner are the corner: a line passing within the tolerance
// of a corner at a shallow angle meets the grown triangle over a few tolerances.
constexpr double k_corner_snap = 4.0;

// Near occluders are at most 45 degrees from parallel to the face they shadow: a steeper face
// (a wall's side above the floor) projects to a sliver along a line that is a contact already.
constexpr double k_near_parallel = 0.7071;

/// A triangle with its plane frame: 2D coordinates (x along u, y along v = n x u) in which the
/// triangle is counter-clockwise, so f_e(p) > 0 inside for all three edges.
struct Frame {
    std::uint32_t surface = 0, index = 0;
    std::array<Vec3d, 3> p;
    Vec3d n, u, v;
    std::array<Vec2, 3> q;        ///< corners in 2D
    std::array<Vec2, 3> dir;      ///< unit direction of edge e (corner e to e + 1), 2D
    std::array<double, 3> len{};  ///< edge lengths
    double area = 0;

    Vec2 to2(const Vec3d& x) const { return {(x - p[0]).dot(u), (x - p[0]).dot(v)}; }
    Vec3d to3(const Vec2& x) const { return p[0] + x.x() * u + x.y() * v; }
    /// Signed distance of x to the line of edge e, positive inside.
    double side(int e, const Vec2& x) const { return cross2(dir[e], x - q[e]); }
    double inside_margin(const Vec2& x) const {
        return std::min({side(0, x), side(1, x), side(2, x)});
    }
};

std::optional<Frame> make_frame(const ContactSurface& s, std::uint32_t surface, std::uint32_t i) {
    Frame f;
    f.surface = surface;
    f.index = i;
    for (int c = 0; c < 3; ++c) f.p[c] = s.positions[s.triangles[i][c]].cast<double>();
    const Vec3d cross = (f.p[1] - f.p[0]).cross(f.p[2] - f.p[0]);
    f.area = 0.5 * cross.norm();
    if (!(f.area > 0) || !((f.p[1] - f.p[0]).norm() > 0)) return std::nullopt;
    f.n = cross.normalized();
    f.u = (f.p[1] - f.p[0]).normalized();
    f.v = f.n.cross(f.u);
    for (int c = 0; c < 3; ++c) f.q[c] = f.to2(f.p[c]);
    for (int e = 0; e < 3; ++e) {
        const Vec2 d = f.q[(e + 1) % 3] - f.q[e];
        f.len[e] = d.norm();
        f.dir[e] = d / f.len[e];
    }
    return f;
}

/// Where a cut's end lies on the triangle it cuts.
struct End {
    int corner = -1;  ///< 0..2 when at a corner
    int edge = -1;    ///< 0..2 when on an edge (not at a corner); t along it from corner `edge`
    double t = 0;
    Vec2 q;  ///< 2D position (for interior ends, and before snapping)
};

struct Cut {
    End a, b;
};

/// A point or contact interval registered on an edge of a surface, in the edge's canonical
/// direction (smaller vertex index to larger).
struct EdgeMark {
    std::uint64_t key;
    double t0, t1;  ///< a point: t0 == t1; an interval otherwise
};

struct CoplanarWith {
    std::uint32_t other;  ///< global triangle index
    bool same;            ///< same orientation (a duplicate) rather than face to face
};

/// What one triangle learns from its candidate partners.
struct PairResult {
    std::vector<Cut> cuts;
    std::vector<EdgeMark> marks;
    std::vector<CoplanarWith> coplanar;
    std::vector<std::uint32_t> contacts;  ///< partners that touched it
    std::vector<std::uint32_t> near;      ///< partners close in front whose outline cut it
};

class Contacts {
public:
    Contacts(std::vector<ContactSurface>& surfaces, double eps, double near)
        : m_surfaces(surfaces), m_eps(eps), m_near(std::max(near, 0.0)) {
        for (std::uint32_t s = 0; s < surfaces.size(); ++s) {
            m_first.push_back(static_cast<std::uint32_t>(m_frames.size()));
            for (std::uint32_t i = 0; i < surfaces[s].triangles.size(); ++i) {
                m_frames.push_back(make_frame(surfaces[s], s, i));
            }
        }
        m_first.push_back(static_cast<std::uint32_t>(m_frames.size()));
        find_flat_edges();
    }

    std::vector<std::pair<std::uint32_t, std::uint32_t>> candidate_pairs() const {
        using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t>;
        std::vector<Box> boxes;
        // Grown by half the near distance each, so pairs that far apart meet too.
        const double grow = std::max(m_eps, 0.5 * m_near);
        for (std::uint32_t g = 0; g < m_frames.size(); ++g) {
            if (!m_frames[g]) continue;
            double lo[3], hi[3];
            for (int k = 0; k < 3; ++k) {
                lo[k] =
                    std::min({m_frames[g]->p[0][k], m_frames[g]->p[1][k], m_frames[g]->p[2][k]}) -
                    grow;
                hi[k] =
                    std::max({m_frames[g]->p[0][k], m_frames[g]->p[1][k], m_frames[g]->p[2][k]}) +
                    grow;
            }
            boxes.emplace_back(lo, hi, g);
        }
        std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
        CGAL::box_self_intersection_d<CGAL::Sequential_tag>(
            boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
                const std::uint32_t x = std::min(a.info(), b.info());
                const std::uint32_t y = std::max(a.info(), b.info());
                if (!neighbours(x, y)) pairs.emplace_back(x, y);
            });
        std::sort(pairs.begin(), pairs.end());
        return pairs;
    }

    /// Cuts, edge marks and coplanar partners of triangle `t` from partner `o`.
    void meet(std::uint32_t t, std::uint32_t o, PairResult& out) const {
        const Frame& T = *m_frames[t];
        const Frame& U = *m_frames[o];
        std::array<double, 3> d{};
        int pos = 0, neg = 0;
        for (int c = 0; c < 3; ++c) {
            d[c] = (U.p[c] - T.p[0]).dot(T.n);
            if (std::abs(d[c]) <= m_eps) d[c] = 0;
            pos += d[c] > 0;
            neg += d[c] < 0;
        }
        const std::size_t before = out.cuts.size() + out.marks.size();
        if (pos == 3) {
            // U floats in front of T: when close and about parallel, its outline projected on
            // T is where its shadow edge falls, sharper than a patch can follow.
            if (m_near > 0 && std::max({d[0], d[1], d[2]}) <= m_near &&
                std::abs(T.n.dot(U.n)) >= k_near_parallel) {
                add_outline(T, U, out);
                if (out.cuts.size() + out.marks.size() > before) out.near.push_back(o);
            }
            return;
        }
        if (neg == 3) return;
        if (pos == 0 && neg == 0) {
            if (!overlaps(T, U)) return;
            out.coplanar.push_back({o, T.n.dot(U.n) > 0});
            add_outline(T, U, out);
            out.contacts.push_back(o);
            return;
        }
        // The segment of U on T's plane: corners on it and crossings of its edges.
        std::vector<Vec3d> on;
        for (int c = 0; c < 3; ++c) {
            if (d[c] == 0) on.push_back(U.p[c]);
            const int k = (c + 1) % 3;
            if ((d[c] > 0 && d[k] < 0) || (d[c] < 0 && d[k] > 0)) {
                on.push_back(U.p[c] + (d[c] / (d[c] - d[k])) * (U.p[k] - U.p[c]));
            }
        }
        if (on.size() < 2) return;
        add_segment(T, T.to2(on[0]), T.to2(on[1]), out);
        if (out.cuts.size() + out.marks.size() > before) out.contacts.push_back(o);
    }

    const std::optional<Frame>& frame(std::uint32_t g) const { return m_frames[g]; }
    std::uint32_t global(std::uint32_t surface, std::uint32_t i) const {
        return m_first[surface] + i;
    }
    std::size_t size() const { return m_frames.size(); }
    double eps() const { return m_eps; }

private:
    /// U's edges on T's plane (projected along T's normal), clipped to T, as cut lines; not an
    /// edge inside a flat part of U's surface (a quad's diagonal), which is no outline.
    void add_outline(const Frame& T, const Frame& U, PairResult& out) const {
        const auto& tu = m_surfaces[U.surface].triangles[U.index];
        for (int e = 0; e < 3; ++e) {
            if (m_flat_edges[U.surface].count(edge_key(tu[e], tu[(e + 1) % 3]))) continue;
            add_segment(T, T.to2(U.p[e]), T.to2(U.p[(e + 1) % 3]), out);
        }
    }

    /// Two triangles of one surface sharing an edge are neighbours, not a contact, unless they
    /// are coplanar (a lintel's end against the wall beside the door shares the top edge and
    /// overlaps it face to face; flat neighbours do not overlap and cost one overlap test).
    bool neighbours(std::uint32_t a, std::uint32_t b) const {
        const Frame& A = *m_frames[a];
        const Frame& B = *m_frames[b];
        if (A.surface != B.surface) return false;
        const auto& ta = m_surfaces[A.surface].triangles[A.index];
        const auto& tb = m_surfaces[B.surface].triangles[B.index];
        int shared = 0;
        for (const auto x : ta) shared += std::count(tb.begin(), tb.end(), x) > 0;
        if (shared < 2) return false;
        for (const Vec3d& p : B.p) {
            if (std::abs((p - A.p[0]).dot(A.n)) > m_eps) return true;
        }
        return false;
    }

    /// Coplanar U overlaps T in an area (not just along an edge or at a point): U clipped to T
    /// shrunk by the tolerance keeps some area.
    bool overlaps(const Frame& T, const Frame& U) const {
        std::vector<Vec2> poly = {T.to2(U.p[0]), T.to2(U.p[1]), T.to2(U.p[2])};
        for (int e = 0; e < 3 && !poly.empty(); ++e) {
            std::vector<Vec2> next;
            for (std::size_t i = 0; i < poly.size(); ++i) {
                const Vec2& a = poly[i];
                const Vec2& b = poly[(i + 1) % poly.size()];
                const double fa = T.side(e, a) - m_eps, fb = T.side(e, b) - m_eps;
                if (fa >= 0) next.push_back(a);
                if ((fa >= 0) != (fb >= 0)) next.push_back(a + (fa / (fa - fb)) * (b - a));
            }
            poly = std::move(next);
        }
        double area2 = 0;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            area2 += cross2(poly[i], poly[(i + 1) % poly.size()]);
        }
        return std::abs(area2) > m_eps * m_eps;
    }

    /// Clips segment (a, b) to T grown by the tolerance, and files it as a cut, or as a contact
    /// interval when it runs along one of T's edges.
    void add_segment(const Frame& T, Vec2 a, Vec2 b, PairResult& out) const {
        double t0 = 0, t1 = 1;
        for (int e = 0; e < 3; ++e) {
            const double fa = T.side(e, a) + m_eps, fb = T.side(e, b) + m_eps;
            if (fa < 0 && fb < 0) return;
            if (fa < 0) t0 = std::max(t0, fa / (fa - fb));
            if (fb < 0) t1 = std::min(t1, fa / (fa - fb));
        }
        if (t1 <= t0) return;
        // Where the segment crosses T's edges, end it on the edge itself (clipping to T as it
        // is), not on the grown edge: snapping that end back across would slide it along the
        // edge by the tolerance over the tangent of the crossing angle.
        double s0 = t0, s1 = t1;
        for (int e = 0; e < 3; ++e) {
            const double fa = T.side(e, a), fb = T.side(e, b);
            if (std::abs(fa - fb) <= m_eps) continue;  // about parallel: the grown clip stands
            const double t = fa / (fa - fb);
            if (fa < 0 && fb > 0) s0 = std::max(s0, t);
            if (fa > 0 && fb < 0) s1 = std::min(s1, t);
        }
        if (s1 > s0) {
            t0 = s0;
            t1 = s1;
        }
        const Vec2 p = a + t0 * (b - a), q = a + t1 * (b - a);
        if ((q - p).norm() <= m_eps) return;
        End ea = locate(T, p), eb = locate(T, q);
        // A line through a corner of T, outside T but within the tolerance of the corner, leaves
        // a stub near the corner: no cut.
        if ((ea.q - eb.q).norm() <= k_corner_snap * m_eps) return;
        const auto& tri = m_surfaces[T.surface].triangles[T.index];
        for (int e = 0; e < 3; ++e) {
            if (std::abs(T.side(e, p)) <= m_eps && std::abs(T.side(e, q)) <= m_eps) {
                // Along edge e: a contact interval there, not a cut.
                const double s0 = std::clamp((p - T.q[e]).dot(T.dir[e]) / T.len[e], 0.0, 1.0);
                const double s1 = std::clamp((q - T.q[e]).dot(T.dir[e]) / T.len[e], 0.0, 1.0);
                const std::uint32_t from = tri[e], to = tri[(e + 1) % 3];
                const bool forward = from < to;
                const double c0 = forward ? s0 : 1 - s0, c1 = forward ? s1 : 1 - s1;
                out.marks.push_back({edge_key(from, to), std::min(c0, c1), std::max(c0, c1)});
                return;
            }
        }
        for (const End* end : {&ea, &eb}) {
            if (end->edge < 0) continue;
            const std::uint32_t from = tri[end->edge], to = tri[(end->edge + 1) % 3];
            const double c = from < to ? end->t : 1 - end->t;
            out.marks.push_back({edge_key(from, to), c, c});
        }
        out.cuts.push_back({ea, eb});
    }

    /// Snaps a 2D point of T to a corner or an edge when within the tolerance.
    End locate(const Frame& T, const Vec2& x) const {
        End end;
        end.q = x;
        for (int c = 0; c < 3; ++c) {
            if ((x - T.q[c]).norm() <= k_corner_snap * m_eps) {
                end.corner = c;
                end.q = T.q[c];
                return end;
            }
        }
        for (int e = 0; e < 3; ++e) {
            if (std::abs(T.side(e, x)) > m_eps) continue;
            const double t = (x - T.q[e]).dot(T.dir[e]) / T.len[e];
            if (t * T.len[e] <= m_eps) {
                end.corner = e;
                end.q = T.q[e];
            } else if ((1 - t) * T.len[e] <= m_eps) {
                end.corner = (e + 1) % 3;
                end.q = T.q[(e + 1) % 3];
            } else {
                end.edge = e;
                end.t = t;
                end.q = T.q[e] + t * T.len[e] * T.dir[e];
            }
            return end;
        }
        return end;
    }

    std::vector<ContactSurface>& m_surfaces;
    double m_eps;
    double m_near;
    std::vector<std::optional<Frame>> m_frames;
    std::vector<std::uint32_t> m_first;  // global index of each surface's first triangle
    /// Per surface: edges shared by exactly two of its triangles lying in one plane.
    std::vector<std::unordered_set<std::uint64_t>> m_flat_edges;

    void find_flat_edges() {
        m_flat_edges.resize(m_surfaces.size());
        for (std::uint32_t s = 0; s < m_surfaces.size(); ++s) {
            std::vector<std::pair<std::uint64_t, std::uint32_t>> uses;
            const auto& tris = m_surfaces[s].triangles;
            for (std::uint32_t i = 0; i < tris.size(); ++i) {
                for (int c = 0; c < 3; ++c)
                    uses.emplace_back(edge_key(tris[i][c], tris[i][(c + 1) % 3]), i);
            }
            std::sort(uses.begin(), uses.end());
            for (std::size_t i = 0; i + 1 < uses.size(); ++i) {
                if (uses[i].first != uses[i + 1].first) continue;
                const bool pair = (i + 2 >= uses.size() || uses[i + 2].first != uses[i].first) &&
                                  (i == 0 || uses[i - 1].first != uses[i].first);
                if (!pair) continue;
                const auto& a = m_frames[m_first[s] + uses[i].second];
                const auto& b = m_frames[m_first[s] + uses[i + 1].second];
                if (!a || !b || a->n.dot(b->n) < 1 - 1e-9) continue;
                bool flat = true;
                for (const Vec3d& p : b->p)
                    flat = flat && std::abs((p - a->p[0]).dot(a->n)) <= m_eps;
                if (flat) m_flat_edges[s].insert(uses[i].first);
            }
        }
    }
};

/// Points and contact intervals on the edges of one surface, merged from every triangle.
struct EdgeTable {
    struct Entry {
        std::vector<double> points;  ///< canonical t in (0, 1), sorted, merged
        std::vector<std::pair<double, double>> intervals;
    };
    std::unordered_map<std::uint64_t, Entry> edges;
};

/// Ray parity inside tests for the closed shells: the edge-connected parts of each surface
/// (two boxes of one object that cross are two shells) whose every edge is used by an even
/// number of their triangles, and the open shells that a plane closes (sealed).
class Solids {
public:
    using Triangle = Kernel::Triangle_3;
    using Iterator = std::vector<Triangle>::const_iterator;
    using Tree =
        CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_triangle_primitive<Kernel, Iterator>>>;

    Solids(const std::vector<ContactSurface>& surfaces, double eps)
        : m_eps(eps), m_shell_of(surfaces.size()) {
        for (std::size_t s = 0; s < surfaces.size(); ++s) add_shells(surfaces[s], s);
    }

    std::size_t size() const { return m_solids.size(); }
    /// The closed shell triangle i of surface s belongs to, or -1.
    std::int64_t shell_of(std::size_t s, std::size_t i) const { return m_shell_of[s][i]; }

    /// True when both sides of a surface point x with unit normal n are inside closed shell k:
    /// x + delta n and x - delta n both are. A point on the shell's own boundary has one side out.
    /// For a sealed shell (an open shell standing on a plane): x lies in the sealing plane,
    /// under the shell. The closed-shell case needs both sides inside.
    bool buried(std::size_t k, const Vec3d& x, const Vec3d& n, double delta) const {
        const Solid& solid = *m_solids[k];
        if (x.x() < solid.box.xmin() - delta || x.x() > solid.box.xmax() + delta ||
            x.y() < solid.box.ymin() - delta || x.y() > solid.box.ymax() + delta ||
            x.z() < solid.box.zmin() - delta || x.z() > solid.box.zmax() + delta) {
            return false;
        }
        if (solid.seal) {
            const auto& [m, offset] = *solid.seal;
            if (std::abs(std::abs(n.dot(m)) - 1) > 1e-6 || std::abs(m.dot(x) - offset) > m_eps) {
                return false;
            }
            return inside(solid, x + delta * m);
        }
        return inside(solid, x + delta * n) && inside(solid, x - delta * n);
    }

private:
    struct Solid {
        std::vector<Triangle> triangles;
        CGAL::Bbox_3 box;
        Tree tree;
        std::optional<std::pair<Vec3d, double>> seal;  ///< open shell closed by this plane
    };

    void add_shells(const ContactSurface& surface, std::size_t s) {
        const std::size_t n = surface.triangles.size();
        m_shell_of[s].assign(n, -1);
        // Union-find over triangles joined across shared edges.
        std::vector<std::uint32_t> parent(n);
        for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
        const auto find = [&](std::uint32_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        std::vector<std::pair<std::uint64_t, std::uint32_t>> uses;
        uses.reserve(3 * n);
        for (std::uint32_t i = 0; i < n; ++i) {
            const auto& t = surface.triangles[i];
            for (int c = 0; c < 3; ++c) uses.emplace_back(edge_key(t[c], t[(c + 1) % 3]), i);
        }
        std::sort(uses.begin(), uses.end());
        std::vector<char> open(n, 0);
        for (std::size_t i = 0; i < uses.size();) {
            std::size_t j = i;
            while (j < uses.size() && uses[j].first == uses[i].first) ++j;
            for (std::size_t k = i + 1; k < j; ++k) {
                const std::uint32_t a = find(uses[i].second), b = find(uses[k].second);
                parent[std::max(a, b)] = std::min(a, b);
            }
            if ((j - i) % 2 != 0) open[uses[i].second] = 1;
            i = j;
        }
        std::vector<char> shell_open(n, 0);
        for (std::uint32_t i = 0; i < n; ++i) shell_open[find(i)] |= open[i];
        // Open shells whose open edges all lie in one plane, the shell on one side of it (a
        // Cornell block without its bottom): that plane closes them.
        std::map<std::uint32_t, std::vector<std::uint32_t>> rims, all;
        for (std::size_t i = 0; i < uses.size();) {
            std::size_t j = i;
            while (j < uses.size() && uses[j].first == uses[i].first) ++j;
            if ((j - i) % 2 != 0) {
                auto& rim = rims[find(uses[i].second)];
                rim.push_back(std::uint32_t(uses[i].first >> 32));
                rim.push_back(std::uint32_t(uses[i].first & 0xffffffffu));
            }
            i = j;
        }
        std::map<std::uint32_t, std::optional<std::pair<Vec3d, double>>> seal;
        for (std::uint32_t i = 0; i < n; ++i) {
            if (!shell_open[find(i)]) continue;
            for (const auto v : surface.triangles[i]) all[find(i)].push_back(v);
        }
        for (const auto& [root, rim] : rims) {
            seal[root] = sealing_plane(surface.positions, rim, all[root]);
        }
        std::map<std::uint32_t, std::size_t> index;  // root -> solid, in triangle order
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t root = find(i);
            if (shell_open[root] && !seal[root]) continue;
            auto [it, inserted] = index.try_emplace(root, m_solids.size());
            if (inserted) {
                m_solids.push_back(std::make_unique<Solid>());
                if (shell_open[root]) m_solids.back()->seal = seal[root];
            }
            Solid& solid = *m_solids[it->second];
            const auto point = [&](std::uint32_t v) {
                const Point3& p = surface.positions[v];
                return Kernel::Point_3(p.x(), p.y(), p.z());
            };
            const auto& t = surface.triangles[i];
            solid.triangles.emplace_back(point(t[0]), point(t[1]), point(t[2]));
            solid.box += solid.triangles.back().bbox();
            m_shell_of[s][i] = std::int64_t(it->second);
        }
        for (const auto& [root, k] : index) {
            Solid& solid = *m_solids[k];
            if (solid.triangles.size() < 4) continue;  // (a closed shell has at least four)
            solid.tree.insert(solid.triangles.cbegin(), solid.triangles.cend());
            solid.tree.build();
        }
    }

    /// The plane (unit normal towards the shell, offset) that closes an open shell: its open
    /// edges' points `rim` all within the tolerance of it, every point of the shell on one side.
    std::optional<std::pair<Vec3d, double>> sealing_plane(const std::vector<Point3>& positions,
                                                          const std::vector<std::uint32_t>& rim,
                                                          const std::vector<std::uint32_t>& all) {
        const auto at = [&](std::uint32_t v) { return positions[v].cast<double>(); };
        const Vec3d p0 = at(rim[0]);
        Vec3d p1 = p0, p2 = p0;
        for (const auto v : rim) {
            if ((at(v) - p0).norm() > (p1 - p0).norm()) p1 = at(v);
        }
        const Vec3d axis = (p1 - p0).normalized();
        double best = 0;
        for (const auto v : rim) {
            const double d = (at(v) - p0 - (at(v) - p0).dot(axis) * axis).norm();
            if (d > best) {
                best = d;
                p2 = at(v);
            }
        }
        if (!(best > 10 * m_eps)) return std::nullopt;
        Vec3d m = (p1 - p0).cross(p2 - p0).normalized();
        for (const auto v : rim) {
            if (std::abs((at(v) - p0).dot(m)) > m_eps) return std::nullopt;
        }
        double lo = 0, hi = 0;
        for (const auto v : all) {
            lo = std::min(lo, (at(v) - p0).dot(m));
            hi = std::max(hi, (at(v) - p0).dot(m));
        }
        if ((lo < -m_eps && hi > m_eps) || hi - lo <= m_eps) return std::nullopt;  // (or flat)
        if (lo < -m_eps) m = -m;
        return std::make_pair(m, m.dot(p0));
    }

    /// Ray parity, the majority of three rays; for a sealed shell only rays leaving its plane
    /// towards the shell, which never cross the (missing) face in that plane.
    static bool inside(const Solid& solid, const Vec3d& x) {
        if (solid.triangles.size() < 4) return false;
        // Directions with no simple ratio to the axes, so rays rarely graze an edge.
        static const std::array<Vec3d, 3> dirs = {Vec3d(0.5773, 0.6181, 0.5335),
                                                  Vec3d(-0.7071, 0.3183, -0.6314),
                                                  Vec3d(0.2718, -0.9142, 0.3010)};
        const Kernel::Point_3 origin(x.x(), x.y(), x.z());
        int odd = 0;
        for (int k = 0; k < 3; ++k) {
            Vec3d d = dirs[k];
            if (solid.seal && d.dot(solid.seal->first) < 0) {
                d -= 2 * d.dot(solid.seal->first) * solid.seal->first;  // mirrored
            }
            const Kernel::Ray_3 ray(origin, Kernel::Vector_3(d.x(), d.y(), d.z()));
            odd += solid.tree.number_of_intersected_primitives(ray) % 2;
            if (k == 1 && odd != 1) break;  // two agree
        }
        return odd >= 2;
    }

    double m_eps;
    std::vector<std::unique_ptr<Solid>> m_solids;
    std::vector<std::vector<std::int64_t>> m_shell_of;  // per surface, per triangle
};

/// One output triangle of an input triangle: 3D corners (double) and contact-edge bits.
struct Piece {
    std::array<Vec3d, 3> p;
    std::array<std::int64_t, 3> vertex;  ///< input vertex index, or -1 for a new point
    std::uint8_t contact_edges = 0;
    bool hidden = false;
    enum class Why { none, face_to_face, duplicate, inside } why = Why::none;
};

/// Index of a triangulation vertex into the split's point list; -1 for a crossing of two cuts
/// that the triangulation made.
struct PointIndex {
    int index = -1;
};
// Exact constructions for the split: crossings of cut lines are exact, so the triangulation
// never disagrees with itself about a point on a constraint (with inexact crossings it did:
// a constraint along a wall's head came out as a different edge).
using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<PointIndex, ExactKernel>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<ExactKernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<ExactKernel, Tds, CGAL::Exact_intersections_tag>;

bool in_intervals(const std::vector<std::pair<double, double>>& intervals, double t) {
    for (const auto& [a, b] : intervals) {
        if (t >= a && t <= b) return true;
    }
    return false;
}

/// Distance from x to segment (a, b), 2D.
double segment_distance(const Vec2& x, const Vec2& a, const Vec2& b) {
    const Vec2 d = b - a;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (x - (a + t * d)).norm();
}

/// Adds interior Steiner points on a triangular lattice of the given spacing to a cut
/// triangle, a third of the spacing clear of its edges and cut lines, so the triangulation's
/// pieces are well shaped at about the patch size rather than wedges between far corners.
template <typename Local>
void add_steiner_grid(const Frame& T, double spacing,
                      const std::vector<std::pair<int, int>>& segments,
                      std::vector<Local>& points) {
    const double clear = spacing / 3;
    Eigen::AlignedBox2d box;
    for (const Vec2& q : T.q) box.extend(q);
    const double row = spacing * std::sqrt(3.0) / 2;
    const std::size_t existing = points.size();
    for (int j = 1; box.min().y() + j * row < box.max().y(); ++j) {
        const double y = box.min().y() + j * row;
        const double shift = (j % 2) * 0.5 * spacing;
        for (int i = 0; box.min().x() + shift + i * spacing < box.max().x(); ++i) {
            const Vec2 x(box.min().x() + shift + i * spacing, y);
            if (T.inside_margin(x) < clear) continue;
            bool far = true;
            for (std::size_t k = 0; k < segments.size() && far; ++k) {
                far = segment_distance(x, points[segments[k].first].q,
                                       points[segments[k].second].q) >= clear;
            }
            for (std::size_t k = 3; k < existing && far; ++k)
                far = (points[k].q - x).norm() >= clear;
            if (far) points.push_back({T.to3(x), x, -1});
        }
    }
}

/// Splits triangle T along its cuts and the points on its edges (constrained Delaunay
/// triangulation in T's plane); returns the pieces inside T.
std::vector<Piece> split(const Frame& T, const std::array<std::uint32_t, 3>& tri,
                         const std::vector<Point3>& positions, const std::vector<Cut>& cuts,
                         const EdgeTable& table, double eps, double spacing) {
    struct Local {
        Vec3d p;
        Vec2 q;
        std::int64_t vertex;
    };
    std::vector<Local> points;
    for (int c = 0; c < 3; ++c) points.push_back({T.p[c], T.q[c], tri[c]});
    // Boundary: per edge, the chain of points from corner e to e + 1 with their T-parameters.
    std::array<std::vector<std::pair<double, int>>, 3> chain;
    std::array<const EdgeTable::Entry*, 3> entry{};
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t from = tri[e], to = tri[(e + 1) % 3];
        const bool forward = from < to;
        chain[e].push_back({0.0, e});
        const auto it = table.edges.find(edge_key(from, to));
        if (it != table.edges.end()) {
            entry[e] = &it->second;
            const Vec3d lo = positions[std::min(from, to)].cast<double>();
            const Vec3d hi = positions[std::max(from, to)].cast<double>();
            for (const double c : it->second.points) {
                // The canonical point, so the triangle across this edge gets the same floats.
                const Vec3d p = (lo + c * (hi - lo)).cast<float>().cast<double>();
                // In 2D on T's edge itself, so the chain is straight up to double rounding
                // (the float point would bulge off it and leave slivers along the edge).
                const double t = forward ? c : 1 - c;
                points.push_back({p, T.q[e] + t * (T.q[(e + 1) % 3] - T.q[e]), -1});
                chain[e].push_back({t, int(points.size()) - 1});
            }
        }
        chain[e].push_back({1.0, (e + 1) % 3});
        std::sort(chain[e].begin(), chain[e].end());
    }
    const auto on_edge = [&](int e, double t) {
        int best = chain[e].front().second;
        double best_d = 2;
        for (const auto& [s, i] : chain[e]) {
            if (std::abs(s - t) < best_d) {
                best_d = std::abs(s - t);
                best = i;
            }
        }
        return best;
    };
    const std::size_t boundary_points = points.size();
    const auto end_point = [&](const End& end) {
        if (end.corner >= 0) return end.corner;
        if (end.edge >= 0) return on_edge(end.edge, end.t);
        for (std::size_t i = boundary_points; i < points.size(); ++i) {
            if ((points[i].q - end.q).norm() <= eps) return int(i);
        }
        points.push_back({T.to3(end.q), end.q, -1});
        return int(points.size()) - 1;
    };
    std::vector<std::pair<int, int>> segments;
    for (const Cut& cut : cuts) {
        const int a = end_point(cut.a), b = end_point(cut.b);
        if (a != b) segments.emplace_back(std::min(a, b), std::max(a, b));
    }
    std::sort(segments.begin(), segments.end());
    segments.erase(std::unique(segments.begin(), segments.end()), segments.end());
    if (spacing > 0 && !cuts.empty()) add_steiner_grid(T, spacing, segments, points);

    Cdt cdt;
    std::vector<Cdt::Vertex_handle> handles;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto vh = cdt.insert(ExactKernel::Point_2(points[i].q.x(), points[i].q.y()));
        // Points that land on one vertex (equal in double) keep the first one's index.
        if (vh->info().index < 0) vh->info().index = int(i);
        handles.push_back(vh);
    }
    for (int e = 0; e < 3; ++e) {
        for (std::size_t k = 0; k + 1 < chain[e].size(); ++k) {
            const auto a = handles[chain[e][k].second], b = handles[chain[e][k + 1].second];
            if (a != b) cdt.insert_constraint(a, b);
        }
    }
    for (const auto& [a, b] : segments) {
        if (handles[a] != handles[b]) cdt.insert_constraint(handles[a], handles[b]);
    }

    const auto boundary_contact = [&](const Vec2& mid) {
        for (int e = 0; e < 3; ++e) {
            if (std::abs(T.side(e, mid)) > 0.5 * eps) continue;
            if (!entry[e]) return false;
            const double t = (mid - T.q[e]).dot(T.dir[e]) / T.len[e];
            const bool forward = tri[e] < tri[(e + 1) % 3];
            return in_intervals(entry[e]->intervals, forward ? t : 1 - t);
        }
        return true;  // inside T: a cut
    };
    std::vector<Piece> pieces;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        std::array<Vec2, 3> q;
        for (int k = 0; k < 3; ++k) {
            q[k] = {CGAL::to_double(f->vertex(k)->point().x()),
                    CGAL::to_double(f->vertex(k)->point().y())};
        }
        if (T.inside_margin((q[0] + q[1] + q[2]) / 3.0) <= 0) continue;
        // Drop slivers thinner than a thousandth of the tolerance (rounding along a straight
        // chain of edge points): the crack they leave is narrower still.
        const double longest =
            std::max({(q[1] - q[0]).norm(), (q[2] - q[1]).norm(), (q[0] - q[2]).norm()});
        if (!(cross2(q[1] - q[0], q[2] - q[0]) > 1e-3 * eps * longest)) continue;
        Piece piece;
        for (int k = 0; k < 3; ++k) {
            auto vh = f->vertex(k);
            if (vh->info().index < 0) {
                // A crossing of two cuts, made by the triangulation.
                points.push_back({T.to3(q[k]), q[k], -1});
                vh->info().index = int(points.size()) - 1;
            }
            piece.p[k] = points[vh->info().index].p;
            piece.vertex[k] = points[vh->info().index].vertex;
        }
        for (int k = 0; k < 3; ++k) {
            // CGAL's edge i is opposite vertex i: corners (i + 1, i + 2) = our edge c = i + 1.
            if (!f->is_constrained(k)) continue;
            const Vec2 mid = 0.5 * (q[(k + 1) % 3] + q[(k + 2) % 3]);
            if (boundary_contact(mid)) piece.contact_edges |= std::uint8_t(1u << ((k + 1) % 3));
        }
        pieces.push_back(piece);
    }
    return pieces;
}

/// Hidden test of one piece of T, by its centroid.
void classify(const Frame& T, const Contacts& contacts, const PairResult& pairs,
              const Solids& solids, Piece& piece) {
    const Vec3d c = (piece.p[0] + piece.p[1] + piece.p[2]) / 3.0;
    const std::uint32_t self = contacts.global(T.surface, T.index);
    for (const CoplanarWith& w : pairs.coplanar) {
        const Frame& U = *contacts.frame(w.other);
        if (!(U.inside_margin(U.to2(c)) > -1e-3 * contacts.eps())) continue;  // (on a diagonal too)
        if (!w.same) {
            piece.hidden = true;
            piece.why = Piece::Why::face_to_face;
        } else if (w.other < self && !piece.hidden) {
            piece.hidden = true;
            piece.why = Piece::Why::duplicate;
        }
    }
    if (piece.hidden) return;
    // Inside a closed shell other than its own (of any surface, its own included: two boxes of
    // one object pushed into each other). Shells it lies on are skipped: one side is out.
    const std::int64_t own = solids.shell_of(T.surface, T.index);
    std::vector<std::int64_t> on_shell;
    for (const CoplanarWith& w : pairs.coplanar) {
        const Frame& U = *contacts.frame(w.other);
        if (U.inside_margin(U.to2(c)) > -1e-3 * contacts.eps())
            on_shell.push_back(solids.shell_of(U.surface, U.index));
    }
    for (std::size_t k = 0; k < solids.size(); ++k) {
        if (std::int64_t(k) == own ||
            std::count(on_shell.begin(), on_shell.end(), std::int64_t(k))) {
            continue;
        }
        if (solids.buried(k, c, T.n, 4 * contacts.eps())) {
            piece.hidden = true;
            piece.why = Piece::Why::inside;
            return;
        }
    }
}

double surfaces_diagonal(const std::vector<ContactSurface>& surfaces) {
    Eigen::AlignedBox3d box;
    for (const ContactSurface& s : surfaces) {
        for (const auto& t : s.triangles) {
            for (const auto i : t) box.extend(s.positions[i].cast<double>());
        }
    }
    return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

}  // namespace

ContactReport resolve_contacts(std::vector<ContactSurface>& surfaces,
                               const ContactOptions& options) {
    ContactReport report;
    for (ContactSurface& s : surfaces) s.contact_edges.assign(s.triangles.size(), 0);
    if (!options.enabled) return report;
    report.enabled = true;
    const double eps = options.tolerance > 0
                           ? options.tolerance
                           : k_contact_relative_tolerance * surfaces_diagonal(surfaces);
    report.tolerance = eps;
    if (!(eps > 0)) return report;
    const double spacing = options.steiner_spacing > 0 ? options.steiner_spacing : 0.0;

    const Contacts contacts(surfaces, eps, options.near_distance);
    const auto pairs = contacts.candidate_pairs();
    report.candidate_pairs = pairs.size();
    std::vector<std::vector<std::uint32_t>> partners(contacts.size());
    for (const auto& [a, b] : pairs) {
        partners[a].push_back(b);
        partners[b].push_back(a);
    }

    // Pass 1: what each triangle learns from its partners (independent per triangle).
    std::vector<PairResult> results(contacts.size());
    tbb::parallel_for(std::size_t(0), contacts.size(), [&](std::size_t g) {
        if (!contacts.frame(g)) return;
        for (const std::uint32_t o : partners[g]) contacts.meet(std::uint32_t(g), o, results[g]);
    });
    std::vector<std::pair<std::uint32_t, std::uint32_t>> touching;
    for (std::uint32_t g = 0; g < results.size(); ++g) {
        for (const std::uint32_t o : results[g].contacts)
            touching.emplace_back(std::min(g, o), std::max(g, o));
    }
    std::sort(touching.begin(), touching.end());
    report.contact_pairs = std::unique(touching.begin(), touching.end()) - touching.begin();
    report.near_distance = options.near_distance > 0 ? options.near_distance : 0.0;
    for (const PairResult& r : results) report.near_pairs += r.near.size();

    // Edge points and intervals, merged per surface edge in triangle order (deterministic).
    std::vector<EdgeTable> tables(surfaces.size());
    for (std::uint32_t g = 0; g < results.size(); ++g) {
        if (!contacts.frame(g)) continue;
        EdgeTable& table = tables[contacts.frame(g)->surface];
        for (const EdgeMark& m : results[g].marks) {
            auto& entry = table.edges[m.key];
            if (m.t0 == m.t1) {
                entry.points.push_back(m.t0);
            } else {
                entry.intervals.emplace_back(m.t0, m.t1);
                entry.points.push_back(m.t0);
                entry.points.push_back(m.t1);
            }
        }
    }
    // Steiner points at the spacing on the edges of cut triangles, so pieces are not long
    // wedges from a far corner to a contact line (the points are canonical: the triangle across
    // gets them too).
    std::vector<std::map<std::uint64_t, std::vector<double>>> steiner(surfaces.size());
    if (spacing > 0) {
        for (std::uint32_t g = 0; g < results.size(); ++g) {
            if (!contacts.frame(g) || results[g].cuts.empty()) continue;
            const Frame& T = *contacts.frame(g);
            const auto& tri = surfaces[T.surface].triangles[T.index];
            for (int e = 0; e < 3; ++e) {
                const std::uint64_t key = edge_key(tri[e], tri[(e + 1) % 3]);
                const int n = int(std::ceil(T.len[e] / spacing - 1e-9));
                if (n < 2 || steiner[T.surface].count(key)) continue;
                auto& points = steiner[T.surface][key];
                for (int k = 1; k < n; ++k) points.push_back(double(k) / n);
                tables[T.surface].edges[key];  // (the entry exists from here on)
            }
        }
    }
    for (std::size_t s = 0; s < surfaces.size(); ++s) {
        for (auto& [key, entry] : tables[s].edges) {
            const Vec3d a = surfaces[s].positions[key >> 32].cast<double>();
            const Vec3d b = surfaces[s].positions[key & 0xffffffffu].cast<double>();
            const double tol = eps / (b - a).norm();
            std::sort(entry.points.begin(), entry.points.end());
            std::vector<double> merged;
            for (const double t : entry.points) {
                if (t <= tol || t >= 1 - tol) continue;
                if (merged.empty() || t - merged.back() > tol) merged.push_back(t);
            }
            // Steiner points a quarter spacing clear of the contact points and the corners.
            const auto it = steiner[s].find(key);
            if (it != steiner[s].end()) {
                const double clear = 0.25 * spacing / (b - a).norm();
                std::vector<double> extra;
                for (const double t : it->second) {
                    bool far = t > clear && t < 1 - clear;
                    for (const double c : merged) far = far && std::abs(t - c) > clear;
                    if (far) extra.push_back(t);
                }
                merged.insert(merged.end(), extra.begin(), extra.end());
                std::sort(merged.begin(), merged.end());
            }
            entry.points = std::move(merged);
            for (auto& [a0, a1] : entry.intervals) {
                a0 -= tol;
                a1 += tol;
            }
        }
    }

    // Pass 2: split and classify each triangle (independent per triangle).
    const Solids solids(surfaces, eps);
    std::vector<std::vector<Piece>> pieces(contacts.size());
    tbb::parallel_for(std::size_t(0), contacts.size(), [&](std::size_t g) {
        const auto& frame = contacts.frame(g);
        if (!frame) return;
        const ContactSurface& s = surfaces[frame->surface];
        const auto& tri = s.triangles[frame->index];
        bool marked = !results[g].cuts.empty();
        for (int e = 0; e < 3 && !marked; ++e) {
            marked = tables[frame->surface].edges.count(edge_key(tri[e], tri[(e + 1) % 3])) > 0;
        }
        if (marked) {
            pieces[g] = split(*frame, tri, s.positions, results[g].cuts, tables[frame->surface],
                              eps, spacing);
        }
        if (pieces[g].empty()) {
            Piece whole;
            for (int c = 0; c < 3; ++c) {
                whole.p[c] = frame->p[c];
                whole.vertex[c] = tri[c];
            }
            pieces[g].push_back(whole);
        }
        for (Piece& piece : pieces[g]) classify(*frame, contacts, results[g], solids, piece);
    });

    // Assemble the surfaces again, in triangle order; new points merged by their exact floats.
    for (std::uint32_t si = 0; si < surfaces.size(); ++si) {
        ContactSurface& s = surfaces[si];
        ContactSurface out;
        out.object = s.object;
        std::vector<std::int64_t> old_to_new(s.positions.size(), -1);
        std::map<std::array<float, 3>, std::uint32_t> new_points;
        const auto vertex = [&](const Piece& piece, int k) {
            if (piece.vertex[k] >= 0) {
                auto& v = old_to_new[piece.vertex[k]];
                if (v < 0) {
                    v = std::int64_t(out.positions.size());
                    out.positions.push_back(s.positions[piece.vertex[k]]);
                }
                return std::uint32_t(v);
            }
            const Point3 p = piece.p[k].cast<float>();
            const auto [it, inserted] =
                new_points.try_emplace({p.x(), p.y(), p.z()}, std::uint32_t(out.positions.size()));
            if (inserted) out.positions.push_back(p);
            return it->second;
        };
        for (std::uint32_t i = 0; i < s.triangles.size(); ++i) {
            const std::uint32_t g = contacts.global(si, i);
            if (!contacts.frame(g)) {
                // Degenerate in double: kept as it is.
                Piece whole;
                for (int c = 0; c < 3; ++c) whole.vertex[c] = s.triangles[i][c];
                pieces[g].push_back(whole);
            }
            if (pieces[g].size() > 1) {
                ++report.faces_split;
                report.pieces += pieces[g].size();
            }
            for (const Piece& piece : pieces[g]) {
                if (piece.hidden) {
                    const double area =
                        0.5 * (piece.p[1] - piece.p[0]).cross(piece.p[2] - piece.p[0]).norm();
                    ++report.hidden_faces;
                    report.hidden_area += area;
                    if (piece.why == Piece::Why::duplicate) {
                        ++report.coplanar_overlaps;
                        report.coplanar_overlap_area += area;
                    }
                    if (piece.why == Piece::Why::inside) ++report.inside_solid_faces;
                    continue;
                }
                const std::array<std::uint32_t, 3> t = {vertex(piece, 0), vertex(piece, 1),
                                                        vertex(piece, 2)};
                if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // rounded away
                out.triangles.push_back(t);
                out.face_material.push_back(s.face_material[i]);
                out.source_face.push_back(s.source_face[i]);
                out.contact_edges.push_back(piece.contact_edges);
            }
        }
        s = std::move(out);
    }
    return report;
}

}  // namespace radbake::mesh

#include "mesh/patches.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>

#include "mesh/coplanar.h"
#include "mesh/errors.h"
#include "mesh/repair.h"

namespace radbake::mesh {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// A triangle whose longest edge squared exceeds this many times twice its area is a sliver
// (an equilateral triangle has 2/sqrt(3) = 1.15, half a square 2); it is bisected further, down
// to half the patch size, because longest-edge bisection never makes angles worse than half the
// smallest input angle (Rivara 1984) and cuts the long edge of a cap-shaped sliver.
constexpr double k_sliver_ratio = 8.0;
// Edge of the icosahedron inscribed in the unit sphere: 1 / sin(2 pi / 5).
constexpr double k_icosahedron_edge = 1.0514622242382672;

double triangle_area(const Point3& a, const Point3& b, const Point3& c) {
    return 0.5 * (b - a).cast<double>().cross((c - a).cast<double>()).norm();
}

/// One object's diffuse triangles, ready to cut: what make_patches reads from each mesh.
using Surface = ContactSurface;

/// Diagonal of the bounding box of a surface's positions.
double mesh_diagonal(const Surface& s) {
    Eigen::AlignedBox3d box;
    for (const Point3& p : s.positions) box.extend(p.cast<double>());
    return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

/// Longest-edge bisection of one surface on OpenMesh: every face is split along its longest
/// edge until no edge is longer than max_edge. Splits follow the longest-edge propagation path
/// (Rivara's LEPP): a face's longest edge is split only once it is also the longest edge of the
/// neighbour across it, so the mesh stays conforming and triangles stay well shaped.
class Bisection {
public:
    Bisection(const Surface& surface, float max_edge) : m_max_edge2(double(max_edge) * max_edge) {
        m_mesh.add_property(m_origin);
        m_mesh.add_property(m_contact);
        std::vector<OmMesh::VertexHandle> vertices;
        vertices.reserve(surface.positions.size());
        for (const Point3& p : surface.positions) {
            vertices.push_back(m_mesh.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
        }
        // OpenMesh reports faces it cannot add on its error stream; a library does not print,
        // and such faces are handled below.
        ::omerr().disable();
        for (std::size_t f = 0; f < surface.triangles.size(); ++f) {
            const auto& t = surface.triangles[f];
            std::array<OmMesh::VertexHandle, 3> corner = {vertices[t[0]], vertices[t[1]],
                                                          vertices[t[2]]};
            OmMesh::FaceHandle fh = m_mesh.add_face(corner[0], corner[1], corner[2]);
            if (!fh.is_valid()) {
                // Non-manifold here (a third face on an edge, a flipped neighbour): keep the
                // face on vertices of its own, so it is cut alone.
                // (Points are copied from the input: add_vertex may move the mesh's own.)
                for (int c = 0; c < 3; ++c) {
                    const Point3& p = surface.positions[t[c]];
                    corner[c] = m_mesh.add_vertex(OmMesh::Point(p.x(), p.y(), p.z()));
                }
                fh = m_mesh.add_face(corner[0], corner[1], corner[2]);
            }
            if (!fh.is_valid()) continue;
            m_mesh.property(m_origin, fh) = static_cast<std::uint32_t>(f);
            const std::uint8_t contact =
                f < surface.contact_edges.size() ? surface.contact_edges[f] : 0;
            for (int c = 0; c < 3; ++c) {
                if (!(contact >> c & 1)) continue;
                const auto heh = m_mesh.find_halfedge(corner[c], corner[(c + 1) % 3]);
                if (heh.is_valid()) m_mesh.property(m_contact, m_mesh.edge_handle(heh)) = true;
            }
        }
        ::omerr().enable();
    }

    /// Per input triangle, a tighter bound on the squared longest edge of its pieces (0: the
    /// surface's own); set before run().
    void set_face_limits(std::vector<double> limit2) { m_face_limit2 = std::move(limit2); }

    void run() {
        // New faces are appended, so this loop also visits every piece; a face split later as
        // someone's neighbour only gets smaller, so faces already visited stay within bounds.
        for (std::size_t i = 0; i < m_mesh.n_faces(); ++i) {
            const OmMesh::FaceHandle fh(static_cast<int>(i));
            while (needs_split(fh)) split_lepp(fh);
        }
    }

    std::size_t face_count() const { return m_mesh.n_faces(); }
    /// Squared length of the longest edge of face i.
    double longest2(std::size_t i) const {
        return length2(longest(OmMesh::FaceHandle(static_cast<int>(i))));
    }
    /// Bisects face i along its longest-edge propagation path (one split, which may fall on a
    /// neighbour first).
    void split_once(std::size_t i) { split_lepp(OmMesh::FaceHandle(static_cast<int>(i))); }

    void append_to(const Surface& surface, PatchMesh& out) const {
        const auto base = static_cast<std::uint32_t>(out.positions.size());
        for (const auto vh : m_mesh.vertices()) {
            const auto& p = m_mesh.point(vh);
            out.positions.emplace_back(p[0], p[1], p[2]);
        }
        for (const auto fh : m_mesh.faces()) {
            Patch patch{};
            int k = 0;
            for (const auto vh : m_mesh.fv_range(fh)) {
                patch.vertices[k++] = base + static_cast<std::uint32_t>(vh.idx());
            }
            const std::uint32_t origin = m_mesh.property(m_origin, fh);
            patch.object = surface.object;
            patch.source_face = surface.source_face[origin];
            patch.material = surface.face_material[origin];
            for (const auto heh : m_mesh.fh_range(fh)) {
                if (!m_mesh.property(m_contact, m_mesh.edge_handle(heh))) continue;
                const std::uint32_t from =
                    base + static_cast<std::uint32_t>(m_mesh.from_vertex_handle(heh).idx());
                for (int c = 0; c < 3; ++c) {
                    if (patch.vertices[c] == from) patch.contact_edges |= std::uint8_t(1u << c);
                }
            }
            out.patches.push_back(patch);
        }
    }

private:
    double length2(OmMesh::EdgeHandle eh) const {
        const auto heh = m_mesh.halfedge_handle(eh, 0);
        return (m_mesh.point(m_mesh.to_vertex_handle(heh)) -
                m_mesh.point(m_mesh.from_vertex_handle(heh)))
            .sqrnorm();
    }

    double area2(OmMesh::FaceHandle fh) const {  // twice the area
        auto it = m_mesh.cfv_iter(fh);
        const auto a = m_mesh.point(*it++), b = m_mesh.point(*it++), c = m_mesh.point(*it);
        return double(((b - a) % (c - a)).norm());
    }

    /// Longest edge, ties broken by edge index so that two faces agree on it.
    OmMesh::EdgeHandle longest(OmMesh::FaceHandle fh) const {
        OmMesh::EdgeHandle best;
        double best_length2 = -1;
        for (const auto eh : m_mesh.fe_range(fh)) {
            const double l2 = length2(eh);
            // (A NaN length never wins, and the first edge always does: best stays valid.)
            if (!best.is_valid() || l2 > best_length2 ||
                (l2 == best_length2 && eh.idx() > best.idx())) {
                best = eh;
                best_length2 = l2;
            }
        }
        return best;
    }

    bool needs_split(OmMesh::FaceHandle fh) const {
        const double l2 = length2(longest(fh));
        if (l2 > m_max_edge2) return true;
        if (!m_face_limit2.empty()) {
            const double limit2 = m_face_limit2[m_mesh.property(m_origin, fh)];
            if (limit2 > 0 && l2 > limit2) return true;
        }
        return l2 > 0.25 * m_max_edge2 && l2 > k_sliver_ratio * area2(fh);
    }

    void split_lepp(OmMesh::FaceHandle fh) {
        OmMesh::FaceHandle t = fh;
        for (;;) {
            const OmMesh::EdgeHandle e = longest(t);
            auto heh = m_mesh.halfedge_handle(e, 0);
            if (m_mesh.face_handle(heh) == t) heh = m_mesh.halfedge_handle(e, 1);
            const OmMesh::FaceHandle neighbour = m_mesh.face_handle(heh);
            if (!neighbour.is_valid() || longest(neighbour) == e) {
                const auto a = m_mesh.to_vertex_handle(heh), b = m_mesh.from_vertex_handle(heh);
                const auto mid = 0.5f * (m_mesh.point(a) + m_mesh.point(b));
                const bool contact = m_mesh.property(m_contact, e);
                const auto vh = m_mesh.add_vertex(mid);
                m_mesh.split_edge_copy(e, vh);
                // The halves of a contact edge stay contact edges; the new spokes do not.
                for (const auto out : m_mesh.voh_range(vh)) {
                    const auto to = m_mesh.to_vertex_handle(out);
                    m_mesh.property(m_contact, m_mesh.edge_handle(out)) =
                        contact && (to == a || to == b);
                }
                return;
            }
            t = neighbour;  // its longest edge is strictly longer (or later): the path ends
        }
    }

    OmMesh m_mesh;
    OpenMesh::FPropHandleT<std::uint32_t> m_origin;  // index of the input triangle it came from
    OpenMesh::EPropHandleT<bool> m_contact;          // the edge lies on a contact line
    double m_max_edge2;
    std::vector<double> m_face_limit2;  // per input triangle; empty: none
};

/// Geodesic sphere: each icosahedron face cut into n^2 triangles, points pushed onto the sphere.
/// Grid points are keyed by their integer weights on icosahedron corners, so the points shared by
/// neighbouring faces are one vertex with bit-identical coordinates.
void append_sphere(const Sphere& sphere, std::uint32_t object, float max_edge, PatchMesh& out) {
    const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
    const std::array<Eigen::Vector3d, 12> corners = {Eigen::Vector3d(-1, phi, 0),
                                                     {1, phi, 0},
                                                     {-1, -phi, 0},
                                                     {1, -phi, 0},
                                                     {0, -1, phi},
                                                     {0, 1, phi},
                                                     {0, -1, -phi},
                                                     {0, 1, -phi},
                                                     {phi, 0, -1},
                                                     {phi, 0, 1},
                                                     {-phi, 0, -1},
                                                     {-phi, 0, 1}};
    constexpr std::array<std::array<int, 3>, 20> faces = {
        {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};
    const double r = sphere.radius;
    const Eigen::Vector3d center = sphere.center.cast<double>();

    using Key = std::array<int, 6>;  // up to three (corner, weight) pairs, sorted by corner
    auto make_key = [](std::array<std::pair<int, int>, 3> w) {
        std::sort(w.begin(), w.end());
        Key key{-1, 0, -1, 0, -1, 0};
        int k = 0;
        for (const auto& [corner, weight] : w) {
            if (weight == 0) continue;
            key[2 * k] = corner;
            key[2 * k + 1] = weight;
            ++k;
        }
        return key;
    };
    auto position = [&](const Key& key, int n) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3 && key[2 * k] >= 0; ++k) {
            p += (double(key[2 * k + 1]) / n) * corners[key[2 * k]];
        }
        return Point3((center + r * p.normalized()).cast<float>());
    };

    // The longest chord is near the middle of each face; grow n until it fits.
    int n = std::max(1, static_cast<int>(std::ceil(k_icosahedron_edge * r / max_edge)));
    for (;; ++n) {
        std::map<Key, std::uint32_t> index;
        std::vector<Point3> points;
        std::vector<std::array<std::uint32_t, 3>> triangles;
        auto vertex = [&](const std::array<int, 3>& f, int i, int j) {
            const Key key = make_key({{{f[0], n - i - j}, {f[1], i}, {f[2], j}}});
            const auto [it, inserted] = index.try_emplace(key, std::uint32_t(points.size()));
            if (inserted) points.push_back(position(key, n));
            return it->second;
        };
        double longest2 = 0;
        for (const auto& f : faces) {
            for (int j = 0; j < n; ++j) {
                for (int i = 0; i + j < n; ++i) {
                    std::array<std::array<std::uint32_t, 3>, 2> tris = {
                        {{vertex(f, i, j), vertex(f, i + 1, j), vertex(f, i, j + 1)},
                         {vertex(f, i + 1, j), vertex(f, i + 1, j + 1), vertex(f, i, j + 1)}}};
                    for (int t = 0; t < (i + j + 1 < n ? 2 : 1); ++t) {
                        triangles.push_back(tris[t]);
                        for (int e = 0; e < 3; ++e) {
                            longest2 = std::max(
                                longest2, double((points[tris[t][e]] - points[tris[t][(e + 1) % 3]])
                                                     .squaredNorm()));
                        }
                    }
                }
            }
        }
        if (longest2 > double(max_edge) * max_edge && n < 4096) continue;
        const auto base = static_cast<std::uint32_t>(out.positions.size());
        out.positions.insert(out.positions.end(), points.begin(), points.end());
        for (std::size_t t = 0; t < triangles.size(); ++t) {
            auto tri = triangles[t];
            const Point3 a = points[tri[0]], b = points[tri[1]], c = points[tri[2]];
            // The table is wound outward; keep it so even if a corner ordering slips.
            if ((b - a).cross(c - a).dot((a + b + c) / 3.0f - sphere.center) < 0) {
                std::swap(tri[1], tri[2]);
            }
            Patch patch{};
            patch.vertices = {base + tri[0], base + tri[1], base + tri[2]};
            patch.object = object;
            patch.source_face = static_cast<std::uint32_t>(t);
            patch.material = sphere.material;
            out.patches.push_back(patch);
        }
        return;
    }
}

/// Points of the midpoint rule that averages a texture over one patch (docs/textures.md).
constexpr int k_patch_mean_samples = 256;

// Texture coordinates of a patch's corners: through its source triangle (patches lie in its
// plane), or latitude-longitude on a sphere with the seam taken the short way; empty when the
// source is unknown (remeshed input), and the patch keeps the material's mean.
std::optional<std::array<Vec2, 3>> patch_uvs(const Scene& scene, const PatchMesh& out,
                                             const Patch& p) {
    std::array<Vec2, 3> uv;
    if (p.object < scene.meshes.size()) {
        const TriangleMesh& m = scene.meshes[p.object];
        if (p.source_face == k_unknown_source_face || m.uvs.empty()) return std::nullopt;
        const auto& t = m.triangles[p.source_face];
        for (int c = 0; c < 3; ++c) {
            const Vec2 b = plane_barycentric(out.positions[p.vertices[c]], m.positions[t[0]],
                                             m.positions[t[1]], m.positions[t[2]]);
            uv[c] = m.uv_at(p.source_face, b.x(), b.y());
        }
        return uv;
    }
    const Sphere& s = scene.spheres.at(p.object - scene.meshes.size());
    for (int c = 0; c < 3; ++c) {
        uv[c] = sphere_uv((out.positions[p.vertices[c]] - s.center).normalized());
    }
    for (int c = 1; c < 3; ++c) uv[c].x() -= std::round(uv[c].x() - uv[0].x());
    return uv;
}

void fill_patch_records(const Scene& scene, PatchMesh& out) {
    for (Patch& p : out.patches) {
        const Point3& a = out.positions[p.vertices[0]];
        const Point3& b = out.positions[p.vertices[1]];
        const Point3& c = out.positions[p.vertices[2]];
        const Eigen::Vector3d cross = (b - a).cast<double>().cross((c - a).cast<double>());
        p.area = static_cast<float>(0.5 * cross.norm());
        p.normal = cross.normalized().cast<float>();
        p.centroid = ((a.cast<double>() + b.cast<double>() + c.cast<double>()) / 3.0).cast<float>();
        const Material& m = scene.materials.at(p.material);
        p.reflectance = m.reflectance;
        p.emittance = k_pi * m.emission;
        if (m.is_textured()) {
            if (const auto uv = patch_uvs(scene, out, p)) {
                if (m.reflectance_map) {
                    p.reflectance = m.reflectance_map.triangle_mean(*uv, k_patch_mean_samples);
                }
                if (m.emission_map) {
                    p.emittance = k_pi * m.emission_map.triangle_mean(*uv, k_patch_mean_samples);
                }
            }
        }
    }
}

bool is_diffuse(const Scene& scene, std::uint32_t material) {
    return material < scene.materials.size() &&
           scene.materials[material].type == MaterialType::diffuse;
}

/// Splits the globally longest patch edges, one longest-edge bisection at a time, until the
/// surfaces have at least `target` faces in all: this fills the gap between the counts that
/// uniform bisection can reach (each level doubles a face's count).
void refine_to_count(std::vector<Bisection>& cuts, std::size_t target) {
    struct Entry {
        double length2;
        std::size_t cut, face;
        bool operator<(const Entry& o) const {  // max-heap on length, ties to the earliest face
            if (length2 != o.length2) return length2 < o.length2;
            return cut != o.cut ? cut > o.cut : face > o.face;
        }
    };
    std::priority_queue<Entry> heap;
    std::vector<std::size_t> seen(cuts.size(), 0);  // faces already in the heap, per surface
    std::size_t count = 0;
    auto push_new = [&] {
        for (std::size_t c = 0; c < cuts.size(); ++c) {
            for (; seen[c] < cuts[c].face_count(); ++seen[c]) {
                heap.push({cuts[c].longest2(seen[c]), c, seen[c]});
            }
        }
        count = 0;
        for (const Bisection& b : cuts) count += b.face_count();
    };
    push_new();
    while (count < target && !heap.empty()) {
        const Entry top = heap.top();
        heap.pop();
        const double now = cuts[top.cut].longest2(top.face);
        if (now != top.length2) {  // split since it was pushed: re-queue at its size
            heap.push({now, top.cut, top.face});
            continue;
        }
        cuts[top.cut].split_once(top.face);
        heap.push({cuts[top.cut].longest2(top.face), top.cut, top.face});
        push_new();
    }
}

/// Cuts the prepared surfaces and the diffuse spheres at one patch size; with `target` > 0 the
/// surfaces are then refined to at least target - (sphere patches) patches.
PatchMesh cut(const Scene& scene, const std::vector<Surface>& surfaces, float max_edge,
              float sphere_sagitta, std::size_t target, const ProgressFn& progress,
              std::uint64_t& done, std::uint64_t total) {
    PatchMesh out;
    std::vector<Bisection> cuts;
    cuts.reserve(surfaces.size());
    for (const Surface& s : surfaces) {
        cuts.emplace_back(s, max_edge);
        cuts.back().run();
        if (progress) progress("patching", ++done, total);
    }
    for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
        const Sphere& sphere = scene.spheres[i];
        if (!is_diffuse(scene, sphere.material)) continue;
        // An equilateral facet of edge c inscribed in a sphere of radius r lies c^2 / (6 r) inside
        // it at its centre (to first order in c / r).
        const float edge =
            sphere_sagitta > 0.0f
                ? std::min(max_edge, std::sqrt(6.0f * sphere.radius * sphere_sagitta))
                : max_edge;
        append_sphere(sphere, static_cast<std::uint32_t>(scene.meshes.size() + i), edge, out);
        if (progress) progress("patching", ++done, total);
    }
    if (target > out.patches.size()) refine_to_count(cuts, target - out.patches.size());
    // Spheres first in `out` so far; keep surfaces (by object) before spheres in the result.
    PatchMesh result;
    for (std::size_t c = 0; c < cuts.size(); ++c) cuts[c].append_to(surfaces[c], result);
    const auto base = static_cast<std::uint32_t>(result.positions.size());
    result.positions.insert(result.positions.end(), out.positions.begin(), out.positions.end());
    for (Patch p : out.patches) {
        for (std::uint32_t& v : p.vertices) v += base;
        result.patches.push_back(p);
    }
    result.max_edge = max_edge;
    return result;
}

}  // namespace

double PatchMesh::total_area() const {
    double sum = 0;
    for (const Patch& p : patches) sum += p.area;
    return sum;
}

float patch_size_for_count(double diffuse_area, std::size_t count) {
    if (count == 0 || !(diffuse_area > 0)) return 0.0f;
    // Equilateral triangle of edge a: area sqrt(3)/4 a^2.
    return static_cast<float>(std::sqrt(4.0 * diffuse_area / (std::sqrt(3.0) * double(count))));
}

double diffuse_area(const Scene& scene) {
    double area = 0;
    for (const TriangleMesh& m : scene.meshes) {
        for (std::size_t f = 0; f < m.triangles.size(); ++f) {
            if (!is_diffuse(scene, m.face_material.empty() ? 0 : m.face_material[f])) continue;
            const auto& t = m.triangles[f];
            area += triangle_area(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
        }
    }
    for (const Sphere& s : scene.spheres) {
        if (is_diffuse(scene, s.material)) area += 4.0 * double(k_pi) * s.radius * s.radius;
    }
    return area;
}

PatchMesh make_patches(const Scene& scene, const PatchOptions& options,
                       const ProgressFn& progress) {
    if (!(options.max_edge >= 0.0f) || !std::isfinite(options.max_edge)) {
        throw InputError("patch options: patch size (max_edge) must be a finite number >= 0, got " +
                         std::to_string(options.max_edge));
    }
    const double area = diffuse_area(scene);
    const std::size_t target =
        options.target_count > 0 ? options.target_count : k_default_patch_count;
    const float first_guess =
        options.max_edge > 0 ? options.max_edge : patch_size_for_count(area, target);

    // Repair (and remesh, when asked) once per mesh, at the first patch size.
    RepairReport report;
    std::vector<Surface> surfaces;
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
        const TriangleMesh& m = scene.meshes[i];
        TriangleMesh diffuse;
        diffuse.name = m.name;
        diffuse.positions = m.positions;
        std::vector<std::uint32_t> source;
        for (std::size_t f = 0; f < m.triangles.size(); ++f) {
            const std::uint32_t material = m.face_material.empty() ? 0 : m.face_material[f];
            if (!is_diffuse(scene, material)) continue;
            diffuse.triangles.push_back(m.triangles[f]);
            diffuse.face_material.push_back(material);
            source.push_back(static_cast<std::uint32_t>(f));
        }
        if (diffuse.triangles.empty()) continue;
        RepairOptions repair_options;
        repair_options.remesh = options.remesh;
        // Remeshed triangles are near equilateral with edges in about [0.8, 1.33] x the target;
        // for a patch count, aim a little coarse and let refinement add the rest.
        const float remesh_edge = options.max_edge > 0 ? first_guess : 1.3f * first_guess;
        repair_options.target_edge = remesh_edge > 0 ? remesh_edge : 1.0f;
        RepairedMesh repaired = repair_mesh(diffuse, repair_options);
        report.degenerate_faces_removed += repaired.report.degenerate_faces_removed;
        report.duplicate_vertices_merged += repaired.report.duplicate_vertices_merged;
        report.self_intersections += repaired.report.self_intersections;
        report.remeshed_objects += repaired.report.remeshed_objects;
        Surface s;
        s.object = static_cast<std::uint32_t>(i);
        s.positions = std::move(repaired.mesh.positions);
        s.triangles = std::move(repaired.mesh.triangles);
        s.face_material = std::move(repaired.mesh.face_material);
        s.source_face.reserve(repaired.source_face.size());
        for (const std::uint32_t f : repaired.source_face) {
            s.source_face.push_back(f < source.size() ? source[f] : k_unknown_source_face);
        }
        if (options.merge_coplanar && !s.triangles.empty()) {
            // A textured face keeps its source triangle, which maps its texture.
            std::vector<std::uint8_t> mergeable(s.triangles.size());
            for (std::size_t f = 0; f < mergeable.size(); ++f)
                mergeable[f] = !scene.materials.at(s.face_material[f]).is_textured();
            const CoplanarReport merged =
                merge_coplanar(s, mergeable, k_contact_relative_tolerance * mesh_diagonal(s));
            report.coplanar_regions += merged.regions;
            report.coplanar_faces_in += merged.faces_in;
            report.coplanar_faces_out += merged.faces_out;
        }
        if (!s.triangles.empty()) surfaces.push_back(std::move(s));
    }
    ContactOptions contact_options = options.contacts;
    if (contact_options.steiner_spacing == 0) contact_options.steiner_spacing = 4 * first_guess;
    // An occluder closer than a quarter patch casts a shadow edge that a patch cannot follow.
    if (contact_options.near_distance == 0) contact_options.near_distance = 0.25 * first_guess;
    report.contacts = resolve_contacts(surfaces, contact_options);
    std::erase_if(surfaces, [](const Surface& s) { return s.triangles.empty(); });
    std::size_t diffuse_spheres = 0;
    for (const Sphere& s : scene.spheres) diffuse_spheres += is_diffuse(scene, s.material);

    if (surfaces.empty() && diffuse_spheres == 0) {
        PatchMesh empty;
        empty.repair = report;
        return empty;
    }
    const std::uint64_t per_pass = surfaces.size() + diffuse_spheres;
    std::uint64_t done = 0;
    if (options.max_edge > 0) {
        PatchMesh out = cut(scene, surfaces, options.max_edge, options.sphere_sagitta, 0, progress,
                            done, per_pass);
        fill_patch_records(scene, out);
        out.repair = report;
        return out;
    }

    // A patch count asked for: find a size that gives at most that many patches (bisection of
    // the equilateral guess usually gives more), then split the longest patches up to the count.
    constexpr int k_max_passes = 12;
    float size = first_guess;
    for (int pass = 0; pass < k_max_passes; ++pass) {
        PatchMesh trial = cut(scene, surfaces, size, options.sphere_sagitta, 0, {}, done, per_pass);
        if (trial.patches.size() <= target) break;
        size *= 1.25f;
    }
    done = 0;
    PatchMesh out =
        cut(scene, surfaces, size, options.sphere_sagitta, target, progress, done, per_pass);
    // Report the bound the refined patches actually keep.
    double longest2 = 0;
    for (const Patch& p : out.patches) {
        for (int e = 0; e < 3; ++e) {
            longest2 = std::max(longest2, double((out.positions[p.vertices[e]] -
                                                  out.positions[p.vertices[(e + 1) % 3]])
                                                     .squaredNorm()));
        }
    }
    out.max_edge = static_cast<float>(std::sqrt(longest2));
    fill_patch_records(scene, out);
    out.repair = report;
    return out;
}

}  // namespace radbake::mesh

namespace radbake::mesh {

PatchMesh refine_patches(const Scene& scene, const PatchMesh& in,
                         const std::vector<float>& max_edge) {
    if (max_edge.size() != in.patches.size()) {
        throw std::invalid_argument("refine_patches: one bound per patch expected");
    }
    const std::uint32_t first_sphere = static_cast<std::uint32_t>(scene.meshes.size());
    PatchMesh out;
    out.repair = in.repair;
    out.max_edge = in.max_edge;
    // Patches come grouped by object (surfaces first, then spheres); each surface is rebuilt
    // from its patches, on their shared vertices, and bisected again.
    std::size_t i = 0;
    while (i < in.patches.size()) {
        const std::uint32_t object = in.patches[i].object;
        std::size_t end = i;
        while (end < in.patches.size() && in.patches[end].object == object) ++end;
        bool refine = false;
        for (std::size_t k = i; k < end; ++k) refine |= max_edge[k] > 0;
        if (object >= first_sphere || !refine) {
            // Spheres stay geodesic (a bisected chord would leave the sphere); untouched
            // objects are copied.
            std::map<std::uint32_t, std::uint32_t> local;
            for (std::size_t k = i; k < end; ++k) {
                Patch p = in.patches[k];
                for (std::uint32_t& v : p.vertices) {
                    const auto [it, fresh] =
                        local.try_emplace(v, static_cast<std::uint32_t>(out.positions.size()));
                    if (fresh) out.positions.push_back(in.positions[v]);
                    v = it->second;
                }
                out.patches.push_back(p);
            }
            i = end;
            continue;
        }
        Surface surface;
        surface.object = object;
        std::map<std::uint32_t, std::uint32_t> local;
        std::vector<double> limit2;
        for (std::size_t k = i; k < end; ++k) {
            const Patch& p = in.patches[k];
            std::array<std::uint32_t, 3> t{};
            for (int c = 0; c < 3; ++c) {
                const auto [it, fresh] = local.try_emplace(
                    p.vertices[c], static_cast<std::uint32_t>(surface.positions.size()));
                if (fresh) surface.positions.push_back(in.positions[p.vertices[c]]);
                t[c] = it->second;
            }
            surface.triangles.push_back(t);
            surface.face_material.push_back(p.material);
            surface.source_face.push_back(p.source_face);
            surface.contact_edges.push_back(p.contact_edges);
            limit2.push_back(max_edge[k] > 0 ? double(max_edge[k]) * max_edge[k] : 0.0);
        }
        Bisection cut(surface, in.max_edge > 0 ? in.max_edge : std::numeric_limits<float>::max());
        cut.set_face_limits(std::move(limit2));
        cut.run();
        cut.append_to(surface, out);
        i = end;
    }
    fill_patch_records(scene, out);
    return out;
}

std::vector<std::array<std::uint32_t, 3>> edge_neighbours(const PatchMesh& mesh) {
    struct EdgeUse {
        std::uint64_t key;
        std::uint32_t patch;
        std::uint8_t corner;
        bool operator<(const EdgeUse& o) const {
            return std::tie(key, patch, corner) < std::tie(o.key, o.patch, o.corner);
        }
    };
    std::vector<EdgeUse> uses;
    uses.reserve(3 * mesh.patches.size());
    for (std::uint32_t p = 0; p < mesh.patches.size(); ++p) {
        const Patch& patch = mesh.patches[p];
        for (std::uint8_t c = 0; c < 3; ++c) {
            uses.push_back({edge_key(patch.vertices[c], patch.vertices[(c + 1) % 3]), p, c});
        }
    }
    std::sort(uses.begin(), uses.end());
    std::vector<std::array<std::uint32_t, 3>> out(mesh.patches.size(),
                                                  {k_no_neighbour, k_no_neighbour, k_no_neighbour});
    for (std::size_t i = 0; i < uses.size();) {
        std::size_t j = i;
        while (j < uses.size() && uses[j].key == uses[i].key) ++j;
        if (j - i == 2) {
            const EdgeUse &u = uses[i], &w = uses[i + 1];
            const Patch &a = mesh.patches[u.patch], &b = mesh.patches[w.patch];
            const bool contact =
                (a.contact_edges >> u.corner & 1) || (b.contact_edges >> w.corner & 1);
            if (a.object == b.object && !contact) {
                out[u.patch][u.corner] = w.patch;
                out[w.patch][w.corner] = u.patch;
            }
        }
        i = j;
    }
    return out;
}

}  // namespace radbake::mesh

// CGAL translation unit (slow to compile, like repair.cpp and contacts.cpp): LSCM unwrapping.
#include "mesh/lscm.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Two_vertices_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <exception>
#include <vector>

namespace radbake::mesh {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SurfaceMesh::Vertex_index;
namespace smp = CGAL::Surface_mesh_parameterization;
namespace pmp = CGAL::Polygon_mesh_processing;

}  // namespace

std::vector<Vec2> lscm_unwrap(std::span<const Point3> positions,
                              std::span<const std::array<std::uint32_t, 3>> triangles) {
    if (positions.size() < 3 || triangles.empty()) return {};
    SurfaceMesh surface;
    std::vector<VertexIndex> vertices;
    vertices.reserve(positions.size());
    for (const Point3& p : positions) vertices.push_back(surface.add_vertex({p.x(), p.y(), p.z()}));
    for (const auto& t : triangles) {
        if (t[0] >= positions.size() || t[1] >= positions.size() || t[2] >= positions.size())
            return {};
        // add_face refuses faces that would make the mesh non-manifold.
        if (surface.add_face(vertices[t[0]], vertices[t[1]], vertices[t[2]]) ==
            SurfaceMesh::null_face())
            return {};
    }
    for (const VertexIndex v : surface.vertices()) {
        if (surface.is_isolated(v)) return {};
    }
    const long euler = static_cast<long>(surface.number_of_vertices()) -
                       static_cast<long>(surface.number_of_edges()) +
                       static_cast<long>(surface.number_of_faces());
    std::vector<SurfaceMesh::Halfedge_index> borders;
    pmp::extract_boundary_cycles(surface, std::back_inserter(borders));
    if (euler != 1 || borders.size() != 1) return {};

    const auto border = pmp::longest_border(surface).first;
    auto uv = surface.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
    using Border = smp::Two_vertices_parameterizer_3<SurfaceMesh>;
    using Lscm = smp::LSCM_parameterizer_3<SurfaceMesh, Border>;
    try {
        if (smp::parameterize(surface, Lscm(), border, uv) != smp::OK) return {};
    } catch (const std::exception&) {  // CGAL's failed checks (degenerate input): no unwrap
        return {};
    }

    std::vector<Vec2> out;
    out.reserve(vertices.size());
    for (const VertexIndex v : vertices) {
        const Kernel::Point_2 p = uv[v];
        out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        if (!out.back().allFinite()) return {};
    }
    return out;
}

}  // namespace radbake::mesh

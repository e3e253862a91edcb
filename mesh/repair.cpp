// The only CGAL translation unit (it takes ~40 s and 1.7 GB to compile; DEPS.md "Build cost").
#include "mesh/repair.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <string>
#include <utility>

#include "mesh/errors.h"

namespace radbake::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<CgalPoint>;
using Polygon = std::vector<std::size_t>;
namespace pmp = CGAL::Polygon_mesh_processing;

// Dihedral angle above which an edge is a crease that remeshing keeps (degrees).
constexpr double k_sharp_edge_degrees = 30.0;

std::size_t count_self_intersections(const std::vector<CgalPoint>& points,
                                     const std::vector<Polygon>& polygons) {
    SurfaceMesh mesh;
    if (pmp::is_polygon_soup_a_polygon_mesh(polygons)) {
        pmp::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    } else {
        // Only to count intersections: orienting may flip faces and split non-manifold
        // vertices, which changes no intersection.
        std::vector<CgalPoint> p = points;
        std::vector<Polygon> f = polygons;
        pmp::orient_polygon_soup(p, f);
        pmp::polygon_soup_to_polygon_mesh(p, f, mesh);
    }
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    pmp::self_intersections(faces(mesh), mesh, std::back_inserter(pairs));
    return pairs.size();
}

/// Isotropic remeshing of a manifold soup, keeping winding; materials ride on CGAL's face patch
/// map, whose boundaries stay put like the mesh boundary and sharp edges.
bool remesh(std::vector<CgalPoint>& points, std::vector<Polygon>& polygons,
            std::vector<std::uint32_t>& material, const RepairOptions& options) {
    if (!pmp::is_polygon_soup_a_polygon_mesh(polygons)) return false;
    SurfaceMesh mesh;
    pmp::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    if (mesh.number_of_faces() != polygons.size()) return false;
    auto face_material =
        mesh.add_property_map<SurfaceMesh::Face_index, std::uint32_t>("f:material", 0u).first;
    std::size_t i = 0;
    for (const auto f : mesh.faces()) face_material[f] = material[i++];  // soup order

    auto constrained =
        mesh.add_property_map<SurfaceMesh::Edge_index, bool>("e:constrained", false).first;
    pmp::detect_sharp_edges(mesh, k_sharp_edge_degrees, constrained);
    for (const auto e : mesh.edges()) {
        const auto h = mesh.halfedge(e);
        const auto o = mesh.opposite(h);
        if (mesh.is_border(e) || face_material[mesh.face(h)] != face_material[mesh.face(o)]) {
            constrained[e] = true;
        }
    }
    pmp::isotropic_remeshing(faces(mesh), double(options.target_edge), mesh,
                             CGAL::parameters::number_of_iterations(options.remesh_iterations)
                                 .edge_is_constrained_map(constrained)
                                 .face_patch_map(face_material));
    mesh.collect_garbage();

    points.assign(mesh.points().begin(), mesh.points().end());
    polygons.clear();
    material.clear();
    for (const auto f : mesh.faces()) {
        Polygon polygon;
        for (const auto v : vertices_around_face(mesh.halfedge(f), mesh)) {
            polygon.push_back(static_cast<std::size_t>(v.idx()));
        }
        polygons.push_back(std::move(polygon));
        material.push_back(face_material[f]);
    }
    return true;
}

}  // namespace

RepairedMesh repair_mesh(const TriangleMesh& input, const RepairOptions& options) {
    if (options.remesh && !(options.target_edge > 0)) {
        throw InputError(input.name + ": remeshing needs a positive edge length");
    }
    std::vector<CgalPoint> points;
    points.reserve(input.positions.size());
    for (const Point3& p : input.positions) points.emplace_back(p.x(), p.y(), p.z());
    std::vector<Polygon> polygons;
    polygons.reserve(input.triangles.size());
    for (std::size_t f = 0; f < input.triangles.size(); ++f) {
        const auto& t = input.triangles[f];
        for (const std::uint32_t v : t) {
            if (v >= points.size()) {
                throw InputError(input.name + ": triangle " + std::to_string(f) +
                                 " has vertex index " + std::to_string(v) + " out of range (" +
                                 std::to_string(points.size()) + " vertices)");
            }
        }
        polygons.push_back({t[0], t[1], t[2]});
    }

    RepairedMesh out;
    out.mesh.name = input.name;
    out.report.duplicate_vertices_merged =
        pmp::merge_duplicate_points_in_polygon_soup(points, polygons);

    // Degenerate: a repeated corner (after merging) or three collinear corners, decided exactly.
    std::vector<Polygon> kept;
    std::vector<std::uint32_t> material, source;
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        const Polygon& p = polygons[f];
        const bool degenerate = p[0] == p[1] || p[1] == p[2] || p[0] == p[2] ||
                                CGAL::collinear(points[p[0]], points[p[1]], points[p[2]]);
        if (degenerate) {
            ++out.report.degenerate_faces_removed;
            continue;
        }
        kept.push_back(p);
        material.push_back(input.face_material.empty() ? 0 : input.face_material[f]);
        source.push_back(static_cast<std::uint32_t>(f));
    }
    pmp::remove_isolated_points_in_polygon_soup(points, kept);
    if (!kept.empty()) out.report.self_intersections = count_self_intersections(points, kept);

    if (options.remesh && !kept.empty() && remesh(points, kept, material, options)) {
        out.report.remeshed_objects = 1;
        source.assign(kept.size(), k_unknown_source_face);
    }

    out.mesh.positions.reserve(points.size());
    for (const CgalPoint& p : points) {
        out.mesh.positions.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                        static_cast<float>(p.z()));
    }
    for (const Polygon& p : kept) {
        out.mesh.triangles.push_back({static_cast<std::uint32_t>(p[0]),
                                      static_cast<std::uint32_t>(p[1]),
                                      static_cast<std::uint32_t>(p[2])});
    }
    out.mesh.face_material = std::move(material);
    out.source_face = std::move(source);
    return out;
}

}  // namespace radbake::mesh

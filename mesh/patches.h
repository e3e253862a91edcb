#pragma once
// Patches: the diffuse surfaces of a scene cut into well-shaped triangles, the unknowns of the
// radiosity system. Each patch has two sides (front = its geometric normal's side) and keeps one
// radiosity per side (docs/design.md).
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/contacts.h"
#include "mesh/math.h"
#include "mesh/progress.h"
#include "mesh/scene.h"

namespace radbake::mesh {

/// Patches in all when PatchOptions asks for neither a size nor a count.
inline constexpr std::size_t k_default_patch_count = 10000;

struct PatchOptions {
    float max_edge = 0.0f;         ///< longest patch edge in scene units; 0: use target_count
    std::size_t target_count = 0;  ///< about this many patches in all, spread by area; 0: default
    bool remesh = false;           ///< CGAL isotropic remeshing to the patch size first
    /// Triangulate coplanar regions of untextured faces again from their outlines first
    /// (mesh/coplanar.h): the hierarchical bake's roots follow the surfaces, not the exporter's
    /// tessellation. Off for the flat method, whose patches stay as they were.
    bool merge_coplanar = false;
    /// Spheres: how far inside a sphere the facets of its tessellation may lie, scene units
    /// (their edges are cut to at most sqrt(6 r sagitta) as well as max_edge); 0: max_edge alone.
    float sphere_sagitta = 0.0f;
    /// Split faces along contact lines and drop hidden parts first (mesh/contacts.h); on by
    /// default, since every architectural scene needs it.
    ContactOptions contacts;
};

struct Patch {
    std::array<std::uint32_t, 3> vertices;  ///< into PatchMesh::positions, counter-clockwise
    std::uint32_t object;       ///< Scene::meshes index, or meshes.size() + sphere index
    std::uint32_t source_face;  ///< triangle of that mesh (for spheres: tessellation face)
    std::uint32_t material;     ///< Scene::materials index
    float area;                 ///< scene units squared
    Point3 centroid;
    Vec3 normal;      ///< unit, front side
    Rgb reflectance;  ///< rho, both sides
    Rgb emittance;    ///< E = pi L_e (W/m^2), front side only
    /// Bit c: edge (vertices[c], vertices[(c + 1) % 3]) lies on a contact line, which smooth
    /// shading does not cross. Not stored in bake files.
    std::uint8_t contact_edges = 0;
};

/// What input repair did (CGAL Polygon Mesh Processing), for the bake report.
struct RepairReport {
    std::size_t degenerate_faces_removed = 0;
    std::size_t duplicate_vertices_merged = 0;
    std::size_t self_intersections = 0;  ///< pairs of faces, reported, not fixed
    std::size_t remeshed_objects = 0;
    /// PatchOptions::merge_coplanar: regions triangulated again, and their faces before and after
    /// (not stored in bake files).
    std::size_t coplanar_regions = 0;
    std::size_t coplanar_faces_in = 0;
    std::size_t coplanar_faces_out = 0;
    ContactReport contacts;  ///< contact lines and hidden parts (not stored in bake files)
};

/// Patch::source_face of a patch whose input triangle is not known (after remeshing).
inline constexpr std::uint32_t k_unknown_source_face = 0xffffffffu;
/// PatchMesh::midpoint_of of a position that is not an edge midpoint.
inline constexpr std::uint32_t k_not_a_midpoint = 0xffffffffu;

struct PatchMesh {
    std::vector<Point3> positions;
    std::vector<Patch> patches;
    RepairReport repair;
    float max_edge = 0.0f;  ///< the longest-edge bound the patches were cut to, scene units
    /// Adaptive (hierarchical) meshes only, else empty. Per position: the two positions of the
    /// edge it bisects, or {k_not_a_midpoint, k_not_a_midpoint}; per patch: its bisection depth
    /// below its input face, and that face's index. T-vertices are found from these.
    std::vector<std::array<std::uint32_t, 2>> midpoint_of;
    std::vector<std::uint8_t> level;
    std::vector<std::uint32_t> input_face;

    double total_area() const;
};

/// Area of the scene's diffuse surfaces (triangles of diffuse materials, diffuse spheres' 4 pi
/// r^2), scene units squared.
double diffuse_area(const Scene& scene);

/// Edge of an equilateral triangle whose area is diffuse_area / count: the first guess of the
/// patch size for `count` patches. 0 when count or area is 0.
float patch_size_for_count(double diffuse_area, std::size_t count);

/// Cuts every diffuse surface of `scene` into patches (mirror and dielectric surfaces get none):
/// meshes are repaired (mesh/repair.h), then cut by longest-edge bisection until no edge exceeds
/// the patch size; diffuse spheres become geodesic spheres at that size. With max_edge > 0 that
/// is the size; otherwise the size is searched so the count is close to target_count (default
/// 10,000). Patches of one object share vertices. Throws InputError on bad options (negative
/// or non-finite size).
PatchMesh make_patches(const Scene& scene, const PatchOptions& options,
                       const ProgressFn& progress = {});

/// Bisects patches of `in` further, conformingly (longest-edge propagation, as make_patches
/// does): patch i until its pieces' longest edges are at most max_edge[i] (0: left as it is,
/// unless a neighbour's split reaches it). Object, source face, material and contact edges are
/// kept; spheres are not refined. For a second pass after a first solve (docs/radiosity.md,
/// "Contrast refinement"). Throws std::invalid_argument unless max_edge has one entry per patch.
PatchMesh refine_patches(const Scene& scene, const PatchMesh& in,
                         const std::vector<float>& max_edge);

inline constexpr std::uint32_t k_no_neighbour = 0xffffffffu;

/// The one edge adjacency of a patch mesh (lightmap charts, contrast refinement, the
/// hierarchy's planar clusters): neighbours[p][e] is the patch across edge e (vertices[e] to
/// vertices[e + 1]) of patch p when exactly two patches of one object share that edge and
/// neither marks it a contact edge; else k_no_neighbour.
std::vector<std::array<std::uint32_t, 3>> edge_neighbours(const PatchMesh& mesh);

}  // namespace radbake::mesh

#pragma once
// The element and cluster hierarchy of hierarchical radiosity (Hanrahan, Salzman and Aupperle
// 1991; clustering after Smits, Arvo and Greenberg 1994 and Willmott, Heckbert and Garland 1999).
//
// Every node is a set of surfaces that exchanges light as one unit:
// - an *element* is one triangle: an input face (a root) or a piece of one made by longest-edge
//   bisection, created lazily when a link needs it; the leaves are the bake's patches;
// - a *planar cluster* groups the input faces of one surface group: faces of one object joined
//   across edges that are not contact edges, each within 45 degrees of the group's first face
//   (a wall tessellated into many triangles, or a few pieces of a tessellated sphere; the
//   ceiling behind a lamp hung just under it is a group apart). Like an element it has two
//   sides, each face's front and back; a *curved* one (faces not in one plane) may see itself;
// - a *volume cluster* groups planar nodes of different orientations; it has no normal, and its
//   one radiosity is the mean over both sides of everything in it. Links never end at volume
//   clusters (hierarchical.cpp says why); they organise the planar roots.
// Node ids are assigned in creation order, so a sequential refinement gives the same ids, and
// the same bake, for any thread count.
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"

namespace radbake::radiosity {

inline constexpr std::uint32_t k_no_node = 0xffffffffu;
/// cos 45 degrees: a surface group takes the faces that turn less than this from its first.
/// Any cone keeps the link estimates right (their samples carry each face's normal); a wider
/// one makes fewer groups, hence fewer first links, and clusters whose exchange varies more
/// over their points, which refinement splits.
inline constexpr float k_group_cone = 0.70710678f;

enum class NodeKind : std::uint8_t { element, planar_cluster, volume_cluster };

/// Side of a node a link attaches to: front, back, or (volume clusters) both at once.
enum Side : std::uint8_t { k_front = 0, k_back = 1, k_both = 2 };

struct Node {
    NodeKind kind = NodeKind::element;
    std::uint8_t level = 0;  ///< bisections below the input face (elements)
    /// Planar clusters of a curved group (faces not all in one plane): their parts may see
    /// each other.
    bool curved = false;
    std::uint32_t first_child = k_no_node;  ///< children are first_child and first_child + 1
    std::uint32_t parent = k_no_node;
    /// Elements: corners into Hierarchy::positions, counter-clockwise seen from the front.
    std::array<std::uint32_t, 3> vertices{};
    std::uint32_t root_face = 0;  ///< elements: index of the input face (a PatchMesh patch)
    /// Clusters: range [face_begin, face_end) of Hierarchy::face_order.
    std::uint32_t face_begin = 0, face_end = 0;
    float area = 0;                   ///< of one side, scene units squared
    float longest_edge = 0;           ///< elements: longest edge; clusters: bounding-box diagonal
    Point3 center = Point3::Zero();   ///< elements: centroid; clusters: bounding-box centre
    Vec3 half_extent = Vec3::Zero();  ///< clusters: half the bounding box's sides
    Vec3 normal = Vec3::Zero();       ///< unit front normal (elements, planar clusters)
    Rgb reflectance = Rgb::Zero();    ///< rho; clusters: area-weighted mean
    Rgb emittance = Rgb::Zero();      ///< E = pi L_e on the front side; clusters: mean over sides

    bool is_leaf() const { return first_child == k_no_node; }
    bool planar() const { return kind != NodeKind::volume_cluster; }
};

/// A point drawn on a node, with the normal of the surface it lies on (front normal).
struct SurfacePoint {
    Point3 position;
    Vec3 normal;
};

class Hierarchy {
public:
    /// Builds clusters over `faces` (the input faces after repair, as a PatchMesh whose patches
    /// are the roots). The faces of one surface group (see above) share a planar cluster; it
    /// is flat when their planes agree to within about 0.06 degrees and 1e-5 of the scene size.
    explicit Hierarchy(const mesh::PatchMesh& faces);

    const mesh::PatchMesh& faces() const { return m_faces; }
    const std::vector<Node>& nodes() const { return m_nodes; }
    const Node& node(std::uint32_t id) const { return m_nodes[id]; }
    std::uint32_t root() const { return m_root; }
    /// Element node of input face f.
    std::uint32_t face_node(std::uint32_t f) const { return m_face_node[f]; }

    /// Area a link's coefficient is averaged over: one side for planar nodes, both sides (twice
    /// the area) for volume clusters.
    float side_area(std::uint32_t id) const {
        const Node& n = m_nodes[id];
        return n.planar() ? n.area : 2.0f * n.area;
    }

    /// True when `id` has children or may be bisected (an element longer than min_edge).
    bool can_split(std::uint32_t id, float min_edge) const;
    /// Makes the children of element `id` (longest-edge bisection; the midpoint is shared with
    /// the neighbour across that edge) unless it has them. Not thread-safe.
    void split(std::uint32_t id);

    /// A point of node `id` from uniform numbers in [0, 1): u0 picks the input face (in
    /// proportion to area) for clusters, (u1, u2) the point in the triangle.
    SurfacePoint sample(std::uint32_t id, float u0, float u1, float u2) const;

    /// Positions of the element corners: the input faces' vertices, then bisection midpoints
    /// in creation order.
    const std::vector<Point3>& positions() const { return m_positions; }
    /// Per position: the edge (two earlier positions) it is the midpoint of, or {k_no_node,
    /// k_no_node} for an input vertex.
    const std::vector<std::array<std::uint32_t, 2>>& midpoint_of() const { return m_midpoint_of; }

    std::size_t cluster_count() const { return m_clusters; }
    std::size_t planar_cluster_count() const { return m_planar_clusters; }
    /// Of the planar clusters, those of curved groups (Node::curved).
    std::size_t curved_cluster_count() const { return m_curved_clusters; }
    std::size_t element_count() const { return m_nodes.size() - m_clusters; }
    /// Memory of the node and position arrays, bytes.
    std::size_t bytes() const;

private:
    struct PlanarGroup {
        std::vector<std::uint32_t> faces;
        Point3 center;
        bool flat = true;  ///< every face in one plane
    };
    /// Fills node `slot` with planar clusters over m_face_order[begin, end) (the faces of one
    /// group), partitioning that range in place; `curved` marks them Node::curved.
    void build_planar(std::size_t begin, std::size_t end, std::uint32_t slot, bool curved);
    /// Fills node `slot` with volume clusters over groups[begin, end), appending their faces to
    /// m_face_order.
    void build_volume(std::vector<PlanarGroup>& groups, std::size_t begin, std::size_t end,
                      std::uint32_t slot);
    std::uint32_t allocate_children(std::uint32_t parent);
    void combine(std::uint32_t id, NodeKind kind);
    std::uint32_t midpoint(std::uint32_t a, std::uint32_t b);

    const mesh::PatchMesh& m_faces;
    std::vector<Node> m_nodes;
    std::vector<std::uint32_t> m_face_node;
    std::vector<std::uint32_t> m_face_order;  ///< input faces, grouped as the clusters are
    std::vector<double> m_area_prefix;        ///< prefix sums of area along m_face_order
    std::vector<Point3> m_positions;
    std::vector<std::array<std::uint32_t, 2>> m_midpoint_of;
    std::unordered_map<std::uint64_t, std::uint32_t> m_midpoints;  ///< by edge_key
    std::uint32_t m_root = k_no_node;
    std::size_t m_clusters = 0, m_planar_clusters = 0, m_curved_clusters = 0;
};

}  // namespace radbake::radiosity

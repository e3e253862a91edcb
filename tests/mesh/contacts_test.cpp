#include "mesh/contacts.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "mesh/patches.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

/// Appends a quad (corners counter-clockwise seen from the front) with its own four vertices.
void add_quad(TriangleMesh& m, const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {a, b, c, d});
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
    m.face_material.insert(m.face_material.end(), {0, 0});
}

/// A box from lo to hi turned by `degrees` about the vertical axis through its centre, faces
/// out, every quad on vertices of its own (as OBJ exports write them); without its bottom when
/// `bottom` is false.
TriangleMesh box(const std::string& name, const Point3& lo, const Point3& hi, float degrees = 0,
                 bool bottom = true) {
    const Point3 centre = 0.5f * (lo + hi);
    const float c = std::cos(degrees * k_pi / 180), s = std::sin(degrees * k_pi / 180);
    const auto at = [&](float x, float y, float z) {
        const float dx = x - centre.x(), dz = z - centre.z();
        return Point3(centre.x() + c * dx + s * dz, y, centre.z() - s * dx + c * dz);
    };
    const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
    TriangleMesh m;
    m.name = name;
    add_quad(m, at(x0, y0, z0), at(x0, y0, z1), at(x0, y1, z1), at(x0, y1, z0));  // -x
    add_quad(m, at(x1, y0, z0), at(x1, y1, z0), at(x1, y1, z1), at(x1, y0, z1));  // +x
    if (bottom) add_quad(m, at(x0, y0, z0), at(x1, y0, z0), at(x1, y0, z1), at(x0, y0, z1));
    add_quad(m, at(x0, y1, z0), at(x0, y1, z1), at(x1, y1, z1), at(x1, y1, z0));  // +y
    add_quad(m, at(x0, y0, z0), at(x0, y1, z0), at(x1, y1, z0), at(x1, y0, z0));  // -z
    add_quad(m, at(x0, y0, z1), at(x1, y0, z1), at(x1, y1, z1), at(x0, y1, z1));  // +z
    return m;
}

/// A horizontal quad at height y over [x0, x1] x [z0, z1], facing up (or down).
TriangleMesh floor_quad(const std::string& name, float x0, float z0, float x1, float z1,
                        float y = 0, bool up = true) {
    TriangleMesh m;
    m.name = name;
    if (up) {
        add_quad(m, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0});
    } else {
        add_quad(m, {x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1});
    }
    return m;
}

Scene scene_of(std::vector<TriangleMesh> meshes) {
    Scene scene;
    Material white;
    white.name = "white";
    white.reflectance = Rgb::Constant(0.7f);
    scene.materials.push_back(white);
    scene.meshes = std::move(meshes);
    return scene;
}

PatchMesh patch(const Scene& scene, float max_edge, bool contacts = true) {
    PatchOptions options;
    options.max_edge = max_edge;
    options.contacts.enabled = contacts;
    return make_patches(scene, options);
}

double area_of_object(const PatchMesh& m, std::uint32_t object) {
    double a = 0;
    for (const Patch& p : m.patches) a += p.object == object ? double(p.area) : 0.0;
    return a;
}

/// Every patch keeps what the scene had minus what was hidden (an invariant of the split).
void expect_area_balance(const Scene& scene, const PatchMesh& m) {
    EXPECT_NEAR(m.total_area() + m.repair.contacts.hidden_area, diffuse_area(scene),
                1e-4 * diffuse_area(scene));
}

/// 2D point-in-convex-polygon with the polygon counter-clockwise in (x, z) seen from +y.
double signed_distance_inside(const std::vector<Eigen::Vector2d>& polygon,
                              const Eigen::Vector2d& p) {
    double d = 1e300;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
        const Eigen::Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
        const Eigen::Vector2d e = (b - a).normalized();
        d = std::min(d, e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x()));
    }
    return d;
}

TEST(Contacts, BlockOnFloorSplitsAlongItsFootAndHidesTheFootprint) {
    // A 1.6 x 1.2 x 2.1 block turned 17 degrees, standing on a 6 x 6 floor of two triangles.
    const Point3 lo(1.3f, 0, 2.1f), hi(2.9f, 1.2f, 4.2f);
    const Scene scene =
        scene_of({floor_quad("floor", 0, 0, 6, 6), box("block", lo, hi, 17.0f, true)});
    const PatchMesh m = patch(scene, 0.4f);
    const ContactReport& r = m.repair.contacts;
    EXPECT_TRUE(r.enabled);
    EXPECT_GT(r.faces_split, 0u);
    EXPECT_GT(r.contact_pairs, 0u);
    const double footprint = double(hi.x() - lo.x()) * double(hi.z() - lo.z());
    // Hidden: the floor under the block and the block's bottom, each one footprint.
    EXPECT_NEAR(r.hidden_area, 2 * footprint, 1e-3 * footprint);
    EXPECT_NEAR(area_of_object(m, 0), 36.0 - footprint, 1e-3 * footprint);
    EXPECT_EQ(r.coplanar_overlaps, 0u);
    expect_area_balance(scene, m);

    // The foot, as a polygon in (x, z), counter-clockwise seen from above: no floor patch
    // has corners on both sides of it, none is left inside it, and some edges are marked.
    const TriangleMesh& block = scene.meshes[1];
    std::vector<Eigen::Vector2d> foot;
    for (const std::uint32_t v : {8u, 9u, 10u, 11u}) {  // the bottom quad: ccw in (x, z)
        foot.emplace_back(block.positions[v].x(), block.positions[v].z());
    }
    ASSERT_GT(signed_distance_inside(foot, {0.5 * (lo.x() + hi.x()), 0.5 * (lo.z() + hi.z())}), 0);
    const double tol = 1e-4;
    std::size_t contact_edges = 0;
    for (const Patch& p : m.patches) {
        if (p.object != 0) continue;
        bool in = false, out = false;
        for (const std::uint32_t v : p.vertices) {
            const double d = signed_distance_inside(foot, {m.positions[v].x(), m.positions[v].z()});
            in |= d > tol;
            out |= d < -tol;
        }
        EXPECT_FALSE(in && out) << "a floor patch straddles the block's foot";
        EXPECT_FALSE(in) << "a floor patch under the block is left in";
        contact_edges += std::popcount(unsigned(p.contact_edges));
    }
    for (const Patch& p : m.patches) EXPECT_GT(p.area, 1e-6f) << "a sliver patch";
    EXPECT_GT(contact_edges, 0u);

    // Without contacts nothing is hidden and the floor keeps its whole area.
    const PatchMesh off = patch(scene, 0.4f, false);
    EXPECT_FALSE(off.repair.contacts.enabled);
    EXPECT_EQ(off.repair.contacts.hidden_faces, 0u);
    EXPECT_NEAR(area_of_object(off, 0), 36.0, 1e-4);
}

TEST(Contacts, OpenBlockOnFloorHidesTheFloorUnderIt) {
    // The Cornell box's blocks have no bottom: the floor's plane closes them, so the floor
    // under them is hidden, one footprint, and nothing else.
    const Scene scene = scene_of(
        {floor_quad("floor", 0, 0, 6, 6), box("block", {2, 0, 2}, {3.5f, 1, 3.2f}, 23.0f, false)});
    const PatchMesh m = patch(scene, 0.5f);
    EXPECT_GT(m.repair.contacts.faces_split, 0u);
    EXPECT_NEAR(m.repair.contacts.hidden_area, 1.5 * 1.2, 1e-3 * 1.8);
    EXPECT_NEAR(area_of_object(m, 0), 36.0 - 1.8, 1e-3 * 1.8);
    expect_area_balance(scene, m);
    // Lifted 1 cm off the floor it closes nothing: nothing hidden, nothing split.
    const Scene lifted = scene_of({floor_quad("floor", 0, 0, 6, 6),
                                   box("block", {2, 0.01f, 2}, {3.5f, 1, 3.2f}, 23.0f, false)});
    const PatchMesh l = patch(lifted, 0.5f);
    EXPECT_EQ(l.repair.contacts.hidden_faces, 0u);
    EXPECT_EQ(l.repair.contacts.faces_split, 0u);
}

TEST(Contacts, SphereRestingOnFloorHidesNothing) {
    Scene scene = scene_of({floor_quad("floor", -2, -2, 2, 2)});
    Sphere sphere;
    sphere.center = Point3(0, 1, 0);
    sphere.radius = 1;
    scene.spheres.push_back(sphere);
    const PatchMesh m = patch(scene, 0.3f);
    EXPECT_EQ(m.repair.contacts.hidden_faces, 0u);
    EXPECT_EQ(m.repair.contacts.hidden_area, 0.0);
    EXPECT_FALSE(m.patches.empty());
    EXPECT_NEAR(area_of_object(m, 0), 16.0, 1e-4);
}

TEST(Contacts, BoxPushedHalfwayIntoAWallHidesWhatIsBuried) {
    // Wall: x in [0, 1]; a unit box from x = -0.5 to 0.5, so half of it is inside the wall.
    const Scene scene =
        scene_of({box("wall", {0, 0, 0}, {1, 3, 4}), box("box", {-0.5f, 1, 1}, {0.5f, 2, 2})});
    const PatchMesh m = patch(scene, 0.3f);
    const ContactReport& r = m.repair.contacts;
    // Buried: the box's +x face (1) and half of four sides (4 x 0.5); the wall's -x face
    // inside the box (1).
    EXPECT_NEAR(r.hidden_area, 4.0, 1e-3);
    EXPECT_GT(r.inside_solid_faces, 0u);
    EXPECT_NEAR(area_of_object(m, 1), 6.0 - 3.0, 1e-3);
    expect_area_balance(scene, m);
}

TEST(Contacts, TwoIntersectingBoxesHideTheirInsides) {
    // [0, 2]^3 and [1, 3]^3: each has three unit squares inside the other.
    const Scene two = scene_of({box("a", {0, 0, 0}, {2, 2, 2}), box("b", {1, 1, 1}, {3, 3, 3})});
    const PatchMesh m = patch(two, 0.4f);
    EXPECT_NEAR(m.repair.contacts.hidden_area, 6.0, 1e-3);
    EXPECT_NEAR(area_of_object(m, 0), 24.0 - 3.0, 1e-3);
    expect_area_balance(two, m);

    // The same two boxes as one object (it meets itself).
    TriangleMesh both = box("ab", {0, 0, 0}, {2, 2, 2});
    const TriangleMesh b = box("b", {1, 1, 1}, {3, 3, 3});
    const auto base = static_cast<std::uint32_t>(both.positions.size());
    both.positions.insert(both.positions.end(), b.positions.begin(), b.positions.end());
    for (auto t : b.triangles) both.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    both.face_material.insert(both.face_material.end(), b.face_material.begin(),
                              b.face_material.end());
    const Scene one = scene_of({both});
    const PatchMesh n = patch(one, 0.4f);
    EXPECT_NEAR(n.repair.contacts.hidden_area, 6.0, 1e-3);
    expect_area_balance(one, n);
}

TEST(Contacts, CoplanarOverlappingQuadsAreMergedOrHidden) {
    // Same orientation (z-fighting copies): the later copy of the unit overlap goes.
    const Scene same = scene_of({floor_quad("a", 0, 0, 2, 2), floor_quad("b", 1, 1, 3, 3)});
    const PatchMesh m = patch(same, 0.5f);
    EXPECT_NEAR(m.repair.contacts.hidden_area, 1.0, 1e-4);
    EXPECT_NEAR(m.repair.contacts.coplanar_overlap_area, 1.0, 1e-4);
    EXPECT_GT(m.repair.contacts.coplanar_overlaps, 0u);
    EXPECT_NEAR(area_of_object(m, 0), 4.0, 1e-4);
    EXPECT_NEAR(area_of_object(m, 1), 3.0, 1e-4);
    expect_area_balance(same, m);

    // Face to face (opposite orientations touching): both copies of the overlap go.
    const Scene facing =
        scene_of({floor_quad("a", 0, 0, 2, 2), floor_quad("b", 1, 1, 3, 3, 0, false)});
    const PatchMesh n = patch(facing, 0.5f);
    EXPECT_NEAR(n.repair.contacts.hidden_area, 2.0, 1e-4);
    EXPECT_EQ(n.repair.contacts.coplanar_overlaps, 0u);
    expect_area_balance(facing, n);
}

TEST(Contacts, DividerOnFloorAgainstBackWallAndCeiling) {
    // Issue 10's two rooms: a 0.04 thick divider from floor (y = 0) to ceiling (y = 2.5) and
    // from the opening (z = 0) to the back wall (z = 3).
    TriangleMesh back;
    back.name = "back";
    add_quad(back, {-2, 0, 3}, {-2, 2.5f, 3}, {2, 2.5f, 3}, {2, 0, 3});
    const Scene scene =
        scene_of({floor_quad("floor", -2, 0, 2, 3), floor_quad("ceiling", -2, 0, 2, 3, 2.5f, false),
                  back, box("divider", {-0.02f, 0, 0}, {0.02f, 2.5f, 3})});
    const PatchMesh m = patch(scene, 0.25f);
    // Floor and ceiling strips (0.04 x 3 each, twice: under and on the divider) and the back
    // wall strip (0.04 x 2.5, twice).
    EXPECT_NEAR(m.repair.contacts.hidden_area, 4 * 0.12 + 2 * 0.1, 1e-4);
    expect_area_balance(scene, m);
    // No floor patch crosses the strip x in (-0.02, 0.02).
    for (const Patch& p : m.patches) {
        if (p.object != 0) continue;
        bool left = false, right = false;
        for (const std::uint32_t v : p.vertices) {
            left |= m.positions[v].x() < -0.02f - 1e-5f;
            right |= m.positions[v].x() > 0.02f + 1e-5f;
        }
        EXPECT_FALSE(left && right);
    }
}

TEST(Contacts, OfficeFloorHidesWhatItsGeometryGives) {
    // data/scenes/floor-3x2 (scripts/make-floor.py defaults): 3 x 2 rooms of 4 x 3.5 m, walls
    // 0.15 thick and 2.7 high, doorways 0.9 x 2.1 in the 7 interior walls, 6 desks on 4 legs of
    // 0.05 x 0.05. Hidden, each contact counted on both faces:
    const double t = 0.15, h = 2.7, length_x = 3 * 4.15 + t;
    const double walls = 3 * length_x * t + 4 * 2 * 3.5 * t;  // the walls' footprint
    const double doors = 7 * 0.9 * t;                         // no wall on the floor there
    const double expected = 2 * (walls - doors)               // feet and the floor under them
                            + 2 * walls                       // heads and the ceiling over them
                            + 2 * 16 * t * h                  // 16 z-wall ends against x-walls
                            + 2 * 14 * t * (h - 2.1)          // lintels' ends beside the doors
                            + 2 * 2 * 24 * 0.05 * 0.05;       // legs on the floor, under the tops
    const Scene scene = load_scene(RADBAKE_DATA_DIR "/scenes/floor-3x2/scene.json");
    const PatchMesh m = patch(scene, 0.5f);
    EXPECT_NEAR(m.repair.contacts.hidden_area, expected, 1e-3 * expected);
    EXPECT_EQ(m.repair.contacts.coplanar_overlaps, 0u);
    expect_area_balance(scene, m);
}

TEST(Contacts, PanelJustBelowACeilingCutsItAlongItsOutline) {
    // A 1.3 x 1.05 panel 0.01 below a 6 x 6 ceiling, both facing down (the Cornell lamp): the
    // ceiling above the panel is dark and the rest is lit, so no ceiling patch may straddle the
    // panel's outline, whose edges are contact edges; nothing is hidden (the gap is open).
    const float y = 3.0f, gap = 0.01f;
    const float x0 = 2.1f, x1 = 3.4f, z0 = 2.3f, z1 = 3.35f;
    const Scene scene = scene_of({floor_quad("ceiling", 0, 0, 6, 6, y, false),
                                  floor_quad("panel", x0, z0, x1, z1, y - gap, false)});
    const PatchMesh m = patch(scene, 0.4f);
    const ContactReport& r = m.repair.contacts;
    EXPECT_GT(r.near_pairs, 0u);
    EXPECT_EQ(r.hidden_faces, 0u);
    EXPECT_NEAR(area_of_object(m, 0), 36.0, 1e-4);
    const std::vector<Eigen::Vector2d> outline = {{x0, z0}, {x1, z0}, {x1, z1}, {x0, z1}};
    const double tol = 1e-4;
    std::size_t inside = 0, marked = 0;
    for (const Patch& p : m.patches) {
        if (p.object != 0) continue;
        bool in = false, out = false;
        for (const std::uint32_t v : p.vertices) {
            const double d =
                signed_distance_inside(outline, {m.positions[v].x(), m.positions[v].z()});
            in |= d > tol;
            out |= d < -tol;
        }
        EXPECT_FALSE(in && out) << "a ceiling patch straddles the panel's outline";
        inside += in;
        for (int e = 0; e < 3; ++e) {
            if (!(p.contact_edges & (1u << e))) continue;
            const Point3& a = m.positions[p.vertices[e]];
            const Point3& b = m.positions[p.vertices[(e + 1) % 3]];
            const Point3 mid = 0.5f * (a + b);
            EXPECT_NEAR(signed_distance_inside(outline, {mid.x(), mid.z()}), 0.0, tol)
                << "a contact edge off the outline";
            ++marked;
        }
    }
    EXPECT_GT(inside, 0u);
    EXPECT_GT(marked, 0u);

    // The same panel a metre down is no near occluder: the ceiling is not cut.
    const Scene far = scene_of({floor_quad("ceiling", 0, 0, 6, 6, y, false),
                                floor_quad("panel", x0, z0, x1, z1, y - 1.0f, false)});
    EXPECT_EQ(patch(far, 0.4f).repair.contacts.near_pairs, 0u);
}

TEST(Contacts, ResolveLeavesSurfacesWithoutContactsAlone) {
    std::vector<ContactSurface> surfaces(1);
    surfaces[0].positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    surfaces[0].triangles = {{0, 1, 2}, {0, 2, 3}};
    surfaces[0].face_material = {0, 0};
    surfaces[0].source_face = {0, 1};
    const ContactReport r = resolve_contacts(surfaces);
    EXPECT_EQ(r.faces_split, 0u);
    EXPECT_EQ(r.hidden_faces, 0u);
    EXPECT_EQ(surfaces[0].triangles.size(), 2u);
    EXPECT_EQ(surfaces[0].contact_edges, (std::vector<std::uint8_t>{0, 0}));
}

}  // namespace
}  // namespace radbake::mesh

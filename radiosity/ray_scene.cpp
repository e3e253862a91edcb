#include "radiosity/ray_scene.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace radbake::radiosity {
namespace {

// Embree's error callback is C code calling back into us: it must not throw. It records the
// message; the constructor turns a recorded error into an exception once Embree has returned.
struct ErrorLog {
    std::mutex mutex;
    std::string message;
};

void on_embree_error(void* user, RTCError code, const char* text) {
    auto* log = static_cast<ErrorLog*>(user);
    std::lock_guard lock(log->mutex);
    if (log->message.empty()) {
        log->message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                       (text ? text : "(no message)");
    }
}

struct SphereData {
    std::vector<SphereShape> spheres;
};

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
    const auto* data = static_cast<const SphereData*>(args->geometryUserPtr);
    const SphereShape& s = data->spheres[args->primID];
    RTCBounds* b = args->bounds_o;
    b->lower_x = s.center.x() - s.radius;
    b->lower_y = s.center.y() - s.radius;
    b->lower_z = s.center.z() - s.radius;
    b->upper_x = s.center.x() + s.radius;
    b->upper_y = s.center.y() + s.radius;
    b->upper_z = s.center.z() + s.radius;
}

// Smallest root t of |o + t d - c| = r with t in [t_near, t_far], in double precision
// (the quadratic's stable form: q = -(b + sign(b) sqrt(disc)), roots q/a and c/q). NaN if none.
double sphere_hit(const SphereShape& s, const double o[3], const double d[3], double t_near,
                  double t_far) {
    const double oc[3] = {o[0] - s.center.x(), o[1] - s.center.y(), o[2] - s.center.z()};
    const double a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double half_b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
    const double r = s.radius;
    // disc/4 = half_b^2 - a (|oc|^2 - r^2), written as a r^2 - |oc x d|^2-like form for accuracy.
    const double ox = oc[1] * d[2] - oc[2] * d[1];
    const double oy = oc[2] * d[0] - oc[0] * d[2];
    const double oz = oc[0] * d[1] - oc[1] * d[0];
    const double disc = a * r * r - (ox * ox + oy * oy + oz * oz);
    if (disc < 0.0 || a == 0.0) return std::nan("");
    const double q = -(half_b + std::copysign(std::sqrt(disc), half_b));
    double t0 = q / a;
    double t1 = q != 0.0 ? (oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - r * r) / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 >= t_near && t0 <= t_far) return t0;
    if (t1 >= t_near && t1 <= t_far) return t1;
    return std::nan("");
}

void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
    const auto* data = static_cast<const SphereData*>(args->geometryUserPtr);
    const SphereShape& s = data->spheres[args->primID];
    RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned n = args->N;
        const double o[3] = {RTCRayN_org_x(rays, n, i), RTCRayN_org_y(rays, n, i),
                             RTCRayN_org_z(rays, n, i)};
        const double d[3] = {RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i),
                             RTCRayN_dir_z(rays, n, i)};
        const double t = sphere_hit(s, o, d, RTCRayN_tnear(rays, n, i), RTCRayN_tfar(rays, n, i));
        if (std::isnan(t)) continue;
        RTCRayN_tfar(rays, n, i) = static_cast<float>(t);
        const double inv_r = 1.0 / s.radius;
        RTCHitN_Ng_x(hits, n, i) = static_cast<float>((o[0] + t * d[0] - s.center.x()) * inv_r);
        RTCHitN_Ng_y(hits, n, i) = static_cast<float>((o[1] + t * d[1] - s.center.y()) * inv_r);
        RTCHitN_Ng_z(hits, n, i) = static_cast<float>((o[2] + t * d[2] - s.center.z()) * inv_r);
        RTCHitN_u(hits, n, i) = 0.0f;
        RTCHitN_v(hits, n, i) = 0.0f;
        RTCHitN_primID(hits, n, i) = args->primID;
        RTCHitN_geomID(hits, n, i) = args->geomID;
        RTCHitN_instID(hits, n, i, 0) = args->context->instID[0];
    }
}

void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
    const auto* data = static_cast<const SphereData*>(args->geometryUserPtr);
    const SphereShape& s = data->spheres[args->primID];
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned n = args->N;
        const double o[3] = {RTCRayN_org_x(args->ray, n, i), RTCRayN_org_y(args->ray, n, i),
                             RTCRayN_org_z(args->ray, n, i)};
        const double d[3] = {RTCRayN_dir_x(args->ray, n, i), RTCRayN_dir_y(args->ray, n, i),
                             RTCRayN_dir_z(args->ray, n, i)};
        const double t =
            sphere_hit(s, o, d, RTCRayN_tnear(args->ray, n, i), RTCRayN_tfar(args->ray, n, i));
        if (!std::isnan(t)) RTCRayN_tfar(args->ray, n, i) = -k_infinity;
    }
}

RTCRay to_embree(const Ray& r) {
    RTCRay e;
    e.org_x = r.origin.x();
    e.org_y = r.origin.y();
    e.org_z = r.origin.z();
    e.tnear = r.t_near;
    e.dir_x = r.direction.x();
    e.dir_y = r.direction.y();
    e.dir_z = r.direction.z();
    e.time = 0.0f;
    e.tfar = r.t_far;
    e.mask = 0xFFFFFFFFu;
    e.id = 0;
    e.flags = 0;
    return e;
}

/// Where a quad of Embree's geometry comes from. Embree takes a quad (v0, v1, v2, v3) as the
/// two triangles (v0, v1, v3) and (v2, v3, v1); `triangle` holds the mesh's triangles they are
/// (the second only when `paired`; else v3 = v2 and the quad is one triangle). The mesh
/// triangle's vertices 1 and 2, whose barycentrics Hit keeps as u and v, are the quad triangle's
/// corners u_corner and v_corner.
struct QuadSource {
    std::array<std::uint32_t, 2> triangle = {k_no_hit, k_no_hit};
    std::array<std::uint8_t, 2> u_corner = {1, 1}, v_corner = {2, 2};
    bool paired = false;
};

/// The rotation r of triangle b = (b0, b1, b2) and the vertex that makes the quad when b shares
/// the edge of a = (p, x, y) from y to x, with its third corner q, as (q, y, x) rotated by r:
/// b_r = q, b_{r+1} = y, b_{r+2} = x. Returns -1 when it shares no such edge.
int shared_edge_rotation(const std::array<std::uint32_t, 3>& b, std::uint32_t p, std::uint32_t x,
                         std::uint32_t y) {
    for (int r = 0; r < 3; ++r) {
        if (b[(r + 1) % 3] == y && b[(r + 2) % 3] == x && b[r] != p) return r;
    }
    return -1;
}

/// A mesh as Embree quads: each triangle is paired with the next one when the two share an edge
/// in opposite directions (as a polygon fan's neighbours do), else it makes a quad alone. The
/// quads' vertex indices go to `indices` (4 per quad).
std::vector<QuadSource> pair_triangles(std::span<const std::array<std::uint32_t, 3>> triangles,
                                       std::vector<std::uint32_t>& indices) {
    std::vector<QuadSource> quads;
    indices.clear();
    // A quad triangle rotated by r from the mesh triangle: the mesh's vertex k is its corner
    // (k - r) mod 3.
    const auto set_corners = [](QuadSource& q, int t, int r) {
        q.u_corner[t] = static_cast<std::uint8_t>((4 - r) % 3);
        q.v_corner[t] = static_cast<std::uint8_t>((5 - r) % 3);
    };
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        const auto& a = triangles[i];
        QuadSource q;
        q.triangle = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
        std::array<std::uint32_t, 4> v = {a[0], a[1], a[2], a[2]};
        if (i + 1 < triangles.size()) {
            for (int ra = 0; ra < 3; ++ra) {
                const std::uint32_t p = a[ra], x = a[(ra + 1) % 3], y = a[(ra + 2) % 3];
                const int rb = shared_edge_rotation(triangles[i + 1], p, x, y);
                if (rb < 0) continue;
                q.paired = true;
                q.triangle[1] = static_cast<std::uint32_t>(i + 1);
                set_corners(q, 0, ra);
                set_corners(q, 1, rb);
                v = {p, x, triangles[i + 1][rb], y};
                ++i;
                break;
            }
        }
        indices.insert(indices.end(), v.begin(), v.end());
        quads.push_back(q);
    }
    return quads;
}

/// Fills h.prim_id, h.u and h.v from the quad Embree hit at quad coordinates (u, v): the mesh
/// triangle's own index and barycentrics (Hit's convention). Without branches: which of the two
/// triangles a ray hits is a choice no processor predicts.
void set_triangle_hit(const QuadSource& q, float u, float v, Hit& h) {
    const unsigned t = static_cast<unsigned>(q.paired) & static_cast<unsigned>(u + v > 1.0f);
    const bool second = t != 0;
    // The barycentrics of the quad triangle's corners: (v0, v1, v3) or (v2, v3, v1).
    const float w0 = select_branch_free(second, u + v - 1.0f, 1.0f - u - v);
    const float w1 = select_branch_free(second, 1.0f - u, u);
    const float w2 = select_branch_free(second, 1.0f - v, v);
    const auto corner = [&](std::uint8_t c) {
        return select_branch_free(c == 0, w0, select_branch_free(c == 1, w1, w2));
    };
    h.prim_id = q.triangle[t];
    h.u = corner(q.u_corner[t]);
    h.v = corner(q.v_corner[t]);
}

/// From Embree's primitives to the Hit's: the meshes' quads (pair_triangles) and the spheres.
struct PrimitiveMap {
    std::vector<std::vector<QuadSource>> quads;  ///< per mesh
    std::uint32_t sphere_geom_id = k_no_hit;

    /// Hit's prim_id, u and v from Embree's primID and (u, v) of geometry hit.geom_id.
    void set(unsigned prim, float u, float v, Hit& hit) const {
        if (hit.geom_id == sphere_geom_id) {
            hit.prim_id = prim;
            hit.u = u;
            hit.v = v;
        } else {
            set_triangle_hit(quads[hit.geom_id][prim], u, v, hit);
        }
    }
};

}  // namespace

// Ownership: the device owns all Embree memory; the scene holds references to its committed
// geometries, so each geometry handle is released right after it is attached. The scene is
// released before the device. SphereData must outlive the scene (the callbacks read it).
struct RayScene::Impl {
    ErrorLog errors;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    SphereData sphere_data;
    PrimitiveMap primitives;
    PacketWidth native_width = PacketWidth::eight;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    void check() {
        std::lock_guard lock(errors.mutex);
        if (!errors.message.empty()) throw std::runtime_error(errors.message);
    }
};

RayScene::RayScene(std::span<const TriangleSet> meshes, std::span<const SphereShape> spheres)
    : m_impl(std::make_unique<Impl>()) {
    prepare_thread_for_rays();
    Impl& im = *m_impl;
    im.device = rtcNewDevice(nullptr);
    if (!im.device) {
        throw std::runtime_error("Embree: cannot create a device (error " +
                                 std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) +
                                 ")");
    }
    rtcSetDeviceErrorFunction(im.device, on_embree_error, &im.errors);
    if (rtcGetDeviceProperty(im.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0) {
        im.native_width = PacketWidth::sixteen;
    }
    im.scene = rtcNewScene(im.device);
    // Two levels: each mesh's own BVH, built at high quality (spatial splits), under a tree of
    // the meshes (Embree builds that when the scene's quality is low and uses each geometry's
    // quality for its own BVH). A box of a few large quads is then no longer one leaf that every
    // ray tests whole (docs/benchmarks.md).
    rtcSetSceneBuildQuality(im.scene, RTC_BUILD_QUALITY_LOW);

    im.primitives.quads.resize(meshes.size());
    std::vector<std::uint32_t> indices;
    for (std::size_t id = 0; id < meshes.size(); ++id) {
        const TriangleSet& m = meshes[id];
        // Quads: Embree tests a quad's two triangles together, and on the scenes measured
        // (docs/benchmarks.md) rays were mostly traced faster than through triangles.
        im.primitives.quads[id] = pair_triangles(m.triangles, indices);
        RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_QUAD);
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        // An empty mesh still takes its id, so ids stay equal to mesh indices.
        const std::size_t nv = m.positions.size();
        const std::size_t nq = im.primitives.quads[id].size();
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
        auto* t = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(std::uint32_t), nq));
        im.check();
        for (std::size_t i = 0; i < nv; ++i) {
            v[3 * i + 0] = m.positions[i].x();
            v[3 * i + 1] = m.positions[i].y();
            v[3 * i + 2] = m.positions[i].z();
        }
        std::copy(indices.begin(), indices.end(), t);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(im.scene, g, static_cast<unsigned>(id));
        rtcReleaseGeometry(g);
    }

    im.primitives.sphere_geom_id = static_cast<std::uint32_t>(meshes.size());
    if (!spheres.empty()) {
        im.sphere_data.spheres.assign(spheres.begin(), spheres.end());
        RTCGeometry g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(spheres.size()));
        rtcSetGeometryUserData(g, &im.sphere_data);
        rtcSetGeometryBoundsFunction(g, sphere_bounds, nullptr);
        rtcSetGeometryIntersectFunction(g, sphere_intersect);
        rtcSetGeometryOccludedFunction(g, sphere_occluded);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(im.scene, g, im.primitives.sphere_geom_id);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(im.scene);
    im.check();
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

std::uint32_t RayScene::sphere_geom_id() const { return m_impl->primitives.sphere_geom_id; }

RayScene::PacketWidth RayScene::native_packet_width() const { return m_impl->native_width; }

Hit RayScene::intersect(const Ray& ray) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray = to_embree(ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->scene, &context, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.t = rh.ray.tfar;
    hit.normal = unit_vector(Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
    hit.geom_id = rh.hit.geomID;
    m_impl->primitives.set(rh.hit.primID, rh.hit.u, rh.hit.v, hit);
    return hit;
}

bool RayScene::occluded(const Ray& ray) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay r = to_embree(ray);
    rtcOccluded1(m_impl->scene, &context, &r);
    return r.tfar < 0.0f;
}

namespace {

// Embree's packet types and calls for the two widths RayScene offers.
template <int K>
struct Packet;
template <>
struct Packet<8> {
    using Rays = RTCRay8;
    using RayHits = RTCRayHit8;
    static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHits* r) {
        rtcIntersect8(valid, s, c, r);
    }
    static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Rays* r) {
        rtcOccluded8(valid, s, c, r);
    }
};
template <>
struct Packet<16> {
    using Rays = RTCRay16;
    using RayHits = RTCRayHit16;
    static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHits* r) {
        rtcIntersect16(valid, s, c, r);
    }
    static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Rays* r) {
        rtcOccluded16(valid, s, c, r);
    }
};

RTCIntersectContext packet_context(bool coherent) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    return context;
}

// Rays are handed to Embree in chunks, each in an order chosen for its packet traversal.
constexpr std::size_t k_chunk = 1024;

/// The order in which a chunk's rays fill their packets: `index` lists the rays' places in the
/// chunk. Embree's hybrid traversal takes a packet's rays one direction octant at a time and
/// traces an octant of few rays ray by ray; so incoherent rays are grouped by octant (a stable
/// counting sort), and each packet holds rays of one octant except at the seams between groups.
/// Coherent rays keep their order.
struct ChunkOrder {
    std::array<std::uint16_t, k_chunk> index;

    void arrange(std::span<const Ray> rays, bool coherent) {
        const std::size_t n = rays.size();
        if (coherent) {
            for (std::size_t i = 0; i < n; ++i) index[i] = static_cast<std::uint16_t>(i);
            return;
        }
        std::array<std::uint8_t, k_chunk> octant;
        std::array<std::uint16_t, 8> start{};
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3& d = rays[i].direction;
            octant[i] = static_cast<std::uint8_t>((d.x() < 0.0f ? 1 : 0) | (d.y() < 0.0f ? 2 : 0) |
                                                  (d.z() < 0.0f ? 4 : 0));
            ++start[octant[i]];
        }
        std::uint16_t sum = 0;
        for (std::uint16_t& s : start)
            sum = static_cast<std::uint16_t>(sum + std::exchange(s, sum));
        for (std::size_t i = 0; i < n; ++i)
            index[start[octant[i]]++] = static_cast<std::uint16_t>(i);
    }
};

/// Sets the fields of a packet's rays that no query changes (Embree writes only tfar and the
/// hit): time, mask, id and flags, once per batch rather than once per packet.
template <int K, class Rays>
void set_constant_fields(Rays& p) {
    for (int i = 0; i < K; ++i) {
        p.time[i] = 0.0f;
        p.mask[i] = 0xFFFFFFFFu;
        p.id[i] = static_cast<unsigned>(i);
        p.flags[i] = 0;
    }
}

// Lanes past `count` repeat the packet's first ray and are switched off in `valid`. The other
// fields are set_constant_fields'.
template <int K, class Rays>
void fill_packet(Rays& p, int (&valid)[K], std::span<const Ray> rays, const std::uint16_t* order,
                 std::size_t count) {
    for (int i = 0; i < K; ++i) {
        const bool on = static_cast<std::size_t>(i) < count;
        valid[i] = on ? -1 : 0;
        const Ray& r = rays[order[on ? i : 0]];
        p.org_x[i] = r.origin.x();
        p.org_y[i] = r.origin.y();
        p.org_z[i] = r.origin.z();
        p.dir_x[i] = r.direction.x();
        p.dir_y[i] = r.direction.y();
        p.dir_z[i] = r.direction.z();
        p.tnear[i] = r.t_near;
        p.tfar[i] = r.t_far;
    }
}

/// Calls packet(rays, lanes, count, chunk) for every packet of up to K rays of `all_rays`, each
/// chunk in the order ChunkOrder gives it: lanes[0, count) index `rays`, the chunk that starts at
/// all_rays[chunk].
template <int K, class PerPacket>
void for_each_packet(std::span<const Ray> all_rays, bool coherent, const PerPacket& packet) {
    ChunkOrder order;
    for (std::size_t chunk = 0; chunk < all_rays.size(); chunk += k_chunk) {
        const std::span<const Ray> rays =
            all_rays.subspan(chunk).first(std::min(k_chunk, all_rays.size() - chunk));
        order.arrange(rays, coherent);
        for (std::size_t base = 0; base < rays.size(); base += K) {
            packet(rays, order.index.data() + base, std::min<std::size_t>(K, rays.size() - base),
                   chunk);
        }
    }
}

template <int K>
void intersect_packets(RTCScene scene, const PrimitiveMap& primitives,
                       std::span<const Ray> all_rays, std::span<Hit> hits, bool coherent) {
    RTCIntersectContext context = packet_context(coherent);
    alignas(64) typename Packet<K>::RayHits rh;
    set_constant_fields<K>(rh.ray);
    for_each_packet<K>(
        all_rays, coherent,
        [&](std::span<const Ray> rays, const std::uint16_t* lanes, std::size_t count,
            std::size_t chunk) {
            alignas(64) int valid[K];
            fill_packet<K>(rh.ray, valid, rays, lanes, count);
            for (int i = 0; i < K; ++i) {
                rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            }
            Packet<K>::intersect(valid, scene, &context, &rh);
            for (std::size_t i = 0; i < count; ++i) {
                Hit& h = hits[chunk + lanes[i]];
                h = Hit{};
                if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
                h.t = rh.ray.tfar[i];
                h.normal = unit_vector(Vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]));
                h.geom_id = rh.hit.geomID[i];
                primitives.set(rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], h);
            }
        });
}

template <int K>
void occluded_packets(RTCScene scene, std::span<const Ray> all_rays,
                      std::span<std::uint8_t> occluded, bool coherent) {
    RTCIntersectContext context = packet_context(coherent);
    alignas(64) typename Packet<K>::Rays r;
    set_constant_fields<K>(r);
    for_each_packet<K>(all_rays, coherent,
                       [&](std::span<const Ray> rays, const std::uint16_t* lanes, std::size_t count,
                           std::size_t chunk) {
                           alignas(64) int valid[K];
                           fill_packet<K>(r, valid, rays, lanes, count);
                           Packet<K>::occluded(valid, scene, &context, &r);
                           for (std::size_t i = 0; i < count; ++i) {
                               occluded[chunk + lanes[i]] = r.tfar[i] < 0.0f ? 1 : 0;
                           }
                       });
}

}  // namespace

void RayScene::intersect(std::span<const Ray> rays, std::span<Hit> hits, bool coherent,
                         PacketWidth width) const {
    if (width == PacketWidth::native) width = m_impl->native_width;
    if (width == PacketWidth::eight) {
        intersect_packets<8>(m_impl->scene, m_impl->primitives, rays, hits, coherent);
    } else {
        intersect_packets<16>(m_impl->scene, m_impl->primitives, rays, hits, coherent);
    }
}

void RayScene::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded, bool coherent,
                        PacketWidth width) const {
    if (width == PacketWidth::native) width = m_impl->native_width;
    if (width == PacketWidth::eight) {
        occluded_packets<8>(m_impl->scene, rays, occluded, coherent);
    } else {
        occluded_packets<16>(m_impl->scene, rays, occluded, coherent);
    }
}

void prepare_thread_for_rays() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace radbake::radiosity

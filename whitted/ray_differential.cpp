#include "whitted/ray_differential.h"

#include <cmath>

#include "whitted/bsdf.h"

namespace radbake::whitted {
namespace {

std::optional<Point3> plane_hit(const Point3& o, const Vec3& d, const Point3& p, const Vec3& n) {
    const float denominator = d.dot(n);
    if (std::fabs(denominator) < 1e-12f) return std::nullopt;
    const float t = (p - o).dot(n) / denominator;
    if (!std::isfinite(t)) return std::nullopt;
    return Point3(o + t * d);
}

float wrapped_difference(float a, float b) {  // a - b, taken the short way round a unit period
    const float d = a - b;
    return d - std::round(d);
}

}  // namespace

RayDifferential camera_differential(const Camera& camera, float px, float py, const Vec2& u_lens) {
    RayDifferential d;
    const radiosity::Ray rx = camera.generate_ray(px + 1.0f, py, u_lens);
    const radiosity::Ray ry = camera.generate_ray(px, py + 1.0f, u_lens);
    d.valid = true;
    d.origin_x = rx.origin;
    d.direction_x = rx.direction;
    d.origin_y = ry.origin;
    d.direction_y = ry.direction;
    return d;
}

std::optional<OffsetPoints> offset_points(const RayDifferential& d, const Point3& p,
                                          const Vec3& n) {
    if (!d.valid) return std::nullopt;
    const auto x = plane_hit(d.origin_x, d.direction_x, p, n);
    const auto y = plane_hit(d.origin_y, d.direction_y, p, n);
    if (!x || !y) return std::nullopt;
    return OffsetPoints{*x, *y};
}

RayDifferential reflect_differential(const RayDifferential& d, const Point3& p, const Vec3& n) {
    const auto points = offset_points(d, p, n);
    if (!points) return {};
    RayDifferential out;
    out.valid = true;
    out.origin_x = points->x;
    out.origin_y = points->y;
    // reflect() takes the direction toward the viewer.
    out.direction_x = reflect(-d.direction_x.normalized(), n);
    out.direction_y = reflect(-d.direction_y.normalized(), n);
    return out;
}

RayDifferential refract_differential(const RayDifferential& d, const Point3& p, const Vec3& n,
                                     float eta) {
    const auto points = offset_points(d, p, n);
    if (!points) return {};
    // refract() wants the normal on the side the ray arrives from.
    const Vec3 wo_x = -d.direction_x.normalized(), wo_y = -d.direction_y.normalized();
    const Vec3 n_x = wo_x.dot(n) > 0 ? n : Vec3(-n), n_y = wo_y.dot(n) > 0 ? n : Vec3(-n);
    const auto tx = refract(wo_x, n_x, eta), ty = refract(wo_y, n_y, eta);
    if (!tx || !ty) return {};
    RayDifferential out;
    out.valid = true;
    out.origin_x = points->x;
    out.origin_y = points->y;
    out.direction_x = *tx;
    out.direction_y = *ty;
    return out;
}

mesh::UvFootprint triangle_footprint(const mesh::TriangleMesh& mesh, std::size_t t, const Point3& p,
                                     const std::optional<OffsetPoints>& offsets) {
    const auto& tri = mesh.triangles[t];
    const Point3& a = mesh.positions[tri[0]];
    const Point3& b = mesh.positions[tri[1]];
    const Point3& c = mesh.positions[tri[2]];
    auto uv_of = [&](const Point3& q) {
        const Vec2 w = mesh::plane_barycentric(q, a, b, c);
        return mesh.uv_at(t, w.x(), w.y());
    };
    mesh::UvFootprint f;
    f.uv = uv_of(p);
    if (offsets) {
        f.duv_dx = uv_of(offsets->x) - f.uv;
        f.duv_dy = uv_of(offsets->y) - f.uv;
    }
    return f;
}

mesh::UvFootprint sphere_footprint(const mesh::Sphere& sphere, const Point3& p,
                                   const std::optional<OffsetPoints>& offsets) {
    auto uv_of = [&](const Point3& q) { return mesh::sphere_uv((q - sphere.center).normalized()); };
    mesh::UvFootprint f;
    f.uv = uv_of(p);
    if (offsets) {
        const Vec2 x = uv_of(offsets->x), y = uv_of(offsets->y);
        f.duv_dx = Vec2(wrapped_difference(x.x(), f.uv.x()), x.y() - f.uv.y());
        f.duv_dy = Vec2(wrapped_difference(y.x(), f.uv.x()), y.y() - f.uv.y());
    }
    return f;
}

}  // namespace radbake::whitted

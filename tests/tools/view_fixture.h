#pragma once
// Test helpers for the view tests: small .vtp files with the arrays of the bake's radiosity.vtp
// (docs/bake-format.md), written with vtkXMLPolyDataWriter, and the pinhole projection of
// docs/design.md to find where a point lands in the picture.
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/atomic_file.h"
#include "mesh/math.h"
#include "mesh/scene.h"
#include "view_png.h"

namespace radbake::test {

/// A patch-to-be: a planar quad (corners counter-clockwise seen from its front) split into an
/// n x n grid of cells, two triangles each. The front radiance of cell (i, j) is `radiance`
/// times (1 + gradient * (i + j) / (2n)), so a wall is not one flat colour.
struct FixtureQuad {
    std::array<Point3, 4> corners;
    Rgb radiance = Rgb::Zero();       ///< front, W sr^-1 m^-2
    Rgb back_radiance = Rgb::Zero();  ///< back side, W sr^-1 m^-2 (stored as radiosity_back)
    Rgb emission = Rgb::Zero();
    Rgb reflectance = Rgb::Constant(0.5f);
    int material = 0;
    int grid = 4;
    float gradient = 0.0f;
};

/// Writes the quads as a .vtp with cell arrays radiosity, radiosity_back, radiance, emission,
/// reflectance, area, patch_id, material, point array radiance, and a field-data string array
/// of material names. Every triangle has its own three points.
inline void write_fixture_vtp(const std::vector<FixtureQuad>& quads,
                              const std::filesystem::path& path) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> polys;
    auto rgb_array = [](const char* name) {
        vtkNew<vtkFloatArray> a;
        a->SetName(name);
        a->SetNumberOfComponents(3);
        return a;
    };
    auto radiosity = rgb_array("radiosity");
    auto radiosity_back = rgb_array("radiosity_back");
    auto radiance = rgb_array("radiance");
    auto emission = rgb_array("emission");
    auto reflectance = rgb_array("reflectance");
    auto point_radiance = rgb_array("radiance");
    vtkNew<vtkFloatArray> area;
    area->SetName("area");
    vtkNew<vtkIntArray> patch_id, material;
    patch_id->SetName("patch_id");
    material->SetName("material");

    int next_patch = 0;
    for (const FixtureQuad& q : quads) {
        auto at = [&](double u, double v) -> Point3 {
            const Point3 a = q.corners[0] + (q.corners[1] - q.corners[0]) * float(u);
            const Point3 b = q.corners[3] + (q.corners[2] - q.corners[3]) * float(u);
            return a + (b - a) * float(v);
        };
        const int n = q.grid;
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < n; ++j) {
                const Point3 p00 = at(double(i) / n, double(j) / n);
                const Point3 p10 = at(double(i + 1) / n, double(j) / n);
                const Point3 p11 = at(double(i + 1) / n, double(j + 1) / n);
                const Point3 p01 = at(double(i) / n, double(j + 1) / n);
                const float shade = 1.0f + q.gradient * float(i + j) / float(2 * n);
                const Rgb front = q.radiance * shade;
                for (const std::array<Point3, 3>& tri :
                     {std::array<Point3, 3>{p00, p10, p11}, std::array<Point3, 3>{p00, p11, p01}}) {
                    vtkIdType ids[3];
                    for (int k = 0; k < 3; ++k) {
                        ids[k] = points->InsertNextPoint(tri[k].x(), tri[k].y(), tri[k].z());
                        const Rgb corner = front * (0.8f + 0.2f * float(k));
                        point_radiance->InsertNextTuple3(corner[0], corner[1], corner[2]);
                    }
                    polys->InsertNextCell(3, ids);
                    const Rgb b = front * k_pi, bb = q.back_radiance * k_pi;
                    radiosity->InsertNextTuple3(b[0], b[1], b[2]);
                    radiosity_back->InsertNextTuple3(bb[0], bb[1], bb[2]);
                    radiance->InsertNextTuple3(front[0], front[1], front[2]);
                    emission->InsertNextTuple3(q.emission[0], q.emission[1], q.emission[2]);
                    reflectance->InsertNextTuple3(q.reflectance[0], q.reflectance[1],
                                                  q.reflectance[2]);
                    area->InsertNextValue(0.5f * (tri[1] - tri[0]).cross(tri[2] - tri[0]).norm());
                    patch_id->InsertNextValue(next_patch++);
                    material->InsertNextValue(q.material);
                }
            }
        }
    }
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetPolys(polys);
    for (vtkDataArray* a :
         std::initializer_list<vtkDataArray*>{radiosity, radiosity_back, radiance, emission,
                                              reflectance, area, patch_id, material}) {
        data->GetCellData()->AddArray(a);
    }
    data->GetPointData()->AddArray(point_radiance);
    vtkNew<vtkStringArray> names;
    names->SetName("material_names");
    for (const char* name : {"white", "red", "green", "lamp"}) names->InsertNextValue(name);
    data->GetFieldData()->AddArray(names);

    // Atomically: ctest runs the tests of one program as parallel processes sharing fixtures.
    std::filesystem::create_directories(path.parent_path());
    write_atomically(path, [&](const std::filesystem::path& temporary) {
        vtkNew<vtkXMLPolyDataWriter> writer;
        writer->SetFileName(temporary.c_str());
        writer->SetInputData(data);
        writer->SetDataModeToBinary();
        writer->SetCompressorTypeToZLib();
        if (writer->Write() == 0)
            throw std::runtime_error(path.string() + ": cannot write fixture");
    });
}

/// The lamp of docs/design.md's Cornell box, 0.1 mm below the ceiling, facing down.
inline std::array<Point3, 4> cornell_lamp() {
    return {Point3(343, 548.7f, 227), Point3(343, 548.7f, 332), Point3(213, 548.7f, 332),
            Point3(213, 548.7f, 227)};
}

/// The Cornell box walls and lamp (no blocks) with made-up but plausible radiance: walls a few
/// tenths of a W sr^-1 m^-2 with gradients, the lamp its emission (18.4, 14.0, 6.75). Outer
/// sides are unlit (back radiance 0), as in a real bake.
inline std::vector<FixtureQuad> cornell_fixture() {
    const Rgb white(0.25f, 0.2f, 0.19f), red(0.25f, 0.02f, 0.02f), green(0.04f, 0.16f, 0.03f);
    std::vector<FixtureQuad> q;
    auto wall = [&](std::array<Point3, 4> c, Rgb radiance, int material) {
        FixtureQuad f;
        f.corners = c;
        f.radiance = radiance;
        f.material = material;
        f.grid = 6;
        f.gradient = 0.6f;
        q.push_back(f);
    };
    wall({Point3(552.8f, 0, 0), Point3(0, 0, 0), Point3(0, 0, 559.2f), Point3(549.6f, 0, 559.2f)},
         white, 0);
    wall({Point3(556, 548.8f, 0), Point3(556, 548.8f, 559.2f), Point3(0, 548.8f, 559.2f),
          Point3(0, 548.8f, 0)},
         white, 0);
    wall({Point3(549.6f, 0, 559.2f), Point3(0, 0, 559.2f), Point3(0, 548.8f, 559.2f),
          Point3(556, 548.8f, 559.2f)},
         white, 0);
    wall({Point3(0, 0, 559.2f), Point3(0, 0, 0), Point3(0, 548.8f, 0), Point3(0, 548.8f, 559.2f)},
         green, 2);
    wall({Point3(552.8f, 0, 0), Point3(549.6f, 0, 559.2f), Point3(556, 548.8f, 559.2f),
          Point3(556, 548.8f, 0)},
         red, 1);
    FixtureQuad lamp;
    lamp.corners = cornell_lamp();
    lamp.emission = Rgb(18.387f, 13.9873f, 6.75357f);
    lamp.radiance = lamp.emission + Rgb::Constant(0.2f);
    lamp.reflectance = Rgb::Constant(0.78f);
    lamp.material = 3;
    lamp.grid = 2;
    q.push_back(lamp);
    return q;
}

inline mesh::Camera cornell_camera(int width = 256, int height = 256) {
    mesh::Camera c;
    c.position = Point3(278, 273, -800);
    c.look_at = Point3(278, 273, -799);
    c.up = Vec3(0, 1, 0);
    c.fov_y_degrees = 39.3077f;
    c.width = width;
    c.height = height;
    return c;
}

/// Where `p` lands in the picture of `camera` (pixel units, x right, y down; docs/design.md).
inline Vec2 project(const mesh::Camera& camera, const Point3& p) {
    const Vec3 forward = (camera.look_at - camera.position).normalized();
    const Vec3 right = forward.cross(camera.up).normalized();
    const Vec3 up = right.cross(forward);
    const Vec3 d = p - camera.position;
    const float tan_half = std::tan(0.5f * camera.fov_y_degrees * k_pi / 180.0f);
    const float z = d.dot(forward);
    const float half_h = 0.5f * float(camera.height);
    return Vec2(0.5f * float(camera.width) + d.dot(right) / (z * tan_half) * half_h,
                half_h - d.dot(up) / (z * tan_half) * half_h);
}

/// How the lamp stands out in a true-colour view from `camera`: whether the brightest pixel is
/// on the lamp's outline (its projected trapezoid, 1.5 px of slack), the dimmest pixel at least
/// 1 px inside it, and the brightest pixel more than 1.5 px outside it.
struct LampCheck {
    bool brightest_on_lamp = false;
    double dimmest_inside = 1e9;
    double brightest_outside = -1.0;
    double outline_area = 0.0;  ///< pixels^2
};

inline LampCheck check_lamp(const Rgb8Image& image, const mesh::Camera& camera) {
    std::vector<Vec2> outline;
    for (const Point3& corner : cornell_lamp()) outline.push_back(project(camera, corner));
    double area = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
        const Vec2& a = outline[i];
        const Vec2& b = outline[(i + 1) % 4];
        area += 0.5 * (a.x() * b.y() - b.x() * a.y());
    }
    // Signed distance of the pixel centre to every edge, positive inside, at least `margin`.
    auto inside = [&](int x, int y, float margin) {
        const Vec2 p(float(x) + 0.5f, float(y) + 0.5f);
        for (std::size_t i = 0; i < 4; ++i) {
            const Vec2 a = outline[i], b = outline[(i + 1) % 4];
            const Vec2 e = (b - a).normalized();
            const float d =
                (area > 0 ? 1.0f : -1.0f) * (e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x()));
            if (d < margin) return false;
        }
        return true;
    };
    LampCheck check;
    check.outline_area = std::abs(area);
    double brightest = -1.0;
    int bx = -1, by = -1;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const double b = image.brightness(x, y);
            if (b > brightest) {
                brightest = b;
                bx = x;
                by = y;
            }
            if (!inside(x, y, -1.5f))
                check.brightest_outside = std::max(check.brightest_outside, b);
            if (inside(x, y, 1.0f)) check.dimmest_inside = std::min(check.dimmest_inside, b);
        }
    }
    check.brightest_on_lamp = bx >= 0 && inside(bx, by, -1.5f);
    return check;
}

}  // namespace radbake::test

#pragma once
// A hand-built bake of one triangle patch (3 shading vertices), for the tests of the bake's
// files: small enough that every byte offset is known, valid enough for every reader and writer.
#include "radiosity/bake.h"

namespace radbake::radiosity {

inline Bake one_patch_bake() {
    Bake bake;
    bake.scene_hash = 42;
    bake.material_names = {"grey"};
    mesh::PatchMesh& m = bake.patches;
    m.max_edge = 1;
    m.positions = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0, 1, 0)};
    mesh::Patch p{};
    p.vertices = {0, 1, 2};
    p.area = 0.5f;
    p.centroid = Point3(1.f / 3, 1.f / 3, 0);
    p.normal = Vec3(0, 0, 1);
    p.reflectance = Rgb::Constant(0.5f);
    p.emittance = Rgb::Zero();
    m.patches = {p};
    bake.radiosity = {Rgb(1, 2, 3), Rgb::Zero()};
    bake.indirect = {Rgb(0.5f, 1, 1.5f), Rgb::Zero()};
    VertexRadiance& v = bake.vertices;
    v.positions = m.positions;
    v.source_vertex = {0, 1, 2};
    v.radiance_front.assign(3, Rgb::Constant(0.3f));
    v.radiance_back.assign(3, Rgb::Zero());
    v.indirect_front.assign(3, Rgb::Constant(0.1f));
    v.indirect_back.assign(3, Rgb::Zero());
    v.corners = {{0, 1, 2}};
    return bake;
}

}  // namespace radbake::radiosity

#include "radiosity/bake.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "mesh/errors.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake_file.h"
#include "radiosity/bake_writers.h"
#include "scratch.h"

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const fs::path dir = radbake_test::scratch_dir() / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::vector<char> file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const fs::path& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

BakeOptions small_options() {
    BakeOptions options;
    options.patches.target_count = 1200;
    options.form_factors.rays_per_patch = 64;
    return options;
}

const mesh::Scene& cornell_box() {
    static const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    return scene;
}

/// One small bake of the Cornell box shared by the tests (about a second).
const Bake& small_bake() {
    static const Bake bake = run_bake(cornell_box(), small_options());
    return bake;
}

// The method `--method auto` chooses: hierarchical for diffuse scenes, flat where only it carries
// the light (mirror or glass surfaces, a sky); an unused mirror material does not count.
TEST(Bake, PreferredMethodFollowsWhatTheSceneNeeds) {
    EXPECT_EQ(preferred_method(mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json")),
              BakeMethod::hierarchical);
    EXPECT_EQ(preferred_method(mesh::load_scene(RADBAKE_DATA_DIR "/scenes/cornell-mirror.json")),
              BakeMethod::flat);
    EXPECT_EQ(preferred_method(mesh::load_scene(RADBAKE_DATA_DIR "/scenes/glass-sphere.json")),
              BakeMethod::flat);
    EXPECT_EQ(preferred_method(mesh::load_scene(RADBAKE_DATA_DIR "/cornell-sky/scene.json")),
              BakeMethod::flat);
    mesh::Scene unused = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    mesh::Material mirror;
    mirror.name = "unused mirror";
    mirror.type = mesh::MaterialType::mirror;
    unused.materials.push_back(mirror);
    EXPECT_EQ(preferred_method(unused), BakeMethod::hierarchical);
    mesh::Sphere ball;
    ball.material = static_cast<std::uint32_t>(unused.materials.size() - 1);
    unused.spheres.push_back(ball);
    EXPECT_EQ(preferred_method(unused), BakeMethod::flat);
}

TEST(Bake, RunsEveryPhaseAndFillsTheStats) {
    std::set<std::string> phases;
    const Bake bake =
        run_bake(cornell_box(), small_options(),
                 [&](std::string_view phase, std::uint64_t done, std::uint64_t total) {
                     EXPECT_LE(done, total);
                     phases.insert(std::string(phase));
                 });
    EXPECT_EQ(phases, (std::set<std::string>{"patching", "form factors", "solve"}));
    const BakeStats& s = bake.stats;
    EXPECT_EQ(bake.scene_hash, cornell_box().content_hash());
    EXPECT_EQ(s.patches, bake.patches.patches.size());
    EXPECT_NEAR(double(s.patches), 1200.0, 12.0);
    EXPECT_EQ(s.unknowns, 2 * s.patches);
    EXPECT_EQ(bake.radiosity.size(), s.unknowns);
    EXPECT_EQ(bake.indirect.size(), s.unknowns);
    EXPECT_EQ(bake.vertices.corners.size(), s.patches);
    EXPECT_EQ(s.shading_vertices, bake.vertices.positions.size());
    EXPECT_GT(s.form_factors.rays_cast, 0u);
    EXPECT_GT(s.form_factors.nonzeros, 0u);
    EXPECT_GT(s.iterations, 0);
    EXPECT_TRUE(s.converged);
    EXPECT_LE(s.final_residual, 1e-4);
    EXPECT_FALSE(s.history.empty());
    for (const double t : {s.seconds.patching, s.seconds.form_factors, s.seconds.solve}) {
        EXPECT_GE(t, 0.0);
        EXPECT_LE(t, s.seconds.total);
    }
    // The report carries the solver's balance: emitted = absorbed + escaped to the solver's
    // tolerance. It holds by construction (`escaped` comes from the column sums of the same F),
    // so it only checks that the report is filled in; the escape itself is checked against the
    // opening's analytic form factor in energy_test.cpp and against the lost rays in
    // form_factors_cornell_slow_test.cpp (at 64 rays per patch the lamp's few rays make the
    // lost-ray estimate 4-6% noisy here).
    for (int c = 0; c < 3; ++c) {
        const auto& e = s.energy;
        EXPECT_NEAR(e.absorbed[c] + e.escaped[c], e.emitted[c], 1e-3 * e.emitted[c]);
        EXPECT_GT(e.escaped[c], 0.2 * e.emitted[c]);  // the open front lets a good part out
    }
}

TEST(Bake, IndirectIsTheNonNegativeRestAfterEmissionAndDirectLight) {
    const Bake& bake = small_bake();
    bool some_indirect = false;
    for (std::size_t u = 0; u < bake.radiosity.size(); ++u) {
        const mesh::Patch& p = bake.patches.patches[u / 2];
        const Rgb emitted = u % 2 == 0 ? p.emittance : Rgb::Zero();
        EXPECT_TRUE((bake.indirect[u] >= 0.0f).all());
        EXPECT_TRUE((bake.indirect[u] <= bake.radiosity[u] - emitted + 1e-4f).all()) << u;
        some_indirect |= bake.indirect[u][0] > 0;
    }
    EXPECT_TRUE(some_indirect);
    // The ceiling sees no emitter front (the lamp faces down): all its light is indirect.
    for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
        const mesh::Patch& patch = bake.patches.patches[p];
        if (patch.normal.y() < -0.99f && (patch.emittance == 0.0f).all() &&
            patch.centroid.y() > 548) {
            EXPECT_TRUE(((bake.indirect[2 * p] - bake.radiosity[2 * p]).abs() <=
                         1e-4f * bake.radiosity[2 * p] + 1e-6f)
                            .all());
        }
    }
}

TEST(Bake, VtpReadsBackWithEveryArrayAndSize) {
    const Bake& bake = small_bake();
    const fs::path dir = scratch("vtp");
    write_bake(bake, dir);
    for (const char* f : {"radiosity.vtp", "baked.ply", "bake.json", "bake.bin"}) {
        EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    }
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((dir / "radiosity.vtp").c_str());
    reader->Update();
    ASSERT_EQ(reader->GetErrorCode(), 0u);
    vtkPolyData* poly = reader->GetOutput();
    const auto patches = static_cast<vtkIdType>(bake.patches.patches.size());
    ASSERT_EQ(poly->GetNumberOfCells(), patches);
    ASSERT_EQ(poly->GetNumberOfPoints(), static_cast<vtkIdType>(bake.vertices.positions.size()));
    const std::vector<std::pair<const char*, int>> cell_arrays = {
        {"radiosity", 3},   {"radiosity_back", 3}, {"radiance", 3}, {"emission", 3},
        {"reflectance", 3}, {"area", 1},           {"patch_id", 1}, {"material", 1}};
    for (const auto& [name, components] : cell_arrays) {
        vtkDataArray* array = poly->GetCellData()->GetArray(name);
        ASSERT_NE(array, nullptr) << name;
        EXPECT_EQ(array->GetNumberOfTuples(), patches) << name;
        EXPECT_EQ(array->GetNumberOfComponents(), components) << name;
    }
    vtkDataArray* point_radiance = poly->GetPointData()->GetArray("radiance");
    ASSERT_NE(point_radiance, nullptr);
    EXPECT_EQ(point_radiance->GetNumberOfTuples(), poly->GetNumberOfPoints());
    EXPECT_EQ(point_radiance->GetNumberOfComponents(), 3);
    auto* names =
        vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("material_names"));
    ASSERT_NE(names, nullptr);
    ASSERT_EQ(names->GetNumberOfValues(), static_cast<vtkIdType>(cornell_box().materials.size()));
    EXPECT_EQ(names->GetValue(0), cornell_box().materials[0].name);

    // Values: cell radiance is radiosity / pi, point radiance the shading vertices', cells use
    // the shading vertices as corners.
    vtkDataArray* radiosity = poly->GetCellData()->GetArray("radiosity");
    vtkDataArray* radiance = poly->GetCellData()->GetArray("radiance");
    vtkDataArray* id = poly->GetCellData()->GetArray("patch_id");
    for (vtkIdType p = 0; p < patches; p += 97) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_FLOAT_EQ(float(radiosity->GetComponent(p, c)), bake.radiosity[2 * p][c]);
            EXPECT_NEAR(radiance->GetComponent(p, c), bake.radiosity[2 * p][c] / M_PI,
                        1e-6 * (1 + bake.radiosity[2 * p][c]));
        }
        EXPECT_EQ(id->GetComponent(p, 0), double(p));
        vtkNew<vtkIdList> ids;
        poly->GetCellPoints(p, ids);
        ASSERT_EQ(ids->GetNumberOfIds(), 3);
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(ids->GetId(k), vtkIdType(bake.vertices.corners[p][k]));
    }
    for (vtkIdType v = 0; v < poly->GetNumberOfPoints(); v += 53) {
        EXPECT_FLOAT_EQ(float(point_radiance->GetComponent(v, 1)),
                        bake.vertices.radiance_front[v][1]);
    }
}

TEST(Bake, BakeFileRoundTripsExactly) {
    const Bake& bake = small_bake();
    const fs::path dir = scratch("roundtrip");
    write_bake_file(bake, dir / "bake.bin");
    const Bake back = read_bake(dir);
    EXPECT_EQ(back.scene_hash, bake.scene_hash);
    EXPECT_EQ(back.patches.positions, bake.patches.positions);
    ASSERT_EQ(back.patches.patches.size(), bake.patches.patches.size());
    for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
        const mesh::Patch &a = bake.patches.patches[p], &b = back.patches.patches[p];
        EXPECT_EQ(a.vertices, b.vertices);
        EXPECT_EQ(a.object, b.object);
        EXPECT_EQ(a.source_face, b.source_face);
        EXPECT_EQ(a.material, b.material);
        EXPECT_EQ(a.area, b.area);
        EXPECT_EQ(a.centroid, b.centroid);
        EXPECT_EQ(a.normal, b.normal);
        EXPECT_TRUE((a.reflectance == b.reflectance).all());
        EXPECT_TRUE((a.emittance == b.emittance).all());
    }
    auto same = [](const std::vector<Rgb>& x, const std::vector<Rgb>& y) {
        if (x.size() != y.size()) return false;
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (!(x[i] == y[i]).all()) return false;
        }
        return true;
    };
    EXPECT_TRUE(same(back.radiosity, bake.radiosity));
    EXPECT_TRUE(same(back.indirect, bake.indirect));
    EXPECT_EQ(back.vertices.corners, bake.vertices.corners);
    EXPECT_EQ(back.vertices.positions, bake.vertices.positions);
    EXPECT_EQ(back.vertices.source_vertex, bake.vertices.source_vertex);
    EXPECT_TRUE(same(back.vertices.radiance_front, bake.vertices.radiance_front));
    EXPECT_TRUE(same(back.vertices.radiance_back, bake.vertices.radiance_back));
    EXPECT_TRUE(same(back.vertices.indirect_front, bake.vertices.indirect_front));
    EXPECT_TRUE(same(back.vertices.indirect_back, bake.vertices.indirect_back));
    EXPECT_EQ(back.patches.max_edge, bake.patches.max_edge);
    EXPECT_EQ(back.stats.patches, bake.stats.patches);
    // Written again, the bake gives the same bytes.
    write_bake_file(back, dir / "again.bin");
    EXPECT_EQ(file_bytes(dir / "again.bin"), file_bytes(dir / "bake.bin"));
}

TEST(Bake, MissingOrCorruptBakeFilesThrowInputErrorNamingTheFile) {
    const Bake& bake = small_bake();
    const fs::path dir = scratch("corrupt");
    EXPECT_THROW(read_bake(dir), InputError);  // missing
    write_bake_file(bake, dir / "bake.bin");
    const std::vector<char> good = file_bytes(dir / "bake.bin");
    auto expect_rejected = [&](const std::vector<char>& bytes, const char* what) {
        put_bytes(dir / "bake.bin", bytes);
        try {
            read_bake(dir);
            ADD_FAILURE() << what << " was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("bake.bin"), std::string::npos) << e.what();
        }
    };
    std::vector<char> flipped = good;
    flipped[good.size() / 2] ^= 0x10;
    expect_rejected(flipped, "a flipped bit");
    expect_rejected(std::vector<char>(good.begin(), good.begin() + long(good.size() / 3)),
                    "a truncated file");
    std::vector<char> magic = good;
    magic[0] = 'X';
    expect_rejected(magic, "a bad magic");
    std::vector<char> version = good;
    version[8] = 99;
    expect_rejected(version, "another version");
    expect_rejected({}, "an empty file");
    put_bytes(dir / "bake.bin", good);
    EXPECT_NO_THROW(read_bake(dir));
}

TEST(Bake, PlyIsAValidBinaryPlyOfTheShadingVertices) {
    const Bake& bake = small_bake();
    const fs::path dir = scratch("ply");
    write_ply(bake, dir / "baked.ply");
    const std::vector<char> bytes = file_bytes(dir / "baked.ply");
    const std::string text(bytes.begin(), bytes.end());
    const std::size_t end = text.find("end_header\n");
    ASSERT_NE(end, std::string::npos);
    const std::string header = text.substr(0, end);
    EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    const std::size_t vertices = bake.vertices.positions.size();
    const std::size_t faces = bake.vertices.corners.size();
    EXPECT_NE(header.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
    EXPECT_NE(header.find("element face " + std::to_string(faces) + "\n"), std::string::npos);
    for (const char* p : {"property float radiance_r", "property float radiance_g",
                          "property float radiance_b", "property uchar red", "property uchar green",
                          "property uchar blue", "property list uchar uint vertex_indices"}) {
        EXPECT_NE(header.find(p), std::string::npos) << p;
    }
    const std::size_t body = end + std::strlen("end_header\n");
    constexpr std::size_t k_vertex_bytes = 6 * 4 + 3, k_face_bytes = 1 + 3 * 4;
    ASSERT_EQ(bytes.size(), body + vertices * k_vertex_bytes + faces * k_face_bytes);
    for (std::size_t v = 0; v < vertices; v += 31) {
        const char* record = bytes.data() + body + v * k_vertex_bytes;
        float xyz_radiance[6];
        std::memcpy(xyz_radiance, record, sizeof xyz_radiance);
        EXPECT_EQ(xyz_radiance[0], bake.vertices.positions[v].x());
        EXPECT_EQ(xyz_radiance[4], bake.vertices.radiance_front[v][1]);
        EXPECT_EQ(static_cast<std::uint8_t>(record[24]),
                  srgb_byte(bake.vertices.radiance_front[v][0]));
    }
    for (std::size_t f = 0; f < faces; ++f) {
        const char* record = bytes.data() + body + vertices * k_vertex_bytes + f * k_face_bytes;
        ASSERT_EQ(record[0], 3);
        std::uint32_t ids[3];
        std::memcpy(ids, record + 1, sizeof ids);
        for (int k = 0; k < 3; ++k) ASSERT_LT(ids[k], vertices);
        ASSERT_EQ(ids[0], bake.vertices.corners[f][0]);
    }
    EXPECT_EQ(srgb_byte(0.0f), 0);
    EXPECT_EQ(srgb_byte(1.0f), 255);
    EXPECT_EQ(srgb_byte(2.0f), 255);
    EXPECT_EQ(srgb_byte(0.2158605f), 128);  // encodes to 128 / 255
}

TEST(Bake, JsonReportHasTheCountsTimesAndEnergy) {
    const Bake& bake = small_bake();
    const fs::path dir = scratch("json");
    write_bake_json(bake, dir / "bake.json");
    std::ifstream in(dir / "bake.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["patches"]["count"].get<std::size_t>(), bake.stats.patches);
    EXPECT_EQ(j["form_factors"]["rays_cast"].get<std::uint64_t>(),
              bake.stats.form_factors.rays_cast);
    EXPECT_EQ(j["form_factors"]["nonzeros"].get<std::uint64_t>(), bake.stats.form_factors.nonzeros);
    EXPECT_GT(j["form_factors"]["bytes"].get<std::uint64_t>(), 0u);
    EXPECT_EQ(j["solver"]["iterations"].get<int>(), bake.stats.iterations);
    EXPECT_EQ(j["solver"]["history"].size(), bake.stats.history.size());
    EXPECT_NE(j["scene"]["path"].get<std::string>().find("scene.json"), std::string::npos);
    EXPECT_EQ(j["scene"]["hash"].get<std::string>().size(), 16u);
    for (const char* phase : {"patching", "form_factors", "solve", "total"}) {
        EXPECT_GE(j["seconds"][phase].get<double>(), 0.0) << phase;
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(j["energy"]["emitted"][c].get<double>(), bake.stats.energy.emitted[c], 1e-6);
    }
}

TEST(Bake, ContrastRefinementSpendsTheCountWhereRadiosityChanges) {
    // The Cornell box has shadows: the first pass has half the count, the refined second about
    // all of it. The furnace (a closed emitting sphere of uniform radiosity) has nothing to
    // refine: its second pass is the whole count cut uniformly, as a one-pass bake would be.
    const Bake& cornell = small_bake();
    EXPECT_EQ(cornell.stats.contrast.first_pass_patches, 600u);
    EXPECT_GT(cornell.stats.contrast.marked, 0u);
    EXPECT_LE(cornell.patches.patches.size(), 1200u);
    EXPECT_GT(cornell.patches.patches.size(), 1000u);

    const mesh::Scene furnace = mesh::load_scene(RADBAKE_DATA_DIR "/scenes/furnace.json");
    const Bake uniform = run_bake(furnace, small_options());
    BakeOptions one_pass = small_options();
    one_pass.contrast = 0;
    const Bake reference = run_bake(furnace, one_pass);
    EXPECT_EQ(uniform.stats.contrast.marked, 0u);
    EXPECT_EQ(uniform.patches.patches.size(), reference.patches.patches.size());
    ASSERT_EQ(uniform.radiosity.size(), reference.radiosity.size());
    for (std::size_t u = 0; u < uniform.radiosity.size(); ++u) {
        EXPECT_TRUE((uniform.radiosity[u] == reference.radiosity[u]).all()) << "unknown " << u;
    }
}

TEST(Bake, SameBytesForOneAndTwoThreads) {
    const fs::path dir = scratch("threads");
    BakeOptions options = small_options();
    options.patches.target_count = 600;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        write_bake_file(run_bake(cornell_box(), options), dir / "one.bin");
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        write_bake_file(run_bake(cornell_box(), options), dir / "two.bin");
    }
    const std::vector<char> one = file_bytes(dir / "one.bin");
    EXPECT_FALSE(one.empty());
    EXPECT_EQ(one, file_bytes(dir / "two.bin"));
}

TEST(Bake, BadOptionsAndEmptyScenesThrowInputError) {
    BakeOptions bad_crease = small_options();
    bad_crease.crease_angle_degrees = 200;
    EXPECT_THROW(run_bake(cornell_box(), bad_crease), InputError);
    BakeOptions bad_size = small_options();
    bad_size.patches.max_edge = -3;
    EXPECT_THROW(run_bake(cornell_box(), bad_size), InputError);
    BakeOptions bad_rays = small_options();
    bad_rays.form_factors.rays_per_patch = -1;
    EXPECT_THROW(run_bake(cornell_box(), bad_rays), InputError);
    mesh::Scene mirrors_only;
    mesh::Material chrome;
    chrome.type = mesh::MaterialType::mirror;
    mirrors_only.materials.push_back(chrome);
    mirrors_only.spheres.push_back({"ball", Point3::Zero(), 1.0f, 0});
    EXPECT_THROW(run_bake(mirrors_only, small_options()), InputError);
    EXPECT_THROW(write_bake(small_bake(), radbake_test::program_tmp() / "no" / "such" / "dir"),
                 InputError);
}

}  // namespace
}  // namespace radbake::radiosity

// PLY (OpenMesh) and OFF (own parser) readers, mesh/mesh_readers.cpp: the same unit cube in three
// encodings reads to the same polygons, a model file loads as a scene with outward normals and
// area 6, and each malformed file gives a one-line error naming the file and line (or face).
#include "mesh/mesh_readers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/input_files.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;
using radbake_test::without_dir;
using radbake_test::write_file;

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

std::string off_error(const std::string& text) {
    const auto path = write_file("bad.off", text);
    return without_dir(input_error([&] { read_off(path); }));
}

std::string ply_error(const std::string& bytes) {
    const auto path = write_file("bad.ply", bytes);
    return without_dir(input_error([&] { read_ply(path); }));
}

const std::string k_ply_header =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";

TEST(MeshReaders, CubeReadsTheSameFromOffAsciiPlyAndBinaryPly) {
    const PolygonModel off = read_off(k_data / "test/cube.off");
    const PolygonModel ascii = read_ply(k_data / "test/cube-ascii.ply");
    const PolygonModel binary = read_ply(k_data / "test/cube-binary.ply");
    for (const PolygonModel* m : {&off, &ascii, &binary}) {
        SCOPED_TRACE(m->path.string());
        ASSERT_EQ(m->positions.size(), 8u);
        ASSERT_EQ(m->faces.size(), 6u);
        for (std::size_t v = 0; v < 8; ++v) EXPECT_EQ(m->positions[v], off.positions[v]);
        for (std::size_t f = 0; f < 6; ++f) EXPECT_EQ(m->faces[f], off.faces[f]);
    }
    EXPECT_EQ(off.positions[6], Point3(1, 1, 1));
    EXPECT_EQ(off.faces[0], (std::vector<std::uint32_t>{0, 3, 2, 1}));
    EXPECT_EQ(off.face_line[0], 12);
}

// A closed cube read as a model: 12 triangles, total area 6, every normal points away from the
// centre, the Euler characteristic V - E + F of the triangulation is 2.
TEST(MeshReaders, ModelFilesLoadAsScenesWithOutwardFrontFaces) {
    for (const char* name : {"test/cube.off", "test/cube-ascii.ply", "test/cube-binary.ply"}) {
        SCOPED_TRACE(name);
        const Scene scene = load_scene(k_data / name);
        ASSERT_EQ(scene.meshes.size(), 1u);
        const TriangleMesh& m = scene.meshes[0];
        EXPECT_EQ(m.positions.size(), 8u);
        ASSERT_EQ(m.triangles.size(), 12u);
        double area = 0.0;
        std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
        for (const auto& t : m.triangles) {
            const Vec3 n = (m.positions[t[1]] - m.positions[t[0]])
                               .cross(m.positions[t[2]] - m.positions[t[0]]);
            area += 0.5 * n.norm();
            const Point3 centroid = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3;
            EXPECT_GT(n.dot(centroid - Point3(0.5f, 0.5f, 0.5f)), 0.0f);
            for (int k = 0; k < 3; ++k) {
                edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
            }
        }
        EXPECT_NEAR(area, 6.0, 1e-6);
        EXPECT_EQ(8 - static_cast<int>(edges.size()) + 12, 2);
        // No MTL: the default diffuse grey 0.8, and no emitter (a warning, not an error).
        ASSERT_EQ(scene.materials.size(), 1u);
        EXPECT_EQ(scene.materials[0].type, MaterialType::diffuse);
        EXPECT_TRUE((scene.materials[0].reflectance == Rgb::Constant(0.8f)).all());
        ASSERT_EQ(scene.warnings.size(), 1u);
        EXPECT_NE(scene.warnings[0].find("no emitter"), std::string::npos);
    }
}

TEST(MeshReaders, OffHeaderVariantsCommentsAndColours) {
    const auto path = write_file("variants.off",
                                 "# leading comment\n"
                                 "COFF 4 2 0\n"
                                 "0 0 0 255 0 0 255\n"
                                 "1 0 0 255 0 0 255\n"
                                 "\n"
                                 "1 1 0 255 0 0 255  # colour after the position\n"
                                 "0 1 0 255 0 0 255\n"
                                 "3 0 1 2 0.5 0.5 0.5\n"
                                 "3 0 2 3\n");
    const PolygonModel m = read_off(path);
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[2], Point3(1, 1, 0));
    ASSERT_EQ(m.faces.size(), 2u);
    EXPECT_EQ(m.faces[1], (std::vector<std::uint32_t>{0, 2, 3}));
    EXPECT_EQ(m.face_line[1], 9);
    // The header line is optional.
    const PolygonModel bare =
        read_off(write_file("bare.off", "3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    EXPECT_EQ(bare.faces.size(), 1u);
}

TEST(MeshReaders, OffErrorsNameFileAndLine) {
    const std::string square = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
    EXPECT_EQ(off_error(square + "4 0 1 2 9\n"),
              "bad.off:7: face index 9 out of range (4 vertices)");
    EXPECT_EQ(off_error(square + "4 0 1 2 -1\n"),
              "bad.off:7: face index -1 out of range (4 vertices)");
    EXPECT_EQ(off_error(square + "4 0 1 2\n"), "bad.off:7: face declares 4 vertices but lists 3");
    EXPECT_EQ(off_error(square + "2 0 1\n"), "bad.off:7: face needs at least 3 vertices, got 2");
    EXPECT_EQ(off_error(square), "bad.off:6: file ends after 0 of 1 faces");
    EXPECT_EQ(off_error("OFF\n4 1 0\n0 0 0\n1 0 0\n"),
              "bad.off:4: file ends after 2 of 4 vertices");
    EXPECT_EQ(off_error("OFF\n4 1 0\n0 0 0\n1 0\n"), "bad.off:4: vertex needs 3 coordinates");
    EXPECT_EQ(off_error("OFF\n4 1 0\n0 0 0\n1 nan 0\n"),
              "bad.off:4: vertex coordinate: non-finite number \"nan\"");
    EXPECT_EQ(off_error("OFF\n4 1 0\n0 0 0\n1 zero 0\n"),
              "bad.off:4: vertex coordinate: expected a number, got \"zero\"");
    EXPECT_EQ(off_error("OFF\nfour 1 0\n"),
              "bad.off:2: vertex count: expected an integer, got \"four\"");
    EXPECT_EQ(off_error("OFF\n4\n"), "bad.off:2: expected \"vertices faces [edges]\" counts");
    EXPECT_EQ(off_error("4OFF\n1 0 0\n0 0 0 0\n"),
              "bad.off:1: unsupported OFF variant \"4OFF\" (3D ASCII OFF only)");
    EXPECT_EQ(off_error("OFF BINARY\n"), "bad.off:1: binary OFF is not supported");
    EXPECT_EQ(off_error(square + "3 0 1 2\n3 0 2 3\n"),
              "bad.off:8: unexpected data after the last face");
    EXPECT_EQ(off_error("# only a comment\n"), "bad.off:1: empty OFF file");
}

TEST(MeshReaders, PlyErrorsNameFileAndLine) {
    // ASCII bodies are checked line by line against the header before OpenMesh reads them.
    const std::string triangle = "0 0 0\n1 0 0\n0 1 0\n";
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n3 0 1 9\n"),
              "bad.ply:14: face index 9 out of range (3 vertices)");
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n3 0 -1 2\n"),
              "bad.ply:14: face index -1 out of range (3 vertices)");
    EXPECT_EQ(ply_error(k_ply_header + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
              "bad.ply:11: y: non-finite number \"nan\"");
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n3 0 one 2\n"),
              "bad.ply:14: face index: expected an integer, got \"one\"");
    // Values missing or extra: OpenMesh alone would silently reuse the previous value.
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n3 0 1\n"),
              "bad.ply:14: face 1: vertex_indices declares 3 values but lists 2");
    EXPECT_EQ(ply_error(k_ply_header + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
              "bad.ply:11: vertex 1: missing value of z");
    EXPECT_EQ(ply_error(k_ply_header + "0 0 0 7\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
              "bad.ply:10: vertex 0: 1 values more than the header declares");
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n"),
              "bad.ply:13: file ends after 1 of 2 face elements");
    EXPECT_EQ(ply_error(k_ply_header + triangle + "3 0 1 2\n3 0 1 2\n0\n"),
              "bad.ply:15: unexpected data after the last element");
    EXPECT_EQ(ply_error("plx\n"), "bad.ply:1: not a PLY file (no \"ply\" magic line)");
    EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 3\n"),
              "bad.ply: PLY header has no end_header line");
    EXPECT_EQ(ply_error("ply\nformat weird 1.0\nelement vertex 0\nend_header\n"),
              "bad.ply:2: unknown PLY format \"weird\" (expected ascii, binary_little_endian or "
              "binary_big_endian)");
    const std::string missing =
        input_error([] { read_ply(radbake_test::scratch_dir() / "missing.ply"); });
    EXPECT_EQ(without_dir(missing), "missing.ply: cannot open: no such file");
}

TEST(MeshReaders, PlyHeaderCountsAreCheckedAgainstTheFileBeforeOpenMeshReads) {
    // Issue 13's headers: each made OpenMesh loop for minutes, allocate gigabytes or throw
    // std::bad_alloc. Counts are whole numbers that the bytes after end_header can hold.
    const std::string props =
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    auto header = [&](const std::string& format, const std::string& count) {
        return "ply\nformat " + format + "\nelement vertex " + count + "\n" + props;
    };
    EXPECT_EQ(ply_error(header("ascii 1.0", "99999999999")),
              "bad.ply: PLY header declares 99999999999 vertex elements, more than the file's 26 "
              "bytes of data can hold");
    EXPECT_EQ(ply_error(header("binary_little_endian 1.0", "4000000000")),
              "bad.ply: PLY header declares 4000000000 vertex elements, more than the file's 26 "
              "bytes of data can hold");
    for (const char* count : {"nan", "1e308", "-1", "3.0", "0x10", "99999999999999999999"}) {
        EXPECT_EQ(ply_error(header("ascii 1.0", count)),
                  "bad.ply:3: malformed element line (expected \"element NAME COUNT\", COUNT a "
                  "whole number)")
            << count;
    }
    for (const char* version : {"nan", "1e308", "2.0", ""}) {
        EXPECT_EQ(
            ply_error(header(std::string("ascii ") + version, "3")),
            "bad.ply:2: unsupported PLY version \"" + std::string(version) + "\" (expected 1.0)")
            << version;
    }
    EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 1000000\nend_header\n"),
              "bad.ply: PLY element vertex has 1000000 entries but no properties");
    EXPECT_EQ(ply_error("ply\nelement vertex 0\nend_header\n"),
              "bad.ply:3: PLY header has no format line");
    EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int v\n"
                        "end_header\n1 0\n"),
              "bad.ply:4: list count type \"float\" is not an integer type");
    // The limit is the file's own size: as many elements as it holds still read.
    EXPECT_NO_THROW(read_ply(write_file("ok.ply", header("ascii 1.0", "3"))));
}

TEST(MeshReaders, OpenMeshPrintsNothingOnMalformedPly) {
    // radbake's one line is the only output: OpenMesh's omerr/omlog/omout are captured, and
    // the checks above stop it before the paths where it printed.
    const std::vector<std::string> files = {
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n2\n",
        "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\n"
        "property double y\nproperty double z\nelement face 0\nproperty list uchar int "
        "vertex_indices\nend_header\n" +
            std::string(24, '\0'),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n" +
            std::string(11, 'x')};
    for (const std::string& bytes : files) {
        testing::internal::CaptureStderr();
        testing::internal::CaptureStdout();
        try {
            read_ply(write_file("quiet.ply", bytes));
        } catch (const InputError&) {
        }
        EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
        EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << bytes;
    }
}

TEST(MeshReaders, BinaryPlyErrorsNameTheFace) {
    std::string bytes =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 2\n"
        "property list uchar int vertex_indices\nend_header\n";
    auto put = [&](const auto& value) {
        char raw[sizeof value];
        std::memcpy(raw, &value, sizeof value);
        bytes.append(raw, sizeof value);
    };
    for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(c);
    put(std::uint8_t{3});
    for (const std::int32_t i : {0, 1, 2}) put(i);
    put(std::uint8_t{3});
    for (const std::int32_t i : {2, 1, 3}) put(i);
    EXPECT_EQ(ply_error(bytes), "bad.ply: face 1: face index 3 out of range (3 vertices)");
}

TEST(MeshReaders, PlyKeepsNonManifoldFacesAsWritten) {
    // Three triangles on one edge: OpenMesh's own importer would split the third off onto copied
    // vertices; radbake keeps the faces as written.
    const std::string header =
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
        "property float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n";
    const auto path = write_file("fin.ply", header +
                                                "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                                                "3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    const PolygonModel m = read_ply(path);
    EXPECT_EQ(m.positions.size(), 5u);
    ASSERT_EQ(m.faces.size(), 3u);
    EXPECT_EQ(m.faces[2], (std::vector<std::uint32_t>{0, 1, 4}));
}

}  // namespace
}  // namespace radbake::mesh

// OBJ and MTL parsing (mesh/obj_reader.cpp): every statement form we accept, and the exact
// one-line message (file and line) for each malformed input.
#include "mesh/obj_reader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>

#include "mesh/errors.h"
#include "mesh/input_files.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;
using radbake_test::write_file;

std::string obj_error(const std::string& text) {
    const auto path = write_file("bad.obj", text);
    return input_error([&] { read_obj(path); });
}

std::string mtl_error(const std::string& text) {
    const auto path = write_file("bad.mtl", text);
    return input_error([&] { read_mtl(path); });
}

std::string suffix_after_dir(const std::string& message) {
    const std::string dir = radbake_test::scratch_dir().string() + "/";
    return message.rfind(dir, 0) == 0 ? message.substr(dir.size()) : message;
}

TEST(ObjReader, ReadsAllCornerFormsAndNegativeIndices) {
    const auto path = write_file("forms.obj",
                                 "# a comment line\r\n"
                                 "v 0 0 0\r\n"
                                 "v 1 0 0   # trailing comment\n"
                                 "v 1 1 0 1.0\n"
                                 "v 0 1 0 0.5 0.25 1\n"
                                 "\n"
                                 "vt 0 0\nvt 1 0\nvt 1 1\n"
                                 "vn 0 0 1\n"
                                 "o square\ng part\ns off\n"
                                 "f 1 2 3\n"
                                 "f 1/1 3/3 4/2\n"
                                 "f 1//1 2//1 3//1\n"
                                 "f 1/1/1 2/2/1 3/3/1 4/1/1\n"
                                 "f -4 -3 -1\n"
                                 "f -4/-3/-1 -2/-1/-1 -1/-2/-1\n");
    const PolygonModel m = read_obj(path);
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[3], Point3(0, 1, 0));
    ASSERT_EQ(m.faces.size(), 6u);
    EXPECT_EQ(m.faces[0], (std::vector<std::uint32_t>{0, 1, 2}));
    EXPECT_EQ(m.faces[1], (std::vector<std::uint32_t>{0, 2, 3}));
    EXPECT_EQ(m.faces[3], (std::vector<std::uint32_t>{0, 1, 2, 3}));
    EXPECT_EQ(m.faces[4], (std::vector<std::uint32_t>{0, 1, 3}));
    EXPECT_EQ(m.faces[5], (std::vector<std::uint32_t>{0, 2, 3}));
    EXPECT_EQ(m.face_line[0], 14);
    EXPECT_EQ(m.face_line[5], 19);
    // No usemtl: every face is in the unnamed slot.
    ASSERT_EQ(m.material_names.size(), 1u);
    EXPECT_EQ(m.material_names[0], "");
}

TEST(ObjReader, UsemtlAppliesPerFaceAndMtllibIsRelativeToTheModel) {
    write_file("my materials.mtl", "newmtl red\nKd 0.5 0 0\n");  // a name with a space
    const auto path = write_file("slots.obj",
                                 "mtllib my materials.mtl\n"
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                 "f 1 2 3\n"
                                 "usemtl red\nf 1 2 3\n"
                                 "usemtl blue\nf 1 2 3\n"
                                 "usemtl red\nf 1 2 3\n");
    const PolygonModel m = read_obj(path);
    ASSERT_EQ(m.material_libraries.size(), 1u);
    EXPECT_EQ(m.material_libraries[0], radbake_test::scratch_dir() / "my materials.mtl");
    EXPECT_EQ(m.material_library_line[0], 1);
    ASSERT_EQ(m.material_names.size(), 3u);
    EXPECT_EQ(m.material_names[m.face_slot[0]], "");
    EXPECT_EQ(m.material_names[m.face_slot[1]], "red");
    EXPECT_EQ(m.material_names[m.face_slot[2]], "blue");
    EXPECT_EQ(m.face_slot[3], m.face_slot[1]);
    EXPECT_EQ(m.material_line[m.face_slot[1]], 6);
}

TEST(ObjReader, SeveralMtllibsOnOneLineAndByteOrderMark) {
    const auto path = write_file("libs.obj", "\xEF\xBB\xBFmtllib a.mtl b.mtl\nv 0 0 0\n");
    const PolygonModel m = read_obj(path);
    ASSERT_EQ(m.material_libraries.size(), 2u);
    EXPECT_EQ(m.material_libraries[1], radbake_test::scratch_dir() / "b.mtl");
    EXPECT_EQ(m.positions.size(), 1u);
}

TEST(ObjReader, MalformedLinesNameFileAndLine) {
    const std::string cube8 =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1 2 3\nf 1 2 9\n")),
              "bad.obj:10: face index 9 out of range (8 vertices)");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1 0 3\n")),
              "bad.obj:9: face index 0 out of range (8 vertices)");
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 0 0\nv 1 0 0\nf 1 2 -3\n")),
              "bad.obj:3: face index -3 out of range (2 vertices)");
    // A face may only use vertices defined above it.
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n")),
              "bad.obj:3: face index 3 out of range (2 vertices)");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "vt 0 0\nf 1/1 2/2 3/1\n")),
              "bad.obj:10: texture coordinate index 2 out of range (1 texture coordinates)");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1//1 2//1 3//1\n")),
              "bad.obj:9: normal index 1 out of range (0 normals)");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1 2\n")),
              "bad.obj:9: face needs at least 3 vertices, got 2");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1/ 2/ 3/\n")),
              "bad.obj:9: malformed face corner \"1/\" (expected v, v/vt, v//vn or v/vt/vn)");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "vt 0 0\nf 1 2/1 3\n")),
              "bad.obj:10: face mixes corner forms (\"2/1\")");
    EXPECT_EQ(suffix_after_dir(obj_error(cube8 + "f 1 2 x\n")),
              "bad.obj:9: face index: expected an integer, got \"x\"");
    EXPECT_EQ(
        suffix_after_dir(obj_error("v 0 0\n")),
        "bad.obj:1: vertex needs 3 coordinates (optionally w or an RGB colour), got 2 values");
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 nan 0\n")),
              "bad.obj:1: vertex coordinate: non-finite number \"nan\"");
    EXPECT_EQ(suffix_after_dir(obj_error("\n\nv 0 0 -inf\n")),
              "bad.obj:3: vertex coordinate: non-finite number \"-inf\"");
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 1e39 0\n")),
              "bad.obj:1: vertex coordinate: non-finite number \"1e39\"");
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 1.2.3 0\n")),
              "bad.obj:1: vertex coordinate: expected a number, got \"1.2.3\"");
    EXPECT_EQ(suffix_after_dir(obj_error("vn 0 1\n")), "bad.obj:1: normal needs 3 values, got 2");
    EXPECT_EQ(suffix_after_dir(obj_error("usemtl\n")), "bad.obj:1: usemtl needs one material name");
    EXPECT_EQ(suffix_after_dir(obj_error("mtllib\n")), "bad.obj:1: mtllib needs a file name");
    EXPECT_EQ(suffix_after_dir(obj_error("v 0 0 0\nvertex 1 2 3\n")),
              "bad.obj:2: unknown statement \"vertex\"");
    EXPECT_EQ(suffix_after_dir(obj_error("cstype bspline\n")),
              "bad.obj:1: free-form geometry (cstype) is not supported");
}

TEST(ObjReader, MissingFileNamesIt) {
    const std::string message =
        input_error([] { read_obj(radbake_test::scratch_dir() / "does-not-exist.obj"); });
    EXPECT_EQ(suffix_after_dir(message), "does-not-exist.obj: cannot open: no such file");
}

TEST(MtlReader, ConvertsIllumKdKeKsNiToMaterials) {
    const auto path = write_file("all.mtl",
                                 "# every conversion rule\n"
                                 "newmtl paint\n"
                                 "Ka 0.1 0.1 0.1\nKd 0.5 0.25 0.125\nKs 0.5 0.5 0.5\nNs 10\n"
                                 "illum 2\nmap_Kd paint.png\n"
                                 "newmtl lamp\nKd 0.7\nKe 10 5 2.5\n"
                                 "newmtl chrome\nillum 3\nKs 0.9 0.8 0.7\nKd 0.2 0.2 0.2\n"
                                 "newmtl bare mirror\nillum 5\n"
                                 "newmtl glass\nillum 7\nNi 1.33\n"
                                 "newmtl seethrough\nd 0.4\nNi 1.7\nKd 0.5 0.5 0.5\n"
                                 "newmtl tr glass\nTr 0.5\nNi 2.4\n"
                                 "newmtl default glass\nillum 4\n"
                                 "newmtl opaque\nKe 0 0 0\nNi 1.45\nd 1\n"
                                 "newmtl untinted\n");
    const std::vector<MtlMaterial> ms = read_mtl(path);
    ASSERT_EQ(ms.size(), 10u);
    auto at = [&](std::size_t i) -> const Material& { return ms[i].material; };
    EXPECT_EQ(at(0).name, "paint");
    EXPECT_EQ(at(0).type, MaterialType::diffuse);
    EXPECT_TRUE((at(0).reflectance == Rgb(0.5f, 0.25f, 0.125f)).all());
    EXPECT_FALSE(at(0).is_emissive());
    EXPECT_EQ(ms[0].line, 2);
    EXPECT_TRUE((at(1).reflectance == Rgb::Constant(0.7f)).all());
    EXPECT_TRUE((at(1).emission == Rgb(10, 5, 2.5f)).all());
    EXPECT_EQ(at(2).type, MaterialType::mirror);
    EXPECT_TRUE((at(2).reflectance == Rgb(0.9f, 0.8f, 0.7f)).all());
    EXPECT_EQ(at(3).name, "bare mirror");
    EXPECT_EQ(at(3).type, MaterialType::mirror);
    EXPECT_TRUE((at(3).reflectance == Rgb::Ones()).all());
    EXPECT_EQ(at(4).type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(at(4).ior, 1.33f);
    EXPECT_EQ(at(5).type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(at(5).ior, 1.7f);
    EXPECT_EQ(at(6).type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(at(6).ior, 2.4f);
    EXPECT_EQ(at(7).type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(at(7).ior, 1.5f);
    // Ni alone (as Blender writes it for every material) does not make glass.
    EXPECT_EQ(at(8).type, MaterialType::diffuse);
    EXPECT_EQ(at(9).type, MaterialType::diffuse);
    EXPECT_TRUE((at(9).reflectance == Rgb::Constant(0.8f)).all());
}

TEST(MtlReader, InvalidValuesNameFileAndLine) {
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nKd 0.5 1 0.5\n")),
              "bad.mtl:2: diffuse reflectance Kd 0.5 1 0.5 is outside [0, 1) (material \"a\")");
    EXPECT_EQ(
        suffix_after_dir(mtl_error("newmtl a\nKd -0.1\n")),
        "bad.mtl:2: diffuse reflectance Kd -0.1 -0.1 -0.1 is outside [0, 1) (material \"a\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl m\nillum 3\n\nKs 1.5 1 1\n")),
              "bad.mtl:4: mirror reflectance Ks 1.5 1 1 is outside [0, 1] (material \"m\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl e\nKe 1 -2 1\n")),
              "bad.mtl:2: emission Ke 1 -2 1 is negative (material \"e\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl g\nillum 7\nNi 0\n")),
              "bad.mtl:3: index of refraction Ni must be positive (material \"g\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl g\nillum 4\nNi -1.5\n")),
              "bad.mtl:3: index of refraction Ni must be positive (material \"g\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl g\nillum 3\nKe 1 1 1\n")),
              "bad.mtl:3: emission Ke is only supported on diffuse materials (material \"g\")");
    EXPECT_EQ(suffix_after_dir(mtl_error("Kd 0.5 0.5 0.5\n")),
              "bad.mtl:1: \"Kd\" before any newmtl");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nKd 0.5 0.5\n")),
              "bad.mtl:2: Kd needs 1 or 3 values, got 2");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nKd spectral ident.rfl\n")),
              "bad.mtl:2: Kd: only RGB colours are supported, not spectral");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nKd 0.5 inf 0.5\n")),
              "bad.mtl:2: Kd: non-finite number \"inf\"");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nillum two\n")),
              "bad.mtl:2: illum: expected an integer, got \"two\"");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nshine 3\n")),
              "bad.mtl:2: unknown statement \"shine\"");
    EXPECT_EQ(suffix_after_dir(mtl_error("newmtl a\nnewmtl b\nnewmtl a\n")),
              "bad.mtl:3: material \"a\" is already defined on line 1");
}

}  // namespace
}  // namespace radbake::mesh

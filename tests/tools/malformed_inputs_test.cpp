// The corpus of malformed inputs, over every reader and command: each case writes its files into
// its own scratch folder, runs the real binary, and asserts what issue 13 asks of bad input: exit
// code 2, exactly one line on stderr naming the file (and its line or key), and no output file or
// temporary left behind. Reproducers of crashes found by fuzzing are kept here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "mesh/image.h"

namespace radbake {
namespace {

namespace fs = std::filesystem;
using radbake_test::run_radbake;
using radbake_test::scratch_dir;
using radbake_test::write_file;

struct Case {
    const char* name;
    std::function<void()> setup;  ///< writes the inputs into scratch_dir()
    std::string arguments;        ///< of radbake
    std::string names;            ///< the one line must contain this (file, line, key, option)
    std::string output = "out.exr";
};

std::string repeat(const std::string& s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i) out += s;
    return out;
}

const char* k_camera =
    R"("camera": {"position": [0, 0.5, 3], "look_at": [0, 0.4, 0], "fov_y": 45, "width": 8, )"
    R"("height": 8})";
const char* k_materials = R"("materials": {"grey": {"type": "diffuse", "reflectance": 0.5}, )"
                          R"("lamp": {"type": "diffuse", "reflectance": 0.5, "emission": 10}})";

// A scene of one model file `name` (written by the caller) in grey.
void scene_of(const std::string& name) {
    write_file("scene.json", std::string("{") + k_camera + ", " + k_materials +
                                 R"(, "objects": [{"mesh": ")" + name +
                                 R"(", "material": "grey"}]})");
}

// A scene whose objects list is `objects` (JSON text).
std::function<void()> scene_with(const std::string& objects) {
    return [objects] {
        write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        write_file("scene.json", std::string("{") + k_camera + ", " + k_materials +
                                     ", \"objects\": " + objects + "}");
    };
}

std::function<void()> scene_text(const std::string& text) {
    return [text] {
        write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        write_file("scene.json", text);
    };
}

std::function<void()> model(const std::string& name, const std::string& bytes) {
    return [name, bytes] {
        write_file(name, bytes);
        scene_of(name);
    };
}

const std::string k_ply_vertex_props = "property float x\nproperty float y\nproperty float z\n";

std::string ply_header(const std::string& format, const std::string& vertices,
                       const std::string& faces) {
    return "ply\nformat " + format + "\nelement vertex " + vertices + "\n" + k_ply_vertex_props +
           "element face " + faces + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string le32(std::uint32_t v) {
    std::string s;
    for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>(v >> (8 * i)));
    return s;
}

std::string lef(float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return le32(bits);
}

// A binary little-endian PLY of one triangle whose face record is `face`.
std::string binary_ply(const std::string& face) {
    std::string s = ply_header("binary_little_endian 1.0", "3", "1");
    for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) s += lef(v);
    return s + face;
}

const std::string k_triangle = std::string("\x03") + le32(0) + le32(1) + le32(2);

// --- bake.bin ----------------------------------------------------------------------------------

std::vector<char> bytes_of(const fs::path& path) {
    const std::string s = radbake_test::read_text(path);
    return {s.begin(), s.end()};
}

// 64-bit FNV-1a as docs/bake-format.md defines it, written here from the published constants.
std::uint64_t reference_fnv1a(const std::vector<char>& bytes, std::size_t n) {
    std::uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i < n; ++i) {
        h ^= static_cast<unsigned char>(bytes[i]);
        h *= 1099511628211ull;
    }
    return h;
}

void reseal(std::vector<char>& bytes) {
    const std::uint64_t h = reference_fnv1a(bytes, bytes.size() - 8);
    for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<char>(h >> (8 * i));
}

std::uint64_t u64_at(const std::vector<char>& b, std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v |= std::uint64_t(static_cast<unsigned char>(b[at + i])) << (8 * i);
    return v;
}

// Bakes the lit scene into bake/ (about 50 patches) and hands bake.bin's bytes to `change`;
// the file keeps the name bake/bake.bin.
std::function<void()> bake_changed(const std::function<void(std::vector<char>&)>& change) {
    return [change] {
        radbake_test::write_lit_scene();
        const auto r = run_radbake("bake room.json --patches 50 --rays-per-patch 16 -o bake -q");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const fs::path file = scratch_dir() / "bake" / "bake.bin";
        std::vector<char> bytes = bytes_of(file);
        change(bytes);
        fs::remove(file);
        std::ofstream(file, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    };
}

// Offsets in bake.bin (docs/bake-format.md): 60 header bytes, then V positions, P patches.
constexpr std::size_t k_positions_at = 60 + 8;
std::size_t radiosity_at(const std::vector<char>& b) {
    const std::uint64_t v = u64_at(b, 60);
    const std::size_t patches_at = k_positions_at + 12 * v;
    const std::uint64_t p = u64_at(b, patches_at);
    return patches_at + 8 + 76 * p + 8;
}

void set_float(std::vector<char>& b, std::size_t at, float f) { std::memcpy(&b[at], &f, 4); }

const std::string k_whitted = "render room.json --integrator whitted --bake bake -o out.exr";

// --- images ------------------------------------------------------------------------------------

std::function<void()> images(const radbake::Image& a, const radbake::Image& b) {
    return [a, b] {
        radbake::write_exr(a, scratch_dir() / "a.exr");
        radbake::write_exr(b, scratch_dir() / "b.exr");
    };
}

radbake::Image grey(int w, int h) {
    radbake::Image image(w, h);
    for (Rgb& p : image.pixels) p = Rgb::Constant(0.5f);
    return image;
}

radbake::Image with_pixel(radbake::Image image, int x, int y, float v) {
    image.at(x, y) = Rgb(0.5f, v, 0.5f);
    return image;
}

const float k_nan = std::numeric_limits<float>::quiet_NaN();
const float k_inf = std::numeric_limits<float>::infinity();

// room.gltf: one triangle (three float32 positions, base64) and a perspective camera whose node
// is translated by [0, 0, camera_z] (it looks down -Z); rendered directly, so the glTF camera is
// the scene's.
std::function<void()> gltf_triangle(const std::string& positions_base64,
                                    const std::string& camera_z) {
    return [=] {
        write_file("room.gltf", R"({"asset": {"version": "2.0"},
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                                    positions_base64 + R"("}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
  "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, )" +
                                    camera_z + R"(]}],
  "scenes": [{"nodes": [0, 1]}], "scene": 0})");
    };
}

// (0,0,0), (1,0,0), (0,1,0) and (2e15,0,0), (0,2e15,0), (0,0,0) as little-endian float32.
const char* k_unit_triangle = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA";
const char* k_far_triangle = "qV/jWAAAAAAAAAAAAAAAAKlf41gAAAAAAAAAAAAAAAAAAAAA";

const std::string k_compare = "compare a.exr b.exr --heatmap out.png --sheet sheet.png";

// p.vtp: two triangles over four points in VTK's ascii format, with a cell array `array` (3
// components); `points` is the declared point count and `connectivity` the triangles' corners.
std::function<void()> vtp(const std::string& array, const std::string& points,
                          const std::string& connectivity) {
    return [=] {
        write_file("p.vtp",
                   R"(<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints=")" +
                       points + R"(" NumberOfPolys="2"><CellData>
<DataArray type="Float32" Name=")" +
                       array +
                       R"(" NumberOfComponents="3" format="ascii">1 1 1 1 1 1</DataArray>
</CellData><Points>
<DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 1 1 0</DataArray>
</Points><Polys>
<DataArray type="Int32" Name="connectivity" format="ascii">)" +
                       connectivity + R"(</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">3 6</DataArray>
</Polys></Piece></PolyData></VTKFile>
)");
    };
}
const std::string k_view = "view p.vtp -o out.png";

std::vector<Case> cases() {
    const std::string render = "render scene.json --spp 1 -o out.exr";
    return {
        // Scene files.
        {"EmptySceneFile", scene_text(""), render, "scene.json:1:1"},
        {"SceneNotUtf8", scene_text("{\"objects\": [{\"mesh\": \"tri\xff\xfe.obj\"}]}"), render,
         "scene.json:1:"},
        {"SceneTruncated", scene_text("{\"objects\": [{\"mesh\": \"tri.obj\""), render,
         "scene.json:1:"},
        {"SceneDeepArrays", scene_text("{\"objects\": " + repeat("[", 100000) + "}"), render,
         "scene.json:1:268: arrays and objects nested deeper than 256 levels"},
        {"SceneDeepObjectsInAMaterial",
         scene_text("{\"materials\": " + repeat("{\"a\": ", 100000) + "1" + repeat("}", 100000) +
                    ", \"objects\": []}"),
         render, "nested deeper than 256 levels"},
        {"SceneTenThousandGroups",
         scene_with(repeat("[{\"group\": ", 10000) + "[]" + repeat("}]", 10000)), render,
         "scene.json:1:"},
        {"SceneNaNLiteral", scene_with(R"([{"sphere": {"center": [NaN, 0, 0], "radius": 1},
             "material": "grey"}])"),
         render, "scene.json:1:"},
        {"SceneNumberBeyondDouble", scene_with(R"([{"sphere": {"center": [1e999, 0, 0],
             "radius": 1}, "material": "grey"}])"),
         render, "scene.json:1:"},
        {"SceneDuplicateKey", scene_with(R"([{"mesh": "tri.obj", "mesh": "tri.obj"}])"), render,
         "scene.json: objects[0].mesh: duplicate key"},
        {"CameraBeyondEmbreeRange",
         scene_text(std::string("{\"camera\": {\"position\": [1e18, 0, 3], \"look_at\": [0, 0, "
                                "0], \"fov_y\": 45}, ") +
                    k_materials + R"(, "objects": [{"mesh": "tri.obj", "material": "lamp"}]})"),
         render, "scene.json: camera.position[0]: coordinate"},
        {"CameraLookAtBeyondRange",
         scene_text(std::string("{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, -3e16, "
                                "0], \"fov_y\": 45}, ") +
                    k_materials + R"(, "objects": [{"mesh": "tri.obj", "material": "lamp"}]})"),
         render, "scene.json: camera.look_at[1]: coordinate"},
        {"SphereBeyondRange", scene_with(R"([{"sphere": {"center": [0, 0, 2e15], "radius": 1},
             "material": "grey"}])"),
         render, "scene.json: objects[0].sphere.center[2]"},
        {"TranslateBeyondRange", scene_with(R"([{"mesh": "tri.obj", "material": "grey",
             "transform": {"translate": [0, 0, 1e20]}}])"),
         render, "tri.obj: vertex 1 is beyond +-1e15"},
        {"ScaleBeyondRange", scene_with(R"([{"mesh": "tri.obj", "material": "grey",
             "transform": {"scale": 1e30}}])"),
         render, "tri.obj: vertex 2 is beyond +-1e15"},
        {"SceneUnknownKey", scene_with(R"([{"mesh": "tri.obj", "colour": "red"}])"), render,
         "scene.json: objects[0].colour: unknown key"},
        {"ReflectanceAboveOne",
         scene_text(std::string("{") + k_camera +
                    R"(, "materials": {"m": {"type": "diffuse",
             "reflectance": 1.5}}, "objects": []})"),
         render, "scene.json: materials.m.reflectance"},
        {"MissingModelFile", scene_with(R"([{"mesh": "nowhere.obj"}])"), render,
         "scene.json: objects[0].mesh: cannot open \"nowhere.obj\""},
        {"ModelOfUnknownFormat",
         [] {
             write_file("tri.stl", "solid");
             scene_of("tri.stl");
         },
         render, "scene.json: objects[0].mesh: unsupported model format"},
        {"CameraWidthZero",
         scene_text(std::string("{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0], "
                                "\"fov_y\": 45, \"width\": 0}, \"objects\": []}")),
         render, "scene.json: camera.width"},
        {"CameraFovOf180",
         scene_text(std::string("{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0], "
                                "\"fov_y\": 180}, \"objects\": []}")),
         render, "scene.json: camera.fov_y"},
        {"SkyNegativeRadiance",
         scene_text(std::string("{") + k_camera +
                    R"(, "sky": {"radiance": [1, -1, 1]}, "objects": []})"),
         render, "scene.json: sky.radiance"},
        {"SkyMissingMap",
         scene_text(std::string("{") + k_camera +
                    R"(, "sky": {"texture": "nowhere.exr"}, "objects": []})"),
         render, "scene.json: sky.texture: "},
        {"SkyMapNotExr",
         [] {
             write_file("sky.exr", "not an exr");
             write_file("scene.json", std::string("{") + k_camera +
                                          R"(, "sky": {"texture": "sky.exr"}, "objects": []})");
         },
         render, "scene.json: sky.texture: "},
        // OBJ.
        {"ObjFaceIndexOutOfRange", model("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), render,
         "m.obj:4:"},
        {"ObjHugeFaceIndex", model("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n"),
         render, "m.obj:4:"},
        {"ObjNaNVertex", model("m.obj", "v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), render,
         "m.obj:1:"},
        {"ObjVertexBeyondFloat", model("m.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"), render,
         "m.obj:2:"},
        {"ObjNotUtf8Keyword", model("m.obj", "v 0 0 0\n\xff\xfe 1 2 3\n"), render, "m.obj:2:"},
        // PLY headers and bodies.
        {"PlyHugeFaceCount",
         model("m.ply",
               ply_header("ascii 1.0", "3", "99999999999") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
         render, "m.ply: PLY header declares 99999999999 face elements"},
        {"PlyNaNVertexCount", model("m.ply", ply_header("ascii 1.0", "nan", "1")), render,
         "m.ply:3: malformed element line"},
        {"PlyHugeFloatCount", model("m.ply", ply_header("ascii 1.0", "1e308", "1")), render,
         "m.ply:3: malformed element line"},
        {"PlyNegativeCount", model("m.ply", ply_header("ascii 1.0", "-3", "1")), render,
         "m.ply:3: malformed element line"},
        {"PlyFourBillionVertices",
         model("m.ply", ply_header("binary_little_endian 1.0", "4000000000", "0")), render,
         "m.ply: PLY header declares 4000000000 vertex elements"},
        {"PlyNaNVersion", model("m.ply", ply_header("ascii nan", "3", "1")), render,
         "m.ply:2: unsupported PLY version \"nan\""},
        {"PlyHugeVersion", model("m.ply", ply_header("ascii 1e308", "3", "1")), render,
         "m.ply:2: unsupported PLY version"},
        {"PlyUnknownFormat", model("m.ply", ply_header("utf8 1.0", "3", "1")), render,
         "m.ply:2: unknown PLY format \"utf8\""},
        {"PlyUnknownPropertyType",
         model("m.ply",
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"
               "0\n"),
         render, "m.ply:4: unknown property type \"quad\""},
        {"PlyNoEndHeader", model("m.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), render,
         "m.ply: PLY header has no end_header line"},
        {"PlyNoMagic", model("m.ply", "\xff\xfe\x00garbage\n"), render, "m.ply:1: not a PLY file"},
        {"PlyEmpty", model("m.ply", ""), render, "m.ply:1: not a PLY file"},
        {"PlyAsciiNaNVertex",
         model("m.ply", ply_header("ascii 1.0", "3", "1") + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
         render, "m.ply:11:"},
        {"PlyBinaryTruncated",
         model("m.ply", binary_ply(k_triangle).substr(0, binary_ply(k_triangle).size() - 6)),
         render, "m.ply: face 0: vertex_indices declares 3 values, more than the file holds"},
        {"PlyBinaryHugeList",
         model("m.ply", binary_ply(std::string("\xff") + le32(0) + le32(1) + le32(2))), render,
         "m.ply: face 0: vertex_indices declares 255 values, more than the file holds"},
        {"PlyBinaryFaceIndexOutOfRange",
         model("m.ply", binary_ply(std::string("\x03") + le32(0) + le32(1) + le32(7))), render,
         "m.ply: face 0: face index 7 out of range"},
        {"PlyTrailingBytes", model("m.ply", binary_ply(k_triangle + "xx")), render,
         "m.ply: 2 bytes after the last element"},
        // OFF.
        {"OffHugeCounts", model("m.off", "OFF\n99999999999 99999999999 0\n0 0 0\n"), render,
         "m.off:"},
        {"OffNaNVertex", model("m.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), render,
         "m.off:4:"},
        {"OffEmpty", model("m.off", ""), render, "m.off:"},
        // bake.bin, read by `render --integrator whitted`.
        {"BakeTruncated", bake_changed([](std::vector<char>& b) { b.resize(b.size() / 2); }),
         k_whitted, "bake.bin: corrupt bake file (checksum mismatch)"},
        {"BakeBitFlipped", bake_changed([](std::vector<char>& b) { b[b.size() / 2] ^= 0x10; }),
         k_whitted, "bake.bin: corrupt bake file (checksum mismatch)"},
        {"BakeNaNRadiosityWithAValidChecksum", bake_changed([](std::vector<char>& b) {
             set_float(b, radiosity_at(b) + 4, k_nan);
             reseal(b);
         }),
         k_whitted, "bake.bin: corrupt bake file (radiosity at byte"},
        {"BakeInfinitePositionWithAValidChecksum", bake_changed([](std::vector<char>& b) {
             set_float(b, k_positions_at, k_inf);
             reseal(b);
         }),
         k_whitted, "bake.bin: corrupt bake file (vertex position at byte 68 is not finite)"},
        {"BakeNaNReflectanceWithAValidChecksum", bake_changed([](std::vector<char>& b) {
             const std::size_t patches_at = k_positions_at + 12 * u64_at(b, 60) + 8;
             // The first patch's rho: after 6 u32, the area and two vec3 (docs/bake-format.md).
             set_float(b, patches_at + 6 * 4 + 4 + 2 * 12, k_nan);
             reseal(b);
         }),
         k_whitted, "bake.bin: corrupt bake file (reflectance at byte"},
        {"BakeOfVersionOne", bake_changed([](std::vector<char>& b) {
             b[8] = 1;
             reseal(b);
         }),
         k_whitted, "bake.bin: bake file version 1, this radbake reads version 2 (bake again)"},
        {"BakeOfAnotherScene",
         [] {
             bake_changed([](std::vector<char>&) {})();
             // The same geometry, another floor reflectance: another scene.
             write_file("room.json", R"({
  "camera": {"position": [0, 0.5, 3], "look_at": [0, 0.4, 0], "fov_y": 45},
  "materials": {"floor": {"type": "diffuse", "reflectance": 0.25},
                "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": 10}},
  "objects": [{"mesh": "floor.obj", "material": "floor"}, {"mesh": "lamp.obj", "material": "lamp"}]
})");
         },
         k_whitted, "bake"},
        {"BakeEmpty", bake_changed([](std::vector<char>& b) { b.clear(); }), k_whitted,
         "bake.bin: not a radbake bake file"},
        {"BakeMissing", [] { radbake_test::write_lit_scene(); }, k_whitted,
         "bake/bake.bin: cannot open bake file"},
        // glTF models, under the conventions of the other readers.
        {"GltfNotJson", model("room.gltf", "{\"asset\": "), "render room.gltf --spp 1 -o out.exr",
         "room.gltf"},
        {"GltfDeepNesting",
         model("room.gltf",
               "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + repeat("[", 100000) + "}"),
         "render room.gltf --spp 1 -o out.exr", "room.gltf"},
        {"GltfVertexBeyondTheBound", gltf_triangle(k_far_triangle, "3"),
         "render room.gltf --spp 1 -o out.exr", "is beyond +-1e15 after the object's transform"},
        {"GltfCameraBeyondTheBound", gltf_triangle(k_unit_triangle, "2e15"),
         "render room.gltf --spp 1 -o out.exr", "room.gltf: nodes[1]: the camera is beyond +-1e15"},
        {"GltfCameraTooFarForItsDirection", gltf_triangle(k_unit_triangle, "1e12"),
         "render room.gltf --spp 1 -o out.exr", "room.gltf: nodes[1]: the camera is too far"},
        // Images, read by `compare`.
        {"ExrNaNPixel", images(with_pixel(grey(8, 8), 3, 5, k_nan), grey(8, 8)), k_compare,
         "a.exr: pixel (3, 5) is NaN", "out.png"},
        {"ExrInfinitePixelInTheReference", images(grey(8, 8), with_pixel(grey(8, 8), 7, 0, -k_inf)),
         k_compare, "b.exr: pixel (7, 0) is infinite", "out.png"},
        {"ExrSizesDiffer", images(grey(8, 8), grey(8, 7)), k_compare,
         "a.exr: image is 8x8, the reference b.exr is 8x7", "out.png"},
        {"ExrEmptyFile",
         [] {
             images(grey(8, 8), grey(8, 8))();
             write_file("a.exr", "");
         },
         k_compare, "a.exr: not an OpenEXR file", "out.png"},
        {"ExrGarbage",
         [] {
             images(grey(8, 8), grey(8, 8))();
             write_file("b.exr", "\x76\x2f\x31\x01" + repeat("\xff", 100));
         },
         k_compare, "b.exr: EXR header is cut short", "out.png"},
        {"ExrTruncated",
         [] {
             images(grey(64, 64), grey(64, 64))();
             const std::string bytes = radbake_test::read_text(scratch_dir() / "a.exr");
             write_file("a.exr", bytes.substr(0, bytes.size() / 2));
         },
         k_compare, "a.exr: EXR header is cut short", "out.png"},
        {"ExrMissing", images(grey(8, 8), grey(8, 8)),
         "compare a.exr missing.exr --heatmap out.png", "missing.exr: no such file", "out.png"},
        // Images, read by `filter`.
        {"FilterExrNaNPixel", images(with_pixel(grey(8, 8), 2, 6, k_nan), grey(8, 8)),
         "filter a.exr out.png --kernel sobel", "a.exr: pixel (2, 6) is NaN", "out.png"},
        // .vtp files, read by `view` (checked before VTK's reader sees them).
        {"VtpWithoutRadiance", vtp("radiosity", "4", "0 1 2 1 3 2"), k_view,
         "p.vtp:2: malformed .vtp: <Piece>: no cell array \"radiance\"", "out.png"},
        {"VtpPointIndexOutOfRange", vtp("radiance", "4", "0 1 2 1 3 90000000"), k_view,
         "point index 90000000 of entry 5 is not below NumberOfPoints 4", "out.png"},
        {"VtpHugePointCount", vtp("radiance", "99999999999", "0 1 2 1 3 2"), k_view,
         "p.vtp:2: malformed .vtp: <Piece>: NumberOfPoints=\"99999999999\"", "out.png"},
        {"VtpDeclaresMorePointsThanItHolds", vtp("radiance", "5", "0 1 2 1 3 2"), k_view,
         "holds 4 tuples, not 5", "out.png"},
        {"VtpTruncated",
         [] {
             vtp("radiance", "4", "0 1 2 1 3 2")();
             const std::string bytes = radbake_test::read_text(scratch_dir() / "p.vtp");
             write_file("p.vtp", bytes.substr(0, bytes.size() - 40));
         },
         k_view, "p.vtp:", "out.png"},
        {"VtpEmpty", [] { write_file("p.vtp", ""); }, k_view, "p.vtp: empty file", "out.png"},
        {"VtpNotUtf8", [] { write_file("p.vtp", "<VTKFile \xff\xfe>"); }, k_view,
         "p.vtp:1: malformed .vtp: byte 255", "out.png"},
        // Options.
        {"SppZero", [] { radbake_test::write_lit_scene(); }, "render room.json --spp 0 -o out.exr",
         "--spp"},
        {"WidthNegative", [] { radbake_test::write_lit_scene(); },
         "render room.json --width -4 -o out.exr", "--width"},
        {"UnknownOption", [] { radbake_test::write_lit_scene(); },
         "render room.json --colour red -o out.exr", "--colour"},
        {"PatchesZero", [] { radbake_test::write_lit_scene(); },
         "bake room.json --patches 0 -o outbake", "--patches must be at least 1", "outbake"},
        {"ToleranceNaN", [] { radbake_test::write_lit_scene(); },
         "bake room.json --tolerance nan -o outbake", "--tolerance", "outbake/bake.bin"},
        {"MaxMemoryNegative", [] { radbake_test::write_lit_scene(); },
         "render room.json --max-memory -1 -o out.exr", "--max-memory"},
    };
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name << ": radbake " << c.arguments; }

class Malformed : public ::testing::TestWithParam<Case> {};

TEST_P(Malformed, ExitsTwoWithOneLineNamingTheFileAndLeavesNoOutput) {
    const Case& c = GetParam();
    c.setup();
    if (HasFatalFailure()) return;
    const auto r = run_radbake(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(radbake_test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("radbake: error: "), std::string::npos) << r.err;
    EXPECT_NE(radbake_test::without_dir(r.err).find(c.names), std::string::npos)
        << "expected \"" << c.names << "\" in: " << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(scratch_dir() / c.output)) << c.output;
    for (const auto& e : fs::recursive_directory_iterator(scratch_dir())) {
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
}

INSTANTIATE_TEST_SUITE_P(Corpus, Malformed, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                             return std::string(info.param.name);
                         });

}  // namespace
}  // namespace radbake

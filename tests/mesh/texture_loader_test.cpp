// Textured materials through load_scene (mesh/scene_loader.cpp, model_loader.cpp, obj_reader.cpp):
// the scene-file syntax with its defaults, OBJ `vt` coordinates per face corner, MTL map_Kd and
// map_Ke, sRGB decoding of PNG texels, the bake's per-patch means (mesh/patches.cpp), and the
// errors: a textured material on faces without coordinates, a missing or unreadable texture
// file, unknown filter or wrap names, a reflectance texture that reaches 1.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/input_files.h"
#include "mesh/patches.h"
#include "mesh/scene_loader.h"
#include "scratch.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;
using radbake_test::without_dir;
using radbake_test::write_file;

// 2x2 PNG: top row 255 0 / bottom row 128 64 (grey), which decode to the sRGB curve's values.
void write_texture(const std::string& name = "tex.png") {
    Picture p;
    p.width = 2;
    p.height = 2;
    const std::uint8_t grey[4] = {255, 0, 128, 64};
    for (std::uint8_t g : grey) {
        for (int c = 0; c < 3; ++c) p.rgb.push_back(g);
    }
    write_png(p, radbake_test::scratch_file(name));
}

float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

// A unit square in z = 0 with texture coordinates: corner (x, y) has (u, v) = (x, y).
const char* k_square_obj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "f 1/1 2/2 3/3 4/4\n";

Scene load_square(const std::string& material_json) {
    write_texture();
    write_file("square.obj", k_square_obj);
    return load_scene(write_file(
        "scene.json", R"({"materials": {"tex": )" + material_json +
                          R"(}, "objects": [{"mesh": "square.obj", "material": "tex"}]})"));
}

TEST(TextureLoader, SceneFileTextureWithDefaults) {
    const Scene s =
        load_square(R"({"type": "diffuse", "reflectance": {"texture": "tex.png", "scale": 0.5}})");
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    ASSERT_TRUE(m.reflectance_map);
    EXPECT_EQ(m.reflectance_map.filter, TextureFilter::bilinear);
    EXPECT_EQ(m.reflectance_map.wrap, TextureWrap::repeat);
    // PNG texels are sRGB: 128 decodes to 0.2158605, not 128/255.
    const Texture& t = *m.reflectance_map.texture;
    EXPECT_NEAR(t.level(0).at(0, 1)[0], srgb_to_linear(128.0f / 255.0f), 1e-6f);
    EXPECT_NEAR(t.level(0).at(0, 1)[0], 0.2158605f, 1e-6f);
    const float mean =
        (1.0f + 0.0f + srgb_to_linear(128 / 255.0f) + srgb_to_linear(64 / 255.0f)) / 4;
    EXPECT_NEAR(m.reflectance[0], 0.5f * mean, 1e-6f);
    // The OBJ's vt per corner, fan-triangulated (1 2 3), (1 3 4).
    ASSERT_EQ(s.meshes[0].uvs.size(), 2u);
    EXPECT_LT((s.meshes[0].uvs[1][2] - Vec2(0, 1)).norm(), 1e-6f);
    EXPECT_LT((s.meshes[0].uvs[0][1] - Vec2(1, 0)).norm(), 1e-6f);
}

TEST(TextureLoader, FilterWrapAndScaleAreRead) {
    const Scene s = load_square(R"({"type": "diffuse", "reflectance": [0.5, 0.5, 0.5],
        "emission": {"texture": "tex.png", "filter": "anisotropic", "wrap": "clamp",
                     "scale": [2, 3, 4]}})");
    const Material& m = s.materials[0];
    EXPECT_FALSE(m.reflectance_map);
    ASSERT_TRUE(m.emission_map);
    EXPECT_EQ(m.emission_map.filter, TextureFilter::anisotropic);
    EXPECT_EQ(m.emission_map.wrap, TextureWrap::clamp);
    const float mean = m.emission_map.texture->mean()[0];
    EXPECT_NEAR(m.emission[2], 4 * mean, 1e-6f);
    EXPECT_TRUE(m.is_emissive());
}

TEST(TextureLoader, MtlMapKdAndMapKe) {
    write_texture("wood.png");
    write_file("box.mtl",
               "newmtl wood\nKd 0.5 0.5 0.5\nmap_Kd -clamp on wood.png\n"
               "newmtl glow\nKd 0.2 0.2 0.2\nmap_Ke wood.png\n");
    write_file("box.obj",
               "mtllib box.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n"
               "usemtl wood\nf 1/1 2/2 3/3\nusemtl glow\nf 3/3 2/2 1/1\n");
    const Scene s = load_scene(radbake_test::scratch_file("box.obj"));
    ASSERT_EQ(s.materials.size(), 2u);
    const Material& wood = s.materials[0];
    ASSERT_TRUE(wood.reflectance_map);
    EXPECT_EQ(wood.reflectance_map.wrap, TextureWrap::clamp);
    // Kd becomes the map's scale.
    EXPECT_NEAR(wood.reflectance[0], 0.5f * wood.reflectance_map.texture->mean()[0], 1e-6f);
    const Material& glow = s.materials[1];
    ASSERT_TRUE(glow.emission_map);
    EXPECT_EQ(glow.emission_map.wrap, TextureWrap::repeat);
    EXPECT_TRUE((glow.emission_map.scale == 1.0f).all());  // no Ke: scale 1
    // Both use one texture, read once.
    EXPECT_EQ(wood.reflectance_map.texture.get(), glow.emission_map.texture.get());
    EXPECT_EQ(s.meshes[0].uvs.size(), 2u);
}

// One triangle (0,0,0) (1,0,0) (0,1,0) with TEXCOORD_0 (0,0) (1,0) (0,1), in a data-uri buffer.
std::string gltf_triangle(const std::string& material) {
    return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                  "material": 0}]}],
      "buffers": [{"byteLength": 60, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAIA/"}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                      {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]},
                    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
      "images": [{"uri": "tex.png"}], "samplers": [{"wrapS": 33071, "minFilter": 9987}],
      "textures": [{"source": 0, "sampler": 0}],
      "materials": [)" +
           material + "]}";
}

TEST(TextureLoader, GltfBaseColorTextureWithFlippedV) {
    write_texture();
    const auto path =
        write_file("tri.gltf", gltf_triangle(R"({"pbrMetallicRoughness": {"metallicFactor": 0,
            "baseColorFactor": [0.5, 0.5, 0.5, 1], "baseColorTexture": {"index": 0}}})"));
    const Scene s = load_scene(path);
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    ASSERT_TRUE(m.reflectance_map);
    EXPECT_EQ(m.reflectance_map.wrap, TextureWrap::clamp);
    EXPECT_EQ(m.reflectance_map.filter, TextureFilter::trilinear);
    EXPECT_NEAR(m.reflectance[0], 0.5f * m.reflectance_map.texture->mean()[0], 1e-6f);
    // glTF's v = 0 is the image's top row: TEXCOORD_0 (0, 1) becomes radbake's (0, 0).
    ASSERT_EQ(s.meshes[0].uvs.size(), 1u);
    EXPECT_LT((s.meshes[0].uvs[0][0] - Vec2(0, 1)).norm(), 1e-6f);
    EXPECT_LT((s.meshes[0].uvs[0][2] - Vec2(0, 0)).norm(), 1e-6f);
    for (const std::string& w : s.warnings)
        EXPECT_EQ(w.find("baseColorTexture"), std::string::npos) << w;
}

TEST(TextureLoader, FacesWithoutCoordinatesAreAnError) {
    write_texture();
    write_file("plain.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    const auto path = write_file(
        "scene.json",
        R"({"materials": {"tex": {"type": "diffuse", "reflectance": {"texture": "tex.png",
            "scale": 0.5}}}, "objects": [{"mesh": "plain.obj", "material": "tex"}]})");
    EXPECT_EQ(without_dir(input_error([&] { load_scene(path); })),
              "plain.obj:4: face has no texture coordinates but its material \"tex\" is "
              "textured");
}

std::string base64(const std::string& bytes) {
    static const char* k_digits =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        std::uint32_t v = static_cast<std::uint8_t>(bytes[i]) << 16;
        if (i + 1 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 1]) << 8;
        if (i + 2 < bytes.size()) v |= static_cast<std::uint8_t>(bytes[i + 2]);
        out += k_digits[v >> 18 & 63];
        out += k_digits[v >> 12 & 63];
        out += i + 1 < bytes.size() ? k_digits[v >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? k_digits[v & 63] : '=';
    }
    return out;
}

TEST(TextureLoader, GltfEmbeddedImagesInADataUriOrABufferViewAreRead) {
    write_texture();
    std::ifstream in(radbake_test::scratch_file("tex.png"), std::ios::binary);
    const std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(png.size(), 8u);
    TextureCache cache;
    const std::shared_ptr<const Texture> from_file =
        cache.get(radbake_test::scratch_file("tex.png"));
    const char* material = R"({"pbrMetallicRoughness": {"metallicFactor": 0,
        "baseColorFactor": [0.5, 0.5, 0.5, 1], "baseColorTexture": {"index": 0}}})";
    // As a data: URI...
    std::string doc = gltf_triangle(material);
    const std::string external = R"("images": [{"uri": "tex.png"}])";
    doc.replace(doc.find(external), external.size(),
                R"("images": [{"uri": "data:image/png;base64,)" + base64(png) + "\"}]");
    // ...and in a bufferView of the model's buffer, after the triangle's 60 bytes.
    std::string geometry;
    const float values[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1};
    geometry.append(reinterpret_cast<const char*>(values), sizeof values);
    std::string view_doc = gltf_triangle(material);
    view_doc.replace(view_doc.find(external), external.size(),
                     R"("images": [{"bufferView": 2, "mimeType": "image/png"}])");
    const std::string buffer_from = R"("buffers": [{"byteLength": 60, "uri": ")";
    const std::size_t b0 = view_doc.find(buffer_from);
    const std::size_t b1 = view_doc.find("\"}]", b0);
    view_doc.replace(b0, b1 + 3 - b0,
                     R"("buffers": [{"byteLength": )" + std::to_string(60 + png.size()) +
                         R"(, "uri": "data:application/octet-stream;base64,)" +
                         base64(geometry + png) + "\"}]");
    const std::string views_end = R"({"buffer": 0, "byteOffset": 36, "byteLength": 24}])";
    view_doc.replace(view_doc.find(views_end), views_end.size(),
                     R"({"buffer": 0, "byteOffset": 36, "byteLength": 24},
                        {"buffer": 0, "byteOffset": 60, "byteLength": )" +
                         std::to_string(png.size()) + "}]");
    for (const std::string& text : {doc, view_doc}) {
        const Scene s = load_scene(write_file("embedded.gltf", text));
        ASSERT_EQ(s.materials.size(), 1u);
        const Material& m = s.materials[0];
        ASSERT_TRUE(m.reflectance_map);
        const Texture& t = *m.reflectance_map.texture;
        ASSERT_EQ(t.width(), 2);
        ASSERT_EQ(t.height(), 2);
        for (int y = 0; y < 2; ++y) {
            for (int x = 0; x < 2; ++x) {
                for (int c = 0; c < 3; ++c) {
                    EXPECT_EQ(t.level(0).at(x, y)[c], from_file->level(0).at(x, y)[c]);
                }
            }
        }
        EXPECT_NEAR(m.reflectance[0], 0.5f * from_file->mean()[0], 1e-6f);
        for (const std::string& w : s.warnings)
            EXPECT_EQ(w.find("baseColorTexture"), std::string::npos) << w;
    }
    // Bytes that are no image are one line naming the model and the image.
    std::string broken = doc;
    const std::size_t at = broken.find("image/png;base64,") + 17;
    broken.replace(at, 8, "AAAAAAAA");
    const std::string message =
        without_dir(input_error([&] { load_scene(write_file("broken.gltf", broken)); }));
    EXPECT_NE(message.find("broken.gltf: images[0]: not a PNG or JPEG image"), std::string::npos)
        << message;
    // A PNG header that claims 16384 x 16384 texels in 45 bytes is refused before decoding.
    std::string bomb("\x89PNG\r\n\x1a\n", 8);
    bomb += std::string("\0\0\0\x0dIHDR\0\0\x40\0\0\0\x40\0\x08\x02\0\0\0", 21);
    bomb += std::string("\0\0\0\0", 4);  // CRC (stb does not check it)
    bomb += std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    const std::string claim = without_dir(input_error([&] {
        decode_texture_image({reinterpret_cast<const unsigned char*>(bomb.data()), bomb.size()},
                             "bomb.png");
    }));
    EXPECT_EQ(claim, "bomb.png: an image of 16384x16384 texels does not fit in its 45 bytes");
}

TEST(TextureLoader, MissingTextureFileNamesTheKey) {
    write_file("square.obj", k_square_obj);
    const auto path = write_file(
        "scene.json", R"({"materials": {"tex": {"type": "diffuse", "reflectance": {"texture":
            "nothere.png"}}}, "objects": [{"mesh": "square.obj", "material": "tex"}]})");
    const std::string message = without_dir(input_error([&] { load_scene(path); }));
    EXPECT_NE(message.find("materials.tex.reflectance.texture"), std::string::npos) << message;
    EXPECT_NE(message.find("nothere.png: no such texture file"), std::string::npos) << message;
}

TEST(TextureLoader, BadTextureFileAndBadNames) {
    write_file("square.obj", k_square_obj);
    write_file("junk.png", "not a png at all");
    write_texture();
    auto error = [&](const std::string& material) {
        const auto path = write_file(
            "scene.json", R"({"materials": {"tex": )" + material +
                              R"(}, "objects": [{"mesh": "square.obj", "material": "tex"}]})");
        return without_dir(input_error([&] { load_scene(path); }));
    };
    EXPECT_NE(error(R"({"type": "diffuse", "reflectance": {"texture": "junk.png"}})")
                  .find("junk.png: not a PNG file"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "diffuse", "reflectance": {"texture": "tex.png", "scale": 0.5,
                       "filter": "box"}})")
                  .find("materials.tex.reflectance.filter"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "diffuse", "reflectance": {"texture": "tex.png", "scale": 0.5,
                       "wrap": "mirror"}})")
                  .find("unknown wrap \"mirror\""),
              std::string::npos);
    // Texel 255 is reflectance 1: scale 1 reaches it.
    EXPECT_NE(error(R"({"type": "diffuse", "reflectance": {"texture": "tex.png"}})")
                  .find("materials.tex.reflectance: texture tex.png times its scale"),
              std::string::npos);
    // MTL: the line of map_Kd.
    write_file("m.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd missing.png\n");
    write_file("m.obj",
               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\n");
    const std::string mtl =
        without_dir(input_error([&] { load_scene(radbake_test::scratch_file("m.obj")); }));
    EXPECT_EQ(mtl.rfind("m.mtl:3: ", 0), 0u) << mtl;
}

TEST(TextureLoader, PatchReflectanceIsTheTextureMeanOverThePatch) {
    // Left half of the square texture-black, right half white * 0.5: patches left of x = 0.5
    // average near 0, those right of it near 0.5, and the area-weighted mean over all patches is
    // the material's mean.
    Picture p;
    p.width = 2;
    p.height = 1;
    p.rgb = {0, 0, 0, 255, 255, 255};
    write_png(p, radbake_test::scratch_file("halves.png"));
    write_file("square.obj", k_square_obj);
    const Scene s = load_scene(write_file(
        "scene.json",
        R"({"materials": {"tex": {"type": "diffuse", "reflectance": {"texture": "halves.png",
            "filter": "nearest", "wrap": "clamp", "scale": 0.5}}},
            "objects": [{"mesh": "square.obj", "material": "tex"}]})"));
    PatchOptions options;
    options.max_edge = 0.2f;
    const PatchMesh patches = make_patches(s, options);
    ASSERT_GT(patches.patches.size(), 20u);
    double weighted = 0, area = 0;
    for (const Patch& patch : patches.patches) {
        weighted += patch.reflectance[0] * patch.area;
        area += patch.area;
        float max_x = 0, min_x = 1;
        for (auto v : patch.vertices) {
            max_x = std::max(max_x, patches.positions[v].x());
            min_x = std::min(min_x, patches.positions[v].x());
        }
        // Bilinear with clamp: 0 up to u = 0.25, 0.5 from u = 0.75, a ramp between.
        if (max_x <= 0.25f) {
            EXPECT_NEAR(patch.reflectance[0], 0.0f, 1e-6f);
        }
        if (min_x >= 0.75f) {
            EXPECT_NEAR(patch.reflectance[0], 0.5f, 1e-6f);
        }
    }
    // The reconstruction's mean over the square is 0.25, as the texel mean.
    EXPECT_NEAR(weighted / area, 0.25, 1e-3);
}

}  // namespace
}  // namespace radbake::mesh

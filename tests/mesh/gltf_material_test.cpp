// material_from_gltf (mesh/gltf_material.cpp): the boundaries of the mapping table in
// docs/scene-format.md, and what each case reports as dropped.
#include "mesh/gltf_material.h"

#include <gtest/gtest.h>

namespace radbake::mesh {
namespace {

using Dropped = std::vector<std::string>;

GltfMaterialFactors plastic() {
    GltfMaterialFactors f;
    f.base_color = Eigen::Vector3d(0.5, 0.25, 0.125);
    f.metallic = 0.0;
    return f;
}

TEST(GltfMaterial, MetallicZeroRoughnessOneIsPlainDiffuse) {
    Dropped dropped;
    const Material m = material_from_gltf(plastic(), dropped);
    EXPECT_EQ(m.type, MaterialType::diffuse);
    EXPECT_TRUE((m.reflectance == Rgb(0.5f, 0.25f, 0.125f)).all());
    EXPECT_TRUE((m.emission == Rgb::Zero()).all());
    EXPECT_TRUE(dropped.empty());
}

TEST(GltfMaterial, OnlyExactlySmoothFullMetalIsAMirror) {
    GltfMaterialFactors f = plastic();
    f.metallic = 1.0;
    f.roughness = 0.0;
    Dropped none;
    EXPECT_EQ(material_from_gltf(f, none).type, MaterialType::mirror);
    EXPECT_TRUE(none.empty());
    f.roughness = 0.01;
    Dropped rough;
    EXPECT_EQ(material_from_gltf(f, rough).type, MaterialType::diffuse);
    EXPECT_EQ(rough, (Dropped{"metallicFactor 1", "roughnessFactor 0.01"}));
    f.roughness = 0.0;
    f.metallic = 0.99;
    Dropped partly;
    EXPECT_EQ(material_from_gltf(f, partly).type, MaterialType::diffuse);
    EXPECT_EQ(partly, (Dropped{"metallicFactor 0.99", "roughnessFactor 0"}));
}

TEST(GltfMaterial, AnyTransmissionIsGlassAndTheRestIsDropped) {
    GltfMaterialFactors f = plastic();
    f.transmission = 0.3;
    f.emissive = Eigen::Vector3d(1, 0, 0);
    Dropped dropped;
    const Material m = material_from_gltf(f, dropped);
    EXPECT_EQ(m.type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(m.ior, 1.5f);
    EXPECT_EQ(dropped, (Dropped{"transmissionFactor 0.3 (glass transmits fully)",
                                "baseColorFactor (clear glass)", "roughnessFactor (smooth glass)",
                                "emission (glass does not emit)"}));
}

TEST(GltfMaterial, EmissionIsFactorTimesStrengthOnDiffuseOnly) {
    GltfMaterialFactors f = plastic();
    f.emissive = Eigen::Vector3d(1, 0.5, 0.25);
    f.emissive_strength = 8.0;
    Dropped dropped;
    EXPECT_TRUE((material_from_gltf(f, dropped).emission == Rgb(8, 4, 2)).all());
    f.metallic = 1.0;
    f.roughness = 0.0;
    Dropped mirror;
    EXPECT_TRUE((material_from_gltf(f, mirror).emission == Rgb::Zero()).all());
    EXPECT_EQ(mirror, (Dropped{"emission (mirrors do not emit)"}));
}

TEST(GltfMaterial, BaseColourAboveTheLimitIsClampedPerChannel) {
    GltfMaterialFactors f = plastic();
    f.base_color = Eigen::Vector3d(1.0, 0.995, 0.5);
    Dropped dropped;
    const Material m = material_from_gltf(f, dropped);
    EXPECT_TRUE((m.reflectance == Rgb(0.99f, 0.99f, 0.5f)).all());
    ASSERT_EQ(dropped.size(), 1u);
    EXPECT_EQ(dropped[0],
              "baseColorFactor above 0.99 (clamped: diffuse reflectance must be below 1)");
    // A mirror keeps a base colour of 1: mirror reflectance may be 1.
    f.metallic = 1.0;
    f.roughness = 0.0;
    Dropped none;
    EXPECT_TRUE((material_from_gltf(f, none).reflectance == Rgb(1.0f, 0.995f, 0.5f)).all());
}

TEST(GltfMaterial, IorWithoutTransmissionIsDropped) {
    GltfMaterialFactors f = plastic();
    f.ior = 1.33;
    Dropped dropped;
    EXPECT_EQ(material_from_gltf(f, dropped).type, MaterialType::diffuse);
    EXPECT_EQ(dropped, (Dropped{"KHR_materials_ior"}));
    f.transmission = 1.0;
    f.roughness = 0.0;
    f.base_color = Eigen::Vector3d::Ones();
    Dropped glass;
    EXPECT_FLOAT_EQ(material_from_gltf(f, glass).ior, 1.33f);
    EXPECT_TRUE(glass.empty());
}

}  // namespace
}  // namespace radbake::mesh

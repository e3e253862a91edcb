#include "mesh/gltf_material.h"

#include <sstream>

namespace radbake::mesh {
namespace {

constexpr double k_default_ior = 1.5;  // KHR_materials_ior's default

}  // namespace

std::string number_text(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

Material material_from_gltf(const GltfMaterialFactors& f, std::vector<std::string>& dropped) {
    Material m;
    const Eigen::Vector3d emission = f.emissive * f.emissive_strength;
    const bool emits = (emission.array() > 0.0).any();
    if (f.transmission > 0.0) {
        m.type = MaterialType::dielectric;
        m.reflectance = Rgb::Ones();
        m.ior = static_cast<float>(f.ior.value_or(k_default_ior));
        if (f.transmission < 1.0) {
            dropped.push_back("transmissionFactor " + number_text(f.transmission) +
                              " (glass transmits fully)");
        }
        if ((f.base_color.array() < 1.0).any()) dropped.push_back("baseColorFactor (clear glass)");
        if (f.roughness > 0.0) dropped.push_back("roughnessFactor (smooth glass)");
        if (f.metallic > 0.0) dropped.push_back("metallicFactor");
        if (emits) dropped.push_back("emission (glass does not emit)");
    } else if (f.metallic == 1.0 && f.roughness == 0.0) {
        m.type = MaterialType::mirror;
        m.reflectance = f.base_color.cast<float>().array();
        if (emits) dropped.push_back("emission (mirrors do not emit)");
    } else {
        m.type = MaterialType::diffuse;
        const Eigen::Vector3d clamped = f.base_color.cwiseMin(k_max_gltf_reflectance);
        if (clamped != f.base_color) {
            dropped.push_back("baseColorFactor above " + number_text(k_max_gltf_reflectance) +
                              " (clamped: diffuse reflectance must be below 1)");
        }
        m.reflectance = clamped.cast<float>().array();
        m.emission = emission.cast<float>().array();
        if (f.metallic > 0.0) dropped.push_back("metallicFactor " + number_text(f.metallic));
        if (f.roughness < 1.0) dropped.push_back("roughnessFactor " + number_text(f.roughness));
    }
    if (f.ior && m.type != MaterialType::dielectric) dropped.push_back("KHR_materials_ior");
    return m;
}

}  // namespace radbake::mesh

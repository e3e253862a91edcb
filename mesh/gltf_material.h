#pragma once
// glTF 2.0 metallic-roughness materials (with KHR_materials_emissive_strength, _transmission
// and _ior) mapped to radbake's three material types. The table and its reasons are in
// docs/scene-format.md ("glTF 2.0"); mesh/gltf_reader.cpp reads and checks the factors.
#include <optional>
#include <string>
#include <vector>

#include "mesh/scene.h"

namespace radbake::mesh {

/// The scalars of a glTF material the mapping reads, already checked against glTF's ranges.
/// Defaults are glTF's.
struct GltfMaterialFactors {
    Eigen::Vector3d base_color = Eigen::Vector3d::Ones();  ///< baseColorFactor RGB, in [0, 1]
    Eigen::Vector3d emissive = Eigen::Vector3d::Zero();    ///< emissiveFactor, in [0, 1]
    double metallic = 1.0;                                 ///< in [0, 1]
    double roughness = 1.0;                                ///< in [0, 1]
    double emissive_strength = 1.0;  ///< KHR_materials_emissive_strength, >= 0
    double transmission = 0.0;       ///< KHR_materials_transmission's factor, in [0, 1]
    std::optional<double> ior;       ///< KHR_materials_ior, >= 1, when the material has it
};

/// Highest diffuse reflectance a glTF base colour maps to: glTF allows 1, radbake's diffuse
/// reflectance must stay below 1 (docs/design.md; a closed room of 1 never converges).
inline constexpr double k_max_gltf_reflectance = 0.99;

/// The radbake material for `f` (its name left empty). `dropped` receives one entry per factor
/// the mapping cannot keep ("roughnessFactor 0.5"). Precondition: emissive * emissive_strength
/// is finite.
Material material_from_gltf(const GltfMaterialFactors& f, std::vector<std::string>& dropped);

/// A factor as the glTF reader's messages print it (the stream's default, six significant
/// digits: "0.5", "1.33").
std::string number_text(double v);

}  // namespace radbake::mesh

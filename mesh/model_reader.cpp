#include "mesh/model_reader.h"

#include <algorithm>
#include <cctype>

#include "mesh/errors.h"
#include "mesh/mesh_readers.h"
#include "mesh/obj_reader.h"

namespace radbake::mesh {

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

bool is_gltf_extension(const std::string& lower_ext) {
    return lower_ext == ".gltf" || lower_ext == ".glb";
}

bool is_model_extension(const std::string& lower_ext) {
    return lower_ext == ".obj" || lower_ext == ".ply" || lower_ext == ".off" ||
           is_gltf_extension(lower_ext);
}

PolygonModel read_model(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".obj") return read_obj(path);
    if (ext == ".ply") return read_ply(path);
    if (ext == ".off") return read_off(path);
    throw InputError(path.string() + ": unsupported model format \"" + ext +
                     "\" (expected .obj, .ply or .off)");
}

}  // namespace radbake::mesh

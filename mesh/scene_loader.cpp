#include "mesh/scene_loader.h"

#include "mesh/errors.h"

namespace radbake::mesh {

Scene load_scene(const std::filesystem::path& path, const LoadOptions&) {
    throw InputError(path.string() + ": scene loading is not implemented yet");
}

}  // namespace radbake::mesh

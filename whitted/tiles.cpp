#include "whitted/tiles.h"

#include <string>

#include "mesh/errors.h"

namespace radbake::whitted {

void check_image_options(int samples_per_pixel, int width, int height) {
    if (samples_per_pixel < 1) {
        throw InputError("samples per pixel must be at least 1 (got " +
                         std::to_string(samples_per_pixel) + ")");
    }
    if (width < 0 || height < 0) {
        throw InputError("image width and height must not be negative (got " +
                         std::to_string(width) + " x " + std::to_string(height) + ")");
    }
}

Camera image_camera(const mesh::Camera& record, int width, int height) {
    mesh::Camera sized = record;
    if (width > 0) sized.width = width;
    if (height > 0) sized.height = height;
    return Camera(sized);
}

}  // namespace radbake::whitted

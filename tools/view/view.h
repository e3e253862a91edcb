#pragma once
// `radbake view`: the baked patches drawn with VTK, in true colour (tone-mapped radiance) or
// false colour (luminance of any cell or point array, with a scalar bar), from the scene camera
// or an automatic framing; offscreen to PNG or in an interactive window.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "mesh/scene.h"

namespace radbake::tools {

enum class ViewColouring {
    true_colour,   ///< `radiance` * 2^exposure, clamped, sRGB-encoded (radbake::to_srgb)
    false_colour,  ///< luminance of `ViewOptions::array` through a colour map, with a scalar bar
};

/// What true colour shows, as `radbake render --shading` does.
enum class ViewShading {
    smooth,  ///< the point arrays `radiance` / `radiance_back` (the bake's vertex radiance),
             ///< interpolated across each patch; flat where a .vtp has no such point array
    flat,    ///< the cell arrays `radiance` / `radiosity_back` / pi, one colour per patch
};

struct ViewOptions {
    std::filesystem::path vtp;  ///< radiosity.vtp written by the bake (docs/bake-format.md)
    /// Offscreen to this PNG (written atomically); none: an interactive window.
    std::optional<std::filesystem::path> png;
    /// Picture size in pixels; 0 takes the camera's size when `camera` is set, else 800 x 600.
    int width = 0, height = 0;
    ViewColouring colouring = ViewColouring::true_colour;
    ViewShading shading = ViewShading::smooth;  ///< true colour
    /// False colour: a cell array, else a point array, of that name; "cell:NAME" or "point:NAME"
    /// chooses. 1 component is used as is, 3 components by Rec.709 luminance.
    std::string array = "radiance";
    bool log_scale = false;  ///< false colour on a log10 scale (values <= 0 take the bottom colour)
    float exposure_ev = 0.0f;  ///< true colour: radiance is scaled by 2^exposure_ev
    bool edges = false;        ///< draw every patch's edges
    bool scalar_bar = true;    ///< false colour: show the colour map's scalar bar
    /// The scene camera (same position, focal point, up, vertical view angle as the renders);
    /// none: frame the whole bake, looking along +z with +y up before the rotations below.
    std::optional<mesh::Camera> camera;
    /// Camera rotations about the focal point (degrees): azimuth about the view up vector, then
    /// elevation about the right vector (VTK's vtkCamera::Azimuth and Elevation).
    double azimuth_degrees = 0.0, elevation_degrees = 0.0;
    /// Keys of the interactive window (view_key_help) pressed in order before the first picture:
    /// c true/false colour, e edges, l linear/log. Lets the tests drive the window's keys
    /// offscreen.
    std::string keys;
};

/// Renders the view. Throws radbake::InputError (one line) when there is no X display (with the
/// `xvfb-run -a` hint, before VTK opens anything), when the .vtp is missing or malformed, or when
/// the chosen array is missing or unusable. With no `png`, returns when the window is closed.
void render_view(const ViewOptions& options);

/// One-line help on the interactive window's mouse and keys.
std::string view_key_help();

/// The scalar bar's title for array `name` (as given in ViewOptions::array): the array, the
/// quantity shown and its unit, and "log" on a log scale.
std::string false_colour_title(std::string_view name, int components, bool log_scale);

}  // namespace radbake::tools

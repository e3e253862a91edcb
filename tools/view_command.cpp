#include <cstdio>
#include <filesystem>
#include <memory>

#include "mesh/scene_loader.h"
#include "radiosity/bake_folder.h"
#include "tools/cli_support.h"
#include "tools/commands.h"
#include "tools/view/view.h"

namespace radbake::tools {

namespace {

struct ViewCommandOptions {
    ViewOptions view;
    std::filesystem::path input;
    std::filesystem::path png;
    std::filesystem::path scene;
    bool array_given = false;
};

void run_view(ViewCommandOptions& o, const CommonOptions& common) {
    ViewOptions view = o.view;
    // A bake folder stands for the radiosity.vtp inside it (the new one while a bake commits).
    view.vtp = std::filesystem::is_directory(o.input)
                   ? radiosity::resolve_bake_file(o.input, "radiosity.vtp")
                   : o.input;
    check_output_file(o.png, "-o", "");
    if (!o.png.empty()) view.png = o.png;
    if (o.array_given || view.log_scale) view.colouring = ViewColouring::false_colour;
    if (!o.scene.empty()) {
        mesh::LoadOptions load;
        if (view.width > 0) load.width = view.width;
        if (view.height > 0) load.height = view.height;
        const mesh::Scene scene = mesh::load_scene(o.scene, load);
        print_warnings(scene);
        view.camera = scene.camera;
    }
    if (!view.png && !common.quiet) {
        std::printf("%s\n", view_key_help().c_str());
        std::fflush(stdout);  // before the window's event loop takes over
    }
    render_view(view);
}

}  // namespace

void add_view_command(CLI::App& app, const CommonOptions& common) {
    auto o = std::make_shared<ViewCommandOptions>();
    auto* cmd = app.add_subcommand(
        "view",
        "Show the bake's patches with VTK: true colour (tone-mapped radiance) or false colour of\n"
        "any array with a scalar bar; offscreen to a PNG with -o, else an interactive window.\n"
        "Needs an X display; headless, run it as `xvfb-run -a radbake view ...`.");
    cmd->add_option("vtp", o->input, "The bake's radiosity.vtp (or the bake folder holding it)")
        ->required();
    cmd->add_option("-o,--output", o->png, "Render offscreen to this PNG instead of a window");
    cmd->add_option("--width", o->view.width,
                    "Picture width in pixels (default: the scene camera's, else 800)")
        ->check(CLI::Range(1, 16384));
    cmd->add_option("--height", o->view.height,
                    "Picture height in pixels (default: the scene camera's, else 600)")
        ->check(CLI::Range(1, 16384));
    cmd->add_option_function<std::string>(
           "--array",
           [o](const std::string& name) {
               o->view.array = name;
               o->array_given = true;
           },
           "False colour of this cell array (else point array; force with cell:NAME or "
           "point:NAME): 3-component arrays by luminance, e.g. radiance, radiosity, area")
        ->type_name("NAME");
    cmd->add_flag("--log", o->view.log_scale,
                  "False colour on a log10 scale (implies false colour of --array, default "
                  "radiance)");
    cmd->add_option("--exposure", o->view.exposure_ev,
                    "True colour: scale radiance by 2^EV before the sRGB curve (default 0)")
        ->type_name("EV");
    cmd->add_option_function<std::string>(
           "--shading",
           [o](const std::string& name) {
               o->view.shading = name == "flat" ? ViewShading::flat : ViewShading::smooth;
           },
           "True colour: smooth (the bake's vertex radiance, interpolated across each patch, "
           "as `radbake render` shades; default) or flat (each patch's own radiosity / pi)")
        ->type_name("smooth|flat")
        ->check(CLI::IsMember({"smooth", "flat"}));
    cmd->add_flag("--edges", o->view.edges, "Draw the patch edges");
    cmd->add_option("--scene", o->scene,
                    "Scene file whose camera to use (position, look_at, up, fov_y, size), so the "
                    "view matches the renders; without it the view frames the whole bake")
        ->check(CLI::ExistingFile);
    cmd->add_option("--azimuth", o->view.azimuth_degrees,
                    "Rotate the camera about its up vector around the focal point (degrees)")
        ->type_name("A");
    cmd->add_option("--elevation", o->view.elevation_degrees,
                    "Then tilt it up about its right vector (degrees, -90..90)")
        ->type_name("E")
        ->check(CLI::Range(-90.0, 90.0));
    cmd->callback([o, &common] { run_view(*o, common); });
}

}  // namespace radbake::tools

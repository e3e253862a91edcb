#include "tools/view/view.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "tools/view/display.h"
#include "tools/view/vtk_output.h"
#include "whitted/image.h"

namespace radbake::tools {

namespace {

constexpr int k_default_width = 800;
constexpr int k_default_height = 600;

// Keeps the first error a VTK object reports, so that it becomes our one-line InputError.
class ErrorCatcher : public vtkCommand {
public:
    static ErrorCatcher* New() { return new ErrorCatcher; }
    void Execute(vtkObject*, unsigned long, void* call_data) override {
        if (m_message.empty() && call_data != nullptr) {
            m_message = static_cast<const char*>(call_data);
        }
    }
    bool caught() const { return !m_message.empty(); }
    // VTK's text is "ERROR: In FILE, line N\nvtkClass (0x...): what": keep "what", on one line.
    std::string what() const {
        std::string text = m_message;
        if (const auto at = text.find("): "); at != std::string::npos) text = text.substr(at + 3);
        std::replace(text.begin(), text.end(), '\n', ' ');
        while (!text.empty() && text.back() == ' ') text.pop_back();
        return text;
    }

private:
    std::string m_message;
};

vtkSmartPointer<vtkPolyData> read_vtp(const std::filesystem::path& path) {
    const std::string name = path.string();
    if (!std::filesystem::exists(path)) throw InputError(name + ": no such file");
    if (!std::filesystem::is_regular_file(path)) throw InputError(name + ": not a file");
    silence_vtk_output();
    vtkNew<vtkXMLPolyDataReader> reader;
    if (reader->CanReadFile(name.c_str()) == 0) {
        throw InputError(name + ": not a VTK XML PolyData (.vtp) file");
    }
    vtkNew<ErrorCatcher> errors;
    reader->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->SetFileName(name.c_str());
    reader->Update();
    if (errors->caught()) throw InputError(name + ": malformed .vtp: " + errors->what());
    if (reader->GetErrorCode() != 0) throw InputError(name + ": malformed .vtp");
    vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
    if (data == nullptr || data->GetNumberOfCells() == 0) {
        throw InputError(name + ": no patches (the .vtp has no cells)");
    }
    return data;
}

// Matplotlib's viridis at nine even stops (van der Walt & Smith 2015): perceptually uniform and
// readable in grey, so equal steps in the scalar look like equal steps in colour.
constexpr std::array<std::array<int, 3>, 9> k_viridis = {{{0x44, 0x01, 0x54},
                                                          {0x47, 0x2d, 0x7b},
                                                          {0x3b, 0x52, 0x8b},
                                                          {0x2c, 0x72, 0x8e},
                                                          {0x21, 0x91, 0x8c},
                                                          {0x28, 0xae, 0x80},
                                                          {0x5e, 0xc9, 0x62},
                                                          {0xad, 0xdc, 0x30},
                                                          {0xfd, 0xe7, 0x25}}};

vtkSmartPointer<vtkLookupTable> make_viridis(double lo, double hi, bool log_scale) {
    auto table = vtkSmartPointer<vtkLookupTable>::New();
    constexpr int n = 256;
    table->SetNumberOfTableValues(n);
    if (log_scale) table->SetScaleToLog10();
    table->SetRange(lo, hi);
    table->Build();
    for (int i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / (n - 1) * (k_viridis.size() - 1);
        const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(t), k_viridis.size() - 2);
        const double f = t - static_cast<double>(k);
        double rgb[3];
        for (int c = 0; c < 3; ++c) {
            rgb[c] = ((1.0 - f) * k_viridis[k][c] + f * k_viridis[k + 1][c]) / 255.0;
        }
        table->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
    }
    return table;
}

std::string_view unit_of(std::string_view array) {
    if (array == "radiosity" || array == "radiosity_back") return "W/m^2";
    if (array == "radiance" || array == "emission") return "W/(sr m^2)";
    if (array == "reflectance") return "fraction";
    if (array == "area") return "scene units^2";
    if (array == "patch_id" || array == "material") return "index";
    return "";
}

struct ArrayChoice {
    std::string name;      // without a cell:/point: prefix
    bool on_points = false;
    vtkDataArray* array = nullptr;
};

ArrayChoice find_array(vtkPolyData& data, const std::string& spec, const std::string& file) {
    ArrayChoice choice;
    bool cells = true, points = true;
    choice.name = spec;
    if (spec.rfind("cell:", 0) == 0) {
        choice.name = spec.substr(5);
        points = false;
    } else if (spec.rfind("point:", 0) == 0) {
        choice.name = spec.substr(6);
        cells = false;
    }
    if (cells) choice.array = data.GetCellData()->GetArray(choice.name.c_str());
    if (choice.array == nullptr && points) {
        choice.array = data.GetPointData()->GetArray(choice.name.c_str());
        choice.on_points = choice.array != nullptr;
    }
    if (choice.array == nullptr) {
        std::string known;
        for (int i = 0; i < data.GetCellData()->GetNumberOfArrays(); ++i) {
            if (const char* n = data.GetCellData()->GetArrayName(i)) known += std::string(" ") + n;
        }
        for (int i = 0; i < data.GetPointData()->GetNumberOfArrays(); ++i) {
            if (const char* n = data.GetPointData()->GetArrayName(i)) {
                known += std::string(" point:") + n;
            }
        }
        throw InputError(file + ": --array: no numeric array \"" + spec + "\" (arrays:" + known +
                         ")");
    }
    const int components = choice.array->GetNumberOfComponents();
    if (components != 1 && components != 3) {
        throw InputError(file + ": --array: \"" + spec + "\" has " + std::to_string(components) +
                         " components; false colour needs 1 (a value) or 3 (RGB)");
    }
    return choice;
}

// Everything the window shows, kept so that the interactive keys can switch it.
class ViewScene {
public:
    ViewScene(const ViewOptions& options, vtkSmartPointer<vtkPolyData> data)
        : m_options(options), m_data(std::move(data)) {
        m_mapper->SetInputData(m_data);
        m_actor->SetMapper(m_mapper);
        // Unlit: a pixel shows the patch's own tone-mapped radiance, as the renders do.
        m_actor->GetProperty()->LightingOff();
        m_actor->GetProperty()->SetEdgeColor(0.12, 0.12, 0.12);
        m_actor->GetProperty()->SetLineWidth(1.0f);
        m_renderer->AddActor(m_actor);
        m_renderer->SetBackground(0.0, 0.0, 0.0);
        m_bar->SetNumberOfLabels(5);
        m_bar->SetLabelFormat("%.3g");
        m_bar->SetPosition(0.86, 0.08);
        m_bar->SetWidth(0.12);
        m_bar->SetHeight(0.84);
        m_bar->SetMaximumWidthInPixels(90);
        m_bar->UnconstrainedFontSizeOn();
        m_bar->GetTitleTextProperty()->SetFontSize(14);
        m_bar->GetLabelTextProperty()->SetFontSize(12);
        m_bar->GetTitleTextProperty()->SetColor(1.0, 1.0, 1.0);
        m_bar->GetLabelTextProperty()->SetColor(1.0, 1.0, 1.0);
        m_bar->GetTitleTextProperty()->ItalicOff();
        m_bar->GetLabelTextProperty()->ItalicOff();
        m_bar->GetTitleTextProperty()->ShadowOff();
        m_bar->GetLabelTextProperty()->ShadowOff();
        m_renderer->AddViewProp(m_bar);
        set_edges(options.edges);
    }

    vtkRenderer* renderer() { return m_renderer; }

    void show(ViewColouring colouring) {
        if (colouring == ViewColouring::true_colour) {
            show_true_colour();
        } else {
            show_false_colour();
        }
        m_colouring = colouring;
    }
    ViewColouring colouring() const { return m_colouring; }
    void toggle_colouring() {
        show(m_colouring == ViewColouring::true_colour ? ViewColouring::false_colour
                                                       : ViewColouring::true_colour);
    }
    void set_edges(bool on) {
        m_edges = on;
        m_actor->GetProperty()->SetEdgeVisibility(on);
    }
    void toggle_edges() { set_edges(!m_edges); }
    void toggle_log() {
        m_options.log_scale = !m_options.log_scale;
        m_false_scalars = nullptr;
        if (m_colouring == ViewColouring::false_colour) show_false_colour();
    }

private:
    void show_true_colour() {
        if (m_true_colours == nullptr) m_true_colours = make_true_colours();
        m_data->GetCellData()->AddArray(m_true_colours);
        m_mapper->SetScalarModeToUseCellFieldData();
        m_mapper->SelectColorArray(m_true_colours->GetName());
        m_mapper->SetColorModeToDirectScalars();
        m_mapper->InterpolateScalarsBeforeMappingOff();
        m_mapper->ScalarVisibilityOn();
        m_bar->SetVisibility(false);
    }

    void show_false_colour() {
        if (m_false_scalars == nullptr) make_false_colour();
        auto* attributes = m_choice.on_points
                               ? static_cast<vtkDataSetAttributes*>(m_data->GetPointData())
                               : static_cast<vtkDataSetAttributes*>(m_data->GetCellData());
        attributes->AddArray(m_false_scalars);
        if (m_choice.on_points) {
            m_mapper->SetScalarModeToUsePointFieldData();
            m_mapper->InterpolateScalarsBeforeMappingOn();  // the colour map, not colours, is interpolated
        } else {
            m_mapper->SetScalarModeToUseCellFieldData();
            m_mapper->InterpolateScalarsBeforeMappingOff();
        }
        m_mapper->SelectColorArray(m_false_scalars->GetName());
        m_mapper->SetColorModeToMapScalars();
        m_mapper->SetLookupTable(m_table);
        m_mapper->UseLookupTableScalarRangeOn();
        m_mapper->ScalarVisibilityOn();
        m_bar->SetLookupTable(m_table);
        m_bar->SetTitle(m_title.c_str());
        m_bar->SetVisibility(m_options.scalar_bar);
    }

    vtkSmartPointer<vtkUnsignedCharArray> make_true_colours() {
        vtkDataArray* radiance = m_data->GetCellData()->GetArray("radiance");
        if (radiance == nullptr || radiance->GetNumberOfComponents() != 3) {
            throw InputError(m_options.vtp.string() +
                             ": no 3-component cell array \"radiance\" for true colour");
        }
        const vtkIdType n = radiance->GetNumberOfTuples();
        // whitted::to_srgb on a one-row image, so the view's colours are the renders' colours.
        whitted::Image row(static_cast<int>(n), 1);
        for (vtkIdType i = 0; i < n; ++i) {
            double v[3];
            radiance->GetTuple(i, v);
            row.pixels[static_cast<std::size_t>(i)] =
                Rgb(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
        }
        const whitted::Picture srgb = whitted::to_srgb(row, m_options.exposure_ev);
        auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
        colours->SetName("radbake true colour");
        colours->SetNumberOfComponents(3);
        colours->SetNumberOfTuples(n);
        for (vtkIdType i = 0; i < n; ++i) {
            for (int c = 0; c < 3; ++c) {
                colours->SetTypedComponent(i, c, srgb.rgb[3 * static_cast<std::size_t>(i) + c]);
            }
        }
        return colours;
    }

    void make_false_colour() {
        const std::string file = m_options.vtp.string();
        m_choice = find_array(*m_data, m_options.array, file);
        vtkDataArray* source = m_choice.array;
        const int components = source->GetNumberOfComponents();
        const vtkIdType n = source->GetNumberOfTuples();
        m_false_scalars = vtkSmartPointer<vtkDoubleArray>::New();
        m_false_scalars->SetName(m_options.log_scale ? "radbake false colour (log)"
                                                     : "radbake false colour");
        m_false_scalars->SetNumberOfTuples(n);
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        double lowest_positive = std::numeric_limits<double>::infinity();
        for (vtkIdType i = 0; i < n; ++i) {
            double v[3] = {0.0, 0.0, 0.0};
            source->GetTuple(i, v);
            const double value = components == 3 ? luminance(Rgb(static_cast<float>(v[0]),
                                                                 static_cast<float>(v[1]),
                                                                 static_cast<float>(v[2])))
                                                 : v[0];
            m_false_scalars->SetValue(i, value);
            if (!std::isfinite(value)) continue;
            lo = std::min(lo, value);
            hi = std::max(hi, value);
            if (value > 0.0) lowest_positive = std::min(lowest_positive, value);
        }
        if (!std::isfinite(lo)) {
            throw InputError(file + ": --array " + m_options.array + ": no finite values");
        }
        if (m_options.log_scale) {
            if (!std::isfinite(lowest_positive)) {
                throw InputError(file + ": --log: array \"" + m_options.array +
                                 "\" has no positive values");
            }
            lo = lowest_positive;
            if (hi <= lo) hi = lo * 10.0;
        } else if (hi <= lo) {
            hi = lo + std::max(1.0, std::abs(lo)) * 1e-3;  // a constant array still maps
        }
        m_table = make_viridis(lo, hi, m_options.log_scale);
        m_title = false_colour_title(m_options.array, components, m_options.log_scale);
    }

    ViewOptions m_options;
    vtkSmartPointer<vtkPolyData> m_data;
    vtkNew<vtkPolyDataMapper> m_mapper;
    vtkNew<vtkActor> m_actor;
    vtkNew<vtkRenderer> m_renderer;
    vtkNew<vtkScalarBarActor> m_bar;
    vtkSmartPointer<vtkUnsignedCharArray> m_true_colours;
    vtkSmartPointer<vtkDoubleArray> m_false_scalars;
    vtkSmartPointer<vtkLookupTable> m_table;
    ArrayChoice m_choice;
    std::string m_title;
    ViewColouring m_colouring = ViewColouring::true_colour;
    bool m_edges = false;
};

void place_camera(vtkRenderer& renderer, const ViewOptions& options) {
    vtkCamera* camera = renderer.GetActiveCamera();
    if (options.camera) {
        const mesh::Camera& c = *options.camera;
        camera->SetPosition(c.position.x(), c.position.y(), c.position.z());
        camera->SetFocalPoint(c.look_at.x(), c.look_at.y(), c.look_at.z());
        camera->SetViewUp(c.up.x(), c.up.y(), c.up.z());
        camera->SetViewAngle(c.fov_y_degrees);  // VTK's view angle is vertical by default
    } else {
        camera->SetPosition(0.0, 0.0, -1.0);
        camera->SetFocalPoint(0.0, 0.0, 0.0);
        camera->SetViewUp(0.0, 1.0, 0.0);
        camera->SetViewAngle(30.0);
    }
    camera->OrthogonalizeViewUp();
    camera->Azimuth(options.azimuth_degrees);
    // Stay short of the poles, where the view up vector and the view direction would coincide.
    camera->Elevation(std::clamp(options.elevation_degrees, -89.0, 89.0));
    camera->OrthogonalizeViewUp();
    if (!options.camera) renderer.ResetCamera();  // keeps the direction, fits the bounds
    renderer.ResetCameraClippingRange();
}

// Trackball camera plus the view's own keys; 'e' (exit in VTK's default style) toggles edges.
class ViewInteractorStyle : public vtkInteractorStyleTrackballCamera {
public:
    static ViewInteractorStyle* New();
    vtkTypeMacro(ViewInteractorStyle, vtkInteractorStyleTrackballCamera)

    void set_scene(ViewScene* scene) { m_scene = scene; }

    void OnChar() override {
        vtkRenderWindowInteractor* interactor = GetInteractor();
        switch (interactor->GetKeyCode()) {
            case 'c':
            case 'C':
                run_safely([this] { m_scene->toggle_colouring(); });
                break;
            case 'e':
            case 'E':
                m_scene->toggle_edges();
                break;
            case 'l':
            case 'L':
                run_safely([this] { m_scene->toggle_log(); });
                break;
            default:
                vtkInteractorStyleTrackballCamera::OnChar();
                return;
        }
        interactor->Render();
    }

private:
    // A key must not throw through VTK's C event loop; an unusable array just keeps the view.
    template <class F>
    void run_safely(F&& f) {
        const ViewColouring before = m_scene->colouring();
        try {
            f();
        } catch (const InputError&) {
            m_scene->show(before);
        }
    }

    ViewScene* m_scene = nullptr;
};
vtkStandardNewMacro(ViewInteractorStyle);

}  // namespace

std::string view_key_help() {
    return "radbake view: left-drag rotates, right-drag or wheel zooms, middle-drag pans; keys: "
           "c true/false colour, e patch edges, l linear/log scale, r reset camera, q quit";
}

std::string false_colour_title(std::string_view name, int components, bool log_scale) {
    std::string bare(name);
    if (bare.rfind("cell:", 0) == 0) bare = bare.substr(5);
    if (bare.rfind("point:", 0) == 0) bare = bare.substr(6);
    std::string title = components == 3 ? "luminance of " + std::string(name) : std::string(name);
    const std::string_view unit = unit_of(bare);
    if (!unit.empty()) title += " [" + std::string(unit) + "]";
    if (log_scale) title += ", log scale";
    return title;
}

void render_view(const ViewOptions& options) {
    // Read and check the file first: a bad path is reported the same with or without a display.
    vtkSmartPointer<vtkPolyData> data = read_vtp(options.vtp);
    if (options.width < 0 || options.height < 0 || options.width > 16384 ||
        options.height > 16384) {
        throw InputError("--width/--height: " + std::to_string(options.width) + "x" +
                         std::to_string(options.height) + " is outside 1..16384 pixels");
    }
    if (options.png && !std::filesystem::is_directory(options.png->has_parent_path()
                                                          ? options.png->parent_path()
                                                          : std::filesystem::path("."))) {
        throw InputError(options.png->string() + ": output folder does not exist");
    }
    ViewScene scene(options, data);
    scene.show(options.colouring);  // array errors surface before any window opens
    require_display("view");

    int width = options.width, height = options.height;
    if (width == 0) width = options.camera ? options.camera->width : k_default_width;
    if (height == 0) height = options.camera ? options.camera->height : k_default_height;

    vtkNew<vtkRenderWindow> window;
    window->AddRenderer(scene.renderer());
    window->SetSize(width, height);
    window->SetMultiSamples(0);  // exact patch colours: no blending across patch boundaries
    place_camera(*scene.renderer(), options);

    if (options.png) {
        window->SetOffScreenRendering(1);
        window->Render();
        vtkNew<vtkWindowToImageFilter> capture;
        capture->SetInput(window);
        capture->ReadFrontBufferOff();
        capture->Update();
        write_atomically(*options.png, [&](const std::filesystem::path& temporary) {
            vtkNew<vtkPNGWriter> writer;
            writer->SetFileName(temporary.c_str());
            writer->SetInputConnection(capture->GetOutputPort());
            writer->Write();
            if (writer->GetErrorCode() != 0 || !std::filesystem::exists(temporary)) {
                throw InputError(options.png->string() + ": cannot write the view PNG");
            }
        });
        return;
    }

    window->SetWindowName(("radbake view " + options.vtp.filename().string()).c_str());
    vtkNew<vtkRenderWindowInteractor> interactor;
    vtkNew<ViewInteractorStyle> style;
    style->set_scene(&scene);
    interactor->SetInteractorStyle(style);
    interactor->SetRenderWindow(window);
    window->Render();
    interactor->Start();
}

}  // namespace radbake::tools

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
#include <vtkProperty2D.h>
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
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/image.h"
#include "tools/view/display.h"
#include "tools/view/vtk_output.h"
#include "tools/view/vtp_check.h"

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
    // VTK's reader trusts what the file declares: it sees only bytes check_vtp has accepted, and
    // reads them from memory, so the file cannot change in between.
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw InputError(name + ": cannot open");
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (in.bad()) throw InputError(name + ": cannot read");
    }
    check_vtp(bytes, name);
    silence_vtk_output();
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->ReadFromInputStringOn();
    reader->SetInputString(bytes);
    // The XML parser's message says where the file breaks; the reader's only that it did.
    vtkNew<ErrorCatcher> errors, parser_errors;
    reader->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->SetParserErrorObserver(parser_errors);
    reader->Update();
    if (parser_errors->caught()) {
        throw InputError(name + ": malformed .vtp: " + parser_errors->what());
    }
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
        const std::size_t k =
            std::min<std::size_t>(static_cast<std::size_t>(t), k_viridis.size() - 2);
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
    std::string name;  // without a cell:/point: prefix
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

double scalar_of(vtkDataArray& array, vtkIdType i) {
    double v[3] = {0.0, 0.0, 0.0};
    array.GetTuple(i, v);
    if (array.GetNumberOfComponents() == 3) {
        return luminance(
            Rgb(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])));
    }
    return v[0];
}

// What one side of the patches shows: `array` (cell or point data) times `scale`.
struct SideSource {
    vtkDataArray* array = nullptr;  // nullptr: zero (nothing leaves that side)
    bool on_points = false;
    double scale = 1.0;
};

// Each side of a patch is drawn by its own actor (the other side culled), because the bake keeps
// one radiosity per side: front faces (counter-clockwise on screen, as docs/design.md defines
// them) show the front arrays, back faces the back side's.
class ViewScene {
public:
    ViewScene(const ViewOptions& options, vtkSmartPointer<vtkPolyData> data)
        : m_options(options), m_data(std::move(data)) {
        for (int side = 0; side < 2; ++side) {
            // Each side gets its own shallow copy so that it can carry its own colour array.
            m_side_data[side] = vtkSmartPointer<vtkPolyData>::New();
            m_side_data[side]->ShallowCopy(m_data);
            m_mappers[side]->SetInputData(m_side_data[side]);
            m_actors[side]->SetMapper(m_mappers[side]);
            vtkProperty* property = m_actors[side]->GetProperty();
            // Unlit: a pixel shows the patch's own tone-mapped radiance, as the renders do.
            property->LightingOff();
            property->SetEdgeColor(0.12, 0.12, 0.12);
            property->SetLineWidth(1.0f);
            if (side == 0) {
                property->BackfaceCullingOn();
            } else {
                property->FrontfaceCullingOn();
            }
            m_renderer->AddActor(m_actors[side]);
        }
        // Dark grey, not black: the unlit back of a wall is black and should stand out.
        m_renderer->SetBackground(0.16, 0.17, 0.19);
        m_bar->SetOrientationToHorizontal();
        m_bar->SetLabelFormat("%.3g");
        m_bar->SetMaximumNumberOfColors(256);  // every entry of the table, ends included
        m_bar->SetBarRatio(0.3);
        m_bar->SetTitleRatio(0.45);
        m_bar->DrawBackgroundOn();
        m_bar->GetBackgroundProperty()->SetColor(0.0, 0.0, 0.0);
        m_bar->GetBackgroundProperty()->SetOpacity(0.55);
        for (vtkTextProperty* text :
             {m_bar->GetTitleTextProperty(), m_bar->GetLabelTextProperty()}) {
            text->SetColor(1.0, 1.0, 1.0);
            text->ItalicOff();
            text->ShadowOff();
            text->BoldOff();
        }
        m_renderer->AddViewProp(m_bar);
        set_edges(options.edges);
    }

    vtkRenderer* renderer() { return m_renderer; }

    /// Lays the scalar bar along the bottom: its text scales with the box, so the box keeps a
    /// legible height in pixels and the label count follows the width (about 85 px a label).
    void fit_bar(int width, int height) {
        const double bar_pixels = std::clamp(0.16 * height, 44.0, 72.0);
        m_bar->SetPosition(0.05, 0.01);
        m_bar->SetPosition2(0.90, std::min(0.5, bar_pixels / height));
        m_bar->SetNumberOfLabels(std::clamp(width / 85, 3, 6));
    }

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
        for (auto& actor : m_actors) actor->GetProperty()->SetEdgeVisibility(on);
    }
    void toggle_edges() { set_edges(!m_edges); }
    void toggle_log() {
        m_options.log_scale = !m_options.log_scale;
        m_false_ready = false;
        if (m_colouring != ViewColouring::false_colour) return;
        try {
            show_false_colour();
        } catch (const InputError&) {
            // Nothing positive to put on a log scale: back to the scale that worked.
            m_options.log_scale = !m_options.log_scale;
            m_false_ready = false;
            show_false_colour();
            throw;
        }
    }

private:
    vtkDataArray* cell_array(const char* name) { return m_data->GetCellData()->GetArray(name); }

    void show_true_colour() {
        if (!m_true_ready) make_true_colours();
        for (int side = 0; side < 2; ++side) {
            vtkPolyDataMapper* mapper = m_mappers[side];
            if (m_true_on_points[side]) {
                // VTK interpolates the corners' colours across each triangle (Gouraud).
                m_side_data[side]->GetPointData()->AddArray(m_true_colours[side]);
                mapper->SetScalarModeToUsePointFieldData();
            } else {
                m_side_data[side]->GetCellData()->AddArray(m_true_colours[side]);
                mapper->SetScalarModeToUseCellFieldData();
            }
            mapper->SelectColorArray(m_true_colours[side]->GetName());
            mapper->SetColorModeToDirectScalars();
            mapper->InterpolateScalarsBeforeMappingOff();
            mapper->ScalarVisibilityOn();
        }
        m_bar->SetVisibility(false);
    }

    void show_false_colour() {
        if (!m_false_ready) make_false_colour();
        for (int side = 0; side < 2; ++side) {
            vtkPolyDataMapper* mapper = m_mappers[side];
            vtkPolyData& data = *m_side_data[side];
            if (m_false_on_points[side]) {
                data.GetPointData()->AddArray(m_false_scalars[side]);
                mapper->SetScalarModeToUsePointFieldData();
                // Interpolate the value and colour it per pixel, not the colours of the corners.
                mapper->InterpolateScalarsBeforeMappingOn();
            } else {
                data.GetCellData()->AddArray(m_false_scalars[side]);
                mapper->SetScalarModeToUseCellFieldData();
                mapper->InterpolateScalarsBeforeMappingOff();
            }
            mapper->SelectColorArray(m_false_scalars[side]->GetName());
            mapper->SetColorModeToMapScalars();
            mapper->SetLookupTable(m_table);
            mapper->UseLookupTableScalarRangeOn();
            mapper->ScalarVisibilityOn();
        }
        m_bar->SetLookupTable(m_table);
        m_bar->SetTitle(m_title.c_str());
        m_bar->SetVisibility(m_options.scalar_bar);
    }

    void make_true_colours() {
        vtkDataArray* radiance = cell_array("radiance");
        if (radiance == nullptr || radiance->GetNumberOfComponents() != 3) {
            throw InputError(m_options.vtp.string() +
                             ": no 3-component cell array \"radiance\" for true colour");
        }
        // The back side is diffuse and emits nothing: L = B_back / pi (docs/design.md).
        vtkDataArray* back = cell_array("radiosity_back");
        const bool have_back = back != nullptr && back->GetNumberOfComponents() == 3 &&
                               back->GetNumberOfTuples() == radiance->GetNumberOfTuples();
        SideSource sources[2] = {
            {radiance, false, 1.0},
            have_back ? SideSource{back, false, k_inv_pi} : SideSource{radiance, false, 1.0}};
        if (m_options.shading == ViewShading::smooth) {
            // The bake's vertex radiance, per side, where the .vtp has it.
            const char* names[2] = {"radiance", "radiance_back"};
            for (int side = 0; side < 2; ++side) {
                vtkDataArray* a = m_data->GetPointData()->GetArray(names[side]);
                if (a != nullptr && a->GetNumberOfComponents() == 3 &&
                    a->GetNumberOfTuples() == m_data->GetNumberOfPoints())
                    sources[side] = {a, true, 1.0};
            }
        }
        for (int side = 0; side < 2; ++side) {
            const vtkIdType n = sources[side].array->GetNumberOfTuples();
            // radbake::to_srgb on a one-row image, so the view's colours are the renders' colours.
            radbake::Image row(static_cast<int>(n), 1);
            for (vtkIdType i = 0; i < n; ++i) {
                double v[3];
                sources[side].array->GetTuple(i, v);
                row.pixels[static_cast<std::size_t>(i)] =
                    Rgb(static_cast<float>(v[0]), static_cast<float>(v[1]),
                        static_cast<float>(v[2])) *
                    static_cast<float>(sources[side].scale);
            }
            const radbake::Picture srgb = radbake::to_srgb(row, m_options.exposure_ev);
            auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
            colours->SetName("radbake true colour");
            colours->SetNumberOfComponents(3);
            colours->SetNumberOfTuples(n);
            for (vtkIdType i = 0; i < n; ++i) {
                for (int c = 0; c < 3; ++c) {
                    colours->SetTypedComponent(i, c, srgb.rgb[3 * static_cast<std::size_t>(i) + c]);
                }
            }
            m_true_colours[side] = colours;
            m_true_on_points[side] = sources[side].on_points;
        }
        m_true_ready = true;
    }

    // The back side's counterpart of the chosen front array, where the bake has one.
    SideSource back_source(const ArrayChoice& front) {
        vtkDataArray* back = cell_array("radiosity_back");
        const bool have_back = back != nullptr && back->GetNumberOfComponents() == 3;
        if (have_back && front.name == "radiosity" && !front.on_points) return {back, false, 1.0};
        if (have_back && front.name == "radiance") return {back, false, k_inv_pi};
        if (front.name == "emission" && !front.on_points) return {nullptr, false, 0.0};
        return {front.array, front.on_points, 1.0};
    }

    void make_false_colour() {
        const std::string file = m_options.vtp.string();
        const ArrayChoice choice = find_array(*m_data, m_options.array, file);
        const SideSource sources[2] = {{choice.array, choice.on_points, 1.0}, back_source(choice)};
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        std::vector<double> positive;
        for (int side = 0; side < 2; ++side) {
            const SideSource& source = sources[side];
            const vtkIdType n =
                source.on_points ? m_data->GetNumberOfPoints() : m_data->GetNumberOfCells();
            auto values = vtkSmartPointer<vtkDoubleArray>::New();
            values->SetName("radbake false colour");
            values->SetNumberOfTuples(n);
            const bool usable = source.array != nullptr && source.array->GetNumberOfTuples() == n;
            for (vtkIdType i = 0; i < n; ++i) {
                const double value = usable ? source.scale * scalar_of(*source.array, i) : 0.0;
                values->SetValue(i, value);
                if (!std::isfinite(value)) continue;
                lo = std::min(lo, value);
                hi = std::max(hi, value);
                if (value > 0.0) positive.push_back(value);
            }
            m_false_scalars[side] = values;
            m_false_on_points[side] = source.on_points;
        }
        if (!std::isfinite(lo)) {
            throw InputError(file + ": --array " + m_options.array + ": no finite values");
        }
        if (m_options.log_scale) {
            if (positive.empty()) {
                throw InputError(file + ": --log: array \"" + m_options.array +
                                 "\" has no positive values");
            }
            // The 1st percentile of the positive values, not their minimum: a few patches deep
            // in a corner would otherwise stretch the scale over decades nobody looks at.
            const auto k = positive.begin() + static_cast<std::ptrdiff_t>(
                                                  0.01 * static_cast<double>(positive.size() - 1));
            std::nth_element(positive.begin(), k, positive.end());
            lo = *k;
            if (hi <= lo) hi = lo * 10.0;
        } else if (hi <= lo) {
            hi = lo + std::max(1.0, std::abs(lo)) * 1e-3;  // a constant array still maps
        }
        m_table = make_viridis(lo, hi, m_options.log_scale);
        m_title = false_colour_title(m_options.array, choice.array->GetNumberOfComponents(),
                                     m_options.log_scale);
        m_false_ready = true;
    }

    ViewOptions m_options;
    vtkSmartPointer<vtkPolyData> m_data;
    std::array<vtkSmartPointer<vtkPolyData>, 2> m_side_data;  // [0] front, [1] back
    std::array<vtkNew<vtkPolyDataMapper>, 2> m_mappers;
    std::array<vtkNew<vtkActor>, 2> m_actors;
    vtkNew<vtkRenderer> m_renderer;
    vtkNew<vtkScalarBarActor> m_bar;
    std::array<vtkSmartPointer<vtkUnsignedCharArray>, 2> m_true_colours;
    std::array<vtkSmartPointer<vtkDoubleArray>, 2> m_false_scalars;
    std::array<bool, 2> m_false_on_points = {false, false};
    std::array<bool, 2> m_true_on_points = {false, false};
    bool m_true_ready = false, m_false_ready = false;
    vtkSmartPointer<vtkLookupTable> m_table;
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
        if (c.type == mesh::CameraType::orthographic) {
            camera->ParallelProjectionOn();
            camera->SetParallelScale(0.5 * c.view_height);  // half the viewport's height
        }
        // A thin lens is shown as its pinhole: VTK draws everything in focus.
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

// The view's own keys: c true/false colour, e edges, l linear/log. Returns false for any other
// key. A key whose colouring cannot be shown (no such array) leaves the view as it was.
bool apply_key(ViewScene& scene, char key) {
    const ViewColouring before = scene.colouring();
    try {
        switch (key) {
            case 'c':
            case 'C':
                scene.toggle_colouring();
                return true;
            case 'e':
            case 'E':
                scene.toggle_edges();
                return true;
            case 'l':
            case 'L':
                scene.toggle_log();
                return true;
            default:
                return false;
        }
    } catch (const InputError&) {
        scene.show(before);
        return true;
    }
}

// Trackball camera plus the view's own keys ('e', exit in VTK's default style, toggles edges).
class ViewInteractorStyle : public vtkInteractorStyleTrackballCamera {
public:
    static ViewInteractorStyle* New();
    vtkTypeMacro(ViewInteractorStyle, vtkInteractorStyleTrackballCamera)

        void set_scene(ViewScene* scene) {
        m_scene = scene;
    }

    void OnChar() override {
        vtkRenderWindowInteractor* interactor = GetInteractor();
        if (apply_key(*m_scene, interactor->GetKeyCode())) {
            interactor->Render();
        } else {
            vtkInteractorStyleTrackballCamera::OnChar();
        }
    }

private:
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
    for (const char key : options.keys) {
        if (!apply_key(scene, key)) {
            throw InputError(std::string("keys: '") + key + "' is not a key of the view (c, e, l)");
        }
    }
    const XDisplay display("view");  // declared before the window: closed after it

    int width = options.width, height = options.height;
    if (width == 0) width = options.camera ? options.camera->width : k_default_width;
    if (height == 0) height = options.camera ? options.camera->height : k_default_height;

    vtkNew<vtkRenderWindow> window;
    window->SetDisplayId(display.handle());
    window->AddRenderer(scene.renderer());
    window->SetSize(width, height);
    window->SetMultiSamples(0);  // exact patch colours: no blending across patch boundaries
    place_camera(*scene.renderer(), options);
    scene.fit_bar(width, height);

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

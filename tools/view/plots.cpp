#include "tools/view/plots.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "tools/view/display.h"
#include "tools/view/vtk_output.h"

namespace radbake::tools {

namespace {

// Tableau 10: distinct hues that stay apart for readers with the common colour-vision
// deficiencies; series take them in order.
constexpr std::array<std::array<std::uint8_t, 3>, 10> k_palette = {{{31, 119, 180},
                                                                    {255, 127, 14},
                                                                    {44, 160, 44},
                                                                    {214, 39, 40},
                                                                    {148, 103, 189},
                                                                    {140, 86, 75},
                                                                    {227, 119, 194},
                                                                    {127, 127, 127},
                                                                    {188, 189, 34},
                                                                    {23, 190, 207}}};

bool plottable(double v, bool log_axis) { return std::isfinite(v) && (!log_axis || v > 0.0); }

vtkSmartPointer<vtkTable> make_table(const PlotSeries& s, const PlotOptions& options) {
    vtkNew<vtkDoubleArray> x, y;
    x->SetName("x");
    y->SetName(s.label.empty() ? "y" : s.label.c_str());
    for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (plottable(s.x[i], options.log_x) && plottable(s.y[i], options.log_y)) {
            x->InsertNextValue(s.x[i]);
            y->InsertNextValue(s.y[i]);
        }
    }
    auto table = vtkSmartPointer<vtkTable>::New();
    table->AddColumn(x);
    table->AddColumn(y);
    return table;
}

void style_axis(vtkAxis* axis, const std::string& title, bool log_scale) {
    axis->SetTitle(title);
    axis->SetLogScale(log_scale);
    axis->GetTitleProperties()->SetFontSize(14);
    axis->GetLabelProperties()->SetFontSize(12);
    axis->SetGridVisible(true);
}

}  // namespace

void write_plot(const std::vector<PlotSeries>& series, const PlotOptions& options,
                const std::filesystem::path& png) {
    for (const PlotSeries& s : series) {
        if (s.x.size() != s.y.size()) {
            throw InputError(png.string() + ": plot series \"" + s.label + "\" has " +
                             std::to_string(s.x.size()) + " x values but " +
                             std::to_string(s.y.size()) + " y values");
        }
    }
    if (options.width < 16 || options.height < 16 || options.width > 16384 ||
        options.height > 16384) {
        throw InputError(png.string() + ": plot size " + std::to_string(options.width) + "x" +
                         std::to_string(options.height) + " is outside 16..16384 pixels");
    }
    const XDisplay display("");  // declared before the view: closed after it
    silence_vtk_output();

    vtkNew<vtkContextView> view;
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    vtkRenderWindow* window = view->GetRenderWindow();
    window->SetDisplayId(display.handle());
    window->SetOffScreenRendering(1);
    window->SetMultiSamples(0);
    window->SetSize(options.width, options.height);

    vtkNew<vtkChartXY> chart;
    view->GetScene()->AddItem(chart);
    chart->SetTitle(options.title);
    chart->GetTitleProperties()->SetFontSize(16);
    chart->GetTitleProperties()->SetBold(true);
    style_axis(chart->GetAxis(vtkAxis::BOTTOM), options.x_label, options.log_x);
    style_axis(chart->GetAxis(vtkAxis::LEFT), options.y_label, options.log_y);

    std::vector<vtkSmartPointer<vtkTable>> tables;  // the plots read them at render time
    bool any_label = false;
    for (std::size_t i = 0; i < series.size(); ++i) {
        const PlotSeries& s = series[i];
        tables.push_back(make_table(s, options));
        if (tables.back()->GetNumberOfRows() == 0) continue;
        vtkPlot* plot = chart->AddPlot(s.markers_only ? vtkChart::POINTS : vtkChart::LINE);
        plot->SetInputData(tables.back(), 0, 1);
        const auto& rgb = options.palette.empty() ? k_palette[i % k_palette.size()]
                                                  : options.palette[i % options.palette.size()];
        plot->SetColor(rgb[0], rgb[1], rgb[2], 255);
        plot->SetWidth(s.markers_only ? 1.0f : 2.0f);
        plot->SetLabel(s.label);
        if (auto* points = vtkPlotPoints::SafeDownCast(plot); points && s.markers_only) {
            points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
            points->SetMarkerSize(10.0f);
        }
        any_label = any_label || !s.label.empty();
    }
    chart->SetShowLegend(any_label);
    chart->GetLegend()->GetLabelProperties()->SetFontSize(12);

    window->Render();
    vtkNew<vtkWindowToImageFilter> capture;
    capture->SetInput(window);
    capture->ReadFrontBufferOff();
    capture->Update();

    write_atomically(png, [&](const std::filesystem::path& temporary) {
        vtkNew<vtkPNGWriter> writer;
        writer->SetFileName(temporary.c_str());
        writer->SetInputConnection(capture->GetOutputPort());
        writer->Write();
        if (writer->GetErrorCode() != 0 || !std::filesystem::exists(temporary)) {
            throw InputError(png.string() + ": cannot write the plot PNG");
        }
    });
}

std::filesystem::path residual_time_plot_path(const std::filesystem::path& png) {
    std::filesystem::path out = png;
    out.replace_filename(png.stem().string() + "-time" + png.extension().string());
    return out;
}

void write_residual_plot(const std::vector<radiosity::ResidualSample>& history,
                         std::string_view solver_name, const std::filesystem::path& png) {
    static constexpr const char* k_channels[3] = {"red", "green", "blue"};
    // The same curves against iteration (png) and against solver wall time (the -time file).
    for (const bool against_time : {false, true}) {
        std::vector<PlotSeries> series(3);
        for (int c = 0; c < 3; ++c) {
            series[c].label = k_channels[c];
            for (const radiosity::ResidualSample& s : history) {
                series[c].x.push_back(against_time ? s.seconds : s.iteration);
                series[c].y.push_back(s.residual[static_cast<std::size_t>(c)]);
            }
        }
        PlotOptions options;
        options.title = "Radiosity solve (" + std::string(solver_name) + "): relative residual";
        options.x_label = against_time ? "solver time (s)" : "iteration";
        options.y_label = "relative residual";
        options.log_y = true;
        options.palette = {{214, 39, 40}, {44, 160, 44}, {31, 119, 180}};
        write_plot(series, options, against_time ? residual_time_plot_path(png) : png);
    }
}

}  // namespace radbake::tools

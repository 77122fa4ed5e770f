#pragma once
// Small scatter / polyline plots for study and benchmark tools: series of points on linear or
// logarithmic axes with tick labels, axis labels, a title and a legend, drawn into an Image
// with a built-in 5×7 bitmap font (digits, letters — lower case is drawn as upper case — and
// common punctuation). No dependencies beyond the PNG writer.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/image.h"

namespace wavelux::tools {

// 8-bit sRGB colour of plot elements.
using PlotColor = std::array<std::uint8_t, 3>;

// Distinct colours for series (blue, orange, green, red, purple, brown), cycled by index.
PlotColor PlotPaletteColor(std::size_t index);

enum class PlotMarker { None, Circle, Square, Diamond, Triangle };
// Circle, square, diamond, triangle, cycled by index.
PlotMarker PlotPaletteMarker(std::size_t index);

struct PlotPoint {
    double x = 0, y = 0;
};

struct PlotSeries {
    std::vector<PlotPoint> points;  // drawn in this order when `connect`
    PlotColor color{0, 0, 0};
    PlotMarker marker = PlotMarker::Circle;
    bool connect = true;  // polyline through the points
};

struct PlotLegendEntry {
    std::string label;
    PlotColor color{0, 0, 0};
    PlotMarker marker = PlotMarker::Circle;
    bool line = true;
};

struct PlotSpec {
    int width = 720, height = 520;
    std::string title, x_label, y_label;
    bool log_x = true, log_y = true;
    std::vector<PlotSeries> series;
    std::vector<PlotLegendEntry> legend;  // drawn in the top-right corner of the plot area
};

// Renders the plot (white background). Points that are not finite, or not positive on a
// logarithmic axis, are left out; the axis ranges cover the remaining points with a margin
// (a default range when there are none). Sizes below 200×150 are a SettingsError.
Image RenderPlot(const PlotSpec& spec);

// RenderPlot written as a PNG, atomically (colours exact to the 8-bit value). Throws IoError.
void WritePlotPng(const std::string& path, const PlotSpec& spec);

// Pixel width of `text` in the plot font at `scale` (6 × scale per character, minus the
// trailing gap), for callers laying out their own annotations.
int PlotTextWidth(const std::string& text, int scale);

// Tick label of a value: plain below 1e5 and from 1e-3 ("0.002", "1", "45000"), otherwise the
// shortest exact exponent form ("2e-5", "3.1e5").
std::string PlotTickLabel(double v);

}  // namespace wavelux::tools

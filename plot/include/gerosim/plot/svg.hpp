#pragma once
// Small SVG plotting: line charts (optionally a grid of them) and equal-aspect polygon drawings.
// Self-contained SVG 1.1 text that any browser, Inkscape or LaTeX (via svg package) shows.
#include <string>
#include <utility>
#include <vector>

namespace gerosim::plot {

struct Series {
  std::string label;
  std::vector<double> x, y;  ///< same length; non-finite points break the line
  std::string colour;        ///< CSS colour; empty picks from the palette
  bool dashed = false;
  bool filled = false;        ///< fill down to y = 0 (histograms as step outlines)
  bool markers = false;       ///< dots at the points instead of a line (scatter plots)
};

struct LineChart {
  std::string title, x_label, y_label;  ///< labels should carry units, e.g. "angle [deg]"
  std::vector<Series> series;
};

struct Shape {
  std::vector<std::pair<double, double>> points;  ///< closed polygon, or polyline if !closed
  std::string fill = "none", stroke = "#333";
  double fill_opacity = 0.6, stroke_width_px = 1.0;
  bool closed = true;
  std::string label;  ///< drawn at the centroid when not empty
};

struct Drawing {
  std::string title;
  std::vector<Shape> shapes;
};

/// Horizontal bars from zero, one per label, top to bottom (tornado charts of sensitivities).
struct BarChart {
  std::string title, x_label;
  std::vector<std::string> labels;
  std::vector<double> values;  ///< signed; non-finite values are drawn as "n/a"
};

/// Charts laid out in a grid of `columns`, each cell cell_width x cell_height pixels.
std::string render_svg(const std::vector<LineChart>& charts, int columns = 1,
                       int cell_width = 720, int cell_height = 420);
/// Equal-aspect drawings laid out in a grid of `columns`, each cell cell_size pixels square.
std::string render_svg(const std::vector<Drawing>& drawings, int columns, int cell_size = 420);

std::string render_svg(const std::vector<BarChart>& charts, int columns, int cell_width = 560, int cell_height = 320);
/// Palette colour i (cycled).
const char* palette(std::size_t i);

}  // namespace gerosim::plot

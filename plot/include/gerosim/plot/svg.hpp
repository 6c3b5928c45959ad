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
  bool stems = false;         ///< a vertical line from 0 to each point with a dot (spectra)
  bool dots = false;          ///< the line with a dot at each point (measured or solved points)
};

/// A shaded interval of x behind the data (port-timing bands on angle axes), labelled at its top.
struct Band {
  double x0 = 0, x1 = 0;
  std::string colour = "#1f77b4", label;
  double opacity = 0.12;  ///< of the fill; a band is drawn at least 3 px wide
};

/// A vertical line at x across the plot (events: dead centres, port openings), labelled inside
/// at its top.
struct Event {
  double x = 0;
  std::string label, colour = "#444";
};

/// A scalar over a rectangular grid, drawn as filled bands between `levels` (linear inside each
/// grid triangle) with a colour bar right of the plot: z[i * ys.size() + j] at (xs[i], ys[j]),
/// NaN cells left blank.
struct ColourField {
  std::vector<double> xs, ys, z;
  std::vector<double> levels;  ///< band edges, increasing (at least two)
  std::string label;           ///< the colour bar's, with its unit
};

/// A text label at a data point (iso-line values of contour plots), on a white halo.
struct Note {
  double x = 0, y = 0;
  std::string text, colour = "#333";
};

/// The legend goes into the first inside corner (top right, top left, bottom right, bottom
/// left) where it covers no data, else outside to the right of the plot.
struct LineChart {
  std::string title, x_label, y_label;  ///< labels should carry units, e.g. "angle [deg]"
  std::vector<Series> series;
  std::vector<Note> notes;
  std::vector<Band> bands;
  std::vector<Event> events;
  const ColourField* field = nullptr;  ///< filled contours behind the data (not owned)
  bool y_from_zero = false;  ///< the y axis includes 0
  bool x_from_zero = false;  ///< the x axis includes 0 (angle axes over one period, spectra)
  bool equal_aspect = false;  ///< one unit as long on both axes (orbits, positions)
};

/// Iso-lines of z over a rectangular grid (marching squares; z[i * ys.size() + j] at (xs[i],
/// ys[j]), NaN cells skipped) as one polyline series with NaN breaks between segments, and the
/// point where to write its label (the middle of its longest run), if the level occurs at all.
struct IsoLine {
  Series series;
  bool found = false;
  double label_x = 0, label_y = 0;
};
IsoLine iso_line(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& z, double level);

struct Shape {
  std::vector<std::pair<double, double>> points;  ///< closed polygon, or polyline if !closed
  std::string fill = "none", stroke = "#333";
  double fill_opacity = 0.6, stroke_width_px = 1.0;
  bool closed = true;
  std::string label;  ///< drawn at the centroid when not empty
  std::vector<std::vector<std::pair<double, double>>> holes;  ///< cut out of a closed fill (a ring)
};

/// A point drawn at a fixed size whatever the scale: a dot (seals) or a cross (rotor centres).
struct Marker {
  double x = 0, y = 0;
  std::string colour = "#000";
  bool cross = false;
  std::string label;  ///< beside it, when not empty
};

/// Equal-aspect drawing in the units of its points (mm), with a scale bar.
struct Drawing {
  std::string title;
  std::vector<Shape> shapes;
  std::vector<Marker> markers;
  std::string unit = "mm";  ///< of the scale bar
};

/// Horizontal bars from zero, one per label, top to bottom (tornado charts of sensitivities).
struct BarChart {
  std::string title, x_label;
  std::vector<std::string> labels;
  std::vector<double> values;  ///< signed; non-finite values are drawn as "n/a"
};

/// Charts laid out in a grid of `columns`, each cell cell_width x cell_height pixels, under a
/// figure heading when one is given (the pump's name and what the figure is).
std::string render_svg(const std::vector<LineChart>& charts, int columns = 1,
                       int cell_width = 720, int cell_height = 420, const std::string& heading = "");
/// Equal-aspect drawings laid out in a grid of `columns`, each cell cell_size pixels square.
std::string render_svg(const std::vector<Drawing>& drawings, int columns, int cell_size = 420, const std::string& heading = "");

std::string render_svg(const std::vector<BarChart>& charts, int columns, int cell_width = 560, int cell_height = 320,
                       const std::string& heading = "");
/// Text with &, <, > and " escaped for SVG (XML) and HTML.
std::string escape_markup(const std::string& text);
/// Palette colour i (cycled).
const char* palette(std::size_t i);

}  // namespace gerosim::plot

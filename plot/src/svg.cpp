#include "gerosim/plot/svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace gerosim::plot {

std::string escape_markup(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                               "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string escape(const std::string& text) { return escape_markup(text); }

// "Nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over span.
double nice_step(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / power;
  const double nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  return nice * power;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void settle() {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
      const double pad = std::max(1e-9, std::abs(hi) * 0.05 + 1e-9);
      lo -= pad, hi += pad;
    }
  }
};

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0;
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0)) return fmt::format("{:.3g}", v);
  return fmt::format("{:.{}f}", v, decimals);
}

// Does the segment (x0,y0)-(x1,y1) meet the rectangle [l,r] x [t,b]? (Liang-Barsky clipping.)
bool segment_meets_box(double x0, double y0, double x1, double y1, double l, double r, double t, double b) {
  double lo = 0, hi = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {x0 - l, r - x0, y0 - t, b - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double u = q[i] / p[i];
    if (p[i] < 0) lo = std::max(lo, u);
    else hi = std::min(hi, u);
    if (lo > hi) return false;
  }
  return true;
}

// A chart's plot area in the picture and its data ranges: where a data point goes.
struct Frame {
  double ox, oy, w, h;             // the chart's box in the picture
  double left, right, top, bottom;  // the plot area
  Range xr, yr;
  double xstep = 1, ystep = 1;
  double px(double x) const { return left + (x - xr.lo) / (xr.hi - xr.lo) * (right - left); }
  double py(double y) const { return bottom - (y - yr.lo) / (yr.hi - yr.lo) * (bottom - top); }
};

// The data ranges, with room for dots on the frame (they look cut off) and nice ticks.
// Equal units per pixel on both axes: the shorter range grows about its middle.
void make_equal_aspect(Frame& f) {
  const double ux = (f.xr.hi - f.xr.lo) / (f.right - f.left), uy = (f.yr.hi - f.yr.lo) / (f.bottom - f.top);
  const double u = std::max(ux, uy);
  const double cx = 0.5 * (f.xr.lo + f.xr.hi), cy = 0.5 * (f.yr.lo + f.yr.hi);
  f.xr.lo = cx - 0.5 * u * (f.right - f.left), f.xr.hi = cx + 0.5 * u * (f.right - f.left);
  f.yr.lo = cy - 0.5 * u * (f.bottom - f.top), f.yr.hi = cy + 0.5 * u * (f.bottom - f.top);
  f.xstep = f.ystep = nice_step(std::max(f.xr.hi - f.xr.lo, f.yr.hi - f.yr.lo), 8);
}

Frame frame_of(const LineChart& chart, double ox, double oy, double w, double h) {
  Frame f{ox, oy, w, h, ox + 70, ox + w - 20, oy + 30, oy + h - 50, {}, {}};
  if (chart.field) f.right -= 80;  // the colour bar
  for (const Series& s : chart.series) {
    for (double v : s.x) f.xr.add(v);
    for (double v : s.y) f.yr.add(v);
    if (s.stems) f.yr.add(0);
  }
  if (chart.field) {
    for (double v : chart.field->xs) f.xr.add(v);
    for (double v : chart.field->ys) f.yr.add(v);
  }
  if (chart.y_from_zero) f.yr.add(0);
  if (chart.x_from_zero) f.xr.add(0);
  f.xr.settle(), f.yr.settle();
  bool scatter = false;
  for (const Series& s : chart.series) scatter = scatter || s.markers;
  if (chart.field) {
    // The field fills the frame: no margin.
  } else if (scatter || chart.equal_aspect) {
    const double mx = 0.03 * (f.xr.hi - f.xr.lo), my = 0.03 * (f.yr.hi - f.yr.lo);
    f.xr.lo -= mx, f.xr.hi += mx, f.yr.lo -= my, f.yr.hi += my;
  } else {
    // Room between the data and the frame (a curve on the frame looks clipped); a zero
    // baseline stays on the frame.
    const double my = 0.03 * (f.yr.hi - f.yr.lo), mx = 0.02 * (f.xr.hi - f.xr.lo);
    if (!(chart.y_from_zero && f.yr.lo == 0)) f.yr.lo -= my;
    f.yr.hi += my;
    if (!chart.x_from_zero) f.xr.lo -= mx, f.xr.hi += mx;  // a spec line or the last point off the frame
  }
  if (chart.equal_aspect) {
    make_equal_aspect(f);
    return f;
  }
  f.ystep = nice_step(f.yr.hi - f.yr.lo, 6);
  if (!chart.field) f.yr.lo = std::floor(f.yr.lo / f.ystep) * f.ystep, f.yr.hi = std::ceil(f.yr.hi / f.ystep) * f.ystep;
  f.xstep = nice_step(f.xr.hi - f.xr.lo, 8);
  return f;
}

struct Legend {
  bool shown = false;
  double x = 0, y = 0, w = 0, h = 0;
};

// How much data a legend box at (l, t) would hide: segments, markers, stems and notes touched.
int data_under(const LineChart& chart, const Frame& f, double l, double t, double w, double h) {
  const double r = l + w, b = t + h;
  int hits = 0;
  for (const Series& s : chart.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t j = 0; j < n; ++j) {
      if (!std::isfinite(s.x[j]) || !std::isfinite(s.y[j])) continue;
      const double x = f.px(s.x[j]), y = f.py(s.y[j]);
      if (s.stems && segment_meets_box(x, f.py(0), x, y, l, r, t, b)) ++hits;
      else if ((s.markers || s.stems || n == 1) && x >= l - 3 && x <= r + 3 && y >= t - 3 && y <= b + 3) ++hits;
      else if (!s.markers && !s.stems && j + 1 < n && std::isfinite(s.x[j + 1]) && std::isfinite(s.y[j + 1]) &&
               segment_meets_box(x, y, f.px(s.x[j + 1]), f.py(s.y[j + 1]), l, r, t, b))
        ++hits;
      else if (s.filled && y < b && x >= l && x <= r) ++hits;  // the fill below the outline
    }
  }
  for (const Note& n : chart.notes) hits += f.px(n.x) >= l - 20 && f.px(n.x) <= r + 20 && f.py(n.y) >= t - 8 && f.py(n.y) <= b + 8;
  return hits;
}

// The legend's corner: the first that no line, marker, stem or note touches; else outside to
// the right (the plot narrows), unless that would squeeze the plot, then the least covered one.
Legend place_legend(const LineChart& chart, Frame& f) {
  std::size_t labelled = 0, longest = 0;
  for (const Series& s : chart.series) {
    labelled += !s.label.empty();
    if (!s.label.empty()) longest = std::max(longest, s.label.size());
  }
  Legend g;
  g.shown = labelled > 1;
  g.w = 7.2 * static_cast<double>(longest) + 36, g.h = 15.0 * static_cast<double>(labelled) + 8;
  if (!g.shown) return g;
  const double inset = 6;
  const std::pair<double, double> corners[4] = {{f.right - g.w - inset, f.top + inset},
                                                {f.left + inset, f.top + inset},
                                                {f.right - g.w - inset, f.bottom - g.h - inset},
                                                {f.left + inset, f.bottom - g.h - inset}};
  int best = -1, best_hits = 0;
  for (int c = 0; c < 4; ++c) {
    const int hits = data_under(chart, f, corners[c].first, corners[c].second, g.w, g.h);
    if (best < 0 || hits < best_hits) best = c, best_hits = hits;
  }
  const double outside_right = f.ox + f.w - 20 - g.w - 8;
  if (best_hits > 0 && outside_right - f.left > 0.65 * (f.right - f.left)) {
    f.right = outside_right;
    g.x = f.right + 8, g.y = f.top;
  } else {
    g.x = corners[best].first, g.y = corners[best].second;
  }
  return g;
}

// Shaded bands with their labels: centred on the band, inside the plot's width, never over
// another label.
void draw_bands(std::string& svg, const LineChart& chart, const Frame& f) {
  std::vector<std::pair<double, double>> band_labels;  // x extents of the labels drawn
  for (const Band& band : chart.bands) {
    double x0 = std::clamp(f.px(std::min(band.x0, band.x1)), f.left, f.right);
    double x1 = std::clamp(f.px(std::max(band.x0, band.x1)), f.left, f.right);
    if (x1 <= x0 && band.x1 <= band.x0) continue;
    if (x1 - x0 < 3) {  // a 2 degree trapped stretch must still be seen
      const double mid = 0.5 * (x0 + x1);
      x0 = std::max(f.left, mid - 1.5), x1 = std::min(f.right, mid + 1.5);
    }
    svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}" fill-opacity="{:.2f}"/>)" "\n",
                       x0, f.top, x1 - x0, f.bottom - f.top, band.colour, band.opacity);
    if (band.label.empty()) continue;
    const double half = 2.8 * static_cast<double>(band.label.size());
    const double x = std::clamp(0.5 * (x0 + x1), f.left + half, std::max(f.left + half, f.right - half));
    bool clear = true;
    for (auto [a, b] : band_labels) clear = clear && (x + half < a || x - half > b);
    if (!clear) continue;
    band_labels.emplace_back(x - half - 4, x + half + 4);
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-size="10" fill="{}">{}</text>)" "\n", x,
                       f.top - 3, band.colour, escape(band.label));
  }
}

void draw_axes(std::string& svg, const LineChart& chart, const Frame& f) {
  const char* grid = chart.field ? R"(stroke="#fff" stroke-opacity="0.25")" : R"(stroke="#e5e5e5")";
  for (double t = std::ceil(f.xr.lo / f.xstep) * f.xstep; t <= f.xr.hi + 1e-9 * f.xstep; t += f.xstep) {
    svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" {5}/>)"
                       R"(<text x="{0:.1f}" y="{3:.1f}" text-anchor="middle">{4}</text>)" "\n",
                       f.px(t), f.top, f.bottom, f.bottom + 16, tick_label(t, f.xstep), grid);
  }
  for (double t = std::ceil(f.yr.lo / f.ystep - 1e-9) * f.ystep; t <= f.yr.hi + 1e-9 * f.ystep; t += f.ystep) {
    svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{2:.1f}" y2="{1:.1f}" {6}/>)"
                       R"(<text x="{3:.1f}" y="{4:.1f}" text-anchor="end">{5}</text>)" "\n",
                       f.left, f.py(t), f.right, f.left - 5, f.py(t) + 4, tick_label(t, f.ystep), grid);
  }
  // A long title shrinks to its cell (bold 12 px is about 7 px a character) instead of running
  // into the next chart.
  const double room = f.w - 30, needed = 7.0 * static_cast<double>(chart.title.size());
  const double title_px = needed > room ? std::max(8.0, 12.0 * room / needed) : 12.0;
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-weight="bold" font-size="{:.1f}">{}</text>)" "\n",
                     f.ox + f.w / 2, f.oy + 14, title_px, escape(chart.title));
  svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">{}</text>)" "\n", (f.left + f.right) / 2, f.bottom + 36,
                     escape(chart.x_label));
  svg += fmt::format(R"~(<text transform="translate({:.1f},{:.1f}) rotate(-90)" text-anchor="middle">{}</text>)~" "\n",
                     f.ox + 16, (f.top + f.bottom) / 2, escape(chart.y_label));
}

std::string colour_of(const LineChart& chart, std::size_t i) {
  const Series& s = chart.series[i];
  return s.colour.empty() ? colours[i % std::size(colours)] : s.colour;
}

// One series: stems, markers, or a line (dashed, or filled down to zero).
void draw_series(std::string& svg, const Series& s, const std::string& colour, const Frame& f) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  if (s.stems) {
    for (std::size_t j = 0; j < n; ++j)
      if (std::isfinite(s.x[j]) && std::isfinite(s.y[j]))
        svg += fmt::format(R"(<line x1="{0:.2f}" y1="{1:.2f}" x2="{0:.2f}" y2="{2:.2f}" stroke="{3}" stroke-width="1.5"/>)"
                           R"(<circle cx="{0:.2f}" cy="{2:.2f}" r="2.5" fill="{3}"/>)" "\n",
                           f.px(s.x[j]), f.py(std::clamp(0.0, f.yr.lo, f.yr.hi)), f.py(s.y[j]), colour);
    return;
  }
  if (s.markers) {
    for (std::size_t j = 0; j < n; ++j)
      if (std::isfinite(s.x[j]) && std::isfinite(s.y[j]))
        svg += fmt::format(R"(<circle cx="{:.2f}" cy="{:.2f}" r="2.5" fill="{}" fill-opacity="0.7"/>)" "\n", f.px(s.x[j]),
                           f.py(s.y[j]), colour);
    return;
  }
  std::string path;
  bool pen_down = false;
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(s.x[j]) || !std::isfinite(s.y[j])) {
      pen_down = false;
      continue;
    }
    path += fmt::format("{}{:.2f},{:.2f} ", pen_down ? 'L' : 'M', f.px(s.x[j]), f.py(s.y[j]));
    pen_down = true;
  }
  if (s.filled && !path.empty()) {  // the outline's first point follows the baseline's
    const double base = f.py(std::clamp(0.0, f.yr.lo, f.yr.hi));
    svg += fmt::format(R"(<path d="M{:.2f},{:.2f} L{}L{:.2f},{:.2f} Z" fill="{}" fill-opacity="0.35" stroke="none"/>)" "\n",
                       f.px(s.x.front()), base, path.substr(1), f.px(s.x.back()), base, colour);
  }
  svg += fmt::format(R"(<path d="{}" fill="none" stroke="{}" stroke-width="1.5"{}/>)" "\n", path, colour,
                     s.dashed ? R"( stroke-dasharray="5,3")" : "");
  if (s.dots)
    for (std::size_t j = 0; j < n; ++j)
      if (std::isfinite(s.x[j]) && std::isfinite(s.y[j]))
        svg += fmt::format(R"(<circle cx="{:.2f}" cy="{:.2f}" r="3" fill="{}" stroke="white" stroke-width="0.8"/>)" "\n",
                           f.px(s.x[j]), f.py(s.y[j]), colour);
}

// Viridis at t in [0, 1] (five anchors, linear between): perceptually even, readable in grey.
std::string viridis(double t) {
  static const double anchors[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double u = t - i;
  auto c = [&](int k) { return static_cast<int>(std::lround(anchors[i][k] + u * (anchors[i + 1][k] - anchors[i][k]))); };
  return fmt::format("#{:02x}{:02x}{:02x}", c(0), c(1), c(2));
}

// The part of a triangle (corners with values) where lo <= z <= hi: clipped by two half-planes
// of a linear function, so the piece is convex.
using Corner = std::array<double, 3>;  // x, y, z
std::vector<Corner> clip_band(std::vector<Corner> poly, double lo, double hi) {
  for (int side = 0; side < 2; ++side) {
    const double level = side == 0 ? lo : hi;
    if (!std::isfinite(level)) continue;
    auto inside = [&](const Corner& c) { return side == 0 ? c[2] >= level : c[2] <= level; };
    std::vector<Corner> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Corner& a = poly[i];
      const Corner& b = poly[(i + 1) % poly.size()];
      if (inside(a)) out.push_back(a);
      if (inside(a) != inside(b)) {
        const double t = (level - a[2]) / (b[2] - a[2]);
        out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), level});
      }
    }
    poly = std::move(out);
    if (poly.empty()) break;
  }
  return poly;
}

// Filled bands between the levels (the first and last open-ended), then the colour bar.
void draw_field(std::string& svg, const ColourField& field, const Frame& f) {
  const std::size_t nx = field.xs.size(), ny = field.ys.size(), bands = field.levels.size() - 1;
  if (nx < 2 || ny < 2 || field.z.size() != nx * ny || field.levels.size() < 2) return;
  auto corner = [&](std::size_t i, std::size_t j) { return Corner{field.xs[i], field.ys[j], field.z[i * ny + j]}; };
  for (std::size_t i = 0; i + 1 < nx; ++i)
    for (std::size_t j = 0; j + 1 < ny; ++j) {
      const Corner c[4] = {corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)};
      for (const auto& tri : {std::vector<Corner>{c[0], c[1], c[2]}, std::vector<Corner>{c[0], c[2], c[3]}}) {
        if (!std::isfinite(tri[0][2]) || !std::isfinite(tri[1][2]) || !std::isfinite(tri[2][2])) continue;
        for (std::size_t k = 0; k < bands; ++k) {
          const double lo = k == 0 ? -INFINITY : field.levels[k], hi = k + 1 == bands ? INFINITY : field.levels[k + 1];
          const std::vector<Corner> piece = clip_band(tri, lo, hi);
          if (piece.size() < 3) continue;
          std::string pts;
          for (const Corner& p : piece) pts += fmt::format("{:.1f},{:.1f} ", f.px(p[0]), f.py(p[1]));
          const std::string colour = viridis((k + 0.5) / static_cast<double>(bands));
          svg += fmt::format(R"(<polygon points="{}" fill="{}" stroke="{}" stroke-width="0.6"/>)" "\n", pts, colour, colour);
        }
      }
    }
  const double bx = f.right + 16, bw = 14, seg = (f.bottom - f.top) / static_cast<double>(bands);
  const double step = nice_step(field.levels.back() - field.levels.front(), static_cast<int>(bands));
  for (std::size_t k = 0; k < bands; ++k)
    svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"/>)" "\n", bx,
                       f.bottom - seg * static_cast<double>(k + 1), bw, seg + 0.3, viridis((k + 0.5) / static_cast<double>(bands)));
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="none" stroke="#666"/>)" "\n", bx, f.top, bw,
                     f.bottom - f.top);
  for (std::size_t k = 1; k < bands; ++k)  // the inner edges; the outer bands are open-ended
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="10">{}</text>)" "\n", bx + bw + 3,
                       f.bottom - seg * static_cast<double>(k) + 3.5, tick_label(field.levels[k], step));
  svg += fmt::format(R"~(<text transform="translate({:.1f},{:.1f}) rotate(-90)" text-anchor="middle" font-size="11">{}</text>)~" "\n",
                     bx + bw + 44, (f.top + f.bottom) / 2, escape(field.label));
}

// Events: thin vertical lines with their labels inside the top, staggered when close.
void draw_events(std::string& svg, const LineChart& chart, const Frame& f) {
  double last_x = -1e9;
  int row = 0;
  for (const Event& e : chart.events) {
    if (!std::isfinite(e.x) || e.x < f.xr.lo || e.x > f.xr.hi) continue;
    const double x = f.px(e.x);
    row = x - last_x < 60 ? (row + 1) % 3 : 0;
    last_x = x;
    const bool right = x > f.right - 60;
    svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="{3}" stroke-width="1" stroke-dasharray="3,2"/>)"
                       R"(<text x="{4:.1f}" y="{5:.1f}" font-size="10" text-anchor="{6}" fill="{3}" stroke="white" stroke-width="3" )"
                       R"(paint-order="stroke">{7}</text>)" "\n",
                       x, f.top, f.bottom, e.colour, right ? x - 3 : x + 3, f.top + 12 + 12 * row, right ? "end" : "start",
                       escape(e.label));
  }
}

void draw_legend(std::string& svg, const LineChart& chart, const Legend& g) {
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="white" fill-opacity="0.85" stroke="#ccc"/>)" "\n",
                     g.x, g.y, g.w, g.h);
  std::size_t row = 0;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    if (s.label.empty()) continue;
    const std::string colour = colour_of(chart, i);
    const double ly = g.y + 14 + 15 * static_cast<double>(row++);
    if (s.markers || s.stems)
      svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="3" fill="{}"/>)", g.x + 16, ly - 4, colour);
    else
      svg += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="2"{}/>)", g.x + 6,
                         ly - 4, g.x + 26, ly - 4, colour, s.dashed ? R"( stroke-dasharray="5,3")" : "");
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}">{}</text>)" "\n", g.x + 31, ly, escape(s.label));
  }
}

void render_chart(std::string& svg, const LineChart& chart, double ox, double oy, double w, double h) {
  Frame f = frame_of(chart, ox, oy, w, h);
  const Legend legend = place_legend(chart, f);  // where it goes decides the plot's width
  svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="white" stroke="#999"/>)"
                     "\n", f.left, f.top, f.right - f.left, f.bottom - f.top);
  if (chart.field) draw_field(svg, *chart.field, f);
  draw_bands(svg, chart, f);
  draw_axes(svg, chart, f);
  draw_events(svg, chart, f);
  for (std::size_t i = 0; i < chart.series.size(); ++i) draw_series(svg, chart.series[i], colour_of(chart, i), f);
  // Notes on a white box, over the line they label (a halo alone lets the line strike them).
  for (const Note& n : chart.notes)
    if (std::isfinite(n.x) && std::isfinite(n.y)) {
      const double w = 6.4 * static_cast<double>(n.text.size()) + 6;
      const double x = std::clamp(f.px(n.x), f.left + w / 2 + 1, std::max(f.left + w / 2 + 1, f.right - w / 2 - 1));
      const double y = std::clamp(f.py(n.y), f.top + 8, std::max(f.top + 8, f.bottom - 8));  // inside the frame
      svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="14" rx="3" fill="white" fill-opacity="0.9"/>)"
                         R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-size="11" fill="{}">{}</text>)" "\n",
                         x - w / 2, y - 7, w, x, y + 4, n.colour, escape(n.text));
    }
  if (legend.shown) draw_legend(svg, chart, legend);
}

double heading_height(const std::string& heading) { return heading.empty() ? 0 : 30; }

// The picture's frame, white, with the figure's heading across its top.
std::string open_svg(double width, double height, const std::string& heading = "") {
  std::string svg = fmt::format(R"(<?xml version="1.0" encoding="UTF-8"?>)" "\n"
                                R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0:.0f}" height="{1:.0f}" viewBox="0 0 {0:.0f} {1:.0f}" font-family="sans-serif" font-size="12">)"
                                "\n" R"(<rect width="100%" height="100%" fill="white"/>)" "\n",
                                width, height);
  if (!heading.empty())
    svg += fmt::format(R"(<text x="{:.1f}" y="20" text-anchor="middle" font-size="15" font-weight="bold">{}</text>)" "\n",
                       width / 2, escape(heading));
  return svg;
}

}  // namespace

const char* palette(std::size_t i) { return colours[i % std::size(colours)]; }

std::string render_svg(const std::vector<LineChart>& charts, int columns, int cell_width, int cell_height,
                       const std::string& heading) {
  columns = std::max(1, columns);
  const int rows = (static_cast<int>(charts.size()) + columns - 1) / columns;
  const double top = heading_height(heading);
  std::string svg = open_svg(columns * cell_width, std::max(rows, 1) * cell_height + top, heading);
  for (std::size_t i = 0; i < charts.size(); ++i)
    render_chart(svg, charts[i], (static_cast<int>(i) % columns) * cell_width,
                 top + (static_cast<int>(i) / columns) * cell_height, cell_width, cell_height);
  return svg + "</svg>\n";
}

std::string render_svg(const std::vector<BarChart>& charts, int columns, int cell_width, int cell_height,
                       const std::string& heading) {
  columns = std::max(1, columns);
  const int rows = (static_cast<int>(charts.size()) + columns - 1) / columns;
  const double top_band = heading_height(heading);
  std::string svg = open_svg(columns * cell_width, std::max(rows, 1) * cell_height + top_band, heading);
  for (std::size_t i = 0; i < charts.size(); ++i) {
    const BarChart& chart = charts[i];
    const double ox = (static_cast<int>(i) % columns) * cell_width;
    const double oy = top_band + (static_cast<int>(i) / columns) * cell_height;
    const double left = ox + 170, right = ox + cell_width - 30, top = oy + 30, bottom = oy + cell_height - 45;
    double extent = 0;
    for (double v : chart.values)
      if (std::isfinite(v)) extent = std::max(extent, std::abs(v));
    if (extent == 0) extent = 1;
    const double step = nice_step(2 * extent, 6);
    extent = std::ceil(extent / step) * step;
    auto px = [&](double x) { return left + (x + extent) / (2 * extent) * (right - left); };
    svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="white" stroke="#999"/>)" "\n",
                       left, top, right - left, bottom - top);
    for (double t = -extent; t <= extent + 1e-9 * step; t += step)
      svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#e5e5e5"/>)"
                         R"(<text x="{0:.1f}" y="{3:.1f}" text-anchor="middle">{4}</text>)" "\n",
                         px(t), top, bottom, bottom + 16, tick_label(t, step));
    svg += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#333"/>)" "\n", px(0), top, bottom);
    const double n = static_cast<double>(std::max<std::size_t>(1, chart.labels.size()));
    const double pitch = (bottom - top) / n;
    for (std::size_t k = 0; k < chart.labels.size(); ++k) {
      const double y = top + pitch * static_cast<double>(k);
      const double v = k < chart.values.size() ? chart.values[k] : std::nan("");
      svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="end">{}</text>)" "\n", left - 6, y + pitch / 2 + 4,
                         escape(chart.labels[k]));
      if (!std::isfinite(v)) {
        svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" fill="#999">n/a</text>)" "\n", px(0) + 4, y + pitch / 2 + 4);
        continue;
      }
      const double x0 = std::min(px(0), px(v)), x1 = std::max(px(0), px(v));
      svg += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"/>)" "\n", x0,
                         y + 0.15 * pitch, std::max(x1 - x0, 0.5), 0.7 * pitch, v >= 0 ? colours[0] : colours[1]);
    }
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-weight="bold">{}</text>)" "\n",
                       ox + cell_width / 2.0, oy + 18, escape(chart.title));
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle">{}</text>)" "\n", (left + right) / 2,
                       bottom + 34, escape(chart.x_label));
  }
  return svg + "</svg>\n";
}

std::string render_svg(const std::vector<Drawing>& drawings, int columns, int cell_size, const std::string& heading) {
  columns = std::max(1, columns);
  const int rows = (static_cast<int>(drawings.size()) + columns - 1) / columns;
  const double top_band = heading_height(heading);
  std::string svg = open_svg(columns * cell_size, std::max(rows, 1) * cell_size + top_band, heading);
  for (std::size_t i = 0; i < drawings.size(); ++i) {
    const Drawing& d = drawings[i];
    const double ox = (static_cast<int>(i) % columns) * cell_size;
    const double oy = top_band + (static_cast<int>(i) / columns) * cell_size;
    Range xr, yr;
    for (const Shape& s : d.shapes)
      for (auto [x, y] : s.points) xr.add(x), yr.add(y);
    xr.settle(), yr.settle();
    const double span = std::max(xr.hi - xr.lo, yr.hi - yr.lo);
    const double scale = (cell_size - 40) / span;
    const double cx = (xr.lo + xr.hi) / 2, cy = (yr.lo + yr.hi) / 2;
    auto px = [&](double x) { return ox + cell_size / 2.0 + (x - cx) * scale; };
    auto py = [&](double y) { return oy + cell_size / 2.0 + 10 - (y - cy) * scale; };  // y up
    svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-weight="bold">{}</text>)" "\n",
                       ox + cell_size / 2.0, oy + 16, escape(d.title));
    for (const Shape& s : d.shapes) {
      std::string pts;
      double sx = 0, sy = 0;
      for (auto [x, y] : s.points) {
        pts += fmt::format("{:.2f},{:.2f} ", px(x), py(y));
        sx += x, sy += y;
      }
      if (!s.holes.empty() && s.closed) {  // a ring: one path, the holes cut out by the even-odd rule
        std::string d_attr = "M" + pts + "Z";
        for (const auto& hole : s.holes) {
          std::string h;
          for (auto [x, y] : hole) h += fmt::format("{:.2f},{:.2f} ", px(x), py(y));
          if (!h.empty()) d_attr += " M" + h + "Z";
        }
        svg += fmt::format(R"(<path d="{}" fill-rule="evenodd" fill="{}" fill-opacity="{}" stroke="{}" stroke-width="{}"/>)" "\n",
                           d_attr, s.fill, s.fill_opacity, s.stroke, s.stroke_width_px);
      } else {
        svg += fmt::format(R"(<{} points="{}" fill="{}" fill-opacity="{}" stroke="{}" stroke-width="{}"/>)" "\n",
                           s.closed ? "polygon" : "polyline", pts, s.closed ? s.fill : "none",
                           s.fill_opacity, s.stroke, s.stroke_width_px);
      }
      if (!s.label.empty() && !s.points.empty()) {
        const double n = static_cast<double>(s.points.size());
        svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="middle" font-size="10">{}</text>)" "\n",
                           px(sx / n), py(sy / n) + 3, escape(s.label));
      }
    }
    for (const Marker& m : d.markers) {
      const double x = px(m.x), y = py(m.y);
      if (m.cross)
        svg += fmt::format(R"(<path d="M{:.1f},{:.1f}h10M{:.1f},{:.1f}v10" stroke="{}" stroke-width="1.2"/>)" "\n", x - 5, y,
                           x, y - 5, m.colour);
      else
        svg += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="3" fill="{}" stroke="white" stroke-width="0.8"/>)" "\n", x, y,
                           m.colour);
      if (!m.label.empty())
        svg += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="10" fill="{}" stroke="white" stroke-width="3" )"
                           R"(paint-order="stroke">{}</text>)" "\n",
                           x + 6, y - 5, m.colour, escape(m.label));
    }
    // Scale bar: a round length of about a fifth of the drawing, bottom left.
    const double bar = nice_step(span, 5);
    const double bx = ox + 14, by = oy + cell_size - 12;
    svg += fmt::format(R"(<path d="M{0:.1f},{1:.1f}v-5M{0:.1f},{1:.1f}H{2:.1f}v-5" stroke="#000" stroke-width="1.5" fill="none"/>)"
                       R"(<text x="{3:.1f}" y="{4:.1f}" text-anchor="middle" font-size="11">{5} {6}</text>)" "\n",
                       bx, by, bx + bar * scale, bx + bar * scale / 2, by - 4, tick_label(bar, bar), escape(d.unit));
  }
  return svg + "</svg>\n";
}

IsoLine iso_line(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& z, double level) {
  IsoLine out;
  const std::size_t nx = xs.size(), ny = ys.size();
  if (nx < 2 || ny < 2 || z.size() != nx * ny) return out;
  auto v = [&](std::size_t i, std::size_t j) { return z[i * ny + j]; };
  std::vector<std::pair<std::pair<double, double>, std::pair<double, double>>> segments;
  for (std::size_t i = 0; i + 1 < nx; ++i)
    for (std::size_t j = 0; j + 1 < ny; ++j) {
      // Corners counter-clockwise; a crossing on each edge whose ends straddle the level.
      const double cx[4] = {xs[i], xs[i + 1], xs[i + 1], xs[i]}, cy[4] = {ys[j], ys[j], ys[j + 1], ys[j + 1]};
      const double cz[4] = {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)};
      bool finite = true;
      for (double c : cz) finite = finite && std::isfinite(c);
      if (!finite) continue;
      std::vector<std::pair<double, double>> hits;
      for (int e = 0; e < 4; ++e) {
        const int f = (e + 1) % 4;
        if ((cz[e] < level) == (cz[f] < level)) continue;
        const double t = (level - cz[e]) / (cz[f] - cz[e]);
        hits.emplace_back(cx[e] + t * (cx[f] - cx[e]), cy[e] + t * (cy[f] - cy[e]));
      }
      if (hits.size() == 2) segments.push_back({hits[0], hits[1]});
      if (hits.size() == 4) {  // a saddle: pair by the cell's mean
        const double mean = 0.25 * (cz[0] + cz[1] + cz[2] + cz[3]);
        if ((mean < level) == (cz[0] < level)) segments.push_back({hits[0], hits[3]}), segments.push_back({hits[1], hits[2]});
        else segments.push_back({hits[0], hits[1]}), segments.push_back({hits[2], hits[3]});
      }
    }
  if (segments.empty()) return out;
  out.found = true;
  const double nan = std::nan("");
  for (const auto& [a, b] : segments) {
    out.series.x.insert(out.series.x.end(), {a.first, b.first, nan});
    out.series.y.insert(out.series.y.end(), {a.second, b.second, nan});
  }
  const auto& mid = segments[segments.size() / 2];
  out.label_x = 0.5 * (mid.first.first + mid.second.first), out.label_y = 0.5 * (mid.first.second + mid.second.second);
  return out;
}

}  // namespace gerosim::plot

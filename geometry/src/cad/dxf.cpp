// DXF input through dxflib (entities chained into loops) and a minimal R12 DXF writer.
#include <dl_creationadapter.h>
#include <dl_dxf.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <numbers>
#include <string>

#include "cad/spline.hpp"

#include "cad/readers.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/core/text_file.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {
constexpr double pi = std::numbers::pi;
/// Points that the tessellation of one DXF file may make (arcs, circles, bulges, splines).
constexpr std::size_t max_dxf_points = caps::dxf_points;
constexpr double max_bulge = caps::dxf_bulge;

class Collector : public DL_CreationAdapter {
public:
  Collector(double resolution, std::string where) : resolution_(resolution), where_(std::move(where)) {}

  std::vector<std::pair<Vec2, Vec2>> segments;
  std::vector<Profile> circles;
  int unsupported = 0;
  int splines = 0;

  void addLine(const DL_LineData& d) override {
    flush();
    finite({d.x1, d.y1}, "LINE start"), finite({d.x2, d.y2}, "LINE end");
    segments.push_back({{d.x1, d.y1}, {d.x2, d.y2}});
  }
  void addArc(const DL_ArcData& d) override {
    flush();
    finite({d.cx, d.cy}, "ARC centre");
    if (!(std::isfinite(d.radius) && d.radius > 0 && std::isfinite(d.angle1) && std::isfinite(d.angle2)))
      throw InputError(fmt::format("{}: an ARC has radius {} and angles {}..{} deg: expected finite values, radius > 0",
                                   where_, d.radius, d.angle1, d.angle2));
    // Angles reduced exactly (fmod) before use: adding 2 pi to 1e20 deg no longer changes it.
    const double start_deg = std::fmod(d.angle1, 360.0);
    double sweep_deg = std::fmod(d.angle2, 360.0) - start_deg;
    if (sweep_deg <= 0) sweep_deg += 360;
    const double a0 = start_deg * pi / 180;
    arc({d.cx, d.cy}, d.radius, a0, a0 + sweep_deg * pi / 180);
  }
  void addCircle(const DL_CircleData& d) override {
    flush();
    finite({d.cx, d.cy}, "CIRCLE centre");
    if (!(std::isfinite(d.radius) && d.radius > 0))
      throw InputError(fmt::format("{}: a CIRCLE has radius {}: expected a finite number > 0", where_, d.radius));
    Profile circle;
    const std::size_t n = points_for(2 * pi * d.radius, 16, fmt::format("CIRCLE of radius {}", d.radius));
    for (std::size_t i = 0; i < n; ++i)
      circle.points.push_back({d.cx + d.radius * std::cos(2 * pi * i / n), d.cy + d.radius * std::sin(2 * pi * i / n)});
    circles.push_back(std::move(circle));
  }
  void addPolyline(const DL_PolylineData& d) override {
    flush();
    in_polyline_ = true;
    closed_ = (d.flags & 1) != 0;
  }
  void addVertex(const DL_VertexData& d) override {
    if (!in_polyline_) return;
    finite({d.x, d.y}, "polyline vertex");
    // |bulge| = tan(angle / 4) reaches 1e8 only 4e-8 rad short of a full circle; beyond it the
    // arc's centre overflows.
    if (!(std::abs(d.bulge) <= max_bulge))
      throw InputError(fmt::format("{}: a polyline vertex has bulge {}: expected a finite number of magnitude at most {:g} "
                                   "(the tangent of a quarter of the arc's angle)",
                                   where_, d.bulge, max_bulge));
    vertices_.push_back({{d.x, d.y}, d.bulge});
  }
  void endSequence() override { flush(); }
  void endEntity() override { flush(); }
  void addSpline(const DL_SplineData& d) override {
    flush();
    in_spline_ = true;
    spline_ = {};
    spline_.degree = static_cast<int>(d.degree);
  }
  void addControlPoint(const DL_ControlPointData& d) override {
    if (!in_spline_) return;
    spline_.control_points.push_back({d.x, d.y});
    spline_.weights.push_back(d.w);
  }
  void addKnot(const DL_KnotData& d) override {
    if (in_spline_) spline_.knots.push_back(d.k);
  }
  void addFitPoint(const DL_FitPointData& d) override {
    if (in_spline_) spline_.fit_points.push_back({d.x, d.y});
  }
  void addEllipse(const DL_EllipseData&) override { ++unsupported; }
  void finish() { flush(); }

private:
  struct Vertex {
    Vec2 p;
    double bulge;
  };
  double resolution_;
  std::string where_;
  bool in_polyline_ = false, closed_ = false, in_spline_ = false;
  std::vector<Vertex> vertices_;
  SplineInput spline_;
  // Every tessellation draws from one budget, so that a tiny file cannot ask for gigabytes
  // (a 64-byte CIRCLE of radius 1e5 mm would be 31 M points at 0.02 mm).
  std::size_t budget_ = max_dxf_points;

  void finite(Vec2 p, const char* what) const {
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw InputError(fmt::format("{}: a {} is ({}, {}): coordinates must be finite numbers", where_, what, p.x, p.y));
  }
  // Points for a curve of this length at the resolution, checked against the budget before any
  // conversion to an integer.
  std::size_t points_for(double length, std::size_t minimum, const std::string& what) {
    const double wanted = std::max(static_cast<double>(minimum), std::ceil(length / resolution_));
    if (!(wanted <= static_cast<double>(budget_)))
      throw InputError(fmt::format("{}: the {} needs {:.3g} points at a {:.3g} resolution, more than the {} left of "
                                   "the budget of {} points per file (docs/case-file.md): check the file's units "
                                   "and sizes",
                                   where_, what, wanted, resolution_, budget_, max_dxf_points));
    budget_ -= static_cast<std::size_t>(wanted);
    return static_cast<std::size_t>(wanted);
  }

  void arc(Vec2 c, double r, double a0, double a1) {
    const std::size_t n = points_for(std::abs(a1 - a0) * r, 2, fmt::format("ARC of radius {}", r));
    Vec2 prev = c + r * Vec2{std::cos(a0), std::sin(a0)};
    for (std::size_t i = 1; i <= n; ++i) {
      const double a = a0 + (a1 - a0) * i / n;
      const Vec2 next = c + r * Vec2{std::cos(a), std::sin(a)};
      segments.push_back({prev, next});
      prev = next;
    }
  }
  // Polyline segment with bulge = tan(included angle / 4), positive counter-clockwise.
  void bulged(Vec2 p, Vec2 q, double bulge) {
    const double chord = norm(q - p);
    if (std::abs(bulge) < 1e-12 || chord == 0) {
      segments.push_back({p, q});
      return;
    }
    const double theta = 4 * std::atan(bulge);
    const Vec2 dir = (q - p) * (1.0 / chord);
    const double h = 0.5 * chord * (1 - bulge * bulge) / (2 * bulge);
    const Vec2 c = 0.5 * (p + q) + h * perp(dir);
    const double r = norm(p - c);
    const double a0 = std::atan2(p.y - c.y, p.x - c.x);
    const std::size_t n = points_for(std::abs(theta) * r, 2, fmt::format("polyline arc of bulge {}", bulge));
    Vec2 prev = p;
    for (std::size_t i = 1; i <= n; ++i) {
      const Vec2 next = i == n ? q : c + r * Vec2{std::cos(a0 + theta * i / n), std::sin(a0 + theta * i / n)};
      segments.push_back({prev, next});
      prev = next;
    }
  }
  void flush() {
    if (in_spline_) {
      in_spline_ = false;
      ++splines;
      const std::vector<Vec2> pts = tessellate_spline(spline_, resolution_, budget_, where_);
      for (std::size_t i = 0; i + 1 < pts.size(); ++i) segments.push_back({pts[i], pts[i + 1]});
    }
    if (!in_polyline_) return;
    const std::size_t n = vertices_.size();
    for (std::size_t i = 0; i + 1 < n; ++i) bulged(vertices_[i].p, vertices_[i + 1].p, vertices_[i].bulge);
    if (closed_ && n >= 2) bulged(vertices_[n - 1].p, vertices_[0].p, vertices_[n - 1].bulge);
    vertices_.clear();
    in_polyline_ = false;
  }
};
}  // namespace

std::vector<Profile> chain_segments(const std::vector<std::pair<Vec2, Vec2>>& segments,
                                    double tolerance, const std::string& source) {
  using Key = std::pair<long long, long long>;
  // Every reader's segments end here: a point llround cannot take (NaN, or beyond 2^62 grid
  // cells) is refused before it is keyed.
  for (const auto& [a, b] : segments)
    for (Vec2 p : {a, b})
      if (!(std::abs(p.x) / tolerance < 4e18 && std::abs(p.y) / tolerance < 4e18))
        throw InputError(fmt::format("{}: a point of the outline is ({}, {}): expected finite coordinates of a size a "
                                     "rotor can have",
                                     source, p.x, p.y));
  auto key = [&](Vec2 p) { return Key{std::llround(p.x / tolerance), std::llround(p.y / tolerance)}; };
  std::multimap<Key, std::pair<std::size_t, int>> ends;  // end point -> (segment, which end)
  std::vector<bool> used(segments.size(), false);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (norm(segments[i].first - segments[i].second) <= tolerance) {
      used[i] = true;  // zero-length
      continue;
    }
    ends.insert({key(segments[i].first), {i, 0}});
    ends.insert({key(segments[i].second), {i, 1}});
  }
  auto find_next = [&](Vec2 p) -> std::pair<std::size_t, int> {
    const Key k = key(p);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        auto [lo, hi] = ends.equal_range({k.first + dx, k.second + dy});
        for (auto it = lo; it != hi; ++it) {
          const auto [s, which] = it->second;
          if (used[s]) continue;
          const Vec2 q = which == 0 ? segments[s].first : segments[s].second;
          if (norm(q - p) <= tolerance) return it->second;
        }
      }
    return {segments.size(), 0};
  };
  std::vector<Profile> loops;
  int open = 0;
  for (std::size_t start = 0; start < segments.size(); ++start) {
    if (used[start]) continue;
    used[start] = true;
    Profile loop;
    loop.source = source;
    loop.points.push_back(segments[start].first);
    Vec2 tip = segments[start].second;
    bool closed = false;
    while (true) {
      if (norm(tip - loop.points.front()) <= tolerance) {
        closed = true;
        break;
      }
      loop.points.push_back(tip);
      const auto [s, which] = find_next(tip);
      if (s == segments.size()) break;
      used[s] = true;
      tip = which == 0 ? segments[s].second : segments[s].first;
    }
    if (closed && loop.points.size() >= 3) loops.push_back(std::move(loop));
    else ++open;
  }
  if (loops.empty() && open > 0)
    throw InputError(fmt::format("{}: {} chains of entities do not close into loops (gaps larger "
                                 "than {} between end points)", source, open, tolerance));
  return loops;
}

// dxflib 3.26 multiplies the counts of LWPOLYLINE (90), SPLINE (72, 73, 74) and LEADER (76) in
// int and writes that many entries into the array it allocates: a count near 2^30 overflows the
// heap. Every count is checked against what the file can hold before dxflib sees it (each entry
// takes at least two group lines, four bytes). The check must pair lines exactly as dxflib does,
// or a crafted file slips a count past it: dxflib reads lines with fgets into 1024 bytes (a longer
// line becomes two), stops at a NUL byte and reads a group code with strtol ("90$", "+90" and
// "090" are all group 90). So lines that long and NUL bytes are refused outright, and group codes
// must be integers and nothing else.
void guard_dxf_counts(const std::filesystem::path& path, const std::string& text) {
  std::istringstream in(text);
  const auto size = static_cast<long long>(text.size());
  constexpr std::size_t longest_line = 1000;  // below dxflib's 1023-character line buffer
  std::string code, value, entity;
  long long line = 0;
  auto read_line = [&](std::string& t) {
    if (!std::getline(in, t)) return false;
    ++line;
    if (t.size() > longest_line)
      throw InputError(path.string(), static_cast<int>(line), 0,
                       fmt::format("a line of {} characters: expected at most {} (DXF group lines are short)",
                                   t.size(), longest_line));
    if (t.find('\0') != std::string::npos)
      throw InputError(path.string(), static_cast<int>(line), 0,
                       "a NUL byte: expected a text DXF file (binary DXF is not read)");
    while (!t.empty() && (t.back() == '\r' || t.back() == ' ' || t.back() == '\t')) t.pop_back();
    const auto first = t.find_first_not_of(" \t");
    t.erase(0, first == std::string::npos ? t.size() : first);
    return true;
  };
  while (read_line(code) && read_line(value)) {
    int group = -1;
    try {
      std::size_t used = 0;
      group = std::stoi(code, &used);
      if (used != code.size()) group = -1;
    } catch (const std::exception&) {
      group = -1;
    }
    if (group < 0)
      throw InputError(path.string(), static_cast<int>(line - 1), 0,
                       fmt::format("'{}' is not a DXF group code (expected a non-negative integer)",
                                   code.substr(0, 40)));
    if (group == 0) {
      entity = value;
      for (char& c : entity) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      continue;
    }
    // Real-valued groups (coordinates, radii, angles, bulges, weights): dxflib turns what does
    // not parse ("nan", "1e999") into 0 or inf without a word, so check them here.
    if (group >= 10 && group <= 59) {
      char* end = nullptr;
      const double x = std::strtod(value.c_str(), &end);
      if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(x))
        throw InputError(path.string(), static_cast<int>(line), 0,
                         fmt::format("{} group {} holds '{}': expected a finite number", entity.empty() ? "DXF" : entity,
                                     group, value.substr(0, 40)));
    }
    const bool count = (entity == "LWPOLYLINE" && group == 90) ||
                       (entity == "SPLINE" && (group == 72 || group == 73 || group == 74)) ||
                       (entity == "LEADER" && group == 76);
    if (!count) continue;
    long long n = -1;
    try {
      std::size_t used = 0;
      n = std::stoll(value, &used);
      if (used != value.size()) n = -1;
    } catch (const std::exception&) {
      n = -1;
    }
    // dxflib sizes its arrays as 4 n in int: cap n far below 2^29 whatever the file size.
    const long long most = std::min<long long>(size / 4, 50'000'000);
    if (n < 0 || n > most)
      throw InputError(path.string(), static_cast<int>(line), 0,
                       fmt::format("{} group {} declares {} entries: expected a count from 0 to {}, what a file of "
                                   "{} bytes can hold",
                                   entity, group, value.substr(0, 40), most, size));
  }
}

std::vector<Profile> read_dxf_loops(const std::filesystem::path& path, double arc_resolution) {
  // As editors save it: a UTF-8 byte-order mark dropped, classic-Mac line ends read, UTF-16
  // refused by name. dxflib then reads the very text the guard checked.
  const std::string text = read_text_file(path);
  guard_dxf_counts(path, text);
  Collector collector(arc_resolution, path.string());
  DL_Dxf dxf;
  std::istringstream stream(text);
  if (!dxf.in(stream, &collector))
    throw IoError(fmt::format("{}: cannot open or read as DXF", path.string()));
  collector.finish();
  if (collector.segments.empty() && collector.circles.empty())
    throw InputError(fmt::format("{}: no LINE, ARC, CIRCLE, (LW)POLYLINE or SPLINE entities found{}",
                                 path.string(),
                                 collector.unsupported ? fmt::format(" ({} ELLIPSE entities are not "
                                                                     "supported: export them as polylines or splines)",
                                                                     collector.unsupported)
                                                       : ""));
  double extent = 0;
  for (const auto& [a, b] : collector.segments) extent = std::max({extent, std::abs(a.x), std::abs(a.y)});
  std::vector<Profile> loops =
      collector.segments.empty()
          ? std::vector<Profile>{}
          : chain_segments(collector.segments, std::max(1e-9, 1e-7 * extent), path.string());
  for (Profile& circle : collector.circles) {
    circle.source = path.string();
    loops.push_back(std::move(circle));
  }
  return loops;
}

void write_dxf(const std::filesystem::path& path, const std::vector<Profile>& loops) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "0\nSECTION\n2\nENTITIES\n";
    for (const Profile& loop : loops) {
      out << "0\nPOLYLINE\n8\n0\n66\n1\n10\n0.0\n20\n0.0\n30\n0.0\n70\n1\n";
      for (Vec2 p : loop.points) out << fmt::format("0\nVERTEX\n8\n0\n10\n{:.9f}\n20\n{:.9f}\n30\n0.0\n", p.x, p.y);
      out << "0\nSEQEND\n8\n0\n";
    }
    out << "0\nENDSEC\n0\nEOF\n";
  });
}

}  // namespace gerosim::geometry

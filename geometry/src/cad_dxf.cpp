// DXF input through dxflib (entities chained into loops) and a minimal R12 DXF writer.
#include <dl_creationadapter.h>
#include <dl_dxf.h>
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <numbers>

#include "cad_formats.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {
constexpr double pi = std::numbers::pi;

class Collector : public DL_CreationAdapter {
public:
  explicit Collector(double resolution) : resolution_(resolution) {}

  std::vector<std::pair<Vec2, Vec2>> segments;
  std::vector<Profile> circles;
  int unsupported = 0;

  void addLine(const DL_LineData& d) override {
    flush();
    segments.push_back({{d.x1, d.y1}, {d.x2, d.y2}});
  }
  void addArc(const DL_ArcData& d) override {
    flush();
    double a0 = d.angle1 * pi / 180, a1 = d.angle2 * pi / 180;
    while (a1 <= a0) a1 += 2 * pi;
    arc({d.cx, d.cy}, d.radius, a0, a1);
  }
  void addCircle(const DL_CircleData& d) override {
    flush();
    Profile circle;
    const int n = std::max(16, static_cast<int>(std::ceil(2 * pi * d.radius / resolution_)));
    for (int i = 0; i < n; ++i)
      circle.points.push_back({d.cx + d.radius * std::cos(2 * pi * i / n), d.cy + d.radius * std::sin(2 * pi * i / n)});
    circles.push_back(std::move(circle));
  }
  void addPolyline(const DL_PolylineData& d) override {
    flush();
    in_polyline_ = true;
    closed_ = (d.flags & 1) != 0;
  }
  void addVertex(const DL_VertexData& d) override {
    if (in_polyline_) vertices_.push_back({{d.x, d.y}, d.bulge});
  }
  void endSequence() override { flush(); }
  void endEntity() override { flush(); }
  void addSpline(const DL_SplineData&) override { ++unsupported; }
  void addEllipse(const DL_EllipseData&) override { ++unsupported; }
  void finish() { flush(); }

private:
  struct Vertex {
    Vec2 p;
    double bulge;
  };
  double resolution_;
  bool in_polyline_ = false, closed_ = false;
  std::vector<Vertex> vertices_;

  void arc(Vec2 c, double r, double a0, double a1) {
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(a1 - a0) * r / resolution_)));
    Vec2 prev = c + r * Vec2{std::cos(a0), std::sin(a0)};
    for (int i = 1; i <= n; ++i) {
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
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(theta) * r / resolution_)));
    Vec2 prev = p;
    for (int i = 1; i <= n; ++i) {
      const Vec2 next = i == n ? q : c + r * Vec2{std::cos(a0 + theta * i / n), std::sin(a0 + theta * i / n)};
      segments.push_back({prev, next});
      prev = next;
    }
  }
  void flush() {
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

std::vector<Profile> read_dxf_loops(const std::filesystem::path& path, double arc_resolution) {
  Collector collector(arc_resolution);
  DL_Dxf dxf;
  if (!dxf.in(path.string(), &collector))
    throw IoError(fmt::format("{}: cannot open or read as DXF", path.string()));
  collector.finish();
  if (collector.segments.empty() && collector.circles.empty())
    throw InputError(fmt::format("{}: no LINE, ARC, CIRCLE or (LW)POLYLINE entities found{}",
                                 path.string(),
                                 collector.unsupported ? fmt::format(" ({} SPLINE/ELLIPSE entities are not "
                                                                     "supported: export them as polylines)",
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

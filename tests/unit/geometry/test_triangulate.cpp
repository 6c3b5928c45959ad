// The triangulation behind the VTK output: triangles that tile a polygon with holes exactly,
// checked against the shoelace area and by point sampling (an independent inside test).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "../../../geometry/src/outline/exact.hpp"

using namespace gerosim::geometry;

namespace {
double shoelace(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return 0.5 * a;
}

double triangle_area(Vec2 a, Vec2 b, Vec2 c) { return 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y)); }

// Even-odd ray casting over the loops.
bool inside(Vec2 q, const std::vector<std::vector<Vec2>>& loops) {
  bool in = false;
  for (const auto& p : loops)
    for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
      if ((p[i].y > q.y) != (p[j].y > q.y) && q.x < p[j].x + (q.y - p[j].y) * (p[i].x - p[j].x) / (p[i].y - p[j].y)) in = !in;
  return in;
}

bool covered(Vec2 q, const exact::Triangulation& t) {
  for (const auto& tri : t.triangles) {
    const Vec2 a = t.points[tri[0]], b = t.points[tri[1]], c = t.points[tri[2]];
    if (triangle_area(a, b, q) >= 0 && triangle_area(b, c, q) >= 0 && triangle_area(c, a, q) >= 0) return true;
  }
  return false;
}

// A star with deep concave notches (like a chamber's flanks) and, optionally, a hole.
std::vector<Vec2> star(int lobes, double r_in, double r_out, Vec2 centre = {0, 0}) {
  std::vector<Vec2> p;
  for (int i = 0; i < 40 * lobes; ++i) {
    const double t = 2 * std::numbers::pi * i / (40 * lobes);
    const double r = r_in + (r_out - r_in) * 0.5 * (1 + std::cos(lobes * t));
    p.push_back(centre + Vec2{r * std::cos(t), r * std::sin(t)});
  }
  return p;
}
}  // namespace

TEST(Triangulate, TilesAConcaveOutlineWithAHole) {
  const std::vector<Vec2> outline = star(7, 10, 25);
  std::vector<Vec2> hole;
  for (int i = 0; i < 60; ++i) hole.push_back({4 * std::cos(-i * std::numbers::pi / 30), 4 * std::sin(-i * std::numbers::pi / 30)});
  const exact::Triangulation t = exact::triangulate(outline, {hole});
  double area = 0;
  for (const auto& tri : t.triangles) {
    const double a = triangle_area(t.points[tri[0]], t.points[tri[1]], t.points[tri[2]]);
    EXPECT_GT(a, 0) << "triangles come counter-clockwise";
    area += a;
  }
  EXPECT_NEAR(area, shoelace(outline) - std::abs(shoelace(hole)), 1e-9 * shoelace(outline));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-26, 26);
  for (int i = 0; i < 4000; ++i) {
    const Vec2 q{u(rng), u(rng)};
    EXPECT_EQ(covered(q, t), inside(q, {outline, hole})) << q.x << ", " << q.y;
  }
}

TEST(Triangulate, ClockwiseAndRepeatedPointsAndATouchingPinch) {
  // A chamber pinched at a seal: the two walls touch at one point (a figure of eight), drawn
  // clockwise with a repeated vertex.
  std::vector<Vec2> eight{{0, 0}, {-2, 1}, {-2, -1}, {0, 0}, {2, 1}, {2, 1}, {2, -1}};
  const exact::Triangulation t = exact::triangulate(eight);
  double area = 0;
  for (const auto& tri : t.triangles) area += triangle_area(t.points[tri[0]], t.points[tri[1]], t.points[tri[2]]);
  EXPECT_NEAR(area, 4.0, 1e-12);
}

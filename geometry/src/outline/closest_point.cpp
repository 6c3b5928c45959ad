#include "outline/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gerosim::geometry {

ClosestPoint::ClosestPoint(const std::vector<Vec2>& closed) {
  const std::size_t n = closed.size();
  if (n < 2 || n > std::numeric_limits<std::uint32_t>::max() / 4)
    throw std::invalid_argument("ClosestPoint needs a polyline of 2 to 1e9 vertices");
  start_.resize(n), direction_.resize(n), inverse_length2_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    start_[i] = closed[i], direction_[i] = closed[(i + 1) % n] - closed[i];
    const double length2 = norm2(direction_[i]);
    inverse_length2_[i] = length2 > 0 ? 1 / length2 : 0.0;
  }
  nodes_.reserve(2 * n / leaf_size + 2);
  build(0, static_cast<std::uint32_t>(n));
  const Node& root = nodes_[0];
  rounding_margin_ = 1e-9 * (1 + norm(root.hi - root.lo) + norm(root.hi) + norm(root.lo));
  clear_radius_.assign(n, std::numeric_limits<double>::infinity());
  if (n <= 2 * chain_reach + 1) return;
  for (std::size_t v = 0; v < n; ++v) {
    double best2 = std::numeric_limits<double>::infinity(), best_t = 0;
    std::size_t best = 0;
    search(start_[v], best2, best, best_t, [&](std::size_t i) {
      const std::size_t ahead = (i + n - v) % n;  // segments v - reach .. v + reach are the chain
      return ahead <= chain_reach || ahead >= n - chain_reach;
    });
    clear_radius_[v] = std::sqrt(best2);
  }
}

std::uint32_t ClosestPoint::build(std::uint32_t first, std::uint32_t count) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({start_[first], start_[first], first, count, 0, 0});
  if (count <= leaf_size) {
    Vec2 lo = start_[first], hi = lo;
    for (std::uint32_t i = first; i < first + count; ++i)
      for (Vec2 p : {start_[i], start_[i] + direction_[i]})
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    nodes_[index].lo = lo, nodes_[index].hi = hi;
    return index;
  }
  const std::uint32_t half = count / 2;
  const std::uint32_t left = build(first, half), right = build(first + half, count - half);
  Node& node = nodes_[index];
  node.left = left, node.right = right;
  node.lo = {std::min(nodes_[left].lo.x, nodes_[right].lo.x), std::min(nodes_[left].lo.y, nodes_[right].lo.y)};
  node.hi = {std::max(nodes_[left].hi.x, nodes_[right].hi.x), std::max(nodes_[left].hi.y, nodes_[right].hi.y)};
  return index;
}

template <class Skip>
void ClosestPoint::search(Vec2 q, double& best2, std::size_t& best, double& best_t, Skip&& skip) const {
  auto box_distance2 = [&](const Node& node) {
    const double dx = std::max({node.lo.x - q.x, 0.0, q.x - node.hi.x});
    const double dy = std::max({node.lo.y - q.y, 0.0, q.y - node.hi.y});
    return dx * dx + dy * dy;
  };
  // Depth-first, nearer child first; a box strictly farther than the best cannot hold a nearer
  // point or a tie. The stack holds at most one pending sibling per level.
  std::uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(node) > best2) continue;
    if (node.count <= leaf_size) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i)
        if (!skip(i)) consider(q, i, best2, best, best_t);
      continue;
    }
    const double dl = box_distance2(nodes_[node.left]), dr = box_distance2(nodes_[node.right]);
    const bool left_first = dl <= dr;
    // Pushed last is visited first.
    stack[top++] = left_first ? node.right : node.left;
    stack[top++] = left_first ? node.left : node.right;
  }
}

ClosestPoint::Hit ClosestPoint::closest(Vec2 q, const Hit* hint) const {
  double best2 = std::numeric_limits<double>::infinity(), best_t = 0;
  std::size_t best = 0;
  const std::size_t n = start_.size();
  if (hint && hint->segment < n) {
    const std::size_t h = hint->segment;
    const double reach = norm(q - start_[h]);
    if (reach < 0.5 * clear_radius_[h]) {
      // The chain around the hint's segment, then the certificate that nothing else is as near.
      const std::size_t count = std::min(n, 2 * chain_reach + 1);
      for (std::size_t c = 0, i = (h + n - chain_reach % n) % n; c < count; ++c, i = i + 1 == n ? 0 : i + 1)
        consider(q, i, best2, best, best_t);
      if (reach + std::sqrt(best2) + rounding_margin_ < clear_radius_[h])
        return {start_[best] + best_t * direction_[best], best, best_t, std::sqrt(best2)};
    } else {
      consider(q, h, best2, best, best_t);  // too far for a certificate: a first bound only
    }
  }
  search(q, best2, best, best_t, [](std::size_t) { return false; });
  return {start_[best] + best_t * direction_[best], best, best_t, std::sqrt(best2)};
}

}  // namespace gerosim::geometry

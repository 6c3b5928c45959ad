#include "cad/stl_slice.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>

namespace gerosim::geometry {

std::optional<std::vector<std::vector<Vec2>>> slice_closed_mesh(const std::vector<std::array<double, 3>>& corners,
                                                                double height) {
  const std::size_t n = corners.size();
  if (n % 3 != 0 || n >= std::numeric_limits<std::uint32_t>::max() / 2) return std::nullopt;
  for (const auto& c : corners)
    if (c[2] == height) return std::nullopt;  // a corner in the plane: the general slicer decides
  // Weld: one id per distinct point. STL repeats a vertex once per facet, bit for bit.
  std::vector<std::uint32_t> order(n), id(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return corners[a] < corners[b]; });
  std::vector<std::uint32_t> representative;  // a corner of each id
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || corners[order[i]] != corners[order[i - 1]]) representative.push_back(order[i]);
    id[order[i]] = static_cast<std::uint32_t>(representative.size() - 1);
  }
  // The cut edges, listed once per facet they bound, keyed by their ends' ids.
  struct Cut {
    std::uint64_t key;
    std::uint32_t facet;
  };
  std::vector<Cut> cuts;
  const std::size_t facets = n / 3;
  for (std::size_t f = 0; f < facets; ++f)
    for (std::size_t e = 0; e < 3; ++e) {
      const std::size_t u = 3 * f + e, v = 3 * f + (e + 1) % 3;
      if ((corners[u][2] > height) == (corners[v][2] > height)) continue;
      const std::uint64_t a = std::min(id[u], id[v]), b = std::max(id[u], id[v]);
      cuts.push_back({a << 32 | b, static_cast<std::uint32_t>(f)});
    }
  if (cuts.empty()) return std::vector<std::vector<Vec2>>{};
  std::sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.key != y.key ? x.key < y.key : x.facet < y.facet; });
  // A closed 2-manifold: every cut edge bounds exactly two facets. Edge k is cuts[2k], cuts[2k+1].
  if (cuts.size() % 2 != 0) return std::nullopt;
  const std::size_t edges = cuts.size() / 2;
  for (std::size_t k = 0; k < edges; ++k) {
    const bool pair = cuts[2 * k].key == cuts[2 * k + 1].key && cuts[2 * k].facet != cuts[2 * k + 1].facet;
    const bool alone = 2 * k + 2 == cuts.size() || cuts[2 * k + 2].key != cuts[2 * k].key;
    if (!pair || !alone) return std::nullopt;
  }
  // A facet with corners on both sides has exactly two cut edges.
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::array<std::uint32_t, 2>> facet_cuts(facets, {none, none});
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    auto& slots = facet_cuts[cuts[i].facet];
    (slots[0] == none ? slots[0] : slots[1]) = static_cast<std::uint32_t>(i / 2);
  }
  // Where each edge crosses the plane, from its ends in id order (the same point for both facets).
  std::vector<Vec2> at(edges);
  for (std::size_t k = 0; k < edges; ++k) {
    const auto& p = corners[representative[cuts[2 * k].key >> 32]];
    const auto& q = corners[representative[cuts[2 * k].key & 0xffffffffu]];
    const double t = (height - p[2]) / (q[2] - p[2]);
    at[k] = {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])};
  }
  // Walk each loop: across a facet to its other cut edge, then into that edge's other facet.
  std::vector<char> visited(edges, 0);
  std::vector<std::vector<Vec2>> loops;
  for (std::size_t start = 0; start < edges; ++start) {
    if (visited[start]) continue;
    std::vector<Vec2> loop;
    std::size_t k = start;
    std::uint32_t facet = cuts[2 * k].facet;
    do {
      if (visited[k]) return std::nullopt;  // (cannot happen on a 2-manifold)
      visited[k] = 1;
      loop.push_back(at[k]);
      const auto& slots = facet_cuts[facet];
      if (slots[1] == none) return std::nullopt;
      k = slots[0] == k ? slots[1] : slots[0];
      facet = cuts[2 * k].facet == facet ? cuts[2 * k + 1].facet : cuts[2 * k].facet;
    } while (k != start);
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace gerosim::geometry

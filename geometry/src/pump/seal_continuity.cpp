#include "pump/seal_continuity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace gerosim::geometry {

double seal_step(const Snapshot& a, const Snapshot& b, int k) {
  const Seal& sa = a.seals[static_cast<std::size_t>(k)];
  const Seal& sb = b.seals[static_cast<std::size_t>(k)];
  const double outer = norm(a.outer_pose.inverse(sa.outer_point) - b.outer_pose.inverse(sb.outer_point));
  const double inner = norm(a.inner_pose.inverse(sa.inner_point) - b.inner_pose.inverse(sb.inner_point));
  return std::max(outer, inner);
}

namespace {
double volume(const Snapshot& s, int chamber) {
  const int zo = static_cast<int>(s.chambers.size());
  return s.chambers[static_cast<std::size_t>((chamber + zo) % zo)].volume_mm3;
}

// The part of the volume change of `chamber` from step j to j + 1 that the steps either side do
// not explain: the volume a jumping seal hands from one chamber to its neighbour.
double unexplained_volume_step(const std::vector<Snapshot>& snaps, std::size_t first, std::size_t count, std::size_t j,
                               int chamber) {
  auto step = [&](std::size_t i) { return volume(snaps[first + i + 1], chamber) - volume(snaps[first + i], chamber); };
  const bool before = j > 0, after = j + 2 < count;
  const double expected = before && after ? 0.5 * (step(j - 1) + step(j + 1)) : before ? step(j - 1) : after ? step(j + 1) : 0;
  return step(j) - expected;
}
}  // namespace

std::vector<SealJump> seal_jump_candidates(const std::vector<Snapshot>& snaps, std::size_t first, std::size_t count,
                                           double outer_spacing_mm) {
  std::vector<SealJump> found;
  if (count < 3 || snaps[first].chambers.empty()) return found;
  const int zo = static_cast<int>(snaps[first].seals.size());
  // The swing of a chamber's volume: over one pitch the chambers together pass every phase.
  double v_min = INFINITY, v_max = -INFINITY;
  for (std::size_t j = 0; j < count; ++j)
    for (int k = 0; k < zo; ++k) v_min = std::min(v_min, volume(snaps[first + j], k)), v_max = std::max(v_max, volume(snaps[first + j], k));
  const double swing = v_max - v_min;
  for (int k = 0; k < zo; ++k) {
    std::vector<double> step(count - 1);
    for (std::size_t j = 0; j + 1 < count; ++j) step[j] = seal_step(snaps[first + j], snaps[first + j + 1], k);
    for (std::size_t j = 0; j < step.size(); ++j) {
      const double usual = std::max(j > 0 ? step[j - 1] : 0.0, j + 1 < step.size() ? step[j + 1] : 0.0);
      if (!(step[j] > 3 * usual + outer_spacing_mm)) continue;
      // Seal k closes chamber k - 1 ahead and chamber k behind: what one loses the other gains.
      const double handed = std::max(std::abs(unexplained_volume_step(snaps, first, count, j, k - 1)),
                                     std::abs(unexplained_volume_step(snaps, first, count, j, k)));
      if (!(handed > 1e-3 * swing)) continue;
      found.push_back(SealJump{k, snaps[first + j].shaft_angle_deg, snaps[first + j + 1].shaft_angle_deg,
                               snaps[first + j].seals[static_cast<std::size_t>(k)],
                               snaps[first + j + 1].seals[static_cast<std::size_t>(k)], step[j], usual, handed, swing});
    }
  }
  std::sort(found.begin(), found.end(), [](const SealJump& a, const SealJump& b) { return a.volume_mm3 > b.volume_mm3; });
  return found;
}

std::string describe(const SealJump& j) {
  return fmt::format(
      "the seal at outer tooth {} jumps between shaft angles {:.4f} and {:.4f} deg by {:.4f} mm (the steps either side "
      "move it at most {:.4f} mm), from ({:.4f}, {:.4f}) mm with gap {:.5f} mm to ({:.4f}, {:.4f}) mm with gap {:.5f} mm "
      "(outer points, housing frame), handing {:.4g} mm³ ({:.3g} % of a chamber's volume swing) from one chamber to the "
      "next: two places on the tooth come about equally close to the inner rotor (e.g. a lobe contact and an inner tip "
      "passing the root circle), and which one seals is not decided by the geometry; give the tip more clearance from "
      "the root circle (root_radius_mm) or the lobes less (tip_clearance_mm)",
      j.tooth, j.from_deg, j.to_deg, j.step_mm, j.usual_step_mm, j.from.outer_point.x, j.from.outer_point.y,
      j.from.smooth_gap_mm, j.to.outer_point.x, j.to.outer_point.y, j.to.smooth_gap_mm, j.volume_mm3,
      100 * j.volume_mm3 / j.swing_mm3);
}

}  // namespace gerosim::geometry

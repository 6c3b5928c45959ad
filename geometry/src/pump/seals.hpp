#pragma once
// Seals: where the rotors come closest at each outer tooth, at one pose of both rotors.
#include <vector>

#include "pump/rotor_pair.hpp"

namespace gerosim::geometry {

/// Seal at tooth k: the minimum distance from the outer window to the inner outline, located
/// with sub-segment accuracy and continuously over angle (seals.cpp). `near`, the seal of the
/// same tooth at a slightly different pose, replaces the scan of the window by a descent.
Seal find_seal(const RotorPair& pair, int k, const Pose& ip, const Pose& op, const Seal* near = nullptr);

/// Tightest seal at a drive-rotor rotation `extra_rad`: on the smooth reconstruction of the
/// profiles (smooth in the rotation, so the contact rotation and the volumes are smooth in
/// angle) or on the polylines themselves. Only the teeth in `teeth` (all if empty). `seals`
/// (z_o entries) holds each tooth's seal at a nearby pose to start from, if not empty, and
/// receives the new ones.
double min_gap(const RotorPair& pair, double shaft_rad, double extra_rad, bool smooth, std::vector<Seal>& seals,
               const std::vector<int>& teeth = {});

}  // namespace gerosim::geometry

#pragma once
// The contact rotation: how far the drive rotor turns beyond its nominal phase until its
// driving flank touches (paper fig. 5), and the seals at that pose.
#include <utility>
#include <vector>

#include "pump/rotor_pair.hpp"

namespace gerosim::geometry {

/// The drive rotor's extra rotation (rad) at a shaft angle (the contact rotation if the design
/// asks for it, else 0) and the seals there. `near`, a snapshot at a nearby shaft angle, starts
/// the search from its rotation and seals.
std::pair<double, std::vector<Seal>> placed_seals(const RotorPair& pair, double shaft_rad, const Snapshot* near = nullptr);

}  // namespace gerosim::geometry

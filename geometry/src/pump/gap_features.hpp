#pragma once
// The tip gap at a seal as the leakage models see it: its length (the paper's l_t) and its
// lubrication integrals (docs/theory-solver.md, "Tip gaps").
#include <tuple>

#include "pump/rotor_pair.hpp"

namespace gerosim::geometry {

/// Gap length l_t at seal `s` of tooth k: the distance between the points either side of the
/// seal where the gap has opened to h_t (1 + t) (paper figure 4C).
double gap_length(const RotorPair& pair, int k, const Seal& s, const Pose& ip, const Pose& op);

/// Along the outer window from the seal outwards on both sides, over the thin film
/// h < 20 h_t: {1 / I3 (mm2), h_m = I2 / I3 (mm), I1 = int ds / h}; zeros at a closed seal.
std::tuple<double, double, double> gap_film(const RotorPair& pair, int k, const Seal& s, const Pose& ip, const Pose& op);

}  // namespace gerosim::geometry

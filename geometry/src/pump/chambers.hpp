#pragma once
// A displacement chamber between two seals and its features at one pose: outline, volume,
// wall loads, port and groove openings, and the tip gap at its leading seal.
#include <cstddef>
#include <vector>

#include "outline/exact.hpp"
#include "pump/rotor_pair.hpp"

namespace gerosim::geometry {

struct ChamberOutline {
  std::vector<Vec2> polygon;          ///< housing frame, counter-clockwise
  std::size_t outer_wall_end = 0;     ///< polygon[0, outer_wall_end): the outer rotor's wall
  std::size_t inner_wall_begin = 0;   ///< polygon[inner_wall_begin, end): the inner rotor's wall
};

/// Chamber k between seal a (tooth k) and seal b (tooth k + 1): along the outer rotor from a to
/// b, across the gap, back along the inner rotor, across the gap again. GeometryError (naming the
/// crossing and both seals) if that is not a simple polygon.
ChamberOutline chamber_outline(const RotorPair& pair, int k, const Seal& a, const Seal& b, const Pose& ip, const Pose& op,
                               double shaft_angle_deg);

/// Area, volume, the pressure force and torque coefficients of both walls.
void add_volume_and_wall_loads(const RotorPair& pair, const ChamberOutline& c, const Seal& a, const Seal& b, const Pose& ip,
                               const Pose& op, ChamberFeatures& f);

/// Port overlap areas, perimeters and hydraulic diameters, with the grooves' openings added.
void add_port_openings(const exact::Clipper& ports, const std::vector<Groove>& grooves, const std::vector<Vec2>& polygon,
                       ChamberFeatures& f);

/// The tip gap at the chamber's leading seal b (of tooth `lead`): height, length, lubrication
/// integrals, radii, wall speeds and direction.
void add_tip_gap(const RotorPair& pair, int lead, const Seal& b, const Pose& ip, const Pose& op, ChamberFeatures& f);

}  // namespace gerosim::geometry

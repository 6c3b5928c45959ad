#pragma once
// Lateral (axial) films between the rotors' end faces and the port plate or the cover, as a
// linear network between the pressure regions they join (docs/theory-solver.md, "Lateral films").
//
// With one film height h per side, the Reynolds equation of the film,
//   div(-h^3 / (12 mu) grad p + h U / 2) = 0,   U the face's velocity (the plate stands still),
// is Laplace's equation for p (U is a rigid rotation per rotor: div U = 0) with the chamber,
// kidney and drain pressures as boundary values. Its solution is linear in those pressures and
// in h omega, so one finite-volume solution per unit boundary value gives, for any h, mu and
// speed, every flow between the regions, the axial force and the face drag exactly (up to the
// grid): the table stores these geometric coefficients, the solver scales them.
#include <vector>

#include "gerosim/geometry/profile.hpp"

namespace gerosim::geometry {

/// One side's face at one shaft angle, housing frame, mm.
struct FaceLayout {
  std::vector<Vec2> inner_outline, outer_outline;  ///< the rotors' working outlines (closed, CCW)
  Vec2 inner_centre, outer_centre;                 ///< the rotors' axes
  double bore_radius_mm = 0;                       ///< inner-rotor bore about inner_centre: drained
  double rim_radius_mm = 0;                        ///< outer-rotor outside radius about outer_centre: drained beyond
  std::vector<std::vector<Vec2>> chambers;         ///< region k = chamber k
  /// Recesses in this side's plate: [0] suction, [1] delivery (an empty polygon: none, e.g. a
  /// flat cover). Where a kidney lies over rotor material the face sees the port pressure.
  std::vector<std::vector<Vec2>> kidneys;
  double inner_speed = 1, outer_speed = 0;         ///< rotor angular speeds per unit shaft speed
  int cells_across = 160;                          ///< grid cells across the rim diameter
  /// If given (cells_across + 2 squared entries, row-major), the rank of each grid cell in the
  /// elimination order of a nearly equal layout's film (FaceNetwork::elimination_rank of the
  /// nominal pump at the same angle): the film is factorised in that order instead of one
  /// computed afresh (the ordering costs as much as the factorisation). Any order is exact; cells
  /// it does not rank go next to a ranked neighbour.
  const std::vector<int>* elimination_rank = nullptr;
};

/// The film of one side at one angle as a network between its regions: chambers 0 .. n-1, then
/// suction (n), delivery (n+1) and drain (n+2: the bore and beyond the rim).
struct FaceNetwork {
  int regions = 0;
  /// Symmetric, zero diagonal: the flow from region a to region b is
  /// conductance[a * regions + b] h^3 / (12 mu) (p_a - p_b). Dimensionless (a 2-D Laplace
  /// conductance: the width-to-length ratio of an equivalent slot).
  std::vector<double> conductance;
  /// Flow into region a from the faces' motion alone (all region pressures equal): couette_mm2[a]
  /// h omega, omega the shaft speed in rad/s. Chambers receive it relative to their moving
  /// walls, kidneys and the drain in the housing frame.
  std::vector<double> couette_mm2;
  /// Axial force of this side's pressure on the rotors: sum_a p_a force_mm2[a] + (12 mu omega /
  /// h^2) couette_force_mm4 (film pressure from the motion), over film and kidney-covered faces.
  std::vector<double> force_mm2;
  double couette_force_mm4 = 0;
  /// Integral of r^2 over each rotor's film, r from its own axis (mm4): the Couette drag torque
  /// on that rotor is mu omega_rotor / h times it (Petroff).
  double drag_inner_mm4 = 0, drag_outer_mm4 = 0;
  double film_area_mm2 = 0;
  int film_cells = 0;
  double cell_mm = 0;
  /// Rank of each grid cell in the factorisation's elimination order (-1: not a film cell), for
  /// FaceLayout::elimination_rank of nearly equal layouts.
  std::vector<int> elimination_rank;
};

/// Solves the film of one side (finite volumes on a Cartesian grid over the rim's square,
/// Shortley-Weller boundary distances: second order in the cell size). Throws GeometryError when
/// the layout makes no film (no rotor material between the regions).
FaceNetwork solve_face_film(const FaceLayout& layout);

}  // namespace gerosim::geometry

#pragma once
// Exact chamber area of the circular-arc gerotor with tip clearance, by Green's theorem on the
// exact curves: tooth arcs and pocket arcs in closed form, the inner envelope (offset
// epitrochoid) by composite Simpson quadrature, the seal segments along the contact normals
// through the pitch point. Independent of the polygon code under test.
#include "gerosim/geometry/generator.hpp"

namespace gerosim::test {

/// Area (mm^2) of DC k at shaft angle theta_deg, nominal placement (outer centre at the origin,
/// inner centre at (e, 0)).
double exact_chamber_area(const geometry::GerotorParameters& p, int k, double theta_deg);

/// Exact displacement (cm^3 per shaft revolution): z_i b (A_max - A_min) of one chamber, the
/// extremes located by golden-section search on the exact area (centred on -x and on +x).
double exact_displacement_cm3(const geometry::GerotorParameters& p);

}  // namespace gerosim::test

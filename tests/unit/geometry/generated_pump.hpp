#pragma once
// The generator's pump as the tests build it: its rotors, its fixed 20-160 / 200-340 deg kidneys
// drawn at `port_spacing_factor` times the rotors' point spacing, and its eccentricity.
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/pump.hpp"

namespace gerosim::test {

inline geometry::PumpDesign generated_design(const geometry::GerotorParameters& p, double port_spacing_factor = 2) {
  const geometry::GerotorProfiles rotors = geometry::generate_rotors(p);
  geometry::GerotorParameters port_p = p;
  port_p.resolution_mm = port_spacing_factor * p.resolution_mm;
  const geometry::PortProfiles ports = geometry::generate_ports(port_p, {});
  geometry::PumpDesign d{rotors.inner, rotors.outer, ports.suction, ports.delivery, p.inner_teeth, p.width_mm, {}, 0.1};
  d.placement.eccentricity_mm = p.eccentricity_mm;
  return d;
}

}  // namespace gerosim::test

#include "gerosim/geometry/generated_pump.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {
constexpr double pi = std::numbers::pi;

Profile circle(double radius, double spacing) {
  Profile c;
  const int n = std::max(32, static_cast<int>(std::ceil(2 * pi * radius / spacing)));
  for (int i = 0; i < n; ++i) c.points.push_back({radius * std::cos(2 * pi * i / n), radius * std::sin(2 * pi * i / n)});
  return c;
}

double valley_radius(const GerotorProfiles& rotors) {
  double valley = 1e300;
  for (Vec2 q : rotors.inner.points) valley = std::min(valley, norm(q));
  return valley;
}

std::string case_text(const GerotorParameters& p, const GeneratedPumpOptions& o, const std::string& params) {
  const std::string& n = o.name;
  const TrochoidDescription trochoid = TrochoidDescription::of(p);
  return fmt::format(
      "# Written by gerosim-geom generate ({params}).\n"
      "# Build and run: gerosim-geom build {n}.toml -o {n}.gtb, then\n"
      "#                gerosim-solve run {n}.gtb -c {n}_operating.toml\n"
      "name = \"{n}\"\n"
      "description = \"generated {zi}/{zo} gerotor: circular-arc outer rotor (arcs r = {r} mm on R = {R} mm, R_root = {root} "
      "mm), trochoid inner rotor (epitrochoid of rolling circle r2 = {r2:.6g} mm, curtate ratio {K:.6g}, e = {e} mm, offset "
      "by the cutter radius r and the tip clearance {c} mm), b = {b} mm; kidneys designed from the rotors\"\n\n"
      "[rotors]\ninner_teeth = {zi}\nwidth_mm = {b}\n\n"
      "[rotors.inner]\nfile = \"{n}_inner.txt\"\n\n[rotors.outer]\nfile = \"{n}_outer.txt\"\n\n"
      "[ports.suction]\nfile = \"{n}_suction.txt\"\n[ports.delivery]\nfile = \"{n}_delivery.txt\"\n\n"
      "[placement]\neccentricity_mm = {e}\n\n"
      "[faces]              # the end faces for the lateral films\n"
      "bore_radius_mm = {bore}\nrim_radius_mm = {rim}\n\n"
      "[grid]\nangle_steps = 1440\n",
      fmt::arg("params", params), fmt::arg("n", n), fmt::arg("zi", p.inner_teeth), fmt::arg("zo", p.inner_teeth + 1),
      fmt::arg("e", p.eccentricity_mm), fmt::arg("r", p.arc_radius_mm), fmt::arg("R", p.arc_centre_radius_mm),
      fmt::arg("root", p.root_radius_mm), fmt::arg("b", p.width_mm), fmt::arg("c", p.tip_clearance_mm),
      fmt::arg("bore", o.bore_diameter_mm / 2), fmt::arg("rim", o.outer_diameter_mm / 2),
      fmt::arg("r2", trochoid.rolling_circle_radius_mm), fmt::arg("K", trochoid.curtate_ratio));
}

}  // namespace

void resolve_diameters(const GerotorParameters& p, const GerotorProfiles& rotors, GeneratedPumpOptions& o) {
  if (o.outer_diameter_mm == 0) o.outer_diameter_mm = std::round(std::max(3 * p.root_radius_mm, 2 * p.root_radius_mm + 6) * 10) / 10;
  if (!(std::isfinite(o.outer_diameter_mm) && o.outer_diameter_mm / 2 > p.root_radius_mm && o.outer_diameter_mm <= 1e4))
    throw InputError(fmt::format("--outer-diameter-mm {} must exceed 2 x root radius {} and be at most 10000 (0: 3 x the "
                                 "root radius)",
                                 o.outer_diameter_mm, 2 * p.root_radius_mm));
  const double valley = valley_radius(rotors);
  if (o.bore_diameter_mm < 0) o.bore_diameter_mm = std::round(0.6 * 2 * valley * 10) / 10;
  if (!(std::isfinite(o.bore_diameter_mm) && o.bore_diameter_mm / 2 < valley - p.resolution_mm))
    throw InputError(fmt::format("--bore-diameter-mm {}: the inner rotor's valleys come within {:.3f} mm of its centre, so "
                                 "the bore must be smaller than {:.3f} mm (0: no bore)",
                                 o.bore_diameter_mm, valley, 2 * (valley - p.resolution_mm)));
}

GeneratedPump write_generated_pump(const GerotorParameters& p, GeneratedPumpOptions o, const std::filesystem::path& folder) {
  const GerotorProfiles rotors = generate_rotors(p);
  resolve_diameters(p, rotors, o);
  PumpDesign design{rotors.inner, rotors.outer, {}, {}, p.inner_teeth, p.width_mm, {}, 0.1};
  design.placement.eccentricity_mm = p.eccentricity_mm;
  o.timing.resolution_mm = o.port_resolution_mm;
  GeneratedPump out;
  out.plate = design_port_plate(design, o.timing);
  out.outer_diameter_mm = o.outer_diameter_mm, out.bore_diameter_mm = o.bore_diameter_mm;
  const std::string params = fmt::format(
      "z_i = {}, e = {} mm, r = {} mm, R = {} mm, R_root = {} mm, b = {} mm, c_tip = {} mm, root fillet {} mm, tip fillet "
      "{} mm, resolution = {} mm",
      p.inner_teeth, p.eccentricity_mm, p.arc_radius_mm, p.arc_centre_radius_mm, p.root_radius_mm, p.width_mm,
      p.tip_clearance_mm, p.root_fillet_mm, p.tip_fillet_mm, p.resolution_mm);
  const std::string head = "gerosim-geom generate: " + params;
  auto file = [&](const std::string& suffix) { return out.files.emplace_back(folder / (o.name + suffix)); };
  write_txt(file("_inner.txt"), rotors.inner, head + "\ninner rotor outline, rotor frame, mm");
  write_txt(file("_outer.txt"), rotors.outer, head + "\nouter rotor working outline, rotor frame, mm");
  write_txt(file("_suction.txt"), out.plate.suction, head + "\nsuction kidney designed from the rotors, housing frame, mm");
  write_txt(file("_delivery.txt"), out.plate.delivery, head + "\ndelivery kidney designed from the rotors, housing frame, mm");
  const Profile bore = circle(o.bore_diameter_mm / 2, p.resolution_mm);
  const Profile rim = circle(o.outer_diameter_mm / 2, 4 * p.resolution_mm);
  write_stl(file("_inner.stl"), rotors.inner, o.bore_diameter_mm > 0 ? &bore : nullptr, p.width_mm);
  write_stl(file("_outer.stl"), rim, &rotors.outer, p.width_mm);
  write_dxf(file("_inner.dxf"), o.bore_diameter_mm > 0 ? std::vector{rotors.inner, bore} : std::vector{rotors.inner});
  write_dxf(file("_outer.dxf"), {rim, rotors.outer});
  out.case_file = file(".toml");
  write_file_atomically(out.case_file, [&](std::ostream& s) { s << case_text(p, o, params); });
  out.operating_file = file("_operating.toml");
  const OperatingSizes sizes{o.name, o.name + ".gtb", o.outer_diameter_mm, p.width_mm, 2 * pi * p.arc_centre_radius_mm,
                             0.15 * p.root_radius_mm, "gerosim-geom generate"};
  write_file_atomically(out.operating_file, [&](std::ostream& s) { s << operating_text(sizes); });
  return out;
}

// The operating point and models of a first run, scaled to the pump: the journal bearing is the
// outer rotor's outside (its diameter and the rotor width, a radial clearance of 1 per mille of
// the radius, at least 10 um), the paper's slot round the chambers' mean radius.
std::string operating_text(const OperatingSizes& z) {
  const double clearance_um = std::max(10.0, std::round(z.outer_diameter_mm / 2));  // 1e-3 of the radius, in um
  return fmt::format(
      "# Operating data written by {by} for {n} (docs/operating-file.md): mineral oil at 50 degC,\n"
      "# 10 bar at 1000 rpm. Pressures are gauge (relative to 1 bar) unless _abs. Every value here is a\n"
      "# starting point: the oil, the clearances and the bearing are yours to set (docs/your-own-pump.md).\n"
      "name = \"{n} operating points\"\n"
      "table = \"{table}\"   # written by `gerosim-geom build`\n\n"
      "[fluid]\ndensity_kg_m3 = 860.0\nviscosity_Pa_s = 0.02\nbulk_modulus_GPa = 1.5\nair_fraction = 0.0\n"
      "saturation_pressure_bar_abs = 0.2\ntemperature_C = 50.0\n\n"
      "[suction]\npressure_bar_abs = 1.0\n\n"
      "[delivery]\npressure_bar = 10.0\nvolume_cm3 = 50.0\nload_cd = 0.62\n\n"
      "[operating]\nspeed_rpm = 1000.0\n\n"
      "[leakage]\nlateral = \"reynolds\"       # 2-D films of both faces from the table\n"
      "film_port_side_um = 20.0\nfilm_cover_side_um = 20.0\n"
      "lateral_gap_height_um = 20.0      # the slot of lateral = \"slot\"\n"
      "lateral_gap_width_mm = {slot_width:.6g}    # the slot of lateral = \"slot\": its width\n"
      "lateral_gap_length_mm = {slot_length:.6g}\n\n"
      "[gaps]\nmodel = \"lubrication\"\ncouette = \"relative\"\n\n"
      "[friction]\nseals_Nm = 0.0\nseals_Nm_per_krpm = 0.0\n\n"
      "[map]\nspeeds_rpm = [500.0, 1000.0, 1500.0, 2000.0, 3000.0]\ndelivery_pressures_bar = [2.0, 5.0, 10.0, 15.0, 20.0]\n\n"
      "[sweep]\nspeeds_rpm = [500.0, 1000.0, 1500.0, 2000.0]\ndelivery_pressures_bar = [0.5, 2.0, 4.0, 6.0, 8.0, 10.0]\n\n"
      "[bearing]            # the outer rotor in the housing bore\n"
      "diameter_mm = {od:.6g}\nwidth_mm = {b:.6g}\nradial_clearance_um = {clearance:.6g}   # 1e-3 of the radius\n"
      "micro_motion = false\n",
      fmt::arg("by", z.written_by), fmt::arg("n", z.name), fmt::arg("table", z.table_file), fmt::arg("slot_width", z.slot_width_mm),
      fmt::arg("slot_length", z.slot_length_mm), fmt::arg("od", z.outer_diameter_mm), fmt::arg("b", z.width_mm),
      fmt::arg("clearance", clearance_um));
}

OperatingSizes operating_sizes(const Case& c, const std::string& table_file) {
  double r_min = 1e300, r_max = 0;
  for (Vec2 q : c.design.outer.points) r_min = std::min(r_min, norm(q)), r_max = std::max(r_max, norm(q));
  OperatingSizes z;
  z.name = c.name, z.table_file = table_file, z.width_mm = c.design.width_mm, z.written_by = "gerosim-geom init";
  // The outer rotor's outside: the case's faces (or the CAD file's outside loop), else assumed.
  const bool rim = c.design.faces && c.design.faces->rim_radius_mm > 0;
  z.outer_diameter_mm = std::round((rim ? 2 * c.design.faces->rim_radius_mm : 2 * 1.25 * r_max) * 10) / 10;
  if (!rim)
    z.notes.push_back(fmt::format("the case gives no outer-rotor outside (no [faces] rim_radius_mm, no outside loop in its CAD "
                                  "file): the bearing diameter {:.1f} mm is 1.25 x the working outline's largest radius; set "
                                  "[bearing] diameter_mm to the real one",
                                  z.outer_diameter_mm));
  z.slot_width_mm = 2 * pi * 0.5 * (r_min + r_max);
  z.slot_length_mm = 0.15 * r_max;
  return z;
}

}  // namespace gerosim::geometry

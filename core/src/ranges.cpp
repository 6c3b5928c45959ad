#include "gerosim/core/ranges.hpp"

#include <fmt/format.h>

#include <cmath>

namespace gerosim {

bool Range::contains(double v) const { return std::isfinite(v) && v >= lo && v <= hi && !(open_lo && v == lo); }

std::string Range::text() const { return fmt::format("{} {} and <= {}", open_lo ? ">" : ">=", lo, hi); }

std::vector<Range> all_ranges() {
  using namespace ranges;
  return {inner_teeth, rotor_width_mm, speed_rpm, pressure_bar, orifice_mm2, film_um, viscosity_Pa_s, bulk_modulus_GPa,
          density_kg_m3};
}

std::vector<Cap> all_caps() {
  using namespace caps;
  return {
      {"points of one generated rotor outline", double(generated_outline_points),
       "`generate --resolution-mm`, `[generator] resolution_mm` and a pin ring's `resolution_mm`; the message names the finest allowed"},
      {"points of one DXF file", double(dxf_points), "10 m of outline at 0.02 mm"},
      {"points sampled from one STEP section", double(step_points), "edges sampled every 0.05 mm"},
      {"outer-rotor displacements per axis in `[positions]`", double(position_values), "each position is a whole table"},
      {"frames of `gerosim-geom plot --vtk-frames` and `vtk --frames`", double(vtk_frames), "one frame per 0.1 deg of a revolution"},
      {"operating points of one sweep or map (speeds x pressures x orifices)", double(grid_points),
       "CLI, operating file and Python alike"},
      {"nesting depth of JSON read from files (table headers, manifests, journals)", double(json_depth),
       "gerosim writes 6 levels at most; checked before parsing"},
      {"dotted parts of one TOML key", double(toml_key_parts), "gerosim's own keys have 4 at most; checked before parsing"},
      {"nesting of TOML arrays and inline tables", double(toml_nesting), "toml++'s TOML_MAX_NESTED_VALUES"},
      {"magnitude of a DXF polyline bulge", dxf_bulge, "an arc 4e-8 rad short of a full circle: larger only loses the arc to rounding"},
      {"depth of DXF blocks inserted in blocks", double(dxf_block_depth), "a block that inserts itself is named at this depth"},
      {"block copies one DXF file places (INSERTs and MINSERT cells)", double(dxf_block_copies),
       "every copy's points also count against the file's point budget"},
  };
}

std::string ranges_markdown() {
  std::string out =
      "# Input ranges\n\n"
      "The ranges of the quantities that more than one interface takes: the case and operating files, the\n"
      "command-line options, the C++ API and Python check each against the same limits\n"
      "(`core/include/gerosim/core/ranges.hpp`; this page is generated from it, and a test keeps the two equal).\n"
      "A value outside is an error naming the key or option, the value and the range (exit 3); NaN and\n"
      "infinity are outside every range.\n\n"
      "| quantity | unit | accepted | why |\n| --- | --- | --- | --- |\n";
  for (const Range& r : all_ranges())
    out += fmt::format("| {} | {} | {} | {} |\n", r.quantity, *r.unit ? r.unit : "-", r.text(), r.why);
  out +=
      "\n## Size caps\n\n"
      "The sizes a user controls are capped so that a run stays within seconds and about 2 GB whatever\n"
      "the input asks for (`caps` in the same header). Beyond a cap the run stops before any work with an\n"
      "error naming the key or option, the value and the cap (exit 2 for options, 3 for files).\n\n"
      "| what | at most | why |\n| --- | --- | --- |\n";
  for (const Cap& c : all_caps())
    out += fmt::format("| {} | {} | {} |\n", c.what, c.value < 1e7 ? fmt::format("{:.0f}", c.value) : fmt::format("{:g}", c.value),
                       c.why);
  return out;
}

}  // namespace gerosim

#pragma once
// Port plate designer: suction and delivery kidneys computed from the rotors and a timing, for
// any pump (CAD or generated). docs/port-plate.md gives the construction and the conventions.
//
// The timing is stated for DC 0 in shaft degrees about its dead centres: TDC = minimum volume,
// BDC = maximum volume. The chamber is trapped (open to neither port) for the land angle at each
// dead centre; the pre-compression angle is how long after BDC the delivery port opens (so the
// suction port closes land_bdc - precompression before BDC), the pre-decompression angle how long
// after TDC the suction port opens. Each kidney end is the straight line across the seal gap
// through the seal that opens or closes the chamber at that instant, so the timing holds to the
// geometry's resolution; the kidneys' sides are circles about the rotor centres, a margin inside
// the chambers' swept band (inner-rotor root circle, outer-rotor root circle).
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "gerosim/geometry/pump.hpp"

namespace gerosim::geometry {

/// A relief groove asked of the designer: cut from a kidney's end into the land along the
/// chambers' path (an arc about the outer-rotor centre, midway across the kidney band).
struct GrooveSpec {
  std::string port = "delivery";  ///< "suction" or "delivery"
  std::string end = "opening";    ///< "opening" (the end a chamber meets first) or "closing"
  std::string shape = "v";        ///< "v": triangular section shrinking to nothing at the tip; "u": rectangular, constant; "law": section_mm2
  double length_mm = 2, width_mm = 1, depth_mm = 0.3;
  std::vector<double> section_mm2;  ///< "law": sections at equal steps from the kidney end to the tip
};

struct PortTiming {
  double land_tdc_deg = 2;           ///< trapped interval at minimum volume (shaft deg, >= 0)
  double land_bdc_deg = 2;           ///< trapped interval at maximum volume (shaft deg, >= 0)
  double precompression_deg = 1;     ///< BDC to delivery opening (shaft deg)
  double predecompression_deg = 1;   ///< TDC to suction opening (shaft deg)
  double min_land_width_mm = 0.5;    ///< the lands between the kidneys are widened to at least this
  double inner_margin_mm = 0.5;      ///< kidney inner side: inner-rotor root circle + margin
  double outer_margin_mm = 0.5;      ///< kidney outer side: outer-rotor root circle - margin
  double resolution_mm = 0.2;        ///< point spacing of the kidney outlines
  /// Fillet radius of the four corners where the kidney ends meet the side circles (0: sharp).
  /// The ends' seal segments stay, so the timing does not change.
  double end_radius_mm = 0;
  std::vector<GrooveSpec> grooves;   ///< relief grooves at the kidney ends
  /// Throws InputError naming the parameter (with `prefix`, e.g. "ports.designed.") when a value
  /// cannot make a plate.
  void check(const std::string& prefix = "") const;
};

/// The timing's scalar values by their case-file keys, with the ranges check() admits: the one
/// list that the case file, its writer, the JSON report, Python's keywords and the study's
/// parameters read and write them by (resolution_mm, a drawing setting, is not among them).
struct PortTimingField {
  const char* key;
  double PortTiming::*value;
  double lower, upper;
};
const std::array<PortTimingField, 8>& port_timing_fields();

/// What the designer made and why.
struct PortPlate {
  Profile suction, delivery;  ///< housing frame, CCW
  PortTiming timing;          ///< as asked
  double period_deg = 0;            ///< one outer-rotor revolution in shaft degrees
  double tdc_deg = 0, bdc_deg = 0;  ///< DC 0's minimum- and maximum-volume shaft angles
  /// DC 0's port events (shaft deg, within one period after tdc_deg): what the plate gives.
  double suction_opens_deg = 0, suction_closes_deg = 0, delivery_opens_deg = 0, delivery_closes_deg = 0;
  /// Land angles used: the asked ones, widened where the land width was below the minimum.
  double land_tdc_deg = 0, land_bdc_deg = 0;
  double land_width_tdc_mm = 0, land_width_bdc_mm = 0;  ///< narrowest material between the kidneys
  double inner_radius_mm = 0, outer_radius_mm = 0;      ///< the kidneys' side circles
  std::vector<Groove> grooves;                          ///< as asked, placed
  std::vector<std::string> notes;  ///< widened lands and the like, for the user
};

/// Designs the kidneys for the rotors of `design` (its ports are ignored) at its nominal placement
/// (centring errors and phase errors set to zero: the plate belongs to the housing). Throws
/// InputError / GeometryError saying which timing value cannot be met and why.
PortPlate design_port_plate(const PumpDesign& design, const PortTiming& timing);

/// `design` with the plate's kidneys and grooves in place of its ports.
PumpDesign with_port_plate(PumpDesign design, const PortPlate& plate);

/// Writes the plate's outlines into `folder`: suction and delivery kidneys (.txt, .dxf) and each
/// groove's plan outline (groove_<i>.txt, .dxf); `about` heads the TXT files' comments.
void write_port_plate_files(const std::filesystem::path& folder, const PortPlate& plate, const std::string& about);

/// The plate as JSON text (keys carry units; angles within [0, period)).
std::string port_plate_json(const PortPlate& plate);

}  // namespace gerosim::geometry

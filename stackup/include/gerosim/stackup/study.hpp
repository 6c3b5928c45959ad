#pragma once
// Tolerance stack-up studies (docs/study-file.md): a base pump case and operating file, the
// toleranced parameters with their distributions, the sampling plan and the outputs of interest
// with optional spec limits. Every error names file:line:column.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gerosim/geometry/case_file.hpp"
#include "gerosim/solver/solver_case.hpp"

namespace gerosim::stackup {

/// What a toleranced parameter changes. Offsets and errors add to the base case's value.
enum class ParameterKind {
  inner_profile_offset_mm,  ///< uniform normal offset of the inner rotor outline; > 0: rotor larger
  outer_profile_offset_mm,  ///< uniform normal offset of the outer rotor's working outline; > 0: more material (pocket smaller)
  eccentricity_mm,          ///< centre distance of the housing bores
  outer_dx_mm, outer_dy_mm, inner_dx_mm, inner_dy_mm,  ///< centring errors
  relative_rotation_deg,    ///< angular position of the inner rotor relative to the outer
  lateral_gap_um,           ///< lateral (axial) clearance
  temperature_C,            ///< fluid temperature: viscosity and density of the ISO VG grade
  generator,                ///< a [generator] parameter of a parametric case (generator_field)
  port_timing,              ///< a timing value of a designed port plate (port_field), "ports.land_bdc_deg"
};

enum class DistributionKind { normal, uniform, truncated_normal };

/// A distribution of the deviation from the nominal value.
struct Distribution {
  DistributionKind kind = DistributionKind::normal;
  double mean_shift = 0;  ///< mean of the deviation (a biased process)
  double sigma = 0;       ///< normal, truncated_normal
  double half_width = 0;  ///< uniform: +/- half_width; truncated_normal: truncated at +/- half_width
  /// The deviation at cumulative probability u in (0, 1).
  double quantile(double u) const;
  /// The deviations that a one-at-a-time sweep uses as low and high (the tolerance limits:
  /// +/- k sigma for a normal, the ends of a uniform or a truncated range).
  double low = 0, high = 0;
};

struct Parameter {
  std::string name;        ///< as in the study file, e.g. "eccentricity_mm", "generator.arc_radius_mm"
  ParameterKind kind{};
  std::string generator_field;  ///< for kind == generator, e.g. "arc_radius_mm"
  std::string port_field;       ///< for kind == port_timing, e.g. "land_bdc_deg"
  double nominal = 0;      ///< the base case's value
  Distribution distribution;
  double lower = 0, upper = 0;  ///< optimisation: absolute bounds (the start is `nominal` or `start`)
};

/// Outputs of a sample. Per-point outputs get one column per operating point ("name@label").
struct OutputSpec {
  std::string name;                ///< e.g. "volumetric_efficiency"
  bool per_point = true;           ///< false for geometric outputs (displacement, min tip gap)
  std::optional<double> lower, upper;  ///< spec limits
  /// Optimisation: this output's weight in the objective, which is minimised (the sum over
  /// output columns of weight x value; a negative weight maximises). 0: recorded only.
  double weight = 0;
};

/// An optimisation study ([optimisation] instead of [sampling], docs/study-file.md): NLopt's
/// derivative-free algorithm over the parameters' bounds.
struct OptimisationPlan {
  std::string algorithm = "bobyqa";  ///< "bobyqa", "cobyla", "neldermead" or "sbplx"
  int evaluations = 60;              ///< at most this many
  double relative_tolerance = 1e-3;  ///< stop when a step changes every parameter by less (relative)
};

struct LabelledPoint {
  std::string label;  ///< e.g. "1000rpm_10bar"
  solver::OperatingPoint point;
};

enum class SamplingMethod { monte_carlo, latin_hypercube, one_at_a_time };

struct Study {
  std::filesystem::path path;
  std::string name;
  std::string sha256;  ///< of the study file, the case file, its CAD files and the operating file
  geometry::Case base_case;
  solver::SolverCase base_operating;
  std::optional<int> iso_vg_grade;  ///< oil grade that the temperature parameter uses
  SamplingMethod method = SamplingMethod::monte_carlo;
  int samples = 0;                  ///< for one_at_a_time: 1 + 2 x parameters
  std::uint64_t seed = 1;
  int angle_steps = 0;              ///< geometry grid of each sample
  bool write_tables = false;        ///< keep each sample's geometry table
  std::vector<LabelledPoint> points;
  std::vector<Parameter> parameters;
  std::vector<OutputSpec> outputs;
  std::optional<OptimisationPlan> optimisation;  ///< set for an optimisation study (then `samples` = evaluations)

  /// Column names of the outputs, in storage order (geometric first, then per point).
  std::vector<std::string> output_columns() const;
  /// Spec limits of each output column.
  std::vector<const OutputSpec*> output_column_specs() const;
};

/// Reads and checks a study file; loads its base case (CAD files) and operating file.
Study load_study(const std::filesystem::path& path);

/// A port-timing parameter's value ("land_bdc_deg", ... as in PortTiming) and its setter.
double port_timing_value(const geometry::PortTiming& timing, const std::string& field);
void set_port_timing_value(geometry::PortTiming& timing, const std::string& field, double value);

/// Names of all parameter kinds and outputs a study file may use, for messages and docs.
const std::vector<std::string>& known_parameter_names();
const std::vector<std::string>& known_output_names();

/// The sampling plan: every sample's parameter values from the study seed and the sample index
/// alone (Latin hypercube strata are fixed permutations drawn from the seed), so that any sample
/// can be recomputed on any thread, process or machine.
class Sampler {
public:
  explicit Sampler(const Study& study);
  int size() const { return study_.samples; }
  /// Absolute values of the study's parameters for sample `index` (nominal + deviation).
  std::vector<double> values(int index) const;

private:
  const Study& study_;
  std::vector<std::vector<int>> strata_;  ///< Latin hypercube: stratum of each sample, per parameter
};

}  // namespace gerosim::stackup

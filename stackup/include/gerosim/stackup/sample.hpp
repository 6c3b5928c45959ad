#pragma once
// One sample of a study, built and solved in-process: the perturbed design and model, the
// geometry table (in memory), every operating point, the outputs of interest.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "gerosim/stackup/study.hpp"

namespace gerosim::stackup {

enum class SampleStatus { ok, invalid_geometry, failed };
const char* to_string(SampleStatus status);
SampleStatus sample_status_from_string(const std::string& text);  ///< throws InputError

struct SampleOutcome {
  int index = 0;
  std::vector<double> inputs;   ///< parameter values (absolute)
  SampleStatus status = SampleStatus::ok;
  std::string reason;           ///< why the geometry is invalid or the solve failed
  std::vector<double> outputs;  ///< Study::output_columns() order; NaN where not computed
  double geometry_s = 0, solve_s = 0;  ///< wall time per stage
};

/// The base design with the geometric parameters of `values` applied (Sampler::values order),
/// and the port plate it uses: designed anew for the sample (port-timing parameters, or rotors
/// regenerated under a designed plate), else the base case's (none for kidneys from files).
/// Throws InputError/GeometryError when the perturbed profiles are unusable.
struct SampleDesign {
  geometry::PumpDesign design;
  std::optional<geometry::PortPlate> port_plate;
};
SampleDesign perturbed_sample_design(const Study& study, const std::vector<double>& values);
/// Its design alone.
geometry::PumpDesign perturbed_design(const Study& study, const std::vector<double>& values);
/// The base model with the fluid and leakage parameters of `values` applied.
solver::ModelParameters perturbed_model(const Study& study, const std::vector<double>& values);

/// Builds and solves one sample. Never throws for a bad sample: an invalid geometry (profile
/// problems, interference) or a failed solve is recorded in the outcome with its reason. The solve
/// runs on the calling thread, so that samples can run side by side. `table_path`, if not
/// empty, receives the sample's geometry table. The table build uses `geometry_threads` (1: the
/// calling thread alone; 0: all cores, for a sequential optimisation).
/// `film_orders`: the face films' elimination orders of the study's base design
/// (nominal_film_orders), reused by every sample instead of ordering its films afresh; a run and
/// a sample recomputed alone use the same, so their results agree to the last digit.
SampleOutcome evaluate_sample(const Study& study, int index, const std::vector<double>& values,
                              const std::string& table_path = {}, int geometry_threads = 1,
                              std::shared_ptr<const geometry::FilmOrders> film_orders = {});
/// The face films' elimination orders of the study's base design at its angle steps (none when
/// the design has no films or does not build: the samples then order their own).
std::shared_ptr<const geometry::FilmOrders> nominal_film_orders(const Study& study);

}  // namespace gerosim::stackup

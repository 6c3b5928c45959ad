// Optimisation studies on NLopt (optimise.hpp).
#include "gerosim/stackup/optimise.hpp"

#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <limits>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <sstream>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/plot/svg.hpp"

namespace gerosim::stackup {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// What the optimiser sees for a design it must avoid: far above any real objective but finite
// (the methods build models of the objective), and lower the less the ports cross-connect.
constexpr double failed_penalty = 1e9;
constexpr double cross_connection_penalty = 1e6;

nlopt::algorithm algorithm_of(const std::string& name) {
  if (name == "cobyla") return nlopt::LN_COBYLA;
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  return nlopt::LN_BOBYQA;
}

std::string stop_reason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "objective reached the stop value";
    case nlopt::FTOL_REACHED: return "objective changes below the tolerance";
    case nlopt::XTOL_REACHED: return "parameter steps below relative_tolerance";
    case nlopt::MAXEVAL_REACHED: return "evaluations used up";
    case nlopt::MAXTIME_REACHED: return "time limit";
    case nlopt::ROUNDOFF_LIMITED: return "round-off limited";
    default: return fmt::format("NLopt result {}", static_cast<int>(r));
  }
}

std::size_t column_index(const std::vector<std::string>& columns, const std::string& name) {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return columns.size();
}

double penalised(const Study& study, const SampleOutcome& o, std::optional<double> objective) {
  if (objective) return *objective;
  const std::vector<std::string> columns = study.output_columns();
  const std::size_t c = column_index(columns, "cross_connected_deg");
  const double crossed = c < columns.size() ? o.outputs[c] : NAN;
  if (o.status == SampleStatus::ok && std::isfinite(crossed) && crossed > 0)
    return cross_connection_penalty * (1 + crossed);
  return failed_penalty;
}

struct Callback {
  const Study* study = nullptr;
  ResultStore* store = nullptr;
  std::vector<SampleOutcome> recorded;  // from the database, replayed first
  OptimisationResult* result = nullptr;
  const std::function<void(const OptimisationStep&, double)>* progress = nullptr;
  double operator()(const std::vector<double>& x) {
    const int index = static_cast<int>(result->history.size());
    OptimisationStep step;
    if (static_cast<std::size_t>(index) < recorded.size()) {
      const SampleOutcome& old = recorded[static_cast<std::size_t>(index)];
      for (std::size_t j = 0; j < x.size(); ++j)
        if (old.index != index || !(std::abs(old.inputs.at(j) - x[j]) <= 1e-12 * (1 + std::abs(x[j]))))
          throw IoError(fmt::format("{}: evaluation {} of the database ({} = {}) is not what the optimiser asks for "
                                    "now ({}): the history does not replay; start over with --fresh",
                                    store->path().string(), index, study->parameters[j].name, old.inputs.at(j), x[j]));
      step.outcome = old;
      step.replayed = true;
    } else {
      step.outcome = evaluate_sample(*study, index, x, {}, 0);
      store->record(step.outcome, "optimiser");
    }
    const std::optional<double> objective = objective_of(*study, step.outcome);
    step.feasible = objective.has_value();
    step.objective = penalised(*study, step.outcome, objective);
    result->history.push_back(step);
    if (step.feasible && (result->best < 0 || step.objective < result->history[static_cast<std::size_t>(result->best)].objective))
      result->best = index;
    if (*progress)
      (*progress)(step, result->best >= 0 ? result->history[static_cast<std::size_t>(result->best)].objective : NAN);
    return step.objective;
  }
};

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : ""; }
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json named_values(const Study& study, const std::vector<double>& values) {
  json j = json::object();
  for (std::size_t i = 0; i < study.parameters.size(); ++i) j[study.parameters[i].name] = values.at(i);
  return j;
}

json named_outputs(const Study& study, const SampleOutcome& o) {
  json j = json::object();
  const auto columns = study.output_columns();
  for (std::size_t i = 0; i < columns.size(); ++i) j[columns[i]] = number(o.outputs.at(i));
  return j;
}

// DC 0's pressure and the delivery flow over one period at the study's first point.
struct Trace {
  std::vector<double> angle_deg, chamber_bar, flow_lpm;
};

Trace solve_trace(const Study& study, const std::vector<double>& values) {
  const geometry::Pump pump(perturbed_design(study, values));
  const solver::GeometryModel geometry(geometry::build_table(pump, {study.angle_steps, 0, {}}));
  const solver::Result r =
      solver::solve(geometry, perturbed_model(study, values), study.points.front().point, study.base_operating.options);
  Trace t;
  const double start = r.last_cycle.empty() ? 0 : r.last_cycle.front().shaft_angle_deg;
  for (const solver::Sample& s : r.last_cycle) {
    t.angle_deg.push_back(s.shaft_angle_deg - start);
    t.chamber_bar.push_back(s.chamber_pressure_Pa.front() / 1e5 - 1);
    t.flow_lpm.push_back(s.delivery_flow_m3_s * 6e4);
  }
  return t;
}

}  // namespace

std::optional<double> objective_of(const Study& study, const SampleOutcome& o) {
  if (o.status != SampleStatus::ok) return std::nullopt;
  const std::vector<std::string> columns = study.output_columns();
  const std::vector<const OutputSpec*> specs = study.output_column_specs();
  double sum = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (specs[i]->name == "cross_connected_deg" && !(o.outputs[i] == 0)) return std::nullopt;
    if (specs[i]->weight == 0) continue;
    if (!std::isfinite(o.outputs[i])) return std::nullopt;
    sum += specs[i]->weight * o.outputs[i];
  }
  return sum;
}

namespace {

struct Minimisation {
  const std::function<double(const std::vector<double>&)>* objective;
  std::exception_ptr error;

  static double call(const std::vector<double>& x, std::vector<double>& /*gradient: none, derivative-free*/, void* data) {
    auto* self = static_cast<Minimisation*>(data);
    try {
      return (*self->objective)(x);
    } catch (...) {
      // NLopt would turn any exception into "nlopt failure": keep ours and stop.
      self->error = std::current_exception();
      throw nlopt::forced_stop();
    }
  }
};

}  // namespace

std::string minimise(const OptimisationPlan& plan, const std::vector<double>& lower, const std::vector<double>& upper,
                     std::vector<double> start, const std::function<double(const std::vector<double>&)>& objective) {
  const unsigned n = static_cast<unsigned>(start.size());
  if (lower.size() != n || upper.size() != n) throw std::invalid_argument("minimise: bounds and start differ in size");
  nlopt::opt opt(algorithm_of(plan.algorithm), n);
  std::vector<double> step;
  for (unsigned j = 0; j < n; ++j) {
    // BOBYQA moves a start that lies closer to a bound than its first step: the first step is
    // kept within the distance to the bounds, so that the first evaluation is the start itself.
    const double range = upper[j] - lower[j], to_lower = start[j] - lower[j], to_upper = upper[j] - start[j];
    double first = 0.25 * range;
    for (double d : {to_lower, to_upper})
      if (d > 0) first = std::min(first, d);
    step.push_back(std::max(first, 1e-3 * range));
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_initial_step(step);
  opt.set_maxeval(plan.evaluations);
  if (plan.relative_tolerance > 0) opt.set_xtol_rel(plan.relative_tolerance);
  Minimisation m{&objective, nullptr};
  opt.set_min_objective(&Minimisation::call, &m);
  double best = 0;
  try {
    return stop_reason(opt.optimize(start, best));
  } catch (const nlopt::roundoff_limited&) {
    return "round-off limited";
  } catch (const std::invalid_argument& e) {
    if (m.error) std::rethrow_exception(m.error);
    throw InputError(fmt::format("NLopt refused the problem: {}", e.what()));
  } catch (const std::runtime_error& e) {  // forced_stop and failures
    if (m.error) std::rethrow_exception(m.error);
    throw NumericalError(fmt::format("NLopt failed: {}", e.what()));
  }
}

OptimisationResult optimise(const Study& study, ResultStore& store,
                            const std::function<void(const OptimisationStep&, double)>& progress) {
  if (!study.optimisation) throw InputError(fmt::format("{} is not an optimisation study ([optimisation])", study.path.string()));
  OptimisationResult result;
  Callback callback{&study, &store, store.outcomes(), &result, &progress};
  std::vector<double> lower, upper, start;
  for (const Parameter& p : study.parameters) lower.push_back(p.lower), upper.push_back(p.upper), start.push_back(p.nominal);
  result.stop_reason = minimise(*study.optimisation, lower, upper, start, std::ref(callback));
  return result;
}

namespace {

// history.csv (every evaluation) and the history chart (the feasible ones, and the best so far).
plot::LineChart write_history(const fs::path& folder, const Study& study, const OptimisationResult& result) {
  const std::vector<std::string> columns = study.output_columns();
  std::ostringstream csv;
  csv << "evaluation,status,feasible,objective";
  for (const Parameter& p : study.parameters) csv << "," << p.name;
  for (const std::string& c : columns) csv << "," << c;
  csv << "\n";
  std::vector<double> evaluation, objective, best_x, best_y;
  double best = std::numeric_limits<double>::infinity();
  for (const OptimisationStep& s : result.history) {
    csv << s.outcome.index << "," << to_string(s.outcome.status) << "," << (s.feasible ? "yes" : "no") << ","
        << csv_number(s.objective);
    for (double v : s.outcome.inputs) csv << "," << csv_number(v);
    for (double v : s.outcome.outputs) csv << "," << csv_number(v);
    csv << "\n";
    if (!s.feasible) continue;
    evaluation.push_back(s.outcome.index), objective.push_back(s.objective);
    best = std::min(best, s.objective);
    best_x.push_back(s.outcome.index), best_y.push_back(best);
  }
  write_file_atomically(folder / "history.csv", csv.str());
  return {"objective over the evaluations (feasible ones)", "evaluation", "objective",
          {{"evaluated", evaluation, objective, "#1f77b4", false, false, true}, {"best so far", best_x, best_y, "#d62728"}}};
}

// optimisation.json without the best design's files: the study, the objective, start and best.
json optimisation_json(const Study& study, const OptimisationResult& result) {
  json j{{"study", study.name},
         {"study_sha256", study.sha256},
         {"algorithm", study.optimisation->algorithm},
         {"evaluations", result.history.size()},
         {"stop_reason", result.stop_reason},
         {"objective", json::array()}};
  for (const OutputSpec& o : study.outputs)
    if (o.weight != 0) j["objective"].push_back({{"output", o.name}, {"weight", o.weight}});
  if (!result.history.empty()) {
    const OptimisationStep& start = result.history.front();
    j["start"] = {{"parameters", named_values(study, start.outcome.inputs)},
                  {"objective", number(start.objective)},
                  {"feasible", start.feasible},
                  {"outputs", named_outputs(study, start.outcome)}};
  }
  if (result.best >= 0) {
    const OptimisationStep& b = result.history[static_cast<std::size_t>(result.best)];
    j["best"] = {{"evaluation", b.outcome.index},
                 {"parameters", named_values(study, b.outcome.inputs)},
                 {"objective", b.objective},
                 {"outputs", named_outputs(study, b.outcome)}};
  }
  return j;
}

// The best design's port files and a case that uses them: the plate it was evaluated with.
void write_best_design(const fs::path& folder, const Study& study, const OptimisationStep& b, json& j) {
  const std::optional<geometry::PortPlate> best_plate = perturbed_sample_design(study, b.outcome.inputs).port_plate;
  if (!best_plate) return;
  const fs::path dir = folder / "best";
  fs::create_directories(dir);
  const std::string about = fmt::format("best design of {} (evaluation {})", study.name, b.outcome.index);
  geometry::write_port_plate_files(dir, *best_plate, about);
  write_file_atomically(dir / "ports.json", geometry::port_plate_json(*best_plate) + "\n");
  write_file_atomically(dir / (study.base_case.path.stem().string() + "_best.toml"),
                        geometry::case_with_designed_ports(study.base_case, best_plate->timing, dir));
  j["best"]["files"] = "best/";
}

// DC 0's pressure and the delivery flow at the first point, start against best design.
void add_before_after(const Study& study, const std::vector<double>& start_x, const std::vector<double>& best_x,
                      std::vector<plot::LineChart>& charts) {
  const Trace before = solve_trace(study, start_x), after = solve_trace(study, best_x);
  const std::string point = study.points.front().label;
  charts.push_back({fmt::format("DC 0 pressure at {}: start and best design", point), "shaft angle [deg]", "pressure [bar gauge]",
                    {{"start", before.angle_deg, before.chamber_bar, "#7f7f7f"}, {"best", after.angle_deg, after.chamber_bar, "#d62728"}}});
  charts.back().x_from_zero = true;
  charts.push_back({fmt::format("delivery flow at {}: start and best design", point), "shaft angle [deg]", "flow [L/min]",
                    {{"start", before.angle_deg, before.flow_lpm, "#7f7f7f"}, {"best", after.angle_deg, after.flow_lpm, "#d62728"}}});
  charts.back().x_from_zero = true;
}

}  // namespace

void write_optimisation_outputs(const fs::path& folder, const Study& study, const OptimisationResult& result) {
  std::vector<plot::LineChart> charts{write_history(folder, study, result)};
  json j = optimisation_json(study, result);
  if (result.best >= 0 && !result.history.empty()) {
    const OptimisationStep& b = result.history[static_cast<std::size_t>(result.best)];
    write_best_design(folder, study, b, j);
    try {
      add_before_after(study, result.history.front().outcome.inputs, b.outcome.inputs, charts);
    } catch (const Error& e) {
      j["before_after_failure"] = e.what();
    }
  }
  write_file_atomically(folder / "optimisation.json", j.dump(2) + "\n");
  const std::string what = fmt::format("{} ({}, {} evaluations)", study.name, study.optimisation ? study.optimisation->algorithm : "",
                                       result.history.size());
  write_file_atomically(folder / "history.svg", plot::render_svg({charts.front()}, 1, 800, 360, what + ": objective per evaluation"));
  if (charts.size() > 1)
    write_file_atomically(folder / "before_after.svg",
                          plot::render_svg(std::vector<plot::LineChart>(charts.begin() + 1, charts.end()), 1, 800, 330,
                                           what + ": the start and the best design"));
}

}  // namespace gerosim::stackup

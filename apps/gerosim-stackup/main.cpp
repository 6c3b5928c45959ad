// gerosim-stackup: tolerance stack-up studies of gerotor pumps. Commands and exit codes:
// docs/cli-gerosim-stackup.md, docs/exit-codes.md. Each sample's geometry is built and solved
// in-process; results go to an SQLite database as they finish, so a killed study resumes.
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cluster.hpp"
#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/folder_lock.hpp"
#include "gerosim/report/html_report.hpp"
#include "gerosim/stackup/optimise.hpp"
#include "gerosim/stackup/report.hpp"
#include "gerosim/stackup/run.hpp"
#include "gerosim/stackup/store.hpp"
#include "gerosim/table/table.hpp"
#include "run_app.hpp"

namespace gerosim::apps {
namespace {

namespace fs = std::filesystem;
using namespace gerosim::stackup;
using json = nlohmann::json;

fs::path output_folder(const std::string& option, const fs::path& study) {
  return option.empty() ? fs::path("out") / study.stem() : fs::path(option);
}

// The outputs beside the database are derived from it: a set whose manifest does not match (a
// run killed while writing them, or files changed by hand) is not trusted, said so, and written
// anew from the database.
void distrust_mismatched_outputs(const fs::path& folder) {
  if (!fs::exists(folder / "results.csv") && !fs::exists(folder / "manifest.json")) return;
  try {
    verify_result_set(folder);
  } catch (const IoError& e) {
    std::cerr << fmt::format("gerosim-stackup: warning: {}; the outputs are written anew from the database\n", e.what());
  }
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const int s = static_cast<int>(std::lround(seconds));
  return s >= 60 ? fmt::format("{} min {:02d} s", s / 60, s % 60) : fmt::format("{} s", s);
}

void print_summary(const Study& study, const std::vector<SampleOutcome>& outcomes) {
  const StudySummary summary = summarise(study, outcomes);
  std::cout << fmt::format("{}: {} samples: {} ok, {} invalid geometry, {} failed\n", study.name, summary.samples,
                           summary.ok, summary.invalid_geometry, summary.failed);
  for (const OutputStatistics& s : summary.outputs)
    std::cout << fmt::format("  {:<44} mean {:<12.6g} sd {:<12.4g} p05 {:<12.6g} p95 {:<12.6g}{}\n", s.name, s.mean, s.sd,
                             s.p05, s.p95,
                             s.lower || s.upper ? fmt::format(" out of spec {:.1f}%  Cpk {}", 100 * s.out_of_spec_fraction,
                                                              s.cpk ? fmt::format("{:.2f}", *s.cpk) : "n/a")
                                                : "");
}

class Run : public Command {
public:
  explicit Run(const Cluster& cluster) : cluster_(cluster) {}
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("run", "run a study (all cores; under mpirun, all ranks share the samples)");
    c->add_option("study", study_, "study file (TOML, docs/study-file.md)")->required();
    c->add_option("-j,--threads", threads_, "worker threads per process (0: all cores)")->check(CLI::Range(0, 4096));
    c->add_option("-o,--output", output_, "folder for the database, CSV, JSON and SVG (default out/<study name>)");
    c->add_flag("--resume", resume_, "finish a study that was interrupted (the study files must be unchanged)");
    c->add_flag("--fresh", fresh_, "discard an earlier run's results and start over");
    c->add_flag("--report", report_, "also write report.html: inputs, counts, output statistics, every plot in one page");
    return c;
  }
  void validate() override {
    if (resume_ && fresh_) throw InputError("give --resume or --fresh, not both");
  }
  void execute() override {
    const Study study = load_study(study_);
    // What loading the base case changed or assumed (an offset's dropped loops, a DXF's units).
    if (cluster_.rank() == 0)
      for (const std::string& w : study.base_case.warnings) std::cerr << fmt::format("gerosim-stackup: warning: {}\n", w);
    const fs::path folder = output_folder(output_, study_);
    if (study.optimisation) return run_optimisation(study, folder);
    std::unique_ptr<ResultStore> store;
    std::unique_ptr<FolderLock> lock;
    std::vector<int> remaining;
    std::size_t done_before = 0;
    if (cluster_.rank() == 0) {
      // One run per folder for the whole run: a second one fails at once, naming this one.
      lock = std::make_unique<FolderLock>(folder, fmt::format("gerosim-stackup run {}", study_));
      const fs::path db = folder / "results.sqlite";
      if (fresh_) {
        // The old study's outputs go before the new database exists, so that they can never
        // sit beside it looking valid.
        remove_result_set(folder);
        for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);
      }
      store = std::make_unique<ResultStore>(db, study, resume_ ? ResultStore::Mode::resume : ResultStore::Mode::create);
      if (resume_) distrust_mismatched_outputs(folder);
      const std::set<int> done = store->finished();
      done_before = done.size();
      for (int i = 0; i < study.samples; ++i)
        if (!done.count(i)) remaining.push_back(i);
      std::cerr << fmt::format("{}: {} samples, {} done, {} to run on {} rank(s) x {} thread(s); results in {}\n", study.name,
                               study.samples, done_before, remaining.size(), cluster_.size(),
                               threads_ > 0 ? std::to_string(threads_) : "all", folder.string());
    }
    const auto start = std::chrono::steady_clock::now();
    const int total = static_cast<int>(remaining.size());
    int finished = 0;
    double geometry_s = 0, solve_s = 0;
    RunOptions options{threads_, folder / "tables"};
    cluster_.run(study, remaining, options, store.get(), [&](const SampleOutcome& o) {
      ++finished;
      geometry_s += o.geometry_s, solve_s += o.solve_s;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = finished / std::max(elapsed, 1e-9);
      print_progress("stack-up: samples", finished, total,
                     fmt::format(", {:.2f} samples/s, {} left", rate, duration((total - finished) / rate)));
    });
    if (cluster_.rank() != 0) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::vector<SampleOutcome> outcomes = store->outcomes();
    ResultSet set(folder, "gerosim-stackup");
    // Timings live apart from the results: a resumed or parallel run has other timings but
    // the same results.
    const json run = {{"samples_run", finished},
                      {"samples_before", done_before},
                      {"wall_time_s", wall},
                      {"samples_per_s", finished / std::max(wall, 1e-9)},
                      {"geometry_s_per_sample", finished ? geometry_s / finished : 0.0},
                      {"solve_s_per_sample", finished ? solve_s / finished : 0.0},
                      {"ranks", cluster_.size()},
                      {"threads_per_rank", threads_}};
    write_study_outputs(folder, study, outcomes);
    write_file_atomically(folder / "run.json", run.dump(2) + "\n");
    finish_set(study, folder, "tolerance stack-up");
    set.commit();
    print_summary(study, outcomes);
    std::cerr << fmt::format("ran {} samples in {} ({:.2f} samples/s; per sample: geometry {:.2f} s, solve {:.2f} s of one thread); wrote {}\n",
                             finished, duration(wall), finished / std::max(wall, 1e-9),
                             finished ? geometry_s / finished : 0.0, finished ? solve_s / finished : 0.0, folder.string());
  }

private:
  // inputs.json (the study, case and operating files) and, with --report, the page.
  void finish_set(const Study& study, const fs::path& folder, const std::string& what) const {
    gerosim::report::write_inputs_json(folder, fmt::format("gerosim-stackup run {} -o {}", study_, folder.string()),
                                       {{"study file", study.path}, {"case file", study.base_case.path},
                                        {"operating file", study.base_operating.path}});
    if (report_) gerosim::report::write_html_report(folder, fmt::format("{}: {}", study.name, what));
  }

  // An optimisation is sequential: one process, each evaluation's geometry on all cores.
  void run_optimisation(const Study& study, const fs::path& folder) {
    if (cluster_.size() > 1)
      throw InputError(fmt::format("{} is an optimisation study: it runs in one process (its evaluations follow one "
                                   "another); start it without mpirun",
                                   study_));
    const FolderLock lock(folder, fmt::format("gerosim-stackup run {}", study_));
    const fs::path db = folder / "results.sqlite";
    if (fresh_) {
      remove_result_set(folder);
      for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);
    }
    ResultStore store(db, study, resume_ ? ResultStore::Mode::resume : ResultStore::Mode::create);
    const std::size_t before = store.finished().size();
    std::cerr << fmt::format("{}: optimisation ({}, at most {} evaluations, {} recorded); results in {}\n", study.name,
                             study.optimisation->algorithm, study.optimisation->evaluations, before, folder.string());
    const auto start = std::chrono::steady_clock::now();
    const OptimisationResult result = optimise(study, store, [&](const OptimisationStep& step, double best) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cerr << fmt::format("evaluation {:>4}{}: objective {:<12.6g} best {:<12.6g} {}{:.0f} s\n", step.outcome.index,
                               step.replayed ? " (recorded)" : "", step.objective, best,
                               step.feasible ? "" : fmt::format("[infeasible: {}] ", step.outcome.reason.empty()
                                                                                         ? "a chamber opens to both ports"
                                                                                         : step.outcome.reason.substr(0, 80)),
                               elapsed);
    });
    ResultSet set(folder, "gerosim-stackup optimisation");
    write_optimisation_outputs(folder, study, result);
    finish_set(study, folder, "port timing optimisation");
    set.commit();
    if (result.best < 0) {
      throw NumericalError(fmt::format("{}: no feasible design in {} evaluations (every one failed or cross-connected the "
                                       "ports); see {}/history.csv",
                                       study_, result.history.size(), folder.string()));
    }
    const OptimisationStep& best = result.history[static_cast<std::size_t>(result.best)];
    std::cout << fmt::format("{}: {} evaluations ({}); best objective {:.6g} at evaluation {} (start {:.6g}):\n", study.name,
                             result.history.size(), result.stop_reason, best.objective, best.outcome.index,
                             result.history.front().objective);
    for (std::size_t i = 0; i < study.parameters.size(); ++i)
      std::cout << fmt::format("  {:<32} {:.6g} (start {:.6g})\n", study.parameters[i].name, best.outcome.inputs[i],
                               result.history.front().outcome.inputs[i]);
    const auto columns = study.output_columns();
    for (std::size_t c = 0; c < columns.size(); ++c)
      std::cout << fmt::format("  {:<32} {:.6g} (start {:.6g})\n", columns[c], best.outcome.outputs[c],
                               result.history.front().outcome.outputs[c]);
    std::cerr << fmt::format("wrote history.csv, optimisation.json, history.svg, before_after.svg{} to {}\n",
                             study.base_case.port_plate ? " and best/" : "", folder.string());
  }

  const Cluster& cluster_;
  std::string study_, output_;
  int threads_ = 0;
  bool resume_ = false, fresh_ = false, report_ = false;
};

class Export : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("export", "rewrite CSV, JSON and plots from the database (also while a run goes on)");
    c->add_option("study", study_, "study file")->required();
    c->add_option("-o,--output", output_, "the run's output folder (default out/<study name>)");
    return c;
  }
  void execute() override {
    const Study study = load_study(study_);
    const fs::path folder = output_folder(output_, study_);
    if (study.optimisation)
      throw InputError(fmt::format("{} is an optimisation study: its outputs are written by 'run' (run --resume "
                                   "rewrites them from the database)", study_));
    const ResultStore store(folder / "results.sqlite", study, ResultStore::Mode::resume);
    distrust_mismatched_outputs(folder);
    const std::vector<SampleOutcome> outcomes = store.outcomes();
    // Export may run beside a run (it reads the database); the result set's own lock keeps the
    // two from writing the outputs at once.
    ResultSet set(folder, "gerosim-stackup export");
    write_study_outputs(folder, study, outcomes);
    if (fs::exists(folder / "run.json")) set.add_existing("run.json");
    set.commit();
    print_summary(study, outcomes);
  }

private:
  std::string study_, output_;
};

class SampleCommand : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("sample", "rebuild and solve one sample alone (from the study seed and its index)");
    c->add_option("study", study_, "study file")->required();
    c->add_option("index", index_, "sample index (0-based)")->required()->check(CLI::Range(0, 100000000));
    c->add_option("--table", table_, "also write the sample's geometry table here");
    return c;
  }
  void execute() override {
    const Study study = load_study(study_);
    if (study.optimisation)
      throw InputError(fmt::format("{} is an optimisation study: its evaluations are in history.csv of its run; "
                                   "'sample' recomputes stack-up samples", study_));
    if (index_ >= study.samples)
      throw InputError(fmt::format("sample {} does not exist: the study has {} (0 to {})", index_, study.samples, study.samples - 1));
    const SampleOutcome o = evaluate_sample(study, index_, Sampler(study).values(index_), table_, 1, nominal_film_orders(study));
    json inputs = json::object(), outputs = json::object();
    for (std::size_t j = 0; j < study.parameters.size(); ++j) inputs[study.parameters[j].name] = o.inputs[j];
    const std::vector<std::string> columns = study.output_columns();
    for (std::size_t c = 0; c < columns.size(); ++c)
      outputs[columns[c]] = std::isfinite(o.outputs[c]) ? json(o.outputs[c]) : json(nullptr);
    std::cout << json({{"sample", index_}, {"status", to_string(o.status)}, {"reason", o.reason}, {"inputs", inputs},
                       {"outputs", outputs}, {"geometry_s", o.geometry_s}, {"solve_s", o.solve_s}})
                     .dump(2)
              << "\n";
  }

private:
  std::string study_, table_;
  int index_ = 0;
};

}  // namespace
}  // namespace gerosim::apps

int main(int argc, char** argv) {
  using namespace gerosim::apps;
  try {
    const Cluster cluster(argc, argv);
    std::vector<std::unique_ptr<Command>> commands;
    commands.push_back(std::make_unique<Run>(cluster));
    commands.push_back(std::make_unique<Export>());
    commands.push_back(std::make_unique<SampleCommand>());
    const int rc = run_app(argc, argv, "gerosim-stackup", "Tolerance stack-up studies of gerotor pumps", commands);
    if (rc != 0) cluster.abort(rc);  // an error on one rank must not leave the others waiting
    return rc;
  } catch (const gerosim::Error& e) {
    std::cerr << "gerosim-stackup: error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  }
}

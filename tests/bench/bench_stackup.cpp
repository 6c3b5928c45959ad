// Stack-up benchmark (Google Benchmark; not timed in CI). The target on 2 cores: a
// 200-sample Monte Carlo study of G78 at one operating point (meshes/g78/g78_stackup.toml with
// monte_carlo sampling: centring errors, contact rotation, 720 angle steps, 1000 rpm / 10 bar)
// under 2 minutes, with throughput that scales with threads. Each run is one full study
// (results recorded in SQLite as in gerosim-stackup), so it runs once:
//   bench_stackup --benchmark_filter='MonteCarlo/200/'
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "gerosim/stackup/run.hpp"
#include "gerosim/stackup/store.hpp"
#include "gerosim/stackup/study.hpp"
#include "gerosim_test_paths.hpp"

namespace {

using namespace gerosim::stackup;

void MonteCarlo(benchmark::State& state) {
  Study study = load_study(std::string(gerosim::test::meshes_dir) + "/g78/g78_stackup.toml");
  study.method = SamplingMethod::monte_carlo;
  study.samples = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::vector<int> all(static_cast<std::size_t>(study.samples));
  for (int i = 0; i < study.samples; ++i) all[static_cast<std::size_t>(i)] = i;
  const std::filesystem::path db = std::filesystem::temp_directory_path() / ("gerosim_bench_stackup_" + std::to_string(::getpid()) + ".sqlite");
  double geometry_s = 0, solve_s = 0;
  int ok = 0;
  for (auto _ : state) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
    ResultStore store(db, study, ResultStore::Mode::create);
    geometry_s = solve_s = 0, ok = 0;
    run_samples(study, all, {threads, {}}, [&](const SampleOutcome& o) {
      store.record(o, "bench");
      geometry_s += o.geometry_s, solve_s += o.solve_s, ok += o.status == SampleStatus::ok;
    });
  }
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
  const double n = study.samples;
  state.counters["samples_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["geometry_s_per_sample"] = geometry_s / n;  // of one thread
  state.counters["solve_s_per_sample"] = solve_s / n;
  state.counters["ok_fraction"] = ok / n;
}
BENCHMARK(MonteCarlo)->ArgNames({"samples", "threads"})->Args({200, 1})->Args({200, 2})->Args({4, 2})
    ->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

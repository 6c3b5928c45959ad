// Geometry benchmarks (Google Benchmark; not timed in CI; docs/performance.md). BuildTable over
// angle steps (cost linear in them); BuildTableFullEvaluation is the same table with every
// angle evaluated (the build before z-fold symmetry), for the ratio in the same run.
//   bench_geometry --benchmark_filter=BuildTable --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim_test_paths.hpp"

namespace {

const gerosim::geometry::Pump& g78() {
  static const gerosim::geometry::Pump pump(
      gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml").design);
  return pump;
}

void BuildTable(benchmark::State& state) {
  const auto& pump = g78();
  for (auto _ : state) {
    auto table = gerosim::geometry::build_table(pump, {static_cast<int>(state.range(0)), 0, {}});
    benchmark::DoNotOptimize(table.columns.data());
  }
  state.counters["angles_per_s"] = benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BuildTable)->Arg(90)->Arg(360)->Arg(720)->Arg(1440)->Arg(2880)->Unit(benchmark::kMillisecond)->UseRealTime();

void BuildTableFullEvaluation(benchmark::State& state) {
  const auto& pump = g78();
  gerosim::geometry::BuildOptions options{static_cast<int>(state.range(0)), 0, {}, {}, {}};
  options.full_evaluation = true;
  for (auto _ : state) {
    auto table = gerosim::geometry::build_table(pump, options);
    benchmark::DoNotOptimize(table.columns.data());
  }
}
BENCHMARK(BuildTableFullEvaluation)->Arg(1440)->Unit(benchmark::kMillisecond)->UseRealTime();

void SealsOnly(benchmark::State& state) {
  const auto& pump = g78();
  double angle = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pump.seals(angle += 0.37));
}
BENCHMARK(SealsOnly)->Unit(benchmark::kMicrosecond);

void EvaluateOneAngle(benchmark::State& state) {
  const auto& pump = g78();
  double angle = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pump.evaluate(angle += 0.37));
}
BENCHMARK(EvaluateOneAngle)->Unit(benchmark::kMicrosecond);

// The stack-up's sample: G78 with centring errors and contact rotation, 720 angles
// (meshes/g78/g78_stackup.toml), its pump set up from the design and its table built.
const gerosim::geometry::PumpDesign& g78_centring_errors() {
  static const gerosim::geometry::PumpDesign design =
      gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_centring_errors.toml").design;
  return design;
}

void StackupSamplePump(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(gerosim::geometry::Pump(g78_centring_errors()));
}
BENCHMARK(StackupSamplePump)->Unit(benchmark::kMillisecond);

void StackupSampleOneAngle(benchmark::State& state) {
  static const gerosim::geometry::Pump pump(g78_centring_errors());
  double angle = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pump.evaluate(angle += 0.37));
}
BENCHMARK(StackupSampleOneAngle)->Unit(benchmark::kMicrosecond);

void StackupSampleTable(benchmark::State& state) {
  for (auto _ : state) {
    const gerosim::geometry::Pump pump(g78_centring_errors());
    auto table = gerosim::geometry::build_table(pump, {720, 1, {}});
    benchmark::DoNotOptimize(table.columns.data());
  }
}
BENCHMARK(StackupSampleTable)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same sample as a stack-up builds it: its face films factorised in the elimination orders
// of the study's nominal design (here the sample's centring error 8 um off, as a sample's is).
void StackupSampleTableNominalFilmOrders(benchmark::State& state) {
  static const auto orders = [] {
    gerosim::geometry::PumpDesign nominal = g78_centring_errors();
    nominal.placement.outer_offset_mm.x += 0.008;
    auto o = std::make_shared<gerosim::geometry::FilmOrders>();
    gerosim::geometry::BuildOptions b{720, 1, {}};
    b.film_orders_out = o.get();
    gerosim::geometry::build_table(gerosim::geometry::Pump(nominal), b);
    return o;
  }();
  for (auto _ : state) {
    const gerosim::geometry::Pump pump(g78_centring_errors());
    gerosim::geometry::BuildOptions b{720, 1, {}};
    b.film_orders = orders;
    auto table = gerosim::geometry::build_table(pump, b);
    benchmark::DoNotOptimize(table.columns.data());
  }
}
BENCHMARK(StackupSampleTableNominalFilmOrders)->Unit(benchmark::kMillisecond)->UseRealTime();

void LoadCaseFromStl(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml"));
}
BENCHMARK(LoadCaseFromStl)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
